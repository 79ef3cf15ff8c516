"""Compiled hot loop: the force model, the 4-DoF derivatives and RK4 as scalar numba kernels.

This module re-implements :func:`racelab.physics.forces.forces`, :func:`racelab.physics.dynamics.derivatives`
and :func:`racelab.physics.dynamics.rk4_step` as scalar functions decorated with
:func:`racelab._jit.njit` (poliastro's ``core/`` pattern: plain floats and arrays in fixed SI units under a
friendly API). The NumPy functions stay the reference (STYLE.md section 2); every formula below is the same
formula in the same order of operations, so the two paths agree to round-off (the tests check 1e-10; a
few ulp, ~1e-15 relative, is what they show). The exceptions are rewrites that change only the last bits
and are marked in the code: ``hypot(x, y)`` as ``sqrt(x*x + y*y)``, ``cos``/``sin`` of an ``atan2`` as the
ratios of its operands, ``y**8`` and ``z**(1/8)`` by squarings and square roots; together they make a
force evaluation ~1.2x faster.

Usage::

    fm = pack(dynamic_model(load_yacht("yd41")))        # once per yacht: floats + contiguous tables
    x = rk4_step_fast(fm, x, delta, reef, flat, twist, plan, tws, twd, dt)   # x (N, 8), one step, fleet
    ld = loads_fast(fm, u=..., v=..., phi=..., tws=..., twa=...)             # X, Y, K, N, aws, awa
    xs = integrate_fixed_controls(fm, x0, Controls(...), Wind(...), dt, n_steps)  # many steps in numba

Data layout (:class:`FastModel`): the yacht's scalars sit in one float64 vector ``par`` indexed by the
module constants ``P_*`` (one array is cheaper to pass to a compiled function than 30 scalars, and numba
freezes the indices as constants), the tables in five contiguous float64 arrays. All boats of a fleet
share one yacht; per-boat controls and wind are 1-D arrays.

Without numba (not installed, or ``RACELAB_NUMBA=0``) :func:`racelab._jit.njit` is the identity, ``prange``
is ``range``, and *the same functions* run as plain Python: correct (the tests run that path too) but
slow, about 30 us per force evaluation (``NUMBA_DISABLE_JIT=1`` does the same). :data:`COMPILED` tells a
caller which path it has; a caller that needs speed without numba should step the fleet with the
vectorised NumPy reference (:func:`racelab.physics.dynamics.rk4_step`) instead.

Threads: fleets of :data:`PARALLEL_MIN_BOATS` or more boats are spread over numba's threads (``prange``),
smaller ones and single boats run serially; ``parallel=`` overrides. Before the first parallel call the
module bounds the OpenMP workers' spin-wait (``GOMP_SPINCOUNT``) unless the user set the wait policy, and
the compiled fleet loop runs on one thread while other processes are busy (:func:`_configure_threads`,
:func:`threads_for_run` say why).

Determinism: every boat is computed independently, in the same operation order, whatever thread of the
``prange`` loop runs it, so results are bit-identical run to run and for any thread count. No
``fastmath`` (it would reorder the sums and break the agreement with the reference).

Errors: the kernels use NumPy's error model (``error_model="numpy"``), so a division by zero gives inf or
nan as in the reference instead of raising. Differences from the NumPy path (only reachable with bad
inputs): a ``plan`` outside ``0..n_plans-1`` raises ``IndexError`` here (NumPy would wrap negative
indices); ``twist`` outside [0, 1) raises ``ValueError`` in both.
"""

from __future__ import annotations

import math
import os
from typing import NamedTuple

import numpy as np

from racelab._jit import HAVE_NUMBA, njit
from racelab.physics import hydro, model as _model, sails as _sails
from racelab.physics.constants import NU_WATER, RHO_AIR, RHO_WATER
from racelab.physics.dynamics import N_STATE, Controls, DynamicModel, Wind
from racelab.physics.forces import canoe_sway_added_mass

if HAVE_NUMBA:  # pragma: no cover - depends on the environment
    from numba import config as _numba_config
    from numba import prange
else:  # pragma: no cover
    _numba_config = None
    prange = range

__all__ = ["COMPILED", "PARALLEL_MIN_BOATS", "FastModel", "FastLoads", "pack", "loads_fast", "apparent_fast",
           "rk4_step_fast",
           "integrate_fixed_controls", "warmup"]

#: True when the kernels below are numba-compiled (False: the same code runs as plain Python, also
#: under ``NUMBA_DISABLE_JIT=1``, the coverage setting of STYLE.md section 2).
COMPILED = HAVE_NUMBA and not _numba_config.DISABLE_JIT
#: Fleets at least this large are stepped by the ``parallel=True`` kernels when ``parallel=None`` (a module
#: setting: assign to it to change the default). One boat-step costs ~1.5 us on one core; opening a
#: parallel region with sleeping workers (see :func:`_configure_threads`) ~80 us on the 2-core dev VM, so
#: parallel pays from ~100 boats and clearly from a few hundred.
PARALLEL_MIN_BOATS = 256

_threads_configured = False
#: GOMP_SPINCOUNT set before numba loads OpenMP (unless the user set it): how long an idle worker spins
#: before it sleeps (libgomp's default is 300,000)
SPIN_COUNT = "20000"


def _configure_threads() -> None:
    """Before the first parallel kernel runs: idle OpenMP workers spin briefly, then sleep.

    numba's parallel regions are short (the fleet loop opens four or five per 0.2 s step, 20-100 us
    apart). Measured on the 2-core dev machine, 100 boats, every interaction (ms per step, idle /
    with one other busy process):

    * workers sleep (``OMP_WAIT_POLICY=PASSIVE``, sessions 2-4's setting): 0.78 / 0.53;
    * workers spin 20-100 k iterations, then sleep: 0.37-0.43 / 1.2-1.6;
    * workers always spin (``ACTIVE``): 0.31-0.40 / 1.2;
    * one thread (serial): 0.74 / 0.75.

    A sleeping worker's wake-up costs about what the second core gains when idle; a spinning worker
    waits for a descheduled peer when another process keeps a core busy. So workers spin for
    :data:`SPIN_COUNT` iterations (bounded: no core burnt between races), and :func:`threads_for_run`
    drops to one thread when other processes are busy. libgomp reads its variables when numba loads
    it, at the first parallel call, so they are set when this module is imported, only where the user
    has not set them (any ``OMP_WAIT_POLICY`` or ``GOMP_SPINCOUNT`` of the user's wins).
    """
    global _threads_configured
    _threads_configured = True
    if "OMP_WAIT_POLICY" not in os.environ:
        os.environ.setdefault("GOMP_SPINCOUNT", SPIN_COUNT)


if HAVE_NUMBA:       # at import: before any kernel (cached ones included) can load OpenMP
    _configure_threads()


def others_busy(samples: int = 7, gap: float = 0.002, path: str = "/proc/loadavg") -> bool:
    """Whether other processes keep a core busy now: the median, over ``samples`` readings ``gap`` s
    apart, of the running-task count of ``/proc/loadavg`` (4th field, this reader included) is 2 or
    more. About 20 ms. False where the file does not exist (not Linux) or cannot be read."""
    import time

    counts = []
    try:
        time.sleep(0.003)                   # this process's spinning workers fall asleep first
        for _ in range(samples):
            with open(path) as f:
                counts.append(int(f.read().split()[3].split("/")[0]))
            time.sleep(gap)
    except (OSError, ValueError, IndexError):
        return False
    return sorted(counts)[len(counts) // 2] >= 2


_busy_at = -math.inf       # time.monotonic() of the last others_busy() probe


def threads_for_run(parallel: bool, max_age: float = 5.0) -> int:
    """The numba thread count for parallel kernels, set and returned: all of numba's threads, or one (the
    parallel kernels then run serially on the calling thread, with the same results) when
    :func:`others_busy`; probed at most every ``max_age`` s (a probe takes ~20 ms). ``RACELAB_THREADS``
    (an integer >= 1) overrides the choice."""
    global _busy_at
    if not (COMPILED and parallel):
        return 1
    import time

    import numba

    if not _threads_configured:
        _configure_threads()
    top = numba.config.NUMBA_NUM_THREADS
    want = os.environ.get("RACELAB_THREADS", "").strip()
    if want:
        try:
            k = int(want)
        except ValueError:
            k = 0
        if k < 1:
            raise ValueError(f"RACELAB_THREADS must be an integer >= 1, got {want!r}")
        k = min(k, top)
    else:
        now = time.monotonic()
        if now - _busy_at < max_age:
            return numba.get_num_threads()
        k = 1 if others_busy() else top
        _busy_at = time.monotonic()
    if numba.get_num_threads() != k:
        numba.set_num_threads(k)
    return k


def _kernel(**kwargs):
    """:func:`racelab._jit.njit` with NumPy's error model: x / 0 gives inf or nan as in the reference
    (no ZeroDivisionError), and the compiled code needs no zero test before each of its ~40 divisions
    (1.2x faster)."""
    return njit(error_model="numpy", **kwargs)


# ---- indices into FastModel.par ------------------------------------------------------------------
P_V_STEP = 0       # speed step of the (speed, |heel|) tables [m/s]
P_MAST_H = 1       # masthead height [m]
P_TWIST = 2        # the rig's default twist [-]
P_BOA = 3
P_LOA = 4
P_FREEBOARD = 5
P_K_AREA = 6
P_K_CHORD = 7
P_K_FF = 8
P_K_X = 9
P_K_DEPTH = 10
P_R_AREA = 11
P_R_CHORD = 12
P_R_FF = 13
P_R_X = 14
P_R_DEPTH = 15
P_MUNK_DM = 16     # m_y(canoe) - 0.05 m of the Munk moment [kg]
P_MASS = 17        # DynamicModel.mass [kg]
P_M_X = 18
P_M_Y = 19
P_I_XX = 20
P_I_ZZ = 21
P_K_PP = 22
P_N_RR = 23
P_Z_G = 24
N_PAR = 25

# ---- planes of FastModel.plans (n_plans, 5, 181) and .foils (4, n_alpha) --------------------------
T_CL, T_CD, T_ZCE, T_XCE, T_HEFF = 0, 1, 2, 3, 4
N_PLAN_PLANES = 5
F_K_CL, F_K_CDS, F_R_CL, F_R_CDS = 0, 1, 2, 3

# ---- constants of the reference functions (frozen into the compiled code) -------------------------
_PI = math.pi
_TWO_PI = 2.0 * math.pi
_AWA_STEP = float(_model.AWA_STEP)
_N_AWA = int(_model.AWA_GRID.size)
_PHI_STEP = float(_model.PHI_STEP)
_ALPHA_STEP = float(_model.ALPHA_STEP)
_RIGHTING_STEP = float(_model.RIGHTING_STEP)
_WINDAGE_CD = float(_model.WINDAGE_CD)
_WINDAGE_SIDE = float(_model.WINDAGE_SIDE_FRACTION)
_AERO_HEEL_C = float(_sails.ORC_AERO_HEEL_C)
_AERO_HEEL_REF = float(_sails.ORC_AERO_HEEL_REF)
_RE_MIN = float(hydro.RE_MIN)
_V_Q_FLOOR = float(hydro.V_Q_FLOOR)
_GAMMA_SLOPE = float(hydro.GAMMA_R_SLOPE)
_GAMMA_MAX = float(hydro.GAMMA_R_MAX)
_GAMMA_N = float(hydro.GAMMA_R_SMOOTH_ORDER)
_BETA_SMOOTH = float(np.deg2rad(0.5))   # hydro.keel_downwash_factor
_RAD2DEG = 180.0 / math.pi              # np.rad2deg(x) == x * (180 / pi)
_RHO_W = float(RHO_WATER)
_RHO_A = float(RHO_AIR)
_NU_W = float(NU_WATER)


class FastModel(NamedTuple):
    """One yacht flattened for the compiled kernels (see the module docstring)."""

    par: np.ndarray       #: (N_PAR,) scalars, indexed by the ``P_*`` constants
    plans: np.ndarray     #: (n_plans, 5, 181) CL, CD, z_CE, x_CE, H_E of each plan on AWA_GRID
    plan_ak: np.ndarray   #: (n_plans, 2) reference area A_REF [m2] and K_q of each plan
    hull: np.ndarray      #: (2, n_v, n_phi) hull resistance [N] and effective span [m] tables
    foils: np.ndarray     #: (4, n_alpha) keel CL, keel CD_sep, rudder CL, rudder CD_sep on ALPHA_GRID
    righting: np.ndarray  #: (n_heel,) righting moment on RIGHTING_GRID [N m]


class FastLoads(NamedTuple):
    """The loads of :func:`loads_fast` (the first six fields of :class:`racelab.physics.forces.Loads`)."""

    X: np.ndarray
    Y: np.ndarray
    K: np.ndarray
    N: np.ndarray
    aws: np.ndarray
    awa: np.ndarray


def _c(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def pack(p: DynamicModel) -> FastModel:
    """Flatten a :class:`~racelab.physics.dynamics.DynamicModel` (one yacht) into a :class:`FastModel`."""
    m = p.forces
    if np.ndim(m.lwl) != 0:
        raise ValueError("pack() takes the model of one yacht, not a stacked fleet (stack_models)")
    f = float
    par = np.zeros(N_PAR)
    par[P_V_STEP] = f(m.tab_v_step)
    par[P_MAST_H] = f(m.mast_height)
    par[P_TWIST] = f(m.twist)
    par[P_BOA] = f(m.boa)
    par[P_LOA] = f(m.loa)
    par[P_FREEBOARD] = f(m.freeboard)
    par[P_K_AREA], par[P_K_CHORD], par[P_K_FF] = f(m.k_area), f(m.k_chord), f(m.k_ff)
    par[P_K_X], par[P_K_DEPTH] = f(m.k_x), f(m.k_depth)
    par[P_R_AREA], par[P_R_CHORD], par[P_R_FF] = f(m.r_area), f(m.r_chord), f(m.r_ff)
    par[P_R_X], par[P_R_DEPTH] = f(m.r_x), f(m.r_depth)
    # exactly the reference's two operands of munk_moment: m_y - 0.05 * mass
    par[P_MUNK_DM] = f(canoe_sway_added_mass(m.tc, m.lwl, m.cp) - 0.05 * m.mass)
    par[P_MASS], par[P_M_X], par[P_M_Y] = p.mass, p.m_x, p.m_y
    par[P_I_XX], par[P_I_ZZ] = p.i_xx, p.i_zz
    par[P_K_PP], par[P_N_RR], par[P_Z_G] = p.k_pp, p.n_rr, p.z_g
    plans = _c(np.stack([m.plan_cl, m.plan_cd, m.plan_zce, m.plan_xce, m.plan_heff], axis=1))
    plan_ak = _c(np.stack([m.plan_area, m.plan_kq], axis=1))
    hull = _c(np.stack([m.tab_r_hull, m.tab_te]))
    foils = _c(np.stack([m.tab_k_cl, m.tab_k_cds, m.tab_r_cl, m.tab_r_cds]))
    return FastModel(par=par, plans=plans, plan_ak=plan_ak, hull=hull, foils=foils, righting=_c(m.tab_righting))


# ==================================================================================================
# scalar kernels (one boat, one evaluation)
# ==================================================================================================

@_kernel()
def _abs_angle(a):
    """sails._abs_angle: |wrap_pi(a)| in [0, pi]."""
    a = abs(a)
    if a > _PI:
        a = abs((a + _PI) % _TWO_PI - _PI)
    return a


@_kernel()
def _apparent_wind(tws, ctwa, stwa, u, v):
    """sails.apparent_wind with cos/sin(twa) precomputed (identical values)."""
    xf = tws * ctwa + u
    yf = tws * stwa + v
    aws = math.sqrt(xf * xf + yf * yf)      # = hypot(xf, yf) to round-off, 8x cheaper
    awa = math.atan2(yf, xf)
    if awa <= -_PI:
        awa = _PI
    return aws, awa


@_kernel()
def _plan_lookup(plans, plan, k, awa):
    """model.plan_table_lookup of plane ``k`` of one plan at |awa|."""
    x = min(max(abs(awa), 0.0), _PI) / _AWA_STEP
    i = min(int(x), _N_AWA - 2)
    w = x - i
    return plans[plan, k, i] * (1.0 - w) + plans[plan, k, i + 1] * w


@_kernel()
def _lerp(table, x0, dx, x):
    """model.lerp_uniform of a 1-D table (a row of ``foils`` or ``righting``)."""
    t = min(max((x - x0) / dx, 0.0), table.size - 1.000001)
    i = int(t)
    w = t - i
    return table[i] * (1.0 - w) + table[i + 1] * w


@_kernel()
def _hull_lookup(hull, k, v_step, speed, phi, extend_quadratic):
    """model.hull_table_lookup of plane ``k`` of ``hull``."""
    n_v = hull.shape[1]
    n_p = hull.shape[2]
    s = speed / v_step
    sc = min(s, n_v - 1.000001)
    i = int(sc)
    a = sc - i
    t = min(abs(phi) / _PHI_STEP, n_p - 1.000001)
    j = int(t)
    b = t - j
    out = ((hull[k, i, j] * (1.0 - b) + hull[k, i, j + 1] * b) * (1.0 - a)
           + (hull[k, i + 1, j] * (1.0 - b) + hull[k, i + 1, j + 1] * b) * a)
    if extend_quadratic and s > n_v - 1:
        out = out * (s / (n_v - 1)) ** 2
    return out


@_kernel()
def _frictional_resistance(speed, wetted_area, length, form_factor):
    """hydro.frictional_resistance (ITTC-57 with the Reynolds-number floor)."""
    re = max(abs(speed) * length / _NU_W, _RE_MIN)
    cf = 0.075 / (math.log10(re) - 2.0) ** 2
    return form_factor * cf * 0.5 * _RHO_W * speed ** 2 * wetted_area


@_kernel()
def _keel_downwash_factor(beta):
    """hydro.keel_downwash_factor (smooth |beta|, p-norm smooth minimum)."""
    x = _GAMMA_SLOPE * ((beta * math.tanh(beta / _BETA_SMOOTH)) * _RAD2DEG)
    if _GAMMA_N == 8.0:   # y**8 and z**(1/8) by squarings and square roots: equal to round-off, 4x cheaper
        y = x / _GAMMA_MAX
        y = y * y
        y = y * y
        return x / math.sqrt(math.sqrt(math.sqrt(1.0 + y * y)))
    return x / (1.0 + (x / _GAMMA_MAX) ** _GAMMA_N) ** (1.0 / _GAMMA_N)


@_kernel()
def _loads(fm, u, v, phi, p, r, tws, twa, delta, reef, flat, twist, plan):
    """:func:`racelab.physics.forces.forces` for one condition -> (X, Y, K, N, aws, awa).

    Same arguments and units as the reference (scalars; ``plan`` an int, ``twist`` a float).
    """
    par = fm.par
    plans = fm.plans
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    ctwa = math.cos(twa)
    stwa = math.sin(twa)

    # --- sails -----------------------------------------------------------------------------------
    aws0, awa0 = _apparent_wind(tws, ctwa, stwa, u, v)
    z_opt = _plan_lookup(plans, plan, T_ZCE, awa0)
    x_ce = _plan_lookup(plans, plan, T_XCE, awa0)
    z_ce = z_opt * reef * (1.0 - twist)                                     # eq. (10)
    aws, awa = _apparent_wind(tws, ctwa, stwa, u, v + r * x_ce + p * z_ce)
    # heeled apparent wind at ORC's aerodynamic heel (sails.orc_aero_heel)
    a_phi = abs(phi)
    phi_up = min(a_phi, 0.5 * (a_phi + _AERO_HEEL_C * (a_phi / _AERO_HEEL_REF) ** 2))
    s_e = math.sin(awa) * math.cos(phi_up)
    c_e = math.cos(awa)
    awa_e = math.atan2(s_e, c_e)
    h_e = math.sqrt(c_e * c_e + s_e * s_e)
    aws_e = aws * h_e
    cl_x = _plan_lookup(plans, plan, T_CL, awa_e)
    cd_p = _plan_lookup(plans, plan, T_CD, awa_e)
    area = fm.plan_ak[plan, 0]
    kq = fm.plan_ak[plan, 1]
    a_e = _abs_angle(awa_e)
    # effective rig height, the plan's ORC 2013 table (model.plan_effective_height)
    h_eff = _plan_lookup(plans, plan, T_HEFF, awa_e) * (1.0 - twist)
    # trimmed coefficients, eqs. (8)-(9)
    r2 = reef * reef
    clr = reef * flat * cl_x
    cl = r2 * flat * cl_x
    cd = r2 * cd_p + kq * clr ** 2 + area * clr ** 2 / (_PI * (h_eff * h_eff))
    q_a = 0.5 * _RHO_A * aws_e ** 2
    lift = q_a * area * cl
    if _WINDAGE_SIDE != 0.0:
        sw = math.sin(awa_e)
        side_w = _WINDAGE_SIDE * sw * sw * (par[P_LOA] - par[P_BOA])
    else:
        side_w = 0.0
    drag = q_a * (area * cd + _WINDAGE_CD * par[P_FREEBOARD] * (par[P_BOA] + side_w))
    # sail force components (a_e = |awa_e|; awa_e from atan2 lies in [-pi, pi])
    if a_e < _PI:
        sgn = math.copysign(1.0, awa_e) if awa_e != 0.0 else 0.0   # sign(sin(awa_e)), |awa_e| < pi
    else:
        sgn = 1.0
    if h_e > 0.0:         # cos|awa_e|, sin|awa_e| from the atan2 operands (equal to round-off)
        c_a = c_e / h_e
        s_a = abs(s_e) / h_e
    else:
        c_a = math.cos(a_e)
        s_a = math.sin(a_e)
    fx_s = lift * s_a - drag * c_a
    fn_s = -sgn * (lift * c_a + drag * s_a)
    X_S = fx_s
    Y_S = fn_s * cphi
    K_S = fn_s * z_ce
    N_S = x_ce * Y_S - (z_ce * sphi) * X_S

    # --- hull --------------------------------------------------------------------------------------
    v_step = par[P_V_STEP]
    hull = fm.hull
    speed = math.sqrt(u * u + v * v)
    beta = math.atan2(-v, u)
    if speed > 0.0:       # cos, sin of atan2(-v, u) (equal to round-off)
        cb = u / speed
        sb = -v / speed
    else:
        cb = math.cos(beta)
        sb = math.sin(beta)
    r_tab = _hull_lookup(hull, 0, v_step, speed, phi, True)

    # --- keel ----------------------------------------------------------------------------------------
    foils = fm.foils
    k_area = par[P_K_AREA]
    v_n = v * cphi
    alpha_k = math.atan2(-v_n, u)
    vk2 = u * u + v_n * v_n
    qk = 0.5 * _RHO_W * vk2
    vk = math.sqrt(vk2)
    lift_k = qk * k_area * _lerp(foils[F_K_CL], -_PI, _ALPHA_STEP, alpha_k)
    drag_k = _frictional_resistance(vk, 2.0 * k_area, par[P_K_CHORD], par[P_K_FF]) + \
        qk * k_area * _lerp(foils[F_K_CDS], -_PI, _ALPHA_STEP, alpha_k)
    if vk > 0.0:          # cos, sin of atan2(-v_n, u)
        ca = u / vk
        sa = -v_n / vk
    else:
        ca = math.cos(alpha_k)
        sa = math.sin(alpha_k)
    fx_k = lift_k * sa - drag_k * ca
    fn_k = lift_k * ca + drag_k * sa

    # --- rudder ----------------------------------------------------------------------------------------
    r_area = par[P_R_AREA]
    r_x = par[P_R_X]
    vr = v * cphi + (r * cphi) * r_x
    speed_r = math.sqrt(u * u + vr * vr)
    beta_r = math.atan2(-vr, u)
    inflow_r = _keel_downwash_factor(beta) * beta_r
    alpha_r = inflow_r - delta
    qr = 0.5 * _RHO_W * speed_r ** 2
    alpha_r = (alpha_r + _PI) % _TWO_PI - _PI
    lift_r = qr * r_area * _lerp(foils[F_R_CL], -_PI, _ALPHA_STEP, alpha_r)
    drag_r = _frictional_resistance(speed_r, 2.0 * r_area, par[P_R_CHORD], par[P_R_FF]) + \
        qr * r_area * _lerp(foils[F_R_CDS], -_PI, _ALPHA_STEP, alpha_r)
    ci = math.cos(inflow_r)
    si = math.sin(inflow_r)
    fx_r = lift_r * si - drag_r * ci
    fn_r = lift_r * ci + drag_r * si

    # --- induced resistance ---------------------------------------------------------------------------
    side = lift_k + lift_r
    te = max(_hull_lookup(hull, 1, v_step, speed, phi, False), 1e-3)
    q_i = 0.5 * _RHO_W * (speed ** 2 + _V_Q_FLOOR ** 2)
    r_ind = side ** 2 / (_PI * te ** 2 * q_i)
    r_along = r_tab + r_ind
    X_H = -r_along * cb
    Y_H = r_along * sb

    # --- totals --------------------------------------------------------------------------------------
    righting = _lerp(fm.righting, -0.5 * _PI, _RIGHTING_STEP, phi)
    k_depth = par[P_K_DEPTH]
    r_depth = par[P_R_DEPTH]
    X = X_S + X_H + fx_k + fx_r
    Y = Y_S + Y_H + (fn_k + fn_r) * cphi
    K = K_S - fn_k * k_depth - fn_r * r_depth + righting
    N = (N_S + par[P_K_X] * fn_k * cphi + r_x * fn_r * cphi
         + (k_depth * sphi) * fx_k + (r_depth * sphi) * fx_r
         + -par[P_MUNK_DM] * u * v)
    return X, Y, K, N, aws, awa


@_kernel()
def _deriv_s(fm, psi, phi, u, v, p, r, delta, reef, flat, twist, plan, tws, twd):
    """dynamics.derivatives for one boat on scalars -> the 8 derivatives (the hot path of _rk4)."""
    par = fm.par
    twa = (twd - psi + _PI) % _TWO_PI - _PI
    X, Y, K, N, _, _ = _loads(fm, u, v, phi, p, r, tws, twa, delta, reef, flat, twist, plan)
    mx = par[P_MASS] + par[P_M_X]
    my = par[P_MASS] + par[P_M_Y]
    s = math.sin(psi)
    c = math.cos(psi)
    return (u * s + v * c, u * c - v * s, r, p,
            (X + my * v * r) / mx,
            (Y - mx * u * r) / my,
            (K - par[P_Z_G] * Y - par[P_K_PP] * p * abs(p)) / par[P_I_XX],
            (N - par[P_N_RR] * r * abs(r)) / par[P_I_ZZ])


@_kernel()
def _deriv(fm, x, ctl, wind):
    """dynamics.derivatives for one boat: x (8,), ctl = (delta, reef, flat, twist, plan), wind = (tws, twd)."""
    d = _deriv_s(fm, x[2], x[3], x[4], x[5], x[6], x[7], ctl[0], ctl[1], ctl[2], ctl[3], ctl[4],
                 wind[0], wind[1])
    out = np.empty(8)
    for k in range(8):
        out[k] = d[k]
    return out


@_kernel()
def _rk4_s(fm, x0, x1, x2, x3, x4, x5, x6, x7, delta, reef, flat, twist, plan, tws, twd, dt):
    """dynamics.rk4_step on the 8 state scalars (same operation order as the NumPy expression)."""
    h = 0.5 * dt
    a = _deriv_s(fm, x2, x3, x4, x5, x6, x7, delta, reef, flat, twist, plan, tws, twd)
    b = _deriv_s(fm, x2 + h * a[2], x3 + h * a[3], x4 + h * a[4], x5 + h * a[5], x6 + h * a[6],
                 x7 + h * a[7], delta, reef, flat, twist, plan, tws, twd)
    c = _deriv_s(fm, x2 + h * b[2], x3 + h * b[3], x4 + h * b[4], x5 + h * b[5], x6 + h * b[6],
                 x7 + h * b[7], delta, reef, flat, twist, plan, tws, twd)
    d = _deriv_s(fm, x2 + dt * c[2], x3 + dt * c[3], x4 + dt * c[4], x5 + dt * c[5], x6 + dt * c[6],
                 x7 + dt * c[7], delta, reef, flat, twist, plan, tws, twd)
    w = dt / 6.0
    return (x0 + w * (a[0] + 2.0 * b[0] + 2.0 * c[0] + d[0]),
            x1 + w * (a[1] + 2.0 * b[1] + 2.0 * c[1] + d[1]),
            x2 + w * (a[2] + 2.0 * b[2] + 2.0 * c[2] + d[2]),
            x3 + w * (a[3] + 2.0 * b[3] + 2.0 * c[3] + d[3]),
            x4 + w * (a[4] + 2.0 * b[4] + 2.0 * c[4] + d[4]),
            x5 + w * (a[5] + 2.0 * b[5] + 2.0 * c[5] + d[5]),
            x6 + w * (a[6] + 2.0 * b[6] + 2.0 * c[6] + d[6]),
            x7 + w * (a[7] + 2.0 * b[7] + 2.0 * c[7] + d[7]))


@_kernel()
def _rk4(fm, x, ctl, wind, dt):
    """One RK4 step of one boat: x (8,) -> x_new (8,); ctl, wind tuples as in :func:`_deriv`."""
    y = _rk4_s(fm, x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], ctl[0], ctl[1], ctl[2], ctl[3],
               ctl[4], wind[0], wind[1], dt)
    out = np.empty(8)
    for k in range(8):
        out[k] = y[k]
    return out


# ==================================================================================================
# fleet kernels
# ==================================================================================================

@_kernel()
def _check(fm, twist, plan):
    n_plans = fm.plans.shape[0]
    for i in range(plan.size):
        if plan[i] < 0 or plan[i] >= n_plans:
            raise IndexError("plan index out of range")
        if twist[i] < 0.0 or twist[i] >= 1.0:
            raise ValueError("twist must lie in [0, 1) (t = 0 is the untwisted reference)")


# A serial and a ``parallel=True`` driver of each fleet loop (two compiled functions rather than one with
# a switch: opening a parallel region costs more than stepping a small fleet; see PARALLEL_MIN_BOATS).
# The loop bodies are written out twice: a shared per-boat function called from the serial loop costs 5 %
# (its 15 array arguments are passed and reference-counted per boat).

@_kernel()
def _loads_serial(par, plans, plan_ak, hull, foils, righting, u, v, phi, p, r, tws, twa, delta, reef, flat,
                  twist, plan, out):
    fm = FastModel(par, plans, plan_ak, hull, foils, righting)
    _check(fm, twist, plan)
    for i in range(u.size):
        ld = _loads(fm, u[i], v[i], phi[i], p[i], r[i], tws[i], twa[i], delta[i], reef[i], flat[i],
                    twist[i], plan[i])
        for k in range(6):
            out[k, i] = ld[k]


@_kernel(parallel=True)
def _loads_parallel(par, plans, plan_ak, hull, foils, righting, u, v, phi, p, r, tws, twa, delta, reef, flat,
                    twist, plan, out):
    fm = FastModel(par, plans, plan_ak, hull, foils, righting)
    _check(fm, twist, plan)
    for i in prange(u.size):
        ld = _loads(fm, u[i], v[i], phi[i], p[i], r[i], tws[i], twa[i], delta[i], reef[i], flat[i],
                    twist[i], plan[i])
        for k in range(6):
            out[k, i] = ld[k]


@_kernel()
def _apparent_serial(par, plans, plan_ak, hull, foils, righting, x, delta, reef, flat, twist, plan, tws, twd,
                     aws, awa):
    fm = FastModel(par, plans, plan_ak, hull, foils, righting)
    _check(fm, twist, plan)
    for i in range(x.shape[0]):
        twa = (twd[i] - x[i, 2] + np.pi) % (2.0 * np.pi) - np.pi
        ld = _loads(fm, x[i, 4], x[i, 5], x[i, 3], x[i, 6], x[i, 7], tws[i], twa, delta[i], reef[i], flat[i],
                    twist[i], plan[i])
        aws[i] = ld[4]
        awa[i] = ld[5]


@_kernel()
def _rk4_serial(par, plans, plan_ak, hull, foils, righting, x, delta, reef, flat, twist, plan, tws, twd, dt,
                out):
    fm = FastModel(par, plans, plan_ak, hull, foils, righting)
    _check(fm, twist, plan)
    for i in range(x.shape[0]):
        y = _rk4_s(fm, x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], x[i, 5], x[i, 6], x[i, 7],
                   delta[i], reef[i], flat[i], twist[i], plan[i], tws[i], twd[i], dt)
        for k in range(8):
            out[i, k] = y[k]


@_kernel(parallel=True)
def _rk4_parallel(par, plans, plan_ak, hull, foils, righting, x, delta, reef, flat, twist, plan, tws, twd, dt,
                  out):
    fm = FastModel(par, plans, plan_ak, hull, foils, righting)
    _check(fm, twist, plan)
    for i in prange(x.shape[0]):
        y = _rk4_s(fm, x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], x[i, 5], x[i, 6], x[i, 7],
                   delta[i], reef[i], flat[i], twist[i], plan[i], tws[i], twd[i], dt)
        for k in range(8):
            out[i, k] = y[k]


@_kernel()
def _integrate_one(fm, i, x0, delta, reef, flat, twist, plan, tws, twd, dt, n_steps, traj):
    """Step boat i n_steps times; traj (n_steps + 1, N, 8) if recording, else (1, N, 8) (final state)."""
    record = traj.shape[0] > 1
    s0, s1, s2, s3 = x0[i, 0], x0[i, 1], x0[i, 2], x0[i, 3]
    s4, s5, s6, s7 = x0[i, 4], x0[i, 5], x0[i, 6], x0[i, 7]
    for n in range(n_steps):
        s0, s1, s2, s3, s4, s5, s6, s7 = _rk4_s(fm, s0, s1, s2, s3, s4, s5, s6, s7, delta[i], reef[i],
                                                flat[i], twist[i], plan[i], tws[i], twd[i], dt)
        if record:
            row = traj[n + 1, i]
            row[0], row[1], row[2], row[3] = s0, s1, s2, s3
            row[4], row[5], row[6], row[7] = s4, s5, s6, s7
    if record:
        for k in range(8):
            traj[0, i, k] = x0[i, k]
    else:
        row = traj[0, i]
        row[0], row[1], row[2], row[3] = s0, s1, s2, s3
        row[4], row[5], row[6], row[7] = s4, s5, s6, s7


@_kernel()
def _integrate_serial(par, plans, plan_ak, hull, foils, righting, x0, delta, reef, flat, twist, plan, tws, twd,
                      dt, n_steps, traj):
    fm = FastModel(par, plans, plan_ak, hull, foils, righting)
    _check(fm, twist, plan)
    for i in range(x0.shape[0]):
        _integrate_one(fm, i, x0, delta, reef, flat, twist, plan, tws, twd, dt, n_steps, traj)


@_kernel(parallel=True)
def _integrate_parallel(par, plans, plan_ak, hull, foils, righting, x0, delta, reef, flat, twist, plan, tws,
                        twd, dt, n_steps, traj):
    fm = FastModel(par, plans, plan_ak, hull, foils, righting)
    _check(fm, twist, plan)
    for i in prange(x0.shape[0]):
        _integrate_one(fm, i, x0, delta, reef, flat, twist, plan, tws, twd, dt, n_steps, traj)


# ==================================================================================================
# public vectorised API
# ==================================================================================================

def _f1(a, n: int) -> np.ndarray:
    """``a`` as a writable, contiguous float64 vector of length n (no copy when it already is one).

    Always writable: numba types read-only arrays (what ``np.broadcast_to`` returns) differently,
    and a second signature would mean a second compilation.
    """
    if (type(a) is np.ndarray and a.dtype == np.float64 and a.shape == (n,) and a.flags.c_contiguous
            and a.flags.writeable):
        return a
    out = np.empty(n)
    out[...] = a
    return out


def _i1(a, n: int) -> np.ndarray:
    if (type(a) is np.ndarray and a.dtype == np.int64 and a.shape == (n,) and a.flags.c_contiguous
            and a.flags.writeable):
        return a
    out = np.empty(n, dtype=np.int64)
    out[...] = a
    return out


def _twist(fm: FastModel, twist, n: int) -> np.ndarray:
    return _f1(fm.par[P_TWIST] if twist is None else twist, n)


def _states(x) -> tuple[np.ndarray, bool]:
    """``x`` (8,) or (N, 8) as a writable C-contiguous (N, 8) float64 array, and whether it was (8,)."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim not in (1, 2) or x.shape[-1] != N_STATE:
        raise ValueError(f"states must have shape (8,) or (N, 8), got {x.shape}")
    x2 = x.reshape(-1, N_STATE)
    if not (x2.flags.c_contiguous and x2.flags.writeable):
        x2 = x2.copy()
    return x2, x.ndim == 1


def _use_parallel(parallel, n: int) -> bool:
    use = COMPILED and (n >= PARALLEL_MIN_BOATS if parallel is None else bool(parallel))
    if use:
        # probed once per process here (a call per step must not wait 20 ms every few seconds: the paced
        # helm loop); the compiled fleet loop re-probes at each run's start
        threads_for_run(True, max_age=math.inf)
    return use


def loads_fast(fm: FastModel, *, u, v, phi, tws, twa, delta=0.0, p=0.0, r=0.0, reef=1.0, flat=1.0,
               twist=None, plan=0, parallel: bool | None = None) -> FastLoads:
    """Compiled :func:`racelab.physics.forces.forces`: X, Y, K, N, aws, awa, same keywords and units.

    The inputs broadcast against each other (any shape); every output has the broadcast shape.
    ``twist=None`` is the rig's twist. ``parallel``: None chooses by size (:data:`PARALLEL_MIN_BOATS`).
    """
    args = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in
                                 (u, v, phi, p, r, tws, twa, delta, reef, flat,
                                  fm.par[P_TWIST] if twist is None else twist)),
                               np.asarray(plan, dtype=np.int64))
    shape = args[0].shape
    flat_args = [a.ravel().copy() for a in args]             # contiguous and writable (see _f1)
    n = flat_args[0].size
    out = np.empty((6, n))
    kernel = _loads_parallel if _use_parallel(parallel, n) else _loads_serial
    kernel(*fm, *flat_args, out)
    return FastLoads(*(o.reshape(shape) for o in out))


def apparent_fast(fm: FastModel, x, delta, reef, flat, twist, plan, tws, twd, aws=None, awa=None):
    """Apparent wind (aws [m/s], awa [rad]) of a fleet from its states (N, 8) and actuators, as
    :func:`loads_fast` gives them, without its broadcasting: every argument an (N,) array (``plan``
    int64), ``twa = wrap_pi(twd - heading)`` computed inside. The fleet engine calls it every step.
    """
    x2, _ = _states(x)
    n = x2.shape[0]
    aws = np.empty(n) if aws is None else aws
    awa = np.empty(n) if awa is None else awa
    _apparent_serial(*fm, x2, _f1(delta, n), _f1(reef, n), _f1(flat, n),
                     _f1(fm.par[P_TWIST] if twist is None else twist, n), _i1(plan, n), _f1(tws, n), _f1(twd, n),
                     aws, awa)
    return aws, awa


def rk4_step_fast(fm: FastModel, x, delta, reef, flat, twist, plan, tws, twd, dt: float, *, out=None,
                  parallel: bool | None = None) -> np.ndarray:
    """One RK4 step of a fleet (compiled :func:`racelab.physics.dynamics.rk4_step`).

    Parameters
    ----------
    fm : FastModel
        :func:`pack` of the yacht every boat sails.
    x : ndarray, shape (N, 8) or (8,)
        States, indexed by :class:`racelab.physics.dynamics.S`.
    delta, reef, flat : float or ndarray, shape (N,)
        Rudder [rad] and sail trim [-], held over the step.
    twist : float, ndarray (N,) or None
        Twist [-]; None is the rig's.
    plan : int or ndarray of int, shape (N,)
        Sail plan index.
    tws, twd : float or ndarray, shape (N,)
        True wind speed [m/s] and the direction it blows FROM [rad].
    dt : float
        Step [s].
    out : ndarray, shape (N, 8), optional
        Where to write the result (C-contiguous float64, not ``x`` itself).
    parallel : bool, optional
        Spread the boats over numba's threads; None: when N >= :data:`PARALLEL_MIN_BOATS`. The result
        is bit-identical either way.

    Returns
    -------
    ndarray, shape of ``x``
    """
    x2, single = _states(x)
    n = x2.shape[0]
    if out is None:
        out = np.empty_like(x2)
    elif (out is x or np.shares_memory(out, x2) or out.shape != x2.shape or out.dtype != np.float64
          or not out.flags.c_contiguous or not out.flags.writeable):
        raise ValueError("out must be a separate, writable, C-contiguous float64 array of shape (N, 8)")
    kernel = _rk4_parallel if _use_parallel(parallel, n) else _rk4_serial
    kernel(*fm, x2, _f1(delta, n), _f1(reef, n), _f1(flat, n), _twist(fm, twist, n), _i1(plan, n),
           _f1(tws, n), _f1(twd, n), float(dt), out)
    return out[0] if single else out


def integrate_fixed_controls(fm: FastModel, x0, ctl: Controls, wind: Wind, dt: float, n_steps: int,
                             record: bool = False, *, parallel: bool | None = None) -> np.ndarray:
    """Step one boat (x0 (8,)) or a fleet (x0 (N, 8)) ``n_steps`` RK4 steps at fixed controls and wind.

    The whole loop runs compiled, no Python per step (for benchmarks and open-loop tests); it gives
    exactly what ``n_steps`` calls of :func:`rk4_step_fast` give.

    Returns
    -------
    ndarray
        The final state, shape of ``x0``; with ``record=True`` the trajectory including ``x0``,
        shape ``(n_steps + 1,) + x0.shape``.
    """
    x2, single = _states(x0)
    n = x2.shape[0]
    n_steps = int(n_steps)
    if n_steps < 0:
        raise ValueError("n_steps must be >= 0")
    traj = np.empty((n_steps + 1 if record and n_steps > 0 else 1, n, N_STATE))
    kernel = _integrate_parallel if _use_parallel(parallel, n) else _integrate_serial
    kernel(*fm, x2, _f1(ctl.delta, n), _f1(ctl.reef, n), _f1(ctl.flat, n), _twist(fm, ctl.twist, n),
           _i1(ctl.plan, n), _f1(wind.tws, n), _f1(wind.twd, n), float(dt), n_steps, traj)
    if record:
        return traj[:, 0] if single else traj
    return traj[0, 0] if single else traj[0]


def _dummy_model() -> FastModel:
    """A tiny, physically meaningless FastModel with the types of a real one (for :func:`warmup`)."""
    par = np.ones(N_PAR)
    par[P_TWIST] = 0.0
    plans = np.zeros((1, N_PLAN_PLANES, _N_AWA))
    plans[:, T_HEFF] = 1.0
    return FastModel(par=par, plans=plans, plan_ak=np.ones((1, 2)), hull=np.ones((2, 3, 3)),
                     foils=np.zeros((4, 5)), righting=np.zeros(3))


def warmup(fm: FastModel | None = None) -> float:
    """Compile (or load from numba's cache) every public kernel, serial and parallel; returns the seconds.

    Compilation depends on the argument types only, so any model (default: a dummy one) will do.
    """
    import time

    t0 = time.perf_counter()
    fm = _dummy_model() if fm is None else fm
    x = np.array([[0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0]])
    for par in (False, True):
        rk4_step_fast(fm, x, 0.0, 1.0, 1.0, None, 0, 5.0, 0.5, 0.1, parallel=par)
        integrate_fixed_controls(fm, x, Controls(), Wind(5.0, 0.5), 0.1, 2, parallel=par)
        loads_fast(fm, u=2.0, v=0.0, phi=0.0, tws=5.0, twa=0.5, parallel=par)
    return time.perf_counter() - t0
