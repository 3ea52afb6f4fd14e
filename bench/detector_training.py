"""Training paper B's detector on generated images: data, the loop, checkpoints, the weights (``clutterbt detector train``).

1. **Data**: ``images`` training images of the seed are rendered into the cache where missing
   (:func:`~.detection_data.ensure_cached`, ``workers`` processes), decoded and letterboxed once
   onto the network's 512 x 288 input (:func:`~clutterbt.skills.clear_then_grasp.detection.detector.letterbox`),
   boxes scaled with them; the letterboxed images are kept in the cache folder too
   (``letterboxed-512x288.npy`` and ``.npz``, memory-mapped when read), so a resume decodes nothing.
2. **Network**: :class:`~clutterbt.skills.clear_then_grasp.detection.model.SSD` with its default
   :class:`~clutterbt.skills.clear_then_grasp.detection.model.SSDConfig`, initialised from the seed.
3. **Loop**: ``steps`` optimiser steps of AdamW (weight decay ``weight_decay``) on batches of
   ``batch`` augmented crops (:func:`~clutterbt.skills.clear_then_grasp.detection.train.augment`),
   the learning rate warming up over ``warmup`` steps then decaying on a cosine
   (:func:`~clutterbt.skills.clear_then_grasp.detection.train.learning_rate`). Step ``k``'s batch
   (which images, every augmentation) is drawn from a generator seeded ``(seed, k)``: a resumed run
   draws the batches an uninterrupted one would. The next batch is prepared in a second thread
   while the network trains on the current one.
4. **Checkpoints** every ``checkpoint_every`` steps, at the end and on Ctrl-C (network, optimiser,
   next step); ``resume`` continues from one (its options must match).
5. **Weights**: :func:`~clutterbt.skills.clear_then_grasp.detection.detector.save_weights` to
   ``out``, with the recipe and the times in the metadata.

torch runs on ``threads`` threads (default 1: the machine's cores are shared, and a training step on
two threads under contention was measured 5x slower than on one).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .detection_data import GENERATOR_VERSION, LabelledImage, ensure_cached, load_cached

__all__ = ["TrainOptions", "TrainReport", "cached_samples", "letterboxed_samples", "train"]


@dataclass(frozen=True)
class TrainOptions:
    """What ``clutterbt detector train`` was asked (module docstring).

    Attributes:
        cache: where generated images are kept.
        out: the weights file to write.
        checkpoint: the resumable checkpoint file.
        seed: seeds the data, the initial weights and every batch.
        images: training images.
        steps: optimiser steps.
        batch: crops per step.
        lr: peak learning rate.
        weight_decay: AdamW's decoupled weight decay.
        warmup: warm-up steps.
        crop: ``(width, height)`` of the training crops, pixels of the network's input.
        threads: torch threads.
        workers: rendering processes.
        checkpoint_every: steps between checkpoints.
        resume: continue from ``checkpoint`` when it exists.
    """

    cache: Path
    out: Path
    checkpoint: Path
    seed: int = 0
    images: int = 3000
    steps: int = 3000
    batch: int = 32
    lr: float = 3e-3
    weight_decay: float = 1e-4
    warmup: int = 150
    crop: tuple[int, int] = (320, 192)
    threads: int = 1
    workers: int = 2
    checkpoint_every: int = 200
    resume: bool = False

    def recipe(self) -> dict[str, Any]:
        """The options that decide the weights (a resumed run must match them)."""
        keep = ("seed", "images", "steps", "batch", "lr", "weight_decay", "warmup", "crop")
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items() if k in keep}


@dataclass(frozen=True)
class TrainReport:
    """What a training run did: where the weights are, the time of each phase (s), the last losses."""

    weights: Path
    render_s: float
    load_s: float
    train_s: float
    steps_run: int
    final_loss: float
    final_loc: float
    final_conf: float


def letterboxed_samples(images: list[LabelledImage], size: tuple[int, int]) -> list[Any]:
    """Training samples: each image letterboxed onto ``size`` (width, height), its boxes scaled alike."""
    from clutterbt.skills.clear_then_grasp.detection.detector import letterbox  # noqa: PLC0415 - torch: loaded when training
    from clutterbt.skills.clear_then_grasp.detection.train import Sample  # noqa: PLC0415

    out = []
    for image in images:
        boxed, scale = letterbox(image.rgb, size)
        out.append(Sample(boxed, (image.boxes * np.float32(scale)).astype(np.float32), image.labels.copy()))
    return out


def cached_samples(folder: Path, count: int, size: tuple[int, int]) -> list[Any]:
    """The first ``count`` images of ``folder`` as letterboxed samples, from (or else into) the folder's letterboxed copy."""
    from clutterbt.skills.clear_then_grasp.detection.train import Sample  # noqa: PLC0415 - torch: loaded when training

    pixels = folder / f"letterboxed-{size[0]}x{size[1]}.npy"
    boxes_file = folder / f"letterboxed-{size[0]}x{size[1]}.npz"
    if pixels.exists() and boxes_file.exists():
        images = np.load(pixels, mmap_mode="r")
        with np.load(boxes_file) as data:
            boxes, labels, offsets = data["boxes"], data["labels"], data["offsets"]
        if len(images) >= count and len(offsets) > count:
            return [Sample(images[i], boxes[offsets[i] : offsets[i + 1]], labels[offsets[i] : offsets[i + 1]]) for i in range(count)]
    samples = letterboxed_samples(load_cached(folder, count), size)
    offsets = np.cumsum([0] + [len(s.labels) for s in samples])
    partial = folder / (pixels.name + ".partial")
    with partial.open("wb") as f:
        np.save(f, np.stack([s.image for s in samples]))
    partial.replace(pixels)
    partial = folder / (boxes_file.name + ".partial")
    with partial.open("wb") as f:
        np.savez(
            f, boxes=np.concatenate([s.boxes for s in samples]).reshape(-1, 4), labels=np.concatenate([s.labels for s in samples]), offsets=offsets
        )
    partial.replace(boxes_file)
    return samples


def train(
    options: TrainOptions,
    *,
    on_render: Callable[[int, int], None] | None = None,
    on_step: Callable[[int, int, dict[str, float]], None] | None = None,
) -> TrainReport:
    """Run the module docstring's recipe.

    Args:
        options: the run's options.
        on_render: called with ``(images ready, images wanted)`` while rendering.
        on_step: called with ``(step done, steps, {"loss", "loc", "conf", "lr"})`` after each step.

    Raises:
        ValueError: the cache holds another generator's images, or the checkpoint another recipe.
    """
    import torch  # noqa: PLC0415 - heavy: loaded when training
    from clutterbt.skills.clear_then_grasp.detection.detector import save_weights  # noqa: PLC0415
    from clutterbt.skills.clear_then_grasp.detection.train import (  # noqa: PLC0415
        AugmentParams,
        augment,
        build_model,
        learning_rate,
        load_checkpoint,
        make_batch,
        save_checkpoint,
        train_step,
    )

    started = time.perf_counter()
    ready = 0

    def rendered(n: int) -> None:
        nonlocal ready
        ready += n
        if on_render is not None:
            on_render(ready, options.images)

    folder = ensure_cached(options.cache, "train", options.seed, options.images, workers=options.workers, advance=rendered)
    render_s = time.perf_counter() - started

    threads = options.threads
    torch.set_num_threads(threads)
    t0 = time.perf_counter()
    model = build_model(None, options.seed)
    samples = cached_samples(folder, options.images, model.config.input_size)
    load_s = time.perf_counter() - t0

    def optimizer_factory(params: Any) -> torch.optim.Optimizer:
        return torch.optim.AdamW(params, lr=options.lr, weight_decay=options.weight_decay)

    optimizer = optimizer_factory(model.parameters())
    start = 0
    previous_s = 0.0
    if options.resume and options.checkpoint.exists():
        model, optimizer, start, extra = load_checkpoint(options.checkpoint, optimizer_factory)
        if extra.get("recipe") != options.recipe():
            raise ValueError(f"{options.checkpoint} was made with {extra.get('recipe')}, not {options.recipe()}: remove it or train without --resume")
        previous_s = float(extra.get("train_s", 0.0))
    params = AugmentParams(crop_size=options.crop)
    priors = model.priors(options.crop)
    losses: dict[str, float] = {"loss": math.nan, "loc": math.nan, "conf": math.nan}
    t1 = time.perf_counter()
    step = start

    def checkpoint(next_step: int) -> None:
        save_checkpoint(
            options.checkpoint,
            model,
            optimizer,
            next_step,
            {"recipe": options.recipe(), "train_s": previous_s + time.perf_counter() - t1, "losses": losses},
        )

    def prepare(k: int) -> tuple[Any, Any, Any]:
        """Step ``k``'s batch: a function of ``(seed, k)`` only."""
        picks = np.random.default_rng([options.seed, k]).integers(0, len(samples), size=options.batch)
        crops = [augment(samples[int(i)], params, np.random.default_rng([options.seed, k, j])) for j, i in enumerate(picks)]
        return make_batch(crops, priors)

    pool = ThreadPoolExecutor(max_workers=1)
    try:
        pending = pool.submit(prepare, start) if start < options.steps else None
        for step in range(start, options.steps):
            assert pending is not None
            batch = pending.result()
            pending = pool.submit(prepare, step + 1) if step + 1 < options.steps else None
            lr = learning_rate(step, options.steps, options.lr, options.warmup)
            parts = train_step(model, optimizer, batch, lr)
            losses = {"loss": float(parts.total), "loc": float(parts.loc), "conf": float(parts.conf), "lr": lr}
            if on_step is not None:
                on_step(step + 1, options.steps, losses)
            if (step + 1) % options.checkpoint_every == 0 and step + 1 < options.steps:
                checkpoint(step + 1)
        step = options.steps
    except KeyboardInterrupt:
        checkpoint(step)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    checkpoint(options.steps)
    train_s = previous_s + time.perf_counter() - t1
    metadata = {
        "recipe": options.recipe(),
        "generator_version": GENERATOR_VERSION,
        "threads": threads,
        "render_s": round(render_s, 1),
        "load_s": round(load_s, 1),
        "train_s": round(train_s, 1),
        "final_losses": {k: round(v, 4) for k, v in losses.items()},
        "torch": str(torch.__version__),
    }
    weights = save_weights(options.out, model.eval(), metadata)
    return TrainReport(weights, render_s, load_s, train_s, options.steps - start, losses["loss"], losses["loc"], losses["conf"])
