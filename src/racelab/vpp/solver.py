r"""Steady-state equilibrium and trim optimisation (the VPP core), vectorised over conditions.

For each condition (TWS, TWA, sail plan, reef, flat) :func:`solve_equilibrium` finds the state
x = (u, v, phi, delta) at which surge force, side force, roll moment and yaw moment all vanish
(MODEL.md section 5) with a damped Newton method whose Jacobian comes from forward differences,
evaluated for every condition and every probe in one broadcast call of
:func:`racelab.physics.forces.forces`. :func:`optimise_trim` maximises boat speed over flat and reef
within the crew limits by golden-section search (flat first at full sail, then reef at that flat,
then flat again), warm-starting every Newton solve from the last one, and picks the fastest plan.

Wind-angle reference (``wind_ref``). The force model takes the true wind angle relative to the
*heading* (the bow), which is what the dynamic model and the crew measure. A VPP polar is
conventionally parametrised by the true wind angle relative to the *course through the water*
(the direction of the boat's velocity), and reports the speed along that course: the ORC VPP [1]
and WinVPP polars are, and so is the textbook VPP of Larsson & Eliasson [2] (leeway is the angle
between heading and course, solved for). With ``wind_ref="course"`` the given ``twa`` is that
course angle and the forces see the heading angle

.. math:: TWA_{heading} = TWA_{course} - \beta, \qquad \beta = \operatorname{atan2}(-v, u)

(beta > 0 on starboard tack, where the boat drifts to port: the course lies further off the wind
than the heading). The Newton unknowns are unchanged; only the wind angle fed to the forces
depends on the state.

References
----------
.. [1] Offshore Racing Congress, "ORC VPP Documentation 2013," ORC, 2013, sec. 3 (the VPP solves for
   boat speed along the course at a given true wind angle; leeway is an unknown of the hydrodynamic
   equilibrium).
.. [2] L. Larsson and R. E. Eliasson, *Principles of Yacht Design*, 3rd ed. London, U.K.: Adlard
   Coles Nautical, 2007, ch. 4 (the velocity triangle: course, heading and leeway).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from racelab.physics.constants import G
from racelab.physics.forces import forces
from racelab.physics.model import ALPHA_GRID, YachtModel

# state indices of the VPP unknowns
IU, IV, IPHI, IDELTA = 0, 1, 2, 3
_FD_STEP = np.array([1e-5, 1e-6, 1e-6, 1e-6])       # forward-difference steps [m/s, m/s, rad, rad]
_GOLD = (np.sqrt(5.0) - 1.0) / 2.0
#: accepted values of ``wind_ref``: the true wind angle is measured from the heading or the course
WIND_REFS = ("heading", "course")


class Equilibrium(NamedTuple):
    x: np.ndarray          #: (..., 4) state u [m/s], v [m/s], phi [rad], delta [rad]
    converged: np.ndarray  #: (...) bool
    residual: np.ndarray   #: (...) scaled residual norm
    iterations: int


def _scales(m: YachtModel):
    w = float(m.mass) * G
    return np.array([0.001 * w, 0.001 * w, 0.001 * w * float(m.lwl) * 0.1, 0.001 * w * float(m.lwl) * 0.1])


def _check_wind_ref(wind_ref: str) -> None:
    if wind_ref not in WIND_REFS:
        raise ValueError(f"wind_ref must be one of {WIND_REFS}, got {wind_ref!r}")


def heading_twa(x, twa, wind_ref: str = "heading"):
    """True wind angle relative to the heading [rad] at state ``x`` (..., 4) for a ``twa`` given in
    ``wind_ref`` ("heading": unchanged; "course": ``twa - atan2(-v, u)``, see the module docstring)."""
    _check_wind_ref(wind_ref)
    if wind_ref == "heading":
        return twa
    return twa - np.arctan2(-x[..., IV], x[..., IU])


def residual(m: YachtModel, x, *, tws, twa, reef, flat, plan, twist=None, wind_ref: str = "heading"):
    """Scaled residual (X, Y, K, N) / scale at state ``x`` (..., 4)."""
    ld = forces(m, u=x[..., IU], v=x[..., IV], phi=x[..., IPHI], delta=x[..., IDELTA],
                tws=tws, twa=heading_twa(x, twa, wind_ref), reef=reef, flat=flat, plan=plan, twist=twist)
    return np.stack([ld.X, ld.Y, ld.K, ld.N], axis=-1) / _scales(m)


def initial_guess(m: YachtModel, tws, twa):
    """A starting state for Newton: a fraction of the wind speed capped near hull speed."""
    tws, twa = np.broadcast_arrays(np.asarray(tws, float), np.asarray(twa, float))
    s = np.where(twa >= 0, 1.0, -1.0)
    u = np.minimum(0.9 * tws + 0.3, 0.45 * np.sqrt(G * float(m.lwl)))
    up = np.clip(np.cos(twa), 0.0, 1.0)
    # never start upright: the crew's moment switches sides within a few degrees of phi = 0,
    # which makes dK/dphi very steep there (a Newton start at phi = 0 can stall)
    return np.stack([u, -s * (0.01 + 0.04 * up) * u, -s * (0.06 + 0.10 * up), s * 0.02 * up], axis=-1)


def solve_equilibrium(m: YachtModel, *, tws, twa, reef=1.0, flat=1.0, plan=0, twist=None,
                      x0=None, max_iter: int = 40, tol: float = 1e-6, retry: bool | None = None,
                      wind_ref: str = "heading") -> Equilibrium:
    """Solve X = Y = K = N = 0 for (u, v, phi, delta) at every condition (broadcast).

    Damped Newton with a forward-difference Jacobian and step limits, on the active set only:
    conditions that have converged drop out of the arrays, so late iterations cost little.

    Parameters
    ----------
    m : YachtModel
    tws, twa : array_like
        True wind speed [m/s] and angle [rad] (+ starboard tack).
    reef, flat, plan, twist : array_like
        Trim and sail plan index (broadcast with tws, twa).
    x0 : ndarray, optional
        Starting states (..., 4); default :func:`initial_guess`.
    tol : float
        Convergence threshold on the scaled residual norm (forces / 0.1 % of the weight).
    retry : bool, optional
        Restart failures from a slower and a faster first guess (default: when ``x0`` is not given).
    wind_ref : {"heading", "course"}
        What ``twa`` is measured from: the heading (the force model's angle) or the course through
        the water (the VPP convention; see the module docstring).

    Returns
    -------
    Equilibrium
    """
    _check_wind_ref(wind_ref)
    twist = m.twist if twist is None else twist
    retry = (x0 is None) if retry is None else retry
    tws, twa, reef, flat, plan, twist = np.broadcast_arrays(
        np.asarray(tws, float), np.asarray(twa, float), np.asarray(reef, float),
        np.asarray(flat, float), np.asarray(plan, np.intp), np.asarray(twist, float))
    shape = tws.shape
    cond = [a.ravel() for a in (tws, twa, reef, flat, plan, twist)]
    x = (initial_guess(m, tws, twa) if x0 is None else np.broadcast_to(x0, shape + (4,))).reshape(-1, 4).copy()
    scales = _scales(m)

    def res_at(xx, idx):
        c = [a[idx] for a in cond]
        ld = forces(m, u=xx[..., IU], v=xx[..., IV], phi=xx[..., IPHI], delta=xx[..., IDELTA],
                    tws=c[0], twa=heading_twa(xx, c[1], wind_ref), reef=c[2], flat=c[3], plan=c[4], twist=c[5])
        return np.stack([ld.X, ld.Y, ld.K, ld.N], axis=-1) / scales

    n = x.shape[0]
    allidx = np.arange(n)
    res = res_at(x, allidx)
    norm = np.sqrt(np.einsum("ij,ij->i", res, res))
    best = np.full(n, np.inf)
    stall = np.zeros(n, np.intp)
    limit = np.array([0.5, 0.3, 0.12, 0.06])
    steps = (np.eye(4) * _FD_STEP)[:, None, :]
    it = 0
    for it in range(1, max_iter + 1):
        act = np.nonzero((norm > tol) & (stall < 8))[0]
        if act.size == 0:
            break
        xa, ra, na = x[act], res[act], norm[act]
        probes = xa[None] + steps                                   # (4, na, 4)
        rp = res_at(probes, act[None, :])                           # (4, na, 4)
        jac = np.moveaxis((rp - ra[None]) / _FD_STEP[:, None, None], 0, -1)   # (na, 4 res, 4 x)
        jac = jac + np.eye(4) * 1e-12
        try:
            dx = -np.linalg.solve(jac, ra[..., None])[..., 0]
        except np.linalg.LinAlgError:
            dx = -np.linalg.lstsq(jac.reshape(-1, 4), ra.reshape(-1), rcond=None)[0].reshape(ra.shape)
        dx = np.where(np.isfinite(dx), dx, 0.0)
        dx *= np.min(np.minimum(1.0, limit / np.maximum(np.abs(dx), 1e-300)), axis=-1, keepdims=True)
        # backtracking on the subset whose residual grows
        xn = _bound(xa + dx)
        rn = res_at(xn, act)
        nn = np.sqrt(np.einsum("ij,ij->i", rn, rn))
        t = 1.0
        for _ in range(4):
            worse = np.nonzero(nn > na)[0]
            if worse.size == 0:
                break
            t *= 0.5
            xw = _bound(xa[worse] + t * dx[worse])
            rw = res_at(xw, act[worse])
            xn[worse], rn[worse] = xw, rw
            nn[worse] = np.sqrt(np.einsum("ij,ij->i", rw, rw))
        x[act], res[act], norm[act] = xn, rn, nn
        improved = nn < 0.9 * best[act]
        best[act] = np.minimum(best[act], nn)
        stall[act] = np.where(improved, 0, stall[act] + 1)
    ok = (norm <= 100 * tol) & np.all(np.isfinite(x), axis=-1) & (x[:, IU] > 0.021)
    if retry and not ok.all():
        # a second and third start for the failures: slower and faster than the first guess
        bad = np.nonzero(~ok)[0]
        for fac in (0.5, 1.6):
            if bad.size == 0:
                break
            c = [a[bad] for a in cond]
            xs = initial_guess(m, c[0], c[1])
            xs[:, IU] *= fac
            e = solve_equilibrium(m, tws=c[0], twa=c[1], reef=c[2], flat=c[3], plan=c[4], twist=c[5],
                                  x0=xs, max_iter=max_iter, tol=tol, retry=False, wind_ref=wind_ref)
            fixed = e.converged
            x[bad[fixed]], norm[bad[fixed]], ok[bad[fixed]] = e.x[fixed], e.residual[fixed], True
            bad = bad[~fixed]
    return Equilibrium(x=x.reshape(shape + (4,)), converged=ok.reshape(shape),
                       residual=norm.reshape(shape), iterations=it)


def _bound(x):
    x = x.copy()
    x[..., IU] = np.clip(x[..., IU], 0.02, 40.0)
    x[..., IV] = np.clip(x[..., IV], -5.0, 5.0)
    x[..., IPHI] = np.clip(x[..., IPHI], -1.4, 1.4)
    x[..., IDELTA] = np.clip(x[..., IDELTA], -0.6, 0.6)
    return x


class TrimResult(NamedTuple):
    x: np.ndarray          #: (..., 4) equilibrium state
    reef: np.ndarray
    flat: np.ndarray
    plan: np.ndarray       #: index of the fastest plan
    converged: np.ndarray
    speed: np.ndarray      #: u [m/s]


#: Speed penalty per radian of heel beyond the crew's limit [m/s/rad]: 3.5 m/s per degree, so the
#: limit is effectively hard wherever some trim can meet it, and the least-heeled trim wins where none can.
HEEL_PENALTY = 200.0


def keel_stall_angle(m: YachtModel) -> float:
    """Angle of attack of the keel's maximum lift, from its lift table [rad] (positive branch)."""
    pos = ALPHA_GRID >= 0.0
    return float(ALPHA_GRID[pos][np.argmax(np.asarray(m.tab_k_cl)[pos])])


def _objective(eq: Equilibrium, limits):
    """Speed minus the heel penalty; -inf where not converged or where the keel is stalled.

    ``limits`` = (max_heel, keel stall angle) [rad]. A state whose keel works past its stall angle
    (angle of attack atan2(-v cos(phi), u), as in :func:`racelab.physics.forces.forces`) is not a
    sailing state: Newton can land there from a poor start, crabbing at 30+ deg of leeway with the
    rudder hard over at a third of the speed, heeled so little that it passed for a light-air point.
    """
    max_heel, stall = limits
    u = eq.x[..., IU]
    over = np.maximum(np.abs(eq.x[..., IPHI]) - max_heel, 0.0)
    alpha_k = np.arctan2(-eq.x[..., IV] * np.cos(eq.x[..., IPHI]), u)
    sailable = eq.converged & (np.abs(alpha_k) <= stall)
    return np.where(sailable, u - HEEL_PENALTY * over, -np.inf)


def _golden(m, lo, hi, solve, limits, n_iter):
    """Vectorised golden-section maximisation of speed over one trim variable in [lo, hi]."""
    a, b = lo.copy(), hi.copy()
    c = b - _GOLD * (b - a)
    d = a + _GOLD * (b - a)
    ec, ed = solve(c, None), None
    ed = solve(d, ec.x)
    fc, fd = _objective(ec, limits), _objective(ed, limits)
    for _ in range(n_iter):
        left = fc >= fd              # maximum in [a, d]
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        # new interior point
        new = np.where(left, b - _GOLD * (b - a), a + _GOLD * (b - a))
        xs = np.where(left[..., None], ec.x, ed.x)
        en = solve(new, xs)
        fn = _objective(en, limits)
        # shift
        d_new = np.where(left, c, new)
        c_new = np.where(left, new, d)
        ed_x = np.where(left[..., None], ec.x, en.x)
        ec_x = np.where(left[..., None], en.x, ec.x)
        fd_new = np.where(left, fc, fn)
        fc_new = np.where(left, fn, fc)
        ed_conv = np.where(left, ec.converged, en.converged)
        ec_conv = np.where(left, en.converged, ec.converged)
        c, d, fc, fd = c_new, d_new, fc_new, fd_new
        ec = Equilibrium(ec_x, ec_conv, ec.residual, 0)
        ed = Equilibrium(ed_x, ed_conv, ed.residual, 0)
    best_left = fc >= fd
    return np.where(best_left, c, d), np.where(best_left[..., None], ec.x, ed.x)


def optimise_trim(m: YachtModel, *, tws, twa, max_heel: float = np.deg2rad(30.0),
                  n_iter: int = 7, light_heel: float = np.deg2rad(8.0),
                  grid_flat: int = 5, grid_reef: int = 4, wind_ref: str = "heading") -> TrimResult:
    """Fastest equilibrium over sail plans, flat and reef (crew limits from the rig).

    All plans are solved together on a leading axis. For each plan and condition: full sail first.
    Where its heel exceeds ``light_heel`` (or it has no equilibrium), flat and reef are searched
    jointly: a coarse grid of ``grid_flat`` x ``grid_reef`` trims over [flat_min, 1] x [reef_min, 1]
    is solved in one vectorised call, and the best grid trim is refined by golden-section search on
    the boat speed, flat within one grid step at that reef, then reef within one grid step at that
    flat. Heel beyond ``max_heel`` is penalised by :data:`HEEL_PENALTY`. In light air (full-sail heel
    below ``light_heel``) full power is taken as optimal: depowering there costs drive and saves
    little drag (tested). The fastest plan wins at each condition; plans whose sails do not draw at
    that angle (:data:`racelab.physics.model.PLAN_MIN_TWA`) are not tried. A state with the keel past
    its stall angle (:func:`keel_stall_angle`) is not sailable and never wins (see ``_objective``). ``wind_ref`` says whether
    ``twa`` is measured from the heading (default; what the crew's trim tables use) or from the
    course through the water (the polar's convention, see the module docstring).
    """
    _check_wind_ref(wind_ref)
    tws, twa = np.broadcast_arrays(np.asarray(tws, float), np.asarray(twa, float))
    shape = tws.shape
    npl = m.n_plans
    P = np.arange(npl).reshape((npl,) + (1,) * len(shape))
    T = np.broadcast_to(tws, (npl,) + shape)
    A = np.broadcast_to(twa, (npl,) + shape)
    PP = np.broadcast_to(P, T.shape)
    valid = np.abs(A) >= np.asarray(m.plan_min_twa).reshape(P.shape) - 1e-9
    fmin, rmin = float(m.flat_min), float(m.reef_min)

    limits = (max_heel, keel_stall_angle(m))
    full = solve_equilibrium(m, tws=T, twa=A, plan=P, wind_ref=wind_ref)
    obj_best = np.where(valid, _objective(full, limits), -np.inf)
    x_best = full.x.copy()
    conv = full.converged & valid
    flat = np.ones(T.shape)
    reef = np.ones(T.shape)
    need = valid & (~np.isfinite(obj_best) | (np.abs(full.x[..., IPHI]) > light_heel))
    if need.any():
        idx = np.nonzero(need)
        t_, a_, p_ = T[idx], A[idx], PP[idx]
        n = t_.size
        # coarse grid over (flat, reef), all trims in one call, each from the generic first guess
        # (a warm start from an overpowered full-sail state, heeled far past the limit, leads
        # Newton astray at the depowered trims)
        fl = np.linspace(fmin, 1.0, grid_flat)
        rl = np.linspace(rmin, 1.0, grid_reef) if rmin < 1.0 else np.ones(1)
        FG, RG = [g.reshape(-1, 1) for g in np.meshgrid(fl, rl, indexing="ij")]
        eg = solve_equilibrium(m, tws=t_[None], twa=a_[None], plan=p_[None], flat=FG, reef=RG, max_iter=30,
                               wind_ref=wind_ref)
        og = _objective(eg, limits)                           # (n_grid, n)
        kbest = np.argmax(og, axis=0)
        cols = np.arange(n)
        f0, r0 = FG[kbest, 0], RG[kbest, 0]
        xg = eg.x[kbest, cols]
        og_best = og[kbest, cols]
        df = (1.0 - fmin) / max(grid_flat - 1, 1)
        dr = (1.0 - rmin) / max(grid_reef - 1, 1)

        def solve_f(f, xs):
            return solve_equilibrium(m, tws=t_, twa=a_, plan=p_, reef=r0, flat=f,
                                     x0=xg if xs is None else xs, max_iter=15, wind_ref=wind_ref)

        f1, x1 = _golden(m, np.maximum(f0 - df, fmin), np.minimum(f0 + df, 1.0), solve_f, limits, n_iter)
        e1 = solve_f(f1, x1)
        o1 = _objective(e1, limits)
        keep1 = o1 >= og_best
        f_opt = np.where(keep1, f1, f0)
        x_opt = np.where(keep1[:, None], e1.x, xg)
        o_opt = np.maximum(o1, og_best)
        r_opt = r0.copy()
        if rmin < 1.0:
            def solve_r(r, xs):
                return solve_equilibrium(m, tws=t_, twa=a_, plan=p_, reef=r, flat=f_opt,
                                         x0=x_opt if xs is None else xs, max_iter=15, wind_ref=wind_ref)

            r2, x2 = _golden(m, np.maximum(r0 - dr, rmin), np.minimum(r0 + dr, 1.0), solve_r, limits, n_iter)
            e2 = solve_r(r2, x2)
            o2 = _objective(e2, limits)
            keep2 = o2 > o_opt
            r_opt = np.where(keep2, r2, r_opt)
            x_opt = np.where(keep2[:, None], e2.x, x_opt)
            o_opt = np.maximum(o2, o_opt)
        take = o_opt > obj_best[idx]
        flat[idx] = np.where(take, f_opt, 1.0)
        reef[idx] = np.where(take, r_opt, 1.0)
        x_best[idx] = np.where(take[:, None], x_opt, x_best[idx])
        conv[idx] = conv[idx] | (take & np.isfinite(o_opt))
        obj_best[idx] = np.maximum(obj_best[idx], o_opt)
    k = np.argmax(obj_best, axis=0)                       # fastest plan per condition
    pick = lambda a: np.take_along_axis(a, k[None], axis=0)[0]  # noqa: E731
    x = np.take_along_axis(x_best, k[None, ..., None], axis=0)[0]
    return TrimResult(x=x, reef=pick(reef), flat=pick(flat), plan=k.astype(np.intp),
                      converged=pick(conv) & np.isfinite(pick(obj_best)), speed=x[..., IU])
