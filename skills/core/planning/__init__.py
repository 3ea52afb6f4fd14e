"""Motion skills (paper A, Sec. IV): planning scene, OMPL planning, Ruckig timing, suction and sweep planning.

Planning reads only perception's :class:`~clutterbt.skills.find_in_bin.perception.types.SceneEstimate`, the robot's
description and the known static geometry (:mod:`clutterbt.backends.workspace`) — never the simulator.
It returns plain command objects (timed trajectories, tool actions); executing them is the behaviours'.
"""
