r"""Sail aerodynamics: coefficient tables, sail-plan combination, trim, apparent wind, forces.

The model is the IMS/ORC sail model after Hazen as used by the paper (section 6.2, eqs. (5)-(10)
of [1]): every sail has 2-D lift and linear parasite-drag coefficients :math:`C_{L,i}(AWA)`,
:math:`C_{DP,i}(AWA)`; a sail plan combines them with area weights (eqs. 5-7); the tailers' trim
parameters reef :math:`r`, flat :math:`f` and twist :math:`t` scale lift, drag and the height of
the centre of effort (eqs. 8-10).

Pipeline for one time step (what :mod:`racelab.physics.forces` does)::

    aws, awa     = apparent_wind(tws, twa, u, v)                 # horizontal body frame
    aws_e, awa_e = heeled_apparent_wind(aws, awa, orc_aero_heel(phi))   # in the heeled sail plane
    cl_i, cdp_i  = sail_coefficients(name_i, awa_e)              # per sail, table look-up
    cl_x, cd_p   = combine_sails(cl_i, cdp_i, areas)             # eqs. (5)-(7)
    h_eff        = orc_effective_height(mast_height, awa_e, ...)  # ORC 2013 kheff / spinnaker height
    cl, cd       = trimmed_coefficients(cl_x, cd_p, r, f, kq, sum(areas), h_eff)   # eqs. (8)-(9)
    L, D         = q * sum(areas) * cl, q * sum(areas) * cd      # q = 0.5 rho_air aws_e^2
    fx, fn       = sail_force_components(L, D, awa_e)            # drive, heeling force

Conventions (see :mod:`racelab.physics`): angles in radians; ``awa`` signed like ``twa``
(+ = wind over the starboard side = starboard tack); body axes x forward, y starboard. Every function
is vectorised with NumPy broadcasting; coefficient tables are symmetric in the sign of ``awa``.

No file I/O happens here: the published tables are re-typed below as Python literals, each with its
source (the reference copies under ``shared/data/sails/`` are only used by the tests).

References
----------
.. [1] "Including human performance in the dynamic model of
   a sailing yacht: a MATLAB-Simulink based tool" (Robo-Yacht / Robo-Race), section 6.2.
.. [2] Offshore Racing Congress, "ORC VPP Documentation 2013," ORC, 2013.
.. [3] G. S. Hazen, "A model of sail aerodynamics for diverse rig types," in *Proc. New England
   Sailing Yacht Symp.*, New London, CT, USA, 1980.
.. [4] L. Larsson and R. E. Eliasson, *Principles of Yacht Design*, 2nd ed. London, U.K.:
   Adlard Coles Nautical, 2000.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from racelab.errors import ConfigError
from racelab.physics.yacht import SAIL_KINDS

__all__ = [
    "SailCoefficients",
    "COEFFICIENT_SETS",
    "ORC_KHEFF_AWA",
    "ORC_KHEFF",
    "ORC_FCDMULT_FLAT",
    "ORC_FCDMULT",
    "sail_coefficients",
    "area_weights",
    "combine_sails",
    "orc_quadratic_drag_factor",
    "effective_rig_height",
    "orc_kheff",
    "orc_fcdmult",
    "FLYING_KINDS",
    "orc_effective_span_correction",
    "orc_spinnaker_height_ratio",
    "orc_effective_height",
    "trimmed_coefficients",
    "centre_of_effort_height",
    "plan_centre_of_effort",
    "apparent_wind",
    "heeled_apparent_wind",
    "orc_aero_heel",
    "sail_force_components",
    "wind_gradient",
]

_PI = math.pi
_TWO_PI = 2.0 * math.pi


# =====================================================================================
# Coefficient tables
# =====================================================================================

@dataclass(frozen=True, slots=True, kw_only=True)
class SailCoefficients:
    """2-D force coefficients of one sail type versus apparent wind angle.

    Parameters
    ----------
    name : str
        Registry name (key in :data:`COEFFICIENT_SETS`).
    kind : str
        One of :data:`racelab.physics.yacht.SAIL_KINDS`.
    awa_cl : tuple of float
        Apparent wind angles of the lift table, strictly increasing in [0, pi] [rad].
    cl : tuple of float
        Lift coefficient :math:`C_L` at ``awa_cl`` [-].
    awa_cd : tuple of float
        Apparent wind angles of the drag table, strictly increasing in [0, pi] [rad].
    cd : tuple of float
        Linear parasite-drag coefficient :math:`C_{DP}` at ``awa_cd`` [-] (no induced and no
        quadratic parasite drag: those are added by :func:`trimmed_coefficients`).
    kq : float
        Default quadratic parasite-drag factor :math:`K_q` of this sail [-] (see Notes).
    source : str
        Citation of the table.

    Notes
    -----
    ``kq`` semantics. The paper's eq. (9) of [1] takes the plan's :math:`K_q` as the *sum* over
    the sails, with :math:`K_q = 0.016` for a main + jib. The sets below therefore carry
    ``kq = 0.008`` per sail (0.016 split equally), except the Python-VPP sets, which carry the ORC
    per-sail factors ``kp`` of their source; ORC does not sum those but weights them by
    :math:`C_{L,i}^2 A_i` (:func:`orc_quadratic_drag_factor`). Summing two ORC ``kp`` (0.01379 +
    0.016) gives about twice the paper's value; their ORC weighted mean (~0.015) matches it.
    """

    name: str
    kind: str
    awa_cl: tuple[float, ...]
    cl: tuple[float, ...]
    awa_cd: tuple[float, ...]
    cd: tuple[float, ...]
    kq: float = 0.008
    source: str = ""

    def __post_init__(self):
        if self.kind not in SAIL_KINDS:
            raise ConfigError(f"{self.name}.kind", f"{self.kind!r} is not one of {', '.join(SAIL_KINDS)}")
        for xa, ya, label in ((self.awa_cl, self.cl, "cl"), (self.awa_cd, self.cd, "cd")):
            if len(xa) != len(ya) or len(xa) < 2:
                raise ConfigError(f"{self.name}.{label}", "needs as many values as angles, at least 2")
            if any(not math.isfinite(float(v)) for v in (*xa, *ya)):
                raise ConfigError(f"{self.name}.{label}", "all angles and values must be finite")
            if xa[0] < 0.0 or xa[-1] > _PI + 1e-12:
                raise ConfigError(f"awa_{label}", f"{self.name}: angles must lie in [0, pi] rad")
            if any(b <= a for a, b in zip(xa, xa[1:])):
                raise ConfigError(f"awa_{label}", f"{self.name}: angles must increase strictly")
        if not (0.0 <= self.kq <= 0.1):
            raise ConfigError(f"{self.name}.kq", f"{self.kq} outside the allowed range [0, 0.1]")

    def evaluate(self, awa):
        """Return ``(cl, cdp)`` at ``|awa|`` by linear interpolation (end values held)."""
        a = _abs_angle(awa)
        return (np.interp(a, self.awa_cl, self.cl), np.interp(a, self.awa_cd, self.cd))


# --- published tables, re-typed (AWA in degrees as published, values dimensionless) --------------
# Each entry: registry name -> {"cl": (awa_deg, cl), "cd": (awa_deg, cdp)} exactly as in the source;
# the end nodes added at AWA 0 / 180 deg are applied afterwards by _extend() and documented there.

_SRC_ORC2013 = ("ORC VPP Documentation 2013 [2], tables as typed in ydeos/ydeos_aerodynamics "
                "ydeos_aerodynamics/model.py (GPL-3.0), labelled 'ORC 2013'")
_SRC_IMS = ("Older IMS (Hazen-type [3]) set, un-labelled in ydeos/ydeos_aerodynamics "
            "ydeos_aerodynamics/model.py (GPL-3.0); separate AWA grids for Cl and Cd")
_SRC_PVPP = ("M. Lauber, Python-VPP (MIT), marinlauber/Python-VPP dat/{}.dat, ORC VPP 2013 style [2]; "
             "first line of the file is kp")
_SRC_LE1999 = ("Larsson & Eliasson simplified Hazen set [4] ('Hazen 1999'), as typed in "
               "JJDillon/DVPP GVPP_Original/gvpp/vpp_sailset.m (GPL-3.0); Cd is parasitic Cdp")

_TABLES_DEG: dict[str, dict[str, tuple[tuple[float, ...], tuple[float, ...]]]] = {
    # ---- ORC 2013 [2] (via ydeos_aerodynamics) -----------------------------------------------------
    # main, high roach
    "orc2013_main_high": {
        "cl": ((0.0, 7.0, 9.0, 12.0, 28.0, 60.0, 90.0, 120.0, 150.0, 180.0),
               (0.0, 0.948, 1.138, 1.25, 1.427, 1.269, 1.125, 0.838, 0.296, -0.112)),
        "cd": ((0.0, 7.0, 9.0, 12.0, 28.0, 60.0, 90.0, 120.0, 150.0, 180.0),
               (0.034, 0.017, 0.015, 0.015, 0.026, 0.113, 0.383, 0.969, 1.316, 1.345)),
    },
    # main, low roach
    "orc2013_main_low": {
        "cl": ((0.0, 7.0, 9.0, 12.0, 28.0, 60.0, 90.0, 120.0, 150.0, 180.0),
               (0.0, 0.862, 1.052, 1.164, 1.347, 1.239, 1.125, 0.838, 0.296, -0.112)),
        "cd": ((0.0, 7.0, 9.0, 12.0, 28.0, 60.0, 90.0, 120.0, 150.0, 180.0),
               (0.043, 0.026, 0.023, 0.023, 0.033, 0.113, 0.383, 0.969, 1.316, 1.345)),
    },
    # jib, high (Cl) ; Cd identical to jib_low
    "orc2013_jib_high": {
        "cl": ((7.0, 15.0, 20.0, 27.0, 50.0, 60.0, 100.0, 150.0, 180.0),
               (0.0, 1.1, 1.475, 1.5, 1.43, 1.25, 0.4, 0.0, -0.1)),
        "cd": ((7.0, 15.0, 20.0, 27.0, 50.0, 60.0, 100.0, 150.0, 180.0),
               (0.05, 0.032, 0.031, 0.037, 0.25, 0.35, 0.73, 0.95, 0.9)),
    },
    # jib, low
    "orc2013_jib_low": {
        "cl": ((7.0, 15.0, 20.0, 27.0, 50.0, 60.0, 100.0, 150.0, 180.0),
               (0.0, 1.0, 1.375, 1.45, 1.43, 1.25, 0.4, 0.0, -0.1)),
        "cd": ((7.0, 15.0, 20.0, 27.0, 50.0, 60.0, 100.0, 150.0, 180.0),
               (0.05, 0.032, 0.031, 0.037, 0.25, 0.35, 0.73, 0.95, 0.9)),
    },
    # symmetric spinnaker (S_spinnaker)
    "orc2013_spinnaker": {
        "cl": ((28.0, 41.0, 50.0, 60.0, 67.0, 75.0, 100.0, 115.0, 130.0, 150.0, 180.0),
               (0.0, 0.978, 1.241, 1.454, 1.456, 1.437, 1.19, 0.951, 0.706, 0.425, 0.0)),
        "cd": ((28.0, 41.0, 50.0, 60.0, 67.0, 75.0, 100.0, 115.0, 130.0, 150.0, 180.0),
               (0.213, 0.321, 0.425, 0.587, 0.598, 0.619, 0.85, 0.911, 0.935, 0.935, 0.935)),
    },
    # asymmetric spinnaker tacked on the centreline
    "orc2013_asym_centreline": {
        "cl": ((28.0, 41.0, 50.0, 60.0, 67.0, 75.0, 100.0, 115.0, 130.0, 150.0, 180.0),
               (0.026, 1.018, 1.277, 1.471, 1.513, 1.444, 1.137, 0.829, 0.56, 0.25, -0.12)),
        "cd": ((28.0, 41.0, 50.0, 60.0, 67.0, 75.0, 100.0, 115.0, 130.0, 150.0, 180.0),
               (0.191, 0.28, 0.366, 0.523, 0.448, 0.556, 0.757, 0.79, 0.776, 0.62, 0.4)),
    },
    # asymmetric spinnaker on a pole
    "orc2013_asym_pole": {
        "cl": ((28.0, 41.0, 50.0, 60.0, 67.0, 75.0, 100.0, 115.0, 130.0, 150.0, 180.0),
               (0.085, 1.114, 1.36, 1.513, 1.548, 1.479, 1.207, 0.956, 0.706, 0.425, 0.0)),
        "cd": ((28.0, 41.0, 50.0, 60.0, 67.0, 75.0, 100.0, 115.0, 130.0, 150.0, 180.0),
               (0.17, 0.238, 0.306, 0.459, 0.392, 0.493, 0.791, 0.894, 0.936, 0.936, 0.936)),
    },
    # code zero
    "orc2013_code0": {
        "cl": ((7.0, 19.0, 26.0, 35.0, 42.0, 53.0, 70.0, 100.0, 120.0, 150.0, 180.0),
               (0.0, 1.0, 1.785, 2.15, 2.2, 1.9, 1.45, 0.8, 0.45, 0.15, -0.07)),
        "cd": ((7.0, 19.0, 26.0, 35.0, 42.0, 53.0, 70.0, 100.0, 120.0, 150.0, 180.0),
               (0.065, 0.045, 0.065, 0.08, 0.14, 0.28, 0.47, 0.74, 0.85, 0.82, 0.72)),
    },
    # boomed jib: derived in ydeos_aerodynamics from jib_low (Cl x1.05 at 60 deg, x1.3 at 100 deg,
    # zero lift moved from 150 to 160 deg; Cd x1.1 at 100, x1.2 at 150, x1.3 at 180 deg)
    "orc2013_boomed_jib": {
        "cl": ((7.0, 15.0, 20.0, 27.0, 50.0, 60.0, 100.0, 160.0, 180.0),
               (0.0, 1.0, 1.375, 1.45, 1.43, 1.3125, 0.52, 0.0, -0.1)),
        "cd": ((7.0, 15.0, 20.0, 27.0, 50.0, 60.0, 100.0, 150.0, 180.0),
               (0.05, 0.032, 0.031, 0.037, 0.25, 0.35, 0.803, 1.14, 1.17)),
    },
    # ---- older IMS set (Hazen type [3], via ydeos_aerodynamics) --------------------------------------
    "ims_main": {
        "cl": ((0.0, 12.0, 13.0, 15.0, 20.0, 30.0, 60.0, 90.0, 120.0, 170.0),
               (0.0, 1.45, 1.45, 1.45, 1.43, 1.4, 1.28, 0.9, 0.6, 0.0)),
        "cd": ((20.0, 60.0, 90.0, 120.0, 150.0, 176.0, 177.0, 178.0, 179.0, 180.0),
               (0.0, 0.1, 0.3, 0.66, 1.1, 1.2, 1.2, 1.2, 1.2, 1.2)),
    },
    "ims_jib": {
        "cl": ((8.0, 19.0, 20.0, 21.0, 40.0, 50.0, 60.0, 80.0, 100.0, 150.0),
               (0.0, 1.44, 1.45, 1.45, 1.43, 1.41, 1.25, 0.78, 0.4, 0.0)),
        "cd": ((16.0, 28.0, 40.0, 60.0, 80.0, 100.0, 120.0, 140.0, 160.0, 180.0),
               (0.0, 0.1, 0.2, 0.35, 0.56, 0.73, 0.83, 0.92, 0.96, 0.9)),
    },
    "ims_spi": {
        "cl": ((28.0, 41.0, 60.0, 80.0, 100.0, 120.0, 140.0, 160.0, 170.0, 180.0),
               (0.0, 1.15, 1.7, 1.62, 1.4, 1.0, 0.65, 0.32, 0.16, 0.0)),
        "cd": ((28.0, 41.0, 60.0, 80.0, 100.0, 120.0, 140.0, 160.0, 170.0, 180.0),
               (0.1, 0.2, 0.43, 0.8, 1.0, 1.08, 1.12, 1.1, 1.1, 1.1)),
    },
    # ---- Python-VPP (marinlauber/Python-VPP, MIT) dat/main.dat, jib.dat, kite.dat ---------------------
    # main equals orc2013_main_high (to 5 digits) except Cl at AWA >= 60 deg (larger here)
    "pvpp_main": {
        "cl": ((0.0, 7.0, 9.0, 12.0, 28.0, 60.0, 90.0, 120.0, 150.0, 180.0),
               (0.0, 0.94828, 1.13793, 1.25, 1.42681, 1.38319, 1.26724, 0.93103, 0.38793, -0.11207)),
        "cd": ((0.0, 7.0, 9.0, 12.0, 28.0, 60.0, 90.0, 120.0, 150.0, 180.0),
               (0.03448, 0.01724, 0.01466, 0.01466, 0.02586, 0.11302, 0.3825, 0.96888, 1.31578, 1.34483)),
    },
    # jib: orc2013_jib_high with Cl(50 deg) = 1.45 instead of 1.43 and an extra node at 0 deg
    "pvpp_jib": {
        "cl": ((0.0, 7.0, 15.0, 20.0, 27.0, 50.0, 60.0, 100.0, 150.0, 180.0),
               (0.0, 0.0, 1.1, 1.475, 1.5, 1.45, 1.25, 0.4, 0.0, -0.1)),
        "cd": ((0.0, 7.0, 15.0, 20.0, 27.0, 50.0, 60.0, 100.0, 150.0, 180.0),
               (0.003, 0.05, 0.032, 0.031, 0.037, 0.25, 0.35, 0.73, 0.95, 0.9)),
    },
    # kite: equals neither ORC spinnaker table
    "pvpp_kite": {
        "cl": ((0.0, 28.0, 41.0, 50.0, 60.0, 67.0, 75.0, 100.0, 115.0, 130.0, 150.0, 170.0, 180.0),
               (0.0, -0.02484, 0.69437, 0.90677, 1.044, 1.08, 1.08, 0.9576, 0.8136, 0.612, 0.324, 0.108, 0.0)),
        "cd": ((0.0, 28.0, 41.0, 50.0, 60.0, 67.0, 75.0, 100.0, 115.0, 130.0, 150.0, 170.0, 180.0),
               (0.0, 0.19152, 0.28152, 0.35496, 0.4392, 0.4896, 0.5328, 0.6192, 0.6588, 0.6732, 0.6732,
                0.6732, 0.6732)),
    },
    # ---- GVPP / Larsson & Eliasson [4] (JJDillon/DVPP vpp_sailset.m) ------------------------------------
    "le1999_main": {
        "cl": ((0.0, 27.0, 50.0, 80.0, 100.0, 180.0), (0.0, 1.5, 1.5, 0.95, 0.85, 0.0)),
        "cd": ((0.0, 27.0, 50.0, 80.0, 100.0, 180.0), (0.0, 0.02, 0.15, 0.8, 1.0, 0.9)),
    },
    # full-length battens: the source gives Cl only; Cdp is that of le1999_main (assumption, see _META)
    "le1999_main_flb": {
        "cl": ((0.0, 27.0, 50.0, 80.0, 100.0, 180.0), (0.0, 1.725, 1.5, 0.95, 0.85, 0.0)),
        "cd": ((0.0, 27.0, 50.0, 80.0, 100.0, 180.0), (0.0, 0.02, 0.15, 0.8, 1.0, 0.9)),
    },
    "le1999_jib": {
        "cl": ((0.0, 27.0, 50.0, 80.0, 100.0, 180.0), (0.0, 1.5, 0.5, 0.3, 0.0, 0.0)),
        "cd": ((0.0, 27.0, 50.0, 80.0, 100.0, 180.0), (0.0, 0.02, 0.25, 0.15, 0.0, 0.0)),
    },
    "le1999_spi": {
        "cl": ((0.0, 27.0, 50.0, 80.0, 100.0, 180.0), (0.0, 0.0, 1.5, 1.0, 0.85, 0.0)),
        "cd": ((0.0, 27.0, 50.0, 80.0, 100.0, 180.0), (0.0, 0.0, 0.25, 0.9, 1.2, 0.66)),
    },
}

# Python-VPP kp (first line of dat/main.dat, jib.dat, kite.dat): ORC per-sail quadratic parasite factor.
_PVPP_KP = {"pvpp_main": 0.01379, "pvpp_jib": 0.016, "pvpp_kite": 0.02639}

# name -> (kind, source)
_META = {
    "orc2013_main_high": ("main", _SRC_ORC2013 + ": main_high (high-roach main)"),
    "orc2013_main_low": ("main", _SRC_ORC2013 + ": main_low (low-roach main)"),
    "orc2013_jib_high": ("jib", _SRC_ORC2013 + ": jib_high"),
    "orc2013_jib_low": ("jib", _SRC_ORC2013 + ": jib_low"),
    "orc2013_spinnaker": ("spinnaker", _SRC_ORC2013 + ": S_spinnaker (symmetric)"),
    "orc2013_asym_centreline": ("asymmetric", _SRC_ORC2013 + ": A_spinnaker_on_centreline"),
    "orc2013_asym_pole": ("asymmetric", _SRC_ORC2013 + ": A_spinnaker_on_pole"),
    "orc2013_code0": ("code0", _SRC_ORC2013 + ": code_zero"),
    "orc2013_boomed_jib": ("jib", "Derived from ORC 2013 jib_low [2] in ydeos/ydeos_aerodynamics "
                                  "ydeos_aerodynamics/model.py (GPL-3.0): boomed_jib"),
    "ims_main": ("main", _SRC_IMS + ": main"),
    "ims_jib": ("jib", _SRC_IMS + ": jib"),
    "ims_spi": ("spinnaker", _SRC_IMS + ": spi"),
    "pvpp_main": ("main", _SRC_PVPP.format("main") + " = 0.01379"),
    "pvpp_jib": ("jib", _SRC_PVPP.format("jib") + " = 0.016"),
    "pvpp_kite": ("spinnaker", _SRC_PVPP.format("kite") + " = 0.02639"),
    "le1999_main": ("main", _SRC_LE1999 + ": main (standard battens)"),
    "le1999_main_flb": ("main", _SRC_LE1999 + ": mainFLB (full-length battens; Cl only in the source, "
                                              "Cdp taken from the standard main)"),
    "le1999_jib": ("jib", _SRC_LE1999 + ": jib"),
    "le1999_spi": ("spinnaker", _SRC_LE1999 + ": spi"),
}


def _extend(awa_deg, values, coef):
    """Add end nodes at AWA 0 and 180 deg where a published table stops short.

    Rules (documented choice, applied only where the source has no node there):

    * ``cl`` at 0 deg: 0.0. Head to wind a sail only flogs; and since the lift vector changes side
      with the sign of AWA (:func:`sail_force_components`), ``C_L(0) = 0`` keeps the force
      continuous through AWA = 0. (ORC jibs/code zero start at 7 deg with 0.0 already; the
      spinnakers start at 28 deg, the asymmetric ones with a small positive value that now ramps to 0.)
    * ``cd`` at 0 deg: the first tabulated value, held (a luffing sail keeps its parasite drag; this
      is also what :func:`numpy.interp` would do without the node).
    * ``cl`` / ``cd`` at 180 deg: the last tabulated value, held (ims_main Cl ends at 170 deg and
      ims_jib Cl at 150 deg, both with 0.0).
    """
    x, y = list(awa_deg), list(values)
    if x[0] > 0.0:
        x.insert(0, 0.0)
        y.insert(0, 0.0 if coef == "cl" else y[0])
    if x[-1] < 180.0:
        x.append(180.0)
        y.append(y[-1])
    return tuple(math.radians(a) for a in x), tuple(float(v) for v in y)


def _build_registry() -> dict[str, SailCoefficients]:
    reg = {}
    for name, tab in _TABLES_DEG.items():
        kind, source = _META[name]
        awa_cl, cl = _extend(*tab["cl"], "cl")
        awa_cd, cd = _extend(*tab["cd"], "cd")
        reg[name] = SailCoefficients(name=name, kind=kind, awa_cl=awa_cl, cl=cl, awa_cd=awa_cd, cd=cd,
                                     kq=_PVPP_KP.get(name, 0.008), source=source)
    return reg


#: Registry of sail coefficient tables, name -> :class:`SailCoefficients` (pvlib-style registry).
#: ``Sail.coefficients`` names an entry. Angles are stored in radians; all tables span [0, pi].
COEFFICIENT_SETS: dict[str, SailCoefficients] = _build_registry()

# --- ORC auxiliary tables (marinlauber/Python-VPP, MIT: dat/kheff.dat, dat/fcdmult.dat) [2] --------
# kheff: effective-height factor vs AWA (ORC VPP 2013; multiplies the effective-span correction)
_ORC_KHEFF_AWA_DEG = (0.0, 2.4413, 4.5316, 6.7198, 9.2673, 12.1414, 15.0155, 17.8896, 20.7637, 23.6378,
                      26.512, 29.3861, 32.2602, 35.1343, 38.0084, 40.8825, 43.7566, 46.6307, 49.5048,
                      52.3789, 55.253, 58.1271, 61.0012, 63.8753, 66.7495, 69.6236, 72.4977, 75.3718,
                      78.2459, 81.12, 83.9941, 86.8682, 90.0)
#: ORC kheff values at :data:`ORC_KHEFF_AWA` [-].
ORC_KHEFF = (1.0058, 1.0458, 1.0853, 1.1246, 1.1625, 1.1924, 1.2129, 1.2221, 1.2177, 1.1955, 1.1621,
             1.1268, 1.0936, 1.058, 1.0226, 0.9897, 0.9549, 0.9251, 0.9029, 0.8853, 0.8695, 0.855,
             0.8418, 0.8298, 0.8194, 0.8108, 0.8047, 0.8013, 0.8001, 0.8001, 0.8001, 0.8006, 0.7997)
#: AWA nodes of the ORC kheff table [rad] (0 to 90 deg).
ORC_KHEFF_AWA = tuple(math.radians(a) for a in _ORC_KHEFF_AWA_DEG)
#: FLAT nodes of the ORC fcdmult table [-].
ORC_FCDMULT_FLAT = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0)
#: ORC parasite-drag multiplier fcdmult at :data:`ORC_FCDMULT_FLAT` [-].
ORC_FCDMULT = (1.06, 1.06, 1.06, 1.06, 1.06, 1.06, 1.06, 1.055, 1.048, 1.035, 1.02, 1.008, 1.002, 1.0,
               1.004, 1.06)

# numpy copies of the registry tables for the hot path; rebuilt if an entry is replaced
_XY_CACHE: dict[str, tuple[SailCoefficients, np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}


def _abs_angle(a):
    """|wrap_pi(a)| in [0, pi] [rad], elementwise."""
    a = np.abs(np.asarray(a, dtype=float))  # abs first: exact port/starboard symmetry
    return np.where(a > _PI, np.abs(np.mod(a + _PI, _TWO_PI) - _PI), a)


def sail_coefficients(name, awa):
    r"""Lift and linear parasite-drag coefficients of one sail at an apparent wind angle.

    .. math::

        C_L = C_L(|AWA|), \qquad C_{DP} = C_{DP}(|AWA|)

    by linear interpolation of the tabulated values (:func:`numpy.interp`).

    Parameters
    ----------
    name : str
        Key in :data:`COEFFICIENT_SETS`, e.g. ``"orc2013_main_high"``.
    awa : float or ndarray
        Apparent wind angle, signed like ``twa`` [rad]; any real value (wrapped to (-pi, pi]). Use
        the heeled, effective angle (:func:`heeled_apparent_wind`).

    Returns
    -------
    cl : float or ndarray
        2-D lift coefficient, shape of ``awa`` [-].
    cdp : float or ndarray
        Linear parasite-drag coefficient, shape of ``awa`` [-].

    Raises
    ------
    KeyError
        If ``name`` is not in the registry; the message lists the known names.

    Notes
    -----
    The tables are symmetric in the sign of AWA: port and starboard tack see the same sail. The
    per-sail coefficients enter eqs. (5)-(6) of [1] (:func:`combine_sails`).

    References
    ----------
    .. [1] "Including human performance in the dynamic
       model of a sailing yacht: a MATLAB-Simulink based tool," section 6.2.
    """
    try:
        sc = COEFFICIENT_SETS[name]
    except KeyError:
        raise KeyError(f"unknown sail coefficient set {name!r}; known sets: "
                       f"{', '.join(sorted(COEFFICIENT_SETS))}") from None
    hit = _XY_CACHE.get(name)
    if hit is None or hit[0] is not sc:
        hit = (sc, np.asarray(sc.awa_cl), np.asarray(sc.cl), np.asarray(sc.awa_cd), np.asarray(sc.cd))
        _XY_CACHE[name] = hit
    a = _abs_angle(awa)
    cl = np.interp(a, hit[1], hit[2])
    cdp = np.interp(a, hit[3], hit[4])
    if np.ndim(cl) == 0:
        return float(cl), float(cdp)
    return cl, cdp


# =====================================================================================
# Sail plan: combination, trim, effective height, centre of effort
# =====================================================================================

def area_weights(areas):
    r"""Area weights of the sails of a plan, eq. (7) of [1].

    .. math::

        w_i = \frac{A_i}{A_{REF}} = \frac{A_i}{\sum_j A_j}

    Parameters
    ----------
    areas : array_like, shape (..., n_sails)
        Sail areas [m2]; the sail index is the last axis. The sum must be positive.

    Returns
    -------
    w : ndarray, shape (..., n_sails)
        Weights, summing to one along the last axis [-].

    References
    ----------
    .. [1] "Including human performance in the dynamic
       model of a sailing yacht: a MATLAB-Simulink based tool," section 6.2.
    """
    a = np.asarray(areas, dtype=float)
    total = np.sum(a, axis=-1, keepdims=True)
    if np.any(total <= 0.0):
        raise ValueError("the sail areas of a plan must sum to a positive value")
    return a / total  # Eq. (7) [1]


def combine_sails(cl, cdp, areas, blanketing=None):
    r"""Lift and linear parasite drag of a sail plan from those of its sails, eqs. (5)-(7) of [1].

    .. math::

        C_{L,X} = \sum_i C_{L,i} B_i w_i, \qquad
        C_{D,P} = \sum_i C_{DP,i} B_i w_i, \qquad
        w_i = A_i / \sum_j A_j

    Parameters
    ----------
    cl : array_like, shape (..., n_sails)
        Lift coefficient of each sail [-]; the sail index is the LAST axis.
    cdp : array_like, shape (..., n_sails)
        Linear parasite-drag coefficient of each sail [-].
    areas : array_like, shape (n_sails,) or broadcastable to ``cl``
        Sail areas [m2].
    blanketing : array_like, optional
        Blanketing factors :math:`B_i` [-], broadcastable to ``cl``; default 1 (no blanketing,
        as the paper sets upwind).

    Returns
    -------
    cl_x : ndarray, shape (...)
        Plan lift coefficient referred to :math:`A_{REF} = \sum A_i` [-].
    cd_p : ndarray, shape (...)
        Plan linear parasite-drag coefficient referred to :math:`A_{REF}` [-].

    Notes
    -----
    Eqs. (5), (6) and (7) of [1], the IMS-VPP superposition after Hazen [2]: linear superposition of
    the individual sails, no interaction terms. Sail order is arbitrary but must match in all inputs.

    References
    ----------
    .. [1] "Including human performance in the dynamic
       model of a sailing yacht: a MATLAB-Simulink based tool," section 6.2.
    .. [2] G. S. Hazen, "A model of sail aerodynamics for diverse rig types," in *Proc. New England
       Sailing Yacht Symp.*, New London, CT, USA, 1980.
    """
    cl = np.asarray(cl, dtype=float)
    cdp = np.asarray(cdp, dtype=float)
    w = area_weights(areas)  # Eq. (7) [1]
    b = 1.0 if blanketing is None else np.asarray(blanketing, dtype=float)
    cl_x = np.sum(cl * b * w, axis=-1)  # Eq. (5) [1]
    cd_p = np.sum(cdp * b * w, axis=-1)  # Eq. (6) [1]
    return cl_x, cd_p


def orc_quadratic_drag_factor(kq, cl, areas, blanketing=None):
    r"""Plan quadratic parasite-drag factor with the ORC weighting (alternative to the paper's sum).

    .. math::

        K_{q} = \frac{\sum_i K_{q,i}\, C_{L,i}^2 A_i B_i}{A_{REF}\, C_{L,X}^2},
        \qquad\text{so that}\qquad K_q C_{L,X}^2 = \sum_i w_i B_i K_{q,i} C_{L,i}^2

    Parameters
    ----------
    kq : array_like, shape (n_sails,) or broadcastable to ``cl``
        Per-sail factors ``kp`` [-] (e.g. the Python-VPP values in :data:`COEFFICIENT_SETS`).
    cl : array_like, shape (..., n_sails)
        Lift coefficient of each sail [-].
    areas : array_like, shape (n_sails,)
        Sail areas [m2].
    blanketing : array_like, optional
        Blanketing factors [-], default 1.

    Returns
    -------
    kq_plan : ndarray, shape (...)
        Plan factor for eq. (9) [-]; 0 where :math:`C_{L,X} = 0`.

    Notes
    -----
    The paper ([1], text after eq. (9)) sums the sails' :math:`K_q`; the ORC VPP [2] (and
    Python-VPP) weights them by :math:`C_{L,i}^2 A_i` as above. For a main + jib the ORC weighted
    value of the Python-VPP factors (~0.015) is close to the paper's :math:`K_q = 0.016`.

    References
    ----------
    .. [1] "Including human performance in the dynamic
       model of a sailing yacht: a MATLAB-Simulink based tool," section 6.2.
    .. [2] Offshore Racing Congress, "ORC VPP Documentation 2013," ORC, 2013.
    """
    cl = np.asarray(cl, dtype=float)
    w = area_weights(areas)
    b = 1.0 if blanketing is None else np.asarray(blanketing, dtype=float)
    num = np.sum(np.asarray(kq, dtype=float) * cl**2 * w * b, axis=-1)
    cl_x = np.sum(cl * w * b, axis=-1)
    den = cl_x**2
    return np.divide(num, den, out=np.zeros_like(num), where=den > 0.0)


def effective_rig_height(mast_height, awa, smooth=True):
    r"""Effective rig height :math:`H_E` of the induced-drag term, paper section 6.2 of [1].

    .. math::

        H_E = k(|AWA|)\, H_{mast}, \qquad
        k = \begin{cases}
            1.10 & |AWA| \le 30^\circ \\
            1.05 + 0.05 \cos\left(\pi \dfrac{|AWA| - 30^\circ}{60^\circ}\right) & 30^\circ < |AWA| < 90^\circ \\
            1.00 & |AWA| \ge 90^\circ
        \end{cases}

    Parameters
    ----------
    mast_height : float or ndarray
        Masthead height above the waterline [m].
    awa : float or ndarray
        Apparent wind angle [rad], either sign.
    smooth : bool, default True
        ``True``: the half-cosine transition above (continuous slope, kinder to the VPP solver);
        ``False``: a linear ramp from 1.10 at 30 deg to 1.00 at 90 deg.

    Returns
    -------
    h_eff : float or ndarray
        Effective rig height [m].

    Notes
    -----
    [1] (text after eq. (9)): "H_E is normally taken as 110 % of the geometric rig height
    (masthead) when sailing upwind, drops past 30 deg awa until the value of 100 % is achieved in
    beam reach conditions". The shape of the drop is not given; 90 deg is taken as the beam reach.
    The ORC VPP's finer version is :func:`orc_kheff` times an effective-span correction [2].

    References
    ----------
    .. [1] "Including human performance in the dynamic
       model of a sailing yacht: a MATLAB-Simulink based tool," section 6.2.
    .. [2] Offshore Racing Congress, "ORC VPP Documentation 2013," ORC, 2013.
    """
    a = _abs_angle(awa)
    lo, hi = math.radians(30.0), math.radians(90.0)
    s = np.clip((a - lo) / (hi - lo), 0.0, 1.0)
    if smooth:
        k = 1.05 + 0.05 * np.cos(np.pi * s)
    else:
        k = 1.10 - 0.10 * s
    h = np.asarray(mast_height, dtype=float) * k
    return float(h) if np.ndim(h) == 0 else h


def orc_kheff(awa):
    """ORC effective-height factor kheff at ``|awa|`` [-] (table :data:`ORC_KHEFF`, held beyond 90 deg).

    Parameters
    ----------
    awa : float or ndarray
        Apparent wind angle [rad].

    Returns
    -------
    kheff : float or ndarray
        Factor [-]; ORC multiplies it by an effective-span correction (about 1.1, header of the
        source table) and by the rig height to get the effective height upwind [1].

    References
    ----------
    .. [1] Offshore Racing Congress, "ORC VPP Documentation 2013," ORC, 2013.
    """
    k = np.interp(_abs_angle(awa), ORC_KHEFF_AWA, ORC_KHEFF)
    return float(k) if np.ndim(k) == 0 else k


#: Sail kinds set flying (no stay): a plan holding one takes ORC's downwind effective height
#: (:func:`orc_effective_height`); the same group as the loader's mutually exclusive flying sails.
FLYING_KINDS = ("spinnaker", "asymmetric", "code0")


def orc_effective_span_correction(roach, fractionality, overlap):
    r"""ORC effective-span correction of the main + headsail plan (ORC VPP 2013 [1], section 5).

    .. math::

        c_{span} = 1.1 + 0.08\,(ROACH - 0.2)
                   + 0.5\,(0.68 + 0.31\,FRACTIONALITY + 0.0075\,OVERLAP - 1.1)

    Parameters
    ----------
    roach : float
        Main roach :math:`A_{main} / (0.5 P E) - 1` [-].
    fractionality : float
        Foretriangle height over the main's hoist, :math:`I / (P + BAD)` [-] (1 = masthead rig).
    overlap : float
        Headsail overlap :math:`LPG / J` [-].

    Returns
    -------
    span_correction : float
        Factor :math:`c_{span}` [-] of :func:`orc_effective_height` (YD-41: 1.029).

    Notes
    -----
    The formula of the ORC VPP Documentation 2013 [1] as transcribed in Python-VPP [2]
    (``AeroMod._measure_sails``, ``eff_span_corr``); the overlap coefficient is 0.0075 there and
    0.075 in ydeos_aerodynamics (``data/sails/orc_aero_aux_tables.csv`` header). racelab takes
    0.0075: with 0.075 a 150 % genoa would add 0.05 to the span, more than the whole roach term.

    References
    ----------
    .. [1] Offshore Racing Congress, "ORC VPP Documentation 2013," ORC, 2013.
    .. [2] M. Lauber, "Python-VPP," https://github.com/marinlauber/Python-VPP (MIT), 2020,
       ``src/AeroMod.py``.
    """
    return (1.1 + 0.08 * (roach - 0.2)
            + 0.5 * (0.68 + 0.31 * fractionality + 0.0075 * overlap - 1.1))


def orc_spinnaker_height_ratio(*, p, bad, i, hbi, ce=1.0):
    r"""ORC downwind effective height over the masthead height (ORC VPP 2013 [1], section 5).

    .. math::

        \frac{H_{E,spi}}{H_{mast}} = \frac{t_f + HBI}{b}, \qquad
        t_f = \left(0.16\,\frac{CE - 0.024}{P} + 0.94\right) P + BAD, \qquad
        b = \max(P + BAD,\ I), \qquad H_{mast} = b + HBI

    Parameters
    ----------
    p, bad : float
        Main luff and boom height above the sheer [m].
    i : float
        Foretriangle height above the sheer [m].
    hbi : float
        Height of the sheer (base of I) above the waterline [m].
    ce : float, default 1.0
        ORC's main ``CE`` parameter of :math:`t_f` [-] (Python-VPP sets 1).

    Returns
    -------
    ratio : float
        :math:`H_{E,spi} / H_{mast}` [-] (YD-41: 1.054).

    Notes
    -----
    ORC [1] takes the effective height of a plan with a spinnaker set as
    :math:`H_{E,spi} = (b + HBI)\, r\, (t_f + HBI) / b`, independent of the apparent wind angle
    (no kheff table), where :math:`t_f + HBI` (``heff_height_max_spi``) is the height of the top of
    the main's effective span above the water; transcribed from Python-VPP [2]
    (``AeroMod._heff``, ``heff_height_max_spi``). The reef :math:`r` enters racelab's eq. (9)
    (:func:`trimmed_coefficients`), so the ratio here is that of the full plan.

    References
    ----------
    .. [1] Offshore Racing Congress, "ORC VPP Documentation 2013," ORC, 2013.
    .. [2] M. Lauber, "Python-VPP," https://github.com/marinlauber/Python-VPP (MIT), 2020,
       ``src/AeroMod.py``.
    """
    tf = (0.16 * (ce - 0.024) / p + 0.94) * p + bad
    b = max(p + bad, i)
    return (tf + hbi) / b


def orc_effective_height(mast_height, awa, *, span_correction, flying=False, spinnaker_height=1.0):
    r"""Effective rig height :math:`H_E` of the induced-drag term, ORC VPP 2013 [1] (section 5).

    .. math::

        H_E = \begin{cases}
            c_{span}\; k_{heff}(\min(|AWA|, 90^\circ))\; H_{mast} & \text{main + headsail} \\
            k_{spi}\; H_{mast} & \text{a spinnaker set (any AWA)}
        \end{cases}

    Parameters
    ----------
    mast_height : float or ndarray
        Masthead height above the waterline :math:`H_{mast}` [m] (ORC's :math:`b + HBI`).
    awa : float or ndarray
        Apparent wind angle [rad], either sign (racelab passes the heeled, effective angle).
    span_correction : float
        :math:`c_{span}` of :func:`orc_effective_span_correction` [-] (``Rig.span_correction``).
    flying : bool, default False
        True for a plan holding a sail set flying (:data:`FLYING_KINDS`: spinnaker, asymmetric,
        code zero).
    spinnaker_height : float, default 1.0
        :math:`k_{spi} = H_{E,spi} / H_{mast}` of :func:`orc_spinnaker_height_ratio` [-]
        (``Rig.spinnaker_height``).

    Returns
    -------
    h_eff : float or ndarray
        Effective rig height [m], shape of ``awa``.

    Notes
    -----
    Replaces the paper's constant 1.10 falling to 1.00 at the beam reach
    (:func:`effective_rig_height`, [2] text after eq. (9)) by ORC's finer model [1] as
    transcribed in Python-VPP [3] (``AeroMod._heff``): upwind sails take the table
    :data:`ORC_KHEFF` (1.16-1.22 at AWA 10-27 deg, below 1 past 40 deg, 0.80 from 70 deg; the
    AWA is clipped to 90 deg) times the rig's span correction; with a spinnaker set the height is
    the constant :math:`k_{spi} H_{mast}` (kheff does not apply). A code zero, set flying like a
    spinnaker, takes the downwind branch too (racelab's choice: no built-in or imported yacht
    carries one).

    References
    ----------
    .. [1] Offshore Racing Congress, "ORC VPP Documentation 2013," ORC, 2013.
    .. [2] "Including human performance in the dynamic
       model of a sailing yacht: a MATLAB-Simulink based tool," section 6.2.
    .. [3] M. Lauber, "Python-VPP," https://github.com/marinlauber/Python-VPP (MIT), 2020,
       ``src/AeroMod.py``.
    """
    a = _abs_angle(awa)
    if flying:
        k = np.full(np.shape(a), float(spinnaker_height))
    else:
        k = span_correction * np.interp(np.minimum(a, 0.5 * _PI), ORC_KHEFF_AWA, ORC_KHEFF)
    h = np.asarray(mast_height, dtype=float) * k
    return float(h) if np.ndim(h) == 0 else h


def orc_fcdmult(flat):
    """ORC parasite-drag multiplier fcdmult versus the trim parameter FLAT [-] (:data:`ORC_FCDMULT`).

    Parameters
    ----------
    flat : float or ndarray
        Flattening parameter in [0, 1] [-] (end values held outside).

    Returns
    -------
    fcdmult : float or ndarray
        Multiplier of the parasite drag in the ORC drag formula [-] [1].

    References
    ----------
    .. [1] Offshore Racing Congress, "ORC VPP Documentation 2013," ORC, 2013.
    """
    m = np.interp(np.asarray(flat, dtype=float), ORC_FCDMULT_FLAT, ORC_FCDMULT)
    return float(m) if np.ndim(m) == 0 else m


def trimmed_coefficients(cl_x, cd_p, reef, flat, kq, area_ref, h_eff):
    r"""Total lift and drag coefficients of a trimmed sail plan, eqs. (8)-(9) of [1].

    .. math::

        C_{L} = r^2 f\, C_{L,X}

        C_{D} = r^2 C_{D,P} + K_q (r f C_{L,X})^2 + \frac{A_{REF}\,(r f C_{L,X})^2}{\pi H_E^2}

    Parameters
    ----------
    cl_x : float or ndarray
        Plan lift coefficient (:func:`combine_sails`) [-].
    cd_p : float or ndarray
        Plan linear parasite-drag coefficient [-].
    reef : float or ndarray
        Reef parameter :math:`r` in (0, 1] [-] (1 = full sail).
    flat : float or ndarray
        Flat parameter :math:`f` in (0, 1] [-] (1 = full power).
    kq : float or ndarray
        Plan quadratic parasite-drag factor :math:`K_q` [-] (paper: sum over the sails, 0.016 for
        main + jib).
    area_ref : float or ndarray
        Reference area :math:`A_{REF} = \sum A_i` of the unreefed plan [m2].
    h_eff : float or ndarray
        Effective rig height :math:`H_E` [m] (:func:`orc_effective_height`; the paper's
        :func:`effective_rig_height`).

    Returns
    -------
    cl : float or ndarray
        Total lift coefficient referred to :math:`A_{REF}` [-].
    cd : float or ndarray
        Total drag coefficient referred to :math:`A_{REF}` [-].

    Notes
    -----
    Eq. (8) and eq. (9) of [1] (IMS-VPP trim parameters). Both coefficients stay referred to the
    full, unreefed :math:`A_{REF}`, so the forces are :math:`L = q A_{REF} C_L`,
    :math:`D = q A_{REF} C_D`. Eq. (9) is what a plan of reefed area :math:`r^2 A_{REF}` and
    reefed height :math:`r H_E` with lift :math:`f C_{L,X}` gives when re-referred to
    :math:`A_{REF}`: induced drag :math:`L^2/(q \pi (r H_E)^2)` becomes the last term.

    References
    ----------
    .. [1] "Including human performance in the dynamic
       model of a sailing yacht: a MATLAB-Simulink based tool," section 6.2.
    """
    cl_x = np.asarray(cl_x, dtype=float)
    r2 = np.square(reef)
    clr = np.asarray(reef, dtype=float) * flat * cl_x  # r f C_L,X
    cl = r2 * flat * cl_x  # Eq. (8) [1]
    cd = r2 * cd_p + kq * clr**2 + area_ref * clr**2 / (np.pi * np.square(h_eff))  # Eq. (9) [1]
    if np.ndim(cl) == 0 and np.ndim(cd) == 0:
        return float(cl), float(cd)
    return cl, cd


def centre_of_effort_height(z_ce_opt, reef, twist):
    r"""Height of the centre of effort of a trimmed plan, eq. (10) of [1] (Jackson's extension).

    .. math::

        Z_{CE} = Z_{CE}^{opt}\, r\, (1 - t)

    Parameters
    ----------
    z_ce_opt : float or ndarray
        Height of the untrimmed plan's centre of effort above the waterline [m]
        (:func:`plan_centre_of_effort`).
    reef : float or ndarray
        Reef parameter :math:`r` in (0, 1] [-].
    twist : float or ndarray
        Twist parameter :math:`t` in [0, 1) [-]; ``t = 0`` is the untwisted reference.

    Returns
    -------
    z_ce : float or ndarray
        Height of the centre of effort above the waterline [m].

    Raises
    ------
    ValueError
        If any ``twist`` lies outside [0, 1).

    Notes
    -----
    Eq. (10) of [1]. Reading of the twist parameter: the paper's sensitivity study quotes
    "t = 1.0" for the reference crew, while eq. (10) with t = 1 puts the centre of effort at the
    waterline (Z_CE = 0). racelab therefore takes t in [0, 1) with t = 0 the untwisted reference
    (MODEL.md section 4), i.e. the paper's "t = 1.0" corresponds to racelab's ``twist = 0``;
    twisting off the head (t > 0) lowers the centre of effort and the heeling moment.

    References
    ----------
    .. [1] "Including human performance in the dynamic
       model of a sailing yacht: a MATLAB-Simulink based tool," section 6.2.
    """
    t = np.asarray(twist, dtype=float)
    if np.any((t < 0.0) | (t >= 1.0)):
        raise ValueError("twist must lie in [0, 1) (t = 0 is the untwisted reference; see the Notes)")
    z = np.asarray(z_ce_opt, dtype=float) * reef * (1.0 - t)  # Eq. (10) [1]
    return float(z) if np.ndim(z) == 0 else z


def plan_centre_of_effort(z_ce, areas, cl, cdp, blanketing=None):
    r"""Aggregate centre of effort of a sail plan from those of its sails (section 6.2 of [1]).

    .. math::

        Z_{CE}^{opt} = \frac{\sum_i z_i\, A_i B_i \sqrt{C_{L,i}^2 + C_{DP,i}^2}}
                            {\sum_i A_i B_i \sqrt{C_{L,i}^2 + C_{DP,i}^2}}

    Parameters
    ----------
    z_ce : array_like, shape (n_sails,) or (..., n_sails)
        Position of each sail's centre of effort: heights above the waterline [m], or any
        longitudinal coordinate [m]; the result is in the same coordinate.
    areas : array_like, shape (n_sails,)
        Sail areas [m2].
    cl, cdp : array_like, shape (..., n_sails)
        Lift and linear parasite-drag coefficients of each sail [-].
    blanketing : array_like, optional
        Blanketing factors [-], default 1.

    Returns
    -------
    z : ndarray, shape (...)
        Aggregate position [m]. Where every weight is zero (all coefficients 0, e.g. head to wind
        with a Cdp-free table) the plain area-weighted mean is returned.

    Notes
    -----
    [1] states only that "weighting factors are used which take into account A_i and the individual
    force coefficients"; the weight :math:`A_i \sqrt{C_{L,i}^2 + C_{DP,i}^2}` (the magnitude of each
    sail's 2-D force) is the one of the IMS/ORC VPP implementations [2].

    References
    ----------
    .. [1] "Including human performance in the dynamic
       model of a sailing yacht: a MATLAB-Simulink based tool," section 6.2.
    .. [2] Offshore Racing Congress, "ORC VPP Documentation 2013," ORC, 2013.
    """
    z = np.asarray(z_ce, dtype=float)
    a = np.asarray(areas, dtype=float)
    b = 1.0 if blanketing is None else np.asarray(blanketing, dtype=float)
    wf = a * b * np.hypot(np.asarray(cl, dtype=float), np.asarray(cdp, dtype=float))
    z, wf = np.broadcast_arrays(z, wf)
    num = np.sum(z * wf, axis=-1)
    den = np.sum(wf, axis=-1)
    za = np.broadcast_to(np.sum(z * a, axis=-1) / np.sum(a, axis=-1), num.shape)  # area fallback
    out = np.where(den > 0.0, num / np.where(den > 0.0, den, 1.0), za)
    return float(out) if np.ndim(out) == 0 else out


# =====================================================================================
# Apparent wind and force components
# =====================================================================================

def apparent_wind(tws, twa, u, v):
    r"""Apparent wind speed and angle in the horizontal body frame.

    .. math::

        \mathbf{w}_T = -TWS\,(\cos TWA,\ \sin TWA), \qquad
        \mathbf{w}_A = \mathbf{w}_T - (u, v)

        AWS = |\mathbf{w}_A|, \qquad AWA = \operatorname{atan2}(TWS \sin TWA + v,\ TWS \cos TWA + u)

    Parameters
    ----------
    tws : float or ndarray
        True wind speed [m/s] (at the height of interest, see :func:`wind_gradient`).
    twa : float or ndarray
        True wind angle relative to the bow (heading), + = from starboard [rad].
    u : float or ndarray
        Surge velocity, body x forward [m/s].
    v : float or ndarray
        Sway velocity, body y starboard [m/s] (leeway to port on starboard tack: v < 0). For the
        wind at a sail's centre of effort add the rotational terms, e.g. ``v + r x_ce + p z_ce``.

    Returns
    -------
    aws : float or ndarray
        Apparent wind speed [m/s].
    awa : float or ndarray
        Angle the apparent wind comes FROM relative to the bow, in (-pi, pi], signed like ``twa``
        (+ = from starboard) [rad]. Undefined (atan2 of rounding noise) when ``aws`` ~ 0.

    Notes
    -----
    :math:`\mathbf{w}_T` is the velocity of the air (where it moves TO) in the horizontal body axes
    of :mod:`racelab.physics`; the wind felt on board is that minus the boat's velocity, and the
    angle is that of :math:`-\mathbf{w}_A` (where it comes FROM). Checks: headway (u > 0) makes
    :math:`|AWA| < |TWA|` and, upwind, :math:`AWS > TWS`. Leeway to port (v < 0) on starboard
    tack *reduces* AWA measured from the bow when the apparent wind is forward of the beam (the
    sideways motion adds a wind component from port); measured from the track through the water
    (:math:`AWA + \beta`, :math:`\beta = \operatorname{atan2}(-v, u)`) the angle is larger. It is
    the classic wind triangle solved in the track frame and rotated back by the leeway [1].

    References
    ----------
    .. [1] L. Larsson and R. E. Eliasson, *Principles of Yacht Design*, 2nd ed. London, U.K.:
       Adlard Coles Nautical, 2000.
    """
    tws = np.asarray(tws, dtype=float)
    twa = np.asarray(twa, dtype=float)
    xf = tws * np.cos(twa) + u  # components of the FROM vector -w_A
    yf = tws * np.sin(twa) + v
    aws = np.hypot(xf, yf)
    awa = np.arctan2(yf, xf)
    awa = np.where(awa <= -_PI, _PI, awa)  # keep (-pi, pi]
    if np.ndim(aws) == 0:
        return float(aws), float(awa)
    return aws, awa


#: Constants of ORC's aerodynamic heel (:func:`orc_aero_heel`) [rad].
ORC_AERO_HEEL_C = math.radians(10.0)
ORC_AERO_HEEL_REF = math.radians(30.0)


def orc_aero_heel(phi):
    r"""Heel angle the ORC VPP uses for the apparent wind in the heeled sail plane ("phi_up").

    .. math::

        \phi_{up} = \min\left(\tfrac12\left(|\phi| + 10^\circ \left(\frac{|\phi|}{30^\circ}\right)^2\right),\ |\phi|\right)

    Parameters
    ----------
    phi : float or ndarray
        Heel angle [rad], either sign.

    Returns
    -------
    phi_up : float or ndarray
        Heel for :func:`heeled_apparent_wind` [rad], in [0, |phi|]: half the heel when small,
        20 deg at 30 deg, equal to the heel at 90 deg (and beyond, where the min holds it).

    Notes
    -----
    The ORC VPP [1] reads its sail tables and the dynamic pressure at the apparent wind corrected
    for heel with this reduced heel, not the geometric one (eq. (5.51) of its documentation as
    cited by Python-VPP [2], ``AeroMod.phi_up``; the reference copy
    ``shared/data/sails/orc_aero_aux_tables.csv`` abbreviates it as "10*(phi/30)^2 deg", the
    second term). The geometric heel still projects the side force (``Y_S = F_n cos(phi)``) and
    places the centre of effort. The min only matters past 90 deg (a knocked-down boat), where the
    formula would exceed the heel. Measured effect (docs/vpp-validation.md): YD-41 mean |error|
    0.385 -> 0.358 kn, ORC beat VMG bias -2.0 -> -1.3 %.

    References
    ----------
    .. [1] Offshore Racing Congress, "ORC VPP Documentation 2013," ORC, 2013.
    .. [2] M. Lauber, "Python-VPP," https://github.com/marinlauber/Python-VPP (MIT), 2020,
       ``src/AeroMod.py``.
    """
    a = np.abs(np.asarray(phi, dtype=float))
    up = np.minimum(a, 0.5 * (a + ORC_AERO_HEEL_C * (a / ORC_AERO_HEEL_REF) ** 2))
    return float(up) if np.ndim(up) == 0 else up


def heeled_apparent_wind(aws, awa, phi):
    r"""Apparent wind in the heeled sail plane (effective AWS and AWA), MODEL.md section 4.

    .. math::

        AWA_e = \operatorname{atan2}(\sin AWA \cos\phi,\ \cos AWA)
              \;(= \arctan(\tan AWA \cos\phi)\ \text{for}\ |AWA| < 90^\circ)

        AWS_e = AWS \sqrt{\cos^2 AWA + \sin^2 AWA \cos^2\phi}

    Parameters
    ----------
    aws : float or ndarray
        Apparent wind speed in the horizontal body frame [m/s].
    awa : float or ndarray
        Apparent wind angle in the horizontal body frame [rad].
    phi : float or ndarray
        Heel angle [rad] (either sign; the result depends on :math:`\cos\phi` only).

    Returns
    -------
    aws_e : float or ndarray
        Wind speed in the plane normal to the mast [m/s].
    awa_e : float or ndarray
        Angle from the bow in that plane, same sign as ``awa`` [rad].

    Notes
    -----
    Heeling rotates the mast by :math:`\phi` about the x axis. The horizontal apparent wind has a
    component :math:`AWS \cos AWA` along x and :math:`AWS \sin AWA` across; of the latter only
    :math:`AWS \sin AWA \cos\phi` lies in the heeled section plane, the rest runs along the mast
    and does not load the sails. The atan2 form is valid for all :math:`|AWA| \le \pi`. The force
    model (:mod:`racelab.physics.forces`) passes ORC's reduced heel "phi_up" [1]
    (:func:`orc_aero_heel`), not the geometric heel.

    References
    ----------
    .. [1] Offshore Racing Congress, "ORC VPP Documentation 2013," ORC, 2013.
    """
    aws = np.asarray(aws, dtype=float)
    awa = np.asarray(awa, dtype=float)
    c = np.cos(phi)
    s_e = np.sin(awa) * c
    c_e = np.cos(awa)
    awa_e = np.arctan2(s_e, c_e)
    aws_e = aws * np.hypot(c_e, s_e)
    if np.ndim(aws_e) == 0 and np.ndim(awa_e) == 0:
        return float(aws_e), float(awa_e)
    return aws_e, awa_e


def sail_force_components(lift, drag, awa):
    r"""Drive and heeling force of the sails from lift and drag, in the heeled sail plane.

    .. math::

        F_x = L \sin|AWA| - D \cos AWA

        F_n = -\operatorname{sign}(AWA)\,\left(L \cos AWA + D \sin|AWA|\right)

    Parameters
    ----------
    lift : float or ndarray
        Lift :math:`L = q A_{REF} C_L` [N] (may be negative where a table has :math:`C_L < 0`).
    drag : float or ndarray
        Drag :math:`D = q A_{REF} C_D` [N], :math:`\ge 0`.
    awa : float or ndarray
        Effective apparent wind angle in the sail plane (:func:`heeled_apparent_wind`) [rad],
        in (-pi, pi] (other values are wrapped).

    Returns
    -------
    fx : float or ndarray
        Drive along the body x axis, + forward [N].
    fn : float or ndarray
        Force normal to the mast plane along the heeled y axis, + to starboard [N]. For
        ``awa > 0`` (starboard tack) the heeling force pushes to PORT, ``fn < 0``; it mirrors with
        the tack: ``fn(-awa) = -fn(awa)``.

    Notes
    -----
    Derivation (x forward, y starboard, in the sail plane). The apparent wind comes FROM the unit
    vector :math:`\mathbf{e}_w = (\cos AWA, \sin AWA)`, so the air moves along
    :math:`-\mathbf{e}_w` and drag is :math:`\mathbf{D} = -D\,\mathbf{e}_w`. Lift is perpendicular
    to the flow, towards the sails' leeward (suction) side, which is the side that gives forward
    drive: :math:`\mathbf{e}_L = s\,(\sin AWA, -\cos AWA)` with :math:`s = \operatorname{sign}(AWA)`
    (check: AWA = +90 deg gives (1, 0), pure drive; AWA = +30 deg gives forward and to port).
    Adding, :math:`F_x = L s \sin AWA - D\cos AWA = L\sin|AWA| - D\cos AWA` and
    :math:`F_n = -L s \cos AWA - D \sin AWA = -s(L\cos AWA + D\sin|AWA|)`, valid for any AWA. Aft of
    the beam :math:`\cos AWA < 0`, so lift pulls to windward and only the drag heels the boat. At
    AWA = 0, ``s = 0`` (no side force); at AWA = pi, ``s = +1``: the lateral lift changes side at
    a dead run (the gybe), so tables with :math:`C_L(\pi) \ne 0` give a jump there. Usual VPP form
    of the magnitudes: drive :math:`L\sin AWA - D\cos AWA`, heeling :math:`L\cos AWA + D\sin AWA`
    (MODEL.md section 4, [1]). In racelab's horizontal body axes the side force is
    :math:`Y_S = F_n\cos\phi` and, applied at height :math:`h` above the roll axis, the roll moment
    is :math:`K_S = +F_n h` (port-going force high up heels to port, K < 0).

    References
    ----------
    .. [1] L. Larsson and R. E. Eliasson, *Principles of Yacht Design*, 2nd ed. London, U.K.:
       Adlard Coles Nautical, 2000.
    """
    lift = np.asarray(lift, dtype=float)
    drag = np.asarray(drag, dtype=float)
    a = np.asarray(awa, dtype=float)
    abs_a = _abs_angle(a)  # |wrap_pi(awa)|, identical for awa and -awa
    s = np.sign(np.sin(a)) * (abs_a < _PI) + (abs_a >= _PI)  # sign of wrap_pi(awa); +1 at pi
    c = np.cos(abs_a)
    fx = lift * np.sin(abs_a) - drag * c
    fn = -s * (lift * c + drag * np.sin(abs_a))
    if np.ndim(fx) == 0 and np.ndim(fn) == 0:
        return float(fx), float(fn)
    return fx, fn


def wind_gradient(tws_ref, z, z_ref=10.0, exponent=None, roughness=None):
    r"""True wind speed at height ``z`` from a power law or a logarithmic profile.

    .. math::

        TWS(z) = TWS_{ref} \left(\frac{z}{z_{ref}}\right)^{\alpha}
        \qquad\text{or}\qquad
        TWS(z) = TWS_{ref} \frac{\ln(z / z_0)}{\ln(z_{ref} / z_0)}

    Parameters
    ----------
    tws_ref : float or ndarray
        True wind speed at the reference height [m/s].
    z : float or ndarray
        Height above the water [m]; heights :math:`\le 0` (power law) or :math:`\le z_0` (log law)
        give 0.
    z_ref : float, default 10.0
        Reference height [m] (10 m: the meteorological standard).
    exponent : float, optional
        Power-law exponent :math:`\alpha` [-]; about 0.11 over the open sea in near-neutral
        conditions [1].
    roughness : float, optional
        Roughness length :math:`z_0` [m] of the log law; about 2e-4 m over the open sea [2].

    Returns
    -------
    tws : float or ndarray
        True wind speed at ``z`` [m/s].

    Raises
    ------
    ValueError
        Unless exactly one of ``exponent`` and ``roughness`` is given (one parameterization per
        call), or if ``roughness <= 0`` or ``z_ref`` is not above it.

    Notes
    -----
    Optional refinement named in MODEL.md section 4 (not in [3]): evaluate the true wind at each
    sail's centre of effort before :func:`apparent_wind`.

    References
    ----------
    .. [1] S. A. Hsu, E. A. Meindl and D. B. Gilhousen, "Determining the power-law wind-profile
       exponent under near-neutral stability conditions at sea," *J. Appl. Meteorol.*, vol. 33,
       no. 6, pp. 757-765, 1994.
    .. [2] J. Wieringa, "Updating the Davenport roughness classification," *J. Wind Eng. Ind.
       Aerodyn.*, vol. 41, no. 1-3, pp. 357-368, 1992.
    .. [3] "Including human performance in the dynamic
       model of a sailing yacht: a MATLAB-Simulink based tool."
    """
    if (exponent is None) == (roughness is None):
        raise ValueError("give exactly one of exponent (power law) or roughness (log law)")
    tws_ref = np.asarray(tws_ref, dtype=float)
    z = np.asarray(z, dtype=float)
    if exponent is not None:
        ratio = np.clip(z, 0.0, None) / z_ref
        out = tws_ref * np.power(ratio, exponent)
    else:
        z0 = float(roughness)
        if z0 <= 0.0 or z_ref <= z0:
            raise ValueError("roughness must be positive and below z_ref")
        zz = np.maximum(z, z0)
        out = tws_ref * np.log(zz / z0) / math.log(z_ref / z0)
    return float(out) if np.ndim(out) == 0 else out
