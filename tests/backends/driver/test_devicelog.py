"""The device log: command, result and fault events with device and what; faults kept until taken."""

from __future__ import annotations

from clutterbt.backends.driver.clock import StepClock
from clutterbt.backends.driver.devicelog import DeviceLog
from clutterbt.backends.types import Fault


class Events:
    """An event sink that keeps every event (kind and fields)."""

    def __init__(self) -> None:
        self.events: list[tuple[str, dict[str, object]]] = []

    def emit(self, event: str, **fields: object) -> None:
        self.events.append((event, fields))


def test_commands_results_and_faults_are_events_with_device_and_what() -> None:
    log = DeviceLog(lambda: 1.5)
    sink = Events()
    log.attach(sink)
    log.command("right", "execute", duration=2.0)
    log.fault("right", "velocity_limit", "joint a: too fast")
    log.result("right", "execute", "failed", "joint a: too fast")
    assert sink.events == [
        ("command", {"device": "right", "what": "execute", "duration": 2.0}),
        ("fault", {"device": "right", "what": "velocity_limit", "reason": "joint a: too fast"}),
        ("result", {"device": "right", "what": "execute", "status": "failed", "reason": "joint a: too fast"}),
    ]


def test_faults_are_stamped_with_the_clock_and_kept_until_taken() -> None:
    clock = StepClock(0.5)
    log = DeviceLog(clock.now)
    clock.skip(3)
    fault = log.fault("suction", "lost_seal", "lost seal")
    assert fault == Fault(code="lost_seal", message="lost seal", stamp=1.5, device="suction")
    assert log.take_faults() == [fault]
    assert log.take_faults() == []


def test_without_a_sink_nothing_is_reported_but_faults_are_kept() -> None:
    log = DeviceLog(lambda: 0.0)
    log.command("gripper", "close")
    log.result("gripper", "close", "succeeded")
    log.fault("gripper", "gripper_timeout", "too slow")
    sink = Events()
    log.attach(sink)
    log.attach(None)
    log.command("gripper", "open")
    assert sink.events == []
    assert [f.code for f in log.take_faults()] == ["gripper_timeout"]
