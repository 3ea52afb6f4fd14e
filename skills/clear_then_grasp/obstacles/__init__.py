"""Paper B's obstacles (Sec. II-B, IV-C): extraction from the cloud, the target's cluster, the paper's interference rule.

- :mod:`.extract`: pass-through filter, RANSAC table-plane removal, Euclidean clustering -> table objects;
- :mod:`.association`: the detection's box in the colour image -> the target's cluster -> a ``TableEstimate``;
- :mod:`.interference`: the paper's geometric rule (close to the target and taller than it).

Nothing is imported here: the modules are loaded when used.
"""
