# A small tour of the tree format, runnable without a robot:
#   clutterbt run demo            (wall clock, about 2 s)
#   clutterbt run demo --clock virtual --set attempts=1   (fails fast: the flaky step needs 3)
tree: demo
description: >
  Greets, retries a flaky step until it works, waits under a timeout while a guarded
  step keeps checking a condition, then counts to three.
params:
  attempts: {type: int, default: 3, description: "tries the flaky step gets (it needs 3)"}
  pause: {type: float, default: 0.5, description: "seconds to wait (on the run's clock)"}
  greeting: {type: str, default: "hello from clutterbt"}
blackboard:
  count: 0
  ready: true
run:
  tick_period: 0.05
  max_duration: 30
root:
  sequence:
    name: Demo
    memory: true
    children:
      - Log: {name: Greet, message: $greeting}
      - retry:
          name: UntilItWorks
          attempts: $attempts
          child:
            Scripted: {name: FlakyStep, statuses: [RUNNING, FAILURE, RUNNING, FAILURE, SUCCESS]}
      - timeout:
          name: Bounded
          duration: 5.0
          child:
            guard:
              name: WhileReady
              condition:
                Check: {name: IsReady, value: "{ready}", expected: true}
              child:
                Wait: {name: Pause, duration: $pause}
      - repeat:
          name: CountToThree
          count: 3
          child:
            Increment: {value: "{count}", result: "{count}"}
      - Check: {name: CountedThree, value: "{count}", expected: 3}
      - Log: {name: Done, message: "demo finished"}
