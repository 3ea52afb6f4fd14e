"""The ``sim`` entry point: options (from a tree's ``run`` section or ``--backend-opt``) -> a running :class:`SimBackend`.

Registered in pyproject.toml as ``[project.entry-points."clutterbt.backends"] sim =
"clutterbt.backends.sim.factory:create"``. Options (values may be strings, as typed on a command
line, or already-parsed YAML scalars):

==================  ======================  =====================================================
option              values                  meaning
==================  ======================  =====================================================
world               ``bin`` | ``table``     paper A's bin of blocks (HIRO) or paper B's table (MICO2), and its workspace file (``backends/workspaces/<world>.yaml``); default bin
seed                integer                 scene generation and camera noise; default 0
gui                 boolean                 a pybullet window (needs a display); default false
renderer            ``egl`` | ``tiny``      EGL plugin (falls back to TinyRenderer) or TinyRenderer; default egl
n_blocks            integer 1..60           bin world: blocks in the bin; default: the scene's
target              apple|banana|cup|bottle table world: the target's class; default: the scene's
obstacles           integer 0..20           table world: obstacles on the table; default: the scene's
interfering         integer 0..obstacles    table world: obstacles in the way of the grasp; default: the scene's
physics_hz          number 60..2000         physics steps per second; default 240
solver_iterations   integer 5..200          constraint-solver iterations per physics step; default 50
early_sleep         boolean                 objects sleep once still for 0.5 s (``backends.sim.settle``); default true
freeze_far          boolean                 objects at rest 6 cm from all that moves are static (``backends.sim.freeze``); default false
coast               boolean                 free-space robot motion without physics steps (``backends.sim.coast``); default true
calibration_target  boolean                 table world: the calibration plate on the arm's tool, visual only (``backends.sim.calibration_plate``); default false
camera_offset       6 numbers               the fixed cameras mounted off their nominal pose: x, y, z mm and a rotation vector rx, ry, rz degrees, in the nominal optical frame (``x,y,z,rx,ry,rz`` or a list); frames report the nominal pose; default none
calibration         path                    a calibration file (``backends.calibration``): its camera's frames carry its ``T_world_camera``; default none
physics             ``reference`` | ``fast``  a physics profile: a named set of physics_hz, solver_iterations, early_sleep, freeze_far and coast (``backends.sim.profiles``); options given beside it override it; default reference
==================  ======================  =====================================================

Anything else, or a bad value, is a ``ValueError`` naming the option and what it accepts (the
executive reports it as ``backend 'sim': ...`` and exits with code 2).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, cast

from ..driver.options import boolean, choice, number
from .backend import PHYSICS_HZ, SOLVER_ITERATIONS, RendererChoice, SimBackend, SimOptions, World
from .profiles import expand_profile

__all__ = ["OPTIONS", "TARGETS", "create", "parse_options"]

OPTIONS: tuple[str, ...] = (
    "world",
    "seed",
    "gui",
    "renderer",
    "n_blocks",
    "target",
    "obstacles",
    "interfering",
    "physics_hz",
    "solver_iterations",
    "early_sleep",
    "freeze_far",
    "coast",
    "calibration_target",
    "camera_offset",
    "calibration",
    "physics",
)
"""Every option the sim backend accepts."""

TARGETS: tuple[str, ...] = ("apple", "banana", "cup", "bottle")
"""The table world's object classes (paper B)."""

CAMERA_OFFSET_LIMITS = (100.0, 10.0)
"""The largest ``camera_offset`` accepted: 100 mm per axis, 10 degrees per rotation-vector component."""


def create(options: Mapping[str, Any]) -> SimBackend:
    """Launch the simulation described by ``options`` (see the module docstring).

    Raises:
        ValueError: an unknown option or a bad value (the message names it and the accepted values),
            or ``gui`` without a display (see :meth:`SimBackend.launch`).
        RuntimeError: pybullet failed to start.
    """
    return SimBackend.launch(parse_options(options))


def parse_options(options: Mapping[str, Any]) -> SimOptions:
    """Validate ``options`` into :class:`SimOptions` (strings or typed values; see the module docstring)."""
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise ValueError(f"unknown option{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} (accepted: {', '.join(OPTIONS)})")
    profile, options = expand_profile(options)
    world = choice(options, "world", ("bin", "table"), "bin")
    seed = _integer(options, "seed", 0, None, None)
    gui = boolean(options, "gui", False)
    renderer = choice(options, "renderer", ("egl", "tiny"), "egl")
    n_blocks = _integer(options, "n_blocks", None, 1, 60)
    target = choice(options, "target", TARGETS, None)
    obstacles = _integer(options, "obstacles", None, 0, 20)
    interfering = _integer(options, "interfering", None, 0, 20)
    physics_hz = number(options, "physics_hz", PHYSICS_HZ, 60.0, 2000.0)
    solver_iterations = _integer(options, "solver_iterations", SOLVER_ITERATIONS, 5, 200)
    early_sleep = boolean(options, "early_sleep", True)
    freeze_far = boolean(options, "freeze_far", False)
    coast = boolean(options, "coast", True)
    calibration_target = boolean(options, "calibration_target", False)
    camera_offset = _offset(options, "camera_offset")
    calibration = _path(options, "calibration")
    for name, value, own in (
        ("n_blocks", n_blocks, "bin"),
        ("target", target, "table"),
        ("obstacles", obstacles, "table"),
        ("interfering", interfering, "table"),
        ("calibration_target", calibration_target or None, "table"),
    ):
        if value is not None and world != own:
            raise ValueError(f"option {name} applies to world {own} only (world is {world})")
    if interfering is not None and obstacles is not None and interfering > obstacles:
        raise ValueError(f"option interfering must be at most obstacles ({obstacles}), got {interfering}")
    assert seed is not None
    assert physics_hz is not None
    assert solver_iterations is not None
    assert world is not None
    assert renderer is not None
    return SimOptions(
        world=cast(World, world),
        seed=seed,
        gui=gui,
        renderer=cast(RendererChoice, renderer),
        n_blocks=n_blocks,
        target=target,
        obstacles=obstacles,
        interfering=interfering,
        physics_hz=physics_hz,
        solver_iterations=solver_iterations,
        early_sleep=early_sleep,
        freeze_far=freeze_far,
        coast=coast,
        calibration_target=calibration_target or None,
        camera_offset=camera_offset,
        calibration=calibration,
        physics=profile,
    )


def _integer(options: Mapping[str, Any], name: str, default: int | None, low: int | None, high: int | None) -> int | None:
    if name not in options or options[name] is None:
        return default
    value = options[name]
    number: int | None = None
    if isinstance(value, int) and not isinstance(value, bool):
        number = value
    elif isinstance(value, float) and value.is_integer():
        number = int(value)
    elif isinstance(value, str):
        try:
            number = int(value.strip())
        except ValueError:
            number = None
    bounds = f" in {low}..{high}" if low is not None and high is not None else (f" >= {low}" if low is not None else "")
    if number is None or (low is not None and number < low) or (high is not None and number > high):
        raise ValueError(f"option {name} must be an integer{bounds}, got {value!r}")
    return number


def _offset(options: Mapping[str, Any], name: str) -> tuple[float, float, float, float, float, float] | None:
    """Six finite numbers (``"x,y,z,rx,ry,rz"`` or a list), translations within 100 mm, rotations within 10 degrees; None when unset."""
    if name not in options or options[name] is None:
        return None
    value = options[name]
    items: list[Any] = value.replace(",", " ").split() if isinstance(value, str) else list(value) if isinstance(value, list | tuple) else []
    numbers: list[float] = []
    for item in items:
        try:
            number = float(item) if not isinstance(item, bool) else math.nan
        except (TypeError, ValueError):
            number = math.nan
        numbers.append(number)
    mm, deg = CAMERA_OFFSET_LIMITS
    if len(numbers) != 6 or not all(math.isfinite(v) for v in numbers) or max(map(abs, numbers[:3])) > mm or max(map(abs, numbers[3:])) > deg:
        raise ValueError(
            f"option {name} must be 6 numbers x,y,z,rx,ry,rz (translation mm, each within {mm:g}; rotation vector degrees, each within {deg:g}), got {value!r}"
        )
    return (numbers[0], numbers[1], numbers[2], numbers[3], numbers[4], numbers[5])


def _path(options: Mapping[str, Any], name: str) -> str | None:
    """A non-empty file path (the file is read at launch); None when unset."""
    if name not in options or options[name] is None:
        return None
    value = options[name]
    if not isinstance(value, str) or not value.strip():
        raise ValueError(f"option {name} must be a file path, got {value!r}")
    return value.strip()
