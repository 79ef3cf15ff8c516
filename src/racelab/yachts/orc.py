"""Yachts from ORC certificates (the jieter/orc-data JSON export).

An ORC certificate in that export gives LOA, maximum beam, draft, displacement (without crew), the
rated sail areas (main, genoa, symmetric and asymmetric spinnaker), the crew weight, the wetted
surface WSS and the ORC VPP polar. It does **not** give LWL, BWL, canoe-body draft, prismatic and
midship coefficients, appendage geometry, rig dimensions or a righting-moment curve. This module
estimates each of those from what is given, one small documented function per estimate, and
assembles a :class:`racelab.physics.yacht.Yacht` that always validates (estimates are clipped into
the valid ranges and every clip is recorded). ``docs/orc-import.md`` lists every formula with its
measured accuracy against published class figures (``tests/yachts/test_orc.py``).

Public functions
----------------
:func:`read_certificates` (file -> list of records), :func:`find_certificate` (by sail number),
:func:`yacht_from_orc` (record -> Yacht), :func:`orc_estimates` (record -> all estimated numbers,
with the list of clips), :func:`orc_reference_polar` (record -> NumPy arrays of the ORC polar, for
validating racelab's VPP), and the estimates ``estimate_*``.

The data are owned by the Offshore Racing Congress (data.orc.org); racelab uses them for
validation only and ships none of them.

References
----------
.. [1] J. A. Keuning, U. B. Sonnenberg, "Approximation of the hydrodynamic forces on a sailing
   yacht based on the 'Delft Systematic Yacht Hull Series'," 15th Int. Symp. on Yacht Design and
   Construction (HISWA), Amsterdam, 1998 (canoe-body wetted surface, eq. for S_c).
.. [2] L. Larsson, R. E. Eliasson, M. Orych, *Principles of Yacht Design*, 4th ed., Adlard Coles,
   2014 (YD-41 design data, as shipped with Python-VPP: ``shared/data/reference``).
.. [3] Offshore Racing Congress, *ORC VPP Documentation*, 2013 (sail centre-of-effort heights
   0.39 P and 0.39 I; sail coefficient sets).
.. [4] C. B. Barrass, D. R. Derrett, *Ship Stability for Masters and Mates*, 7th ed.,
   Butterworth-Heinemann, 2012 (Morrish's centre of buoyancy; waterplane inertia coefficient).
"""

from __future__ import annotations

import difflib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from racelab.errors import ConfigError
from racelab.physics.constants import RHO_WATER
from racelab.physics.sails import orc_effective_span_correction, orc_spinnaker_height_ratio
from racelab.physics.yacht import Foil, Hull, Rig, Sail, SailPlan, Stability, Yacht

__all__ = [
    "read_certificates", "find_certificate", "yacht_from_orc", "orc_estimates", "orc_reference_polar",
    "OrcEstimates", "RigDimensions",
    "estimate_lwl", "estimate_lwl_from_wetted_surface", "estimate_bwl", "estimate_canoe_draft",
    "dsyhs_canoe_wetted_area", "estimate_freeboard", "estimate_appendage_areas", "estimate_keel",
    "estimate_rudder", "estimate_rig", "headsail_overlap", "estimate_gm", "estimate_gz_table",
]

RHO_LEAD = 11340.0  #: density of lead [kg/m3]; the ballast is taken as a lead bulb
DEFAULT_YEAR = 1995  #: series year assumed when a record has none (median of the 2025 data: 2004)

#: Hull-form coefficients used for every certificate: the :class:`Hull` defaults (DSYHS parents).
CP = 0.56
CM = 0.72

#: Fraction of the displacement carried as ballast in the keel bulb. Published class figures:
#: J/70 0.35, J/22 0.39, First 40.7 0.39, J/35 0.42, Farr 30 0.44, Farr 40 0.45, J/80 0.48.
BALLAST_RATIO = 0.40

_ESSENTIAL = ("loa", "beam", "draft", "displacement", "main")
_SIZE_KEYS = ("loa", "beam", "draft", "displacement", "genoa", "main", "spinnaker", "spinnaker_asym",
              "crew", "wetted_surface")


# ---------------------------------------------------------------------------------------------
# reading and finding certificates
# ---------------------------------------------------------------------------------------------
def _check_record_shape(rec, where: str) -> None:
    if not isinstance(rec, dict):
        raise ConfigError(where, f"expected an ORC certificate (a JSON object), got {type(rec).__name__}")
    for k in ("sailnumber", "boat"):
        if k not in rec:
            raise ConfigError(f"{where}.{k}", "missing: not an ORC certificate in the jieter/orc-data format "
                              "(keys sailnumber, boat.sizes, vpp)")
    if not isinstance(rec["boat"], dict) or not isinstance(rec["boat"].get("sizes"), dict):
        raise ConfigError(f"{where}.boat.sizes", "missing: not an ORC certificate in the jieter/orc-data format")


def read_certificates(path) -> list[dict]:
    """Read ORC certificates from a jieter/orc-data JSON file.

    Parameters
    ----------
    path : str or os.PathLike
        A JSON file holding either a list of certificates (``orc-data.json``) or one certificate
        (``site/data/<CTRY>/<sailno>.json``).

    Returns
    -------
    list of dict
        The certificates, unchanged (a single record comes back as a one-element list).

    Raises
    ------
    ConfigError
        If the file is missing, is not JSON, or does not hold certificates in that format.
    """
    p = Path(path)
    if not p.is_file():
        raise ConfigError(str(p), "no such file")
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ConfigError(str(p), f"not a JSON file ({e})") from None
    records = [data] if isinstance(data, dict) else data
    if not isinstance(records, list):
        raise ConfigError(str(p), "expected a JSON list of ORC certificates or one certificate, "
                          f"got {type(data).__name__}")
    if not records:
        raise ConfigError(str(p), "holds no certificates")
    for i, rec in enumerate(records):
        _check_record_shape(rec, f"{p.name}[{i}]")
    return records


def _describe(rec: dict) -> str:
    b = rec.get("boat", {})
    name = rec.get("name") or "?"
    return f"{rec.get('sailnumber')} ({name}, {b.get('type') or '?'}, {b.get('year') or '?'})"


def _norm_sailnumber(s) -> str:
    """Upper case without spaces and dashes: ``"usa 40016"`` and ``"USA-40016"`` -> ``"USA40016"``."""
    return str(s).upper().replace(" ", "").replace("-", "")


def find_certificate(records, sailnumber: str | None = None, *, name: str | None = None) -> dict:
    """Pick one certificate by sail number.

    Parameters
    ----------
    records : list of dict
        Certificates, e.g. from :func:`read_certificates`.
    sailnumber : str, optional
        ``"CTRY/NUM"`` exactly as in the data, or a suffix of it, e.g. ``"USA40016"`` or
        ``"40016"``; case, spaces and dashes are ignored. An exact match wins over suffix matches.
        ``None`` picks the only record of a one-record list.
    name : str, optional
        Boat name (case-insensitive) to choose between certificates sharing a sail number (the 2025
        data hold 36 duplicated sail numbers, e.g. ``"TUR/TUR"``).

    Returns
    -------
    dict
        The certificate.

    Raises
    ------
    ConfigError
        ``sailnumber`` when nothing matches (the message lists close matches) or when several
        certificates match (the message lists them; pass a longer sail number or ``name``).
    """
    records = list(records)
    if sailnumber is None:
        if len(records) == 1 and name is None:
            return records[0]
        if name is None:
            raise ConfigError("sailnumber", f"{len(records)} certificates: give a sail number to choose one")
        cands = records
    else:
        q = _norm_sailnumber(sailnumber)
        exact = [r for r in records if _norm_sailnumber(r.get("sailnumber", "")) == q]
        cands = exact or [r for r in records if _norm_sailnumber(r.get("sailnumber", "")).endswith(q)]
    if name is not None:
        cands = [r for r in cands if str(r.get("name", "")).strip().upper() == name.strip().upper()]
    if len(cands) == 1:
        return cands[0]
    what = f"sail number {sailnumber!r}" + (f" and name {name!r}" if name else "")
    if len(cands) > 1:
        listed = "; ".join(_describe(r) for r in cands[:10]) + ("; ..." if len(cands) > 10 else "")
        raise ConfigError("sailnumber", f"{len(cands)} certificates match {what}: {listed}. "
                          "Give the full sail number or the boat name (name=...)")
    numbers = sorted({str(r.get("sailnumber", "")) for r in records})
    close = difflib.get_close_matches(str(sailnumber or "").upper(), [n.upper() for n in numbers], n=5, cutoff=0.6)
    by_upper = {n.upper(): n for n in numbers}
    hint = f"; close matches: {', '.join(by_upper[c] for c in close)}" if close else ""
    raise ConfigError("sailnumber", f"no certificate matches {what} among {len(records)}{hint}")


# ---------------------------------------------------------------------------------------------
# the ORC polar, for validation
# ---------------------------------------------------------------------------------------------
def orc_reference_polar(record: dict) -> dict:
    """The ORC VPP polar of a certificate as NumPy arrays (knots and degrees, as ORC gives them).

    Returns
    -------
    dict
        ``tws_kn`` (n_tws,), ``twa_deg`` (n_twa,), ``boat_speed_kn`` (n_twa, n_tws) = speed at each
        TWA (rows) and TWS (columns), ``beat_angle_deg``, ``beat_vmg_kn``, ``run_angle_deg``,
        ``run_vmg_kn`` (n_tws,) and ``sailnumber`` (str). The 2025 data have TWS 4..24 kn (9
        values) and TWA 52..150 deg (8 values). Speeds are 3600 / allowance [s/nm], two decimals.

    Raises
    ------
    ConfigError
        ``vpp...`` when the polar is missing or its arrays do not have matching lengths.
    """
    vpp = record.get("vpp")
    if not isinstance(vpp, dict):
        raise ConfigError("vpp", "the certificate has no VPP polar")
    try:
        tws = np.asarray(vpp["speeds"], dtype=float)
        twa = np.asarray(vpp["angles"], dtype=float)
    except (KeyError, TypeError, ValueError) as e:
        raise ConfigError("vpp.speeds", f"missing or not numeric ({e})") from None
    rows = []
    for a in vpp["angles"]:
        key = str(int(a)) if float(a).is_integer() else str(a)
        row = vpp.get(key)
        if row is None or len(row) != tws.size:
            raise ConfigError(f"vpp.{key}", f"expected {tws.size} boat speeds (one per TWS), got {row!r:.60}")
        rows.append(row)
    out = {"tws_kn": tws, "twa_deg": twa, "boat_speed_kn": np.asarray(rows, dtype=float),
           "sailnumber": str(record.get("sailnumber", ""))}
    for k in ("beat_angle", "beat_vmg", "run_angle", "run_vmg"):
        v = vpp.get(k)
        if v is None or len(v) != tws.size:
            raise ConfigError(f"vpp.{k}", f"expected {tws.size} values (one per TWS)")
        out[k + ("_deg" if k.endswith("angle") else "_kn")] = np.asarray(v, dtype=float)
    return out


# ---------------------------------------------------------------------------------------------
# estimates: hull
# ---------------------------------------------------------------------------------------------
def estimate_lwl(loa: float, year: int | None) -> float:
    """Waterline length from length overall and the design era [m].

    .. math::
        L_{WL} = r(y)\\, L_{OA}, \\qquad
        r(y) = \\begin{cases} 0.83 + 0.002\\,(y - 1975) & y \\ge 1975 \\\\
                               0.83 - 0.004\\,(1975 - y) & y < 1975 \\end{cases}
        \\quad\\text{clipped to } [0.66, 0.95]

    Parameters
    ----------
    loa : float
        Length overall [m].
    year : int or None
        Series (design) year of the boat; ``None`` or 0 -> :data:`DEFAULT_YEAR`.

    Notes
    -----
    Overhangs shrank steadily from the IOR era (raked stems, pinched sterns) to today's plumb bows
    and open transoms. The 1975-onwards line was fitted (and rounded) to the published class
    waterlines of nine classes in the 2025 certificates, J/22 to Farr 40 (table in
    ``tests/yachts/test_orc.py``): rms error 1.8 %, worst 4.1 % (J/80). Before 1975 the ratio is
    extrapolated down (classic yachts of the 1930s have L_WL/L_OA ~ 0.65-0.72); that branch is
    not validated. This is more robust than inverting the wetted surface
    (:func:`estimate_lwl_from_wetted_surface`, rms 21 % on the same table) because the
    certificate's WSS includes the appendages, which must be estimated too. Leave-one-out
    refits of the two constants give an rms error of 2.0 % on the same table.
    """
    y = DEFAULT_YEAR if not year else int(year)
    r = 0.83 + 0.002 * (y - 1975) if y >= 1975 else 0.83 - 0.004 * (1975 - y)
    return float(np.clip(r, 0.66, 0.95) * loa)


def estimate_bwl(beam: float) -> float:
    """Waterline beam from maximum beam [m]: :math:`B_{WL} = 0.72\\, B_{MAX}`.

    Notes
    -----
    Flared topsides put the maximum beam above the water. The ratio was calibrated with the
    stability estimate (:func:`estimate_gm`): with textbook hydrostatics, 0.72 reproduces the
    public righting moments of four ORC certificates (J/70, J/80, J/100, Farr 40) with rms 12 %,
    while 0.80 would overpredict GM by 18-54 % and 0.85 by 44-84 % (BM grows like B_WL^3). The
    one design in the reference data with both figures, the YD-41 [2], has 3.18 / 4.2 = 0.76. The
    estimate is therefore an *effective* waterline beam for stability; it also feeds T_c and the
    DSYHS ratios.
    """
    return 0.72 * float(beam)


def estimate_canoe_draft(canoe_volume: float, lwl: float, bwl: float, cp: float = CP, cm: float = CM) -> float:
    """Canoe-body draft from its volume [m].

    .. math:: T_c = \\frac{\\nabla_c}{C_P\\, C_M\\, L_{WL}\\, B_{WL}}

    (the block coefficient of the canoe body is :math:`C_B = C_P C_M`).
    """
    return float(canoe_volume / (cp * cm * lwl * bwl))


def dsyhs_canoe_wetted_area(lwl, bwl, tc, vc, cm=CM):
    """Upright canoe-body wetted area, DSYHS regression [m2] (eq. for S_c of [1]).

    The same formula as :func:`racelab.physics.hydro.canoe_wetted_area` (a test checks they agree);
    kept here so that the importer's estimates do not move if the force model's version changes.

    .. math:: S_c = \\left(1.97 + 0.171 \\frac{B_{WL}}{T_c}\\right)
                    \\left(\\frac{0.65}{C_M}\\right)^{1/3} \\sqrt{\\nabla_c L_{WL}}
    """
    return (1.97 + 0.171 * bwl / tc) * (0.65 / cm) ** (1.0 / 3.0) * np.sqrt(vc * lwl)


def estimate_freeboard(loa: float) -> float:
    """Mean freeboard [m]: :math:`f = 0.25 + 0.065\\, L_{OA}`.

    Notes
    -----
    A rationale, not a fit: 0.7 m on a 7 m sportboat, 1.05 m on a 12 m cruiser-racer, 1.3 m on a
    16 m racer; freeboard grows more slowly than length. It sets the sail heights above the water
    (the rig dimensions are deck-referenced), the windage area and the height of the hull's centre
    of gravity in :func:`estimate_gm`.
    """
    return 0.25 + 0.065 * float(loa)


# ---------------------------------------------------------------------------------------------
# estimates: appendages
# ---------------------------------------------------------------------------------------------
def estimate_appendage_areas(upwind_sail_area: float, year: int | None) -> tuple[float, float]:
    """Planform areas of keel and rudder from the upwind sail area [m2].

    .. math:: A_K = k_K(y)\\, S_A, \\quad A_R = 0.006\\, S_A, \\qquad
              k_K = 0.020 \\ (y \\ge 1995) \\ \\to\\ 0.030 \\ (y \\le 1975) \\text{ linearly}

    Notes
    -----
    The keel must carry the sails' side force with a lift coefficient that does not depend much on
    size, so its area scales with the sail area. Reference points: YD-41 [2] keel 1.69 m2 and
    rudder 0.40 m2 for ~95 m2 (1.8 %, 0.42 %); the 25.9 t yacht of Xiao & Jouffroy (2014) 8.7 m2 and
    1.17 m2 for 170 m2 (5.1 %, 0.69 %, a heavy long-keeled cruiser). Older designs carry
    longer-chord keels, hence the larger factor before 1995. The rudder factor lies between these
    references and the larger transom-hung rudders of sportboats (~1 %). The certificate's WSS
    cross-checks the sum: for the nine classes with a published LWL, WSS minus the DSYHS canoe area
    at that LWL is 0.9-1.6 times the wetted area of these fins plus a 6:1 spheroidal lead bulb.
    """
    y = DEFAULT_YEAR if not year else int(year)
    kk = float(np.interp(y, [1975.0, 1995.0], [0.030, 0.020]))
    return kk * upwind_sail_area, 0.006 * upwind_sail_area


def _sweep(year: int | None) -> float:
    """Quarter-chord sweep of the keel [rad]: 25 deg up to 1980, 5 deg from 2000 (rationale)."""
    y = DEFAULT_YEAR if not year else int(year)
    return math.radians(float(np.interp(y, [1980.0, 2000.0], [25.0, 5.0])))


def estimate_keel(*, draft: float, tc: float, area: float, lwl: float, displacement: float,
                  year: int | None, ballast_ratio: float = BALLAST_RATIO) -> dict:
    """Keel fin and bulb from draft, canoe draft and planform area.

    .. math::
        s = T - T_c, \\quad \\bar c = A_K / s, \\quad c_{root} = \\frac{2\\bar c}{1+\\lambda},\\;
        c_{tip} = \\lambda c_{root}\\ (\\lambda = 0.7), \\\\
        \\nabla_K = 0.66\\,(t/c)\\,\\bar c^2 s + \\frac{\\beta\\,\\Delta}{\\rho_{Pb}}, \\qquad
        x_{K} = 0.48\\, L_{WL}

    Returns
    -------
    dict
        Keyword arguments of :class:`racelab.physics.yacht.Foil` (span, root_chord, tip_chord,
        sweep, x_fpp, thickness, volume).

    Notes
    -----
    The span runs from the canoe body to the tip (the Foil's root is at the canoe draft). Taper
    0.7 (YD-41: 0.78). The mean chord is capped at 0.35 L_WL (long keels). The displaced volume adds
    the fin (Foil's default formula) and a lead bulb holding the ballast, ``ballast_ratio`` of the
    displacement; for integral-ballast keels this double counts at most the fin volume (~1 % of
    the displacement). The quarter chord of the mean chord sits at 0.48 L_WL, just forward of the
    default LCB (0.53 L_WL), as the ballast must lie under the centre of gravity.
    """
    span = draft - tc
    chord = min(area / span, 0.35 * lwl)
    taper = 0.7
    root = 2.0 * chord / (1.0 + taper)
    t = 0.12
    vol = 0.66 * t * chord**2 * span + ballast_ratio * displacement / RHO_LEAD
    return {"span": span, "root_chord": root, "tip_chord": taper * root, "sweep": _sweep(year),
            "x_fpp": 0.48 * lwl, "thickness": t, "volume": vol}


def estimate_rudder(*, area: float, lwl: float, tc: float, draft: float) -> dict:
    """Spade rudder from its planform area.

    .. math::
        s_R = \\min(\\sqrt{3 A_R},\\ 0.8\\,(T - 0.5 T_c)), \\quad \\bar c_R = A_R / s_R,
        \\quad \\lambda = 0.5, \\quad x_R = 0.92\\, L_{WL}, \\quad z_{root} = 0.5\\, T_c

    Notes
    -----
    Geometric aspect ratio span/mean chord = 3 (YD-41 [2]: 1.15 / 0.35 = 3.3; Xiao & Jouffroy:
    1.9 m span for 1.17 m2, 3.1); taper 0.5 (YD-41: 0.46); sweep 5 deg. The root lies at half the
    canoe draft (the hull is shallow that far aft) and the tip stays above the keel tip. The quarter
    chord sits at 0.92 L_WL, near the aft end of the waterline.
    """
    z_root = 0.5 * tc
    span = min(math.sqrt(3.0 * area), 0.8 * (draft - z_root))
    chord = area / span
    taper = 0.5
    root = 2.0 * chord / (1.0 + taper)
    return {"span": span, "root_chord": root, "tip_chord": taper * root, "sweep": math.radians(5.0),
            "x_fpp": 0.92 * lwl, "z_root": z_root, "thickness": 0.12}


# ---------------------------------------------------------------------------------------------
# estimates: rig
# ---------------------------------------------------------------------------------------------
#: ORC main area / (0.5 P E): mean over the rig table of tests/yachts/test_orc.py (1.20-1.40).
MAIN_ROACH_FACTOR = 1.29
#: P/E: mean over the same table (2.3-3.0).
MAIN_ASPECT = 2.75
#: ORC headsail area / (0.5 I LPG): mean over the same table (0.96-1.18).
JIB_FACTOR = 1.05
#: I/J: mean over the same table (2.8-3.5).
FORETRIANGLE_ASPECT = 3.25


@dataclass(frozen=True, slots=True)
class RigDimensions:
    """Estimated rig dimensions [m]; heights above the sheer (deck) unless named ``*_wl``."""

    p: float           #: main luff
    e: float           #: main foot
    i: float           #: foretriangle height (deck to forestay hoist)
    j: float           #: foretriangle base
    lpg: float         #: headsail perpendicular (overlap * J)
    bad: float         #: boom above deck
    freeboard: float   #: deck height above the waterline
    x_mast: float      #: mast from the FPP, aft + [m]
    x_stem: float      #: stem (forestay tack) from the FPP, aft + (negative: forward of it) [m]

    @property
    def mast_height_above_deck(self) -> float:
        return max(self.p + self.bad, self.i)

    @property
    def mast_height_wl(self) -> float:
        """Masthead height above the waterline [m]."""
        return self.freeboard + self.mast_height_above_deck

    @property
    def overlap(self) -> float:
        return self.lpg / self.j


def headsail_overlap(jib_area: float, main_area: float) -> float:
    """Headsail overlap LPG/J from the ratio of headsail to main area [-].

    .. math:: \\frac{LPG}{J} = \\operatorname{interp}\\left(\\frac{A_J}{A_M};\\ [0.8, 1.1] \\to [1.0, 1.5]\\right)

    Notes
    -----
    Fractional rigs with non-overlapping jibs have A_J/A_M = 0.55-0.70 (J/70, J/80, Farr 30/40,
    Melges 24), masthead rigs with 150 % genoas 1.2-1.5 (J/24, J/35); YD-41 (0.86, LPG/J 1.06)
    sits in between.
    """
    return float(np.interp(jib_area / main_area, [0.8, 1.1], [1.0, 1.5]))


def estimate_rig(main_area: float, jib_area: float, *, loa: float, lwl: float) -> RigDimensions:
    """Rig dimensions P, E, I, J, LPG, boom height and mast position from the rated sail areas.

    .. math::
        P = \\sqrt{\\frac{2 A_M (P/E)}{k_M}}, \\quad E = \\frac{P}{P/E}, \\qquad
        I = \\sqrt{\\frac{2 A_J (I/J)}{k_J\\, o}}, \\quad J = \\frac{I}{I/J}, \\quad LPG = o\\,J, \\\\
        BAD = 0.065\\, P, \\quad x_{stem} = -0.4\\,(L_{OA} - L_{WL}), \\quad x_{mast} = x_{stem} + J

    with :math:`k_M` = :data:`MAIN_ROACH_FACTOR`, P/E = :data:`MAIN_ASPECT`, :math:`k_J` =
    :data:`JIB_FACTOR`, I/J = :data:`FORETRIANGLE_ASPECT`, overlap o from :func:`headsail_overlap`.

    Notes
    -----
    The four constants are means over the published P, E, I, J of eight classes (J/22, J/24, J/70,
    J/80, J/35, Farr 30, Farr 40, Melges 24) against their ORC rated areas; accuracy on that table
    is in ``docs/orc-import.md``. ORC's rated main area includes the roach (girth measurements),
    hence k_M > 1. Boom above deck 0.065 P (YD-41: 1.0 m for P = 16.6 m). 40 % of the overhangs is
    taken forward of the FPP. With no headsail (A_J = 0), I and J default to 0.95 (P + BAD) and
    I / 3.25 so that spinnaker heights stay defined.
    """
    p = math.sqrt(2.0 * main_area * MAIN_ASPECT / MAIN_ROACH_FACTOR)
    e = p / MAIN_ASPECT
    bad = 0.065 * p
    if jib_area > 0:
        o = headsail_overlap(jib_area, main_area)
        i = math.sqrt(2.0 * jib_area * FORETRIANGLE_ASPECT / (JIB_FACTOR * o))
    else:
        o = 1.0
        i = 0.95 * (p + bad)
    j = i / FORETRIANGLE_ASPECT
    x_stem = -0.4 * max(loa - lwl, 0.0)
    return RigDimensions(p=p, e=e, i=i, j=j, lpg=o * j, bad=bad, freeboard=estimate_freeboard(loa),
                         x_mast=x_stem + j, x_stem=x_stem)


# ---------------------------------------------------------------------------------------------
# estimates: stability
# ---------------------------------------------------------------------------------------------
#: Height of the centre of gravity of everything but the ballast above the waterline, as a
#: fraction of the freeboard (hull shell, deck, interior, engine, spars). Calibrated on the four
#: certificates whose righting moment is public (see :func:`estimate_gm`).
REST_VCG_FREEBOARD = 0.9


def estimate_gm(*, lwl: float, bwl: float, tc: float, draft: float, displacement: float,
                canoe_volume: float, keel_volume: float, freeboard: float,
                ballast_ratio: float = BALLAST_RATIO) -> float:
    """Metacentric height of the bare boat [m] (without crew).

    .. math::
        GM = z_B + BM - z_G, \\quad BM = \\frac{C_I L_{WL} B_{WL}^3}{\\nabla}, \\ C_I = \\frac{C_{WP}^2}{11.75}, \\\\
        z_B = \\frac{-0.36\\,T_c\\,\\nabla_c - (T - r_b)\\,\\nabla_K}{\\nabla_c + \\nabla_K}, \\qquad
        z_G = \\beta\\,(-(T - r_b)) + (1-\\beta)\\, 0.9 f

    Heights are positive up from the waterline; :math:`r_b` is the radius of a bulb of length
    6 diameters holding the ballast, :math:`\\nabla = \\Delta/\\rho`, :math:`C_{WP} = 0.70`.

    Notes
    -----
    Canoe-body centre of buoyancy by Morrish's formula (depth = T_c (1/3)(1/2 + C_B/C_WP) ~ 0.36 T_c
    [4]); waterplane inertia coefficient C_WP^2/11.75 [4]. The ballast (``ballast_ratio`` of the
    displacement) sits in the bulb; the rest of the boat's centre of gravity is put at
    0.9 freeboard above the water. That constant and B_WL/B_MAX (:func:`estimate_bwl`) were
    calibrated against the righting moments at 1 deg heel on four ORC certificates (J/70 18.5,
    J/80 27.0, J/100 60.4, Farr 40 171.9 kg m -> GM 1.31, 1.11, 1.05, 1.98 m): errors +8, +1,
    -18, +13 % (rms 12 %). With the YD-41's own dimensions [2] the formula gives 2.55 m against
    2.30 m from its GZ table (+10 %). The calibration boats are light (Delta / L_WL^3 = 3.4-4.6
    kg/m3); heavy cruisers (Delta / L_WL^3 > 7) come out low and :func:`orc_estimates` raises GM
    to 0.25 B_MAX where it falls below (and caps it at 0.8 B_MAX for ultralights). The crew is not
    included (the Stability crew term adds it).
    """
    v = displacement / RHO_WATER
    cwp = 0.70
    bm = cwp**2 / 11.75 * lwl * bwl**3 / v
    d_bulb = (ballast_ratio * displacement / RHO_LEAD / (math.pi / 6.0 * 6.0)) ** (1.0 / 3.0)
    z_bulb = -(draft - 0.5 * d_bulb)
    vk = min(keel_volume, 0.5 * v)
    vc = max(v - vk, 1e-9)
    z_b = (-0.36 * tc * vc + z_bulb * vk) / (vc + vk)
    z_g = ballast_ratio * z_bulb + (1.0 - ballast_ratio) * REST_VCG_FREEBOARD * freeboard
    return z_b + bm - z_g


#: Heel angles of the generated GZ tables [deg].
GZ_HEEL_DEG = (0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0)


def estimate_gz_table(gm: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """A GZ curve from GM with the shape of the YD-41's [2]: heel [rad], GZ [m].

    .. math:: GZ(\\varphi) = GM \\sin\\varphi \\,\\bigl(1 - 0.0085\\,\\max(\\varphi_{deg} - 10, 0)\\bigr)

    Notes
    -----
    The YD-41 table (GZ 0.40/0.73/0.96/1.10 m at 10/20/30/40 deg) divided by GM sin(phi) with GM =
    0.40 / sin 10 deg falls almost linearly from 1 at 10 deg to 0.745 at 40 deg (deck-edge
    immersion, beam shift); the same linear fall is used for every certificate and extrapolated to
    60 deg (factor 0.575). The table is a shape assumption: the certificates carry no RM curve.
    """
    h = np.deg2rad(np.asarray(GZ_HEEL_DEG))
    fall = 1.0 - 0.0085 * np.maximum(np.asarray(GZ_HEEL_DEG) - 10.0, 0.0)
    gz = gm * np.sin(h) * fall
    return tuple(float(x) for x in h), tuple(float(x) for x in gz)


def estimate_lwl_from_wetted_surface(*, wetted_surface: float, canoe_volume: float, beam: float,
                                     draft: float, upwind_sail_area: float, year: int | None,
                                     cp: float = CP, cm: float = CM) -> float:
    """Waterline length by inverting the DSYHS wetted-surface regression [m] (for comparison).

    Solves, for L_WL,

    .. math:: WSS = S_c(L_{WL}, B_{WL}, T_c(L_{WL}), \\nabla_c) + 2.04\\,(A_K + A_R)

    with S_c from :func:`dsyhs_canoe_wetted_area`, B_WL from :func:`estimate_bwl`, T_c from
    :func:`estimate_canoe_draft` and the appendage areas of :func:`estimate_appendage_areas`
    (wetted area of a fin = 2.04 x planform for t/c = 0.12). The bulb's surface is not modelled.

    Notes
    -----
    Not used by :func:`yacht_from_orc`: S_c grows roughly like L_WL^0.9, so every uncertainty of
    the appendage share of WSS (+/-40 %), of the bulb (not subtracted) and of B_WL, C_P, C_M passes
    almost one to one into L_WL. Measured on the class table: rms 21 %, always too long (+8 to
    +34 %), against 1.8 % for :func:`estimate_lwl`.
    """
    bwl = estimate_bwl(beam)
    ak, ar = estimate_appendage_areas(upwind_sail_area, year)
    target = wetted_surface - 2.04 * (ak + ar)
    if target <= 0:
        raise ConfigError("boat.sizes.wetted_surface", f"{wetted_surface:g} m2 leaves no canoe-body area")

    def sc(lwl):
        tc = estimate_canoe_draft(canoe_volume, lwl, bwl, cp, cm)
        return float(dsyhs_canoe_wetted_area(lwl, bwl, tc, canoe_volume, cm)) - target

    lo, hi = 0.2 * draft + 0.5, 100.0
    if sc(lo) > 0 or sc(hi) < 0:
        raise ConfigError("boat.sizes.wetted_surface", f"{wetted_surface:g} m2 has no DSYHS waterline length")
    for _ in range(80):  # bisection: sc is monotonic in lwl
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if sc(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


# ---------------------------------------------------------------------------------------------
# assembling a Yacht
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class OrcEstimates:
    """Everything :func:`yacht_from_orc` estimates from one certificate (SI units).

    ``clipped`` names every estimate that was moved into its valid range, with the reason.
    """

    sailnumber: str
    year: int
    loa: float
    beam: float
    draft: float
    displacement: float
    crew: float
    wetted_surface: float | None
    main_area: float
    jib_area: float
    spinnaker_area: float
    asym_area: float
    lwl: float
    bwl: float
    tc: float
    canoe_volume: float
    sc: float
    keel: dict
    rudder: dict
    rig: RigDimensions
    gm: float
    gz_heel: tuple
    gz: tuple
    crew_arm: float
    high_roach: bool
    clipped: tuple = field(default_factory=tuple)


#: Upper bounds of the certificate sizes taken over into the Yacht (its own valid ranges) [SI].
_SIZE_MAX = {"loa": 100.0, "beam": 25.0, "draft": 15.0, "displacement": 1e7, "genoa": 5000.0, "main": 5000.0,
             "spinnaker": 5000.0, "spinnaker_asym": 5000.0, "crew": 5e4, "wetted_surface": 5000.0}


def _size(sizes: dict, key: str, *, essential: bool) -> float:
    v = sizes.get(key)
    if v is None or isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        if essential:
            raise ConfigError(f"boat.sizes.{key}", f"missing or not positive ({v!r}): needed to build a yacht")
        return 0.0
    if v > _SIZE_MAX[key]:
        raise ConfigError(f"boat.sizes.{key}", f"{v:g} is above the largest value a yacht accepts ({_SIZE_MAX[key]:g})")
    return float(v)


def orc_estimates(record: dict) -> OrcEstimates:
    """Estimate every quantity a :class:`Yacht` needs from one ORC certificate.

    Raises
    ------
    ConfigError
        ``boat.sizes.<key>`` when an essential size (loa, beam, draft, displacement, main) is
        missing, zero or negative.
    """
    _check_record_shape(record, "certificate")
    sizes = record["boat"]["sizes"]
    loa, beam, draft, disp, main = (_size(sizes, k, essential=True) for k in _ESSENTIAL)
    jib = _size(sizes, "genoa", essential=False)
    spin = _size(sizes, "spinnaker", essential=False)
    asym = _size(sizes, "spinnaker_asym", essential=False)
    crew = _size(sizes, "crew", essential=False)
    wss = _size(sizes, "wetted_surface", essential=False) or None
    year_raw = record["boat"].get("year")
    year = int(year_raw) if isinstance(year_raw, (int, float)) and year_raw and year_raw > 1800 else DEFAULT_YEAR
    clipped: list[str] = []

    lwl = estimate_lwl(loa, year)
    bwl = estimate_bwl(beam)
    if bwl > 0.8 * lwl:  # Hull: bwl <= 0.8 lwl
        clipped.append(f"bwl {bwl:.3f} -> {0.8 * lwl:.3f} m (<= 0.8 lwl)")
        bwl = 0.8 * lwl
    sa_up = main + jib
    ak, ar = estimate_appendage_areas(sa_up, year)

    # canoe volume = total - keel - rudder; the keel volume depends on Tc through the span, so
    # iterate (converges in a few steps: the fin is a small part of the keel volume)
    v_total = (disp + crew) / RHO_WATER
    tc_max = min(0.5 * bwl, 0.8 * draft)  # Hull: tc <= 0.5 bwl; keep a keel span >= 0.2 T

    tc_min = 0.01  # Hull: tc >= 0.01 m

    def appendages(tc_):
        """Keel, rudder, canoe volume and the keel area used, for a canoe draft tc_."""
        r = estimate_rudder(area=ar, lwl=lwl, tc=tc_, draft=draft)
        v_r = 0.66 * r["thickness"] * (0.5 * (r["root_chord"] + r["tip_chord"])) ** 2 * r["span"]
        # the fins (keel without its bulb, rudder) may take at most 25 % of the displaced volume;
        # only absurd combinations (a 250 kg hull with 80 m2 of sail) get there: the keel area is
        # then reduced to fit
        span = draft - tc_
        fin_max = max(0.25 * v_total - v_r, 1e-6)
        ak_ = min(ak, math.sqrt(fin_max / (0.66 * 0.12 * span)) * span)
        k = estimate_keel(draft=draft, tc=tc_, area=ak_, lwl=lwl, displacement=disp, year=year)
        return k, r, v_total - k["volume"] - v_r, ak_

    tc = float(np.clip(estimate_canoe_draft(v_total, lwl, bwl), tc_min, tc_max))
    for _ in range(50):  # fixed point: converges in a few steps, the fin is a small part of the keel volume
        keel, rudder, vc, ak_used = appendages(tc)
        tc_prev, tc = tc, float(np.clip(estimate_canoe_draft(vc, lwl, bwl), tc_min, tc_max))
        if abs(tc - tc_prev) < 1e-9:
            break
    keel, rudder, vc, ak_used = appendages(tc)
    if ak_used < ak - 1e-9:
        clipped.append(f"keel area {ak:.3f} -> {ak_used:.3f} m2 (fins <= 25 % of the displaced volume)")
    tc_free = estimate_canoe_draft(vc, lwl, bwl)
    if tc_free > tc + 1e-6:
        clipped.append(f"tc {tc_free:.3f} -> {tc:.3f} m (<= min(0.5 bwl, 0.8 draft))")
    elif tc_free < tc - 1e-6:
        clipped.append(f"tc {tc_free:.4f} -> {tc:.3f} m (>= 0.01 m)")

    # canoe-body wetted area: the certificate's WSS minus the fins, so that the model's total wetted
    # area equals WSS (the bulb's surface stays in sc: Foil has none); bounded to [0.8, 1.5] x the
    # DSYHS value (the 2025 data: 1st-99th percentile 0.99-1.36, median 1.19) and the Hull's range
    sc_dsyhs = float(dsyhs_canoe_wetted_area(lwl, bwl, tc, vc))
    fins = 2.04 * (ak + ar)
    if wss is not None:
        sc_raw = wss - fins
        lo_s, hi_s = 0.8 * sc_dsyhs, 1.5 * sc_dsyhs
        sc = float(np.clip(sc_raw, lo_s, hi_s))
        if sc != sc_raw:
            clipped.append(f"sc {sc_raw:.2f} -> {sc:.2f} m2 (WSS - fins within [0.8, 1.5] x DSYHS {sc_dsyhs:.2f})")
    else:
        sc = sc_dsyhs
    sc_lo, sc_hi = 0.5 * lwl * bwl, 3.0 * lwl * (bwl + 2 * tc)
    if not sc_lo <= sc <= sc_hi:
        s2 = float(np.clip(sc, sc_lo, sc_hi))
        clipped.append(f"sc {sc:.2f} -> {s2:.2f} m2 (Hull range)")
        sc = s2

    rig = estimate_rig(main, jib, loa=loa, lwl=lwl)
    gm = estimate_gm(lwl=lwl, bwl=bwl, tc=tc, draft=draft, displacement=disp, canoe_volume=vc,
                     keel_volume=keel["volume"], freeboard=rig.freeboard)
    gm_min, gm_max = 0.25 * beam, 0.8 * beam  # keelboats: GM/B ~0.3-0.6 (see estimate_gm)
    if not gm_min <= gm <= gm_max:
        g2 = float(np.clip(gm, gm_min, gm_max))
        clipped.append(f"gm {gm:.3f} -> {g2:.3f} m (within [0.25, 0.8] x beam)")
        gm = g2
    gz_heel, gz = estimate_gz_table(gm)
    high_roach = jib == 0 or jib / main < 0.8
    return OrcEstimates(
        sailnumber=str(record.get("sailnumber", "")), year=year, loa=loa, beam=beam, draft=draft,
        displacement=disp, crew=crew, wetted_surface=wss, main_area=main, jib_area=jib,
        spinnaker_area=spin, asym_area=asym, lwl=lwl, bwl=bwl, tc=tc, canoe_volume=vc, sc=sc,
        keel=keel, rudder=rudder, rig=rig, gm=gm, gz_heel=gz_heel, gz=gz, crew_arm=0.45 * beam,
        high_roach=high_roach, clipped=tuple(clipped))


def _slug(s: str) -> str:
    out = "".join(ch.lower() if ch.isalnum() else "-" for ch in s)
    while "--" in out:
        out = out.replace("--", "-")
    return out.strip("-") or "orc"


def yacht_from_orc(record: dict, *, name: str | None = None) -> Yacht:
    """Build a :class:`racelab.physics.yacht.Yacht` from one ORC certificate.

    Parameters
    ----------
    record : dict
        One certificate (jieter/orc-data format).
    name : str, optional
        The yacht's name; default ``"orc-<sail number>"`` (lower case, ``/`` -> ``-``).

    Returns
    -------
    Yacht
        Hull, keel, rudder, stability (GZ table and GM), rig with the sails the certificate rates
        and one sail plan per sail combination: ``upwind`` = (main, jib) (main alone without a
        headsail), ``downwind_sym`` = (main, spinnaker) and ``downwind_asym`` = (main, asym) when
        those areas are non-zero. Inertia is left to its defaults. ``source`` names the certificate
        and lists any clipped estimate.

    Raises
    ------
    ConfigError
        ``boat.sizes.<key>`` when an essential size is missing or zero (see :func:`orc_estimates`).

    Notes
    -----
    Every estimate and its accuracy: ``docs/orc-import.md``. Sail coefficients: ORC 2013 sets;
    the main is ``orc2013_main_high`` (high roach) when the headsail is non-overlapping
    (A_J/A_M < 0.8, the race-boat fractional rig with a square-top main), otherwise
    ``orc2013_main_low``; the jib follows the same choice (``orc2013_jib_high``/``_low``). The
    asymmetric spinnaker is tacked on the centreline (bowsprit) when the certificate rates no
    symmetric spinnaker, else on the pole.
    """
    est = orc_estimates(record)
    rig = est.rig
    f = rig.freeboard
    hull = Hull(lwl=est.lwl, bwl=est.bwl, tc=est.tc, displacement=est.displacement, cp=CP, cm=CM,
                sc=est.sc, loa=est.loa, boa=est.beam, freeboard=f)
    keel = Foil(**est.keel)
    rudder = Foil(**est.rudder)
    stability = Stability(gz_heel=est.gz_heel, gz=est.gz, gm=est.gm, crew_mass=est.crew, crew_arm=est.crew_arm)

    hi = "high" if est.high_roach else "low"
    sails = [Sail(name="main", kind="main", area=est.main_area,
                  z_ce=f + rig.bad + 0.39 * rig.p, x_ce_fpp=rig.x_mast + 0.38 * rig.e,
                  coefficients=f"orc2013_main_{hi}")]
    upwind = ["main"]
    if est.jib_area > 0:
        sails.append(Sail(name="jib", kind="jib", area=est.jib_area, z_ce=f + 0.39 * rig.i,
                          x_ce_fpp=rig.x_stem + (rig.j + rig.lpg) / 3.0, coefficients=f"orc2013_jib_{hi}"))
        upwind.append("jib")
    plans = [SailPlan(name="upwind", sails=tuple(upwind))]
    hoist = rig.mast_height_above_deck  # masthead kites (the modern norm; fractional kites sit ~10 % lower)
    if est.spinnaker_area > 0:
        sails.append(Sail(name="spinnaker", kind="spinnaker", area=est.spinnaker_area, z_ce=f + 0.55 * hoist,
                          x_ce_fpp=rig.x_mast - 0.5 * rig.j, coefficients="orc2013_spinnaker"))
        plans.append(SailPlan(name="downwind_sym", sails=("main", "spinnaker")))
    if est.asym_area > 0:
        coeffs = "orc2013_asym_pole" if est.spinnaker_area > 0 else "orc2013_asym_centreline"
        sails.append(Sail(name="asym", kind="asymmetric", area=est.asym_area, z_ce=f + 0.55 * hoist,
                          x_ce_fpp=rig.x_mast - 0.6 * rig.j, coefficients=coeffs))
        plans.append(SailPlan(name="downwind_asym", sails=("main", "asym")))
    # ORC 2013 effective heights of the induced drag (physics.sails.orc_effective_height) from the
    # estimated rig: roach = A_M / (0.5 P E) - 1 = MAIN_ROACH_FACTOR - 1, the sheer as base of I
    span = orc_effective_span_correction(MAIN_ROACH_FACTOR - 1.0, rig.i / (rig.p + rig.bad), rig.overlap)
    k_spi = orc_spinnaker_height_ratio(p=rig.p, bad=rig.bad, i=rig.i, hbi=f)
    rig_obj = Rig(mast_height=rig.mast_height_wl, sails=tuple(sails), plans=tuple(plans),
                  span_correction=float(span), spinnaker_height=float(k_spi))

    b = record.get("boat", {})
    boat_name = str(record.get("name") or "").strip()
    title = " ".join(x for x in (boat_name, f"({b.get('type') or 'unknown type'}, {est.sailnumber})") if x)
    source = (f"ORC certificate {est.sailnumber} (jieter/orc-data 2025 export; data (c) Offshore Racing "
              f"Congress); LWL, BWL, Tc, appendages, rig, GM/GZ estimated by racelab.yachts.orc "
              f"(docs/orc-import.md)")
    if est.clipped:
        source += "; clipped: " + "; ".join(est.clipped)
    return Yacht(name=name or _slug(f"orc-{est.sailnumber}"), hull=hull, keel=keel, rudder=rudder,
                 stability=stability, rig=rig_obj, title=title, source=source)
