# Used by examples/custom_node.py, which registers the Countdown node type before loading it.
# (`clutterbt validate` does not know Countdown: it is not installed through an entry point.)
tree: countdown
description: Counts down under a timeout on the run's clock, then checks what the countdown wrote.
params:
  ticks: {type: int, default: 3, description: "ticks the countdown stays RUNNING"}
  limit: {type: float, default: 1.0, description: "seconds (run's clock) the countdown may take"}
root:
  sequence:
    name: Launch
    memory: true
    children:
      - timeout:
          name: Bounded
          duration: $limit
          child:
            Countdown: {ticks: $ticks, value: liftoff, result: "{launch}"}
      - Check: {name: Launched, value: "{launch}", expected: liftoff}
      - Log: {name: Announce, message: "{launch}"}
