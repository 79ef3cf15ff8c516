"""Where the time of issue 3's 1 NM leg goes: each piece of the compiled race loop timed alone.

    .venv/bin/python benchmarks/mile_profile.py [--reps 3413] [--boats 1]

Runs the leg of ``racelab bench`` (``mile_*``: Table 1 scaled to 1 NM upwind, solo IACC, full crew
logic, no recording) once through :func:`racelab.sim.fleet.run_fleet`, keeps the arrays the compiled
loop (:func:`racelab.sim.fleet_loop.run_segment`) stepped, then times each of its pieces ``reps``
times inside a compiled loop (no Python call per repetition, so the figures add up to the loop's):

* ``physics``: one RK4 step of the 4-DoF model (four force evaluations, ``physics.fast._rk4_s``), the
  health check and the true wind at the new position (``sim.fleet_loop._advance_boat``);
* ``crew``: helmsman + tailer + navigator (``crew.fleet_kernels.crew_step``);
* ``apparent``: the apparent wind the crew sees (``sim.fleet_loop.apparent_only``);
* ``wind``: the true wind at the boat alone (``wind.compiled.wind_at``; part of ``physics``, not summed);
* ``legs``: the mark / finish test (``crew.fleet_kernels.legs_step``).

Prints one JSON object: microseconds per boat-step of each piece, their sum, the whole loop's
microseconds per step (the race itself) and the share of each piece. Measured, never asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import time
import tomllib
from importlib import resources

import numpy as np


def _leg():
    from racelab.sim.scenario import scenario_from_dict

    d = tomllib.loads((resources.files("racelab.sim") / "scenarios" / "table1.toml").read_text())
    d["course"] = {"kind": "custom", "start": {"name": "M1", "x_m": 0.0, "y_m": 0.0},
                   "marks": [{"name": "M2", "x_m": 0.0, "y_m": 1852.0}], "twd_deg": 0.0}
    return scenario_from_dict(d)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=3413, help="repetitions of each piece (default: the leg's steps)")
    args = ap.parse_args(argv)

    import numba

    from fleet_profile import t_apparent, t_crew, t_legs, t_physics   # (this folder: the same kernel loops)

    from racelab.sim import fleet as FM
    from racelab.sim import fleet_loop as FL
    from racelab.wind.compiled import wind_at

    captured = {}
    real = FL.run_segment

    def spy(*a):
        captured.setdefault("args", a)
        return real(*a)

    sc = _leg()
    FM.run_fleet(sc, interactions=None)                      # compile / load the kernels
    t0 = time.perf_counter()
    r = FM.run_fleet(sc, interactions=None)
    wall = time.perf_counter() - t0
    steps = len(r.log.t) - 1
    FL.run_segment = spy
    try:
        FM.run_fleet(sc, interactions=None)
    finally:
        FL.run_segment = real
    (loop, max_steps, dt, cdt, k_ctl, parallel, models, m_off, order, wp, wg, x, xn, ctl, tws, twd, tw_eff, td_eff, aws, awa,
     crew, ev, auto, ia_on, shadow_on, sh_par, ia_par, race_of, bl, mast, ia_state, active, racing, race_steps,
     last, lim_speed, logs, bad, done) = captured["args"]
    # a representative mid-leg state: the race's state half way
    x[:] = r.log.states[steps // 2]
    for k, name in enumerate(("delta", "reef", "flat", "twist", "plan")):
        ctl[k][:] = r.log.controls[name][steps // 2]
    tws[:], twd[:] = r.log.tws[steps // 2], r.log.twd[steps // 2]
    active[:] = True
    code, part, vals = ia_state[2], ia_state[3], ia_state[4]
    fs, is_ = crew[2], crew[3]

    @numba.njit
    def t_wind(n, wp, x, dt):
        base, travel, comp_off, comp, tab_x, tab_y, tab_y2 = wp
        s = 0.0
        for k in range(n):
            a, b = wind_at(base, travel, comp_off, comp, tab_x, tab_y, tab_y2, 0, k * dt, x[0, 0], x[0, 1])
            s += a + b
        return s

    out = {"boats": int(x.shape[0]), "steps": steps, "loop_us_per_step": round(1e6 * wall / steps, 2)}
    crew_t = tuple(crew)
    pieces = {
        "physics": lambda n: t_physics(n, False, models, m_off, order, x, xn, ctl, tws, twd, active, dt, lim_speed,
                                       bad, tuple(wp) + (wg,)),
        "crew": lambda n: t_crew(n, False, 300.0, crew_t, ev, auto, active, x, tws, twd, aws, awa, ctl, cdt, code,
                                 part, vals),
        "apparent": lambda n: t_apparent(n, models, m_off, order, x, ctl, tws, twd, aws, awa),
        "wind": lambda n: t_wind(n, wp, x, dt),
        "legs": lambda n: t_legs(n, crew_t, active, x, twd, done, dt),
    }
    fs0, is0 = fs.copy(), is_.copy()
    for name, f in pieces.items():
        f(2)
        fs[:], is_[:] = fs0, is0
        t0 = time.perf_counter()
        f(args.reps)
        out[f"{name}_us"] = round(1e6 * (time.perf_counter() - t0) / args.reps, 3)
        fs[:], is_[:] = fs0, is0
    total = sum(out[f"{k}_us"] for k in pieces if k != "wind")
    out["pieces_sum_us"] = round(total, 3)
    out["rest_us"] = round(out["loop_us_per_step"] - total, 3)    # logging, race bookkeeping, event exits
    for k in pieces:
        out[f"{k}_share"] = round(out[f"{k}_us"] / out["loop_us_per_step"], 3)
    out["load_average"] = round(os.getloadavg()[0], 2)
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
