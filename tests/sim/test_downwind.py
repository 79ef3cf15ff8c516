"""The navigator's downwind strategy in a race: a windward-leeward course sailed at the VPP run angle,
gybing on downwind laylines and headers; the fleet engine and the compiled loop sail it bit for bit.

Course: ``windward_leeward_course`` 1 NM, 2 laps (W rounded twice, L once, downwind finish), the
paper's Test case #1 wind (TWS 5 +/- 0.5 m/s, TWD +/- 15 deg, T = 320 s) and its boat A (IACC,
awa_ref 22 deg, 5 deg headers). At 5 m/s the IACC polar's run angle is ~147 deg, so L (dead downwind
of W) lies deeper than it and the runs are sailed by the downwind strategy.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from racelab.course import windward_leeward_course
from racelab.crew.navigator import Navigator, NavigatorParams
from racelab.physics import fast as F
from racelab.sim.fleet import run_fleet
from racelab.sim.race import run_race
from racelab.sim.scenario import load_scenario

NM = 1852.0


def _scenario(n_boats=1):
    sc = load_scenario("test_case_1")
    return dataclasses.replace(sc, course=windward_leeward_course(NM, laps=2), boats=sc.boats[:n_boats],
                               t_max=3000.0, name="wl-downwind")


@pytest.fixture(scope="module")
def races():
    sc = _scenario()
    off = Navigator(NavigatorParams(header_threshold=sc.boats[0].crew.header_threshold, downwind=False))
    return sc, run_race(sc), run_race(sc, navigators={sc.boats[0].name: off})


def _nav(result, kind):
    return [e for e in result.events if e[2] == "navigator" and e[3] == kind]


def _leg_times(result):
    marks = [e[0] for e in result.events if e[3] == "mark"]
    return np.diff([0.0, *marks, result.boats[0]["elapsed_s"]])


def test_windward_leeward_race_finishes_with_gybes_and_faster_than_straight_runs(races):
    sc, on, off = races
    assert on.boats[0]["status"] == "finished" and off.boats[0]["status"] == "finished"
    gybes = _nav(on, "gybe")
    assert len(_nav(on, "run")) >= 2 and len(gybes) >= 4            # both runs are sailed as runs
    assert sum(b["gybes"] for b in on.boats) == len(gybes) and "gybes" in on.summary()
    assert {e[5]["rule"] for e in gybes} <= {1.0, 2.0, 3.0}
    assert any(e[4].startswith("gybe: downwind") and "layline of L" in e[4] for e in gybes)
    assert any(e[4].startswith("gybe: header") for e in gybes)
    assert not _nav(off, "run") and not _nav(off, "gybe")
    # the runs (legs 2 and 4) are faster; the race too (measured: 2224.4 s against 2314.8 s)
    t_on, t_off = _leg_times(on), _leg_times(off)
    assert t_on[1] < t_off[1] and t_on[3] < t_off[3]
    assert on.boats[0]["elapsed_s"] < off.boats[0]["elapsed_s"] - 30.0
    # every run ends in direct mode (rule 6) before the rounding, as without the strategy
    marks = [e[0] for e in on.events if e[3] == "mark"]
    t_l = marks[1]                                                   # the rounding of L
    last = [e for e in on.events if e[2] == "navigator" and e[3] in ("run", "gybe", "direct") and e[0] < t_l][-1]
    assert last[3] == "direct"


def test_fleet_engine_sails_the_downwind_strategy_bit_for_bit(races):
    sc, ref, _ = races
    flt = run_fleet(sc, interactions=None)
    np.testing.assert_array_equal(ref.log.states, flt.log.states)
    assert [e[:4] for e in ref.events] == [e[:4] for e in flt.events]
    for a, b in zip(ref.events, flt.events):
        if a[2] == "navigator":
            assert a[5].keys() == b[5].keys(), a
            np.testing.assert_array_equal(np.array(list(a[5].values()), float),
                                          np.array(list(b[5].values()), float))
            if a[3] in ("run", "gybe", "gybe_end", "suppressed", "hold", "direct"):
                assert a[4] == b[4]                                  # the same detail text


@pytest.mark.skipif(not F.COMPILED, reason="the compiled loop needs numba")
def test_compiled_loop_sails_the_downwind_strategy_like_the_python_loop():
    from tests.sim.test_fleet_loop import assert_same_race

    sc = _scenario(3)
    a = run_fleet(sc, compiled=False)
    b = run_fleet(sc, compiled=True)
    assert_same_race(a, b)
    assert _nav(b, "gybe") and all(s == "finished" for s in b.log.status)
