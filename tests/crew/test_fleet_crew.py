"""The compiled fleet crew (racelab.crew.fleet) against the Python crews it ports, piece by piece."""

from __future__ import annotations

import math

import numpy as np
import pytest

from racelab.crew import fleet_kernels as K
from racelab.crew.base import WHO, Observation
from racelab.crew.fleet import EVENT_TABLE
from racelab.crew.helmsman import Helmsman, HelmsmanParams, target_twa
from racelab.units import wrap_pi


def test_angle_helpers_equal_the_reference():
    rng = np.random.default_rng(0)
    for a in np.concatenate([rng.uniform(-20, 20, 500), [math.pi, -math.pi, 3 * math.pi, 0.0]]):
        assert K.wrap(a) == wrap_pi(float(a))
    # the IEEE remainder from fmod: exact, except the round-half-even choice at exact ties (+-pi)
    for a in np.concatenate([rng.uniform(-20, 20, 500), [0.0, 1e-300, -7.0]]):
        assert K.remainder_2pi(a) == math.remainder(a, 2 * math.pi)


def test_interp_equals_numpy():
    xp = np.array([0.0, 0.08, 0.25, 0.5, 0.8, 1.0])
    fp = np.array([0.25, 0.6, 0.6, 0.35, 0.2, 0.0])
    for x in np.concatenate([np.linspace(-0.5, 1.5, 201), xp]):
        assert K.np_interp(x, xp, fp, xp.size) == np.interp(x, xp, fp)


def test_target_twa_equals_the_helmsman():
    for args in [(0.38, 5.0, 4.2, -0.2), (-0.38, 5.0, 4.2, 0.2), (0.7, 2.0, 6.0, 0.0), (0.3, 0.0, 1.0, 0.0)]:
        a, b = K.target_twa(*args), target_twa(*args)
        assert (math.isnan(a) and math.isnan(b)) or a == b


def test_every_event_code_has_a_known_speaker():
    for code, (who, kind, keys, fmt) in EVENT_TABLE.items():
        assert (who in WHO or who == "race") and kind and len(keys) <= K.NV, code


def _helm_arrays(p: HelmsmanParams, awa_ref: float):
    fp = np.zeros((1, K.NFP))
    ip = np.zeros((1, K.NIP), dtype=np.int64)
    fs = np.full((1, K.NFS), np.nan)
    is_ = np.zeros((1, K.NIS), dtype=np.int64)
    f = fp[0]
    f[K.FP_KP], f[K.FP_KI], f[K.FP_KD] = p.kp, p.ki, p.kd
    f[K.FP_OW_KP], f[K.FP_OW_KI], f[K.FP_OW_KD] = p.off_wind_gains.kp, p.off_wind_gains.ki, p.off_wind_gains.kd
    f[K.FP_HD_KP], f[K.FP_HD_KI], f[K.FP_HD_KD] = p.heading_gains.kp, p.heading_gains.ki, p.heading_gains.kd
    f[K.FP_OFF_WIND_AWA], f[K.FP_MAX_RUDDER], f[K.FP_RUDDER_RATE] = p.off_wind_awa, p.max_rudder, p.rudder_rate
    f[K.FP_INTEGRAL_LIMIT], f[K.FP_INTEGRAL_BAND] = p.integral_limit, p.integral_band
    f[K.FP_SWITCH_TOL], f[K.FP_TACK_END_AWA] = p.switch_tolerance, p.tack_end_awa
    f[K.FP_TACK_END_YAW], f[K.FP_TACK_TIMEOUT] = p.tack_end_yaw_rate, p.tack_timeout
    ip[0, K.IP_TACK_STYLE] = 0 if p.tack_style == "pid" else 1
    from racelab.crew.helmsman import PROFILES
    ip[0, K.IP_PROFILE] = list(PROFILES).index(p.profile)
    fs[0, K.FS_AWA_REF], fs[0, K.FS_INTEG], fs[0, K.FS_DEMAND] = awa_ref, 0.0, 0.0
    nk = max(len(q.s) for q in PROFILES.values())
    ps, pf, pn = np.ones((len(PROFILES), nk)), np.zeros((len(PROFILES), nk)), np.zeros(len(PROFILES), np.int64)
    for k, q in enumerate(PROFILES.values()):
        ps[k, :len(q.s)], pf[k, :len(q.s)], pn[k] = q.s, q.frac, len(q.s)
    return fp, ip, fs, is_, ps, pf, pn


@pytest.mark.parametrize("style", ["pid", "prescribed"])
def test_helm_kernel_steps_like_the_helmsman(style):
    """A synthetic observation sequence through a tack: same rudder and the same events, step by step."""
    p = HelmsmanParams(tack_style=style, rudder_rate=math.radians(20.0))
    ref = Helmsman(p, awa_ref=p.awa_ref)
    fp, ip, fs, is_, ps, pf, pn = _helm_arrays(p, p.awa_ref)
    ev = (np.zeros(1, np.int64), np.zeros(1, np.int64), np.zeros((1, 32), np.int64), np.zeros((1, 32)),
          np.zeros((1, 32, K.NV)))
    rng = np.random.default_rng(3)
    rudder, heading, awa = 0.0, -0.7, 0.4
    for k in range(400):
        t = 0.2 * k
        if k == 100:                                # the tack request acts on the last observation
            evs = ref.tack(t)
            ev[0][0] = 0
            ok = K.helm_tack(fp, ip, fs, is_, 0, t, ev)
            assert ok and EVENT_TABLE[int(ev[2][0, 0])][1] == evs[0].kind == "tack_start"
        # a crude turn: heading follows the rudder, the AWA the heading (enough to exercise every branch)
        heading += 0.2 * (0.8 * rudder) + rng.normal(0, 0.002)
        twd = 0.05 * math.sin(t / 20.0)
        twa = math.remainder(twd - heading, 2 * math.pi)
        awa = 0.5 * twa
        obs = Observation(t=t, heading=heading, heel=0.1, u=4.0, v=-0.1, yaw_rate=0.8 * rudder, roll_rate=0.0,
                          sog=4.0, tws=5.0, twd=twd, twa=twa, aws=8.0, awa=awa, rudder=rudder)
        r_ref, e_ref = ref.step(obs, 0.2)
        ev[0][0] = 0
        r_k = K.helm_step(fp, ip, fs, is_, ps, pf, pn, 0, t, heading, 4.0, -0.1, 0.8 * rudder, 5.0, twd, twa, awa,
                          rudder, 0.2, ev)
        assert r_k == r_ref, k
        kinds = [EVENT_TABLE[int(c)][1] for c in ev[2][0, :ev[0][0]]]
        assert kinds == [e.kind for e in e_ref], k
        assert K.helm_tacking(is_, 0) == ref.tacking
        rudder = r_ref
    assert not ref.tacking                          # the tack ended inside the sequence


@pytest.mark.parametrize("style", ["pid", "prescribed"])
def test_helm_kernel_gybes_like_the_helmsman(style):
    """The gybe (Helmsman.gybe, the tack's machinery from |TWA| >= 90 deg): a synthetic downwind
    sequence at awa_ref 140 deg with a gybe request at step 100: the same rudder, the same events
    (gybe_start, gybe_switch_to_pid for prescribed gybes, gybe_end) and the same numbers, step by step;
    before it, a gybe asked for upwind and a tack asked for downwind are rejected by both."""
    p = HelmsmanParams(awa_ref=math.radians(140.0), tack_style=style, rudder_rate=math.radians(20.0))
    ref = Helmsman(p, awa_ref=p.awa_ref)
    fp, ip, fs, is_, ps, pf, pn = _helm_arrays(p, p.awa_ref)
    ev = (np.zeros(1, np.int64), np.zeros(1, np.int64), np.zeros((1, 32), np.int64), np.zeros((1, 32)),
          np.zeros((1, 32, K.NV)))
    rng = np.random.default_rng(5)
    rudder, heading = 0.0, -2.6                     # twa ~ +150 deg: starboard, running
    seen = []

    def same(evs, kernel_ok):
        n = int(ev[0][0])
        kinds = [EVENT_TABLE[int(c)][1] for c in ev[2][0, :n]]
        assert kinds == [e.kind for e in evs]
        for k, e in enumerate(evs):                 # the same value names and numbers
            keys = [x for x in EVENT_TABLE[int(ev[2][0, k])][2] if x]
            assert keys == list(e.values), e.kind
            np.testing.assert_array_equal(ev[4][0, k, :len(keys)], np.array(list(e.values.values()), float))
        assert kernel_ok == (not any(e.kind == "request_rejected" for e in evs))
        seen.extend(kinds)

    for k in range(500):
        t = 0.2 * k
        if k in (0, 1, 100):
            ev[0][0] = 0
            if k == 0:                              # no observation yet
                same(ref.gybe(t), K.helm_gybe(fp, ip, fs, is_, 0, t, ev))
            elif k == 1:                            # running: a tack is refused
                same(ref.tack(t), K.helm_tack(fp, ip, fs, is_, 0, t, ev))
            else:
                same(ref.gybe(t), K.helm_gybe(fp, ip, fs, is_, 0, t, ev))
        heading += 0.2 * (0.8 * rudder) + rng.normal(0, 0.002)
        twd = 0.05 * math.sin(t / 20.0)
        twa = math.remainder(twd - heading, 2 * math.pi)
        awa = 0.9 * twa
        obs = Observation(t=t, heading=heading, heel=0.05, u=5.0, v=-0.05, yaw_rate=0.8 * rudder, roll_rate=0.0,
                          sog=5.0, tws=6.0, twd=twd, twa=twa, aws=3.0, awa=awa, rudder=rudder)
        r_ref, e_ref = ref.step(obs, 0.2)
        ev[0][0] = 0
        r_k = K.helm_step(fp, ip, fs, is_, ps, pf, pn, 0, t, heading, 5.0, -0.05, 0.8 * rudder, 6.0, twd, twa, awa,
                          rudder, 0.2, ev)
        assert r_k == r_ref, k
        same(e_ref, True)
        assert K.helm_tacking(is_, 0) == ref.tacking
        rudder = r_ref
    assert seen.count("request_rejected") == 2 and "gybe_start" in seen and "gybe_end" in seen
    assert ("gybe_switch_to_pid" in seen) == (style == "prescribed") and "tack_start" not in seen
    assert not ref.tacking and ref.awa_ref == -p.awa_ref     # gybed onto port, and the gybe ended
    # asked for upwind, a gybe is refused (the kernel's record names the TWA)
    ev[0][0] = 0
    fs[0, K.FS_L_TWA] = 0.6
    assert not K.helm_gybe(fp, ip, fs, is_, 0, 200.0, ev)
    assert EVENT_TABLE[int(ev[2][0, 0])][3](ev[4][0, 0], None, 0) == "gybe: TWA 34.4 deg is upwind: tack instead"


def test_downwind_event_records_read_like_the_navigator():
    """The kernel's downwind records (navigator._run_step) format to the reference's detail strings."""
    nan, deg = math.nan, math.pi / 180.0

    class _C:                                           # the crew attributes the formatters read
        from racelab.course import Leg, Mark
        legs_of = [(Leg(index=0, x0=0.0, y0=0.0, target=Mark(name="L", x=0.0, y=-1000.0)),)]
        is_ = np.zeros((1, K.NIS), dtype=np.int64)

    def text(code, *vals):
        v = np.full(K.NV, nan)
        v[:len(vals)] = vals
        return EVENT_TABLE[code][3](v, _C, 0)

    assert text(K.EV_RUN, 1600.0, 176.0 * deg, 147.5 * deg, 212.5 * deg, 1.0, 8.0, 10.0) == (
        "run: L lies 176.0 deg off the wind, deeper than the run angle 147.5 deg: starboard gybe at TWA "
        "147.5 deg, heading 212.5 deg; 1600 m to go")
    assert text(K.EV_GYBE_LAYLINE, 1.0, 0.0, 900.0, 147.5 * deg, 147.5 * deg, 10.3, 10.0, -1.0) == (
        "gybe: downwind port layline of L reached, 10.3 m beyond >= margin 10.0 m; to port at TWA 147.5 deg, "
        "heading 147.5 deg")
    assert text(K.EV_GYBE_HEADER, -1.0, 0.0, 900.0, 150.0 * deg, 210.0 * deg, 6.1 * deg, 5.0 * deg).startswith(
        "gybe: header 6.1 deg >= 5.0 deg; to starboard at TWA 150.0 deg")
    assert text(K.EV_GYBE_SUPP + 2 * 2 + 1, 2.0, 1.0, 6.1 * deg, 5.0 * deg, 0.0, 0.0, 8.0, 20.0) == (
        "gybe: header 6.1 deg >= 5.0 deg but only 8.0 s since the last gybe < 20 s")
    assert text(K.EV_NAV_GYBE_END, -1.0, 6.2, 0.0) == "gybe over: on port 6.2 s after the request"
    assert text(K.EV_DIRECT, 40.0, 0.1, 3.0, 2.9, 0.1, 6.0, 4.0, 10.0, 50.0, 147.5 * deg, 1.0).startswith(
        "direct: within 50 m of the target on the run; 40 m")
    # the rule numbers of the gybes are those of the upwind rules they mirror
    from racelab.crew.fleet import _CONST
    assert [_CONST[c]["rule"] for c in (K.EV_GYBE_BOUND, K.EV_GYBE_LAYLINE, K.EV_GYBE_HEADER)] == [1.0, 3.0, 2.0]
