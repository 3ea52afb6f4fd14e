"""The simulated suction nozzle on HIRO's right hand: when it seals, how it holds, what the pressure reads.

:class:`SimSuction` implements :class:`clutterbt.backends.protocols.Suction`. The nozzle is the
URDF link ``suction_nozzle`` (a cylinder of radius :data:`NOZZLE_RADIUS`, 80 mm long); its tip is
the frame ``suction_tip``, whose +z axis (the *nozzle axis*) points out of the tip, towards what
it sucks.

Sealing. While the vacuum is on and nothing is attached, every physics step looks at the contacts
of the nozzle link with other bodies; a contact counts when it is at the tip (within
:data:`TIP_BAND` of the tip plane along the axis and within the nozzle's radius + 1 mm of the axis).
The nozzle seals on the body of the contact nearest the axis only when, as on the real robot:

- **aligned**: the nozzle axis is within :data:`ALIGNMENT_TOLERANCE_DEG` of the surface's inward
  normal (i.e. the nozzle presses square onto the surface), and
- **on a flat patch, clear of edges**: for a block of the object database (``blocks``), the
  contact point is located on one face of the block's solid (in the object frame, with
  :func:`clutterbt.backends.objectdb.face_frames` and the face's outline from
  :func:`~clutterbt.backends.objectdb.mesh`); the point where the nozzle axis meets that face must
  lie inside it and at least :data:`EDGE_CLEARANCE` from each of its edges (the nozzle's radius less
  :data:`LIP_OVERHANG` of lip compliance). A curved face seals only when its sagitta over the nozzle
  (``R - sqrt(R^2 - r^2)``) is at most :data:`LIP_COMPLIANCE` (the database's 30 mm cylinders bulge
  3.8 mm: they do not seal on their sides, only on their end circles). For any other body (a table
  object, the table, the bin) :data:`PROBE_RAYS` rays along the nozzle axis through the nozzle's rim
  (and one through its centre) must all hit that body, with normals within the alignment
  tolerance and hit depths within :data:`LIP_COMPLIANCE` of each other (a flat, single patch).

A sealed nozzle *holds* the body in one of two ways, switching as the load does:

- **pressed**: while the nozzle touches the body (the arm pushes the lip onto it, or the body rests
  against it) contact carries the load, as before the seal;
- **carrying**: as soon as the nozzle pulls away (no contact left between them), a ``JOINT_FIXED``
  constraint between the tip link and the body, at their relative pose at that step, carries it;
  collisions between the nozzle and the body are off while it does. When the nozzle pushes the
  body onto something again (the constraint in compression by more than :data:`HANDOVER_COMPRESSION`
  while the two touch), the constraint goes and contact takes over (a rigid constraint and a rigid support would
  otherwise fight over the lip's penetration).

Pressure (absolute, kPa), as the nozzle's sensor reads it: a first-order lag with time constant
:data:`PRESSURE_TIME_CONSTANT` (the volume of the hose between nozzle and sensor) towards
:data:`ATMOSPHERIC_KPA` when the vacuum is off, towards :data:`OPEN_NOZZLE_KPA` when it is on but
the nozzle is open (air flows in), and towards :data:`SEALED_KPA` when sealed. It is exact in time
(``p(t) = p_target + (p_0 - p_target) exp(-(t - t_0) / tau)``), not stepped.

Holding and losing the seal. The cup behind the lip is small and evacuates at once: from the step it
seals, the seal holds :data:`HOLDING_FORCE` = :data:`SEAL_AREA` x (:data:`ATMOSPHERIC_KPA` -
:data:`SEALED_KPA`) = 22.4 N (a 50 mm beech cube weighs 0.86 N). While carrying, every step the
constraint's load is measured: the pull along the nozzle axis, plus the shear, plus the peel moment
about the tip divided by the nozzle's radius, low-passed over :data:`LOAD_FILTER_TIME` (single-step
contact impulses do not peel a seal). When it exceeds the holding force, the seal breaks: the
constraint is removed and a fault ``lost_seal`` ("lost seal: ...") is recorded; the nozzle does not
seal on that body again before it has left it (no contact). Turning the vacuum off releases the
body at once (no fault); the pressure then rises back along its lag.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from ..driver.clock import StepClock
from ..driver.devicelog import DeviceLog
from ..frames import invert, matrix_to_quaternion, pose_matrix
from ..objectdb import CylinderSolid, ObjectModel, face_frames, mesh
from .robot import BASE_LINK, SimRobot

__all__ = [
    "ALIGNMENT_TOLERANCE_DEG",
    "ATMOSPHERIC_KPA",
    "CONTACT_DISTANCE",
    "EDGE_CLEARANCE",
    "HANDOVER_COMPRESSION",
    "HOLDING_FORCE",
    "LIP_COMPLIANCE",
    "LIP_OVERHANG",
    "LOAD_FILTER_TIME",
    "NOZZLE_GROUP",
    "NOZZLE_LINK",
    "NOZZLE_RADIUS",
    "OPEN_NOZZLE_KPA",
    "PRESSURE_TIME_CONSTANT",
    "PROBE_RAYS",
    "SEALED_KPA",
    "SEAL_AREA",
    "TIP_BAND",
    "TIP_FRAME",
    "SimSuction",
]

FloatArray = NDArray[np.float64]

NOZZLE_LINK = "suction_nozzle"
"""The URDF link of the nozzle (its collision cylinder makes the contacts)."""

TIP_FRAME = "suction_tip"
"""The URDF frame at the nozzle's tip: origin at the centre of the tip's disc, +z out of the nozzle."""

NOZZLE_RADIUS = 0.010
"""The nozzle's outer radius, m (the URDF's cylinder): the radius of the sealing lip."""

ALIGNMENT_TOLERANCE_DEG = 15.0
"""Largest angle between the nozzle axis and the surface's inward normal that still seals, degrees."""

LIP_OVERHANG = 0.001
"""How far the lip may overhang a face's edge and still seal (its compliance), m."""

EDGE_CLEARANCE = NOZZLE_RADIUS - LIP_OVERHANG
"""Least distance from the seal's centre to a face's edge, m (9 mm: a 20 mm wide face barely seals)."""

LIP_COMPLIANCE = 0.002
"""Largest departure of the surface from a plane under the lip that still seals (curvature, steps), m."""

TIP_BAND = 0.004
"""A contact is at the tip when it lies within this of the tip plane along the nozzle axis, m."""

PROBE_RAYS = 8
"""Rays through the nozzle's rim (plus one through its centre) probing a body that is not a block."""

ATMOSPHERIC_KPA = 101.325
"""Absolute pressure in the nozzle when the vacuum is off, kPa."""

OPEN_NOZZLE_KPA = 100.3
"""Pressure when the vacuum is on but the nozzle is open to the air (flow loss of the open nozzle), kPa."""

SEALED_KPA = 30.0
"""Pressure the vacuum reaches behind a seal, kPa."""

PRESSURE_TIME_CONSTANT = 0.15
"""Time constant of the pressure's first-order lag, s (95 % of a change in 0.45 s)."""

SEAL_AREA = math.pi * NOZZLE_RADIUS**2
"""Area the pressure difference acts on, m^2 (3.14 cm^2)."""

HOLDING_FORCE = SEAL_AREA * (ATMOSPHERIC_KPA - SEALED_KPA) * 1e3
"""Load a settled seal holds, N (22.4 N at :data:`SEALED_KPA`)."""

LOAD_FILTER_TIME = 0.02
"""Time constant of the low-pass filter on the seal's measured load, s."""

HANDOVER_COMPRESSION = 1.0
"""Compression of the carrying constraint (N) above which the body is pressed, held by contact instead."""

CONTACT_DISTANCE = 0.0005
"""The nozzle touches the sealed body while some contact point is closer than this, m."""

CONSTRAINT_MAX_FORCE = 500.0
"""Force limit of the seal's constraint, N: far above :data:`HOLDING_FORCE`, so the seal is rigid until it breaks."""

NOZZLE_GROUP = 1 << 6
"""Collision-filter group bit given to the nozzle link, so that probe rays can leave it out (its mask stays all)."""

_FACE_TOLERANCE = 0.003
"""How far (m) a contact point may lie off a face's plane (penetration, meshing) and still be on it."""


# --------------------------------------------------------------------------------------------------
# Block faces


@dataclass(frozen=True)
class _Face:
    """One face of a block's solid, in the object frame (metres).

    Planar faces: ``normal`` (outward), ``offset`` (n . x on the face), in-plane axes ``u``, ``v``,
    the outline as 2D segments ``edges`` (E, 2, 2) and triangles ``triangles`` (T, 3, 2) in (u, v)
    coordinates. The cylindrical face: ``radius`` and ``half_length`` about the axis ``u`` through
    the origin.
    """

    index: int
    curved: bool
    normal: FloatArray
    offset: float
    u: FloatArray
    v: FloatArray
    edges: FloatArray
    triangles: FloatArray
    radius: float = 0.0
    half_length: float = 0.0

    def to_plane(self, point: FloatArray) -> FloatArray:
        """(u, v) coordinates of ``point`` (3,) on the face's plane."""
        return np.array([float(point @ self.u), float(point @ self.v)])

    def inside_distance(self, uv: FloatArray) -> float:
        """Distance (m) from ``uv`` to the outline: positive inside the face, negative outside."""
        a, b = self.edges[:, 0], self.edges[:, 1]
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", uv - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
        distance = float(np.min(np.linalg.norm(a + t[:, None] * ab - uv, axis=1)))
        return distance if self._contains(uv) else -distance

    def _contains(self, uv: FloatArray) -> bool:
        a, b, c = self.triangles[:, 0], self.triangles[:, 1], self.triangles[:, 2]

        def cross(o: FloatArray, x: FloatArray) -> FloatArray:
            result: FloatArray = (x[:, 0] - o[:, 0]) * (uv[1] - o[:, 1]) - (x[:, 1] - o[:, 1]) * (uv[0] - o[:, 0])
            return result

        d1, d2, d3 = cross(a, b), cross(b, c), cross(c, a)
        eps = -1e-12
        inside = ((d1 >= eps) & (d2 >= eps) & (d3 >= eps)) | ((d1 <= -eps) & (d2 <= -eps) & (d3 <= -eps))
        return bool(np.any(inside))


def _block_faces(model: ObjectModel) -> tuple[_Face, ...]:
    """The faces of ``model``'s solid with their outlines (from its mesh), in the object frame."""
    vertices, triangles, labels = mesh(model, label="face")
    half_length = 0.5e-3 * model.solid.length_mm if isinstance(model.solid, CylinderSolid) else 0.0
    faces: list[_Face] = []
    for frame in face_frames(model):
        if frame.shape == "cylinder":
            faces.append(
                _Face(
                    frame.index,
                    True,
                    frame.normal,
                    0.0,
                    frame.u,
                    frame.v,
                    np.zeros((0, 2, 2)),
                    np.zeros((0, 3, 2)),
                    float(frame.radius_m or 0.0),
                    half_length,
                )
            )
            continue
        own = triangles[labels == frame.index]
        counts: dict[tuple[int, int], int] = {}
        for tri in own.tolist():
            for i in range(3):
                edge = (min(tri[i], tri[(i + 1) % 3]), max(tri[i], tri[(i + 1) % 3]))
                counts[edge] = counts.get(edge, 0) + 1
        boundary = [edge for edge, n in counts.items() if n == 1]
        uv = np.stack([vertices @ frame.u, vertices @ frame.v], axis=1)
        faces.append(
            _Face(
                index=frame.index,
                curved=False,
                normal=frame.normal,
                offset=float(frame.normal @ frame.centre),
                u=frame.u,
                v=frame.v,
                edges=uv[np.array(boundary, dtype=np.int64)],
                triangles=uv[own],
            )
        )
    return tuple(faces)


# --------------------------------------------------------------------------------------------------
# The device


class SimSuction:
    """The vacuum nozzle of HIRO's right hand (the :class:`~clutterbt.backends.protocols.Suction` protocol).

    Args:
        robot: the loaded HIRO (it has the links :data:`NOZZLE_LINK` and :data:`TIP_FRAME`).
        clock: the simulation's clock.
        log: where commands, results and faults go.
        blocks: object-database models of the scene's blocks by body id (their faces decide sealing);
            other bodies are probed with rays.
        device: the device name in events and faults.
    """

    def __init__(
        self, robot: SimRobot, clock: StepClock, log: DeviceLog, blocks: Mapping[int, ObjectModel] | None = None, device: str = "suction"
    ) -> None:
        self._robot = robot
        self._client = robot.client_id
        self._clock = clock
        self._log = log
        self._blocks = dict(blocks or {})
        self._device = device
        self._nozzle = robot.link_index(NOZZLE_LINK)
        self._tip = robot.link_index(TIP_FRAME)
        self._faces: dict[int, tuple[_Face, ...]] = {}
        self._on = False
        self._p0, self._target, self._t0 = ATMOSPHERIC_KPA, ATMOSPHERIC_KPA, 0.0
        self._constraint: int | None = None
        self._body_in_tip: FloatArray | None = None
        self._attached: int | None = None
        self._attached_link = BASE_LINK
        self._load = 0.0
        self._lost: int | None = None
        self.refusal = ""
        """Why the last contact at the tip did not seal (empty when none did, or after a seal)."""
        p.setCollisionFilterGroupMask(robot.body_id, self._nozzle, NOZZLE_GROUP, -1, physicsClientId=self._client)

    # -- the protocol ------------------------------------------------------------------------------

    def set(self, on: bool) -> None:
        """Start (``True``) or stop the vacuum; stopping releases whatever is attached at once."""
        self._log.command(self._device, "on" if on else "off")
        if on != self._on:
            self._on = on
            if not on and self._attached is not None:
                self._release()
            self._retarget()
        self._log.result(self._device, "on" if on else "off", "succeeded")

    @property
    def is_on(self) -> bool:
        """Whether the vacuum is commanded on."""
        return self._on

    def pressure_kpa(self) -> float:
        """Absolute pressure in the nozzle now, kPa (see the module docstring)."""
        return self._pressure(self._clock.now())

    # -- for the oracle and tests ------------------------------------------------------------------

    def attached_body(self) -> int | None:
        """The pybullet body the nozzle holds, or None."""
        return self._attached

    def holding_force(self) -> float:
        """The load the seal holds, N: :data:`HOLDING_FORCE` while sealed, 0 when not."""
        return HOLDING_FORCE if self._attached is not None else 0.0

    def load(self) -> float:
        """The seal's measured (low-passed) load while carrying, N; 0 when not carrying."""
        return self._load if self._constraint is not None else 0.0

    @property
    def carrying(self) -> bool:
        """Whether a constraint holds the sealed body (the nozzle pulls it), rather than contact."""
        return self._constraint is not None

    @property
    def busy(self) -> bool:
        """Whether the device has per-step work (the vacuum on, or something attached)."""
        return self._on or self._attached is not None

    # -- stepping (called by the backend after every physics step) -----------------------------------

    def post_step(self) -> None:
        """Seal on a good contact, or hold the sealed body (pressed or carrying) and check the load."""
        if self._attached is None:
            if self._on:
                self._try_seal()
        elif self._constraint is None:
            if not self._touching(self._attached):
                self._carry()
        else:
            self._check_load()

    # -- coasting (see :mod:`.coast`) ---------------------------------------------------------------

    @property
    def coastable(self) -> bool:
        """Whether nothing it does needs physics steps: nothing sealed, or a block carried (by the constraint)."""
        return self._attached is None or (self._constraint is not None and self._attached_link == BASE_LINK)

    def coast(self) -> None:
        """Move the carried block with the tip after the arm coasted (the constraint's pose, the tip's velocity)."""
        body, body_in_tip = self._attached, self._body_in_tip
        if body is None or self._constraint is None or body_in_tip is None:
            return
        client = self._client
        state = p.getLinkState(self._robot.body_id, self._tip, computeLinkVelocity=True, computeForwardKinematics=True, physicsClientId=client)
        tip = pose_matrix(state[0], state[1])
        pose = tip @ body_in_tip
        p.resetBasePositionAndOrientation(body, pose[:3, 3].tolist(), matrix_to_quaternion(pose[:3, :3]).tolist(), physicsClientId=client)
        linear, angular = np.asarray(state[6], dtype=np.float64), np.asarray(state[7], dtype=np.float64)
        velocity = linear + np.cross(angular, pose[:3, 3] - tip[:3, 3])
        p.resetBaseVelocity(body, velocity.tolist(), angular.tolist(), physicsClientId=client)

    # -- internals ---------------------------------------------------------------------------------

    def _pressure(self, t: float) -> float:
        return self._target + (self._p0 - self._target) * math.exp(-max(0.0, t - self._t0) / PRESSURE_TIME_CONSTANT)

    def _retarget(self) -> None:
        now = self._clock.now()
        self._p0 = self._pressure(now)
        self._t0 = now
        self._target = (SEALED_KPA if self._attached is not None else OPEN_NOZZLE_KPA) if self._on else ATMOSPHERIC_KPA

    def _try_seal(self) -> None:
        contacts = p.getContactPoints(bodyA=self._robot.body_id, linkIndexA=self._nozzle, physicsClientId=self._client)
        if self._lost is not None and all(int(c[2]) != self._lost for c in contacts):
            self._lost = None  # the nozzle has left the body it lost: it may seal on it again
        if not contacts:
            return
        tip = self._tip_pose()
        axis, centre = tip[:3, 2], tip[:3, 3]
        best: tuple[float, int, int, FloatArray] | None = None
        for contact in contacts:
            body, link = int(contact[2]), int(contact[4])
            if body == self._robot.body_id:
                continue
            point = np.asarray(contact[6], dtype=np.float64)
            offset = point - centre
            along = float(offset @ axis)
            radial = float(np.linalg.norm(offset - along * axis))
            if abs(along) > TIP_BAND or radial > NOZZLE_RADIUS + 0.001 or body == self._lost:
                continue
            if best is None or radial < best[0]:
                best = (radial, body, link, point)
        if best is None:
            others = sorted({int(c[2]) for c in contacts if int(c[2]) != self._robot.body_id})
            if others == [self._lost]:
                self.refusal = f"the seal on body {self._lost} was lost: the nozzle must leave it before it seals on it again"
            elif others:
                self.refusal = f"the nozzle touches body {others[0]} with its side, not its tip"
            return
        _, body, link, point = best
        model = self._blocks.get(body)
        refusal = self._check_block(body, link, model, point, tip) if model is not None else None
        if refusal is None:
            refusal = self._check_probe(body, tip)
        if refusal:
            self.refusal = refusal
            return
        self._seal(body, link)

    def _check_block(self, body: int, link: int, model: ObjectModel, point: FloatArray, tip: FloatArray) -> str | None:
        """'' when the seal is good, a reason when not, None when the contact is on no face (probe instead)."""
        world_object = self._body_pose(body, link)
        object_world = invert(world_object)
        rotation = object_world[:3, :3]
        point_o = rotation @ point + object_world[:3, 3]
        axis_o = rotation @ tip[:3, 2]
        centre_o = rotation @ tip[:3, 3] + object_world[:3, 3]
        faces = self._faces.get(model.id)
        if faces is None:
            faces = self._faces[model.id] = _block_faces(model)
        best: tuple[float, _Face] | None = None
        for face in faces:
            if face.curved:
                radial = point_o - float(point_o @ face.u) * face.u
                off = abs(float(np.linalg.norm(radial)) - face.radius)
                inside = abs(float(point_o @ face.u)) <= face.half_length + _FACE_TOLERANCE
            else:
                off = abs(float(face.normal @ point_o) - face.offset)
                inside = face.inside_distance(face.to_plane(point_o)) >= -_FACE_TOLERANCE
            if inside and off <= _FACE_TOLERANCE and (best is None or off < best[0]):
                best = (off, face)
        if best is None:
            return None
        face = best[1]
        if face.curved:
            return self._check_curved(face, point_o, axis_o)
        angle = math.degrees(math.acos(min(1.0, max(-1.0, -float(face.normal @ axis_o)))))
        if angle > ALIGNMENT_TOLERANCE_DEG:
            return f"the nozzle axis is {angle:.1f} deg off face {face.index}'s normal (tolerance {ALIGNMENT_TOLERANCE_DEG:.0f} deg)"
        s = (face.offset - float(face.normal @ centre_o)) / float(face.normal @ axis_o)
        clearance = face.inside_distance(face.to_plane(centre_o + s * axis_o))
        if clearance < EDGE_CLEARANCE:
            where = "outside" if clearance < 0 else f"{clearance * 1e3:.1f} mm from"
            return f"the seal's centre is {where} face {face.index}'s edge (it needs {EDGE_CLEARANCE * 1e3:.1f} mm): the lip leaks over the edge"
        return ""

    @staticmethod
    def _check_curved(face: _Face, point_o: FloatArray, axis_o: FloatArray) -> str:
        sagitta = face.radius - math.sqrt(max(0.0, face.radius**2 - NOZZLE_RADIUS**2))
        if sagitta > LIP_COMPLIANCE:
            return f"face {face.index} is curved (radius {face.radius * 1e3:.1f} mm): it bulges {sagitta * 1e3:.1f} mm under the lip (compliance {LIP_COMPLIANCE * 1e3:.1f} mm)"
        axial = float(point_o @ face.u)
        normal = point_o - axial * face.u
        normal /= np.linalg.norm(normal)
        angle = math.degrees(math.acos(min(1.0, max(-1.0, -float(normal @ axis_o)))))
        if angle > ALIGNMENT_TOLERANCE_DEG:
            return f"the nozzle axis is {angle:.1f} deg off face {face.index}'s normal (tolerance {ALIGNMENT_TOLERANCE_DEG:.0f} deg)"
        clearance = face.half_length - abs(axial)
        if clearance < EDGE_CLEARANCE:
            return f"the seal's centre is {clearance * 1e3:.1f} mm from face {face.index}'s edge (it needs {EDGE_CLEARANCE * 1e3:.1f} mm)"
        return ""

    def _check_probe(self, body: int, tip: FloatArray) -> str:
        """Probe ``body`` with rays along the nozzle axis through its rim and centre: '' when it seals."""
        axis, centre = tip[:3, 2], tip[:3, 3]
        angles = np.arange(PROBE_RAYS) * (2.0 * math.pi / PROBE_RAYS)
        rim = (0.9 * NOZZLE_RADIUS) * (np.cos(angles)[:, None] * tip[:3, 0] + np.sin(angles)[:, None] * tip[:3, 1])
        back, ahead = 0.01, 0.01
        origins = np.vstack([centre, centre + rim]) - back * axis
        ends = origins + (back + ahead) * axis
        results = p.rayTestBatch(origins.tolist(), ends.tolist(), collisionFilterMask=~NOZZLE_GROUP, physicsClientId=self._client)
        depths: list[float] = []
        for hit in results:
            if int(hit[0]) != body:
                return "the lip is not all on the body: an edge (a probe ray through the rim missed it)"
            normal = np.asarray(hit[4], dtype=np.float64)
            angle = math.degrees(math.acos(min(1.0, max(-1.0, -float(normal @ axis)))))
            if angle > ALIGNMENT_TOLERANCE_DEG:
                return f"the nozzle axis is {angle:.1f} deg off the surface normal (tolerance {ALIGNMENT_TOLERANCE_DEG:.0f} deg)"
            depths.append(float(hit[2]) * (back + ahead))
        spread = max(depths) - min(depths)
        if spread > LIP_COMPLIANCE:
            return f"the surface under the lip is not flat: it departs {spread * 1e3:.1f} mm from a plane (compliance {LIP_COMPLIANCE * 1e3:.1f} mm)"
        return ""

    def _tip_pose(self) -> FloatArray:
        state = p.getLinkState(self._robot.body_id, self._tip, computeForwardKinematics=True, physicsClientId=self._client)
        return pose_matrix(state[4], state[5])

    def _com_pose(self, body: int, link: int) -> FloatArray:
        """Pose of the centre-of-mass frame of ``link`` of ``body`` (pybullet's constraint frames are relative to it)."""
        if link == BASE_LINK:
            position, orientation = p.getBasePositionAndOrientation(body, physicsClientId=self._client)
            return pose_matrix(position, orientation)
        state = p.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=self._client)
        return pose_matrix(state[0], state[1])

    def _body_pose(self, body: int, link: int) -> FloatArray:
        """Pose of ``link`` of ``body`` in the object frame of a block: its centre-of-mass frame.

        A block's object frame has its origin at the centre of mass (:mod:`~clutterbt.backends.objectdb`),
        which is what pybullet reports. (pybullet's ``getDynamicsInfo`` does not give a valid
        inertial frame for maximal-coordinates bodies, so it is not consulted.)
        """
        return self._com_pose(body, link)

    def _seal(self, body: int, link: int) -> None:
        """The lip closes on ``body`` (``link``): pressed until the nozzle pulls away."""
        self._attached, self._attached_link, self._load = body, link, 0.0
        # Awake while sealed: Bullet's WAKE_UP does not reset a settled body's deactivation clock, so
        # a body woken from a sleeping pile would fall asleep again at once, leaving the seal behind.
        p.changeDynamics(body, link, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=self._client)
        self.refusal = ""
        self._retarget()
        self._log.result(self._device, "seal", "sealed", f"sealed on body {body}", body=body)

    def _touching(self, body: int) -> bool:
        contacts = p.getContactPoints(bodyA=self._robot.body_id, bodyB=body, linkIndexA=self._nozzle, physicsClientId=self._client)
        return any(float(c[8]) < CONTACT_DISTANCE for c in contacts)

    def _near(self, body: int) -> bool:
        """Whether the nozzle's geometry touches ``body`` now (closest points: the carried pair's collisions are off).

        A compression counts as the nozzle pushing the body onto something only when they touch. A
        block pulled out of the pile is pushed *up* by its neighbours as their contacts relax, which
        compresses the constraint without any push from the nozzle; handing it to contact then lost
        it at once (the nozzle has moved on) and re-fixed it at the new distance, step after step,
        leaving a wedged block in the bin while it counted as attached.
        """
        points = p.getClosestPoints(self._robot.body_id, body, CONTACT_DISTANCE, linkIndexA=self._nozzle, physicsClientId=self._client)
        return any(float(c[8]) < CONTACT_DISTANCE for c in points)

    def _carry(self) -> None:
        """Fix the sealed body to the tip at their relative pose now.

        The constraint's frame is the body's centre-of-mass frame, given in the tip link's frame
        (the child's frame is the identity): pybullet reads a child frame differently for rigid
        (maximal-coordinates) bodies and multibodies, and the parent side is read the same for both.
        """
        body, link = self._attached, self._attached_link
        assert body is not None
        body_in_tip = invert(self._com_pose(self._robot.body_id, self._tip)) @ self._com_pose(body, link)
        constraint = int(
            p.createConstraint(
                self._robot.body_id,
                self._tip,
                body,
                link,
                p.JOINT_FIXED,
                [0.0, 0.0, 0.0],
                body_in_tip[:3, 3].tolist(),
                [0.0, 0.0, 0.0],
                matrix_to_quaternion(body_in_tip[:3, :3]).tolist(),
                [0.0, 0.0, 0.0, 1.0],
                physicsClientId=self._client,
            )
        )
        p.changeConstraint(constraint, maxForce=CONSTRAINT_MAX_FORCE, physicsClientId=self._client)
        p.setCollisionFilterPair(self._robot.body_id, body, self._nozzle, link, 0, physicsClientId=self._client)
        self._constraint, self._load, self._body_in_tip = constraint, 0.0, body_in_tip

    def _press(self) -> None:
        """Hand the sealed body from the constraint back to contact."""
        if self._constraint is not None:
            p.removeConstraint(self._constraint, physicsClientId=self._client)
            self._constraint, self._body_in_tip = None, None
        if self._attached is not None:
            p.setCollisionFilterPair(self._robot.body_id, self._attached, self._nozzle, self._attached_link, 1, physicsClientId=self._client)
        self._load = 0.0

    def _release(self) -> None:
        self._press()
        if self._attached is not None:
            p.changeDynamics(self._attached, self._attached_link, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=self._client)
        self._attached = None
        self._retarget()

    def _check_load(self) -> None:
        assert self._constraint is not None
        assert self._attached is not None
        state = np.asarray(p.getConstraintState(self._constraint, physicsClientId=self._client), dtype=np.float64)
        force, moment_at_body = state[:3], state[3:6]
        tip = self._tip_pose()
        axis = tip[:3, 2]
        # the constraint's pivot is the body's centre of mass: the moment about the tip, in the world frame
        moment = moment_at_body + np.cross(self._com_pose(self._attached, self._attached_link)[:3, 3] - tip[:3, 3], force)
        axial = float(force @ axis)
        shear = float(np.linalg.norm(force - axial * axis))
        peel = float(np.linalg.norm(moment - float(moment @ axis) * axis)) / NOZZLE_RADIUS
        if axial < -HANDOVER_COMPRESSION and self._near(self._attached):
            self._press()
            return
        load = max(0.0, axial) + shear + peel
        self._load += (load - self._load) * (1.0 - math.exp(-self._clock.dt / LOAD_FILTER_TIME))
        holding = HOLDING_FORCE
        if self._load > holding:
            body = self._attached
            message = f"lost seal: the load on body {body} ({self._load:.1f} N) exceeds the seal's holding force ({holding:.1f} N)"
            self._release()
            self._lost = body
            self._log.fault(self._device, "lost_seal", message)
