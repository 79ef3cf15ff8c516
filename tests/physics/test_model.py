"""Tests of racelab.physics.model: the compiled tables ARE the documented model functions.

:func:`racelab.physics.model.compile_yacht` tabulates hull resistance, effective span, foil lift and
stall drag, and the righting moment from the functions of :mod:`racelab.physics.hydro`, so that the
force model can look them up. Here each table is recomputed from those functions, written out again
from their documentation (the ``tab_*`` field comments and the ``compile_yacht`` recipe), and

* at the grid nodes the table equals the functions to rounding (rel 1e-12);
* between nodes the lookup is the linear (bilinear) interpolant of the nodes (rel 1e-10), and so
  differs from the function by no more than the interpolation error of the grid:
  ``|f - L f| <= h^2 / 8 max|f''|`` per direction (e.g. Burden & Faires, *Numerical Analysis*,
  Thm. 3.3). ``f''`` is estimated by second differences at the grid spacing around the point; the
  tolerance is twice that bound (the sampled curvature may miss the cell's maximum).

For scale: the speed step of the hull tables is Fn 0.005 and the heel step 1 deg, so the relative
error of a V^2 law at Fn 0.1 is h^2/(4 V^2) ~ 6e-4; kinks of the DSYHS coefficient tables in Fn and
the 1-deg heel smoothing are where the bound is widest (a few 1e-3 relative).
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest

from racelab.physics import hydro
from racelab.physics.constants import G
from racelab.physics.model import (
    ALPHA_GRID, ALPHA_STEP, N_V_TABLE, PHI_GRID, PHI_STEP, RIGHTING_GRID, RIGHTING_STEP, compile_yacht,
    hull_table_lookup, lerp_uniform,
)
from racelab.yachts import builtin_names, load_yacht


def _tank_yacht():
    """The YD-41 with a measured upright resistance curve (the paper's M566 route), made up here:
    R = 60 V^2 + 4 V^4 [N], a smooth curve of the right size for a 12 m hull."""
    y = load_yacht("yd41")
    v = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
    r = tuple(60.0 * s**2 + 4.0 * s**4 for s in v)
    return dataclasses.replace(y, hull=dataclasses.replace(y.hull, resistance_speed=v, resistance_force=r))


YACHTS = builtin_names() + ("yd41-tank",)


@functools.cache
def yacht(name):
    return _tank_yacht() if name == "yd41-tank" else load_yacht(name)


@functools.cache
def model(name):
    return compile_yacht(yacht(name))


# ------------------------------------------------------------------------------------------------
# the documented functions, as compile_yacht combines them
# ------------------------------------------------------------------------------------------------
def direct_hull_resistance(y, speed, phi):
    """Hull + keel resistance without induced drag and fin friction [N] (``tab_r_hull``).

    Friction (ITTC-57 with form factor, on the heeled canoe wetted area, length 0.7 LWL) + upright
    residuary (DSYHS 1998 or 2008), or a measured upright curve scaled with the heeled wetted area,
    + heel increment of the hull + keel residuary + heel increment of the keel.
    """
    h, k = y.hull, y.keel
    vc = y.canoe_volume
    sc0 = h.sc if h.sc is not None else float(hydro.canoe_wetted_area(h.lwl, h.bwl, h.tc, vc, h.cm))
    kd = dict(lwl=h.lwl, bwl=h.bwl, tc=h.tc)
    sc_phi = hydro.heeled_wetted_area(sc0, h.bwl, h.tc, h.cm, phi)
    if h.resistance_speed is not None:
        cv, cr = np.asarray(h.resistance_speed), np.asarray(h.resistance_force)
        up = np.where(speed <= cv[-1], np.interp(speed, cv, cr), cr[-1] * (speed / cv[-1]) ** 2)
        upright = up * sc_phi / sc0
    else:
        upright = (hydro.frictional_resistance(speed, sc_phi, 0.7 * h.lwl, h.form_factor)
                   + hydro.residuary_resistance_upright(speed, volume=vc, cp=h.cp, cm=h.cm, lcb_fpp=h.lcb,
                                                        lcf_fpp=h.lcf, aw=h.waterplane_area, sc=sc0,
                                                        model=h.residuary_model, **kd))
    kz = h.tc if k.z_root is None else k.z_root
    return (upright
            + hydro.delta_residuary_heel_hull(speed, phi, volume=vc, lcb_fpp=h.lcb, **kd)
            + hydro.keel_residuary_resistance(speed, draft=y.draft, volume_canoe=vc, volume_keel=k.displaced_volume,
                                              zcb_keel=kz + 0.5 * k.span, **kd)
            + hydro.delta_residuary_heel_keel(speed, phi, draft=y.draft, volume_canoe=vc,
                                              volume_keel=k.displaced_volume, **kd))


def direct_effective_span(y, speed, phi):
    """DSYHS effective span T_e(|phi|, V) [m] (``tab_te``)."""
    h = y.hull
    return hydro.effective_span(np.abs(phi), speed, lwl=h.lwl, tc=h.tc, draft=y.draft, bwl=h.bwl,
                                taper=y.keel.taper)


def direct_foil(foil):
    """(CL(alpha), CD_stall(alpha)) of a fin with the Whicker-Fehlner lift slope (``tab_k_cl`` etc.)."""
    slope = float(hydro.lift_slope_low_aspect(foil.effective_aspect_ratio, foil.sweep))
    return (lambda a: hydro.foil_lift_coefficient(a, slope, foil.cl_max),
            lambda a: hydro.foil_drag_coefficient_stall(a, foil.cl_max, slope=slope))


def direct_righting(y, phi):
    """Righting moment incl. crew [N m] (``tab_righting``): GZ of the sailing mass, or GM sin(phi)."""
    st = y.stability
    return hydro.righting_moment(phi, mass=y.mass, gz_heel=st.gz_heel, gz=st.gz,
                                 gm=st.gm if st.gz is None else None, crew_mass=st.crew_mass, crew_arm=y.crew_arm)


def _second_diff(f, x, h):
    return np.abs(f(x + h) - 2.0 * f(x) + f(x - h))


def lerp_bound_1d(f, x, x0, h):
    """h^2/8 max|f''| on the cell of x, f'' from second differences at its two nodes and at x."""
    i = np.floor((x - x0) / h)
    nodes = (x0 + i * h, x0 + (i + 1) * h, x)
    return max_of(_second_diff(f, n, h) for n in nodes) / 8.0


def max_of(arrays):
    return functools.reduce(np.maximum, arrays)


def bilinear_bound(f, speed, phi, hv, hp):
    """Bilinear interpolation error bound in (speed, |heel|); f is even in phi, as the tables assume."""
    a = np.abs(phi)
    i, j = np.floor(speed / hv), np.floor(a / hp)
    bv = max_of(_second_diff(lambda s: f(s, a), s, hv) for s in (i * hv, (i + 1) * hv, speed))
    bp = max_of(_second_diff(lambda p: f(speed, p), p, hp) for p in (j * hp, (j + 1) * hp, a))
    return (bv + bp) / 8.0


def _samples(m, n, seed, fn_range=(0.02, 1.5), heel_max_deg=80.0):
    rng = np.random.default_rng(seed)
    vh = math.sqrt(G * float(m.lwl))
    speed = rng.uniform(*fn_range, n) * vh
    phi = rng.uniform(-1.0, 1.0, n) * np.deg2rad(heel_max_deg)
    return speed, phi


# ------------------------------------------------------------------------------------------------
# (speed, |heel|) tables
# ------------------------------------------------------------------------------------------------
HULL_TABLES = [
    ("tab_r_hull", direct_hull_resistance, True),
    ("tab_te", direct_effective_span, False),
]


@pytest.mark.parametrize("table, func, extend", HULL_TABLES, ids=[t[0] for t in HULL_TABLES])
@pytest.mark.parametrize("name", YACHTS)
def test_hull_table_equals_functions_at_nodes(name, table, func, extend):
    y, m = yacht(name), model(name)
    tab = getattr(m, table)
    vg = np.arange(N_V_TABLE) * m.tab_v_step
    assert tab.shape == (N_V_TABLE, PHI_GRID.size)
    expected = func(y, vg[:, None], PHI_GRID[None, :])
    scale = np.max(np.abs(expected))
    np.testing.assert_allclose(tab, expected, rtol=1e-12, atol=1e-14 * scale)
    # and the lookup returns the node values at the nodes
    V, P = np.meshgrid(vg[1:-1:7], PHI_GRID[:-1:3], indexing="ij")
    np.testing.assert_allclose(hull_table_lookup(m, tab, V, P, extend), func(y, V, P), rtol=1e-12, atol=1e-14 * scale)


@pytest.mark.parametrize("table, func, extend", HULL_TABLES, ids=[t[0] for t in HULL_TABLES])
@pytest.mark.parametrize("name", YACHTS)
def test_hull_table_lookup_is_bilinear_and_heel_symmetric(name, table, func, extend):
    y, m = yacht(name), model(name)
    tab = getattr(m, table)
    speed, phi = _samples(m, 2000, seed=1)
    hv, hp = m.tab_v_step, PHI_STEP
    i, j = np.floor(speed / hv), np.floor(np.abs(phi) / hp)
    a, b = speed / hv - i, np.abs(phi) / hp - j
    f = lambda s, p: func(y, s, p)  # noqa: E731
    lin = ((1 - a) * ((1 - b) * f(i * hv, j * hp) + b * f(i * hv, (j + 1) * hp))
           + a * ((1 - b) * f((i + 1) * hv, j * hp) + b * f((i + 1) * hv, (j + 1) * hp)))
    got = hull_table_lookup(m, tab, speed, phi, extend)
    np.testing.assert_allclose(got, lin, rtol=1e-10)
    np.testing.assert_array_equal(got, hull_table_lookup(m, tab, speed, -phi, extend))


@pytest.mark.parametrize("table, func, extend", HULL_TABLES, ids=[t[0] for t in HULL_TABLES])
@pytest.mark.parametrize("name", YACHTS)
def test_hull_table_within_interpolation_error_of_functions(name, table, func, extend):
    y, m = yacht(name), model(name)
    speed, phi = _samples(m, 4000, seed=2)
    got = hull_table_lookup(m, getattr(m, table), speed, phi, extend)
    want = func(y, speed, phi)
    tol = 2.0 * bilinear_bound(lambda s, p: func(y, s, p), speed, phi, m.tab_v_step, PHI_STEP) + 1e-12 * np.abs(want)
    err = np.abs(got - want)
    worst = np.argmax(err / tol)
    assert np.all(err <= tol), (f"{table}: error {err[worst]:.3g} > tol {tol[worst]:.3g} at "
                                f"V = {speed[worst]:.4f} m/s, heel = {np.rad2deg(phi[worst]):.3f} deg")
    # and the bound is small: the grid resolves the model to a fraction of a percent in the sailing range
    sail = (speed / math.sqrt(G * float(m.lwl)) >= 0.1) & (np.abs(phi) <= np.deg2rad(45.0))
    assert np.max(err[sail] / np.abs(want[sail])) < 1e-2


@pytest.mark.parametrize("name", YACHTS)
def test_hull_tables_extend_past_the_last_speed(name):
    """Beyond Fn 1.6 the resistance grows as V^2 from the last node; the effective span is held."""
    m = model(name)
    v_last = (N_V_TABLE - 1) * m.tab_v_step
    phi = np.deg2rad([0.0, 10.0, 25.0])
    r_last = hull_table_lookup(m, m.tab_r_hull, v_last, phi, True)
    np.testing.assert_allclose(hull_table_lookup(m, m.tab_r_hull, 2.0 * v_last, phi, True), 4.0 * r_last, rtol=1e-9)
    np.testing.assert_allclose(hull_table_lookup(m, m.tab_te, 2.0 * v_last, phi, False),
                               hull_table_lookup(m, m.tab_te, v_last, phi, False), rtol=1e-9)


# ------------------------------------------------------------------------------------------------
# foil and righting tables (1-D)
# ------------------------------------------------------------------------------------------------
def _foil_cases():
    out = []
    for name in builtin_names():
        for part in ("keel", "rudder"):
            for kind in ("cl", "cds"):
                out.append(pytest.param(name, part, kind, id=f"{name}-{part}-{kind}"))
    return out


@pytest.mark.parametrize("name, part, kind", _foil_cases())
def test_foil_table_equals_functions(name, part, kind):
    y, m = yacht(name), model(name)
    foil = getattr(y, part)
    tab = getattr(m, f"tab_{part[0]}_{kind}")
    f = direct_foil(foil)[0 if kind == "cl" else 1]
    assert tab.shape == ALPHA_GRID.shape
    np.testing.assert_allclose(tab, f(ALPHA_GRID), rtol=1e-12, atol=1e-15)
    rng = np.random.default_rng(3)
    alpha = rng.uniform(-np.pi + ALPHA_STEP, np.pi - ALPHA_STEP, 20000)
    got = lerp_uniform(tab, -np.pi, ALPHA_STEP, alpha)
    want = f(alpha)
    # coefficients are O(1); 1e-12 absorbs rounding where f'' vanishes
    tol = 2.0 * lerp_bound_1d(f, alpha, -np.pi, ALPHA_STEP) + 1e-12
    worst = np.rad2deg(alpha[np.argmax(np.abs(got - want) / tol)])
    assert np.all(np.abs(got - want) <= tol), f"worst alpha {worst:.3f} deg"


@pytest.mark.parametrize("name", YACHTS)
def test_righting_table_equals_functions(name):
    y, m = yacht(name), model(name)
    assert m.tab_righting.shape == RIGHTING_GRID.shape
    f = lambda p: direct_righting(y, p)  # noqa: E731
    scale = float(y.mass) * G * float(y.hull.bwl)    # ~ the largest righting moment
    np.testing.assert_allclose(m.tab_righting, f(RIGHTING_GRID), rtol=1e-12, atol=1e-14 * scale)
    rng = np.random.default_rng(4)
    phi = rng.uniform(-0.5 * np.pi + RIGHTING_STEP, 0.5 * np.pi - RIGHTING_STEP, 20000)
    got = lerp_uniform(m.tab_righting, -0.5 * np.pi, RIGHTING_STEP, phi)
    tol = 2.0 * lerp_bound_1d(f, phi, -0.5 * np.pi, RIGHTING_STEP) + 1e-12 * scale
    assert np.all(np.abs(got - f(phi)) <= tol)
    # restoring and odd: K(-phi) = -K(phi), K phi < 0
    np.testing.assert_allclose(lerp_uniform(m.tab_righting, -0.5 * np.pi, RIGHTING_STEP, -phi), -got,
                               rtol=1e-9, atol=1e-9 * scale)
    assert np.all(got[np.abs(phi) > np.deg2rad(0.5)] * phi[np.abs(phi) > np.deg2rad(0.5)] < 0.0)


def test_tank_curve_replaces_the_regression_upright():
    """With a measured curve, upright bare-hull resistance is that curve (interpolated), not DSYHS."""
    y, m = yacht("yd41-tank"), model("yd41-tank")
    v = np.array([0.5, 1.5, 2.5, 3.5, 4.5])
    # everything but the upright hull: the same yacht with a zero "measured" curve
    no_hull = dataclasses.replace(y, hull=dataclasses.replace(y.hull, resistance_speed=(0.0, 10.0, 20.0),
                                                              resistance_force=(0.0, 0.0, 0.0)))
    keel = lambda s: direct_hull_resistance(no_hull, s, 0.0)  # noqa: E731
    upright = hull_table_lookup(m, m.tab_r_hull, v, 0.0, True) - keel(v)
    curve = np.interp(v, y.hull.resistance_speed, y.hull.resistance_force)
    # between nodes the lookup interpolates a piecewise-linear curve: error <= h * max slope jump / 4
    np.testing.assert_allclose(upright, curve, rtol=5e-3)


@pytest.mark.parametrize("name", builtin_names())
def test_plan_effective_height_rows(name):
    """ORC 2013 effective height per plan on AWA_GRID: span_correction x kheff x H for main + headsail
    plans, the constant spinnaker_height x H for plans with a sail set flying."""
    from racelab.physics import sails
    from racelab.physics.model import AWA_GRID, compile_yacht

    y = load_yacht(name)
    m = compile_yacht(y)
    assert m.plan_heff.shape == (m.n_plans, AWA_GRID.size)
    for k, plan in enumerate(y.rig.plans):
        kinds = {y.rig.sail(s).kind for s in plan.sails}
        if kinds & set(sails.FLYING_KINDS):
            np.testing.assert_allclose(m.plan_heff[k], y.rig.spinnaker_height * y.rig.mast_height, rtol=1e-15)
        else:
            ref = y.rig.span_correction * np.interp(np.minimum(AWA_GRID, np.pi / 2), sails.ORC_KHEFF_AWA,
                                                    sails.ORC_KHEFF) * y.rig.mast_height
            np.testing.assert_allclose(m.plan_heff[k], ref, rtol=1e-15)
