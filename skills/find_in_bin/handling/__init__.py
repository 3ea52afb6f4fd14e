"""Paper A's handling (Sec. IV): suction lift, sweep, put-aside and presentation planning; the baseline's order.

Planning reads only perception's :class:`~clutterbt.skills.find_in_bin.perception.types.SceneEstimate`,
the robot's description and the planning scene built from the workspace description — never the
simulator. It returns plain command objects (timed trajectories); executing them is the behaviours'.
"""
