"""Paper B's relocation node: ``PlanRelocation`` — where the held obstacle goes, and the motions that put it there.

The placement policy (``apf``, the paper's; ``random`` and ``nearest``, the baselines;
:mod:`~clutterbt.skills.clear_then_grasp.relocation.placement`) ranks the free cells of the table;
the node plans putting the held obstacle down at each in turn
(:func:`~clutterbt.skills.clear_then_grasp.grasp.motions.plan_place`) and takes the first that
plans. So the spot is the policy's best cell *among those the arm can reach and place on without
collision* — paper B's "within the operation space of the robotic arm" — and the planner is asked
only about the cells it needs. Cells beyond the arm's reach (:data:`REACH_M` from its base) are
left out before any planning, as a cheap first veto; a place the inverse kinematics cannot reach
narrows that reach for the rest of the search
(:class:`~clutterbt.skills.clear_then_grasp.relocation.placement.ReachBounds`), so a tall obstacle,
held at its top and placed with the hand that high, is not tried at `max_tries` cells around an
unreachable minimum (12 such cells were what a 27 cm box got before) but at the best ones the arm
can reach.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from clutterbt.backends.types import JointTrajectory
from clutterbt.executive.loading.ptypes import one_of
from clutterbt.executive.runlog import verbatim
from clutterbt.skills.clear_then_grasp.nodes.grasp import _GraspPlanner
from clutterbt.skills.clear_then_grasp.types import TableEstimate
from clutterbt.skills.core.planning.commands import PlanFailure
from py_trees.common import Status
from py_trees.ports import PortInformation

if TYPE_CHECKING:
    from clutterbt.skills.clear_then_grasp.relocation.placement import Relocation

__all__ = ["REACH_M", "PlanRelocation"]

REACH_M: tuple[float, float] = (0.25, 0.66)
"""Cells whose centre is nearer the arm's base than the first or farther than the second are not
tried, m: the MICO2 reaches the table top-down to ~0.52 m and with tilted grasps to ~0.62-0.66 m
(measured with the grasp planner, docs/clear_then_grasp.md), and nearer than ~0.25 m its own links
are in the way."""


class PlanRelocation(_GraspPlanner):
    """Chooses where the held obstacle goes by `policy` and plans it: `carry`, `lower`, `retreat` and the chosen `spot` (paper B, Sec. III).

    The policy ranks the free table cells (apf: the potential field's total, Eq. 1-3, ties by
    distance; nearest; random); the first of at most `max_tries` that the arm can carry the object
    to, lower and let go of without collision is taken. FAILURE "no placement spot: ..." when none
    of them plans.
    """

    INPUT_PORTS = {
        "estimate": PortInformation(TableEstimate, description="the perceived table before the grasp (the held object where it stood)"),
        "grasp": PortInformation(object, description="the GraspPlan holding the obstacle (PlanGrasp's grasp)"),
        "policy": PortInformation(
            one_of("apf", "random", "nearest"), required=False, default_value="apf", description="apf (the paper's), random or nearest"
        ),
        "arm": PortInformation(str, description="the arm holding it"),
        "max_tries": PortInformation(int, required=False, default_value=12, description="most cells planned, in the policy's order"),
        "seed": PortInformation(int, required=False, default_value=0, description="seeds the random policy, IK restarts and OMPL"),
    }
    OUTPUT_PORTS = {
        "carry": PortInformation(JointTrajectory, description="current joints -> above the spot, holding the object"),
        "lower": PortInformation(JointTrajectory, description="straight down to the release"),
        "retreat": PortInformation(JointTrajectory, description="after the release, straight back"),
        "spot": PortInformation(list, description="where the object's centre goes: [x, y], world, m"),
    }

    def update(self) -> Status:
        from clutterbt.skills.clear_then_grasp.grasp.motions import plan_place  # noqa: PLC0415 - planning loads pybullet/ompl when used
        from clutterbt.skills.clear_then_grasp.relocation.apf import PlacementGrid  # noqa: PLC0415
        from clutterbt.skills.clear_then_grasp.relocation.placement import ReachBounds, ranked_spots, relocate  # noqa: PLC0415

        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        grasp = self.held_grasp()
        if isinstance(grasp, str):
            return self.fail(grasp)
        estimate: TableEstimate = self.get_input("estimate")
        held = next((o for o in estimate.objects if o.id == grasp.object_id), None)
        if held is None:
            return self.fail(f"the held object {grasp.object_id} is not in the estimate")
        policy = str(self.get_input("policy"))
        seed = int(self.get_input("seed"))
        base = np.asarray(self.backend.description.base_pose, dtype=np.float64)[:2, 3]

        def reachable(cells: np.ndarray) -> np.ndarray:
            r = np.linalg.norm(cells - base, axis=1)
            return np.asarray((r >= REACH_M[0]) & (r <= REACH_M[1]), dtype=bool)

        grid = PlacementGrid.over_table(self.backend.workspace.table)
        relocation = relocate(policy, grid, held, estimate.objects, target=estimate.target, valid=reachable, seed=seed)  # type: ignore[arg-type]
        max_tries = int(self.get_input("max_tries"))
        spots = ranked_spots(relocation, int(relocation.free.sum()), seed=seed)
        if not spots:
            return self.fail(f"no placement spot: no free cell on the table within the arm's reach for object {held.id}")
        scene = self.planning_scene()
        tried: list[str] = []
        bounds = ReachBounds.annulus(*REACH_M)
        for spot in spots:
            radius = float(np.linalg.norm(spot.xy - base))
            if not bounds.admits(radius):
                continue
            if len(tried) >= max_tries:
                break
            plan = plan_place(scene, estimate, grasp, spot.xy, self.arm_q(arm), arm=arm, hand_open=self.hand_open(), params=self.params())
            if isinstance(plan, PlanFailure):
                tried.append(plan.reason)
                if plan.out_of_reach:
                    bounds = bounds.narrowed(radius)
                continue
            self.set_output("carry", plan.carry.trajectory)
            self.set_output("lower", plan.lower.trajectory)
            self.set_output("retreat", plan.retreat.trajectory)
            self.set_output("spot", [float(v) for v in spot.xy])
            self._report(relocation, spot.xy, len(tried))
            self.feedback_message = f"object {held.id} to ({spot.xy[0]:.3f}, {spot.xy[1]:.3f}) by {policy}, {spot.distance_m * 100:.0f} cm away" + (
                f" ({len(tried)} better cells did not plan)" if tried else ""
            )
            return Status.SUCCESS
        self.emit("plan_failed", reason="no placement spot", attempts=tried)
        if not tried:
            return self.fail(f"no placement spot: no free cell by {policy} within the arm's reach for object {held.id}")
        return self.fail(f"no placement spot: none of the {len(tried)} best free cells by {policy} can be reached and placed on ({tried[0]})")

    def _report(self, relocation: Relocation, xy: np.ndarray, skipped: int) -> None:
        """A ``relocation_plan`` event (and, when the run keeps pictures, the field's map) for the run report."""
        field = relocation.field
        path = self.write_artifact("field.png", _field_png(relocation, xy)) if self.records_artifacts else None
        x0, x1, y0, y1 = field.grid.bounds
        self.emit(
            "relocation_plan",
            object=relocation.obstacle,
            policy=relocation.policy,
            spot=verbatim([round(float(v), 4) for v in xy]),
            origin=verbatim([round(float(v), 4) for v in field.origin]),
            total=round(float(field.total[field.grid.cell_of(xy)]), 5),
            skipped=skipped,
            free_cells=int(relocation.free.sum()),
            image=path,
            bounds=verbatim([x0, x1, y0, y1]),
        )


def _field_png(relocation: Relocation, xy: np.ndarray, scale: int = 4) -> bytes:
    """The total potential (Eq. 3) over the table as a colour map, cells not free greyed, the obstacle's origin and the spot marked (PNG).

    Drawn as the overhead camera sees the table: +x (away from the robot) up, +y (the robot's left) left.
    """
    import cv2  # noqa: PLC0415 - only when the run keeps pictures

    field = relocation.field
    total = field.total
    low, high = float(total.min()), float(total.max())
    norm = (np.clip((total - low) / max(high - low, 1e-12), 0.0, 1.0) * 255.0).astype(np.uint8)
    image = cv2.applyColorMap(norm, cv2.COLORMAP_VIRIDIS)
    image[~relocation.free] = (0.35 * image[~relocation.free] + 0.65 * 128).astype(np.uint8)
    image = np.ascontiguousarray(image.transpose(1, 0, 2)[::-1, ::-1])  # field [y, x] -> picture rows along -x, columns along -y

    def pixel(point: np.ndarray) -> tuple[int, int]:
        row, col = field.grid.cell_of(point)  # (y index, x index)
        ny, nx = field.grid.shape
        return ((ny - 1 - row) * scale + scale // 2, (nx - 1 - col) * scale + scale // 2)

    image = cv2.resize(image, (image.shape[1] * scale, image.shape[0] * scale), interpolation=cv2.INTER_NEAREST)
    cv2.circle(image, pixel(np.asarray(field.origin)), 2 * scale, (60, 60, 255), -1)
    cv2.drawMarker(image, pixel(np.asarray(xy)), (255, 255, 255), cv2.MARKER_STAR, 6 * scale, 2)
    ok, data = cv2.imencode(".png", image)
    return bytes(data) if ok else b""
