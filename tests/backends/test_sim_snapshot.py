"""``clutterbt sim snapshot`` (files, sizes, errors) and ``clutterbt bench sim`` in a smoke configuration."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pybullet")
cv2 = pytest.importorskip("cv2")

from clutterbt.backends.sim import snapshot  # noqa: E402
from clutterbt.executive.cli.main import main  # noqa: E402


def _png(path: Path) -> np.ndarray:
    assert path.is_file(), path
    assert path.stat().st_size > 0, path
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    assert image is not None, path
    return np.asarray(image)


def _check_files(out: Path, colour_size: tuple[int, int], depth_size: tuple[int, int]) -> dict[str, object]:
    colour, depth, seg = _png(out / "colour.png"), _png(out / "depth.png"), _png(out / "segmentation.png")
    assert colour.shape == (colour_size[1], colour_size[0], 3)
    assert depth.shape == (depth_size[1], depth_size[0] + snapshot.LEGEND_WIDTH, 3)
    assert seg.shape == (depth_size[1], depth_size[0], 3)
    for image in (colour, depth, seg):
        assert len(np.unique(image.reshape(-1, 3), axis=0)) > 5  # not blank
    scene = json.loads((out / "scene.json").read_text(encoding="utf-8"))
    assert isinstance(scene, dict)
    return scene


def test_snapshot_of_the_bin_world_writes_three_pngs_and_the_scene(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "bin"
    assert main(["sim", "snapshot", "--world", "bin", "--seed", "1", "-o", str(out), "--renderer", "tiny", "--n-blocks", "10"]) == 0
    printed = [line for line in capsys.readouterr().out.splitlines() if line.startswith(str(out))]
    assert printed == [str(out / name) for name in ("colour.png", "depth.png", "segmentation.png", "scene.json")]
    scene = _check_files(out, (512, 424), (512, 424))
    assert (scene["world"], scene["seed"], scene["renderer"]) == ("bin", 1, "tiny")
    assert scene["camera"]["name"] == "head"  # type: ignore[index]
    assert scene["camera"]["intrinsics"]["width"] == 512  # type: ignore[index]
    objects = scene["objects"]
    assert isinstance(objects, list)
    assert len(objects) == 10
    assert {"name", "model", "model_name", "colour", "position_m", "quaternion_xyzw", "segmentation_rgb"} <= set(objects[0])
    # Every object seen in the segmentation has its documented colour there.
    seg = _png(out / "segmentation.png")[:, :, ::-1]
    colours = {tuple(c) for c in np.unique(seg.reshape(-1, 3), axis=0).tolist()}
    assert sum(tuple(o["segmentation_rgb"]) in colours for o in objects) >= 5


def test_snapshot_of_the_table_world_has_the_unregistered_colour_image(tmp_path: Path) -> None:
    out = tmp_path / "table"
    assert main(["sim", "snapshot", "--world", "table", "--seed", "2", "-o", str(out), "--renderer", "tiny"]) == 0
    scene = _check_files(out, (960, 540), (512, 424))
    assert scene["camera"]["rgb_intrinsics"]["width"] == 960  # type: ignore[index]


def test_depth_colouring_blacks_out_invalid_pixels_and_labels_metres() -> None:
    depth = np.full((40, 30), np.nan, dtype=np.float32)
    depth[:, 10:] = np.linspace(0.5, 1.5, 20, dtype=np.float32)[None, :]
    image, lo, hi = snapshot.colour_depth(depth)
    assert image.shape == (40, 30 + snapshot.LEGEND_WIDTH, 3)
    assert (lo, hi) == pytest.approx((0.5, 1.5))
    assert not image[:, :10].any()
    assert image[:, 10:30].any(axis=-1).all()
    assert snapshot.body_colour(-1) == (0, 0, 0)
    assert len({snapshot.body_colour(i) for i in range(40)}) == 40


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--world", "moon"], "unknown world 'moon'"),
        (["--renderer", "vulkan"], "unknown renderer 'vulkan'"),
        (["--world", "table", "--n-blocks", "3"], "n_blocks applies to world bin only"),
    ],
)
def test_snapshot_errors_are_one_line_and_exit_2(argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "snapshot", "-o", str(tmp_path / "x"), *argv]) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1, err
    assert message in err[0], err


def test_snapshot_into_a_file_or_without_a_subcommand_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("x", encoding="utf-8")
    assert main(["sim", "snapshot", "-o", str(blocker)]) == 2
    assert main(["sim", "snapshot", "-o", str(blocker / "below")]) == 2
    assert main(["sim"]) == 2
    err = capsys.readouterr().err
    assert "cannot create the output directory" in err
    assert "needs a subcommand" in err


def test_the_sim_benchmark_runs_and_writes_the_documented_keys(tmp_path: Path) -> None:
    out = tmp_path / "bench.json"
    argv = ["bench", "sim", "--json", str(out), "--frames", "2", "--seeds", "1", "--physics-runs", "1", "--sim-seconds", "0.5"]
    assert main(argv) == 0
    figures = json.loads(out.read_text(encoding="utf-8"))
    assert figures["benchmark"] == "sim"
    assert set(figures["render_ms"]) == {"egl", "tiny"}
    assert set(figures["capture_ms"]) == {"egl", "tiny"}
    assert all(v > 0 for v in figures["render_ms"].values())
    for key in ("physics_realtime_factor", "physics_awake_realtime_factor", "scene_gen_s", "scene_gen_s_max"):
        assert figures[key] > 0, key
    assert (figures["physics_blocks"], figures["frames"], figures["scene_gen_seeds"]) == (30, 2, 1)
    assert set(figures["renderer_used"]) == {"egl", "tiny"}
    doc = (Path(__file__).resolve().parents[2] / "docs" / "benchmarks.md").read_text(encoding="utf-8")
    section = doc[doc.index("## clutterbt bench sim") :]
    for key in (
        "render_ms.egl",
        "render_ms.tiny",
        "capture_ms",
        "physics_realtime_factor",
        "physics_awake_realtime_factor",
        "scene_gen_s",
        "renderer_used",
    ):
        assert f"`{key}" in section, key


def test_record_writes_a_frame_folder_and_its_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from clutterbt.backends.recorded_frames import read_frame_folder

    out = tmp_path / "frames"
    argv = ["sim", "record", "--world", "table", "--seed", "2", "-o", str(out), "--frames", "2", "--interval", "0.2", "--renderer", "tiny"]
    assert main([*argv, "--sim-opt", "target=cup"]) == 0
    assert capsys.readouterr().out.splitlines() == [str(out), "2 frames, 7 files"]
    folder = read_frame_folder(out, camera="overhead", depth_size=(512, 424))
    assert [f.stamp for f in folder.frames] == pytest.approx([0.0, 0.2], abs=0.01)
    assert folder.source["options"]["target"] == "cup"
    assert set(folder.frames[0].joints) == {f"mico_joint_{i}" for i in range(1, 7)}
    assert main(["sim", "record", "-o", str(tmp_path / "y"), "--frames", "0"]) == 2
    assert main(["sim", "record", "-o", str(tmp_path / "z"), "--world", "bin", "--sim-opt", "target=cup"]) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 2, err
    assert "--frames must be at least 1, got 0" in err[0]
    assert "option target applies to world table only" in err[1]
