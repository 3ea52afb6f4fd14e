"""Eye-to-hand camera calibration: the fixed camera's pose ``T_world_camera`` (paper B's ``T_m``, Eq. 5) from views of a target the arm carries.

Any robot with an arm and a fixed camera needs it, so it is part of the shared core. Modules, one
concept each (docs/calibration.md tells the whole method):

- :mod:`.detect`: the ChArUco target in a colour image, and its pose ``T_camera_target`` (OpenCV's
  ``CharucoDetector`` and ``solvePnP``); a refused view says why;
- :mod:`.handeye`: the solve, pure: the motion check (rotations about two axes at least), OpenCV's
  closed form for AX = XB with the tool poses inverted for eye-to-hand, the joint least squares of
  ``T_world_camera`` and ``T_tool_target`` on the reprojection error, residuals per view, outliers;
- :mod:`.views`: arm configurations that show the target to the camera, far apart;
- :mod:`.procedure`: the run on a backend (planning scene, motions, captures, detection, solve);
- :mod:`.command`: ``clutterbt calibrate``, which writes the calibration file
  (:mod:`clutterbt.backends.calibration`) a backend then reads.

Importing this package loads nothing: the modules import OpenCV, scipy and pybullet themselves.
"""
