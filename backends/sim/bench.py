"""``clutterbt bench sim``: what the simulation costs: rendering, physics, scene generation.

Measured in one run (keys documented in docs/benchmarks.md, section "clutterbt bench sim"):

- **render_ms.egl / render_ms.tiny**: the median wall time of one 512 x 424 RGB-D render (colour
  and depth, no segmentation pass) of the default bin world from HIRO's head camera at home, with
  the EGL plugin and with TinyRenderer. Two sim backends of the same seed, one per renderer; the
  frames alternate between them (``--frames`` each), so machine noise hits both alike.
  ``capture_ms.*`` is the same for a whole ``camera.capture()`` (render + the depth noise model).
- **physics_realtime_factor**: sim seconds per wall second of ``backend.advance`` on a settled
  bin world of 30 blocks with the HIRO at home (``--sim-seconds`` of sim time per run, the median
  over ``--physics-runs`` fresh backends of consecutive seeds). The pile sleeps, so does the still
  robot: this is the cost of a scene at rest. ``physics_awake_realtime_factor`` is the same over
  one sim second right after every block is woken (the worst case: a sweep stirring the pile).
- **scene_gen_s**: the median wall time of :func:`~clutterbt.backends.sim.scenes.build_bin_world`
  (static world, 28 blocks dropped and settled) in a fresh DIRECT client, over ``--seeds`` seeds.

pybullet is imported when the benchmark runs, not when it is listed.

Targets (printed, not enforced): render_ms.egl <= 25 ms, physics_realtime_factor >= 20,
scene_gen_s <= 2 s.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

from clutterbt.executive.bench.base import BenchResult, median, track
from rich.table import Table

__all__ = ["BENCHMARK", "TARGETS", "SimBench"]

TARGETS: dict[str, str] = {
    "render_ms.egl": "<= 25 ms",
    "render_ms.tiny": "-",
    "capture_ms.egl": "-",
    "capture_ms.tiny": "-",
    "physics_realtime_factor": ">= 20x",
    "physics_awake_realtime_factor": "-",
    "scene_gen_s": "<= 2 s",
}
"""Targets per figure, as printed in the table."""

PHYSICS_BLOCKS = 30
"""Blocks in the physics benchmark's bin (the issue's "30 blocks")."""


def _render_times(seed: int, frames: int) -> tuple[dict[str, float], dict[str, float], dict[str, str]]:
    """Median render and capture ms per renderer, and the renderer each backend really got."""
    from .camera import SimCamera  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module
    from .factory import create  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module

    backends = {name: create({"world": "bin", "seed": seed, "renderer": name}) for name in ("egl", "tiny")}
    try:
        cameras: dict[str, SimCamera] = {}
        for name, backend in backends.items():
            camera = backend.camera("head")
            assert isinstance(camera, SimCamera)
            cameras[name] = camera
            camera.renderer.render(camera.intrinsics, camera.pose_fn(), camera.near, camera.far)  # warm-up
        render: dict[str, list[float]] = {name: [] for name in backends}
        capture: dict[str, list[float]] = {name: [] for name in backends}
        for _ in track(range(frames), "rendering (egl, tiny alternating)", frames):
            for name, camera in cameras.items():
                pose = camera.pose_fn()
                start = time.perf_counter()
                camera.renderer.render(camera.intrinsics, pose, camera.near, camera.far)
                render[name].append((time.perf_counter() - start) * 1e3)
                start = time.perf_counter()
                camera.capture()
                capture[name].append((time.perf_counter() - start) * 1e3)
        used: dict[str, str] = {name: str(camera.renderer.name) for name, camera in cameras.items()}
        return {n: median(v) for n, v in render.items()}, {n: median(v) for n, v in capture.items()}, used
    finally:
        for backend in backends.values():
            backend.close()


def _physics_factors(seed: int, runs: int, sim_seconds: float) -> tuple[list[float], list[float]]:
    """Realtime factors at rest (``sim_seconds`` per run) and just after waking every block (1 s), per run."""
    import pybullet as p  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module

    from .factory import create  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module

    rest: list[float] = []
    awake: list[float] = []
    for run in track(range(runs), f"physics ({PHYSICS_BLOCKS} blocks + robot)", runs):
        backend = create({"world": "bin", "seed": seed + run, "n_blocks": PHYSICS_BLOCKS, "renderer": "tiny"})
        try:
            start = time.perf_counter()
            backend.advance(sim_seconds)
            rest.append(sim_seconds / max(time.perf_counter() - start, 1e-9))
            for obj in backend.scene.objects:
                p.changeDynamics(obj.body_id, -1, activationState=p.ACTIVATION_STATE_WAKE_UP, physicsClientId=backend.client_id)
            start = time.perf_counter()
            backend.advance(1.0)
            awake.append(1.0 / max(time.perf_counter() - start, 1e-9))
        finally:
            backend.close()
    return rest, awake


def _scene_times(seed: int, seeds: int) -> list[float]:
    """Wall seconds of generating and settling the default bin scene, per seed, each in a fresh client."""
    import pybullet as p  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module

    from ..workspace import shipped_workspace  # noqa: PLC0415
    from .scenes import build_bin_world  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module

    workspace = shipped_workspace("bin")
    times: list[float] = []
    for k in track(range(seeds), "scene generation + settling", seeds):
        client = int(p.connect(p.DIRECT))
        try:
            start = time.perf_counter()
            build_bin_world(client, seed=seed + k, workspace=workspace)
            times.append(time.perf_counter() - start)
        finally:
            p.disconnect(physicsClientId=client)
    return times


class SimBench:
    """The benchmark object named by the ``clutterbt.benchmarks`` entry point ``sim``."""

    name = "sim"
    help = "simulation costs: EGL vs TinyRenderer frame time, physics real-time factor with 30 blocks, scene generation time"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--frames", type=int, default=30, help="frames rendered per renderer (default 30; at least 20 for the documented figure)")
        parser.add_argument("--seeds", type=int, default=5, help="bin scenes generated for scene_gen_s (default 5)")
        parser.add_argument("--physics-runs", type=int, default=3, help="fresh backends for the physics figure (default 3)")
        parser.add_argument("--sim-seconds", type=float, default=10.0, help="sim time stepped per physics run, s (default 10)")

    def run(self, args: argparse.Namespace) -> BenchResult:
        frames, seeds, runs = max(1, args.frames), max(1, args.seeds), max(1, args.physics_runs)
        sim_seconds = max(0.1, float(args.sim_seconds))
        render, capture, used = _render_times(args.seed, frames)
        rest, awake = _physics_factors(args.seed, runs, sim_seconds)
        gen = _scene_times(args.seed, seeds)
        figures: dict[str, Any] = {
            "render_ms": {name: round(ms, 3) for name, ms in render.items()},
            "capture_ms": {name: round(ms, 3) for name, ms in capture.items()},
            "renderer_used": used,
            "frames": frames,
            "physics_realtime_factor": round(median(rest), 2),
            "physics_realtime_factor_runs": [round(x, 2) for x in rest],
            "physics_awake_realtime_factor": round(median(awake), 2),
            "physics_blocks": PHYSICS_BLOCKS,
            "physics_sim_seconds": sim_seconds,
            "scene_gen_s": round(median(gen), 4),
            "scene_gen_s_max": round(max(gen), 4),
            "scene_gen_seeds": seeds,
        }
        table = Table(title="sim: rendering, physics, scene generation (medians)")
        for column in ("figure", "value", "target"):
            table.add_column(column, justify="right")
        table.add_row("render_ms.egl", f"{render['egl']:.1f} ms", TARGETS["render_ms.egl"])
        table.add_row("render_ms.tiny", f"{render['tiny']:.1f} ms", TARGETS["render_ms.tiny"])
        table.add_row("capture_ms.egl", f"{capture['egl']:.1f} ms", TARGETS["capture_ms.egl"])
        table.add_row("capture_ms.tiny", f"{capture['tiny']:.1f} ms", TARGETS["capture_ms.tiny"])
        table.add_section()
        table.add_row("physics_realtime_factor", f"{median(rest):.1f}x", TARGETS["physics_realtime_factor"])
        table.add_row("physics_awake_realtime_factor", f"{median(awake):.1f}x", TARGETS["physics_awake_realtime_factor"])
        table.add_section()
        table.add_row("scene_gen_s", f"{median(gen):.2f} s", TARGETS["scene_gen_s"])
        notes = [
            f"render: 512x424 colour + depth of the bin world from the head camera, {frames} frames per renderer, alternating; capture adds the depth noise model.",
            f"physics: {PHYSICS_BLOCKS} blocks + HIRO at home, {sim_seconds:g} s of sim time per run, {runs} run(s); awake: 1 s after waking every block.",
            f"scene_gen: build_bin_world (28 blocks) in a fresh client, {seeds} seed(s); slowest {max(gen):.2f} s.",
        ]
        if used["egl"] != "egl":
            notes.append("the EGL plugin did not load: render_ms.egl was measured with TinyRenderer.")
        return BenchResult(figures, table, notes)


BENCHMARK = SimBench()
"""The object the ``clutterbt.benchmarks`` entry point ``sim`` names."""
