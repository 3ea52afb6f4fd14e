"""Specification of the planning scene: validity checks against the robot, the workspace's table, bin and fixed boxes, perceived obstacles and a held box."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Iterator

import numpy as np
import pytest
from clutterbt.backends.robot_model import hiro_model, mico2_model
from clutterbt.backends.workspace import FixedBox, TableGeometry, shipped_workspace
from clutterbt.skills.core.planning.kinematics import arm_chain, solve_ik
from clutterbt.skills.core.planning.scene import PlanningScene, bin_boxes, fixed_box, height_map_boxes, table_box

HIRO = hiro_model()
RIGHT = arm_chain(HIRO, "right")
LEFT = arm_chain(HIRO, "left")
HOME_R = RIGHT.home_q(HIRO)
HOME_L = LEFT.home_q(HIRO)
BIN_WORLD = shipped_workspace("bin")
TABLE_WORLD = shipped_workspace("table")
BIN = BIN_WORLD.container
assert BIN is not None


@pytest.fixture(scope="module")
def scene() -> Iterator[PlanningScene]:
    """A HIRO bin scene, shared by the module; each test leaves it without obstacles or held box."""
    with PlanningScene.create(HIRO, BIN_WORLD) as s:
        yield s


@pytest.fixture(autouse=True)
def _clean(scene: PlanningScene) -> Iterator[None]:
    yield
    scene.clear_obstacles()
    scene.detach()
    scene.set_joint_positions(HIRO.home)


def nozzle_down_at(x: float, y: float, z: float) -> np.ndarray:
    """Right-arm joints putting the nozzle tip at (x, y, z), pointing straight down (as at home)."""
    target = RIGHT.fk(HOME_R)
    target[:3, 3] = (x, y, z)
    result = solve_ik(HIRO, "right", target, HOME_R, free_axis_rotation=True, chain=RIGHT)
    assert result.q is not None, result.reason
    return result.q


def block_cloud(centre: tuple[float, float], half: float, top_z: float, spacing: float = 0.004) -> np.ndarray:
    """The points a camera above sees of a block: its top face, (N, 3) world, m."""
    xs = np.arange(centre[0] - half, centre[0] + half + 1e-9, spacing)
    ys = np.arange(centre[1] - half, centre[1] + half + 1e-9, spacing)
    gx, gy = np.meshgrid(xs, ys)
    return np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, top_z)])


def test_home_pose_is_valid_for_both_arms(scene: PlanningScene) -> None:
    assert scene.is_valid("right", HOME_R)
    assert scene.is_valid("left", HOME_L)
    assert scene.collisions("right", HOME_R) == []


def test_table_world_home_is_valid_too() -> None:
    with PlanningScene.create(HIRO, TABLE_WORLD) as table_scene:
        assert table_scene.is_valid("right", HOME_R)
        assert table_scene.is_valid("left", HOME_L)


def test_mico2_home_is_valid_on_the_table_its_base_stands_on() -> None:
    mico = mico2_model()
    with PlanningScene.create(mico, TABLE_WORLD) as mico_scene:
        home = np.array([mico.home[j] for j in mico.arms["arm"].joints])
        assert mico_scene.collisions("arm", home) == []


def test_inside_the_empty_bowl_above_its_surface_is_free(scene: PlanningScene) -> None:
    # 3 cm above the lowest point, and 3 cm above the surface half-way to the rim.
    assert scene.is_valid("right", nozzle_down_at(0.45, 0.0, BIN.bottom_z + 0.03))
    surface = float(BIN.inner_surface_z(np.array([[0.45, -0.10]]))[0])
    assert scene.is_valid("right", nozzle_down_at(0.45, -0.10, surface + 0.03))


def test_nozzle_pushed_into_the_bin_bottom_is_invalid_and_named(scene: PlanningScene) -> None:
    q = nozzle_down_at(0.45, 0.0, BIN.bottom_z - 0.01)
    assert not scene.is_valid("right", q)
    assert "suction_nozzle\u2013bin" in scene.collisions("right", q)


def test_the_margin_keeps_the_nozzle_off_the_rim(scene: PlanningScene) -> None:
    rim_x = BIN.center_xy[0] - BIN.rim_radius - BIN.wall / 2.0  # over the rim, on the robot's side
    assert not scene.is_valid("right", nozzle_down_at(rim_x, 0.0, BIN.rim_z + 0.002))  # 2 mm above: inside the 5 mm margin
    assert scene.is_valid("right", nozzle_down_at(rim_x, 0.0, BIN.rim_z + 0.02))


def test_the_scene_holds_the_workspace_it_was_built_from(scene: PlanningScene) -> None:
    assert scene.workspace is BIN_WORLD


def test_a_workspace_without_a_container_has_no_bin_to_hit(scene: PlanningScene) -> None:
    rim_x = BIN.center_xy[0] - BIN.rim_radius - BIN.wall / 2.0
    q = nozzle_down_at(rim_x, 0.0, BIN.rim_z + 0.002)  # on the rim, inside the margin
    assert "suction_nozzle\u2013bin" in scene.collisions("right", q)
    with PlanningScene.create(HIRO, TABLE_WORLD) as open_table:
        assert open_table.collisions("right", q) == []
        assert open_table.is_valid("right", nozzle_down_at(0.45, 0.0, BIN.bottom_z + 0.01))  # where the bin's bottom would be


def test_a_fixed_obstacle_box_of_the_workspace_is_in_the_scene_and_named() -> None:
    pillar = FixedBox("pillar", (0.10, 0.10, 0.30), (0.45, -0.25, 0.15))
    touching = nozzle_down_at(0.45, -0.25, 0.29)  # 1 cm into the pillar's top
    above = nozzle_down_at(0.45, -0.25, 0.34)  # 4 cm above it
    with PlanningScene.create(HIRO, dataclasses.replace(TABLE_WORLD, obstacles=(pillar,))) as cell:
        assert not cell.is_valid("right", touching)
        assert "suction_nozzle\u2013pillar" in cell.collisions("right", touching)
        assert cell.is_valid("right", above)
        cell.clear_obstacles()  # perceived obstacles come and go; the fixed ones stay
        assert not cell.is_valid("right", touching)
    with PlanningScene.create(HIRO, TABLE_WORLD) as open_table:
        assert open_table.is_valid("right", touching)


def test_static_boxes_follow_the_workspace_and_are_inflated_by_the_margin() -> None:
    raised = TableGeometry(center_xy=(0.5, 0.1), size_xy=(1.0, 0.8), thickness=0.05, top_z=0.7)
    box = table_box(raised, margin_m=0.005)
    assert box.position == pytest.approx((0.5, 0.1, 0.675))
    assert box.position[2] + box.half_extents[2] == pytest.approx(0.705)  # the top face, lifted by the margin
    assert box.half_extents[:2] == pytest.approx((0.505, 0.405))
    tilted = FixedBox("shelf", (0.2, 0.4, 0.02), (0.9, 0.0, 0.5), (0.0, 0.0, 0.7071067811865476, 0.7071067811865476))
    shelf = fixed_box(tilted, margin_m=0.01)
    assert shelf.half_extents == pytest.approx((0.11, 0.21, 0.02))
    assert (shelf.position, shelf.quaternion) == (tilted.position, tilted.quaternion)


def test_arm_pushed_into_the_table_is_invalid_and_named() -> None:
    with PlanningScene.create(HIRO, TABLE_WORLD) as table_scene:
        q = nozzle_down_at(0.30, -0.30, -0.02)
        assert not table_scene.is_valid("right", q)
        assert "suction_nozzle\u2013table" in table_scene.collisions("right", q)


def test_a_perceived_block_is_an_obstacle(scene: PlanningScene) -> None:
    cloud = block_cloud((0.45, 0.0), 0.02, 0.06)
    assert scene.set_obstacles(cloud) >= 1
    q = nozzle_down_at(0.45, 0.0, 0.05)  # 1 cm into the block's top
    assert not scene.is_valid("right", q)
    assert "suction_nozzle\u2013obstacles" in scene.collisions("right", q)
    assert scene.is_valid("right", nozzle_down_at(0.45, 0.0, 0.09))  # 3 cm above it


def test_obstacles_added_by_name_are_named_in_reports_and_removed_alone(scene: PlanningScene) -> None:
    q = nozzle_down_at(0.45, 0.0, 0.05)  # 1 cm into a block at (0.45, 0)
    assert scene.add_obstacles(block_cloud((0.45, 0.0), 0.02, 0.06), name="object 1") >= 1
    assert scene.add_obstacles(block_cloud((0.45, 0.15), 0.02, 0.06), name="object 2") >= 1
    assert scene.obstacle_names == ("object 1", "object 2")
    assert "suction_nozzle\u2013object 1" in scene.collisions("right", q)
    scene.remove_obstacles("object 1")
    assert scene.obstacle_names == ("object 2",)
    assert scene.is_valid("right", q)
    scene.set_obstacles(block_cloud((0.45, 0.0), 0.02, 0.06))  # replaces every group
    assert scene.obstacle_names == ("obstacles",)
    for taken in ("table", "bin", "attached", "hiro", ""):
        with pytest.raises(ValueError, match="obstacles cannot be named"):
            scene.add_obstacles(block_cloud((0.45, 0.0), 0.02, 0.06), name=taken)


def test_excluded_points_free_their_cells(scene: PlanningScene) -> None:
    cloud = block_cloud((0.45, 0.0), 0.02, 0.06)
    q_touch = nozzle_down_at(0.45, 0.0, 0.058)  # the nozzle touching the top face (2 mm in)
    scene.set_obstacles(cloud)
    assert not scene.is_valid("right", q_touch)
    scene.set_obstacles(cloud, exclude=cloud)
    assert scene.is_valid("right", q_touch)
    assert scene.obstacle_bodies == ()


def test_exclusion_frees_only_the_cells_it_touches() -> None:
    cloud = block_cloud((0.455, 0.005), 0.02, 0.06)
    all_boxes = height_map_boxes(cloud, cell_m=0.01)
    some = height_map_boxes(cloud, cell_m=0.01, exclude=cloud[:1])
    area = sum(4 * b.half_extents[0] * b.half_extents[1] for b in all_boxes)
    area_left = sum(4 * b.half_extents[0] * b.half_extents[1] for b in some)
    assert area == pytest.approx(0.04 * 0.04 + 0.0001, abs=1e-3)  # the 4 cm block plus rounding to whole cells
    assert area - area_left == pytest.approx(0.0001, abs=1e-9)  # one 1 cm cell


def test_height_map_merges_equal_columns_into_few_boxes() -> None:
    boxes = height_map_boxes(block_cloud((0.455, 0.005), 0.02, 0.06), cell_m=0.01, margin_m=0.005)
    assert len(boxes) == 1
    (box,) = boxes
    assert box.position[2] - box.half_extents[2] == pytest.approx(-0.005)  # from the table, inflated by the margin
    assert box.position[2] + box.half_extents[2] == pytest.approx(0.065)  # top 6 cm rounded up to the cell, + margin
    assert height_map_boxes(np.zeros((0, 3))) == []


def test_bin_approximation_keeps_the_bowl_free_above_its_surface() -> None:
    # Sample points 12 mm above the inner surface (the margin 5 mm + the chord's poke ~1.5 mm + slack):
    # none may fall inside a box.
    boxes = bin_boxes(BIN, margin_m=0.005)
    rng = np.random.default_rng(0)
    r = BIN.rim_radius * 0.95 * np.sqrt(rng.uniform(size=500))
    phi = rng.uniform(0, 2 * np.pi, size=500)
    xy = np.column_stack([BIN.center_xy[0] + r * np.cos(phi), BIN.center_xy[1] + r * np.sin(phi)])
    pts = np.column_stack([xy, BIN.inner_surface_z(xy) + 0.012])
    from clutterbt.backends.frames import quaternion_to_matrix

    for box in boxes:
        local = (pts - np.asarray(box.position)) @ quaternion_to_matrix(box.quaternion)
        assert not np.any(np.all(np.abs(local) <= np.asarray(box.half_extents), axis=1))


def test_bin_approximation_covers_the_real_wall_and_rim() -> None:
    # Conservative: points 1 mm behind the inner surface (inside the real wall) and on the rim's top are inside a box.
    from clutterbt.backends.frames import quaternion_to_matrix

    boxes = bin_boxes(BIN, margin_m=0.005)
    rng = np.random.default_rng(1)
    r = BIN.rim_radius * np.sqrt(rng.uniform(0.0, 1.0, size=400))
    phi = rng.uniform(0, 2 * np.pi, size=400)
    xy = np.column_stack([BIN.center_xy[0] + r * np.cos(phi), BIN.center_xy[1] + r * np.sin(phi)])
    behind = np.column_stack([xy, BIN.inner_surface_z(xy) - 0.001])
    rim_r = BIN.rim_radius + BIN.wall * rng.uniform(0.1, 0.9, size=100)
    rim_phi = rng.uniform(0, 2 * np.pi, size=100)
    rim = np.column_stack([BIN.center_xy[0] + rim_r * np.cos(rim_phi), BIN.center_xy[1] + rim_r * np.sin(rim_phi), np.full(100, BIN.rim_z)])
    pts = np.concatenate([behind[behind[:, 2] > 0.0], rim])  # below z = 0 the (inflated) table covers the bottom
    covered = np.zeros(len(pts), dtype=bool)
    for box in boxes:
        local = (pts - np.asarray(box.position)) @ quaternion_to_matrix(box.quaternion)
        covered |= np.all(np.abs(local) <= np.asarray(box.half_extents), axis=1)
    assert covered.all()


def test_self_collision_of_a_folded_elbow_is_detected(scene: PlanningScene) -> None:
    folded = HOME_R.copy()
    folded[2] = -2.76  # the elbow bent fully: the forearm folds onto the upper arm
    assert not scene.is_valid("right", folded)
    assert "RARM_JOINT1_Link\u2013RARM_JOINT3_Link" in scene.collisions("right", folded)


def test_arm_swung_into_the_chest_is_invalid(scene: PlanningScene) -> None:
    swung = HOME_R.copy()
    swung[0] = 1.54
    assert "CHEST_JOINT0_Link\u2013RARM_JOINT1_Link" in scene.collisions("right", swung)


def test_out_of_limits_is_invalid_and_named(scene: PlanningScene) -> None:
    q = HOME_R.copy()
    q[1] = RIGHT.lower[1] - 0.1
    assert not scene.is_valid("right", q)
    assert scene.collisions("right", q)[0].startswith("RARM_JOINT1 out of limits")


def test_the_other_arm_s_position_is_taken_into_account(scene: PlanningScene) -> None:
    q_left_in_bin = solve_ik(HIRO, "left", _at(LEFT.fk(HOME_L), 0.45, 0.0, 0.15), HOME_L, free_axis_rotation=True, chain=LEFT).q
    assert q_left_in_bin is not None
    q_right = nozzle_down_at(0.45, 0.0, 0.15)  # the same point for the right nozzle
    assert scene.is_valid("right", q_right)
    scene.set_joint_positions(dict(zip(HIRO.arms["left"].joints, q_left_in_bin, strict=True)))
    assert not scene.is_valid("right", q_right)


def _at(pose: np.ndarray, x: float, y: float, z: float) -> np.ndarray:
    out = pose.copy()
    out[:3, 3] = (x, y, z)
    return out


def test_attached_box_moves_with_the_tool_and_collides(scene: PlanningScene) -> None:
    q = nozzle_down_at(0.45, 0.0, 0.08)
    assert scene.is_valid("right", q)
    # A 4 cm cube hanging below the nozzle tip (+z of suction_tip points out of the nozzle): its bottom 6 cm lower.
    tool_t_object = np.eye(4)
    tool_t_object[2, 3] = 0.02
    scene.attach("right", np.array([0.02, 0.02, 0.02]), tool_t_object)
    assert scene.is_valid("right", q)  # touching the nozzle is allowed; 4 cm above the bottom is free
    q_low = nozzle_down_at(0.45, 0.0, 0.045)
    assert scene.is_valid("right", nozzle_down_at(0.45, 0.0, 0.07))
    assert not scene.is_valid("right", q_low)  # the box's bottom goes 0.5 cm below the bin's floor
    assert "attached\u2013bin" in scene.collisions("right", q_low)
    scene.detach()
    assert scene.is_valid("right", q_low)


def test_check_path_returns_the_first_bad_segment(scene: PlanningScene) -> None:
    scene.set_obstacles(block_cloud((0.45, 0.0), 0.02, 0.06))
    above = nozzle_down_at(0.45, -0.10, 0.12)
    over_block = nozzle_down_at(0.45, 0.0, 0.12)
    into_block = nozzle_down_at(0.45, 0.0, 0.04)
    path = np.stack([HOME_R, above, over_block, into_block, over_block])
    assert scene.check_path("right", path) == 2
    assert scene.check_path("right", path[:3]) is None
    assert scene.check_path("right", path[3:4]) == 0


def test_check_path_catches_a_collision_between_valid_waypoints(scene: PlanningScene) -> None:
    # A thin wall across the bin between two valid waypoints: only the interpolated states find it.
    xs, zs = np.meshgrid(np.linspace(0.42, 0.48, 16), [0.12])
    wall = np.column_stack([xs.ravel(), np.zeros(xs.size), zs.ravel()])
    scene.set_obstacles(wall)
    a = nozzle_down_at(0.45, -0.06, 0.08)
    b = nozzle_down_at(0.45, 0.06, 0.08)
    assert scene.is_valid("right", a)
    assert scene.is_valid("right", b)
    assert scene.check_path("right", np.stack([a, b])) == 0
    assert scene.check_path("right", np.stack([a, nozzle_down_at(0.45, -0.03, 0.08)])) is None


def test_detaching_leaves_no_disabled_pairs_behind(scene: PlanningScene) -> None:
    scene.attach("right", np.array([0.02, 0.02, 0.02]), np.eye(4))
    scene.detach()
    scene.set_obstacles(block_cloud((0.45, 0.0), 0.02, 0.06))  # its bodies may reuse the held box's memory
    assert "suction_nozzle\u2013obstacles" in scene.collisions("right", nozzle_down_at(0.45, 0.0, 0.04))


def test_a_check_is_fast_in_a_cluttered_bin(scene: PlanningScene) -> None:
    rng = np.random.default_rng(0)
    # A pile of 30 blocks' top faces: ~1000 occupied cells.
    cloud = np.concatenate(
        [block_cloud((0.45 + rng.uniform(-0.12, 0.12), rng.uniform(-0.12, 0.12)), 0.02, 0.02 + rng.uniform(0.0, 0.06)) for _ in range(30)]
    )
    scene.set_obstacles(cloud)
    path = np.linspace(HOME_R, nozzle_down_at(0.45, 0.0, 0.15), 200)
    start = time.perf_counter()
    for q in path:
        scene.is_valid("right", q)
    per_check = (time.perf_counter() - start) / len(path)
    assert per_check < 5e-4  # ~20 us on an idle machine; generous for loaded CI


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(ValueError, match="expected a Workspace"):
        PlanningScene.create(HIRO, "bin")  # type: ignore[arg-type]  # a world's name is no description
    clash = dataclasses.replace(TABLE_WORLD, obstacles=(FixedBox("table", (0.1, 0.1, 0.1), (0.6, 0.3, 0.05)),))
    with pytest.raises(ValueError, match=r"fixed obstacle\(s\) \['table'\] named like the robot or another static body"):
        PlanningScene.create(HIRO, clash)


def test_wrong_joint_count_is_refused(scene: PlanningScene) -> None:
    with pytest.raises(ValueError, match="has 6 joints"):
        scene.is_valid("right", np.zeros(5))
    with pytest.raises(KeyError):
        scene.set_joint_positions({"NOPE": 0.0})


PROCESS_WIDE = ("contactBreakingThreshold",)
"""Engine parameters pybullet keeps in Bullet globals, shared by every client of the process."""


def test_a_planning_scene_sets_no_process_wide_engine_parameter(monkeypatch: pytest.MonkeyPatch) -> None:
    """Setting one would change the simulation running beside it in the same process (it did: episodes depended on test order)."""
    import pybullet as p

    calls: list[dict[str, object]] = []
    original = p.setPhysicsEngineParameter

    def spy(**kwargs: object) -> None:
        calls.append(kwargs)
        original(**kwargs)

    monkeypatch.setattr(p, "setPhysicsEngineParameter", spy)
    with PlanningScene.create(HIRO, BIN_WORLD):
        pass
    assert not [c for c in calls if any(k in c for k in PROCESS_WIDE)]
