"""The eye-to-hand calibration target: a ChArUco board on a thin plate the arm carries, as data.

A ChArUco board is a chessboard whose white squares hold ArUco markers: the markers identify
every chessboard corner, so the board is found and its pose estimated when only part of it is
seen, and the corners (saddle points) are located to a tenth of a pixel. The backends draw it (the
simulator textures its plate with it) and the calibration skill detects it; both read this
description, and neither needs the other. Pure Python and numpy: the OpenCV objects are built
where they are used (:mod:`clutterbt.skills.core.calibration.detect`, :mod:`clutterbt.backends.sim.calibration_plate`).

Frames (metres):

- **target** (``T_tool_target`` places it): OpenCV's ChArUco board frame (OpenCV >= 4.7). The
  origin is the board's outer corner that is top-left in the printed image, x runs along the
  board's columns (image right), y along its rows (image down), z = x cross y points *into* the
  board, away from its printed face. Chessboard corner ``k`` (OpenCV's ChArUco id) is at
  ``((i + 1) s, (j + 1) s, 0)`` with ``i = k mod (columns - 1)``, ``j = k div (columns - 1)``, ``s``
  the square's side (:meth:`CharucoTarget.corner_points`).
- **tool**: the arm's tool frame (``Arm.tool_frame``; the MICO2's ``mico_end_effector``, the grasp
  centre, +z along the approach). :data:`CALIBRATION_TARGET` stands its plate off the tool along
  +z, centred on the tool's z axis, printed face away from the wrist (so it faces a camera the
  gripper points at): target x = tool x, target y = -tool y, target z = -tool z
  (:attr:`CharucoTarget.T_tool_target`).
- **plate**: the plate's centre, axes the target's; the printed face is the target's z = 0 plane,
  the plate's thickness lies behind it (target +z), and a white ``margin_m`` border surrounds the board.

The board has an odd number of rows, for which OpenCV's pre-4.6 ("legacy") and current layouts of
the ChArUco pattern are the same, so any OpenCV 4.x or 5.x detects what any of them drew.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["CALIBRATION_TARGET", "CharucoTarget"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class CharucoTarget:
    """A ChArUco board on a plate carried by the arm's tool (see the module docstring for its frames).

    Attributes:
        squares: (columns, rows) of chessboard squares; ``(columns - 1) * (rows - 1)`` inner corners.
        square_m: a square's side, m.
        marker_m: an ArUco marker's side, m (< ``square_m``).
        dictionary: the name of OpenCV's predefined ArUco dictionary (``cv2.aruco.DICT_4X4_50``...).
        margin_m: the white border around the board on the plate, m.
        thickness_m: the plate's thickness, m.
        standoff_m: the printed face's distance from the tool frame's origin along the tool's +z, m.
    """

    squares: tuple[int, int] = (6, 5)
    square_m: float = 0.035
    marker_m: float = 0.026
    dictionary: str = "DICT_4X4_50"
    margin_m: float = 0.01
    thickness_m: float = 0.003
    standoff_m: float = 0.045

    def __post_init__(self) -> None:
        columns, rows = self.squares
        if columns < 2 or rows < 2:
            raise ValueError(f"a ChArUco board needs at least 2 x 2 squares, got {columns} x {rows}")
        if not 0.0 < self.marker_m < self.square_m:
            raise ValueError(f"need 0 < marker_m < square_m, got marker {self.marker_m} m, square {self.square_m} m")
        if self.margin_m < 0.0 or self.thickness_m <= 0.0:
            raise ValueError(f"need margin_m >= 0 and thickness_m > 0, got {self.margin_m} and {self.thickness_m}")

    @property
    def board_size_m(self) -> tuple[float, float]:
        """(width along target x, height along target y) of the chessboard, m."""
        return (self.squares[0] * self.square_m, self.squares[1] * self.square_m)

    @property
    def plate_size_m(self) -> tuple[float, float, float]:
        """(x, y, z) extent of the plate, m: the board, its margins, the thickness."""
        width, height = self.board_size_m
        return (width + 2.0 * self.margin_m, height + 2.0 * self.margin_m, self.thickness_m)

    @property
    def n_corners(self) -> int:
        """How many inner chessboard corners (ChArUco ids 0..n-1) the board has."""
        return (self.squares[0] - 1) * (self.squares[1] - 1)

    @property
    def T_tool_target(self) -> FloatArray:  # noqa: N802 - frame names are capitalised
        """4x4 pose of the target frame in the tool frame (nominal: what the plate's mounting makes it)."""
        width, height = self.board_size_m
        transform = np.eye(4)
        transform[:3, :3] = np.diag([1.0, -1.0, -1.0])
        transform[:3, 3] = [-width / 2.0, height / 2.0, self.standoff_m]
        return transform

    @property
    def T_target_plate(self) -> FloatArray:  # noqa: N802 - frame names are capitalised
        """4x4 pose of the plate's centre in the target frame (axes the target's)."""
        width, height = self.board_size_m
        transform = np.eye(4)
        transform[:3, 3] = [width / 2.0, height / 2.0, self.thickness_m / 2.0]
        return transform

    @property
    def T_tool_plate(self) -> FloatArray:  # noqa: N802 - frame names are capitalised
        """4x4 pose of the plate's centre in the tool frame."""
        return self.T_tool_target @ self.T_target_plate

    def corner_points(self) -> FloatArray:
        """Chessboard corners (n_corners, 3) in the target frame, m, row k = ChArUco id k."""
        j, i = np.divmod(np.arange(self.n_corners), self.squares[0] - 1)
        return np.stack([(i + 1) * self.square_m, (j + 1) * self.square_m, np.zeros(self.n_corners)], axis=1)

    def outline_points(self) -> FloatArray:
        """The board's four outer corners (4, 3) in the target frame, m (origin, +x, +x+y, +y)."""
        width, height = self.board_size_m
        return np.array([[0.0, 0.0, 0.0], [width, 0.0, 0.0], [width, height, 0.0], [0.0, height, 0.0]])

    def centre_point(self) -> FloatArray:
        """The board's centre (3,) in the target frame, m."""
        width, height = self.board_size_m
        return np.array([width / 2.0, height / 2.0, 0.0])


CALIBRATION_TARGET = CharucoTarget()
"""The project's target: 6 x 5 squares of 35 mm (20 inner corners), 26 mm markers of ``DICT_4X4_50``,
on a 230 x 195 x 3 mm plate held 45 mm beyond the tool frame (10 mm past the MICO2's fingertips).

Sized for the table world's overhead Kinect V2 (960 x 540 colour, 84 x 54 degrees) at 0.5-0.8 m: a
square spans 23-37 pixels, a marker's bit 3-5 pixels. The simulator's plate
(``calibration_target=true``) is this one."""
