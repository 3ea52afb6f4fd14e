"""A robot description loaded into a pybullet client: names <-> indices, measured joints, link poses, motors.

:class:`SimRobot` is the simulated robot's body: the arms (:mod:`.arm`), the suction nozzle
(:mod:`.suction`) and the gripper (:mod:`.gripper`) drive it, the backend steps the physics.
Those devices report their commands, results and faults to the driver kit's
:class:`~clutterbt.backends.driver.devicelog.DeviceLog`, and step on its
:class:`~clutterbt.backends.driver.clock.StepClock`.
Every pybullet call names the client (``physicsClientId``); nothing here is global.

Frames and units: the world frame of :mod:`clutterbt.backends.workspace` (z up, metres); poses
are 4x4 homogeneous matrices; joint positions in rad (m for prismatic joints), velocities in
rad/s (m/s). Link poses are those of the *URDF link frames* (pybullet's ``worldLinkFramePosition``),
not of the links' centres of mass.

Loading (:meth:`SimRobot.load`): the URDF with a fixed base at ``model.base_pose``,
``URDF_USE_IMPLICIT_CYLINDER`` (true cylinders, not hulls) and ``URDF_USE_SELF_COLLISION``: links
collide with each other except a link with its parent (pybullet's exclusion of adjacent links,
which also covers the tools fixed to the wrists). Every actuated joint is reset to
``model.home`` and held there by a position motor.

Motors (:meth:`SimRobot.command`): ``POSITION_CONTROL`` with a position target, a feed-forward
velocity target, the per-joint force/torque limit of the URDF's ``effort`` and
:data:`POSITION_GAIN` / :data:`VELOCITY_GAIN`. pybullet's motor solves, each physics step, for the
joint velocity ``v_d + k_p (q_d - q) / h + k_d (v_d - v)`` (bounded by the force limit), so a
target sampled at the start of a step is met at its end to within about ``a h^2`` (``a`` the
path's acceleration, ``h`` the step) when the force suffices. pybullet keeps a motor's last
target, so a joint that holds still needs no call per step.

Sleeping: while nothing commands it (no trajectory running, no tool moving) the robot may sleep
like any resting body (Bullet freezes a body whose links stay below the sleep velocity for 2 s),
and a sleeping robot costs no physics time. Its owner keeps it awake while it moves
(:meth:`SimRobot.set_busy`); a collision with a moving body wakes it too.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from types import MappingProxyType

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from ..frames import matrix_to_quaternion, pose_matrix
from ..robot_model import RobotModel, parse_urdf
from ..types import JointState

__all__ = ["BASE_LINK", "POSITION_GAIN", "VELOCITY_GAIN", "SimRobot"]

POSITION_GAIN = 0.5
"""pybullet ``positionGain`` k_p of every joint motor (dimensionless; pybullet's default is 0.1)."""

VELOCITY_GAIN = 1.0
"""pybullet ``velocityGain`` k_d of every joint motor (dimensionless: the feed-forward velocity is tracked fully)."""

BASE_LINK = -1
"""pybullet's link index of a body's base (the URDF root link)."""

FloatArray = NDArray[np.float64]


class SimRobot:
    """A :class:`RobotModel` loaded in one pybullet client; create it with :meth:`load`.

    Attributes:
        client_id: the pybullet client.
        model: the robot's description.
        body_id: its pybullet body.
        joint_names: the actuated joints, in URDF tree order (pybullet's numbering).
    """

    def __init__(
        self,
        client_id: int,
        model: RobotModel,
        body_id: int,
        joint_indices: Mapping[str, int],
        link_indices: Mapping[str, int],
        efforts: Mapping[str, float],
        prismatic: frozenset[str],
        clock: Callable[[], float],
        parents: Mapping[int, int] | None = None,
    ) -> None:
        self.client_id = client_id
        self.model = model
        self.body_id = body_id
        self._joint_indices = MappingProxyType(dict(joint_indices))
        self._link_indices = MappingProxyType(dict(link_indices))
        self._link_names = {index: name for name, index in link_indices.items()}
        self._efforts = MappingProxyType(dict(efforts))
        self._prismatic = prismatic
        self._clock = clock
        self._busy = False
        self._gains: dict[int, tuple[list[float], list[float]]] = {}
        self.joint_names: tuple[str, ...] = tuple(model.joint_limits)
        self._parents = MappingProxyType(dict(parents or {}))
        self._subtrees: dict[int, tuple[int, ...]] = {}

    @classmethod
    def load(cls, client_id: int, model: RobotModel, clock: Callable[[], float]) -> SimRobot:
        """Load ``model``'s URDF into ``client_id`` at its base pose, at home, held by its motors.

        Args:
            client_id: a connected pybullet client.
            model: the robot (URDF, base pose, home pose).
            clock: the time stamped on joint states, seconds.

        Raises:
            RuntimeError: pybullet cannot load the URDF.
        """
        position = model.base_pose[:3, 3]
        orientation = matrix_to_quaternion(model.base_pose[:3, :3])
        flags = p.URDF_USE_IMPLICIT_CYLINDER | p.URDF_USE_SELF_COLLISION
        body = int(
            p.loadURDF(
                str(model.urdf_path),
                basePosition=position.tolist(),
                baseOrientation=orientation.tolist(),
                useFixedBase=True,
                flags=flags,
                physicsClientId=client_id,
            )
        )
        if body < 0:
            raise RuntimeError(f"pybullet could not load {model.urdf_path}")
        tree = parse_urdf(model.urdf_path)
        joints: dict[str, int] = {}
        links: dict[str, int] = {tree.root: BASE_LINK}
        efforts: dict[str, float] = {}
        prismatic: set[str] = set()
        parents: dict[int, int] = {}
        for index in range(p.getNumJoints(body, physicsClientId=client_id)):
            info = p.getJointInfo(body, index, physicsClientId=client_id)
            name, kind, link = info[1].decode(), int(info[2]), info[12].decode()
            links[link] = index
            parents[index] = int(info[16])
            if kind in (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC):
                joints[name] = index
                efforts[name] = float(info[10])
                if kind == p.JOINT_PRISMATIC:
                    prismatic.add(name)
        missing = set(model.joint_limits) - set(joints)
        if missing:
            raise RuntimeError(f"{model.urdf_path}: pybullet lacks the joints {sorted(missing)}")
        robot = cls(client_id, model, body, joints, links, efforts, frozenset(prismatic), clock, parents)
        for name, q in model.home.items():
            p.resetJointState(body, joints[name], q, 0.0, physicsClientId=client_id)
        names = tuple(model.home)
        robot.command(names, np.array([model.home[n] for n in names]), np.zeros(len(names)))
        p.changeDynamics(body, BASE_LINK, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=client_id)
        return robot

    # -- names and indices ---------------------------------------------------------------------

    def joint_index(self, name: str) -> int:
        """The pybullet index of actuated joint ``name``; KeyError when it has none."""
        try:
            return self._joint_indices[name]
        except KeyError:
            raise KeyError(f"robot {self.model.name!r} has no actuated joint {name!r}") from None

    def joint_indices(self, names: Sequence[str]) -> list[int]:
        """The pybullet indices of ``names``, in order."""
        return [self.joint_index(n) for n in names]

    def link_index(self, name: str) -> int:
        """The pybullet index of link ``name`` (the base link is -1); KeyError when it has none."""
        try:
            return self._link_indices[name]
        except KeyError:
            raise KeyError(f"robot {self.model.name!r} has no link {name!r}") from None

    def link_name(self, index: int) -> str:
        """The name of link ``index`` (-1: the base link)."""
        return self._link_names[index]

    @property
    def link_names(self) -> tuple[str, ...]:
        """Every link, base first, in pybullet's order."""
        return tuple(sorted(self._link_indices, key=self._link_indices.__getitem__))

    def subtree(self, index: int) -> tuple[int, ...]:
        """Link ``index`` and every link below it (what joint ``index`` moves), in pybullet's order."""
        if index not in self._subtrees:
            below = {index}
            for link in sorted(self._parents):  # pybullet numbers a child after its parent
                if self._parents[link] in below:
                    below.add(link)
            self._subtrees[index] = tuple(sorted(below))
        return self._subtrees[index]

    def lever_arms(self, indices: Sequence[int]) -> FloatArray:
        """(J,) for each joint at pybullet ``indices``, the largest distance from its frame to a link frame it moves, m.

        Link frames sit on the joints, so a point of a link between two frames is no farther from
        the joint than the farther frame plus the link's own thickness (which the caller pads).
        """
        links = list(range(p.getNumJoints(self.body_id, physicsClientId=self.client_id)))
        states = p.getLinkStates(self.body_id, links, computeForwardKinematics=True, physicsClientId=self.client_id)
        origins = np.array([s[4] for s in states], dtype=np.float64)
        arms = np.zeros(len(indices))
        for k, index in enumerate(indices):
            moved = list(self.subtree(index))
            arms[k] = float(np.linalg.norm(origins[moved] - origins[index], axis=1).max())
        return arms

    def effort(self, name: str) -> float:
        """The URDF ``effort`` of joint ``name``: its motor's force (N) or torque (N m) limit."""
        return self._efforts[name]

    def is_prismatic(self, name: str) -> bool:
        """Whether joint ``name`` is prismatic (positions in m) rather than revolute (rad)."""
        return name in self._prismatic

    # -- measurements -----------------------------------------------------------------------------

    def measure(self, indices: Sequence[int]) -> tuple[FloatArray, FloatArray]:
        """Measured positions (J,) and velocities (J,) of the joints at pybullet ``indices``."""
        states = p.getJointStates(self.body_id, indices, physicsClientId=self.client_id)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def measure_positions(self, indices: Sequence[int]) -> FloatArray:
        """Measured positions (J,) of the joints at pybullet ``indices`` (the per-step fast path of :meth:`measure`)."""
        states = p.getJointStates(self.body_id, indices, physicsClientId=self.client_id)
        return np.array([s[0] for s in states])

    def joint_state(self, names: Sequence[str]) -> JointState:
        """Measured positions and velocities of ``names`` now, stamped with the clock."""
        q, v = self.measure(self.joint_indices(names))
        return JointState(names=tuple(names), positions=q, velocities=v, stamp=self._clock())

    def link_pose(self, name: str) -> FloatArray:
        """``T_world_link``: the 4x4 pose of link ``name``'s URDF frame in the world, from the measured joints."""
        index = self.link_index(name)
        if index == BASE_LINK:
            return np.array(self.model.base_pose, dtype=np.float64)  # a fixed base: where it was loaded
        state = p.getLinkState(self.body_id, index, computeForwardKinematics=True, physicsClientId=self.client_id)
        return pose_matrix(state[4], state[5])

    # -- motors -----------------------------------------------------------------------------------

    def command(self, names: Sequence[str], positions: FloatArray, velocities: FloatArray) -> None:
        """Position motors of ``names``: targets ``positions`` (J,) with feed-forward ``velocities`` (J,)."""
        self.command_indices(self.joint_indices(names), [self._efforts[n] for n in names], positions, velocities)

    def command_indices(self, indices: Sequence[int], forces: Sequence[float], positions: FloatArray, velocities: FloatArray) -> None:
        """As :meth:`command`, by pybullet joint indices with their force limits (the per-step fast path)."""
        count = len(indices)
        gains = self._gains.get(count)
        if gains is None:
            # The same gains every call: build the lists once per arm size instead of at every physics step.
            gains = self._gains[count] = ([POSITION_GAIN] * count, [VELOCITY_GAIN] * count)
        p.setJointMotorControlArray(
            self.body_id,
            indices,
            p.POSITION_CONTROL,
            targetPositions=positions.tolist(),
            targetVelocities=velocities.tolist(),
            forces=forces if isinstance(forces, list | tuple) else list(forces),
            positionGains=gains[0],
            velocityGains=gains[1],
            physicsClientId=self.client_id,
        )

    def reset_joints(self, indices: Sequence[int], positions: FloatArray, velocities: FloatArray) -> None:
        """Put the joints at pybullet ``indices`` at ``positions`` (J,) moving at ``velocities`` (J,), without physics."""
        for index, q, v in zip(indices, positions.tolist(), velocities.tolist(), strict=True):
            p.resetJointState(self.body_id, index, q, v, physicsClientId=self.client_id)

    def set_busy(self, busy: bool) -> None:
        """Keep the robot awake (``True``: something commands it) or let it sleep when at rest."""
        if busy == self._busy:
            return
        self._busy = busy
        state = p.ACTIVATION_STATE_DISABLE_SLEEPING if busy else p.ACTIVATION_STATE_ENABLE_SLEEPING
        if busy:
            p.changeDynamics(self.body_id, BASE_LINK, activationState=p.ACTIVATION_STATE_WAKE_UP, physicsClientId=self.client_id)
        p.changeDynamics(self.body_id, BASE_LINK, activationState=state, physicsClientId=self.client_id)

    @property
    def busy(self) -> bool:
        """Whether the robot is kept awake."""
        return self._busy
