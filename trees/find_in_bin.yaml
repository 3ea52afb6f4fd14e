# Paper A's Fig. 4: find the target block in the bin, lifting it when perception is sure enough and
# sweeping otherwise, until it is held (the project's main job: `make demo` runs it).
#   clutterbt run find_in_bin --backend sim --seed 3 --set "target={model: 4, colour: yellow}"
# One cycle: perceive; if the target's probability passes the threshold, lift and verify it
# (lift_and_verify.yaml; a wrong object is put aside); else, or when the lift cannot be made, sweep
# (sweep.yaml). The cycle repeats until the target is held, within max_lifts lifts and max_sweeps
# sweeps (the paper's limits); when neither is left the search ends at once, FAILURE saying so.
# Faults that repeat end the search early, as a careful operator would, instead of spending the
# budget: `max_dry_seals` lifts in a row whose vacuum did not seal ("check the vacuum supply"), or
# `max_bad_frames` captures in a row the camera could not deliver a usable frame for. Every outcome's
# reason is said in the task's words (Conclude).
tree: find_in_bin
description: Perceive; lift and verify the target when P >= threshold, else sweep; repeat until it is held (paper A, Fig. 4).
params:
  target: {type: dict, default: {model: 4, colour: yellow}, description: "object model id and optional colour"}
  threshold: {type: float, default: 0.9, description: "least P(target) to lift (paper: 0.9)"}
  criterion: {type: int, default: 2, description: "sweep criterion: 1 occluded volume, 2 cloud volume (paper: 2)"}
  max_sweeps: {type: int, default: 10, description: "sweeps before giving up (paper: 10)"}
  max_lifts: {type: int, default: 20, description: "lift attempts before giving up (paper: 20)"}
  max_cycles: {type: int, default: 31, description: "perceive-act cycles at most: max_sweeps + max_lifts + 1"}
  max_dry_seals: {type: int, default: 3, description: "lifts in a row without a seal before the search stops (the vacuum supply is suspect)"}
  max_bad_frames: {type: int, default: 3, description: "captures in a row without a usable frame before the search stops (the camera is suspect)"}
  method: {type: str, default: paper, choices: [paper, project], description: "paper: sweep whenever no candidate reaches the threshold; project: lift the likeliest candidate to look at it first"}
  look_threshold: {type: float, default: 0.1, description: "project method: least P(target) of the likeliest candidate to lift it when none reaches the threshold"}
  verify_threshold: {type: float, default: 0.5, description: "least combined P(target) over the held views to keep a candidate lifted at the threshold"}
  look_verify_threshold: {type: float, default: 0.8, description: "project method: the same for a candidate lifted below the threshold, to look at it"}
blackboard:
  aside_spots: []
  sweeps: 0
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
                    name: LiftElseSweep
                    memory: true
                    children:
                      - Check: {name: NoSceneToActOn, value: "{camera_failed}", expected: true}
                      - sequence:
                          name: TryLift
                          memory: true
                          children:
                            # The project's method (docs/benchmarks.md, find-in-bin, "method: project"): when
                            # no candidate reaches the threshold, lift the likeliest one and let verification
                            # look at it rather than sweep. Measured with the paper's method (40 episodes): the
                            # likeliest candidate below the threshold was the target in 46 % of the views, a
                            # sweep made the target found in 5 % of the cycles, and a wrong block lifted is put
                            # aside, out of the target's way. With method paper the second branch fails at once.
                            - selector:
                                name: FoundOrLikeliest
                                memory: true
                                children:
                                  - sequence:
                                      name: Found
                                      memory: true
                                      children:
                                        - TargetFound: {scene: "{scene}", target: $target, threshold: $threshold, candidate: "{candidate}", probability: "{p_target}"}
                                        - Set: {name: VerifyAsFound, value: $verify_threshold, output: "{verify_p_min}"}
                                  # A look lift starts from a weaker prior (the likeliest candidate was the target in
                                  # 46 % of the views, against 86 % at P >= 0.9), so verification asks for more.
                                  - sequence:
                                      name: LookAtLikeliest
                                      memory: true
                                      children:
                                        - Check: {name: ProjectMethod, value: $method, expected: project}
                                        - TargetFound: {name: LikeliestFound, scene: "{scene}", target: $target, threshold: $look_threshold, candidate: "{candidate}", probability: "{p_target}"}
                                        - Set: {name: VerifyAsLook, value: $look_verify_threshold, output: "{verify_p_min}"}
                            - Check: {name: LiftsLeft, value: "{lifts}", op: "<", expected: $max_lifts}
                            - Increment: {name: CountLift, value: "{lifts}", result: "{lifts}"}
                            - subtree: {file: lift_and_verify, name: LiftAndVerify, ports: {scene: "{scene}", candidate: "{candidate}", target: $target, done: "{done}", aside_spots: "{aside_spots}", dry_seals: "{dry_seals}", verify_threshold: "{verify_p_min}"}}
                      # The vacuum did not seal on max_dry_seals lifts in a row: stop the search (the outcome says why).
                      - Check: {name: SuctionSuspect, value: "{dry_seals}", op: ">=", expected: $max_dry_seals}
                      - sequence:
                          name: TrySweep
                          memory: true
                          children:
                            - Check: {name: SweepsLeft, value: "{sweeps}", op: "<", expected: $max_sweeps}
                            - Increment: {name: CountSweep, value: "{sweeps}", result: "{sweeps}"}
                            - subtree: {file: sweep, name: SweepOnce, ports: {scene: "{scene}", criterion: $criterion}}
                      # No sweep left, and no lift either (or no target to lift): perceiving again would
                      # see the same bin, so the cycle ends the search. A sweep that could not be planned
                      # while sweeps are left fails the cycle instead, and the search perceives again.
                      - sequence:
                          name: NothingLeft
                          memory: true
                          children:
                            - Check: {name: NoSweepsLeft, value: "{sweeps}", op: ">=", expected: $max_sweeps}
                            - Set: {name: GiveUp, value: true, output: "{gave_up}"}
                - selector:
                    name: CycleEnd
                    memory: true
                    children:
                      - Check: {name: TargetHeld, value: "{done}", expected: true}
                      - Check: {name: OutOfActions, value: "{gave_up}", expected: true}
                      - Check: {name: StopForSuction, value: "{dry_seals}", op: ">=", expected: $max_dry_seals}
                      - Check: {name: StopForCamera, value: "{camera_failed}", expected: true}
      # The outcome, in the task's words: a fault that stopped the search, else held, else out of budget.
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
                        - Conclude: {name: Holding, status: SUCCESS, message: "holding the target (model {a[model]}) after {b} lifts and {c} sweeps", a: $target, b: "{lifts}", c: "{sweeps}"}
                  - Conclude: {name: GaveUp, status: FAILURE, message: "gave up: {a} lifts and {b} sweeps used, the target not held", a: "{lifts}", b: "{sweeps}"}
