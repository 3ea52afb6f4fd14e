# One sideways sweep of paper A (Sec. IV-B), then the sweep arm back home (out of the camera's view):
#   clutterbt run sweep_once --backend sim --seed 1 --set criterion=1
tree: sweep_once
description: Perceive, choose a sweep by criterion 1 or 2, sweep with the left arm's plate, go home, perceive again.
params:
  criterion: {type: int, default: 2, description: "1: occluded volume made visible; 2: cloud volume swept"}
run:
  tick_period: 0.05
  max_duration: 120
root:
  sequence:
    name: SweepOnce
    memory: true
    children:
      - Perceive: {camera: head, scene: "{scene}"}
      - PlanSweep: {arm: left, scene: "{scene}", criterion: $criterion, approach: "{approach}", enter: "{enter}", sweep: "{sweep}", retreat: "{retreat}"}
      - ExecuteTrajectory: {name: Approach, arm: left, trajectory: "{approach}"}
      - ExecuteTrajectory: {name: Enter, arm: left, trajectory: "{enter}"}
      - ExecuteTrajectory: {name: Sweep, arm: left, trajectory: "{sweep}"}
      - ExecuteTrajectory: {name: Retreat, arm: left, trajectory: "{retreat}"}
      - PlanHome: {arm: left, trajectory: "{home}"}
      - ExecuteTrajectory: {name: GoHome, arm: left, trajectory: "{home}"}
      - Perceive: {name: PerceiveAgain, camera: head, scene: "{after}"}
