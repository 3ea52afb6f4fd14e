"""Held-object identification and verification (paper A, Sec. IV-A, Fig. 12) on simulator renderings.

Each block is put in the air above the bin, in front of the head camera, as the robot would present
it on the suction nozzle, and captured in two orientations 90 degrees apart about the vertical.
There is no robot in these frames: what the nozzle would hide (the top face) is seen here, and the
robot's grey links, which colour clustering drops, are absent; the ``grey`` test shows that drop
on the grey bin instead.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pybullet as p
import pytest
from clutterbt.backends.objectdb import load_blocks
from clutterbt.backends.types import RGBDFrame
from clutterbt.backends.workspace import shipped_workspace
from clutterbt.skills.find_in_bin.perception.colour import valid_world_points
from clutterbt.skills.find_in_bin.perception.held import (
    HeldView,
    held_mask,
    held_object_centre,
    identify_held,
    verify_held,
)
from clutterbt.skills.find_in_bin.perception.pipeline import PerceptionError
from numpy.typing import NDArray

from tests.skills.find_in_bin.perception.stage import Stage

BIN_WORLD = shipped_workspace("bin")
BIN = BIN_WORLD.container
assert BIN is not None

DB = load_blocks()
MODEL_ID = {o.name: o.id for o in DB.objects.values() if not o.virtual}

RANGE_M = 0.55
"""Distance of the presented block in front of the head camera, along its optical axis, m. The
head camera is Kinect V2-like: true depths under 0.5 m are invalid (``DepthNoiseModel.min_range_m``),
so a block 0.35-0.45 m away is not seen at all; 0.55 m puts it ~7 cm above the bin's rim."""

TILT_RAD = 0.6
"""Tilt of the block about the world x axis before the turn about the vertical, rad: with it the
camera (looking down at ~21 degrees from the vertical) sees two faces at similar obliqueness,
where a level block shows its top well and its sides at ~70 degrees, too oblique for a shape fit."""

# model -> the block's base orientation (rpy, rad) before the tilt and the turn.
BASES: dict[str, tuple[float, float, float]] = {
    "cube": (0.0, 0.0, 0.0),
    "wedge": (math.pi / 2, 0.0, 0.0),  # triangle ends vertical: the 67x30 slope (#9, the wedge's alone) in view
    "plank": (0.0, 0.0, 0.0),
    "roof": (0.0, 0.0, 0.0),
    "column": (math.pi / 2, 0.0, 0.0),  # axis horizontal: the curved side and an end both in view
    # Axis horizontal: upright, the curved side is now and then too oblique for the cylinder fit, and
    # Eq. 3 on its visible extent cannot tell the column from the drum (a 50:50 tie).
    "drum": (math.pi / 2, 0.0, 0.0),
    "square_bar": (0.0, 0.0, 0.0),
}


def _presentation_point(frame: RGBDFrame) -> NDArray[np.float64]:
    """The point ``RANGE_M`` along the head camera's optical axis (its z), world, m."""
    t = np.asarray(frame.T_world_camera, dtype=np.float64)
    out: NDArray[np.float64] = t[:3, 3] + RANGE_M * t[:3, 2]
    return out


def _present(stage: Stage, model: str, colour: str = "yellow") -> tuple[NDArray[np.float64], list[RGBDFrame]]:
    """Capture the block in the air at the presentation point, turned 0 and 90 degrees about the vertical."""
    obj: Any = stage.find(model, colour=colour)
    centre = _presentation_point(stage.full)
    frames: list[RGBDFrame] = []
    try:
        for yaw in (0.0, math.pi / 2):
            # q = turn about the vertical * tilt * base: the wrist turns the whole presented block.
            q_base = p.getQuaternionFromEuler(BASES[model])
            q_tilt = p.getQuaternionFromEuler((TILT_RAD, 0.0, 0.0))
            _, q = p.multiplyTransforms((0, 0, 0), q_tilt, (0, 0, 0), q_base)
            _, q = p.multiplyTransforms((0, 0, 0), p.getQuaternionFromEuler((0.0, 0.0, yaw)), (0, 0, 0), q)
            stage.place(obj.body_id, (float(centre[0]), float(centre[1]), float(centre[2])), p.getEulerFromQuaternion(q))
            frames.append(stage.capture())
    finally:
        stage.hide(obj.body_id)
    return centre, frames


def test_presentation_point_is_in_the_air_in_front_of_the_camera(stage: Stage) -> None:
    centre = _presentation_point(stage.full)
    camera = np.asarray(stage.full.T_world_camera)[:3, 3]
    assert np.linalg.norm(centre - camera) == pytest.approx(RANGE_M)
    assert centre[2] > BIN.rim_z + 0.05  # above the bin, clear of its rim by more than a block
    assert np.hypot(centre[0] - BIN.center_xy[0], centre[1] - BIN.center_xy[1]) < BIN.radius


def test_held_object_centre_moves_along_the_nozzle_axis() -> None:
    t = np.eye(4)
    t[:3, :3] = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]  # tool z pointing down
    t[:3, 3] = [0.4, 0.1, 0.3]
    assert np.allclose(held_object_centre(t, 0.025), [0.4, 0.1, 0.275])
    assert np.allclose(held_object_centre(t, 0.01, axis_tool=(2.0, 0.0, 0.0)), [0.41, 0.1, 0.3])


def test_held_mask_is_the_ball_of_valid_points(stage: Stage) -> None:
    centre, frames = _present(stage, "cube")
    frame = frames[0]
    mask = held_mask(frame, centre, 0.07)
    assert mask.shape == frame.depth.shape
    assert mask.dtype == np.bool_
    assert not (mask & ~np.isfinite(frame.depth)).any()
    assert 500 < mask.sum() < 5000  # the cube's faces at 0.55 m, nothing else in the ball
    assert not held_mask(frame, centre, 0.07, exclude_below_z=float(centre[2]) + 0.1).any()
    with pytest.raises(ValueError, match="radius_m"):
        held_mask(frame, centre, 0.0)
    with pytest.raises(ValueError, match="object_centre"):
        held_mask(frame, [0.0, float("nan"), 0.0])


@pytest.mark.parametrize(
    "model",
    [
        "cube",
        "plank",
        "roof",
        "wedge",
        "column",
        "drum",
        pytest.param(
            "square_bar",
            marks=pytest.mark.xfail(
                strict=True,
                reason="ambiguous for Eq. 1-5: its 60x30 sides also match the wedge's 67x30 slope (#9) within Eq. 2's "
                "10 mm, and a (#3, #9) pair is the wedge's alone, so two adjacent sides rank the wedge first",
            ),
        ),
    ],
)
def test_two_views_verify_the_true_model(stage: Stage, model: str) -> None:
    centre, frames = _present(stage, model)
    views = [identify_held(frame, centre, db=DB) for frame in frames]
    for view in views:
        assert view.colour == "yellow"
        assert view.surfaces
        assert all(s.surface.colour == "yellow" for s in view.surfaces)
        assert not any(s.occluded for s in view.surfaces)
        assert view.probabilities
        assert math.isclose(sum(view.probabilities.values()), 1.0)
    result = verify_held(views, MODEL_ID[model], "yellow")
    assert result.verified, result.reason
    assert result.surfaces_seen >= 2
    assert result.probability >= 0.5
    assert result.reason.startswith("verified")
    assert math.isclose(sum(result.combined.values()), 1.0)


def test_wrong_target_model_and_colour_are_rejected_with_a_reason(stage: Stage) -> None:
    centre, frames = _present(stage, "plank")
    views = [identify_held(frame, centre, db=DB) for frame in frames]
    wrong = verify_held(views, MODEL_ID["cube"], "yellow")
    assert not wrong.verified
    assert wrong.reason.startswith(f"best model {MODEL_ID['plank']} (")
    assert f"target {MODEL_ID['cube']} (0.00)" in wrong.reason
    colour = verify_held(views, MODEL_ID["plank"], "red")
    assert not colour.verified
    assert colour.reason == "colour yellow, target red"
    # A single view: not enough surfaces when the threshold asks for more than it shows.
    one = verify_held(views[:1], MODEL_ID["plank"], None, min_surfaces=views[0].identified + 1)
    assert not one.verified
    assert one.reason == f"saw {views[0].identified} surface{'s' if views[0].identified != 1 else ''}, need {views[0].identified + 1}"


def test_background_block_in_the_bin_is_ignored(stage: Stage) -> None:
    # A red cube on the bin's bottom below the presented block is outside the ball.
    other: Any = stage.find("cube", colour="red")
    stage.place(other.body_id, (BIN.center_xy[0], BIN.center_xy[1], BIN.bottom_z + 0.03))
    try:
        centre, frames = _present(stage, "roof")
    finally:
        stage.hide(other.body_id)
    view = identify_held(frames[0], centre, db=DB)
    assert view.colour == "yellow"
    assert all(s.surface.colour == "yellow" for s in view.surfaces)


def test_empty_view_sees_nothing_and_fails_verification(stage: Stage) -> None:
    frame = stage.capture()  # every block hidden: nothing on the nozzle
    centre = _presentation_point(frame)
    view = identify_held(frame, centre, db=DB)
    assert view == HeldView(colour=None)
    result = verify_held([view, view], MODEL_ID["cube"], "yellow")
    assert not result.verified
    assert result.reason == "saw 0 surfaces, need 2"
    assert result.surfaces_seen == 0
    assert result.combined == {}
    assert result.probability == 0.0


def test_grey_pixels_in_the_mask_are_dropped(stage: Stage) -> None:
    # Centred on the empty bin's floor the mask is full of the off-white bin, as it would be of the
    # robot's grey links around a held block: colour clustering drops them all.
    frame = stage.capture()
    floor = np.array([BIN.center_xy[0], BIN.center_xy[1], BIN.bottom_z])
    assert held_mask(frame, floor, 0.07).sum() > 1000
    view = identify_held(frame, floor, db=DB)
    assert view.colour is None
    assert view.surfaces == ()
    assert view.probabilities == {}


def test_all_nan_depth_gives_an_empty_view(stage: Stage) -> None:
    frame = stage.capture()
    blank = dataclasses.replace(frame, depth=np.full_like(frame.depth, np.nan))
    centre = _presentation_point(frame)
    assert not held_mask(blank, centre).any()
    assert identify_held(blank, centre, db=DB) == HeldView(colour=None)
    assert identify_held(blank, centre) == HeldView(colour=None)  # the default database too


def test_bad_centre_is_a_perception_error(stage: Stage) -> None:
    with pytest.raises(PerceptionError, match="object_centre"):
        identify_held(stage.full, [0.0, 0.0], db=DB)


def test_verify_combines_views_as_a_normalised_product() -> None:
    a = HeldView(colour="yellow", probabilities={3: 0.6, 4: 0.4})
    b = HeldView(colour="yellow", probabilities={3: 0.25, 4: 0.75})
    empty = HeldView(colour=None)
    result = verify_held([a, empty, b], 4, "yellow", min_surfaces=0)
    assert result.combined == pytest.approx({3: 0.15 / 0.45, 4: 0.30 / 0.45})
    assert result.verified
    assert result.probability == pytest.approx(2 / 3)
    low = verify_held([a, b], 4, None, min_surfaces=0, threshold=0.9)
    assert not low.verified
    assert low.reason == "target 4 ranks first but P 0.67 < 0.90"
    disjoint = verify_held([HeldView("yellow", probabilities={1: 1.0}), HeldView("yellow", probabilities={4: 1.0})], 4, None, min_surfaces=0)
    assert not disjoint.verified
    assert disjoint.reason == "no model explains every view"
    assert disjoint.combined == {}


def test_held_mask_leaves_out_the_tools_side_of_the_nozzle_tip(stage: Stage) -> None:
    """With the tip at the cube's centre and the nozzle axis along world z, only the cube's upper half is the object.

    Last in the module: the stage's camera noise advances with every capture, and the tests above
    were written against the frames they get in this order.
    """
    centre, frames = _present(stage, "cube")
    frame = frames[0]
    whole = held_mask(frame, centre, 0.07)
    tip = np.eye(4)
    tip[:3, 3] = centre  # tool z = world z: the object would hang above the tip
    half = held_mask(frame, centre, 0.07, tool_pose=tip, lip_m=0.0)
    points, valid = valid_world_points(frame)
    z = np.full(frame.depth.shape, np.nan)
    z[valid] = points[:, 2]
    assert 0 < half.sum() < whole.sum()
    assert np.all(z[half] > centre[2])
    assert np.all(z[whole & ~half] <= centre[2])
    flipped = tip.copy()
    flipped[:3, :3] = np.diag([1.0, -1.0, -1.0])  # the object hangs below the tip: the other part
    assert np.array_equal(held_mask(frame, centre, 0.07, tool_pose=flipped, lip_m=0.0), whole & ~half)
