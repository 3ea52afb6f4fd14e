<?xml version="1.0"?>
<!--
  hiro.urdf: a Kawada HIRO (HiroNX / NEXTAGE)-like upper body for clutterbt, written by the project.

  Kinematics (joint names, origins, axes, position limits, velocity limits) are taken from the
  published HIRO description:
    start-jsk/rtmros_hironx, hironx_moveit_config/HiroNX.urdf (BSD), cross-checked against
    tork-a/rtmros_nextage, nextage_description/urdf/NextageOpen.urdf (BSD).
  * Offsets: CHEST_JOINT0 at the waist origin; HEAD_JOINT0/1 at z 0.5695; shoulders (ARM_JOINT0/1)
    at (0, +-0.145, 0.370296) with a +-15 deg (0.261799 rad) roll; elbow (JOINT2) at (0, +-0.095, -0.25);
    JOINT3 at (-0.03, 0, 0); JOINT4 at (0, 0, -0.235); JOINT5 at (-0.04, 0, -0.09) (HiroNX.urdf; the
    NEXTAGE has -0.047 there).
  * Axes: yaw z (CHEST0, HEAD0, ARM0, ARM3), pitch y (HEAD1, ARM1, ARM2, ARM4), roll x (ARM5).
  * Position limits are the published ones. One deliberate difference: HiroNX.urdf gives LARM_JOINT3
    the right arm's range [-2.87979, 1.8326]; the left arm is the mirror image of the right, and
    NextageOpen.urdf mirrors it to [-1.8326, 2.87979], which is used here.
  * Velocity limits: 0.5 rad/s on every joint, as in both published URDFs (their MoveIt
    joint_limits.yaml allow 1.0). Acceleration and jerk limits are in limits.yaml beside this file.
  * The hands: HIRO's 4-joint grippers are replaced by the tools of the find-in-bin system: the right
    hand carries a suction nozzle (link suction_nozzle, 80 mm x r 10 mm, frame suction_tip: +z points out
    of the nozzle tip), the left a sweep plate (link sweep_plate, 150 x 100 x 5 mm, frame
    sweep_plate_center: +z along the plate away from the hand, +x the plate normal, y along its 100 mm edge).
    At the wrist (ARM_JOINT5_Link) the hand points along -x.
  * The head carries a Kinect V2-like RGB-D camera on top, pitched 20 deg down on its bracket (link
    head_camera, 249 x 66 x 67 mm, frame at the lens plane: x forward, y left, z up) and its optical
    frame head_camera_optical (z forward, x right, y down).

  Geometry is the project's own: boxes, cylinders and spheres sized like the real links (no meshes),
  the same primitives for visual (with colours) and collision. Masses of the chest, neck and arm links are
  the published ones (NextageOpen.urdf); the waist, head, camera and tools are estimated. Each inertia is that
  of a solid primitive of the link's mass: the link's largest primitive, at its centre. Frame-only
  links (suction_tip, sweep_plate_center, head_camera_optical) have no geometry and a negligible mass.

  The base link WAIST is the waist mount: mount it with a fixed base (pybullet: useFixedBase=True,
  and flags=URDF_USE_IMPLICIT_CYLINDER, without which pybullet turns every cylinder into a convex
  hull). SI units: metres, radians, kilograms, seconds.
-->
<robot name="hiro">
  <material name="white"><color rgba="0.92 0.92 0.90 1"/></material>
  <material name="grey"><color rgba="0.55 0.57 0.60 1"/></material>
  <material name="dark"><color rgba="0.20 0.20 0.22 1"/></material>
  <material name="black"><color rgba="0.05 0.05 0.05 1"/></material>
  <material name="blue"><color rgba="0.15 0.35 0.80 1"/></material>
  <material name="steel"><color rgba="0.75 0.78 0.82 1"/></material>

  <!-- ===== links ===== -->
  <!-- base: the waist mount plate (fixed; the stand below it is the scene's); mass estimated, it never moves -->
  <link name="WAIST">
    <inertial>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.031" ixy="0" ixz="0" iyy="0.031" iyz="0" izz="0.0605"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.11" length="0.03"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.11" length="0.03"/></geometry>
    </collision>
  </link>
  <!-- chest -->
  <link name="CHEST_JOINT0_Link">
    <inertial>
      <origin xyz="-0.02 0 0.265" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.04842" ixy="0" ixz="0" iyy="0.05202" iyz="0" izz="0.0164"/>
    </inertial>
    <visual>
      <origin xyz="-0.02 0 0.265" rpy="0 0 0"/>
      <geometry><box size="0.2 0.16 0.41"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.06"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="-0.02 0 0.265" rpy="0 0 0"/>
      <geometry><box size="0.2 0.16 0.41"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.06"/></geometry>
    </collision>
  </link>
  <!-- neck -->
  <link name="HEAD_JOINT0_Link">
    <inertial>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <mass value="0.317929"/>
      <inertia ixx="0.0002861" ixy="0" ixz="0" iyy="0.0002861" iyz="0" izz="0.0001431"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.09"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.09"/></geometry>
    </collision>
  </link>
  <!-- head; mass estimated -->
  <link name="HEAD_JOINT1_Link">
    <inertial>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00226" ixy="0" ixz="0" iyy="0.001825" iyz="0" izz="0.002125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry><box size="0.13 0.16 0.14"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry><box size="0.13 0.16 0.14"/></geometry>
    </collision>
  </link>
  <!-- Kinect V2 body (0.97 kg) -->
  <link name="head_camera">
    <inertial>
      <origin xyz="-0.033 0 0" rpy="0 0 0"/>
      <mass value="0.97"/>
      <inertia ixx="0.005375" ixy="0" ixz="0" iyy="0.000715" iyz="0" izz="0.005364"/>
    </inertial>
    <visual>
      <origin xyz="-0.033 0 0" rpy="0 0 0"/>
      <geometry><box size="0.066 0.249 0.067"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="-0.033 0 0" rpy="0 0 0"/>
      <geometry><box size="0.066 0.249 0.067"/></geometry>
    </collision>
  </link>
  <!-- frame only -->
  <link name="head_camera_optical">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>
  <link name="RARM_JOINT0_Link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.32626"/>
      <inertia ixx="0.001379" ixy="0" ixz="0" iyy="0.001379" iyz="0" izz="0.001343"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
    </collision>
  </link>
  <!-- upper arm -->
  <link name="RARM_JOINT1_Link">
    <inertial>
      <origin xyz="0 -0.095 -0.13" rpy="0 0 0"/>
      <mass value="1.14898"/>
      <inertia ixx="0.003454" ixy="0" ixz="0" iyy="0.003454" iyz="0" izz="0.0007038"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.05 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.045" length="0.06"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 -0.095 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.18"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 -0.05 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.045" length="0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.095 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.18"/></geometry>
    </collision>
  </link>
  <!-- elbow -->
  <link name="RARM_JOINT2_Link">
    <inertial>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <mass value="0.577518"/>
      <inertia ixx="0.0004668" ixy="0" ixz="0" iyy="0.0004668" iyz="0" izz="0.000462"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="-0.03 0 -0.035" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.05"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.03 0 -0.035" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.05"/></geometry>
    </collision>
  </link>
  <!-- forearm -->
  <link name="RARM_JOINT3_Link">
    <inertial>
      <origin xyz="0 0 -0.135" rpy="0 0 0"/>
      <mass value="0.457418"/>
      <inertia ixx="0.0007843" ixy="0" ixz="0" iyy="0.0007843" iyz="0" izz="0.0002802"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.13"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.13"/></geometry>
    </collision>
  </link>
  <!-- wrist -->
  <link name="RARM_JOINT4_Link">
    <inertial>
      <origin xyz="0 0 -0.0625" rpy="0 0 0"/>
      <mass value="0.418434"/>
      <inertia ixx="0.0003993" ixy="0" ixz="0" iyy="0.0004228" iyz="0" izz="0.0003182"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.035" length="0.065"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.0625" rpy="0 0 0"/>
      <geometry><box size="0.07 0.065 0.085"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.035" length="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.0625" rpy="0 0 0"/>
      <geometry><box size="0.07 0.065 0.085"/></geometry>
    </collision>
  </link>
  <!-- hand (the gripper housing; the tool points along -x) -->
  <link name="RARM_JOINT5_Link">
    <inertial>
      <origin xyz="-0.0375 0 0" rpy="0 0 0"/>
      <mass value="1.05156"/>
      <inertia ixx="0.001025" ixy="0" ixz="0" iyy="0.0006857" iyz="0" izz="0.00108"/>
    </inertial>
    <visual>
      <origin xyz="-0.0375 0 0" rpy="0 0 0"/>
      <geometry><box size="0.065 0.09 0.06"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="-0.0375 0 0" rpy="0 0 0"/>
      <geometry><box size="0.065 0.09 0.06"/></geometry>
    </collision>
  </link>
  <!-- suction nozzle: 80 mm long, radius 10 mm -->
  <link name="suction_nozzle">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="2.792e-05" ixy="0" ixz="0" iyy="2.792e-05" iyz="0" izz="2.5e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.08"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.08"/></geometry>
    </collision>
  </link>
  <!-- frame only -->
  <link name="suction_tip">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>
  <link name="LARM_JOINT0_Link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.32626"/>
      <inertia ixx="0.001379" ixy="0" ixz="0" iyy="0.001379" iyz="0" izz="0.001343"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
    </collision>
  </link>
  <!-- upper arm -->
  <link name="LARM_JOINT1_Link">
    <inertial>
      <origin xyz="0 0.095 -0.13" rpy="0 0 0"/>
      <mass value="1.14898"/>
      <inertia ixx="0.003454" ixy="0" ixz="0" iyy="0.003454" iyz="0" izz="0.0007038"/>
    </inertial>
    <visual>
      <origin xyz="0 0.05 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.045" length="0.06"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0.095 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.18"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0.05 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.045" length="0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.095 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.18"/></geometry>
    </collision>
  </link>
  <!-- elbow -->
  <link name="LARM_JOINT2_Link">
    <inertial>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <mass value="0.577518"/>
      <inertia ixx="0.0004668" ixy="0" ixz="0" iyy="0.0004668" iyz="0" izz="0.000462"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="-0.03 0 -0.035" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.05"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.03 0 -0.035" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.05"/></geometry>
    </collision>
  </link>
  <!-- forearm -->
  <link name="LARM_JOINT3_Link">
    <inertial>
      <origin xyz="0 0 -0.135" rpy="0 0 0"/>
      <mass value="0.457418"/>
      <inertia ixx="0.0007843" ixy="0" ixz="0" iyy="0.0007843" iyz="0" izz="0.0002802"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.13"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.13"/></geometry>
    </collision>
  </link>
  <!-- wrist -->
  <link name="LARM_JOINT4_Link">
    <inertial>
      <origin xyz="0 0 -0.0625" rpy="0 0 0"/>
      <mass value="0.418434"/>
      <inertia ixx="0.0003993" ixy="0" ixz="0" iyy="0.0004228" iyz="0" izz="0.0003182"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.035" length="0.065"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.0625" rpy="0 0 0"/>
      <geometry><box size="0.07 0.065 0.085"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry><cylinder radius="0.035" length="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.0625" rpy="0 0 0"/>
      <geometry><box size="0.07 0.065 0.085"/></geometry>
    </collision>
  </link>
  <!-- hand (the gripper housing; the tool points along -x) -->
  <link name="LARM_JOINT5_Link">
    <inertial>
      <origin xyz="-0.0375 0 0" rpy="0 0 0"/>
      <mass value="1.05156"/>
      <inertia ixx="0.001025" ixy="0" ixz="0" iyy="0.0006857" iyz="0" izz="0.00108"/>
    </inertial>
    <visual>
      <origin xyz="-0.0375 0 0" rpy="0 0 0"/>
      <geometry><box size="0.065 0.09 0.06"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="-0.0375 0 0" rpy="0 0 0"/>
      <geometry><box size="0.065 0.09 0.06"/></geometry>
    </collision>
  </link>
  <!-- sweep plate: 150 x 100 x 5 mm, aluminium -->
  <link name="sweep_plate">
    <inertial>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0005417" ixy="0" ixz="0" iyy="0.0003754" iyz="0" izz="0.0001671"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><box size="0.005 0.1 0.15"/></geometry>
      <material name="steel"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><box size="0.005 0.1 0.15"/></geometry>
    </collision>
  </link>
  <!-- frame only -->
  <link name="sweep_plate_center">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>

  <!-- ===== joints (tree order: waist, head, right arm + nozzle, left arm + plate) ===== -->
  <!-- waist yaw -->
  <joint name="CHEST_JOINT0" type="revolute">
    <parent link="WAIST"/>
    <child link="CHEST_JOINT0_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.84489" upper="2.84489" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- head pan -->
  <joint name="HEAD_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/>
    <child link="HEAD_JOINT0_Link"/>
    <origin xyz="0 0 0.5695" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.22173" upper="1.22173" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- head tilt (positive looks down) -->
  <joint name="HEAD_JOINT1" type="revolute">
    <parent link="HEAD_JOINT0_Link"/>
    <child link="HEAD_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.349066" upper="1.22173" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- Kinect V2-like camera on top of the head, pitched 20 deg down on its bracket; frame at the lens plane, x forward -->
  <joint name="head_camera_joint" type="fixed">
    <parent link="HEAD_JOINT1_Link"/>
    <child link="head_camera"/>
    <origin xyz="0.075 0 0.19" rpy="0 0.349066 0"/>
  </joint>
  <!-- optical frame: z forward, x right, y down -->
  <joint name="head_camera_optical_joint" type="fixed">
    <parent link="head_camera"/>
    <child link="head_camera_optical"/>
    <origin xyz="0 0 0" rpy="-1.5707963268 0 -1.5707963268"/>
  </joint>
  <!-- right shoulder yaw -->
  <joint name="RARM_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/>
    <child link="RARM_JOINT0_Link"/>
    <origin xyz="0 -0.145 0.370296" rpy="0.261799 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.53589" upper="1.53589" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- shoulder pitch -->
  <joint name="RARM_JOINT1" type="revolute">
    <parent link="RARM_JOINT0_Link"/>
    <child link="RARM_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.44346" upper="1.0472" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- elbow pitch -->
  <joint name="RARM_JOINT2" type="revolute">
    <parent link="RARM_JOINT1_Link"/>
    <child link="RARM_JOINT2_Link"/>
    <origin xyz="0 -0.095 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.75762" upper="0" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- forearm yaw -->
  <joint name="RARM_JOINT3" type="revolute">
    <parent link="RARM_JOINT2_Link"/>
    <child link="RARM_JOINT3_Link"/>
    <origin xyz="-0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.87979" upper="1.8326" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- wrist pitch -->
  <joint name="RARM_JOINT4" type="revolute">
    <parent link="RARM_JOINT3_Link"/>
    <child link="RARM_JOINT4_Link"/>
    <origin xyz="0 0 -0.235" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.74533" upper="1.74533" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- wrist roll -->
  <joint name="RARM_JOINT5" type="revolute">
    <parent link="RARM_JOINT4_Link"/>
    <child link="RARM_JOINT5_Link"/>
    <origin xyz="-0.04 0 -0.09" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.84489" upper="2.84489" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- the nozzle leaves the right hand along its -x; the nozzle frame's +z points out of the hand -->
  <joint name="suction_nozzle_joint" type="fixed">
    <parent link="RARM_JOINT5_Link"/>
    <child link="suction_nozzle"/>
    <origin xyz="-0.07 0 0" rpy="0 -1.5707963268 0"/>
  </joint>
  <!-- the nozzle tip; +z points out of the tip -->
  <joint name="suction_tip_joint" type="fixed">
    <parent link="suction_nozzle"/>
    <child link="suction_tip"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
  </joint>
  <!-- left shoulder yaw -->
  <joint name="LARM_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/>
    <child link="LARM_JOINT0_Link"/>
    <origin xyz="0 0.145 0.370296" rpy="-0.261799 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.53589" upper="1.53589" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- shoulder pitch -->
  <joint name="LARM_JOINT1" type="revolute">
    <parent link="LARM_JOINT0_Link"/>
    <child link="LARM_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.44346" upper="1.0472" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- elbow pitch -->
  <joint name="LARM_JOINT2" type="revolute">
    <parent link="LARM_JOINT1_Link"/>
    <child link="LARM_JOINT2_Link"/>
    <origin xyz="0 0.095 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.75762" upper="0" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- forearm yaw -->
  <joint name="LARM_JOINT3" type="revolute">
    <parent link="LARM_JOINT2_Link"/>
    <child link="LARM_JOINT3_Link"/>
    <origin xyz="-0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8326" upper="2.87979" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- wrist pitch -->
  <joint name="LARM_JOINT4" type="revolute">
    <parent link="LARM_JOINT3_Link"/>
    <child link="LARM_JOINT4_Link"/>
    <origin xyz="0 0 -0.235" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.74533" upper="1.74533" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- wrist roll -->
  <joint name="LARM_JOINT5" type="revolute">
    <parent link="LARM_JOINT4_Link"/>
    <child link="LARM_JOINT5_Link"/>
    <origin xyz="-0.04 0 -0.09" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.84489" upper="2.84489" effort="100" velocity="0.5"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <!-- the plate leaves the left hand along its -x (plate +z), its normal (plate +x) along the hand's y -->
  <joint name="sweep_plate_joint" type="fixed">
    <parent link="LARM_JOINT5_Link"/>
    <child link="sweep_plate"/>
    <origin xyz="-0.07 0 0" rpy="-1.5707963268 0 1.5707963268"/>
  </joint>
  <!-- the plate's centre; +z along the plate away from the hand, +x the plate normal -->
  <joint name="sweep_plate_center_joint" type="fixed">
    <parent link="sweep_plate"/>
    <child link="sweep_plate_center"/>
    <origin xyz="0 0 0.075" rpy="0 0 0"/>
  </joint>
</robot>
