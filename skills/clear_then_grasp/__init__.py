"""Paper B: clear the obstacles in the way of a grasp, then grasp the target (not built yet).

Where its parts go, following paper A's package (:mod:`clutterbt.skills.find_in_bin`):

- ``detection/``: the SSD detector in torch (Sec. II-A), its training data generator and weights;
- ``obstacles/``: obstacle extraction from the point cloud (pass-through filter, RANSAC table
  removal, Euclidean clustering; Sec. II-B) and the interference check;
- ``relocation/``: the artificial potential field (Eq. 1-3, Sec. III) that picks where each
  interfering obstacle goes;
- ``grasp/``: two-finger grasps of the target and the obstacles, planned in the shared planning
  scene (:mod:`clutterbt.skills.core.planning`) and executed by gripper action nodes
  (:class:`~clutterbt.skills.core.nodes.base.ActionNode`);
- ``nodes/``: their node types, registered through a ``clutterbt.nodes`` entry point.

The tree will be ``trees/clear_then_grasp.yaml``.
"""
