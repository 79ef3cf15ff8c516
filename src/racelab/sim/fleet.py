r"""The vectorised fleet engine: many yachts, and many independent races, stepped together.

:func:`run_fleet` sails a :class:`~racelab.sim.race.Scenario` like :func:`~racelab.sim.race.run_race`
and returns the same :class:`~racelab.sim.race.RaceResult` (so :func:`racelab.record.write_race`
records it unchanged), but every per-step piece is one vectorised call for the whole fleet:

* physics: one :func:`racelab.physics.fast.rk4_step_fast` per yacht type (and one
  :func:`~racelab.physics.fast.loads_fast` for the apparent wind the crews see);
* crews: one compiled :class:`racelab.crew.fleet.FleetCrew` step for every automatic crew (helmsman,
  tailer, navigator); boats named in ``external`` are sailed by Python objects with the
  ``step(obs, dt)`` protocol of :class:`racelab.sim.loop.CrewLike` (a person at the helm), as in
  :func:`racelab.sim.loop.simulate`;
* wind: one ``sample(t, x, y)`` per distinct wind field, then the fleet's wind shadows
  (:mod:`racelab.wind.shadow`) and the crossing / clean-air / covering detection
  (:mod:`racelab.sim.interact`) when ``interactions`` is given.

:func:`run_batch` steps many scenarios as one fleet: each boat carries a race id, wind is per race,
interactions only act within a race, each boat (and each race) finishes independently, and each
scenario's result is the one :func:`run_fleet` gives for it alone, bit for bit.

Order of one step (the reference's, :func:`racelab.sim.loop.simulate`): wind at the boats -> shadows
-> apparent wind -> (every ``control_dt``) interactions and crews -> log -> physics -> health -> leg
progress / finish.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from racelab.crew.fleet import FleetBoat, FleetCrew
from racelab.crew.helmsman import HelmsmanParams
from racelab.crew.navigator import NavigatorParams
from racelab.crew.tailer import HeelPidParams
from racelab.errors import ConfigError
from racelab.physics import fast as _fast
from racelab.physics.dynamics import HEALTH_MESSAGES, N_STATE, S, health
from racelab.sim.interact import InteractionParams, Interactions
from racelab.sim.loop import CONTROL_FIELDS, RaceLog, _observation, control_steps, step_hook
from racelab.sim.race import (RaceResult, Scenario, _dynamic, _speed_grid, _targets, _trim_table, initial_state,
                             race_result, race_wind)
from racelab.units import wrap_pi

__all__ = ["run_fleet", "run_batch", "bench_fleet"]


@dataclass
class _Race:
    sc: Scenario
    idx: np.ndarray        # the race's boats in the fleet
    wind: object
    n_steps: int


def _setup(scenarios, externals, interactions):
    """Boats of all races as one fleet: initial states, controls, models, crews, wind groups."""
    races: list[_Race] = []
    x0, models, fboats, ext, race_of = [], [], [], [], []
    c0 = {k: [] for k in CONTROL_FIELDS}
    dt = scenarios[0].dt
    cdt = scenarios[0].control_dt
    for r, sc in enumerate(scenarios):
        if not isinstance(sc, Scenario):
            raise ConfigError(f"scenarios[{r}]", f"expected a Scenario, got {type(sc).__name__}")
        if sc.dt != dt or sc.control_dt != cdt:
            raise ConfigError(f"scenarios[{r}].dt_s", f"every race of a batch needs the same dt_s and control_dt_s "
                                                      f"({dt:g}, {cdt:g} s), got ({sc.dt:g}, {sc.control_dt:g}) s")
        if not (sc.t_max > 0 and math.isfinite(sc.t_max)):
            raise ConfigError("t_max_s", f"must be a positive number of seconds, got {sc.t_max!r}")
        external = externals[r] or {}
        unknown = set(external) - {b.name for b in sc.boats}
        if unknown:
            raise ConfigError("external", f"no boat named {sorted(unknown)} in scenario {sc.name!r} "
                                          f"(boats: {[b.name for b in sc.boats]})")
        wind = race_wind(sc)
        start = len(x0)
        skills = interactions.skill if interactions is not None else {}
        for b in sc.boats:
            tws, twd = wind.sample(0.0, b.x, b.y)
            sign = 1.0 if b.tack == "starboard" else -1.0
            # the VPP regime values depend on the yacht, wind and tack only: solved once per combination
            key = (b.yacht, float(tws), float(twd), sign)
            if key not in _INITIAL:
                _INITIAL[key] = initial_state(b.yacht, float(tws), float(twd), sign, 0.0, 0.0)
            st0, ctl0 = _INITIAL[key]
            st, ctl = st0.copy(), dict(ctl0)
            st[S.X], st[S.Y] = b.x, b.y
            if b.initial is not None:
                psi, u, v, phi = b.initial
                sign = 1.0 if wrap_pi(float(twd) - psi) >= 0 else -1.0
                st[S.PSI], st[S.U], st[S.V], st[S.PHI], st[S.P], st[S.R] = psi, u, v, phi, 0.0, 0.0
                ctl["delta"] = 0.0
            c = b.crew
            reef, flat = ctl["reef"], ctl["flat"]
            if c.tailer == "fixed":
                reef, flat = c.reef, c.flat
            c0["delta"].append(ctl["delta"])
            c0["reef"].append(reef)
            c0["flat"].append(flat)
            c0["twist"].append(c.twist)
            c0["plan"].append(ctl["plan"])
            x0.append(st)
            models.append(_dynamic(b.yacht))
            g, ang, _, awa, vmg = _targets(b.yacht)
            if c.tailer not in ("vpp", "fixed", "heel_pid", "dual"):
                raise ConfigError("crew.tailer", f"{c.tailer!r} is not one of 'vpp', 'heel_pid', 'fixed', 'dual'")
            if c.tailer == "dual" and c.dual.plan >= len(b.yacht.rig.plans):
                raise ConfigError("crew.dual.plan", f"{c.dual.plan} is not a sail plan of {b.yacht.name!r} "
                                                    f"(allowed [0, {len(b.yacht.rig.plans) - 1}])")
            heel = HeelPidParams.for_model(_dynamic(b.yacht).forces) if c.tailer == "heel_pid" else None
            hkey = (c.awa_ref, c.tack_style, c.profile, c.rudder_rate)
            if hkey not in _HELM_CACHE:
                _HELM_CACHE[hkey] = HelmsmanParams(awa_ref=c.awa_ref, tack_style=c.tack_style, profile=c.profile,
                                                   rudder_rate=c.rudder_rate)
            fboats.append(FleetBoat(
                helm=_HELM_CACHE[hkey],
                nav=_nav_params(c.header_threshold), awa_ref=sign * c.awa_ref, tailer=c.tailer,
                table=_trim_table(b.yacht), heel=heel, fixed=(c.reef, c.flat, c.twist),
                dual=c.dual if c.tailer == "dual" else None, tws_grid=g, beat=ang, run=_speed_grid(b.yacht)[4],
                vmg_at_awa=np.array([np.interp(abs(c.awa_ref), awa[k], vmg[k]) for k in range(len(g))]),
                boat_length=b.yacht.hull.length_overall, course=sc.course, end_abeam=sc.end == "abeam",
                skill=float(skills.get(b.name, c.skill))))
            e = external.get(b.name)
            # a factory (e.g. racelab.sim.run: a RaceCrew around a person's navigator) gets the tack sign
            ext.append(e(sign) if callable(e) and not hasattr(e, "step") else e)
            race_of.append(r)
        n_steps = int(math.ceil(sc.t_max / dt - 1e-9))
        races.append(_Race(sc=sc, idx=np.arange(start, len(x0)), wind=wind, n_steps=n_steps))
    n = len(x0)
    ctl = {k: np.array(v, dtype=np.int64 if k == "plan" else float) for k, v in c0.items()}
    return races, np.array(x0, float).reshape(n, N_STATE), ctl, models, fboats, ext, np.array(race_of), dt, cdt


_NAV_CACHE: dict = {}
_HELM_CACHE: dict = {}
_INITIAL: dict = {}
#: wall-clock seconds of the last engine run: 'setup', 'steps' and 'boat_steps' (stepped boat-steps)
last_timing: dict = {}


def _nav_params(header_threshold: float) -> NavigatorParams:
    p = _NAV_CACHE.get(header_threshold)
    if p is None:
        p = _NAV_CACHE[header_threshold] = NavigatorParams(header_threshold=header_threshold)
    return p


def _wind_groups(races):
    """Races sharing an equal wind field are sampled in one call (one group per distinct field)."""
    groups: list[tuple[object, list[int]]] = []
    by_key: dict = {}
    for r, race in enumerate(races):
        try:
            key = ("h", race.wind)
            hash(race.wind)
        except TypeError:
            key = ("id", id(race.wind))
        if key in by_key:
            groups[by_key[key]][1].append(r)
        else:
            by_key[key] = len(groups)
            groups.append((race.wind, [r]))
    return [(wind, np.concatenate([races[r].idx for r in rs])) for wind, rs in groups]


def _engine(scenarios, externals, interactions, on_step, compiled=None):
    """Step all races together; returns one RaceLog per race. ``on_step``: None or a hook in
    :func:`racelab.sim.loop.step_hook`'s form (``run_fleet`` wraps the caller's)."""
    if interactions is not None and not isinstance(interactions, InteractionParams):
        raise ConfigError("interactions", f"expected InteractionParams or None, got {type(interactions).__name__}")
    t_setup = time.perf_counter()
    races, x, c, models, fboats, ext, race_of, dt, cdt = _setup(scenarios, externals, interactions)
    k_ctl = control_steps(dt, cdt)
    n = x.shape[0]
    crew = FleetCrew(fboats, interaction=None if interactions is None else interactions.crew_settings())
    auto = np.array([e is None for e in ext], dtype=np.bool_)
    ext_idx = [i for i in range(n) if ext[i] is not None]
    ext_leg = {i: 0 for i in ext_idx}
    inter = None
    if interactions is not None:
        crew.enable_interactions(interactions.any_tactics)
        inter = Interactions(interactions, race_of, np.array([b.boat_length for b in fboats]),
                             np.array([m.forces.mast_height for m in models]))
    # physics groups (one packed model per yacht type)
    groups: dict[int, list[int]] = {}
    uniq: dict[int, object] = {}
    for i, m in enumerate(models):
        groups.setdefault(id(m), []).append(i)
        uniq[id(m)] = m
    gidx = {k: np.array(v) for k, v in groups.items()}
    packed = {k: _fast.pack(m) for k, m in uniq.items()}
    whole = {k: len(v) == n for k, v in groups.items()}
    wgroups = _wind_groups(races)
    n_steps_max = max(r.n_steps for r in races)
    steps_of = np.array([races[r].n_steps for r in race_of])
    # logs (whole fleet; cut per race at the end)
    n_rows = n_steps_max + 1
    states = np.full((n_rows, n, N_STATE), np.nan)
    ctl_log = {k: np.full((n_rows, n), np.nan) for k in CONTROL_FIELDS}
    aws_log, awa_log = np.full((n_rows, n), np.nan), np.full((n_rows, n), np.nan)
    tws_log, twd_log = np.full((n_rows, n), np.nan), np.full((n_rows, n), np.nan)
    events: list[list] = [[] for _ in races]
    race_idx = [r.idx for r in races]
    local = np.zeros(n, dtype=np.int64)
    for r in races:
        local[r.idx] = np.arange(r.idx.size)
    active = np.ones(n, dtype=np.bool_)
    racing = np.ones(len(races), dtype=bool)      # the race is still being stepped
    n_races = len(races)
    race_steps = np.array([r.n_steps for r in races])
    last = np.zeros(len(races), dtype=np.int64)
    fin_t = np.full(n, np.nan)
    status = ["racing"] * n
    tws = np.empty(n)
    twd = np.empty(n)

    def wind_at(t_, x_):
        for wind, idx in wgroups:
            a, b = wind.sample(t_, x_[idx, S.X], x_[idx, S.Y])
            tws[idx] = a
            twd[idx] = b
        return tws, twd

    def apparent(x_, tws_, twd_):
        aws = np.empty(n)
        awa = np.empty(n)
        for key, idx in gidx.items():
            if whole[key]:
                _fast.apparent_fast(packed[key], x_, c["delta"], c["reef"], c["flat"], c["twist"], c["plan"],
                                    tws_, twd_, aws, awa)
            else:
                aws[idx], awa[idx] = _fast.apparent_fast(packed[key], x_[idx], c["delta"][idx], c["reef"][idx],
                                                         c["flat"][idx], c["twist"][idx], c["plan"][idx],
                                                         tws_[idx], twd_[idx])
        return aws, awa

    def emit(evs):
        for e in evs:
            i = e[1]
            r = race_of[i]
            events[r].append((e[0], int(local[i]), e[2], e[3], e[4], e[5]))

    step = 0
    t = 0.0
    aborted = None
    xn = np.empty_like(x)
    n_ev = 0
    boat_steps = 0
    wp = None
    loop = np.zeros(3, dtype=np.int64)     # the compiled loop's [step, phase, boat_steps]
    if compiled is not False and on_step is None and not ext_idx and _fast.COMPILED:
        from racelab.sim import fleet_loop as FL
        from racelab.wind.compiled import compile_winds

        wp = compile_winds([w for w, _ in wgroups])
        if x.shape[0] >= FL.PARALLEL_MIN_BOATS:
            _fast.threads_for_run(True)    # probe here, not in the timed loop (physics.fast)
    t_run = time.perf_counter()
    if compiled is True and wp is None:
        raise ConfigError("compiled", "the compiled loop needs numba, no Python crews, no on_step and WindField "
                                      "winds")
    try:
        if wp is not None:
            _run_compiled(loop, wp, wgroups, x, xn, c, dt, cdt, k_ctl, models, crew, auto, inter, race_of, active,
                          racing, race_steps, last, (states, *(ctl_log[k] for k in CONTROL_FIELDS), aws_log, awa_log,
                                                     tws_log, twd_log), events, local, status, fin_t, emit)
        if wp is None:
            tws, twd = wind_at(t, x)
        while wp is None:
            tw_eff, td_eff = (tws, twd) if inter is None else inter.shadow(x, tws, twd, active)
            aws, awa = apparent(x, tw_eff, td_eff)
            if step % k_ctl == 0:
                ia = inter.detect(t, x, tw_eff, td_eff, awa, active, crew) if inter is not None else None
                emit(crew.step(t, x, tw_eff, td_eff, aws, awa, c, auto, active, cdt, ia))
                for i in ext_idx:
                    if not active[i]:
                        continue
                    obs = _observation(t, x[i], tw_eff[i], td_eff[i], aws[i], awa[i], c["delta"][i])
                    cr = ext[i]
                    if getattr(cr, "needs_state", False):
                        out = cr.step(obs, cdt, state=x[i])
                    else:
                        out = cr.step(obs, cdt)
                    delta, reef, flat, twist, plan, evs = out
                    c["delta"][i], c["reef"][i], c["flat"][i] = delta, reef, flat
                    c["twist"][i], c["plan"][i] = twist, plan
                    emit([(float(e.t), i, e.who, e.kind, e.detail, dict(e.values)) for e in evs])
            states[step] = x
            for k in CONTROL_FIELDS:
                ctl_log[k][step] = c[k]
            aws_log[step], awa_log[step], tws_log[step], twd_log[step] = aws, awa, tw_eff, td_eff
            last[racing] = step
            if on_step is not None:
                new = events[0][n_ev:]
                n_ev = len(events[0])
                if on_step(t, step, x, c, new, aws, awa, tw_eff, td_eff):     # step_hook's form (run_fleet)
                    aborted = "stopped by the caller"
                    break
            # races that end at this step (time limit, or no boat racing)
            ending = racing & ((race_steps == step) | (np.bincount(race_of, weights=active, minlength=n_races) == 0))
            if ending.any():
                racing &= ~ending
                active &= ~ending[race_of]
            if not racing.any():
                break
            all_active = bool(active.all())
            boat_steps += int(np.count_nonzero(active))
            for key, idx in gidx.items():
                if all_active:
                    sel = slice(None) if whole[key] else idx
                else:
                    sel = idx[active[idx]]
                    if sel.size == 0:
                        continue
                xn[sel] = _fast.rk4_step_fast(packed[key], x[sel], c["delta"][sel], c["reef"][sel], c["flat"][sel],
                                              c["twist"][sel], c["plan"][sel], tw_eff[sel], td_eff[sel], dt)
            if not all_active:
                xn[~active] = x[~active]
            if len(uniq) == 1:
                code = health(xn, models[0])
            else:
                code = np.zeros(n, dtype=np.int8)
                for key, idx in gidx.items():
                    code[idx] = health(xn[idx], uniq[key])
            bad = np.nonzero(active & (code != 0))[0]
            for i in bad:
                active[i] = False
                status[i] = HEALTH_MESSAGES[int(code[i])]
                events[race_of[i]].append((t + dt, int(local[i]), "physics", "race_end", status[i],
                                           {"code": int(code[i])}))
                xn[i] = x[i]
            t_new = (step + 1) * dt
            tws, twd = wind_at(t_new, xn)       # the next step's wind (also the 'abeam' finish test's)
            done = crew.advance_legs(t + dt, x, xn, twd, active)
            for i in np.nonzero(done)[0]:
                active[i] = False
                fin_t[i] = t + dt
                status[i] = "finished"
                events[race_of[i]].append((t + dt, int(local[i]), "race", "finish", f"finished at {t + dt:.1f} s",
                                           {"t": t + dt}))
            # external crews hear about their new legs (RaceCrew.advance -> navigator.new_leg)
            for i in ext_idx:
                nl = int(crew.leg_index[i])
                cr = ext[i]
                if ext_leg[i] != nl:
                    ext_leg[i] = nl
                    legs = crew.legs_of[i]
                    if hasattr(cr, "advance"):            # a RaceCrew: it tracks its leg (pending events)
                        cr.advance(t + dt)
                    elif nl < len(legs) and hasattr(cr, "new_leg"):
                        for e in cr.new_leg(legs[nl], t + dt) or ():
                            emit([(float(e.t), i, e.who, e.kind, e.detail, dict(e.values))])
            x, xn = xn, x
            step += 1
            t = step * dt
    except KeyboardInterrupt:
        aborted = "interrupted (Ctrl-C)"
    if wp is not None:
        step, boat_steps = int(loop[0]), int(loop[2])
        t = step * dt
    last_timing.clear()
    last_timing.update(setup=t_run - t_setup, steps=time.perf_counter() - t_run, boat_steps=boat_steps,
                       n_steps=int(step))
    logs = []
    tlog = np.arange(n_rows) * dt
    for r, race in enumerate(races):
        idx = race.idx
        sl = slice(0, int(last[r]) + 1)
        ev = events[r]
        st = [status[i] for i in idx]
        if aborted:
            ev.append((t, -1, "race", "aborted", aborted, {}))
            st = [s if s != "racing" else aborted for s in st]
        logs.append(RaceLog(t=tlog[sl], states=states[sl][:, idx], controls={k: v[sl][:, idx] for k, v in ctl_log.items()},
                            aws=aws_log[sl][:, idx], awa=awa_log[sl][:, idx], tws=tws_log[sl][:, idx],
                            twd=twd_log[sl][:, idx], events=ev, finished=fin_t[idx], status=st, aborted=aborted))
    return races, logs


def _run_compiled(loop, wp, wgroups, x, xn, c, dt, cdt, k_ctl, models, crew, auto, inter, race_of, active, racing,
                  race_steps, last, logs, events, local, status, fin_t, emit):
    """The step loop of :func:`_engine` run by :func:`racelab.sim.fleet_loop.run_segment` (bit for bit the
    same race); Python only decodes events and writes statuses between segments."""
    from numba.typed import List

    from racelab.physics.dynamics import RUNAWAY_FROUDE
    from racelab.sim import fleet_loop as FL

    n = x.shape[0]
    wg = np.zeros(n, dtype=np.int64)
    for g, (_, idx) in enumerate(wgroups):
        wg[idx] = g
    kinds: dict[int, int] = {}
    packs = List()
    mi = np.empty(n, dtype=np.int64)
    for i, m in enumerate(models):
        if id(m) not in kinds:
            kinds[id(m)] = len(packs)
            packs.append(_fast.pack(m))
        mi[i] = kinds[id(m)]
    order = np.argsort(mi, kind="stable").astype(np.int64)       # boats grouped by yacht type
    m_off = np.searchsorted(mi[order], np.arange(len(packs) + 1)).astype(np.int64)
    lim_speed = np.array([RUNAWAY_FROUDE * m.hull_speed for m in models], dtype=float)
    crew_arrs = (crew.fp, crew.ip, crew.fs, crew.is_, crew.legs, crew.tws_grid, crew.beat_tab, crew.vmg_tab,
                 crew.prof_s, crew.prof_f, crew.prof_n, crew.tab_tws, crew.tab_twa, crew.tab_reef, crew.tab_flat,
                 crew.tab_plan, crew.dual)
    zi = np.zeros(n, dtype=np.int64)
    if inter is not None:
        sh = inter.params.shadow
        sh_par = sh.as_array() if sh is not None else np.zeros(8)
        crew.ia_code, crew.ia_part, crew.ia_v = inter.code, inter.part, inter.vals
        inter.fmax = np.ascontiguousarray(inter.fmax, dtype=float)
        inter.src = np.ascontiguousarray(inter.src, dtype=np.int64)
        ia_state = (inter.fmax, inter.src, inter.code, inter.part, inter.vals, inter._awa,
                    np.array([int(inter._have_awa)], dtype=np.int64), zi.copy(), np.full(n, np.nan),
                    np.zeros(n, np.bool_))
        ia_par, bl, mast, shadow_on = inter._par, inter.bl, inter.mast, sh is not None
    else:
        sh_par = np.zeros(8)
        ia_state = (np.zeros(n), np.full(n, -1, np.int64), crew.ia_code, crew.ia_part, crew.ia_v, np.zeros(n),
                    np.zeros(1, np.int64), zi.copy(), np.full(n, np.nan), np.zeros(n, np.bool_))
        ia_par, bl, mast, shadow_on = np.zeros(10), np.zeros(n), np.zeros(n), False
    ctl = (c["delta"], c["reef"], c["flat"], c["twist"], c["plan"])
    tws, twd, tw_eff, td_eff, aws, awa = (np.empty(n) for _ in range(6))
    bad = np.zeros(n, dtype=np.int64)
    done = np.zeros(n, dtype=np.bool_)
    parallel = _fast._use_parallel(n >= FL.PARALLEL_MIN_BOATS, n)
    max_steps = max(1, 400_000 // n)          # a call lasts well under a second: Ctrl-C stays responsive
    FL.fill_wind(wp, wg, 0.0, x, tws, twd)
    while True:
        code = FL.run_segment(loop, max_steps, dt, cdt, k_ctl, parallel, packs, m_off, order, wp, wg, x, xn, ctl, tws, twd,
                              tw_eff, td_eff, aws, awa, crew_arrs, crew._ev, auto, inter is not None, shadow_on,
                              sh_par, ia_par, race_of, bl, mast, ia_state, active, racing, race_steps, last,
                              lim_speed, logs, bad, done)
        if code == FL.EXIT_DONE:
            break
        if code == FL.EXIT_EVENTS:
            emit(crew.events())
        elif code == FL.EXIT_STEP:
            t = (int(loop[0]) - 1) * dt
            for i in np.nonzero(bad)[0]:
                status[i] = HEALTH_MESSAGES[int(bad[i])]
                events[race_of[i]].append((t + dt, int(local[i]), "physics", "race_end", status[i],
                                           {"code": int(bad[i])}))
            for i in np.nonzero(done)[0]:
                fin_t[i] = t + dt
                status[i] = "finished"
                events[race_of[i]].append((t + dt, int(local[i]), "race", "finish", f"finished at {t + dt:.1f} s",
                                           {"t": t + dt}))
    if inter is not None:
        inter._have_awa = bool(ia_state[6][0])
        inter._twd = td_eff.copy()


def run_fleet(sc: Scenario, *, interactions: InteractionParams | None = InteractionParams(),
              external: dict[str, object] | None = None, on_step=None, compiled: bool | None = None) -> RaceResult:
    """Run a scenario with the vectorised fleet engine; the same scenario and seed give the same race.

    Parameters
    ----------
    sc : Scenario
    interactions : InteractionParams or None
        Fleet interactions (wind shadows, port/starboard crossings, clean air, covering); ``None``
        sails every boat as if alone (then the race equals :func:`racelab.sim.race.run_race`'s).
    external : dict, optional
        Boat name -> a crew object with ``step(obs, dt) -> (delta, reef, flat, twist, plan, events)``
        (optionally ``needs_state`` and ``new_leg(leg, t)``): a person at the helm, an input replay.
    on_step : callable, optional
        ``on_step(t, step, x, controls, new_events)`` after each recorded step; a truthy return stops
        the race (``aborted = 'stopped by the caller'``). A hook that declares a ``wind`` parameter (or
        ``**kwargs``) also gets ``wind=StepWind(aws, awa, tws, twd)`` (:class:`racelab.sim.loop.StepWind`),
        the step's wind at every boat (read-only (N,) arrays, m/s and rad; ``tws``/``twd`` the
        effective true wind, wind shadows included; the log's row): :func:`racelab.sim.loop.step_hook`
        reads the signature once, so 5-argument hooks work unchanged. The arrays (and ``x``,
        ``controls``) are the engine's working buffers, overwritten by the next step: copy what you keep.
    compiled : bool, optional
        The step loop: None (default) runs it compiled (:mod:`racelab.sim.fleet_loop`) when it can (numba,
        no Python crews, no ``on_step``, :class:`~racelab.wind.models.WindField` winds) and in Python
        otherwise; False forces the Python loop, True requires the compiled one. The race is the same.

    Returns
    -------
    RaceResult
        As :func:`~racelab.sim.race.run_race`. Ctrl-C returns the partial race with ``log.aborted`` set.
    """
    _, logs = _engine([sc], [external], interactions, step_hook(on_step), compiled)
    return race_result(sc, logs[0])


def run_batch(scenarios, *, interactions: InteractionParams | None = None,
              compiled: bool | None = None) -> list[RaceResult]:
    """Many independent races stepped together as one vectorised fleet; one result per scenario.

    Every scenario must have the same ``dt`` and ``control_dt``. Each result equals
    ``run_fleet(sc, interactions=interactions)`` for that scenario alone. ``compiled``: as :func:`run_fleet`.
    """
    scenarios = list(scenarios)
    if not scenarios:
        raise ConfigError("scenarios", "run_batch needs at least one scenario")
    _, logs = _engine(scenarios, [None] * len(scenarios), interactions, None, compiled)
    return [race_result(sc, lg) for sc, lg in zip(scenarios, logs)]


def fleet_scenario(n_boats: int, *, base: str = "test_case_1", spacing: float = 100.0, t_max: float | None = None,
                   seed: int = 0, finish_width: float | None = None) -> Scenario:
    """A builtin scenario re-populated with ``n_boats`` copies of its first boat, ``spacing`` [m] apart
    along the start line's x axis (centred; crews' awa_ref 21-23 deg and header thresholds 5-8 deg
    varied per boat so the fleet spreads out): the benchmark and test fleet."""
    import dataclasses

    from racelab.sim.scenario import load_scenario

    sc = load_scenario(base)
    b0 = sc.boats[0]
    x0 = -0.5 * spacing * (n_boats - 1)
    boats = tuple(dataclasses.replace(b0, name=f"B{k:04d}", x=x0 + spacing * k, y=0.0,
                                      crew=dataclasses.replace(b0.crew, header_threshold=math.radians(5 + k % 4),
                                                               awa_ref=math.radians(21 + k % 3)))
                  for k in range(n_boats))
    kw = dict(name=f"{base}-fleet{n_boats}", boats=boats, seed=seed)
    if t_max is not None:
        kw["t_max"] = t_max
    if finish_width is not None:
        from racelab.course import paper_test_case_course
        kw["course"] = paper_test_case_course(1, finish_width=finish_width)
    return dataclasses.replace(sc, **kw)


def load_scenario_cached(name: str) -> Scenario:
    from racelab.sim.scenario import load_scenario
    return load_scenario(name)


def bench_fleet(quick: bool = False) -> dict:
    """Speed figures of the fleet engine (numbers for ``racelab bench``; measured, never asserted).

    ``fleet_<N>_ms_per_step`` and ``fleet_<N>_x_real_time``: one 0.2 s step of N yachts racing with all
    interactions on (wind shadows, crossings, clean air, covering), crews every step; set-up (VPP regime
    values, packing) excluded. Up to 100 yachts the median of three runs of the same race, with their
    ``_min`` and ``_max`` (the spread is the machine's load: on a shared 2-core machine it is large). ``batch_<R>_boat_steps_per_s``: R one-boat races (table1) stepped as one
    batch without interactions.
    """
    _fast.warmup()
    out: dict = {"numba": bool(_fast.COMPILED)}
    # context: the physics kernel alone on this machine now (the engine cannot beat it)
    sc0 = load_scenario_cached("table1")
    fm = _fast.pack(_dynamic(sc0.boats[0].yacht))
    for n in (100, 1000):
        xs = np.zeros((n, N_STATE))
        xs[:, S.U], xs[:, S.PSI] = 3.0, -0.7
        z, o, pl, tw = np.zeros(n), np.ones(n), np.zeros(n, np.int64), np.full(n, 5.0)
        _fast.rk4_step_fast(fm, xs, z, o, o, z, pl, tw, z, 0.2)
        reps = 50 if quick else 200
        t0 = time.perf_counter()
        for _ in range(reps):
            _fast.rk4_step_fast(fm, xs, z, o, o, z, pl, tw, z, 0.2)
        out[f"physics_only_{n}_boat_steps_per_s"] = round(n * reps / (time.perf_counter() - t0), 0)
    # compile every kernel once on a tiny race (numba caches them on disk)
    run_fleet(fleet_scenario(3, t_max=2.0))
    sizes = (10, 100) if quick else (10, 100, 1000)
    t_race = 20.0 if quick else 60.0
    for n in sizes:
        sc = fleet_scenario(n, spacing=max(30.0, 4000.0 / n), t_max=t_race)
        runs, setup = [], []
        for _ in range(3 if n <= 100 else 1):     # the same race each time: the spread is the machine's
            run_fleet(sc)
            tm = dict(last_timing)
            runs.append(1e3 * tm["steps"] / max(tm["n_steps"], 1))
            setup.append(tm["setup"])
        ms = float(np.median(runs))
        out[f"fleet_{n}_ms_per_step"] = round(ms, 4)
        if len(runs) > 1:
            out[f"fleet_{n}_ms_per_step_min"] = round(min(runs), 4)
            out[f"fleet_{n}_ms_per_step_max"] = round(max(runs), 4)
        out[f"fleet_{n}_x_real_time"] = round(sc.dt / (ms * 1e-3), 1)
        out[f"fleet_{n}_setup_s"] = round(float(np.median(setup)), 3)
    import dataclasses

    from racelab.sim.scenario import load_scenario

    base = load_scenario("table1")
    n_races = 200 if quick else 1000
    scs = [dataclasses.replace(base, name=f"table1-{k}", seed=k, t_max=t_race) for k in range(n_races)]
    run_batch(scs)
    tm = dict(last_timing)
    out[f"batch_{n_races}_boat_steps_per_s"] = round(tm["boat_steps"] / tm["steps"], 0)
    out[f"batch_{n_races}_ms_per_step"] = round(1e3 * tm["steps"] / max(tm["n_steps"], 1), 4)
    return out
