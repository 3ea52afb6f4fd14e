"""The pybullet simulation backend: world, arms, tools, scenes, cameras and the oracle.

Every module takes the pybullet client id explicitly (no module-level connection); pybullet
itself is imported only by the modules that use it.
"""
