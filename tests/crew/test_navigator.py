"""The navigator (paper section 6.3(a)): one table-driven test per rule and per state transition.

No physics: hand-built :class:`NavContext` values (a kinematic snapshot of the boat: position, heading,
wind) and a fake helm that records the requests. The wind blows from the north (twd = 0) unless a
case shifts it; the windward mark ``W`` (port rounding) is 2000 m north of the leg start at the
origin; the VPP beat angle is 40 deg and the target VMG 3.0 m/s. A boat at u = 4 m/s close-hauled
(twa 40 deg) makes 4 cos 40 = 3.06 m/s = 102 % of target (recovered); u = 2 m/s gives 51 %.

Angles compare to 1e-9 rad and positions to 1e-6 m: float round-off of a few trig operations on
kilometre-scale coordinates, far below anything a navigator could act on.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from racelab.course import Leg, Line, Mark, bearing_to, distance_to_layline
from racelab.crew.base import Event, Observation, event
from racelab.crew.navigator import (FAVOURED_LAYLINES, RULE_BOUND, RULE_DIRECT, RULE_HEADER, RULE_LAYLINE,
                                    RULE_OVERSTOOD, STATES, NavContext, Navigator, NavigatorParams)
from racelab.errors import ConfigError
from racelab.units import wrap_pi

DEG = math.pi / 180.0
BETA = 40.0 * DEG
TARGET_VMG = 3.0
W = Mark(name="W", x=0.0, y=2000.0, rounding="port")
LEG = Leg(index=0, x0=0.0, y0=0.0, target=W)


# --------------------------------------------------------------------------------------------------
# fixtures: a fake helm and hand-built contexts
# --------------------------------------------------------------------------------------------------


class FakeHelm:
    """Records requests; ``tacking`` turns True on an accepted tack, the test turns it False."""

    def __init__(self, *, awa_ref=22.0 * DEG, mode="awa", reject=False):
        self.awa_ref = awa_ref
        self.mode = mode
        self.tacking = False
        self.reject = reject
        self.calls: list[tuple] = []

    def tack(self, t=None):
        self.calls.append(("tack", t))
        if self.reject:
            return [event(t, "helmsman", "request_rejected", "tack: test")]
        self.tacking = True
        self.awa_ref = -self.awa_ref
        return [event(t, "helmsman", "tack_start", "tack")]

    def gybe(self, t=None):
        self.calls.append(("gybe", t))
        return []

    def set_heading(self, psi, t=None):
        self.calls.append(("set_heading", psi, t))
        self.mode = "heading"
        return [event(t, "helmsman", "setpoint", "heading", heading_ref=psi)]

    def set_awa_ref(self, awa, t=None):
        self.calls.append(("set_awa_ref", awa, t))
        self.mode, self.awa_ref = "awa", awa
        return [event(t, "helmsman", "setpoint", "awa", awa_ref=awa)]

    def bear_away(self, angle, t=None):
        return []

    def head_up(self, angle, t=None):
        return []

    def step(self, obs, dt):
        return 0.0, []

    def requests(self, name):
        return [c for c in self.calls if c[0] == name]


def ctx(t, twa_deg=40.0, *, twd_deg=0.0, x=0.0, y=0.0, u=4.0, leg=LEG, beta=BETA, target=TARGET_VMG,
        heading_deg=None, yaw_rate=0.0) -> NavContext:
    """A boat at (x, y) sailing at twa (default: heading = twd - twa)."""
    twd = twd_deg * DEG
    heading = float(wrap_pi(twd - twa_deg * DEG)) if heading_deg is None else heading_deg * DEG
    twa = float(wrap_pi(twd - heading))
    o = Observation(t=float(t), heading=heading, heel=0.0, u=u, v=0.0, yaw_rate=yaw_rate, roll_rate=0.0, sog=u,
                    tws=5.0, twd=twd, twa=twa, aws=7.0, awa=math.copysign(25.0 * DEG, twa), rudder=0.0)
    return NavContext(obs=o, x=x, y=y, leg=leg, course=None, beat_angle=beta, target_vmg=target, boat_length=10.0)


def run(nav, helm, steps):
    """steps: iterable of (t, kwargs for ctx); a 'tacking' key sets helm.tacking first."""
    out: list[Event] = []
    for t, kw in steps:
        kw = dict(kw)
        if "tacking" in kw:
            helm.tacking = kw.pop("tacking")
        out += nav.step(ctx(t, **kw), helm)
    return out


def settle(nav, helm, t0=0.0, n=11, **kw):
    """n one-second steps in a steady wind: the reference is set after 10 s."""
    return run(nav, helm, [(t0 + i, kw) for i in range(n)])


def nav_events(events, kind=None):
    return [e for e in events if e.who == "navigator" and (kind is None or e.kind == kind)]


def tack_calls(helm):
    return len(helm.requests("tack"))


def layline_point(tack, k, d, mark=W, twd=0.0, beta=BETA):
    """A point k [m] down the ``tack`` layline of ``mark`` from the mark, moved d [m] beyond it
    (along the layline normal pointing to windward of a boat on that tack)."""
    s = 1.0 if tack == "starboard" else -1.0
    h = twd - s * beta                                  # close-hauled heading on that tack
    lx, ly = mark.x - k * math.sin(h), mark.y - k * math.cos(h)
    nx, ny = s * math.cos(h), -s * math.sin(h)
    return lx + d * nx, ly + d * ny


# --------------------------------------------------------------------------------------------------
# parameters
# --------------------------------------------------------------------------------------------------


BAD_PARAMS = [
    ("header_threshold", 0.0), ("header_threshold", 2.0), ("bound", 0.0), ("bound", -5.0),
    ("recovery_fraction", -0.1), ("min_tack_interval", -1.0), ("recovery_timeout", 0.0),
    ("layline_margin", math.nan), ("mark_approach_distance", -1.0), ("favoured_layline", "left"),
    ("direct_distance", -1.0), ("fetch_bear_away_angle", 0.0), ("mark_clearance", -1.0),
    ("direct_exit_tolerance", 1.0), ("direct_heading_tolerance", 0.0), ("shift_reference", "mean"),
    ("settle_time", -1.0), ("shift_filter_time", -1.0), ("header_threshold", "5"),
    ("overstand_margin", -1.0), ("return_distance", 0.0), ("return_distance", -50.0),
]


@pytest.mark.parametrize("field, value", BAD_PARAMS, ids=[f"{f}={v!r}" for f, v in BAD_PARAMS])
def test_params_validation_names_the_field(field, value):
    with pytest.raises(ConfigError) as e:
        NavigatorParams(**{field: value})
    assert e.value.field == field


def test_params_defaults_and_optionals():
    p = NavigatorParams()
    assert p.header_threshold == pytest.approx(5.0 * DEG)
    assert p.recovery_fraction == 0.9 and p.min_tack_interval == 20.0 and p.direct_distance == 50.0
    assert p.bound is None and p.shift_reference == "settled" and p.favoured_layline == "rounding"
    NavigatorParams(bound=200, recovery_timeout=None, fetch_bear_away_angle=None)   # None allowed
    assert set(FAVOURED_LAYLINES) >= {"rounding", "none"} and "direct" in STATES
    with pytest.raises(ConfigError):
        Navigator(params="fast")


def test_context_is_checked():
    nav, helm = Navigator(), FakeHelm()
    with pytest.raises(ConfigError, match="beat_angle"):
        nav.step(ctx(0.0, beta=0.0), helm)
    with pytest.raises(ConfigError, match="leg"):
        nav.new_leg("W", 0.0)


# --------------------------------------------------------------------------------------------------
# start, reference, recovery events
# --------------------------------------------------------------------------------------------------


def test_start_recovered_and_reference_set_after_settle_time():
    nav, helm = Navigator(), FakeHelm()
    ev = settle(nav, helm, twa_deg=40.0, twd_deg=3.0)
    rec, ref = nav_events(ev, "recovered"), nav_events(ev, "reference")
    assert len(rec) == 1 and rec[0].t == 0.0 and "since the start" in rec[0].detail
    assert rec[0].values["vmg_fraction"] == pytest.approx(4.0 * math.cos(BETA) / TARGET_VMG)
    assert len(ref) == 1 and ref[0].t == 10.0 and ref[0].values["samples"] == 11.0
    assert nav.twd_ref == pytest.approx(3.0 * DEG) and nav.side == 1
    assert helm.calls == [] and nav.state == "beat"


# --------------------------------------------------------------------------------------------------
# rule 2: headers (signs), lifts, threshold
# --------------------------------------------------------------------------------------------------

#: (name, twa [deg], shift of twd from the settled 0 deg [deg], threshold [deg], tack expected)
HEADER_CASES = [
    ("starboard, wind backs 7: header", 40.0, -7.0, 5.0, True),
    ("starboard, wind veers 7: lift", 40.0, +7.0, 5.0, False),
    ("port, wind veers 7: header", -40.0, +7.0, 5.0, True),
    ("port, wind backs 7: lift", -40.0, -7.0, 5.0, False),
    ("starboard, header 4.99 < 5", 40.0, -4.99, 5.0, False),
    ("starboard, header 5.01 >= 5", 40.0, -5.01, 5.0, True),
    ("port, header 5.01 >= 5", -40.0, +5.01, 5.0, True),
    ("Team B: header 7 < 10", 40.0, -7.0, 10.0, False),
    ("Team B: header 10.5 >= 10", -40.0, +10.5, 10.0, True),
    ("starboard, wind backs across north (wrap)", 40.0, -7.0 - 360.0, 5.0, True),
]


@pytest.mark.parametrize("name, twa, shift, thr, expect", HEADER_CASES, ids=[c[0] for c in HEADER_CASES])
def test_header_sign_and_threshold(name, twa, shift, thr, expect):
    nav, helm = Navigator(NavigatorParams(header_threshold=thr * DEG)), FakeHelm()
    settle(nav, helm, twa_deg=twa)
    # after the shift the helmsman (holding awa_ref) has the same twa, on the new heading
    ev = run(nav, helm, [(11.0, dict(twa_deg=twa, twd_deg=shift))])
    tacks = nav_events(ev, "tack")
    assert tack_calls(helm) == int(expect) and len(tacks) == int(expect)
    if not expect:   # header = -sign(twa) * wrap(twd - twd_ref): + = header, - = lift
        assert nav.header == pytest.approx(-math.copysign(1.0, twa) * float(wrap_pi(shift * DEG)), abs=1e-9)
    else:
        e = tacks[0]
        assert e.values["rule"] == RULE_HEADER
        assert e.detail == f"tack: header {abs(shift) % 360:.1f} deg >= {thr:.1f} deg"
        assert e.values["header"] == pytest.approx(abs(float(wrap_pi(shift * DEG))), abs=1e-9)
        assert e.values["header_threshold"] == pytest.approx(thr * DEG)
        assert e.values["twd_ref"] == pytest.approx(0.0, abs=1e-12)
        assert [x.kind for x in ev][-1] == "tack_start"          # the helm's event follows the decision
        assert nav.state == "tacking"


def test_header_derivation_heading_falls_away_from_the_mark():
    """The geometric meaning behind the sign: a header turns the AWA-holding boat's heading away from
    the mark (upwind, bearing 0) by the shift; a lift turns it towards the mark."""
    for twa in (BETA, -BETA):
        for shift in (-7.0 * DEG, 7.0 * DEG):
            heading_before, heading_after = 0.0 - twa, shift - twa        # heading = twd - twa
            off_before = abs(float(wrap_pi(0.0 - heading_before)))
            off_after = abs(float(wrap_pi(0.0 - heading_after)))
            header = -math.copysign(1.0, twa) * shift
            assert (off_after > off_before) == (header > 0)


def test_no_header_without_a_reference():
    nav, helm = Navigator(), FakeHelm()
    ev = run(nav, helm, [(t, dict(twd_deg=-20.0 if t >= 3 else 0.0)) for t in range(6)])
    assert tack_calls(helm) == 0 and nav.twd_ref is None and not nav_events(ev, "tack")


@pytest.mark.parametrize("reference, expect", [("settled", False), ("max_lift", True)])
def test_shift_reference_modes(reference, expect):
    """Starboard: a lift to +4 deg, then back to -2 deg: 2 deg from the settled 0, 6 from the best."""
    nav, helm = Navigator(NavigatorParams(shift_reference=reference)), FakeHelm()
    settle(nav, helm)
    run(nav, helm, [(11.0, dict(twd_deg=4.0)), (12.0, dict(twd_deg=-2.0))])
    assert tack_calls(helm) == int(expect)


def test_shift_filter_ignores_a_one_step_spike():
    nav, helm = Navigator(NavigatorParams(shift_filter_time=30.0)), FakeHelm()
    settle(nav, helm)
    run(nav, helm, [(11.0, dict(twd_deg=-20.0)), (12.0, dict(twd_deg=0.0))])
    assert tack_calls(helm) == 0
    assert nav.twd_filtered == pytest.approx(-20.0 * DEG * (1 - math.exp(-1 / 30)) * math.exp(-1 / 30), rel=0.05)


# --------------------------------------------------------------------------------------------------
# rule 4: recovery and interval; the tacking state
# --------------------------------------------------------------------------------------------------


def _tack_then_settle(nav, helm, *, u_after, t_end=16.0):
    """Settle on starboard, tack on a 7 deg header at t = 11, tack ends at t_end, then 11 s on port
    in the new wind (-7 deg) at surge speed u_after: the port reference is -7 deg."""
    settle(nav, helm)
    ev = run(nav, helm, [(11.0, dict(twd_deg=-7.0))])
    ev += run(nav, helm, [(t, dict(twa_deg=0.0, twd_deg=-7.0, u=u_after, tacking=True))
                          for t in range(12, int(t_end))])
    ev += run(nav, helm, [(t_end + i, dict(twa_deg=-40.0, twd_deg=-7.0, u=u_after, tacking=False))
                          for i in range(11)])
    return ev


def test_tacking_state_evaluates_nothing():
    nav, helm = Navigator(NavigatorParams(min_tack_interval=0.0)), FakeHelm()
    settle(nav, helm)
    run(nav, helm, [(11.0, dict(twd_deg=-7.0))])
    ev = run(nav, helm, [(12.0 + i, dict(twa_deg=-40.0, twd_deg=30.0, x=5000.0, tacking=True)) for i in range(5)])
    assert ev == [] and nav.state == "tacking" and tack_calls(helm) == 1


def test_tack_end_starts_recovery_and_reference():
    nav, helm = Navigator(), FakeHelm()
    ev = _tack_then_settle(nav, helm, u_after=2.0)
    assert nav.state == "beat" and nav.t_tack_end == 16.0 and nav.recovering
    ref = nav_events(ev, "reference")[-1]
    assert ref.t == 26.0 and ref.values["tack"] == -1.0 and ref.values["twd_ref"] == pytest.approx(-7.0 * DEG)


#: (name, params, u after the tack, header at t [s], tack expected, suppression reason in the detail)
RECOVERY_CASES = [
    ("slow boat: VMG 51 % < 90 % blocks", dict(min_tack_interval=0.0), 2.0, 28.0, False, "recovering: VMG 51 % < 90 %"),
    ("fast boat, interval 0: tacks", dict(min_tack_interval=0.0), 4.0, 28.0, True, None),
    ("fast boat, 12 s < 20 s interval blocks", dict(), 4.0, 28.0, False, "only 11.0 s since the last tack < 20 s"),
    ("fast boat, 20 s interval passed: tacks", dict(), 4.0, 36.0, True, None),
    ("fraction 0.5: 51 % suffices", dict(min_tack_interval=0.0, recovery_fraction=0.5), 2.0, 28.0, True, None),
]


@pytest.mark.parametrize("name, kw, u, t_h, expect, why", RECOVERY_CASES, ids=[c[0] for c in RECOVERY_CASES])
def test_recovery_gate(name, kw, u, t_h, expect, why):
    nav, helm = Navigator(NavigatorParams(**kw)), FakeHelm()
    _tack_then_settle(nav, helm, u_after=u)
    # port tack, reference -7 deg; the wind veers back to 0: a 7 deg header on port
    ev = run(nav, helm, [(t, dict(twa_deg=-40.0, twd_deg=0.0, u=u)) for t in range(27, int(t_h) + 1)])
    assert tack_calls(helm) == 1 + int(expect)
    sup = nav_events(ev, "suppressed")
    if why is not None:
        assert len(sup) == 1, "a suppressed decision is reported once per episode, not every step"
        assert why in sup[0].detail and sup[0].detail.startswith("header 7.0 deg >= 5.0 deg but")
        assert sup[0].values["rule"] == RULE_HEADER and sup[0].values["header"] == pytest.approx(7.0 * DEG)


def test_recovery_blocks_then_allows_the_tack():
    nav, helm = Navigator(NavigatorParams(min_tack_interval=0.0)), FakeHelm()
    _tack_then_settle(nav, helm, u_after=2.0)
    ev = run(nav, helm, [(t, dict(twa_deg=-40.0, twd_deg=0.0, u=2.0)) for t in range(27, 35)])
    assert tack_calls(helm) == 1 and len(nav_events(ev, "suppressed")) == 1
    ev = run(nav, helm, [(35.0, dict(twa_deg=-40.0, twd_deg=0.0, u=4.0))])
    assert [e.kind for e in nav_events(ev)] == ["recovered", "tack"]
    assert nav_events(ev, "recovered")[0].values["vmg_fraction"] == pytest.approx(4 * math.cos(BETA) / 3)
    assert tack_calls(helm) == 2


def test_recovery_timeout():
    nav, helm = Navigator(NavigatorParams(min_tack_interval=0.0, recovery_timeout=60.0)), FakeHelm()
    _tack_then_settle(nav, helm, u_after=2.0)
    run(nav, helm, [(t, dict(twa_deg=-40.0, twd_deg=0.0, u=2.0)) for t in range(27, 76)])
    assert tack_calls(helm) == 1
    ev = run(nav, helm, [(76.0, dict(twa_deg=-40.0, twd_deg=0.0, u=2.0))])
    rec = nav_events(ev, "recovered")
    assert rec and "timeout" in rec[0].detail and rec[0].values["timeout"] == 1.0 and tack_calls(helm) == 2


def test_unknown_target_vmg_checks_only_the_interval():
    nav, helm = Navigator(NavigatorParams(min_tack_interval=0.0)), FakeHelm()
    settle(nav, helm, target=math.nan, u=1.0)
    run(nav, helm, [(11.0, dict(twd_deg=-7.0, target=math.nan, u=1.0))])
    assert tack_calls(helm) == 1


def test_rejected_tack_is_not_retried_every_step():
    nav, helm = Navigator(NavigatorParams(min_tack_interval=5.0)), FakeHelm(reject=True)
    settle(nav, helm)
    ev = run(nav, helm, [(t, dict(twd_deg=-7.0)) for t in range(11, 16)])
    assert tack_calls(helm) == 1 and nav.state == "beat"
    assert "request_rejected" in [e.kind for e in ev]
    run(nav, helm, [(16.0, dict(twd_deg=-7.0))])
    assert tack_calls(helm) == 2


# --------------------------------------------------------------------------------------------------
# rule 1: bounds
# --------------------------------------------------------------------------------------------------

#: (name, x [m], twa [deg], expected kind of the navigator's event, tack expected)
BOUND_CASES = [
    ("right of axis, port tack heads out: tack", 212.0, -40.0, "tack", True),
    ("right of axis, starboard heads in: no tack", 212.0, 40.0, "bound", False),
    ("left of axis, starboard heads out: tack", -212.0, 40.0, "tack", True),
    ("left of axis, port heads in: no tack", -212.0, -40.0, "bound", False),
    ("inside the bound heading out: nothing", 190.0, -40.0, None, False),
]


@pytest.mark.parametrize("name, x, twa, kind, expect", BOUND_CASES, ids=[c[0] for c in BOUND_CASES])
def test_bounds(name, x, twa, kind, expect):
    leg = Leg(index=0, x0=0.0, y0=0.0, target=W, bound=200.0)
    nav, helm = Navigator(), FakeHelm()
    ev = run(nav, helm, [(0.0, dict(x=x, y=500.0, twa_deg=twa, leg=leg))])
    assert tack_calls(helm) == int(expect)
    got = [e for e in nav_events(ev) if e.kind not in ("recovered",)]
    assert [e.kind for e in got] == ([kind] if kind else [])
    if expect:
        assert got[0].detail == "tack: outside bound 212.0 m > 200 m, heading further out"
        assert got[0].values["rule"] == RULE_BOUND and abs(got[0].values["lateral_offset"]) == pytest.approx(212.0)
        assert got[0].values["bound"] == 200.0


def test_bound_param_overrides_the_leg_and_course():
    nav, helm = Navigator(NavigatorParams(bound=100.0)), FakeHelm()
    run(nav, helm, [(0.0, dict(x=150.0, y=500.0, twa_deg=-40.0))])
    assert tack_calls(helm) == 1


def test_bound_tack_ignores_vmg_recovery_but_not_the_interval():
    leg = Leg(index=0, x0=0.0, y0=0.0, target=W, bound=200.0)
    nav, helm = Navigator(), FakeHelm()
    _tack_then_settle(nav, helm, u_after=2.0)            # port tack, slow, tack ended at 16 s
    ev = run(nav, helm, [(t, dict(x=212.0, y=500.0, twa_deg=-40.0, twd_deg=-7.0, u=2.0, leg=leg))
                         for t in range(27, 37)])
    assert tack_calls(helm) == 2 and nav_events(ev, "tack")[0].t == 36.0      # 20 s after the tack ended
    sup = nav_events(ev, "suppressed")
    assert len(sup) == 1 and "only 11.0 s since the last tack" in sup[0].detail


def test_header_tack_that_heads_out_of_bounds_is_held():
    leg = Leg(index=0, x0=0.0, y0=0.0, target=W, bound=200.0)
    nav, helm = Navigator(), FakeHelm()
    settle(nav, helm, x=212.0, y=500.0, leg=leg)           # starboard, heading back in
    ev = run(nav, helm, [(t, dict(x=212.0, y=500.0, twd_deg=-7.0, leg=leg)) for t in (11.0, 12.0)])
    hold = nav_events(ev, "hold")
    assert tack_calls(helm) == 0 and len(hold) == 1 and "further out of bounds" in hold[0].detail


def test_bounds_apply_only_on_upwind_legs():
    leg = Leg(index=1, x0=0.0, y0=2000.0, target=Mark(name="L", x=0.0, y=0.0), bound=200.0)
    nav, helm = Navigator(), FakeHelm()
    ev = run(nav, helm, [(0.0, dict(x=212.0, y=1500.0, twa_deg=-150.0, leg=leg))])
    assert tack_calls(helm) == 0 and not nav_events(ev, "bound")


# --------------------------------------------------------------------------------------------------
# rule 3: laylines
# --------------------------------------------------------------------------------------------------

#: (name, tack sailed, layline reached, distance beyond it [m], margin [m], tack expected)
LAYLINE_CASES = [
    ("starboard reaches the port layline", 40.0, "port", 1.0, 0.0, True),
    ("starboard 1 m short of the port layline", 40.0, "port", -1.0, 0.0, False),
    ("port reaches the starboard layline", -40.0, "starboard", 1.0, 0.0, True),
    ("port 1 m short of the starboard layline", -40.0, "starboard", -1.0, 0.0, False),
    ("overstand margin 20 m: 10 m beyond holds on", 40.0, "port", 10.0, 20.0, False),
    ("overstand margin 20 m: 21 m beyond tacks", -40.0, "starboard", 21.0, 20.0, True),
    ("negative margin: tack 30 m short", 40.0, "port", -29.0, -30.0, True),
]


@pytest.mark.parametrize("name, twa, layline, d, margin, expect", LAYLINE_CASES, ids=[c[0] for c in LAYLINE_CASES])
def test_layline(name, twa, layline, d, margin, expect):
    x, y = layline_point(layline, 1000.0, d)
    assert distance_to_layline(x, y, W, 0.0, BETA, layline) == pytest.approx(d, abs=1e-6)
    nav, helm = Navigator(NavigatorParams(layline_margin=margin)), FakeHelm()
    ev = run(nav, helm, [(0.0, dict(x=x, y=y, twa_deg=twa))])
    assert tack_calls(helm) == int(expect)
    if expect:
        e = nav_events(ev, "tack")[0]
        assert e.values["rule"] == RULE_LAYLINE and e.values["distance_to_layline"] == pytest.approx(d, abs=1e-6)
        assert e.values["layline"] == (-1.0 if layline == "port" else 1.0)
        assert e.detail.startswith(f"tack: {layline} layline of W reached, {d:.1f} m beyond")


def test_layline_tack_waits_for_recovery():
    nav, helm = Navigator(NavigatorParams(min_tack_interval=0.0)), FakeHelm()
    x, y = layline_point("port", 1000.0, 1.0)
    ev = run(nav, helm, [(0.0, dict(x=x, y=y, u=2.0)), (1.0, dict(x=x, y=y, u=2.0))])
    assert tack_calls(helm) == 0 and len(nav_events(ev, "suppressed")) == 1
    assert nav_events(ev, "suppressed")[0].values["rule"] == RULE_LAYLINE
    run(nav, helm, [(2.0, dict(x=x, y=y, u=4.0))])
    assert tack_calls(helm) == 1


def test_layline_status_and_header_held_while_fetching():
    """Starboard, 100 m beyond the starboard layline at 1000 m: a 5.5 deg header still leaves it
    fetching, so it holds on (tacking would sail away from the mark)."""
    x, y = layline_point("starboard", 1000.0, 100.0)
    nav, helm = Navigator(), FakeHelm()
    ev = settle(nav, helm, x=x, y=y)
    assert [e.kind for e in nav_events(ev, "layline")] == ["layline"] and nav.state == "beat"
    assert distance_to_layline(x, y, W, -5.5 * DEG, BETA, "starboard") > 0.0
    ev = run(nav, helm, [(11.0, dict(x=x, y=y, twd_deg=-5.5)), (12.0, dict(x=x, y=y, twd_deg=-5.5))])
    hold = nav_events(ev, "hold")
    assert tack_calls(helm) == 0 and len(hold) == 1 and "still fetching W" in hold[0].detail


# --------------------------------------------------------------------------------------------------
# rule 5: approach
# --------------------------------------------------------------------------------------------------

#: (name, favoured_layline, twa [deg], shift [deg], tack expected, hold expected)
APPROACH_CASES = [
    ("port rounding, starboard header ignored (leads away from the port layline)", "rounding", 40.0, -7.0, False, True),
    ("port rounding, port header tacks (towards the port layline)", "rounding", -40.0, 7.0, True, False),
    ("'opposite': starboard layline favoured, port header ignored", "opposite", -40.0, 7.0, False, True),
    ("'none': starboard header tacks", "none", 40.0, -7.0, True, False),
]


@pytest.mark.parametrize("name, fav, twa, shift, expect, hold", APPROACH_CASES, ids=[c[0] for c in APPROACH_CASES])
def test_approach_ignores_headers_leading_away_from_the_favoured_layline(name, fav, twa, shift, expect, hold):
    nav, helm = Navigator(NavigatorParams(favoured_layline=fav)), FakeHelm()
    pos = dict(x=0.0, y=W.y - 120.0)                # 120 m straight downwind of W: between the laylines
    ev = settle(nav, helm, twa_deg=twa, **pos)
    app = nav_events(ev, "approach")
    assert len(app) == 1 and app[0].t == 0.0 and app[0].values["dist_to_mark"] == pytest.approx(120.0)
    assert "120 m (12.0 lengths) from W" in app[0].detail
    ev = run(nav, helm, [(t, dict(twa_deg=twa, twd_deg=shift, **pos)) for t in (11.0, 12.0)])
    assert tack_calls(helm) == int(expect)
    holds = nav_events(ev, "hold")
    assert len(holds) == int(hold)
    if hold:
        assert "tacking would lead away from the" in holds[0].detail
        assert holds[0].values["header"] == pytest.approx(7 * DEG)


def test_approach_outside_the_zone_tacks_on_the_header():
    nav, helm = Navigator(), FakeHelm()
    pos = dict(x=0.0, y=W.y - 200.0)
    ev = settle(nav, helm, **pos)
    run(nav, helm, [(11.0, dict(twd_deg=-7.0, **pos))])
    assert not nav_events(ev, "approach") and tack_calls(helm) == 1


# --------------------------------------------------------------------------------------------------
# rule 6: direct
# --------------------------------------------------------------------------------------------------


def _towards(dist, bearing_deg, mark=W):
    """The point from which ``mark`` lies ``dist`` away on ``bearing``."""
    b = bearing_deg * DEG
    return dict(x=mark.x - dist * math.sin(b), y=mark.y - dist * math.cos(b))


#: (name, params, distance [m], bearing of W [deg], twa [deg], direct expected)
DIRECT_CASES = [
    ("port, 40 m, mark 5 deg below close-hauled: direct", {}, 40.0, 45.0, -40.0, True),
    ("starboard, 40 m, mark 5 deg below: direct", {}, 40.0, -45.0, 40.0, True),
    ("port, 40 m, mark 3 deg above close-hauled: beat on", {}, 40.0, 37.0, -40.0, False),
    ("port, 100 m, 5 deg below < fetch angle 10: beat on", {}, 100.0, 45.0, -40.0, False),
    ("port, 1000 m, 12 deg below >= fetch angle 10: direct", {}, 1000.0, 52.0, -40.0, True),
    ("fetch angle off: 1000 m, 12 deg below: beat on", dict(fetch_bear_away_angle=None), 1000.0, 52.0, -40.0, False),
    ("starboard, mark across the wind at 40 m: not direct", {}, 40.0, 45.0, 40.0, False),
]


@pytest.mark.parametrize("name, kw, dist, brg, twa, expect", DIRECT_CASES, ids=[c[0] for c in DIRECT_CASES])
def test_direct_entry(name, kw, dist, brg, twa, expect):
    nav, helm = Navigator(NavigatorParams(mark_clearance=0.0, **kw)), FakeHelm()
    ev = run(nav, helm, [(0.0, dict(twa_deg=twa, **_towards(dist, brg)))])
    sets = helm.requests("set_heading")
    assert (nav.state == "direct") == expect and len(sets) == int(expect)
    if expect:
        assert sets[0][1] == pytest.approx(brg * DEG, abs=1e-9) and helm.mode == "heading"
        d = nav_events(ev, "direct")[0]
        assert d.values["heading_ref"] == pytest.approx(brg * DEG, abs=1e-9)
        assert d.values["bear_away"] == pytest.approx((abs(brg) - 40.0) * DEG, abs=1e-9)
        assert d.values["dist_to_mark"] == pytest.approx(dist)
        assert f"heading {brg % 360:.1f} deg" in d.detail
        assert tack_calls(helm) == 0


@pytest.mark.parametrize("rounding, side", [("port", +1.0), ("starboard", -1.0)])
def test_direct_aims_to_leave_the_mark_on_the_rounding_side(rounding, side):
    mark = Mark(name="W", x=0.0, y=2000.0, rounding=rounding)
    leg = Leg(index=0, x0=0.0, y0=0.0, target=mark)
    nav, helm = Navigator(NavigatorParams(mark_clearance=5.0)), FakeHelm()
    twa = -40.0 if rounding == "port" else 40.0
    brg = -twa - 5.0 * math.copysign(1.0, twa)           # 5 deg below close-hauled on that tack
    run(nav, helm, [(0.0, dict(twa_deg=twa, leg=leg, **_towards(40.0, brg, mark)))])
    psi = helm.requests("set_heading")[0][1]
    b = brg * DEG
    expect = bearing_to(0.0, 0.0, 40.0 * math.sin(b) + side * 5.0 * math.cos(b),
                        40.0 * math.cos(b) - side * 5.0 * math.sin(b))
    assert psi == pytest.approx(expect, abs=1e-9)
    assert side * float(wrap_pi(psi - b)) > 0.0          # port rounding: aim to the right of the mark


def test_direct_updates_heading_and_leaves_when_the_mark_is_headed_above_close_hauled():
    nav, helm = Navigator(NavigatorParams(mark_clearance=0.0)), FakeHelm(awa_ref=-22.0 * DEG)
    run(nav, helm, [(0.0, dict(twa_deg=-40.0, **_towards(40.0, 45.0)))])
    assert nav.state == "direct"
    # heading mode, steering at the mark; bearing moves 0.5 deg: no new setpoint; 2 deg: one
    ev = run(nav, helm, [(1.0, dict(twa_deg=-45.5, **_towards(35.0, 45.5))),
                         (2.0, dict(twa_deg=-47.0, **_towards(30.0, 47.0)))])
    sets = helm.requests("set_heading")
    assert len(sets) == 2 and sets[1][1] == pytest.approx(47.0 * DEG) and not nav_events(ev)
    # a 12 deg header (wind veers): the mark needs TWA 35 < 40 - 3 deg -> AWA mode again, port tack
    ev = run(nav, helm, [(3.0, dict(twd_deg=12.0, heading_deg=47.0, **_towards(28.0, 47.0)))])
    off = nav_events(ev, "direct_off")
    assert len(off) == 1 and nav.state == "beat"
    assert helm.requests("set_awa_ref")[-1][1] == pytest.approx(-22.0 * DEG) and helm.mode == "awa"
    assert off[0].values["twa_needed"] == pytest.approx(-35.0 * DEG)
    assert off[0].values["twa_close"] == pytest.approx(40 * DEG)


@pytest.mark.parametrize("dist, commit, leaves", [(20.0, 25.0, False), (20.0, 15.0, True), (28.0, 25.0, True)])
def test_direct_is_kept_within_the_commit_distance(dist, commit, leaves):
    """Close to the mark the boat shoots it rather than tacking at it."""
    nav, helm = Navigator(NavigatorParams(mark_clearance=0.0, direct_commit_distance=commit)), FakeHelm()
    run(nav, helm, [(0.0, dict(twa_deg=-40.0, **_towards(40.0, 45.0)))])
    ev = run(nav, helm, [(1.0, dict(twd_deg=12.0, heading_deg=47.0, **_towards(dist, 47.0)))])
    assert (nav.state == "beat") == leaves and len(nav_events(ev, "direct_off")) == int(leaves)


def test_direct_heading_helm_is_adopted_at_the_first_step():
    nav, helm = Navigator(), FakeHelm(mode="heading")
    run(nav, helm, [(0.0, dict(twa_deg=-40.0))])          # 2000 m below W: must beat
    assert nav.state == "beat" and helm.mode == "awa" and len(helm.requests("set_awa_ref")) == 1


def test_off_wind_leg_goes_direct_and_beating_leg_restores_awa():
    nav, helm = Navigator(NavigatorParams(mark_clearance=0.0)), FakeHelm()
    leg_down = Leg(index=1, x0=0.0, y0=2000.0, target=Mark(name="L", x=0.0, y=0.0))
    ev = nav.new_leg(leg_down, 0.0)
    assert [e.kind for e in ev] == ["new_leg"] and ev[0].values["leg"] == 1.0
    ev = run(nav, helm, [(0.0, dict(twa_deg=-40.0, x=10.0, y=1990.0, leg=leg_down))])
    assert nav.state == "direct" and "off-wind leg" in nav_events(ev, "direct")[0].detail
    psi = helm.requests("set_heading")[0][1]
    assert psi == pytest.approx(bearing_to(10.0, 1990.0, 0.0, 0.0))
    # round L: the next leg is a beat back to W; the boat is on port: AWA mode with awa_ref -22 deg
    leg_up = Leg(index=2, x0=0.0, y0=0.0, target=W)
    nav.new_leg(leg_up, 100.0)
    ev = run(nav, helm, [(100.0, dict(twa_deg=-150.0, x=-3.0, y=1.0, leg=leg_up))])
    assert nav.state == "beat" and nav_events(ev, "direct_off")
    assert helm.requests("set_awa_ref")[-1][1] == pytest.approx(-22.0 * DEG)

# --------------------------------------------------------------------------------------------------
# rule 7: overstood and passed marks
# --------------------------------------------------------------------------------------------------

#: (name, params, distance beyond the port layline [m], u [m/s], rule of the tack expected (None: no tack))
#: u = 2 m/s is 51 % of the target VMG: rule 4 holds a plain layline tack back
OVERSTOOD_CASES = [
    ("1 m beyond, recovering: the layline tack waits (rule 4)", {}, 1.0, 2.0, None),
    ("10.5 m beyond, recovering: overstood, tacks (rule 7)", {}, 10.5, 2.0, RULE_OVERSTOOD),
    ("10.5 m beyond, recovered: a plain layline tack (rule 3)", {}, 10.5, 4.0, RULE_LAYLINE),
    ("overstand_margin None: waits however far", dict(overstand_margin=None), 300.0, 2.0, None),
    ("the margin counts beyond layline_margin: 10.5 < 5 + 10 waits", dict(layline_margin=5.0), 10.5, 2.0, None),
    ("... 15.5 >= 5 + 10 tacks", dict(layline_margin=5.0), 15.5, 2.0, RULE_OVERSTOOD),
    ("margin 0: no waiting beyond the layline", dict(overstand_margin=0.0), 1.0, 2.0, RULE_OVERSTOOD),
]


@pytest.mark.parametrize("name, kw, d, u, rule", OVERSTOOD_CASES, ids=[c[0] for c in OVERSTOOD_CASES])
def test_overstood_layline_tack_does_not_wait_for_the_vmg(name, kw, d, u, rule):
    x, y = layline_point("port", 1000.0, d)
    nav, helm = Navigator(NavigatorParams(**kw)), FakeHelm()
    ev = run(nav, helm, [(0.0, dict(x=x, y=y, u=u))])
    assert tack_calls(helm) == int(rule is not None)
    if rule is None:
        sup = nav_events(ev, "suppressed")
        assert len(sup) == 1 and sup[0].values["rule"] == RULE_LAYLINE and "recovering: VMG 51 %" in sup[0].detail
        return
    e = nav_events(ev, "tack")[0]
    assert e.values["rule"] == rule and e.values["distance_to_layline"] == pytest.approx(d, abs=1e-6)
    if rule == RULE_OVERSTOOD:
        need = kw.get("layline_margin", 0.0) + kw.get("overstand_margin", 10.0)
        assert e.detail == (f"tack: overstood the port layline of W by {d:.1f} m >= {need:.1f} m, although "
                            f"recovering: VMG 51 % < 90 %")
        assert e.values["vmg_fraction"] == pytest.approx(2.0 * math.cos(BETA) / TARGET_VMG)
        assert e.values["overstand_margin"] == kw.get("overstand_margin", 10.0) and e.values["layline"] == -1.0


def test_overstood_tack_still_waits_for_the_tack_interval():
    x, y = layline_point("port", 1000.0, 30.0)
    nav, helm = Navigator(), FakeHelm()
    nav.note_tack_end(0.0)                                  # a tack ended at 0 s; slow boat
    ev = run(nav, helm, [(t, dict(x=x, y=y, u=2.0)) for t in (5.0, 6.0, 20.0)])
    assert tack_calls(helm) == 1 and nav_events(ev, "tack")[0].t == 20.0
    assert nav_events(ev, "tack")[0].values["rule"] == RULE_OVERSTOOD
    sup = nav_events(ev, "suppressed")
    assert len(sup) == 1 and "only 5.0 s since the last tack < 20 s" in sup[0].detail


def _wrong_side_steps(m=1.0):
    """W (port rounding) passed on the wrong side: the boat is 30 m to the left of it and 10 m beyond
    its gate line on starboard; it tacks, runs for the return point R = (50, 1950) (50 m behind the
    gate line, 50 m to the right of W), and once 30 m behind the gate line takes the mark again.
    ``m = -1``: the mirror image (x -> -x, starboard rounding)."""
    return [(0.0, dict(twa_deg=m * 40.0, x=m * -30.0, y=2010.0)),
            *[(t, dict(twa_deg=0.0, x=m * -28.0, y=2009.0, tacking=True)) for t in (1.0, 2.0, 3.0)],
            (4.0, dict(twa_deg=m * -40.0, x=m * -25.0, y=2008.0, tacking=False)),
            (5.0, dict(heading_deg=m * 127.0, x=m * 20.0, y=1970.0))]


def _wrong_side(m=1.0):
    mark = Mark(name="W", x=0.0, y=2000.0, rounding="port" if m > 0 else "starboard")
    leg = Leg(index=0, x0=0.0, y0=0.0, target=mark)
    nav, helm = Navigator(), FakeHelm(awa_ref=m * 22.0 * DEG)
    out, states = [], []
    for t, kw in _wrong_side_steps(m):
        kw = dict(kw)
        if "tacking" in kw:
            helm.tacking = kw.pop("tacking")
        out.append(nav.step(ctx(t, leg=leg, **kw), helm))
        states.append((nav.state, nav.returning))
    return out, states, helm


def test_mark_passed_on_the_wrong_side_is_sailed_back_round():
    steps, states, helm = _wrong_side()
    # t = 0: the latch, then rule 7's tack (the return point lies abaft the beam across the wind)
    assert [e.kind for e in nav_events(steps[0])] == ["return", "recovered", "tack"]
    ret, tack = nav_events(steps[0], "return")[0], nav_events(steps[0], "tack")[0]
    assert ret.detail == ("return: W passed on the wrong side (30 m off it), 10.0 m beyond its gate line: back round "
                          "it via a point 50 m behind it and 50 m to its right")
    assert ret.values["beyond_gate"] == pytest.approx(10.0) and ret.values["gate_offset"] == pytest.approx(-30.0)
    assert (ret.values["return_x"], ret.values["return_y"]) == pytest.approx((50.0, 1950.0))
    assert ret.values["rule"] == RULE_OVERSTOOD and states[0] == ("tacking", True)
    need = float(wrap_pi(0.0 - bearing_to(-30.0, 2010.0, 50.0, 1950.0)))         # -126.9 deg
    assert tack.values["rule"] == RULE_OVERSTOOD and tack.values["returning"] == 1.0
    assert tack.values["twa_needed"] == pytest.approx(need, abs=1e-12)
    assert tack.detail == ("tack: the return point of W lies abaft the beam across the wind (TWA -127 deg needed, "
                           "100 m away): tack to head for it")
    # t = 1..4: the tack; then on port: straight for R in heading mode (no mark clearance: R is no mark)
    assert all(not nav_events(e) for e in steps[1:4])
    d = nav_events(steps[4], "direct")
    assert len(d) == 1 and d[0].values["rule"] == RULE_DIRECT and states[4] == ("direct", True)
    assert helm.requests("set_heading")[0][1] == pytest.approx(bearing_to(-25.0, 2008.0, 50.0, 1950.0), abs=1e-12)
    # t = 5: 30 m behind the gate line (>= 25 m): the return is over; the mark is now well above the
    # run to R: back to AWA mode on port, to beat up through the gate on its right
    assert [e.kind for e in nav_events(steps[5])] == ["return_end", "direct_off"]
    end = nav_events(steps[5], "return_end")[0]
    assert end.values["beyond_gate"] == pytest.approx(-30.0) and states[5] == ("beat", False)
    assert end.detail == "return over: 30.0 m behind the gate line of W, rounding it again"
    assert helm.requests("set_awa_ref")[-1][1] == pytest.approx(-22.0 * DEG)
    assert tack_calls(helm) == 1


def test_wrong_side_return_mirror_symmetry():
    """The same return with the course reflected about the wind axis and the rounding swapped."""
    a, _, ha = _wrong_side(1.0)
    b, _, hb = _wrong_side(-1.0)
    odd = _ODD | {"return_x"}
    for ea, eb in zip(a, b):
        assert [(e.who, e.kind) for e in ea] == [(e.who, e.kind) for e in eb]
        for x, y in zip(ea, eb):
            assert set(x.values) == set(y.values)
            for k, v in x.values.items():
                w = -y.values[k] if k in odd else y.values[k]
                assert w == pytest.approx(v, abs=1e-9, nan_ok=True), (x.kind, k)
    assert [c[0] for c in ha.calls] == [c[0] for c in hb.calls]


def test_mark_passed_beyond_the_gate_radius_on_the_right_side_is_sailed_back_to():
    """Overstood so far that the boat passed W 300 m out, on the correct side but beyond the rounding
    gate's radius: the leg did not advance, so it comes back (R lies abaft the beam on starboard:
    straight for it)."""
    nav, helm = Navigator(), FakeHelm()
    ev = run(nav, helm, [(0.0, dict(twa_deg=40.0, x=300.0, y=2005.0))])
    ret = nav_events(ev, "return")
    assert len(ret) == 1 and "passed 300 m out on the rounding side, beyond the gate" in ret[0].detail
    assert nav.state == "direct" and tack_calls(helm) == 0
    assert helm.requests("set_heading")[0][1] == pytest.approx(bearing_to(300.0, 2005.0, 50.0, 1950.0), abs=1e-12)


def test_no_return_without_return_distance_or_for_a_finish_line():
    # return_distance None: the old navigator: nothing acts on a mark lying abaft the beam across the wind
    nav, helm = Navigator(NavigatorParams(return_distance=None)), FakeHelm()
    ev = run(nav, helm, [(t, dict(twa_deg=40.0, x=-30.0, y=2010.0)) for t in (0.0, 1.0)])
    assert not nav_events(ev, "return") and helm.calls == [] and not nav.returning
    # a finish line has no gate to be passed on the wrong side ('return'); beyond it outside an end is
    # the finish return (below), which return_distance None turns off too
    line = Leg(index=0, x0=0.0, y0=0.0, target=Line(name="F", x1=-100.0, y1=2000.0, x2=100.0, y2=2000.0))
    nav, helm = Navigator(NavigatorParams(return_distance=None)), FakeHelm()
    ev = run(nav, helm, [(0.0, dict(twa_deg=40.0, x=-300.0, y=2010.0, leg=line))])
    assert not nav_events(ev, "return") and not nav_events(ev, "finish_return") and not nav.returning
    # on the course side outside an end, or beyond the line between its ends: no return either
    for x, y in ((-300.0, 1990.0), (0.0, 2010.0)):
        nav, helm = Navigator(), FakeHelm()
        ev = run(nav, helm, [(0.0, dict(twa_deg=40.0, x=x, y=y, leg=line))])
        assert not nav_events(ev, "return") and not nav_events(ev, "finish_return") and not nav.returning


F_LEG = Leg(index=0, x0=0.0, y0=0.0, target=Line(name="F", x1=-100.0, y1=2000.0, x2=100.0, y2=2000.0))


@pytest.mark.parametrize("m", [1.0, -1.0])
def test_finish_line_passed_outside_an_end_is_sailed_back_round_it(m):
    """The finish line F (200 m, y = 2000, +1 = north) passed 200 m outside its west end (end 1): 10 m
    beyond the line on starboard, the boat latches the return, tacks for the return point
    R = (-150, 1950) abaft the beam across the wind (rule 7), runs for it in direct mode, and 26 m behind
    the line the return is over. Dead downwind on the wrong side of the wind for the line (starboard,
    the line needing port) it keeps heading for the line (a heading-mode gybe) instead of dropping back
    to AWA mode on starboard, until on port. ``m = -1``: the mirror image (east end, end 2)."""
    nav, helm = Navigator(), FakeHelm(awa_ref=m * 22.0 * DEG)
    ev0 = nav.step(ctx(0.0, twa_deg=m * 40.0, x=m * -300.0, y=2010.0, leg=F_LEG), helm)
    assert [e.kind for e in nav_events(ev0)] == ["finish_return", "recovered", "tack"]
    ret, tack = nav_events(ev0, "finish_return")[0], nav_events(ev0, "tack")[0]
    end = 1 if m > 0 else 2
    assert ret.detail == (f"finish return: passed F 200 m outside its end {end} ({m * -100:.0f}, 2000), 10.0 m beyond "
                          f"the line: back round that end via a point 50 m outside it and 50 m behind the line")
    v = ret.values
    assert (v["end"], v["rule"], v["return_distance"]) == (end, RULE_OVERSTOOD, 50.0)
    assert v["end_offset"] == pytest.approx(200.0) and v["beyond_line"] == pytest.approx(10.0)
    assert v["dist_to_end"] == pytest.approx(math.hypot(200.0, 10.0))
    assert (v["return_x"], v["return_y"]) == pytest.approx((m * -150.0, 1950.0))
    assert nav.returning and nav.state == "tacking"
    assert tack.values["rule"] == RULE_OVERSTOOD and tack.values["returning"] == 1.0
    assert tack.detail.startswith("tack: the return point of F lies abaft the beam across the wind")
    # the tack, then on port: straight for R (rule 6: bearing away to it)
    helm.tacking = True
    assert not nav_events(nav.step(ctx(1.0, twa_deg=0.0, x=m * -295.0, y=2008.0, leg=F_LEG), helm))
    helm.tacking = False
    ev4 = nav.step(ctx(4.0, twa_deg=m * -40.0, x=m * -280.0, y=2004.0, leg=F_LEG), helm)
    assert [e.kind for e in nav_events(ev4)] == ["direct"] and nav.state == "direct"
    assert helm.requests("set_heading")[-1][1] == pytest.approx(bearing_to(m * -280.0, 2004.0, m * -150.0, 1950.0),
                                                                abs=1e-12)
    # 26 m behind the line (>= 25 m): over; dead downwind on starboard (m = 1) while the line's centre needs
    # port: still direct, heading for the centre
    ev5 = nav.step(ctx(5.0, heading_deg=m * 182.0, x=m * -170.0, y=1974.0, leg=F_LEG), helm)
    assert [e.kind for e in nav_events(ev5)] == ["finish_return_end"]
    back = nav_events(ev5, "finish_return_end")[0]
    assert back.detail == f"finish return over: 26.0 m behind F, round its end {end}: to the line from the course side"
    assert back.values["beyond_line"] == pytest.approx(-26.0) and back.values["end"] == end
    assert not nav.returning and nav.state == "direct"
    assert helm.requests("set_heading")[-1][1] == pytest.approx(bearing_to(m * -170.0, 1974.0, 0.0, 2000.0), abs=1e-12)
    assert not helm.requests("set_awa_ref")
    # on port (the line's tack): the usual direct mode, which holds while the centre is above close-hauled
    ev6 = nav.step(ctx(6.0, heading_deg=m * 100.0, x=m * -160.0, y=1975.0, leg=F_LEG), helm)
    assert not nav_events(ev6, "direct_off") and nav.state == "direct" and not nav._rounding_end
    assert tack_calls(helm) == 1


def test_finish_return_without_the_end_rounding_hold_drops_to_awa_mode():
    """The hold is only for a finish return just over: a boat in direct mode for the finish line's centre
    from the wrong side of the wind otherwise leaves direct mode (rule 6's exit), as before."""
    nav, helm = Navigator(), FakeHelm()
    nav.step(ctx(0.0, twa_deg=-40.0, x=-280.0, y=1970.0, leg=F_LEG), helm)        # port, the centre fetched
    assert nav.state == "direct"
    ev = nav.step(ctx(1.0, heading_deg=182.0, x=-270.0, y=1968.0, leg=F_LEG), helm)
    assert [e.kind for e in nav_events(ev)] == ["direct_off"] and nav.state == "beat"


def test_new_leg_clears_the_return_latch():
    nav, helm = Navigator(), FakeHelm()
    run(nav, helm, [(0.0, dict(twa_deg=40.0, x=-30.0, y=2010.0))])
    assert nav.returning
    leg2 = Leg(index=1, x0=0.0, y0=2000.0, target=Mark(name="W2", x=0.0, y=4000.0))
    nav.new_leg(leg2, 1.0)
    assert not nav.returning


#: the wind from 030 (the leg to W, bearing 0, is still a beat); the boat 100 m east of W, 10 m below
#: its gate line: W bears -84 deg and needs TWA +114 deg, abaft the beam on the starboard side
_ABAFT = dict(twd_deg=30.0, x=100.0, y=1990.0)


@pytest.mark.parametrize("kw, rule", [({}, RULE_DIRECT), (dict(fetch_bear_away_angle=None), RULE_OVERSTOOD),
                                      (dict(fetch_bear_away_angle=None, return_distance=None), None)])
def test_mark_abaft_the_beam_on_this_side_is_sailed_for(kw, rule):
    nav, helm = Navigator(NavigatorParams(mark_clearance=0.0, **kw)), FakeHelm()
    ev = run(nav, helm, [(0.0, dict(twa_deg=40.0, **_ABAFT))])
    d = nav_events(ev, "direct")
    assert len(d) == int(rule is not None) and tack_calls(helm) == 0 and not nav.returning
    if rule is not None:
        assert d[0].values["rule"] == rule and nav.state == "direct"
        assert helm.requests("set_heading")[0][1] == pytest.approx(bearing_to(100.0, 1990.0, 0.0, 2000.0), abs=1e-12)
    if rule == RULE_OVERSTOOD:
        assert d[0].detail.startswith("direct: the target lies abaft the beam (TWA 114 deg needed)")


def test_mark_abaft_the_beam_across_the_wind_tacks_after_the_interval():
    nav, helm = Navigator(), FakeHelm(awa_ref=-22.0 * DEG)
    nav.note_tack_end(0.0)
    ev = run(nav, helm, [(t, dict(twa_deg=-40.0, u=2.0, **_ABAFT)) for t in (5.0, 6.0, 20.0)])
    sup = nav_events(ev, "suppressed")
    assert len(sup) == 1 and sup[0].values["rule"] == RULE_OVERSTOOD
    assert sup[0].detail.startswith("W lies abaft the beam across the wind (TWA 111 deg needed, 100 m away)")
    assert sup[0].detail.endswith("but only 5.0 s since the last tack < 20 s")
    tacks = nav_events(ev, "tack")
    assert tack_calls(helm) == 1 and tacks[0].t == 20.0 and tacks[0].values["rule"] == RULE_OVERSTOOD
    assert tacks[0].values["returning"] == 0.0         # not past the gate line: no return latch


# --------------------------------------------------------------------------------------------------
# legs
# --------------------------------------------------------------------------------------------------


def test_new_leg_resets_references_and_episodes():
    nav, helm = Navigator(), FakeHelm()
    settle(nav, helm, x=0.0, y=W.y - 120.0)
    assert nav.twd_ref is not None
    leg2 = Leg(index=1, x0=0.0, y0=2000.0, target=Mark(name="W2", x=0.0, y=4000.0))
    ev = nav.new_leg(leg2, 11.0)
    assert ev[0].kind == "new_leg" and ev[0].detail.startswith("new leg 1: W -> W2")
    assert ev[0].values["length"] == pytest.approx(2000.0) and ev[0].values["detected"] == 0.0
    assert nav.twd_ref is None and nav.leg == leg2
    ev = settle(nav, helm, t0=11.0, x=0.0, y=4000.0 - 120.0, leg=leg2)
    assert len(nav_events(ev, "approach")) == 1 and len(nav_events(ev, "reference")) == 1
    assert nav_events(ev, "reference")[0].t == 21.0


def test_a_leg_change_without_new_leg_is_detected():
    nav, helm = Navigator(), FakeHelm()
    settle(nav, helm)
    leg2 = Leg(index=1, x0=0.0, y0=2000.0, target=Line(name="F", x1=-200.0, y1=4000.0, x2=200.0, y2=4000.0))
    ev = run(nav, helm, [(11.0, dict(leg=leg2))])
    nl = nav_events(ev, "new_leg")
    assert len(nl) == 1 and nl[0].values["detected"] == 1.0 and "(detected)" in nl[0].detail
    assert nav.twd_ref is None


# --------------------------------------------------------------------------------------------------
# mirror symmetry
# --------------------------------------------------------------------------------------------------


def _mirror_leg(leg: Leg) -> Leg:
    tg = leg.target
    if isinstance(tg, Mark):
        tgt = Mark(name=tg.name, x=-tg.x, y=tg.y, rounding="starboard" if tg.rounding == "port" else "port")
    else:
        tgt = Line(name=tg.name, x1=-tg.x1, y1=tg.y1, x2=-tg.x2, y2=tg.y2)
    return Leg(index=leg.index, x0=-leg.x0, y0=leg.y0, target=tgt, bound=leg.bound)


#: values that change sign under the reflection x -> -x (about the wind axis, twd = 0)
_ODD = {"tack", "twd", "twd_ref", "twd_filtered", "heading", "heading_ref", "twa", "twa_needed", "lateral_offset",
        "layline", "favoured", "awa_ref"}


def _scenario(mirror: bool):
    """A beat with a header tack, a slow recovery, a lift, a layline tack and the approach: every
    quantity reflected about the wind axis when ``mirror``."""
    m = -1.0 if mirror else 1.0
    leg = Leg(index=0, x0=0.0, y0=0.0, target=W, bound=600.0)
    leg = _mirror_leg(leg) if mirror else leg
    nav, helm = Navigator(NavigatorParams(min_tack_interval=5.0)), FakeHelm(awa_ref=m * 22.0 * DEG)
    xl, yl = layline_point("port", 900.0, 2.0)
    steps = []
    for t in range(11):
        steps.append((t, dict(twa_deg=40.0, x=-10.0 * t, y=30.0 * t)))
    steps.append((11, dict(twa_deg=40.0, twd_deg=-7.0, x=-110.0, y=330.0)))                 # header tack
    steps += [(t, dict(twa_deg=0.0, twd_deg=-7.0, x=-110.0, y=340.0, tacking=True)) for t in (12, 13)]
    steps += [(t, dict(twa_deg=-40.0, twd_deg=-7.0, x=-100.0, y=350.0, u=2.0, tacking=False)) for t in range(14, 30)]
    steps += [(t, dict(twa_deg=-40.0, twd_deg=0.0, x=-90.0, y=360.0, u=2.0)) for t in range(30, 33)]  # suppressed
    steps += [(33, dict(twa_deg=-40.0, twd_deg=0.0, x=-90.0, y=360.0, u=4.0))]                       # recovered, tack
    steps += [(t, dict(twa_deg=0.0, x=-90.0, y=370.0, tacking=True)) for t in (34, 35)]
    steps += [(t, dict(twa_deg=40.0, twd_deg=3.0, x=-80.0, y=380.0, tacking=False)) for t in range(36, 50)]  # lift
    steps += [(50, dict(twa_deg=40.0, x=xl, y=yl))]                                                   # layline tack
    steps += [(51, dict(twa_deg=0.0, x=xl, y=yl, tacking=True)), (52, dict(twa_deg=-40.0, x=xl, y=yl, tacking=False))]
    steps += [(53, dict(twa_deg=-40.0, **_towards(120.0, 40.0))), (54, dict(twa_deg=-40.0, **_towards(40.0, 45.0)))]
    out = []
    for t, kw in steps:
        kw = dict(kw)
        if "tacking" in kw:
            helm.tacking = kw.pop("tacking")
        for k in ("twa_deg", "twd_deg", "x", "heading_deg"):
            if k in kw:
                kw[k] = m * kw[k]
        out += nav.step(ctx(t, leg=leg, **kw), helm)
    return out, helm.calls, nav


def test_mirror_symmetry_same_decisions_with_tacks_swapped():
    ev, calls, nav = _scenario(False)
    evm, callsm, navm = _scenario(True)
    kinds = [(e.t, e.who, e.kind) for e in ev]
    assert kinds == [(e.t, e.who, e.kind) for e in evm]
    # the scenario exercises the rules it is meant to
    nk = [e.kind for e in ev if e.who == "navigator"]
    for k in ("recovered", "reference", "tack", "suppressed", "approach", "direct"):
        assert k in nk, k
    assert [e.values["rule"] for e in ev if e.kind == "tack"] == [RULE_HEADER, RULE_HEADER, RULE_LAYLINE]
    for a, b in zip(ev, evm):
        assert set(a.values) == set(b.values)
        for k, v in a.values.items():
            w = -b.values[k] if k in _ODD else b.values[k]
            assert w == pytest.approx(v, abs=1e-9, nan_ok=True), (a.kind, k)
    assert [c[0] for c in calls] == [c[0] for c in callsm]
    for c, cm in zip(calls, callsm):
        if c[0] in ("set_heading", "set_awa_ref"):
            assert cm[1] == pytest.approx(-c[1], abs=1e-9)
    assert nav.state == navm.state == "direct"


def test_recovery_timeout_from_a_slow_start():
    """The race starts in the recovering state; the timeout runs from the first step."""
    nav, helm = Navigator(NavigatorParams(recovery_timeout=30.0)), FakeHelm()
    x, y = layline_point("port", 1000.0, 1.0)
    run(nav, helm, [(t, dict(x=x, y=y, u=2.0)) for t in range(5, 35)])
    assert tack_calls(helm) == 0 and nav.recovering
    ev = run(nav, helm, [(35.0, dict(x=x, y=y, u=2.0))])
    assert [e.kind for e in nav_events(ev)] == ["recovered", "tack"] and "since the start" in ev[0].detail


def _one_decision(mirror, x, y, twa, shift, u, bound):
    m = -1.0 if mirror else 1.0
    leg = Leg(index=0, x0=0.0, y0=0.0, target=W, bound=bound)
    leg = _mirror_leg(leg) if mirror else leg
    nav, helm = Navigator(), FakeHelm(awa_ref=math.copysign(22.0 * DEG, m * twa))
    ev = settle(nav, helm, x=m * x, y=y, twa_deg=m * twa, leg=leg)
    ev += run(nav, helm, [(11.0, dict(x=m * x, y=y, twa_deg=m * twa, twd_deg=m * shift, u=u, leg=leg))])
    return ev, helm.calls


@settings(max_examples=60, deadline=None)
@given(x=st.floats(-900.0, 900.0), y=st.floats(0.0, 1990.0), twa=st.sampled_from([-45.0, -38.0, 38.0, 45.0]),
       shift=st.floats(-12.0, 12.0), u=st.sampled_from([2.0, 4.0]), bound=st.sampled_from([None, 300.0]))
def test_mirror_symmetry_property(x, y, twa, shift, u, bound):
    """Any single situation and its reflection about the wind axis: the same decisions and numbers."""
    ev, calls = _one_decision(False, x, y, twa, shift, u, bound)
    evm, callsm = _one_decision(True, x, y, twa, shift, u, bound)
    assert [(e.t, e.who, e.kind) for e in ev] == [(e.t, e.who, e.kind) for e in evm]
    for a, b in zip(ev, evm):
        for k, v in a.values.items():
            w = -b.values[k] if k in _ODD else b.values[k]
            assert w == pytest.approx(v, abs=1e-6, nan_ok=True), (a.kind, k)
    assert [c[0] for c in calls] == [c[0] for c in callsm]


# --------------------------------------------------------------------------------------------------
# closed loop with the real helmsman (kinematic boat, no physics)
# --------------------------------------------------------------------------------------------------


def _race(threshold_deg, *, bound=None, t_end=1500.0, dt=0.2):
    """A 2 km beat to W (port rounding) in the paper's oscillating wind (+-15 deg, 320 s, section 7)
    with the real Helmsman steering a kinematic boat: dpsi/dt = k delta u, no leeway, speed relaxing
    (8 s) towards 4 m/s scaled down when pinching below |twa| 40 deg or head to wind."""
    from racelab.course import passed_mark
    from racelab.crew import Helmsman

    leg = Leg(index=0, x0=0.0, y0=0.0, target=W, bound=bound)
    helm, nav = Helmsman(), Navigator(NavigatorParams(header_threshold=threshold_deg * DEG))
    x = y = t = r = rudder = 0.0
    psi, u, events = -40.0 * DEG, 4.0, []
    while t < t_end:
        twd = 15.0 * DEG * math.sin(2.0 * math.pi * t / 320.0)
        twa = float(wrap_pi(twd - psi))
        u += (4.0 * max(0.0, min(1.0, (abs(twa) - 15.0 * DEG) / (25.0 * DEG))) - u) * dt / 8.0
        ax, ay = 5.0 * math.cos(twa) + u, 5.0 * math.sin(twa)
        o = Observation(t=t, heading=float(wrap_pi(psi)), heel=0.0, u=u, v=0.0, yaw_rate=r, roll_rate=0.0, sog=u,
                        tws=5.0, twd=twd, twa=twa, aws=math.hypot(ax, ay), awa=math.atan2(ay, ax), rudder=rudder)
        events += nav.step(NavContext(obs=o, x=x, y=y, leg=leg, course=None, beat_angle=BETA,
                                      target_vmg=4.0 * math.cos(BETA), boat_length=10.0), helm)
        rudder, ev = helm.step(o, dt)
        events += ev
        r = 0.25 * rudder * u
        psi += r * dt
        x0, y0 = x, y
        x, y, t = x + u * math.sin(psi) * dt, y + u * math.cos(psi) * dt, round(t + dt, 9)
        if passed_mark(W, leg.bearing, x0, y0, x, y, radius=100.0).passed:
            return t, events
    return math.nan, events


@pytest.mark.parametrize("threshold_deg", [5.0, 10.0])
def test_closed_loop_beat_with_the_real_helmsman(threshold_deg):
    t_round, ev = _race(threshold_deg, bound=400.0)
    assert math.isfinite(t_round), "the boat reaches W"
    tacks = nav_events(ev, "tack")
    starts = [e for e in ev if e.kind == "tack_start"]
    assert len(tacks) == len(starts) >= 2, "every navigator tack is one helm tack"
    assert not [e for e in ev if e.kind == "request_rejected"]
    for e in tacks:
        if e.values["rule"] == RULE_HEADER:
            assert e.values["header"] >= threshold_deg * DEG
    # no floods: a handful of navigator events per tack, not one per step
    assert len(nav_events(ev)) < 8 * (len(tacks) + 2)


# --------------------------------------------------------------------------------------------------
# the downwind strategy (racelab's): run angle, downwind laylines, headers, bounds, near the mark
# --------------------------------------------------------------------------------------------------
#
# The run from W (0, 2000) to L at the origin (port rounding; no mark clearance), the wind from the
# north, the VPP run angle 150 deg: on starboard the boat heads twd - 150 deg (210 deg), on port
# twd + 150 deg. The port-gybe layline of L is the line through L at heading 150 deg (the heading a
# port boat fetches L on), i.e. the points L - k (sin 150, cos 150); the starboard one mirrors it.

RUN = 150.0 * DEG
L_MARK = Mark(name="L", x=0.0, y=0.0, rounding="port")
LEG_RUN = Leg(index=1, x0=0.0, y0=2000.0, target=L_MARK)
DW = dict(mark_clearance=0.0)


def dctx(t, twa_deg=150.0, *, run=RUN, **kw) -> NavContext:
    kw.setdefault("leg", LEG_RUN)
    return ctx(t, twa_deg, **kw)._replace(run_angle=run)


def drun(nav, helm, steps):
    out: list[Event] = []
    for t, kw in steps:
        out += nav.step(dctx(t, **kw), helm)
    return out


def dw_layline_point(gybe, k, d, twd=0.0):
    """A point k [m] up the ``gybe`` layline of L from L, moved d [m] beyond it (away from the course
    axis: the side from which the boat on the other gybe has overstood it)."""
    o = 1.0 if gybe == "starboard" else -1.0
    h = twd - o * RUN                                 # the heading that fetches L on that gybe
    lx, ly = -k * math.sin(h), -k * math.cos(h)
    nx, ny = -o * math.cos(h), o * math.sin(h)        # the normal pointing away from the axis
    return lx + d * nx, ly + d * ny


BAD_DOWNWIND_PARAMS = [("downwind", 1), ("downwind", "yes"), ("gybe_header_threshold", 0.0),
                       ("gybe_header_threshold", 2.0), ("downwind_layline_margin", math.nan),
                       ("downwind_layline_margin", 2000.0), ("min_gybe_interval", -1.0)]


@pytest.mark.parametrize("name, value", BAD_DOWNWIND_PARAMS)
def test_downwind_params_are_validated(name, value):
    with pytest.raises(ConfigError) as e:
        NavigatorParams(**{name: value})
    assert name in str(e.value)


def test_run_angle_out_of_range_is_an_error():
    nav, helm = Navigator(NavigatorParams(**DW)), FakeHelm()
    with pytest.raises(ConfigError, match="run_angle"):
        nav.step(dctx(0.0, x=100.0, y=1500.0, run=80.0 * DEG), helm)


@pytest.mark.parametrize("x, gybe", [(100.0, 1), (-100.0, -1)])
def test_run_entry_sails_the_run_angle_on_the_gybe_closer_to_the_mark(x, gybe):
    """L 176 deg off the wind, deeper than the run angle: heading mode at TWA 150 deg on the gybe whose
    heading points closer to L (the side L lies on), not straight at L."""
    nav, helm = Navigator(NavigatorParams(**DW)), FakeHelm()
    ev = drun(nav, helm, [(0.0, dict(twa_deg=-150.0 * gybe, x=x, y=1500.0))])   # on the other gybe now
    run_ev = nav_events(ev, "run")
    assert nav.state == "run" and len(run_ev) == 1 and run_ev[0].values["rule"] == 8.0
    assert run_ev[0].values["gybe"] == gybe and "deeper than the run angle 150.0 deg" in run_ev[0].detail
    assert helm.requests("set_heading")[-1][1] == pytest.approx(float(wrap_pi(-gybe * RUN)))
    # the heading then follows the wind at the run angle (re-sent past direct_heading_tolerance)
    drun(nav, helm, [(1.0, dict(twa_deg=150.0 * gybe, twd_deg=3.0, x=x, y=1490.0))])
    assert helm.requests("set_heading")[-1][1] == pytest.approx(float(wrap_pi(3.0 * DEG - gybe * RUN)))


@pytest.mark.parametrize("params, run", [(dict(downwind=False), RUN), ({}, math.nan), ({}, math.pi)])
def test_without_a_downwind_strategy_the_run_is_sailed_straight_at_the_mark(params, run):
    nav, helm = Navigator(NavigatorParams(**DW, **params)), FakeHelm()
    drun(nav, helm, [(0.0, dict(x=100.0, y=1500.0, run=run))])
    assert nav.state == "direct"
    assert helm.requests("set_heading")[-1][1] == pytest.approx(bearing_to(100.0, 1500.0, 0.0, 0.0))


#: (case, params, d beyond the port-gybe layline [m], gybe expected)
DW_LAYLINE_CASES = [
    ("5 m beyond < margin 10 m: hold on", {}, 5.0, False),
    ("12 m beyond >= margin 10 m: gybe", {}, 12.0, True),
    ("margin 0: 1 m beyond gybes", dict(downwind_layline_margin=0.0), 1.0, True),
    ("margin -20 m: gybe 15 m short of the layline", dict(downwind_layline_margin=-20.0), -15.0, True),
]


@pytest.mark.parametrize("case, params, d, gybes", DW_LAYLINE_CASES, ids=[c[0] for c in DW_LAYLINE_CASES])
def test_downwind_layline_gybe(case, params, d, gybes):
    nav, helm = Navigator(NavigatorParams(**DW, **params)), FakeHelm()
    drun(nav, helm, [(0.0, dict(x=100.0, y=1500.0))])           # run on starboard
    assert nav.state == "run" and nav._gybe_side == 1
    x, y = dw_layline_point("port", 1000.0, d)
    ev = drun(nav, helm, [(1.0, dict(x=x, y=y))])
    g = nav_events(ev, "gybe")
    if not gybes:
        assert not g and nav.state == "run"
        return
    assert len(g) == 1 and g[0].values["rule"] == RULE_LAYLINE and g[0].values["layline"] == -1.0
    assert g[0].values["distance_to_layline"] == pytest.approx(d, abs=1e-6)
    assert g[0].detail.startswith("gybe: downwind port layline of L reached")
    assert nav.state == "gybing" and nav.gybes == 1
    assert helm.requests("set_heading")[-1][1] == pytest.approx(RUN)      # port gybe: twd + 150 deg


def test_gybing_waits_for_the_new_gybe_then_the_interval_gates_the_next():
    nav, helm = Navigator(NavigatorParams(**DW)), FakeHelm()
    drun(nav, helm, [(0.0, dict(x=100.0, y=1500.0))])
    x, y = dw_layline_point("port", 1000.0, 12.0)
    drun(nav, helm, [(1.0, dict(x=x, y=y))])
    n = len(helm.calls)
    drun(nav, helm, [(2.0, dict(twa_deg=170.0, x=x, y=y))])     # still on starboard: turning
    assert nav.state == "gybing" and len(helm.calls) == n
    drun(nav, helm, [(3.0, dict(twa_deg=-150.0, x=-100.0, y=1400.0))])   # on port: the gybe is over
    assert nav.state == "run" and nav._gybe_side == -1
    # 10 s later beyond the starboard-gybe layline: the gybe back waits for min_gybe_interval
    x2, y2 = dw_layline_point("starboard", 800.0, 15.0)
    ev = drun(nav, helm, [(11.0, dict(twa_deg=-150.0, x=x2, y=y2)), (12.0, dict(twa_deg=-150.0, x=x2, y=y2))])
    sup = nav_events(ev, "suppressed")
    assert len(sup) == 1 and "only 10.0 s since the last gybe < 20 s" in sup[0].detail   # once per episode
    assert not nav_events(ev, "gybe")
    ev = drun(nav, helm, [(21.0, dict(twa_deg=-150.0, x=x2, y=y2))])
    assert nav_events(ev, "gybe") and nav.gybes == 2


def test_a_gybe_that_never_crosses_times_out_after_the_interval():
    nav, helm = Navigator(NavigatorParams(**DW, min_gybe_interval=20.0)), FakeHelm()
    drun(nav, helm, [(0.0, dict(x=100.0, y=1500.0))])
    x, y = dw_layline_point("port", 1000.0, 12.0)
    drun(nav, helm, [(1.0, dict(x=x, y=y)), (20.0, dict(x=x, y=y))])
    assert nav.state == "gybing"
    drun(nav, helm, [(21.0, dict(x=x, y=y))])
    assert nav.state != "gybing"


#: (case, gybe, twd shift [deg], gybe expected): downwind, the shift that makes the boat head up (away
#: from L) is a header: on starboard the wind veering (D > 0), on port backing; the opposite of upwind
DW_HEADER_CASES = [
    ("starboard, veer 5.1: header, gybe", 1, 5.1, True),
    ("starboard, veer 4.9: below the threshold", 1, 4.9, False),
    ("starboard, back 8: a downwind lift", 1, -8.0, False),
    ("port, back 5.1: header, gybe", -1, -5.1, True),
    ("port, veer 8: a downwind lift", -1, 8.0, False),
]


@pytest.mark.parametrize("case, gybe, shift, gybes", DW_HEADER_CASES, ids=[c[0] for c in DW_HEADER_CASES])
def test_downwind_header_gybe(case, gybe, shift, gybes):
    nav, helm = Navigator(NavigatorParams(**DW)), FakeHelm()
    x = 100.0 * gybe
    drun(nav, helm, [(float(t), dict(twa_deg=150.0 * gybe, x=x, y=1500.0)) for t in range(11)])
    assert nav.state == "run" and nav.twd_ref == pytest.approx(0.0)
    ev = drun(nav, helm, [(11.0, dict(twa_deg=150.0 * gybe, twd_deg=shift, x=x, y=1490.0))])
    g = nav_events(ev, "gybe")
    assert bool(g) == gybes
    if gybes:
        assert g[0].values["rule"] == RULE_HEADER and g[0].values["header"] == pytest.approx(abs(shift) * DEG)
        assert g[0].detail.startswith(f"gybe: header {abs(shift):.1f} deg >= 5.0 deg")
        assert helm.requests("set_heading")[-1][1] == pytest.approx(float(wrap_pi(shift * DEG + gybe * RUN)))
    # the downwind header is the negative of the upwind one (which rule 2 would tack on)
    assert -nav.header == pytest.approx(gybe * shift * DEG) or gybes


def test_downwind_header_geometry_the_boat_points_further_from_the_mark():
    """Holding TWA 150 deg the heading is twd - s 150 deg; a downwind header (-header > 0) turns it
    away from L (bearing 180 deg from straight upwind of it), a downwind lift towards it."""
    for s in (1, -1):
        for d in (-6.0, 6.0):
            before = abs(float(wrap_pi(math.pi - (0.0 - s * RUN))))
            after = abs(float(wrap_pi(math.pi - (d * DEG - s * RUN))))
            downwind_header = s * d * DEG                # = -(upwind header) = s wrap(twd - twd_ref)
            assert (after > before) == (downwind_header > 0.0)


def test_max_lift_reference_follows_the_downwind_lifts():
    nav, helm = Navigator(NavigatorParams(**DW, shift_reference="max_lift")), FakeHelm()
    drun(nav, helm, [(float(t), dict(x=100.0, y=1500.0)) for t in range(11)])
    ev = drun(nav, helm, [(11.0, dict(twd_deg=-4.0, x=100.0, y=1500.0))])    # backing: a lift on starboard
    assert not nav_events(ev, "gybe") and nav.twd_ref == pytest.approx(-4.0 * DEG)
    ev = drun(nav, helm, [(12.0, dict(twd_deg=1.5, x=100.0, y=1500.0))])     # 5.5 deg header from the best
    assert nav_events(ev, "gybe")[0].values["header"] == pytest.approx(5.5 * DEG)


def test_downwind_bounds_gybe_heading_out_and_hold_a_header_heading_in():
    leg = Leg(index=1, x0=0.0, y0=2000.0, target=L_MARK, bound=200.0)
    # on starboard (heading 210 deg: to the west) 250 m west of the axis: heading further out -> gybe
    nav, helm = Navigator(NavigatorParams(**DW)), FakeHelm()
    ev = drun(nav, helm, [(0.0, dict(x=-250.0, y=1500.0, leg=leg))])
    assert nav.state == "run" and nav._gybe_side == -1              # L lies to port: port gybe first
    nav2, helm2 = Navigator(NavigatorParams(**DW)), FakeHelm()
    drun(nav2, helm2, [(0.0, dict(x=100.0, y=1500.0, leg=leg))])    # starboard
    ev = drun(nav2, helm2, [(1.0, dict(x=-250.0, y=1500.0, leg=leg))])
    g = nav_events(ev, "gybe")
    assert len(g) == 1 and g[0].values["rule"] == RULE_BOUND and "outside bound 250.0 m > 200 m" in g[0].detail
    # on port 250 m west, heading back in: 'bound' status; a downwind header is held (gybing heads out)
    nav3, helm3 = Navigator(NavigatorParams(**DW)), FakeHelm()
    ev = drun(nav3, helm3, [(float(t), dict(twa_deg=-150.0, x=-250.0, y=1500.0, leg=leg)) for t in range(11)])
    assert nav3.state == "run" and nav_events(ev, "bound")
    ev = drun(nav3, helm3, [(11.0, dict(twa_deg=-150.0, twd_deg=-6.0, x=-250.0, y=1495.0, leg=leg))])
    hold = nav_events(ev, "hold")
    assert len(hold) == 1 and "gybing would head further out of bounds" in hold[0].detail
    assert not nav_events(ev, "gybe")


@pytest.mark.parametrize("pos, why", [((10.0, 40.0), "within 50 m of the target on the run"),
                                      ((450.0, 700.0), "fetching on starboard")])
def test_run_hands_over_to_direct_near_the_mark_or_when_fetching(pos, why):
    """Within direct_distance, or when L needs no more than the run angle on this gybe, rule 6 takes
    over (heading straight at L); deeper again by direct_exit_tolerance: back to the run."""
    nav, helm = Navigator(NavigatorParams(**DW)), FakeHelm()
    drun(nav, helm, [(0.0, dict(x=100.0, y=1500.0))])
    ev = drun(nav, helm, [(1.0, dict(x=pos[0], y=pos[1]))])
    d = nav_events(ev, "direct")
    assert nav.state == "direct" and len(d) == 1 and why in d[0].detail and d[0].values["rule"] == RULE_DIRECT
    assert helm.requests("set_heading")[-1][1] == pytest.approx(bearing_to(pos[0], pos[1], 0.0, 0.0))
    if why.startswith("fetching"):
        # a shift puts L 2 deg deeper than the run angle: stay direct (hysteresis 3 deg); 4 deg: run
        b = bearing_to(pos[0], pos[1], 0.0, 0.0)
        for k, (deeper, state) in enumerate([(2.0, "direct"), (4.0, "run")]):
            twd = float(wrap_pi(b + RUN + deeper * DEG))       # twa_needed = twd - b = 150 + deeper
            drun(nav, helm, [(2.0 + k, dict(x=pos[0], y=pos[1], twd_deg=math.degrees(twd)))])
            assert nav.state == state


def test_new_downwind_leg_from_direct_mode_enters_the_run():
    """Rounding W in direct mode, the next leg is the run: the run state replaces direct mode."""
    nav, helm = Navigator(NavigatorParams(**DW)), FakeHelm(mode="heading")
    drun(nav, helm, [(0.0, dict(twa_deg=100.0, x=5.0, y=1999.0, leg=LEG))])
    assert nav.state == "direct"
    nav.new_leg(LEG_RUN, 1.0)
    ev = drun(nav, helm, [(1.0, dict(twa_deg=120.0, x=5.0, y=1990.0))])
    assert nav.state == "run" and nav_events(ev, "run")


@settings(max_examples=60, deadline=None)
@given(x=st.floats(-600.0, 600.0), y=st.floats(100.0, 1900.0), twd=st.floats(-20.0, 20.0),
       twa=st.sampled_from([140.0, 150.0, 160.0]))
def test_downwind_decisions_mirror_about_the_wind_axis(x, y, twd, twa):
    """Reflecting the situation about the wind axis (x -> -x, twd -> -twd, twa -> -twa, a starboard
    rounding) gives the mirrored decisions: the same kinds and numbers, swapped gybes."""
    def go(sign):
        leg = Leg(index=1, x0=0.0, y0=2000.0, target=Mark(name="L", x=0.0, y=0.0,
                                                          rounding="port" if sign > 0 else "starboard"))
        nav, helm = Navigator(NavigatorParams(**DW)), FakeHelm()
        ev = drun(nav, helm, [(0.0, dict(twa_deg=sign * twa, twd_deg=sign * twd, x=sign * x, y=y, leg=leg)),
                              (1.0, dict(twa_deg=sign * twa, twd_deg=sign * twd, x=sign * 0.9 * x, y=y - 20.0, leg=leg))])
        return [(e.kind, e.values.get("gybe")) for e in nav_events(ev)], nav.state, [c[1] for c in helm.requests("set_heading")]
    assume(abs(x) > 1.0)            # dead downwind of L (TWA needed +-180 deg) the tie goes to starboard
    a, b = go(1.0), go(-1.0)
    assert [k for k, _ in a[0]] == [k for k, _ in b[0]] and a[1] == b[1]
    assert all((ga is None and gb is None) or ga == -gb for (_, ga), (_, gb) in zip(a[0], b[0]))
    assert a[2] == pytest.approx([-h for h in b[2]], abs=1e-9)


def test_direct_mode_steers_the_heading_whose_course_makes_good_the_aim_bearing():
    """Rule 6's direct mode allows for leeway: the heading it sends is the aim bearing minus the drift angle
    atan2(v, u), so that the course through the water (heading + drift) points at the aim. Close-hauled on
    starboard a boat drifts to port (v < 0): it heads above the aim. Nearly stopped (u < 0.5 m/s) it
    steers the bearing itself. The compiled crew computes the same number."""
    from racelab.crew import fleet_kernels as K
    from racelab.crew.navigator import LEEWAY_MIN_U, direct_heading
    aim = math.radians(300.0)
    for u, v in ((4.0, -0.5), (4.0, 0.5), (2.0, -0.3), (5.0, 0.0)):
        h = direct_heading(aim, u, v)
        assert wrap_pi(h + math.atan2(v, u) - aim) == pytest.approx(0.0, abs=1e-12)
        assert K.direct_heading(aim, u, v) == h
    assert wrap_pi(direct_heading(aim, 4.0, -0.5) - aim) > 0.0          # drifting to port: heads to starboard of it
    assert direct_heading(aim, 0.5 * LEEWAY_MIN_U, -0.3) == aim
    assert K.direct_heading(aim, 0.5 * LEEWAY_MIN_U, -0.3) == aim
