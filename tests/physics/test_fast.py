"""The compiled hot loop (racelab.physics.fast) against the NumPy reference (forces, rk4_step).

Inputs are seeded-random but physical (speeds 0..8 m/s, sway +-0.5 m/s, heel +-0.6 rad, rates +-0.1
rad/s, TWS 0..15 m/s, TWA over (-pi, pi], rudder +-0.3 rad, reef/flat 0.5..1, twist 0..0.3, every sail
plan), plus a few hand-picked edge rows (at rest, calm, upright, head to wind, dead run, past the end of
the speed tables). Tests without a ``numba`` mark run on whichever path is active (compiled, or the same
kernels as plain Python when numba is absent or RACELAB_NUMBA=0); those with it compare the two paths
and check thread-count determinism, and are skipped without numba.
"""

import os
import subprocess
import sys
from functools import lru_cache

import numpy as np
import pytest

from racelab.physics import fast
from racelab.physics.constants import G
from racelab.physics.dynamics import N_STATE, Controls, Wind, derivatives, dynamic_model, rk4_step
from racelab.physics.forces import forces
from racelab.yachts import load_yacht

YACHTS = ("yd41", "iacc", "j70")
compiled_only = pytest.mark.skipif(not fast.COMPILED, reason="numba absent or disabled (RACELAB_NUMBA=0)")

#: Agreement of the two paths. Same formulas in the same order; the compiled path replaces hypot by
#: sqrt(x^2 + y^2) and a few cos/sin(atan2) by ratios, so they differ by a few ulp (~1e-15 seen).
RTOL = 1e-10
#: Absolute floor for loads: 1e-10 of the yacht's weight (forces) or weight x LWL (moments), so that
#: near-zero components are compared at the scale of the boat, not of round-off.
ATOL_WEIGHT = 1e-10


@lru_cache(maxsize=None)
def models(name):
    p = dynamic_model(load_yacht(name))
    return p, fast.pack(p)


def random_inputs(rng, n, n_plans):
    """Physical random conditions (dict of forces() keywords), every plan, plus edge rows."""
    d = dict(u=rng.uniform(0.0, 8.0, n), v=rng.uniform(-0.5, 0.5, n), phi=rng.uniform(-0.6, 0.6, n),
             p=rng.uniform(-0.1, 0.1, n), r=rng.uniform(-0.1, 0.1, n), tws=rng.uniform(0.0, 15.0, n),
             twa=np.pi - rng.uniform(0.0, 2.0 * np.pi, n), delta=rng.uniform(-0.3, 0.3, n),
             reef=rng.uniform(0.5, 1.0, n), flat=rng.uniform(0.5, 1.0, n), twist=rng.uniform(0.0, 0.3, n),
             plan=np.arange(n) % n_plans)
    edges = [dict(u=0.0, v=0.0, p=0.0, r=0.0),             # at rest in wind
             dict(u=0.0, v=0.0, p=0.0, r=0.05),            # at rest, turning: rudder inflow only
             dict(tws=0.0),                                # calm, moving
             dict(phi=0.0, v=0.0, p=0.0),                  # upright, no leeway
             dict(twa=0.0), dict(twa=np.pi), dict(twa=-0.5 * np.pi),
             dict(u=15.0), dict(u=-1.0)]                   # past the speed tables; going astern
    for k, e in enumerate(edges):
        for key, val in e.items():
            d[key][k] = val
    return d


def _assert_loads_close(got, ref, p):
    weight = float(p.forces.mass) * G
    lever = float(p.forces.lwl)
    for name, atol in (("X", weight), ("Y", weight), ("K", weight * lever), ("N", weight * lever)):
        np.testing.assert_allclose(getattr(got, name), getattr(ref, name), rtol=RTOL,
                                   atol=ATOL_WEIGHT * atol, err_msg=name)
    np.testing.assert_allclose(got.aws, ref.aws, rtol=RTOL, atol=1e-12, err_msg="aws")
    np.testing.assert_allclose(got.awa, ref.awa, rtol=RTOL, atol=1e-12, err_msg="awa")


def random_states(rng, n):
    x = np.zeros((n, N_STATE))
    x[:, 0:2] = rng.uniform(-500.0, 500.0, (n, 2))
    x[:, 2] = rng.uniform(-np.pi, np.pi, n)
    x[:, 3] = rng.uniform(-0.6, 0.6, n)
    x[:, 4] = rng.uniform(0.0, 8.0, n)
    x[:, 5] = rng.uniform(-0.5, 0.5, n)
    x[:, 6:8] = rng.uniform(-0.1, 0.1, (n, 2))
    return x


def random_controls(rng, n, n_plans):
    ctl = Controls(delta=rng.uniform(-0.3, 0.3, n), reef=rng.uniform(0.5, 1.0, n),
                   flat=rng.uniform(0.5, 1.0, n), twist=rng.uniform(0.0, 0.3, n), plan=np.arange(n) % n_plans)
    wind = Wind(tws=rng.uniform(0.0, 15.0, n), twd=rng.uniform(-np.pi, np.pi, n))
    return ctl, wind


# ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", YACHTS)
def test_pack_is_flat_float64(name):
    p, fm = models(name)
    for a in fm:
        assert a.dtype == np.float64 and a.flags.c_contiguous
    assert fm.par.shape == (fast.N_PAR,)
    assert fm.plans.shape == (p.forces.n_plans, fast.N_PLAN_PLANES, 181) and fast.N_PLAN_PLANES == 5
    np.testing.assert_array_equal(fm.plans[:, fast.T_CL], p.forces.plan_cl)
    np.testing.assert_array_equal(fm.plans[:, fast.T_HEFF], p.forces.plan_heff)   # ORC 2013 H_E row
    np.testing.assert_array_equal(fm.hull[1], p.forces.tab_te)
    np.testing.assert_array_equal(fm.foils[fast.F_R_CDS], p.forces.tab_r_cds)
    assert fm.par[fast.P_I_ZZ] == p.i_zz and fm.par[fast.P_Z_G] == p.z_g


@pytest.mark.parametrize("name", YACHTS)
@pytest.mark.parametrize("parallel", [False, True])
def test_loads_match_forces(name, parallel):
    p, fm = models(name)
    kw = random_inputs(np.random.default_rng(1), 1500, p.forces.n_plans)
    ref = forces(p.forces, **kw)
    got = fast.loads_fast(fm, **kw, parallel=parallel)
    _assert_loads_close(got, ref, p)


def test_loads_broadcast_and_default_twist():
    p, fm = models("yd41")
    u = np.linspace(0.5, 6.0, 4)[:, None]
    twa = np.linspace(-3.0, 3.0, 5)[None, :]
    ref = forces(p.forces, u=u, v=-0.1, phi=-0.2, tws=7.0, twa=twa, plan=1)
    got = fast.loads_fast(fm, u=u, v=-0.1, phi=-0.2, tws=7.0, twa=twa, plan=1)
    assert got.X.shape == (4, 5)
    _assert_loads_close(got, ref, p)


@pytest.mark.parametrize("name", YACHTS)
def test_rk4_step_matches_reference(name):
    p, fm = models(name)
    rng = np.random.default_rng(2)
    x = random_states(rng, 400)
    ctl, wind = random_controls(rng, 400, p.forces.n_plans)
    ref = rk4_step(0.0, x, ctl, wind, p, 0.2)
    for parallel in (False, True):
        got = fast.rk4_step_fast(fm, x, *ctl, *wind, 0.2, parallel=parallel)
        np.testing.assert_allclose(got, ref, rtol=RTOL, atol=1e-12)


@pytest.mark.parametrize("name", YACHTS)
def test_scalar_kernels_match_reference(name):
    """_deriv and _rk4 on one boat (tuples of controls and wind) against derivatives and rk4_step."""
    p, fm = models(name)
    rng = np.random.default_rng(3)
    xs = random_states(rng, 20)
    ctl, wind = random_controls(rng, 20, p.forces.n_plans)
    for i, x in enumerate(xs):
        c = Controls(*(float(a[i]) if k < 4 else int(a[i]) for k, a in enumerate(ctl)))
        w = Wind(float(wind.tws[i]), float(wind.twd[i]))
        np.testing.assert_allclose(fast._deriv(fm, x, tuple(c), tuple(w)), derivatives(0.0, x, c, w, p),
                                   rtol=RTOL, atol=1e-12)
        np.testing.assert_allclose(fast._rk4(fm, x, tuple(c), tuple(w), 0.2), rk4_step(0.0, x, c, w, p, 0.2),
                                   rtol=RTOL, atol=1e-12)
        # one boat given as (8,) equals its row of the fleet
        one = fast.rk4_step_fast(fm, x, *c, *w, 0.2)
        assert one.shape == (8,)
        np.testing.assert_array_equal(one, fast.rk4_step_fast(fm, xs, *ctl, *wind, 0.2)[i])


@pytest.mark.parametrize("name", YACHTS)
def test_trajectory_matches_reference(name):
    """500 steps (100 s) of four boats on different plans and rudders, from disturbed starts."""
    p, fm = models(name)
    n_plans = p.forces.n_plans
    x0 = np.array([[0, 0, -0.8, -0.1, 3.0, 0.2, 0.05, 0.02],
                   [10, 0, 0.6, 0.1, 4.0, -0.2, -0.05, 0.0],
                   [0, 10, 2.5, 0.0, 2.0, 0.0, 0.0, -0.05],
                   [5, 5, -2.0, -0.3, 6.0, 0.3, 0.0, 0.03]])
    ctl = Controls(delta=np.array([0.03, -0.02, 0.0, 0.05]), reef=np.array([1.0, 0.8, 1.0, 0.9]),
                   flat=np.array([1.0, 0.7, 0.9, 1.0]), twist=np.array([0.0, 0.1, 0.2, 0.05]),
                   plan=np.arange(4) % n_plans)
    wind = Wind(tws=np.array([5.0, 9.0, 12.0, 7.0]), twd=np.array([0.0, 0.3, -0.4, 3.0]))
    traj = fast.integrate_fixed_controls(fm, x0, ctl, wind, 0.2, 500, record=True)
    assert traj.shape == (501, 4, 8)
    x = x0.copy()
    ref = [x]
    for _ in range(500):
        x = rk4_step(0.0, x, ctl, wind, p, 0.2)
        ref.append(x)
    ref = np.array(ref)
    assert np.all(np.isfinite(ref))
    # relative to each component's scale over the run (rates pass through zero)
    scale = np.max(np.abs(ref), axis=0, keepdims=True) + 1e-12
    assert np.max(np.abs(traj - ref) / scale) < 1e-8
    # the compiled loop gives exactly what 500 calls of rk4_step_fast give
    x = x0.copy()
    for _ in range(500):
        x = fast.rk4_step_fast(fm, x, *ctl, *wind, 0.2)
    np.testing.assert_array_equal(x, traj[-1])
    np.testing.assert_array_equal(fast.integrate_fixed_controls(fm, x0, ctl, wind, 0.2, 500), traj[-1])


@pytest.mark.numba
@compiled_only
def test_deterministic():
    p, fm = models("iacc")
    rng = np.random.default_rng(4)
    x = random_states(rng, 300)
    ctl, wind = random_controls(rng, 300, p.forces.n_plans)
    a = fast.rk4_step_fast(fm, x, *ctl, *wind, 0.2)
    b = fast.rk4_step_fast(fm, x, *ctl, *wind, 0.2)
    c = fast.rk4_step_fast(fm, x, *ctl, *wind, 0.2, parallel=False)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)
    head = (Controls(*(col[:50] for col in ctl)), Wind(*(col[:50] for col in wind)))
    t1 = fast.integrate_fixed_controls(fm, x[:50], *head, 0.2, 100, parallel=True)
    t2 = fast.integrate_fixed_controls(fm, x[:50], *head, 0.2, 100, parallel=False)
    np.testing.assert_array_equal(t1, t2)


@pytest.mark.numba
@compiled_only
def test_thread_count_does_not_change_results():
    import numba

    p, fm = models("yd41")
    rng = np.random.default_rng(5)
    x = random_states(rng, 257)
    ctl, wind = random_controls(rng, 257, p.forces.n_plans)
    ref = fast.rk4_step_fast(fm, x, *ctl, *wind, 0.2, parallel=True)
    n0 = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = fast.rk4_step_fast(fm, x, *ctl, *wind, 0.2, parallel=True)
    finally:
        numba.set_num_threads(n0)
    np.testing.assert_array_equal(ref, one)


def test_bad_inputs():
    p, fm = models("j70")
    x = np.array([0, 0, 0, 0, 2.0, 0, 0, 0])
    with pytest.raises(IndexError):
        fast.rk4_step_fast(fm, x, 0.0, 1.0, 1.0, None, p.forces.n_plans, 5.0, 1.0, 0.2)
    with pytest.raises(IndexError):
        fast.rk4_step_fast(fm, x, 0.0, 1.0, 1.0, None, -1, 5.0, 1.0, 0.2)
    with pytest.raises(ValueError):
        fast.loads_fast(fm, u=2.0, v=0.0, phi=0.0, tws=5.0, twa=1.0, twist=1.0)
    with pytest.raises(ValueError):
        fast.rk4_step_fast(fm, np.zeros((2, 7)), 0.0, 1.0, 1.0, None, 0, 5.0, 1.0, 0.2)
    xx = np.tile(x, (3, 1))
    with pytest.raises(ValueError):
        fast.rk4_step_fast(fm, xx, 0.0, 1.0, 1.0, None, 0, 5.0, 1.0, 0.2, out=xx)
    out = np.empty_like(xx)
    assert fast.rk4_step_fast(fm, xx, 0.0, 1.0, 1.0, None, 0, 5.0, 1.0, 0.2, out=out) is out


# ------------------------------------------------------------------------------------------------
# the uncompiled path
# ------------------------------------------------------------------------------------------------
@pytest.mark.numba
@compiled_only
@pytest.mark.parametrize("name", YACHTS)
def test_python_kernels_equal_compiled(name):
    """``.py_func`` of the top kernels (their callees stay compiled) against the compiled kernels."""
    p, fm = models(name)
    kw = random_inputs(np.random.default_rng(6), 30, p.forces.n_plans)
    keys = ("u", "v", "phi", "p", "r", "tws", "twa", "delta", "reef", "flat", "twist", "plan")
    for i in range(30):
        args = [kw[k][i] for k in keys]
        args[-1] = int(args[-1])
        assert fast._loads.py_func(fm, *args) == pytest.approx(fast._loads(fm, *args), rel=1e-13, abs=1e-9)
    x = random_states(np.random.default_rng(7), 1)[0]
    c, w = (0.02, 0.9, 0.8, 0.1, 0), (8.0, 0.4)
    np.testing.assert_allclose(fast._rk4_s.py_func(fm, *x, *c, *w, 0.2), fast._rk4_s(fm, *x, *c, *w, 0.2),
                               rtol=1e-13, atol=1e-15)


_CHILD = r"""
import sys
import numpy as np
from racelab.physics import fast
from racelab.physics.dynamics import Controls, Wind, dynamic_model
from racelab.yachts import load_yacht
assert not fast.COMPILED
name, path_in, path_out = sys.argv[1:]
d = dict(np.load(path_in))
fm = fast.pack(dynamic_model(load_yacht(name)))
kw = {k[3:]: d[k] for k in d if k.startswith("kw_")}
ctl = Controls(*(d["ctl_" + k] for k in Controls._fields))
wind = Wind(*(d["wind_" + k] for k in Wind._fields))
x = d["x"]
np.savez(path_out, loads=np.array(fast.loads_fast(fm, **kw)),
         step=fast.rk4_step_fast(fm, x, *ctl, *wind, 0.2),
         final=fast.integrate_fixed_controls(fm, x[:2], Controls(*(a[:2] for a in ctl)),
                                             Wind(wind.tws[:2], wind.twd[:2]), 0.2, 20))
"""


def test_racelab_numba_0_path(tmp_path):
    """A child process with RACELAB_NUMBA=0 runs the same kernels as plain Python: same results."""
    name = "yd41"
    p, fm = models(name)
    kw = random_inputs(np.random.default_rng(8), 40, p.forces.n_plans)
    rng = np.random.default_rng(9)
    x = random_states(rng, 20)
    ctl, wind = random_controls(rng, 20, p.forces.n_plans)
    np.savez(tmp_path / "in.npz", x=x, **{"kw_" + k: v for k, v in kw.items()},
             **{"ctl_" + k: v for k, v in ctl._asdict().items()},
             **{"wind_" + k: v for k, v in wind._asdict().items()})
    env = dict(os.environ, RACELAB_NUMBA="0")
    res = subprocess.run([sys.executable, "-c", _CHILD, name, str(tmp_path / "in.npz"), str(tmp_path / "out.npz")],
                         env=env, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    child = np.load(tmp_path / "out.npz")
    _assert_loads_close(fast.FastLoads(*child["loads"]), forces(p.forces, **kw), p)
    np.testing.assert_allclose(child["step"], rk4_step(0.0, x, ctl, wind, p, 0.2), rtol=RTOL, atol=1e-12)
    if fast.COMPILED:  # plain-Python kernels and compiled kernels agree to the last bits or nearly
        np.testing.assert_allclose(child["step"], fast.rk4_step_fast(fm, x, *ctl, *wind, 0.2),
                                   rtol=1e-14, atol=1e-15)
        final = fast.integrate_fixed_controls(fm, x[:2], Controls(*(a[:2] for a in ctl)),
                                              Wind(wind.tws[:2], wind.twd[:2]), 0.2, 20)
        np.testing.assert_allclose(child["final"], final, rtol=1e-13, atol=1e-14)


def test_apparent_fast_equals_loads_fast():
    """The fleet engine's lean apparent-wind kernel gives loads_fast's aws and awa bit for bit."""
    import numpy as np

    from racelab.physics import fast
    from racelab.physics.dynamics import dynamic_model
    from racelab.yachts import load_yacht

    fm = fast.pack(dynamic_model(load_yacht("iacc")))
    rng = np.random.default_rng(3)
    n = 50
    x = np.zeros((n, 8))
    x[:, 2] = rng.uniform(-np.pi, np.pi, n)
    x[:, 3] = rng.uniform(-0.4, 0.4, n)
    x[:, 4] = rng.uniform(0.5, 6.0, n)
    x[:, 5] = rng.uniform(-0.3, 0.3, n)
    x[:, 6:] = rng.uniform(-0.05, 0.05, (n, 2))
    d, r, f, tw = rng.uniform(-0.2, 0.2, n), rng.uniform(0.6, 1.0, n), rng.uniform(0.5, 1.0, n), rng.uniform(0, 0.5, n)
    pl = np.zeros(n, np.int64)
    tws, twd = rng.uniform(2, 12, n), rng.uniform(-np.pi, np.pi, n)
    aws, awa = fast.apparent_fast(fm, x, d, r, f, tw, pl, tws, twd)
    twa = np.mod(twd - x[:, 2] + np.pi, 2 * np.pi) - np.pi
    ld = fast.loads_fast(fm, u=x[:, 4], v=x[:, 5], phi=x[:, 3], p=x[:, 6], r=x[:, 7], tws=tws, twa=twa, delta=d,
                         reef=r, flat=f, twist=tw, plan=pl)
    np.testing.assert_array_equal(aws, ld.aws)
    np.testing.assert_array_equal(awa, ld.awa)


def test_others_busy_reads_the_running_count(tmp_path):
    """/proc/loadavg's 4th field counts running tasks, this reader included: 2 or more (median) = busy."""
    from racelab.physics.fast import others_busy
    f = tmp_path / "loadavg"
    f.write_text("1.20 0.90 0.70 3/412 99999\n")
    assert others_busy(samples=3, gap=0.0, path=str(f))
    f.write_text("0.10 0.20 0.30 1/412 99999\n")
    assert not others_busy(samples=3, gap=0.0, path=str(f))
    assert not others_busy(samples=3, gap=0.0, path=str(tmp_path / "missing"))
    f.write_text("garbage\n")
    assert not others_busy(samples=3, gap=0.0, path=str(f))


@pytest.mark.skipif(not fast.COMPILED, reason="thread counts need numba")
def test_racelab_threads_sets_the_thread_count(monkeypatch):
    import numba

    top = numba.config.NUMBA_NUM_THREADS
    try:
        monkeypatch.setenv("RACELAB_THREADS", "1")
        assert fast.threads_for_run(True) == 1 and numba.get_num_threads() == 1
        monkeypatch.setenv("RACELAB_THREADS", "99")
        assert fast.threads_for_run(True) == top
        for bad in ("0", "two"):
            monkeypatch.setenv("RACELAB_THREADS", bad)
            with pytest.raises(ValueError, match="RACELAB_THREADS"):
                fast.threads_for_run(True)
        assert fast.threads_for_run(False) == 1          # serial work sets nothing
    finally:
        numba.set_num_threads(top)
