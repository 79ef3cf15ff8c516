r"""Fleet interactions: wind shadows, port/starboard crossings, clean air, covering; live Lead and Leverage.

Detection is here (vectorised over the fleet, only between boats of the same race); the decisions
are the navigator's, in the compiled fleet crew (:mod:`racelab.crew.fleet`), which gates them like
its own tacks and records each as an event (``who='navigator'``):

``hold``
    The starboard-tack boat of a conflicting crossing holds its course (right of way, RRS 10).
``cross_tack``
    The port-tack boat tacks before the crossing (a lee-bow tack), when the crossing is at most
    ``tack_distance * (0.5 + skill)`` ahead, but still more than half that, the crew's ``skill`` is at
    least 0.5 and its last tack is more than ``min_tack_interval`` ago.
``duck`` / ``duck_end``
    Otherwise the port-tack boat changes course (heading mode) by the smallest angle, in 2 deg steps
    alternating away from and towards the wind, whose straight track passes the conflicting
    starboard boat at ``(1 + duck_clearance) * clearance`` boat lengths or more (a velocity-obstacle
    search at its present speed), between close-hauled (|TWA| 40 deg) and ``max_duck_twa``; with
    several conflicts the largest such turn. It comes back to its AWA setpoint once the crossings
    are behind it. (Mostly a bear-away behind the starboard boat; head-on it may luff instead.) The
    same search resolves same-tack meetings (RRS 11, 12: the windward boat -- the one on the other's
    windward side -- luffs, the boat clear astern keeps clear either way) and keeps clear of a boat
    that is tacking (RRS 13). A turn may not sweep the hull into a boat within two lengths (the stern
    swings out in a bear-away), and a ducking boat keeps passing each boat on the side it chose.
    RRS 14: a stand-on boat that the give-way boat is about to hit (closest approach under
    ``D_LAST`` boat lengths within ``T_LAST`` s) also turns, away from the give-way boat's new course,
    and records it as its ``duck``.
``clear_air_tack``
    A boat that has sailed ``clear_air_time`` in a wind shadow (:mod:`racelab.wind.shadow`) of
    strength >= ``clear_air_threshold`` cast by a boat ahead on the same tack tacks away (gated by
    the navigator's recovery rule).
``cover_tack``
    A leader whose nearest follower (within ``cover_range``) is on the other tack and separating
    across the wind by more than two boat lengths tacks to stay between it and the mark (Philpott
    et al.'s covering, as a rule rather than a weighting factor).

Crossing detection: for two boats on opposite tacks (on any point of sail: RRS 10; an overstood boat
sailing back down to the line meets boats still beating), the closest point of approach along their
current earth velocities,

.. math::  t^* = -\frac{\mathbf r\cdot\mathbf w}{|\mathbf w|^2},\qquad d^* = |\mathbf r + \mathbf w t^*|,

(:math:`\mathbf r` relative position, :math:`\mathbf w` relative velocity) is a conflict when
:math:`0 < t^* <` ``horizon`` and :math:`d^* <` ``clearance`` boat lengths. A boat already
ducking keeps its conflict until :math:`t^* \le 0` (hysteresis: the duck itself opens :math:`d^*`).

Collisions (:func:`collisions`): each hull is its outline (:func:`hull_outline`: LOA x BOA, a pointed
bow and a transom, or the LOA x BOA box) at the logged position and heading; two hulls collide when
the outlines overlap (:func:`polygon_clearance` < 0). ``collisions(result)`` gives, per pair, the
smallest hull-to-hull clearance while both race, the time overlapped, near misses and encounters.

Lead and Leverage of every pair (:func:`pair_metrics`) are :func:`racelab.course.lead` and
:func:`racelab.course.leverage` for all pairs at once, on the live states (``on_step`` receives
them; :meth:`Interactions.pairs` evaluates them with the last wind); the recording's ``pairs``
table computes the same from the logged states.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from racelab._jit import HAVE_NUMBA, njit
from racelab.course.geometry import LEVERAGE_BEAM_TOL
from racelab.crew import fleet_kernels as K
from racelab.errors import ConfigError
from racelab.wind.shadow import ShadowParams, fleet_shadow

if HAVE_NUMBA:  # pragma: no cover - depends on the environment
    from numba import prange
else:  # pragma: no cover
    prange = range

__all__ = ["InteractionParams", "Interactions", "pair_metrics", "closest_approach", "hull_outline", "polygon_clearance",
           "collisions", "Collisions"]

_DEG = math.pi / 180.0


def _rng(name, v, lo, hi, unit=""):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not (lo <= v <= hi):
        raise ConfigError(name, f"{v!r}{(' ' + unit) if unit else ''} is outside the allowed range [{lo:g}, {hi:g}]")
    return float(v)


@dataclass(frozen=True, kw_only=True)
class InteractionParams:
    """Fleet interaction settings (SI; distances also in boat lengths where the name says so)."""

    shadow: ShadowParams | None = field(default_factory=ShadowParams)  #: None = no blanketing
    crossings: bool = True           #: port/starboard crossings (hold / cross_tack / duck)
    clean_air: bool = True           #: tack away from a leader's shadow
    cover: bool = True               #: the leader covers its nearest follower
    horizon: float = 60.0            #: look this far ahead for a closest approach [s]
    clearance: float = 2.5           #: a closest approach below this many boat lengths is a conflict
    tack_distance: float = 8.0       #: decide this many boat lengths before the crossing (x (0.5 + skill))
    duck_clearance: float = 0.5      #: a duck aims to pass at (1 + this) x clearance
    max_duck_twa: float = 110.0 * _DEG  #: a duck bears away at most to this |TWA| [rad] (past the beam when head-on)
    clear_air_threshold: float = 0.3  #: wake strength f (0..1) that counts as bad air
    clear_air_time: float = 10.0     #: in bad air this long before tacking away [s]
    cover_range: float = 10.0        #: covering acts on followers within this many boat lengths
    #: boat name -> skill in [0, 1], overriding the boat's ``CrewSpec.skill`` (default 0.7)
    skill: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.shadow is not None and not isinstance(self.shadow, ShadowParams):
            raise ConfigError("shadow", f"expected ShadowParams or None, got {type(self.shadow).__name__}")
        _rng("horizon", self.horizon, 1.0, 600.0, "s")
        _rng("clearance", self.clearance, 0.5, 20.0, "boat lengths")
        _rng("tack_distance", self.tack_distance, 1.0, 50.0, "boat lengths")
        _rng("duck_clearance", self.duck_clearance, 0.0, 10.0, "boat lengths")
        _rng("max_duck_twa", self.max_duck_twa, 30.0 * _DEG, 135.0 * _DEG, "rad")
        _rng("clear_air_threshold", self.clear_air_threshold, 0.0, 1.0)
        _rng("clear_air_time", self.clear_air_time, 0.0, 600.0, "s")
        _rng("cover_range", self.cover_range, 0.0, 100.0, "boat lengths")
        for k, v in dict(self.skill).items():
            _rng(f"skill.{k}", v, 0.0, 1.0)

    @property
    def any_tactics(self) -> bool:
        return bool(self.crossings or self.clean_air or self.cover)

    def crew_settings(self, boat_length: float | None = None) -> dict:
        return {"clear_air_time": self.clear_air_time, "tack_distance_lengths": self.tack_distance,
                "cover_range_lengths": self.cover_range}


@njit(error_model="numpy")
def _earth_velocity(x):
    n = x.shape[0]
    ve = np.empty(n)
    vn = np.empty(n)
    for i in range(n):
        s, c = math.sin(x[i, 2]), math.cos(x[i, 2])
        ve[i] = x[i, 4] * s + x[i, 5] * c
        vn[i] = x[i, 4] * c - x[i, 5] * s
    return ve, vn


@njit(error_model="numpy")
def _neighbours(x, race, radius):
    """Per boat, the boats of its race within ``radius`` in x (itself excluded), in ascending index
    order: (start, end, nb) with boat i's list nb[start[i]:end[i]]. Pairs farther apart in x than any
    interaction reaches are skipped; the loops over the lists do exactly what loops over all boats do."""
    n = x.shape[0]
    key = np.empty(n)
    for i in range(n):
        key[i] = race[i] * 1.0e9 + x[i, 0]
    order = np.argsort(key, kind="mergesort")
    skey = key[order]
    start = np.zeros(n, dtype=np.int64)
    end = np.zeros(n, dtype=np.int64)
    cnt = 0
    lo_i = np.zeros(n, dtype=np.int64)
    hi_i = np.zeros(n, dtype=np.int64)
    for i in range(n):
        lo_i[i] = np.searchsorted(skey, key[i] - radius, side="left")
        hi_i[i] = np.searchsorted(skey, key[i] + radius, side="right")
        cnt += hi_i[i] - lo_i[i]
    nb = np.empty(cnt, dtype=np.int64)
    m = 0
    for i in range(n):
        start[i] = m
        for k in range(lo_i[i], hi_i[i]):
            j = order[k]
            if j != i and race[j] == race[i]:
                nb[m] = j
                m += 1
        nb[start[i]:m].sort()           # in place (ascending boat index)
        end[i] = m
    return start, end, nb


#: |TWA| [rad] of a boat predicted close-hauled (a boat in a tack, a ducking boat coming back up)
BEAT_TWA = 45.0 * math.pi / 180.0
#: RRS 14: the stand-on boat avoids a give-way boat predicted to pass within D_LAST boat lengths in T_LAST s
T_LAST = 12.0
D_LAST = 1.0
#: a same-tack give-way boat aims to pass this many boat lengths (centre to centre) from the other
SAME_TACK_CLEAR = 1.5
#: half-width of the hull capsule of the avoidance's sweep test, in boat lengths
HULL_HALF_WIDTH = 0.125
#: seconds of straight sailing after the turn that the sweep test checks too
SWEEP_AFTER = 6
#: the sweep test applies to boats within this many boat lengths
SWEEP_RANGE = 2.5
#: average yaw rate of a course change, for the sweep test [rad/s] (the helm's ducks: 10-20 deg/s)
TURN_RATE = 12.0 * math.pi / 180.0
#: the passing side (astern or ahead) is kept only for a pair closing faster than this [m/s] on p's previous
#: aim: two boats converging at a small angle (running side by side on opposite gybes, 15 deg apart at
#: 4 m/s: 1 m/s) have no crossing to keep a side of, and the side of a slow pass flips as either turns;
#: kept, it held a boat turning towards the other boat to "cross ahead" of it
SIDE_MIN_W = 1.5
#: a boat running deeper than this |TWA| [rad] may keep clear by gybing: its course search goes on past
#: dead downwind by RUN_GYBE_PAST (a port-gybe boat converging with a starboard boat has no other escape:
#: luffing turns it towards the other boat, and bearing away stops at the gybe)
RUN_GYBE_TWA = 150.0 * math.pi / 180.0
RUN_GYBE_PAST = 25.0 * math.pi / 180.0


@njit(error_model="numpy")
def _seg_point(px, py, ax, ay, ex, ey):
    ee = ex * ex + ey * ey
    t = ((px - ax) * ex + (py - ay) * ey) / ee if ee > 0.0 else 0.0
    t = min(max(t, 0.0), 1.0)
    return math.hypot(px - ax - t * ex, py - ay - t * ey)


@njit(error_model="numpy")
def _capsule_gap(x1, y1, h1, l1, x2, y2, h2, l2):
    """Distance [m] between two hulls taken as capsules: the centreline (length ``l``, centred on the
    position, heading ``h``) widened by ``HULL_HALF_WIDTH * l`` (a beam of a quarter of the length, wider
    than most yachts': the capsule contains the hull); < 0 when they overlap."""
    s1, c1, s2, c2 = math.sin(h1), math.cos(h1), math.sin(h2), math.cos(h2)
    ax, ay, aex, aey = x1 - 0.5 * l1 * s1, y1 - 0.5 * l1 * c1, l1 * s1, l1 * c1
    bx, by, bex, bey = x2 - 0.5 * l2 * s2, y2 - 0.5 * l2 * c2, l2 * s2, l2 * c2
    d = min(min(_seg_point(ax, ay, bx, by, bex, bey), _seg_point(ax + aex, ay + aey, bx, by, bex, bey)),
            min(_seg_point(bx, by, ax, ay, aex, aey), _seg_point(bx + bex, by + bey, ax, ay, aex, aey)))
    o1 = aex * (by - ay) - aey * (bx - ax)
    o2 = aex * (by + bey - ay) - aey * (bx + bex - ax)
    o3 = bex * (ay - by) - bey * (ax - bx)
    o4 = bex * (ay + aey - by) - bey * (ax + aex - bx)
    if (o1 > 0.0) != (o2 > 0.0) and (o3 > 0.0) != (o4 > 0.0):
        d = 0.0
    return d - HULL_HALF_WIDTH * (l1 + l2)


@njit(error_model="numpy")
def _sweep_gap(x, p, q, bl, h2, sp, ve, vn, margin):
    """How far [m] p's hull, turning from its heading to ``h2`` at TURN_RATE while moving on at ``sp``,
    then sailing straight on for SWEEP_AFTER s, stays outside ``margin`` (or, if closer already, its
    present distance) from q's hull moving straight on, at every 10 deg of the turn and every second
    after: >= 0 is clear."""
    h0 = x[p, 2]
    turn = (h2 - h0 + math.pi) % (2.0 * math.pi) - math.pi
    ns = max(1, int(math.ceil(abs(turn) / (10.0 * math.pi / 180.0))))
    # already closer than the margin: the turn must not make it worse
    margin = min(margin, _capsule_gap(x[p, 0], x[p, 1], h0, bl[p], x[q, 0], x[q, 1], x[q, 2], bl[q]))
    px, py = x[p, 0], x[p, 1]
    tau = 0.0
    hk = h0
    worst = np.inf
    for k in range(1, ns + 1 + SWEEP_AFTER):
        if k <= ns:
            hk = h0 + turn * k / ns
            tau = abs(turn) * k / ns / TURN_RATE
            hm = h0 + 0.5 * turn * k / ns
            px, py = x[p, 0] + sp * tau * math.sin(hm), x[p, 1] + sp * tau * math.cos(hm)
        else:                                   # then straight on, 1 s steps
            tau += 1.0
            px, py = px + sp * math.sin(h2), py + sp * math.cos(h2)
            hk = h2
        qx, qy = x[q, 0] + ve[q] * tau, x[q, 1] + vn[q] * tau
        worst = min(worst, _capsule_gap(px, py, hk, bl[p], qx, qy, x[q, 2], bl[q]) - margin)
    return worst


@njit(error_model="numpy")
def _cpa(rx, ry, wx, wy):
    """(t*, d*) of the closest approach of a pair at relative position (rx, ry) [m] and relative velocity
    (wx, wy) [m/s]; t* = 0 for a pair at rest relative to each other."""
    w2 = wx * wx + wy * wy
    ts = -(rx * wx + ry * wy) / w2 if w2 > 1e-12 else 0.0
    dx, dy = rx + wx * ts, ry + wy * ts
    return ts, math.sqrt(dx * dx + dy * dy)


@njit(error_model="numpy")
def _pref_velocity(x, i, pref, spd, ve, vn):
    """Boat i's velocity [m/s] on the course it comes back to after a duck (pref[i]) at its present speed,
    and whether it has one (else its present velocity)."""
    if pref[i] == pref[i]:
        return spd[i] * math.sin(pref[i]), spd[i] * math.cos(pref[i]), True
    return ve[i], vn[i], False


@njit(error_model="numpy")
def _tack_velocity(x, i, twd_i, target, ve_i, vn_i):
    """The velocity (east, north) [m/s] boat i in a tack is predicted on: close-hauled (|TWA| BEAT_TWA) at
    its present speed on the tack it is turning to, in the wind ``twd_i`` [rad]. That tack is the one of
    its ``target`` heading [rad] (the helm's, set at the tack's start); without one (NaN), the way it
    turns (the sign of its yaw rate, x[i, 7]). The yaw rate alone misreads the end of a tack: a boat that
    overshot its new course heads back up to it, turning the other way, and was predicted on its old
    tack. At rest in yaw with no target: its present velocity (``ve_i``, ``vn_i``)."""
    s_new = (target - twd_i + math.pi) % (2.0 * math.pi) - math.pi if target == target else x[i, 7]
    if s_new == 0.0:
        return ve_i, vn_i
    sp = math.hypot(ve_i, vn_i)
    h_new = twd_i + math.copysign(BEAT_TWA, s_new)
    return sp * math.sin(h_new), sp * math.cos(h_new)


@njit(error_model="numpy")
def _pass_side(x, p, q, vx, vy, ve, vn):
    """Which side p passes q on with velocity (vx, vy) [m/s]: the sign of r x w (+1 / -1)."""
    rx, ry = x[q, 0] - x[p, 0], x[q, 1] - x[p, 1]
    return 1 if rx * (vn[q] - vy) - ry * (ve[q] - vx) >= 0.0 else -1


@njit(error_model="numpy")
def _clear_ratio(x, p, q, vx, vy, ve, vn, cd):
    """Closest approach of p at (vx, vy) to q moving on, over the clearance cd (>= 1: clear); a pair
    separating already counts as clear only if 10 s on it is at least the clearance apart."""
    rx, ry = x[q, 0] - x[p, 0], x[q, 1] - x[p, 1]
    wx2, wy2 = ve[q] - vx, vn[q] - vy
    w22 = wx2 * wx2 + wy2 * wy2
    t2 = -(rx * wx2 + ry * wy2) / w22 if w22 > 1e-12 else 0.0
    if t2 <= 0.0:
        t2 = -10.0
    ex2, ey2 = rx + wx2 * t2, ry + wy2 * t2
    if t2 < 0.0:
        ex2, ey2 = rx - wx2 * t2, ry - wy2 * t2
    return math.sqrt(ex2 * ex2 + ey2 * ey2) / cd


@njit(error_model="numpy")
def _search_turn(k, step_a, lo, lim):
    """The k-th turn of the avoidance search (0, +a, -a, +2a, -2a, ...: alternating away from and towards
    the wind) and where it lies: 0 inside [lo, lim], -1 outside (skip it), +1 outside on both sides
    from here on (stop)."""
    a_try = (k // 2 + k % 2) * step_a * (1.0 if k % 2 == 1 or k == 0 else -1.0)
    if a_try > lim or a_try < lo:
        return a_try, (1 if (a_try > lim and -a_try < lo) else -1)
    return a_try, 0


@njit(error_model="numpy")
def _vo_joint(x, p, qs, cds, sides, m, twd, ve, vn, va, vb, sp, max_duck, bl, prev, h0):
    """The smallest course change of p (2 deg steps, alternating away from and towards the wind), between
    close-hauled (|TWA| 40 deg) and |TWA| max_duck (further off the wind; on a run past a gybe), whose
    straight track at speed sp passes each of the m boats qs[:m] (moving on, at (ve, vn) and, where it
    differs, at (va, vb): a boat in a tack, predicted on its new tack and on its present track, since which
    of the two it sails in the next seconds depends on how the tack goes; a slow tack from a reach lingers
    head to wind, moving on) at >= its clearance cds[k]; else the turn with the largest worst-case ratio
    (CPA / clearance). A signed turn [rad] from the heading ``h0`` (+ = away from the wind on port,
    clockwise): a velocity-obstacle search. ``h0`` is the course p prefers: its present heading, or for a
    ducking boat the course it comes back to (:func:`racelab.crew.fleet_kernels.duck_resume`), so that a
    duck steers as close to that course as clears.

    Constraints on top, in this order of precedence:

    * the turn, and SWEEP_AFTER s on the new course, must not sweep p's hull into a boat within
      SWEEP_RANGE lengths (:func:`_sweep_gap`: a bear-away swings the stern to windward, a luff the bow);
    * ``sides[k]`` -1 allows only turns towards the wind (a windward boat keeping clear of a leeward
      boat luffs, RRS 11), +1 only away from it (the stand-on boat of RRS 14 turns the other way from
      the give-way boat);
    * with ``prev`` (the heading aimed at in the previous step, NaN for none) p keeps passing every
      boat that it closes at >= SIDE_MIN_W on the side it chose then (astern or ahead): the search does
      not flip between a bear-away and a luff as the geometry changes.

    Without a turn that clears under every constraint, the smallest that clears under fewer (dropping
    them from the last) wins; without any, the largest ratio, discounted by 0.7 for a turn to the
    wrong side and 0.85 for a change of passing side; when every turn fails the sweep, the one that
    keeps the hulls farthest apart in it."""
    side = 1.0 if ((twd[p] - h0 + math.pi) % (2.0 * math.pi) - math.pi) < 0.0 else -1.0
    twa_p = abs((twd[p] - h0 + math.pi) % (2.0 * math.pi) - math.pi)
    # a boat already off the wind (overstood, sailing back to the line) may bear away further, short of a
    # gybe; a boat on a run (|TWA| > RUN_GYBE_TWA) may keep clear by gybing away, up to RUN_GYBE_PAST beyond
    far = max_duck if twa_p < max_duck else min(twa_p + 0.25 * math.pi, 175.0 * math.pi / 180.0)
    if twa_p > RUN_GYBE_TWA:
        far = math.pi + RUN_GYBE_PAST
    lim = (side * (twd[p] - h0) + far + math.pi) % (2.0 * math.pi) - math.pi
    lo = min((side * (twd[p] - h0) + 40.0 * math.pi / 180.0 + math.pi) % (2.0 * math.pi) - math.pi, 0.0)
    luff_only = False
    bear_only = False
    for c in range(m):
        if sides[c] < 0:
            luff_only = True
        elif sides[c] > 0:
            bear_only = True
    if luff_only and bear_only:
        luff_only = bear_only = False
    keep = prev == prev
    # which conflicts have a second predicted velocity (a boat in a tack), known before the turn loops (a
    # helper testing both per turn cost the detection half as much again at 1000 boats)
    alt = np.zeros(m, dtype=np.bool_)
    for c in range(m):
        alt[c] = va[qs[c]] != ve[qs[c]] or vb[qs[c]] != vn[qs[c]]
    pside = np.zeros(m, dtype=np.int64)
    if keep:
        vx, vy = sp * math.sin(prev), sp * math.cos(prev)
        for c in range(m):
            q = qs[c]
            if (ve[q] - vx) ** 2 + (vn[q] - vy) ** 2 >= SIDE_MIN_W * SIDE_MIN_W:
                pside[c] = _pass_side(x, p, q, vx, vy, ve, vn)
    step_a = 2.0 * math.pi / 180.0
    # pass 1, the usual case: the first turn (in the search order) that clears under every constraint is
    # the answer; the hull sweep (the costly test) is evaluated only for turns that pass the others. The
    # same turn as the full search below, which runs only when no turn clears under all constraints.
    for k in range(0, 181):
        a_try, where = _search_turn(k, step_a, lo, lim)
        if where > 0:
            break
        if where < 0:
            continue
        if (luff_only and a_try > 0.0) or (bear_only and a_try < 0.0):
            continue
        h2 = h0 + side * a_try
        vx, vy = sp * math.sin(h2), sp * math.cos(h2)
        ok = True
        for c in range(m):
            q = qs[c]
            if pside[c] != 0 and _pass_side(x, p, q, vx, vy, ve, vn) != pside[c]:
                ok = False
                break
            if _clear_ratio(x, p, q, vx, vy, ve, vn, cds[c]) < 1.0 or \
                    (alt[c] and _clear_ratio(x, p, q, vx, vy, va, vb, cds[c]) < 1.0):
                ok = False
                break
        if not ok:
            continue
        for c in range(m):
            q = qs[c]
            rx, ry = x[q, 0] - x[p, 0], x[q, 1] - x[p, 1]
            if rx * rx + ry * ry < (SWEEP_RANGE * max(bl[p], bl[q])) ** 2:
                if _sweep_gap(x, p, q, bl, h2, sp, ve, vn, 0.05 * max(bl[p], bl[q])) < 0.0:
                    ok = False
                    break
        if ok:
            return side * a_try
    # per level of constraints (all; without the passing side; the sweep only): the smallest turn that
    # clears; and the turn of the best ratio, discounted for each constraint it breaks
    clr = np.full(3, np.nan)
    best, best_r = 0.0, -1.0
    esc, esc_g = 0.0, -np.inf          # the turn that keeps the hulls farthest apart in the sweep
    for k in range(0, 181):
        a_try, where = _search_turn(k, step_a, lo, lim)
        if where > 0:
            break
        if where < 0:
            continue
        h2 = h0 + side * a_try
        vx, vy = sp * math.sin(h2), sp * math.cos(h2)
        worst = np.inf
        same = True
        for c in range(m):
            q = qs[c]
            if pside[c] != 0 and _pass_side(x, p, q, vx, vy, ve, vn) != pside[c]:
                same = False
            r = _clear_ratio(x, p, q, vx, vy, ve, vn, cds[c])
            if alt[c]:
                r = min(r, _clear_ratio(x, p, q, vx, vy, va, vb, cds[c]))
            if r < worst:
                worst = r
        ok_side = not ((luff_only and a_try > 0.0) or (bear_only and a_try < 0.0))
        score = worst * (1.0 if ok_side else 0.7) * (1.0 if same else 0.85)
        # the sweep (the costly test) only where its answer can change the result: a turn that would
        # beat the best score, or be the first clearing turn of a level. The escape turn (the largest
        # sweep gap) is the answer only when no turn passes the sweep, and then best_r stays -1, so
        # every turn is swept: the same answer as sweeping every turn.
        need = score > best_r
        if not need and worst >= 1.0:
            for lv in range(3):
                if (lv == 0 and not (ok_side and same)) or (lv == 1 and not ok_side):
                    continue
                if clr[lv] != clr[lv]:
                    need = True
        if not need:
            continue
        sweep = np.inf
        for c in range(m):
            q = qs[c]
            rx, ry = x[q, 0] - x[p, 0], x[q, 1] - x[p, 1]
            if rx * rx + ry * ry < (SWEEP_RANGE * max(bl[p], bl[q])) ** 2:
                sweep = min(sweep, _sweep_gap(x, p, q, bl, h2, sp, ve, vn, 0.05 * max(bl[p], bl[q])))
                if sweep < 0.0 and best_r >= 0.0:
                    break                   # fails; its gap matters only for the escape turn
        if sweep > esc_g:
            esc_g = sweep
            esc = side * a_try
        if sweep < 0.0:
            continue
        for lv in range(3):
            if (lv == 0 and not (ok_side and same)) or (lv == 1 and not ok_side):
                continue
            if worst >= 1.0 and clr[lv] != clr[lv]:
                clr[lv] = side * a_try
                if lv == 0:
                    return clr[0]
        if score > best_r:
            best_r = score
            best = side * a_try
    for lv in range(3):
        if clr[lv] == clr[lv]:
            return clr[lv]
    return best if best_r >= 0.0 else esc


@njit(error_model="numpy")
def _tack_block(x, twd, active, tacking, bl, duck_state, twa_a, spd, ve, vn, nb_s, nb_e, nb, horizon, clear, vals,
                i):
    """Would boat i, tacking now, meet a boat (the heading mirrored across the wind, 70 % of the speed)?
    Then vals[i, IV_BLOCK] = that boat + 1 (it writes boat i's row only: boats are independent).

    A boat within 2 lengths on the side i's bow turns to (to windward) blocks the tack outright. Any
    other boat blocks it only if, after the tack, the pair would close to under 1.5 clearances and
    closer than it is now: a boat close to leeward or astern does not stop the windward boat tacking
    away from it (else two boats side by side would block each other's tack for ever)."""
    up_duck = 150.0 * math.pi / 180.0     # a ducking boat still counts as beating up to |TWA| 150 deg
    if not active[i] or tacking[i]:
        return
    twa_i = twa_a[i]
    if abs(twa_i) >= 0.5 * math.pi:
        return
    h2 = twd[i] + twa_i
    sp = 0.7 * math.hypot(ve[i], vn[i])
    ve2, vn2 = sp * math.sin(h2), sp * math.cos(h2)
    for kk in range(nb_s[i], nb_e[i]):
        j = nb[kk]
        if not active[j]:
            continue
        rx, ry = x[j, 0] - x[i, 0], x[j, 1] - x[i, 1]
        lb = max(bl[i], bl[j])
        d0 = math.sqrt(rx * rx + ry * ry)
        if d0 > 0.5 * horizon * 10.0 + clear * lb:
            continue
        if d0 < 2.0 * lb:
            left = math.sin(x[i, 2]) * ry - math.cos(x[i, 2]) * rx      # > 0: j to port of i
            if (twa_i < 0.0 and left > 0.0) or (twa_i > 0.0 and left < 0.0):
                vals[i, K.IV_BLOCK] = j + 1.0                          # on the side the bow turns to
                break
        twa_j = twa_a[j]
        lim_j = up_duck if duck_state[j] == K.N_DUCK else 0.5 * math.pi
        if abs(twa_j) >= lim_j or (twa_i > 0.0) != (twa_j > 0.0):
            continue           # after the tack only boats on i's present tack are on the other tack
        # onto port, i would have to give way: look ahead half the horizon; onto starboard it must
        # still give the port boat room to keep clear (RRS 13, 15): 20 s. A ducking boat j is
        # checked on its present course and close-hauled (it comes back up once its duck is over)
        t_look = 0.5 * horizon
        blocked = False
        for var in range(2 if duck_state[j] == K.N_DUCK else 1):
            vej, vnj = ve[j], vn[j]
            if var == 1:
                h_cl = twd[j] - math.copysign(BEAT_TWA, twa_j)
                vej, vnj = spd[j] * math.sin(h_cl), spd[j] * math.cos(h_cl)
            wx, wy = vej - ve2, vnj - vn2
            if wx * wx + wy * wy <= 1e-12:
                continue
            ts, dm = _cpa(rx, ry, wx, wy)
            if ts <= 0.0 or ts >= t_look:
                continue
            if dm < 1.5 * clear * lb and dm < d0 - 0.25 * lb:
                blocked = True
        if blocked:
            vals[i, K.IV_BLOCK] = j + 1.0
            break


@njit(error_model="numpy")
def _tack_blocks(x, twd, active, tacking, bl, duck_state, twa_a, spd, ve, vn, nb_s, nb_e, nb, horizon, clear, vals):
    for i in range(x.shape[0]):
        _tack_block(x, twd, active, tacking, bl, duck_state, twa_a, spd, ve, vn, nb_s, nb_e, nb, horizon, clear,
                    vals, i)


@njit(error_model="numpy", parallel=True)
def _tack_blocks_parallel(x, twd, active, tacking, bl, duck_state, twa_a, spd, ve, vn, nb_s, nb_e, nb, horizon,
                          clear, vals):
    for i in prange(x.shape[0]):
        _tack_block(x, twd, active, tacking, bl, duck_state, twa_a, spd, ve, vn, nb_s, nb_e, nb, horizon, clear,
                    vals, i)


@njit(error_model="numpy")
def _aim(x, p, cq, cd, cs, nc, twd, ve, vn, va, vb, max_duck, bl, prev, pref, vals):
    sp = math.hypot(ve[p], vn[p])
    h0 = pref[p] if pref[p] == pref[p] else x[p, 2]
    vals[p, K.IV_AIM] = h0 + _vo_joint(x, p, cq[p], cd[p], cs[p], nc[p], twd, ve, vn, va, vb, sp, max_duck, bl,
                                       prev[p], h0)


@njit(error_model="numpy")
def _aims(x, give, cq, cd, cs, nc, twd, ve, vn, va, vb, max_duck, bl, prev, pref, vals):
    """The give-way boats' courses (:func:`_vo_joint`), one boat's row each."""
    for k in range(give.size):
        _aim(x, give[k], cq, cd, cs, nc, twd, ve, vn, va, vb, max_duck, bl, prev, pref, vals)


@njit(error_model="numpy", parallel=True)
def _aims_parallel(x, give, cq, cd, cs, nc, twd, ve, vn, va, vb, max_duck, bl, prev, pref, vals):
    for k in prange(give.size):
        _aim(x, give[k], cq, cd, cs, nc, twd, ve, vn, va, vb, max_duck, bl, prev, pref, vals)


@njit(error_model="numpy")
def detect_radius(x, active, bl, par):
    """How far apart in x [m] two boats can be and still meet any rule of :func:`_detect` (the largest reach:
    the crossings' horizon at the fastest active boat's speed, 20 lengths of same-tack rules, the tack
    check's look-ahead, the covering range)."""
    horizon, clear, cover_r = par[0], par[1], par[6]
    vmax = 0.0
    lmax = 0.0
    for i in range(x.shape[0]):
        s, c = math.sin(x[i, 2]), math.cos(x[i, 2])
        sp = math.hypot(x[i, 4] * s + x[i, 5] * c, x[i, 4] * c - x[i, 5] * s)
        if active[i] and sp > vmax:
            vmax = sp
        if bl[i] > lmax:
            lmax = bl[i]
    return max(max(horizon * 2.0 * vmax + 2.0 * clear * lmax, 20.0 * lmax),
               max(0.5 * horizon * 10.0 + clear * lmax, cover_r * lmax)) + 1.0


@njit(error_model="numpy")
def _detect(x, twd, awa, race, active, bl, duck_state, pref, tacking, fmax, src, par, code, part, vals,
            parallel=False):
    """Per boat: the interaction code, its partner and the numbers (crew/fleet_kernels IV_*).

    ``code`` and ``vals`` are outputs, and carry one thing from call to call: a ducking boat's previous
    aim (``vals[:, IV_AIM]`` where ``code`` was ``IA_GIVE_WAY``), so that it keeps passing on the side it
    chose. Pass the same arrays every call (fresh zeros only lose that memory). ``pref``: per boat, the
    course [rad] it is about to sail (:func:`racelab.crew.fleet_kernels.course_prefs`), NaN for none: a
    ducking boat's course to come back to, on which its conflicts are tested too and from which its new
    course is searched (a duck lasts until the course it returns to is clear); a tacking boat's target
    heading, whose tack it is predicted on. ``parallel``: the give-way
    courses and the tack checks (each boat's own row) on numba's threads; the same numbers either way."""
    nb_s, nb_e, nb = _neighbours(x, race, detect_radius(x, active, bl, par))
    _detect_nb(x, twd, awa, race, active, bl, duck_state, pref, tacking, fmax, src, par, code, part, vals,
               parallel, nb_s, nb_e, nb)


@njit(error_model="numpy")
def _detect_nb(x, twd, awa, race, active, bl, duck_state, pref, tacking, fmax, src, par, code, part, vals,
               parallel, nb_s, nb_e, nb):
    """:func:`_detect` with the candidate pairs given: boat i's candidates nb[nb_s[i]:nb_e[i]] in ascending
    index order, any superset of the boats within :func:`detect_radius` in x (each rule tests its own
    distance exactly, so a larger list gives the same result: the fleet loop keeps one list for many
    steps, a Verlet list)."""
    horizon, clear, tack_d, duck_c, max_duck, thr, cover_r, do_x, do_air, do_cov = (
        par[0], par[1], par[2], par[3], par[4], par[5], par[6], par[7], par[8], par[9])
    n = x.shape[0]
    ve, vn = _earth_velocity(x)
    va, vb = ve.copy(), vn.copy()               # the present velocities (ve, vn: predicted, see below)
    twa_a = np.empty(n)
    spd = np.empty(n)
    has_tack_pref = False
    for i in range(n):
        twa_a[i] = (twd[i] - x[i, 2] + math.pi) % (2.0 * math.pi) - math.pi
        spd[i] = math.hypot(ve[i], vn[i])
        if tacking[i]:
            has_tack_pref = has_tack_pref or pref[i] == pref[i]
            ve[i], vn[i] = _tack_velocity(x, i, twd[i], pref[i], ve[i], vn[i])
    if has_tack_pref:
        pref = pref.copy()                      # the tack targets are used for the prediction only
        for i in range(n):
            if tacking[i]:
                pref[i] = np.nan
    best_t = np.full(n, np.inf)
    MAXC = 8
    nc = np.zeros(n, dtype=np.int64)
    cq = np.zeros((n, MAXC), dtype=np.int64)
    cd = np.zeros((n, MAXC))
    cs = np.zeros((n, MAXC), dtype=np.int64)   # allowed turn side per conflict (-1 luff only, +1 bear away only)
    # RRS 14: a stand-on boat about to be hit (the give-way boat not keeping clear) avoids it too
    avoid = np.zeros(n, dtype=np.bool_)
    av_t = np.full(n, np.inf)
    av_p = np.full(n, -1, dtype=np.int64)
    av_d = np.zeros(n)
    av_x = np.zeros(n, dtype=np.bool_)          # ... from a crossing (else same tack)
    # a ducking boat's aim of the previous detection (these arrays carry it from call to call)
    prev = np.full(n, np.nan)
    keeping = np.full(n, -1, dtype=np.int64)     # the boat a ducking boat was keeping clear of (not RRS 14)
    for i in range(n):
        if duck_state[i] == K.N_DUCK and code[i] == K.IA_GIVE_WAY:
            prev[i] = vals[i, K.IV_AIM]
            if vals[i, K.IV_AVOID] == 0.0:
                keeping[i] = part[i]
    for i in range(n):
        code[i] = K.IA_NONE
        part[i] = -1
        for k in range(K.NIV):
            vals[i, k] = 0.0
    # ---- port / starboard crossings (races are contiguous blocks; only j > i of the same race)
    if do_x:
        for i in range(n):
            if not active[i] or tacking[i]:
                continue
            twa_i = twa_a[i]
            for kk in range(nb_s[i], nb_e[i]):
                j = nb[kk]
                if j <= i:
                    continue
                if not active[j] or tacking[j]:
                    continue
                twa_j = twa_a[j]
                if (twa_i >= 0.0) == (twa_j >= 0.0):
                    continue
                p, q = (i, j) if twa_i < 0.0 else (j, i)       # p on port gives way to q on starboard
                rx, ry = x[q, 0] - x[p, 0], x[q, 1] - x[p, 1]
                reach = horizon * (spd[p] + spd[q]) + 2.0 * clear * max(bl[p], bl[q])
                if rx * rx + ry * ry > reach * reach:             # cannot close within the horizon
                    continue
                wx, wy = ve[q] - ve[p], vn[q] - vn[p]
                if wx * wx + wy * wy <= 1e-12:
                    continue
                ts, ds = _cpa(rx, ry, wx, wy)
                lb = max(bl[p], bl[q])
                # hysteresis: a ducking boat keeps its conflicts until they are well clear or behind it
                ducking = duck_state[p] == K.N_DUCK
                conflict = ts > 0.0 and ts < horizon and ds < (2.0 if ducking else 1.0) * clear * lb
                # either boat ducking: the pair tested again with it back on its course (pref): the duck,
                # or the stand-on boat's avoidance, goes on while coming back would meet the other
                vpx, vpy, hp = _pref_velocity(x, p, pref, spd, ve, vn)
                vqx, vqy, hq = _pref_velocity(x, q, pref, spd, ve, vn)
                ts2, ds2 = (_cpa(rx, ry, vqx - vpx, vqy - vpy) if (hp or hq) else (ts, ds))
                # RRS 14: q about to be hit as things are, or (q avoiding already) if it came back to its course
                imm = ts > 0.0 and ts < T_LAST and ds < D_LAST * lb
                ta, da = ts, ds
                if not imm and hq and ts2 > 0.0 and ts2 < T_LAST and ds2 < D_LAST * lb:
                    imm = True
                    ta, da = ts2, ds2
                if not conflict and hp:
                    conflict = ts2 > 0.0 and ts2 < horizon and ds2 < 2.0 * clear * lb
                    if conflict:
                        ts, ds = ts2, ds2
                if imm and ta < av_t[q]:
                    avoid[q] = True
                    av_t[q] = ta
                    av_p[q] = p
                    av_d[q] = da
                    av_x[q] = True
                if not conflict:
                    continue
                sp = math.hypot(ve[p], vn[p])
                if nc[p] < MAXC:
                    cq[p, nc[p]] = q
                    # a ducking boat steers for the clearance at which its conflict ends (hysteresis): it
                    # does not creep back to the edge of it as it comes back towards its course
                    cd[p, nc[p]] = (max(1.0 + duck_c, 2.0) if ducking else 1.0 + duck_c) * clear * lb
                    cs[p, nc[p]] = 0
                    nc[p] += 1
                code[p] = K.IA_GIVE_WAY
                if ts < best_t[p]:          # the partner is the most urgent conflict
                    best_t[p] = ts
                    part[p] = q
                    vals[p, K.IV_TCPA] = ts
                    vals[p, K.IV_DCPA] = ds
                    vals[p, K.IV_DIST] = sp * ts
                if code[q] == K.IA_NONE or (code[q] == K.IA_STAND_ON and ts < vals[q, K.IV_TCPA]):
                    code[q] = K.IA_STAND_ON
                    part[q] = p
                    vals[q, K.IV_TCPA] = ts
                    vals[q, K.IV_DCPA] = ds
                    vals[q, K.IV_DIST] = math.hypot(ve[q], vn[q]) * ts
    # ---- same tack (RRS 11, 12): a close, converging pair -> the windward boat when overlapped, else
    # the boat clear astern, keeps clear (the same duck machinery: a course change that clears); a boat
    # close to one that is tacking (on neither tack, and unable to manoeuvre) keeps clear of it (RRS 13, 14)
    if do_x:
        for i in range(n):
            if not active[i]:
                continue
            twa_i = twa_a[i]
            for kk in range(nb_s[i], nb_e[i]):
                j = nb[kk]
                if j <= i:
                    continue
                if not active[j] or (tacking[i] and tacking[j]):
                    continue
                twa_j = twa_a[j]
                if not (tacking[i] or tacking[j]) and (twa_i >= 0.0) != (twa_j >= 0.0):
                    continue
                rx, ry = x[j, 0] - x[i, 0], x[j, 1] - x[i, 1]
                lb = max(bl[i], bl[j])
                if rx * rx + ry * ry > (20.0 * lb) ** 2:
                    continue
                close = rx * rx + ry * ry < (1.5 * lb) ** 2      # already too close: separate, whatever t*
                ts, ds = _cpa(rx, ry, ve[j] - ve[i], vn[j] - vn[i])
                if tacking[i] or tacking[j]:
                    # the tacking boat on its present track too (as _vo_joint): the nearer closest approach
                    ts_a, ds_a = _cpa(rx, ry, va[j] - va[i], vb[j] - vb[i])
                    if ts_a > 0.0 and (ts <= 0.0 or ds_a < ds):
                        ts, ds = ts_a, ds_a
                ducking = duck_state[i] == K.N_DUCK or duck_state[j] == K.N_DUCK
                # a ducking boat tested again back on its course (pref): it keeps clear until that is clear
                vix, viy, hi = _pref_velocity(x, i, pref, spd, ve, vn)
                vjx, vjy, hj = _pref_velocity(x, j, pref, spd, ve, vn)
                ts2, ds2 = (_cpa(rx, ry, vjx - vix, vjy - viy) if (hi or hj) else (ts, ds))
                imminent = ts > 0.0 and ts < T_LAST and ds < D_LAST * lb
                imm2 = (hi or hj) and ts2 > 0.0 and ts2 < T_LAST and ds2 < D_LAST * lb
                if not (close or (ts > 0.0 and ts < 20.0 and ds < (2.0 if ducking else 1.5) * lb)):
                    if not ((hi or hj) and ts2 > 0.0 and ts2 < 20.0 and ds2 < 2.0 * lb):
                        continue
                    ts, ds = ts2, ds2
                if close and ts <= 0.0:
                    ts = 0.0
                    ds = math.sqrt(rx * rx + ry * ry)
                hx, hy = math.sin(x[i, 2]), math.cos(x[i, 2])
                along = rx * hx + ry * hy                   # j ahead of i along i's heading
                # j on i's leeward side (+): to starboard of i on port tack, to port on starboard (RRS
                # 'windward': the boat on the other's windward side, not the one farther upwind)
                lee = -(rx * hy - ry * hx) * (1.0 if twa_i >= 0.0 else -1.0)
                sd = 0
                if tacking[i] or tacking[j]:
                    k, o = (j, i) if tacking[i] else (i, j)
                elif keeping[i] == j or keeping[j] == i:
                    # a boat keeping clear of the other already goes on doing so: the roles do not flip as
                    # the pair's geometry changes (overlapped <-> clear astern, the windward side), so the
                    # two do not take turns ducking each other
                    k, o = (i, j) if keeping[i] == j else (j, i)
                elif abs(along) < lb:                       # overlapped: windward keeps clear (RRS 11) by luffing
                    if abs(lee) < 0.25 * lb:                # bow to stern on one line: a fixed choice (no ping-pong)
                        k, o = j, i
                    else:
                        k, o = (i, j) if lee > 0.0 else (j, i)
                        sd = -1
                else:                                       # clear astern keeps clear (RRS 12)
                    k, o = (i, j) if along > 0.0 else (j, i)
                sp = math.hypot(ve[k], vn[k])
                if nc[k] < MAXC:
                    cq[k, nc[k]] = o
                    cd[k, nc[k]] = (2.0 if duck_state[k] == K.N_DUCK else SAME_TACK_CLEAR) * lb
                    cs[k, nc[k]] = sd
                    nc[k] += 1
                if not (code[k] == K.IA_GIVE_WAY and vals[k, K.IV_TCPA] <= ts):
                    code[k] = K.IA_GIVE_WAY
                    part[k] = o
                    vals[k, K.IV_TCPA] = ts
                    vals[k, K.IV_DCPA] = ds
                    vals[k, K.IV_DIST] = sp * ts
                if not imminent and imm2 and duck_state[o] == K.N_DUCK:
                    imminent = True                     # o avoiding already: until it can come back to its course
                    ts, ds = ts2, ds2
                if imminent and ts < av_t[o] and not tacking[o]:
                    avoid[o] = True
                    av_t[o] = ts
                    av_p[o] = k
                    av_d[o] = ds
                    av_x[o] = False
                if code[o] == K.IA_NONE:
                    code[o] = K.IA_STAND_ON
                    part[o] = k
                    vals[o, K.IV_TCPA] = ts
                    vals[o, K.IV_DCPA] = ds
                    vals[o, K.IV_DIST] = math.hypot(ve[o], vn[o]) * ts
    # ---- the give-way boats' course: one that clears all their conflicts together
    give = np.empty(n, dtype=np.int64)
    n_give = 0
    for p in range(n):
        if nc[p] > 0 and not avoid[p]:
            give[n_give] = p
            n_give += 1
    if parallel and n_give > 1:
        _aims_parallel(x, give[:n_give], cq, cd, cs, nc, twd, ve, vn, va, vb, max_duck, bl, prev, pref, vals)
    else:
        _aims(x, give[:n_give], cq, cd, cs, nc, twd, ve, vn, va, vb, max_duck, bl, prev, pref, vals)
    # ---- RRS 14: a boat whose give-way boat is about to hit it (closest approach under D_LAST lengths
    # within T_LAST s) keeps clear too (IV_AVOID: recorded as its 'avoid'), by the same search against the
    # give-way boats' new courses; in a crossing to the other side: luffing when the give-way boat bears away to
    # pass astern, bearing away when it luffs (two boats turning the same way would meet again)
    have_avoid = False
    for q in range(n):
        if avoid[q]:
            have_avoid = True
    if have_avoid:
        ve2, vn2 = ve.copy(), vn.copy()
        va2, vb2 = va.copy(), vb.copy()
        for p in range(n):
            if nc[p] > 0 and not avoid[p]:
                sp = math.hypot(ve[p], vn[p])
                ve2[p], vn2[p] = sp * math.sin(vals[p, K.IV_AIM]), sp * math.cos(vals[p, K.IV_AIM])
                va2[p], vb2[p] = ve2[p], vn2[p]
        for q in range(n):
            if not avoid[q]:
                continue
            p = av_p[q]
            lb = max(bl[p], bl[q])
            turn_p = (vals[p, K.IV_AIM] - x[p, 2] + math.pi) % (2.0 * math.pi) - math.pi if nc[p] > 0 else 0.0
            away_p = turn_p * (1.0 if twa_a[p] < 0.0 else -1.0)       # + = p bears away
            k_new = nc[q] if nc[q] < MAXC else MAXC - 1
            cq[q, k_new] = p
            cd[q, k_new] = D_LAST * lb
            # (the other way only where the pair crosses: closing at >= SIDE_MIN_W; two boats converging at a
            # small angle each turn away from the other, whichever way the search finds)
            crossing = av_x[q] and (ve2[p] - ve[q]) ** 2 + (vn2[p] - vn[q]) ** 2 >= SIDE_MIN_W * SIDE_MIN_W
            cs[q, k_new] = 0 if not crossing else (-1 if away_p > 1e-9 else (1 if away_p < -1e-9 else 0))
            nc[q] = k_new + 1
            if code[q] != K.IA_GIVE_WAY or av_t[q] < vals[q, K.IV_TCPA]:
                part[q] = p
                vals[q, K.IV_TCPA] = av_t[q]
                vals[q, K.IV_DCPA] = av_d[q]
                vals[q, K.IV_DIST] = math.hypot(ve[q], vn[q]) * av_t[q]
            code[q] = K.IA_GIVE_WAY
            vals[q, K.IV_AVOID] = 1.0
            sp = math.hypot(ve[q], vn[q])
            h0 = pref[q] if pref[q] == pref[q] else x[q, 2]
            vals[q, K.IV_AIM] = h0 + _vo_joint(x, q, cq[q], cd[q], cs[q], nc[q], twd, ve2, vn2, va2, vb2, sp,
                                               max_duck, bl, prev[q], h0)
    # ---- would a tack now create a conflict? (the heading mirrored across the wind, 70 % of the speed)
    if do_x:
        if parallel:
            _tack_blocks_parallel(x, twd, active, tacking, bl, duck_state, twa_a, spd, ve, vn, nb_s, nb_e, nb,
                                  horizon, clear, vals)
        else:
            _tack_blocks(x, twd, active, tacking, bl, duck_state, twa_a, spd, ve, vn, nb_s, nb_e, nb, horizon,
                         clear, vals)
    # ---- clean air: in the shadow of a boat ahead on the same tack
    if do_air:
        for i in range(n):
            if code[i] != K.IA_NONE or not active[i] or tacking[i]:
                continue
            j = src[i]
            if j < 0 or fmax[i] < thr:
                continue
            twa_i = twa_a[i]
            twa_j = (twd[j] - x[j, 2] + math.pi) % (2.0 * math.pi) - math.pi
            if abs(twa_i) >= 0.5 * math.pi or (twa_i >= 0.0) != (twa_j >= 0.0):
                continue
            code[i] = K.IA_SHADOWED
            part[i] = j
            vals[i, K.IV_DEFICIT] = fmax[i]
            vals[i, K.IV_HEADER] = 0.0
    # ---- covering: the leader of the nearest follower on the other tack, separating across the wind
    if do_cov:
        for i in range(n):
            if code[i] != K.IA_NONE or not active[i] or tacking[i]:
                continue
            twa_i = twa_a[i]
            if abs(twa_i) >= 0.5 * math.pi:
                continue
            sw, cw = math.sin(twd[i]), math.cos(twd[i])
            best = -1
            bd = cover_r * bl[i]
            blead = 0.0
            bsep = 0.0
            for kk in range(nb_s[i], nb_e[i]):
                j = nb[kk]
                if not active[j] or tacking[j]:
                    continue
                dx, dy = x[i, 0] - x[j, 0], x[i, 1] - x[j, 1]
                if dx * dx + dy * dy >= bd * bd:
                    continue
                twa_j = twa_a[j]
                if abs(twa_j) >= 0.5 * math.pi or (twa_i >= 0.0) == (twa_j >= 0.0):
                    continue
                lead = dx * sw + dy * cw
                if lead <= 0.0:
                    continue
                d = math.hypot(dx, dy)
                cx, cy = cw, -sw                       # cross-wind axis
                sep = -(dx * cx + dy * cy)             # follower's cross-wind offset from the leader
                sep_rate = (ve[j] - ve[i]) * cx + (vn[j] - vn[i]) * cy
                if abs(sep) < 2.0 * bl[i] or sep * sep_rate <= 0.0:
                    continue
                if d < bd:
                    bd = d
                    best = j
                    blead = lead
                    bsep = sep
            if best >= 0:
                code[i] = K.IA_COVER
                part[i] = best
                vals[i, K.IV_LEAD] = blead
                vals[i, K.IV_RANGE] = abs(bsep)


def closest_approach(xa, ya, vea, vna, xb, yb, veb, vnb):
    """(t*, d*): time [s] and distance [m] of the closest approach of two boats moving straight on."""
    rx, ry = np.asarray(xb, float) - xa, np.asarray(yb, float) - ya
    wx, wy = np.asarray(veb, float) - vea, np.asarray(vnb, float) - vna
    w2 = wx * wx + wy * wy
    with np.errstate(invalid="ignore", divide="ignore"):
        ts = np.where(w2 > 0, -(rx * wx + ry * wy) / w2, np.inf)
    return ts, np.hypot(rx + wx * np.where(np.isfinite(ts), ts, 0.0), ry + wy * np.where(np.isfinite(ts), ts, 0.0))


def pair_metrics(x, twd, race=None, *, beam_tol: float = LEVERAGE_BEAM_TOL):
    r"""Lead and Leverage of every pair of boats, vectorised: ``(lead, leverage)`` (N, N) [m].

    ``lead[a, b]`` is :math:`Lead_{A,B}` (+ when A is to windward) and ``leverage[a, b]`` is
    :math:`Lev_{A,B}` (distance from A to B's centreline across the wind, NaN when B sails within
    ``beam_tol`` of square to the wind), as :func:`racelab.course.lead` / :func:`racelab.course.leverage`,
    with the pair's wind the circular mean of the two boats' TWD (as the recording's ``pairs`` table).
    Pairs of different races (``race``) and the diagonal are NaN.
    """
    x = np.asarray(x, float)
    twd = np.asarray(twd, float)
    n = x.shape[0]
    tw = np.arctan2(np.sin(twd)[:, None] + np.sin(twd)[None, :], np.cos(twd)[:, None] + np.cos(twd)[None, :])
    xa, ya = x[:, 0][:, None], x[:, 1][:, None]
    xb, yb = x[:, 0][None, :], x[:, 1][None, :]
    lead = (xa - xb) * np.sin(tw) + (ya - yb) * np.cos(tw)
    hb = x[:, 2][None, :]
    cross = (xb - xa) * np.cos(hb) - (yb - ya) * np.sin(hb)
    c = np.cos(tw - hb)
    ok = np.abs(c) >= np.sin(beam_tol)
    with np.errstate(invalid="ignore", divide="ignore"):
        lev = np.where(ok, np.abs(cross / np.where(ok, c, 1.0)), np.nan)
    same = np.ones((n, n), bool) if race is None else (np.asarray(race)[:, None] == np.asarray(race)[None, :])
    np.fill_diagonal(same, False)
    return np.where(same, lead, np.nan), np.where(same, lev, np.nan)


class Interactions:
    """The fleet's interaction state for one engine run: shadows each step, detection each crew step."""

    def __init__(self, params: InteractionParams, race, boat_length, mast_height):
        self.params = params
        self.race = np.ascontiguousarray(race, dtype=np.int64)
        n = self.race.size
        self.bl = np.ascontiguousarray(boat_length, dtype=float)
        self.mast = np.ascontiguousarray(mast_height, dtype=float)
        p = params
        self._par = np.array([p.horizon, p.clearance, p.tack_distance, p.duck_clearance, p.max_duck_twa,
                              p.clear_air_threshold, p.cover_range, float(p.crossings),
                              float(p.clean_air and p.shadow is not None), float(p.cover)])
        self.fmax = np.zeros(n)
        self.src = np.full(n, -1, dtype=np.int64)
        self.code = np.zeros(n, dtype=np.int64)
        self.part = np.full(n, -1, dtype=np.int64)
        self.vals = np.zeros((n, K.NIV))
        self._awa = np.zeros(n)
        self._twd = np.zeros(n)
        self._have_awa = False

    def shadow(self, x, tws, twd, active):
        """The wind each boat sails in: the true wind with every other boat's shadow applied."""
        p = self.params.shadow
        if p is None:
            return tws, twd
        awa = self._awa if self._have_awa else np.mod(twd - x[:, 2] + np.pi, 2 * np.pi) - np.pi
        twa = np.mod(twd - x[:, 2] + np.pi, 2 * np.pi) - np.pi
        speed, dtwd, self.fmax, self.src = fleet_shadow(x[:, 0], x[:, 1], x[:, 2], awa, twa, tws, self.mast, p,
                                                        race=self.race, active=active)
        return tws * speed, np.mod(twd + dtwd, 2.0 * np.pi)

    def pairs(self, x):
        """Live (lead, leverage) of every pair of the fleet (N, N) [m] with the wind of the last detection."""
        return pair_metrics(x, self._twd, self.race)

    def detect(self, t, x, tws, twd, awa, active, crew):
        """Interaction inputs of the fleet crew (code, partner, values) at a control step."""
        self._awa[:] = awa
        self._twd = np.array(twd, dtype=float)
        self._have_awa = True
        x = np.ascontiguousarray(x)
        twd = np.ascontiguousarray(twd, dtype=float)
        pref = np.empty(x.shape[0])
        K.course_prefs(crew.fs, crew.is_, x, twd, pref)
        _detect(x, twd, np.ascontiguousarray(awa), self.race,
                np.ascontiguousarray(active), self.bl, crew.nav_state, pref, crew.tacking,
                self.fmax, self.src, self._par, self.code, self.part, self.vals)
        return self.code, self.part, self.vals


# ==================================================================================================
# collisions: hull outlines, hull-to-hull clearance over a finished race
# ==================================================================================================

def hull_outline(length: float, beam: float, shape: str = "hull", n: int = 4) -> np.ndarray:
    r"""A yacht's horizontal outline in body axes (x forward, y starboard) [m], a convex polygon (K, 2).

    ``shape='rectangle'``: the box ``length`` x ``beam`` (an upper bound of every hull form).
    ``shape='hull'``: a deck outline with a pointed bow and a transom, the half-breadth

    .. math::  b(\xi) = \tfrac{B}{2}\left[1 - \left(\tfrac{\xi - \xi_m}{L/2 - \xi_m}\right)^2\right]
               \ (\xi \ge \xi_m), \qquad
               b(\xi) = \tfrac{B}{2}\left[1 - (1 - \tau)\left(\tfrac{\xi_m - \xi}{\xi_m + L/2}\right)^2\right]
               \ (\xi < \xi_m),

    maximum beam at :math:`\xi_m = -0.1 L` (aft of the middle), a transom of :math:`\tau = 0.7` of the
    maximum beam, sampled at ``n`` stations each side of :math:`\xi_m` (both halves are concave, so the
    polygon is convex and lies inside the rectangle). The outline is centred on the body origin: for the
    IACC yacht (origin at the LCB, 0.53 LWL aft of the FPP, a 3.0 m bow overhang) the stem is 12.5 m
    forward of it and the transom 12.0 m aft, 0.3 m off the centred outline. Overhangs are taken at
    deck level and heel is ignored (a heeled hull's deck edge moves in by less than 2 % of the beam
    at 20 deg; rigs and booms overhanging the hull are not part of the outline).
    """
    L, B = float(length), float(beam)
    if not (L > 0 and B > 0):
        raise ConfigError("hull", f"length and beam must be positive, got {L!r} x {B!r} m")
    if shape == "rectangle":
        return np.array([[0.5 * L, 0.5 * B], [-0.5 * L, 0.5 * B], [-0.5 * L, -0.5 * B], [0.5 * L, -0.5 * B]])
    if shape != "hull":
        raise ConfigError("shape", f"{shape!r} is not one of 'hull', 'rectangle'")
    xm, tau = -0.1 * L, 0.7
    fwd = xm + (0.5 * L - xm) * np.linspace(0.0, 1.0, n + 1)[1:]            # to the stem (b = 0)
    aft = xm - (xm + 0.5 * L) * np.linspace(0.0, 1.0, n + 1)[1:]            # to the transom
    bf = 0.5 * B * (1.0 - ((fwd - xm) / (0.5 * L - xm)) ** 2)
    ba = 0.5 * B * (1.0 - (1.0 - tau) * ((xm - aft) / (xm + 0.5 * L)) ** 2)
    xs = np.concatenate([fwd[::-1][1:], [xm], aft])                         # stem excluded: one vertex
    bs = np.concatenate([bf[::-1][1:], [0.5 * B], ba])
    stbd = np.column_stack([xs, bs])
    port = np.column_stack([xs[::-1], -bs[::-1]])
    return np.vstack([[[0.5 * L, 0.0]], stbd, port])


def _place(outline, x, y, psi):
    """Body-axis outline(s) (K, 2) at earth positions x, y [m] and headings psi [rad]: (M, K, 2) (east, north)."""
    s, c = np.sin(psi)[:, None], np.cos(psi)[:, None]
    bx, by = outline[None, :, 0], outline[None, :, 1]
    return np.stack([x[:, None] + bx * s + by * c, y[:, None] + bx * c - by * s], axis=-1)


def _point_segment(px, py, ax, ay, ex, ey):
    """Distance [m] from points (px, py) to the segments a -> a + e (broadcast)."""
    ee = ex * ex + ey * ey
    dx, dy = px - ax, py - ay
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.clip(np.where(ee > 0.0, (dx * ex + dy * ey) / ee, 0.0), 0.0, 1.0)
    rx, ry = dx - t * ex, dy - t * ey
    return np.sqrt(rx * rx + ry * ry)


def _vertex_edge(p, q):
    """Smallest distance from the vertices of polygons p (M, Kp, 2) to the edges of polygons q (M, Kq, 2)."""
    e = np.roll(q, -1, axis=1) - q
    d = _point_segment(p[:, :, None, 0], p[:, :, None, 1], q[:, None, :, 0], q[:, None, :, 1],
                       e[:, None, :, 0], e[:, None, :, 1])
    return d.min(axis=(1, 2))


def polygon_clearance(p, q):
    """Clearance [m] of convex polygons p (M, Kp, 2) and q (M, Kq, 2) (or (K, 2), broadcast): their
    distance apart; ``0`` touching; minus the penetration depth (the shortest translation that
    separates them, by the separating axis theorem) when they overlap. Vertices in either order."""
    p = np.asarray(p, float)
    q = np.asarray(q, float)
    p, q = (p[None] if p.ndim == 2 else p), (q[None] if q.ndim == 2 else q)
    m = max(p.shape[0], q.shape[0])
    p = np.broadcast_to(p, (m,) + p.shape[1:])
    q = np.broadcast_to(q, (m,) + q.shape[1:])
    e = np.concatenate([np.roll(p, -1, axis=1) - p, np.roll(q, -1, axis=1) - q], axis=1)   # all edges
    ln = np.hypot(e[..., 0], e[..., 1])
    nx, ny = (-e[..., 1] / ln)[:, :, None], (e[..., 0] / ln)[:, :, None]                    # their normals
    pp = nx * p[:, None, :, 0] + ny * p[:, None, :, 1]                                      # (M, axes, Kp)
    pq = nx * q[:, None, :, 0] + ny * q[:, None, :, 1]
    gap = np.maximum(pq.min(-1) - pp.max(-1), pp.min(-1) - pq.max(-1)).max(-1)   # SAT: > 0 apart
    out = gap
    apart = gap > 0.0
    if apart.any():
        pa, qa = p[apart], q[apart]
        out[apart] = np.minimum(_vertex_edge(pa, qa), _vertex_edge(qa, pa))
    return out


def _capsule_bound(oa, ob, xa, xb):
    """Lower bound of the clearance of outlines oa, ob at states xa, xb (M, >=3): the distance between
    their capsules (a centreline segment from the aftmost to the foremost point, radius the largest
    half-breadth), which contain them [m]."""
    def seg(o, x):
        s, c = np.sin(x[:, 2]), np.cos(x[:, 2])
        lo, hi = o[:, 0].min(), o[:, 0].max()
        return x[:, 0] + lo * s, x[:, 1] + lo * c, (hi - lo) * s, (hi - lo) * c, np.abs(o[:, 1]).max()

    ax, ay, aex, aey, ra = seg(oa, xa)
    bx, by, bex, bey, rb = seg(ob, xb)
    d = np.minimum(np.minimum(_point_segment(ax, ay, bx, by, bex, bey),
                              _point_segment(ax + aex, ay + aey, bx, by, bex, bey)),
                   np.minimum(_point_segment(bx, by, ax, ay, aex, aey),
                              _point_segment(bx + bex, by + bey, ax, ay, aex, aey)))

    def orient(px, py, qx, qy, ex, ey):
        return np.sign(ex * (py - qy) - ey * (px - qx))

    cross = ((orient(bx, by, ax, ay, aex, aey) != orient(bx + bex, by + bey, ax, ay, aex, aey))
             & (orient(ax, ay, bx, by, bex, bey) != orient(ax + aex, ay + aey, bx, by, bex, bey)))
    return np.where(cross, 0.0, d) - ra - rb


@dataclass(frozen=True)
class Collisions:
    """Per pair of boats of a race (both racing): the closest hull-to-hull approach. Arrays (P,)."""

    pairs: np.ndarray          #: (P, 2) boat indices a < b
    names: tuple               #: boat names
    clearance: np.ndarray      #: min hull-to-hull clearance [m] (< 0: overlap, minus its depth)
    t_clearance: np.ndarray    #: time of it [s]
    distance: np.ndarray       #: min centre-to-centre distance [m]
    t_distance: np.ndarray     #: time of it [s]
    overlap_s: np.ndarray      #: time the hulls overlapped [s]
    overlap: np.ndarray        #: bool: the hulls overlapped (a collision)
    near_miss: np.ndarray      #: bool: no overlap, but closer than ``near_miss`` boat lengths
    encounter: np.ndarray      #: bool: centres closer than ``encounter`` boat lengths
    near_miss_lengths: float
    encounter_lengths: float
    shape: str

    @property
    def n_overlaps(self) -> int:
        return int(np.count_nonzero(self.overlap))

    @property
    def n_near_misses(self) -> int:
        return int(np.count_nonzero(self.near_miss))

    @property
    def n_encounters(self) -> int:
        return int(np.count_nonzero(self.encounter))

    @property
    def min_clearance(self) -> float:
        """The race's smallest hull-to-hull clearance [m] (inf without a pair)."""
        return float(np.min(self.clearance)) if self.clearance.size else math.inf

    def worst(self, k: int = 5) -> list[dict]:
        """The ``k`` closest pairs, closest first, as rows of :meth:`table`."""
        tab = self.table()
        return [{c: v[i] for c, v in tab.items()} for i in np.argsort(self.clearance, kind="stable")[:k]]

    def table(self) -> dict:
        """Long-form columns, one row per pair (``pandas.DataFrame(c.table())``)."""
        a, b = self.pairs[:, 0], self.pairs[:, 1]
        return {"boat_a": [self.names[i] for i in a], "boat_b": [self.names[i] for i in b],
                "clearance_m": self.clearance, "t_clearance_s": self.t_clearance, "distance_m": self.distance,
                "t_distance_s": self.t_distance, "overlap_s": self.overlap_s, "overlap": self.overlap,
                "near_miss": self.near_miss, "encounter": self.encounter}


def _racing_until(log) -> np.ndarray:
    """Per boat, the last time [s] it was racing: its finish, its race_end (capsize, ...), else the end."""
    n = log.states.shape[1]
    end = np.full(n, np.inf)
    for e in log.events:
        if e[3] in ("finish", "race_end") and 0 <= e[1] < n:
            end[e[1]] = min(end[e[1]], e[0])
    return end


def collisions(race, boats=None, *, shape: str = "hull", near_miss: float = 0.25, encounter: float = 3.0,
               chunk: int = 256) -> Collisions:
    """Hull-to-hull clearance of every pair of boats over a finished race; an overlap is a collision.

    Each hull is :func:`hull_outline` (LOA x BOA, ``shape``) at the boat's logged position and heading;
    the clearance of two hulls is :func:`polygon_clearance` (their distance apart, minus the
    penetration depth when they overlap). Only rows where both boats are still racing count (a
    finished or retired boat stays frozen in the log, where in reality it would sail off). Exact per
    pair without evaluating every row: each outline lies inside its capsule (its centreline from
    the aftmost to the foremost point, widened by the largest half-breadth), so the distance of the
    capsules bounds the clearance from below; rows are evaluated in increasing order of that bound
    until it passes the smallest clearance found (and 0, so that every overlapping row is counted).

    Parameters
    ----------
    race : RaceResult or RaceLog
    boats : sequence of BoatSpec, Yacht or (length, beam) [m], optional
        One per boat of the log; default the result's scenario boats.
    shape : {'hull', 'rectangle'}
        The outline (:func:`hull_outline`); 'rectangle' is the conservative LOA x BOA box.
    near_miss : float
        A pair that did not overlap but came within this many boat lengths (the larger LOA) is a
        near miss.
    encounter : float
        A pair whose centres came within this many boat lengths met: how many pairs the check covers.

    Returns
    -------
    Collisions
    """
    log = getattr(race, "log", race)
    if boats is None:
        sc = getattr(race, "scenario", None)
        if sc is None:
            raise ConfigError("boats", "a RaceLog needs its boats (BoatSpec, Yacht or (length, beam) per boat)")
        boats = sc.boats
    dims, names = [], []
    for k, b in enumerate(boats):
        h = getattr(getattr(b, "yacht", b), "hull", None)
        dims.append((h.length_overall, h.beam_overall) if h is not None else tuple(float(v) for v in b))
        names.append(getattr(b, "name", str(k)))
    st = np.asarray(log.states, float)
    n = st.shape[1]
    if len(dims) != n:
        raise ConfigError("boats", f"{len(dims)} boats given for a log of {n}")
    outl = [hull_outline(L, B, shape) for L, B in dims]
    t = np.asarray(log.t, float)
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    end = _racing_until(log)
    ia, ib = np.triu_indices(n, 1)
    n_p = ia.size
    clearance, t_clear = np.full(n_p, np.inf), np.full(n_p, np.nan)
    distance, t_dist = np.full(n_p, np.inf), np.full(n_p, np.nan)
    overlap_s = np.zeros(n_p)
    lb = np.array([max(dims[a][0], dims[b][0]) for a, b in zip(ia, ib)])
    ok = np.all(np.isfinite(st[:, :, :3]), axis=2)
    for k in range(n_p):
        a, b = ia[k], ib[k]
        rows = np.nonzero((t <= min(end[a], end[b]) + 1e-9) & ok[:, a] & ok[:, b])[0]
        if rows.size == 0:
            continue
        d = np.hypot(st[rows, a, 0] - st[rows, b, 0], st[rows, a, 1] - st[rows, b, 1])
        m = int(np.argmin(d))
        distance[k], t_dist[k] = d[m], t[rows[m]]

        # evaluate rows in increasing order of their capsule bound, until the bound passes the best
        # clearance found (or 0: every overlapping row counts towards overlap_s)
        lbd = _capsule_bound(outl[a], outl[b], st[rows, a], st[rows, b])
        order = np.argsort(lbd, kind="stable")
        best, t_best = np.inf, np.nan
        s0, size = 0, 16
        while s0 < order.size and lbd[order[s0]] <= max(best, 0.0):
            o_ = order[s0:s0 + size]
            o_ = o_[lbd[o_] <= max(best, 0.0)]
            s0, size = s0 + size, min(4 * size, chunk)
            r_ = rows[o_]
            c = polygon_clearance(_place(outl[a], st[r_, a, 0], st[r_, a, 1], st[r_, a, 2]),
                                  _place(outl[b], st[r_, b, 0], st[r_, b, 1], st[r_, b, 2]))
            j = int(np.argmin(c))
            if c[j] < best:
                best, t_best = float(c[j]), t[r_[j]]
            overlap_s[k] += dt * np.count_nonzero(c < 0.0)
        clearance[k], t_clear[k] = best, t_best
    return Collisions(pairs=np.column_stack([ia, ib]), names=tuple(names), clearance=clearance,
                      t_clearance=t_clear, distance=distance, t_distance=t_dist, overlap_s=overlap_s,
                      overlap=clearance < 0.0, near_miss=(clearance >= 0.0) & (clearance < near_miss * lb),
                      encounter=distance < encounter * lb, near_miss_lengths=float(near_miss),
                      encounter_lengths=float(encounter), shape=shape)
