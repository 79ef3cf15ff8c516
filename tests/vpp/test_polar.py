"""Tests of racelab.vpp.polar: sanity of the polars of the built-in yachts, and their invariants.

Bounds are physical, not tuned: displacement keelboats sail at Fn < 1.2; the best upwind VMG lies
between 30 and 55 deg TWA and the best downwind VMG between 130 and 180 deg (the range of every
ORC certificate's beat/run angles and of the YD-41 WinVPP benchmark, 35-42 deg upwind); speed
grows with the wind at a fixed angle; more sail never slows a yacht in light air; the answer is
deterministic. Grids are small (3 TWS x 3 TWA) to keep the suite fast.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pandas as pd
import pytest

from racelab.errors import ConfigError
from racelab.physics.constants import G
from racelab.physics.model import compile_yacht
from racelab.units import KNOT
from racelab.vpp import POLAR_COLUMNS, Polar, polar
from racelab.physics.forces import forces
from racelab.vpp.polar import solve_points
from racelab.yachts import builtin_names, load_yacht

YACHTS = builtin_names()
TWS_KN = (6.0, 12.0, 20.0)
TWA_DEG = (45.0, 90.0, 150.0)
MAX_HEEL_DEG = 30.0


@functools.cache
def base_polar(name) -> Polar:
    return polar(load_yacht(name), tws_kn=TWS_KN, twa_deg=TWA_DEG, max_heel_deg=MAX_HEEL_DEG)


def speeds(p: Polar) -> np.ndarray:
    """Boat speed [kn] as (tws, twa) in the order of TWS_KN, TWA_DEG."""
    g = p.table.pivot(index="tws_kn", columns="twa_deg", values="boat_speed_kn")
    return g.loc[list(TWS_KN), list(TWA_DEG)].to_numpy()


# ------------------------------------------------------------------------------------------------
# layout
# ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", YACHTS)
def test_polar_layout(name):
    p = base_polar(name)
    assert p.yacht == name
    assert list(p.table.columns) == POLAR_COLUMNS
    assert len(p.table) == len(TWS_KN) * len(TWA_DEG)
    pairs = set(zip(p.table["tws_kn"], p.table["twa_deg"]))
    assert pairs == {(s, a) for s in TWS_KN for a in TWA_DEG}
    assert list(p.targets["tws_kn"]) == list(TWS_KN)
    assert p.speed_grid_kn().shape == (len(TWS_KN), len(TWA_DEG))


@pytest.mark.parametrize("name", YACHTS)
def test_polar_columns_are_consistent(name):
    """SI and display columns describe the same numbers; VMG = speed cos(TWA)."""
    t = base_polar(name).table
    np.testing.assert_allclose(t["boat_speed"], t["boat_speed_kn"] * KNOT, rtol=1e-12)
    np.testing.assert_allclose(t["tws"], t["tws_kn"] * KNOT, rtol=1e-12)
    np.testing.assert_allclose(t["twa"], np.deg2rad(t["twa_deg"]), rtol=1e-12)
    np.testing.assert_allclose(t["vmg_kn"], t["boat_speed_kn"] * np.cos(t["twa"]), rtol=1e-9, atol=1e-9)
    assert np.all(t["aws_kn"] > 0.0)
    # headway draws the apparent wind forward of the true wind, on the same (starboard) side
    assert np.all((t["awa_deg"] > 0.0) & (t["awa_deg"] < t["twa_deg"]))
    assert np.all((t["heel_deg"] >= 0.0) & np.isfinite(t["leeway_deg"]) & np.isfinite(t["rudder_deg"]))


# ------------------------------------------------------------------------------------------------
# sanity
# ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", YACHTS)
def test_polar_converges_everywhere(name):
    t = base_polar(name).table
    bad = t.loc[~t["converged"], ["tws_kn", "twa_deg"]]
    assert bad.empty, f"not converged at\n{bad}"
    assert t["converged"].dtype == bool


@pytest.mark.parametrize("name", YACHTS)
def test_speed_increases_with_wind(name):
    v = speeds(base_polar(name))
    dv = np.diff(v, axis=0)
    assert np.all(dv > 0.0), f"speed falls with TWS:\n{pd.DataFrame(v, index=TWS_KN, columns=TWA_DEG)}"


@pytest.mark.parametrize("name", YACHTS)
def test_speed_is_positive_and_below_a_displacement_bound(name):
    y = load_yacht(name)
    v = speeds(base_polar(name)) * KNOT
    fn = v / math.sqrt(G * y.hull.lwl)
    assert np.all(v > 0.0)
    assert np.all(fn < 1.2), f"Fn up to {fn.max():.2f}"
    # and not much faster than the wind at these angles and speeds (a keelboat, not a foiler): a light
    # racer reaches a little above the wind speed in light air (the IACC 8.6 kn in 6 kn on a beam reach)
    assert np.all(speeds(base_polar(name)) < 1.1 * np.asarray(TWS_KN)[:, None] + 2.5)


@pytest.mark.parametrize("name", YACHTS)
def test_vmg_angles_are_plausible(name):
    tg = base_polar(name).targets
    beat, run = tg["beat_angle_deg"].to_numpy(), tg["run_angle_deg"].to_numpy()
    assert np.all(np.isfinite(beat)) and np.all(np.isfinite(run))
    light = tg["tws_kn"].to_numpy() <= 12.0
    assert np.all((beat[light] >= 30.0) & (beat[light] <= 55.0)), f"beat angles {dict(zip(tg['tws_kn'], beat.round(2)))}"
    assert np.all((beat >= 25.0) & (beat <= 55.0)), f"beat angles {dict(zip(tg['tws_kn'], beat.round(2)))}"
    assert np.all((run >= 130.0) & (run <= 180.0)), f"run angles {dict(zip(tg['tws_kn'], run.round(2)))}"


@pytest.mark.parametrize("name", YACHTS)
def test_strong_wind_beat_angle_is_realistic(name):
    """In 20 kn the best-VMG course lies >= 30 deg off the wind (WinVPP YD-41: 35-39 deg at 19-23 kn;
    ORC VPP: 37-38 deg). Issue 2: with the polar's TWA measured from the heading and VMG = u cos(TWA)
    the model "pointed" at 27-29 deg; the boat's course is 8-10 deg (its leeway) further off the wind."""
    tg = base_polar(name).targets
    beat = tg["beat_angle_deg"].to_numpy()
    assert np.all(beat >= 30.0), f"beat angles {dict(zip(tg['tws_kn'], beat.round(2)))}"


@pytest.mark.parametrize("name", YACHTS)
def test_vmg_targets_beat_the_table(name):
    """The beat (run) target is the best upwind (downwind) VMG: no table point does better."""
    p = base_polar(name)
    for tws_kn, g in p.table.groupby("tws_kn"):
        tg = p.targets.set_index("tws_kn").loc[tws_kn]
        up, down = g["twa_deg"] <= 70.0, g["twa_deg"] >= 120.0
        # 1e-6 kn: the parabolic refinement can only raise the grid maximum
        assert tg["beat_vmg_kn"] >= g.loc[up, "vmg_kn"].max() - 1e-6
        assert tg["run_vmg_kn"] >= (-g.loc[down, "vmg_kn"]).max() - 1e-6
        assert tg["beat_speed_kn"] > 0.0 and tg["run_speed_kn"] > 0.0


@pytest.mark.parametrize("name", YACHTS)
def test_heel_within_limit(name):
    p = base_polar(name)
    # the limit is a soft penalty resolved by golden-section search: allow 2 deg
    assert p.table["heel_deg"].max() <= MAX_HEEL_DEG + 2.0
    assert p.targets["beat_heel_deg"].max() <= MAX_HEEL_DEG + 2.0


@pytest.mark.parametrize("name", YACHTS)
def test_fine_polar_is_continuous_and_sailable(name):
    """On a 1-deg TWA grid the polar has no jumps, and every point is a state a crew can sail.

    The VPP speed is the maximum over trims and plans of continuous functions of TWA, so it is
    continuous: the steepest physical slope, near the beat, is ~2.5 % per degree; 5 % per degree
    flags a point on another branch. The slope test starts 3 deg below the beat angle: further up,
    pinching at AWA 12-14 deg (course 30-32 deg in 12-20 kn on the course-referenced grid), the
    speed falls by up to 6 % per degree, steeply but smoothly, as the jib's lift collapses towards
    its zero-lift angle. A steady rudder beyond 20 deg would be stalled.
    """
    p = polar(load_yacht(name), tws_kn=TWS_KN, twa_deg=np.arange(30.0, 181.0, 1.0), max_heel_deg=MAX_HEEL_DEG)
    t = p.table
    assert t["converged"].all()
    v = t.pivot(index="tws_kn", columns="twa_deg", values="boat_speed_kn")
    jump = (v.diff(axis=1).abs() / v).iloc[:, 1:]
    beat = p.targets.set_index("tws_kn")["beat_angle_deg"].reindex(jump.index)
    sailed = np.asarray(jump.columns, float)[None, :] >= beat.to_numpy()[:, None] - 3.0
    jump = jump.where(sailed, 0.0)
    bad = jump.stack()[jump.stack() > 0.05]
    assert bad.empty, f"jumps (fraction per deg) at (tws_kn, twa_deg):\n{bad}\n{v.loc[:, 35:50].round(2)}"
    assert t["rudder_deg"].abs().max() <= 20.0, t.loc[t["rudder_deg"].abs().idxmax()].to_dict()
    assert t["heel_deg"].max() <= MAX_HEEL_DEG + 2.0, t.loc[t["heel_deg"].idxmax()].to_dict()


@pytest.mark.parametrize("name", YACHTS)
def test_solve_points_mirror_symmetry(name):
    """The VPP on port tack (twa < 0) is the mirror image of starboard tack."""
    m = compile_yacht(load_yacht(name))
    tws, twa = np.broadcast_arrays(np.asarray(TWS_KN)[:, None] * KNOT, np.deg2rad(TWA_DEG)[None, :])
    a = solve_points(m, tws, twa, np.deg2rad(MAX_HEEL_DEG))
    b = solve_points(m, tws, -twa, np.deg2rad(MAX_HEEL_DEG))
    # 1e-4 m/s, 1e-4 rad: 0.0002 kn and 0.006 deg, far above Newton's termination noise
    np.testing.assert_allclose(a["u"], b["u"], atol=1e-4)
    for k in ("v", "phi", "delta", "awa"):
        np.testing.assert_allclose(a[k], -b[k], atol=1e-4, err_msg=k)
    np.testing.assert_array_equal(a["plan"], b["plan"])
    np.testing.assert_allclose(a["reef"], b["reef"], atol=1e-6)
    np.testing.assert_allclose(a["flat"], b["flat"], atol=1e-6)
    np.testing.assert_array_equal(a["converged"], b["converged"])


@pytest.mark.parametrize("name", YACHTS)
def test_polar_angle_is_the_course_angle(name):
    """The polar's TWA is measured from the course through the water (the VPP convention of ORC and
    WinVPP): it is the heading's angle plus the leeway, the speed is that of the velocity vector, VMG
    its component into the wind, and the state is an equilibrium of the forces at the heading angle."""
    y = load_yacht(name)
    m = compile_yacht(y)
    t = base_polar(name).table
    np.testing.assert_allclose(t["twa_deg"] - t["twa_heading_deg"], t["leeway_deg"], atol=1e-9)
    up = t["twa_deg"] < 100.0
    assert np.all(t.loc[up, "leeway_deg"] > 0.5)       # upwind the course is clearly off the heading
    # the velocity, rebuilt from speed and leeway, projected on the wind (heading frame)
    beta, twa_h = np.deg2rad(t["leeway_deg"]), np.deg2rad(t["twa_heading_deg"])
    u, v = t["boat_speed"] * np.cos(beta), -t["boat_speed"] * np.sin(beta)
    np.testing.assert_allclose(t["vmg_kn"] * KNOT, u * np.cos(twa_h) + v * np.sin(twa_h), rtol=1e-9, atol=1e-9)
    s = solve_points(m, t["tws"].to_numpy(), t["twa"].to_numpy(), np.deg2rad(MAX_HEEL_DEG), wind_ref="course")
    ld = forces(m, u=s["u"], v=s["v"], phi=s["phi"], delta=s["delta"], tws=t["tws"].to_numpy(),
                twa=s["twa_heading"], reef=s["reef"], flat=s["flat"], plan=s["plan"])
    w = float(m.mass) * G
    assert np.max(np.abs(ld.X)) < 1e-4 * w and np.max(np.abs(ld.Y)) < 1e-4 * w   # ~6 N on the YD-41


def test_heading_reference_polar_is_still_available():
    """``wind_ref="heading"`` parametrises by the heading angle; at the same physical state the two
    tables agree (the course polar's point at TWA_c is the heading polar's at TWA_c - leeway)."""
    y = load_yacht("yd41")
    c = polar(y, tws_kn=[12.0], twa_deg=[60.0]).table.iloc[0]
    h = polar(y, tws_kn=[12.0], twa_deg=[float(c["twa_heading_deg"])], wind_ref="heading").table.iloc[0]
    assert h["twa_heading_deg"] == pytest.approx(h["twa_deg"])
    # same condition; the trim optimiser's resolution (golden section) allows ~0.01 kn
    assert h["boat_speed_kn"] == pytest.approx(c["boat_speed_kn"], abs=0.02)
    assert h["vmg_kn"] == pytest.approx(c["vmg_kn"], abs=0.02)
    with pytest.raises(ConfigError):
        polar(y, tws_kn=[12.0], twa_deg=[60.0], wind_ref="track")


# ------------------------------------------------------------------------------------------------
# more sail, determinism, dead run, validation
# ------------------------------------------------------------------------------------------------
def scaled_sails(y, k):
    rig = dataclasses.replace(y.rig, sails=tuple(dataclasses.replace(s, area=s.area * k) for s in y.rig.sails))
    return dataclasses.replace(y, rig=rig)


@pytest.mark.parametrize("name", YACHTS)
def test_more_sail_area_never_slows_in_light_air(name):
    """TWS 6 kn: the yachts are under-powered, so 20 % more area on every sail is at least as fast."""
    y = load_yacht(name)
    twa = [45.0, 60.0, 90.0, 120.0, 150.0]
    base = polar(y, tws_kn=[6.0], twa_deg=twa).table.set_index("twa_deg")
    big = polar(scaled_sails(y, 1.2), tws_kn=[6.0], twa_deg=twa).table.set_index("twa_deg")
    assert base["converged"].all() and big["converged"].all()
    gain = big["boat_speed_kn"] - base["boat_speed_kn"]
    # 1e-3 kn absorbs the optimiser's trim resolution; physically the gain is positive everywhere
    assert np.all(gain >= -1e-3), f"slower with more sail:\n{gain}"
    assert gain.mean() > 0.0


def test_polar_is_deterministic_and_solves_the_dead_run():
    y = load_yacht("yd41")
    kw = dict(tws_kn=[6.0, 14.0], twa_deg=[52.0, 110.0, 180.0])
    a, b = polar(y, **kw), polar(y, **kw)
    pd.testing.assert_frame_equal(a.table, b.table, check_exact=True)
    pd.testing.assert_frame_equal(a.targets, b.targets, check_exact=True)
    dead = a.table[a.table["twa_deg"] == 180.0]
    assert dead["converged"].all() and np.all(dead["boat_speed_kn"] > 0.0)
    # dead downwind, VMG is the boat speed (away from the wind)
    np.testing.assert_allclose(dead["vmg_kn"], -dead["boat_speed_kn"], rtol=1e-4)


@pytest.mark.parametrize("kwargs, field", [
    (dict(tws_kn=[0.5]), "tws_kn"),
    (dict(tws_kn=[70.0]), "tws_kn"),
    (dict(tws_kn=[float("nan")]), "tws_kn"),
    (dict(tws_kn=[]), "tws_kn"),
    (dict(twa_deg=[10.0, 50.0]), "twa_deg"),
    (dict(twa_deg=[190.0]), "twa_deg"),
    (dict(max_heel_deg=70.0), "max_heel_deg"),
])
def test_polar_rejects_out_of_range_inputs(kwargs, field):
    args = dict(tws_kn=[6.0], twa_deg=[90.0])
    args.update(kwargs)
    with pytest.raises(ConfigError) as exc:
        polar(load_yacht("j70"), **args)
    assert exc.value.field == field
