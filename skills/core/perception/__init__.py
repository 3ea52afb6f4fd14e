"""Perception primitives both papers' pipelines use.

- :mod:`.vec`: small vector helpers;
- :mod:`.cloud`: the pass-through box, the seeded RANSAC plane, Euclidean clusters, x-y hulls;
- :mod:`.projection`: world points into an image (the colour image of an unregistered frame);
- :mod:`.self_filter`: which cloud points are the robot's own (its URDF's collision primitives).
"""
