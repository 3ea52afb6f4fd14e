"""The detector: a trained :class:`~.model.SSD` with its pre- and post-processing, ``detect(rgb) -> list[Detection]``.

``detect`` on a colour image (uint8 H x W x 3, RGB, any size; the table world's overhead camera gives
960 x 540):

1. **letterbox** (:func:`letterbox`): scale the image by ``s = min(W_in / W, H_in / H)`` onto the
   network's input (``SSDConfig.input_size``, 512 x 288: exactly 8/15 of 960 x 540), keeping its aspect
   ratio (OpenCV's bilinear interpolation: 0.5 ms where area averaging took 4-5; training sees
   images scaled the same way), the image at the top left, the rest padded black;
2. the network (:mod:`.model`; batch norms folded into the convolutions, :func:`~.model.fold_batch_norm`,
   and channels-last memory, 25 % faster on this CPU) gives offsets and class logits for every default box;
3. decode (:func:`~.boxes.decode`), softmax; per class, the boxes whose score is at least
   ``score_threshold``, at most ``candidates_per_class`` of the highest;
4. non-maximum suppression within each class at ``nms_iou`` (:func:`~.nms.batched_nms`), the best
   ``max_detections`` over all classes;
5. boxes back to the input image's pixels (divided by ``s``), clipped to the image.

Threads: the simulation and perception share the machine's cores, and two torch threads under
contention were measured 60x slower than one; with ``threads=1`` (the default) ``detect`` runs
torch on one thread (``torch.set_num_threads``, a process-wide setting: it is restored after the
call). ``threads=None`` leaves torch's setting alone.

Weights: a file written by :func:`save_weights` (the network's :class:`~.model.SSDConfig`, its
``state_dict``, the class names and free-form metadata), read offline by :meth:`Detector.load`
(``torch.load(weights_only=True)``: no code is unpickled). The shipped weights are
``weights/ssd_table.pt`` in this package (:func:`default_weights_path`), trained by
``clutterbt detector train`` (docs/detection.md).
"""

from __future__ import annotations

import importlib.resources
import json
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import torch
from numpy.typing import NDArray
from torch import Tensor

from ..types import CLASSES, Detection
from .boxes import decode
from .model import SSD, SSDConfig, fold_batch_norm, normalise
from .nms import batched_nms

__all__ = ["WEIGHTS_FORMAT", "Detector", "default_weights_path", "letterbox", "load_weights", "save_weights", "single_thread"]

WEIGHTS_FORMAT = "clutterbt-ssd/1"
"""The ``format`` field of a weights file."""


def default_weights_path() -> Path:
    """The shipped weights, ``weights/ssd_table.pt`` in this package (a file of the installed package)."""
    resource = importlib.resources.files(__package__ or "clutterbt.skills.clear_then_grasp.detection").joinpath("weights", "ssd_table.pt")
    return Path(str(resource))


def letterbox(rgb: NDArray[np.uint8], size: tuple[int, int]) -> tuple[NDArray[np.uint8], float]:
    """Scale ``rgb`` (H, W, 3) uint8 to fit ``size = (width, height)``, aspect kept, at the top left, padded black.

    Returns:
        The (height, width, 3) uint8 image and the scale ``s`` (network pixels per input pixel):
        an input pixel edge ``(u, v)`` lands at ``(s u, s v)``.
    """
    h, w = rgb.shape[:2]
    scale = min(size[0] / w, size[1] / h)
    nw, nh = min(size[0], round(w * scale)), min(size[1], round(h * scale))
    resized = rgb if (nw, nh) == (w, h) else cv2.resize(rgb, (nw, nh), interpolation=cv2.INTER_LINEAR)
    if (nw, nh) == size:
        return np.ascontiguousarray(resized, dtype=np.uint8), scale
    out = np.zeros((size[1], size[0], 3), dtype=np.uint8)
    out[:nh, :nw] = resized
    return out, scale


@contextmanager
def single_thread(threads: int | None) -> Iterator[None]:
    """Run the block with ``torch.set_num_threads(threads)`` (restored afterwards); ``None``: leave it alone."""
    if threads is None:
        yield
        return
    before = torch.get_num_threads()
    if before != threads:
        torch.set_num_threads(threads)
    try:
        yield
    finally:
        if before != threads:
            torch.set_num_threads(before)


def save_weights(path: str | Path, model: SSD, metadata: Mapping[str, Any] | None = None) -> Path:
    """Write ``model``'s config and parameters (float32, CPU) with ``metadata`` (JSON-able) to ``path``; returns it."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().to("cpu").clone() for k, v in model.state_dict().items()}
    plain = json.loads(json.dumps(dict(metadata or {}), default=str))  # plain types only: the file loads with weights_only=True
    torch.save({"format": WEIGHTS_FORMAT, "classes": list(CLASSES), "config": model.config.as_dict(), "state_dict": state, "metadata": plain}, target)
    return target


def load_weights(path: str | Path) -> tuple[SSD, dict[str, Any]]:
    """The network stored in ``path`` (in eval mode) and its metadata.

    Raises:
        ValueError: not a weights file of this format, or trained for other classes.
        OSError: the file cannot be read.
    """
    data = torch.load(Path(path), map_location="cpu", weights_only=True)
    if not isinstance(data, dict) or data.get("format") != WEIGHTS_FORMAT:
        raise ValueError(f"{path}: not a {WEIGHTS_FORMAT} weights file")
    if tuple(data["classes"]) != CLASSES:
        raise ValueError(f"{path}: trained for the classes {data['classes']}, not {list(CLASSES)}")
    model = SSD(SSDConfig.from_dict(data["config"]))
    model.load_state_dict(data["state_dict"])
    model.eval()
    return model, dict(data.get("metadata", {}))


class Detector:
    """Detects paper B's four classes in colour images (module docstring).

    Args:
        model: the trained network (put in eval mode).
        score_threshold: least class score (softmax, 0-1) of a detection.
        nms_iou: IoU above which a lower-scoring box of the same class is suppressed.
        max_detections: most detections returned per image.
        candidates_per_class: most boxes per class going into NMS (the highest-scoring).
        threads: torch threads during :meth:`detect` (None: torch's current setting).
        metadata: what the weights file says about the training (informational).

    ``__init__`` does no I/O: :meth:`load` reads a weights file.
    """

    def __init__(
        self,
        model: SSD,
        *,
        score_threshold: float = 0.5,
        nms_iou: float = 0.45,
        max_detections: int = 100,
        candidates_per_class: int = 200,
        threads: int | None = 1,
        metadata: Mapping[str, Any] | None = None,
    ) -> None:
        if not 0.0 <= score_threshold <= 1.0 or not 0.0 < nms_iou <= 1.0:
            raise ValueError(f"need score_threshold in [0, 1] and nms_iou in (0, 1], got {score_threshold} and {nms_iou}")
        self.model = model.eval()
        self._net = fold_batch_norm(model).to(memory_format=torch.channels_last)  # type: ignore[call-overload]  # torch's stub omits memory_format
        self.score_threshold = score_threshold
        self.nms_iou = nms_iou
        self.max_detections = max_detections
        self.candidates_per_class = candidates_per_class
        self.threads = threads
        self.metadata = dict(metadata or {})
        self.input_size = model.config.input_size
        self._priors = model.priors(self.input_size)

    @classmethod
    def load(cls, path: str | Path | None = None, **params: Any) -> Detector:
        """A detector with the weights in ``path`` (default: the shipped ones, :func:`default_weights_path`); ``params`` as for the class."""
        model, metadata = load_weights(default_weights_path() if path is None else path)
        return cls(model, metadata=metadata, **params)

    def detect(self, rgb: NDArray[np.uint8]) -> list[Detection]:
        """Detections in ``rgb`` (H, W, 3) uint8 RGB, best first; boxes in ``rgb``'s pixels (module docstring)."""
        image = np.asarray(rgb)
        if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
            raise ValueError(f"detect needs an (H, W, 3) uint8 RGB image, got {image.shape} {image.dtype}")
        boxed, scale = letterbox(image, self.input_size)
        with single_thread(self.threads), torch.inference_mode():
            loc, conf = self._net(normalise(torch.from_numpy(boxed)[None]).contiguous(memory_format=torch.channels_last))
            boxes, scores, labels = self._select(loc[0], conf[0])
        h, w = image.shape[:2]
        limits = torch.tensor([w, h, w, h], dtype=torch.float32)
        boxes = torch.minimum((boxes / scale).clamp(min=0.0), limits)
        return [
            Detection(CLASSES[int(c)], float(s), (float(b[0]), float(b[1]), float(b[2]), float(b[3])))
            for b, s, c in zip(boxes.tolist(), scores.tolist(), labels.tolist(), strict=True)
        ]

    def _select(self, loc: Tensor, conf: Tensor) -> tuple[Tensor, Tensor, Tensor]:
        """Steps 3-4 on one image: boxes (K, 4) network pixels, scores (K,), class indices (K,) into CLASSES."""
        scores = torch.softmax(conf, dim=-1)[:, 1:]  # (P, C), background dropped
        picked: list[Tensor] = []
        for c in range(scores.shape[1]):
            idx = torch.nonzero(scores[:, c] >= self.score_threshold).flatten()
            if idx.numel() > self.candidates_per_class:
                idx = idx[torch.topk(scores[idx, c], self.candidates_per_class).indices]
            picked.append(torch.stack([idx, torch.full_like(idx, c)], dim=1))
        pairs = torch.cat(picked, dim=0)
        if pairs.numel() == 0:
            return torch.zeros(0, 4), torch.zeros(0), torch.zeros(0, dtype=torch.int64)
        prior, cls = pairs[:, 0], pairs[:, 1]
        boxes = decode(loc[prior], self._priors[prior])
        s = scores[prior, cls]
        keep = batched_nms(boxes, s, cls, self.nms_iou)[: self.max_detections]
        return boxes[keep], s[keep], cls[keep]
