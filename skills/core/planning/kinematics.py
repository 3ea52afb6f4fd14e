"""Arm kinematics for planning: a lean chain FK with its Jacobian, damped-least-squares IK, Cartesian paths.

Pure numpy (no simulator). Frames and units: poses are 4x4 homogeneous ``world_T_tool`` transforms in
the world frame of :mod:`clutterbt.backends.workspace` (z up, origin on the table top, x forward),
metres and radians. Joint vectors ``q`` are ``(J,)`` float64 in the order of the arm group's joints
(``model.arms[arm].joints``, base outwards).

Why a chain of its own: :func:`clutterbt.backends.robot_model.forward_kinematics` walks the URDF tree
by joint name through dicts on every call; IK needs FK and a Jacobian tens of times per solve.
:class:`ArmChain` folds everything that does not move with the arm's joints (the base pose, the
waist and other joints at fixed positions, fixed joints) into constant transforms once, so one FK +
Jacobian costs J small matrix products. Tests cross-check it against ``forward_kinematics``.

Typical use::

    model = hiro_model()
    chain = arm_chain(model, "right")
    q0 = chain.home_q(model)
    target = chain.fk(q0) @ translation(0, 0, 0.05)      # 5 cm further along the nozzle's +z
    result = solve_ik(model, "right", target, q0)
    if result.q is None: print(result.reason)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from clutterbt.backends.robot_model import RobotModel, forward_kinematics, parse_urdf

__all__ = [
    "ArmChain",
    "CartesianPathResult",
    "IKResult",
    "arm_chain",
    "cartesian_path",
    "interpolate_poses",
    "linear_tool_path",
    "pose_error",
    "rotation_exp",
    "rotation_log",
    "solve_ik",
]

FloatArray = npt.NDArray[np.float64]


# ----------------------------------------------------------------------------------------------
# Rotation helpers (pure)
# ----------------------------------------------------------------------------------------------


def _skew(v: FloatArray) -> FloatArray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rotation_exp(rotvec: FloatArray) -> FloatArray:
    """Rotation matrix (3, 3) of the rotation vector ``rotvec`` (3,) (axis * angle, rad; Rodrigues)."""
    angle = float(np.linalg.norm(rotvec))
    if angle < 1e-12:
        return np.eye(3) + _skew(rotvec)
    k = _skew(rotvec / angle)
    result: FloatArray = np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)
    return result


def rotation_log(rotation: FloatArray) -> FloatArray:
    """Rotation vector (3,) (axis * angle, angle in [0, pi]) of the rotation matrix ``rotation`` (3, 3)."""
    cos_angle = max(-1.0, min(1.0, (float(np.trace(rotation)) - 1.0) / 2.0))
    angle = math.acos(cos_angle)
    w = np.array([rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0], rotation[1, 0] - rotation[0, 1]])
    if angle < 1e-9:
        return 0.5 * w
    if math.pi - angle < 1e-6:
        # Near pi the antisymmetric part vanishes: read the axis from the symmetric part instead.
        sym = (rotation + np.eye(3)) / 2.0
        axis = sym[:, int(np.argmax(np.diag(sym)))]
        return axis / float(np.linalg.norm(axis)) * angle
    result: FloatArray = w * (angle / (2.0 * math.sin(angle)))
    return result


def pose_error(current: FloatArray, target: FloatArray, *, free_axis_rotation: bool = False) -> tuple[FloatArray, FloatArray]:
    """Position (3,) and rotation (3,) error vectors, world frame, that take ``current`` to ``target`` (4x4 each).

    With ``free_axis_rotation`` the rotation about the tool's +z axis is free: the rotation error is
    the smallest rotation that aligns the current +z with the target's (for the suction nozzle,
    whose roll about its axis does not matter).
    """
    dp = target[:3, 3] - current[:3, 3]
    if free_axis_rotation:
        z, z_goal = current[:3, 2], target[:3, 2]
        cross = np.array([z[1] * z_goal[2] - z[2] * z_goal[1], z[2] * z_goal[0] - z[0] * z_goal[2], z[0] * z_goal[1] - z[1] * z_goal[0]])
        sin_a, cos_a = float(np.linalg.norm(cross)), float(np.dot(z, z_goal))
        angle = math.atan2(sin_a, cos_a)
        if sin_a >= 1e-12:
            return dp, cross / sin_a * angle
        # Parallel (no error) or anti-parallel (any perpendicular axis will do: take the tool's x).
        return dp, (np.zeros(3) if cos_a > 0 else current[:3, 0] * math.pi)
    return dp, rotation_log(target[:3, :3] @ current[:3, :3].T)


# ----------------------------------------------------------------------------------------------
# The arm chain
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ArmChain:
    """The kinematic chain of one arm group, with everything that does not move folded into constants.

    ``world_T_tool(q) = prefix @ (origins[0] @ motion_0(q_0)) @ ... @ (origins[J-1] @ motion(q_{J-1})) @ suffix``.

    Attributes:
        arm: the group name.
        joints: the group's joint names (J,), base outwards.
        prefix: ``world_T_parent`` of the first joint's parent link (4x4): the base pose and the
            joints before the group at the positions the chain was built with.
        origins: (J, 4, 4) ``parent_T_joint`` of each group joint, fixed joints between group joints
            folded into the following one.
        axes: (J, 3) unit joint axes in each joint's frame.
        prismatic: (J,) True for prismatic joints.
        suffix: ``lastjoint_T_tool`` (4x4): the fixed joints from the last group joint to the tool frame.
        lower: (J,) position lower limits (rad or m).
        upper: (J,) position upper limits.
    """

    arm: str
    joints: tuple[str, ...]
    prefix: FloatArray
    origins: FloatArray
    axes: FloatArray
    prismatic: npt.NDArray[np.bool_]
    suffix: FloatArray
    lower: FloatArray
    upper: FloatArray

    @property
    def dof(self) -> int:
        """Number of joints J."""
        return len(self.joints)

    def home_q(self, model: RobotModel) -> FloatArray:
        """The group's joints at ``model.home``, (J,)."""
        return np.array([model.home[name] for name in self.joints], dtype=np.float64)

    def within_limits(self, q: FloatArray, tol: float = 1e-9) -> bool:
        """True when every joint of ``q`` (J,) is inside its limits (with ``tol``)."""
        return bool(np.all(q >= self.lower - tol) and np.all(q <= self.upper + tol))

    def _local_transforms(self, q: FloatArray) -> FloatArray:
        """``parent_T_child`` (J, 4, 4) of every group joint at ``q``, computed for all joints at once.

        Rodrigues with the joint origin folded in: ``O_R @ R(q) = O_R + sin q (O_R K) + (1 - cos q) (O_R K^2)``,
        the three terms precomputed per joint (one vectorised expression instead of J small products).
        """
        rk, rk2, prism_axis, revolute = self._rk
        s = np.sin(q) * revolute
        c = (1.0 - np.cos(q)) * revolute
        local = np.empty((self.dof, 4, 4))
        local[:, :3, :3] = self.origins[:, :3, :3] + s[:, None, None] * rk + c[:, None, None] * rk2
        local[:, :3, 3] = self.origins[:, :3, 3] + (q * (1.0 - revolute))[:, None] * prism_axis
        local[:, 3] = (0.0, 0.0, 0.0, 1.0)
        return local

    @property
    def _rk(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Per-joint constants of :meth:`_local_transforms`: O_R K, O_R K^2 (J, 3, 3), O_R axis (J, 3), revolute (J,) 0/1."""
        cached: tuple[FloatArray, FloatArray, FloatArray, FloatArray] | None = self.__dict__.get("_rk_cache")
        if cached is None:
            rot = self.origins[:, :3, :3]
            k = np.stack([_skew(a) for a in self.axes])
            revolute = (~self.prismatic).astype(np.float64)
            cached = (rot @ k * revolute[:, None, None], rot @ k @ k * revolute[:, None, None], (rot @ self.axes[:, :, None])[:, :, 0], revolute)
            object.__setattr__(self, "_rk_cache", cached)  # a frozen dataclass: cache by hand
        return cached

    def _joint_frames(self, q: FloatArray) -> tuple[list[FloatArray], FloatArray]:
        """World frames (4x4) of every joint (after its motion) and the tool pose."""
        local = self._local_transforms(np.asarray(q, dtype=np.float64))
        pose = self.prefix
        frames: list[FloatArray] = []
        for i in range(self.dof):
            pose = pose @ local[i]
            frames.append(pose)
        return frames, pose @ self.suffix

    def fk(self, q: FloatArray) -> FloatArray:
        """``world_T_tool`` (4x4) at joint positions ``q`` (J,)."""
        return self._joint_frames(q)[1]

    def fk_jacobian(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``world_T_tool`` (4x4) and the geometric Jacobian (6, J): rows vx, vy, vz, wx, wy, wz (world frame)."""
        frames, tool = self._joint_frames(q)
        stacked = np.stack(frames)
        axes = (stacked[:, :3, :3] @ self.axes[:, :, None])[:, :, 0]  # (J, 3) world joint axes
        lever = tool[:3, 3] - stacked[:, :3, 3]
        jac = np.empty((6, self.dof))
        # The cross product written out: np.cross costs ~20 us per call, more than the whole FK.
        jac[0] = axes[:, 1] * lever[:, 2] - axes[:, 2] * lever[:, 1]
        jac[1] = axes[:, 2] * lever[:, 0] - axes[:, 0] * lever[:, 2]
        jac[2] = axes[:, 0] * lever[:, 1] - axes[:, 1] * lever[:, 0]
        jac[3:] = axes.T
        if self.prismatic.any():
            jac[:3, self.prismatic] = axes[self.prismatic].T
            jac[3:, self.prismatic] = 0.0
        return tool, jac


def arm_chain(model: RobotModel, arm: str, joint_positions: Mapping[str, float] | None = None) -> ArmChain:
    """Build the :class:`ArmChain` of group ``arm``.

    Args:
        model: the robot.
        arm: a key of ``model.arms``.
        joint_positions: positions of joints *outside* the group that the chain passes through
            (e.g. HIRO's CHEST_JOINT0), rad; missing ones take ``model.home``.

    Raises:
        KeyError: unknown arm.
        ValueError: the group's joints are not one serial chain to its tool frame.
    """
    group = model.arms[arm]
    tree = parse_urdf(model.urdf_path)
    chain = tree.chain(group.tool_frame)
    names = [j.name for j in chain]
    if not all(name in names for name in group.joints):
        raise ValueError(f"{model.name}: arm {arm!r}: joints {group.joints} are not all on the chain to {group.tool_frame!r}")
    first = names.index(group.joints[0])
    positions = dict(model.home)
    if joint_positions is not None:
        positions.update(joint_positions)
    prefix = model.base_pose @ forward_kinematics(model, {k: v for k, v in positions.items() if k not in group.joints}, chain[first].parent)
    origins: list[FloatArray] = []
    axes: list[FloatArray] = []
    prismatic: list[bool] = []
    pending = np.eye(4)  # fixed (or non-group) joints since the last group joint
    for joint in chain[first:]:
        if joint.name in group.joints:
            origins.append(pending @ joint.origin)
            axes.append(np.asarray(joint.axis, dtype=np.float64))
            prismatic.append(joint.type == "prismatic")
            pending = np.eye(4)
        else:
            pending = pending @ joint.transform(float(positions.get(joint.name, 0.0)) if joint.actuated else 0.0)
    if tuple(j for j in names[first:] if j in group.joints) != group.joints:
        raise ValueError(f"{model.name}: arm {arm!r}: joints {group.joints} are not in chain order")
    limits = [model.joint_limits[name] for name in group.joints]
    return ArmChain(
        arm=arm,
        joints=group.joints,
        prefix=prefix,
        origins=np.stack(origins),
        axes=np.stack(axes),
        prismatic=np.array(prismatic, dtype=bool),
        suffix=pending,
        lower=np.array([lim.lower for lim in limits]),
        upper=np.array([lim.upper for lim in limits]),
    )


# ----------------------------------------------------------------------------------------------
# Inverse kinematics
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class IKResult:
    """The outcome of :func:`solve_ik`.

    Attributes:
        q: the joint positions (J,) reaching the target within tolerance and limits, or None.
        reason: "" on success, else why it failed (one line, for error messages).
        error: (position error m, rotation error rad) of the best attempt (of ``q`` on success).
        attempts: how many starts were tried (1 = the seed itself).
    """

    q: FloatArray | None
    reason: str
    error: tuple[float, float]
    attempts: int = 1

    @property
    def ok(self) -> bool:
        """True when a solution was found."""
        return self.q is not None


def _dls_solve(
    chain: ArmChain,
    target: FloatArray,
    q0: FloatArray,
    *,
    position_tol_m: float,
    rotation_tol_rad: float,
    max_iterations: int,
    free_axis_rotation: bool,
) -> tuple[FloatArray, float, float]:
    """Levenberg-Marquardt damped least squares from ``q0``; returns (q, position error, rotation error).

    The rotation error is weighted by ``position_tol / rotation_tol`` so both tolerances weigh the same;
    the damping grows when a step makes things worse and shrinks when it helps (robust near
    singularities, quadratic near the solution). Joints are clamped to their limits every step.
    """
    weight = np.ones(6)
    weight[3:] = position_tol_m / rotation_tol_rad
    damping = 1e-3
    q = np.clip(q0, chain.lower, chain.upper)

    def evaluate(qq: FloatArray) -> tuple[FloatArray, FloatArray, float, float]:
        pose, jac = chain.fk_jacobian(qq)
        dp, dr = pose_error(pose, target, free_axis_rotation=free_axis_rotation)
        if free_axis_rotation:
            # The rotation about the tool's z is free: remove it from the Jacobian's angular rows.
            z = pose[:3, 2]
            jac[3:] -= np.outer(z, z @ jac[3:])
        return np.concatenate([dp, dr]) * weight, jac * weight[:, None], float(np.linalg.norm(dp)), float(np.linalg.norm(dr))

    err, jac, e_pos, e_rot = evaluate(q)
    cost = float(err @ err)
    checkpoint = cost
    for iteration in range(max_iterations):
        if e_pos <= position_tol_m and e_rot <= rotation_tol_rad:
            break
        if iteration % 10 == 9:
            # Stagnation (a local minimum, or pressed against a limit): a fresh start is cheaper than crawling on.
            if cost > 0.9 * checkpoint:
                break
            checkpoint = cost
        jjt = jac @ jac.T
        step = jac.T @ np.linalg.solve(jjt + damping * np.eye(6), err)
        # Limit the step so a far-away target does not swing the arm through half a turn at once.
        largest = float(np.max(np.abs(step)))
        if largest > 0.5:
            step *= 0.5 / largest
        q_new = np.clip(q + step, chain.lower, chain.upper)
        err_new, jac_new, e_pos_new, e_rot_new = evaluate(q_new)
        cost_new = float(err_new @ err_new)
        if cost_new < cost:
            q, err, jac, e_pos, e_rot, cost = q_new, err_new, jac_new, e_pos_new, e_rot_new, cost_new
            damping = max(damping * 0.3, 1e-9)
        else:
            damping *= 10.0
            if damping > 1e6:
                break  # stuck in a local minimum (or against a limit): give up this start
    return q, e_pos, e_rot


def solve_ik(
    model: RobotModel,
    arm: str,
    target: FloatArray,
    seed_q: FloatArray,
    *,
    position_tol_m: float = 1e-3,
    rotation_tol_rad: float = 1e-2,
    max_iterations: int = 100,
    free_axis_rotation: bool = False,
    restarts: int = 8,
    seed: int = 0,
    chain: ArmChain | None = None,
) -> IKResult:
    """Joint positions of ``arm`` that put its tool frame at ``target``.

    Damped least squares (Levenberg-Marquardt) on the chain's geometric Jacobian, first from
    ``seed_q``, then (if that fails) from up to ``restarts`` random starts drawn uniformly inside the
    joint limits from ``numpy.random.default_rng(seed)`` (deterministic for a seed). The solution is
    verified with :func:`clutterbt.backends.robot_model.forward_kinematics`.

    Args:
        model: the robot.
        arm: a key of ``model.arms``.
        target: ``world_T_tool`` 4x4, world frame, m.
        seed_q: (J,) start joint positions, rad (clamped into the limits).
        position_tol_m: accepted tool position error, m.
        rotation_tol_rad: accepted tool rotation error, rad.
        max_iterations: iterations per start.
        free_axis_rotation: leave the rotation about the tool's +z axis free (only z must align).
        restarts: random restarts after a failed first attempt.
        seed: seed of the restarts' random generator.
        chain: a prebuilt :func:`arm_chain` (saves ~0.1 ms per call); built at ``model.home`` otherwise.

    Returns:
        An :class:`IKResult`; ``q`` is None with a reason when no start converged.
    """
    chain = chain if chain is not None else arm_chain(model, arm)
    target = np.asarray(target, dtype=np.float64)
    seed_arr = np.asarray(seed_q, dtype=np.float64).reshape(-1)
    if target.shape != (4, 4) or seed_arr.shape != (chain.dof,):
        raise ValueError(f"solve_ik: target must be 4x4 and seed_q ({chain.dof},), got {target.shape} and {seed_arr.shape}")
    rng: np.random.Generator | None = None
    best: tuple[float, float] = (math.inf, math.inf)
    for attempt in range(restarts + 1):
        if attempt == 0:
            start = seed_arr
        else:
            rng = rng if rng is not None else np.random.default_rng(seed)
            start = rng.uniform(chain.lower, chain.upper)
        q, e_pos, e_rot = _dls_solve(
            chain,
            target,
            start,
            position_tol_m=position_tol_m,
            rotation_tol_rad=rotation_tol_rad,
            max_iterations=max_iterations,
            free_axis_rotation=free_axis_rotation,
        )
        if e_pos / position_tol_m + e_rot / rotation_tol_rad < best[0] / position_tol_m + best[1] / rotation_tol_rad:
            best = (e_pos, e_rot)
        if e_pos <= position_tol_m and e_rot <= rotation_tol_rad:
            return IKResult(q, "", (e_pos, e_rot), attempt + 1)
    reason = (
        f"IK for arm {arm!r} did not converge from the seed and {restarts} restarts: best error "
        f"{best[0] * 1000:.1f} mm / {math.degrees(best[1]):.1f} deg (tolerance {position_tol_m * 1000:.1f} mm / "
        f"{math.degrees(rotation_tol_rad):.1f} deg): the pose is probably out of reach or outside the joint limits"
    )
    return IKResult(None, reason, best, restarts + 1)


# ----------------------------------------------------------------------------------------------
# Cartesian paths
# ----------------------------------------------------------------------------------------------


def linear_tool_path(start_pose: FloatArray, direction: FloatArray, distance_m: float, step_m: float) -> list[FloatArray]:
    """Tool poses (4x4, world) along a straight line from ``start_pose``: same orientation, ``distance_m`` along ``direction``.

    ``direction`` (3,) is a world-frame vector (normalised here). The poses are evenly spaced at most
    ``step_m`` apart; the first is ``start_pose``, the last ``distance_m`` away (for approach and retreat).

    Raises ValueError for a zero direction or a non-positive step.
    """
    d = np.asarray(direction, dtype=np.float64).reshape(3)
    norm = float(np.linalg.norm(d))
    if norm < 1e-12 or step_m <= 0.0:
        raise ValueError(f"linear_tool_path: need a non-zero direction and a positive step, got {direction!r}, {step_m}")
    d = d / norm
    count = max(1, math.ceil(abs(distance_m) / step_m - 1e-9))
    poses: list[FloatArray] = []
    for k in range(count + 1):
        pose = np.array(start_pose, dtype=np.float64)
        pose[:3, 3] += d * (distance_m * k / count)
        poses.append(pose)
    return poses


def interpolate_poses(a: FloatArray, b: FloatArray, t: float) -> FloatArray:
    """The pose (4x4) a fraction ``t`` in [0, 1] of the way from ``a`` to ``b``: linear in position, slerp in rotation."""
    pose = np.eye(4)
    pose[:3, 3] = (1.0 - t) * a[:3, 3] + t * b[:3, 3]
    pose[:3, :3] = a[:3, :3] @ rotation_exp(t * rotation_log(a[:3, :3].T @ b[:3, :3]))
    return pose


@dataclass(frozen=True)
class CartesianPathResult:
    """The outcome of :func:`cartesian_path`.

    Attributes:
        path: (N, J) joint positions, the first row ``q_start``, when the whole path was followed; else None.
        reason: "" on success, else why it stopped (IK failure or a joint jump), with where.
        fraction: the fraction of the tool poses' segments followed (1.0 on success).
        partial: (K, J) the joint positions followed before stopping (equals ``path`` on success).
    """

    path: FloatArray | None
    reason: str
    fraction: float
    partial: FloatArray

    @property
    def ok(self) -> bool:
        """True when the whole path was followed."""
        return self.path is not None


def cartesian_path(
    model: RobotModel,
    arm: str,
    q_start: FloatArray,
    tool_poses: Sequence[FloatArray],
    *,
    max_joint_step_rad: float = 0.05,
    position_step_m: float = 0.005,
    rotation_step_rad: float = 0.05,
    position_tol_m: float = 5e-4,
    rotation_tol_rad: float = 5e-3,
    free_axis_rotation: bool = False,
    chain: ArmChain | None = None,
) -> CartesianPathResult:
    """A joint path whose tool frame follows ``tool_poses`` (world 4x4) from the tool pose at ``q_start``.

    Each segment (from the current tool pose to the next pose; the first from FK of ``q_start``) is
    cut into steps of at most ``position_step_m`` and ``rotation_step_rad`` (linear in position, slerp
    in orientation); each step is solved by IK seeded with the previous step's solution (no random
    restarts: a restart would jump to another branch). A step whose joints move more than
    ``max_joint_step_rad`` is halved (down to 1/16 of a step); a step that still jumps is a
    discontinuity (a singularity or a branch change), and the path stops there.

    Returns:
        A :class:`CartesianPathResult`: ``path`` (N, J) holds ``q_start`` and one row per step.
    """
    chain = chain if chain is not None else arm_chain(model, arm)
    q = np.asarray(q_start, dtype=np.float64).reshape(chain.dof)
    rows: list[FloatArray] = [q.copy()]
    current = chain.fk(q)
    n_segments = len(tool_poses)

    def fail(reason: str, segment: int, t: float) -> CartesianPathResult:
        return CartesianPathResult(None, reason, (segment + t) / max(n_segments, 1), np.stack(rows))

    for segment, pose in enumerate(tool_poses):
        goal = np.asarray(pose, dtype=np.float64)
        distance = float(np.linalg.norm(goal[:3, 3] - current[:3, 3]))
        angle = float(np.linalg.norm(rotation_log(current[:3, :3].T @ goal[:3, :3])))
        steps = max(1, math.ceil(max(distance / position_step_m, angle / rotation_step_rad)))
        start_pose, t = current, 0.0
        while t < 1.0 - 1e-12:
            dt = 1.0 / steps
            for _ in range(5):  # halve a jumping step up to 4 times
                t_next = min(1.0, t + dt)
                result = solve_ik(
                    model,
                    arm,
                    interpolate_poses(start_pose, goal, t_next),
                    q,
                    position_tol_m=position_tol_m,
                    rotation_tol_rad=rotation_tol_rad,
                    free_axis_rotation=free_axis_rotation,
                    restarts=0,
                    chain=chain,
                )
                if result.q is None:
                    return fail(f"cartesian path: IK failed at segment {segment}, t={t_next:.3f}: {result.reason}", segment, t)
                jump = float(np.max(np.abs(result.q - q)))
                if jump <= max_joint_step_rad:
                    q, t = result.q, t_next
                    rows.append(q.copy())
                    break
                dt /= 2.0
            else:
                return fail(
                    f"cartesian path: joint discontinuity at segment {segment}, t={t:.3f}: a {jump:.3f} rad jump for a "
                    f"{dt * 2.0 * distance * 1000:.2f} mm step (singularity or branch change)",
                    segment,
                    t,
                )
        current = goal
    path = np.stack(rows)
    return CartesianPathResult(path, "", 1.0, path)
