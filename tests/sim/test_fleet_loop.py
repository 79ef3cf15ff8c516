"""The compiled race loop (racelab.sim.fleet_loop) sails the race of the per-step Python loop, bit for bit."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from racelab.errors import ConfigError
from racelab.physics import fast as F
from racelab.sim import fleet as FM
from racelab.sim.fleet import fleet_scenario, run_batch, run_fleet
from racelab.sim.interact import InteractionParams
from racelab.sim.scenario import load_scenario, scenario_from_dict
from racelab.wind.models import from_dict
from racelab.yachts import load_yacht

pytestmark = pytest.mark.skipif(not F.COMPILED, reason="the compiled loop needs numba")


def assert_same_race(a, b):
    la, lb = a.log, b.log
    assert la.t.shape == lb.t.shape
    np.testing.assert_array_equal(la.states, lb.states)
    for k in la.controls:
        np.testing.assert_array_equal(la.controls[k], lb.controls[k])
    for k in ("aws", "awa", "tws", "twd"):
        np.testing.assert_array_equal(getattr(la, k), getattr(lb, k))
    assert repr(la.events) == repr(lb.events)          # repr: NaN values compare equal
    assert list(la.status) == list(lb.status)
    np.testing.assert_array_equal(la.finished, lb.finished)


def _both(sc, **kw):
    a = run_fleet(sc, compiled=False, **kw)
    b = run_fleet(sc, compiled=True, **kw)
    return a, b


@pytest.mark.parametrize("name", ["table1", "test_case_1", "test_case_2", "test_case_3"])
@pytest.mark.parametrize("interactions", [None, InteractionParams()], ids=["alone", "interactions"])
def test_compiled_loop_is_the_python_loop(name, interactions):
    sc = load_scenario(name)
    if name != "table1":
        sc = dataclasses.replace(sc, t_max=1500.0)
    a, b = _both(sc, interactions=interactions)
    assert_same_race(a, b)
    assert len(b.events) > 10


def test_default_is_compiled_and_reports_the_same_timing_fields():
    sc = load_scenario("table1")
    run_fleet(sc, interactions=None)
    assert set(FM.last_timing) >= {"setup", "steps", "boat_steps", "n_steps"}
    assert FM.last_timing["n_steps"] == FM.last_timing["boat_steps"] > 1000


def test_a_70_boat_fleet_with_interactions():
    """Threads (>= 64 boats), the shadows' cell grid; crossings, ducks, clean-air tacks all happen."""
    sc = fleet_scenario(70, spacing=60.0, t_max=240.0)
    a, b = _both(sc, interactions=InteractionParams())
    assert_same_race(a, b)
    kinds = {e[3] for e in b.events}
    assert kinds & {"cross_tack", "duck", "hold", "clear_air_tack", "cover_tack"}


def _mixed_batch():
    """Three yacht types, travelling noisy wind, a trend, a recorded-like series: races of different lengths."""
    base = load_scenario("table1")
    winds = [
        {"tws_ms": 6.0, "twd_deg": 10.0, "tws_noise": {"std_ms": 0.4, "correlation_time_s": 60.0},
         "twd_noise": {"std_deg": 4.0, "correlation_time_s": 90.0}, "travel": {}},
        {"tws_ms": 4.5, "twd_deg": 350.0, "twd_trend": {"rate_deg_per_min": 1.0},
         "twd_oscillation": {"amplitude_deg": 8.0, "period_s": 240.0}},
    ]
    out = []
    for k, (yacht, w) in enumerate([("iacc", winds[0]), ("j70", winds[1]), ("yd41", winds[0]), ("j70", winds[0])]):
        y = load_yacht(yacht)
        boats = tuple(dataclasses.replace(b, yacht=y) for b in base.boats)
        sc = dataclasses.replace(base, name=f"mixed-{k}", boats=boats, seed=k, t_max=300.0 + 100.0 * k,
                                 wind=from_dict(w))
        out.append(sc)
    return out


def test_batch_of_mixed_yachts_and_winds():
    scs = _mixed_batch()
    a = run_batch(scs, compiled=False)
    b = run_batch(scs, compiled=True)
    for ra, rb in zip(a, b):
        assert_same_race(ra, rb)
    assert len({len(r.log.t) for r in b}) > 1


def test_parallel_kernels_in_the_loop():
    """300 boats: physics and crews on numba's threads inside the compiled loop."""
    base = dataclasses.replace(load_scenario("table1"), t_max=20.0)
    scs = [dataclasses.replace(base, name=f"t-{k}", seed=k) for k in range(300)]
    a = run_batch(scs, compiled=False)
    b = run_batch(scs, compiled=True)
    for k in (0, 150, 299):
        assert_same_race(a[k], b[k])


@pytest.mark.skipif(not F.COMPILED, reason="thread counts need numba")
def test_one_thread_or_all_give_the_same_race(monkeypatch):
    """The thread count (RACELAB_THREADS, or one thread while other processes are busy) changes the
    speed only: a 70-boat fleet with every interaction, bit for bit."""
    import numba

    sc = fleet_scenario(70, spacing=45.0, t_max=40.0)
    try:
        monkeypatch.setenv("RACELAB_THREADS", "1")
        a = run_fleet(sc)
        monkeypatch.setenv("RACELAB_THREADS", str(numba.config.NUMBA_NUM_THREADS))
        b = run_fleet(sc)
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    assert_same_race(a, b)


def test_a_capsize_ends_that_boat_only():
    """A health failure mid-race (EXIT_STEP): the boat's race ends with the event, the others sail on."""
    sc = load_scenario("test_case_1")
    boats = list(sc.boats)
    boats[1] = dataclasses.replace(boats[1], initial=(0.0, 2.0, 0.0, math.radians(85.0)))
    sc = dataclasses.replace(sc, boats=tuple(boats), t_max=120.0)
    a, b = _both(sc, interactions=InteractionParams())
    assert_same_race(a, b)
    assert b.log.status[1].startswith("capsized") and b.log.status[0] == "racing"
    assert any(e[3] == "race_end" and e[1] == 1 for e in b.events)


def test_ctrl_c_between_segments_keeps_the_partial_race(monkeypatch):
    from racelab.sim import fleet_loop as FL

    real = FL.run_segment
    calls = {"n": 0}

    def interrupted(*args):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(FL, "run_segment", interrupted)
    r = run_fleet(load_scenario("table1"), interactions=None, compiled=True)
    assert r.log.aborted and "Ctrl-C" in r.log.aborted
    assert 1 < len(r.log.t) < 1693 and np.isfinite(r.log.states).all()
    assert r.events[-1][3] == "aborted"
    assert r.boats[0]["status"] == "interrupted (Ctrl-C)"


def test_compiled_true_refuses_what_it_cannot_run():
    sc = load_scenario("table1")
    with pytest.raises(ConfigError) as e:
        run_fleet(sc, compiled=True, on_step=lambda *a: False)
    assert e.value.field == "compiled"


def test_a_one_mile_leg_finishes():
    """Issue 3's benchmark leg (racelab bench: mile_*) through the compiled loop."""
    import tomllib
    from importlib import resources

    d = tomllib.loads((resources.files("racelab.sim") / "scenarios" / "table1.toml").read_text())
    d["course"] = {"kind": "custom", "start": {"name": "M1", "x_m": 0.0, "y_m": 0.0},
                   "marks": [{"name": "M2", "x_m": 0.0, "y_m": 1852.0}], "twd_deg": 0.0}
    sc = scenario_from_dict(d)
    a, b = _both(sc, interactions=None)
    assert_same_race(a, b)
    assert b.boats[0]["status"] == "finished"


def test_apparent_only_is_the_force_model_apparent_wind():
    """The loop's apparent wind skips the forces: the same aws, awa as physics.fast._loads, bit for bit."""
    from racelab.sim.fleet_loop import apparent_only
    from racelab.sim.race import _dynamic

    rng = np.random.default_rng(7)
    for yacht in ("iacc", "j70", "yd41"):
        fm = F.pack(_dynamic(load_yacht(yacht)))
        for _ in range(300):
            u, v = rng.uniform(-1.0, 8.0), rng.uniform(-1.0, 1.0)
            phi, p, r = rng.uniform(-0.5, 0.5), rng.uniform(-0.2, 0.2), rng.uniform(-0.3, 0.3)
            tws, twa = rng.uniform(0.0, 15.0), rng.uniform(-math.pi, math.pi)
            reef, flat, twist = rng.uniform(0.5, 1.0), rng.uniform(0.5, 1.0), rng.uniform(0.0, 0.9)
            plan = int(rng.integers(0, fm.plans.shape[0]))
            ld = F._loads(fm, u, v, phi, p, r, tws, twa, 0.05, reef, flat, twist, plan)
            assert apparent_only(fm, u, v, p, r, tws, twa, reef, twist, plan) == (ld[4], ld[5])
