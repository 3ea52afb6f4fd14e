"""The fake controller's parts: postures played through exactly, the suction's pressure lag, fingers that stall and slip, faults as text."""

from __future__ import annotations

import math

import numpy as np
import pytest
from clutterbt.backends.driver.clock import StepClock
from clutterbt.backends.driver.fake import (
    ATMOSPHERIC_KPA,
    OPEN_NOZZLE_KPA,
    PRESSURE_TIME_CONSTANT,
    SEALED_KPA,
    FakeFault,
    FakeJointGroup,
    FingerModel,
    SuctionModel,
    parse_faults,
    postures_trajectory,
)
from clutterbt.backends.driver.transport import TransportError
from clutterbt.backends.robot_model import JointLimits

LIMITS = {"a": JointLimits("a", -2.0, 2.0, 0.5, 1.0, 5.0)}


def test_postures_are_played_through_exactly_at_their_times() -> None:
    clock = StepClock(0.01)
    group = FakeJointGroup("g", ("a",), LIMITS, clock, np.array([0.1]))
    postures = np.linspace(0.1, 0.3, 51)[1:, None]  # 0.2 rad in 0.5 s: 0.4 rad/s, within 0.5
    group.play(postures_trajectory(("a",), group.positions, postures, np.full(50, 0.01)))
    for k in range(1, 51):
        clock.tick()
        group.update()
        assert group.positions[0] == pytest.approx(postures[k - 1, 0], abs=1e-12)
        if k == 25:
            assert group.velocities[0] == pytest.approx(0.4, rel=1e-9)  # the step's velocity
    assert group.velocities[0] == 0.0  # at the end: held
    assert not group.busy


def test_the_fake_group_refuses_what_its_limits_forbid() -> None:
    group = FakeJointGroup("g", ("a",), LIMITS, StepClock(0.01), np.array([0.0]))
    with pytest.raises(TransportError, match=r"g: the controller refused the motion: joint a: .*velocity 1\.0000 rad/s"):
        group.play(postures_trajectory(("a",), group.positions, np.array([[0.01], [0.02]]), np.array([0.01, 0.01])))


def test_the_suction_pressure_follows_its_lag_to_sealed_or_open() -> None:
    sealing = SuctionModel(seals=True, now=0.0)
    assert sealing.pressure(0.0) == ATMOSPHERIC_KPA
    sealing.set_vacuum(True, 1.0)
    expected = SEALED_KPA + (ATMOSPHERIC_KPA - SEALED_KPA) * math.exp(-0.15 / PRESSURE_TIME_CONSTANT)
    assert sealing.pressure(1.15) == pytest.approx(expected)
    assert sealing.pressure(3.0) == pytest.approx(SEALED_KPA, abs=1e-3)
    sealing.lose_seal(3.0)
    assert sealing.pressure(6.0) == pytest.approx(OPEN_NOZZLE_KPA, abs=1e-3)
    never = SuctionModel(seals=False)
    never.set_vacuum(True, 0.0)
    assert never.pressure(2.0) == pytest.approx(OPEN_NOZZLE_KPA, abs=1e-3)
    never.set_vacuum(False, 2.0)
    assert never.pressure(5.0) == pytest.approx(ATMOSPHERIC_KPA, abs=1e-3)


def test_fingers_stall_on_the_object_let_go_when_opened_and_close_on_after_a_slip() -> None:
    fingers = FingerModel(max_opening=0.085, speed=0.08, object_width=0.05, opening=0.085)
    fingers.command(0.0)
    for _ in range(20):
        fingers.advance(0.05)
    assert fingers.opening == pytest.approx(0.05)
    assert fingers.stalled
    assert not fingers.moving
    fingers.slip()
    fingers.advance(0.05)
    assert fingers.opening == pytest.approx(0.046)
    for _ in range(20):
        fingers.advance(0.05)
    assert fingers.opening == 0.0
    assert not fingers.stalled
    fingers.command(0.085)
    fingers.advance(2.0)
    assert fingers.opening == pytest.approx(0.085)
    empty = FingerModel(0.085, 0.08, object_width=0.0, opening=0.085)
    empty.command(0.0)
    empty.advance(2.0)
    assert empty.opening == 0.0
    assert not empty.stalled


def test_faults_are_read_from_text_and_checked() -> None:
    assert parse_faults("blocked:right@3.5, lost_seal@10,estop") == (
        FakeFault("blocked", "right", 3.5),
        FakeFault("lost_seal", "", 10.0),
        FakeFault("estop", "", 0.0),
    )
    assert parse_faults("") == ()
    with pytest.raises(ValueError, match="unknown fault kind 'jam'"):
        parse_faults("jam@2")
    with pytest.raises(ValueError, match="names the arm it blocks"):
        parse_faults("blocked@2")
    with pytest.raises(ValueError, match="the time after @ must be seconds"):
        parse_faults("estop@soon")
