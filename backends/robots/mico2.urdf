<?xml version="1.0"?>
<!--
  mico2.urdf: a Kinova MICO2 6-DOF arm (m1n6s200: MICO, 6 DOF, non-spherical 60-degree wrist,
  2-finger gripper) for clutterbt, written by the project.

  Kinematics: Kinova's published DH parameters of the MICO2 6-DOF (D1 = 0.2755, D2 = 0.2900,
  D3 = 0.1233, D4 = D5 = 0.0741, D6 = 0.1600, e2 = 0.0070 m, wrist angle 60 deg), with the joint
  origins, axes and position limits of Kinovarobotics/kinova-ros,
  kinova_description/urdf/m1n6s200.xacro (BSD), which realise them:
    joint_1 (0, 0, 0.15675)       rpy (0, pi, 0)       z       continuous
    joint_2 (0, 0.0016, -0.11875) rpy (-pi/2, 0, pi)   z       [50, 310] deg
    joint_3 (0, -0.290, 0)        rpy (0, pi, 0)       z       [35, 325] deg
    joint_4 (0, 0.1231, -0.0086)  rpy (-pi/2, 0, pi)   z       continuous
    joint_5 (0, -0.03703, -0.06414) rpy (pi/3, 0, pi)  z       continuous
    joint_6 (0, -0.03703, -0.06414) rpy (pi/3, 0, pi)  z       continuous
    end effector (0, 0, -0.16) from link 6, rpy (pi, 0, pi/2)
  (D1 = 0.15675 + 0.11875; e2 = 0.0086 - 0.0016; D4 sin 30 = 0.03703, D4 cos 30 = 0.06414;
  kinova-ros uses 0.1231 m for D3, 0.2 mm shorter than the DH table's 0.1233: its value is kept.)
  The continuous joints 1, 4, 5, 6 are written as revolute with limits +-2 pi (the range
  kinova-ros declares for them), so that planners get finite bounds: a driver for the real arm
  unwraps the angle.

  Velocity limits: Kinova's figures in the same m1n6s200.xacro (joint_N_velocity_limit): 36 deg/s
  (0.628319 rad/s) for joints 1-3 and 48 deg/s (0.837758 rad/s) for joints 4-6. (The kinova-ros
  driver's default speed limits are 10 / 20 deg/s; the m1n6s300 MoveIt config uses 0.35 rad/s.)
  Acceleration and jerk limits are in limits.yaml beside this file.

  Gripper: the real KG-2 has two underactuated revolute fingers; here each finger is one prismatic
  joint so that the opening is exact: mico_joint_finger_1 moves its pad along +y of mico_link_6,
  mico_joint_finger_2 along -y, each over [0, 0.0425] m; position 0 puts the pad on the grasp plane,
  so the opening between the pads is the sum of the two positions: 0 (closed) to 0.085 m (open).
  (The real driver reports finger turns, 0 = open; a driver maps one to the other.)
  The frame mico_end_effector is the grasp centre between the pads, at D6 = 0.16 m from the wrist
  (kinova-ros's end effector): +z along the approach direction, +x towards finger 1 (the opening
  direction).

  Geometry is the project's own: cylinders and boxes sized like the real links (no meshes), the
  same primitives for visual (with colours) and collision. Masses are kinova-ros's
  (kinova_inertial.xacro) where it gives one, else estimated; each inertia is that of a solid
  primitive of the link's mass: the link's largest primitive, at its centre. The frame-only link
  mico_end_effector has no geometry and a negligible mass.

  The base link mico_link_base is the bottom of the base, z up, standing on the table: mount it with
  a fixed base (pybullet: useFixedBase=True, and flags=URDF_USE_IMPLICIT_CYLINDER, without which
  pybullet turns every cylinder into a convex hull), and leave the pair (base, table) out of collision
  checks. SI units: metres, radians, kilograms, seconds.
-->
<robot name="mico2">
  <material name="carbon"><color rgba="0.18 0.18 0.20 1"/></material>
  <material name="ring"><color rgba="0.79 0.82 0.93 1"/></material>
  <material name="finger"><color rgba="0.35 0.35 0.38 1"/></material>

  <!-- ===== links ===== -->
  <!-- base -->
  <link name="mico_link_base">
    <inertial>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <mass value="0.46784"/>
      <inertia ixx="0.0009705" ixy="0" ixz="0" iyy="0.0009705" iyz="0" izz="0.0004126"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.042" length="0.14"/></geometry>
      <material name="carbon"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.042" length="0.14"/></geometry>
    </collision>
  </link>
  <!-- shoulder (its z points down) -->
  <link name="mico_link_1">
    <inertial>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <mass value="0.7477"/>
      <inertia ixx="0.0008344" ixy="0" ixz="0" iyy="0.0008344" iyz="0" izz="0.0006595"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.042" length="0.09"/></geometry>
      <material name="ring"/>
    </visual>
    <visual>
      <origin xyz="0 0.0016 -0.11875" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.042" length="0.085"/></geometry>
      <material name="ring"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.042" length="0.09"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.0016 -0.11875" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.042" length="0.085"/></geometry>
    </collision>
  </link>
  <!-- upper arm (D2 = 0.29 along -y) -->
  <link name="mico_link_2">
    <inertial>
      <origin xyz="0 -0.145 0" rpy="1.5707963268 0 0"/>
      <mass value="0.441232"/>
      <inertia ixx="0.001757" ixy="0" ixz="0" iyy="0.001757" iyz="0" izz="0.0002703"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.145 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.035" length="0.21"/></geometry>
      <material name="carbon"/>
    </visual>
    <visual>
      <origin xyz="0 -0.29 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.037" length="0.075"/></geometry>
      <material name="carbon"/>
    </visual>
    <collision>
      <origin xyz="0 -0.145 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.035" length="0.21"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.29 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.037" length="0.075"/></geometry>
    </collision>
  </link>
  <!-- forearm (D3 along +y); mass estimated -->
  <link name="mico_link_3">
    <inertial>
      <origin xyz="0 0.0775 -0.0086" rpy="1.5707963268 0 0"/>
      <mass value="0.45"/>
      <inertia ixx="0.0003122" ixy="0" ixz="0" iyy="0.0003122" iyz="0" izz="0.0002025"/>
    </inertial>
    <visual>
      <origin xyz="0 0.0775 -0.0086" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.03" length="0.075"/></geometry>
      <material name="carbon"/>
    </visual>
    <collision>
      <origin xyz="0 0.0775 -0.0086" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.03" length="0.075"/></geometry>
    </collision>
  </link>
  <!-- wrist 1 (D4 along the 60-degree wrist) -->
  <link name="mico_link_4">
    <inertial>
      <origin xyz="0 -0.0185 -0.0321" rpy="2.617994 0 0"/>
      <mass value="0.1785"/>
      <inertia ixx="9.371e-05" ixy="0" ixz="0" iyy="9.371e-05" iyz="0" izz="8.032e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.0185 -0.0321" rpy="2.617994 0 0"/>
      <geometry><cylinder radius="0.03" length="0.06"/></geometry>
      <material name="ring"/>
    </visual>
    <collision>
      <origin xyz="0 -0.0185 -0.0321" rpy="2.617994 0 0"/>
      <geometry><cylinder radius="0.03" length="0.06"/></geometry>
    </collision>
  </link>
  <!-- wrist 2 (D5) -->
  <link name="mico_link_5">
    <inertial>
      <origin xyz="0 -0.0185 -0.0321" rpy="2.617994 0 0"/>
      <mass value="0.1785"/>
      <inertia ixx="9.371e-05" ixy="0" ixz="0" iyy="9.371e-05" iyz="0" izz="8.032e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.0185 -0.0321" rpy="2.617994 0 0"/>
      <geometry><cylinder radius="0.03" length="0.06"/></geometry>
      <material name="ring"/>
    </visual>
    <collision>
      <origin xyz="0 -0.0185 -0.0321" rpy="2.617994 0 0"/>
      <geometry><cylinder radius="0.03" length="0.06"/></geometry>
    </collision>
  </link>
  <!-- hand: the approach direction is -z; the fingers open along y -->
  <link name="mico_link_6">
    <inertial>
      <origin xyz="0 0 -0.0525" rpy="0 0 0"/>
      <mass value="0.36329"/>
      <inertia ixx="0.000364" ixy="0" ixz="0" iyy="0.000364" iyz="0" izz="0.0002906"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0525" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.085"/></geometry>
      <material name="carbon"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.105" rpy="0 0 0"/>
      <geometry><box size="0.05 0.09 0.02"/></geometry>
      <material name="carbon"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0525" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.085"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.105" rpy="0 0 0"/>
      <geometry><box size="0.05 0.09 0.02"/></geometry>
    </collision>
  </link>
  <!-- finger 1: its frame is on the pad (the inner face) -->
  <link name="mico_link_finger_1">
    <inertial>
      <origin xyz="0 0.005 -0.04" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="1.083e-05" ixy="0" ixz="0" iyy="1.147e-05" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0.005 -0.04" rpy="0 0 0"/>
      <geometry><box size="0.022 0.01 0.08"/></geometry>
      <material name="finger"/>
    </visual>
    <collision>
      <origin xyz="0 0.005 -0.04" rpy="0 0 0"/>
      <geometry><box size="0.022 0.01 0.08"/></geometry>
    </collision>
  </link>
  <!-- finger 2: its frame is on the pad (the inner face) -->
  <link name="mico_link_finger_2">
    <inertial>
      <origin xyz="0 -0.005 -0.04" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="1.083e-05" ixy="0" ixz="0" iyy="1.147e-05" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.005 -0.04" rpy="0 0 0"/>
      <geometry><box size="0.022 0.01 0.08"/></geometry>
      <material name="finger"/>
    </visual>
    <collision>
      <origin xyz="0 -0.005 -0.04" rpy="0 0 0"/>
      <geometry><box size="0.022 0.01 0.08"/></geometry>
    </collision>
  </link>
  <!-- frame only -->
  <link name="mico_end_effector">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>

  <!-- ===== joints (tree order) ===== -->
  <!-- base yaw (continuous on the real arm) -->
  <joint name="mico_joint_1" type="revolute">
    <parent link="mico_link_base"/>
    <child link="mico_link_1"/>
    <origin xyz="0 0 0.15675" rpy="0 3.1415926536 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2831853072" upper="6.2831853072" effort="40" velocity="0.628319"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- shoulder pitch [50, 310] deg -->
  <joint name="mico_joint_2" type="revolute">
    <parent link="mico_link_1"/>
    <child link="mico_link_2"/>
    <origin xyz="0 0.0016 -0.11875" rpy="-1.5707963268 0 3.1415926536"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.872664626" upper="5.4105206812" effort="40" velocity="0.628319"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- elbow [35, 325] deg -->
  <joint name="mico_joint_3" type="revolute">
    <parent link="mico_link_2"/>
    <child link="mico_link_3"/>
    <origin xyz="0 -0.29 0" rpy="0 3.1415926536 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.6108652382" upper="5.672320069" effort="40" velocity="0.628319"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- wrist 1 (continuous on the real arm) -->
  <joint name="mico_joint_4" type="revolute">
    <parent link="mico_link_3"/>
    <child link="mico_link_4"/>
    <origin xyz="0 0.1231 -0.0086" rpy="-1.5707963268 0 3.1415926536"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2831853072" upper="6.2831853072" effort="20" velocity="0.837758"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- wrist 2 (continuous on the real arm) -->
  <joint name="mico_joint_5" type="revolute">
    <parent link="mico_link_4"/>
    <child link="mico_link_5"/>
    <origin xyz="0 -0.03703 -0.06414" rpy="1.0471975512 0 3.1415926536"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2831853072" upper="6.2831853072" effort="20" velocity="0.837758"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- hand roll (continuous on the real arm) -->
  <joint name="mico_joint_6" type="revolute">
    <parent link="mico_link_5"/>
    <child link="mico_link_6"/>
    <origin xyz="0 -0.03703 -0.06414" rpy="1.0471975512 0 3.1415926536"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2831853072" upper="6.2831853072" effort="20" velocity="0.837758"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- finger 1: its pad moves along +y; 0 = on the grasp plane, 0.0425 = fully open -->
  <joint name="mico_joint_finger_1" type="prismatic">
    <parent link="mico_link_6"/>
    <child link="mico_link_finger_1"/>
    <origin xyz="0 0 -0.115" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.0425" effort="20" velocity="0.04"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- finger 2: its pad moves along -y; 0 = on the grasp plane, 0.0425 = fully open -->
  <joint name="mico_joint_finger_2" type="prismatic">
    <parent link="mico_link_6"/>
    <child link="mico_link_finger_2"/>
    <origin xyz="0 0 -0.115" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.0425" effort="20" velocity="0.04"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- grasp centre: +z the approach, +x towards finger 1 -->
  <joint name="mico_joint_end_effector" type="fixed">
    <parent link="mico_link_6"/>
    <child link="mico_end_effector"/>
    <origin xyz="0 0 -0.16" rpy="3.1415926536 0 1.5707963268"/>
  </joint>
</robot>
