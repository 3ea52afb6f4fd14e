"""The cluster overlay: the estimate drawn over the colour image, the frame untouched."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pybullet")

from clutterbt.skills.clear_then_grasp.obstacles.association import estimate_table
from clutterbt.skills.clear_then_grasp.obstacles.overlays import TARGET_RGB, cluster_overlay
from clutterbt.skills.core.perception.projection import colour_model, project_points

from tests.skills.clear_then_grasp.tablestage import Scene


def test_the_overlay_tints_each_cluster_and_outlines_the_target_in_blue(fig7: Scene) -> None:
    frame = fig7.frame
    before = frame.rgb.copy()
    estimate = estimate_table(frame, fig7.stage.detections(frame), "apple", fig7.stage.table, exclude=fig7.stage.exclude())
    image = cluster_overlay(frame, estimate, interfering=(1,))
    assert image.shape == frame.rgb.shape
    assert image.dtype == np.uint8
    assert np.array_equal(frame.rgb, before), "the frame is not drawn on"
    target = estimate.target_object
    assert target is not None
    uv, visible = project_points(target.points, frame.T_world_camera, colour_model(frame))
    pixels = np.round(uv[visible]).astype(int)
    tinted = image[pixels[:, 1], pixels[:, 0]].astype(float)
    original = frame.rgb[pixels[:, 1], pixels[:, 0]].astype(float)
    towards_blue = np.mean(np.linalg.norm(tinted - TARGET_RGB, axis=1)) < np.mean(np.linalg.norm(original - TARGET_RGB, axis=1))
    assert towards_blue
    large = cluster_overlay(frame, estimate, scale=2)
    assert large.shape == (2 * frame.rgb.shape[0], 2 * frame.rgb.shape[1], 3)
