"""The vectorised fleet engine (racelab.sim.fleet) against the reference race loop (racelab.sim.race).

With interactions off, ``run_fleet`` must sail the builtin scenarios exactly as ``run_race`` does: the
compiled crews (racelab.crew.fleet) are the same rules in the same order of operations, so the tests
ask for the brief's tolerances (same tacks per boat, tack times within 3 control steps, finish times
within 0.5 %) *and* check the stronger property the port achieves: identical state arrays.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from racelab.errors import ConfigError
from racelab.sim.fleet import fleet_scenario, run_batch, run_fleet
from racelab.sim.interact import InteractionParams
from racelab.sim.race import RaceCrew, run_race
from racelab.sim.scenario import load_scenario


def _tack_times(result, i):
    return [e[0] for e in result.events if e[1] == i and e[3] == "tack_start"]


@pytest.fixture(scope="module", params=["table1", "test_case_1", "test_case_3"])
def pair(request):
    sc = load_scenario(request.param)
    return sc, run_race(sc), run_fleet(sc, interactions=None)


def test_fleet_reproduces_reference_tacks_and_finish(pair):
    sc, ref, flt = pair
    dt_ctl = sc.control_dt
    for i, b in enumerate(sc.boats):
        tr, tf = _tack_times(ref, i), _tack_times(flt, i)
        assert len(tf) == len(tr), b.name
        assert np.all(np.abs(np.array(tf) - np.array(tr)) <= 3 * dt_ctl + 1e-9), b.name
        er, ef = ref.boats[i]["elapsed_s"], flt.boats[i]["elapsed_s"]
        assert math.isfinite(er) and abs(ef - er) <= 0.005 * er, b.name
        assert flt.boats[i]["status"] == ref.boats[i]["status"]


def test_fleet_is_the_reference_bit_for_bit(pair):
    """Stronger than the tolerances above: the port reproduces every state and event."""
    _, ref, flt = pair
    assert ref.log.states.shape == flt.log.states.shape
    np.testing.assert_array_equal(ref.log.states, flt.log.states)
    for k in ref.log.controls:
        np.testing.assert_array_equal(ref.log.controls[k], flt.log.controls[k])
    assert [e[:4] for e in ref.events] == [(e[0], e[1], e[2], e[3]) for e in flt.events]
    for a, b in zip(ref.events, flt.events):       # same value names and numbers (NaN == NaN)
        assert a[5].keys() == b[5].keys(), a
        np.testing.assert_array_equal(np.array(list(a[5].values()), float), np.array(list(b[5].values()), float))


def test_batch_equals_fleet_one_by_one():
    scs = [load_scenario("table1"), dataclasses.replace(load_scenario("test_case_1"), t_max=400.0),
           dataclasses.replace(load_scenario("table1"), name="table1-s3", seed=3, t_max=200.0)]
    batch = run_batch(scs)
    for sc, rb in zip(scs, batch):
        rf = run_fleet(sc, interactions=None)
        np.testing.assert_array_equal(rb.log.states, rf.log.states)
        assert [e[:4] for e in rb.events] == [e[:4] for e in rf.events]
        assert [b["elapsed_s"] for b in rb.boats] == [b["elapsed_s"] for b in rf.boats] or all(
            math.isnan(x) and math.isnan(y) for x, y in zip([b["elapsed_s"] for b in rb.boats],
                                                          [b["elapsed_s"] for b in rf.boats]))


def test_batch_with_interactions_equals_fleet_one_by_one():
    """Interactions act only within a race: a batch of two fleets is each fleet alone."""
    ip = InteractionParams()
    scs = [fleet_scenario(4, spacing=60.0, t_max=120.0), fleet_scenario(3, spacing=80.0, t_max=100.0, seed=1)]
    batch = run_batch(scs, interactions=ip)
    for sc, rb in zip(scs, batch):
        rf = run_fleet(sc, interactions=ip)
        np.testing.assert_array_equal(rb.log.states, rf.log.states)
        assert [e[:4] for e in rb.events] == [e[:4] for e in rf.events]


def test_same_scenario_same_race():
    sc = fleet_scenario(5, spacing=60.0, t_max=150.0)
    a, b = run_fleet(sc), run_fleet(sc)
    np.testing.assert_array_equal(a.log.states, b.log.states)
    assert [e[:5] for e in a.events] == [e[:5] for e in b.events]


def test_external_python_crew_is_sailed_by_the_reference_protocol():
    """A boat named in ``external`` is stepped by its Python crew object (here the reference RaceCrew):
    the race is then still the reference race."""
    sc = dataclasses.replace(load_scenario("test_case_1"), t_max=300.0)
    ref = run_race(sc)
    b = sc.boats[1]
    crew = RaceCrew(b, sc.course, 1.0 if b.tack == "starboard" else -1.0)
    flt = run_fleet(sc, interactions=None, external={b.name: crew})
    np.testing.assert_array_equal(ref.log.states, flt.log.states)


def test_ctrl_c_returns_the_partial_race():
    sc = load_scenario("table1")

    def stop(t, step, x, c, new):
        if step == 50:
            raise KeyboardInterrupt

    r = run_fleet(sc, interactions=None, on_step=stop)
    assert r.log.aborted and "Ctrl-C" in r.log.aborted
    assert len(r.log.t) == 51 and np.isfinite(r.log.states).all()
    assert r.events[-1][3] == "aborted"


def test_on_step_can_stop_the_race():
    r = run_fleet(load_scenario("table1"), interactions=None, on_step=lambda t, k, x, c, new: k == 10)
    assert r.log.aborted == "stopped by the caller" and len(r.log.t) == 11


@pytest.mark.parametrize("call, field", [
    (lambda: run_batch([]), "scenarios"),
    (lambda: run_fleet(load_scenario("table1"), external={"nobody": object()}), "external"),
    (lambda: run_fleet(load_scenario("table1"), interactions="yes"), "interactions"),
    (lambda: run_batch([load_scenario("table1"), dataclasses.replace(load_scenario("table1"), dt=0.1,
                                                                     control_dt=0.1)]), "scenarios[1].dt_s"),
])
def test_bad_input_names_the_field(call, field):
    with pytest.raises(ConfigError) as e:
        call()
    assert e.value.field == field


def test_recording_accepts_a_fleet_race(tmp_path):
    from racelab.record import write_race

    r = run_fleet(dataclasses.replace(load_scenario("test_case_1"), t_max=60.0))
    folder = write_race(r, tmp_path)
    import pandas as pd
    pairs = pd.read_parquet(folder / "pairs.parquet")
    assert len(pairs) == 3 * len(r.log.t) and pairs["lead_m"].notna().all()
    events = pd.read_parquet(folder / "events.parquet")
    assert len(events) == len(r.events)


def test_large_batch_uses_the_parallel_kernels_and_equals_one_race():
    """300 boats: the crews and the physics run on numba's threads; every race is still the race alone."""
    base = dataclasses.replace(load_scenario("table1"), t_max=30.0)
    one = run_fleet(base, interactions=None)
    batch = run_batch([dataclasses.replace(base, name=f"table1-{k}") for k in range(300)])
    for r in (batch[0], batch[157], batch[-1]):
        np.testing.assert_array_equal(r.log.states, one.log.states)
        assert [e[:4] for e in r.events] == [e[:4] for e in one.events]


def test_prescribed_tacks_and_heel_pid_tailer_match_the_reference():
    """The paths the builtin scenarios do not take: prescribed-rudder tacks (three profiles) and the
    heel-PID tailer."""
    sc = load_scenario("test_case_1")
    boats = tuple(dataclasses.replace(b, crew=dataclasses.replace(b.crew, tack_style="prescribed", profile=p, tailer=t))
                  for b, p, t in zip(sc.boats, ("come_up_peak", "late_peak", "constant"), ("heel_pid", "vpp", "heel_pid")))
    sc = dataclasses.replace(sc, boats=boats, name="variants", t_max=900.0)
    ref, flt = run_race(sc), run_fleet(sc, interactions=None)
    np.testing.assert_array_equal(ref.log.states, flt.log.states)
    assert [e[:4] for e in ref.events] == [e[:4] for e in flt.events]
    assert any(e[3] == "tack_switch_to_pid" for e in flt.events)


def test_multi_leg_course_matches_the_reference_within_tolerance():
    """Mark roundings (new legs, 'mark' events), a run to the leeward mark in heading mode, bounds.

    On off-wind legs the aim bearing comes from NumPy's arctan2 in the reference and from libm's atan2
    in the kernels, which can differ in the last bit: the states then agree to round-off (not bit for
    bit), and the brief's tolerances are what is asserted."""
    from racelab.course import windward_leeward_course

    sc = dataclasses.replace(load_scenario("test_case_1"), course=windward_leeward_course(1500.0, bound=500.0),
                             t_max=2600.0, name="windward-leeward")
    ref, flt = run_race(sc), run_fleet(sc, interactions=None)
    for i in range(len(sc.boats)):
        tr, tf = _tack_times(ref, i), _tack_times(flt, i)
        assert len(tr) == len(tf) and np.all(np.abs(np.array(tf) - np.array(tr)) <= 3 * sc.control_dt + 1e-9)
        er, ef = ref.boats[i]["elapsed_s"], flt.boats[i]["elapsed_s"]
        assert math.isfinite(er) and abs(ef - er) <= 0.005 * er
    marks = [(e[0], e[1], e[5]["leg"]) for e in ref.events if e[3] == "mark"]
    assert marks and marks == [(e[0], e[1], e[5]["leg"]) for e in flt.events if e[3] == "mark"]


def _sweep_race(study: str, run: int):
    from racelab.sweep.spec import load_sweep, plan
    sw = load_sweep(study)
    return sw.scenario(plan(sw)[run])


@pytest.mark.parametrize("study, run", [
    # TWS 9, r 0.95 / f 1.0: rule 4 held the port-layline tack back; the boat overstood the layline,
    # then (tacking 20 m from M2) shot through the gate line on the wrong side (DNF without rule 7)
    ("table1_trim", 472),
    # TWS 3, r 0.7 / f 0.95: a header tack 63 m from M2 left it abaft the beam across the wind behind
    # the tack interval, and the boat passed the gate line on the wrong side (DNF without rule 7)
    ("table1_trim", 53),
    # rmp_crews run 1, crew B (10 deg headers): passed M2 on the wrong side in a tack (DNF without rule 7)
    ("rmp_crews", 1),
])
def test_sweep_races_that_did_not_finish_finish_like_the_reference(study, run):
    """The sweep points that did not finish before rule 7 (navigator.RULE_OVERSTOOD; measured on the
    session-2 physics, where each of them needs rule 7): every boat finishes, and the compiled port
    is still the reference bit for bit."""
    sc = _sweep_race(study, run)
    ref, flt = run_race(sc), run_fleet(sc, interactions=None)
    assert all(b["status"] == "finished" for b in ref.boats)
    _assert_same_race(ref, flt)


def _assert_same_race(ref, flt):
    np.testing.assert_array_equal(ref.log.states, flt.log.states)
    assert [e[:4] for e in ref.events] == [(e[0], e[1], e[2], e[3]) for e in flt.events]
    for a, b in zip(ref.events, flt.events):
        assert a[5].keys() == b[5].keys(), a
        np.testing.assert_array_equal(np.array(list(a[5].values()), float), np.array(list(b[5].values()), float))


def _rule7_kinds(result):
    return {e[3] + (f":{int(e[5]['rule'])}" if e[3] in ("tack", "suppressed", "direct") else "")
            for e in result.events if e[2] == "navigator"}


@pytest.mark.parametrize("start, kinds", [
    # on starboard 24 m beyond M2's gate line, 60 m to its wrong (west) side: the return latch, the
    # rule-7 tack for the return point abaft the beam across the wind (made at the first step: the
    # helm takes its first observation before the navigator asks), the run to it, then the beat back
    # up through the gate
    (dict(x=-60.0, y=950.0, initial=(math.radians(-40.0), 4.0, 0.0, 0.0)),
     {"return", "tack:7", "direct:6", "return_end"}),
    # on starboard 19 m beyond the port layline of M2, slow (1 m/s: rule 4 recovering): the overstood
    # layline tack (7a) does not wait for the VMG
    (dict(x=-130.0, y=800.0, initial=(math.radians(-40.0), 1.0, 0.0, 0.0)), {"tack:7"}),
])
def test_rule_7_from_a_constructed_start_matches_the_reference(start, kinds):
    """The Table 1 leg from a start that needs rule 7 whatever the physics, ending only through M2's
    rounding gate (end 'finish'): both engines alike."""
    sc = load_scenario("table1")
    sc = dataclasses.replace(sc, boats=(dataclasses.replace(sc.boats[0], **start),), t_max=600.0, name="rule7",
                             end="finish")
    ref, flt = run_race(sc), run_fleet(sc, interactions=None)
    assert ref.boats[0]["status"] == "finished"
    _assert_same_race(ref, flt)
    assert kinds <= _rule7_kinds(ref), kinds - _rule7_kinds(ref)


def test_a_tack_asked_for_at_the_first_step_is_made_then_in_both_engines():
    """The constructed start above where the navigator wants to tack at once (the return point abaft the
    beam across the wind): the tack is made at t = 0. (It used to be rejected, "no observation yet": the
    crew steps the navigator before the helm, whose requests act on the observation of its last step,
    and at the first step it had none; the navigator then waited ``min_tack_interval``.) The start is no
    recent tack: the rule-7 tack, gated by the interval, is not suppressed."""
    sc = load_scenario("table1")
    start = dict(x=-60.0, y=950.0, initial=(math.radians(-40.0), 4.0, 0.0, 0.0))
    sc = dataclasses.replace(sc, boats=(dataclasses.replace(sc.boats[0], **start),), t_max=120.0, name="tack-at-0",
                             end="finish")
    ref, flt = run_race(sc), run_fleet(sc, interactions=None)
    _assert_same_race(ref, flt)
    for r in (ref, flt):
        first = [e for e in r.events if e[0] == 0.0 and e[3] in ("tack", "tack_start", "request_rejected",
                                                                 "suppressed")]
        assert [(e[2], e[3]) for e in first] == [("navigator", "tack"), ("helmsman", "tack_start")]
        assert first[0][5]["rule"] == 7.0
        assert not [e for e in r.events if e[3] == "request_rejected"]
    assert ref.boats[0]["tack_metrics"][0]["t_start"] == 0.0


def _finish_scenario(x, y, heading_deg, *, course=None, t_max=400.0):
    """Test case 1 (3.2 NM upwind, a 400 m finish line from (-200, 5926.4) to (200, 5926.4)), or
    ``course``, with its boat A alone, starting at (x, y) on ``heading_deg`` at 4 m/s."""
    sc = load_scenario("test_case_1")
    b = dataclasses.replace(sc.boats[0], x=x, y=y, initial=(math.radians(heading_deg), 4.0, 0.0, 0.0))
    return dataclasses.replace(sc, boats=(b,), t_max=t_max, name="finish-return",
                               **({} if course is None else {"course": course}))


def _down_finish():
    """A run from a start point 1 km north to a 400 m finish line on the x axis (wind from the north):
    the finish line's course side is to windward (its end 1 is the east end, +1 = southward)."""
    from racelab.course import Course, Line, Mark
    return Course(name="down", start=Mark(name="S", x=0.0, y=1000.0), marks=(),
                  finish=Line(name="F", x1=-200.0, y1=0.0, x2=200.0, y2=0.0))


@pytest.mark.parametrize("start, end, n_returns", [
    # 23.6 m beyond the line, 60 m outside its east end (2), on starboard: runs back round that end,
    # then reaches and beats to the line
    (dict(x=260.0, y=5950.0, heading_deg=-40.0), 2, 1),
    # 4.4 m short of the line 30 m outside its east end, on starboard: crosses the extension before it
    # can bear away for the line (rule 6 sends it straight at the centre at t = 0)
    (dict(x=230.0, y=5922.0, heading_deg=-40.0), 2, 1),
    # 11 m short, 15 m outside the east end, on port: the layline tack at t = 0 carries it across the
    # extension; back round the end, beating the return point's way
    (dict(x=215.0, y=5915.0, heading_deg=40.0), 2, 1),
    # a downwind finish: 20 m past the line (south of it) 60 m outside its east end (1): beats back up
    # round that end, then runs to the line
    (dict(x=260.0, y=-20.0, heading_deg=140.0, course=_down_finish()), 1, 1),
])
def test_a_finish_line_passed_outside_an_end_is_sailed_back_round_it(start, end, n_returns):
    """Crossing the finish line's extension outside an end does not finish (``course.crossed``): the
    navigator sails back round that end ('finish_return', its end and return point), is back on the
    course side ('finish_return_end') and finishes across the line from there, in both engines alike."""
    sc = _finish_scenario(**start)
    ref, flt = run_race(sc), run_fleet(sc, interactions=None)
    assert ref.boats[0]["status"] == "finished"
    _assert_same_race(ref, flt)
    ret = [e for e in ref.events if e[3] == "finish_return"]
    back = [e for e in ref.events if e[3] == "finish_return_end"]
    assert len(ret) == n_returns and len(back) == n_returns
    assert ret[0][5]["end"] == end and back[0][5]["end"] == end and ret[0][5]["rule"] == 7.0
    assert ret[0][5]["beyond_line"] >= 0.0 and ret[0][5]["end_offset"] > 0.0
    assert back[0][5]["beyond_line"] <= -0.5 * ret[0][5]["return_distance"]
    assert ret[0][0] < back[0][0] < ref.log.finished[0]
    line = sc.course.finish
    # the return point: return_distance out beyond that end and as far behind the line
    qx, qy = (line.x2, line.y2) if end == 2 else (line.x1, line.y1)
    c = ret[0][5]["return_distance"]
    nx, ny = line.normal
    ex, ey = (line.x2 - line.x1) / line.length, (line.y2 - line.y1) / line.length
    o = 1.0 if end == 2 else -1.0
    want = (qx + c * (o * ex - nx), qy + c * (o * ey - ny))
    assert (ret[0][5]["return_x"], ret[0][5]["return_y"]) == pytest.approx(want)
    # it finished across the line, from the course side (the last step's move goes along the normal)
    xy = ref.log.states[-2:, 0, :2]
    from racelab.course import crossed
    hit = crossed(line, *xy[0], *xy[1])
    assert hit.hit and hit.direction == 1


def test_a_finish_line_passed_outside_an_end_is_not_recovered_without_return_distance(monkeypatch):
    """``return_distance = None`` (rule 7b off) also turns the finish return off, in both engines: the
    boat of the first case above goes straight for the line's centre from the far side and crosses it
    backwards, which the finish test (``course.crossed``, either direction) counts."""
    import racelab.sim.fleet as fleet_mod
    from racelab.crew.navigator import Navigator, NavigatorParams

    sc = _finish_scenario(260.0, 5950.0, -40.0, t_max=200.0)

    def off(h):
        return NavigatorParams(header_threshold=h, return_distance=None)

    monkeypatch.setattr(fleet_mod, "_nav_params", off)
    ref = run_race(sc, navigators={b.name: Navigator(off(b.crew.header_threshold)) for b in sc.boats})
    flt = run_fleet(sc, interactions=None)
    _assert_same_race(ref, flt)
    assert not [e for e in ref.events if e[3] in ("finish_return", "finish_return_end")]
    from racelab.course import crossed
    xy = ref.log.states[-2:, 0, :2]
    assert ref.boats[0]["status"] == "finished" and crossed(sc.course.finish, *xy[0], *xy[1]).direction == -1


def test_rule_7_off_is_the_old_navigator_in_both_engines(monkeypatch):
    """``overstand_margin = return_distance = None`` (NaN columns in the kernels): from the wrong side
    of M2 no rule-7 decision is made, in both engines alike."""
    import racelab.sim.fleet as fleet_mod
    from racelab.crew.navigator import Navigator, NavigatorParams

    sc = load_scenario("table1")
    start = dict(x=-60.0, y=950.0, initial=(math.radians(-40.0), 4.0, 0.0, 0.0))
    sc = dataclasses.replace(sc, boats=(dataclasses.replace(sc.boats[0], **start),), t_max=300.0, name="rule7-off",
                             end="finish")

    def off(h):
        return NavigatorParams(header_threshold=h, overstand_margin=None, return_distance=None)

    monkeypatch.setattr(fleet_mod, "_nav_params", off)
    ref = run_race(sc, navigators={b.name: Navigator(off(b.crew.header_threshold)) for b in sc.boats})
    flt = run_fleet(sc, interactions=None)
    _assert_same_race(ref, flt)
    assert not [e for e in ref.events if e[3] in ("return", "return_end") or e[5].get("rule") == 7.0]


@pytest.mark.slow
def test_multi_leg_course_with_returns_is_the_reference_bit_for_bit():
    """The windward-leeward race of the tolerance test above, now bit for bit: the navigator takes its
    bearings from libm's atan2, as the kernels do (NumPy's arctan2 differs in the last bit for some
    arguments). (On the session-2 physics two boats pass W on the wrong side on the second beat and
    come back round it: rule 7.)"""
    from racelab.course import windward_leeward_course

    sc = dataclasses.replace(load_scenario("test_case_1"), course=windward_leeward_course(1500.0, bound=500.0),
                             t_max=2600.0, name="windward-leeward")
    ref, flt = run_race(sc), run_fleet(sc, interactions=None)
    np.testing.assert_array_equal(ref.log.states, flt.log.states)
    assert [e[:4] for e in ref.events] == [(e[0], e[1], e[2], e[3]) for e in flt.events]
    assert all(b["status"] == "finished" for b in ref.boats)
