"""A yacht compiled into plain numbers and lookup tables for the force model.

:class:`YachtModel` holds everything :func:`racelab.physics.forces.forces` needs as floats and
NumPy arrays, computed once from a :class:`~racelab.physics.yacht.Yacht`. Sail plans are resampled
onto one uniform AWA grid (:data:`AWA_GRID`, 0..180 deg in 1 deg steps) so that the combined
coefficients of paper eqs. (5)-(7) are looked up by index arithmetic, fast and identical for every
plan. :func:`stack_models` puts several yachts on a leading axis for fleet evaluation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from racelab.physics import hydro, sails
from racelab.physics.constants import G
from racelab.physics.yacht import Yacht

#: AWA grid of the resampled sail-plan tables [rad]: 0..pi in 1 deg steps (181 nodes).
AWA_GRID = np.deg2rad(np.arange(0.0, 181.0, 1.0))
AWA_STEP = AWA_GRID[1] - AWA_GRID[0]

#: Heel grid of the (speed, |heel|) tables [rad]: 0..90 deg in 1 deg steps.
PHI_STEP = np.deg2rad(1.0)
PHI_GRID = np.arange(91) * PHI_STEP
#: Number of speed nodes of the (speed, |heel|) tables, spanning Fn 0..V_TABLE_FN_MAX.
N_V_TABLE = 321
V_TABLE_FN_MAX = 1.6
#: Angle-of-attack grid of the foil tables [rad]: -180..180 deg in 0.05 deg steps.
ALPHA_STEP = np.deg2rad(0.05)
ALPHA_GRID = -np.pi + np.arange(7201) * ALPHA_STEP
#: Heel grid of the righting-moment table [rad]: -90..90 deg in 0.1 deg steps.
RIGHTING_STEP = np.deg2rad(0.1)
RIGHTING_GRID = -0.5 * np.pi + np.arange(1801) * RIGHTING_STEP

#: Smallest true wind angle at which the VPP tries a plan holding each sail kind [rad] (a search
#: domain, not physics: spinnakers do not draw close-hauled).
PLAN_MIN_TWA = {"main": 0.0, "jib": 0.0, "code0": np.deg2rad(45.0), "asymmetric": np.deg2rad(60.0),
                "spinnaker": np.deg2rad(75.0)}

#: Drag coefficient of the hull topsides in the apparent wind (see :func:`windage_drag_area`).
WINDAGE_CD = 0.816
#: Fraction of the side profile (LOA - BOA) added on the beam (0: bow-on area at all angles).
WINDAGE_SIDE_FRACTION = 0.0

#: Centre of lateral resistance of a fin below its root, as a fraction of span (MODEL.md section 3).
CLR_SPAN_FRACTION = 0.45


@dataclass(frozen=True, slots=True, kw_only=True)
class YachtModel:
    """Numbers and tables of one yacht, as the force model reads them (the hull's resistance, effective
    span, the fins' coefficients and the righting moment are in the ``tab_*`` tables)."""

    # hull
    lwl: np.ndarray
    tc: np.ndarray
    cp: np.ndarray
    freeboard: np.ndarray
    boa: np.ndarray
    # mass and stability
    mass: np.ndarray          # total sailing mass incl. crew [kg]
    crew_mass: np.ndarray
    crew_arm: np.ndarray
    # keel
    k_area: np.ndarray
    k_chord: np.ndarray
    k_x: np.ndarray           # body lever of the centre of lateral resistance, forward + [m]
    k_depth: np.ndarray       # depth of its centre of lateral resistance [m]
    k_ff: np.ndarray          # form factor of the fin
    # rudder
    r_area: np.ndarray
    r_chord: np.ndarray
    r_x: np.ndarray
    r_depth: np.ndarray
    r_ff: np.ndarray
    # rig: per plan tables on AWA_GRID, shape (n_plans, 181)
    plan_names: tuple
    plan_area: np.ndarray     # (n_plans,) A_REF [m2]
    plan_kq: np.ndarray       # (n_plans,)
    plan_cl: np.ndarray       # (n_plans, 181)
    plan_cd: np.ndarray
    plan_zce: np.ndarray      # height of the plan's centre of effort [m]
    plan_xce: np.ndarray      # body lever of the plan's centre of effort, forward + [m]
    plan_heff: np.ndarray     # effective rig height H_E of the induced drag, untwisted [m] (ORC 2013)
    plan_min_twa: np.ndarray  # (n_plans,) smallest TWA at which the VPP tries the plan [rad]
    mast_height: np.ndarray
    loa: np.ndarray
    reef_min: np.ndarray
    flat_min: np.ndarray
    twist: np.ndarray
    # tabulated model functions (see "Tables" in the module docstring)
    tab_v_step: float         # speed step of the (speed, |heel|) tables [m/s]
    tab_r_hull: np.ndarray    # (n_v, n_phi) hull + keel resistance without induced drag and fin friction [N]
    tab_te: np.ndarray        # (n_v, n_phi) effective span [m]
    tab_k_cl: np.ndarray      # (n_alpha,) keel CL on ALPHA_GRID
    tab_k_cds: np.ndarray     # keel separation drag coefficient
    tab_r_cl: np.ndarray
    tab_r_cds: np.ndarray
    tab_righting: np.ndarray  # (n_heel,) righting moment incl. crew on RIGHTING_GRID [N m]

    @property
    def n_plans(self) -> int:
        return len(self.plan_names)


def _fin_form_factor(tc: float) -> float:
    """Hoerner's form factor of a 2-D section, 1 + 2 t/c + 60 (t/c)^4."""
    return 1.0 + 2.0 * tc + 60.0 * tc**4


def windage_drag_area(awa, *, boa, loa, freeboard, cd=WINDAGE_CD):
    r"""Drag area C_D A [m2] of the hull topsides exposed to the apparent wind.

    .. math:: (C_D A)_w = C_D\, f \left[B_{OA} + k_s \sin^2(\mathrm{AWA}) (L_{OA} - B_{OA})\right]

    Notes
    -----
    C_D = 0.816 on the bow-on topside area (mean freeboard f times BOA), the ORC-derived windage
    term of Python-VPP [1]_. Python-VPP also blends toward the side profile (f LOA) on the beam,
    k_s = 1; racelab takes k_s = :data:`WINDAGE_SIDE_FRACTION` = 0, because the full side blend
    made the YD-41 reach 0.2-0.4 kn slower than WinVPP and the ORC polars at TWA 52-120 deg
    0.1-0.2 kn slower than the ORC VPP (benchmarks/validate_yd41.py, benchmarks/orc_benchmark.py).
    The drag acts along the apparent wind. The spar is not added: the sail coefficients were
    derived with the mast in place.

    References
    ----------
    .. [1] M. Lauber, "Python-VPP," https://github.com/marinlauber/Python-VPP, 2020, AeroMod._get_Rw.
    """
    s = np.sin(awa)
    return cd * freeboard * (boa + WINDAGE_SIDE_FRACTION * s * s * (loa - boa))


def plan_effective_height(rig, plan_sails) -> np.ndarray:
    """Effective rig height H_E [m] of one sail plan on :data:`AWA_GRID` (ORC VPP 2013).

    :func:`racelab.physics.sails.orc_effective_height`: the ORC kheff table times the rig's
    ``span_correction`` for main + headsail plans, the constant ``spinnaker_height`` for a plan with a
    sail set flying (:data:`racelab.physics.sails.FLYING_KINDS`), times ``mast_height``. The force
    model multiplies it by (1 - twist) and the reef enters eq. (9) of the paper.
    """
    flying = any(s.kind in sails.FLYING_KINDS for s in plan_sails)
    return sails.orc_effective_height(rig.mast_height, AWA_GRID, span_correction=rig.span_correction,
                                      flying=flying, spinnaker_height=rig.spinnaker_height)


def compile_yacht(y: Yacht) -> YachtModel:
    """Compile a :class:`Yacht` into a :class:`YachtModel` (floats and lookup tables)."""
    h, k, r, st, rig = y.hull, y.keel, y.rudder, y.stability, y.rig
    vc = y.canoe_volume
    sc0 = h.sc if h.sc is not None else float(hydro.canoe_wetted_area(h.lwl, h.bwl, h.tc, vc, h.cm))
    lcb = h.lcb
    kz = h.tc if k.z_root is None else k.z_root
    rz = h.tc if r.z_root is None else r.z_root

    names, areas, kqs, cls, cds, zces, xces, heffs = [], [], [], [], [], [], [], []
    plan_min_twa = [max(PLAN_MIN_TWA[rig.sail(n).kind] for n in p.sails) for p in rig.plans]
    for plan in rig.plans:
        ss = [rig.sail(n) for n in plan.sails]
        a = np.array([s.area for s in ss])
        cl_i = np.stack([sails.sail_coefficients(s.coefficients, AWA_GRID)[0] for s in ss], axis=-1)
        cd_i = np.stack([sails.sail_coefficients(s.coefficients, AWA_GRID)[1] for s in ss], axis=-1)
        clx, cdp = sails.combine_sails(cl_i, cd_i, a)
        z = sails.plan_centre_of_effort(np.array([s.z_ce for s in ss]), a, cl_i, cd_i)
        x = sails.plan_centre_of_effort(np.array([lcb - s.x_ce_fpp for s in ss]), a, cl_i, cd_i)
        names.append(plan.name)
        areas.append(a.sum())
        kqs.append(sum(s.kq for s in ss))
        cls.append(clx)
        cds.append(cdp)
        zces.append(z)
        xces.append(x)
        heffs.append(plan_effective_height(rig, ss))

    freeboard = h.freeboard if h.freeboard is not None else 0.09 * h.lwl

    f = lambda v: np.asarray(v, dtype=float)  # noqa: E731
    kd = dict(lwl=h.lwl, bwl=h.bwl, tc=h.tc)
    v_step = V_TABLE_FN_MAX * np.sqrt(G * h.lwl) / (N_V_TABLE - 1)
    vg = (np.arange(N_V_TABLE) * v_step)[:, None]
    pg = PHI_GRID[None, :]
    sc_phi = hydro.heeled_wetted_area(sc0, h.bwl, h.tc, h.cm, pg)
    if h.resistance_speed is not None:
        cv, cr = np.asarray(h.resistance_speed, float), np.asarray(h.resistance_force, float)
        upright = np.interp(vg, cv, cr, right=np.nan)
        tail = cr[-1] * (vg / cv[-1]) ** 2           # beyond the measured curve: R ~ V^2
        upright = np.where(np.isnan(upright), tail, upright) * (sc_phi / sc0)
    else:
        upright = hydro.frictional_resistance(vg, sc_phi, 0.7 * h.lwl, h.form_factor) + \
            hydro.residuary_resistance_upright(vg, volume=vc, cp=h.cp, cm=h.cm, lcb_fpp=lcb, lcf_fpp=h.lcf,
                                               aw=h.waterplane_area, sc=sc0, model=h.residuary_model, **kd)
    k_vol = k.displaced_volume
    r_tab = (upright
             + hydro.delta_residuary_heel_hull(vg, pg, volume=vc, lcb_fpp=lcb, **kd)
             + hydro.keel_residuary_resistance(vg, draft=y.draft, volume_canoe=vc, volume_keel=k_vol,
                                               zcb_keel=kz + 0.5 * k.span, **kd)
             + hydro.delta_residuary_heel_keel(vg, pg, draft=y.draft, volume_canoe=vc, volume_keel=k_vol, **kd))
    te_tab = hydro.effective_span(pg, vg, lwl=h.lwl, tc=h.tc, draft=y.draft, bwl=h.bwl, taper=k.taper)
    te_tab = np.broadcast_to(te_tab, r_tab.shape).copy()
    k_slope = float(hydro.lift_slope_low_aspect(k.effective_aspect_ratio, k.sweep))
    r_slope = float(hydro.lift_slope_low_aspect(r.effective_aspect_ratio, r.sweep))
    righting = hydro.righting_moment(
        RIGHTING_GRID, mass=y.mass, gz_heel=st.gz_heel, gz=st.gz, gm=st.gm if st.gz is None else None,
        crew_mass=st.crew_mass, crew_arm=y.crew_arm)
    tables = dict(
        tab_v_step=float(v_step), tab_r_hull=np.asarray(r_tab, float), tab_te=np.asarray(te_tab, float),
        tab_k_cl=hydro.foil_lift_coefficient(ALPHA_GRID, k_slope, k.cl_max),
        tab_k_cds=hydro.foil_drag_coefficient_stall(ALPHA_GRID, k.cl_max, slope=k_slope),
        tab_r_cl=hydro.foil_lift_coefficient(ALPHA_GRID, r_slope, r.cl_max),
        tab_r_cds=hydro.foil_drag_coefficient_stall(ALPHA_GRID, r.cl_max, slope=r_slope),
        tab_righting=np.asarray(righting, float))
    return YachtModel(
        lwl=f(h.lwl), tc=f(h.tc), cp=f(h.cp), freeboard=f(freeboard), boa=f(h.beam_overall),
        mass=f(y.mass), crew_mass=f(st.crew_mass), crew_arm=f(y.crew_arm),
        k_area=f(k.area), k_chord=f(k.mean_chord),
        k_x=f(lcb - k.x_fpp), k_depth=f(kz + CLR_SPAN_FRACTION * k.span), k_ff=f(_fin_form_factor(k.thickness)),
        r_area=f(r.area), r_chord=f(r.mean_chord),
        r_x=f(lcb - r.x_fpp), r_depth=f(rz + CLR_SPAN_FRACTION * r.span), r_ff=f(_fin_form_factor(r.thickness)),
        plan_names=tuple(names), plan_min_twa=f(plan_min_twa), plan_area=f(areas), plan_kq=f(kqs), plan_cl=np.stack(cls),
        plan_cd=np.stack(cds), plan_zce=np.stack(zces), plan_xce=np.stack(xces), plan_heff=np.stack(heffs),
        mast_height=f(rig.mast_height),
        loa=f(h.length_overall),
        reef_min=f(rig.reef_min), flat_min=f(rig.flat_min), twist=f(rig.twist), **tables,
    )


def plan_table_weights(awa: np.ndarray):
    """Node index and weight of angle ``|awa|`` [rad] on :data:`AWA_GRID` (for :func:`plan_table_at`)."""
    x = np.clip(np.abs(awa), 0.0, np.pi) / AWA_STEP
    i = np.minimum(x.astype(np.intp), AWA_GRID.size - 2)
    return i, x - i


def plan_table_at(table: np.ndarray, plan: np.ndarray, i: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Linear interpolation of a (n_plans, 181) table at ``plan`` between nodes ``i`` and ``i + 1``."""
    return table[plan, i] * (1.0 - w) + table[plan, i + 1] * w


def plan_table_lookup(table: np.ndarray, plan: np.ndarray, awa: np.ndarray) -> np.ndarray:
    """Linear interpolation of a (n_plans, 181) table at integer ``plan`` and angle ``|awa|`` [rad]."""
    return plan_table_at(table, plan, *plan_table_weights(awa))



def lerp_uniform(table: np.ndarray, x0: float, dx: float, x) -> np.ndarray:
    """Linear interpolation of a 1-D table on the uniform grid x0 + i dx, clipped at both ends."""
    t = np.clip((np.asarray(x, dtype=float) - x0) / dx, 0.0, table.size - 1.000001)
    i = t.astype(np.intp)
    w = t - i
    return table[i] * (1.0 - w) + table[i + 1] * w


def hull_table_lookup(m: YachtModel, table: np.ndarray, speed, phi, extend_quadratic: bool):
    """Bilinear lookup of a (speed, |heel|) table; past the last speed either held or grown as V^2."""
    n_v, n_p = table.shape
    s = np.asarray(speed, dtype=float) / m.tab_v_step
    sc = np.minimum(s, n_v - 1.000001)
    i = sc.astype(np.intp)
    a = sc - i
    t = np.minimum(np.abs(np.asarray(phi, dtype=float)) / PHI_STEP, n_p - 1.000001)
    j = t.astype(np.intp)
    b = t - j
    out = ((table[i, j] * (1.0 - b) + table[i, j + 1] * b) * (1.0 - a)
           + (table[i + 1, j] * (1.0 - b) + table[i + 1, j + 1] * b) * a)
    if extend_quadratic:
        out = out * np.where(s > n_v - 1, (s / (n_v - 1)) ** 2, 1.0)
    return out
