# Velocity, acceleration and jerk limits of every actuated joint of the two shipped robots.
#
# A URDF carries position and velocity limits only; trajectory timing (Ruckig) also needs
# acceleration and jerk. Units: revolute joints rad/s, rad/s^2, rad/s^3; prismatic joints (the MICO2
# fingers) m/s, m/s^2, m/s^3. `velocity` must equal the URDF's <limit velocity> (the loader in
# robot_model.py checks it); positions come from the URDF.
#
# The values are conservative ones for the real robots: a trajectory timed with them is one the
# hardware can follow with margin, and the simulation uses the same numbers.

hiro:
  # Velocity: 0.5 rad/s on every joint, the value of the published HIRO / NEXTAGE descriptions
  # (start-jsk/rtmros_hironx hironx_moveit_config/models/HiroNX.urdf, tork-a/rtmros_nextage
  # nextage_description/urdf/NextageOpen.urdf; their MoveIt joint_limits.yaml allow 1.0). Kawada
  # publishes no per-joint speeds; 0.5 rad/s is well inside what the harmonic-drive joints do.
  # Acceleration: 1.0 rad/s^2 (full speed in 0.5 s), the max_acceleration that start-jsk/rtmros_hironx's
  # hironx_moveit_config/config/joint_limits.yaml gives every joint (tork-a/rtmros_nextage's
  # nextage_moveit_config lists 1.5); it keeps the arm smooth and a 1 rad move under 3 s.
  # Jerk: 5.0 rad/s^3 (full acceleration in 0.2 s), as hrpsys' interpolator ramps.
  CHEST_JOINT0: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}
  HEAD_JOINT0: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}
  HEAD_JOINT1: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}
  RARM_JOINT0: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}
  RARM_JOINT1: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}
  RARM_JOINT2: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}
  RARM_JOINT3: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}
  RARM_JOINT4: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}
  RARM_JOINT5: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}
  LARM_JOINT0: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}
  LARM_JOINT1: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}
  LARM_JOINT2: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}
  LARM_JOINT3: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}
  LARM_JOINT4: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}
  LARM_JOINT5: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}

mico2:
  # Velocity: Kinova's figures for the m1n6s200 in Kinovarobotics/kinova-ros,
  # kinova_description/urdf/m1n6s200.xacro (joint_N_velocity_limit): 36 deg/s (0.628319 rad/s) for
  # joints 1-3, 48 deg/s (0.837758 rad/s) for joints 4-6. (kinova_driver's default speed limits are
  # 10 / 20 deg/s, its README's jointSpeedLimitParameter1/2; the m1n6s300 MoveIt config uses 0.35 rad/s.)
  # Acceleration: full speed in ~0.5 s: 1.2 rad/s^2 (joints 1-3), 1.6 rad/s^2 (joints 4-6), well
  # below what the KA-58 actuators do unloaded, so a 0.5 kg payload at full reach stays inside the
  # arm's torque. Jerk: full acceleration in ~0.2 s: 6 and 8 rad/s^3.
  mico_joint_1: {velocity: 0.628319, acceleration: 1.2, jerk: 6.0}
  mico_joint_2: {velocity: 0.628319, acceleration: 1.2, jerk: 6.0}
  mico_joint_3: {velocity: 0.628319, acceleration: 1.2, jerk: 6.0}
  mico_joint_4: {velocity: 0.837758, acceleration: 1.6, jerk: 8.0}
  mico_joint_5: {velocity: 0.837758, acceleration: 1.6, jerk: 8.0}
  mico_joint_6: {velocity: 0.837758, acceleration: 1.6, jerk: 8.0}
  # Fingers (prismatic, per finger, m): the KG-2 closes its full 85 mm in about 1 s, 42.5 mm per
  # finger: 0.04 m/s; 0.2 m/s^2 (full speed in 0.2 s); 2.0 m/s^3.
  mico_joint_finger_1: {velocity: 0.04, acceleration: 0.2, jerk: 2.0}
  mico_joint_finger_2: {velocity: 0.04, acceleration: 0.2, jerk: 2.0}
