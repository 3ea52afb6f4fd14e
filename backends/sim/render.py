"""Rendering one pybullet client from a pinhole camera: colour, true depth and body ids.

:class:`Renderer` renders with pybullet's EGL plugin (``eglRenderer``: OpenGL through Mesa's
software rasteriser llvmpipe, no GPU needed) when it loads, and with pybullet's CPU
TinyRenderer otherwise. The camera is the one of :mod:`clutterbt.backends.camera_model`:

- the projection matrix is built from the intrinsics exactly (``fx``, ``fy``, ``cx``, ``cy``;
  independent horizontal and vertical fields of view, an off-centre principal point), pixel
  ``(u, v)`` centred at ``(u + 0.5, v + 0.5)`` of the image plane, ``v`` down
  (:func:`projection_matrix`);
- the view matrix is the inverse of ``T_world_camera`` (the optical frame: z forward, x right,
  y down) followed by the turn to OpenGL's camera frame (y up, looking along -z): y and z
  flipped (:func:`view_matrix`);
- depth is the distance along the optical axis (not the length of the ray), metres, from the
  z-buffer: ``d = far * near / (far - (far - near) * z)`` (:func:`depth_from_zbuffer`); a
  pixel that sees nothing nearer than ``far`` is ``+inf``.

Accuracy (measured): EGL puts a sphere's centre within 0.1 px of where the intrinsics project
it, and its depth within 0.2 mm of the analytic depth of a 3 m ground square seen from 1 m.
TinyRenderer draws everything half a pixel right and up of that; :meth:`Renderer.render`
shifts its principal point to compensate, after which both paths cover the same pixels. Its
depth is off by up to 2.5 mm on that ground square (it does not interpolate depth exactly
across large tilted triangles) and within 1 mm on surfaces facing the camera.

Speed (2-core VM, llvmpipe, a plane and 30 boxes, 512 x 424): an EGL render of colour and depth
takes ~11-14 ms (~5 ms more with segmentation), a TinyRenderer one ~80-90 ms.

Facts about the EGL plugin that shape this module (pybullet 3.2.x):

- it renders only bodies created *after* it was loaded, and once loaded it serves every
  ``getCameraImage`` of its client, whatever the ``renderer`` argument: so
  :meth:`Renderer.create` must come before the scene is built (it refuses a client that has
  bodies), and a TinyRenderer is a client without the plugin;
- it renders into a 1024 x 768 window and resamples larger requests (nearest neighbour), so
  images are limited to :data:`EGL_MAX_SIZE`;
- a process has one instance of it at a time: a second instance (another client's) breaks
  the first, which then draws at most as many bodies as the second has and none created
  later; :meth:`Renderer.create` therefore gives TinyRenderer while another EGL renderer
  lives (:func:`egl_instance_live`), and EGL again once that one is closed;
- its lighting state persists between calls, so every render passes the whole
  :class:`Lighting` (frames are reproducible);
- it always renders a cast-shadow pass into a 4096 x 4096 16-bit shadow map first: on llvmpipe
  clearing that map is most of a small frame's cost (measured: 8.5 ms of a 4 x 4 image's 9 ms,
  half of a 512 x 424 frame's 20 ms), and pybullet offers no switch for it (``shadow=0`` and
  ``configureDebugVisualizer(COV_ENABLE_SHADOWS, 0)`` reach neither the plugin nor its
  renderer). :func:`disable_egl_shadow_map` turns the pass off through the plugin's own
  ``useShadowMap`` flag, found by name in the library's symbol table; when it cannot be found
  (another build), renders stay correct and take the extra time. TinyRenderer renders without
  shadows too (``shadow=0``), so both paths draw the same kind of image.
- the segmentation mask costs a second pass; it is rendered only when asked for
  (``ER_NO_SEGMENTATION_MASK`` otherwise);
- it loads meshes from files only (OBJ, STL, COLLADA): a ``GEOM_MESH`` visual shape made from
  ``vertices=``/``indices=`` is refused with "issue extracting mesh from COLLADA/STL file" and
  the process then crashes (segmentation fault). Write such meshes with :func:`write_obj` and
  pass ``fileName=``; its ``GEOM_PLANE`` visuals are not drawn either (``plane.urdf`` draws a
  mesh, so it is seen).

Every pybullet call names its client (``physicsClientId``): no module-level connection.
"""

from __future__ import annotations

import ctypes
import dataclasses
import importlib.util
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Literal, TypeAlias

import cv2
import numpy as np
import pybullet as p
from numpy.typing import NDArray

from ..camera_model import CameraIntrinsics
from ..frames import invert
from .native import native_stdout_silenced

__all__ = [
    "EGL_MAX_SIZE",
    "Lighting",
    "RenderResult",
    "Renderer",
    "RendererName",
    "depth_from_zbuffer",
    "disable_egl_shadow_map",
    "egl_instance_live",
    "egl_plugin_path",
    "projection_matrix",
    "view_matrix",
    "write_obj",
]

RendererName: TypeAlias = Literal["egl", "tiny"]

EGL_MAX_SIZE = (1024, 768)
"""Largest image (width, height) the EGL plugin renders without resampling: its window's size."""

_OPTICAL_TO_OPENGL = np.diag([1.0, -1.0, -1.0, 1.0])
"""Optical frame (x right, y down, z forward) -> OpenGL camera frame (x right, y up, z backward)."""


@dataclass(frozen=True)
class Lighting:
    """The light of every render (passed whole each time, see the module docstring).

    Attributes:
        direction: towards the light, world frame (normalised by the renderer).
        colour: RGB in [0, 1].
        distance: light distance (TinyRenderer's shadow and specular computations), m.
        ambient, diffuse, specular: the Phong coefficients (pybullet's defaults).
    """

    direction: tuple[float, float, float] = (0.3, -0.4, 1.0)
    colour: tuple[float, float, float] = (1.0, 1.0, 1.0)
    distance: float = 2.0
    ambient: float = 0.6
    diffuse: float = 0.35
    specular: float = 0.05


@dataclass(frozen=True)
class RenderResult:
    """One rendered view.

    Attributes:
        rgb: uint8 (H, W, 3).
        depth: float32 (H, W), metres along the optical axis; ``+inf`` where nothing is nearer than ``far``.
        seg: int32 (H, W) pybullet body unique ids, -1 for the background; None when not asked for.
    """

    rgb: NDArray[np.uint8]
    depth: NDArray[np.float32]
    seg: NDArray[np.int32] | None


def projection_matrix(intrinsics: CameraIntrinsics, near: float, far: float) -> NDArray[np.float64]:
    """The OpenGL projection (4, 4) of a pinhole camera, clipping at ``near`` and ``far`` metres.

    Maps a point of the OpenGL camera frame (x right, y up, looking along -z) to clip
    coordinates such that the optical-frame point ``(x, y, z)`` lands at the centre of pixel
    ``(fx x / z + cx, fy y / z + cy)``, with pixel ``(0, 0)`` the top-left one (pybullet
    returns rows top first). Mathematical (row-major) layout: pybullet wants
    ``matrix.flatten(order="F")`` (column-major), which :class:`Renderer` passes.
    """
    if not 0.0 < near < far:
        raise ValueError(f"need 0 < near < far, got near={near}, far={far}")
    w, h = float(intrinsics.width), float(intrinsics.height)
    matrix = np.zeros((4, 4))
    matrix[0, 0] = 2.0 * intrinsics.fx / w
    matrix[0, 2] = (w - 2.0 * intrinsics.cx - 1.0) / w
    matrix[1, 1] = 2.0 * intrinsics.fy / h
    matrix[1, 2] = (2.0 * intrinsics.cy + 1.0 - h) / h
    matrix[2, 2] = -(far + near) / (far - near)
    matrix[2, 3] = -2.0 * far * near / (far - near)
    matrix[3, 2] = -1.0
    return matrix


def view_matrix(T_world_camera: NDArray[np.float64]) -> NDArray[np.float64]:  # noqa: N803 - frame names are capitalised
    """The OpenGL view matrix (4, 4): world -> OpenGL camera frame, for an optical frame pose ``T_world_camera``.

    Mathematical (row-major) layout; pybullet wants ``matrix.flatten(order="F")``.
    """
    transform = np.asarray(T_world_camera, dtype=np.float64)
    if transform.shape != (4, 4):
        raise ValueError(f"T_world_camera must be 4x4, got {transform.shape}")
    return _OPTICAL_TO_OPENGL @ invert(transform)


def depth_from_zbuffer(zbuffer: NDArray[np.floating], near: float, far: float) -> NDArray[np.float32]:
    """Depth along the optical axis (float32 metres, same shape) of z-buffer values in [0, 1].

    ``d = far * near / (far - (far - near) * z)``, in float32 (the z-buffer's own precision; the
    arithmetic adds under 1 um at 1 m for near 0.1 m, far 5 m). The cleared buffer reads 1 give or take a
    float32 rounding (TinyRenderer's reads 0.99999994), so ``z >= 1 - 1e-6`` (nothing drawn, or
    a surface just short of ``far``: within 0.25 mm for near 0.1 m, far 5 m) gives ``+inf``.
    """
    z = np.asarray(zbuffer, dtype=np.float32)
    denominator = z * np.float32(near - far)
    denominator += np.float32(far)
    with np.errstate(divide="ignore"):
        depth = np.float32(far * near) / denominator
    depth[z >= _ZBUFFER_EMPTY] = np.inf
    return depth


_TINY_SHIFT = (-0.5, 0.5)
"""Principal-point correction (pixels) for TinyRenderer, which puts a point at ``(u + 0.5, v - 0.5)``
of where OpenGL (and the EGL plugin) put it: measured with spheres, ~0.5 px in each axis."""

_ZBUFFER_EMPTY = np.float32(1.0 - 1.0e-6)
"""z-buffer value from which a pixel counts as empty (see :func:`depth_from_zbuffer`)."""


def write_obj(path: str | Path, vertices: NDArray[np.floating], triangles: NDArray[np.integer]) -> Path:
    """Write a triangle mesh as a Wavefront OBJ file (what the EGL plugin can load); returns the path.

    Args:
        path: the file to write.
        vertices: (N, 3) metres.
        triangles: (M, 3) zero-based vertex indices, counter-clockwise seen from outside.
    """
    v = np.asarray(vertices, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64)
    if v.ndim != 2 or v.shape[1] != 3 or t.ndim != 2 or t.shape[1] != 3 or len(t) == 0:
        raise ValueError(f"need vertices (N, 3) and triangles (M, 3), got {v.shape} and {t.shape}")
    if t.min() < 0 or t.max() >= len(v):
        raise ValueError(f"triangle indices must lie in [0, {len(v)})")
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in v] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in t]
    target = Path(path)
    target.write_text("\n".join(lines) + "\n", encoding="ascii")
    return target


def egl_plugin_path() -> str | None:
    """The file of pybullet's EGL renderer plugin (the ``eglRenderer`` module), or None when not installed."""
    spec = importlib.util.find_spec("eglRenderer")
    return spec.origin if spec is not None and spec.origin else None


class Renderer:
    """Renders one pybullet client; create it with :meth:`create` before building the scene.

    Attributes:
        name: ``egl`` (the EGL plugin, OpenGL through Mesa) or ``tiny`` (pybullet's TinyRenderer).
        client_id: the pybullet client it renders.
        lighting: the light of every render.
        reason: why it is the renderer it is (for logs: ``prefer="tiny"``, the plugin missing, ...).
        shadow_map_disabled: whether the EGL plugin's shadow pass is off (see the module docstring).
    """

    def __init__(
        self,
        client_id: int,
        name: RendererName,
        plugin_id: int | None = None,
        lighting: Lighting | None = None,
        reason: str = "",
        shadow_map_disabled: bool = False,
    ) -> None:
        self.client_id = client_id
        self.name: RendererName = name
        self.lighting = lighting or Lighting()
        self.reason = reason
        self.shadow_map_disabled = shadow_map_disabled
        self._plugin_id = plugin_id

    @classmethod
    def create(cls, client_id: int, prefer: RendererName = "egl", lighting: Lighting | None = None) -> Renderer:
        """A renderer for ``client_id``: EGL when ``prefer == "egl"`` and the plugin can serve it, else TinyRenderer.

        EGL falls back to TinyRenderer (``reason`` says why) when the plugin is not installed,
        fails to load, or already serves another client of this process: a second live
        instance of the plugin breaks the first (measured: the first then draws at most as many
        bodies as the second has, and no new ones), so one process has one EGL renderer at a
        time. Close it (:meth:`close`) and the next :meth:`create` can have the plugin again.

        Raises:
            ValueError: the plugin would load but the client already has bodies (it would not see them).
        """
        if prefer not in ("egl", "tiny"):
            raise ValueError(f"prefer must be 'egl' or 'tiny', got {prefer!r}")
        if prefer == "tiny":
            return cls(client_id, "tiny", lighting=lighting, reason='prefer="tiny"')
        path = egl_plugin_path()
        if path is None:
            return cls(client_id, "tiny", lighting=lighting, reason="the eglRenderer plugin is not installed")
        if egl_instance_live(path):
            return cls(client_id, "tiny", lighting=lighting, reason="the EGL plugin already serves another client of this process")
        if p.getNumBodies(physicsClientId=client_id) > 0:
            raise ValueError(
                f"pybullet client {client_id} already has bodies: create the EGL renderer before building the scene (the plugin renders only bodies created after it loads)"
            )
        with native_stdout_silenced():
            plugin_id = int(p.loadPlugin(path, "_eglRendererPlugin", physicsClientId=client_id))
        if plugin_id < 0:
            return cls(client_id, "tiny", lighting=lighting, reason="the eglRenderer plugin failed to load")
        return cls(client_id, "egl", plugin_id, lighting, "the EGL plugin loaded", disable_egl_shadow_map(path))

    def render(
        self,
        intrinsics: CameraIntrinsics,
        T_world_camera: NDArray[np.float64],  # noqa: N803 - frame names are capitalised
        near: float = 0.1,
        far: float = 5.0,
        segmentation: bool = False,
    ) -> RenderResult:
        """Render the client's scene from the optical frame ``T_world_camera`` (4x4) with ``intrinsics``.

        Args:
            intrinsics: image size and pinhole model of the rendered image.
            T_world_camera: pose of the optical frame (z forward, x right, y down) in the world.
            near: near clipping distance along the optical axis, metres.
            far: far clipping distance along the optical axis, metres.
            segmentation: also render the body-id mask (a second pass with EGL).

        Returns:
            rgb uint8 (H, W, 3), depth float32 (H, W) metres along the optical axis (``+inf``
            where empty), seg int32 (H, W) body ids or None.

        Raises:
            ValueError: bad clipping distances, or an image larger than :data:`EGL_MAX_SIZE` with EGL.
            RuntimeError: the renderer was closed.
        """
        if self._closed:
            raise RuntimeError("the renderer is closed")
        width, height = intrinsics.width, intrinsics.height
        if self.name == "egl" and (width > EGL_MAX_SIZE[0] or height > EGL_MAX_SIZE[1]):
            raise ValueError(
                f"the EGL plugin renders at most {EGL_MAX_SIZE[0]}x{EGL_MAX_SIZE[1]} pixels without resampling, asked for {width}x{height}"
            )
        if self.name == "tiny":  # TinyRenderer draws half a pixel right and up of OpenGL's pixel centres
            intrinsics = dataclasses.replace(intrinsics, cx=intrinsics.cx + _TINY_SHIFT[0], cy=intrinsics.cy + _TINY_SHIFT[1])
        projection = projection_matrix(intrinsics, near, far)
        view = view_matrix(T_world_camera)
        light = self.lighting
        _, _, rgba, zbuffer, seg = p.getCameraImage(
            width,
            height,
            viewMatrix=view.flatten(order="F").tolist(),
            projectionMatrix=projection.flatten(order="F").tolist(),
            lightDirection=list(light.direction),
            lightColor=list(light.colour),
            lightDistance=light.distance,
            shadow=0,
            lightAmbientCoeff=light.ambient,
            lightDiffuseCoeff=light.diffuse,
            lightSpecularCoeff=light.specular,
            renderer=p.ER_BULLET_HARDWARE_OPENGL if self.name == "egl" else p.ER_TINY_RENDERER,
            flags=0 if segmentation else p.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self.client_id,
        )
        # OpenCV drops the alpha channel ~100x faster than a numpy slice copy (0.02 ms vs 2 ms here)
        rgb = np.asarray(cv2.cvtColor(np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4), cv2.COLOR_RGBA2RGB), dtype=np.uint8)
        depth = depth_from_zbuffer(np.asarray(zbuffer, dtype=np.float32).reshape(height, width), near, far)
        mask = np.asarray(seg, dtype=np.int32).reshape(height, width).copy() if segmentation else None
        return RenderResult(rgb, depth, mask)

    @property
    def _closed(self) -> bool:
        return self.client_id < 0

    def close(self) -> None:
        """Unload the EGL plugin (if any); the renderer cannot render afterwards. Idempotent."""
        if self._plugin_id is not None and p.isConnected(physicsClientId=self.client_id):
            with native_stdout_silenced():
                p.unloadPlugin(self._plugin_id, physicsClientId=self.client_id)
        self._plugin_id = None
        self.client_id = -1

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, trace: TracebackType | None) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Renderer(client_id={self.client_id}, name={self.name!r})"


def disable_egl_shadow_map(plugin_path: str) -> bool:
    """Turn off the EGL plugin's cast-shadow pass in this process; whether it is off now.

    The plugin's renderer keeps the switch in a one-byte global, ``useShadowMap``, that no
    API reaches. This finds its offset in the library's ELF symbol table, the library's load
    address in ``/proc/self/maps``, checks the byte holds a bool, and clears it. The flag is
    the plugin's, shared by all its instances in the process; clearing it again is harmless.
    Returns False (and changes nothing) on anything unexpected: not Linux, no symbol table,
    no such symbol, the library not mapped, a value that is not 0 or 1.
    """
    if not sys.platform.startswith("linux"):
        return False
    try:
        offset = _elf_symbol_value(Path(plugin_path), b"useShadowMap", size=1)
        base = _load_base(Path(plugin_path))
    except OSError:
        return False
    if offset is None or base is None:
        return False
    flag = ctypes.c_uint8.from_address(base + offset)
    if flag.value not in (0, 1):
        return False
    flag.value = 0
    return True


def egl_instance_live(plugin_path: str) -> bool:
    """Whether an instance of the EGL plugin exists in this process.

    Read from the plugin's own ``static gWindow`` pointer (set while an instance lives), found like
    ``useShadowMap`` (:func:`disable_egl_shadow_map`); False when the library is not mapped
    (nothing loaded it) or the pointer cannot be found (another build: then nothing is known).
    """
    if not sys.platform.startswith("linux"):
        return False
    try:
        base = _load_base(Path(plugin_path))
        offset = _elf_symbol_value(Path(plugin_path), b"_ZL7gWindow", size=8) if base is not None else None  # a C++ file-static: mangled
    except OSError:
        return False
    if base is None or offset is None:
        return False
    return ctypes.c_uint64.from_address(base + offset).value != 0


def _elf_symbol_value(path: Path, name: bytes, size: int) -> int | None:
    """``st_value`` of the OBJECT symbol ``name`` of ``size`` bytes in a 64-bit little-endian ELF file's ``.symtab``."""
    with path.open("rb") as f:
        header = f.read(64)
        if header[:4] != b"\x7fELF" or header[4] != 2 or header[5] != 1:
            return None
        shoff = int.from_bytes(header[0x28:0x30], "little")
        shentsize = int.from_bytes(header[0x3A:0x3C], "little")
        shnum = int.from_bytes(header[0x3C:0x3E], "little")
        if shentsize != 64 or shnum == 0:
            return None
        f.seek(shoff)
        sections = np.frombuffer(f.read(shentsize * shnum), dtype=_ELF64_SHDR)
        symtabs = np.flatnonzero(sections["type"] == 2)  # SHT_SYMTAB
        if symtabs.size == 0:
            return None
        symtab = sections[symtabs[0]]
        strtab = sections[int(symtab["link"])]
        f.seek(int(strtab["offset"]))
        strings = f.read(int(strtab["size"]))
        f.seek(int(symtab["offset"]))
        symbols = np.frombuffer(f.read(int(symtab["size"])), dtype=_ELF64_SYM)
    start = strings.find(b"\0" + name + b"\0")
    if start < 0:
        return None
    hits = symbols[(symbols["name"] == start + 1) & ((symbols["info"] & 0xF) == 1) & (symbols["size"] == size)]  # STT_OBJECT
    return int(hits["value"][0]) if hits.size == 1 else None


def _load_base(path: Path) -> int | None:
    """Address at which ``path`` is mapped in this process (its mapping at file offset 0), or None."""
    target = os.path.realpath(path)
    with open("/proc/self/maps", encoding="utf-8") as maps:
        for line in maps:
            fields = line.split(maxsplit=5)
            if len(fields) == 6 and int(fields[2], 16) == 0 and os.path.realpath(fields[5].strip()) == target:
                return int(fields[0].split("-")[0], 16)
    return None


_ELF64_SHDR = np.dtype(
    [
        ("name", "<u4"),
        ("type", "<u4"),
        ("flags", "<u8"),
        ("addr", "<u8"),
        ("offset", "<u8"),
        ("size", "<u8"),
        ("link", "<u4"),
        ("info", "<u4"),
        ("addralign", "<u8"),
        ("entsize", "<u8"),
    ]
)
_ELF64_SYM = np.dtype([("name", "<u4"), ("info", "u1"), ("other", "u1"), ("shndx", "<u2"), ("value", "<u8"), ("size", "<u8")])
