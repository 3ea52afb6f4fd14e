"""Placing a held object aside (paper A, Sec. IV-A: "the robot puts it at a place different from the container").

:func:`plan_place_aside` moves the held object to a free spot on the table beside the bin (the table and the
container of the planning scene's workspace):

- spots: a grid on the table on the suction arm's side of the bin (:func:`aside_spots`), at least
  ``min_spacing_m`` from every spot already used (the caller passes them: the planner keeps no
  state); the first free spot that plans is taken;
- transfer: (a straight rise out of the pile when the held box starts among its neighbours, then)
  OMPL from the current joints to the nozzle pointing down over the spot, with the held
  object modelled as a box hanging from the nozzle (:meth:`.scene.PlanningScene.attach`), its
  bottom ``drop_m`` above the table;
- lower/retreat: the release itself is the tree's (``SetSuction`` off); then ``retreat`` straight up.

Frames: world (z up; the table top at the workspace's ``top_z``), metres, radians.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from clutterbt.backends.workspace import BinGeometry, TableGeometry
from clutterbt.skills.core.planning.commands import ArmMotion, PlanFailure
from clutterbt.skills.core.planning.kinematics import arm_chain, cartesian_path, linear_tool_path, solve_ik
from clutterbt.skills.core.planning.paths import thin_path
from clutterbt.skills.core.planning.scene import PlanningScene
from clutterbt.skills.core.planning.timing import timed_motion
from numpy.typing import NDArray

__all__ = ["PlaceParams", "PlacePlan", "aside_spots", "plan_place_aside"]

FloatArray = NDArray[np.float64]

UP: FloatArray = np.array([0.0, 0.0, 1.0])
"""World +z."""


@dataclass(frozen=True)
class PlaceParams:
    """Thresholds of :func:`plan_place_aside`.

    Attributes:
        side: +1 for spots at +y of the bin (left arm's side), -1 at -y (HIRO's right, suction arm).
        gap_m: spots start this far outside the bin's rim, m.
        pitch_m: grid spacing of the spots, m.
        rows, columns: the grid's size (columns along x, rows outwards in y).
        min_spacing_m: a spot this close to a used one is not free, m.
        drop_m: the held object's bottom is released this high above the table, m.
        retreat_m: straight up after the release, m.
        raise_m: straight up first when the held box starts in collision, m.
        holding_scale: velocity and acceleration scale of the transfer (it carries the object).
        planner, timeout_s, seed: OMPL's, for the transfer.
    """

    side: int = -1
    gap_m: float = 0.06
    pitch_m: float = 0.08
    rows: int = 2
    columns: int = 4
    min_spacing_m: float = 0.07
    drop_m: float = 0.01
    retreat_m: float = 0.08
    raise_m: float = 0.10
    holding_scale: float = 0.5
    planner: str = "RRTConnect"
    timeout_s: float = 1.0
    seed: int = 0


@dataclass(frozen=True)
class PlacePlan:
    """A planned put-aside.

    Attributes:
        spot: (3,) world point on the table under the object's centre, m.
        transfer: from the current joints to the release pose.
        retreat: straight up after the release.
        tried: spots tried before, with why each failed.
    """

    spot: FloatArray
    transfer: ArmMotion
    retreat: ArmMotion
    tried: tuple[str, ...] = field(default_factory=tuple)


def aside_spots(container: BinGeometry, table: TableGeometry, params: PlaceParams = PlaceParams()) -> list[FloatArray]:
    """(3,) points on the table top beside ``container``, world, m, nearest first, kept 5 cm inside the table's edges."""
    cx, cy = container.center_xy
    y0 = cy + params.side * (container.rim_radius + params.gap_m)
    spots: list[FloatArray] = []
    for r in range(params.rows):
        for c in range(params.columns):
            x = cx + (c - (params.columns - 1) / 2.0) * params.pitch_m
            y = y0 + params.side * r * params.pitch_m
            if bool(table.on_top(np.array([[x, y]]), margin=0.05)[0]):
                spots.append(np.array([x, y, table.top_z]))
    return spots


def plan_place_aside(
    scene: PlanningScene,
    cloud: FloatArray,
    held_extent: Sequence[float] | FloatArray,
    q_start: Sequence[float] | FloatArray,
    used: Sequence[Sequence[float]] = (),
    *,
    held_points: FloatArray | None = None,
    arm: str = "right",
    params: PlaceParams = PlaceParams(),
) -> PlacePlan | PlanFailure:
    """Plan putting the held object down at a free spot beside the bin (module docstring).

    Args:
        scene: the planning scene; the spots are beside its workspace's container, on its table.
        cloud: (N, 3) the perceived cloud (world, m): obstacles of the transfer.
        held_extent: (3,) the held object's estimated size, m; its largest side hangs below the nozzle
            (a conservative box: the true grip is unknown).
        q_start: (J,) the arm's current joints, rad.
        used: spots (x, y, z) already used by earlier put-asides.
        held_points: (K, 3) the held object's own points in ``cloud`` (not obstacles of its own transfer).
        arm: the suction arm.
        params: thresholds.

    Returns:
        A :class:`PlacePlan`, or a :class:`PlanFailure` (also when the workspace has no container to put things beside).
    """
    container = scene.workspace.container
    if container is None:
        return PlanFailure("place aside: the workspace has no container, so no spot beside one to put the object on")
    chain = arm_chain(scene.model, arm)
    q0 = np.asarray(q_start, dtype=np.float64).reshape(chain.dof)
    size = float(np.max(np.asarray(held_extent, dtype=np.float64)))
    half = np.full(3, max(size, 0.02) / 2.0)
    tool_t_object = np.eye(4)
    tool_t_object[2, 3] = half[2]  # the tool's +z points out of the nozzle, into the object
    used_xy = np.asarray([u[:2] for u in used], dtype=np.float64).reshape(-1, 2)
    tried: list[str] = []
    scene.set_obstacles(cloud, exclude=held_points)
    raise_path: FloatArray | None = None
    scene.attach(arm, half, tool_t_object)
    if not scene.is_valid(arm, q0):
        # Just lifted out of the pile, the conservative held box still overlaps its neighbours'
        # columns: rise straight up first (the object comes out the way it went in), arm-only check.
        scene.detach()
        up = cartesian_path(scene.model, arm, q0, linear_tool_path(chain.fk(q0), UP, params.raise_m, 0.01)[1:], chain=chain)
        if up.path is None or scene.check_path(arm, up.path) is not None:
            return PlanFailure(f"place aside: cannot rise {params.raise_m * 100:.0f} cm out of the pile ({up.reason or 'collides'})")
        raise_path = thin_path(up.path)
        q0 = raise_path[-1]
        scene.attach(arm, half, tool_t_object)
    try:
        for spot in aside_spots(container, scene.workspace.table, params):
            tag = f"spot ({spot[0]:.2f}, {spot[1]:.2f})"
            if len(used_xy) and float(np.min(np.linalg.norm(used_xy - spot[:2], axis=1))) < params.min_spacing_m:
                continue
            pose = np.diag([1.0, -1.0, -1.0, 1.0])  # nozzle straight down
            pose[:3, 3] = spot + np.array([0.0, 0.0, params.drop_m + 2.0 * half[2]])
            ik = solve_ik(scene.model, arm, pose, q0, chain=chain, seed=params.seed, free_axis_rotation=True)
            if ik.q is None:
                tried.append(f"{tag}: out of reach")
                continue
            if not scene.is_valid(arm, ik.q):
                tried.append(f"{tag}: release pose in collision ({', '.join(scene.collisions(arm, ik.q)[:3])})")
                continue
            transfer = scene.plan(arm, q0, ik.q, planner=params.planner, timeout_s=params.timeout_s, seed=params.seed)
            if transfer.path is None:
                tried.append(f"{tag}: transfer {transfer.reason}")
                continue
            up = cartesian_path(scene.model, arm, ik.q, linear_tool_path(chain.fk(ik.q), UP, params.retreat_m, 0.01)[1:], chain=chain)
            if up.path is None:
                tried.append(f"{tag}: retreat {up.reason}")
                continue
            path = transfer.path if raise_path is None else np.vstack([raise_path, transfer.path[1:]])
            return PlacePlan(
                spot=spot,
                transfer=timed_motion(scene.model, arm, path, "transfer", params.holding_scale),
                retreat=timed_motion(scene.model, arm, thin_path(up.path), "retreat"),
                tried=tuple(tried),
            )
    finally:
        scene.detach()
    return PlanFailure(f"place aside: no free, reachable spot beside the bin ({len(tried)} tried)", tuple(tried))
