# Paper B's last step, as a subtree: grasp the target with the two fingers and lift it (it ends
# held in the air). FAILURE when no grasp plans, the fingers close on nothing or the grasp slips:
# the gripper is opened and the arm brought home first.
tree: grasp_target
description: Grasp the estimate's target and lift it; recover (open, home) when that fails.
params:
  max_grasp_s: {type: float, default: 90.0, description: "seconds the grasp may take before it is halted (a motion that never ends)"}
ports:
  estimate: {direction: in, description: "the perceived table (the target and the obstacles)"}
  empty_grasps: {direction: inout, type: int, required: false, default: 0, description: "closes in a row that found nothing between the fingers; a grasp resets it"}
root:
  selector:
    name: GraspOrRecover
    memory: true
    children:
      - timeout:
          name: GraspInTime
          duration: $max_grasp_s
          child:
            sequence:
              name: Grasp
              memory: true
              children:
                - PlanGrasp: {arm: arm, estimate: "{estimate}", approach: "{approach}", lift: "{lift}", width: "{width}", grasp: "{grasp}"}
                - OpenGripper: {name: OpenFirst}
                - ExecuteTrajectory: {name: Approach, arm: arm, trajectory: "{approach}"}
                - selector:
                    name: ClosedOnIt
                    memory: true
                    children:
                      - sequence:
                          name: Closed
                          memory: true
                          children:
                            - CloseGripper: {name: Close}
                            - Set: {name: GraspsAgain, value: 0, output: "{empty_grasps}"}
                      - sequence:
                          name: ClosedOnNothing
                          memory: true
                          children:
                            - Increment: {name: CountEmptyGrasp, value: "{empty_grasps}", result: "{empty_grasps}"}
                            - Failure: {name: Empty, message: "the fingers closed on nothing"}
                - ExecuteTrajectory: {name: Lift, arm: arm, trajectory: "{lift}"}
                - CheckGrasp: {name: Holding, expected_width: "{width}"}
      - sequence:
          name: Recover
          memory: true
          children:
            - OpenGripper: {name: LetGo}
            - PlanHome: {name: PlanRecoverHome, arm: arm, trajectory: "{recover}"}
            - timeout:
                name: RecoverInTime
                duration: 60.0
                child:
                  ExecuteTrajectory: {name: RecoverHome, arm: arm, trajectory: "{recover}"}
            - Failure: {message: "grasp failed: see the first failure above"}
