# Paper A, Sec. IV-B, as a subtree: one sideways sweep by criterion 1 or 2 with the left arm's plate,
# then the plate back home (out of the camera's view). FAILURE when nothing can be swept or planned
# (the arm is brought home first). The sweep runs within `max_sweep_s` seconds: a motion that never
# ends is halted (its action cancelled) and the plate brought home.
tree: sweep
description: Choose a sweep by criterion 1 or 2, sweep, bring the plate home.
params:
  max_sweep_s: {type: float, default: 120.0, description: "seconds one sweep may take before it is halted (a motion that never ends)"}
ports:
  scene: {direction: in, description: "the perceived scene"}
  criterion: {direction: in, type: int, default: 2, description: "1: occluded volume made visible; 2: cloud volume swept"}
root:
  selector:
    name: SweepOrRecover
    memory: true
    children:
      - timeout:
          name: SweepInTime
          duration: $max_sweep_s
          child:
            sequence:
              name: Sweep
              memory: true
              children:
                - PlanSweep: {arm: left, scene: "{scene}", criterion: "{criterion}", approach: "{approach}", enter: "{enter}", sweep: "{sweep}", retreat: "{retreat}"}
                - ExecuteTrajectory: {name: Approach, arm: left, trajectory: "{approach}"}
                - ExecuteTrajectory: {name: Enter, arm: left, trajectory: "{enter}"}
                - ExecuteTrajectory: {name: Push, arm: left, trajectory: "{sweep}"}
                - ExecuteTrajectory: {name: Retreat, arm: left, trajectory: "{retreat}"}
                - PlanHome: {name: PlanLeftHome, arm: left, trajectory: "{home}"}
                - ExecuteTrajectory: {name: LeftHome, arm: left, trajectory: "{home}"}
      - sequence:
          name: Recover
          memory: true
          children:
            - PlanHome: {name: PlanRecoverHome, arm: left, trajectory: "{recover}"}
            - timeout:
                name: RecoverInTime
                duration: 60.0
                child:
                  ExecuteTrajectory: {name: RecoverHome, arm: left, trajectory: "{recover}"}
            - Failure: {message: "sweep failed: see the first failure above"}
