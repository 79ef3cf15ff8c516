r"""The automatic crew of a whole fleet, compiled: N helmsmen, tailers and navigators in one call.

:class:`FleetCrew` holds, for N boats, the parameters and the state of the three crew members of
:class:`racelab.sim.race.RaceCrew` (helmsman PID and tack state machine, VPP / fixed / heel-PID / dual
tailer, the navigator's six strategy rules and its leg progress) as a few per-boat arrays, and
steps them all with one numba kernel (:mod:`racelab.crew.fleet_kernels`). The Python crews stay the
reference: the kernels are the same equations, gains, thresholds and rules in the same order (see
``docs/fleet.md`` for the few things not ported). Per boat, one control step is exactly
``RaceCrew.step``: the pending ``new_leg`` event, the navigator (whose requests act on the helm's
last observation), the helm, the tailer.

Events are written by the kernel as compact records (boat, code, time, up to :data:`NV` values) and
turned here into the tuples ``(t, boat_index, who, kind, detail, values)`` of
:class:`racelab.sim.loop.RaceLog` (:meth:`FleetCrew.events`), with the same ``who``/``kind`` and
value names as the Python crews, so the recording layer is unchanged.

The navigator also takes the fleet interaction inputs of :mod:`racelab.sim.interact` (a code, a
partner and a few numbers per boat) and decides on them with its own gates: the events
``cross_tack``, ``duck``, ``duck_end``, ``hold`` (stand-on), ``clear_air_tack``, ``cover_tack``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from racelab.course import Course, Leg, Line, Mark
from racelab.crew import fleet_kernels as K
from racelab.crew.helmsman import PROFILES, HelmsmanParams
from racelab.crew.navigator import NavigatorParams
from racelab.crew.tailer import DualTailerParams, HeelPidParams, TrimTable, VppTailerParams
from racelab.errors import ConfigError

__all__ = ["FleetBoat", "FleetCrew", "EVENT_TABLE", "TAILERS"]

TAILERS = ("vpp", "fixed", "heel_pid", "dual")
_PROFILE_NAMES = tuple(PROFILES)
_DEG = math.pi / 180.0


def _deg(a):
    return math.degrees(a)


@dataclass(frozen=True, kw_only=True, eq=False)
class FleetBoat:
    """What the fleet crew needs of one boat (SI). Built by :mod:`racelab.sim.fleet` from a BoatSpec."""

    helm: HelmsmanParams
    nav: NavigatorParams
    awa_ref: float                     #: signed starting AWA setpoint (its sign is the starting tack) [rad]
    tailer: str                        #: 'vpp', 'fixed', 'heel_pid' or 'dual'
    table: TrimTable                   #: the VPP trim table (the plan of a fixed tailer comes from it too)
    heel: HeelPidParams | None = None  #: heel-PID settings (tailer 'heel_pid')
    dual: DualTailerParams | None = None  #: the dual tailer's sails and plan (tailer 'dual')
    fixed: tuple[float, float, float] = (1.0, 1.0, 0.0)   #: (reef, flat, twist) of a fixed tailer
    vpp: VppTailerParams = field(default_factory=VppTailerParams)
    tws_grid: np.ndarray               #: TWS grid of the VPP targets [m/s]
    beat: np.ndarray                   #: beat TWA on that grid [rad]
    #: best-VMG run TWA on that grid [rad] (NaN where unknown); None = no downwind strategy (all NaN)
    run: np.ndarray | None = None
    vmg_at_awa: np.ndarray             #: steady VMG at this crew's |awa_ref| on that grid [m/s]
    boat_length: float                 #: LOA [m]
    course: Course
    end_abeam: bool = False            #: the last leg ends 'abeam' (paper Table 1) instead of rounding
    skill: float = 0.5                 #: interaction skill in [0, 1] (racelab.sim.interact)


def _legs_rows(course: Course, nav: NavigatorParams, end_abeam: bool) -> np.ndarray:
    legs = course.legs
    rows = np.full((len(legs), K.NLEG), np.nan)
    for k, lg in enumerate(legs):
        r = rows[k]
        r[K.L_X0], r[K.L_Y0], r[K.L_X1], r[K.L_Y1] = lg.x0, lg.y0, lg.x1, lg.y1
        r[K.L_BEARING], r[K.L_LENGTH] = lg.bearing, lg.length
        bound = nav.bound if nav.bound is not None else (lg.bound if lg.bound is not None else course.bound)
        r[K.L_BOUND] = np.nan if bound is None else bound
        tgt = lg.target
        r[K.L_IS_LINE] = 1.0 if isinstance(tgt, Line) else 0.0
        if isinstance(tgt, Line):
            r[K.L_LX1], r[K.L_LY1], r[K.L_LX2], r[K.L_LY2] = tgt.x1, tgt.y1, tgt.x2, tgt.y2
            r[K.L_SIG] = 1.0
        else:
            r[K.L_SIG] = 1.0 if tgt.rounding == "port" else -1.0
        mode = nav.favoured_layline
        if mode == "none":
            fav = 0
        elif mode in ("port", "starboard"):
            fav = -1 if mode == "port" else 1
        elif not isinstance(tgt, Mark):
            fav = 0
        else:
            f = -1 if tgt.rounding == "port" else 1
            fav = f if mode == "rounding" else -f
        r[K.L_FAVOURED] = fav
        r[K.L_INDEX] = lg.index
        r[K.L_LAST_ABEAM] = 1.0 if end_abeam else 0.0
    return rows


def _pack_dual(boats, ip: np.ndarray) -> tuple:
    """The dual tailers' sails as the padded arrays of :func:`racelab.crew.fleet_kernels.dual_trim`; sets
    ``ip``'s DUAL_N (sails) and DUAL_PLAN columns. Surfaces are stored once per distinct object."""
    n = len(boats)
    per_boat = []
    for i, b in enumerate(boats):
        d = b.dual
        if b.tailer != "dual":
            if d is not None:
                raise ConfigError("crew.dual", f"is only used with tailer 'dual' (boat {i}: tailer {b.tailer!r})")
            per_boat.append(())
            continue
        if not isinstance(d, DualTailerParams):
            raise ConfigError("crew.dual", f"tailer 'dual' needs DualTailerParams (boat {i}: {type(d).__name__})")
        if len(d.sails) > K.DUAL_MAX_SAILS:
            raise ConfigError("crew.dual.sails", f"{len(d.sails)} sails: the compiled dual tailer trims at most "
                                                 f"{K.DUAL_MAX_SAILS}")
        ip[i, K.IP_DUAL_N] = len(d.sails)
        ip[i, K.IP_DUAL_PLAN] = d.plan
        per_boat.append(d.sails)
    n_sails = max(1, max(len(s) for s in per_boat))
    sid = np.zeros((n, n_sails, 3), np.int64)
    area = np.zeros((n, n_sails))
    surfaces: list = []
    index: dict[int, int] = {}
    for i, sails in enumerate(per_boat):
        for k, s in enumerate(sails):
            area[i, k] = float(s.area)
            for m, surf in enumerate((s.reef, s.flat, s.twist_paper)):
                if id(surf) not in index:
                    index[id(surf)] = len(surfaces)
                    surfaces.append(surf)
                sid[i, k, m] = index[id(surf)]
    grids = [(np.asarray(s.awa, float), np.asarray(s.aws, float), np.asarray(s.values, float)) for s in surfaces]
    grids = grids or [(np.zeros(1), np.zeros(1), np.ones((1, 1)))]
    nx = max(g[0].size for g in grids)
    ny = max(g[1].size for g in grids)
    s_n = np.zeros((len(grids), 2), np.int64)
    s_gx = np.zeros((len(grids), nx))
    s_gy = np.zeros((len(grids), ny))
    s_v = np.zeros((len(grids), nx, ny))
    for k, (gx, gy, v) in enumerate(grids):
        s_n[k] = gx.size, gy.size
        s_gx[k, :gx.size] = gx
        s_gy[k, :gy.size] = gy
        s_v[k, :gx.size, :gy.size] = v
    return sid, area, s_n, s_gx, s_gy, s_v


class FleetCrew:
    """The automatic crews of N boats as arrays (see the module docstring).

    Parameters
    ----------
    boats : sequence of FleetBoat
    interaction : dict, optional
        Interaction settings shared by the boats: ``tack_distance_lengths`` (a give-way boat decides
        when the crossing is this many of its lengths ahead, times ``0.5 + skill``), ``clear_air_time``
        [s], ``cover_range_lengths``. Defaults: 8, 10 s, 10 (:class:`racelab.sim.interact.InteractionParams`).
    """

    def __init__(self, boats, *, interaction: dict | None = None):
        boats = list(boats)
        if not boats:
            raise ConfigError("boats", "a fleet crew needs at least one boat")
        n = self.n = len(boats)
        self.boats = boats
        ia = dict(interaction or {})
        fp = np.zeros((n, K.NFP))
        ip = np.zeros((n, K.NIP), dtype=np.int64)
        fs = np.full((n, K.NFS), np.nan)
        is_ = np.zeros((n, K.NIS), dtype=np.int64)
        # trim tables: one per distinct table object
        tables: list[TrimTable] = []
        tid: dict[int, int] = {}
        legs_rows: list[np.ndarray] = []
        leg_key: dict[tuple, int] = {}
        grid = np.asarray(boats[0].tws_grid, float)
        self.legs_of: list[tuple[Leg, ...]] = []
        for i, b in enumerate(boats):
            h, nv = b.helm, b.nav
            if b.tailer not in TAILERS:
                raise ConfigError("crew.tailer", f"{b.tailer!r} is not one of 'vpp', 'heel_pid', 'fixed', 'dual'")
            if not np.array_equal(np.asarray(b.tws_grid, float), grid):
                raise ConfigError("tws_grid", "every boat of a fleet crew needs the same VPP target grid")
            f = fp[i]
            f[K.FP_KP], f[K.FP_KI], f[K.FP_KD] = h.kp, h.ki, h.kd
            f[K.FP_OW_KP], f[K.FP_OW_KI], f[K.FP_OW_KD] = h.off_wind_gains.kp, h.off_wind_gains.ki, h.off_wind_gains.kd
            f[K.FP_HD_KP], f[K.FP_HD_KI], f[K.FP_HD_KD] = h.heading_gains.kp, h.heading_gains.ki, h.heading_gains.kd
            f[K.FP_OFF_WIND_AWA], f[K.FP_AWA_REF] = h.off_wind_awa, h.awa_ref
            f[K.FP_MAX_RUDDER], f[K.FP_RUDDER_RATE] = h.max_rudder, h.rudder_rate
            f[K.FP_INTEGRAL_LIMIT], f[K.FP_INTEGRAL_BAND] = h.integral_limit, h.integral_band
            f[K.FP_SWITCH_TOL], f[K.FP_TACK_END_AWA] = h.switch_tolerance, h.tack_end_awa
            f[K.FP_TACK_END_YAW], f[K.FP_TACK_TIMEOUT] = h.tack_end_yaw_rate, h.tack_timeout
            f[K.FP_HEADER_THRESHOLD] = nv.header_threshold
            f[K.FP_BOUND] = np.nan if nv.bound is None else nv.bound
            f[K.FP_RECOVERY_FRACTION], f[K.FP_MIN_TACK_INTERVAL] = nv.recovery_fraction, nv.min_tack_interval
            f[K.FP_RECOVERY_TIMEOUT] = np.nan if nv.recovery_timeout is None else nv.recovery_timeout
            f[K.FP_LAYLINE_MARGIN], f[K.FP_MARK_APPROACH] = nv.layline_margin, nv.mark_approach_distance
            f[K.FP_DIRECT_DISTANCE] = nv.direct_distance
            f[K.FP_FETCH_BEAR_AWAY] = np.nan if nv.fetch_bear_away_angle is None else nv.fetch_bear_away_angle
            f[K.FP_MARK_CLEARANCE], f[K.FP_DIRECT_EXIT_TOL] = nv.mark_clearance, nv.direct_exit_tolerance
            f[K.FP_DIRECT_COMMIT], f[K.FP_DIRECT_HEADING_TOL] = nv.direct_commit_distance, nv.direct_heading_tolerance
            f[K.FP_SETTLE_TIME], f[K.FP_SHIFT_FILTER] = nv.settle_time, nv.shift_filter_time
            f[K.FP_BOAT_LENGTH] = b.boat_length
            f[K.FP_OVERSTAND] = np.nan if nv.overstand_margin is None else nv.overstand_margin
            f[K.FP_RETURN_DIST] = np.nan if nv.return_distance is None else nv.return_distance
            f[K.FP_DOWNWIND] = 1.0 if nv.downwind else 0.0
            f[K.FP_GYBE_HEADER], f[K.FP_DW_LAYLINE_MARGIN] = nv.gybe_header_threshold, nv.downwind_layline_margin
            f[K.FP_MIN_GYBE_INTERVAL] = nv.min_gybe_interval
            f[K.FP_PLAN_HOLD] = b.vpp.plan_hold
            f[K.FP_FIX_REEF], f[K.FP_FIX_FLAT], f[K.FP_FIX_TWIST] = b.fixed
            f[K.FP_TABLE_TWIST] = b.table.twist
            hp = b.heel if b.heel is not None else HeelPidParams()
            f[K.FP_HP_PHI_REF], f[K.FP_HP_KP], f[K.FP_HP_KI], f[K.FP_HP_KD] = hp.phi_ref, hp.kp, hp.ki, hp.kd
            f[K.FP_HP_FLAT_MIN], f[K.FP_HP_REEF_MIN] = hp.flat_min, hp.reef_min
            f[K.FP_HP_TRIM_RATE], f[K.FP_HP_TWIST] = hp.trim_rate, hp.twist
            skill = float(b.skill)
            if not (0.0 <= skill <= 1.0):
                raise ConfigError("skill", f"{skill:g} is outside the allowed range [0, 1]")
            f[K.FP_IA_SKILL] = skill
            f[K.FP_IA_TACK_DIST] = float(ia.get("tack_distance_lengths", 8.0)) * b.boat_length * (0.5 + skill)
            f[K.FP_IA_CLEAR_AIR_TIME] = float(ia.get("clear_air_time", 10.0))
            f[K.FP_IA_COVER_RANGE] = float(ia.get("cover_range_lengths", 10.0)) * b.boat_length
            g = ip[i]
            g[K.IP_TACK_STYLE] = 0 if h.tack_style == "pid" else 1
            g[K.IP_PROFILE] = _PROFILE_NAMES.index(h.profile)
            g[K.IP_TAILER] = {"vpp": K.T_VPP, "fixed": K.T_FIXED, "heel_pid": K.T_HEEL, "dual": K.T_DUAL}[b.tailer]
            g[K.IP_HP_PLAN] = hp.plan
            g[K.IP_MAX_LIFT] = 1 if nv.shift_reference == "max_lift" else 0
            if id(b.table) not in tid:
                tid[id(b.table)] = len(tables)
                tables.append(b.table)
            g[K.IP_TABLE] = tid[id(b.table)]
            key = (id(b.course), id(nv), b.end_abeam)
            if key not in leg_key:
                leg_key[key] = sum(len(r) for r in legs_rows)
                legs_rows.append(_legs_rows(b.course, nv, b.end_abeam))
            g[K.IP_LEG_OFF] = leg_key[key]
            g[K.IP_N_LEGS] = len(b.course.legs)
            g[K.IP_IA_ON] = 0
            self.legs_of.append(b.course.legs)
            # initial state (Helmsman / Navigator / tailer constructors)
            s = fs[i]
            s[K.FS_AWA_REF] = b.awa_ref
            s[K.FS_INTEG] = 0.0
            s[K.FS_DEMAND] = 0.0
            s[K.FS_T_CHANGE] = -np.inf
            s[K.FS_DEPOWER] = 0.0
            s[K.FS_HP_INTEG] = 0.0
            s[K.FS_N_T_TACK_END] = -np.inf
            s[K.FS_N_RETRY] = -np.inf
            si = is_[i]
            si[K.IS_MODE] = K.M_AWA
            si[K.IS_PLAN] = -1
            si[K.IS_N_STATE] = K.N_BEAT
            si[K.IS_N_RECOVERING] = 1
            si[K.IS_N_FIRST] = 1
            si[K.IS_D_PARTNER] = -1
            si[K.IS_N_RETURN] = 0
            s[K.FS_N_T_GYBE] = -np.inf
            si[K.IS_N_GYBE_SIDE] = 0
            si[K.IS_N_GYBES] = 0
        self.fp, self.ip, self.fs, self.is_ = fp, ip, fs, is_
        self.legs = np.ascontiguousarray(np.concatenate(legs_rows))
        self.tws_grid = np.ascontiguousarray(grid)
        # beat angles, then run angles (the navigator's downwind strategy) on the TWS grid: (N, 2 * n_grid)
        self.beat_tab = np.ascontiguousarray(np.stack([np.concatenate(
            [np.asarray(b.beat, float), np.full(grid.size, np.nan) if b.run is None else np.asarray(b.run, float)])
            for b in boats]))
        self.vmg_tab = np.ascontiguousarray(np.stack([np.asarray(b.vmg_at_awa, float) for b in boats]))
        nk = max(len(p.s) for p in PROFILES.values())
        self.prof_s = np.ones((len(PROFILES), nk))
        self.prof_f = np.zeros((len(PROFILES), nk))
        self.prof_n = np.zeros(len(PROFILES), dtype=np.int64)
        for k, p in enumerate(PROFILES.values()):
            self.prof_s[k, :len(p.s)] = p.s
            self.prof_f[k, :len(p.s)] = p.frac
            self.prof_n[k] = len(p.s)
        shapes = {(t.tws.size, t.twa.size) for t in tables}
        if len(shapes) != 1:
            raise ConfigError("table", "every trim table of a fleet crew needs the same grid size")
        self.tab_tws = np.ascontiguousarray(np.stack([t.tws for t in tables]))
        self.tab_twa = np.ascontiguousarray(np.stack([t.twa for t in tables]))
        self.tab_reef = np.ascontiguousarray(np.stack([t.reef for t in tables]))
        self.tab_flat = np.ascontiguousarray(np.stack([t.flat for t in tables]))
        self.tab_plan = np.ascontiguousarray(np.stack([np.asarray(t.plan, np.int64) for t in tables]))
        self.plan_names = [tables[k].plan_names for k in ip[:, K.IP_TABLE]]
        self.dual = _pack_dual(boats, ip)
        cap = 32     # event slots per boat and control step (a step makes at most ~12)
        self._ev = (np.zeros(n, np.int64), np.zeros(1, np.int64), np.zeros((n, cap), np.int64), np.zeros((n, cap)),
                    np.zeros((n, cap, K.NV)))
        self._done = np.zeros(n, dtype=np.bool_)
        self.ia_code = np.zeros(n, dtype=np.int64)
        self.ia_part = np.full(n, -1, dtype=np.int64)
        self.ia_v = np.zeros((n, K.NIV))

    # ---- interactions on/off ----------------------------------------------------------------------
    def enable_interactions(self, on: np.ndarray | bool = True) -> None:
        self.ip[:, K.IP_IA_ON] = np.broadcast_to(np.asarray(on, dtype=np.int64), (self.n,))

    # ---- state views (instruments, tests) ----------------------------------------------------------
    @property
    def leg_index(self) -> np.ndarray:
        return self.is_[:, K.IS_LEG]

    @property
    def helm_mode(self) -> np.ndarray:
        return self.is_[:, K.IS_MODE]

    @property
    def nav_state(self) -> np.ndarray:
        return self.is_[:, K.IS_N_STATE]

    @property
    def tacking(self) -> np.ndarray:
        m = self.is_[:, K.IS_MODE]
        return (m == K.M_TACK_PID) | (m == K.M_TACK_PRESC)

    # ---- the step --------------------------------------------------------------------------------
    def step(self, t: float, x: np.ndarray, tws, twd, aws, awa, ctl: dict, auto: np.ndarray, active: np.ndarray,
             dt: float, ia: tuple | None = None) -> list:
        """One control step of the automatic crews (``auto & active``); updates ``ctl`` in place and
        returns the events (RaceLog tuples)."""
        if ia is not None:
            self.ia_code, self.ia_part, self.ia_v = ia
        ev = self._ev
        ev[0][:] = 0
        from racelab.physics import fast as _fast        # the same size rule as the physics kernels
        kernel = K.crew_step_parallel if _fast._use_parallel(None, self.n) else K.crew_step
        kernel(self.fp, self.ip, self.fs, self.is_, self.legs, self.tws_grid, self.beat_tab, self.vmg_tab,
               self.prof_s, self.prof_f, self.prof_n, self.tab_tws, self.tab_twa, self.tab_reef,
               self.tab_flat, self.tab_plan, auto, active, float(t), x, tws, twd, aws, awa, ctl["delta"],
               ctl["reef"], ctl["flat"], ctl["twist"], ctl["plan"], float(dt), self.ia_code, self.ia_part,
               self.ia_v, *ev, self.dual)
        if int(ev[0].max(initial=0)) > ev[2].shape[1]:   # cannot happen: <= ~12 events per boat-step
            raise RuntimeError(f"fleet crew event slots overflow ({int(ev[0].max())} > {ev[2].shape[1]})")
        return self.events()

    def advance_legs(self, t: float, xp: np.ndarray, xn: np.ndarray, twd_new, active: np.ndarray) -> np.ndarray:
        """Leg progress after a physics step (RaceCrew.advance): True for boats that finished."""
        K.legs_step(self.fp, self.ip, self.fs, self.is_, self.legs, active, float(t), xp, xn, twd_new, self._done)
        return self._done.copy()

    # ---- events ----------------------------------------------------------------------------------
    def events(self) -> list:
        """The events of the last step as RaceLog tuples, boat by boat in boat order."""
        ev_n, _, ec, et, evv = self._ev
        out = []
        for i in np.nonzero(ev_n)[0].tolist():
            for k in range(int(ev_n[i])):
                code = int(ec[i, k])
                who, kind, keys, fmt = EVENT_TABLE[code]
                v = evv[i, k]
                vals = dict(_CONST.get(code, ()))
                vals.update({key: float(v[j]) for j, key in enumerate(keys) if key})
                try:
                    detail = fmt(v, self, i)
                except Exception:  # pragma: no cover - a detail string must never break a race
                    detail = kind
                out.append((float(et[i, k]), i, who, kind, detail, vals))
        return out


# ---------------------------------------------------------------------------------------------------
# event table: code -> (who, kind, value keys in record order ('' = not a value), detail formatter)
# ---------------------------------------------------------------------------------------------------
_TACK = {1: "starboard", -1: "port"}
_MODES = ("awa", "heading", "tacking_pid", "tacking_prescribed")
_PHASES = ("full", "flattening", "reefing")


def _plan_name(c: FleetCrew, i: int, k: float) -> str:
    names = c.plan_names[i]
    k = int(k)
    return names[k] if 0 <= k < len(names) else str(k)


def _leg_target(c: FleetCrew, i: int) -> str:
    legs = c.legs_of[i]
    return legs[min(int(c.is_[i, K.IS_LEG]), len(legs) - 1)].target.name


def _gate_text(v, g):
    if g == 0:
        return "the helm rejected the last request"
    if g == 1:
        return f"only {v[2]:.1f} s since the last tack"
    return f"recovering: VMG {100 * v[3]:.0f} % of target"


EVENT_TABLE: dict[int, tuple] = {
    K.EV_TACK_START: ("helmsman", "tack_start", ("awa_ref_old", "awa_ref", "heading", "heading_target", "turn", "twa",
                                                 "twa_target", "twd", "u", "prescribed"),
                      lambda v, c, i: (f"tack ({'prescribed delta, ' + _PROFILE_NAMES[int(v[10])] if v[9] else 'PID-assisted'}): "
                                       f"awa_ref {_deg(v[0]):.1f} -> {_deg(v[1]):.1f} deg, target heading "
                                       f"{_deg(v[3]) % 360:.1f} deg")),
    K.EV_REJ_TACK_MODE: ("helmsman", "request_rejected", (),
                         lambda v, c, i: f"tack: only from AWA mode (mode is {_MODES[int(v[0])]!r})"),
    K.EV_REJ_TACK_NOOBS: ("helmsman", "request_rejected", (), lambda v, c, i: "tack: no observation yet"),
    K.EV_REJ_TACK_DOWNWIND: ("helmsman", "request_rejected", (),
                             lambda v, c, i: f"tack: TWA {_deg(v[0]):.1f} deg is downwind: gybe instead"),
    K.EV_REJ_TACK_SIDE: ("helmsman", "request_rejected", (),
                         lambda v, c, i: "tack: the boat is not yet on the tack of awa_ref"),
    K.EV_SWITCH: ("helmsman", "tack_switch_to_pid", ("heading", "heading_target", "to_go", "progress", "rudder", "awa",
                                                     "u", "elapsed", "timeout"),
                  lambda v, c, i: (f"prescribed delta -> AWA PID ({'timeout' if v[8] else f'within {_deg(v[9]):.0f} deg of target'}), "
                                   f"{_deg(abs(v[2])):.1f} deg to go")),
    K.EV_TACK_END: ("helmsman", "tack_end", ("duration", "heading", "heading_change", "awa", "awa_ref", "yaw_rate",
                                             "u_start", "u", "u_min", "timeout"),
                    lambda v, c, i: (f"tack done in {v[0]:.1f} s{' (timeout)' if v[9] else ''}, heading change "
                                     f"{_deg(v[2]):.1f} deg")),
    K.EV_MODE_AWA: ("helmsman", "mode", ("awa_ref",), lambda v, c, i: "heading -> awa: set_awa_ref"),
    K.EV_MODE_HEADING: ("helmsman", "mode", ("heading_ref",), lambda v, c, i: "awa -> heading: set_heading"),
    K.EV_SET_AWA: ("helmsman", "setpoint", ("awa_ref", "awa_ref_old"),
                   lambda v, c, i: f"awa_ref -> {_deg(v[0]):.1f} deg"),
    K.EV_SET_HEADING: ("helmsman", "setpoint", ("heading_ref", "heading_ref_old"),
                       lambda v, c, i: f"heading_ref -> {_deg(v[0]) % 360:.1f} deg"),
    K.EV_REJ_SETAWA_TACKING: ("helmsman", "request_rejected", (),
                              lambda v, c, i: "set_awa_ref: a manoeuvre is in progress"),
    K.EV_REJ_SETAWA_SIGN: ("helmsman", "request_rejected", (),
                           lambda v, c, i: "set_awa_ref: the sign of awa_ref is the tack: use tack() or gybe()"),
    K.EV_REJ_SETHEAD_TACKING: ("helmsman", "request_rejected", (),
                               lambda v, c, i: "set_heading: a manoeuvre is in progress"),
    K.EV_SAIL_INIT: ("tailer", "sail_change", ("plan", "plan_old", "tws", "twa"),
                     lambda v, c, i: f"initial plan {_plan_name(c, i, v[0])}"),
    K.EV_SAIL_CHANGE: ("tailer", "sail_change", ("plan", "plan_old", "tws", "twa", "reef", "flat"),
                       lambda v, c, i: f"{_plan_name(c, i, v[1])} -> {_plan_name(c, i, v[0])} (VPP optimum)"),
    K.EV_TAILER_MODE: ("tailer", "mode", ("heel", "phi_ref", "depower", "reef", "flat"),
                       lambda v, c, i: (f"{_PHASES[int(v[5])]} -> {_PHASES[int(v[6])]} (heel {_deg(v[0]):.1f} deg, "
                                        f"setpoint {_deg(v[1]):.1f} deg)")),
    K.EV_MARK: ("race", "mark", ("leg", "x", "y"),
                lambda v, c, i: (f"rounded {c.legs_of[i][int(v[0]) - 1].target.name}: leg {int(v[0]) + 1} of "
                                 f"{int(v[3])}")),
    K.EV_NEW_LEG: ("navigator", "new_leg", ("leg", "bearing", "length", "detected"),
                   lambda v, c, i: (f"new leg {int(v[0])}: {c.legs_of[i][int(v[0])].target.name}, bearing "
                                    f"{_deg(v[1]) % 360:.1f} deg, {v[2]:.0f} m")),
    K.EV_REFERENCE: ("navigator", "reference", ("twd_ref", "samples", "window", "tack"),
                     lambda v, c, i: (f"reference TWD {_deg(v[0]) % 360:.1f} deg on {_TACK[int(v[3])]} "
                                      f"(mean of {int(v[1])} samples over {v[2]:.1f} s)")),
    K.EV_RECOVERED: ("navigator", "recovered", ("vmg", "vmg_target", "vmg_fraction", "since_tack", "timeout", "rule"),
                     lambda v, c, i: ("recovered: " + ("timeout" if v[6] == 0 else "target VMG unknown" if v[6] == 1
                                      else f"VMG {v[0]:.2f} m/s = {100 * v[2]:.0f} % >= {100 * v[7]:.0f} % of target")
                                      + (", since the start" if math.isinf(v[3]) else f", {v[3]:.1f} s after the tack"))),
    K.EV_APPROACH: ("navigator", "approach", ("dist_to_mark", "favoured", "dist_to_favoured_layline", "rule"),
                    lambda v, c, i: (f"approach: {v[0]:.0f} m ({v[0] / v[4]:.1f} lengths) from {_leg_target(c, i)}, "
                                     + (f"looking for the {_TACK[int(v[1])]} layline ({v[2]:+.0f} m)" if v[1] else
                                        "no favoured layline"))),
    K.EV_LAYLINE: ("navigator", "layline", ("distance_to_layline", "dist_to_mark", "tack", "rule"),
                   lambda v, c, i: (f"layline: fetching {_leg_target(c, i)} on {_TACK[int(v[2])]} ({v[0]:.0f} m beyond, "
                                    f"{v[1]:.0f} m to go)")),
    K.EV_BOUND: ("navigator", "bound", ("lateral_offset", "bound", "rule"),
                 lambda v, c, i: f"bound: outside {abs(v[0]):.1f} m > {v[1]:g} m, heading back in"),
    K.EV_TACK_BOUND: ("navigator", "tack", ("tack", "twd", "vmg", "vmg_target", "dist_to_mark", "lateral_offset",
                                            "bound"),
                      lambda v, c, i: f"tack: outside bound {abs(v[5]):.1f} m > {v[6]:g} m, heading further out"),
    K.EV_TACK_LAYLINE: ("navigator", "tack", ("tack", "twd", "vmg", "vmg_target", "dist_to_mark", "distance_to_layline",
                                              "layline_margin", "layline"),
                        lambda v, c, i: (f"tack: {_TACK[int(v[7])]} layline of {_leg_target(c, i)} reached, "
                                         f"{v[5]:.1f} m beyond >= margin {v[6]:.1f} m")),
    K.EV_TACK_HEADER: ("navigator", "tack", ("tack", "twd", "vmg", "vmg_target", "dist_to_mark", "header",
                                             "header_threshold", "twd_ref", "twd_filtered"),
                       lambda v, c, i: f"tack: header {_deg(v[5]):.1f} deg >= {_deg(v[6]):.1f} deg"),
    K.EV_HOLD_FETCHING: ("navigator", "hold", ("rule", "header", "header_threshold", "twd_ref", "twd_filtered"),
                         lambda v, c, i: (f"header {_deg(v[1]):.1f} deg >= {_deg(v[2]):.1f} deg ignored: still fetching "
                                          f"{_leg_target(c, i)} ({v[5]:.0f} m beyond the layline)")),
    K.EV_HOLD_APPROACH: ("navigator", "hold", ("rule", "header", "header_threshold", "twd_ref", "twd_filtered"),
                         lambda v, c, i: (f"header {_deg(v[1]):.1f} deg >= {_deg(v[2]):.1f} deg ignored: approaching "
                                          f"{_leg_target(c, i)}: tacking would lead away from the favoured layline")),
    K.EV_HOLD_BOUND: ("navigator", "hold", ("rule", "header", "header_threshold", "twd_ref", "twd_filtered"),
                      lambda v, c, i: (f"header {_deg(v[1]):.1f} deg >= {_deg(v[2]):.1f} deg ignored: tacking would "
                                       f"head further out of bounds ({abs(v[6]):.1f} m > {v[7]:g} m)")),
    K.EV_DIRECT: ("navigator", "direct", ("dist_to_mark", "heading_ref", "twa_needed", "twa", "bear_away", "rule"),
                  lambda v, c, i: ("direct: " + ("off-wind leg, the target can be fetched" if v[6] == 0 else
                                                 f"within {v[8]:.0f} m and bearing away {_deg(v[4]):.1f} deg fetches it"
                                                 if v[6] == 1 else
                                                 f"fetching by bearing away {_deg(v[4]):.1f} deg >= {_deg(v[9]):.1f} deg"
                                                 if v[6] == 2 else
                                                 f"the target lies abaft the beam (TWA {_deg(v[2]):.0f} deg needed)"
                                                 if v[6] == 3 else
                                                 f"within {v[8]:.0f} m of the target on the run" if v[6] == 4 else
                                                 f"fetching on {_TACK[int(v[10])]} at TWA {_deg(abs(v[2])):.1f} deg <= "
                                                 f"run angle {_deg(v[9]):.1f} deg" if v[6] == 5 else
                                                 "the leg is no longer a run")
                                   + f"; {v[0]:.0f} m ({v[0] / v[7]:.1f} lengths) from {_leg_target(c, i)}, heading "
                                     f"{_deg(v[1]) % 360:.1f} deg")),
    K.EV_DIRECT_OFF: ("navigator", "direct_off", ("twa_needed", "twa_close", "awa_ref", "dist_to_mark", "rule"),
                      lambda v, c, i: (f"direct off: {_leg_target(c, i)} needs TWA {_deg(abs(v[0])):.2f} deg < "
                                       f"{_deg(v[5]):.2f} deg, back to AWA mode (awa_ref {_deg(v[2]):.1f} deg)")),
    # fleet interactions (racelab.sim.interact)
    K.EV_CROSS_TACK: ("navigator", "cross_tack", ("tack", "twd", "vmg", "vmg_target", "dist_to_mark", "other",
                                                  "t_cpa", "d_cpa", "dist_to_crossing", "skill"),
                      lambda v, c, i: (f"cross_tack: give way to boat {int(v[5])} on starboard, crossing in "
                                       f"{v[6]:.0f} s at {v[8]:.0f} m (closest {v[7]:.0f} m): tack")),
    K.EV_DUCK: ("navigator", "duck", ("other", "t_cpa", "d_cpa", "dist_to_crossing", "heading_ref", "skill", "awa_ref"),
                lambda v, c, i: (f"duck: keep clear of boat {int(v[0])} (closest approach {v[2]:.0f} m in {v[1]:.0f} s, "
                                 f"{v[3]:.0f} m ahead): heading {_deg(v[4]) % 360:.1f} deg")),
    K.EV_AVOID: ("navigator", "avoid", ("other", "t_cpa", "d_cpa", "dist_to_crossing", "heading_ref", "skill",
                                        "awa_ref"),
                 lambda v, c, i: (f"avoid: boat {int(v[0])} is not keeping clear (closest approach {v[2]:.0f} m in "
                                  f"{v[1]:.0f} s): change course to avoid contact (RRS 14), heading "
                                  f"{_deg(v[4]) % 360:.1f} deg")),
    K.EV_DUCK_END: ("navigator", "duck_end", ("other", "duration", "awa_ref", "timeout"),
                    lambda v, c, i: (f"duck over after {v[1]:.1f} s{' (timeout)' if v[3] else ''}: back to AWA mode "
                                     f"(awa_ref {_deg(v[2]):.1f} deg)")),
    K.EV_XHOLD: ("navigator", "hold", ("other", "t_cpa", "d_cpa", "dist_to_crossing"),
                 lambda v, c, i: (f"hold: right of way, boat {int(v[0])} must keep clear (closest approach "
                                  f"{v[2]:.0f} m in {v[1]:.0f} s)")),
    K.EV_CLEAR_AIR_TACK: ("navigator", "clear_air_tack", ("tack", "twd", "vmg", "vmg_target", "dist_to_mark", "other",
                                                          "deficit", "header", "in_shadow_s", "skill"),
                          lambda v, c, i: (f"clear_air_tack: in the wind shadow of boat {int(v[5])} for {v[8]:.0f} s "
                                           f"(speed deficit {100 * v[6]:.0f} %, header {_deg(v[7]):.1f} deg): tack")),
    K.EV_COVER_TACK: ("navigator", "cover_tack", ("tack", "twd", "vmg", "vmg_target", "dist_to_mark", "other", "lead",
                                                  "range", "skill"),
                      lambda v, c, i: (f"cover_tack: boat {int(v[5])} tacked away {v[7]:.0f} m off, {v[6]:.0f} m "
                                       f"behind: tack to stay between it and the mark")),
    K.EV_IA_SUPP: ("navigator", "suppressed", ("other", "gate", "", "", "reason"),
                   lambda v, c, i: (f"tack blocked: it would cross or close on boat {int(v[0])}" if v[4] == 4.0 else
                                    f"clear_air_tack from boat {int(v[0])}'s shadow but {_gate_text(v, int(v[1]))}")),
    # the helm's gybe (Helmsman.gybe): the tack's records with kind 'gybe'
    K.EV_GYBE_START: ("helmsman", "gybe_start", ("awa_ref_old", "awa_ref", "heading", "heading_target", "turn", "twa",
                                                 "twa_target", "twd", "u", "prescribed"),
                      lambda v, c, i: (f"gybe ({'prescribed delta, ' + _PROFILE_NAMES[int(v[10])] if v[9] else 'PID-assisted'}): "
                                       f"awa_ref {_deg(v[0]):.1f} -> {_deg(v[1]):.1f} deg, target heading "
                                       f"{_deg(v[3]) % 360:.1f} deg")),
    K.EV_REJ_GYBE_MODE: ("helmsman", "request_rejected", (),
                         lambda v, c, i: f"gybe: only from AWA mode (mode is {_MODES[int(v[0])]!r})"),
    K.EV_REJ_GYBE_NOOBS: ("helmsman", "request_rejected", (), lambda v, c, i: "gybe: no observation yet"),
    K.EV_REJ_GYBE_UPWIND: ("helmsman", "request_rejected", (),
                           lambda v, c, i: f"gybe: TWA {_deg(v[0]):.1f} deg is upwind: tack instead"),
    K.EV_GYBE_SWITCH: ("helmsman", "gybe_switch_to_pid", ("heading", "heading_target", "to_go", "progress", "rudder",
                                                          "awa", "u", "elapsed", "timeout"),
                       lambda v, c, i: (f"prescribed delta -> AWA PID ({'timeout' if v[8] else f'within {_deg(v[9]):.0f} deg of target'}), "
                                        f"{_deg(abs(v[2])):.1f} deg to go")),
    K.EV_GYBE_END: ("helmsman", "gybe_end", ("duration", "heading", "heading_change", "awa", "awa_ref", "yaw_rate",
                                             "u_start", "u", "u_min", "timeout"),
                    lambda v, c, i: (f"gybe done in {v[0]:.1f} s{' (timeout)' if v[9] else ''}, heading change "
                                     f"{_deg(v[2]):.1f} deg")),
    # rule 7 (navigator.RULE_OVERSTOOD): overstood / passed-mark recovery
    K.EV_RETURN: ("navigator", "return", ("dist_to_mark", "beyond_gate", "gate_offset", "return_x", "return_y",
                                          "return_distance", "rule"),
                  lambda v, c, i: (f"return: {_leg_target(c, i)} "
                                   + (f"passed on the wrong side ({-v[2]:.0f} m off it)" if v[2] < 0.0 else
                                      f"passed {v[2]:.0f} m out on the rounding side, beyond the gate")
                                   + f", {v[1]:.1f} m beyond its gate line: back round it via a point {v[5]:.0f} m "
                                     f"behind it and {v[5]:.0f} m to its {'right' if v[7] > 0.0 else 'left'}")),
    K.EV_RETURN_END: ("navigator", "return_end", ("dist_to_mark", "beyond_gate", "rule"),
                      lambda v, c, i: (f"return over: {-v[1]:.1f} m behind the gate line of {_leg_target(c, i)}, "
                                       f"rounding it again")),
    # rule 7b at the finish (navigator._finish_return_latch): the line passed outside an end
    K.EV_FINISH_RETURN: ("navigator", "finish_return", ("dist_to_end", "beyond_line", "end_offset", "end", "return_x",
                                                        "return_y", "return_distance", "rule", "", ""),
                         lambda v, c, i: (f"finish return: passed {_leg_target(c, i)} {v[2]:.0f} m outside its end "
                                          f"{int(v[3])} ({v[8]:.0f}, {v[9]:.0f}), {v[1]:.1f} m beyond the line: back "
                                          f"round that end via a point {v[6]:.0f} m outside it and {v[6]:.0f} m "
                                          f"behind the line")),
    K.EV_FINISH_RETURN_END: ("navigator", "finish_return_end", ("dist_to_end", "beyond_line", "end", "rule"),
                             lambda v, c, i: (f"finish return over: {-v[1]:.1f} m behind {_leg_target(c, i)}, round "
                                              f"its end {int(v[2])}: to the line from the course side")),
    K.EV_TACK_OVERSTOOD: ("navigator", "tack", ("tack", "twd", "vmg", "vmg_target", "dist_to_mark",
                                                "distance_to_layline", "layline_margin", "layline", "overstand_margin",
                                                "vmg_fraction"),
                          lambda v, c, i: (f"tack: overstood the {_TACK[int(v[7])]} layline of {_leg_target(c, i)} by "
                                           f"{v[5]:.1f} m >= {v[6] + v[8]:.1f} m, although recovering: VMG "
                                           f"{100 * v[9]:.0f} % < {100 * c.fp[i, K.FP_RECOVERY_FRACTION]:.0f} %")),
    K.EV_TACK_ABAFT: ("navigator", "tack", ("tack", "twd", "vmg", "vmg_target", "dist_to_mark", "twa_needed",
                                            "returning"),
                      lambda v, c, i: (f"tack: {'the return point of ' if v[6] else ''}{_leg_target(c, i)} lies abaft "
                                       f"the beam across the wind (TWA {_deg(v[5]):.0f} deg needed, {v[4]:.0f} m "
                                       f"away): tack to head for it")),
    K.EV_SUPP_ABAFT: ("navigator", "suppressed", ("rule", "twa_needed", "returning", "", "", ""),
                      lambda v, c, i: (f"{'the return point of ' if v[2] else ''}{_leg_target(c, i)} lies abaft the "
                                       f"beam across the wind (TWA {_deg(v[1]):.0f} deg needed, {v[5]:.0f} m away): "
                                       f"tack to head for it but the helm rejected the last request")),
    K.EV_SUPP_ABAFT + 1: ("navigator", "suppressed", ("rule", "twa_needed", "returning", "since_tack",
                                                      "min_tack_interval", ""),
                          lambda v, c, i: (f"{'the return point of ' if v[2] else ''}{_leg_target(c, i)} lies abaft "
                                           f"the beam across the wind (TWA {_deg(v[1]):.0f} deg needed, {v[5]:.0f} m "
                                           f"away): tack to head for it but only {v[3]:.1f} s since the last tack < "
                                           f"{v[4]:.0f} s")),
    # the downwind strategy (navigator._run_step)
    K.EV_RUN: ("navigator", "run", ("dist_to_mark", "twa_needed", "run_angle", "heading_ref", "gybe", "rule"),
               lambda v, c, i: (f"run: {_leg_target(c, i)} lies {_deg(abs(v[1])):.1f} deg off the wind, deeper than "
                                f"the run angle {_deg(v[2]):.1f} deg: {_TACK[int(v[4])]} gybe at TWA {_deg(v[2]):.1f} "
                                f"deg, heading {_deg(v[3]) % 360:.1f} deg; {v[0]:.0f} m to go")),
    K.EV_GYBE_BOUND: ("navigator", "gybe", ("gybe", "twd", "dist_to_mark", "run_angle", "heading_ref",
                                            "lateral_offset", "bound"),
                      lambda v, c, i: (f"gybe: outside bound {abs(v[5]):.1f} m > {v[6]:g} m, heading further out; "
                                       f"{_gybe_to(v)}")),
    K.EV_GYBE_LAYLINE: ("navigator", "gybe", ("gybe", "twd", "dist_to_mark", "run_angle", "heading_ref",
                                              "distance_to_layline", "layline_margin", "layline"),
                        lambda v, c, i: (f"gybe: downwind {_TACK[int(v[7])]} layline of {_leg_target(c, i)} reached, "
                                         f"{v[5]:.1f} m beyond >= margin {v[6]:.1f} m; {_gybe_to(v)}")),
    K.EV_GYBE_HEADER: ("navigator", "gybe", ("gybe", "twd", "dist_to_mark", "run_angle", "heading_ref", "header",
                                             "header_threshold", "twd_ref", "twd_filtered"),
                       lambda v, c, i: f"gybe: header {_deg(v[5]):.1f} deg >= {_deg(v[6]):.1f} deg; {_gybe_to(v)}"),
    K.EV_NAV_GYBE_END: ("navigator", "gybe_end", ("gybe", "duration", "timeout"),
                        lambda v, c, i: (f"gybe over: on {_TACK[int(v[0])]} {v[1]:.1f} s after the request"
                                         + (" (timeout: not on it yet)" if v[2] else ""))),
    K.EV_GYBE_HOLD_BOUND: ("navigator", "hold", ("rule", "header", "header_threshold", "twd_ref", "twd_filtered"),
                           lambda v, c, i: (f"gybe: header {_deg(v[1]):.1f} deg >= {_deg(v[2]):.1f} deg ignored: gybing "
                                            f"would head further out of bounds ({abs(v[5]):.1f} m > {v[6]:g} m)")),
}
#: constant values of an event kind (the rule number of a navigator tack)
_CONST = {K.EV_TACK_BOUND: {"rule": float(K.R_BOUND)}, K.EV_TACK_LAYLINE: {"rule": float(K.R_LAYLINE)},
          K.EV_TACK_HEADER: {"rule": float(K.R_HEADER)}, K.EV_TACK_OVERSTOOD: {"rule": float(K.R_OVERSTOOD)},
          K.EV_TACK_ABAFT: {"rule": float(K.R_OVERSTOOD)}, K.EV_GYBE_BOUND: {"rule": float(K.R_BOUND)},
          K.EV_GYBE_LAYLINE: {"rule": float(K.R_LAYLINE)}, K.EV_GYBE_HEADER: {"rule": float(K.R_HEADER)}}
_SUPP_RULE = (("lateral_offset", "bound", "", ""), ("distance_to_layline", "layline_margin", "layline", ""),
              ("header", "header_threshold", "twd_ref", "twd_filtered"))
_SUPP_GATE = (("", "", "", "", ""), ("since_tack", "min_tack_interval", "", "", ""),
              ("vmg", "vmg_target", "vmg_fraction", "recovery_fraction", "since_tack"))
_SUPP_WHY = ("outside bound, heading further out", "layline reached", "header")


def _gybe_to(v):
    return f"to {_TACK[-int(v[0])]} at TWA {_deg(v[3]):.1f} deg, heading {_deg(v[4]) % 360:.1f} deg"


_GSUPP_RULE = (("lateral_offset", "bound", "", ""), ("distance_to_layline", "layline_margin", "layline", ""),
               ("header", "header_threshold", "twd_ref", "twd_filtered"))


def _gsupp_fmt(rk, gk):
    def fmt(v, c, i):
        why = (f"outside bound {abs(v[2]):.1f} m > {v[3]:g} m, heading further out" if rk == 0 else
               f"downwind {_TACK[int(v[4])]} layline of {_leg_target(c, i)} reached, {v[2]:.1f} m beyond >= margin "
               f"{v[3]:.1f} m" if rk == 1 else f"header {_deg(v[2]):.1f} deg >= {_deg(v[3]):.1f} deg")
        g = ("the helm rejected the last request" if gk == 0 else
             f"only {v[6]:.1f} s since the last gybe < {v[7]:.0f} s")
        return f"gybe: {why} but {g}"
    return fmt


def _supp_fmt(rk, gk):
    def fmt(v, c, i):
        why = (f"outside bound {abs(v[1]):.1f} m > {v[2]:g} m, heading further out" if rk == 0 else
               f"{_TACK[int(v[3])]} layline of {_leg_target(c, i)} reached, {v[1]:.1f} m beyond >= margin {v[2]:.1f} m"
               if rk == 1 else f"header {_deg(v[1]):.1f} deg >= {_deg(v[2]):.1f} deg")
        g = ("the helm rejected the last request" if gk == 0 else
             f"only {v[5]:.1f} s since the last tack < {v[6]:.0f} s" if gk == 1 else
             f"recovering: VMG {100 * v[7]:.0f} % < {100 * v[8]:.0f} %")
        return f"{why} but {g}"
    return fmt


for _rk in range(3):
    for _gk in range(3):
        EVENT_TABLE[K.EV_SUPP + 3 * _rk + _gk] = ("navigator", "suppressed", ("rule",) + _SUPP_RULE[_rk] + _SUPP_GATE[_gk],
                                                  _supp_fmt(_rk, _gk))

for _rk in range(3):
    for _gk in range(2):
        EVENT_TABLE[K.EV_GYBE_SUPP + 2 * _rk + _gk] = (
            "navigator", "suppressed", ("rule", "gybe") + _GSUPP_RULE[_rk]
            + (("", "") if _gk == 0 else ("since_gybe", "min_gybe_interval")), _gsupp_fmt(_rk, _gk))
