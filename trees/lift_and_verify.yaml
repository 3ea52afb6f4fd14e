# Paper A, Sec. IV-A, as a subtree: lift the candidate by suction, check the seal, verify two surfaces.
# SUCCESS when an attempt was made and the arm is home again: `done` is true when the target is held,
# false when the lifted object was not the target (it is put aside) or it was lost. FAILURE when no
# lift could be made (no plan, a blocked motion, no seal): the vacuum is off and the arm home again,
# so the includer can try something else (a sweep).
# `dry_seals` counts the lifts in a row whose vacuum did not seal (a seal resets it), so that the
# includer can escalate a fault that repeats: a vacuum supply that is down does not come back by
# trying again. The attempt runs within `max_lift_s` seconds: a motion that never ends is halted (its
# action cancelled) and the attempt recovers like any other failure.
tree: lift_and_verify
description: Suction lift of a candidate, seal check, two-surface verification; put aside when it is not the target.
params:
  max_lift_s: {type: float, default: 150.0, description: "seconds one attempt may take before it is halted (a motion that never ends)"}
ports:
  scene: {direction: in, description: "the perceived scene (obstacles)"}
  candidate: {direction: in, description: "the object to lift"}
  target: {direction: in, type: dict, description: "{model: id, colour: name}"}
  done: {direction: out, type: bool, description: "true when the target is held"}
  aside_spots: {direction: inout, type: list, required: false, default: [], description: "spots [x, y, z] used by earlier put-asides (world, m): not reused"}
  dry_seals: {direction: inout, type: int, required: false, default: 0, description: "lifts in a row whose vacuum did not seal; a seal resets it"}
  verify_threshold: {direction: in, type: float, required: false, default: 0.5, description: "least combined P(target) over the held views to keep it"}
root:
  selector:
    name: LiftOrRecover
    memory: true
    children:
      - timeout:
          name: LiftInTime
          duration: $max_lift_s
          child:
            sequence:
              name: Lift
              memory: true
              children:
                - Set: {name: NotYet, value: false, output: "{done}"}
                - PlanSuction: {arm: right, scene: "{scene}", candidate: "{candidate}", approach: "{approach}", descend: "{descend}", lift: "{lift}", clear: "{clear}"}
                - ExecuteTrajectory: {name: Approach, arm: right, trajectory: "{approach}"}
                - ExecuteTrajectory: {name: Descend, arm: right, trajectory: "{descend}"}
                - SetSuction: {name: VacuumOn, vacuum: true}
                - ExecuteTrajectory: {name: LiftALittle, arm: right, trajectory: "{lift}"}
                - selector:
                    name: SealOrCount
                    memory: true
                    children:
                      - sequence:
                          name: Sealed
                          memory: true
                          children:
                            - CheckSeal: {pressure_kpa: "{pressure}"}
                            - Set: {name: SealsAgain, value: 0, output: "{dry_seals}"}
                      - sequence:
                          name: DrySeal
                          memory: true
                          children:
                            - Increment: {name: CountDrySeal, value: "{dry_seals}", result: "{dry_seals}"}
                            - Failure: {name: NotSealed, message: "the vacuum did not seal"}
                - ExecuteTrajectory: {name: RiseClear, arm: right, trajectory: "{clear}"}
                - selector:
                    name: KeepOrPutAside
                    memory: true
                    children:
                      - sequence:
                          name: Keep
                          memory: true
                          children:
                            - VerifyHeld: {arm: right, camera: head, look_at: [0.70, -0.05, 0.05], target: "{target}", candidate: "{candidate}", threshold: "{verify_threshold}", probability: "{verified_p}"}
                            - Set: {name: TargetHeld, value: true, output: "{done}"}
                      - sequence:
                          name: PutAside
                          memory: true
                          children:
                            - PlanPlaceAside: {arm: right, used_spots: "{aside_spots}", used_spots_out: "{aside_spots}", scene: "{scene}", candidate: "{candidate}", transfer: "{transfer}", retreat: "{retreat}"}
                            - ExecuteTrajectory: {name: Transfer, arm: right, trajectory: "{transfer}"}
                            - SetSuction: {name: Release, vacuum: false}
                            - Wait: {name: LetGo, duration: 0.4}
                            - ExecuteTrajectory: {name: Retreat, arm: right, trajectory: "{retreat}"}
                      - sequence:
                          name: DropBack
                          memory: true
                          children:
                            - Log: {message: "no spot to put the object aside: dropping it back into the bin", level: warning}
                            - SetSuction: {name: DropIt, vacuum: false}
                            - Wait: {name: LetItFall, duration: 0.4}
                - PlanHome: {name: PlanRightHome, arm: right, trajectory: "{home}"}
                - ExecuteTrajectory: {name: RightHome, arm: right, trajectory: "{home}"}
      - sequence:
          name: Recover
          memory: true
          children:
            - SetSuction: {name: VacuumOff, vacuum: false}
            - PlanHome: {name: PlanRecoverHome, arm: right, trajectory: "{recover}"}
            - timeout:
                name: RecoverInTime
                duration: 60.0
                child:
                  ExecuteTrajectory: {name: RecoverHome, arm: right, trajectory: "{recover}"}
            - Failure: {message: "lift failed: see the first failure above"}
