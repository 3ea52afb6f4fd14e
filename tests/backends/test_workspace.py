"""Specification of the workspace description: the shipped files, their validation, and the geometry they describe."""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from clutterbt.backends.workspace import (
    SHIPPED,
    WORKSPACES_DIR,
    BinGeometry,
    CameraMount,
    FixedBox,
    TableGeometry,
    Workspace,
    WorkspaceError,
    load_workspace,
    parse_workspace,
    shipped_workspace,
)

REPO = Path(__file__).resolve().parents[2]

BIN_WORLD = shipped_workspace("bin")
TABLE_WORLD = shipped_workspace("table")
BIN = BIN_WORLD.container
assert BIN is not None

GOOD = """\
table: {center_xy: [0.45, 0.0], size_xy: [0.9, 1.2], thickness: 0.04, top_z: 0.0}
container: {center_xy: [0.45, 0.0], bottom_z: 0.005, radius: 0.25, depth: 0.10, wall: 0.005}
obstacles:
  - {name: pillar, size: [0.1, 0.1, 0.8], position: [0.8, 0.5, 0.4]}
cameras:
  - {name: head, link: head_camera_optical}
  - name: overhead
    T_world_camera: [[0.0, -1.0, 0.0, 0.45], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 1.10], [0.0, 0.0, 0.0, 1.0]]
"""


# -- the shipped worlds ---------------------------------------------------------------------------


def test_the_shipped_workspaces_are_package_data_and_parse() -> None:
    package_data = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["clutterbt.backends"]
    assert "workspaces/*.yaml" in package_data
    assert sorted(path.stem for path in WORKSPACES_DIR.glob("*.yaml")) == sorted(SHIPPED)
    for name in SHIPPED:
        assert isinstance(shipped_workspace(name), Workspace)


def test_the_bin_world_has_paper_as_bowl_on_the_table_and_a_head_camera_on_the_robot() -> None:
    assert BinGeometry(center_xy=(0.45, 0.0), bottom_z=0.005, radius=0.25, depth=0.10, wall=0.005) == BIN
    assert BIN.rim_radius == pytest.approx(0.20)
    assert BIN_WORLD.table == TableGeometry(center_xy=(0.45, 0.0), size_xy=(0.9, 1.2), thickness=0.04, top_z=0.0)
    assert BIN_WORLD.obstacles == ()
    head = BIN_WORLD.camera("head")
    assert (head.fixed, head.link) == (False, "head_camera_optical")


def test_the_table_world_has_no_container_and_a_fixed_overhead_camera() -> None:
    assert TABLE_WORLD.container is None
    overhead = TABLE_WORLD.camera("overhead")
    assert overhead.fixed
    pose = overhead.pose()
    assert pose[:3, 3].tolist() == [0.45, 0.0, 1.10], "1.10 m above the table's centre"
    assert pose[:3, 2].tolist() == [0.0, 0.0, -1.0], "looking straight down"
    assert pose[:3, 0].tolist() == [0.0, -1.0, 0.0], "image right along world -y: the robot at the bottom of the image"


def test_a_camera_mount_hands_out_copies_of_its_pose() -> None:
    overhead = TABLE_WORLD.camera("overhead")
    pose = overhead.pose()
    pose[0, 3] = 9.0
    assert overhead.pose()[0, 3] == 0.45
    with pytest.raises(ValueError, match="carried by link 'head_camera_optical'"):
        BIN_WORLD.camera("head").pose()
    with pytest.raises(KeyError, match=r"no camera 'overhead' \(cameras: head\)"):
        BIN_WORLD.camera("overhead")


def test_a_workspace_is_immutable() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        BIN_WORLD.container = None  # type: ignore[misc]


# -- the container's geometry -----------------------------------------------------------------------


def test_the_bin_is_a_part_sphere_whose_rim_and_bottom_agree() -> None:
    assert BIN.rim_radius == pytest.approx(math.sqrt(BIN.radius**2 - (BIN.radius - BIN.depth) ** 2))
    assert BIN.outer_rim_radius == pytest.approx(math.sqrt((BIN.radius + BIN.wall) ** 2 - (BIN.radius - BIN.depth) ** 2))
    centre = np.array([BIN.center_xy])
    assert BIN.inner_surface_z(centre)[0] == pytest.approx(BIN.bottom_z)
    rim = np.array([[BIN.center_xy[0] + BIN.rim_radius, BIN.center_xy[1]]])
    assert BIN.inner_surface_z(rim)[0] == pytest.approx(BIN.rim_z)
    assert np.isnan(BIN.inner_surface_z(rim + np.array([0.01, 0.0]))[0])
    inside = np.array([[BIN.center_xy[0], BIN.center_xy[1], BIN.bottom_z + 0.02]])
    assert BIN.contains(inside)[0]
    assert not BIN.contains(inside + np.array([0.0, 0.0, 0.2]))[0]


def test_the_bin_stands_on_the_table() -> None:
    table = BIN_WORLD.table
    assert BIN.bottom_z - BIN.wall == pytest.approx(table.top_z)
    assert table.on_top(np.array([BIN.center_xy]), margin=BIN.outer_rim_radius)[0]
    assert table.center_z == pytest.approx(table.top_z - table.thickness / 2.0)


# -- files and their errors ---------------------------------------------------------------------------


def test_a_full_description_parses_with_every_section(tmp_path: Path) -> None:
    path = tmp_path / "cell.yaml"
    path.write_text(GOOD)
    workspace = load_workspace(path)
    assert workspace.obstacles == (FixedBox("pillar", (0.1, 0.1, 0.8), (0.8, 0.5, 0.4)),)
    assert [m.name for m in workspace.cameras] == ["head", "overhead"]
    assert np.array_equal(workspace.camera("overhead").pose(), TABLE_WORLD.camera("overhead").pose())
    assert workspace.container == BIN


def test_only_the_table_is_required() -> None:
    workspace = parse_workspace({"table": {"center_xy": [0, 0], "size_xy": [1, 1], "thickness": 0.02, "top_z": 0.7}})
    assert (workspace.container, workspace.obstacles, workspace.cameras) == (None, (), ())
    assert workspace.table.top_z == 0.7


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("radius: 0.25", "radius: -0.25", "container.radius: must be > 0, got -0.25"),
        ("depth: 0.10", "depth: 0.30", "container.depth: must be at most the radius"),
        ("wall: 0.005", "wall: thin", "container.wall: must be a number, got 'thin'"),
        ("bottom_z: 0.005", "bottom_z: -0.01", "container.bottom_z: the bowl's outside reaches down to z = -0.015"),
        ("container: {center_xy: [0.45, 0.0]", "container: {center_xy: [0.85, 0.0]", "container.center_xy: the bowl"),
        ("size_xy: [0.9, 1.2]", "size_xy: [0.9, 0.0]", "table.size_xy[1]: must be > 0, got 0.0"),
        ("size_xy: [0.9, 1.2]", "size_xy: [0.9]", "table.size_xy: must be a list of 2 numbers, got [0.9]"),
        (
            "table: {center_xy",
            "table: {centre_xy",
            "table.centre_xy: unknown field (expected center_xy, size_xy, thickness, top_z); did you mean 'center_xy'?",
        ),
        ("thickness: 0.04, ", "", "table.thickness: missing"),
        ("position: [0.8, 0.5, 0.4]}", "position: [0.8, 0.5, 0.4], quaternion: [0, 0, 1, 1]}", "obstacles[0].quaternion: must have unit length"),
        ("size: [0.1, 0.1, 0.8]", "size: [0.1, -0.1, 0.8]", "obstacles[0].size[1]: must be > 0"),
        ("{name: head, link: head_camera_optical}", "{name: head}", "cameras[0]: camera 'head': give exactly one of T_world_camera"),
        ("  - name: overhead", "  - name: head", "cameras[1].name: 'head' is used twice"),
        ("[0.0, 0.0, -1.0, 1.10]", "[0.0, 0.0, -2.0, 1.10]", "cameras[1].T_world_camera: its rotation (the upper-left 3x3) must be orthonormal"),
        ("[0.0, 0.0, 0.0, 1.0]]", "[0.0, 0.0, 1.0, 1.0]]", "cameras[1].T_world_camera: last row must be [0, 0, 0, 1]"),
        ("[0.0, 0.0, 0.0, 1.0]]", "]", "cameras[1].T_world_camera: must be 4 rows of 4 numbers"),
        ("obstacles:\n", "obstacle:\n", "obstacle: unknown field (expected table, container, obstacles, cameras); did you mean 'obstacles'?"),
    ],
)
def test_a_bad_field_is_a_clear_error_naming_the_file_and_the_field(tmp_path: Path, old: str, new: str, message: str) -> None:
    assert old in GOOD
    path = tmp_path / "cell.yaml"
    path.write_text(GOOD.replace(old, new, 1))
    with pytest.raises(WorkspaceError) as caught:
        load_workspace(path)
    assert str(caught.value).startswith(f"{path}: {message}"), str(caught.value)
    assert caught.value.source == str(path)
    assert "\n" not in str(caught.value)


def test_a_file_that_is_no_workspace_is_a_clear_error(tmp_path: Path) -> None:
    missing = tmp_path / "missing.yaml"
    with pytest.raises(WorkspaceError, match=f"^{missing}: cannot read the file"):
        load_workspace(missing)
    broken = tmp_path / "broken.yaml"
    broken.write_text("table: [1, 2\n")
    with pytest.raises(WorkspaceError, match=f"^{broken}: not valid YAML at line 2"):
        load_workspace(broken)
    listed = tmp_path / "list.yaml"
    listed.write_text("- table\n")
    with pytest.raises(WorkspaceError, match=f"^{listed}: must be a mapping of table, container, obstacles, cameras, got list"):
        load_workspace(listed)
    with pytest.raises(WorkspaceError, match=r"no shipped workspace 'kitchen' \(shipped: bin, table\)"):
        shipped_workspace("kitchen")


def test_the_dataclasses_validate_when_built_in_python_too() -> None:
    with pytest.raises(WorkspaceError, match=r"^radius: must be > 0, got 0.0$"):
        dataclasses.replace(BIN, radius=0.0)
    with pytest.raises(WorkspaceError, match=r"^thickness: must be a finite number, got nan$"):
        dataclasses.replace(BIN_WORLD.table, thickness=math.nan)
    with pytest.raises(WorkspaceError, match="give exactly one of T_world_camera"):
        CameraMount("both", T_world_camera=TABLE_WORLD.camera("overhead").T_world_camera, link="head_camera_optical")
    with pytest.raises(WorkspaceError, match=r"^obstacles\[1\].name: 'box' is used twice$"):
        Workspace(BIN_WORLD.table, obstacles=(FixedBox("box", (0.1, 0.1, 0.1), (0.0, 0.0, 0.05)),) * 2)
    with pytest.raises(WorkspaceError, match=r"^center_xy: must be 2 numbers"):
        TableGeometry(center_xy=[0.0, 0.0], size_xy=(1.0, 1.0), thickness=0.1, top_z=0.0)  # type: ignore[arg-type]


def test_the_cell_described_in_the_docs_parses(tmp_path: Path) -> None:
    text = (REPO / "docs" / "backends.md").read_text()
    (example,) = [block.split("```")[0] for block in text.split("```yaml\n")[1:] if block.startswith("# cell.yaml")]
    path = tmp_path / "cell.yaml"
    path.write_text(example)
    cell = load_workspace(path)
    assert cell.container is not None
    assert [box.name for box in cell.obstacles] == ["pillar"]
    assert cell.camera("side").fixed
    path.write_text(example.replace("depth: 0.09", "depth: 0.3"))
    with pytest.raises(WorkspaceError) as caught:
        load_workspace(path)
    assert f"{path}: container.depth: must be at most the radius (0.24: a bowl no deeper than a hemisphere), got 0.3" == str(caught.value)
