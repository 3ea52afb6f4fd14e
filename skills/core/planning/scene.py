"""The planning scene: a pybullet collision world of its own for state validity checks.

Never the simulated world: :meth:`PlanningScene.create` connects a separate pybullet DIRECT client
holding the robot's URDF at ``model.base_pose``, the known static geometry of the backend's
:class:`~clutterbt.backends.workspace.Workspace` (the table, the container when there is one, the
fixed obstacle boxes), the obstacles perceived in a point cloud (:meth:`PlanningScene.set_obstacles`;
or one named group per perceived object, :meth:`PlanningScene.add_obstacles`, so that collision
reports say which object a state touches) and, while something is held, the held object (:meth:`PlanningScene.attach`). Every pybullet call
names the scene's client id.

Frames and units: the world frame of :mod:`clutterbt.backends.workspace` (z up, x forward), metres, radians. Joint vectors ``q`` are ``(J,)`` in the order of
``model.arms[arm].joints``.

How a check works (and why it is fast): :meth:`PlanningScene.is_valid` checks the joint limits, sets
the arm's joints (one ``resetJointStatesMultiDof`` call), moves the held box with the tool, runs one
``performCollisionDetection`` and reads the penetrating contacts. Collision filter groups make every
reported contact a relevant one: the links the checked arm moves (and the held box) are the
"moving" group, tested against everything; the rest of the robot and the static bodies are tested
against the moving group only, so pairs that cannot change while the arm moves are never computed.
Bullet's contact generation reports penetrations only (box-box pairs never report a positive
distance), so the **safety margin is built into the geometry**: the table, the bin, the fixed and the
perceived obstacle boxes are inflated by ``margin_m``, and a contact (distance < 0) with them means the robot is closer
than ``margin_m`` to the real surface. Self-collision is checked on the robot's own (not inflated)
geometry, with parent-child pairs and pairs within 2 mm at home left out (computed once). Measured
(HIRO, bin, a perceived pile of 425 boxes, loaded 2-core machine): ~25-35 us per check along a
home-to-bin motion, ~65 us for uniformly random states, up to ~180 us for states deep in the pile
(many contact points to read).

Obstacle representation — a 2.5-D height map merged into boxes: the cloud's points are binned into
square cells of ``obstacle_cell_m`` in x-y; each occupied cell becomes a column from the table top (the
workspace's ``top_z``) up
to its highest point (rounded up to the cell size), and columns of equal height are merged greedily
into rectangles, so a block pile of ~1000 cells becomes a few hundred boxes. Why: seen from a camera
above, everything under the highest point of a cell is either object or unseen (occluded: treating
it as occupied is the conservative choice), so nothing is lost against voxels; box-box tests are
Bullet's cheapest, Bullet's compound shapes keep their children in an AABB tree, and a state check
then costs one collision pass regardless of the cloud's size. pybullet keeps at most 16 children
per compound shape, so the boxes are spread over static bodies of 16 each.
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import os
import sys
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from types import TracebackType
from typing import TYPE_CHECKING, Self

import numpy as np
import numpy.typing as npt
import pybullet as p
from clutterbt.backends.frames import yaw_quaternion
from clutterbt.backends.robot_model import RobotModel, parse_urdf
from clutterbt.backends.workspace import BinGeometry, FixedBox, TableGeometry, Workspace

if TYPE_CHECKING:
    from clutterbt.skills.core.planning.motion import PlanResult

__all__ = [
    "MAX_COMPOUND_CHILDREN",
    "OBSTACLES",
    "Box",
    "PlanningScene",
    "bin_boxes",
    "fixed_box",
    "height_map_boxes",
    "table_box",
]

FloatArray = npt.NDArray[np.float64]

MAX_COMPOUND_CHILDREN = 16
"""pybullet's limit on the children of one compound collision shape (it silently drops the rest)."""

OBSTACLES = "obstacles"
"""The name collision reports give the perceived obstacles of :meth:`PlanningScene.set_obstacles` (the default group of :meth:`PlanningScene.add_obstacles`)."""

PAIR_SEPARATOR = "\u2013"
"""The en dash between the two names of a colliding pair ("RARM_JOINT3_Link–obstacles")."""


# ----------------------------------------------------------------------------------------------
# Geometry (pure)
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Box:
    """A collision box in the world.

    Attributes:
        half_extents: (3,) half sizes along the box's own axes, m.
        position: (3,) centre, world, m.
        quaternion: (4,) orientation ``(x, y, z, w)`` in the world.
    """

    half_extents: tuple[float, float, float]
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)


def table_box(table: TableGeometry, margin_m: float = 0.0) -> Box:
    """The table top as a box, inflated by ``margin_m`` on every side (its top face at ``top_z + margin_m``)."""
    half = (table.size_xy[0] / 2.0 + margin_m, table.size_xy[1] / 2.0 + margin_m, table.thickness / 2.0 + margin_m)
    return Box(half, (table.center_xy[0], table.center_xy[1], table.center_z))


def fixed_box(box: FixedBox, margin_m: float = 0.0) -> Box:
    """A fixed obstacle of the workspace as a collision box, inflated by ``margin_m`` on every side."""
    half = box.half_extents
    return Box((half[0] + margin_m, half[1] + margin_m, half[2] + margin_m), box.position, box.quaternion)


def bin_boxes(
    geometry: BinGeometry,
    margin_m: float = 0.0,
    *,
    rings: int = 7,
    wall_tiles: int = 32,
    rim_tiles: int = 24,
    cap_angle_rad: float = math.radians(5.0),
) -> list[Box]:
    """A coarse, conservative box approximation of the bin's bottom, wall and rim (world frame).

    The bowl's inside above its surface must stay free (the tools work there) while no part of the
    real wall may stick out of the approximation (arms pass over the rim, the nozzle goes down to
    the bottom). So:

    - a square cap tile tangent to the bottom, its top face ``margin_m`` above ``bottom_z``, half size
      ``R tan(cap_angle)`` (it leaves the real surface exposed by at most ``R (1/cos - 1)``: 1 mm for 5 deg,
      inside the margin);
    - ``rings`` latitude rings of ``wall_tiles`` tiles each, every tile's face on the *chord* plane
      through its (unenlarged) corners on the sphere of radius ``radius - margin_m``: a chord lies
      inside the sphere, so the tile never leaves real wall exposed and pokes into the free bowl by
      at most ``R (1 - cos(d_theta/2) cos(pi/n))`` (1.5 mm for the defaults) plus the margin; tiles are
      enlarged by 15 % so neighbours overlap;
    - a ring of ``rim_tiles`` flat boxes from the inner rim circle minus ``margin_m`` to the outer wall
      plus ``margin_m``, their top at ``rim_z + margin_m``.

    Defaults: 1 + 7 * 32 + 24 = 249 boxes. Pure function.
    """
    centre = geometry.sphere_center
    radius = geometry.radius - margin_m
    theta_max = math.acos((geometry.radius - geometry.depth) / geometry.radius)
    thickness = 0.02
    half_cap = geometry.radius * math.tan(cap_angle_rad)
    boxes: list[Box] = [
        Box((half_cap, half_cap, thickness / 2.0), (geometry.center_xy[0], geometry.center_xy[1], geometry.bottom_z + margin_m - thickness / 2.0))
    ]
    d_theta = (theta_max - cap_angle_rad) / rings
    for i in range(rings):
        theta_c = cap_angle_rad + (i + 0.5) * d_theta
        half_len = radius * math.sin(d_theta / 2.0)
        rho_hi = radius * math.sin(theta_c + d_theta / 2.0)
        half_w = rho_hi * math.sin(math.pi / wall_tiles)
        inset = radius * math.cos(d_theta / 2.0) * math.cos(math.pi / wall_tiles)  # the chord plane's distance from the centre
        for j in range(wall_tiles):
            phi = 2.0 * math.pi * (j + 0.5 * (i % 2)) / wall_tiles
            d = np.array([math.sin(theta_c) * math.cos(phi), math.sin(theta_c) * math.sin(phi), -math.cos(theta_c)])
            pos = centre + d * (inset + thickness / 2.0)
            # Tile frame: x tangential (horizontal), y along the meridian, z into the bowl (towards the centre).
            z_axis = -d
            x_axis = np.array([-math.sin(phi), math.cos(phi), 0.0])
            y_axis = np.cross(z_axis, x_axis)
            rotation = np.stack([x_axis, y_axis, z_axis], axis=1)
            boxes.append(Box((half_w * 1.15, half_len * 1.15, thickness / 2.0), _xyz(pos), _matrix_quaternion(rotation)))
    r_in = geometry.rim_radius - margin_m
    r_out = geometry.outer_rim_radius + margin_m
    half_h = (geometry.wall + 2.0 * margin_m) / 2.0
    r_mid = 0.5 * (r_in + r_out)
    half_radial = 0.5 * (r_out - r_in)
    half_w = (r_out * math.tan(math.pi / rim_tiles)) * 1.05
    for j in range(rim_tiles):
        phi = 2.0 * math.pi * (j + 0.5) / rim_tiles
        pos = np.array(
            [geometry.center_xy[0] + r_mid * math.cos(phi), geometry.center_xy[1] + r_mid * math.sin(phi), geometry.rim_z + margin_m - half_h]
        )
        boxes.append(Box((half_radial, half_w, half_h), _xyz(pos), yaw_quaternion(phi)))  # x radial, y tangential
    return boxes


def _xyz(v: FloatArray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def _matrix_quaternion(rotation: FloatArray) -> tuple[float, float, float, float]:
    """Quaternion ``(x, y, z, w)`` of a rotation matrix (3, 3) (Shepperd's method)."""
    m = rotation
    trace = float(m[0, 0] + m[1, 1] + m[2, 2])
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = (float(m[2, 1] - m[1, 2]) / s, float(m[0, 2] - m[2, 0]) / s, float(m[1, 0] - m[0, 1]) / s, 0.25 * s)
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + float(m[i, i] - m[j, j] - m[k, k]), 1e-12))
        v = [0.0, 0.0, 0.0]
        v[i] = 0.25 * s
        v[j] = float(m[j, i] + m[i, j]) / s
        v[k] = float(m[k, i] + m[i, k]) / s
        q = (v[0], v[1], v[2], float(m[k, j] - m[j, k]) / s)
    return q


def _cell_indices(xy: FloatArray, origin: FloatArray, cell_m: float) -> npt.NDArray[np.int64]:
    return np.floor((xy - origin) / cell_m).astype(np.int64)


def height_map_boxes(
    cloud: FloatArray,
    *,
    cell_m: float = 0.01,
    floor_z: float = 0.0,
    margin_m: float = 0.0,
    exclude: FloatArray | None = None,
    min_height_m: float = 0.002,
    height_step_m: float | None = None,
) -> list[Box]:
    """Boxes covering a 2.5-D height map of ``cloud`` (N, 3) (world, m): see the module docstring.

    Each x-y cell of ``cell_m`` (grid anchored at the world origin) holding a point is a column from
    ``floor_z`` to the cell's highest point rounded up to a multiple of ``height_step_m`` (default
    ``cell_m``) above ``floor_z`` (the rounding lets neighbouring columns merge; a finer step than the
    cell keeps a neighbour's column from rising above a nozzle that touches the face beside it); cells holding any point of ``exclude`` (M, 3) are
    dropped. Columns of equal height are merged greedily into maximal rectangles (rows first, then
    runs of equal rows), and every box is inflated by ``margin_m`` on each side. Columns whose top is
    less than ``min_height_m`` above the floor are dropped (noise on the floor). Pure function.

    Returns:
        Axis-aligned boxes (world frame); empty for an empty cloud.
    """
    pts = np.asarray(cloud, dtype=np.float64).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if len(pts) == 0:
        return []
    origin = np.zeros(2)
    cells = _cell_indices(pts[:, :2], origin, cell_m)
    lo = cells.min(axis=0)
    shape = cells.max(axis=0) - lo + 1
    top = np.full((int(shape[0]), int(shape[1])), -np.inf)
    np.maximum.at(top, (cells[:, 0] - lo[0], cells[:, 1] - lo[1]), pts[:, 2])
    if exclude is not None and len(exclude) > 0:
        ex = _cell_indices(np.asarray(exclude, dtype=np.float64).reshape(-1, 3)[:, :2], origin, cell_m) - lo
        inside = np.all((ex >= 0) & (ex < shape), axis=1)
        top[ex[inside, 0], ex[inside, 1]] = -np.inf
    step = cell_m if height_step_m is None else height_step_m
    levels = np.where(top - floor_z >= min_height_m, np.ceil((top - floor_z) / step - 1e-9), 0).astype(np.int64)
    boxes: list[Box] = []
    used = np.zeros(levels.shape, dtype=bool)
    nx, ny = levels.shape
    for i in range(nx):
        for j in range(ny):
            level = levels[i, j]
            if level == 0 or used[i, j]:
                continue
            # Grow along y, then along x while the whole row segment matches.
            j_end = j + 1
            while j_end < ny and levels[i, j_end] == level and not used[i, j_end]:
                j_end += 1
            i_end = i + 1
            while i_end < nx and np.all(levels[i_end, j:j_end] == level) and not used[i_end, j:j_end].any():
                i_end += 1
            used[i:i_end, j:j_end] = True
            x0, x1 = (lo[0] + i) * cell_m, (lo[0] + i_end) * cell_m
            y0, y1 = (lo[1] + j) * cell_m, (lo[1] + j_end) * cell_m
            height = float(level) * step
            boxes.append(
                Box(
                    ((x1 - x0) / 2.0 + margin_m, (y1 - y0) / 2.0 + margin_m, height / 2.0 + margin_m),
                    (float(x0 + x1) / 2.0, float(y0 + y1) / 2.0, floor_z + height / 2.0),
                )
            )
    return boxes


# ----------------------------------------------------------------------------------------------
# pybullet helpers (client explicit)
# ----------------------------------------------------------------------------------------------


@contextlib.contextmanager
def _native_stdout_silenced() -> Iterator[None]:
    """Discard what pybullet's C++ core prints to fd 1 on connect (Python's output is flushed first).

    The same technique as ``clutterbt.backends.sim.native`` (skills do not import the simulator).
    """
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # a test capture: nothing to silence
        yield
        return
    sys.stdout.flush()
    libc_flush = ctypes.CDLL(None).fflush
    libc_flush(None)
    saved = os.dup(fd)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
        yield
    finally:
        libc_flush(None)
        os.dup2(saved, fd)
        os.close(saved)
        os.close(devnull)


# Collision filter groups (a pair is tested when each one's group is in the other's mask). Per check
# only the links the arm moves (and the held box) are in _GROUP_MOVING; the rest of the robot is in
# _GROUP_FIXED and tested against moving links only; statics are tested against moving links only.
# So every contact Bullet reports is relevant, and the pairs that cannot change are never computed.
_GROUP_MOVING = 1
_GROUP_STATIC = 2
_GROUP_FIXED = 4
_MASK_MOVING = _GROUP_MOVING | _GROUP_STATIC | _GROUP_FIXED
_MASK_STATIC = _GROUP_MOVING
_MASK_FIXED = _GROUP_MOVING


def _create_box_bodies(client: int, boxes: list[Box], mass: float = 0.0) -> list[tuple[int, int]]:
    """Static bodies holding ``boxes`` as compounds of at most 16 children, frames at the world origin; (body, shape) ids."""
    bodies: list[tuple[int, int]] = []
    for k in range(0, len(boxes), MAX_COMPOUND_CHILDREN):
        chunk = boxes[k : k + MAX_COMPOUND_CHILDREN]
        shape = p.createCollisionShapeArray(
            shapeTypes=[p.GEOM_BOX] * len(chunk),
            halfExtents=[list(b.half_extents) for b in chunk],
            collisionFramePositions=[list(b.position) for b in chunk],
            collisionFrameOrientations=[list(b.quaternion) for b in chunk],
            physicsClientId=client,
        )
        body = int(p.createMultiBody(baseMass=mass, baseCollisionShapeIndex=shape, useMaximalCoordinates=True, physicsClientId=client))
        p.setCollisionFilterGroupMask(body, -1, _GROUP_STATIC, _MASK_STATIC, physicsClientId=client)
        bodies.append((body, int(shape)))
    return bodies


@dataclass
class _Attached:
    """The held box: its body, the arm's tool link it rides on, and ``tool_T_object``."""

    body: int
    arm: str
    tool_link: int
    tool_T_object: FloatArray  # noqa: N815 - frame names


@dataclass
class _ArmInfo:
    """Per-arm lookups: joint indices (J,), the links they move, the tool link index, and limits."""

    joint_indices: tuple[int, ...]
    moving_links: frozenset[int]
    tool_link: int
    rigid_tool_links: frozenset[int]
    lower: FloatArray
    upper: FloatArray


@dataclass(eq=False)
class PlanningScene:
    """A collision world for planning (see the module docstring). Build it with :meth:`create`.

    Attributes:
        model: the robot.
        workspace: the static geometry the scene holds (table, container, fixed obstacles).
        client: the pybullet client id (DIRECT), owned by the scene.
        robot: the robot's body id.
        margin_m: the clearance kept from static geometry and obstacles, m.
        obstacle_cell_m: the height map's cell size, m.
    """

    model: RobotModel
    workspace: Workspace
    client: int
    robot: int
    margin_m: float
    obstacle_cell_m: float
    _link_names: dict[int, str] = field(default_factory=dict)
    _joint_index: dict[str, int] = field(default_factory=dict)
    _arms: dict[str, _ArmInfo] = field(default_factory=dict)
    _body_names: dict[int, str] = field(default_factory=dict)
    _obstacle_bodies: list[int] = field(default_factory=list)
    _attached: _Attached | None = None
    _positions: dict[str, float] = field(default_factory=dict)
    _closed: bool = False
    _active_arm: str | None = None

    # ------------------------------------------------------------------ lifecycle

    @classmethod
    def create(
        cls,
        model: RobotModel,
        workspace: Workspace,
        *,
        obstacle_cell_m: float = 0.01,
        margin_m: float = 0.005,
        joint_positions: Mapping[str, float] | None = None,
    ) -> PlanningScene:
        """Connect a DIRECT client and build the scene: the robot at ``model.base_pose`` and the workspace's static geometry.

        The static bodies, each inflated by ``margin_m`` and named in collision reports: the table
        (``table``), the container when the workspace has one (``bin``: :func:`bin_boxes`), and each
        fixed obstacle box (by its name).

        Args:
            model: the robot.
            workspace: the backend's fixed surroundings (``RobotBackend.workspace``).
            obstacle_cell_m: cell size of the obstacle height map, m.
            margin_m: safety clearance from static geometry and obstacles, m (built into their geometry).
            joint_positions: the robot's joints (rad); missing ones at ``model.home``.

        Raises:
            ValueError: not a workspace, a fixed obstacle named like another static body, or non-positive cell size / negative margin.
        """
        if not isinstance(workspace, Workspace):
            raise ValueError(f"planning scene: expected a Workspace (RobotBackend.workspace), got {type(workspace).__name__}")
        clashes = sorted({box.name for box in workspace.obstacles} & {model.name, *STATIC_NAMES})
        if clashes:
            raise ValueError(f"planning scene: fixed obstacle(s) {clashes} named like the robot or another static body ({', '.join(STATIC_NAMES)})")
        if obstacle_cell_m <= 0.0 or margin_m < 0.0:
            raise ValueError(f"planning scene: need obstacle_cell_m > 0 and margin_m >= 0, got {obstacle_cell_m}, {margin_m}")
        with _native_stdout_silenced():
            client = int(p.connect(p.DIRECT))
        try:
            # No contactBreakingThreshold here, although a small one would keep the broadphase's
            # AABBs tight: Bullet keeps it in a process-wide global (gContactBreakingThreshold), so
            # setting it for this client changed the simulation's contacts in the same process.
            base_pos = model.base_pose[:3, 3]
            robot = int(
                p.loadURDF(
                    str(model.urdf_path),
                    basePosition=_xyz(base_pos),
                    baseOrientation=_matrix_quaternion(model.base_pose[:3, :3]),
                    useFixedBase=True,
                    flags=p.URDF_USE_IMPLICIT_CYLINDER | p.URDF_USE_SELF_COLLISION,
                    physicsClientId=client,
                )
            )
            scene = cls(model=model, workspace=workspace, client=client, robot=robot, margin_m=margin_m, obstacle_cell_m=obstacle_cell_m)
            scene._index_robot()
            scene._body_names[robot] = model.name
            for body, _ in _create_box_bodies(client, [table_box(workspace.table, margin_m)]):
                scene._body_names[body] = "table"
            if workspace.container is not None:
                for body, _ in _create_box_bodies(client, bin_boxes(workspace.container, margin_m)):
                    scene._body_names[body] = "bin"
            for obstacle in workspace.obstacles:
                for body, _ in _create_box_bodies(client, [fixed_box(obstacle, margin_m)]):
                    scene._body_names[body] = obstacle.name
            scene._positions = dict(model.home)
            scene._apply_positions(scene._positions)
            scene._allow_home_contacts()
            if joint_positions is not None:
                scene.set_joint_positions(joint_positions)
        except BaseException:
            p.disconnect(physicsClientId=client)
            raise
        return scene

    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        if not self._closed:
            self._closed = True
            p.disconnect(physicsClientId=self.client)

    def __enter__(self) -> Self:
        """Use the scene as a context manager: closes on exit."""
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        """Close the scene."""
        self.close()

    # ------------------------------------------------------------------ setup helpers

    def _index_robot(self) -> None:
        """Map joint/link names to pybullet indices and precompute each arm's moving links."""
        tree = parse_urdf(self.model.urdf_path)
        children: dict[int, list[int]] = {}
        link_index: dict[str, int] = {tree.root: -1}
        self._link_names[-1] = tree.root
        for i in range(p.getNumJoints(self.robot, physicsClientId=self.client)):
            info = p.getJointInfo(self.robot, i, physicsClientId=self.client)
            self._joint_index[info[1].decode()] = i
            self._link_names[i] = info[12].decode()
            link_index[info[12].decode()] = i
            children.setdefault(int(info[16]), []).append(i)

        def subtree(link: int) -> set[int]:
            out = {link}
            for child in children.get(link, []):
                out |= subtree(child)
            return out

        for name, group in self.model.arms.items():
            indices = tuple(self._joint_index[j] for j in group.joints)
            moving: set[int] = set()
            for index in indices:
                moving |= subtree(index)
            tool = link_index[group.tool_frame]
            # The links rigidly carrying the tool, from the tool frame back to the last joint's child
            # (the wrist link the hand is built on) included: the held box may touch them. Their pose
            # relative to the box never changes, so a contact with one is the box's over-approximation
            # (a box about a tilted grasp reaches into the palm), never a collision a motion could cause.
            rigid = {tool}
            link = tool
            while link != indices[-1] and tree.parent_joint[self._link_names[link]].type == "fixed":
                link = int(p.getJointInfo(self.robot, link, physicsClientId=self.client)[16])
                rigid.add(link)
            limits = [self.model.joint_limits[j] for j in group.joints]
            self._arms[name] = _ArmInfo(
                indices, frozenset(moving), tool, frozenset(rigid), np.array([lim.lower for lim in limits]), np.array([lim.upper for lim in limits])
            )

    def _apply_positions(self, positions: Mapping[str, float]) -> None:
        for name, value in positions.items():
            index = self._joint_index.get(name)
            if index is not None:
                p.resetJointState(self.robot, index, float(value), physicsClientId=self.client)

    def _allow_home_contacts(self, clearance_m: float = 0.002) -> None:
        """Leave out of every check the robot's self pairs closer than ``clearance_m`` at home (they always touch).

        pybullet already leaves out parent-child pairs. Computed once, with ``getClosestPoints`` per link pair
        (contacts alone would miss pairs that touch without penetrating and penetrate a little elsewhere).
        """
        links = sorted(self._link_names)
        self.allowed_pairs: list[tuple[str, str]] = []
        for k, a in enumerate(links):
            for b in links[k + 1 :]:
                if p.getClosestPoints(self.robot, self.robot, clearance_m, a, b, physicsClientId=self.client):
                    p.setCollisionFilterPair(self.robot, self.robot, a, b, 0, physicsClientId=self.client)
                    self.allowed_pairs.append((self._link_names[a], self._link_names[b]))

    # ------------------------------------------------------------------ scene content

    def set_joint_positions(self, positions: Mapping[str, float]) -> None:
        """Set joints (name -> rad) of the robot in the scene; the positions stay for joints a check does not move.

        Raises KeyError for a joint the robot does not have.
        """
        unknown = set(positions) - set(self._joint_index)
        if unknown:
            raise KeyError(f"planning scene: unknown joint(s) {sorted(unknown)}")
        self._positions.update({k: float(v) for k, v in positions.items()})
        self._apply_positions(self._positions)

    def set_obstacles(self, cloud: FloatArray, *, exclude: FloatArray | None = None) -> int:
        """Replace the perceived obstacles by the height-map boxes of ``cloud`` (N, 3), world, m.

        ``exclude`` (M, 3) world points free the cells holding them (e.g. the target surface the
        nozzle must touch, or the held object's own points). Returns the number of boxes.
        """
        self.clear_obstacles()
        return self.add_obstacles(cloud, exclude=exclude)

    def add_obstacles(self, cloud: FloatArray, *, name: str = OBSTACLES, exclude: FloatArray | None = None) -> int:
        """Add the height-map boxes of ``cloud`` (N, 3), world, m, as obstacles named ``name``; the others stay.

        Collision reports name these boxes ``name`` (``"mico_link_finger_1–object 3"``), so a caller
        that adds each perceived object under its own name learns which one a state touches.
        Adding under a name already present adds to that group. ``exclude`` as for :meth:`set_obstacles`.
        Returns the number of boxes added.

        Raises:
            ValueError: ``name`` is empty, the robot's, or another static body's (``table``, ``bin``,
                ``attached``, a fixed obstacle's).
        """
        reserved = {self.model.name, *STATIC_NAMES, *(box.name for box in self.workspace.obstacles)} - {OBSTACLES}
        if not name or name in reserved:
            raise ValueError(f"planning scene: obstacles cannot be named {name!r} (taken: {', '.join(sorted(reserved))})")
        boxes = height_map_boxes(
            cloud,
            cell_m=self.obstacle_cell_m,
            floor_z=self.workspace.table.top_z,
            margin_m=self.margin_m,
            exclude=exclude,
            height_step_m=OBSTACLE_HEIGHT_STEP_M,
        )
        created = _create_box_bodies(self.client, boxes)
        for body, _ in created:
            self._obstacle_bodies.append(body)
            self._body_names[body] = name
        return len(boxes)

    def remove_obstacles(self, name: str) -> None:
        """Remove the obstacles named ``name`` (no-op when there are none)."""
        for body in [b for b in self._obstacle_bodies if self._body_names.get(b) == name]:
            p.removeBody(body, physicsClientId=self.client)
            self._body_names.pop(body, None)
            self._obstacle_bodies.remove(body)

    def clear_obstacles(self) -> None:
        """Remove the perceived obstacles' bodies."""
        for body in self._obstacle_bodies:
            p.removeBody(body, physicsClientId=self.client)
            self._body_names.pop(body, None)
        # The shapes stay: pybullet refuses removeCollisionShape on a shape a removed maximal-coordinate body
        # used ("it is used"), so each update leaks its ~30 compound shapes (a few kB) until close().
        self._obstacle_bodies = []

    def attach(self, arm: str, half_extents: FloatArray, tool_T_object: FloatArray) -> None:  # noqa: N803 - frame names
        """Hold a box of ``half_extents`` (3,) m at ``tool_T_object`` (4x4, in the arm's tool frame).

        The box moves with the tool and is checked against everything but the links rigidly carrying
        the tool (the nozzle it hangs on). Replaces a box already held.
        """
        self.detach()
        info = self._arms[arm]
        half = np.asarray(half_extents, dtype=np.float64).reshape(3)
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half.tolist(), physicsClientId=self.client)
        # A small mass makes it a dynamic body, so its pairs with the static bodies are tested.
        body = int(p.createMultiBody(baseMass=0.01, baseCollisionShapeIndex=shape, useMaximalCoordinates=True, physicsClientId=self.client))
        p.setCollisionFilterGroupMask(body, -1, _GROUP_MOVING, _MASK_MOVING, physicsClientId=self.client)
        for link in info.rigid_tool_links:
            p.setCollisionFilterPair(body, self.robot, -1, link, 0, physicsClientId=self.client)
        self._body_names[body] = "attached"
        self._attached = _Attached(body, arm, info.tool_link, np.array(tool_T_object, dtype=np.float64))

    def detach(self) -> None:
        """Drop the held box (no-op when nothing is held)."""
        if self._attached is not None:
            # Re-enable the pairs first: Bullet keeps the disabled pair on the robot's link by object pointer,
            # and the next body created (an obstacle) may reuse the removed box's memory and inherit it.
            for link in self._arms[self._attached.arm].rigid_tool_links:
                p.setCollisionFilterPair(self._attached.body, self.robot, -1, link, 1, physicsClientId=self.client)
            p.removeBody(self._attached.body, physicsClientId=self.client)
            self._body_names.pop(self._attached.body, None)
            self._attached = None

    # ------------------------------------------------------------------ checks

    def _select_arm(self, arm: str) -> None:
        """Put the links ``arm`` moves in the moving group and the rest of the robot in the fixed one (when the arm changes)."""
        if self._active_arm == arm:
            return
        moving = self._arms[arm].moving_links
        for link in self._link_names:
            group, mask = (_GROUP_MOVING, _MASK_MOVING) if link in moving else (_GROUP_FIXED, _MASK_FIXED)
            p.setCollisionFilterGroupMask(self.robot, link, group, mask, physicsClientId=self.client)
        self._active_arm = arm

    def _set_arm(self, arm: str, q: FloatArray) -> _ArmInfo:
        self._select_arm(arm)
        info = self._arms[arm]
        # One call for all joints: resetJointState costs ~3 us per call, as much as the collision pass.
        p.resetJointStatesMultiDof(self.robot, info.joint_indices, [[v] for v in q.tolist()], physicsClientId=self.client)
        if self._attached is not None:
            state = p.getLinkState(self.robot, self._attached.tool_link, computeForwardKinematics=True, physicsClientId=self.client)
            tool_pose = np.eye(4)  # world_T_tool
            tool_pose[:3, :3] = np.reshape(p.getMatrixFromQuaternion(state[5]), (3, 3))
            tool_pose[:3, 3] = state[4]
            pose = tool_pose @ self._attached.tool_T_object
            p.resetBasePositionAndOrientation(self._attached.body, _xyz(pose[:3, 3]), _matrix_quaternion(pose[:3, :3]), physicsClientId=self.client)
        return info

    def _contacts(self) -> list[tuple[int, int, int, int]]:
        """(bodyA, linkA, bodyB, linkB) of the penetrating contacts: all involve the moving arm or the held box (see the groups)."""
        p.performCollisionDetection(physicsClientId=self.client)
        return [(c[1], c[3], c[2], c[4]) for c in p.getContactPoints(physicsClientId=self.client) if c[8] < 0.0]

    def _in_collision(self) -> bool:
        p.performCollisionDetection(physicsClientId=self.client)
        return any(c[8] < 0.0 for c in p.getContactPoints(physicsClientId=self.client))

    def _rank(self, body: int) -> int:
        if body == self.robot:
            return 0
        return 1 if self._attached is not None and body == self._attached.body else 2

    def _name(self, body: int, link: int) -> str:
        if body == self.robot:
            return self._link_names[link]
        return self._body_names.get(body, f"body{body}")

    def _q(self, arm: str, q: FloatArray) -> FloatArray:
        arr = np.asarray(q, dtype=np.float64).reshape(-1)
        if len(arr) != len(self._arms[arm].joint_indices):
            raise ValueError(f"planning scene: arm {arm!r} has {len(self._arms[arm].joint_indices)} joints, got q of shape {np.shape(q)}")
        return arr

    def within_limits(self, arm: str, q: FloatArray) -> bool:
        """True when ``q`` (J,) is inside the arm's joint limits."""
        info = self._arms[arm]
        arr = self._q(arm, q)
        return not bool(((arr < info.lower - 1e-9) | (arr > info.upper + 1e-9)).any())

    def is_valid(self, arm: str, q: FloatArray) -> bool:
        """True when the robot with ``arm`` at ``q`` (J,) is inside the limits and collision-free (see the module docstring)."""
        arr = self._q(arm, q)
        info = self._arms[arm]
        if ((arr < info.lower - 1e-9) | (arr > info.upper + 1e-9)).any():
            return False
        self._set_arm(arm, arr)
        return not self._in_collision()

    def collisions(self, arm: str, q: FloatArray) -> list[str]:
        """The colliding pairs at ``q`` (J,), e.g. ``"RARM_JOINT3_Link–obstacles"``, sorted; a joint out of its limits is named too."""
        info = self._arms[arm]
        arr = self._q(arm, q)
        reasons = [
            f"{name} out of limits ({value:.3f} not in [{lo:.3f}, {hi:.3f}])"
            for name, value, lo, hi in zip(self.model.arms[arm].joints, arr, info.lower, info.upper, strict=True)
            if not lo - 1e-9 <= value <= hi + 1e-9
        ]
        self._set_arm(arm, arr)
        pairs = set()
        for a, la, b, lb in self._contacts():
            # The moving side first: the robot, then the held box, then the world.
            (_, first), (_, second) = sorted([(self._rank(a), self._name(a, la)), (self._rank(b), self._name(b, lb))], key=lambda x: x[0])
            pairs.add(f"{first}{PAIR_SEPARATOR}{second}")
        return reasons + sorted(pairs)

    def check_path(self, arm: str, path: FloatArray, max_step_rad: float = 0.02) -> int | None:
        """Index i of the first segment ``path[i] -> path[i + 1]`` with an invalid state, or None when all are valid.

        ``path`` is (N, J); each segment is checked at evenly spaced states at most ``max_step_rad``
        apart per joint, both ends included. A single-row path is its one state (index 0 if invalid).
        """
        rows = np.asarray(path, dtype=np.float64)
        if rows.ndim != 2 or len(rows) == 0:
            raise ValueError(f"check_path: path must be (N, J), got shape {rows.shape}")
        if not self.is_valid(arm, rows[0]):
            return 0
        for i in range(len(rows) - 1):
            a, b = rows[i], rows[i + 1]
            steps = max(1, math.ceil(float(np.max(np.abs(b - a))) / max_step_rad))
            for k in range(1, steps + 1):
                if not self.is_valid(arm, a + (b - a) * (k / steps)):
                    return i
        return None

    def plan(
        self, arm: str, start: FloatArray, goal: FloatArray, *, planner: str = "RRTConnect", timeout_s: float = 1.0, seed: int = 0
    ) -> PlanResult:
        """A joint-space plan of ``arm`` from ``start`` to ``goal`` (J,) rad in this scene: :func:`.motion.plan_joint_path` on :meth:`is_valid` and the arm's limits."""
        from clutterbt.skills.core.planning.motion import plan_joint_path  # noqa: PLC0415 - ompl loads with the first plan

        info = self._arms[arm]
        return plan_joint_path(lambda q: self.is_valid(arm, q), start, goal, info.lower, info.upper, planner=planner, timeout_s=timeout_s, seed=seed)

    def checked_cartesian(
        self, arm: str, q: FloatArray, tool_poses: Sequence[FloatArray] | FloatArray, thin_tol_rad: float
    ) -> tuple[FloatArray | None, str]:
        """The thinned joint path (N, J) whose tool follows ``tool_poses`` (world 4x4) from ``q``, valid in this scene; else (None, why).

        :func:`.kinematics.cartesian_path`, then :func:`.paths.thin_path` (fewer rest-to-rest vias), then
        :meth:`check_path`; the reason names the first colliding pair.
        """
        from clutterbt.skills.core.planning.kinematics import cartesian_path  # noqa: PLC0415
        from clutterbt.skills.core.planning.paths import thin_path  # noqa: PLC0415

        result = cartesian_path(self.model, arm, q, list(tool_poses))
        if result.path is None:
            return None, result.reason
        path = thin_path(result.path, thin_tol_rad)
        bad = self.check_path(arm, path)
        if bad is not None:
            hits = self.collisions(arm, path[min(bad + 1, len(path) - 1)])
            return None, f"collides ({', '.join(hits[:3]) or 'between waypoints'})"
        return path, ""

    @property
    def obstacle_bodies(self) -> tuple[int, ...]:
        """Body ids of the perceived obstacles (empty before :meth:`set_obstacles`)."""
        return tuple(self._obstacle_bodies)

    @property
    def obstacle_names(self) -> tuple[str, ...]:
        """The names of the perceived obstacles' groups now, in the order they were added (``("obstacles",)`` after :meth:`set_obstacles`)."""
        return tuple(dict.fromkeys(self._body_names[b] for b in self._obstacle_bodies))


OBSTACLE_HEIGHT_STEP_M = 0.004
"""Obstacle columns' heights are rounded up to this, m: finer than the 1 cm cells (measured: with 1 cm
steps a neighbour's rounded-up column blocked most suction descents onto 30 mm faces)."""

STATIC_NAMES: tuple[str, ...] = ("table", "bin", OBSTACLES, "attached")
"""The names collision reports give the scene's own bodies; a fixed obstacle may not take one."""
