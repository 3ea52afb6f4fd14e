"""Training and held-out images for paper B's detector: table-world scenes rendered with domain randomisation.

**Uses the simulator and its ground truth** (pybullet bodies, the renderer's segmentation mask):
this is the evaluation layer's, never a skill's.

A scene (seeded: :func:`scene_seed`) on the table of the shipped ``table`` workspace, seen by its
overhead camera at 960 x 540 (``KINECT_V2_COLOUR_QHD``):

- **class objects**: 1 to 8 of apple, banana, cup, bottle (repeats allowed), each scaled by 0.9-1.1,
  in a class colour (:func:`~.detection_appearance.class_colour`, or one of the simulation's own
  ``PALETTES`` colours a quarter of the time) and often a procedural texture; cups and bottles
  upright or lying on their side, apples tilted, bananas on either side; at a random yaw. Most
  stand around a random cluster centre, about a third touching an object placed before (a gap of
  0.5-4 mm between their footprints), none overlapping;
- **distractors**: 0 to 5 shapes that are none of the classes, in their family's colours:
  training boxes (half of them in the table world's own box colours), cylinders and spheres; held-out capsules, cones and hexagonal prisms, in hue
  and grey ranges disjoint from the training ones (:mod:`~.detection_appearance`);
- **the table top** in a procedural texture of its family (training: solid, wood, mottled;
  held-out: tiles, granite, weave), now and then the simulation's own grey;
- **the MICO2** at its base in a random arm pose around home (85 % of scenes; it occludes), and
  a floor under the table in half the scenes (else pybullet's background shows);
- per view (:data:`VIEWS_PER_SCENE` of each scene): the light (direction on the upper
  hemisphere, colour, ambient/diffuse/specular coefficients) and the camera (its pose jittered
  by ~2 cm sideways, -6..+8 cm in height and up to 3 degrees of rotation) drawn anew; pixel
  noise (sigma 1-4 grey levels) on half the images.

Bodies are visual only (no collision shapes, no physics steps): objects are placed resting on the
table from their meshes. Labels come from the segmentation mask of the colour render
(:func:`boxes_from_segmentation`): each class object's box is the bounding box of its *visible*
pixels, as pixel edges; an object with fewer than :data:`MIN_VISIBLE_PIXELS` visible pixels is
dropped (not labelled; its pixels then count as background).

Splits: ``train`` scenes draw from the training family with seeds from ``(0, seed, scene)``;
``heldout`` scenes draw from the held-out family with seeds from ``(1, scene)`` (one fixed set,
whatever the training seed): other seeds, other distractors, other table textures.

Cache (:func:`ensure_cached`): ``DIR/<split>-s<seed>/`` holds ``manifest.json`` (generator
version, split, seed, views per scene), and per image ``NNNNNN.png`` (the 960 x 540 colour image)
and ``NNNNNN.json`` (its boxes and class names). Image ``i`` is view ``i % VIEWS_PER_SCENE`` of
scene ``i // VIEWS_PER_SCENE``; a rerun renders only the scenes whose files are missing, in worker
processes (one EGL renderer each).
"""

from __future__ import annotations

import json
import math
import tempfile
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import Any, Literal, TypeAlias

import numpy as np
from clutterbt.backends.camera_model import KINECT_V2_COLOUR_QHD
from clutterbt.backends.frames import axis_angle_matrix, matrix_to_quaternion
from clutterbt.backends.polygons import convex_hull, polygon_gap
from clutterbt.skills.clear_then_grasp.types import CLASSES
from numpy.typing import NDArray

from . import detection_appearance as look

__all__ = [
    "GENERATOR_VERSION",
    "MIN_VISIBLE_PIXELS",
    "VIEWS_PER_SCENE",
    "LabelledImage",
    "Placement",
    "Split",
    "boxes_from_segmentation",
    "ensure_cached",
    "load_cached",
    "render_images",
    "sample_layout",
    "scene_seed",
]

Split: TypeAlias = Literal["train", "heldout"]
FloatArray: TypeAlias = NDArray[np.float64]

GENERATOR_VERSION = 2
"""Bumped whenever the images a seed gives change: a cache of another version is refused."""

SIM_BOX_SHARE = 0.5
"""Share of the training boxes coloured as the table world's own obstacle boxes (``PALETTES["box"]``:
cardboard, teal, orange): the episodes' scenes have them beside the classes, and an orange box
outside the distractors' hues was taken for a cup at 0.93 (generator version 1)."""

VIEWS_PER_SCENE = 2
"""Images rendered of each scene (new light and camera pose each)."""

MIN_VISIBLE_PIXELS = 120
"""Least visible pixels (960 x 540 image) of a labelled object; a whole apple shows ~1100."""

ROBOT_ZONE = ((0.0, 0.0), 0.12)
"""Centre (x, y) and radius (m) of the MICO2's base on the table: nothing is placed there."""

TABLE_MARGIN = 0.015
"""Least distance (m) between a footprint and the table's edge."""

SIM_TABLE_RGB: tuple[float, float, float] = (0.62, 0.60, 0.57)
"""The simulation's own table colour (``table_world.TABLE_RGBA``), used for some scenes."""


@dataclass(frozen=True)
class LabelledImage:
    """One generated image and its labels.

    Attributes:
        rgb: uint8 (540, 960, 3) RGB, the overhead camera's colour image.
        boxes: float32 (N, 4) ``(u0, v0, u1, v1)`` pixel edges of the visible part of each object.
        labels: int64 (N,) class indices 1..C (``CLASSES[label - 1]``).
    """

    rgb: NDArray[np.uint8]
    boxes: NDArray[np.float32]
    labels: NDArray[np.int64]


@dataclass(frozen=True)
class Placement:
    """One body of a scene, resting on the table.

    Attributes:
        kind: ``class`` (one of :data:`CLASSES`) or ``distractor``.
        name: the class or the distractor's shape.
        size: the distractor's dimensions (:func:`~.detection_appearance.primitive_mesh`), m; () for a class object.
        scale: uniform scale of a class object's mesh.
        rotation: (3, 3) object frame -> world, m.
        position: (3,) world position of the object frame's origin, m.
        colour: RGB in [0, 1].
        texture_seed: seeds its texture (None: a plain colour).
    """

    kind: Literal["class", "distractor"]
    name: str
    size: tuple[float, ...]
    scale: float
    rotation: FloatArray
    position: FloatArray
    colour: tuple[float, float, float]
    texture_seed: int | None


def scene_seed(split: Split, seed: int, scene: int) -> int:
    """The seed of scene ``scene`` of ``split`` (module docstring): 63-bit, from numpy's SeedSequence."""
    entropy = [0, seed, scene] if split == "train" else [1, scene]
    return int(np.random.SeedSequence(entropy).generate_state(1, dtype=np.uint64)[0]) >> 1


def family_of(split: Split) -> str:
    """The appearance family of a split (``train`` or ``heldout``)."""
    return "train" if split == "train" else "heldout"


# --------------------------------------------------------------------------------------------------
# Layout: what stands where (pure)


def _rotation(name: str, rng: np.random.Generator) -> FloatArray:
    """A resting orientation of class ``name`` before its yaw."""
    if name in ("cup", "bottle") and rng.random() < 0.4:  # lying on its side
        return axis_angle_matrix((1.0, 0.0, 0.0), math.pi / 2)
    if name == "apple":
        axis = rng.normal(size=3)
        axis[2] = 0.0
        return axis_angle_matrix(axis / max(float(np.linalg.norm(axis)), 1e-9), float(rng.uniform(0.0, math.radians(30.0))))
    if name == "banana" and rng.random() < 0.3:  # on its other side
        return axis_angle_matrix((1.0, 0.0, 0.0), math.pi)
    return np.eye(3)


def _distractor_size(shape: str, rng: np.random.Generator) -> tuple[float, ...]:
    if shape == "box":
        return (float(rng.uniform(0.03, 0.14)), float(rng.uniform(0.03, 0.14)), float(rng.uniform(0.02, 0.15)))
    if shape == "sphere":
        return (float(rng.uniform(0.02, 0.05)),)
    if shape == "capsule":
        r = float(rng.uniform(0.015, 0.035))
        return (r, float(rng.uniform(2.5 * r, 0.16)))
    return (float(rng.uniform(0.02, 0.06)), float(rng.uniform(0.03, 0.16)))  # cylinder, cone, prism


def _distractor_rotation(shape: str, rng: np.random.Generator) -> FloatArray:
    if shape in ("cylinder", "capsule", "prism") and rng.random() < 0.4:
        return axis_angle_matrix((1.0, 0.0, 0.0), math.pi / 2)
    return np.eye(3)


def sample_layout(
    rng: np.random.Generator,
    split: Split,
    class_vertices: dict[str, FloatArray],
    table_bounds: tuple[tuple[float, float], tuple[float, float]],
    palettes: dict[str, list[tuple[float, float, float]]],
) -> list[Placement]:
    """The bodies of one scene (module docstring): classes first, then distractors; resting on z = 0.

    Args:
        rng: the scene's generator.
        split: which family the distractors come from.
        class_vertices: each class's mesh vertices (N, 3), m, object frame (origin at the bottom centre).
        table_bounds: ``((x_min, x_max), (y_min, y_max))`` of the table top, m.
        palettes: the simulation's named colours of each class and of its obstacle boxes (``box``;
            some objects take one of them).
    """
    family = family_of(split)
    shapes = look.DISTRACTOR_SHAPES[family]
    n_classes = int(rng.integers(1, 9))
    n_distractors = int(rng.integers(0, 6))
    (x0, x1), (y0, y1) = table_bounds
    centre = np.array([rng.uniform(0.25, 0.70), rng.uniform(-0.35, 0.35)])
    placed: list[FloatArray] = []
    out: list[Placement] = []
    for k in range(n_classes + n_distractors):
        yaw = axis_angle_matrix((0.0, 0.0, 1.0), float(rng.uniform(-math.pi, math.pi)))
        if k < n_classes:
            name = CLASSES[int(rng.integers(len(CLASSES)))]
            scale = float(rng.uniform(0.9, 1.1))
            rotation = yaw @ _rotation(name, rng)
            vertices = class_vertices[name] * scale
            size: tuple[float, ...] = ()
            if rng.random() < 0.25:
                options = palettes[name]
                colour = options[int(rng.integers(len(options)))]
                texture: int | None = None
            else:
                colour = look.class_colour(name, rng)
                texture = int(rng.integers(2**31))
            kind: Literal["class", "distractor"] = "class"
        else:
            name = shapes[int(rng.integers(len(shapes)))]
            scale = 1.0
            size = _distractor_size(name, rng)
            rotation = yaw @ _distractor_rotation(name, rng)
            vertices = look.primitive_mesh(name, size).vertices
            if name == "box" and family == "train" and rng.random() < SIM_BOX_SHARE:
                options = palettes["box"]  # the table world's own obstacle boxes (cardboard, teal, orange)
                colour = options[int(rng.integers(len(options)))]
            else:
                colour = look.distractor_colour(family, rng)
            texture = int(rng.integers(2**31)) if rng.random() < 0.3 else None
            kind = "distractor"
        turned = vertices @ rotation.T
        outline = convex_hull(turned[:, :2])
        xy = _place(outline, placed, centre, rng, ((x0 + TABLE_MARGIN, x1 - TABLE_MARGIN), (y0 + TABLE_MARGIN, y1 - TABLE_MARGIN)))
        if xy is None:
            continue
        placed.append(outline + xy)
        position = np.array([xy[0], xy[1], -float(turned[:, 2].min())])
        out.append(Placement(kind, name, size, scale, rotation, position, (float(colour[0]), float(colour[1]), float(colour[2])), texture))
    return out


def _place(
    outline: FloatArray,
    placed: list[FloatArray],
    centre: FloatArray,
    rng: np.random.Generator,
    bounds: tuple[tuple[float, float], tuple[float, float]],
) -> FloatArray | None:
    """Where (x, y) to put a footprint ``outline`` (K, 2, relative to the object's origin): touching one placed, or free; None if it does not fit."""
    (x0, x1), (y0, y1) = bounds
    (rx, ry), radius = ROBOT_ZONE

    def fits(poly: FloatArray, least_gap: float) -> bool:
        inside = bool(np.all((poly[:, 0] >= x0) & (poly[:, 0] <= x1) & (poly[:, 1] >= y0) & (poly[:, 1] <= y1)))
        clear_of_robot = bool(np.all(np.hypot(poly[:, 0] - rx, poly[:, 1] - ry) > radius))
        return inside and clear_of_robot and all(polygon_gap(poly, q) >= least_gap for q in placed)

    touching = bool(placed) and rng.random() < 0.35
    for _ in range(60):
        if touching:
            other = placed[int(rng.integers(len(placed)))]
            gap = float(rng.uniform(0.0005, 0.004))
            direction = np.array([math.cos(phi := float(rng.uniform(-math.pi, math.pi))), math.sin(phi)])
            lo, hi = 0.0, 0.5  # bisection on the distance from the other's centre along `direction`
            for _ in range(20):
                mid = 0.5 * (lo + hi)
                g = polygon_gap(outline + other.mean(axis=0) + mid * direction, other)
                lo, hi = (mid, hi) if g < gap else (lo, mid)
            xy = other.mean(axis=0) + hi * direction
            if fits(outline + xy, 0.0004):
                return np.asarray(xy, dtype=np.float64)
        else:
            xy = centre + rng.normal(scale=0.17, size=2)
            if fits(outline + xy, 0.006):
                return np.asarray(xy, dtype=np.float64)
    return None


# --------------------------------------------------------------------------------------------------
# Labels (pure)


def boxes_from_segmentation(
    seg: NDArray[np.integer], labelled: dict[int, int], min_pixels: int = MIN_VISIBLE_PIXELS
) -> tuple[NDArray[np.float32], NDArray[np.int64]]:
    """Boxes of the visible pixels of each labelled body in a segmentation mask.

    Args:
        seg: (H, W) body ids (pybullet's unique ids; -1 background).
        labelled: body id -> class index (1..C) of the bodies to label.
        min_pixels: a body with fewer visible pixels is dropped.

    Returns:
        boxes float32 (N, 4) ``(u0, v0, u1, v1)`` pixel edges (a body on columns 10..19 has
        ``u0 = 10``, ``u1 = 20``) and labels int64 (N,), in ``labelled``'s order.
    """
    boxes: list[list[float]] = []
    labels: list[int] = []
    for body, label in labelled.items():
        mask = seg == body
        if int(mask.sum()) < min_pixels:
            continue
        rows = np.flatnonzero(mask.any(axis=1))
        cols = np.flatnonzero(mask.any(axis=0))
        boxes.append([float(cols[0]), float(rows[0]), float(cols[-1] + 1), float(rows[-1] + 1)])
        labels.append(label)
    return np.asarray(boxes, dtype=np.float32).reshape(-1, 4), np.asarray(labels, dtype=np.int64)


# --------------------------------------------------------------------------------------------------
# Rendering (pybullet)


class SceneRenderer:
    """One pybullet client with an EGL renderer, the table, the robot and the meshes, rendering scene after scene.

    Use as a context manager; :meth:`render_scene` builds a scene's bodies, renders its views and
    removes them. Textures accumulate in the renderer, so a long run opens a new one every
    :data:`SCENES_PER_SESSION` scenes (:func:`render_images` does).
    """

    def __init__(self) -> None:
        self._client = -1
        self._tmp: tempfile.TemporaryDirectory[str] | None = None

    def __enter__(self) -> SceneRenderer:
        import pybullet as p  # noqa: PLC0415 - heavy: loaded when rendering, not with the CLI
        from clutterbt.backends.robot_model import mico2_model  # noqa: PLC0415
        from clutterbt.backends.sim import table_world  # noqa: PLC0415
        from clutterbt.backends.sim.native import native_stdout_silenced  # noqa: PLC0415
        from clutterbt.backends.sim.render import Renderer  # noqa: PLC0415
        from clutterbt.backends.table_objects import load_table_objects  # noqa: PLC0415
        from clutterbt.backends.workspace import shipped_workspace  # noqa: PLC0415

        self._p = p
        self._tmp = tempfile.TemporaryDirectory(prefix="clutterbt-detection-")
        self.dir = Path(self._tmp.name)
        with native_stdout_silenced():
            self._client = int(p.connect(p.DIRECT))
        self.renderer = Renderer.create(self._client, "egl")
        workspace = shipped_workspace("table")
        self.table_geometry = workspace.table
        self.camera = np.asarray(workspace.cameras[0].T_world_camera, dtype=np.float64)
        self.table = table_world.build_table(self._client, workspace.table)
        half = [2.0, 2.0, 0.01]
        floor_visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[1, 1, 1, 1], physicsClientId=self._client)
        self.floor = int(p.createMultiBody(0.0, -1, floor_visual, basePosition=[0.45, 0.0, -100.0], physicsClientId=self._client))
        model = mico2_model()
        self.robot = int(
            p.loadURDF(
                str(model.urdf_path),
                basePosition=model.base_pose[:3, 3].tolist(),
                useFixedBase=True,
                flags=p.URDF_USE_IMPLICIT_CYLINDER,
                physicsClientId=self._client,
            )
        )
        self.robot_base = model.base_pose[:3, 3].tolist()
        names = {
            p.getJointInfo(self.robot, j, physicsClientId=self._client)[1].decode(): j
            for j in range(p.getNumJoints(self.robot, physicsClientId=self._client))
        }
        self.joints = [
            (names[n], model.home[n], model.joint_limits[n].lower, model.joint_limits[n].upper, n.startswith("mico_joint_finger")) for n in model.home
        ]
        models = load_table_objects()
        self.class_files: dict[str, Path] = {}
        self.class_vertices: dict[str, FloatArray] = {}
        for name in CLASSES:
            vertices, triangles = models[name].load_mesh()
            self.class_vertices[name] = vertices
            mesh = look.with_cylindrical_uv(*table_world.crease_normals(vertices, triangles))
            self.class_files[name] = look.write_obj(self.dir / f"{name}.obj", mesh)
        self.palettes = {name: list(table_world.PALETTES[name].values()) for name in (*CLASSES, "box")}
        (cx, cy), (sx, sy) = self.table_geometry.center_xy, self.table_geometry.size_xy
        self.table_bounds = ((cx - sx / 2, cx + sx / 2), (cy - sy / 2, cy + sy / 2))
        self._files = 0
        return self

    def __exit__(self, *exc: object) -> None:
        if self._client >= 0:
            self.renderer.close()
            self._p.disconnect(physicsClientId=self._client)
            self._client = -1
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None

    def _file(self, suffix: str) -> Path:
        self._files += 1
        return self.dir / f"f{self._files:06d}{suffix}"

    def _texture(self, image: NDArray[np.uint8]) -> int:
        return int(self._p.loadTexture(str(look.write_texture(self._file(".png"), image)), physicsClientId=self._client))

    def _body(self, placement: Placement, rng: np.random.Generator) -> int:
        p, cid = self._p, self._client
        if placement.kind == "class":
            path = self.class_files[placement.name]
            scale = [placement.scale] * 3
        else:
            path = look.write_obj(self._file(".obj"), look.primitive_mesh(placement.name, placement.size))
            scale = [1.0, 1.0, 1.0]
        visual = p.createVisualShape(p.GEOM_MESH, fileName=str(path), meshScale=scale, rgbaColor=[*placement.colour, 1.0], physicsClientId=cid)
        body = int(
            p.createMultiBody(
                0.0,
                -1,
                visual,
                basePosition=placement.position.tolist(),
                baseOrientation=matrix_to_quaternion(placement.rotation).tolist(),
                physicsClientId=cid,
            )
        )
        if placement.texture_seed is not None:
            texture_rng = np.random.default_rng(placement.texture_seed)
            image = (
                look.object_texture(placement.name, placement.colour, texture_rng)
                if placement.kind == "class"
                else look.table_texture(["mottled", "weave", "wood", "tiles"][int(texture_rng.integers(4))], texture_rng, size=64)
            )
            if image is not None:
                p.changeVisualShape(body, -1, textureUniqueId=self._texture(image), rgbaColor=[1.0, 1.0, 1.0, 1.0], physicsClientId=cid)
        return body

    def _dress(self, rng: np.random.Generator, split: Split) -> None:
        """The table's texture, the floor and the robot's pose of a scene."""
        p, cid = self._p, self._client
        family = family_of(split)
        if rng.random() < 0.15:
            table_image = np.broadcast_to(np.round(np.array(SIM_TABLE_RGB) * 255).astype(np.uint8), (4, 4, 3)).copy()
        else:
            kinds = look.TABLE_TEXTURES[family]
            table_image = look.table_texture(kinds[int(rng.integers(len(kinds)))], rng)
        p.changeVisualShape(self.table, -1, textureUniqueId=self._texture(table_image), rgbaColor=[1.0, 1.0, 1.0, 1.0], physicsClientId=cid)
        if rng.random() < 0.5:
            floor_image = look.table_texture(["solid", "mottled", "tiles", "granite"][int(rng.integers(4))], rng, size=128)
            p.changeVisualShape(self.floor, -1, textureUniqueId=self._texture(floor_image), rgbaColor=[1.0, 1.0, 1.0, 1.0], physicsClientId=cid)
            p.resetBasePositionAndOrientation(self.floor, [0.45, 0.0, -float(rng.uniform(0.5, 0.9))], [0, 0, 0, 1], physicsClientId=cid)
        else:
            p.resetBasePositionAndOrientation(self.floor, [0.45, 0.0, -100.0], [0, 0, 0, 1], physicsClientId=cid)
        if rng.random() < 0.85:
            p.resetBasePositionAndOrientation(self.robot, self.robot_base, [0, 0, 0, 1], physicsClientId=cid)
            for index, home, lower, upper, finger in self.joints:
                q = (
                    float(rng.uniform(lower, upper))
                    if finger
                    else home + float(rng.uniform(-0.6, 0.6)) * (2.0 if index == self.joints[0][0] else 1.0)
                )
                p.resetJointState(self.robot, index, q, 0.0, physicsClientId=cid)
        else:
            p.resetBasePositionAndOrientation(self.robot, [0.0, 0.0, -50.0], [0, 0, 0, 1], physicsClientId=cid)

    def render_scene(self, split: Split, seed: int, scene: int, views: int = VIEWS_PER_SCENE) -> list[LabelledImage]:
        """Build scene ``scene`` of ``split`` (seed ``seed``), render ``views`` labelled images, remove its bodies."""
        from clutterbt.backends.sim.render import Lighting  # noqa: PLC0415

        rng = np.random.default_rng(scene_seed(split, seed, scene))
        self._dress(rng, split)
        layout = sample_layout(rng, split, self.class_vertices, self.table_bounds, self.palettes)
        bodies = [self._body(placement, rng) for placement in layout]
        labelled = {b: CLASSES.index(pl.name) + 1 for b, pl in zip(bodies, layout, strict=True) if pl.kind == "class"}
        images: list[LabelledImage] = []
        try:
            for _ in range(views):
                elevation = float(rng.uniform(math.radians(35.0), math.radians(90.0)))
                azimuth = float(rng.uniform(-math.pi, math.pi))
                tint = rng.uniform(0.75, 1.0, size=3)
                self.renderer.lighting = Lighting(
                    direction=(math.cos(elevation) * math.cos(azimuth), math.cos(elevation) * math.sin(azimuth), math.sin(elevation)),
                    colour=(float(tint[0]), float(tint[1]), float(tint[2])),
                    ambient=float(rng.uniform(0.35, 0.8)),
                    diffuse=float(rng.uniform(0.2, 0.6)),
                    specular=float(rng.uniform(0.0, 0.3)),
                )
                view = self.renderer.render(KINECT_V2_COLOUR_QHD, _jitter(self.camera, rng), segmentation=True)
                assert view.seg is not None
                rgb = view.rgb
                if rng.random() < 0.5:
                    noise = rng.standard_normal(size=rgb.shape, dtype=np.float32) * np.float32(rng.uniform(1.0, 4.0))
                    rgb = np.clip(rgb.astype(np.float32) + noise, 0, 255).astype(np.uint8)
                boxes, labels = boxes_from_segmentation(view.seg, labelled)
                images.append(LabelledImage(np.ascontiguousarray(rgb), boxes, labels))
        finally:
            for body in bodies:
                self._p.removeBody(body, physicsClientId=self._client)
        return images


SCENES_PER_SESSION = 60
"""Scenes one :class:`SceneRenderer` renders before a fresh one takes over (its textures are released)."""


def _jitter(T_world_camera: FloatArray, rng: np.random.Generator) -> FloatArray:  # noqa: N803 - frame names are capitalised
    """The camera pose moved by ~2 cm sideways, -6..+8 cm up and turned up to 3 degrees about a random axis."""
    out = np.array(T_world_camera, dtype=np.float64)
    out[:3, 3] += [rng.normal(scale=0.02), rng.normal(scale=0.02), rng.uniform(-0.06, 0.08)]
    axis = rng.normal(size=3)
    out[:3, :3] = axis_angle_matrix(axis / max(float(np.linalg.norm(axis)), 1e-9), float(rng.uniform(0.0, math.radians(3.0)))) @ out[:3, :3]
    return out


def render_images(split: Split, seed: int, scenes: Sequence[int], views: int = VIEWS_PER_SCENE) -> Iterator[tuple[int, list[LabelledImage]]]:
    """Render ``scenes`` of ``split`` in this process; yields ``(scene, its images)`` in order."""
    for start in range(0, len(scenes), SCENES_PER_SESSION):
        with SceneRenderer() as renderer:
            for scene in scenes[start : start + SCENES_PER_SESSION]:
                yield scene, renderer.render_scene(split, seed, scene, views)


# --------------------------------------------------------------------------------------------------
# Cache


def _cache_folder(cache: Path, split: Split, seed: int) -> Path:
    return cache / (f"{split}-s{seed}" if split == "train" else split)


def _manifest(split: Split, seed: int) -> dict[str, Any]:
    return {"generator_version": GENERATOR_VERSION, "split": split, "seed": seed if split == "train" else None, "views_per_scene": VIEWS_PER_SCENE}


def _write(folder: Path, index: int, image: LabelledImage) -> None:
    import cv2  # noqa: PLC0415 - heavy: loaded when writing

    name = f"{index:06d}"
    if not cv2.imwrite(str(folder / f"{name}.png"), np.ascontiguousarray(image.rgb[:, :, ::-1])):
        raise OSError(f"cannot write {folder / name}.png")
    labels = {"boxes": np.round(image.boxes.astype(np.float64), 2).tolist(), "classes": [CLASSES[int(k) - 1] for k in image.labels]}
    partial = folder / f"{name}.json.partial"
    partial.write_text(json.dumps(labels) + "\n", encoding="utf-8")
    partial.replace(folder / f"{name}.json")  # the label file last: its presence says the image is complete


def _render_chunk(split: Split, seed: int, scenes: list[int], folder: str) -> int:
    """Worker: render ``scenes`` into ``folder``; the number of images written."""
    written = 0
    for scene, images in render_images(split, seed, scenes):
        for view, image in enumerate(images):
            _write(Path(folder), scene * VIEWS_PER_SCENE + view, image)
            written += 1
    return written


def ensure_cached(
    cache: Path, split: Split, seed: int, count: int, *, workers: int = 1, advance: Callable[[int], None] | None = None, chunk: int = 30
) -> Path:
    """Make sure images ``0..count-1`` of ``split`` are in ``cache`` (render the missing scenes); their folder.

    Args:
        cache: the cache directory (made if missing).
        split: ``train`` or ``heldout``.
        seed: the training data's seed (ignored for ``heldout``).
        count: images wanted.
        workers: rendering processes (each with its own EGL renderer).
        advance: called with the number of images each time some are written (a progress bar).
        chunk: scenes per worker task.

    Raises:
        ValueError: the folder holds a cache of another generator version, split or seed.
    """
    folder = _cache_folder(cache, split, seed)
    folder.mkdir(parents=True, exist_ok=True)
    manifest = folder / "manifest.json"
    wanted = _manifest(split, seed)
    if manifest.exists():
        found = json.loads(manifest.read_text(encoding="utf-8"))
        if found != wanted:
            raise ValueError(f"{folder} holds images of another generator ({found}, wanted {wanted}): remove it or use another cache directory")
    else:
        manifest.write_text(json.dumps(wanted) + "\n", encoding="utf-8")
    n_scenes = -(-count // VIEWS_PER_SCENE)
    missing = [s for s in range(n_scenes) if not all((folder / f"{s * VIEWS_PER_SCENE + v:06d}.json").exists() for v in range(VIEWS_PER_SCENE))]
    if advance is not None:
        advance(count - min(count, VIEWS_PER_SCENE * len(missing)))
    if not missing:
        return folder
    tasks = [missing[i : i + chunk] for i in range(0, len(missing), chunk)]
    if workers <= 1:
        for task in tasks:
            written = _render_chunk(split, seed, task, str(folder))
            if advance is not None:
                advance(written)
        return folder
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        futures = [pool.submit(_render_chunk, split, seed, task, str(folder)) for task in tasks]
        for future in as_completed(futures):
            written = future.result()
            if advance is not None:
                advance(written)
    return folder


def load_cached(folder: Path, count: int) -> list[LabelledImage]:
    """Images ``0..count-1`` of a cache folder (:func:`ensure_cached`), decoded.

    Raises:
        FileNotFoundError: an image or its labels is missing.
    """
    import cv2  # noqa: PLC0415 - heavy: loaded when reading

    out: list[LabelledImage] = []
    for index in range(count):
        name = f"{index:06d}"
        labels = json.loads((folder / f"{name}.json").read_text(encoding="utf-8"))
        bgr = cv2.imread(str(folder / f"{name}.png"), cv2.IMREAD_COLOR)
        if bgr is None:
            raise FileNotFoundError(f"{folder / name}.png is missing or unreadable")
        boxes = np.asarray(labels["boxes"], dtype=np.float32).reshape(-1, 4)
        classes = np.asarray([CLASSES.index(c) + 1 for c in labels["classes"]], dtype=np.int64)
        out.append(LabelledImage(np.ascontiguousarray(bgr[:, :, ::-1]), boxes, classes))
    return out
