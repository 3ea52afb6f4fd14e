"""The calibration target in the simulation: a ChArUco-textured plate that follows the arm's tool, visual only.

The sim option ``calibration_target=true`` (table world) mounts
:data:`~clutterbt.backends.calibration_target.CALIBRATION_TARGET` on the arm's tool frame:
:meth:`CalibrationPlate.create` draws the board with OpenCV (``cv2.aruco``), writes it as a PNG
beside an OBJ box of the plate's size whose material (``plate.mtl``, ``map_Kd``) is that image and
whose printed face carries it (the other faces map to the white margin), and creates a pybullet
body of that visual shape and **no collision shape and no mass**: it takes no part in contacts, the
solver or the islands, so the physics of a run does not change by carrying it. Before each render
the camera calls :meth:`CalibrationPlate.follow`, which puts the plate at ``T_world_tool @
T_tool_plate`` from the measured joints, where the target's description says it is mounted.

Why the texture goes through the OBJ's material: the EGL plugin loads it with the mesh. Textured
instead with ``loadTexture`` and ``changeVisualShape(textureUniqueId=...)``, the plate rendered
plain white with EGL in two table scenes of three (seeds 1 and 2; TinyRenderer drew all three).

Texture mapping: OpenCV draws the board with its target frame's x along image columns and y along
image rows from the top-left corner; the OBJ's texture coordinate of a plate point ``(x, y)`` of
the target frame is ``u = (x + margin) / width``, ``v = 1 - (y + margin) / height`` (OpenGL's v
runs up the image). Checked by the tests: the board detected in a render has the pose the plate was put at.

Measured (EGL, 960 x 540 colour at 0.7 m): detected corners within 0.1-0.15 px of where the camera
model projects them; a single view's board pose within 0.7 mm and 0.4 degrees.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import cv2
import numpy as np
import pybullet as p
from numpy.typing import NDArray

from ..calibration_target import CharucoTarget
from ..frames import matrix_pose
from .robot import SimRobot

__all__ = ["PIXELS_PER_M", "CalibrationPlate", "board_image", "write_plate_obj"]

FloatArray = NDArray[np.float64]

PIXELS_PER_M = 4000
"""Texture resolution, pixels per metre of board (0.25 mm a texel: finer than a camera pixel at 0.3 m)."""


def board_image(target: CharucoTarget, pixels_per_m: int = PIXELS_PER_M) -> NDArray[np.uint8]:
    """The plate's face as a greyscale image (H, W) uint8: the ChArUco board inside a white ``margin_m`` border.

    Rows run along the target's +y, columns along its +x, from the origin corner (top-left).
    """
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, target.dictionary))
    board = cv2.aruco.CharucoBoard(target.squares, target.square_m, target.marker_m, dictionary)
    width, height = target.board_size_m
    size = (round(width * pixels_per_m), round(height * pixels_per_m))
    drawn = np.asarray(board.generateImage(size, marginSize=0, borderBits=1), dtype=np.uint8)
    margin = round(target.margin_m * pixels_per_m)
    image = np.full((drawn.shape[0] + 2 * margin, drawn.shape[1] + 2 * margin), 255, dtype=np.uint8)
    image[margin : margin + drawn.shape[0], margin : margin + drawn.shape[1]] = drawn
    return image


def write_plate_obj(path: Path, target: CharucoTarget) -> Path:
    """Write the plate as an OBJ box in the plate frame (centre, target axes), m, with texture coordinates; returns ``path``.

    The printed face (plate z = -thickness / 2, the target's z = 0, facing -z) maps the whole
    texture (see the module docstring); the back and the edges map to a texel of the white margin.
    """
    sx, sy, sz = target.plate_size_m
    hx, hy, hz = sx / 2.0, sy / 2.0, sz / 2.0
    corners = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
    vertices = [(x, y, -hz) for x, y in corners] + [(x, y, hz) for x, y in corners]
    # texture coordinates: the printed face's four corners, then one white margin texel for everything else
    white = (0.5 * target.margin_m / sx, 1.0 - 0.5 * target.margin_m / sy) if target.margin_m > 0 else (0.0, 0.0)
    uvs = [((x + hx) / sx, 1.0 - (y + hy) / sy) for x, y in corners] + [white]
    normals = [(0.0, 0.0, -1.0), (0.0, 0.0, 1.0), (0.0, -1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (-1.0, 0.0, 0.0)]
    faces: list[tuple[tuple[int, int, int], ...]] = []

    def quad(a: int, b: int, c: int, d: int, normal: int, uv: tuple[int, int, int, int] | None = None) -> None:
        t = uv or (5, 5, 5, 5)
        faces.append(((a, t[0], normal), (b, t[1], normal), (c, t[2], normal)))
        faces.append(((a, t[0], normal), (c, t[2], normal), (d, t[3], normal)))

    # counter-clockwise seen from outside (1-based OBJ indices)
    quad(1, 4, 3, 2, 1, (1, 4, 3, 2))  # printed face, seen from -z
    quad(5, 6, 7, 8, 2)  # back, seen from +z
    quad(1, 2, 6, 5, 3)  # -y edge
    quad(2, 3, 7, 6, 4)  # +x edge
    quad(3, 4, 8, 7, 5)  # +y edge
    quad(4, 1, 5, 8, 6)  # -x edge
    lines = ["mtllib plate.mtl", "usemtl board"]
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in vertices]
    lines += [f"vt {u:.9g} {v:.9g}" for u, v in uvs]
    lines += [f"vn {x:g} {y:g} {z:g}" for x, y, z in normals]
    lines += ["f " + " ".join(f"{v}/{t}/{n}" for v, t, n in face) for face in faces]
    path.write_text("\n".join(lines) + "\n", encoding="ascii")
    return path


class CalibrationPlate:
    """The target's plate in a pybullet client, carried by a robot link (see the module docstring).

    Attributes:
        target: the target it draws.
        body_id: its pybullet body (visual only).
        link: the robot link (URDF) carrying it: the arm's tool frame.
    """

    def __init__(self, client_id: int, robot: SimRobot, link: str, target: CharucoTarget, body_id: int) -> None:
        self.client_id = client_id
        self.robot = robot
        self.link = link
        self.target = target
        self.body_id = body_id
        self._T_link_plate = target.T_tool_plate

    @classmethod
    def create(cls, client_id: int, robot: SimRobot, link: str, target: CharucoTarget) -> CalibrationPlate:
        """Draw the board, load the textured plate into client ``client_id`` and put it on ``link`` (see the module docstring).

        Create it after the renderer (the EGL plugin renders only bodies created after it loads).

        Raises:
            ValueError: ``link`` is not one of the robot's.
            RuntimeError: pybullet could not load the mesh or the texture.
        """
        if link not in robot.link_names:
            raise ValueError(f"the calibration target's link {link!r} is not one of robot {robot.model.name!r}'s")
        with tempfile.TemporaryDirectory(prefix="clutterbt-plate-") as folder:
            texture_file = Path(folder) / "board.png"
            if not cv2.imwrite(str(texture_file), cv2.cvtColor(board_image(target), cv2.COLOR_GRAY2BGR)):
                raise RuntimeError(f"could not write the calibration board's texture {texture_file}")
            (Path(folder) / "plate.mtl").write_text("newmtl board\nKd 1 1 1\nmap_Kd board.png\n", encoding="ascii")
            mesh = write_plate_obj(Path(folder) / "plate.obj", target)
            shape = int(p.createVisualShape(p.GEOM_MESH, fileName=str(mesh), rgbaColor=[1.0, 1.0, 1.0, 1.0], physicsClientId=client_id))
            if shape < 0:
                raise RuntimeError(f"pybullet could not load the calibration plate's mesh {mesh}")
            body = int(p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=shape, physicsClientId=client_id))
        plate = cls(client_id, robot, link, target, body)
        plate.follow()
        return plate

    def pose(self) -> FloatArray:
        """``T_world_plate`` now: 4x4 pose of the plate's centre, from the carrying link's measured pose."""
        return self.robot.link_pose(self.link) @ self._T_link_plate

    def follow(self) -> None:
        """Put the plate where the carrying link holds it now (called before each render)."""
        position, quaternion = matrix_pose(self.pose())
        p.resetBasePositionAndOrientation(self.body_id, position.tolist(), quaternion.tolist(), physicsClientId=self.client_id)
