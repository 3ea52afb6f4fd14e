"""What both papers' skills stand on: node bases, shared node types, planning, perception primitives.

- :mod:`.nodes`: the typed robot, action and planner node bases, and the task-independent node
  types (``ExecuteTrajectory``, ``PlanHome``, ``SetSuction``, ``CheckSeal``);
- :mod:`.planning`: the planning scene, kinematics, OMPL planning, Ruckig timing, path thinning and
  the plain command objects planning returns;
- :mod:`.perception`: primitives any perception pipeline uses.
"""
