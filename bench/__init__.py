"""Benchmarks and inspection tools that run the skills on the simulator.

The only part of ``skills/`` that may use the simulation backend and its oracle: to make
frames (``clutterbt perceive``) and to score what the skills did (``clutterbt bench
identify``). The skills themselves never import either.
"""
