"""Tests of racelab.vpp.solver: the steady-state equilibrium and the trim optimiser.

Properties, not tuned numbers (the force model is being calibrated): a converged state is a real
equilibrium of :func:`racelab.physics.forces.forces`; the solution is mirror-symmetric between tacks;
Newton settles on the same state from different starts; the optimiser honours the heel limit and
finds trims at least as fast as a coarse search over the same trim space.

Scales: forces against the weight W = m g, moments against W * LWL. State tolerances of 1e-4 (m/s,
rad) are 0.0002 kn and 0.006 deg, far below what a polar shows, and far above Newton's termination
noise (it stops at a residual of 1e-6 x 0.1 % of the weight).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from racelab.physics.constants import G
from racelab.physics.forces import forces
from racelab.physics.model import compile_yacht
from racelab.units import KNOT
from racelab.vpp import optimise_trim, solve_equilibrium
from racelab.vpp.solver import IDELTA, IPHI, IU, IV, initial_guess
from racelab.yachts import builtin_names, load_yacht

YACHTS = builtin_names()
MIRROR = np.array([1.0, -1.0, -1.0, -1.0])       # (u, v, phi, delta) on the other tack
STATE_ATOL = 1e-4                                # [m/s] and [rad], see the module docstring
MAX_HEEL = np.deg2rad(30.0)


@functools.cache
def model(name):
    return compile_yacht(load_yacht(name))


def grid(tws_kn, twa_deg):
    tws, twa = np.broadcast_arrays(np.asarray(tws_kn, float)[:, None] * KNOT, np.deg2rad(twa_deg)[None, :])
    return tws, twa


@functools.cache
def trimmed(name, max_heel_deg=30.0):
    """The optimiser's answer on a small grid: (tws, twa, TrimResult)."""
    tws, twa = grid([6.0, 12.0, 20.0], [45.0, 60.0, 90.0, 120.0, 150.0])
    return tws, twa, optimise_trim(model(name), tws=tws, twa=twa, max_heel=np.deg2rad(max_heel_deg))


def where(mask, tws, twa):
    return [(round(float(a) / KNOT, 2), round(float(np.rad2deg(b)), 2)) for a, b in zip(tws[mask], twa[mask])]


# ------------------------------------------------------------------------------------------------
# equilibrium
# ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", YACHTS)
def test_converged_state_is_an_equilibrium(name):
    """Recompute the loads at every converged state: they vanish (X = Y = K = N = 0)."""
    m = model(name)
    tws, twa, tr = trimmed(name)
    assert tr.converged.all(), f"not converged at {where(~tr.converged, tws, twa)}"
    ld = forces(m, u=tr.x[..., IU], v=tr.x[..., IV], phi=tr.x[..., IPHI], delta=tr.x[..., IDELTA],
                tws=tws, twa=twa, reef=tr.reef, flat=tr.flat, plan=tr.plan)
    w, wl = float(m.mass) * G, float(m.mass) * G * float(m.lwl)
    # 1e-4 W is ~6 N on the YD-41, against ~1 kN of drive; it would move the speed by < 0.01 kn
    assert np.max(np.abs(ld.X)) < 1e-4 * w
    assert np.max(np.abs(ld.Y)) < 1e-4 * w
    assert np.max(np.abs(ld.K)) < 1e-4 * wl
    assert np.max(np.abs(ld.N)) < 1e-4 * wl
    # and it is a sailing state: ahead, finite, leeway to leeward, heeled to leeward
    assert np.all(tr.speed > 0.0) and np.all(np.isfinite(tr.x))
    up = twa < np.deg2rad(100.0)
    assert np.all(tr.x[..., IV][up] < 0.0)    # starboard tack: drift to port
    assert np.all(tr.x[..., IPHI][up] < 0.0)  # and heel to port


@pytest.mark.parametrize("name", YACHTS)
def test_equilibrium_mirror_symmetry(name):
    """solve_equilibrium at -twa (same trim) gives u equal and v, phi, delta negated."""
    m = model(name)
    tws, twa, tr = trimmed(name)
    kw = dict(tws=tws, reef=tr.reef, flat=tr.flat, plan=tr.plan)
    a = solve_equilibrium(m, twa=twa, **kw)
    b = solve_equilibrium(m, twa=-twa, **kw)
    np.testing.assert_array_equal(a.converged, b.converged)
    assert a.converged.mean() >= 0.8, f"default start fails at {where(~a.converged, tws, twa)}"
    ok = a.converged
    np.testing.assert_allclose(a.x[ok], b.x[ok] * MIRROR, rtol=0, atol=STATE_ATOL)


@pytest.mark.parametrize("name", YACHTS)
def test_optimised_trim_mirror_symmetry(name):
    """The trim optimiser picks the same plan, reef and flat on either tack, and mirrored states."""
    m = model(name)
    tws, twa, a = trimmed(name)
    b = optimise_trim(m, tws=tws, twa=-twa, max_heel=MAX_HEEL)
    np.testing.assert_array_equal(a.converged, b.converged)
    np.testing.assert_array_equal(a.plan, b.plan)
    np.testing.assert_allclose(a.reef, b.reef, atol=1e-6)
    np.testing.assert_allclose(a.flat, b.flat, atol=1e-6)
    np.testing.assert_allclose(a.x, b.x * MIRROR, rtol=0, atol=STATE_ATOL)
    np.testing.assert_allclose(a.speed, b.speed, rtol=0, atol=STATE_ATOL)


@pytest.mark.parametrize("name", YACHTS)
def test_course_reference_is_the_heading_reference_turned_by_the_leeway(name):
    """wind_ref="course" at TWA_c finds the state that wind_ref="heading" finds at TWA_c - leeway,
    and it is mirror-symmetric between tacks."""
    m = model(name)
    tws, twa = grid([6.0, 12.0, 20.0], [40.0, 60.0, 90.0, 150.0])
    c = solve_equilibrium(m, tws=tws, twa=twa, plan=0, wind_ref="course")
    # full sail in 20 kn on a close reach may have no equilibrium (as with the heading reference)
    assert c.converged.mean() >= 0.8, f"not converged at {where(~c.converged, tws, twa)}"
    ok = c.converged
    leeway = np.arctan2(-c.x[..., IV], c.x[..., IU])
    assert np.all(leeway[ok] > 0.0)                   # starboard tack: drift to port, course off the wind
    h = solve_equilibrium(m, tws=tws, twa=twa - leeway, plan=0, x0=c.x)
    assert h.converged[ok].all()
    np.testing.assert_allclose(h.x[ok], c.x[ok], rtol=0, atol=STATE_ATOL)
    p = solve_equilibrium(m, tws=tws, twa=-twa, plan=0, wind_ref="course")
    np.testing.assert_array_equal(p.converged, c.converged)
    np.testing.assert_allclose(p.x[ok], c.x[ok] * MIRROR, rtol=0, atol=STATE_ATOL)
    with pytest.raises(ValueError):
        solve_equilibrium(m, tws=tws, twa=twa, wind_ref="track")


def _guess(kind, m, tws, twa, x_star):
    if kind == "default":
        return initial_guess(m, tws, twa)
    if kind == "fast-upright":          # 25 % fast, no leeway, upright, rudder amidships
        return x_star * np.array([1.25, 0.0, 0.0, 0.0])
    if kind == "slow-half":             # 25 % slow, half the leeway, heel and rudder
        return x_star * np.array([0.75, 0.5, 0.5, 0.5])
    raise AssertionError(kind)


SETTLE_CASES = [pytest.param(n, g, id=f"{n}-{g}") for n in YACHTS for g in ("default", "fast-upright", "slow-half")]


@pytest.mark.parametrize("name, guess", SETTLE_CASES)
def test_equilibrium_settles_from_different_starts(name, guess):
    """At the optimiser's trim, Newton from another start converges to the optimiser's state."""
    m = model(name)
    tws, twa, tr = trimmed(name)
    e = solve_equilibrium(m, tws=tws, twa=twa, reef=tr.reef, flat=tr.flat, plan=tr.plan,
                          x0=_guess(guess, m, tws, twa, tr.x))
    assert e.converged.all(), f"{guess}: not converged at {where(~e.converged, tws, twa)}"
    d = np.max(np.abs(e.x - tr.x), axis=-1)
    assert np.all(d <= STATE_ATOL), f"{guess}: other state at {where(d > STATE_ATOL, tws, twa)}"


def test_equilibrium_broadcasts_like_a_loop():
    """A grid solved in one call equals the points solved one by one (conditions are independent)."""
    m = model("yd41")
    tws, twa = grid([8.0, 14.0], [50.0, 100.0, 140.0])
    e = solve_equilibrium(m, tws=tws, twa=twa, plan=0)
    assert e.x.shape == tws.shape + (4,) and e.converged.shape == tws.shape
    for i in np.ndindex(tws.shape):
        one = solve_equilibrium(m, tws=tws[i], twa=twa[i], plan=0)
        assert bool(one.converged) == bool(e.converged[i])
        if one.converged:
            np.testing.assert_allclose(one.x, e.x[i], atol=STATE_ATOL)


# ------------------------------------------------------------------------------------------------
# trim optimisation
# ------------------------------------------------------------------------------------------------
HEEL_CASES = [pytest.param(n, h, id=f"{n}-{h:g}deg") for n in YACHTS for h in (20.0, 30.0)]


@pytest.mark.parametrize("name, max_heel_deg", HEEL_CASES)
def test_optimised_trim_honours_the_heel_limit(name, max_heel_deg):
    m = model(name)
    tws, twa = grid([12.0, 16.0, 20.0, 25.0], [40.0, 60.0, 90.0, 120.0, 150.0])
    tr = optimise_trim(m, tws=tws, twa=twa, max_heel=np.deg2rad(max_heel_deg))
    assert tr.converged.all(), f"not converged at {where(~tr.converged, tws, twa)}"
    heel = np.rad2deg(np.abs(tr.x[..., IPHI]))
    # the limit is a soft penalty resolved by golden-section search: allow 2 deg
    over = heel > max_heel_deg + 2.0
    assert not over.any(), f"heel {heel[over]} deg at {where(over, tws, twa)}"
    lo = np.asarray(m.reef_min) - 1e-12, np.asarray(m.flat_min) - 1e-12
    assert np.all((tr.reef >= lo[0]) & (tr.reef <= 1.0)) and np.all((tr.flat >= lo[1]) & (tr.flat <= 1.0))
    assert np.all((tr.plan >= 0) & (tr.plan < m.n_plans))


@pytest.mark.parametrize("name", YACHTS)
def test_light_air_trim_is_full_power(name):
    """In 6 kn nothing needs depowering: every point sails at reef 1 and (almost) full flat."""
    _, _, tr = trimmed(name)
    assert np.all(tr.reef[0] == 1.0)
    assert np.all(tr.flat[0] >= 0.95)


def _coarse_search(m, tws, twa, max_heel):
    """Fastest converged speed within the heel limit over plans x 6 reefs x 7 flats (one broadcast solve)."""
    R = np.linspace(float(m.reef_min), 1.0, 6)
    F = np.linspace(float(m.flat_min), 1.0, 7)
    P = np.arange(m.n_plans)
    pg, rg, fg = (a[..., None, None] for a in np.meshgrid(P, R, F, indexing="ij"))
    T, A = np.broadcast_arrays(tws, twa)
    e = solve_equilibrium(m, tws=T, twa=A, plan=pg, reef=rg, flat=fg)
    # the optimiser does not try a plan below the TWA where its sails draw (a search domain)
    min_twa = np.asarray(getattr(m, "plan_min_twa", np.zeros(m.n_plans)), float)[pg]
    ok = e.converged & (np.abs(e.x[..., IPHI]) <= max_heel) & (np.abs(A) >= min_twa - 1e-9)
    return np.where(ok, e.x[..., IU], -np.inf).reshape((-1,) + T.shape).max(axis=0)


@pytest.mark.parametrize("name", YACHTS)
def test_optimised_trim_is_no_slower_than_a_coarse_search(name):
    """No trim of a coarse reef x flat x plan grid within the heel limit beats the optimiser."""
    m = model(name)
    tws, twa = grid([12.0, 20.0], [45.0, 60.0, 90.0, 120.0, 150.0])
    tr = optimise_trim(m, tws=tws, twa=twa, max_heel=MAX_HEEL)
    best = _coarse_search(m, tws, twa, MAX_HEEL)
    # 0.05 kn (0.5 % at 10 kn): the optimiser refines flat and reef one at a time around its own
    # grid, so on a diagonal ridge it may trail a joint grid by a few hundredths of a knot; this is
    # meant to catch a missed trim region, which costs tenths (a flat-first search lost 0.2-1.3 kn)
    loss = (best - tr.speed) / KNOT
    bad = loss > 0.05
    assert not bad.any(), f"optimiser slower by {np.round(loss[bad], 3)} kn at {where(bad, tws, twa)}"


def test_stalled_keel_branch_is_not_a_sailing_state():
    """J/70, TWS 20 kn, course 44 deg off the wind: full sail lands Newton on a crabbing branch (2.3 kn,
    leeway 34 deg, rudder 20 deg, heel 5 deg: below the light-air threshold, so it used to be taken as
    the answer without a trim search). The keel is stalled there (its lift peaks at 24.8 deg), so
    optimise_trim rejects it and finds the reefed state of the neighbouring angles (6.7 kn, heel 17 deg)."""
    from racelab.vpp.solver import keel_stall_angle

    m = compile_yacht(load_yacht("j70"))
    tws, twa = 20.0 * KNOT, np.deg2rad(44.0)
    full = solve_equilibrium(m, tws=tws, twa=twa, wind_ref="course")
    stall = keel_stall_angle(m)
    assert np.rad2deg(stall) == pytest.approx(24.8, abs=0.1)
    alpha = lambda x: abs(np.arctan2(-x[IV] * np.cos(x[IPHI]), x[IU]))  # noqa: E731
    assert full.converged and alpha(full.x) > stall          # the spurious branch exists ...
    tr = optimise_trim(m, tws=np.array(tws), twa=np.array(twa), wind_ref="course")
    assert tr.converged and alpha(tr.x) < np.deg2rad(10.0)   # ... and is not chosen
    assert np.hypot(tr.x[IU], tr.x[IV]) / KNOT > 6.5
