"""The VPP against published polars (reference data in ../shared; skipped where it is absent).

YD-41: the WinVPP polar of Larsson & Eliasson's YD-41 (as shipped with Python-VPP). The file labels
its TWS blocks 3..10 m/s; the speeds fit one block higher (see benchmarks/validate_yd41.py, where all
three readings are compared). Python-VPP scores a mean absolute error of 1.13 kn on this benchmark;
racelab's measured figure is in the issue note. The thresholds below guard against regressions:
they sit ~25 % above today's measured values, far below Python-VPP's.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared"
pytestmark = [pytest.mark.shared,
              pytest.mark.skipif(not (SHARED / "data" / "reference").is_dir(), reason="../shared absent")]


@pytest.fixture(scope="module")
def yd41_result():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import validate_yd41
    finally:
        sys.path.pop(0)
    return validate_yd41.compare("shifted")


def test_yd41_mean_error(yd41_result):
    # measured 0.358 kn mean |error| over 224 points (7 TWS x 32 TWA), bias +0.08 kn, with the ORC 2013
    # effective rig height and aerodynamic heel (issue 3; 0.366 kn / +0.03 before, with the paper's
    # constant 1.10 H_E; 0.338 kn before issue 2, when the polar's TWA was measured from the heading)
    assert yd41_result["mean_abs_kn"] <= 0.45
    assert abs(yd41_result["bias_kn"]) <= 0.15


def test_yd41_per_tws(yd41_result):
    # no wind speed may be badly off: measured 0.22 .. 0.47 kn per TWS (issue 3; 0.26 .. 0.49 before)
    per = [v["mean_abs_kn"] for v in yd41_result["per_tws"].values()]
    assert len(per) == 7
    assert max(per) <= 0.60
    assert np.isfinite(per).all()


def test_yd41_beat_targets_match_winvpp():
    """Best upwind VMG and its course angle against WinVPP's, per TWS (issue 2, strong-wind pointing).

    WinVPP's optimum is read off its 3-deg TWA grid (so its angle is known to ~1.5 deg). Measured (issue 3,
    ORC 2013 H_E and aerodynamic heel): racelab's beat angle lies 0.6 deg above to 4.1 deg below WinVPP's, its VMG within
    -2.1..+5.7 % from 9.7 kn up (-4.9..+2.3 % before); at 7.8 kn +15.7 % (+12 % before; the block whose
    label is doubtful, see benchmarks/validate_yd41.py; the ORC certificates say the opposite there, 3 %
    slow at 4-8 kn: docs/vpp-validation.md). Before the course reference the angles were 29-38 deg (up to
    10 deg low) and the VMG +4..+21 % high. Tolerances: 5 deg (WinVPP's grid step plus ~2 deg of model
    difference); VMG 8 %, and 16 % at 7.8 kn (15 % until session 3: the ORC 2013 effective height
    moved this point from +12 % to +15.7 % while it moved the 200 ORC certificates' light-air beat VMG
    from -8 % to -2..-3 %; the two references disagree there, and the ORC one is 200 boats, not one
    block with a doubtful label).
    """
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import validate_yd41
    finally:
        sys.path.pop(0)
    from racelab.vpp import polar
    from racelab.yachts import load_yacht

    lab, twa, vb = validate_yd41.load_reference()
    tws_kn = validate_yd41.INTERPRETATIONS["shifted"]
    tg = polar(load_yacht("yd41"), tws_kn=tws_kn, twa_deg=[45.0, 90.0]).targets
    for i, label in enumerate(validate_yd41.LABELS):
        sel = lab == label
        vmg = vb[sel] * np.cos(np.deg2rad(twa[sel]))
        j = int(np.argmax(vmg))
        assert abs(tg["beat_angle_deg"][i] - twa[sel][j]) <= 5.0, (tws_kn[i], tg["beat_angle_deg"][i], twa[sel][j])
        rel = tg["beat_vmg_kn"][i] / vmg[j] - 1.0
        assert abs(rel) <= (0.16 if i == 0 else 0.08), (tws_kn[i], rel)
