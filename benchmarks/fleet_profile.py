"""Where a fleet step's time goes: each kernel of the compiled race loop timed alone, serial and on the threads.

    .venv/bin/python benchmarks/fleet_profile.py [--boats 100] [--reps 300]

Runs the ``bench_fleet`` race (``fleet_scenario(N)``, every interaction on, 60 s) once through
:func:`racelab.sim.fleet.run_fleet`, keeps the arrays the compiled loop
(:func:`racelab.sim.fleet_loop.run_segment`) stepped, sets them to the race's state half way, then times
``reps`` calls of each piece inside a compiled loop (best of three), serially (``_ser_us``) and with the
loop's threaded variant (``_par_us``; the same for pieces that have none):

* ``physics``: RK4, health check and the next wind per boat (``fleet_loop._advance_boat``);
* ``crew``: helmsman + tailer + navigator of every boat (``crew.fleet_kernels.crew_step``);
* ``apparent``, ``wind``: the apparent and the true wind at every boat;
* ``shadow``: the wind shadows (``wind.shadow._fleet_shadow``);
* ``detect``: the interactions, including the neighbour list (``sim.interact._detect``);
* ``legs``: the mark / finish test.

Prints one JSON object (microseconds per fleet step; ``load`` = the 1-minute load average). Measured,
never asserted; on a shared machine the spread between runs is large.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numba
import numpy as np

from racelab.crew import fleet_kernels as K
from racelab.sim import fleet as FM
from racelab.sim import fleet_loop as FL
from racelab.sim.interact import _detect
from racelab.wind.shadow import _fleet_shadow, _fleet_shadow_parallel


@numba.njit
def t_physics(n, par, models, m_off, order, x, xn, ctl, tws, twd, active, dt, lim_speed, bad, wt):
    # (also benchmarks/mile_profile.py's pieces: t_physics, t_apparent, t_crew, t_legs)
    cd, cr, cf, ct, cp = ctl
    t2, d2 = tws.copy(), twd.copy()
    for k in range(n):
        if par:
            FL._physics_parallel(models, m_off, order, x, xn, cd, cr, cf, ct, cp, tws, twd, active, dt, lim_speed,
                                 bad, wt, (k + 1) * dt, t2, d2)
        else:
            FL._physics_serial(models, m_off, order, x, xn, cd, cr, cf, ct, cp, tws, twd, active, dt, lim_speed, bad,
                               wt, (k + 1) * dt, t2, d2)


@numba.njit
def t_apparent(n, models, m_off, order, x, ctl, tws, twd, aws, awa):
    cd, cr, cf, ct, cp = ctl
    for _ in range(n):
        FL._apparent(models, m_off, order, x, cd, cr, cf, ct, cp, tws, twd, aws, awa)


@numba.njit
def t_wind(n, wp, wg, x, tws, twd, dt):
    for k in range(n):
        FL._wind(wp, wg, k * dt, x, tws, twd)


@numba.njit
def t_shadow(n, par, sh_par, x, theta, side, tws, mast, race_of, active, a, b, fmax, src):
    for k in range(n):
        if par:
            _fleet_shadow_parallel(sh_par, x[:, 0].copy(), x[:, 1].copy(), theta, side, tws, mast, race_of, active,
                                   a, b, fmax, src, False)
        else:
            _fleet_shadow(sh_par, x[:, 0].copy(), x[:, 1].copy(), theta, side, tws, mast, race_of, active, a, b, fmax,
                          src, False)


@numba.njit
def t_detect(n, par, x, td, awa, race_of, active, bl, ds, dp, tacking, fmax, src, ia_par, code, part, vals):
    for k in range(n):
        _detect(x, td, awa, race_of, active, bl, ds, dp, tacking, fmax, src, ia_par, code, part, vals, par)


@numba.njit
def t_crew(n, par, t0, crew, ev, auto, active, x, tws, twd, aws, awa, ctl, cdt, code, part, vals):
    (fp, ip, fs, is_, legs, tws_grid, beat_tab, vmg_tab, prof_s, prof_f, prof_n, tab_tws, tab_twa, tab_reef,
     tab_flat, tab_plan, dual) = crew
    ev_n, ev_b, ev_c, ev_t, ev_v = ev
    cd, cr, cf, ct, cp = ctl
    for k in range(n):
        for i in range(ev_n.size):
            ev_n[i] = 0
        if par:
            K.crew_step_parallel(fp, ip, fs, is_, legs, tws_grid, beat_tab, vmg_tab, prof_s, prof_f, prof_n, tab_tws, tab_twa,
                    tab_reef, tab_flat, tab_plan, auto, active, t0 + k * cdt, x, tws, twd, aws, awa, cd, cr, cf,
                    ct, cp, cdt, code, part, vals, ev_n, ev_b, ev_c, ev_t, ev_v, dual)
        else:
            K.crew_step(fp, ip, fs, is_, legs, tws_grid, beat_tab, vmg_tab, prof_s, prof_f, prof_n, tab_tws, tab_twa,
                    tab_reef, tab_flat, tab_plan, auto, active, t0 + k * cdt, x, tws, twd, aws, awa, cd, cr, cf,
                    ct, cp, cdt, code, part, vals, ev_n, ev_b, ev_c, ev_t, ev_v, dual)


@numba.njit
def t_legs(n, crew, active, x, twd, done, dt):
    fp, ip, fs, is_, legs = crew[0], crew[1], crew[2], crew[3], crew[4]
    for k in range(n):
        K.legs_step(fp, ip, fs, is_, legs, active, k * dt, x, x, twd, done)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--boats", type=int, default=100)
    ap.add_argument("--reps", type=int, default=300)
    args = ap.parse_args(argv)
    n_b, reps = args.boats, args.reps
    sc = FM.fleet_scenario(n_b, spacing=max(30.0, 4000.0 / n_b), t_max=60.0)
    FM.run_fleet(FM.fleet_scenario(3, t_max=2.0))
    captured = {}
    real = FL.run_segment

    def spy(*a):
        captured.setdefault("args", a)
        return real(*a)

    FM.run_fleet(sc)
    t0 = time.perf_counter()
    r = FM.run_fleet(sc)
    wall = time.perf_counter() - t0
    FL.run_segment = spy
    try:
        FM.run_fleet(sc)
    finally:
        FL.run_segment = real
    (loop, max_steps, dt, cdt, k_ctl, parallel, models, m_off, order, wp, wg, x, xn, ctl, tws, twd, tw_eff, td_eff,
     aws, awa, crew, ev, auto, ia_on, shadow_on, sh_par, ia_par, race_of, bl, mast, ia_state, active, racing,
     race_steps, last, lim_speed, logs, bad, done) = captured["args"]
    steps = len(r.log.t) - 1
    k = steps // 2
    x[:] = r.log.states[k]
    for j, name in enumerate(("delta", "reef", "flat", "twist", "plan")):
        ctl[j][:] = r.log.controls[name][k]
    tws[:], twd[:] = r.log.tws[k], r.log.twd[k]
    tw_eff[:], td_eff[:] = tws, twd
    aws[:], awa[:] = r.log.aws[k], r.log.awa[k]
    active[:] = True
    fmax, src, code, part, vals, awa_last, have_awa, duck_state, duck_pref, tacking = ia_state
    fs, is_ = crew[2], crew[3]
    side = np.where(((twd - x[:, 2] + np.pi) % (2 * np.pi) - np.pi) >= 0, 1.0, -1.0)
    theta = x[:, 2] + awa
    sa, sb = np.empty(n_b), np.empty(n_b)
    crew_t = tuple(crew)
    tacking[:] = False
    wt = tuple(wp) + (wg,)
    pieces = {
        "physics": lambda n, p: t_physics(n, p, models, m_off, order, x, xn, ctl, tws, twd, active, dt, lim_speed,
                                          bad, wt),
        "crew": lambda n, p: t_crew(n, p, 30.0, crew_t, ev, auto, active, x, tw_eff, td_eff, aws, awa, ctl, cdt, code,
                                    part, vals),
        "apparent": lambda n, p: t_apparent(n, models, m_off, order, x, ctl, tws, twd, aws, awa),
        "wind": lambda n, p: t_wind(n, wp, wg, x.copy(), tws.copy(), twd.copy(), dt),
        "shadow": lambda n, p: t_shadow(n, p, sh_par, x, theta, side, tws, mast, race_of, active, sa, sb, fmax, src),
        "detect": lambda n, p: t_detect(n, p, x, td_eff, awa, race_of, active, bl, duck_state, duck_pref, tacking,
                                        fmax, src, ia_par, code, part, vals),
        "legs": lambda n, p: t_legs(n, crew_t, active, x.copy(), twd, done.copy(), dt),
    }
    out = {"boats": n_b, "race_us_per_step": round(1e6 * wall / steps, 1), "threads": numba.get_num_threads()}
    fs0, is0 = fs.copy(), is_.copy()
    ctl0 = [c.copy() for c in ctl]
    code0, part0, vals0 = code.copy(), part.copy(), vals.copy()
    for name, f in pieces.items():
        for p in (False, True):
            f(2, p)
            best = np.inf
            for _ in range(3):
                fs[:], is_[:] = fs0, is0
                code[:], part[:], vals[:] = code0, part0, vals0
                for c, c0 in zip(ctl, ctl0):
                    c[:] = c0
                t0 = time.perf_counter()
                f(reps, p)
                best = min(best, (time.perf_counter() - t0) / reps)
            out[f"{name}_{'par' if p else 'ser'}_us"] = round(1e6 * best, 1)
    out["load"] = round(os.getloadavg()[0], 2)
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
