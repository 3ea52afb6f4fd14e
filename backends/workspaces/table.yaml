# Paper B's table world: the MICO2's table, with a Kinect V2 fixed above it.
# World frame: z up, origin on the table top at the arm's base, x away from the robot, y to its left; metres.
# Format: clutterbt.backends.workspace.files (docs/backends.md, "The workspace").
table:
  center_xy: [0.45, 0.0]   # the top face's centre
  size_xy: [0.9, 1.2]      # along x, along y
  thickness: 0.04
  top_z: 0.0
obstacles: []
cameras:
  # 1.10 m above the table's centre, looking straight down (it sees ~1.56 x 1.27 m of the table at its
  # depth resolution). Optical frame: z (forward) along world -z, x (image right) along world -y,
  # y (image down) along world -x: the robot is at the bottom of the image, the table's far edge at the top.
  - name: overhead
    T_world_camera:
      - [0.0, -1.0, 0.0, 0.45]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, -1.0, 1.10]
      - [0.0, 0.0, 0.0, 1.0]
