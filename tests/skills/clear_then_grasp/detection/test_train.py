"""Training pieces: augmentation keeps boxes on the objects, targets, the schedule, a few steps lower the loss, checkpoints resume."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from clutterbt.skills.clear_then_grasp.detection.model import SSDConfig
from clutterbt.skills.clear_then_grasp.detection.train import (
    AugmentParams,
    Sample,
    augment,
    build_model,
    learning_rate,
    load_checkpoint,
    make_batch,
    save_checkpoint,
    targets,
    train_step,
)


def square_sample(box: tuple[int, int, int, int] = (40, 30, 70, 60), size: tuple[int, int] = (160, 96)) -> Sample:
    image = np.zeros((size[1], size[0], 3), dtype=np.uint8)
    u0, v0, u1, v1 = box
    image[v0:v1, u0:u1] = (255, 0, 0)
    return Sample(image, np.array([box], dtype=np.float32), np.array([3], dtype=np.int64))


def test_augmented_boxes_still_frame_the_object() -> None:
    sample = square_sample()
    params = AugmentParams(crop_size=(128, 96), photometric=0.0, zoom_min=0.8, zoom_max=1.25)
    for seed in range(20):
        out = augment(sample, params, np.random.default_rng(seed))
        assert out.image.shape == (96, 128, 3)
        red = np.argwhere(out.image[..., 0] > 128)
        if len(out.boxes) == 0:
            continue
        u0, v0, u1, v1 = out.boxes[0]
        assert out.labels.tolist() == [3]
        # the red pixels lie within the box (to a pixel of interpolation)
        assert red[:, 1].min() >= u0 - 1
        assert red[:, 1].max() <= u1
        assert red[:, 0].min() >= v0 - 1
        assert red[:, 0].max() <= v1


def test_augmentation_is_a_function_of_the_seed() -> None:
    sample = square_sample()
    a = augment(sample, AugmentParams(crop_size=(128, 96)), np.random.default_rng(5))
    b = augment(sample, AugmentParams(crop_size=(128, 96)), np.random.default_rng(5))
    assert np.array_equal(a.image, b.image)
    assert np.array_equal(a.boxes, b.boxes)


def test_targets_mark_the_matched_priors() -> None:
    model = build_model(None, 0)
    priors = model.priors((160, 96))
    offsets, labels = targets(square_sample(), priors)
    assert offsets.shape == (priors.shape[0], 4)
    assert (labels == 3).sum() >= 1
    assert set(labels.unique().tolist()) == {0, 3}
    assert torch.count_nonzero(offsets[labels == 0]) == 0


def test_learning_rate_schedule() -> None:
    assert learning_rate(0, 100, 1.0, 10) == pytest.approx(0.1)
    assert learning_rate(9, 100, 1.0, 10) == pytest.approx(1.0)
    assert learning_rate(10, 100, 1.0, 10) == pytest.approx(1.0)
    assert learning_rate(99, 100, 1.0, 10, final_fraction=0.02) == pytest.approx(0.02, abs=1e-3)


def test_a_few_steps_lower_the_loss() -> None:
    torch.set_num_threads(1)
    config = SSDConfig(widths=(8, 16, 16, 16), depths=(0, 0, 0, 0))
    model = build_model(config, 0)
    priors = model.priors((128, 64))
    batch = make_batch([square_sample((20, 10, 50, 40), (128, 64)), square_sample((70, 20, 110, 50), (128, 64))], priors)
    optimizer = torch.optim.AdamW(model.parameters(), lr=3e-3)
    losses = [float(train_step(model, optimizer, batch, 3e-3).total) for _ in range(10)]
    assert losses[-1] < 0.7 * losses[0], losses


def test_checkpoint_round_trip(tmp_path: Path) -> None:
    config = SSDConfig(widths=(8, 16, 16, 16), depths=(0, 0, 0, 0))
    model = build_model(config, 0)
    optimizer = torch.optim.AdamW(model.parameters(), lr=1e-3)
    train_step(model, optimizer, make_batch([square_sample()], model.priors((160, 96))), 1e-3)
    path = save_checkpoint(tmp_path / "c.ckpt", model, optimizer, 1, {"recipe": {"seed": 0}})
    loaded, opt2, step, extra = load_checkpoint(path, lambda params: torch.optim.AdamW(params, lr=1e-3))
    assert step == 1
    assert extra == {"recipe": {"seed": 0}}
    assert all(torch.equal(a, b) for a, b in zip(model.state_dict().values(), loaded.state_dict().values(), strict=True))
    assert opt2.state_dict()["state"].keys() == optimizer.state_dict()["state"].keys()
