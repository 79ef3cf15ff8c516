"""The person's navigator: actions at control steps, events, input-log text, exact replay, shadow decisions."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest

from racelab.crew.base import Observation
from racelab.crew.helmsman import Helmsman, HelmsmanParams
from racelab.crew.human import (ACTIONS, Action, DryRunHelm, HumanNavigator, format_input_log, parse_input_log)
from racelab.crew.navigator import NavigatorParams
from racelab.errors import ConfigError
from racelab.physics.dynamics import S
from racelab.sim.race import run_race
from racelab.sim.scenario import load_scenario

DEG = math.pi / 180.0
def _short(t_max=80.0):
    return dataclasses.replace(load_scenario("test_case_1"), t_max=t_max)


def _nav(sc, script=None):
    return HumanNavigator(script, shadow=NavigatorParams(header_threshold=sc.boats[0].crew.header_threshold))


def _boat_events(res, i=0, who=None, kind=None):
    return [e for e in res.events if int(e[1]) == i and (who is None or e[2] == who) and (kind is None or e[3] == kind)]


def _obs(t=0.0, twa=45 * DEG, awa=22 * DEG, heading=0.0):
    return Observation(t=t, heading=heading, heel=0.1, u=4.0, v=-0.1, yaw_rate=0.0, roll_rate=0.0, sog=4.0, tws=5.0,
                       twd=heading + twa, twa=twa, aws=8.0, awa=awa, rudder=0.0)


# ---- the input log's text --------------------------------------------------------------------------
def test_input_log_text_round_trips_exactly():
    acts = [Action(0.1 + 0.2, "tack", 0.0), Action(50.2, "awa_ref", -1.0), Action(50.2, "heading", 2.0),
            Action(60.0, "mode", 1.0), Action(61.4, "pause", 1.0), Action(61.4, "camera", 3.0), Action(70.0, "zoom", 812.5)]
    text = format_input_log(acts, {"scenario": "test_case_1", "boat": "A"})
    back, meta = parse_input_log(text)
    assert back == acts                                # times bit for bit (repr), order kept
    assert back[0].t == 0.1 + 0.2 and meta == {"scenario": "test_case_1", "boat": "A"}
    assert text.splitlines()[2] == "time_s,action,value"


@pytest.mark.parametrize("body, field_part, message_part", [
    ("time_s,action,value\n1.0,jump,0\n", ":2", "allowed: " + ", ".join(ACTIONS)),
    ("time_s,action,value\n1.0,awa_ref,45\n", ":2", "[-30, 30]"),
    ("time_s,action,value\n-1,tack,0\n", ":2", ">= 0"),
    ("time_s,action,value\n5,tack,0\n4,tack,0\n", ":3", "must not decrease"),
    ("time_s,action,value\n5,mode,0.5\n", ":2", "0 or 1"),
    ("t,a\n", ":1", "header"),
    ("# only a comment\n", "log", "header"),
])
def test_bad_input_logs_name_the_line_and_the_allowed_range(body, field_part, message_part):
    with pytest.raises(ConfigError) as exc:
        parse_input_log(body, source="log")
    assert field_part in exc.value.field and message_part in exc.value.detail


def test_submit_checks_the_action():
    nav = HumanNavigator(shadow=False)
    with pytest.raises(ConfigError, match="heading.*outside"):
        nav.submit("heading", 500)
    with pytest.raises(ConfigError, match="unknown action"):
        nav.submit("gybe_now")


# ---- the dry-run helm ---------------------------------------------------------------------------------
def test_dry_run_helm_answers_like_the_helm_and_changes_nothing():
    helm = Helmsman(HelmsmanParams(), awa_ref=22 * DEG)
    helm.step(_obs(), 0.2)
    before = copy.deepcopy(vars(helm))
    proxy = DryRunHelm(helm)
    evs = proxy.tack(0.0)
    assert [e.kind for e in evs] == ["tack_start"] and evs[0].who == "helmsman"
    assert proxy.mode == "awa" and not proxy.tacking
    assert vars(helm).keys() == before.keys()
    for k, v in before.items():
        assert vars(helm)[k] == v or (isinstance(v, float) and math.isnan(v) and math.isnan(vars(helm)[k])), k
    assert proxy.requests[0][1] == "tack"
    with pytest.raises(AttributeError):
        proxy.mode = "heading"


# ---- actions in a race -------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def scripted():
    """A short race with one of each helm action of the person (A starts on starboard)."""
    sc = _short(120.0)
    script = [(20.0, "tack", 0), (50.0, "steer", 1), (50.0, "awa_ref", 1), (60.0, "mode", 1), (61.0, "steer", 1),
              (62.0, "awa_ref", 1), (70.0, "heading", -2), (80.0, "mode", 0), (90.0, "pause", 1), (90.0, "camera", 2)]
    nav = _nav(sc, script)
    return sc, nav, run_race(sc, navigators={"A": nav})


def test_a_tack_action_makes_the_boat_tack_and_is_a_human_event(scripted):
    sc, nav, res = scripted
    (h,) = _boat_events(res, who="human", kind="tack")
    assert h[0] == pytest.approx(20.0) and h[5]["seq"] == 0 and h[5]["gybe"] == 0.0
    starts = _boat_events(res, who="helmsman", kind="tack_start")
    assert len(starts) == 1 and starts[0][0] == h[0]              # the helmsman executes it at once
    t, twa = res.log.t, np.asarray(res.log.twd)[:, 0] - res.log.states[:, 0, S.PSI]
    twa = np.remainder(twa + np.pi, 2 * np.pi) - np.pi
    assert twa[np.searchsorted(t, 19.9)] > 0 and twa[np.searchsorted(t, 35.0)] < 0   # on port within 15 s
    assert [e[3] for e in _boat_events(res, who="navigator")] == []                 # no automatic navigator


def test_steer_is_resolved_by_mode_and_tack_and_recorded_resolved(scripted):
    sc, nav, res = scripted
    got = [(round(a.t, 6), a.action, a.value) for a in nav.actions]
    assert got == [(20.0, "tack", 0.0),
                   (50.0, "awa_ref", 1.0),     # port tack: bow to starboard = bear away = |awa_ref| + 1
                   (50.0, "awa_ref", 1.0),
                   (60.0, "mode", 1.0),
                   (61.0, "heading", 2.0),     # heading mode: bow to starboard = heading + 2 deg
                   (62.0, "awa_ref", 1.0),     # rejected: heading mode
                   (70.0, "heading", -2.0),
                   (80.0, "mode", 0.0),
                   (90.0, "pause", 1.0), (90.0, "camera", 2.0)]
    setpoints = [e for e in _boat_events(res, who="helmsman", kind="setpoint")]
    awa = [e[5]["awa_ref"] for e in setpoints if "awa_ref" in e[5]]
    assert awa[:2] == pytest.approx([-23 * DEG, -24 * DEG])        # port tack: negative, two 1-deg steps
    heads = [e[5]["heading_ref"] for e in setpoints if "heading_ref" in e[5]]
    assert np.diff(heads) == pytest.approx([2 * DEG, -2 * DEG], abs=1e-12)
    rej = _boat_events(res, who="human", kind="request_rejected")
    assert len(rej) == 1 and "only in AWA mode" in rej[0][4]
    modes = [e[4] for e in _boat_events(res, who="helmsman", kind="mode")]
    assert modes == ["awa -> heading: set_heading", "heading -> awa: set_awa_ref"]
    kinds = {e[3] for e in _boat_events(res, who="human")}
    assert kinds == {"tack", "awa_ref", "heading", "mode", "pause", "camera", "request_rejected"}


def test_every_helm_decision_gets_one_shadow_verdict(scripted):
    sc, nav, res = scripted
    human = [e for e in _boat_events(res, who="human") if e[3] in ("tack", "awa_ref", "heading", "mode")]
    verdicts = _boat_events(res, who="shadow", kind="shadow")
    assert [v[5]["human_seq"] for v in verdicts] == [h[5]["seq"] for h in human]
    for v in verdicts:
        assert set(v[5]) >= {"human_seq", "human_t", "would_tack", "rule", "header", "agree"}
        assert v[5]["would_tack"] in (0.0, 1.0) and v[5]["agree"] in (0.0, 1.0) and v[4]
    # the early tack at 20 s: no reference / no header yet, the navigator would not have tacked
    assert verdicts[0][5]["would_tack"] == 0.0 and verdicts[0][5]["agree"] == 0.0


# ---- exact replay ------------------------------------------------------------------------------------
def test_live_submissions_replay_bit_for_bit():
    sc = _short(100.0)
    nav = _nav(sc)
    plan = {57: ("tack", 0.0), 260: ("steer", -1.0), 261: ("steer", -1.0), 333: ("mode", 1.0), 340: ("steer", 1.0)}

    def hook(t, step, x, controls, ev):                # a console between steps, off any control-step grid
        if step in plan:
            nav.submit(*plan[step])

    live = run_race(sc, navigators={"A": nav}, on_step=hook)
    assert len(nav.actions) == 5 and [a.action for a in nav.actions][:3] == ["tack", "awa_ref", "awa_ref"]
    actions, _ = parse_input_log(format_input_log(nav.actions))
    replay = run_race(sc, navigators={"A": _nav(sc, actions)})
    assert np.array_equal(live.log.states, replay.log.states, equal_nan=True)
    assert live.events == replay.events
    free = run_race(sc, navigators={"A": _nav(sc)})
    assert not np.array_equal(live.log.states, free.log.states, equal_nan=True)


def test_an_input_log_tack_at_the_start_is_made_at_the_first_step_in_both_engines():
    """An input log asking for a tack at t = 0 gets it at the first control step (the helm takes its
    first observation before the person's actions are applied; it used to reject the tack, "no
    observation yet"), in the reference loop and in the fleet engine alike (bit for bit)."""
    from racelab.sim.run import run

    sc = _short(60.0)
    actions, _ = parse_input_log(format_input_log([Action(0.0, "tack", 0.0)]))
    ref = run(sc, engine="reference", navigators={"A": _nav(sc, actions)})
    flt = run(sc, engine="fleet", navigators={"A": _nav(sc, actions)}, interactions=None)
    np.testing.assert_array_equal(ref.log.states, flt.log.states)
    for res in (ref, flt):
        assert [e[:4] for e in _boat_events(res, who="human")] == [(0.0, 0, "human", "tack")]
        starts = _boat_events(res, who="helmsman", kind="tack_start")
        assert len(starts) == 1 and starts[0][0] == 0.0
        assert not _boat_events(res, kind="request_rejected")
    twa = np.remainder(np.asarray(ref.log.twd)[:, 0] - ref.log.states[:, 0, S.PSI] + np.pi, 2 * np.pi) - np.pi
    assert twa[0] > 0 and twa[np.searchsorted(ref.log.t, 15.0)] < 0        # from starboard onto port


# ---- shadow on the paper's test case 1, and the race the paper describes --------------------------------
@pytest.fixture(scope="module")
def auto():
    """test_case_1 with automatic crews: A's navigator's tack times and its 'direct' call (bear away to
    the finish), the numbers the person's input log below follows."""
    sc = load_scenario("test_case_1")
    res = run_race(sc)
    tacks = [e[0] for e in _boat_events(res, who="navigator", kind="tack")]
    direct = _boat_events(res, who="navigator", kind="direct")
    if not direct:
        return tacks, None, 0.0
    k = int(np.searchsorted(res.log.t, direct[0][0] - 1e-9))
    turn = math.remainder(direct[0][5]["heading_ref"] - res.log.states[k, 0, S.PSI], 2 * math.pi)
    return tacks, direct[0][0], turn


@pytest.fixture(scope="module")
def tc1(auto):
    """Team A sailed by an input log: tacks on the big headers and the laylines (where A's navigator
    tacked), then heading mode and bearing away in 2-deg steps to reach the finish."""
    tacks, t_direct, turn = auto
    sc = load_scenario("test_case_1")
    n = int(round(math.degrees(turn) / 2.0))
    script = [(t, "tack", 0) for t in tacks]
    if t_direct is not None:
        script += [(t_direct, "mode", 1)] + [(t_direct + 1.0, "heading", math.copysign(2, n))] * abs(n)
    nav = _nav(sc, script)
    return sc, nav, run_race(sc, navigators={"A": nav}), tacks


def test_test_case_1_with_a_person_on_A(tc1):
    sc, nav, res, _ = tc1
    by = {b["name"]: b for b in res.boats}
    assert by["A"]["status"] == "finished"
    assert by["C"]["elapsed_s"] < by["B"]["elapsed_s"]
    assert 1700.0 < by["A"]["elapsed_s"] < 2200.0


def test_shadow_tacks_match_the_automatic_navigators_tacks(tc1):
    sc, nav, res, auto_tacks = tc1
    shadow = _boat_events(res, who="shadow", kind="tack")
    t_sh = [e[0] for e in shadow]
    # the person tacked when A's navigator did, so its shadow calls the same tacks, same rules
    for t in auto_tacks:
        assert any(abs(ts - t) < 1e-6 for ts in t_sh), t
    for e in shadow:
        assert e[5]["rule"] in (1.0, 2.0, 3.0) and "header_threshold" in e[5] and e[4].startswith("the navigator")
        if e[5]["rule"] == 2.0:
            assert e[5]["header"] >= e[5]["header_threshold"] - 1e-12
    tack_verdicts = [e for e in _boat_events(res, who="shadow", kind="shadow") if e[5]["human_seq"] < len(auto_tacks)]
    assert len(tack_verdicts) == len(auto_tacks)
    assert all(v[5]["would_tack"] == 1.0 and v[5]["agree"] == 1.0 for v in tack_verdicts)
    assert all(v[5]["since_shadow_tack"] == 0.0 for v in tack_verdicts)
    # the shadow never drives the boat: the person's input log alone decides (same race without it)
    alone = run_race(dataclasses.replace(sc, t_max=400.0),
                     navigators={"A": HumanNavigator([(t, "tack", 0) for t in auto_tacks[:2]], shadow=False)})
    n = len(alone.log.t)
    assert np.array_equal(alone.log.states, res.log.states[:n], equal_nan=True)
