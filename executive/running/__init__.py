"""Running a tree: py_trees behaviours built from a loaded tree, ticked on a clock, timed and replayed.

``build`` (behaviours, mocks, ``decorators``) -> ``runner`` (setup, tick, advance, halt, the run
folder) on a ``clock``; ``timing`` measures each node's own time; ``replay`` reads a run back.
"""
