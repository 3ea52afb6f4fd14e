# Paper B's last step, as a subtree: grasp the target with the two fingers and lift it (it ends
# held in the air). FAILURE when no grasp plans, the fingers close on nothing or the grasp slips:
# the gripper is opened and the arm brought home first.
tree: grasp_target
description: Grasp the estimate's target and lift it; recover (open, home) when that fails.
ports:
  estimate: {direction: in, description: "the perceived table (the target and the obstacles)"}
root:
  selector:
    name: GraspOrRecover
    memory: true
    children:
      - sequence:
          name: Grasp
          memory: true
          children:
            - PlanGrasp: {arm: arm, estimate: "{estimate}", approach: "{approach}", lift: "{lift}", width: "{width}", grasp: "{grasp}"}
            - OpenGripper: {name: OpenFirst}
            - ExecuteTrajectory: {name: Approach, arm: arm, trajectory: "{approach}"}
            - CloseGripper: {name: Close}
            - ExecuteTrajectory: {name: Lift, arm: arm, trajectory: "{lift}"}
            - CheckGrasp: {name: Holding, expected_width: "{width}"}
      - sequence:
          name: Recover
          memory: true
          children:
            - OpenGripper: {name: LetGo}
            - PlanHome: {name: PlanRecoverHome, arm: arm, trajectory: "{recover}"}
            - ExecuteTrajectory: {name: RecoverHome, arm: arm, trajectory: "{recover}"}
            - Failure: {message: "grasp failed: see the first failure above"}
