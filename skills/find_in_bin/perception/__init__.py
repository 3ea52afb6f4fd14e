"""Paper A's object placement estimation (Sec. III): pure functions from an RGB-D frame to a SceneEstimate.

Perception reads only the frame, the camera model, the known container geometry (the backend's
workspace, :class:`clutterbt.backends.workspace.Workspace`) and the object database
(:mod:`clutterbt.backends.objectdb`) — never the simulator.
"""
