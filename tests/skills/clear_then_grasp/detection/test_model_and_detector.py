"""The network's output shapes match the default boxes; the detector's letterbox, threads, weights round trip and output frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from clutterbt.skills.clear_then_grasp.detection.boxes import encode
from clutterbt.skills.clear_then_grasp.detection.detector import Detector, letterbox, load_weights, save_weights, single_thread
from clutterbt.skills.clear_then_grasp.detection.model import SSD, SSDConfig, normalise
from clutterbt.skills.clear_then_grasp.detection.train import build_model
from clutterbt.skills.clear_then_grasp.types import CLASSES, Detection


@pytest.fixture(scope="module")
def model() -> SSD:
    return build_model(None, seed=0).eval()


@pytest.mark.parametrize("size", [(512, 288), (320, 192), (98, 61)])
def test_predictions_line_up_with_the_default_boxes(model: SSD, size: tuple[int, int]) -> None:
    with torch.inference_mode():
        loc, conf = model(torch.zeros(2, 3, size[1], size[0]))
    priors = model.priors(size)
    assert loc.shape == (2, priors.shape[0], 4)
    assert conf.shape == (2, priors.shape[0], len(CLASSES) + 1)


def test_normalise_layout_and_range() -> None:
    x = normalise(torch.full((1, 4, 6, 3), 255, dtype=torch.uint8))
    assert x.shape == (1, 3, 4, 6)
    assert float(x.max()) == pytest.approx((255 - 127.5) / 64)


def test_seeded_initialisation_is_reproducible_and_leaves_torch_generator_alone() -> None:
    torch.manual_seed(123)
    before = torch.rand(1)
    torch.manual_seed(123)
    a, b = build_model(None, 7), build_model(None, 7)
    after = torch.rand(1)
    assert torch.equal(before, after)
    assert all(torch.equal(x, y) for x, y in zip(a.state_dict().values(), b.state_dict().values(), strict=True))


def test_letterbox_scales_and_pads() -> None:
    image = np.full((540, 960, 3), 200, dtype=np.uint8)
    out, scale = letterbox(image, (512, 288))
    assert out.shape == (288, 512, 3)
    assert scale == pytest.approx(512 / 960)
    square, s2 = letterbox(np.full((100, 100, 3), 50, dtype=np.uint8), (512, 288))
    assert s2 == pytest.approx(2.88)
    assert square[:, :288].min() == 50
    assert square[:, 288:].max() == 0


def test_single_thread_restores_the_setting() -> None:
    before = torch.get_num_threads()
    with single_thread(1):
        assert torch.get_num_threads() == 1
    assert torch.get_num_threads() == before


class _Planted(SSD):
    """A network that predicts one confident 'cup' exactly on a chosen default box, background elsewhere."""

    def __init__(self, config: SSDConfig, prior: int, box: torch.Tensor) -> None:
        super().__init__(config)
        self.prior = prior
        self.offsets = encode(box[None], self.priors(config.input_size)[prior : prior + 1])[0]

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        p = self.priors((x.shape[3], x.shape[2])).shape[0]
        loc = torch.zeros(x.shape[0], p, 4)
        conf = torch.zeros(x.shape[0], p, len(CLASSES) + 1)
        conf[..., 0] = 10.0
        loc[:, self.prior] = self.offsets
        conf[:, self.prior, 0] = 0.0
        conf[:, self.prior, 1 + CLASSES.index("cup")] = 10.0
        return loc, conf


def test_detect_returns_boxes_in_the_input_image_pixels() -> None:
    config = SSDConfig()
    box = torch.tensor([100.0, 50.0, 140.0, 90.0])  # network pixels (512 x 288)
    detector = Detector(_Planted(config, prior=3000, box=box), score_threshold=0.5)
    detections = detector.detect(np.zeros((540, 960, 3), dtype=np.uint8))
    assert len(detections) == 1
    (d,) = detections
    assert isinstance(d, Detection)
    assert d.label == "cup"
    assert d.score > 0.99
    assert d.box == pytest.approx((100 * 960 / 512, 50 * 960 / 512, 140 * 960 / 512, 90 * 960 / 512), abs=1e-3)


def test_detect_rejects_a_bad_image(model: SSD) -> None:
    with pytest.raises(ValueError, match="uint8"):
        Detector(model).detect(np.zeros((10, 10), dtype=np.uint8))


def test_weights_round_trip(tmp_path: Path, model: SSD) -> None:
    path = save_weights(tmp_path / "w.pt", model, {"steps": 3})
    loaded, meta = load_weights(path)
    assert meta == {"steps": 3}
    assert loaded.config == model.config
    x = torch.rand(1, 3, 64, 96)
    with torch.inference_mode():
        assert torch.allclose(loaded(x)[1], model(x)[1])
    (tmp_path / "bad.pt").write_bytes(b"not a weights file")
    with pytest.raises(Exception):  # noqa: B017, PT011 - torch's unpickling error
        load_weights(tmp_path / "bad.pt")
    torch.save({"format": "other"}, tmp_path / "other.pt")
    with pytest.raises(ValueError, match="not a clutterbt-ssd/1"):
        load_weights(tmp_path / "other.pt")


def test_the_detector_constructor_does_no_io(model: SSD) -> None:
    detector = Detector(model, score_threshold=0.3, nms_iou=0.5)
    assert detector.score_threshold == 0.3
    assert detector.input_size == (512, 288)
    with pytest.raises(ValueError, match="score_threshold"):
        Detector(model, score_threshold=1.5)
