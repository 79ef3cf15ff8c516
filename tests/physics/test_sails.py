"""Tests of racelab.physics.sails: coefficient tables, eqs. (5)-(10) of the paper, apparent wind, forces.

Reference values are hand-computed in the comments; the literal tables are checked against the
reference copies in ``../shared/data/sails/`` (skipped when ``../shared`` is absent).
"""

from __future__ import annotations

import csv
import math
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from racelab.physics import sails
from racelab.physics.sails import (
    COEFFICIENT_SETS,
    apparent_wind,
    area_weights,
    centre_of_effort_height,
    combine_sails,
    effective_rig_height,
    heeled_apparent_wind,
    orc_fcdmult,
    orc_kheff,
    orc_quadratic_drag_factor,
    plan_centre_of_effort,
    sail_coefficients,
    sail_force_components,
    trimmed_coefficients,
    wind_gradient,
)
from racelab.physics.yacht import SAIL_KINDS

DEG = math.pi / 180.0
SHARED = Path(__file__).resolve().parents[2].parent / "shared"
SAIL_DATA = SHARED / "data" / "sails"

# registry name -> (source, sail) in sail_coefficients_ims_orc.csv
CSV_KEYS = {
    "orc2013_main_high": ("ydeos_ORC2013", "main_high"),
    "orc2013_main_low": ("ydeos_ORC2013", "main_low"),
    "orc2013_jib_high": ("ydeos_ORC2013", "jib_high"),
    "orc2013_jib_low": ("ydeos_ORC2013", "jib_low"),
    "orc2013_spinnaker": ("ydeos_ORC2013", "S_spinnaker"),
    "orc2013_asym_centreline": ("ydeos_ORC2013", "A_spinnaker_on_centreline"),
    "orc2013_asym_pole": ("ydeos_ORC2013", "A_spinnaker_on_pole"),
    "orc2013_code0": ("ydeos_ORC2013", "code_zero"),
    "orc2013_boomed_jib": ("ydeos_derived", "boomed_jib"),
    "ims_main": ("ydeos_IMS", "main"),
    "ims_jib": ("ydeos_IMS", "jib"),
    "ims_spi": ("ydeos_IMS", "spi"),
    "pvpp_main": ("PythonVPP", "main"),
    "pvpp_jib": ("PythonVPP", "jib"),
    "pvpp_kite": ("PythonVPP", "kite"),
    "le1999_main": ("GVPP_LE1999", "main"),
    "le1999_main_flb": ("GVPP_LE1999", "mainFLB"),
    "le1999_jib": ("GVPP_LE1999", "jib"),
    "le1999_spi": ("GVPP_LE1999", "spi"),
}

angles = st.floats(min_value=-math.pi + 1e-9, max_value=math.pi - 1e-9, allow_nan=False)
names = st.sampled_from(sorted(COEFFICIENT_SETS))


def _read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


@pytest.fixture(scope="module")
def csv_tables():
    """Tables of shared/data/sails/sail_coefficients_ims_orc.csv (sources in its header)."""
    path = SAIL_DATA / "sail_coefficients_ims_orc.csv"
    if not path.exists():
        pytest.skip("../shared reference data absent")
    tabs = defaultdict(lambda: ([], []))
    kp = {}
    for row in _read_csv(path):
        coef = "cd" if row["coef"] in ("cd", "cdp") else row["coef"]
        key = (row["source"], row["sail"], coef)
        if coef == "kp":
            kp[key[:2]] = float(row["value"])
            continue
        tabs[key][0].append(float(row["awa_deg"]))
        tabs[key][1].append(float(row["value"]))
    out = {}
    for key, (x, y) in tabs.items():
        order = np.argsort(x)
        out[key] = (np.asarray(x)[order], np.asarray(y)[order])
    return out, kp


# ------------------------------------------------------------------ registry and tables
def test_registry_has_all_names_and_valid_entries():
    assert set(COEFFICIENT_SETS) == set(CSV_KEYS)
    for name, sc in COEFFICIENT_SETS.items():
        assert sc.name == name and sc.kind in SAIL_KINDS and sc.source
        for x in (sc.awa_cl, sc.awa_cd):
            assert x[0] == 0.0 and x[-1] == pytest.approx(math.pi)  # every table extended to [0, pi]
            assert np.all(np.diff(x) > 0)


@pytest.mark.shared
def test_literal_tables_equal_shared_csv(csv_tables):
    tabs, kp = csv_tables
    mapped = {(src, sail) for src, sail in CSV_KEYS.values()}
    assert {k[:2] for k in tabs} == mapped, "every table of the CSV is re-typed"
    for name, (src, sail) in CSV_KEYS.items():
        for coef in ("cl", "cd"):
            x_lit, y_lit = sails._TABLES_DEG[name][coef]
            if (src, sail, coef) not in tabs:  # only mainFLB Cdp: taken from the standard main
                assert name == "le1999_main_flb" and coef == "cd"
                assert sails._TABLES_DEG[name]["cd"] == sails._TABLES_DEG["le1999_main"]["cd"]
                continue
            x_csv, y_csv = tabs[(src, sail, coef)]
            np.testing.assert_array_equal(x_lit, x_csv, err_msg=f"{name} {coef} angles")
            np.testing.assert_array_equal(y_lit, y_csv, err_msg=f"{name} {coef} values")
    for name in ("pvpp_main", "pvpp_jib", "pvpp_kite"):
        assert COEFFICIENT_SETS[name].kq == kp[CSV_KEYS[name]]


@pytest.mark.shared
def test_aux_tables_equal_shared_csv():
    path = SAIL_DATA / "orc_aero_aux_tables.csv"
    if not path.exists():
        pytest.skip("../shared reference data absent")
    rows = _read_csv(path)
    kh = [(float(r["x"]), float(r["value"])) for r in rows if r["table"] == "kheff"]
    fc = [(float(r["x"]), float(r["value"])) for r in rows if r["table"] == "fcdmult"]
    np.testing.assert_allclose(np.degrees(sails.ORC_KHEFF_AWA), [x for x, _ in kh], rtol=0, atol=1e-12)
    assert sails.ORC_KHEFF == tuple(v for _, v in kh)
    assert sails.ORC_FCDMULT_FLAT == tuple(x for x, _ in fc)
    assert sails.ORC_FCDMULT == tuple(v for _, v in fc)


def test_interpolation_reproduces_table_nodes():
    for name, tab in sails._TABLES_DEG.items():
        for coef, idx in (("cl", 0), ("cd", 1)):
            x_deg, y = tab[coef]
            got = sail_coefficients(name, np.radians(x_deg))[idx]
            np.testing.assert_allclose(got, y, rtol=0, atol=1e-12, err_msg=f"{name} {coef}")


def test_interpolation_between_nodes_and_scalar_return():
    # orc2013_main_high Cl: 1.25 at 12 deg, 1.427 at 28 deg -> 1.3385 at 20 deg (linear)
    cl, cd = sail_coefficients("orc2013_main_high", 20 * DEG)
    assert isinstance(cl, float) and isinstance(cd, float)
    assert cl == pytest.approx(0.5 * (1.25 + 1.427), abs=1e-12)
    assert cd == pytest.approx(0.5 * (0.015 + 0.026), abs=1e-12)


def test_documented_end_extensions():
    # ORC spinnaker starts at 28 deg: Cl -> 0 at 0 deg, Cd held at its 28-deg value
    cl, cd = sail_coefficients("orc2013_spinnaker", 0.0)
    assert cl == 0.0 and cd == 0.213
    cl, _ = sail_coefficients("orc2013_asym_pole", 14 * DEG)  # halfway between (0, 0) and (28, 0.085)
    assert cl == pytest.approx(0.0425)
    # ims_main Cl ends at 170 deg with 0; held to 180
    assert sail_coefficients("ims_main", math.pi)[0] == 0.0
    # ims_main Cdp starts at 20 deg with 0.0; held below
    assert sail_coefficients("ims_main", 5 * DEG)[1] == 0.0


def test_unknown_name_lists_known_names():
    with pytest.raises(KeyError, match="orc2013_main_high"):
        sail_coefficients("no_such_sail", 0.3)


def test_vectorised_shape():
    awa = np.linspace(-math.pi, math.pi, 24).reshape(4, 6)
    cl, cd = sail_coefficients("orc2013_jib_low", awa)
    assert cl.shape == cd.shape == (4, 6)


@settings(max_examples=200, deadline=None)
@given(names, angles)
def test_coefficients_symmetric_in_awa(name, awa):
    assert sail_coefficients(name, awa) == sail_coefficients(name, -awa)
    # and periodic: an unwrapped angle is the same wind
    np.testing.assert_allclose(sail_coefficients(name, awa + 2 * math.pi), sail_coefficients(name, awa),
                               atol=1e-9)


# ------------------------------------------------------------------ eqs. (5)-(7)
def test_combine_one_sail_returns_that_sail():
    cl, cd = sail_coefficients("orc2013_main_high", np.radians([10, 30, 90]))
    clx, cdp = combine_sails(cl[:, None], cd[:, None], [37.0])
    np.testing.assert_allclose(clx, cl)
    np.testing.assert_allclose(cdp, cd)


def test_area_weights_sum_to_one():
    w = area_weights([200.0, 110.0, 15.0])
    assert w.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(w, np.array([200, 110, 15]) / 325)


def test_combine_two_sails_hand_values_and_blanketing():
    # main 200 m2 (cl 1.4, cdp 0.02), jib 100 m2 (cl 1.5, cdp 0.04): w = 2/3, 1/3
    clx, cdp = combine_sails([1.4, 1.5], [0.02, 0.04], [200.0, 100.0])
    assert clx == pytest.approx(2 / 3 * 1.4 + 1 / 3 * 1.5)
    assert cdp == pytest.approx(2 / 3 * 0.02 + 1 / 3 * 0.04)
    clx_b, _ = combine_sails([1.4, 1.5], [0.02, 0.04], [200.0, 100.0], blanketing=[1.0, 0.5])
    assert clx_b == pytest.approx(2 / 3 * 1.4 + 1 / 3 * 0.75)


def test_combine_fleet_vectorised_equals_loop():
    rng = np.random.default_rng(1)
    cl = rng.uniform(0, 1.5, size=(5, 7, 2))
    cd = rng.uniform(0, 0.5, size=(5, 7, 2))
    a = np.array([30.0, 20.0])
    clx, cdp = combine_sails(cl, cd, a)
    assert clx.shape == (5, 7)
    for i in range(5):
        for j in range(7):
            c1, d1 = combine_sails(cl[i, j], cd[i, j], a)
            assert clx[i, j] == pytest.approx(c1) and cdp[i, j] == pytest.approx(d1)


def test_orc_kq_weighting():
    # equal Cl: weighted mean of kp by area; main 0.01379 x 2/3 + jib 0.016 x 1/3 = 0.0145267
    kq = orc_quadratic_drag_factor([0.01379, 0.016], [1.2, 1.2], [200.0, 100.0])
    assert kq == pytest.approx(0.01379 * 2 / 3 + 0.016 / 3)
    assert orc_quadratic_drag_factor([0.01, 0.02], [0.0, 0.0], [1.0, 1.0]) == 0.0


# ------------------------------------------------------------------ eqs. (8)-(9)
def test_trim_unity_is_untrimmed_lift_and_documented_drag():
    clx, cdp, kq, a, h = 1.3, 0.03, 0.016, 300.0, 35.0
    cl, cd = trimmed_coefficients(clx, cdp, 1.0, 1.0, kq, a, h)
    assert cl == clx
    assert cd == pytest.approx(cdp + kq * clx**2 + a * clx**2 / (math.pi * h**2))


def test_induced_drag_hand_computed():
    # A 100 m2, H_E 20 m, CL_X 1.2, r 0.9, f 0.8, no parasite drag:
    # (r f CL_X)^2 = 0.864^2 = 0.746496 ; 100 * 0.746496 / (pi * 400) = 0.0594042
    cl, cd = trimmed_coefficients(1.2, 0.0, 0.9, 0.8, 0.0, 100.0, 20.0)
    assert cl == pytest.approx(0.81 * 0.8 * 1.2)
    assert cd == pytest.approx(0.0594042, abs=1e-7)


def test_reef_and_flat_reduce_lift_monotonically():
    r = np.linspace(0.5, 1.0, 11)
    cl_r, _ = trimmed_coefficients(1.4, 0.03, r, 1.0, 0.016, 300.0, 35.0)
    cl_f, _ = trimmed_coefficients(1.4, 0.03, 1.0, r, 0.016, 300.0, 35.0)
    assert np.all(np.diff(cl_r) > 0) and np.all(np.diff(cl_f) > 0)
    _, cd_f = trimmed_coefficients(1.4, 0.03, 1.0, r, 0.016, 300.0, 35.0)
    assert np.all(np.diff(cd_f) > 0)  # flattening also sheds drag


# ------------------------------------------------------------------ effective height, ORC tables
def test_effective_rig_height():
    h = 30.0
    assert effective_rig_height(h, 0.0) == pytest.approx(33.0)
    assert effective_rig_height(h, -30 * DEG) == pytest.approx(33.0)
    assert effective_rig_height(h, 90 * DEG) == pytest.approx(30.0)
    assert effective_rig_height(h, 170 * DEG) == pytest.approx(30.0)
    assert effective_rig_height(h, 60 * DEG) == pytest.approx(31.5)  # half-way, both shapes
    assert effective_rig_height(h, 60 * DEG, smooth=False) == pytest.approx(31.5)
    assert effective_rig_height(h, 45 * DEG, smooth=False) == pytest.approx(30 * 1.075)
    a = np.linspace(0, math.pi, 181)
    he = effective_rig_height(h, a)
    assert np.all(np.diff(he) <= 1e-12)
    # continuous: max slope 0.05 pi / 60 deg x 30 m = 7.9 cm per degree (a jump would be >= 10 cm)
    assert np.max(np.abs(np.diff(he))) < 0.1
    np.testing.assert_allclose(effective_rig_height(h, -a), he)


def test_orc_effective_span_correction_yd41():
    """ORC 2013 effective-span correction for the YD-41 rig (inputs in the WinVPP benchmark header:
    roach 0.1, P 16.6, BAD 1.0, I 16.2, J 5.1, LPG 5.4). By hand: F = 16.2/17.6 = 0.92045,
    O = 5.4/5.1 = 1.05882; 1.1 - 0.008 + 0.5 (0.68 + 0.285341 + 0.007941 - 1.1) = 1.028641."""
    c = sails.orc_effective_span_correction(0.1, 16.2 / 17.6, 5.4 / 5.1)
    assert c == pytest.approx(1.028641, abs=1e-6)
    # the YD-41 file carries it rounded to 3 decimals
    assert abs(c - 1.029) < 5e-4
    # more roach, a taller foretriangle, more overlap: a larger effective span
    assert sails.orc_effective_span_correction(0.3, 0.92, 1.06) > c
    assert sails.orc_effective_span_correction(0.1, 1.0, 1.06) > c
    assert sails.orc_effective_span_correction(0.1, 0.92, 1.5) > c


def test_orc_spinnaker_height_ratio_yd41():
    """t_f = 0.16 (1 - 0.024) + 0.94 x 16.6 + 1.0 = 16.76016 m; (t_f + HBI 1.8) / (P + BAD 17.6) = 1.054555."""
    k = sails.orc_spinnaker_height_ratio(p=16.6, bad=1.0, i=16.2, hbi=1.8)
    assert k == pytest.approx(18.56016 / 17.6, rel=1e-12)
    # b is the taller of the main hoist and the foretriangle
    assert sails.orc_spinnaker_height_ratio(p=16.6, bad=1.0, i=20.0, hbi=1.8) == pytest.approx(18.56016 / 20.0)


def test_orc_effective_height():
    h, c = 19.4, 1.029
    # main + headsail: c x kheff(|AWA|) x H at the table's nodes, held past 90 deg, mirror-symmetric
    for a_deg, k in ((0.0, 1.0058), (15.0155, 1.2129), (40.8825, 0.9897), (90.0, 0.7997)):
        assert sails.orc_effective_height(h, a_deg * DEG, span_correction=c) == pytest.approx(c * k * h, rel=1e-12)
        assert sails.orc_effective_height(h, -a_deg * DEG, span_correction=c) == pytest.approx(c * k * h, rel=1e-12)
    assert sails.orc_effective_height(h, 150 * DEG, span_correction=c) == pytest.approx(c * 0.7997 * h)
    # peak above the paper's constant 1.10 upwind (AWA 15-27 deg) and below it past AWA 40 deg
    a = np.linspace(0.0, math.pi, 181)
    he = sails.orc_effective_height(h, a, span_correction=c)
    assert he.shape == a.shape and np.all(np.isfinite(he))
    assert np.all(he[(a >= 15 * DEG) & (a <= 27 * DEG)] > 1.10 * h)
    assert np.all(he[a >= 41 * DEG] < effective_rig_height(h, a[a >= 41 * DEG]))
    # a plan with a sail set flying: the constant k_spi x H, no kheff
    hs = sails.orc_effective_height(h, a, span_correction=c, flying=True, spinnaker_height=1.055)
    np.testing.assert_array_equal(hs, np.full(a.shape, 1.055 * h))
    assert sails.FLYING_KINDS == ("spinnaker", "asymmetric", "code0")


def test_orc_aero_heel():
    """ORC's phi_up = 0.5 (|phi| + 10 deg (|phi|/30 deg)^2): 15 deg -> 0.5 (15 + 2.5) = 8.75 deg,
    30 -> 20, 90 -> 90 (equal to the heel), beyond 90 the heel itself; even in phi."""
    for phi, up in ((0.0, 0.0), (15.0, 8.75), (30.0, 20.0), (90.0, 90.0), (120.0, 120.0)):
        assert sails.orc_aero_heel(phi * DEG) == pytest.approx(up * DEG, abs=1e-12)
        assert sails.orc_aero_heel(-phi * DEG) == pytest.approx(up * DEG, abs=1e-12)
    p = np.linspace(-math.pi / 2, math.pi / 2, 181)
    up = sails.orc_aero_heel(p)
    assert np.all(up <= np.abs(p) + 1e-15) and np.all(up >= 0.0)
    assert np.all(np.diff(up[p >= 0]) > 0.0)


def test_orc_aux_lookups():
    assert orc_kheff(0.0) == 1.0058 and orc_kheff(math.pi) == 0.7997
    assert orc_kheff(-90 * DEG) == 0.7997
    assert orc_fcdmult(0.9) == 1.0 and orc_fcdmult(0.775) == pytest.approx(0.5 * (1.02 + 1.008))


# ------------------------------------------------------------------ eq. (10), centre of effort
def test_centre_of_effort_height_eq10():
    assert centre_of_effort_height(12.0, 1.0, 0.0) == 12.0
    assert centre_of_effort_height(12.0, 0.8, 0.1) == pytest.approx(12.0 * 0.8 * 0.9)
    with pytest.raises(ValueError, match="twist"):
        centre_of_effort_height(12.0, 1.0, 1.0)  # the paper's "t = 1.0" is racelab's t = 0
    with pytest.raises(ValueError):
        centre_of_effort_height(12.0, 1.0, -0.1)


def test_plan_centre_of_effort():
    z = np.array([12.0, 9.0])
    # one sail: its own height
    assert plan_centre_of_effort(z[:1], [100.0], [1.2], [0.02]) == pytest.approx(12.0)
    # equal coefficients: area-weighted mean (200 m2 at 12 m, 100 m2 at 9 m -> 11 m)
    assert plan_centre_of_effort(z, [200.0, 100.0], [1.0, 1.0], [0.1, 0.1]) == pytest.approx(11.0)
    # force-weighted: main |C| = 0.5, jib |C| = 1.0 (3-4-5 triangles), equal areas -> (6 + 9)/1.5 = 10
    assert plan_centre_of_effort(z, [1.0, 1.0], [0.3, 0.6], [0.4, 0.8]) == pytest.approx(10.0)
    # all coefficients zero: area fallback
    assert plan_centre_of_effort(z, [200.0, 100.0], [0.0, 0.0], [0.0, 0.0]) == pytest.approx(11.0)
    # vectorised over AWA, mixing zero and non-zero rows
    cl = np.array([[0.0, 0.0], [0.3, 0.6]])
    cd = np.array([[0.0, 0.0], [0.4, 0.8]])
    np.testing.assert_allclose(plan_centre_of_effort(z, [1.0, 1.0], cl, cd), [10.5, 10.0])


# ------------------------------------------------------------------ apparent wind
def test_apparent_wind_beam_reach_hand_case():
    aws, awa = apparent_wind(5.0, 90 * DEG, 5.0, 0.0)
    assert aws == pytest.approx(5 * math.sqrt(2)) and awa == pytest.approx(45 * DEG)
    aws, awa = apparent_wind(5.0, -90 * DEG, 5.0, 0.0)  # port tack mirror
    assert aws == pytest.approx(5 * math.sqrt(2)) and awa == pytest.approx(-45 * DEG)


def test_apparent_wind_zero_boat_speed_is_true_wind():
    twa = np.radians([-170, -45, 0, 30, 120, 180])
    aws, awa = apparent_wind(6.0, twa, 0.0, 0.0)
    np.testing.assert_allclose(aws, 6.0)
    np.testing.assert_allclose(awa, twa, atol=1e-12)


def test_apparent_wind_headway_upwind_and_downwind():
    aws, awa = apparent_wind(5.0, 45 * DEG, 3.0, 0.0)
    assert abs(awa) < 45 * DEG and aws > 5.0  # upwind: wind draws ahead and freshens
    aws, awa = apparent_wind(5.0, 150 * DEG, 3.0, 0.0)
    assert abs(awa) < 150 * DEG and aws < 5.0  # downwind: draws ahead, lightens
    # running dead downwind faster than the wind: awa flips to dead ahead
    aws, awa = apparent_wind(5.0, math.pi, 7.0, 0.0)
    assert awa == pytest.approx(0.0) and aws == pytest.approx(2.0)
    # exactly with the wind: calm on board (awa then meaningless)
    assert apparent_wind(5.0, math.pi, 5.0, 0.0)[0] == pytest.approx(0.0, abs=1e-12)


def test_apparent_wind_leeway_direction_and_track_frame():
    # Starboard tack, leeway to port (v < 0). Forward of the beam the sideways motion adds wind
    # from port: AWA from the bow DEcreases; measured from the track (AWA + beta) it is larger,
    # and it equals the classic wind triangle solved in the track frame.
    tws, twa, u, v = 5.0, 40 * DEG, 3.0, -0.3
    _, awa0 = apparent_wind(tws, twa, u, 0.0)
    aws, awa = apparent_wind(tws, twa, u, v)
    assert awa < awa0
    beta = math.atan2(-v, u)
    vs, gamma = math.hypot(u, v), twa + beta  # boat speed along the track, TWA from the track
    awa_track = math.atan2(tws * math.sin(gamma), tws * math.cos(gamma) + vs)
    assert awa + beta == pytest.approx(awa_track, abs=1e-12)
    assert aws == pytest.approx(math.hypot(tws * math.sin(gamma), tws * math.cos(gamma) + vs))
    assert awa + beta > awa0
    # aft of the apparent beam the same leeway INcreases AWA from the bow
    _, awa0 = apparent_wind(tws, 160 * DEG, 1.0, 0.0)
    _, awa1 = apparent_wind(tws, 160 * DEG, 1.0, -0.3)
    assert awa1 > awa0


@settings(max_examples=200, deadline=None)
@given(st.floats(0.0, 30.0), angles, st.floats(-5.0, 15.0), st.floats(-3.0, 3.0))
def test_apparent_wind_mirror_symmetry(tws, twa, u, v):
    aws, awa = apparent_wind(tws, twa, u, v)
    aws_m, awa_m = apparent_wind(tws, -twa, u, -v)
    assert aws_m == pytest.approx(aws, abs=1e-9)
    if aws > 1e-6 and abs(abs(awa) - math.pi) > 1e-6:
        assert awa_m == pytest.approx(-awa, abs=1e-9)
    assert -math.pi < awa <= math.pi


@settings(max_examples=50, deadline=None)
@given(st.lists(st.tuples(st.floats(0.0, 20.0), angles, st.floats(0.0, 10.0), st.floats(-1.0, 1.0)),
                min_size=1, max_size=8))
def test_apparent_wind_fleet_equals_loop(rows):
    arr = np.array(rows)
    aws, awa = apparent_wind(*arr.T)
    for k, row in enumerate(rows):
        a1, w1 = apparent_wind(*row)
        assert aws[k] == pytest.approx(a1) and awa[k] == pytest.approx(w1)


# ------------------------------------------------------------------ heeled apparent wind
def test_heeled_apparent_wind_values():
    aws_e, awa_e = heeled_apparent_wind(10.0, 30 * DEG, 0.0)
    assert aws_e == pytest.approx(10.0) and awa_e == pytest.approx(30 * DEG)
    # 30 deg AWA at 25 deg heel: atan(tan30 cos25) = 27.62 deg ; AWS sqrt(cos^2 30 + sin^2 30 cos^2 25)
    aws_e, awa_e = heeled_apparent_wind(10.0, 30 * DEG, -25 * DEG)
    assert awa_e == pytest.approx(math.atan(math.tan(30 * DEG) * math.cos(25 * DEG)))
    assert math.degrees(awa_e) == pytest.approx(27.62, abs=0.01)
    assert aws_e == pytest.approx(10 * math.sqrt(0.75 + 0.25 * math.cos(25 * DEG) ** 2))
    # past the beam the atan2 form stays on the right side
    _, awa_e = heeled_apparent_wind(10.0, 150 * DEG, 20 * DEG)
    assert 90 * DEG < awa_e < 180 * DEG


@settings(max_examples=200, deadline=None)
@given(st.floats(0.0, 30.0), angles, st.floats(-1.3, 1.3))
def test_heeled_apparent_wind_properties(aws, awa, phi):
    aws_e, awa_e = heeled_apparent_wind(aws, awa, phi)
    assert aws_e <= aws + 1e-12
    assert abs(awa_e) <= abs(awa) + 1e-12 if abs(awa) <= math.pi / 2 else abs(awa_e) >= abs(awa) - 1e-12
    assert np.sign(awa_e) == np.sign(awa) or abs(awa) < 1e-12
    aws_m, awa_m = heeled_apparent_wind(aws, -awa, -phi)
    assert aws_m == pytest.approx(aws_e) and awa_m == pytest.approx(-awa_e)
    assert heeled_apparent_wind(aws, awa, 0.0) == pytest.approx((aws, awa))


# ------------------------------------------------------------------ force components
def test_force_components_hand_cases():
    fx, fn = sail_force_components(100.0, 0.0, 90 * DEG)  # pure lift on a beam reach: pure drive
    assert fx == pytest.approx(100.0) and fn == pytest.approx(0.0, abs=1e-9)
    fx, fn = sail_force_components(0.0, 50.0, math.pi)  # pure drag on a dead run: pure drive
    assert fx == pytest.approx(50.0) and fn == pytest.approx(0.0, abs=1e-9)
    fx, fn = sail_force_components(0.0, 50.0, 0.0)  # head to wind: pure retarding drag
    assert fx == -50.0 and fn == 0.0
    # close hauled on starboard: AWA 30 deg, L 100, D 20
    fx, fn = sail_force_components(100.0, 20.0, 30 * DEG)
    assert fx == pytest.approx(100 * 0.5 - 20 * math.cos(30 * DEG))
    assert fn == pytest.approx(-(100 * math.cos(30 * DEG) + 20 * 0.5))
    assert fn < 0  # pushes to port on starboard tack
    # broad reach: lift pulls to windward, drag heels to leeward
    _, fn_lift = sail_force_components(100.0, 0.0, 150 * DEG)
    assert fn_lift > 0


def test_force_components_match_vector_sum():
    rng = np.random.default_rng(7)
    awa = rng.uniform(-math.pi, math.pi, 100)
    lift, drag = rng.uniform(-20, 200, 100), rng.uniform(0, 100, 100)
    fx, fn = sail_force_components(lift, drag, awa)
    ew = np.stack([np.cos(awa), np.sin(awa)])  # wind comes FROM ew
    el = np.sign(awa) * np.stack([np.sin(awa), -np.cos(awa)])  # perpendicular to the flow
    assert np.all(np.abs(np.sum(ew * el, axis=0)) < 1e-12)
    assert np.all(el[0] >= -1e-12)  # lift always has a non-negative drive component
    f = lift * el - drag * ew
    np.testing.assert_allclose(fx, f[0], atol=1e-9)
    np.testing.assert_allclose(fn, f[1], atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(st.floats(-50.0, 500.0), st.floats(0.0, 300.0), angles)
def test_force_components_port_starboard_mirror(lift, drag, awa):
    fx, fn = sail_force_components(lift, drag, awa)
    fx_m, fn_m = sail_force_components(lift, drag, -awa)
    assert fx_m == pytest.approx(fx, abs=1e-9)
    assert fn_m == pytest.approx(-fn, abs=1e-9)


# ------------------------------------------------------------------ wind gradient
def test_wind_gradient():
    assert wind_gradient(8.0, 10.0, exponent=0.11) == pytest.approx(8.0)
    assert wind_gradient(8.0, 10.0, roughness=2e-4) == pytest.approx(8.0)
    # power law: 8 (20/10)^0.11 = 8 * 1.07923 = 8.6339
    assert wind_gradient(8.0, 20.0, exponent=0.11) == pytest.approx(8.0 * 2**0.11)
    # log law: 8 ln(20/2e-4)/ln(10/2e-4) = 8 * 11.5129/10.8198 = 8.5125
    assert wind_gradient(8.0, 20.0, roughness=2e-4) == pytest.approx(8 * math.log(1e5) / math.log(5e4))
    z = np.linspace(0.0, 40.0, 41)
    for kw in ({"exponent": 0.11}, {"roughness": 2e-4}):
        w = wind_gradient(8.0, z, **kw)
        assert w[0] == 0.0 and np.all(np.diff(w) > 0)
    with pytest.raises(ValueError):
        wind_gradient(8.0, 5.0)
    with pytest.raises(ValueError):
        wind_gradient(8.0, 5.0, exponent=0.1, roughness=1e-3)


# ------------------------------------------------------------------ end to end: a close-hauled plan
def test_close_hauled_plan_drives_and_heels_to_leeward():
    tws, twa, u, v, phi = 5.0, 40 * DEG, 3.0, -0.2, -20 * DEG
    aws, awa = apparent_wind(tws, twa, u, v)
    aws_e, awa_e = heeled_apparent_wind(aws, awa, phi)
    names_ = ("orc2013_main_high", "orc2013_jib_high")
    areas = np.array([200.0, 110.0])
    cl_i, cd_i = zip(*(sail_coefficients(n, awa_e) for n in names_))
    clx, cdp = combine_sails(np.array(cl_i), np.array(cd_i), areas)
    h = effective_rig_height(35.0, awa_e)
    cl, cd = trimmed_coefficients(clx, cdp, 1.0, 1.0, 0.016, areas.sum(), h)
    q = 0.5 * 1.2 * aws_e**2
    fx, fn = sail_force_components(q * areas.sum() * cl, q * areas.sum() * cd, awa_e)
    assert fx > 0 and fn < 0
    # the mirror (port tack) gives the same drive and the opposite heeling force
    aws_p, awa_p = apparent_wind(tws, -twa, u, -v)
    aws_pe, awa_pe = heeled_apparent_wind(aws_p, awa_p, -phi)
    fx_p, fn_p = sail_force_components(q * areas.sum() * cl, q * areas.sum() * cd, awa_pe)
    assert aws_pe == pytest.approx(aws_e) and fx_p == pytest.approx(fx) and fn_p == pytest.approx(-fn)
