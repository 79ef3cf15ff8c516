"""Wall-clock pacing, with a fake clock (no timing in tests: the figures come from bench_realtime)."""

from __future__ import annotations

import pytest

from racelab.errors import ConfigError
from racelab.helm.pacing import Pacer, check_speed, format_stats


class FakeClock:
    def __init__(self):
        self.now = 100.0
        self.slept = []

    def __call__(self):
        return self.now

    def sleep(self, s):
        self.slept.append(s)
        self.now += s


def test_pacer_sleeps_to_the_due_time_and_records_lateness():
    c = FakeClock()
    p = Pacer(2.0, clock=c, sleep=c.sleep)
    assert p.wait(0.0) == 0.0                 # the first step anchors the origin
    c.now += 0.05                             # the step took 50 ms of a 100 ms share (0.2 s at 2x)
    assert p.wait(0.2) == 0.0 and c.slept[-1] == pytest.approx(0.05)
    c.now += 0.13                             # 30 ms over its share: late, no sleep
    assert p.wait(0.4) == pytest.approx(0.03)
    assert len(c.slept) == 1
    s = p.stats()
    assert s["steps"] == 3 and s["max_ms"] == pytest.approx(30.0) and s["late_over_20ms"] == pytest.approx(1 / 3)
    assert "3 steps" in format_stats(s)


def test_a_pause_is_not_counted():
    c = FakeClock()
    p = Pacer(1.0, clock=c, sleep=c.sleep)
    p.wait(0.0)
    p.pause()
    c.now += 30.0
    p.resume()
    assert p.wait(0.2) == 0.0 and c.slept[-1] == pytest.approx(0.2)


def test_speed_change_reanchors():
    c = FakeClock()
    p = Pacer(1.0, clock=c, sleep=c.sleep)
    p.wait(0.0)
    p.set_speed(10.0, 0.0)
    p.wait(1.0)
    assert c.slept[-1] == pytest.approx(0.1)


@pytest.mark.parametrize("bad", [0.0, -1.0, 101.0, float("nan"), "fast"])
def test_speed_range(bad):
    with pytest.raises(ConfigError, match=r"--speed.*0.1.*100"):
        check_speed(bad)


def test_the_wait_is_recorded_apart_from_the_lateness():
    c = FakeClock()
    p = Pacer(1.0, clock=c, sleep=c.sleep)
    p.wait(0.0)
    c.now += 0.05
    p.wait(0.2)
    assert p.slept == [0.0, pytest.approx(0.15)] and p.lateness == [0.0, 0.0]


def test_priority_is_granted_or_falls_back_and_is_restored():
    import os

    from racelab.helm.pacing import PRIORITIES, raise_priority, restore_priority

    nice0 = os.getpriority(os.PRIO_PROCESS, 0)
    for asked in PRIORITIES:
        granted = raise_priority(asked)
        try:
            assert granted in PRIORITIES and PRIORITIES.index(granted) <= PRIORITIES.index(asked)
            if granted == "high":
                assert os.getpriority(os.PRIO_PROCESS, 0) <= -10
            if granted == "realtime":
                assert os.sched_getscheduler(0) == os.SCHED_RR
        finally:
            restore_priority(granted)
        assert os.getpriority(os.PRIO_PROCESS, 0) == nice0 and os.sched_getscheduler(0) == os.SCHED_OTHER


def test_unknown_priority_names_the_option():
    from racelab.helm.pacing import raise_priority

    with pytest.raises(ConfigError, match=r"--priority.*normal, high, realtime"):
        raise_priority("urgent")


def test_machine_stalls_reports_the_wakeups_lateness():
    """The probe's figures exist and are consistent (their values are the machine's: never asserted)."""
    from racelab.errors import ConfigError
    from racelab.helm.pacing import machine_stalls
    s = machine_stalls(0.05, 0.005)
    assert set(s) == {"machine_probe_s", "machine_wakeups", "machine_late_p99_ms", "machine_late_max_ms",
                      "machine_late_over_20ms_per_min"}
    assert 1 <= s["machine_wakeups"] <= 11 and s["machine_late_max_ms"] >= s["machine_late_p99_ms"] >= 0.0
    for kw in ({"duration": 0.0}, {"duration": float("nan")}, {"period": 2.0}):
        with pytest.raises(ConfigError) as e:
            machine_stalls(**{"duration": 0.05, **kw})
        assert e.value.field == next(iter(kw))
