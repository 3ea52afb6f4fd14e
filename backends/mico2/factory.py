"""The ``mico2`` entry point: options (a tree's ``run`` section or ``--backend-opt``) -> a connected :class:`~.driver.Mico2Driver`.

Registered in pyproject.toml as ``[project.entry-points."clutterbt.backends"] mico2 =
"clutterbt.backends.mico2.factory:create"``. Options (strings as typed, or parsed YAML values):

==============  ===========================  =============================================================================
option          values                       meaning
==============  ===========================  =============================================================================
frames          a folder (required)          the overhead camera's recorded frames (``backends/recorded_frames.py``), all
                                             with one pose (the fixed camera's: the workspace's mount is set to it);
                                             checked completely before anything runs
after_last      repeat | cycle | stop        what a capture after the last frame gives (``driver/recorded.py``); default repeat
on_refusal      stop | fail                  a refused command ends the run (stop, the default: a dry run) or only fails
                                             that command (fail: the contract's plain behaviour)
grasp_width     metres, 0..0.085             the fake's fingers: a close stalls at this opening, as on an object that
                                             wide (0: on nothing, they meet); default 0.05
faults          KIND[@S],...                 faults the fake controller will have: ``blocked:arm@4``, ``estop@10``,
                                             ``slip@12`` (``driver/fake.py``); default none
workspace       a workspace file             the cell (``backends/workspace``); default the shipped table world's
world           table                        accepted and checked: the MICO2's cell is the table world's (trees for the
                                             sim, clear_then_grasp among them, say ``world: table``)
seed            integer                      recorded in ``info()``; the fake has no randomness
==============  ===========================  =============================================================================

Anything else, or a bad value, is a ``ValueError`` naming the option (the executive reports it as
``backend 'mico2': ...`` and exits with code 2); so is a frame folder that cannot be used, naming its file.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any, Literal, cast

import numpy as np

from ..driver import options as opt
from ..driver.fake import parse_faults
from ..driver.recorded import AFTER_LAST
from ..driver.refusal import ON_REFUSAL
from ..recorded_frames import FrameFolder, FrameFolderError, read_frame_folder
from ..robot_model import MICO2_MAX_OPENING, mico2_model
from ..workspace import Workspace, load_workspace, shipped_workspace
from .config import CAMERA, CAMERA_DEPTH_SIZE, CONTROL_PERIOD, WORLD, home_pose
from .driver import Mico2Driver
from .transport import FakeKinova, Mico2Transport

__all__ = ["FIXED_POSE_TOLERANCE", "OPTIONS", "create"]

OPTIONS: tuple[str, ...] = ("frames", "after_last", "on_refusal", "grasp_width", "faults", "workspace", "world", "seed", "gui")
"""Every option the mico2 driver accepts (``gui`` only to say it has no window)."""

FIXED_POSE_TOLERANCE = 1e-6
"""How far (per entry of the 4x4) a fixed camera's frames may disagree on its pose."""


def create(options: Mapping[str, Any], transport: Mico2Transport | None = None) -> Mico2Driver:
    """The MICO2 driver, connected: on its fake controller, or on ``transport`` (see the module docstring).

    A package that attaches a real MICO2 registers its own entry point calling
    ``create(options, transport=TheRealOne(...))``: everything but the transport is this driver.

    Raises:
        ValueError: an unknown option, a bad value, or a frame folder or workspace file that cannot be used (naming the file).
    """
    opt.check_known(options, OPTIONS)
    if opt.boolean(options, "gui", False):
        raise ValueError("option gui: the mico2 driver has no window (it simulates nothing; use --backend sim for one)")
    world = opt.text(options, "world", "a world's name", WORLD)
    if world != WORLD:
        raise ValueError(f"option world: the mico2 works in the {WORLD} world's cell, not {world!r} (the bin world is the HIRO's: --backend hiro)")
    frames_dir = opt.text(options, "frames", "a folder of recorded frames")
    if frames_dir is None:
        raise ValueError(
            "option frames is required: no Kinect is attached, give a folder of recorded frames (clutterbt sim record --world table -o DIR; docs/backends.md)"
        )
    after_last = opt.choice(options, "after_last", AFTER_LAST, AFTER_LAST[0])
    on_refusal = opt.choice(options, "on_refusal", ON_REFUSAL, ON_REFUSAL[0])
    grasp_width = opt.number(options, "grasp_width", 0.05, 0.0, MICO2_MAX_OPENING)
    faults_text = opt.text(options, "faults", "faults KIND[:ARM][@SECONDS],...", "") or ""
    faults = parse_faults(faults_text)
    seed = opt.integer(options, "seed", 0)
    workspace_file = opt.text(options, "workspace", "a workspace file")
    workspace = load_workspace(workspace_file) if workspace_file is not None else shipped_workspace(WORLD)
    mounts = {m.name: m for m in workspace.cameras}
    if set(mounts) != {CAMERA} or not mounts[CAMERA].fixed:
        raise ValueError(f"the workspace must mount one fixed camera, {CAMERA!r} (the Kinect V2 above the table), got {sorted(mounts)}")
    frames = read_frame_folder(frames_dir, camera=CAMERA, depth_size=CAMERA_DEPTH_SIZE)
    workspace = _mounted_at_recorded_pose(workspace, frames)
    model = mico2_model()
    if transport is None:
        transport = FakeKinova(model, CONTROL_PERIOD, home_pose(model), object_width=grasp_width, faults=faults)
    else:
        _fake_only(options, ("grasp_width", "faults"))
    used = {
        "frames": frames_dir,
        "after_last": after_last,
        "on_refusal": on_refusal,
        "grasp_width": grasp_width,
        "faults": faults_text,
        "workspace": workspace_file or WORLD,
        "world": WORLD,
        "seed": seed,
    }
    driver = Mico2Driver(model, workspace, transport, frames, used, cast(Literal["stop", "fail"], on_refusal), after_last)
    return driver.connect()


def _mounted_at_recorded_pose(workspace: Workspace, frames: FrameFolder) -> Workspace:
    """``workspace`` with the fixed camera mounted where its frames were taken from (every frame must agree).

    Raises:
        FrameFolderError: a frame whose pose differs from the first's (a fixed camera has one pose).
    """
    first = frames.frames[0]
    for frame in frames.frames[1:]:
        off = float(np.max(np.abs(frame.T_world_camera - first.T_world_camera)))
        if off > FIXED_POSE_TOLERANCE:
            raise FrameFolderError(
                frames.path / f"{frame.name}.json",
                f"T_world_camera differs from frame {first.name}'s by up to {off:.6f}: camera {CAMERA!r} is fixed, its frames have one pose",
            )
    m = first.T_world_camera.tolist()
    rows = (tuple(m[0]), tuple(m[1]), tuple(m[2]), tuple(m[3]))
    return replace(workspace, cameras=tuple(replace(mount, T_world_camera=rows) if mount.name == CAMERA else mount for mount in workspace.cameras))


def _fake_only(options: Mapping[str, Any], names: tuple[str, ...]) -> None:
    """ValueError when an option that configures the fake controller is given with a transport of one's own."""
    given = [n for n in names if options.get(n) not in (None, "")]
    if given:
        plural = len(given) > 1
        raise ValueError(
            f"option{'s' if plural else ''} {', '.join(given)} configure{'' if plural else 's'} the fake controller, not a transport of one's own"
        )
