"""Joint-space motion planning with OMPL, on a plain validity function.

The planner sees plain functions, in the pybullet-planning style: ``is_valid(q) -> bool`` for a
configuration ``q`` (J,) in the arm's joint order (rad, or m for prismatic joints). It knows nothing
of the collision world behind it (:mod:`.scene` provides one: ``lambda q: scene.is_valid(arm, q)``),
so it is testable with a toy world of a few lines.

:func:`plan_joint_path` returns a :class:`PlanResult`: a piecewise-linear joint path (N, J) whose
every segment has been checked with ``is_valid`` at ``resolution_rad``, or a one-line reason. Time it
with :func:`clutterbt.skills.core.planning.timing.time_path`, which stays on this polyline.

The steps, and why:

1. Argument errors (shapes, NaN, empty limits, an unknown planner) raise :class:`ValueError`: they
   are the caller's bugs. Problems with the *query* (start/goal outside the limits or in collision)
   are quick failures with a reason, before OMPL is involved.
2. Fast path: if the straight line start -> goal is valid (checked at ``resolution_rad``), it is
   returned as a two-waypoint path without calling OMPL (``planner == "straight-line"``). Most moves
   in a cleared workspace are like this, and a sampling planner would only add detours.
3. OMPL plans in a ``RealVectorStateSpace`` bounded by the joint limits. Its motion validator checks
   segments at a fraction of the space's maximum extent; ``resolution_rad`` is converted to that
   fraction. An approximate solution is a failure (it does not reach the goal).
4. The solution is simplified (one ``PathSimplifier.ropeShortcutPath`` and a ``reduceVertices``:
   fewer vias matter, because the timing stops at every via), then every segment is re-checked
   densely with ``is_valid`` — the simplifier's output is not trusted blindly. If the simplified path
   fails the re-check, the raw (also re-checked) solution is used instead.

OMPL's random generator and log level are process-wide: :func:`plan_joint_path` seeds it (``seed``)
before it creates any OMPL object, so the same query with the same seed gives the same path, and sets
the log level to none. The nanobind bindings print "leaked" lines at interpreter exit; they are
harmless. States are read by index (``s[i]``), never iterated (iterating a state segfaults in
OMPL 2.0's Python bindings, and indices are unchecked).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["PLANNERS", "STRAIGHT_LINE", "PlanResult", "first_invalid_segment", "plan_joint_path"]

FloatArray = NDArray[np.float64]
ValidityFn = Callable[[FloatArray], bool]

#: The OMPL geometric planners selectable by name (all of OMPL 2.0's Python ``ompl.geometric``
#: planners that plan from one start state to one goal state). RRTConnect, RRT, KPIECE1, BKPIECE1 and
#: LBKPIECE1 stop at their first solution; the asymptotically optimal ones (RRTstar, InformedRRTstar,
#: SORRTstar, PRMstar, BITstar, AORRTC, FMT, BFMT) and PRM keep improving it until ``timeout_s``.
#: OMPL 2.0's Python bindings do not expose BiTRRT.
PLANNERS: tuple[str, ...] = (
    "RRTConnect",
    "RRT",
    "RRTstar",
    "InformedRRTstar",
    "SORRTstar",
    "PRM",
    "PRMstar",
    "KPIECE1",
    "BKPIECE1",
    "LBKPIECE1",
    "BITstar",
    "AORRTC",
    "FMT",
    "BFMT",
)

#: ``PlanResult.planner`` when the straight line start -> goal was valid and OMPL was not called.
STRAIGHT_LINE = "straight-line"


@dataclass(frozen=True)
class PlanResult:
    """The outcome of one planning query.

    Attributes:
        path: (N, J) waypoints, rad (m for prismatic joints), in the query's joint order, from the
            start to the goal exactly (N >= 2); every straight segment between consecutive waypoints
            was checked valid at the query's resolution. ``None`` on failure.
        reason: why it failed, one line; empty on success.
        planner: the planner that produced the path (an entry of :data:`PLANNERS`), or
            :data:`STRAIGHT_LINE` for the fast path; the requested planner on failure.
        planning_time_s: wall time of the whole query, seconds (checks, planning, simplification).
    """

    path: FloatArray | None
    reason: str
    planner: str
    planning_time_s: float

    @property
    def ok(self) -> bool:
        """Whether a path was found."""
        return self.path is not None


def first_invalid_segment(is_valid: ValidityFn, path: FloatArray, resolution_rad: float) -> int | None:
    """Index k of the first segment path[k] -> path[k + 1] with an invalid configuration, or None.

    Every waypoint is checked, and between consecutive waypoints the straight segment is sampled
    evenly so that consecutive checks are at most ``resolution_rad`` apart (Euclidean norm in joint
    space, so no joint moves more than that between two checks). An invalid single waypoint (N = 1)
    is reported as segment 0.

    Args:
        is_valid: the validity function, called with (J,) configurations.
        path: (N, J) waypoints.
        resolution_rad: the largest distance between two checked configurations, > 0.
    """
    if not is_valid(path[0].copy()):
        return 0
    for k in range(len(path) - 1):
        a, b = path[k], path[k + 1]
        steps = max(1, math.ceil(float(np.linalg.norm(b - a)) / resolution_rad))
        for i in range(1, steps + 1):
            q = b.copy() if i == steps else a + (b - a) * (i / steps)
            if not is_valid(q):
                return k
    return None


def _vector(name: str, value: Any, dim: int | None) -> FloatArray:
    array = np.asarray(value, dtype=np.float64)
    if array.ndim != 1 or (dim is not None and array.shape != (dim,)):
        expected = "(J,)" if dim is None else f"({dim},)"
        raise ValueError(f"{name} must have shape {expected}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {array.tolist()}")
    return array


def _outside(q: FloatArray, lower: FloatArray, upper: FloatArray) -> str:
    """Empty if ``q`` is within [lower, upper], else which joint is out and by how much."""
    excess = np.maximum(q - upper, lower - q)
    j = int(np.argmax(excess))
    if excess[j] <= 0.0:
        return ""
    return f"joint {j} at {q[j]:.4f} is outside [{lower[j]:.4f}, {upper[j]:.4f}]"


def plan_joint_path(
    is_valid: ValidityFn,
    start: FloatArray,
    goal: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    *,
    planner: str = "RRTConnect",
    timeout_s: float = 1.0,
    seed: int = 0,
    resolution_rad: float = 0.02,
    simplify: bool = True,
) -> PlanResult:
    """Plan a collision-free joint-space path from ``start`` to ``goal``.

    Args:
        is_valid: ``is_valid(q) -> bool`` for a (J,) configuration (rad / m); True when the arm at
            ``q`` is collision-free. It is called with fresh arrays it may keep.
        start: (J,) start configuration (usually the measured joint positions).
        goal: (J,) goal configuration.
        lower: (J,) lower joint limits; ``lower < upper`` for every joint.
        upper: (J,) upper joint limits.
        planner: an entry of :data:`PLANNERS`.
        timeout_s: planning time budget, seconds (> 0); simplification comes on top (it is bounded
            by its own convergence, not by time, so that it is deterministic).
        seed: seeds OMPL's process-wide random generator (>= 0): the same query and seed give the
            same path. OMPL ignores seed 0, so ``seed + 1`` is passed to it.
        resolution_rad: largest joint-space distance (Euclidean, rad) between two configurations
            checked along a motion, by OMPL and by the final re-check.
        simplify: shorten the solution with OMPL's path simplifier.

    Returns:
        The path, or a failure with its reason: ``start configuration in collision``, ``goal
        configuration in collision``, ``start outside the joint limits: ...``, ``goal outside the
        joint limits: ...``, ``no path found within 1.0 s by RRTConnect``.

    Raises:
        ValueError: bad shapes, non-finite values, ``lower >= upper``, non-positive timeout or
            resolution, negative seed, or an unknown planner (the message lists :data:`PLANNERS`).
    """
    began = time.perf_counter()
    if planner not in PLANNERS:
        raise ValueError(f"unknown planner {planner!r}; choose one of {', '.join(PLANNERS)}")
    lo = _vector("lower", lower, None)
    dim = len(lo)
    if dim == 0:
        raise ValueError("lower must have at least one joint")
    hi = _vector("upper", upper, dim)
    q_start = _vector("start", start, dim)
    q_goal = _vector("goal", goal, dim)
    if np.any(lo >= hi):
        raise ValueError(f"lower must be below upper for every joint, got lower={lo.tolist()} upper={hi.tolist()}")
    if not timeout_s > 0.0 or not resolution_rad > 0.0:
        raise ValueError(f"timeout_s and resolution_rad must be > 0, got {timeout_s} and {resolution_rad}")
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")

    def failed(reason: str) -> PlanResult:
        return PlanResult(None, reason, planner, time.perf_counter() - began)

    # Cheap, clear failures first: OMPL would report them too, but only as an enum.
    if why := _outside(q_start, lo, hi):
        return failed(f"start outside the joint limits: {why}")
    if not is_valid(q_start.copy()):
        return failed("start configuration in collision")
    if why := _outside(q_goal, lo, hi):
        return failed(f"goal outside the joint limits: {why}")
    if not is_valid(q_goal.copy()):
        return failed("goal configuration in collision")

    straight = np.stack([q_start, q_goal])
    if first_invalid_segment(is_valid, straight, resolution_rad) is None:
        return PlanResult(straight, "", STRAIGHT_LINE, time.perf_counter() - began)

    raw, simplified = _solve_with_ompl(is_valid, q_start, q_goal, lo, hi, planner, timeout_s, seed, resolution_rad, simplify)
    if raw is None:
        return failed(f"no path found within {timeout_s} s by {planner}")
    for candidate in (simplified, raw):
        if candidate is None:
            continue
        # OMPL's end states are copies of ours up to rounding; make the path end exactly there.
        candidate[0], candidate[-1] = q_start, q_goal
        if first_invalid_segment(is_valid, candidate, resolution_rad) is None:
            return PlanResult(candidate, "", planner, time.perf_counter() - began)
    return failed(f"the path found by {planner} failed the dense re-check at {resolution_rad} rad")


def _solve_with_ompl(
    is_valid: ValidityFn,
    start: FloatArray,
    goal: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    planner: str,
    timeout_s: float,
    seed: int,
    resolution_rad: float,
    simplify: bool,
) -> tuple[FloatArray | None, FloatArray | None]:
    """Run OMPL: the raw exact solution (N, J) and its simplification (None if not asked), or (None, None)."""
    # Heavy, and its bindings print at exit: imported when planning, not with this module.
    from ompl import base as ob  # noqa: PLC0415
    from ompl import geometric as og  # noqa: PLC0415
    from ompl import util as ou  # noqa: PLC0415

    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    # Seed before any OMPL object exists: each RNG instance (space samplers, planners, the
    # simplifier) draws its own seed from this generator when it is created.
    ou.RNG.setSeed(seed + 1)
    dim = len(start)
    space = ob.RealVectorStateSpace(dim)
    bounds = ob.RealVectorBounds(dim)
    for j in range(dim):
        bounds.setLow(j, float(lower[j]))
        bounds.setHigh(j, float(upper[j]))
    space.setBounds(bounds)

    setup = og.SimpleSetup(space)
    errors: list[BaseException] = []

    def checker(state: Any) -> bool:
        # An exception must not unwind through OMPL's C++ frames: record it, call the state
        # invalid, and re-raise after solve().
        if errors:
            return False
        try:
            return bool(is_valid(np.array([state[i] for i in range(dim)], dtype=np.float64)))
        except Exception as exc:  # noqa: BLE001 - re-raised below, outside OMPL
            errors.append(exc)
            return False

    setup.setStateValidityChecker(checker)
    info = setup.getSpaceInformation()
    # OMPL's resolution is a fraction of the space's maximum extent (the diagonal of the bounds).
    info.setStateValidityCheckingResolution(min(1.0, resolution_rad / space.getMaximumExtent()))
    start_state, goal_state = space.allocState(), space.allocState()
    for j in range(dim):
        start_state[j] = float(start[j])
        goal_state[j] = float(goal[j])
    setup.setStartAndGoalStates(start_state, goal_state)
    setup.setPlanner(getattr(og, planner)(info))

    setup.solve(float(timeout_s))
    if errors:
        raise errors[0]
    if not setup.haveExactSolutionPath():  # no solution, or an approximate one: a failure either way
        return None, None
    raw = _states(setup.getSolutionPath(), dim)
    simplified = None
    if simplify:
        # One deterministic rope shortcut and a vertex reduction, not simplifyMax: simplifyMax repeats
        # until nothing improves and cost 72 % of a bin-scene query (its validity checks); this pair
        # measured 2.4x faster per query with paths as short (clutterbt bench motion, ompl.*).
        path = setup.getSolutionPath()
        simplifier = og.PathSimplifier(info)
        simplifier.ropeShortcutPath(path)
        simplifier.reduceVertices(path)
        if errors:
            raise errors[0]
        simplified = _states(path, dim)
    return raw, simplified


def _states(path: Any, dim: int) -> FloatArray:
    """An OMPL ``PathGeometric``'s states as an (N, dim) array (read by index, never iterated)."""
    count = path.getStateCount()
    out = np.empty((count, dim), dtype=np.float64)
    for k in range(count):
        state = path.getState(k)
        for j in range(dim):
            out[k, j] = state[j]
    return out
