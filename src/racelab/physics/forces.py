"""The force model shared by the VPP and the dynamic simulation.

One function, :func:`forces`, returns the surge, sway, roll and yaw loads
(X, Y, K, N) on a yacht for given motion, controls and wind. Every input broadcasts, so one call
evaluates one condition, a polar grid, or the stacked finite-difference probes of a Newton solver.
The VPP solves X = Y = K = N = 0 with p = r = 0; the 4-DoF equations of motion
(MODEL.md section 2, Masuyama et al. [1]) add inertia and damping to the same loads.

Decomposition (paper sections 3 and 6.2; MODEL.md sections 3-4)::

    X = X_H + X_K + X_R + X_S          hull, keel, rudder, sails (incl. windage)
    Y = Y_H + Y_K + Y_R + Y_S
    K = K_K + K_R + K_S + K_GZ         K_GZ = righting moment incl. crew
    N = N_H + N_K + N_R + N_S          N_H = Munk moment of the canoe body

Axes and signs are those of :mod:`racelab.physics`: horizontal body axes, x forward, y starboard,
heel phi > 0 starboard down, twa > 0 starboard tack, rudder delta > 0 yaws the bow to starboard.

Hull and appendage forces are computed in the heeled centreplane: the sway velocity normal to
the plane of the keel is v cos(phi), the force normal to that plane is F_n and its horizontal
component F_n cos(phi) (the vertical one is carried by buoyancy, Masuyama's assumption). Roll
moments are taken about the waterline on the centreline: a normal force F_n at distance d along the
heeled plane gives K = -F_n d below the water (appendages) and K = +F_n h above it (sails).

References
----------
.. [1] Y. Masuyama, T. Fukasawa, H. Sasagawa, "Tacking simulation of sailing yachts - numerical
   integration of equations of motion and application of neural network technique," 12th
   Chesapeake Sailing Yacht Symposium, 1995.
.. [2] J. M. J. Keuning, U. B. Sonnenberg, "Approximation of the hydrodynamic forces on a sailing
   yacht based on the 'Delft Systematic Yacht Hull Series'," 15th Int. Symp. on Yacht Design and
   Construction (HISWA), Amsterdam, 1998.
.. [3] "Including human performance in the dynamic
   model of a sailing yacht: a MATLAB-Simulink based tool" (the paper racelab re-implements).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from racelab.physics import hydro, sails
from racelab.physics.constants import RHO_AIR, RHO_WATER
from racelab.physics.model import (ALPHA_STEP, RIGHTING_STEP, YachtModel, hull_table_lookup, lerp_uniform,
                                   plan_table_at, plan_table_weights, windage_drag_area)


class Loads(NamedTuple):
    """Loads and the intermediate quantities worth recording (all arrays, SI, body axes)."""

    X: np.ndarray  #: surge force [N]
    Y: np.ndarray  #: sway force [N]
    K: np.ndarray  #: roll moment [N m]
    N: np.ndarray  #: yaw moment [N m]
    aws: np.ndarray  #: apparent wind speed at the centre of effort [m/s]
    awa: np.ndarray  #: apparent wind angle (unheeled, signed like twa) [rad]
    drive: np.ndarray  #: sail + windage force along x [N]
    sail_side: np.ndarray  #: sail force normal to the mast plane [N]
    resistance: np.ndarray  #: total hydrodynamic resistance along the boat velocity [N]
    induced: np.ndarray  #: induced resistance [N]
    side_force: np.ndarray  #: appendage lift normal to the heeled plane [N]
    righting: np.ndarray  #: righting moment incl. crew [N m]
    z_ce: np.ndarray  #: height of the sail centre of effort above the waterline [m]
    cl: np.ndarray  #: trimmed sail-plan lift coefficient [-]
    cd: np.ndarray  #: trimmed sail-plan drag coefficient [-]
    leeway: np.ndarray  #: leeway angle beta = atan2(-v, u) [rad]


def canoe_sway_added_mass(tc, lwl, cp, rho=RHO_WATER):
    r"""Low-frequency sway added mass of the canoe body by slender-body strip theory [kg].

    .. math:: m_{y,c} = \rho \frac{\pi}{2} \int T(x)^2 dx \approx \rho \frac{\pi}{2} T_c^2 L_{WL} C_P

    Notes
    -----
    Each section with its image in the (rigid, low-frequency) free surface is a flat plate of span
    2T, added mass rho pi T^2 per metre, half of which is below the water: rho pi T^2 / 2, the leading
    term of Clarke et al. [1]_. (MODEL.md's rho pi/4 int T^2 omits the image.) The section draft
    squared follows the sectional-area curve, whose mean is C_P times its maximum.

    References
    ----------
    .. [1] D. Clarke, P. Gedling, G. Hine, "The application of manoeuvring criteria in hull design
       using linear theory," Trans. RINA, vol. 125, pp. 45-68, 1983.
    """
    return rho * np.pi / 2.0 * tc**2 * lwl * cp


def munk_moment(u, v, m_y, m_x):
    """Munk (ideal-fluid) yaw moment of a body in sideslip [N m].

    .. math:: N_M = -(m_y - m_x)\\, u\\, v

    Notes
    -----
    Destabilising: it turns the body broadside to the flow (MODEL.md section 3).
    """
    return -(m_y - m_x) * u * v


def forces(m: YachtModel, *, u, v, phi, tws, twa, delta=0.0, p=0.0, r=0.0,
           reef=1.0, flat=1.0, twist=None, plan=0) -> Loads:
    """Surge, sway, roll and yaw loads on a yacht.

    Parameters
    ----------
    m : YachtModel
        The compiled yacht (:func:`racelab.physics.model.compile_yacht`).
    u, v : array_like
        Surge and sway velocity in horizontal body axes [m/s].
    phi : array_like
        Heel angle [rad], + = starboard down.
    tws : array_like
        True wind speed at the sail centre of effort height [m/s].
    twa : array_like
        True wind angle relative to the heading [rad], + = starboard tack.
    delta : array_like
        Rudder angle [rad], + yaws the bow to starboard.
    p, r : array_like
        Roll and yaw rates [rad/s].
    reef, flat, twist : array_like
        Sail trim r, f in (0, 1], t in [0, 1) (paper eqs. 8-10); twist defaults to the rig's.
    plan : int or array_like of int
        Index of the sail plan in ``m.plan_names``.

    Returns
    -------
    Loads
    """
    u = np.asarray(u, dtype=float)
    v = np.asarray(v, dtype=float)
    phi = np.asarray(phi, dtype=float)
    if twist is None:
        twist = m.twist
    plan = np.asarray(plan, dtype=np.intp)
    cphi, sphi = np.cos(phi), np.sin(phi)

    # --- sails (paper section 6.2, eqs. 5-10) -------------------------------------------
    aws0, awa0 = sails.apparent_wind(tws, twa, u, v)
    i0, w0 = plan_table_weights(awa0)               # one grid position for the tables read at awa0
    z_opt = plan_table_at(m.plan_zce, plan, i0, w0)
    x_ce = plan_table_at(m.plan_xce, plan, i0, w0)
    z_ce = sails.centre_of_effort_height(z_opt, reef, twist)              # eq. (10)
    # velocity of the centre of effort: yaw rate swings it sideways, roll rate sweeps it (omega x r)
    aws, awa = sails.apparent_wind(tws, twa, u, v + r * x_ce + p * z_ce)
    aws_e, awa_e = sails.heeled_apparent_wind(aws, awa, sails.orc_aero_heel(phi))  # ORC's phi_up
    ie, we = plan_table_weights(awa_e)              # ... and at awa_e
    cl_x = plan_table_at(m.plan_cl, plan, ie, we)                         # eqs. (5), (7)
    cd_p = plan_table_at(m.plan_cd, plan, ie, we)                         # eqs. (6), (7)
    area = m.plan_area[plan]
    h_eff = plan_table_at(m.plan_heff, plan, ie, we) * (1.0 - twist)      # ORC 2013 H_E (kheff)
    cl, cd = sails.trimmed_coefficients(cl_x, cd_p, reef, flat, m.plan_kq[plan], area, h_eff)  # (8), (9)
    q_a = 0.5 * RHO_AIR * aws_e**2
    lift = q_a * area * cl
    drag = q_a * (area * cd + windage_drag_area(awa_e, boa=m.boa, loa=m.loa, freeboard=m.freeboard))
    fx_s, fn_s = sails.sail_force_components(lift, drag, awa_e)
    X_S = fx_s
    Y_S = fn_s * cphi
    K_S = fn_s * z_ce
    N_S = x_ce * Y_S - (z_ce * sphi) * X_S          # CE lies at y = h sin(phi) when heeled

    # --- hull ----------------------------------------------------------------------------
    speed = np.sqrt(u * u + v * v)
    beta = np.arctan2(-v, u)                          # leeway
    cb, sb = np.cos(beta), np.sin(beta)
    r_tabulated = hull_table_lookup(m, m.tab_r_hull, speed, phi, True)  # hull + keel residuary, tabulated

    # --- keel (lifting fin, hull as end plate) ----------------------------------------------
    v_n = v * cphi
    alpha_k = np.arctan2(-v_n, u)
    vk2 = u * u + v_n * v_n
    qk = 0.5 * RHO_WATER * vk2
    vk = np.sqrt(vk2)
    lift_k = qk * m.k_area * lerp_uniform(m.tab_k_cl, -np.pi, ALPHA_STEP, alpha_k)
    drag_k = hydro.frictional_resistance(vk, 2.0 * m.k_area, m.k_chord, m.k_ff) + \
        qk * m.k_area * lerp_uniform(m.tab_k_cds, -np.pi, ALPHA_STEP, alpha_k)
    ca, sa = np.cos(alpha_k), np.sin(alpha_k)
    fx_k = lift_k * sa - drag_k * ca
    fn_k = lift_k * ca + drag_k * sa

    # --- rudder (inflow with yaw rate and keel downwash) -----------------------------------------
    speed_r, beta_r = hydro.rudder_inflow(u, v * cphi, r * cphi, m.r_x)
    inflow_r = hydro.keel_downwash_factor(beta) * beta_r   # flow-straightened inflow angle
    alpha_r = inflow_r - delta
    qr = 0.5 * RHO_WATER * speed_r**2
    alpha_r = np.mod(alpha_r + np.pi, 2.0 * np.pi) - np.pi
    lift_r = qr * m.r_area * lerp_uniform(m.tab_r_cl, -np.pi, ALPHA_STEP, alpha_r)
    drag_r = hydro.frictional_resistance(speed_r, 2.0 * m.r_area, m.r_chord, m.r_ff) + \
        qr * m.r_area * lerp_uniform(m.tab_r_cds, -np.pi, ALPHA_STEP, alpha_r)
    ci, si = np.cos(inflow_r), np.sin(inflow_r)
    fx_r = lift_r * si - drag_r * ci
    fn_r = lift_r * ci + drag_r * si

    # --- induced resistance of the whole lifting system (DSYHS effective span) -----------
    side = lift_k + lift_r
    te = hull_table_lookup(m, m.tab_te, speed, phi, False)
    r_ind = hydro.induced_resistance(side, speed, te)
    r_along = r_tabulated + r_ind                     # acts along -V
    X_H = -r_along * cb
    Y_H = r_along * sb

    # --- totals ----------------------------------------------------------------------
    righting = lerp_uniform(m.tab_righting, -0.5 * np.pi, RIGHTING_STEP, phi)
    m_y = canoe_sway_added_mass(m.tc, m.lwl, m.cp)
    X = X_S + X_H + fx_k + fx_r
    Y = Y_S + Y_H + (fn_k + fn_r) * cphi
    K = K_S - fn_k * m.k_depth - fn_r * m.r_depth + righting
    N = (N_S + m.k_x * fn_k * cphi + m.r_x * fn_r * cphi
         + (m.k_depth * sphi) * fx_k + (m.r_depth * sphi) * fx_r     # fins lie at y = -d sin(phi)
         + munk_moment(u, v, m_y, 0.05 * m.mass))
    return Loads(X=X, Y=Y, K=K, N=N, aws=aws, awa=awa, drive=X_S, sail_side=fn_s,
                 resistance=r_along + drag_k + drag_r,
                 induced=r_ind, side_force=fn_k + fn_r, righting=righting, z_ce=z_ce, cl=cl, cd=cd,
                 leeway=beta)
