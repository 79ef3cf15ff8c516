"""Benchmarks (``racelab bench``): named speed figures, printed as one JSON object.

Timings are wall-clock best-of-N on this machine; they are reported, never asserted in tests
(timed tests flake on shared machines).
"""

from __future__ import annotations

import os
import platform
import time

import numpy as np


def _best_of(fn, n):
    best = np.inf
    out = None
    for _ in range(n):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def bench_polar(name: str, n_tws: int = 9, n_twa: int = 151, repeat: int = 3) -> dict:
    from racelab.vpp import polar
    from racelab.yachts import load_yacht

    y = load_yacht(name)
    tws = np.linspace(4, 24, n_tws)
    twa = np.linspace(30, 180, n_twa)
    polar(y, tws_kn=tws[:2], twa_deg=twa[:3])  # warm-up (imports, caches)
    t, p = _best_of(lambda: polar(y, tws_kn=tws, twa_deg=twa), repeat)
    return {f"polar_{name}_{n_tws}x{n_twa}_s": round(t, 3),
            f"polar_{name}_converged_fraction": round(float(p.table["converged"].mean()), 4)}


def bench_forces(name: str = "yd41", n: int = 100_000, repeat: int = 5) -> dict:
    from racelab.physics.forces import forces
    from racelab.physics.model import compile_yacht
    from racelab.yachts import load_yacht

    m = compile_yacht(load_yacht(name))
    rng = np.random.default_rng(0)
    kw = dict(u=rng.uniform(1, 5, n), v=rng.uniform(-0.3, 0.3, n), phi=rng.uniform(-0.4, 0.4, n),
              tws=rng.uniform(2, 10, n), twa=rng.uniform(-3, 3, n), delta=rng.uniform(-0.1, 0.1, n))
    t, _ = _best_of(lambda: forces(m, **kw), repeat)
    return {"force_evals_per_s": round(n / t), "force_eval_batch": n}


def bench_dynamics(repeat: int = 3) -> dict:
    """Single-boat and fleet stepping speed of the 4-DoF model (numba kernels where compiled)."""
    from racelab.physics import fast
    from racelab.physics.dynamics import Controls, Wind, dynamic_model, rk4_step
    from racelab.yachts import load_yacht

    p = dynamic_model(load_yacht("yd41"))
    fm = fast.pack(p)
    x0 = np.array([0, 0, -0.8, -0.2, 3.5, -0.2, 0, 0.0])
    fast.integrate_fixed_controls(fm, x0, Controls(delta=0.02), Wind(5.0, 0.0), 0.2, 10)   # compile / load
    t1, _ = _best_of(lambda: fast.integrate_fixed_controls(fm, x0, Controls(delta=0.02), Wind(5.0, 0.0), 0.2, 5000),
                     repeat)
    xs = np.tile(x0, (1000, 1))
    z, o = np.zeros(1000), np.ones(1000)
    plan = np.zeros(1000, dtype=np.intp)
    fast.rk4_step_fast(fm, xs, z, o, o, z, plan, 5 * o, z, 0.2)
    t2, _ = _best_of(lambda: [fast.rk4_step_fast(fm, xs, z, o, o, z, plan, 5 * o, z, 0.2) for _ in range(20)], repeat)
    t3, _ = _best_of(lambda: [rk4_step(0.0, x0, Controls(delta=0.02), Wind(5.0, 0.0), p, 0.2) for _ in range(200)], 1)
    return {"numba_compiled": bool(fast.COMPILED),
            "single_boat_5000_steps_ms": round(1e3 * t1, 2),
            "fleet_1000_boat_steps_per_s": round(20 * 1000 / t2),
            "numpy_reference_single_boat_step_us": round(1e6 * t3 / 200, 1)}


def bench_race(name: str = "table1", repeat: int = 2) -> dict:
    """Wall time of a built-in race with the full crew logic, no recording (VPP tables cached first),
    on the fleet engine (``racelab race``'s default) and on the reference Python loop."""
    from racelab.sim.run import run
    from racelab.sim.scenario import load_scenario

    sc = load_scenario(name)
    out = {}
    for engine in ("fleet", "reference"):
        run(sc, engine=engine)  # builds and caches the VPP targets and trim tables (and compiles)
        t, r = _best_of(lambda: run(sc, engine=engine), repeat)
        sim_t = float(r.log.t[-1])
        tag = f"race_{name}" if engine == "fleet" else f"race_{name}_reference"
        out.update({f"{tag}_wall_s": round(t, 3), f"{tag}_simulated_s": round(sim_t, 1),
                    f"{tag}_x_real_time": round(sim_t / t, 1)})
    return out


def bench_mile(repeat: int = 3) -> dict:
    """Issue 3's figure: the Table 1 leg scaled to 1 NM upwind (solo IACC, oscillating wind, full crew
    logic, ends when the mark is abeam on the port layline), no recording; the paper's MATLAB took 60 s."""
    import tomllib
    from importlib import resources

    from racelab.sim.run import run
    from racelab.sim.scenario import scenario_from_dict

    d = tomllib.loads((resources.files("racelab.sim") / "scenarios" / "table1.toml").read_text())
    d["course"] = {"kind": "custom", "start": {"name": "M1", "x_m": 0.0, "y_m": 0.0},
                   "marks": [{"name": "M2", "x_m": 0.0, "y_m": 1852.0}], "twd_deg": 0.0}
    sc = scenario_from_dict(d)
    out = {}
    for engine in ("fleet", "reference"):
        run(sc, engine=engine)
        t, r = _best_of(lambda: run(sc, engine=engine), repeat)
        tag = "mile" if engine == "fleet" else "mile_reference"
        out.update({f"{tag}_wall_ms": round(1e3 * t, 1), f"{tag}_simulated_s": round(float(r.log.t[-1]), 1),
                    f"{tag}_steps": int(len(r.log.t) - 1), f"{tag}_status": r.boats[0]["status"]})
    return out


def bench_record(t_max: float = 1800.0, repeat: int = 3) -> dict:
    """Time to record a 3-boat race (Test case 1 cut to ``t_max``: 9,000 steps at 1,800 s) to .rrd and Parquet."""
    import dataclasses
    import tempfile

    from racelab.record import write_race
    from racelab.record.rerun_rec import write_rrd
    from racelab.sim.race import run_race
    from racelab.sim.scenario import load_scenario

    r = run_race(dataclasses.replace(load_scenario("test_case_1"), t_max=t_max))
    with tempfile.TemporaryDirectory() as d:
        tp, _ = _best_of(lambda: write_race(r, d, run_id="b"), repeat)
        tr, _ = _best_of(lambda: write_rrd(r, f"{d}/b.rrd"), repeat)
    return {"record_steps": int(len(r.log.t) - 1), "record_boats": len(r.boats),
            "record_parquet_s": round(tp, 3), "record_rrd_s": round(tr, 3), "record_total_s": round(tp + tr, 3)}


def run_benchmarks(quick: bool = False, realtime: bool = False) -> dict:
    """All benchmark figures as one flat dict (fleet, sweep and real-time figures prefixed)."""
    out = {"machine": platform.machine(), "python": platform.python_version(), "cpus": os.cpu_count(),
           "load_avg_1min_start": round(os.getloadavg()[0], 2)}
    out.update(bench_forces(n=20_000 if quick else 100_000))
    for name in ("yd41",) if quick else ("yd41", "iacc", "j70"):
        out.update(bench_polar(name, repeat=1 if quick else 3))
    out.update(bench_dynamics(repeat=1 if quick else 3))
    out.update(bench_race(repeat=1 if quick else 2))
    out.update(bench_mile(repeat=1 if quick else 3))
    out.update(bench_record(t_max=300.0 if quick else 1800.0, repeat=1 if quick else 3))
    from racelab.sim.fleet import bench_fleet
    out.update({f"fleet.{k}": v for k, v in bench_fleet(quick).items()})
    from racelab.sweep.bench import bench_sweep
    out.update({f"sweep.{k}": v for k, v in bench_sweep(quick, workers=(1,) if quick else (1, 2)).items()})
    if realtime:
        from racelab.helm.pacing import bench_realtime
        import os as _os

        _os.environ.setdefault("SDL_VIDEODRIVER", "dummy")      # the console drawn off-screen if no display
        for tag, prio in (("realtime", "realtime"), ("realtime_normal_priority", "normal")):
            r = bench_realtime(t_max=30.0 if quick else 60.0, console=True, priority=prio)
            out.update({f"{tag}.{k}": v for k, v in r.items() if not isinstance(v, (list, tuple))})
    out["load_avg_1min_end"] = round(os.getloadavg()[0], 2)
    return out
