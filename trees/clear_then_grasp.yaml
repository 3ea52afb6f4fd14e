# Paper B: clear the obstacles in the way of the target's grasp, then grasp it (the MICO2 table world).
#   clutterbt run clear_then_grasp --backend sim --seed 3 --set target=apple
# One cycle: perceive the table (SSD detection, Euclidean clusters, the target's cluster); find the
# obstacles that interfere with the target's grasp; when none does, the table is clear; else move
# the first of them to the minimum of its potential field (relocate_one.yaml) and perceive again.
# At most max_relocations moves; then grasp and lift the target (grasp_target.yaml), at most
# max_grasps times, perceiving again before each attempt after the first. With
# relocate: false nothing is moved (the no_relocation baseline): the grasp is tried as things are.
# Fingers that close on nothing max_empty_grasps times in
# a row (relocations and grasps alike) end the run early, saying so; every outcome's reason is said
# in the task's words (Conclude).
tree: clear_then_grasp
description: Detect the target; move each obstacle in the way of its grasp to its potential field's minimum, perceiving again after each move; grasp and lift the target (paper B).
params:
  target: {type: str, default: apple, description: "the class to grasp: apple, banana, cup or bottle (the detector's classes: checked at load)"}
  placement: {choices: [apf, random, nearest], default: apf, description: "where a moved obstacle goes: apf (the paper's potential field), random or nearest"}
  interference: {choices: [planning, paper], default: planning, description: "which obstacles are in the way: planning (the planning-scene check) or paper (close and higher)"}
  relocate: {type: bool, default: true, description: "false: grasp without moving anything (the no_relocation baseline)"}
  max_relocations: {type: int, default: 6, description: "relocation attempts at most (a failed one counts)"}
  max_cycles: {type: int, default: 10, description: "perceive-decide cycles at most (a failed move is retried from a new perception)"}
  max_grasps: {type: int, default: 2, description: "attempts at the final grasp; after a failed one (no plan, closed on nothing, slipped) the table is perceived again"}
  min_score: {type: float, default: 0.1, description: "least detection score kept (low: each label is vetted by the cluster's height)"}
  size_check: {type: bool, default: true, description: "a detection labels only a cluster as tall as its class stands (false: the detector's word alone)"}
  max_empty_grasps: {type: int, default: 2, description: "closes in a row on nothing before the run stops (the fingers or the perception are suspect)"}
blackboard:
  relocations: 0
  grasps: 0
  clear: false
  stuck: false
  gave_up: false
  empty_grasps: 0
  why: "gave up: the search for a clear grasp ended without one"
run:
  backend_options: {world: table}
  tick_period: 0.05
  max_duration: 900
root:
  sequence:
    name: ClearThenGrasp
    memory: true
    children:
      - retry:
          name: UntilClear
          attempts: $max_cycles
          child:
            sequence:
              name: Cycle
              memory: true
              children:
                - timeout:
                    name: PerceiveInTime
                    duration: 30.0
                    child:
                      PerceiveTable: {camera: overhead, target: $target, min_score: $min_score, size_check: $size_check, estimate: "{estimate}"}
                # A grasp that no movable set of obstacles frees will not be freed by perceiving again:
                # the search stops there (FindInterfering's message says which obstacles cannot be picked up).
                - selector:
                    name: WayOrStuck
                    memory: true
                    children:
                      - FindInterfering: {arm: arm, estimate: "{estimate}", rule: $interference, interfering: "{interfering}", first: "{obstacle}", reasons: "{reasons}"}
                      - sequence:
                          name: Stuck
                          memory: true
                          children:
                            - Set: {name: CannotClear, value: true, output: "{stuck}"}
                            - Set: {name: StopTrying, value: true, output: "{gave_up}"}
                            - Set: {name: SayBlocked, value: "gave up: the target's grasp is blocked by obstacles that cannot be picked up (FindInterfering names them)", output: "{why}"}
                - selector:
                    name: ClearOrMove
                    memory: true
                    children:
                      - Check: {name: IsStuck, value: "{stuck}", expected: true}
                      - sequence:
                          name: FingersSuspect
                          memory: true
                          children:
                            - Check: {name: EmptyGrasps, value: "{empty_grasps}", op: ">=", expected: $max_empty_grasps}
                            - Set: {name: StopForFingers, value: true, output: "{gave_up}"}
                      - sequence:
                          name: Clear
                          memory: true
                          children:
                            - Check: {name: NothingInTheWay, value: "{obstacle}", op: "==", expected: -1}
                            - Set: {name: TableClear, value: true, output: "{clear}"}
                      - sequence:
                          name: GraspAsItIs
                          memory: true
                          children:
                            - Check: {name: NotRelocating, value: $relocate, expected: false}
                            - Set: {name: ClearEnough, value: true, output: "{clear}"}
                      - sequence:
                          name: MoveOne
                          memory: true
                          children:
                            - Check: {name: RelocationsLeft, value: "{relocations}", op: "<", expected: $max_relocations}
                            - Increment: {name: CountRelocation, value: "{relocations}", result: "{relocations}"}
                            - subtree: {file: relocate_one, name: RelocateOne, ports: {estimate: "{estimate}", obstacle: "{obstacle}", placement: $placement, empty_grasps: "{empty_grasps}"}}
                      - sequence:
                          name: OutOfRelocations
                          memory: true
                          children:
                            - Check: {name: NoRelocationsLeft, value: "{relocations}", op: ">=", expected: $max_relocations}
                            - Set: {name: GiveUp, value: true, output: "{gave_up}"}
                            - Set: {name: SayLimits, value: "gave up: max_relocations relocation attempts made and the target's grasp is still blocked", output: "{why}"}
                - selector:
                    name: CycleEnd
                    memory: true
                    children:
                      - Check: {name: IsClear, value: "{clear}", expected: true}
                      - Check: {name: GaveUp, value: "{gave_up}", expected: true}
      # The outcome, in the task's words: fingers that close on nothing, a table never cleared, a grasp
      # that failed every attempt, or the target held.
      - selector:
          name: NotForFingers
          memory: true
          children:
            - Check: {name: FingersWorked, value: "{empty_grasps}", op: "<", expected: $max_empty_grasps}
            - Conclude: {name: ClosedOnNothing, status: FAILURE, message: "the gripper closed on nothing on {a} grasps in a row: check the fingers and the target's position", a: "{empty_grasps}"}
      - selector:
          name: EnsureClear
          memory: true
          children:
            - Check: {name: Cleared, value: "{clear}", expected: true}
            - Conclude: {name: NotCleared, status: FAILURE, message: "{why}"}
      - selector:
          name: GraspOrSay
          memory: true
          children:
            - retry:
                name: GraspAttempts
                attempts: $max_grasps
                child:
                  sequence:
                    name: Attempt
                    memory: true
                    children:
                      - Check: {name: FingersTrusted, value: "{empty_grasps}", op: "<", expected: $max_empty_grasps}
                      # A grasp that slipped or closed on nothing may have moved the target: each
                      # attempt after the first plans from a new perception (the first uses the cycle's).
                      - selector:
                          name: FreshView
                          memory: true
                          children:
                            - Check: {name: FirstAttempt, value: "{grasps}", op: "==", expected: 0}
                            - PerceiveTable: {name: PerceiveAgain, camera: overhead, target: $target, min_score: $min_score, size_check: $size_check, estimate: "{estimate}"}
                      - Increment: {name: CountGrasp, value: "{grasps}", result: "{grasps}"}
                      - subtree: {file: grasp_target, name: GraspTarget, ports: {estimate: "{estimate}", empty_grasps: "{empty_grasps}"}}
            - sequence:
                name: Explain
                memory: true
                children:
                  - selector:
                      name: NotForFingersAtTheGrasp
                      memory: true
                      children:
                        - Check: {name: FingersStillWorked, value: "{empty_grasps}", op: "<", expected: $max_empty_grasps}
                        - Conclude: {name: ClosedOnNothingAtTheGrasp, status: FAILURE, message: "the gripper closed on nothing on {a} grasps in a row: check the fingers and the target's position", a: "{empty_grasps}"}
                  - Conclude: {name: GraspFailed, status: FAILURE, message: "could not hold the {a}: {b} grasp attempts failed (see the first failure in the log)", a: $target, b: $max_grasps}
      - Conclude: {name: Holding, status: SUCCESS, message: "holding the {a} after {b} relocations", a: $target, b: "{relocations}"}
