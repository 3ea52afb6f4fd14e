"""Paper A: find a target block in a bin of piled blocks (find, lift, verify, sweep).

- :mod:`.perception`: object placement estimation from one RGB-D frame (Sec. III: colour clusters,
  RANSAC surfaces, shape fits, the occlusion check, surface and object identification, Eq. 1-5),
  and the held-object check after a lift;
- :mod:`.handling`: suction lifts, sideways sweeps by criterion 1 or 2, putting objects aside, the
  presentation of a held object to the camera, the baseline's liftability order (Sec. IV);
- :mod:`.nodes`: their behaviour-tree node types (``Perceive``, ``TargetFound``, ``PlanSuction``,
  ``PlanSweep``, ``PlanPlaceAside``, ``SelectLiftable``, ``VerifyHeld``).

The trees are ``trees/find_in_bin.yaml`` (Fig. 4), ``trees/find_in_bin_simple.yaml`` (the paper's
one-by-one baseline) and their subtrees.
"""
