"""The ``hiro`` entry point: options (a tree's ``run`` section or ``--backend-opt``) -> a connected :class:`~.driver.HiroDriver`.

Registered in pyproject.toml as ``[project.entry-points."clutterbt.backends"] hiro =
"clutterbt.backends.hiro.factory:create"``. Options (strings as typed, or parsed YAML values):

==============  ===========================  =============================================================================
option          values                       meaning
==============  ===========================  =============================================================================
frames          a folder (required)          the head camera's recorded frames (``backends/recorded_frames.py``); checked
                                             completely before anything runs
after_last      repeat | cycle | stop        what a capture after the last frame gives (``driver/recorded.py``); default repeat
on_refusal      stop | fail                  a refused command ends the run (stop, the default: a dry run) or only fails
                                             that command (fail: the contract's plain behaviour)
seal            always | never               the fake's suction sensor: whether the vacuum seals when on; default always
faults          KIND[:ARM][@S],...           faults the fake controller will have: ``blocked:right@4``, ``estop@10``,
                                             ``lost_seal@6`` (``driver/fake.py``); default none
workspace       a workspace file             the cell (``backends/workspace``); default the shipped bin world's
world           bin                          accepted and checked: the HIRO's cell is the bin world's
seed            integer                      recorded in ``info()``; the fake has no randomness
==============  ===========================  =============================================================================

Anything else, or a bad value, is a ``ValueError`` naming the option (the executive reports it as
``backend 'hiro': ...`` and exits with code 2); so is a frame folder that cannot be used, naming its file.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal, cast

from ..driver import options as opt
from ..driver.fake import parse_faults
from ..driver.recorded import AFTER_LAST
from ..driver.refusal import ON_REFUSAL
from ..recorded_frames import read_frame_folder
from ..robot_model import hiro_model
from ..workspace import load_workspace, shipped_workspace
from .config import CAMERA, CAMERA_DEPTH_SIZE, CAMERA_LINK, PATTERN_PERIOD, WORLD, home_pose
from .driver import HiroDriver
from .transport import FakeHrpsys, HiroTransport

__all__ = ["OPTIONS", "create"]

OPTIONS: tuple[str, ...] = ("frames", "after_last", "on_refusal", "seal", "faults", "workspace", "world", "seed", "gui")
"""Every option the hiro driver accepts (``gui`` only to say it has no window)."""


def create(options: Mapping[str, Any], transport: HiroTransport | None = None) -> HiroDriver:
    """The HIRO driver, connected: on its fake controller, or on ``transport`` (see the module docstring).

    A package that attaches a real HIRO registers its own entry point calling
    ``create(options, transport=TheRealOne(...))``: everything but the transport is this driver.

    Raises:
        ValueError: an unknown option, a bad value, or a frame folder or workspace file that cannot be used (naming the file).
    """
    opt.check_known(options, OPTIONS)
    if opt.boolean(options, "gui", False):
        raise ValueError("option gui: the hiro driver has no window (it simulates nothing; use --backend sim for one)")
    world = opt.text(options, "world", "a world's name", WORLD)
    if world != WORLD:
        raise ValueError(f"option world: the hiro works in the {WORLD} world's cell, not {world!r} (the table world is the MICO2's: --backend mico2)")
    frames_dir = opt.text(options, "frames", "a folder of recorded frames")
    if frames_dir is None:
        raise ValueError(
            "option frames is required: no Kinect is attached, give a folder of recorded frames (clutterbt sim record --world bin -o DIR; docs/backends.md)"
        )
    after_last = opt.choice(options, "after_last", AFTER_LAST, AFTER_LAST[0])
    on_refusal = opt.choice(options, "on_refusal", ON_REFUSAL, ON_REFUSAL[0])
    seal = opt.choice(options, "seal", ("always", "never"), "always")
    faults = parse_faults(opt.text(options, "faults", "faults KIND[:ARM][@SECONDS],...", "") or "")
    seed = opt.integer(options, "seed", 0)
    workspace_file = opt.text(options, "workspace", "a workspace file")
    workspace = load_workspace(workspace_file) if workspace_file is not None else shipped_workspace(WORLD)
    mounts = {m.name: m for m in workspace.cameras}
    if CAMERA not in mounts or mounts[CAMERA].link != CAMERA_LINK:
        raise ValueError(f"the workspace must mount camera {CAMERA!r} on link {CAMERA_LINK!r} (the head's Kinect V2), and only it")
    if set(mounts) != {CAMERA}:
        raise ValueError(f"the workspace mounts cameras {sorted(mounts)}: the hiro has only its head camera {CAMERA!r}")
    frames = read_frame_folder(frames_dir, camera=CAMERA, depth_size=CAMERA_DEPTH_SIZE)
    model = hiro_model()
    if transport is None:
        transport = FakeHrpsys(model, PATTERN_PERIOD, home_pose(model), seals=seal == "always", faults=faults)
    else:
        _fake_only(options, ("seal", "faults"))
    used = {
        "frames": frames_dir,
        "after_last": after_last,
        "on_refusal": on_refusal,
        "seal": seal,
        "faults": opt.text(options, "faults", "faults", "") or "",
        "workspace": workspace_file or WORLD,
        "world": WORLD,
        "seed": seed,
    }
    driver = HiroDriver(model, workspace, transport, frames, used, cast(Literal["stop", "fail"], on_refusal), after_last)
    return driver.connect()


def _fake_only(options: Mapping[str, Any], names: tuple[str, ...]) -> None:
    """ValueError when an option that configures the fake controller is given with a transport of one's own."""
    given = [n for n in names if options.get(n) not in (None, "")]
    if given:
        plural = len(given) > 1
        raise ValueError(
            f"option{'s' if plural else ''} {', '.join(given)} configure{'' if plural else 's'} the fake controller, not a transport of one's own"
        )
