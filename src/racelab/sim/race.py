"""A race: scenario -> yachts, crews, wind and course -> :func:`racelab.sim.loop.simulate` -> result.

Each boat's crew is a helmsman (:class:`racelab.crew.helmsman.Helmsman`), a tailer (VPP-optimal trim,
heel PID, fixed trim, or the dual tailer's per-sail response surfaces) and a navigator
(:class:`racelab.crew.navigator.Navigator`), joined by :class:`RaceCrew`, which also keeps track of
the boat's leg. Boats start at the VPP's steady state ("regime values", paper section 6.2a) for the
wind at their start position, on the tack the scenario gives, sailing at their helmsman's AWA setpoint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from racelab.analysis.tacks import tack_metrics
from racelab.course import Course, Line, Mark, crossed, on_port_layline_and_mark_abeam, passed_mark
from racelab.crew.base import Event, event
from racelab.crew.helmsman import Helmsman, HelmsmanParams
from racelab.crew.navigator import NavContext, Navigator, NavigatorParams
from racelab.crew.tailer import DualTailer, DualTailerParams, HeelPidParams, HeelPidTailer, TrimTable, VppTrimTailer
from racelab.errors import ConfigError
from racelab.physics.dynamics import N_STATE, DynamicModel, S, dynamic_model
from racelab.physics.yacht import Yacht
from racelab.sim.loop import RaceLog, simulate
from racelab.units import wrap_pi
from racelab.vpp.solver import IDELTA, IPHI, IU, IV, optimise_trim


@dataclass(frozen=True, slots=True, kw_only=True)
class CrewSpec:
    """One boat's crew settings (SI; the scenario file gives degrees)."""

    awa_ref: float = math.radians(22.0)          #: helmsman's |AWA| setpoint upwind [rad]
    header_threshold: float = math.radians(5.0)  #: navigator tacks on headers of at least this [rad]
    tack_style: str = "pid"                      #: 'pid' or 'prescribed'
    profile: str = "come_up_peak"                #: rudder profile for prescribed tacks
    tailer: str = "vpp"                          #: 'vpp', 'heel_pid', 'fixed' or 'dual'
    reef: float = 1.0                            #: trim of a 'fixed' tailer (paper Tables 2-3) [-]
    flat: float = 1.0
    twist: float = 0.0                           #: racelab twist t in [0, 1): 0 = the paper's t = 1.0
    #: helm rudder rate limit [rad/s]; at 20 deg/s the paper's tacking ranking (Fig. 6) holds
    rudder_rate: float = math.radians(20.0)
    #: fleet-tactics skill in [0, 1] (racelab.sim.interact): how early the crew acts at a crossing
    skill: float = 0.7
    #: the dual tailer's sails, response surfaces and sail plan (paper section 6.2c): required with
    #: tailer 'dual', refused with any other
    dual: DualTailerParams | None = None

    def __post_init__(self):
        if not (isinstance(self.skill, (int, float)) and 0.0 <= self.skill <= 1.0):
            raise ConfigError("crew.skill", f"{self.skill!r} is outside the allowed range [0, 1]")
        if self.tailer == "dual" and not isinstance(self.dual, DualTailerParams):
            raise ConfigError("crew.dual", f"tailer 'dual' needs DualTailerParams, got {type(self.dual).__name__}")
        if self.tailer != "dual" and self.dual is not None:
            raise ConfigError("crew.dual", f"is only used with tailer 'dual' (tailer is {self.tailer!r})")


@dataclass(frozen=True, slots=True, kw_only=True)
class BoatSpec:
    name: str
    yacht: Yacht
    x: float = 0.0          #: start position east [m]
    y: float = 0.0          #: start position north [m]
    tack: str = "starboard"  #: starting tack
    crew: CrewSpec = field(default_factory=CrewSpec)
    #: a given initial state instead of the VPP regime values: (heading [rad], u [m/s], v [m/s],
    #: heel [rad]); the starting tack then follows from the heading and the wind
    initial: tuple[float, float, float, float] | None = None

    def __post_init__(self):
        if self.tack not in ("starboard", "port"):
            raise ConfigError("tack", f"{self.tack!r} is not 'starboard' or 'port'")


@dataclass(frozen=True, slots=True, kw_only=True)
class Scenario:
    name: str
    boats: tuple[BoatSpec, ...]
    wind: object            #: a racelab.wind field (``sample(t, x, y)``, ``realise(rng, ...)``)
    course: Course
    seed: int = 0
    dt: float = 0.2
    control_dt: float = 0.2
    t_max: float = 3600.0
    end: str = "finish"     #: 'finish' (cross the line / round the last mark) or 'abeam' (paper Table 1)
    title: str = ""
    #: fleet interactions (a racelab.sim.interact.InteractionParams: wind shadows, crossings, clean
    #: air, covering) for the fleet engine; None = every boat sails as if alone
    interactions: object | None = None

    def __post_init__(self):
        if not self.boats:
            raise ConfigError("boats", "a scenario needs at least one boat")
        names = [b.name for b in self.boats]
        if len(set(names)) != len(names):
            raise ConfigError("boats", f"boat names must be unique, got {names}")
        if self.end not in ("finish", "abeam"):
            raise ConfigError("end", f"{self.end!r} is not 'finish' or 'abeam'")


# ---------------------------------------------------------------------------------------------
# VPP-derived crew knowledge (cached per yacht: yachts are frozen and hashable)
# ---------------------------------------------------------------------------------------------
@lru_cache(maxsize=16)
def _dynamic(yacht: Yacht) -> DynamicModel:
    return dynamic_model(yacht)


@lru_cache(maxsize=16)
def _polar(yacht: Yacht):
    """The yacht's polar on the crew's grid: TWS 1.5..16.5 m/s, TWA 25..90 deg by 1 deg and 95..180 by 5."""
    from racelab.sim.cache import cached
    from racelab.vpp.polar import polar
    tws_ms = np.arange(1.5, 16.01, 1.5)
    twa_deg = np.concatenate([np.arange(25.0, 91.0, 1.0), np.arange(95.0, 181.0, 5.0)])
    return tws_ms, cached("crew-polar", yacht, lambda: polar(yacht, tws_kn=tws_ms / 0.514444, twa_deg=twa_deg))


@lru_cache(maxsize=16)
def _targets(yacht: Yacht):
    """The VPP's upwind knowledge against TWS [m/s]: beat angle, best VMG, and the VMG reached at each AWA."""
    tws_ms, p = _polar(yacht)
    tg = p.targets
    t = p.table[p.table["twa_deg"] <= 90.0].sort_values(["tws_kn", "twa_deg"])
    awa = np.abs(t["awa_deg"].to_numpy(float)).reshape(len(tws_ms), -1)
    vmg = (t["vmg_kn"].to_numpy(float) * 0.514444).reshape(len(tws_ms), -1)
    return (tws_ms, np.deg2rad(tg["beat_angle_deg"].to_numpy(float)), tg["beat_vmg_kn"].to_numpy(float) * 0.514444,
            np.deg2rad(awa), vmg)


@lru_cache(maxsize=16)
def _speed_grid(yacht: Yacht):
    """(tws [m/s], twa [rad], speed (n_tws, n_twa) [m/s], beat angle, run angle [rad] per tws) from the polar."""
    tws_ms, p = _polar(yacht)
    t = p.table.sort_values(["tws_kn", "twa_deg"])
    twa = np.deg2rad(np.unique(t["twa_deg"].to_numpy(float)))
    speed = t["boat_speed"].to_numpy(float).reshape(len(tws_ms), -1)
    speed = np.where(np.isfinite(speed), speed, np.nan)
    tg = p.targets
    return (tws_ms, twa, speed, np.deg2rad(tg["beat_angle_deg"].to_numpy(float)),
            np.deg2rad(tg["run_angle_deg"].to_numpy(float)))


def target_speed(yacht: Yacht, tws, twa) -> np.ndarray:
    """The polar's target boat speed [m/s] at TWS [m/s] and TWA [rad] (arrays broadcast).

    The sailors' target: the VPP speed at |TWA|, with |TWA| held to the beat angle when pinching
    above it and to the run angle when sailing deeper (the speed to aim for on that leg); bilinear
    in (TWS, TWA) on the crew's polar grid (:func:`_polar`), TWS clipped to the grid. NaN where
    TWS or TWA is not finite.
    """
    g, ang, spd, beat, run = _speed_grid(yacht)
    tws, twa = np.broadcast_arrays(np.asarray(tws, float), np.abs(np.asarray(twa, float)))
    ok = np.isfinite(tws) & np.isfinite(twa)
    w = np.clip(np.where(ok, tws, g[0]), g[0], g[-1])
    lo = np.interp(w, g, beat)
    hi = np.interp(w, g, np.where(np.isfinite(run), run, ang[-1]))
    a = np.clip(np.where(ok, twa, lo), lo, hi)
    # bilinear on the (TWS, TWA) grid
    j = np.clip(np.searchsorted(g, w) - 1, 0, len(g) - 2)
    f = (w - g[j]) / (g[j + 1] - g[j])
    k = np.clip(np.searchsorted(ang, a) - 1, 0, len(ang) - 2)
    e = (a - ang[k]) / (ang[k + 1] - ang[k])
    rows = np.nan_to_num(spd, nan=0.0)
    s0 = (1.0 - e) * rows[j, k] + e * rows[j, k + 1]
    s1 = (1.0 - e) * rows[j + 1, k] + e * rows[j + 1, k + 1]
    return np.where(ok, (1.0 - f) * s0 + f * s1, np.nan)


@lru_cache(maxsize=16)
def _trim_table(yacht: Yacht) -> TrimTable:
    from racelab.sim.cache import cached
    return cached("trim-table", yacht, lambda: TrimTable.from_optimiser(_dynamic(yacht).forces, optimise_trim))


def beat_target(yacht: Yacht, tws: float, awa_ref: float | None = None) -> tuple[float, float]:
    """(beat TWA [rad], target VMG [m/s]) of the yacht at TWS [m/s] from the VPP.

    The target VMG is the VPP's best VMG, or, given the helmsman's ``awa_ref``, the steady VMG the
    yacht makes when sailed at that AWA (the speed a crew can expect to recover to after a tack).
    """
    g, ang, vbest, awa, vmg = _targets(yacht)
    beat = float(np.interp(tws, g, ang))
    if awa_ref is None:
        return beat, float(np.interp(tws, g, vbest))
    per_tws = np.array([np.interp(abs(awa_ref), awa[i], vmg[i]) for i in range(len(g))])
    return beat, float(np.interp(tws, g, per_tws))


class FixedTailer:
    """Fixed trim (the paper's Table 2 'sub-optimal crew settings'), VPP-optimal sail plan."""

    def __init__(self, table: TrimTable, reef: float, flat: float, twist: float):
        self.vpp = VppTrimTailer(table)
        self.reef, self.flat, self.twist = reef, flat, twist

    def step(self, obs, dt):
        _, _, _, plan, events = self.vpp.step(obs, dt)
        return self.reef, self.flat, self.twist, plan, events


class RaceCrew:
    """Helmsman + tailer + navigator of one boat, and its progress round the course."""

    needs_state = True

    def __init__(self, spec: BoatSpec, course: Course, tack_sign: float, navigator=None):
        c = spec.crew
        self.spec = spec
        self.course = course
        self.legs = course.legs
        self.leg_index = 0
        self.helm = Helmsman(HelmsmanParams(awa_ref=c.awa_ref, tack_style=c.tack_style, profile=c.profile,
                                            rudder_rate=c.rudder_rate),
                             awa_ref=tack_sign * c.awa_ref)
        #: the strategy: the automatic Navigator, or any object with its ``step(ctx, helm)`` and
        #: ``new_leg(leg, t)`` (a person at the helm, an input-log replay)
        self.nav = navigator if navigator is not None else Navigator(NavigatorParams(header_threshold=c.header_threshold))
        table = _trim_table(spec.yacht)
        if c.tailer == "vpp":
            self.tailer = VppTrimTailer(table)
        elif c.tailer == "heel_pid":
            self.tailer = HeelPidTailer(HeelPidParams.for_model(_dynamic(spec.yacht).forces))
        elif c.tailer == "fixed":
            self.tailer = FixedTailer(table, c.reef, c.flat, c.twist)
        elif c.tailer == "dual":
            n_plans = len(spec.yacht.rig.plans)
            if c.dual.plan >= n_plans:
                raise ConfigError("crew.dual.plan", f"{c.dual.plan} is not a sail plan of {spec.yacht.name!r} "
                                                    f"(allowed [0, {n_plans - 1}])")
            self.tailer = DualTailer(c.dual)
        else:
            raise ConfigError("crew.tailer", f"{c.tailer!r} is not one of 'vpp', 'heel_pid', 'fixed', 'dual'")
        self.pending: list[Event] = []
        self.boat_length = spec.yacht.hull.length_overall
        # the VPP's beat angle and the steady VMG at this helmsman's awa_ref, against TWS (interpolated per step)
        g, ang, _, awa, vmg = _targets(spec.yacht)
        self._tws_grid, self._beat = g, ang
        self._vmg_at_awa = np.array([np.interp(abs(c.awa_ref), awa[i], vmg[i]) for i in range(len(g))])
        # the VPP's best-VMG run angle on the same grid (the navigator's downwind strategy; NaN = none there)
        self._run = _speed_grid(spec.yacht)[4]

    @property
    def leg(self):
        return self.legs[min(self.leg_index, len(self.legs) - 1)]

    def advance(self, t: float) -> bool:
        """The boat passed its leg's target; returns True when that was the last leg."""
        done = self.legs[self.leg_index]
        self.leg_index += 1
        if self.leg_index >= len(self.legs):
            return True
        name = getattr(done.target, "name", "") or f"leg {done.index} target"
        self.pending.append(event(t, "race", "mark", f"rounded {name}: leg {self.leg_index + 1} of {len(self.legs)}",
                                  leg=self.leg_index, x=float(done.x1), y=float(done.y1)))
        self.pending.extend(self.nav.new_leg(self.leg, t))
        return False

    def step(self, obs, dt, state=None):
        beat = float(np.interp(obs.tws, self._tws_grid, self._beat))
        vmg = float(np.interp(obs.tws, self._tws_grid, self._vmg_at_awa))
        ctx = NavContext(obs=obs, x=float(state[S.X]), y=float(state[S.Y]), leg=self.leg, course=self.course,
                         beat_angle=beat, target_vmg=vmg, boat_length=self.boat_length,
                         run_angle=float(np.interp(obs.tws, self._tws_grid, self._run)))
        # the helm takes the first observation before the navigator's requests (else a tack asked for
        # at the start is rejected: "no observation yet"); later requests act on the previous step's
        self.helm.observe(obs)
        events = self.pending + self.nav.step(ctx, self.helm)
        self.pending = []
        delta, ev_h = self.helm.step(obs, dt)
        reef, flat, twist, plan, ev_t = self.tailer.step(obs, dt)
        return delta, reef, flat, twist, plan, [*events, *ev_h, *ev_t]


@dataclass
class RaceResult:
    scenario: Scenario
    log: RaceLog
    boats: list          #: per boat: dict name, status, elapsed_s, distance_m, tacks, gybes
    events: list

    def summary(self) -> str:
        lines = [f"race {self.scenario.name}: {len(self.boats)} boat(s), seed {self.scenario.seed}"]
        for b in self.boats:
            el = "DNF" if not math.isfinite(b["elapsed_s"]) else f"{b['elapsed_s']:.1f} s"
            t90 = "" if not math.isfinite(b.get("mean_t90_s", math.nan)) else f"  mean t90 {b['mean_t90_s']:.1f} s"
            gy = f"  gybes {b['gybes']}" if b.get("gybes") else ""
            lines.append(f"  {b['name']:>6s}  {b['status']:<10s} elapsed {el:>10s}  sailed {b['distance_m']:8.0f} m"
                         f"  tacks {b['tacks']}{gy}{t90}")
        return "\n".join(lines)


def initial_state(yacht: Yacht, tws: float, twd: float, awa_tack_sign: float, x: float, y: float):
    """VPP steady state at the beat angle on the given tack: state (8,) and controls (delta, reef, flat, plan).

    The polar's beat angle is measured from the course through the water (ORC / WinVPP); the
    state's heading is that angle less the leeway (the polar's ``beat_heading_deg``).
    """
    g, p = _polar(yacht)
    beat = float(np.interp(tws, g, np.deg2rad(p.targets["beat_heading_deg"].to_numpy(float))))
    twa = awa_tack_sign * beat
    m = _dynamic(yacht).forces
    tr = optimise_trim(m, tws=np.array(tws), twa=np.array(twa))
    xs = tr.x
    psi = wrap_pi(twd - twa)
    st = np.zeros(N_STATE)
    st[S.X], st[S.Y], st[S.PSI] = x, y, psi
    st[S.PHI], st[S.U], st[S.V] = xs[IPHI], xs[IU], xs[IV]
    return st, dict(delta=float(xs[IDELTA]), reef=float(tr.reef), flat=float(tr.flat), plan=int(tr.plan))


def race_wind(sc: Scenario):
    """The race's wind: the scenario's field with its noise drawn once from the scenario's seed
    (``SeedSequence(seed)``), on a 1 s grid to ``t_max + 1`` s, covering the course plus 2 km."""
    rng = np.random.default_rng(np.random.SeedSequence(sc.seed))
    extent = max(math.hypot(leg.x1, leg.y1) for leg in sc.course.legs) + 2000.0
    return sc.wind.realise(rng, t_end=sc.t_max + 1.0, dt=1.0, extent=extent)


def run_race(sc: Scenario, *, navigators: dict | None = None, on_step=None) -> RaceResult:
    """Run a scenario; the same scenario and seed give the same race bit for bit.

    ``navigators`` maps boat names to a navigator that replaces the automatic one on that boat (a
    person at the helm, an input-log replay: see :class:`RaceCrew`); ``on_step`` is passed to
    :func:`racelab.sim.loop.simulate` (wall-clock pacing, live streaming): ``on_step(t, step, x,
    controls, new_events)``, plus ``wind=StepWind(aws, awa, tws, twd)`` (the step's wind at every
    boat, :class:`racelab.sim.loop.StepWind`) when the hook declares ``wind`` or ``**kwargs``.
    """
    navigators = dict(navigators or {})
    unknown = set(navigators) - {b.name for b in sc.boats}
    if unknown:
        raise ConfigError("navigators", f"no boat named {sorted(unknown)} in scenario {sc.name!r} "
                                        f"(boats: {[b.name for b in sc.boats]})")
    wind = race_wind(sc)
    n = len(sc.boats)
    models, crews, x0 = [], [], np.zeros((n, N_STATE))
    c0 = {k: np.zeros(n) for k in ("delta", "reef", "flat", "twist")}
    c0["plan"] = np.zeros(n, dtype=np.intp)
    for i, b in enumerate(sc.boats):
        tws, twd = wind.sample(0.0, b.x, b.y)
        sign = 1.0 if b.tack == "starboard" else -1.0
        st, ctl = initial_state(b.yacht, float(tws), float(twd), sign, b.x, b.y)
        if b.initial is not None:
            psi, u, v, phi = b.initial
            sign = 1.0 if wrap_pi(float(twd) - psi) >= 0 else -1.0
            st[S.PSI], st[S.U], st[S.V], st[S.PHI], st[S.P], st[S.R] = psi, u, v, phi, 0.0, 0.0
            ctl["delta"] = 0.0
        x0[i] = st
        for k in ("delta", "reef", "flat", "plan"):
            c0[k][i] = ctl[k]
        c0["twist"][i] = b.crew.twist
        if b.crew.tailer == "fixed":
            c0["reef"][i], c0["flat"][i] = b.crew.reef, b.crew.flat
        models.append(_dynamic(b.yacht))
        crews.append(RaceCrew(b, sc.course, sign, navigator=navigators.get(b.name)))

    def finished(t, xp, xn):
        done = np.zeros(n, dtype=bool)
        for i, cr in enumerate(crews):
            leg = cr.leg
            last = cr.leg_index == len(cr.legs) - 1
            tgt = leg.target
            if isinstance(tgt, Line):
                hit = bool(crossed(tgt, xp[i, S.X], xp[i, S.Y], xn[i, S.X], xn[i, S.Y]).hit)
            elif last and sc.end == "abeam":
                # the paper's end: the mark abeam to port on the port layline; a boat that fetches it
                # on starboard instead ends where it passes the mark's rounding gate
                hit = bool(on_port_layline_and_mark_abeam(xn[i, S.X], xn[i, S.Y], xn[i, S.PSI], tgt,
                                                          float(wind.sample(t, xn[i, S.X], xn[i, S.Y])[1])))
                hit = hit or bool(passed_mark(tgt, leg.bearing, xp[i, S.X], xp[i, S.Y], xn[i, S.X], xn[i, S.Y],
                                              radius=200.0).passed)
            else:
                hit = bool(passed_mark(tgt, leg.bearing, xp[i, S.X], xp[i, S.Y], xn[i, S.X], xn[i, S.Y],
                                       radius=200.0).passed)
            if hit:
                done[i] = cr.advance(t)
        return done

    log = simulate(models, x0, crews, wind.sample, t_max=sc.t_max, dt=sc.dt, control_dt=sc.control_dt,
                   controls0=c0, finished=finished, on_step=on_step)
    return race_result(sc, log)


def race_result(sc: Scenario, log: RaceLog) -> RaceResult:
    """The result of a race from its log: per boat status, elapsed time, distance sailed, tacks, gybes
    (the navigator's) and the tack metrics of every tack (:func:`racelab.analysis.tacks.tack_metrics`) with their mean t90."""
    tack_starts: dict[int, list] = {}
    gybes: dict[int, int] = {}
    for e in log.events:
        if e[3] == "tack_start":
            tack_starts.setdefault(int(e[1]), []).append(e[0])
        elif e[3] == "gybe" and e[2] == "navigator":          # rule 8's gybes (docs/navigator.md)
            gybes[int(e[1])] = gybes.get(int(e[1]), 0) + 1
    boats = []
    for i, b in enumerate(sc.boats):
        xy = log.states[:, i, :2]
        ok = np.all(np.isfinite(xy), axis=1)
        d = float(np.sum(np.hypot(*np.diff(xy[ok], axis=0).T))) if ok.sum() > 1 else 0.0
        starts = tack_starts.get(i, [])
        st = log.states[:, i]
        okr = np.all(np.isfinite(st), axis=1)
        # VMG toward the wind: the earth velocity projected on the direction the wind comes from
        ve = st[:, S.U] * np.sin(st[:, S.PSI]) + st[:, S.V] * np.cos(st[:, S.PSI])
        vn = st[:, S.U] * np.cos(st[:, S.PSI]) - st[:, S.V] * np.sin(st[:, S.PSI])
        vmg = ve * np.sin(log.twd[:, i]) + vn * np.cos(log.twd[:, i])
        metrics = [tack_metrics(log.t[okr], st[okr, S.U], vmg[okr], t0)._asdict() for t0 in starts
                   if t0 < log.t[okr][-1]]
        t90 = np.array([m["t90"] for m in metrics], float)
        boats.append({"name": b.name, "status": log.status[i], "elapsed_s": float(log.finished[i]),
                      "distance_m": d, "tacks": len(starts), "gybes": gybes.get(i, 0), "tack_metrics": metrics,
                      "mean_t90_s": float(np.mean(t90[np.isfinite(t90)])) if np.isfinite(t90).any() else math.nan})
    return RaceResult(scenario=sc, log=log, boats=boats, events=log.events)
