"""The shipped detector weights still score on held-out generated images; the CLI trains, resumes and evaluates end to end."""

from __future__ import annotations

import argparse
import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import pytest
from clutterbt.bench.detect import EVAL_SCORE_THRESHOLD, score_detector
from clutterbt.bench.detection_data import LabelledImage, ensure_cached, load_cached
from clutterbt.skills.clear_then_grasp.detection.detector import Detector, default_weights_path

CLI = [str(Path(sys.executable).with_name("clutterbt"))]
"""The venv's ``clutterbt`` console script."""

HELDOUT_IMAGES = 16
"""Held-out images the weights are checked on (8 scenes)."""

MIN_MAP = 0.66
"""Least mAP@0.5 of the shipped weights on those images (measured: see the test's docstring)."""


@pytest.fixture(scope="module")
def heldout(tmp_path_factory: pytest.TempPathFactory) -> list[LabelledImage]:
    folder = ensure_cached(tmp_path_factory.mktemp("heldout"), "heldout", 0, HELDOUT_IMAGES)
    return load_cached(folder, HELDOUT_IMAGES)


def test_the_shipped_weights_load_offline_and_keep_their_map(heldout: list[LabelledImage]) -> None:
    """The first 16 held-out images: measured mAP@0.5 0.754 with the shipped weights; the bar is a little below."""
    assert default_weights_path().is_file()
    assert default_weights_path().stat().st_size < 4_000_000
    detector = Detector.load(score_threshold=EVAL_SCORE_THRESHOLD)
    scores = score_detector(detector, heldout)
    assert sum(scores.truths.values()) > 40
    assert scores.map >= MIN_MAP, scores


def test_train_resume_and_bench_end_to_end(tmp_path: Path) -> None:
    from clutterbt.bench.detect import BENCHMARK
    from clutterbt.bench.detector_training import TrainOptions, train

    cache, out = tmp_path / "cache", tmp_path / "w.pt"
    options = TrainOptions(cache=cache, out=out, checkpoint=tmp_path / "w.ckpt", images=2, steps=3, batch=2, warmup=1, workers=1)
    report = train(options)
    assert report.steps_run == 3
    assert out.is_file()
    assert options.checkpoint.is_file()
    assert (cache / "train-s0" / "letterboxed-512x288.npy").is_file()
    resumed = train(dataclasses.replace(options, resume=True))
    assert resumed.steps_run == 0  # the checkpoint was at the end: nothing to redo
    assert resumed.render_s < report.render_s  # and nothing to render
    with pytest.raises(ValueError, match="was made with"):
        train(dataclasses.replace(options, steps=4, resume=True))
    args = argparse.Namespace(images=2, cache=cache, weights=out, workers=1, seed=0)
    result = BENCHMARK.run(args)
    assert {"map50", "ap50.apple", "ap50.banana", "ap50.cup", "ap50.bottle", "infer_ms"} <= set(result.figures)
    assert result.figures["infer_ms"] > 0
    json.dumps(result.figures)


def test_bad_detector_commands_end_in_one_line_and_exit_2() -> None:
    for argv, message in ((["detector"], "needs a subcommand"), (["detector", "train", "--steps", "0"], "--steps must be at least 1")):
        result = subprocess.run([*CLI, *argv], capture_output=True, text=True, check=False, timeout=120)
        assert result.returncode == 2
        assert message in result.stderr
        assert "Traceback" not in result.stderr
