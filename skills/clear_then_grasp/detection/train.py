"""Training pieces: augmentation, matching targets, the learning-rate schedule, the optimiser step, checkpoints.

The data is made elsewhere (``clutterbt.bench.detection_data`` renders it with the simulator);
here a sample is an image already at the network's scale (the frame letterboxed,
:func:`~.detector.letterbox`) with its boxes in that image's pixels.

Augmentation (:func:`augment`, one ``numpy.random.Generator`` per sample, so a batch is a pure
function of its seed and a resumed run draws the same batches):

- a random zoom by ``s`` in ``[zoom_min, zoom_max]`` and a random crop of ``crop_size`` pixels of the
  zoomed image (the window may reach past the image's edges: black there), one affine warp;
- horizontal and vertical flips, each with probability 1/2 (the camera looks straight down);
- brightness, contrast and saturation jitter (factors ``1 +- photometric``);
- boxes moved with the image, clipped to the crop; a box keeping less than ``min_visible`` of its
  area, or narrower or lower than 2 pixels, is dropped.

Targets (:func:`targets`): SSD's matching (:func:`~.boxes.match`, IoU 0.5) against the crop's
default boxes and the offset encoding (:func:`~.boxes.encode`).

Schedule (:func:`learning_rate`): a linear warm-up over ``warmup`` steps, then a cosine decay to
``final_fraction`` of the base rate at the last step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import torch
from numpy.typing import NDArray
from torch import Tensor

from .boxes import centres_to_corners, encode, match
from .loss import LossParts, multibox_loss
from .model import SSD, SSDConfig, normalise

__all__ = [
    "AugmentParams",
    "Sample",
    "augment",
    "build_model",
    "learning_rate",
    "load_checkpoint",
    "make_batch",
    "save_checkpoint",
    "targets",
    "train_step",
]


@dataclass(frozen=True)
class Sample:
    """One training image at the network's scale.

    Attributes:
        image: uint8 (H, W, 3) RGB.
        boxes: float32 (N, 4) corner boxes ``(u0, v0, u1, v1)``, pixels of ``image``.
        labels: int64 (N,) class indices 1..C (0 is background; ``CLASSES[label - 1]``).
    """

    image: NDArray[np.uint8]
    boxes: NDArray[np.float32]
    labels: NDArray[np.int64]


@dataclass(frozen=True)
class AugmentParams:
    """The ranges :func:`augment` draws from (module docstring).

    Attributes:
        crop_size: ``(width, height)`` of the training crops, pixels.
        zoom_min, zoom_max: the zoom range.
        photometric: brightness, contrast and saturation factors lie in ``1 +- photometric``.
        min_visible: least fraction of a box's area left inside the crop for it to be kept.
    """

    crop_size: tuple[int, int] = (320, 192)
    zoom_min: float = 0.8
    zoom_max: float = 1.25
    photometric: float = 0.25
    min_visible: float = 0.4


def augment(sample: Sample, params: AugmentParams, rng: np.random.Generator) -> Sample:
    """A randomly zoomed, cropped, flipped and recoloured copy of ``sample`` (module docstring)."""
    h, w = sample.image.shape[:2]
    cw, ch = params.crop_size
    s = float(np.exp(rng.uniform(math.log(params.zoom_min), math.log(params.zoom_max))))
    # The crop window's corner in the zoomed image: the crop inside the image, or the image inside the crop where it is smaller.
    u0 = float(rng.uniform(min(0.0, w * s - cw), max(0.0, w * s - cw)))
    v0 = float(rng.uniform(min(0.0, h * s - ch), max(0.0, h * s - ch)))
    flip_u, flip_v = bool(rng.random() < 0.5), bool(rng.random() < 0.5)
    # Affine map source pixel edge (u, v) -> crop (s u - u0, s v - v0), then the flips.
    a, tu = (-s, cw + u0) if flip_u else (s, -u0)
    d, tv = (-s, ch + v0) if flip_v else (s, -v0)
    matrix = np.array([[a, 0.0, tu], [0.0, d, tv]], dtype=np.float64)
    # warpAffine maps pixel centres; edges and centres differ by half a pixel on both sides.
    centre_matrix = matrix.copy()
    centre_matrix[:, 2] += 0.5 * (matrix[:, 0] + matrix[:, 1]) - 0.5
    image = np.asarray(
        cv2.warpAffine(sample.image, centre_matrix, (cw, ch), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=(0, 0, 0)),
        dtype=np.uint8,
    )
    image = _photometric(image, params.photometric, rng)
    boxes = sample.boxes.astype(np.float64)
    us = boxes[:, [0, 2]] * a + tu
    vs = boxes[:, [1, 3]] * d + tv
    moved = np.stack([us.min(axis=1), vs.min(axis=1), us.max(axis=1), vs.max(axis=1)], axis=1) if len(boxes) else np.zeros((0, 4))
    clipped = np.clip(moved, 0.0, [cw, ch, cw, ch])
    area = (moved[:, 2] - moved[:, 0]) * (moved[:, 3] - moved[:, 1])
    kept_w, kept_h = clipped[:, 2] - clipped[:, 0], clipped[:, 3] - clipped[:, 1]
    keep = (kept_w >= 2.0) & (kept_h >= 2.0) & (kept_w * kept_h >= params.min_visible * np.maximum(area, 1e-9))
    return Sample(np.ascontiguousarray(image), clipped[keep].astype(np.float32), sample.labels[keep].copy())


def _photometric(image: NDArray[np.uint8], amount: float, rng: np.random.Generator) -> NDArray[np.uint8]:
    """Saturation, contrast and brightness scaled by factors in ``1 +- amount`` (saturating uint8 arithmetic)."""
    if amount <= 0.0:
        return image
    brightness, contrast, saturation = (float(rng.uniform(1.0 - amount, 1.0 + amount)) for _ in range(3))
    grey = cv2.cvtColor(cv2.cvtColor(image, cv2.COLOR_RGB2GRAY), cv2.COLOR_GRAY2RGB)
    out = cv2.addWeighted(image, saturation, grey, 1.0 - saturation, 0.0)
    mean = float(np.mean(cv2.mean(out)[:3]))
    # x -> ((x - mean) * contrast + mean) * brightness
    return np.asarray(cv2.addWeighted(out, contrast * brightness, out, 0.0, mean * (1.0 - contrast) * brightness), dtype=np.uint8)


def targets(sample: Sample, priors: Tensor, iou_threshold: float = 0.5) -> tuple[Tensor, Tensor]:
    """Target offsets (P, 4) and labels (P,) int64 of one sample against ``priors`` (P, 4, centres form)."""
    labels, matched = match(torch.from_numpy(sample.boxes), torch.from_numpy(sample.labels), priors, iou_threshold)
    positive = (labels > 0)[:, None]
    # Background priors are encoded against themselves (no log of 0) and zeroed; the loss never reads them.
    offsets = encode(torch.where(positive, matched, centres_to_corners(priors)), priors)
    return torch.where(positive, offsets, torch.zeros_like(offsets)), labels


def make_batch(samples: Sequence[Sample], priors: Tensor) -> tuple[Tensor, Tensor, Tensor]:
    """Network input (B, 3, H, W), target offsets (B, P, 4) and labels (B, P) of equally sized samples."""
    images = torch.from_numpy(np.stack([s.image for s in samples]))
    pairs = [targets(s, priors) for s in samples]
    return normalise(images), torch.stack([o for o, _ in pairs]), torch.stack([lab for _, lab in pairs])


def learning_rate(step: int, total: int, base: float, warmup: int, final_fraction: float = 0.02) -> float:
    """The rate at ``step`` (0-based) of ``total``: linear warm-up over ``warmup`` steps, then cosine to ``final_fraction * base``."""
    if step < warmup:
        return base * (step + 1) / warmup
    progress = min(1.0, (step - warmup) / max(1, total - warmup))
    return base * (final_fraction + (1.0 - final_fraction) * 0.5 * (1.0 + math.cos(math.pi * progress)))


def build_model(config: SSDConfig | None, seed: int) -> SSD:
    """A freshly initialised network, its initial weights a function of ``seed`` (torch's global generator is left as it was)."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        return SSD(config)


def train_step(model: SSD, optimizer: torch.optim.Optimizer, batch: tuple[Tensor, Tensor, Tensor], lr: float) -> LossParts:
    """One optimiser step on ``batch`` (from :func:`make_batch`) at learning rate ``lr``; the loss before the step."""
    model.train()
    for group in optimizer.param_groups:
        group["lr"] = lr
    x, loc_t, labels = batch
    loc, conf = model(x)
    parts = multibox_loss(loc, conf, loc_t, labels)
    optimizer.zero_grad(set_to_none=True)
    torch.autograd.backward(parts.total)
    optimizer.step()
    return LossParts(parts.total.detach(), parts.loc.detach(), parts.conf.detach(), parts.positives)


def save_checkpoint(path: str | Path, model: SSD, optimizer: torch.optim.Optimizer, step: int, extra: dict[str, Any] | None = None) -> Path:
    """Write a resumable checkpoint (network, optimiser, the next step, ``extra`` JSON-able) atomically; returns its path."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    partial = target.with_name(target.name + ".partial")
    torch.save(
        {
            "config": model.config.as_dict(),
            "model": model.state_dict(),
            "optimizer": optimizer.state_dict(),
            "step": step,
            "extra": dict(extra or {}),
        },
        partial,
    )
    partial.replace(target)
    return target


def load_checkpoint(path: str | Path, optimizer_factory: Any) -> tuple[SSD, torch.optim.Optimizer, int, dict[str, Any]]:
    """The network, optimiser (made by ``optimizer_factory(parameters)``), next step and extra of a checkpoint.

    Raises:
        OSError: the file cannot be read.
        ValueError: not a checkpoint.
    """
    data = torch.load(Path(path), map_location="cpu", weights_only=True)
    if not isinstance(data, dict) or not {"config", "model", "optimizer", "step"} <= set(data):
        raise ValueError(f"{path}: not a detector training checkpoint")
    model = SSD(SSDConfig.from_dict(data["config"]))
    model.load_state_dict(data["model"])
    optimizer: torch.optim.Optimizer = optimizer_factory(model.parameters())
    optimizer.load_state_dict(data["optimizer"])
    return model, optimizer, int(data["step"]), dict(data.get("extra", {}))
