r"""The fleet engine's race loop compiled: many steps per call, no Python per step.

:func:`racelab.sim.fleet._engine` runs one race step as ~20 calls into numba kernels and NumPy, about
60 microseconds of interpreter time per step whatever the fleet size: for a solo race that is 90 % of
the run (issue 3's 1 NM leg in 210 ms, the physics and crew taking 30 ms of it). :func:`run_segment`
is the same step, in the same order with the same kernels, looped inside numba:

wind at the boats (:func:`racelab.wind.compiled.wind_at`) -> shadows
(:func:`racelab.wind.shadow._fleet_shadow`) -> apparent wind (``physics.fast._loads``) -> every
``k_ctl`` steps interactions (:func:`racelab.sim.interact._detect`) and crews
(:func:`racelab.crew.fleet_kernels.crew_step`) -> log -> race ends -> physics (``physics.fast._rk4_s``)
-> health -> next wind -> leg progress (:func:`racelab.crew.fleet_kernels.legs_step`).

It returns to Python only when Python has something to do, and the caller resumes it where it stopped:

* ``EXIT_EVENTS``: a crew step emitted events. They are decoded at once (their text reads the crew
  state of that moment, e.g. the current leg), then the step resumes after the crew (phase 1);
* ``EXIT_STEP``: a boat failed its health check or finished: Python writes the events and statuses;
* ``EXIT_YIELD``: ``max_steps`` steps ran (Ctrl-C is seen between calls, so a long race can still be
  interrupted and keeps what it logged);
* ``EXIT_DONE``: no race is being stepped any more.

Bit for bit the race of the per-step loop (``tests/sim/test_fleet_loop.py`` compares the two on every
built-in scenario, with and without interactions, solo, fleets and batches). Python crews (a person at
the helm), ``on_step`` callbacks and wind objects that are not :class:`~racelab.wind.models.WindField`
keep the per-step loop.

``loop`` (an int64 array) carries the loop state across calls: ``[step, phase, boat_steps]``.
"""

from __future__ import annotations

import math

import numpy as np

from racelab._jit import HAVE_NUMBA, njit
from racelab.crew import fleet_kernels as K
from racelab.physics import fast as F
from racelab.physics.fast import FastModel
from racelab.physics.dynamics import CAPSIZE_HEEL
from racelab.sim.interact import _detect_nb, _neighbours, detect_radius
from racelab.wind.compiled import wind_at
from racelab.wind.shadow import GRID_MIN_BOATS, _fleet_shadow, _fleet_shadow_parallel

if HAVE_NUMBA:  # pragma: no cover - depends on the environment
    from numba import prange
else:  # pragma: no cover
    prange = range

EXIT_DONE, EXIT_EVENTS, EXIT_STEP, EXIT_YIELD = 0, 1, 2, 3
#: From this many boats the loop steps physics and crews on numba's threads (the same numbers either way).
#: Lower than physics.fast.PARALLEL_MIN_BOATS: here a parallel region costs only its thread wake-up, no
#: Python call (idle 2-core machine, 100 boats: crews 222 us serial, 167 us on the threads; physics 194 /
#: 190 us).
PARALLEL_MIN_BOATS = 64
#: The interactions' candidate-pair list is built this far [m] beyond the rules' reach and kept until some
#: boat has moved half of it in x (a Verlet list: the same pairs are found, the list is rebuilt every few
#: tens of steps instead of every step; 100 yachts: 51 us per build)
NB_SKIN = 100.0
_PI = math.pi
_TWO_PI = 2.0 * math.pi


@njit(error_model="numpy", cross_module=True)
def _check_boat(fm, twist, plan):
    if plan < 0 or plan >= fm.plans.shape[0]:
        raise IndexError("plan index out of range")
    if twist < 0.0 or twist >= 1.0:
        raise ValueError("twist must lie in [0, 1) (t = 0 is the untwisted reference)")


@njit(error_model="numpy", cross_module=True)
def apparent_only(fm, u, v, p, r, tws, twa, reef, twist, plan):
    """(aws, awa) of ``physics.fast._loads`` without its forces: the same operations as its first lines
    (the apparent wind at the centre of effort, MODEL.md section 4), a fifth of its cost.
    ``tests/sim/test_fleet_loop.py`` checks it against ``_loads`` bit for bit."""
    ctwa = math.cos(twa)
    stwa = math.sin(twa)
    aws0, awa0 = F._apparent_wind(tws, ctwa, stwa, u, v)
    z_opt = F._plan_lookup(fm.plans, plan, F.T_ZCE, awa0)
    x_ce = F._plan_lookup(fm.plans, plan, F.T_XCE, awa0)
    z_ce = z_opt * reef * (1.0 - twist)
    return F._apparent_wind(tws, ctwa, stwa, u, v + r * x_ce + p * z_ce)


@njit(error_model="numpy", cross_module=True)
def _apparent(models, m_off, order, x, cd, cr, cf, ct, cp, tws, twd, aws, awa):
    # boats grouped by yacht type (order[m_off[k]:m_off[k + 1]] sail models[k]): one list access per type
    for k in range(len(models)):
        fm = models[k]
        for j in range(m_off[k], m_off[k + 1]):
            i = order[j]
            _check_boat(fm, ct[i], cp[i])
            twa = (twd[i] - x[i, 2] + np.pi) % (2.0 * np.pi) - np.pi
            aws[i], awa[i] = apparent_only(fm, x[i, 4], x[i, 5], x[i, 6], x[i, 7], tws[i], twa, cr[i], ct[i], cp[i])


@njit(error_model="numpy", cross_module=True)
def _rk4_boat(fm, i, x, xn, cd, cr, cf, ct, cp, tws, twd, active, dt):
    if not active[i]:
        for k in range(8):
            xn[i, k] = x[i, k]
        return
    _check_boat(fm, ct[i], cp[i])
    y = F._rk4_s(fm, x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], x[i, 5], x[i, 6], x[i, 7], cd[i], cr[i], cf[i],
                 ct[i], cp[i], tws[i], twd[i], dt)
    for k in range(8):
        xn[i, k] = y[k]


@njit(error_model="numpy", cross_module=True)
def _advance_boat(fm, i, x, xn, cd, cr, cf, ct, cp, tw_eff, td_eff, active, dt, lim_speed, bad_code, wt, t1, tws,
                  twd):
    """One boat's physics step, its health check (a failed boat stops: its state stays, bad_code says why)
    and the true wind at its new position at time t1; each writes boat i's entries only."""
    _rk4_boat(fm, i, x, xn, cd, cr, cf, ct, cp, tw_eff, td_eff, active, dt)
    bad_code[i] = 0
    c = _health(xn, i, lim_speed)
    if active[i] and c != 0:
        active[i] = False
        bad_code[i] = c
        for k in range(8):
            xn[i, k] = x[i, k]
    base, travel, comp_off, comp, tab_x, tab_y, tab_y2, wg = wt
    tws[i], twd[i] = wind_at(base, travel, comp_off, comp, tab_x, tab_y, tab_y2, wg[i], t1, xn[i, 0], xn[i, 1])


@njit(error_model="numpy", cross_module=True)
def _physics_serial(models, m_off, order, x, xn, cd, cr, cf, ct, cp, tw_eff, td_eff, active, dt, lim_speed,
                    bad_code, wt, t1, tws, twd):
    for k in range(len(models)):
        fm = models[k]
        for j in range(m_off[k], m_off[k + 1]):
            _advance_boat(fm, order[j], x, xn, cd, cr, cf, ct, cp, tw_eff, td_eff, active, dt, lim_speed, bad_code,
                          wt, t1, tws, twd)


@njit(error_model="numpy", parallel=True, cross_module=True)
def _group_parallel(par, plans, plan_ak, hull, foils, righting, order, lo, hi, x, xn, cd, cr, cf, ct, cp, tw_eff,
                    td_eff, active, dt, lim_speed, bad_code, base, travel, comp_off, comp, tab_x, tab_y, tab_y2, wg,
                    t1, tws, twd):
    # (the model's arrays passed apart and packed here, as physics.fast's parallel drivers do: numba's
    # parfor lowering cannot capture a namedtuple argument in the loop body)
    fm = FastModel(par, plans, plan_ak, hull, foils, righting)
    wt = (base, travel, comp_off, comp, tab_x, tab_y, tab_y2, wg)
    for j in prange(hi - lo):
        _advance_boat(fm, order[lo + j], x, xn, cd, cr, cf, ct, cp, tw_eff, td_eff, active, dt, lim_speed, bad_code,
                      wt, t1, tws, twd)


@njit(error_model="numpy", cross_module=True)
def _physics_parallel(models, m_off, order, x, xn, cd, cr, cf, ct, cp, tw_eff, td_eff, active, dt, lim_speed,
                      bad_code, wt, t1, tws, twd):
    base, travel, comp_off, comp, tab_x, tab_y, tab_y2, wg = wt
    for k in range(len(models)):
        fm = models[k]
        _group_parallel(fm.par, fm.plans, fm.plan_ak, fm.hull, fm.foils, fm.righting, order, m_off[k], m_off[k + 1],
                        x, xn, cd, cr, cf, ct, cp, tw_eff, td_eff, active, dt, lim_speed, bad_code, base, travel,
                        comp_off, comp, tab_x, tab_y, tab_y2, wg, t1, tws, twd)


@njit(error_model="numpy", cross_module=True)
def _health(x, i, lim_speed):
    """racelab.physics.dynamics.health of one boat: 0 ok, 1 non-finite, 2 capsized, 3 runaway."""
    finite = True
    for k in range(8):
        if not math.isfinite(x[i, k]):
            finite = False
    if not finite:
        return 1
    if abs(x[i, 3]) > CAPSIZE_HEEL:
        return 2
    if math.hypot(x[i, 4], x[i, 5]) > lim_speed[i] or abs(x[i, 7]) > 3.0 or abs(x[i, 6]) > 5.0:
        return 3
    return 0


@njit(error_model="numpy", cross_module=True)
def _wind(wp, wg, t, x, tws, twd):
    base, travel, comp_off, comp, tab_x, tab_y, tab_y2 = wp
    for i in range(x.shape[0]):
        tws[i], twd[i] = wind_at(base, travel, comp_off, comp, tab_x, tab_y, tab_y2, wg[i], t, x[i, 0], x[i, 1])


@njit(error_model="numpy", cross_module=True)
def fill_wind(wp, wg, t, x, tws, twd):
    """The true wind at every boat (x (N, 8)) at time t, into tws, twd."""
    _wind(wp, wg, t, x, tws, twd)


@njit(error_model="numpy", cross_module=True)
def run_segment(loop, max_steps, dt, cdt, k_ctl, parallel,
                models, m_off, order, wp, wg, x, xn, ctl, tws, twd, tw_eff, td_eff, aws, awa,
                crew, ev, auto, ia_on, shadow_on, sh_par, ia_par, race_of, bl, mast, ia_state,
                active, racing, race_steps, last, lim_speed, logs, bad_code, done):
    """Step the fleet until something needs Python (see the module docstring); returns the exit code.

    ``ctl`` = (delta, reef, flat, twist, plan); ``crew`` = the FleetCrew arrays in crew_step's order;
    ``ev`` = its event slots; ``ia_state`` = (fmax, src, code, part, vals, awa_last, have_awa (1,),
    duck_state, duck_pref, tacking); ``logs`` = (states, delta, reef, flat, twist, plan, aws, awa,
    tws, twd).
    """
    cd, cr, cf, ct, cp = ctl
    (fp, ip, fs, is_, legs, tws_grid, beat_tab, vmg_tab, prof_s, prof_f, prof_n, tab_tws, tab_twa, tab_reef,
     tab_flat, tab_plan, dual) = crew
    ev_n, ev_b, ev_c, ev_t, ev_v = ev
    fmax, src, code, part, vals, awa_last, have_awa, duck_state, duck_pref, tacking = ia_state
    st_log, d_log, r_log, f_log, t_log, p_log, aws_log, awa_log, tws_log, twd_log = logs
    n = x.shape[0]
    n_races = racing.size
    side = np.empty(n)
    theta = np.empty(n)
    per_race = np.zeros(n_races, dtype=np.int64)
    ran = 0
    # the Verlet list of candidate pairs (sim.interact._detect_nb): built at the first detection of a call
    nb_s = np.zeros(n, dtype=np.int64)
    nb_e = np.zeros(n, dtype=np.int64)
    nb = np.zeros(0, dtype=np.int64)
    nb_x = np.zeros(n)
    nb_r = -1.0
    while True:
        step = loop[0]
        t = step * dt
        if loop[1] == 0:
            # ---- wind at the boats, shadows, apparent wind ----
            if shadow_on:
                for i in range(n):
                    twa = (twd[i] - x[i, 2] + np.pi) % (2.0 * np.pi) - np.pi
                    a = awa_last[i] if have_awa[0] != 0 else twa
                    side[i] = 1.0 if twa >= 0.0 else -1.0
                    theta[i] = x[i, 2] + a
                # speed -> tw_eff, dtwd -> td_eff (as Interactions.shadow)
                if parallel:
                    _fleet_shadow_parallel(sh_par, x[:, 0].copy(), x[:, 1].copy(), theta, side, tws, mast, race_of,
                                           active, tw_eff, td_eff, fmax, src, n < GRID_MIN_BOATS)
                else:
                    _fleet_shadow(sh_par, x[:, 0].copy(), x[:, 1].copy(), theta, side, tws, mast, race_of, active,
                                  tw_eff, td_eff, fmax, src, n < GRID_MIN_BOATS)
                for i in range(n):
                    tw_eff[i] = tws[i] * tw_eff[i]
                    td_eff[i] = (twd[i] + td_eff[i]) % _TWO_PI
            else:
                for i in range(n):
                    tw_eff[i] = tws[i]
                    td_eff[i] = twd[i]
            _apparent(models, m_off, order, x, cd, cr, cf, ct, cp, tw_eff, td_eff, aws, awa)
            # ---- interactions and crews ----
            if step % k_ctl == 0:
                if ia_on:
                    for i in range(n):
                        awa_last[i] = awa[i]
                        duck_state[i] = is_[i, K.IS_N_STATE]
                        m = is_[i, K.IS_MODE]
                        tacking[i] = m == K.M_TACK_PID or m == K.M_TACK_PRESC
                    have_awa[0] = 1
                    K.course_prefs(fs, is_, x, td_eff, duck_pref)
                    reach = detect_radius(x, active, bl, ia_par)
                    moved = 0.0
                    for i in range(n):
                        moved = max(moved, abs(x[i, 0] - nb_x[i]))
                    if reach + 2.0 * moved > nb_r:      # a pair within reach may be missing: rebuild
                        nb_r = reach + NB_SKIN
                        nb_s, nb_e, nb = _neighbours(x, race_of, nb_r)
                        for i in range(n):
                            nb_x[i] = x[i, 0]
                    _detect_nb(x, td_eff, awa, race_of, active, bl, duck_state, duck_pref, tacking, fmax, src,
                               ia_par, code, part, vals, parallel, nb_s, nb_e, nb)
                for i in range(n):
                    ev_n[i] = 0
                if parallel:
                    K.crew_step_parallel(fp, ip, fs, is_, legs, tws_grid, beat_tab, vmg_tab, prof_s, prof_f, prof_n,
                                         tab_tws, tab_twa, tab_reef, tab_flat, tab_plan, auto, active, t, x, tw_eff,
                                         td_eff, aws, awa, cd, cr, cf, ct, cp, cdt, code, part, vals, ev_n, ev_b, ev_c,
                                         ev_t, ev_v, dual)
                else:
                    K.crew_step(fp, ip, fs, is_, legs, tws_grid, beat_tab, vmg_tab, prof_s, prof_f, prof_n, tab_tws,
                                tab_twa, tab_reef, tab_flat, tab_plan, auto, active, t, x, tw_eff, td_eff, aws, awa,
                                cd, cr, cf, ct, cp, cdt, code, part, vals, ev_n, ev_b, ev_c, ev_t, ev_v, dual)
                any_ev = False
                for i in range(n):
                    if ev_n[i] > 0:
                        any_ev = True
                        if ev_n[i] > ev_c.shape[1]:
                            raise RuntimeError("fleet crew event slots overflow")
                if any_ev:
                    loop[1] = 1
                    return EXIT_EVENTS
        loop[1] = 0
        # ---- log ----
        for i in range(n):
            for k in range(8):
                st_log[step, i, k] = x[i, k]
            d_log[step, i] = cd[i]
            r_log[step, i] = cr[i]
            f_log[step, i] = cf[i]
            t_log[step, i] = ct[i]
            p_log[step, i] = cp[i]
            aws_log[step, i] = aws[i]
            awa_log[step, i] = awa[i]
            tws_log[step, i] = tw_eff[i]
            twd_log[step, i] = td_eff[i]
        for r in range(n_races):
            if racing[r]:
                last[r] = step
        # ---- races that end at this step (time limit, or no boat racing) ----
        for r in range(n_races):
            per_race[r] = 0
        for i in range(n):
            if active[i]:
                per_race[race_of[i]] += 1
        any_racing = False
        for r in range(n_races):
            if racing[r] and (race_steps[r] == step or per_race[r] == 0):
                racing[r] = False
            any_racing = any_racing or racing[r]
        for i in range(n):
            if not racing[race_of[i]]:
                active[i] = False
        if not any_racing:
            return EXIT_DONE
        n_act = 0
        for i in range(n):
            if active[i]:
                n_act += 1
        loop[2] += n_act
        # ---- physics, health, the true wind at the new positions (per boat, on threads for a large fleet) ----
        wt = (wp[0], wp[1], wp[2], wp[3], wp[4], wp[5], wp[6], wg)
        if parallel:
            _physics_parallel(models, m_off, order, x, xn, cd, cr, cf, ct, cp, tw_eff, td_eff, active, dt, lim_speed,
                              bad_code, wt, (step + 1) * dt, tws, twd)
        else:
            _physics_serial(models, m_off, order, x, xn, cd, cr, cf, ct, cp, tw_eff, td_eff, active, dt, lim_speed,
                            bad_code, wt, (step + 1) * dt, tws, twd)
        stop = False
        for i in range(n):
            if bad_code[i] != 0:
                stop = True
        # ---- leg progress ----
        K.legs_step(fp, ip, fs, is_, legs, active, t + dt, x, xn, twd, done)
        for i in range(n):
            if done[i]:
                active[i] = False
                stop = True
        for i in range(n):
            for k in range(8):
                x[i, k] = xn[i, k]
        loop[0] = step + 1
        ran += 1
        if stop:
            return EXIT_STEP
        if ran >= max_steps:
            return EXIT_YIELD
