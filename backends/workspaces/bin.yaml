# Paper A's bin world: the HIRO's table and the part-sphere bin of blocks on it, measured in advance.
# World frame: z up, origin on the table top below the robot's waist, x away from the robot, y to its left; metres.
# Format: clutterbt.backends.workspace.files (docs/backends.md, "The workspace").
table:
  center_xy: [0.45, 0.0]   # the top face's centre
  size_xy: [0.9, 1.2]      # along x, along y
  thickness: 0.04
  top_z: 0.0
container:                 # a part-sphere bowl standing on the table: its outside's bottom (bottom_z - wall) on the top face
  center_xy: [0.45, 0.0]   # the bowl's axis: 0.45 m in front of the waist, where HIRO's home head pose looks
  bottom_z: 0.005          # the inner surface's lowest point
  radius: 0.25             # of the inner sphere
  depth: 0.10              # bottom to rim: a rim radius of 0.20 m
  wall: 0.005
obstacles: []
cameras:
  - name: head             # HIRO's head Kinect V2: its optical frame is a link of the robot, so it moves with the head
    link: head_camera_optical
