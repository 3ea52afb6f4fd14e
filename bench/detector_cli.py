"""``clutterbt detector train`` and ``clutterbt detector eval``: make paper B's detector and score it.

::

    clutterbt detector train [--cache DIR] [--out PATH] [--checkpoint PATH] [--resume] [--seed S]
                             [--images N] [--steps N] [--batch N] [--lr X] [--threads N] [--workers N]
    clutterbt detector eval  [--weights PATH] [--images N] [--cache DIR] [--workers N]

``train`` renders the training images into ``--cache`` where missing (default
``runs/detector/cache``; a rerun or a resume renders nothing that is there), trains the SSD
(:mod:`clutterbt.bench.detector_training`) with a progress bar, checkpoints to ``--checkpoint``
(default: ``--out`` with ``.ckpt`` appended) and writes the weights to ``--out`` (default
``runs/detector/ssd_table.pt``). ``--resume`` continues from the checkpoint. To ship new weights,
copy the file over ``skills/clear_then_grasp/detection/weights/ssd_table.pt``.

``eval`` prints per-class AP and mAP at IoU 0.5 on the held-out generated images beside paper B's
Table I (:mod:`clutterbt.bench.detect`, which ``clutterbt bench detect`` also uses).

Bad options, an unreadable weights file or a cache of another generator end in one line and exit
code 2. Registered as the ``detector`` command (entry point group ``clutterbt.commands``).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from clutterbt.executive.errors import UsageError
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

__all__ = ["COMMAND", "DetectorCommand"]

DEFAULT_DIR = Path("runs/detector")


class DetectorCommand:
    """``clutterbt detector``: subcommands ``train`` and ``eval`` (module docstring)."""

    name = "detector"
    help = "paper B's SSD detector: 'detector train' renders data and trains it, 'detector eval' scores it on held-out images"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        sub = parser.add_subparsers(dest="detector_command", metavar="SUBCOMMAND")
        train = sub.add_parser(
            "train",
            help="render training images (cached) and train the detector",
            description="Render the training images into the cache where missing, train the SSD (seeded, resumable), write the weights.",
        )
        train.add_argument(
            "--cache", type=Path, default=DEFAULT_DIR / "cache", metavar="DIR", help="generated images are kept here (default runs/detector/cache)"
        )
        train.add_argument(
            "--out",
            type=Path,
            default=DEFAULT_DIR / "ssd_table.pt",
            metavar="PATH",
            help="weights file to write (default runs/detector/ssd_table.pt)",
        )
        train.add_argument("--checkpoint", type=Path, default=None, metavar="PATH", help="resumable checkpoint (default: OUT.ckpt)")
        train.add_argument("--resume", action="store_true", help="continue from the checkpoint when it exists")
        train.add_argument("--seed", type=int, default=0, help="seeds the data, the initial weights and the batches (default 0)")
        train.add_argument("--images", type=int, default=3000, metavar="N", help="training images (default 3000)")
        train.add_argument("--steps", type=int, default=3000, metavar="N", help="optimiser steps (default 3000)")
        train.add_argument("--batch", type=int, default=32, metavar="N", help="crops per step (default 32)")
        train.add_argument("--lr", type=float, default=3e-3, metavar="X", help="peak learning rate (default 3e-3)")
        train.add_argument("--threads", type=int, default=1, metavar="N", help="torch threads (default 1: the cores are shared)")
        train.add_argument("--workers", type=int, default=2, metavar="N", help="rendering processes (default 2)")
        ev = sub.add_parser(
            "eval",
            help="AP per class and mAP at IoU 0.5 on held-out generated images, beside paper B's Table I",
            description="Score the detector on held-out generated images (other seeds, distractors and table textures); print AP@0.5 per class and mAP beside paper B's Table I.",
        )
        ev.add_argument("--weights", type=Path, default=None, metavar="PATH", help="weights file (default: the shipped ones)")
        ev.add_argument("--images", type=int, default=200, metavar="N", help="held-out images (default 200)")
        ev.add_argument(
            "--cache", type=Path, default=DEFAULT_DIR / "cache", metavar="DIR", help="held-out images are kept here (default runs/detector/cache)"
        )
        ev.add_argument("--workers", type=int, default=2, metavar="N", help="rendering processes (default 2)")

    def run(self, args: argparse.Namespace) -> int:
        command = getattr(args, "detector_command", None)
        if command == "train":
            return _train(args)
        if command == "eval":
            return _eval(args)
        raise UsageError("clutterbt detector needs a subcommand: train or eval (clutterbt detector --help)")


def _positive(name: str, value: int) -> None:
    if value < 1:
        raise UsageError(f"--{name} must be at least 1, got {value}")


def _train(args: argparse.Namespace) -> int:
    from .detector_training import TrainOptions, train  # noqa: PLC0415 - torch: loaded when run

    for name in ("images", "steps", "batch", "workers", "threads"):
        _positive(name, getattr(args, name))
    if not args.lr > 0:
        raise UsageError(f"--lr must be positive, got {args.lr}")
    options = TrainOptions(
        cache=args.cache,
        out=args.out,
        checkpoint=args.checkpoint or args.out.with_name(args.out.name + ".ckpt"),
        seed=args.seed,
        images=args.images,
        steps=args.steps,
        batch=args.batch,
        lr=args.lr,
        warmup=min(150, max(1, args.steps // 10)),
        threads=args.threads,
        workers=args.workers,
        resume=args.resume,
    )
    console = Console(stderr=True)
    columns = (
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[info]}"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
    )
    started = time.perf_counter()
    log_every = max(1, options.steps // 20)
    with Progress(*columns, console=console, transient=False, disable=not console.is_terminal) as progress:
        render = progress.add_task("rendering", total=options.images, info="")
        steps = progress.add_task("training", total=options.steps, info="", start=False)

        def on_render(done: int, total: int) -> None:
            progress.update(render, completed=done)

        def on_step(done: int, total: int, losses: dict[str, float]) -> None:
            if not progress.tasks[steps].started:
                progress.start_task(steps)
            info = f"loss {losses['loss']:.3f} (loc {losses['loc']:.3f}, conf {losses['conf']:.3f}) lr {losses['lr']:.2g}"
            progress.update(steps, completed=done, info=info)
            if not console.is_terminal and (done % log_every == 0 or done == total):
                print(f"step {done}/{total}: {info} ({time.perf_counter() - started:.0f} s)", file=sys.stderr, flush=True)

        try:
            report = train(options, on_render=on_render, on_step=on_step)
        except ValueError as error:
            raise UsageError(str(error)) from None
        except KeyboardInterrupt:
            print(f"interrupted: checkpoint {options.checkpoint}; continue with --resume", file=sys.stderr)
            return 130
    total = time.perf_counter() - started
    print(f"wrote {report.weights}")
    print(
        f"rendering {report.render_s:.0f} s, loading {report.load_s:.0f} s, training {report.train_s:.0f} s ({report.steps_run} steps this run); "
        f"total {total:.0f} s; final loss {report.final_loss:.3f} (loc {report.final_loc:.3f}, conf {report.final_conf:.3f})"
    )
    return 0


def _eval(args: argparse.Namespace) -> int:
    from clutterbt.skills.clear_then_grasp.detection.detector import Detector  # noqa: PLC0415

    from .detect import EVAL_SCORE_THRESHOLD, heldout_images, results_table, score_detector  # noqa: PLC0415 - torch: loaded when run

    _positive("images", args.images)
    _positive("workers", args.workers)
    try:
        detector = Detector.load(args.weights, score_threshold=EVAL_SCORE_THRESHOLD, threads=1)
        images = heldout_images(args.images, args.cache, args.workers)
    except (OSError, ValueError) as error:
        raise UsageError(str(error)) from None
    scores = score_detector(detector, images)
    Console().print(results_table(scores, f"detector {args.weights or 'shipped weights'} on {len(images)} held-out images (IoU 0.5)"))
    return 0


COMMAND = DetectorCommand()
"""The object the ``clutterbt.commands`` entry point ``detector`` names."""
