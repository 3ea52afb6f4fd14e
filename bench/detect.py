"""``clutterbt bench detect``: the detector's AP at IoU 0.5 on held-out generated images, and its time per frame.

**Uses the simulator** (through :mod:`clutterbt.bench.detection_data`) to make the held-out images
and their ground truth.

The held-out split (other scene seeds, other distractors, other table textures than the training
images; :mod:`~clutterbt.bench.detection_data`), ``--images`` of them (default 200), rendered into
``--cache`` (default: a temporary directory, removed afterwards) or read from it. The detector
(``--weights``, default the shipped ones) runs on each full 960 x 540 frame with torch on one
thread and a score threshold of 0.01 (so the precision-recall curve reaches low scores; NMS at
IoU 0.45): AP per class and mAP at IoU 0.5 (:mod:`~clutterbt.bench.detection_metrics`), beside
paper B's Table I. The time per frame is ``Detector.detect``'s wall time (letterbox, network,
decoding, NMS, boxes back to the frame) at the detector's default score threshold (0.5): one
warm-up frame, then the median over the held-out frames (at most 50).

JSON keys: docs/benchmarks.md, section "detect".
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from clutterbt.executive.bench.base import BenchResult, median, progress_bar
from rich.table import Table

from .detection_data import LabelledImage, ensure_cached, load_cached
from .detection_metrics import PAPER_TABLE_I, DetectionScores, evaluate

__all__ = ["BENCHMARK", "EVAL_SCORE_THRESHOLD", "DetectBench", "heldout_images", "results_table", "score_detector", "time_detector"]

EVAL_SCORE_THRESHOLD = 0.01
"""Least score of the detections AP is computed from."""

TIMED_FRAMES = 50
"""Most frames timed for ``infer_ms``."""


def heldout_images(count: int, cache: Path | None, workers: int = 1) -> list[LabelledImage]:
    """The first ``count`` held-out images, rendered into ``cache`` where missing (a temporary directory when None)."""
    with progress_bar("rendering held-out images", count) as advance:
        if cache is None:
            with tempfile.TemporaryDirectory(prefix="clutterbt-heldout-") as tmp:
                return load_cached(ensure_cached(Path(tmp), "heldout", 0, count, workers=workers, advance=advance), count)
        return load_cached(ensure_cached(cache, "heldout", 0, count, workers=workers, advance=advance), count)


def score_detector(detector: Any, images: Sequence[LabelledImage]) -> DetectionScores:
    """AP per class and mAP at IoU 0.5 of ``detector`` (a ``Detector``, its threshold lowered for the curve) on ``images``."""
    from clutterbt.skills.clear_then_grasp.types import CLASSES  # noqa: PLC0415

    predictions = []
    with progress_bar("detecting", len(images)) as advance:
        for image in images:
            predictions.append(detector.detect(image.rgb))
            advance(1)
    truths = [(image.boxes, [CLASSES[int(k) - 1] for k in image.labels]) for image in images]
    return evaluate(predictions, truths, iou=0.5)


def time_detector(detector: Any, images: Sequence[LabelledImage], frames: int = TIMED_FRAMES) -> list[float]:
    """Wall times (ms) of ``detector.detect`` on up to ``frames`` of ``images``, after one warm-up call."""
    detector.detect(images[0].rgb)
    times = []
    for image in images[:frames]:
        t0 = time.perf_counter()
        detector.detect(image.rgb)
        times.append((time.perf_counter() - t0) * 1000.0)
    return times


def results_table(scores: DetectionScores, title: str) -> Table:
    """Per-class AP and mAP (percent) beside paper B's Table I."""
    table = Table(title=title)
    table.add_column("class")
    table.add_column("AP@0.5 here, %", justify="right")
    table.add_column("paper B Table I, %", justify="right")
    table.add_column("ground-truth boxes", justify="right")
    for cls, ap in scores.ap.items():
        table.add_row(cls, "n/a" if math.isnan(ap) else f"{100 * ap:.2f}", f"{PAPER_TABLE_I[cls]:.2f}", str(scores.truths[cls]))
    table.add_row("mAP", f"{100 * scores.map:.2f}", f"{PAPER_TABLE_I['mAP']:.2f}", str(sum(scores.truths.values())))
    return table


class DetectBench:
    """``clutterbt bench detect`` (module docstring)."""

    name = "detect"
    help = "paper B's SSD detector: AP@0.5 per class and mAP on held-out generated images (beside Table I), and ms per 960x540 frame on one thread"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--images", type=int, default=200, metavar="N", help="held-out images (default 200)")
        parser.add_argument(
            "--cache", type=Path, default=None, metavar="DIR", help="keep the rendered held-out images here (default: a temporary directory)"
        )
        parser.add_argument("--weights", type=Path, default=None, metavar="PATH", help="weights file (default: the shipped ones)")
        parser.add_argument("--workers", type=int, default=2, metavar="N", help="rendering processes (default 2)")

    def run(self, args: argparse.Namespace) -> BenchResult:
        from clutterbt.executive.errors import UsageError  # noqa: PLC0415
        from clutterbt.skills.clear_then_grasp.detection.detector import Detector  # noqa: PLC0415

        if args.images < 1:
            raise UsageError(f"--images must be at least 1, got {args.images}")
        try:
            images = heldout_images(args.images, args.cache, args.workers)
            scoring = Detector.load(args.weights, score_threshold=EVAL_SCORE_THRESHOLD, threads=1)
            timing = Detector.load(args.weights, threads=1)
        except (OSError, ValueError) as error:
            raise UsageError(str(error)) from None
        scores = score_detector(scoring, images)
        times = time_detector(timing, images)
        figures: dict[str, Any] = {"images": len(images), "map50": round(scores.map, 4)}
        figures.update({f"ap50.{cls}": round(ap, 4) for cls, ap in scores.ap.items()})
        figures.update(
            {
                "infer_ms": round(median(times), 2),
                "infer_ms_p90": round(sorted(times)[int(0.9 * (len(times) - 1))], 2),
                "truths": scores.truths,
                "weights": str(args.weights or "shipped"),
                "targets": {"map50": ">= 0.90", "infer_ms": "<= 30"},
            }
        )
        table = results_table(scores, f"detector on {len(images)} held-out images (IoU 0.5)")
        notes = [
            f"infer_ms {figures['infer_ms']:.1f} ms median per 960x540 frame, one torch thread (target <= 30); map50 {scores.map:.4f} (target >= 0.90)",
        ]
        return BenchResult(figures, table, notes)


BENCHMARK = DetectBench()
"""The object the ``clutterbt.benchmarks`` entry point ``detect`` names."""
