r"""Compiled crew kernels: the automatic helmsman, tailers and navigator of N boats at once.

The Python crews (:mod:`racelab.crew.helmsman`, :mod:`racelab.crew.tailer`, :mod:`racelab.crew.navigator`)
are the reference; every function here is the same rule in the same order of operations, written on
plain floats and per-boat rows of a few arrays so that numba can compile it (poliastro's ``core/``
pattern). ``racelab.crew.fleet`` packs the parameters, owns the state and turns the compact event
records written here into the event tuples of :class:`racelab.sim.loop.RaceLog`.

Layout (one row per boat, column indices are the module constants):

* ``fp`` (N, NFP) float parameters, ``ip`` (N, NIP) int parameters (``FP_*``, ``IP_*``);
* ``fs`` (N, NFS) float state, ``is_`` (N, NIS) int state (``FS_*``, ``IS_*``): the helm's mode,
  setpoints, integrator, manoeuvre bookkeeping and last observation; the tailer's plan; the navigator's
  state machine, shift reference, recovery latch and episode bitmask;
* the event buffer ``(ev_n, ev_b, ev_c, ev_t, ev_v)``: count, boat, code (``EV_*``), time, values.

Without numba :func:`racelab._jit.njit` is the identity and the same code runs as (slow) Python.
"""

from __future__ import annotations

import math

import numpy as np

from racelab._jit import HAVE_NUMBA, njit
from racelab.crew.tailer import TWIST_MAX as _TWIST_MAX

if HAVE_NUMBA:  # pragma: no cover - depends on the environment
    from numba import prange
else:  # pragma: no cover
    prange = range

_PI = math.pi
_TWO_PI = 2.0 * math.pi
_NAN = math.nan
_INF = math.inf


def _kernel(**kw):
    return njit(error_model="numpy", **kw)


# ---- parameter columns (float) -----------------------------------------------------------------
_names_fp = """KP KI KD OW_KP OW_KI OW_KD HD_KP HD_KI HD_KD OFF_WIND_AWA AWA_REF MAX_RUDDER RUDDER_RATE
INTEGRAL_LIMIT INTEGRAL_BAND SWITCH_TOL TACK_END_AWA TACK_END_YAW TACK_TIMEOUT
HEADER_THRESHOLD BOUND RECOVERY_FRACTION MIN_TACK_INTERVAL RECOVERY_TIMEOUT LAYLINE_MARGIN
MARK_APPROACH DIRECT_DISTANCE FETCH_BEAR_AWAY MARK_CLEARANCE DIRECT_EXIT_TOL DIRECT_COMMIT
DIRECT_HEADING_TOL SETTLE_TIME SHIFT_FILTER BOAT_LENGTH
PLAN_HOLD FIX_REEF FIX_FLAT FIX_TWIST TABLE_TWIST
HP_PHI_REF HP_KP HP_KI HP_KD HP_FLAT_MIN HP_REEF_MIN HP_TRIM_RATE HP_TWIST
IA_SKILL IA_TACK_DIST IA_DUCK_CLEAR IA_CLEAR_AIR_DEFICIT IA_CLEAR_AIR_TIME IA_COVER_RANGE
OVERSTAND RETURN_DIST
DOWNWIND GYBE_HEADER DW_LAYLINE_MARGIN MIN_GYBE_INTERVAL""".split()
for _k, _n in enumerate(_names_fp):
    globals()["FP_" + _n] = _k
NFP = len(_names_fp)

# ---- parameter columns (int) -------------------------------------------------------------------
_names_ip = "TACK_STYLE PROFILE TAILER HP_PLAN MAX_LIFT TABLE N_LEGS LEG_OFF IA_ON DUAL_N DUAL_PLAN".split()
for _k, _n in enumerate(_names_ip):
    globals()["IP_" + _n] = _k
NIP = len(_names_ip)

# ---- state columns (float) ---------------------------------------------------------------------
_names_fs = """AWA_REF HEAD_REF INTEG UMIN DEMAND PROG PREV_AWA PREV_HEAD
L_T L_TWA L_TWS L_U L_V L_HEAD L_TWD L_AWA
M_T0 M_H0 M_HT M_TURN M_TWAT M_AOLD M_ANEW M_U0
T_CHANGE DEPOWER HP_INTEG HP_PREV
N_TWD_REF N_TWD_F N_HEADER N_T_TACK_END N_T_RECOV N_C_T0 N_C_S N_C_C N_F_S N_F_C N_T_PREV N_RETRY
N_TWA_CLOSE N_HEAD_SENT N_AWA_MAG
P_T P_BEARING P_LENGTH
D_AWA_MAG D_T0 SH_T0 BLOCK
N_T_GYBE D_TWA""".split()
for _k, _n in enumerate(_names_fs):
    globals()["FS_" + _n] = _k
NFS = len(_names_fs)

# ---- state columns (int) -----------------------------------------------------------------------
_names_is = """MODE HAS_PREV HAS_LAST M_KIND PLAN HP_PHASE HP_HAS_PREV
N_STATE N_SIDE N_RECOVERING N_TACKS N_COLLECT N_C_N N_HAS_FILT N_ACTIVE N_NOW N_FIRST N_EXPECTED
LEG PENDING D_PARTNER IA_ACTIVE IA_NOW
N_RETURN N_GYBE_SIDE N_GYBES N_RETURN_END N_ROUNDING_END""".split()
for _k, _n in enumerate(_names_is):
    globals()["IS_" + _n] = _k
NIS = len(_names_is)

# helm modes (helmsman.MODES order)
M_AWA, M_HEADING, M_TACK_PID, M_TACK_PRESC = 0, 1, 2, 3
# navigator states (navigator.STATES order) + the fleet's duck state
N_BEAT, N_TACKING, N_DIRECT, N_DUCK = 0, 1, 2, 3
N_RUN, N_GYBING = 4, 5   # navigator.STATES 'run', 'gybing' (the downwind strategy)
# tailers
T_VPP, T_FIXED, T_HEEL = 0, 1, 2
T_DUAL = 3             # tailer.DualTailer (paper section 6.2c)
# rules (navigator.RULE_*)
R_BOUND, R_HEADER, R_LAYLINE, R_RECOVERY, R_APPROACH, R_DIRECT = 1, 2, 3, 4, 5, 6
R_OVERSTOOD = 7       # navigator.RULE_OVERSTOOD (racelab's rule 7: overstood / passed-mark recovery)
_RULE7_MAX_TWA = 85.0 * (math.pi / 180.0)   # navigator.RULE7_MAX_TWA
_FINISH_RETURN_MARGIN = 0.1                 # navigator.FINISH_RETURN_MARGIN [boat lengths]
_LEEWAY_MIN_U = 0.5                         # navigator.LEEWAY_MIN_U [m/s]
R_DOWNWIND = 8        # navigator.RULE_DOWNWIND (the run entry)
# leg table columns
_names_leg = "X0 Y0 X1 Y1 BEARING LENGTH BOUND IS_LINE LX1 LY1 LX2 LY2 SIG FAVOURED INDEX LAST_ABEAM".split()
for _k, _n in enumerate(_names_leg):
    globals()["L_" + _n] = _k
NLEG = len(_names_leg)

# ---- event codes -------------------------------------------------------------------------------
EV_TACK_START = 1
EV_REJ_TACK_MODE = 2
EV_REJ_TACK_NOOBS = 3
EV_REJ_TACK_DOWNWIND = 4
EV_REJ_TACK_SIDE = 5
EV_SWITCH = 6
EV_TACK_END = 7
EV_MODE_AWA = 8
EV_MODE_HEADING = 9
EV_SET_AWA = 10
EV_SET_HEADING = 11
EV_REJ_SETAWA_TACKING = 12
EV_REJ_SETAWA_SIGN = 13
EV_REJ_SETHEAD_TACKING = 14
EV_SAIL_INIT = 20
EV_SAIL_CHANGE = 21
EV_TAILER_MODE = 22
EV_NEW_LEG = 30
EV_MARK = 29
EV_REFERENCE = 31
EV_RECOVERED = 32
EV_APPROACH = 33
EV_LAYLINE = 34
EV_BOUND = 35
EV_TACK_BOUND = 36
EV_TACK_LAYLINE = 37
EV_TACK_HEADER = 38
EV_SUPP = 40          # + 3 * (rule index: bound 0, layline 1, header 2) + gate (retry 0, interval 1, recovering 2)
EV_HOLD_FETCHING = 50
EV_HOLD_APPROACH = 51
EV_HOLD_BOUND = 52
EV_DIRECT = 60
EV_DIRECT_OFF = 61
EV_CROSS_TACK = 70
EV_DUCK = 71
EV_DUCK_END = 72
EV_XHOLD = 73
EV_CLEAR_AIR_TACK = 74
EV_COVER_TACK = 75
EV_IA_SUPP = 76
EV_AVOID = 77          # RRS 14: a right-of-way boat changes course to avoid contact
# rule 7 (navigator.RULE_OVERSTOOD)
EV_RETURN = 90
EV_RETURN_END = 91
EV_TACK_OVERSTOOD = 92
EV_TACK_ABAFT = 93
EV_SUPP_ABAFT = 94    # + gate (retry 0, interval 1)
EV_FINISH_RETURN = 96      # rule 7b at the finish: the line passed outside an end (navigator._finish_return_latch)
EV_FINISH_RETURN_END = 97
# the helm's gybe (Helmsman.gybe): the tack's machinery with kind 'gybe'
EV_GYBE_START = 100
EV_REJ_GYBE_MODE = 101
EV_REJ_GYBE_NOOBS = 102
EV_REJ_GYBE_UPWIND = 103
EV_GYBE_SWITCH = 104
EV_GYBE_END = 105
# the navigator's downwind strategy (navigator._run_step)
EV_RUN = 110
EV_GYBE_BOUND = 111
EV_GYBE_LAYLINE = 112
EV_GYBE_HEADER = 113
EV_GYBE_SUPP = 114    # + 2 * (rule index: bound 0, layline 1, header 2) + gate (retry 0, interval 1)
EV_GYBE_HOLD_BOUND = 120
EV_NAV_GYBE_END = 121
NV = 16               #: values per event record

# episode bits of the navigator's "once" status events (navigator._once keys)
B_APPROACH = 1 << 0
B_LAYLINE_P = 1 << 1
B_LAYLINE_M = 1 << 2
B_BOUND = 1 << 3
B_SUPP0 = 4           # bits 4..12: suppressed (rule, gate)
B_HOLD0 = 13          # bits 13..15: hold (fetching, approach, bound)
B_SUPP_ABAFT0 = 16    # bits 16..17: suppressed rule-7 tack towards a target abaft the beam (gate)
B_GSUPP0 = 18         # bits 18..23: suppressed gybe (rule, gate)
B_GHOLD = 1 << 24     # a downwind header held: gybing would head further out of bounds
# interaction episode bits (a separate mask)
BI_XHOLD = 1 << 0
BI_SUPP = 1 << 1
BI_SHADOW = 1 << 2
BI_BLOCK = 1 << 3

# interaction input codes (racelab.sim.interact)
IA_NONE, IA_GIVE_WAY, IA_STAND_ON, IA_SHADOWED, IA_COVER = 0, 1, 2, 3, 4
# interaction value columns
IV_TCPA, IV_DCPA, IV_DIST, IV_AIM, IV_DEFICIT, IV_HEADER, IV_LEAD, IV_RANGE, IV_BLOCK, IV_AVOID = range(10)
NIV = 10


# ==================================================================================================
# small helpers
# ==================================================================================================

@_kernel()
def wrap(a):
    """units.wrap_pi: (a + pi) % 2 pi - pi, -pi -> pi."""
    w = (a + _PI) % _TWO_PI - _PI
    if w == -_PI:
        return _PI
    return w


@_kernel()
def remainder_2pi(x):
    """math.remainder(x, 2 pi) (IEEE remainder) from fmod: exact, as the reference's observation."""
    r = np.fmod(x, _TWO_PI)
    if r > _PI:
        r -= _TWO_PI
    elif r < -_PI:
        r += _TWO_PI
    return r


@_kernel()
def np_interp(x, xp, fp, n):
    """numpy.interp of a scalar on the first n points (same formula and end handling)."""
    if x >= xp[n - 1]:
        return fp[n - 1]
    if x < xp[0]:
        return fp[0]
    j = 0
    lo, hi = 0, n - 1
    while hi - lo > 1:          # binary search: xp[lo] <= x < xp[hi]
        mid = (lo + hi) // 2
        if xp[mid] <= x:
            lo = mid
        else:
            hi = mid
    j = lo
    if xp[j] == x:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    r = slope * (x - xp[j]) + fp[j]
    if r != r:
        r = slope * (x - xp[j + 1]) + fp[j + 1]
        if r != r and fp[j] == fp[j + 1]:
            r = fp[j]
    return r


@_kernel()
def _interp_index(g, x):
    """tailer._interp_index: lower index and weight on an ascending grid (clipped)."""
    n = g.size
    if n == 1:
        return 0, 0.0
    x = min(max(x, g[0]), g[n - 1])
    # bisect_right(g, x) - 1
    lo, hi = 0, n
    while lo < hi:
        mid = (lo + hi) // 2
        if x < g[mid]:
            hi = mid
        else:
            lo = mid + 1
    i = min(max(lo - 1, 0), n - 2)
    return i, (x - g[i]) / (g[i + 1] - g[i])


@_kernel()
def _nearest(g, x):
    best = 0
    bd = abs(g[0] - x)
    for k in range(1, g.size):
        d = abs(g[k] - x)
        if d < bd:
            bd = d
            best = k
    return best


@_kernel()
def _bilinear(v, gx, gy, x, y):
    i, wx = _interp_index(gx, x)
    j, wy = _interp_index(gy, y)
    i1 = min(i + 1, gx.size - 1)
    j1 = min(j + 1, gy.size - 1)
    return ((1 - wx) * ((1 - wy) * v[i, j] + wy * v[i, j1])
            + wx * ((1 - wy) * v[i1, j] + wy * v[i1, j1]))


@_kernel()
def emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, code, t, vals):
    """Append one event record to boat i's slots (counted, not written, when its slots are full).

    Per-boat slots (``ev_n[i]`` records in ``ev_c[i]``, ``ev_t[i]``, ``ev_v[i]``) keep each boat's
    events in order and let boats be stepped in parallel; ``ev_b`` is unused (kept for the call shape)."""
    k = ev_n[i]
    ev_n[i] = k + 1
    if k >= ev_c.shape[1]:
        return
    ev_c[i, k] = code
    ev_t[i, k] = t
    for m in range(NV):
        ev_v[i, k, m] = _NAN
    for m in range(len(vals)):
        ev_v[i, k, m] = vals[m]


# ==================================================================================================
# helmsman (crew/helmsman.py)
# ==================================================================================================

@_kernel()
def target_twa(awa_ref, tws, u, v):
    """helmsman.target_twa."""
    if not (tws > 0.0):
        return _NAN
    a = abs(awa_ref)
    vs = math.copysign(1.0, awa_ref) * v
    x = (u * math.sin(a) - vs * math.cos(a)) / tws
    if abs(x) > 1.0:
        return _NAN
    return math.copysign(a + math.asin(x), awa_ref)


@_kernel()
def helm_tacking(is_, i):
    m = is_[i, IS_MODE]
    return m == M_TACK_PID or m == M_TACK_PRESC


@_kernel()
def _manoeuvre_allowed(is_, i, t, E, ev_mode, ev_noobs):
    """Helmsman._manoeuvre's first checks (AWA mode, an observation): False after emitting the rejection."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    if is_[i, IS_MODE] != M_AWA:
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, ev_mode, t, (float(is_[i, IS_MODE]),))
        return False
    if is_[i, IS_HAS_LAST] == 0:
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, ev_noobs, t, (0.0,))
        return False
    return True


@_kernel()
def helm_tack(fp, ip, fs, is_, i, t, E):
    """Helmsman.tack(t) on the last observation; returns True when accepted."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    if not _manoeuvre_allowed(is_, i, t, E, EV_REJ_TACK_MODE, EV_REJ_TACK_NOOBS):
        return False
    twa = fs[i, FS_L_TWA]
    if not (abs(twa) < _PI / 2):
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_REJ_TACK_DOWNWIND, t, (twa,))
        return False
    if twa * fs[i, FS_AWA_REF] < 0.0:
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_REJ_TACK_SIDE, t, (twa,))
        return False
    helm_manoeuvre_start(fp, ip, fs, is_, i, t, E, 0)
    return True


@_kernel()
def helm_gybe(fp, ip, fs, is_, i, t, E):
    """Helmsman.gybe(t) on the last observation (|TWA| >= 90 deg); returns True when accepted."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    if not _manoeuvre_allowed(is_, i, t, E, EV_REJ_GYBE_MODE, EV_REJ_GYBE_NOOBS):
        return False
    twa = fs[i, FS_L_TWA]
    if abs(twa) < _PI / 2:
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_REJ_GYBE_UPWIND, t, (twa,))
        return False
    helm_manoeuvre_start(fp, ip, fs, is_, i, t, E, 1)
    return True


@_kernel()
def helm_manoeuvre_start(fp, ip, fs, is_, i, t, E, kind):
    """Helmsman._manoeuvre after its checks: ``kind`` 0 tack, 1 gybe (``IS_M_KIND``)."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    twa = fs[i, FS_L_TWA]
    old = fs[i, FS_AWA_REF]
    new = -old
    twa_t = target_twa(new, fs[i, FS_L_TWS], fs[i, FS_L_U], -fs[i, FS_L_V])
    if twa_t != twa_t:
        twa_t = -twa
    psi_t = wrap(fs[i, FS_L_TWD] - twa_t)
    head = fs[i, FS_L_HEAD]
    turn = wrap(psi_t - head)
    fs[i, FS_M_T0] = t
    fs[i, FS_M_H0] = head
    fs[i, FS_M_HT] = psi_t
    fs[i, FS_M_TURN] = turn
    fs[i, FS_M_TWAT] = twa_t
    fs[i, FS_M_AOLD] = old
    fs[i, FS_M_ANEW] = new
    fs[i, FS_M_U0] = fs[i, FS_L_U]
    is_[i, IS_M_KIND] = kind
    fs[i, FS_UMIN] = fs[i, FS_L_U]
    fs[i, FS_AWA_REF] = new
    fs[i, FS_INTEG] = -fs[i, FS_INTEG]
    presc = ip[i, IP_TACK_STYLE] == 1
    is_[i, IS_MODE] = M_TACK_PRESC if presc else M_TACK_PID
    fs[i, FS_PROG] = 0.0 if presc else _NAN
    emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_GYBE_START if kind == 1 else EV_TACK_START, t,
         (old, new, head, psi_t, turn, twa, twa_t, fs[i, FS_L_TWD], fs[i, FS_L_U], 1.0 if presc else 0.0,
          float(ip[i, IP_PROFILE])))


@_kernel()
def helm_set_awa_ref(fs, is_, i, awa_ref, t, E):
    """Helmsman.set_awa_ref; returns True when accepted."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    if helm_tacking(is_, i):
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_REJ_SETAWA_TACKING, t, (awa_ref,))
        return False
    if is_[i, IS_MODE] == M_HEADING or fs[i, FS_AWA_REF] != fs[i, FS_AWA_REF]:
        has_side = is_[i, IS_HAS_LAST] == 1
        side = fs[i, FS_L_AWA]
    else:
        has_side = True
        side = fs[i, FS_AWA_REF]
    if has_side and side != 0.0 and math.copysign(1.0, awa_ref) != math.copysign(1.0, side):
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_REJ_SETAWA_SIGN, t, (awa_ref,))
        return False
    if is_[i, IS_MODE] == M_HEADING:
        is_[i, IS_MODE] = M_AWA
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_MODE_AWA, t, (awa_ref,))
    old = fs[i, FS_AWA_REF]
    fs[i, FS_AWA_REF] = awa_ref
    emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_SET_AWA, t, (awa_ref, old))
    return True


@_kernel()
def helm_set_heading(fs, is_, i, psi_ref, t, E):
    """Helmsman.set_heading; returns True when accepted."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    if helm_tacking(is_, i):
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_REJ_SETHEAD_TACKING, t, (psi_ref,))
        return False
    if is_[i, IS_MODE] == M_AWA:
        is_[i, IS_MODE] = M_HEADING
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_MODE_HEADING, t, (wrap(psi_ref),))
    old = fs[i, FS_HEAD_REF]
    fs[i, FS_HEAD_REF] = wrap(psi_ref)
    emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_SET_HEADING, t, (fs[i, FS_HEAD_REF], old))
    return True


@_kernel()
def _store_last(fs, is_, i, t, heading, u, v, tws, twd, twa, awa):
    """The helm's last observation (Helmsman._last), which its requests act on."""
    is_[i, IS_HAS_LAST] = 1
    fs[i, FS_L_T] = t
    fs[i, FS_L_TWA] = twa
    fs[i, FS_L_TWS] = tws
    fs[i, FS_L_U] = u
    fs[i, FS_L_V] = v
    fs[i, FS_L_HEAD] = heading
    fs[i, FS_L_TWD] = twd
    fs[i, FS_L_AWA] = awa


@_kernel()
def helm_observe(fs, is_, i, t, heading, u, v, tws, twd, twa, awa):
    """Helmsman.observe: without an observation yet, take this one as the last (the first control
    step's requests then act on it); afterwards nothing. (``FS_AWA_REF`` is always set here.)"""
    if is_[i, IS_HAS_LAST] == 1:
        return
    _store_last(fs, is_, i, t, heading, u, v, tws, twd, twa, awa)


@_kernel()
def helm_step(fp, ip, fs, is_, prof_s, prof_f, prof_n, i, t, heading, u, v, yaw_rate, tws, twd, twa, awa,
              rudder_obs, dt, E):
    """Helmsman.step -> the new rudder actuator position [rad]."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    max_r = fp[i, FP_MAX_RUDDER]
    if fs[i, FS_HEAD_REF] != fs[i, FS_HEAD_REF] and is_[i, IS_MODE] == M_HEADING:
        fs[i, FS_HEAD_REF] = wrap(heading)
    mode = is_[i, IS_MODE]
    if mode == M_TACK_PID or mode == M_TACK_PRESC:
        fs[i, FS_UMIN] = min(fs[i, FS_UMIN], u)
    # ---- transitions
    if mode == M_TACK_PRESC:
        to_go = wrap(fs[i, FS_M_HT] - heading)
        turn = fs[i, FS_M_TURN]
        fs[i, FS_PROG] = wrap(heading - fs[i, FS_M_H0]) / turn if turn != 0.0 else 1.0
        timeout = t - fs[i, FS_M_T0] > fp[i, FP_TACK_TIMEOUT]
        if abs(to_go) <= fp[i, FP_SWITCH_TOL] or fs[i, FS_PROG] >= 1.0 or timeout:
            is_[i, IS_MODE] = M_TACK_PID
            emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_GYBE_SWITCH if is_[i, IS_M_KIND] == 1 else EV_SWITCH, t,
                 (heading, fs[i, FS_M_HT], to_go, fs[i, FS_PROG], rudder_obs, awa, u, t - fs[i, FS_M_T0],
                  1.0 if timeout else 0.0, fp[i, FP_SWITCH_TOL]))
    elif mode == M_TACK_PID:
        err = wrap(awa - fs[i, FS_AWA_REF])
        timeout = t - fs[i, FS_M_T0] > fp[i, FP_TACK_TIMEOUT]
        if (abs(err) < fp[i, FP_TACK_END_AWA] and abs(yaw_rate) < fp[i, FP_TACK_END_YAW]) or timeout:
            is_[i, IS_MODE] = M_AWA
            emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_GYBE_END if is_[i, IS_M_KIND] == 1 else EV_TACK_END, t,
                 (t - fs[i, FS_M_T0], heading, wrap(heading - fs[i, FS_M_H0]), awa, fs[i, FS_AWA_REF], yaw_rate,
                  fs[i, FS_M_U0], u, fs[i, FS_UMIN], 1.0 if timeout else 0.0))
            fs[i, FS_PROG] = _NAN
    # ---- demand
    mode = is_[i, IS_MODE]
    has_prev = is_[i, IS_HAS_PREV] == 1
    if mode == M_TACK_PRESC:
        s = min(max(fs[i, FS_PROG], 0.0), 1.0)
        k = ip[i, IP_PROFILE]
        demand = math.copysign(np_interp(s, prof_s[k], prof_f[k], prof_n[k]) * max_r, fs[i, FS_M_TURN])
    else:
        if mode == M_HEADING:
            sign = -1.0
            err = wrap(heading - fs[i, FS_HEAD_REF])
            rate = 0.0 if not has_prev else wrap(heading - fs[i, FS_PREV_HEAD]) / dt
            kp, ki, kd = fp[i, FP_HD_KP], fp[i, FP_HD_KI], fp[i, FP_HD_KD]
        else:
            sign = 1.0
            err = wrap(awa - fs[i, FS_AWA_REF])
            rate = 0.0 if not has_prev else wrap(awa - fs[i, FS_PREV_AWA]) / dt
            if abs(fs[i, FS_AWA_REF]) >= fp[i, FP_OFF_WIND_AWA]:
                kp, ki, kd = fp[i, FP_OW_KP], fp[i, FP_OW_KI], fp[i, FP_OW_KD]
            else:
                kp, ki, kd = fp[i, FP_KP], fp[i, FP_KI], fp[i, FP_KD]
        pd = sign * (kp * err + kd * rate)
        lim = fp[i, FP_INTEGRAL_LIMIT]
        i_new = min(max(fs[i, FS_INTEG] + sign * ki * err * dt, -lim), lim)
        demand = pd + i_new
        push = sign * err
        hold = (mode == M_TACK_PID or abs(err) >= fp[i, FP_INTEGRAL_BAND]
                or (abs(demand) >= max_r and push * demand > 0.0))
        if hold:
            demand = pd + fs[i, FS_INTEG]
        else:
            fs[i, FS_INTEG] = i_new
    fs[i, FS_DEMAND] = demand
    # ---- actuator
    target = min(max(demand, -max_r), max_r)
    step = fp[i, FP_RUDDER_RATE] * dt
    rud = rudder_obs + min(max(target - rudder_obs, -step), step)
    rud = min(max(rud, -max_r), max_r)
    fs[i, FS_PREV_AWA] = awa
    fs[i, FS_PREV_HEAD] = heading
    is_[i, IS_HAS_PREV] = 1
    _store_last(fs, is_, i, t, heading, u, v, tws, twd, twa, awa)
    return rud


# ==================================================================================================
# tailers (crew/tailer.py; FixedTailer of sim/race.py)
# ==================================================================================================

# ---- dual tailer (tailer.DualTailer): per-sail response surfaces combined by area ----------------
#: Most sails a compiled dual tailer trims: numpy sums up to 7 terms in order (``np.sum`` of the
#: Python tailer's :func:`~racelab.crew.tailer.combine_trims`), from 8 on pairwise in blocks of 8.
DUAL_MAX_SAILS = 7


@_kernel()
def _interp_index_n(g, n, x):
    """tailer._interp_index on the first n points of a padded grid row."""
    if n == 1:
        return 0, 0.0
    x = min(max(x, g[0]), g[n - 1])
    lo, hi = 0, n
    while lo < hi:              # bisect_right(g[:n], x)
        mid = (lo + hi) // 2
        if x < g[mid]:
            hi = mid
        else:
            lo = mid + 1
    i = min(max(lo - 1, 0), n - 2)
    return i, (x - g[i]) / (g[i + 1] - g[i])


@_kernel()
def _surface_at(s_n, s_gx, s_gy, s_v, k, x, y):
    """TrimSurface.__call__ of packed surface k (tailer._bilinear, the same operations)."""
    nx = s_n[k, 0]
    ny = s_n[k, 1]
    i, wx = _interp_index_n(s_gx[k], nx, x)
    j, wy = _interp_index_n(s_gy[k], ny, y)
    i1 = min(i + 1, nx - 1)
    j1 = min(j + 1, ny - 1)
    v = s_v[k]
    return ((1 - wx) * ((1 - wy) * v[i, j] + wy * v[i, j1])
            + wx * ((1 - wy) * v[i1, j] + wy * v[i1, j1]))


@_kernel()
def dual_trim(ip, i, awa, aws, dual):
    """DualTailer.trim of boat i -> (reef, flat, twist) in racelab's convention.

    ``dual`` = (sid (N, S, 3) surface index of each sail's reef, flat, twist_paper; area (N, S) [m2];
    s_n (M, 2) grid sizes; s_gx (M, nx) |AWA| grids [rad]; s_gy (M, ny) AWS grids [m/s]; s_v (M, nx, ny)
    values), padded; boat i has ``ip[i, IP_DUAL_N]`` sails. paper_twist_to_racelab and combine_trims in
    numpy's order of operations (sums from 0.0, term by term)."""
    sid, area, s_n, s_gx, s_gy, s_v = dual
    n = ip[i, IP_DUAL_N]
    a = abs(awa)
    total = 0.0
    for k in range(n):
        total += area[i, k]
    r2_sum = 0.0
    rf_sum = 0.0
    t_sum = 0.0
    for k in range(n):
        w = area[i, k] / total
        r = _surface_at(s_n, s_gx, s_gy, s_v, sid[i, k, 0], a, aws)
        f = _surface_at(s_n, s_gx, s_gy, s_v, sid[i, k, 1], a, aws)
        tp = _surface_at(s_n, s_gx, s_gy, s_v, sid[i, k, 2], a, aws)
        tw = min(max(1.0 - tp, 0.0), _TWIST_MAX)      # paper_twist_to_racelab
        r2 = r * r
        r2_sum += w * r2
        rf_sum += w * r2 * f
        t_sum += w * tw
    return math.sqrt(r2_sum), rf_sum / r2_sum, t_sum


@_kernel()
def tailer_step(fp, ip, fs, is_, tab_tws, tab_twa, tab_reef, tab_flat, tab_plan, i, t, heel, tws, twa, dt, E,
                aws, awa, dual):
    """-> (reef, flat, twist, plan)."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    kind = ip[i, IP_TAILER]
    if kind == T_DUAL:
        r, f, tw = dual_trim(ip, i, awa, aws, dual)
        return r, f, tw, ip[i, IP_DUAL_PLAN]
    if kind == T_HEEL:
        h = abs(heel)
        err = h - fp[i, FP_HP_PHI_REF]
        rate = 0.0 if is_[i, IS_HP_HAS_PREV] == 0 else (h - fs[i, FS_HP_PREV]) / dt
        fmin, rmin = fp[i, FP_HP_FLAT_MIN], fp[i, FP_HP_REEF_MIN]
        dmax = (1.0 - fmin) + (1.0 - rmin)
        fs[i, FS_HP_INTEG] = min(max(fs[i, FS_HP_INTEG] + fp[i, FP_HP_KI] * err * dt, 0.0), dmax)
        demand = min(max(fp[i, FP_HP_KP] * err + fs[i, FS_HP_INTEG] + fp[i, FP_HP_KD] * rate, 0.0), dmax)
        step = fp[i, FP_HP_TRIM_RATE] * dt
        fs[i, FS_DEPOWER] += min(max(demand - fs[i, FS_DEPOWER], -step), step)
        fs[i, FS_HP_PREV] = h
        is_[i, IS_HP_HAS_PREV] = 1
        d = max(fs[i, FS_DEPOWER], 0.0)
        span_f = 1.0 - fmin
        flat = 1.0 - min(d, span_f)
        reef = max(1.0 - max(d - span_f, 0.0), rmin)
        dep = fs[i, FS_DEPOWER]
        if dep <= 1e-9:
            phase = 0
        elif dep < 1.0 - fmin - 1e-9:
            phase = 1
        else:
            phase = 2
        if phase != is_[i, IS_HP_PHASE]:
            emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_TAILER_MODE, t,
                 (h, fp[i, FP_HP_PHI_REF], dep, reef, flat, float(is_[i, IS_HP_PHASE]), float(phase)))
            is_[i, IS_HP_PHASE] = phase
        return reef, flat, fp[i, FP_HP_TWIST], ip[i, IP_HP_PLAN]
    k = ip[i, IP_TABLE]
    a = abs(twa)
    reef = _bilinear(tab_reef[k], tab_tws[k], tab_twa[k], tws, a)
    flat = _bilinear(tab_flat[k], tab_tws[k], tab_twa[k], tws, a)
    plan = tab_plan[k, _nearest(tab_tws[k], tws), _nearest(tab_twa[k], a)]
    if is_[i, IS_PLAN] < 0:
        is_[i, IS_PLAN] = plan
        fs[i, FS_T_CHANGE] = t
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_SAIL_INIT, t, (float(plan), -1.0, tws, twa))
    elif plan != is_[i, IS_PLAN] and t - fs[i, FS_T_CHANGE] >= fp[i, FP_PLAN_HOLD]:
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_SAIL_CHANGE, t,
             (float(plan), float(is_[i, IS_PLAN]), tws, twa, reef, flat))
        is_[i, IS_PLAN] = plan
        fs[i, FS_T_CHANGE] = t
    if kind == T_FIXED:
        return fp[i, FP_FIX_REEF], fp[i, FP_FIX_FLAT], fp[i, FP_FIX_TWIST], is_[i, IS_PLAN]
    return reef, flat, fp[i, FP_TABLE_TWIST], is_[i, IS_PLAN]


# ==================================================================================================
# navigator (crew/navigator.py)
# ==================================================================================================

@_kernel()
def nav_once(is_, bit, ev_args, i, code, t, vals):
    """navigator._once: emit when the episode ``bit`` was not active at the previous step."""
    ev_n, ev_b, ev_c, ev_t, ev_v = ev_args
    is_[i, IS_N_NOW] |= bit
    if (is_[i, IS_N_ACTIVE] & bit) == 0:
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, code, t, vals)


@_kernel()
def ia_once(is_, bit, ev_args, i, code, t, vals):
    ev_n, ev_b, ev_c, ev_t, ev_v = ev_args
    is_[i, IS_IA_NOW] |= bit
    if (is_[i, IS_IA_ACTIVE] & bit) == 0:
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, code, t, vals)


@_kernel()
def nav_start_reference(fs, is_, i, t, side):
    is_[i, IS_N_SIDE] = side
    fs[i, FS_N_TWD_REF] = _NAN
    is_[i, IS_N_COLLECT] = 1
    fs[i, FS_N_C_T0] = t
    fs[i, FS_N_C_S] = 0.0
    fs[i, FS_N_C_C] = 0.0
    is_[i, IS_N_C_N] = 0


@_kernel()
def direct_heading(aim, u, v):
    """navigator.direct_heading: the heading [rad] whose course through the water is ``aim`` (leeway allowed for)."""
    if u < _LEEWAY_MIN_U:
        return aim
    return wrap(aim - math.atan2(v, u))


@_kernel()
def nav_new_leg(fs, is_, i):
    """navigator._new_leg state reset (the event is emitted at the next crew step)."""
    fs[i, FS_N_TWD_REF] = _NAN
    is_[i, IS_N_COLLECT] = 0
    is_[i, IS_N_SIDE] = 0
    fs[i, FS_N_HEADER] = _NAN
    fs[i, FS_N_RETRY] = -_INF
    is_[i, IS_N_ACTIVE] = 0
    is_[i, IS_N_NOW] = 0
    fs[i, FS_N_TWA_CLOSE] = _NAN
    fs[i, FS_N_HEAD_SENT] = _NAN
    is_[i, IS_N_RETURN] = 0
    is_[i, IS_N_RETURN_END] = 0
    is_[i, IS_N_ROUNDING_END] = 0


@_kernel()
def nav_finish_return_point(fp, lg, i, end):
    """navigator._finish_return_point: return_distance out beyond the finish line's end ``end`` (1, 2)
    and as far behind the line (the course side)."""
    c = fp[i, FP_RETURN_DIST]
    ex, ey = lg[L_LX2] - lg[L_LX1], lg[L_LY2] - lg[L_LY1]
    n = math.hypot(ex, ey)
    ex, ey = ex / n, ey / n
    nx, ny = -ey, ex
    if end == 2:
        qx, qy, o = lg[L_LX2], lg[L_LY2], 1.0
    else:
        qx, qy, o = lg[L_LX1], lg[L_LY1], -1.0
    return qx + c * (o * ex - nx), qy + c * (o * ey - ny)


@_kernel()
def nav_return_point(fp, is_, lg, i):
    """navigator._return_point: return_distance behind the mark's gate line and to its rounding side (a
    finish line: :func:`nav_finish_return_point` of the end the boat returns round)."""
    if lg[L_IS_LINE] != 0.0:
        return nav_finish_return_point(fp, lg, i, is_[i, IS_N_RETURN_END])
    c = fp[i, FP_RETURN_DIST]
    b = lg[L_BEARING]
    cb, sb = math.cos(b), math.sin(b)
    sig = lg[L_SIG]
    return lg[L_X1] + c * (sig * cb - sb), lg[L_Y1] - c * (sig * sb + cb)


@_kernel()
def nav_finish_return_latch(fp, is_, lg, i, t, x, y, E):
    """navigator._finish_return_latch: set when the boat is on the far side of its finish line beyond an
    end, clear once it is half return_distance back behind the line (the course side)."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    c = fp[i, FP_RETURN_DIST]
    ex, ey = lg[L_LX2] - lg[L_LX1], lg[L_LY2] - lg[L_LY1]
    L = math.hypot(ex, ey)
    dx, dy = x - lg[L_LX1], y - lg[L_LY1]
    s = (-ey * dx + ex * dy) / L
    u = (ex * dx + ey * dy) / L
    if is_[i, IS_N_RETURN] == 0:
        if s < _FINISH_RETURN_MARGIN * fp[i, FP_BOAT_LENGTH] or (u >= 0.0 and u <= L):
            return
        end = 2 if u > L else 1
        out = u - L if end == 2 else -u
        is_[i, IS_N_RETURN] = 1
        is_[i, IS_N_RETURN_END] = end
        rx, ry = nav_finish_return_point(fp, lg, i, end)
        if end == 2:
            qx, qy = lg[L_LX2], lg[L_LY2]
        else:
            qx, qy = lg[L_LX1], lg[L_LY1]
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_FINISH_RETURN, t,
             (math.hypot(qx - x, qy - y), s, out, float(end), rx, ry, c, float(R_OVERSTOOD), qx, qy))
    elif s <= -0.5 * c:
        end = is_[i, IS_N_RETURN_END]
        is_[i, IS_N_RETURN] = 0
        is_[i, IS_N_RETURN_END] = 0
        # in direct mode: keep heading for the line until on the tack that leads there (navigator)
        is_[i, IS_N_ROUNDING_END] = 1 if is_[i, IS_N_STATE] == N_DIRECT else 0
        if end == 2:
            qx, qy = lg[L_LX2], lg[L_LY2]
        else:
            qx, qy = lg[L_LX1], lg[L_LY1]
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_FINISH_RETURN_END, t,
             (math.hypot(qx - x, qy - y), s, float(end), float(R_OVERSTOOD)))


@_kernel()
def nav_return_latch(fp, is_, lg, i, t, x, y, E):
    """navigator._return_latch: set when the boat is on or beyond its mark's gate line, clear once it is
    half return_distance back behind it."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    c = fp[i, FP_RETURN_DIST]
    if c != c:
        return
    if lg[L_IS_LINE] != 0.0:
        nav_finish_return_latch(fp, is_, lg, i, t, x, y, E)
        return
    b = lg[L_BEARING]
    cb, sb = math.cos(b), math.sin(b)
    dx, dy = x - lg[L_X1], y - lg[L_Y1]
    f = dx * sb + dy * cb
    if is_[i, IS_N_RETURN] == 0:
        if f < 0.0:
            return
        sig = lg[L_SIG]
        g = dx * (sig * cb) + dy * (-sig * sb)
        is_[i, IS_N_RETURN] = 1
        rx, ry = nav_return_point(fp, is_, lg, i)
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_RETURN, t,
             (math.hypot(lg[L_X1] - x, lg[L_Y1] - y), f, g, rx, ry, c, float(R_OVERSTOOD), sig))
    elif f <= -0.5 * c:
        is_[i, IS_N_RETURN] = 0
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_RETURN_END, t,
             (math.hypot(lg[L_X1] - x, lg[L_Y1] - y), f, float(R_OVERSTOOD)))


@_kernel()
def _awa_magnitude(fs, i):
    """navigator._helm_awa_magnitude for the automatic helm (its setpoint)."""
    m = fs[i, FS_AWA_REF]
    if m == m and m != 0.0 and abs(m) < _INF:
        return abs(m)
    return 22.0 * _PI / 180.0


@_kernel()
def nav_tack(fp, ip, fs, is_, i, t, code, s, twd, vmg, vmg_t, dist, vals, E):
    """navigator._tack: the 'tack' event, then the helm's request; True when accepted."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    if fs[i, FS_BLOCK] > 0.0:
        # fleet: tacking now would put the boat into a crossing or onto a boat close by (racelab.sim.interact)
        ia_once(is_, BI_BLOCK, E, i, EV_IA_SUPP, t, (fs[i, FS_BLOCK] - 1.0, 4.0, float(code), _NAN, 4.0))
        return False
    # the navigator's event first: the rule-independent values, then the rule's five (NaN-padded)
    emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, code, t, (float(s), twd, vmg, vmg_t, dist, vals[0], vals[1], vals[2],
                                                    vals[3], vals[4]))
    ok = helm_tack(fp, ip, fs, is_, i, t, E)
    if not ok:
        fs[i, FS_N_RETRY] = t + max(fp[i, FP_MIN_TACK_INTERVAL], 1.0)
        return False
    is_[i, IS_N_STATE] = N_TACKING
    is_[i, IS_N_TACKS] += 1
    is_[i, IS_N_EXPECTED] = -s
    is_[i, IS_N_RECOVERING] = 0
    fs[i, FS_N_TWD_REF] = _NAN
    is_[i, IS_N_COLLECT] = 0
    fs[i, FS_N_HEADER] = _NAN
    return True


@_kernel()
def _gate(fp, fs, is_, i, t, vmg, vmg_t, speed):
    """navigator._gate -> (reason code: -1 none, 0 retry, 1 interval, 2 recovering, since, frac)."""
    since = t - fs[i, FS_N_T_TACK_END]
    if t < fs[i, FS_N_RETRY]:
        return 0, since, _NAN
    if since < fp[i, FP_MIN_TACK_INTERVAL]:
        return 1, since, _NAN
    if speed and is_[i, IS_N_RECOVERING] == 1:
        frac = vmg / vmg_t if vmg_t > 0.0 else _NAN
        return 2, since, frac
    return -1, since, _NAN


@_kernel()
def _suppressed(fp, is_, i, t, rule_k, gate, since, frac, vmg, vmg_t, rv, E):
    """The 'suppressed' status event of rule ``rule_k`` (0 bound, 1 layline, 2 header) for ``gate``."""
    code = EV_SUPP + 3 * rule_k + gate
    bit = 1 << (B_SUPP0 + 3 * rule_k + gate)
    rule = float(R_BOUND if rule_k == 0 else (R_LAYLINE if rule_k == 1 else R_HEADER))
    if gate == 0:
        g = (_NAN, _NAN, _NAN, _NAN, _NAN)
    elif gate == 1:
        g = (since, fp[i, FP_MIN_TACK_INTERVAL], _NAN, _NAN, _NAN)
    else:
        g = (vmg, vmg_t, frac, fp[i, FP_RECOVERY_FRACTION], since)
    nav_once(is_, bit, E, i, code, t, (rule, rv[0], rv[1], rv[2], rv[3], g[0], g[1], g[2], g[3], g[4]))


# ---- the downwind strategy (navigator._deep, _to_run, _gybe, _run_step) ----------------------------

@_kernel()
def nav_deep(fp, i, run_a, upwind, returning, twa_needed, dist, margin):
    """navigator._deep: the run strategy applies (an out-of-range run angle counts as none here; the
    reference raises)."""
    if fp[i, FP_DOWNWIND] == 0.0 or run_a != run_a or not (run_a > _PI / 2 and run_a <= _PI):
        return False
    return (not upwind) and (not returning) and abs(twa_needed) > run_a + margin and dist > fp[i, FP_DIRECT_DISTANCE]


@_kernel()
def nav_to_run(fp, fs, is_, i, t, twd, twa_needed, run_a, dist, bl, E):
    """navigator._to_run: heading mode at the run angle on the gybe of the target's side."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    side = 1 if math.copysign(1.0, twa_needed) > 0.0 else -1
    h = wrap(twd - side * run_a)
    fs[i, FS_N_AWA_MAG] = _awa_magnitude(fs, i)
    emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_RUN, t, (dist, twa_needed, run_a, h, float(side), float(R_DOWNWIND), bl))
    if not helm_set_heading(fs, is_, i, h, t, E):
        fs[i, FS_N_RETRY] = t + max(fp[i, FP_MIN_TACK_INTERVAL], 1.0)
        return False
    is_[i, IS_N_STATE] = N_RUN
    is_[i, IS_N_GYBE_SIDE] = side
    fs[i, FS_N_HEAD_SENT] = h
    fs[i, FS_N_TWA_CLOSE] = _NAN
    return True


@_kernel()
def nav_gybe(fp, fs, is_, i, t, code, rk, twd, dist, run_a, vals, E):
    """navigator._gybe: rule ``rk`` (0 bound, 1 layline, 2 header) gybes in heading mode, or reports the
    gybe suppressed (retry 0, interval 1); True when accepted."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    s = is_[i, IS_N_GYBE_SIDE]
    since = t - fs[i, FS_N_T_GYBE]
    gate = -1
    if t < fs[i, FS_N_RETRY]:
        gate = 0
    elif since < fp[i, FP_MIN_GYBE_INTERVAL]:
        gate = 1
    rule = float(R_BOUND if rk == 0 else (R_LAYLINE if rk == 1 else R_HEADER))
    if gate >= 0:
        nav_once(is_, 1 << (B_GSUPP0 + 2 * rk + gate), E, i, EV_GYBE_SUPP + 2 * rk + gate, t,
                 (rule, float(s), vals[0], vals[1], vals[2], vals[3], since, fp[i, FP_MIN_GYBE_INTERVAL]))
        return False
    h = wrap(twd + s * run_a)
    emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, code, t, (float(s), twd, dist, run_a, h, vals[0], vals[1], vals[2], vals[3]))
    if not helm_set_heading(fs, is_, i, h, t, E):
        fs[i, FS_N_RETRY] = t + max(fp[i, FP_MIN_TACK_INTERVAL], 1.0)
        return False
    is_[i, IS_N_STATE] = N_GYBING
    is_[i, IS_N_GYBES] += 1
    is_[i, IS_N_GYBE_SIDE] = -s
    fs[i, FS_N_T_GYBE] = t
    fs[i, FS_N_HEAD_SENT] = h
    fs[i, FS_N_TWD_REF] = _NAN
    is_[i, IS_N_COLLECT] = 0
    fs[i, FS_N_HEADER] = _NAN
    return True


@_kernel()
def nav_run(fp, fs, is_, i, t, twd, twd_f, heading, aim, u, v, twa, twa_needed, dist, run_a, beta, upwind, returning,
            offset, bound, leg_bearing, bl, E):
    """navigator._run_step: back to direct (near the target, fetching it, no longer a run), downwind rules
    3 (layline), 1 (bounds), 2 (header), else hold the run angle on this gybe."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    s = is_[i, IS_N_GYBE_SIDE]
    fetch = math.copysign(1.0, twa_needed) == s and abs(twa_needed) <= run_a
    if not nav_deep(fp, i, run_a, upwind, returning, twa_needed, dist, -_PI) or fetch:
        if t >= fs[i, FS_N_RETRY]:
            why = 4.0 if dist <= fp[i, FP_DIRECT_DISTANCE] else (5.0 if fetch else 6.0)
            fs[i, FS_N_AWA_MAG] = _awa_magnitude(fs, i)
            aim_h = direct_heading(aim, u, v)
            emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_DIRECT, t,
                 (dist, aim_h, twa_needed, twa, abs(twa_needed) - abs(twa), float(R_DIRECT), why, bl,
                  fp[i, FP_DIRECT_DISTANCE], run_a, float(s)))
            if not helm_set_heading(fs, is_, i, aim_h, t, E):
                fs[i, FS_N_RETRY] = t + max(fp[i, FP_MIN_TACK_INTERVAL], 1.0)
            else:
                is_[i, IS_N_STATE] = N_DIRECT
                fs[i, FS_N_TWA_CLOSE] = beta
                fs[i, FS_N_HEAD_SENT] = aim_h
        return
    # downwind rule 3: the other gybe's layline
    q = -s * twa_needed
    if q > 0.0:
        d = dist * math.sin(run_a - q)
        if d >= fp[i, FP_DW_LAYLINE_MARGIN]:
            nav_gybe(fp, fs, is_, i, t, EV_GYBE_LAYLINE, 1, twd, dist, run_a,
                     (d, fp[i, FP_DW_LAYLINE_MARGIN], float(-s), _NAN), E)
            return
    # downwind rule 1: bounds
    outside = bound == bound and abs(offset) > bound
    heading_out = outside and (1 if offset > 0 else -1) * math.sin(heading - leg_bearing) > 0.0
    if outside and heading_out:
        if nav_gybe(fp, fs, is_, i, t, EV_GYBE_BOUND, 0, twd, dist, run_a, (offset, bound, _NAN, _NAN), E):
            return
    elif outside:
        nav_once(is_, B_BOUND, E, i, EV_BOUND, t, (offset, bound, float(R_BOUND)))
    # downwind rule 2: header (+ = the boat must head up, away from the target)
    h = -fs[i, FS_N_HEADER]
    ref = fs[i, FS_N_TWD_REF]
    if ref == ref and h >= fp[i, FP_GYBE_HEADER]:
        if outside and not heading_out:
            nav_once(is_, B_GHOLD, E, i, EV_GYBE_HOLD_BOUND, t,
                     (float(R_BOUND), h, fp[i, FP_GYBE_HEADER], ref, twd_f, offset, bound))
        elif nav_gybe(fp, fs, is_, i, t, EV_GYBE_HEADER, 2, twd, dist, run_a, (h, fp[i, FP_GYBE_HEADER], ref, twd_f), E):
            return
    # hold the run angle on this gybe
    hd = wrap(twd - s * run_a)
    hs = fs[i, FS_N_HEAD_SENT]
    if hs != hs or abs(wrap(hd - hs)) >= fp[i, FP_DIRECT_HEADING_TOL]:
        if helm_set_heading(fs, is_, i, hd, t, E):
            fs[i, FS_N_HEAD_SENT] = hd


@_kernel()
def nav_step(fp, ip, fs, is_, legs, tws_grid, beat_tab, vmg_tab, i, t, x, y, heading, u, v, yaw_rate, tws, twd,
             twa, awa, ia_code, ia_part, ia_v, E):
    """Navigator.step (with RaceCrew's beat angle and target VMG) plus the fleet interactions."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    is_[i, IS_N_NOW] = 0
    is_[i, IS_IA_NOW] = 0
    fs[i, FS_BLOCK] = ia_v[i, IV_BLOCK] if ip[i, IP_IA_ON] == 1 else 0.0
    ng = tws_grid.size
    beta = np_interp(tws, tws_grid, beat_tab[i], ng)
    target_vmg = np_interp(tws, tws_grid, vmg_tab[i], ng)
    run_a = np_interp(tws, tws_grid, beat_tab[i, ng:], ng)     # the run angles follow the beat angles
    bl = fp[i, FP_BOAT_LENGTH]
    # time step and the (filtered) TWD
    dt = 0.0 if fs[i, FS_N_T_PREV] != fs[i, FS_N_T_PREV] else t - fs[i, FS_N_T_PREV]
    fs[i, FS_N_T_PREV] = t
    tau = fp[i, FP_SHIFT_FILTER]
    sx, cx = math.sin(twd), math.cos(twd)
    if is_[i, IS_N_HAS_FILT] == 0 or tau <= 0.0:
        fs[i, FS_N_F_S], fs[i, FS_N_F_C] = sx, cx
        is_[i, IS_N_HAS_FILT] = 1
    else:
        a = 1.0 - math.exp(-dt / tau) if dt > 0.0 else 0.0
        fs[i, FS_N_F_S] = fs[i, FS_N_F_S] + a * (sx - fs[i, FS_N_F_S])
        fs[i, FS_N_F_C] = fs[i, FS_N_F_C] + a * (cx - fs[i, FS_N_F_C])
    twd_f = math.atan2(fs[i, FS_N_F_S], fs[i, FS_N_F_C])
    fs[i, FS_N_TWD_F] = twd_f
    if is_[i, IS_N_FIRST] == 1:
        is_[i, IS_N_FIRST] = 0
        if is_[i, IS_MODE] == M_HEADING:
            is_[i, IS_N_STATE] = N_DIRECT

    # 0. a tack in progress
    if is_[i, IS_N_STATE] == N_TACKING:
        if helm_tacking(is_, i):
            is_[i, IS_N_NOW] |= is_[i, IS_N_ACTIVE]
            is_[i, IS_IA_NOW] |= is_[i, IS_IA_ACTIVE]
            return
        is_[i, IS_N_STATE] = N_BEAT
        fs[i, FS_N_T_TACK_END] = t
        is_[i, IS_N_RECOVERING] = 1
        fs[i, FS_N_T_RECOV] = t
        nav_start_reference(fs, is_, i, t, 1 if twa >= 0.0 else -1)
    # 0b. a gybe in progress (heading mode: over once the boat is on the new gybe)
    if is_[i, IS_N_STATE] == N_GYBING:
        over = (1 if twa >= 0.0 else -1) == is_[i, IS_N_GYBE_SIDE]
        if not over and t - fs[i, FS_N_T_GYBE] < fp[i, FP_MIN_GYBE_INTERVAL]:
            is_[i, IS_N_NOW] |= is_[i, IS_N_ACTIVE]
            is_[i, IS_IA_NOW] |= is_[i, IS_IA_ACTIVE]
            return
        is_[i, IS_N_STATE] = N_RUN
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_NAV_GYBE_END, t,
             (float(is_[i, IS_N_GYBE_SIDE]), t - fs[i, FS_N_T_GYBE], 0.0 if over else 1.0))

    # geometry (navigator._geometry), after rule 7b's return latch (navigator._return_latch)
    lg = legs[ip[i, IP_LEG_OFF] + min(is_[i, IS_LEG], ip[i, IP_N_LEGS] - 1)]
    nav_return_latch(fp, is_, lg, i, t, x, y, E)
    returning = is_[i, IS_N_RETURN] == 1
    s = 1 if twa >= 0.0 else -1
    tx, ty = lg[L_X1], lg[L_Y1]
    if returning:
        tx, ty = nav_return_point(fp, is_, lg, i)
    if ip[i, IP_IA_ON] == 1 and lg[L_IS_LINE] == 1.0 and not returning:
        # fleet: a finish line is sailed to its nearest point (10 % of its length in from the ends), so
        # that a fleet spreads along the line instead of converging on its centre
        ex, ey = lg[L_LX2] - lg[L_LX1], lg[L_LY2] - lg[L_LY1]
        L2 = ex * ex + ey * ey
        if L2 > 0.0:
            a = min(max(((x - lg[L_LX1]) * ex + (y - lg[L_LY1]) * ey) / L2, 0.1), 0.9)
            tx, ty = lg[L_LX1] + a * ex, lg[L_LY1] + a * ey
    ddx, ddy = tx - x, ty - y
    dist = math.hypot(ddx, ddy)
    b = wrap(math.atan2(ddx, ddy))
    ax, ay = tx, ty
    is_mark = lg[L_IS_LINE] == 0.0
    if is_mark and fp[i, FP_MARK_CLEARANCE] > 0.0 and not returning:
        sig = lg[L_SIG]
        ax = tx + sig * fp[i, FP_MARK_CLEARANCE] * math.cos(b)
        ay = ty - sig * fp[i, FP_MARK_CLEARANCE] * math.sin(b)
    aim = wrap(math.atan2(ax - x, ay - y))
    off = abs(wrap(lg[L_BEARING] - twd))
    upwind = off < 0.5 * (2.0 * beta)
    h_own = twd - s * beta
    d_own = (x - tx) * (s * math.cos(h_own)) + (y - ty) * (-s * math.sin(h_own))
    h_oth = twd + s * beta
    d_other = (x - tx) * (-s * math.cos(h_oth)) + (y - ty) * (s * math.sin(h_oth))
    bound = lg[L_BOUND]
    bl_ax = math.atan2(lg[L_X1] - lg[L_X0], lg[L_Y1] - lg[L_Y0])
    offset = (x - lg[L_X0]) * math.cos(bl_ax) - (y - lg[L_Y0]) * math.sin(bl_ax)
    vmg = u * math.cos(twa) + v * math.sin(twa)
    vmg_t = target_vmg
    twa_needed = wrap(twd - aim)

    if s != is_[i, IS_N_SIDE]:
        nav_start_reference(fs, is_, i, t, s)
    # reference (navigator._reference)
    if is_[i, IS_N_COLLECT] == 1:
        fs[i, FS_N_C_S] += math.sin(twd_f)
        fs[i, FS_N_C_C] += math.cos(twd_f)
        is_[i, IS_N_C_N] += 1
        if t - fs[i, FS_N_C_T0] >= fp[i, FP_SETTLE_TIME] - 1e-9:
            fs[i, FS_N_TWD_REF] = math.atan2(fs[i, FS_N_C_S], fs[i, FS_N_C_C])
            is_[i, IS_N_COLLECT] = 0
            emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_REFERENCE, t,
                 (fs[i, FS_N_TWD_REF], float(is_[i, IS_N_C_N]), t - fs[i, FS_N_C_T0], float(is_[i, IS_N_SIDE])))
    if fs[i, FS_N_TWD_REF] == fs[i, FS_N_TWD_REF]:
        fs[i, FS_N_HEADER] = -is_[i, IS_N_SIDE] * wrap(twd_f - fs[i, FS_N_TWD_REF])
        st0 = is_[i, IS_N_STATE]
        lift = -fs[i, FS_N_HEADER] if (st0 == N_RUN or st0 == N_GYBING) else fs[i, FS_N_HEADER]
        if ip[i, IP_MAX_LIFT] == 1 and lift < 0.0:
            fs[i, FS_N_TWD_REF] = twd_f
            fs[i, FS_N_HEADER] = 0.0
    else:
        fs[i, FS_N_HEADER] = _NAN
    # rule 4 (navigator._recovery)
    if is_[i, IS_N_RECOVERING] == 1:
        since = t - fs[i, FS_N_T_TACK_END]
        if fs[i, FS_N_T_RECOV] != fs[i, FS_N_T_RECOV]:
            fs[i, FS_N_T_RECOV] = t
        frac = vmg / vmg_t if (abs(vmg_t) < _INF and vmg_t > 0.0) else _NAN
        speed_ok = frac != frac or frac >= fp[i, FP_RECOVERY_FRACTION]
        rt = fp[i, FP_RECOVERY_TIMEOUT]
        timeout = rt == rt and t - fs[i, FS_N_T_RECOV] >= rt
        if (speed_ok and since >= fp[i, FP_MIN_TACK_INTERVAL]) or timeout:
            is_[i, IS_N_RECOVERING] = 0
            fs[i, FS_N_T_RECOV] = _NAN
            why = 0.0 if (timeout and not speed_ok) else (1.0 if frac != frac else 2.0)
            emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_RECOVERED, t,
                 (vmg, vmg_t, frac, since, 1.0 if (timeout and not speed_ok) else 0.0, float(R_RECOVERY), why,
                  fp[i, FP_RECOVERY_FRACTION]))

    if is_[i, IS_N_STATE] != N_DIRECT:
        is_[i, IS_N_ROUNDING_END] = 0

    # fleet: a duck in progress, then right of way (racelab.sim.interact) -----------------------------
    st = is_[i, IS_N_STATE]
    if st == N_DUCK:
        _duck_upkeep(fp, fs, is_, i, t, awa, twa, ia_code, ia_part, ia_v, E)
        return
    if ip[i, IP_IA_ON] == 1 and (ia_code[i] == IA_GIVE_WAY or ia_code[i] == IA_STAND_ON):
        if _right_of_way(fp, ip, fs, is_, i, t, s, twd, vmg, vmg_t, dist, ia_code, ia_part, ia_v, E):
            return

    # 1. the run strategy, direct-mode upkeep
    if st == N_RUN:
        nav_run(fp, fs, is_, i, t, twd, twd_f, heading, aim, u, v, twa, twa_needed, dist, run_a, beta, upwind,
                returning, offset, bound, lg[L_BEARING], bl, E)
        return
    if st == N_DIRECT:
        if nav_deep(fp, i, run_a, upwind, returning, twa_needed, dist, fp[i, FP_DIRECT_EXIT_TOL]) and t >= fs[i, FS_N_RETRY]:
            nav_to_run(fp, fs, is_, i, t, twd, twa_needed, run_a, dist, bl, E)
            return
        close = fs[i, FS_N_TWA_CLOSE] if fs[i, FS_N_TWA_CLOSE] == fs[i, FS_N_TWA_CLOSE] else beta
        if is_[i, IS_N_ROUNDING_END] == 1 and math.copysign(1.0, twa_needed) == s:
            is_[i, IS_N_ROUNDING_END] = 0
        rounding = is_[i, IS_N_ROUNDING_END] == 1
        need = s * twa_needed if upwind and not returning and not rounding else abs(twa_needed)
        lost = need < close - fp[i, FP_DIRECT_EXIT_TOL] and dist > fp[i, FP_DIRECT_COMMIT]
        if lost:
            if t < fs[i, FS_N_RETRY]:
                return
            mag = fs[i, FS_N_AWA_MAG] if fs[i, FS_N_AWA_MAG] == fs[i, FS_N_AWA_MAG] else _awa_magnitude(fs, i)
            side = awa if awa != 0.0 else (twa if twa != 0.0 else 1.0)
            a_new = math.copysign(mag, side)
            emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_DIRECT_OFF, t,
                 (twa_needed, close, a_new, dist, float(R_DIRECT), close - fp[i, FP_DIRECT_EXIT_TOL]))
            ok = helm_set_awa_ref(fs, is_, i, a_new, t, E)
            if not ok:
                fs[i, FS_N_RETRY] = t + max(fp[i, FP_MIN_TACK_INTERVAL], 1.0)
                return
            is_[i, IS_N_STATE] = N_BEAT
            fs[i, FS_N_TWA_CLOSE] = _NAN
            fs[i, FS_N_HEAD_SENT] = _NAN
            return
        hs = fs[i, FS_N_HEAD_SENT]
        h_d = direct_heading(aim, u, v)
        if hs != hs or abs(wrap(h_d - hs)) >= fp[i, FP_DIRECT_HEADING_TOL]:
            if helm_set_heading(fs, is_, i, h_d, t, E):
                fs[i, FS_N_HEAD_SENT] = h_d
        return

    # 2. rule 6: direct (navigator._direct_entry)
    if t >= fs[i, FS_N_RETRY]:
        go = False
        why = 0.0
        bear = 0.0
        twa_close = 0.0
        if not upwind:
            if nav_deep(fp, i, run_a, upwind, returning, twa_needed, dist, 0.0):
                if nav_to_run(fp, fs, is_, i, t, twd, twa_needed, run_a, dist, bl, E):
                    return
            elif abs(twa_needed) >= beta:
                go = True
                why = 0.0
                bear = abs(twa_needed) - abs(twa)
                twa_close = beta
        elif math.copysign(1.0, twa_needed) == s:
            bear = abs(twa_needed) - abs(twa)
            if bear >= 0.0:
                if dist <= fp[i, FP_DIRECT_DISTANCE]:
                    go = True
                    why = 1.0
                elif fp[i, FP_FETCH_BEAR_AWAY] == fp[i, FP_FETCH_BEAR_AWAY] and bear >= fp[i, FP_FETCH_BEAR_AWAY]:
                    go = True
                    why = 2.0
                elif fp[i, FP_RETURN_DIST] == fp[i, FP_RETURN_DIST] and abs(twa_needed) >= _PI / 2:
                    go = True          # rule 7b: the target abaft the beam on this side
                    why = 3.0
                twa_close = abs(twa)
        if go:
            fs[i, FS_N_AWA_MAG] = _awa_magnitude(fs, i)
            h_d = direct_heading(aim, u, v)
            emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_DIRECT, t,
                 (dist, h_d, twa_needed, twa, abs(twa_needed) - abs(twa),
                  float(R_OVERSTOOD) if why == 3.0 else float(R_DIRECT), why, bl,
                  fp[i, FP_DIRECT_DISTANCE], fp[i, FP_FETCH_BEAR_AWAY]))
            if not helm_set_heading(fs, is_, i, h_d, t, E):
                fs[i, FS_N_RETRY] = t + max(fp[i, FP_MIN_TACK_INTERVAL], 1.0)
            else:
                is_[i, IS_N_STATE] = N_DIRECT
                fs[i, FS_N_TWA_CLOSE] = twa_close
                fs[i, FS_N_HEAD_SENT] = h_d
                return

    # fleet tactics (clean air, covering) before the strategy rules, outside the mark's approach zone
    if (ip[i, IP_IA_ON] == 1 and (ia_code[i] == IA_SHADOWED or ia_code[i] == IA_COVER)
            and not (upwind and dist <= fp[i, FP_MARK_APPROACH])):
        if _tactics(fp, ip, fs, is_, i, t, s, twd, vmg, vmg_t, dist, ia_code, ia_part, ia_v, E):
            return

    # rule 5 status, layline status
    fav = int(lg[L_FAVOURED]) if upwind else 0
    approach = upwind and not returning and dist <= fp[i, FP_MARK_APPROACH]
    if approach:
        if fav != 0:
            hf = twd - fav * beta
            d_f = (x - tx) * (fav * math.cos(hf)) + (y - ty) * (-fav * math.sin(hf))
        else:
            d_f = _NAN
        nav_once(is_, B_APPROACH, E, i, EV_APPROACH, t, (dist, float(fav), d_f, float(R_APPROACH), bl))
    fetching = d_own >= 0.0 and abs(twa_needed) < _PI / 2
    if fetching and upwind and not returning:
        nav_once(is_, B_LAYLINE_P if s == 1 else B_LAYLINE_M, E, i, EV_LAYLINE, t,
                 (d_own, dist, float(s), float(R_LAYLINE)))

    # 3. rule 1: bounds
    outside = upwind and bound == bound and abs(offset) > bound
    heading_out = outside and (1 if offset > 0 else -1) * math.sin(heading - lg[L_BEARING]) > 0.0
    if outside and heading_out:
        gate, since, frac = _gate(fp, fs, is_, i, t, vmg, vmg_t, False)
        if gate < 0:
            if nav_tack(fp, ip, fs, is_, i, t, EV_TACK_BOUND, s, twd, vmg, vmg_t, dist, (offset, bound, _NAN, _NAN, _NAN), E):
                return
        else:
            _suppressed(fp, is_, i, t, 0, gate, since, frac, vmg, vmg_t, (offset, bound, _NAN, _NAN), E)
    elif outside:
        nav_once(is_, B_BOUND, E, i, EV_BOUND, t, (offset, bound, float(R_BOUND)))

    # 4. rule 3: layline
    if upwind or abs(twa_needed) < beta:
        if d_other >= fp[i, FP_LAYLINE_MARGIN] and abs(twa_needed) < _PI / 2:
            gate, since, frac = _gate(fp, fs, is_, i, t, vmg, vmg_t, True)
            om = fp[i, FP_OVERSTAND]
            over = om == om and gate == 2 and d_other >= fp[i, FP_LAYLINE_MARGIN] + om and abs(twa) < _RULE7_MAX_TWA
            if gate < 0:
                if nav_tack(fp, ip, fs, is_, i, t, EV_TACK_LAYLINE, s, twd, vmg, vmg_t, dist,
                            (d_other, fp[i, FP_LAYLINE_MARGIN], float(-s), _NAN, _NAN), E):
                    return
            elif over:
                # rule 7a: overstood by more than the margin: the layline tack waits for the interval only
                if nav_tack(fp, ip, fs, is_, i, t, EV_TACK_OVERSTOOD, s, twd, vmg, vmg_t, dist,
                            (d_other, fp[i, FP_LAYLINE_MARGIN], float(-s), om, frac), E):
                    return
            else:
                _suppressed(fp, is_, i, t, 1, gate, since, frac, vmg, vmg_t,
                            (d_other, fp[i, FP_LAYLINE_MARGIN], float(-s), _NAN), E)
            return

    # rule 7b: the target abaft the beam across the wind (overstood or passed): tack towards it
    if (fp[i, FP_RETURN_DIST] == fp[i, FP_RETURN_DIST] and upwind and abs(twa_needed) >= _PI / 2
            and math.copysign(1.0, twa_needed) != s and dist > fp[i, FP_DIRECT_COMMIT] and abs(twa) < _RULE7_MAX_TWA):
        gate, since, frac = _gate(fp, fs, is_, i, t, vmg, vmg_t, False)
        ret = 1.0 if returning else 0.0
        if gate < 0:
            nav_tack(fp, ip, fs, is_, i, t, EV_TACK_ABAFT, s, twd, vmg, vmg_t, dist,
                     (twa_needed, ret, _NAN, _NAN, _NAN), E)
        elif gate == 0:
            nav_once(is_, 1 << B_SUPP_ABAFT0, E, i, EV_SUPP_ABAFT, t,
                     (float(R_OVERSTOOD), twa_needed, ret, since, fp[i, FP_MIN_TACK_INTERVAL], dist))
        else:
            nav_once(is_, 1 << (B_SUPP_ABAFT0 + 1), E, i, EV_SUPP_ABAFT + 1, t,
                     (float(R_OVERSTOOD), twa_needed, ret, since, fp[i, FP_MIN_TACK_INTERVAL], dist))
        return

    # 5. rule 2: header
    h = fs[i, FS_N_HEADER]
    ref = fs[i, FS_N_TWD_REF]
    if ref == ref and h >= fp[i, FP_HEADER_THRESHOLD]:
        rv = (h, fp[i, FP_HEADER_THRESHOLD], ref, twd_f)
        hold = -1
        if fetching:
            hold = 0
        elif approach and fav != 0 and s == -fav:
            hold = 1
        elif outside and not heading_out:
            hold = 2
        if hold >= 0:
            rule = float(R_LAYLINE if hold == 0 else (R_APPROACH if hold == 1 else R_BOUND))
            nav_once(is_, 1 << (B_HOLD0 + hold), E, i, EV_HOLD_FETCHING + hold, t,
                     (rule, rv[0], rv[1], rv[2], rv[3], d_own, offset, bound))
            return
        gate, since, frac = _gate(fp, fs, is_, i, t, vmg, vmg_t, True)
        if gate < 0:
            nav_tack(fp, ip, fs, is_, i, t, EV_TACK_HEADER, s, twd, vmg, vmg_t, dist, (rv[0], rv[1], rv[2], rv[3], _NAN), E)
        else:
            _suppressed(fp, is_, i, t, 2, gate, since, frac, vmg, vmg_t, rv, E)


# ---- fleet interactions (the navigator's side; detection is in racelab.sim.interact) ------------

@_kernel()
def _right_of_way(fp, ip, fs, is_, i, t, s, twd, vmg, vmg_t, dist, ia_code, ia_part, ia_v, E):
    """Port/starboard: hold course on starboard; on port give way by tacking (skilled, early enough)
    or by ducking. Returns True when the step's decision is made."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    code = ia_code[i]
    j = ia_part[i]
    skill = fp[i, FP_IA_SKILL]
    if code == IA_STAND_ON:
        ia_once(is_, BI_XHOLD, E, i, EV_XHOLD, t, (float(j), ia_v[i, IV_TCPA], ia_v[i, IV_DCPA],
                                                   ia_v[i, IV_DIST]))
        return False
    d_cross = ia_v[i, IV_DIST]
    decide = fp[i, FP_IA_TACK_DIST]
    if d_cross > decide:
        return False
    gate, since, frac = _gate(fp, fs, is_, i, t, vmg, vmg_t, False)
    # a skilled crew tacks (lee-bow) while the crossing is still far enough for a whole tack; late, or
    # less skilled, or in heading mode (direct to the mark), it ducks
    if (skill >= 0.5 and gate < 0 and d_cross > 0.5 * decide and is_[i, IS_MODE] == M_AWA
            and is_[i, IS_N_STATE] == N_BEAT):
        return nav_tack(fp, ip, fs, is_, i, t, EV_CROSS_TACK, s, twd, vmg, vmg_t, dist,
                        (float(j), ia_v[i, IV_TCPA], ia_v[i, IV_DCPA], d_cross, skill), E)
    if helm_tacking(is_, i):
        return False
    aim = ia_v[i, IV_AIM]
    fs[i, FS_D_AWA_MAG] = (abs(fs[i, FS_AWA_REF]) if is_[i, IS_N_STATE] == N_BEAT else
                           (fs[i, FS_N_AWA_MAG] if fs[i, FS_N_AWA_MAG] == fs[i, FS_N_AWA_MAG] else
                            _awa_magnitude(fs, i)))
    fs[i, FS_D_T0] = t
    # the course to come back to (|TWA|): the heading steered for in heading mode, else the present one
    h_pref = fs[i, FS_HEAD_REF] if (is_[i, IS_MODE] == M_HEADING and fs[i, FS_HEAD_REF] == fs[i, FS_HEAD_REF]) \
        else fs[i, FS_L_HEAD]
    fs[i, FS_D_TWA] = abs(wrap(twd - h_pref))
    is_[i, IS_D_PARTNER] = j
    # a give-way course change, or (IV_AVOID) a right-of-way boat's to avoid contact (RRS 14)
    emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_AVOID if ia_v[i, IV_AVOID] != 0.0 else EV_DUCK, t,
         (float(j), ia_v[i, IV_TCPA], ia_v[i, IV_DCPA], d_cross, aim, skill, fs[i, FS_D_AWA_MAG]))
    if helm_set_heading(fs, is_, i, aim, t, E):
        is_[i, IS_N_STATE] = N_DUCK
        fs[i, FS_N_TWA_CLOSE] = _NAN
        fs[i, FS_N_HEAD_SENT] = _NAN
        return True
    return False


@_kernel()
def _tactics(fp, ip, fs, is_, i, t, s, twd, vmg, vmg_t, dist, ia_code, ia_part, ia_v, E):
    """Clean air (tack out of a leader's shadow) and covering; True when a tack was made."""
    code = ia_code[i]
    j = ia_part[i]
    skill = fp[i, FP_IA_SKILL]
    gate, since, frac = _gate(fp, fs, is_, i, t, vmg, vmg_t, True)
    if code == IA_SHADOWED:
        if fs[i, FS_SH_T0] != fs[i, FS_SH_T0]:
            fs[i, FS_SH_T0] = t
        in_for = t - fs[i, FS_SH_T0]
        if in_for < fp[i, FP_IA_CLEAR_AIR_TIME]:
            return False
        if gate < 0:
            ok = nav_tack(fp, ip, fs, is_, i, t, EV_CLEAR_AIR_TACK, s, twd, vmg, vmg_t, dist,
                          (float(j), ia_v[i, IV_DEFICIT], ia_v[i, IV_HEADER], in_for, skill), E)
            if ok:
                fs[i, FS_SH_T0] = _NAN
            return ok
        ia_once(is_, BI_SUPP, E, i, EV_IA_SUPP, t, (float(j), float(gate), since, frac, 3.0))
        return False
    if gate < 0:
        return nav_tack(fp, ip, fs, is_, i, t, EV_COVER_TACK, s, twd, vmg, vmg_t, dist,
                        (float(j), ia_v[i, IV_LEAD], ia_v[i, IV_RANGE], skill, _NAN), E)
    return False


@_kernel()
def duck_resume(fs, is_, i, heading, twd):
    """The heading [rad] ducking boat i would come back to: the course it sailed when its duck began (its
    |TWA|) on its present tack, in the wind ``twd`` [rad]; NaN when it is not ducking. The interaction
    detection tests this course too (:func:`racelab.sim.interact._detect`): a duck lasts until the course
    it returns to is clear, and steers as close to it as clears."""
    if is_[i, IS_N_STATE] != N_DUCK or fs[i, FS_D_TWA] != fs[i, FS_D_TWA]:
        return _NAN
    twa = wrap(twd - heading)
    return twd - math.copysign(fs[i, FS_D_TWA], twa if twa != 0.0 else 1.0)


@_kernel()
def course_prefs(fs, is_, x, twd, out):
    """Per boat into ``out`` (N,): the course [rad] it is about to sail, NaN for its present one. A boat in a
    tack or gybe: the heading it turns to (the helm's target, set at the tack's start); a ducking boat: the
    course it comes back to (:func:`duck_resume`). The interaction detection predicts a turning boat on
    its target's tack (:func:`racelab.sim.interact._detect_nb`) and tests a ducking boat on its course."""
    for i in range(x.shape[0]):
        if helm_tacking(is_, i):
            out[i] = fs[i, FS_M_HT]
        else:
            out[i] = duck_resume(fs, is_, i, x[i, 2], twd[i])


@_kernel()
def _duck_upkeep(fp, fs, is_, i, t, awa, twa, ia_code, ia_part, ia_v, E):
    """While ducking: steer for the aim point astern of the stand-on boat; come back when clear."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    j = is_[i, IS_D_PARTNER]
    clear = ia_code[i] != IA_GIVE_WAY
    if not clear:
        j = ia_part[i]
    timeout = t - fs[i, FS_D_T0] > 60.0
    if clear or timeout:
        mag = fs[i, FS_D_AWA_MAG]
        side = awa if awa != 0.0 else (twa if twa != 0.0 else -1.0)
        a_new = math.copysign(mag, side)
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_DUCK_END, t, (float(j), t - fs[i, FS_D_T0], a_new,
                                                              1.0 if timeout else 0.0))
        if helm_set_awa_ref(fs, is_, i, a_new, t, E):
            is_[i, IS_N_STATE] = N_BEAT
            fs[i, FS_N_HEAD_SENT] = _NAN
        return
    aim = ia_v[i, IV_AIM]
    hs = fs[i, FS_HEAD_REF]
    if abs(wrap(aim - hs)) >= fp[i, FP_DIRECT_HEADING_TOL]:
        helm_set_heading(fs, is_, i, aim, t, E)


# ==================================================================================================
# the fleet step
# ==================================================================================================

@_kernel()
def _boat_step(fp, ip, fs, is_, legs, tws_grid, beat_tab, vmg_tab, prof_s, prof_f, prof_n, tab_tws, tab_twa,
               tab_reef, tab_flat, tab_plan, i, t, x, tws, twd, aws, awa, ctl_delta, ctl_reef, ctl_flat, ctl_twist,
               ctl_plan, dt, ia_code, ia_part, ia_v, E, dual):
    """RaceCrew.step of boat i: the pending new_leg event, the helm's first observation, navigator, helm,
    tailer."""
    ev_n, ev_b, ev_c, ev_t, ev_v = E
    heading = x[i, 2]
    heel = x[i, 3]
    u = x[i, 4]
    v = x[i, 5]
    yaw_rate = x[i, 7]
    twa = remainder_2pi(twd[i] - heading)
    if is_[i, IS_PENDING] == 1:
        is_[i, IS_PENDING] = 0
        # RaceCrew.advance: the 'mark' event, then the navigator's 'new_leg'
        prev = legs[ip[i, IP_LEG_OFF] + is_[i, IS_LEG] - 1]
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_MARK, fs[i, FS_P_T],
             (float(is_[i, IS_LEG]), prev[L_X1], prev[L_Y1], float(ip[i, IP_N_LEGS])))
        emit(ev_n, ev_b, ev_c, ev_t, ev_v, i, EV_NEW_LEG, fs[i, FS_P_T],
             (float(is_[i, IS_LEG]), fs[i, FS_P_BEARING], fs[i, FS_P_LENGTH], 0.0))
    helm_observe(fs, is_, i, t, heading, u, v, tws[i], twd[i], twa, awa[i])   # RaceCrew.step: before the requests
    nav_step(fp, ip, fs, is_, legs, tws_grid, beat_tab, vmg_tab, i, t, x[i, 0], x[i, 1], heading, u, v,
             yaw_rate, tws[i], twd[i], twa, awa[i], ia_code, ia_part, ia_v, E)
    is_[i, IS_N_ACTIVE] = is_[i, IS_N_NOW]
    is_[i, IS_IA_ACTIVE] = is_[i, IS_IA_NOW]
    if ia_code[i] != IA_SHADOWED:
        fs[i, FS_SH_T0] = _NAN
    ctl_delta[i] = helm_step(fp, ip, fs, is_, prof_s, prof_f, prof_n, i, t, heading, u, v, yaw_rate, tws[i],
                             twd[i], twa, awa[i], ctl_delta[i], dt, E)
    r, f, tw, pl = tailer_step(fp, ip, fs, is_, tab_tws, tab_twa, tab_reef, tab_flat, tab_plan, i, t, heel,
                               tws[i], twa, dt, E, aws[i], awa[i], dual)
    ctl_reef[i] = r
    ctl_flat[i] = f
    ctl_twist[i] = tw
    ctl_plan[i] = pl


@_kernel()
def crew_step(fp, ip, fs, is_, legs, tws_grid, beat_tab, vmg_tab, prof_s, prof_f, prof_n, tab_tws, tab_twa,
              tab_reef, tab_flat, tab_plan, auto, active, t, x, tws, twd, aws, awa, ctl_delta, ctl_reef, ctl_flat,
              ctl_twist, ctl_plan, dt, ia_code, ia_part, ia_v, ev_n, ev_b, ev_c, ev_t, ev_v, dual):
    """One control step of every automatic crew (``auto & active``), serially.

    Writes the new actuator positions into ``ctl_*`` and each boat's events into its slots. ``dual``: the
    dual tailers' packed surfaces (:func:`dual_trim`)."""
    E = (ev_n, ev_b, ev_c, ev_t, ev_v)
    for i in range(x.shape[0]):
        if auto[i] and active[i]:
            _boat_step(fp, ip, fs, is_, legs, tws_grid, beat_tab, vmg_tab, prof_s, prof_f, prof_n, tab_tws,
                       tab_twa, tab_reef, tab_flat, tab_plan, i, t, x, tws, twd, aws, awa, ctl_delta, ctl_reef,
                       ctl_flat, ctl_twist, ctl_plan, dt, ia_code, ia_part, ia_v, E, dual)


@_kernel(parallel=True)
def crew_step_parallel(fp, ip, fs, is_, legs, tws_grid, beat_tab, vmg_tab, prof_s, prof_f, prof_n, tab_tws,
                       tab_twa, tab_reef, tab_flat, tab_plan, auto, active, t, x, tws, twd, aws, awa, ctl_delta,
                       ctl_reef, ctl_flat, ctl_twist, ctl_plan, dt, ia_code, ia_part, ia_v, ev_n, ev_b, ev_c, ev_t,
                       ev_v, dual):
    """:func:`crew_step` over numba's threads (boats are independent: the same result, bit for bit)."""
    E = (ev_n, ev_b, ev_c, ev_t, ev_v)
    for i in prange(x.shape[0]):
        if auto[i] and active[i]:
            _boat_step(fp, ip, fs, is_, legs, tws_grid, beat_tab, vmg_tab, prof_s, prof_f, prof_n, tab_tws,
                       tab_twa, tab_reef, tab_flat, tab_plan, i, t, x, tws, twd, aws, awa, ctl_delta, ctl_reef,
                       ctl_flat, ctl_twist, ctl_plan, dt, ia_code, ia_part, ia_v, E, dual)


# ==================================================================================================
# leg progress (sim/race.py ``finished``)
# ==================================================================================================

@_kernel()
def legs_step(fp, ip, fs, is_, legs, active, t, xp, xn, twd_new, done):
    """Advance each active boat's leg when it passes its target; ``done[i]`` when it was the last leg."""
    for i in range(xp.shape[0]):
        done[i] = False
        if not active[i]:
            continue
        nl = ip[i, IP_N_LEGS]
        li = min(is_[i, IS_LEG], nl - 1)
        lg = legs[ip[i, IP_LEG_OFF] + li]
        last = is_[i, IS_LEG] == nl - 1
        x0, y0, x1, y1 = xp[i, 0], xp[i, 1], xn[i, 0], xn[i, 1]
        hit = False
        if lg[L_IS_LINE] == 1.0:
            qx, qy = lg[L_LX1], lg[L_LY1]
            ex, ey = lg[L_LX2] - qx, lg[L_LY2] - qy
            L = math.hypot(ex, ey)
            if L > 0.0:
                nx, ny = -ey / L, ex / L
                s0 = nx * (x0 - qx) + ny * (y0 - qy)
                s1 = nx * (x1 - qx) + ny * (y1 - qy)
                if (s0 >= 0.0) != (s1 >= 0.0):
                    f = s0 / (s0 - s1)
                    px, py = x0 + f * (x1 - x0), y0 + f * (y1 - y0)
                    uu = ((px - qx) * ex + (py - qy) * ey) / L
                    tol = 1e-9 * L
                    hit = uu >= -tol and uu <= L + tol
        else:
            if last and lg[L_LAST_ABEAM] == 1.0:
                # the paper's end: the mark abeam to port on the port layline (a boat fetching it on
                # starboard ends where it passes the rounding gate, below)
                hd = xn[i, 2]
                twa = wrap(twd_new[i] - hd)
                sgn = (1 if twa > 0.0 else 0) - (1 if twa < 0.0 else 0)
                if sgn == -1:
                    dx, dy = lg[L_X1] - x1, lg[L_Y1] - y1
                    ahead = dx * math.sin(hd) + dy * math.cos(hd)
                    to_stbd = dx * math.cos(hd) - dy * math.sin(hd)
                    hit = ahead <= 0.0 and -1.0 * to_stbd >= 0.0 and math.hypot(dx, dy) <= 50.0
        if not hit and lg[L_IS_LINE] != 1.0:
            mx, my, bb = lg[L_X1], lg[L_Y1], lg[L_BEARING]
            f0 = (x0 - mx) * math.sin(bb) + (y0 - my) * math.cos(bb)
            f1 = (x1 - mx) * math.sin(bb) + (y1 - my) * math.cos(bb)
            if f0 < 0.0 and f1 >= 0.0:
                sig = lg[L_SIG]
                f = f0 / (f0 - f1)
                g = (x0 + f * (x1 - x0) - mx) * (sig * math.cos(bb)) + (y0 + f * (y1 - y0) - my) * (-sig * math.sin(bb))
                hit = g >= 0.0 and g <= 200.0
        if hit:
            is_[i, IS_LEG] += 1
            if is_[i, IS_LEG] >= nl:
                done[i] = True
            else:
                nav_new_leg(fs, is_, i)
                nlg = legs[ip[i, IP_LEG_OFF] + is_[i, IS_LEG]]
                is_[i, IS_PENDING] = 1
                fs[i, FS_P_T] = t
                fs[i, FS_P_BEARING] = nlg[L_BEARING]
                fs[i, FS_P_LENGTH] = nlg[L_LENGTH]
