"""Workspace files: a YAML description of a cell -> a validated :class:`~.geometry.Workspace`.

The format (world frame, metres; every section but ``table`` optional)::

    table:                    # the table top
      center_xy: [0.45, 0.0]  # (x, y) of the top face's centre
      size_xy: [0.9, 1.2]     # length along x, width along y
      thickness: 0.04
      top_z: 0.0              # height of the top face
    container:                # a part-sphere bowl (paper A); leave out when there is none
      center_xy: [0.45, 0.0]  # its axis
      bottom_z: 0.005         # the inner surface's lowest point
      radius: 0.25            # of the inner sphere
      depth: 0.10             # bottom to rim
      wall: 0.005
    obstacles:                # fixed boxes
      - {name: pillar, size: [0.1, 0.1, 0.8], position: [0.9, 0.5, 0.4], quaternion: [0, 0, 0, 1]}
    cameras:                  # camera mounts: a fixed pose (4 rows of 4) or the robot link carrying it
      - {name: head, link: head_camera_optical}
      - name: overhead
        T_world_camera: [[0, -1, 0, 0.45], [-1, 0, 0, 0], [0, 0, -1, 1.1], [0, 0, 0, 1]]

Numbers are written with a decimal point or as integers (YAML reads ``1e-3`` as a string; write
``1.0e-3``). Anything wrong is a :class:`~.geometry.WorkspaceError` reading ``FILE: FIELD: message``
(``bin.yaml: container.radius: must be > 0, got -0.25``); an unknown field names the ones accepted
and the nearest. The shipped worlds are :data:`SHIPPED` in :data:`WORKSPACES_DIR` (package data).
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TypeVar, cast

import yaml

from .geometry import BinGeometry, CameraMount, FixedBox, Matrix4Rows, TableGeometry, Workspace, WorkspaceError

__all__ = ["SHIPPED", "WORKSPACES_DIR", "load_workspace", "parse_workspace", "shipped_workspace"]

WORKSPACES_DIR: Path = Path(__file__).resolve().parent.parent / "workspaces"
"""The folder of the shipped workspace files (installed as package data of ``clutterbt.backends``)."""

SHIPPED: tuple[str, ...] = ("bin", "table")
"""The shipped workspaces, by file stem: paper A's bin world and paper B's table world."""

_T = TypeVar("_T")


def shipped_workspace(name: str) -> Workspace:
    """The shipped workspace ``name`` (:data:`SHIPPED`), read from ``WORKSPACES_DIR / f"{name}.yaml"``.

    Raises:
        WorkspaceError: an unknown name (naming the shipped ones), or the file is not valid.
    """
    if name not in SHIPPED:
        raise WorkspaceError("", f"no shipped workspace {name!r} (shipped: {', '.join(SHIPPED)})")
    return load_workspace(WORKSPACES_DIR / f"{name}.yaml")


def load_workspace(path: str | Path) -> Workspace:
    """Read and validate the workspace file ``path`` (the module docstring's format).

    Raises:
        WorkspaceError: ``FILE: FIELD: message`` for a file that cannot be read, is not YAML, or
            describes no valid workspace.
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as error:
        raise WorkspaceError("", f"cannot read the file ({error.strerror or error})", source) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise WorkspaceError("", f"not valid YAML{where}", source) from None
    try:
        return parse_workspace(data)
    except WorkspaceError as error:
        raise error.in_file(source) from None


def parse_workspace(data: Any) -> Workspace:
    """A :class:`Workspace` from the parsed YAML ``data`` (a mapping); WorkspaceError naming the field otherwise."""
    top = _mapping("", data, required=("table",), optional=("container", "obstacles", "cameras"))
    table = _section("table", top["table"], _table)
    container = None if top.get("container") is None else _section("container", top["container"], _container)
    obstacles = tuple(_section(f"obstacles[{i}]", item, _box) for i, item in enumerate(_list("obstacles", top.get("obstacles"))))
    cameras = tuple(_section(f"cameras[{i}]", item, _camera) for i, item in enumerate(_list("cameras", top.get("cameras"))))
    return Workspace(table=table, container=container, obstacles=obstacles, cameras=cameras)


# ----------------------------------------------------------------------------------------------
# Sections
# ----------------------------------------------------------------------------------------------


def _section(prefix: str, value: Any, build: Callable[[Any], _T]) -> _T:
    """``build(value)``, its errors' fields under ``prefix``."""
    try:
        return build(value)
    except WorkspaceError as error:
        raise error.within(prefix) from None


def _table(value: Any) -> TableGeometry:
    m = _mapping("", value, required=("center_xy", "size_xy", "thickness", "top_z"))
    return TableGeometry(
        center_xy=_pair("center_xy", m["center_xy"]),
        size_xy=_pair("size_xy", m["size_xy"]),
        thickness=_number("thickness", m["thickness"]),
        top_z=_number("top_z", m["top_z"]),
    )


def _container(value: Any) -> BinGeometry:
    m = _mapping("", value, required=("center_xy", "bottom_z", "radius", "depth", "wall"))
    return BinGeometry(
        center_xy=_pair("center_xy", m["center_xy"]),
        bottom_z=_number("bottom_z", m["bottom_z"]),
        radius=_number("radius", m["radius"]),
        depth=_number("depth", m["depth"]),
        wall=_number("wall", m["wall"]),
    )


def _box(value: Any) -> FixedBox:
    m = _mapping("", value, required=("name", "size", "position"), optional=("quaternion",))
    quaternion = _quad("quaternion", m["quaternion"]) if "quaternion" in m else (0.0, 0.0, 0.0, 1.0)
    return FixedBox(
        name=_string("name", m["name"]), size=_triple("size", m["size"]), position=_triple("position", m["position"]), quaternion=quaternion
    )


def _camera(value: Any) -> CameraMount:
    m = _mapping("", value, required=("name",), optional=("T_world_camera", "link"))
    pose: Matrix4Rows | None = None
    if m.get("T_world_camera") is not None:
        rows = m["T_world_camera"]
        if not isinstance(rows, list) or len(rows) != 4:
            raise WorkspaceError("T_world_camera", f"must be 4 rows of 4 numbers, got {rows!r}")
        first, second, third, fourth = (_quad(f"T_world_camera[{i}]", row) for i, row in enumerate(rows))
        pose = (first, second, third, fourth)
    link = None if m.get("link") is None else _string("link", m["link"])
    return CameraMount(name=_string("name", m["name"]), T_world_camera=pose, link=link)


# ----------------------------------------------------------------------------------------------
# Values
# ----------------------------------------------------------------------------------------------


def _mapping(field: str, value: Any, *, required: tuple[str, ...] = (), optional: tuple[str, ...] = ()) -> Mapping[str, Any]:
    """``value`` as a mapping with every ``required`` key and no key outside ``required + optional``."""
    if not isinstance(value, Mapping):
        raise WorkspaceError(field, f"must be a mapping of {', '.join(required + optional)}, got {_kind(value)}")
    known = required + optional
    for key in value:
        if key not in known:
            near = difflib.get_close_matches(str(key), known, n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise WorkspaceError(_join(field, str(key)), f"unknown field (expected {', '.join(known)}){hint}")
    for key in required:
        if key not in value:
            raise WorkspaceError(_join(field, key), "missing")
    return value


def _list(field: str, value: Any) -> list[Any]:
    if value is None:
        return []
    if not isinstance(value, list):
        raise WorkspaceError(field, f"must be a list, got {_kind(value)}")
    return value


def _number(field: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise WorkspaceError(field, f"must be a number, got {value!r}")
    return float(value)


def _numbers(field: str, value: Any, n: int) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != n:
        raise WorkspaceError(field, f"must be a list of {n} numbers, got {value!r}")
    return tuple(_number(f"{field}[{i}]", v) for i, v in enumerate(value))


def _pair(field: str, value: Any) -> tuple[float, float]:
    return cast(tuple[float, float], _numbers(field, value, 2))


def _triple(field: str, value: Any) -> tuple[float, float, float]:
    return cast(tuple[float, float, float], _numbers(field, value, 3))


def _quad(field: str, value: Any) -> tuple[float, float, float, float]:
    return cast(tuple[float, float, float, float], _numbers(field, value, 4))


def _string(field: str, value: Any) -> str:
    if not isinstance(value, str):
        raise WorkspaceError(field, f"must be a name, got {value!r}")
    return value


def _join(field: str, key: str) -> str:
    return f"{field}.{key}" if field else key


def _kind(value: Any) -> str:
    return "nothing" if value is None else f"{type(value).__name__} {value!r}"
