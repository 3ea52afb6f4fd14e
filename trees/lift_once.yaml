# Issue 5's handling skills in one pass (paper A, Sec. IV-A), for a person to watch and for the tests:
#   clutterbt run lift_once --backend sim --seed 1 --set target="{model: 1}" --set threshold=0.5
# Perceive, take the most probable target candidate, lift it by suction, check the seal, show it
# to the camera from two wrist angles, and put it aside on the table if it is not the target.
tree: lift_once
description: >
  Perceive; lift the most probable target candidate by suction (normal-aligned, fixed yaw set);
  check the pressure; verify two surfaces in front of the camera; put it aside when not the target.
params:
  target: {type: dict, default: {model: 1}, description: "object model id and optional colour"}
  threshold: {type: float, default: 0.5, description: "least P(target) to try the lift"}
blackboard:
  aside_spots: []
run:
  tick_period: 0.05
  max_duration: 120
root:
  sequence:
    name: LiftOnce
    memory: true
    children:
      - Perceive: {camera: head, scene: "{scene}"}
      - TargetFound: {scene: "{scene}", target: $target, threshold: $threshold, candidate: "{candidate}", probability: "{p}"}
      - PlanSuction: {arm: right, scene: "{scene}", candidate: "{candidate}", approach: "{approach}", descend: "{descend}", lift: "{lift}", clear: "{clear}"}
      - ExecuteTrajectory: {name: Approach, arm: right, trajectory: "{approach}"}
      - ExecuteTrajectory: {name: Descend, arm: right, trajectory: "{descend}"}
      - SetSuction: {name: SuctionOn, vacuum: true}
      - ExecuteTrajectory: {name: Lift, arm: right, trajectory: "{lift}"}
      - CheckSeal: {pressure_kpa: "{pressure}"}
      - ExecuteTrajectory: {name: RiseClear, arm: right, trajectory: "{clear}"}
      - selector:
          name: KeepOrPutAside
          memory: true
          children:
            - VerifyHeld: {arm: right, camera: head, look_at: [0.70, -0.05, 0.05], target: $target, candidate: "{candidate}", probability: "{verified_p}"}
            - sequence:
                name: PutAside
                memory: true
                children:
                  - PlanPlaceAside: {arm: right, used_spots: "{aside_spots}", used_spots_out: "{aside_spots}", scene: "{scene}", candidate: "{candidate}", transfer: "{transfer}", retreat: "{retreat}"}
                  - ExecuteTrajectory: {name: Transfer, arm: right, trajectory: "{transfer}"}
                  - SetSuction: {name: Release, vacuum: false}
                  - Wait: {duration: 0.5}
                  - ExecuteTrajectory: {name: Retreat, arm: right, trajectory: "{retreat}"}
                  - PlanHome: {arm: right, trajectory: "{home}"}
                  - ExecuteTrajectory: {name: GoHome, arm: right, trajectory: "{home}"}
