# Paper B, Sec. III, as a subtree: grasp one interfering obstacle, lift it, carry it to the spot its
# placement policy chooses (the potential field's minimum by default, among the cells the arm can
# reach and place on), put it down and let go, bring the arm home. FAILURE when it cannot be
# grasped, the grasp slips or closes on nothing, or no spot plans (then it is put back where it
# stood first): the gripper is opened and the arm brought home, so the includer can perceive again.
tree: relocate_one
description: Grasp an obstacle, carry it to its placement policy's spot, let go, go home.
params:
  max_relocate_s: {type: float, default: 120.0, description: "seconds one relocation may take before it is halted (a motion that never ends)"}
ports:
  estimate: {direction: in, description: "the perceived table (the obstacle where it stands)"}
  obstacle: {direction: in, type: int, description: "the id of the obstacle to move"}
  placement: {direction: in, choices: [apf, random, nearest], default: apf, description: "where the obstacle goes: apf, random or nearest"}
  empty_grasps: {direction: inout, type: int, required: false, default: 0, description: "closes in a row that found nothing between the fingers; a grasp resets it"}
root:
  selector:
    name: RelocateOrRecover
    memory: true
    children:
      - timeout:
          name: RelocateInTime
          duration: $max_relocate_s
          child:
            sequence:
              name: Relocate
              memory: true
              children:
                - PlanGrasp: {arm: arm, estimate: "{estimate}", object: "{obstacle}", approach: "{approach}", lift: "{lift}", width: "{width}", grasp: "{grasp}"}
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
                # Where no spot plans, the obstacle goes back down the way it came up (the lift undone),
                # is let go where it stood and the hand withdraws the way it came in: nothing is
                # dropped on the table from the lift's height. The whole approach is retraced, not just
                # its straight part: it was planned around these obstacles, which PlanHome does not see
                # (measured: a straight withdrawal, then home, hit a tall box on the way; seed 2082).
                # A failure after the carry began leaves the arm off the lift's end, so PutBack fails
                # at once and Recover lets go there.
                - selector:
                    name: PlaceOrPutBack
                    memory: true
                    children:
                      - sequence:
                          name: Place
                          memory: true
                          children:
                            - PlanRelocation: {arm: arm, estimate: "{estimate}", grasp: "{grasp}", policy: "{placement}", carry: "{carry}", lower: "{lower}", retreat: "{retreat}", spot: "{spot}"}
                            - ExecuteTrajectory: {name: Carry, arm: arm, trajectory: "{carry}"}
                            - ExecuteTrajectory: {name: Lower, arm: arm, trajectory: "{lower}"}
                            - OpenGripper: {name: Release}
                            - ExecuteTrajectory: {name: Retreat, arm: arm, trajectory: "{retreat}"}
                      - sequence:
                          name: PutBack
                          memory: true
                          children:
                            - PlanRetrace: {name: PlanPutBack, arm: arm, trajectory: "{lift}", back: "{down}"}
                            - ExecuteTrajectory: {name: PutBackDown, arm: arm, trajectory: "{down}"}
                            - OpenGripper: {name: LetGoWhereItStood}
                            - PlanRetrace: {name: PlanWithdraw, arm: arm, trajectory: "{approach}", back: "{withdraw}"}
                            - ExecuteTrajectory: {name: Withdraw, arm: arm, trajectory: "{withdraw}"}
                            - Failure: {name: PutBackDone, message: "no placement spot: the obstacle is put back where it stood"}
                - PlanHome: {name: PlanHome, arm: arm, trajectory: "{home}"}
                - ExecuteTrajectory: {name: GoHome, arm: arm, trajectory: "{home}"}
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
            - Failure: {message: "relocation failed: see the first failure above"}
