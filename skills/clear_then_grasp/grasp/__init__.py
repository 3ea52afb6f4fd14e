"""Paper B's two-finger grasps: candidates from the perceived points, their motions, and which obstacles interfere.

- :mod:`.hand`: the hand's geometry in its tool frame;
- :mod:`.candidates`: ranked grasp candidates of one object (pure numpy);
- :mod:`.motions`: a candidate's approach, closing volume and lift checked in the planning scene,
  the grasp (pre-grasp, approach, lift) and the relocation (carry, lower, retreat) planned with OMPL
  and timed with Ruckig;
- :mod:`.interference`: which obstacles keep the target's grasp from being executed, and which
  set of them to move.
"""
