# Paper A's "simple" baseline (Sec. IV-C, Table IV): remove objects one by one until the target is held.
#   clutterbt run find_in_bin_simple --backend sim --seed 3 --set "target={model: 4, colour: yellow}"
# One cycle: perceive; lift the target when its probability passes the threshold and the lift can be
# made, else the most liftable object (an un-occluded flat face on top of the pile); verify it; keep
# it when it is the target, else put it aside. No sweeps. At most max_lifts lifts.
# As in find_in_bin, a fault that repeats ends the search early, saying why: `max_dry_seals` lifts in a
# row without a seal, or `max_bad_frames` captures in a row without a usable frame.
tree: find_in_bin_simple
description: One-by-one removal (paper A's simple strategy) until the target is held.
params:
  target: {type: dict, default: {model: 4, colour: yellow}, description: "object model id and optional colour"}
  threshold: {type: float, default: 0.9, description: "least P(target) to lift the target candidate itself"}
  max_lifts: {type: int, default: 20, description: "lift attempts before giving up (paper: 20)"}
  max_cycles: {type: int, default: 25, description: "perceive-act cycles at most"}
  max_dry_seals: {type: int, default: 3, description: "lifts in a row without a seal before the search stops (the vacuum supply is suspect)"}
  max_bad_frames: {type: int, default: 3, description: "captures in a row without a usable frame before the search stops (the camera is suspect)"}
blackboard:
  aside_spots: []
  lifts: 0
  done: false
  gave_up: false
  dry_seals: 0
  camera_failed: false
run:
  tick_period: 0.05
  max_duration: 1800
root:
  sequence:
    name: FindInBin
    memory: true
    children:
      - retry:
          name: UntilHeld
          attempts: $max_cycles
          child:
            sequence:
              name: Cycle
              memory: true
              children:
                - selector:
                    name: PerceiveOrStop
                    memory: true
                    children:
                      - retry:
                          name: UsableFrame
                          attempts: $max_bad_frames
                          child:
                            timeout:
                              name: PerceiveInTime
                              duration: 30.0
                              child:
                                Perceive: {camera: head, scene: "{scene}"}
                      - Set: {name: CameraFailed, value: true, output: "{camera_failed}"}
                - selector:
                    name: LiftOrGiveUp
                    memory: true
                    children:
                      - Check: {name: NoSceneToActOn, value: "{camera_failed}", expected: true}
                      - sequence:
                          name: Lift
                          memory: true
                          children:
                            - Check: {name: LiftsLeft, value: "{lifts}", op: "<", expected: $max_lifts}
                            - Increment: {name: CountLift, value: "{lifts}", result: "{lifts}"}
                            - selector:
                                name: TargetElseMostLiftable
                                memory: true
                                children:
                                  - sequence:
                                      name: LiftTarget
                                      memory: true
                                      children:
                                        - TargetFound: {scene: "{scene}", target: $target, threshold: $threshold, candidate: "{candidate}", probability: "{p_target}"}
                                        - subtree: {file: lift_and_verify, name: LiftTheTarget, ports: {scene: "{scene}", candidate: "{candidate}", target: $target, done: "{done}", aside_spots: "{aside_spots}", dry_seals: "{dry_seals}"}}
                                  - sequence:
                                      name: RemoveOne
                                      memory: true
                                      children:
                                        - Check: {name: SealsTrusted, value: "{dry_seals}", op: "<", expected: $max_dry_seals}
                                        - SelectLiftable: {arm: right, scene: "{scene}", candidate: "{liftable}"}
                                        - subtree: {file: lift_and_verify, name: LiftMostLiftable, ports: {scene: "{scene}", candidate: "{liftable}", target: $target, done: "{done}", aside_spots: "{aside_spots}", dry_seals: "{dry_seals}"}}
                      - Check: {name: SuctionSuspect, value: "{dry_seals}", op: ">=", expected: $max_dry_seals}
                      - sequence:
                          name: OutOfLifts
                          memory: true
                          children:
                            - Check: {name: NoLiftsLeft, value: "{lifts}", op: ">=", expected: $max_lifts}
                            - Set: {name: NothingLeft, value: true, output: "{gave_up}"}
                - selector:
                    name: CycleEnd
                    memory: true
                    children:
                      - Check: {name: TargetHeld, value: "{done}", expected: true}
                      - Check: {name: OutOfActions, value: "{gave_up}", expected: true}
                      - Check: {name: StopForSuction, value: "{dry_seals}", op: ">=", expected: $max_dry_seals}
                      - Check: {name: StopForCamera, value: "{camera_failed}", expected: true}
      # The outcome, in the task's words: a fault that stopped the search, else held, else out of lifts.
      - sequence:
          name: Outcome
          memory: true
          children:
            - selector:
                name: NotForSuction
                memory: true
                children:
                  - Check: {name: SealsWorked, value: "{dry_seals}", op: "<", expected: $max_dry_seals}
                  - Conclude: {name: NoSeal, status: FAILURE, message: "suction did not seal on {a} lifts in a row: check the vacuum supply", a: "{dry_seals}"}
            - selector:
                name: NotForCamera
                memory: true
                children:
                  - Check: {name: FramesWorked, value: "{camera_failed}", expected: false}
                  - Conclude: {name: NoUsableFrame, status: FAILURE, message: "the head camera gave no usable frame on {a} captures in a row: check the camera and its driver", a: $max_bad_frames}
            - selector:
                name: HeldOrGaveUp
                memory: true
                children:
                  - sequence:
                      name: Held
                      memory: true
                      children:
                        - Check: {name: TargetIsHeld, value: "{done}", expected: true}
                        - Conclude: {name: Holding, status: SUCCESS, message: "holding the target (model {a[model]}) after {b} lifts", a: $target, b: "{lifts}"}
                  - Conclude: {name: GaveUp, status: FAILURE, message: "gave up: {a} lifts made, the target not held", a: "{lifts}"}
