"""Tests of the built-in yachts: each loads, validates, and has physically plausible derived values.

Reference values: the YD-41 numbers are the WinVPP inputs in the header of
``../shared/data/reference/yd41_winvpp_polar_benchmark.csv`` (Larsson & Eliasson, via Python-VPP);
the IACC and J/70 numbers are the publicly reported class figures quoted in each TOML's ``source``.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from racelab.physics.constants import RHO_WATER
from racelab.physics.sails import COEFFICIENT_SETS
from racelab.yachts import BUILTIN, builtin_names, load_yacht

SHARED = Path(__file__).resolve().parents[2].parent / "shared"
YD41_CSV = SHARED / "data" / "reference" / "yd41_winvpp_polar_benchmark.csv"


def dlr(y) -> float:
    """Displacement/length ratio: boat displacement [long tons] / (0.01 LWL [ft])^3."""
    return (y.hull.displacement / 1016.047) / (0.01 * y.hull.lwl / 0.3048) ** 3


def test_registry_lists_the_three():
    assert builtin_names() == ("iacc", "j70", "yd41")
    assert sorted(BUILTIN) == list(builtin_names()) and len(BUILTIN) == 3


@pytest.mark.parametrize("name", builtin_names())
def test_builtin_is_consistent(name):
    y = load_yacht(name)
    h = y.hull
    assert y.name == name and y.title and len(y.source) > 300
    # canoe body: positive, and the form coefficients reproduce it (the files derive Tc from it)
    assert y.canoe_volume > 0.5 * y.volume
    assert h.cp * h.cm * h.lwl * h.bwl * h.tc == pytest.approx(y.canoe_volume, rel=0.01)
    # DSYHS parent-hull ranges (Keuning & Sonnenberg 1998): the regressions apply
    assert 2.7 <= h.lwl / h.bwl <= 5.0
    assert 2.4 <= h.bwl / h.tc <= 19.4
    assert 4.3 <= h.lwl / y.canoe_volume ** (1 / 3) <= 8.5
    assert 0.52 <= h.cp <= 0.60 or name == "yd41"  # YD-41's Cp follows from its published Amax
    # appendages and rig
    assert y.keel.x_fpp < y.rudder.x_fpp
    assert all(s.z_ce < y.rig.mast_height for s in y.rig.sails)
    assert all(0.0 < s.z_ce < 0.7 * y.rig.mast_height for s in y.rig.sails)
    assert y.stability.crew_mass > 0 and y.stability.gz is not None
    gz = np.asarray(y.stability.gz)
    assert np.all(np.diff(gz[: int(np.searchsorted(y.stability.gz_heel, math.radians(40.0))) + 1]) > 0)
    # plans: an upwind one first (main + headsail), and a downwind one
    kinds = lambda plan: {y.rig.sail(s).kind for s in plan.sails}  # noqa: E731
    assert y.rig.plans[0].name == "upwind" and kinds(y.rig.plans[0]) == {"main", "jib"}
    assert kinds(y.rig.plan("downwind")) & {"spinnaker", "asymmetric"}
    for s in y.rig.sails:
        assert COEFFICIENT_SETS[s.coefficients].kind in (
            (s.kind,) if s.kind in ("main", "jib") else ("spinnaker", "asymmetric", "code0"))


def test_iacc_class_figures():
    y = load_yacht("iacc")
    assert 20_000 <= y.mass <= 26_000
    assert 22_000 <= y.hull.displacement <= 25_000
    assert y.hull.lwl == pytest.approx(18.0, abs=0.5)
    assert 24.0 <= y.hull.length_overall <= 25.0 and 4.0 <= y.hull.beam_overall <= 5.0
    assert y.draft == pytest.approx(4.0, abs=0.01)
    assert y.rig.mast_height == pytest.approx(35.0, abs=1.0)
    assert y.sail_area_upwind == pytest.approx(325.0, abs=15.0)
    spi = y.rig.sail("spinnaker")
    assert spi.kind == "spinnaker" and 360 <= spi.area <= 450  # IACC flew symmetric spinnakers
    # ~19 t of lead in the bulb: keel volume about 1.7 m3 of lead plus the fin
    assert 1.6 <= y.keel.displaced_volume <= 2.1
    assert 14 * 80 <= y.stability.crew_mass <= 17 * 95
    assert 100 <= dlr(y) <= 130  # heavy for its length compared with modern racers
    assert "not" in y.title.lower() and "M566" in y.title and "public" in y.source
    # a stiff boat: GM of a few metres
    gm = y.stability.gz[1] / math.sin(y.stability.gz_heel[1])
    assert 2.5 <= gm <= 5.0


def test_yd41_design_inputs():
    y = load_yacht("yd41")
    h = y.hull
    assert h.cm == pytest.approx(1.051 / (3.18 * 0.40), abs=1e-3)  # Cm from Amax: 0.826
    assert h.cm == pytest.approx(0.83, abs=0.01)
    assert h.cp == pytest.approx(6.05 / (1.051 * 11.90), abs=1e-3)
    assert y.canoe_volume == pytest.approx(6.05, abs=0.01)  # the WinVPP canoe volume
    assert y.mass == pytest.approx(6500.0)
    assert y.volume == pytest.approx(6500.0 / RHO_WATER)
    assert y.draft == pytest.approx(2.30)
    assert h.sc == 28.20
    assert y.rig.sail("main").area == pytest.approx(0.5 * 16.60 * 5.60 * 1.1)
    assert y.rig.sail("jib").area == pytest.approx(0.5 * 16.20 * 5.40)
    assert y.rig.sail("a2").area == 150.0 and y.rig.sail("a5").area == 75.0
    assert y.rig.mast_height == pytest.approx(1.8 + 1.0 + 16.6)
    assert y.stability.gz == (0.0, 0.40, 0.73, 0.96, 1.10)
    assert y.stability.gz_heel == tuple(math.radians(a) for a in (0, 10, 20, 30, 40))
    assert 90 <= dlr(y) <= 120


@pytest.mark.shared
@pytest.mark.skipif(not YD41_CSV.exists(), reason="../shared reference data absent")
def test_yd41_matches_the_benchmark_header():
    header = " ".join(line for line in YD41_CSV.read_text().splitlines() if line.startswith("#"))

    def num(label):
        return float(re.search(re.escape(label) + r"\s+([0-9.]+)", header).group(1))

    y = load_yacht("yd41")
    assert y.hull.lwl == num("LWL")
    assert y.hull.bwl == num("BWL")
    assert y.hull.tc == num("Tc")
    assert y.hull.sc == num("WSA")
    assert y.draft == pytest.approx(num("Tmax"))
    assert y.mass == num("mass")
    assert y.canoe_volume == pytest.approx(num("Vol"), abs=0.01)
    assert y.hull.cm == pytest.approx(num("Amax") / (num("BWL") * num("Tc")), abs=1e-3)
    assert y.keel.root_chord == 1.00 and y.keel.tip_chord == 0.78 and y.keel.span == 1.90
    assert y.rudder.root_chord == 0.48 and y.rudder.tip_chord == 0.22 and y.rudder.span == 1.15
    gz = re.search(r"GZ\(heel ([0-9,]+)\)=([0-9.,]+)", header)
    heels = [float(v) for v in gz.group(1).split(",")]
    values = [float(v) for v in gz.group(2).split(",")]
    assert y.stability.gz == tuple(values)
    assert y.stability.gz_heel == tuple(math.radians(h) for h in heels)


def test_j70_class_figures():
    y = load_yacht("j70")
    assert y.hull.length_overall == pytest.approx(6.93, abs=0.02)
    assert y.hull.beam_overall == pytest.approx(2.25, abs=0.02)
    assert y.draft == pytest.approx(1.45, abs=0.01)
    assert y.hull.displacement == pytest.approx(794.0, abs=30.0)
    assert y.stability.crew_mass <= 350.0
    assert y.rig.sail("main").area == pytest.approx(16.4, abs=0.5)
    assert y.rig.sail("jib").area == pytest.approx(10.4, abs=0.5)
    assert y.rig.sail("asym").area == pytest.approx(56.0, abs=2.0)
    assert y.rig.sail("asym").kind == "asymmetric"
    assert 9.8 < y.rig.mast_height < 11.0
    assert 70 <= dlr(y) <= 110  # light sportboat
    # the crew is a large share of the righting moment of a sportboat
    rm_boat_20 = y.hull.displacement * np.interp(math.radians(20), y.stability.gz_heel, y.stability.gz)
    rm_crew_20 = y.stability.crew_mass * y.crew_arm * math.cos(math.radians(20))
    assert 0.3 <= rm_crew_20 / (rm_boat_20 + rm_crew_20) <= 0.6


# rig measurements quoted in each file's source text: roach, P, BAD (above the base of I), I, J, LPG, HBI
_RIG_DIMS = {"yd41": (0.1, 16.6, 1.0, 16.2, 5.1, 5.4, 1.8),
             "j70": (0.3, 8.6, 0.9, 7.9, 2.45, 2.63, 0.75),
             "iacc": (0.5, 32.0, 0.8, 27.5, 8.2, 8.364, 1.2)}   # IACC: boom 2.0 m above the water - HBI 1.2


@pytest.mark.parametrize("name", sorted(_RIG_DIMS))
def test_builtin_effective_heights_follow_orc(name):
    """span_correction and spinnaker_height of the built-in files are ORC 2013's formulas of their rig
    dimensions (racelab.physics.sails), rounded to 3 decimals in the file."""
    from racelab.physics.sails import orc_effective_span_correction, orc_spinnaker_height_ratio

    roach, p, bad, i, j, lpg, hbi = _RIG_DIMS[name]
    rig = load_yacht(name).rig
    assert rig.span_correction == pytest.approx(orc_effective_span_correction(roach, i / (p + bad), lpg / j), abs=5e-4)
    assert rig.spinnaker_height == pytest.approx(orc_spinnaker_height_ratio(p=p, bad=bad, i=i, hbi=hbi), abs=5e-4)
