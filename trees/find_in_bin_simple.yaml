# Paper A's "simple" baseline (Sec. IV-C, Table IV): remove objects one by one until the target is held.
#   clutterbt run find_in_bin_simple --backend sim --seed 3 --set "target={model: 4, colour: yellow}"
# One cycle: perceive; lift the target when its probability passes the threshold and the lift can be
# made, else the most liftable object (an un-occluded flat face on top of the pile); verify it; keep
# it when it is the target, else put it aside. No sweeps. At most max_lifts lifts.
tree: find_in_bin_simple
description: One-by-one removal (paper A's simple strategy) until the target is held.
params:
  target: {type: dict, default: {model: 4, colour: yellow}, description: "object model id and optional colour"}
  threshold: {type: float, default: 0.9, description: "least P(target) to lift the target candidate itself"}
  max_lifts: {type: int, default: 20, description: "lift attempts before giving up (paper: 20)"}
  max_cycles: {type: int, default: 25, description: "perceive-act cycles at most"}
blackboard:
  aside_spots: []
  lifts: 0
  done: false
  gave_up: false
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
                - Perceive: {camera: head, scene: "{scene}"}
                - selector:
                    name: LiftOrGiveUp
                    memory: true
                    children:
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
                                        - subtree: {file: lift_and_verify, name: LiftTheTarget, ports: {scene: "{scene}", candidate: "{candidate}", target: $target, done: "{done}", aside_spots: "{aside_spots}"}}
                                  - sequence:
                                      name: RemoveOne
                                      memory: true
                                      children:
                                        - SelectLiftable: {arm: right, scene: "{scene}", candidate: "{liftable}"}
                                        - subtree: {file: lift_and_verify, name: LiftMostLiftable, ports: {scene: "{scene}", candidate: "{liftable}", target: $target, done: "{done}", aside_spots: "{aside_spots}"}}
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
      - selector:
          name: Outcome
          memory: true
          children:
            - Check: {name: Held, value: "{done}", expected: true}
            - Failure: {name: GaveUp, message: "gave up: max_lifts lifts made"}
