"""The dual tailer (paper section 6.2c) in races: scenario files, both engines, the compiled port.

A scenario selects it with ``tailer = "dual"`` and one ``[[boats.crew.sails]]`` table per sail
(docs/scenario.md, "Dual tailer"); the reference engine sails it with
:class:`racelab.crew.tailer.DualTailer`, the fleet engine with the compiled port
(:func:`racelab.crew.fleet_kernels.dual_trim`), which must give the same race bit for bit.
"""

from __future__ import annotations

import copy
import math
import re
import tomllib
from importlib import resources
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from racelab.cli import main
from racelab.crew import fleet_kernels as K
from racelab.crew.fleet import _pack_dual
from racelab.crew.tailer import DualTailer, DualTailerParams, SailTrim, TrimSurface, combine_trims
from racelab.errors import ConfigError
from racelab.physics import fast as F
from racelab.sim.fleet import run_fleet
from racelab.sim.interact import InteractionParams
from racelab.sim.race import CrewSpec, run_race
from racelab.sim.scenario import load_scenario, scenario_from_dict
from racelab.units import KNOT

DEG = math.pi / 180.0
DOCS = Path(__file__).resolve().parents[2] / "docs" / "scenario.md"

#: a main whose flat falls with the apparent wind speed (the crew depowers in more wind)
MAIN_FLAT = {"awa_deg": [20, 40, 90], "aws_ms": [4, 8, 12],
             "values": [[1.0, 0.8, 0.6], [1.0, 0.85, 0.7], [1.0, 1.0, 0.9]]}


def table1_dict():
    return tomllib.loads((resources.files("racelab.sim") / "scenarios" / "table1.toml").read_text())


def dual_dict(sails=None, **crew):
    """table1 with a dual-tailer crew (iacc: plan 0 = main + genoa)."""
    d = table1_dict()
    c = {"tailer": "dual", "sails": sails if sails is not None else
         [{"name": "main", "flat": copy.deepcopy(MAIN_FLAT)}, {"name": "genoa", "flat": 0.9, "twist_paper": 0.9}]}
    c.update(crew)
    d["boats"][0]["crew"] = c
    return d


def refused(d):
    with pytest.raises(ConfigError) as ei:
        scenario_from_dict(d)
    return ei.value


# ---------------------------------------------------------------------------------------------------
# scenario files
# ---------------------------------------------------------------------------------------------------


def test_docs_example_parses():
    """The TOML block of docs/scenario.md's "Dual tailer" section is a valid crew, read as documented."""
    text = DOCS.read_text()
    block = re.search(r"## Dual tailer.*?```toml\n(.*?)```", text, re.S).group(1)
    crew = tomllib.loads(block)["boats"]["crew"]
    d = table1_dict()
    d["boats"][0]["crew"] = crew
    sc = scenario_from_dict(d)
    c = sc.boats[0].crew
    assert c.tailer == "dual" and c.dual.plan == 0
    main, genoa = c.dual.sails
    assert (main.name, main.area, genoa.name) == ("main", 210.0, "genoa")
    assert genoa.area == sc.boats[0].yacht.rig.sail("genoa").area      # default: the yacht's sail area
    # SI inside: the AWA grid in radians, the knots of aws_kn in m/s
    assert main.flat.awa == pytest.approx((20 * DEG, 40 * DEG, 90 * DEG))
    assert genoa.twist_paper.aws == pytest.approx((8 * KNOT, 16 * KNOT, 24 * KNOT))
    assert main.flat(30 * DEG, 6.0) == pytest.approx(0.5 * (0.9 + 0.925))   # bilinear, at the cell's centre
    assert genoa.flat(0.3, 5.0) == 0.9 and main.reef(0.3, 5.0) == 1.0


def test_defaults_and_plan():
    sc = scenario_from_dict(dual_dict([{"name": "main"}, {"name": "spinnaker", "flat": 0.8}], dual_plan=1))
    d = sc.boats[0].crew.dual
    assert d.plan == 1
    assert [s.area for s in d.sails] == [210.0, 400.0]
    # constants where omitted: the reference crew (full, untwisted)
    assert DualTailer(d).trim(0.5, 5.0) == pytest.approx(combine_trims([1, 1], [1, 0.8], [0, 0], [210, 400]))
    # a sail the yacht does not have, with its area: one equivalent sail
    sc = scenario_from_dict(dual_dict([{"name": "plan", "area_m2": 325.0, "reef": 0.9, "flat": 0.9,
                                        "twist_paper": 0.9}]))
    t = DualTailer(sc.boats[0].crew.dual)
    assert t.trim(0.4, 5.0) == pytest.approx((0.9, 0.9, 0.1))      # the paper's [0.9, 0.9, 0.9] crew


def _sail0(d):
    return d["boats"][0]["crew"]["sails"][0]


def _surf(d):
    return _sail0(d)["flat"]


C = "boats[0].crew."
S0 = C + "sails[0]."


@pytest.mark.parametrize("mutate, field, words", [
    # sails / dual_plan without the dual tailer, the dual tailer without sails
    (lambda d: d["boats"][0]["crew"].update(tailer="vpp"), C + "sails", 'tailer = "dual"'),
    (lambda d: (d["boats"][0]["crew"].update(tailer="fixed"), d["boats"][0]["crew"].pop("sails")),
     None, None),                                                     # (valid: a plain fixed tailer)
    (lambda d: (d["boats"][0]["crew"].pop("sails"), d["boats"][0]["crew"].update(tailer="heel_pid",
                                                                                   dual_plan=0)),
     C + "dual_plan", 'tailer = "dual"'),
    (lambda d: d["boats"][0]["crew"].pop("sails"), C + "sails", "is required"),
    (lambda d: d["boats"][0]["crew"].update(sails=[]), C + "sails", "one or more"),
    (lambda d: d["boats"][0]["crew"].update(sails={"name": "main"}), C + "sails", "one or more"),
    (lambda d: d["boats"][0]["crew"].update(sails=[{"name": f"s{k}", "area_m2": 10.0} for k in range(8)]),
     C + "sails", "at most 7"),
    # crew-level trims are per sail with the dual tailer
    (lambda d: d["boats"][0]["crew"].update(reef=0.9), C + "reef", "per sail"),
    (lambda d: d["boats"][0]["crew"].update(twist_paper=0.9), C + "twist_paper", "per sail"),
    # dual_plan
    (lambda d: d["boats"][0]["crew"].update(dual_plan=2), C + "dual_plan", "[0, 1]"),
    (lambda d: d["boats"][0]["crew"].update(dual_plan=-1), C + "dual_plan", "[0, 1]"),
    (lambda d: d["boats"][0]["crew"].update(dual_plan=0.0), C + "dual_plan", "index"),
    (lambda d: d["boats"][0]["crew"].update(dual_plan=True), C + "dual_plan", "index"),
    # sail tables
    (lambda d: _sail0(d).update(are_m2=10.0), S0 + "are_m2", "area_m2"),
    (lambda d: _sail0(d).pop("name"), S0 + "name", "required"),
    (lambda d: _sail0(d).update(name=""), S0 + "name", "non-empty"),
    (lambda d: _sail0(d).update(name="genoa"), C + "sails[1].name", "twice"),
    (lambda d: _sail0(d).update(name="spinnaker"), S0 + "name", "not in sail plan 0"),
    (lambda d: _sail0(d).update(name="jib"), S0 + "area_m2", "is required"),
    (lambda d: _sail0(d).update(area_m2=0.0), S0 + "area_m2", "(0, 5000]"),
    (lambda d: _sail0(d).update(area_m2="big"), S0 + "area_m2", "number"),
    (lambda d: _sail0(d).update(reef=0.0), S0 + "reef", "[0.3, 1]"),
    (lambda d: _sail0(d).update(reef=1.5), S0 + "reef", "[0.3, 1]"),
    (lambda d: _sail0(d).update(twist_paper=-0.1), S0 + "twist_paper", "[0, 1]"),
    (lambda d: _sail0(d).update(reef=[0.9, 0.8]), S0 + "reef", "response surface"),
    (lambda d: _sail0(d).update(flat=float("nan")), S0 + "flat", "finite"),
    # response surfaces
    (lambda d: _surf(d).update(aws=[1, 2, 3]), S0 + "flat.aws", "aws_ms"),
    (lambda d: _surf(d).update(aws_kn=[8, 16, 24]), S0 + "flat.aws_ms", "exactly one"),
    (lambda d: _surf(d).pop("aws_ms"), S0 + "flat.aws_ms", "exactly one"),
    (lambda d: _surf(d).pop("awa_deg"), S0 + "flat.awa_deg", "required"),
    (lambda d: _surf(d).pop("values"), S0 + "flat.values", "required"),
    (lambda d: _surf(d).update(awa_deg=[20, 90, 40]), S0 + "flat.awa_deg[2]", "strictly ascending"),
    (lambda d: _surf(d).update(aws_ms=[4, 4, 12]), S0 + "flat.aws_ms[1]", "strictly ascending"),
    (lambda d: _surf(d).update(awa_deg=[20, 40, 200]), S0 + "flat.awa_deg[2]", "[0, 180]"),
    (lambda d: _surf(d).update(aws_ms=[-1, 8, 12]), S0 + "flat.aws_ms[0]", "[0, 60]"),
    (lambda d: _surf(d).update(awa_deg=[]), S0 + "flat.awa_deg", "non-empty"),
    (lambda d: _surf(d).update(awa_deg=20), S0 + "flat.awa_deg", "list"),
    (lambda d: _surf(d).update(awa_deg=[20, "40", 90]), S0 + "flat.awa_deg[1]", "number"),
    (lambda d: _surf(d)["values"].pop(), S0 + "flat.values", "3 rows (one per awa_deg) of 3 numbers"),
    (lambda d: _surf(d)["values"][1].pop(), S0 + "flat.values[1]", "3 numbers (one per aws_ms)"),
    (lambda d: _surf(d).update(values="flat"), S0 + "flat.values", "3 rows"),
    (lambda d: _surf(d)["values"][0].__setitem__(2, 0.05), S0 + "flat.values[0][2]", "[0.1, 1]"),
    (lambda d: _surf(d)["values"][2].__setitem__(0, 1.01), S0 + "flat.values[2][0]", "[0.1, 1]"),
])
def test_bad_dual_crews_name_the_field(mutate, field, words):
    d = dual_dict()
    mutate(d)
    if field is None:
        scenario_from_dict(d)
        return
    e = refused(d)
    assert e.field == field, e
    assert words in str(e), e


def test_a_bad_file_is_refused_with_one_line_naming_file_field_and_range(tmp_path, capsys):
    text = (resources.files("racelab.sim") / "scenarios" / "table1.toml").read_text()
    text = text.replace('tailer = "vpp"', 'tailer = "dual"\n[[boats.crew.sails]]\nname = "main"\n'
                        'flat = { awa_deg = [20, 40], aws_ms = [4, 8], values = [[1.0, 0.8], [1.0, 1.3]] }')
    f = tmp_path / "dual.toml"
    f.write_text(text)
    with pytest.raises(ConfigError) as ei:
        load_scenario(f)
    assert ei.value.field == "boats[0].crew.sails[0].flat.values[1][1]" and "dual.toml" in str(ei.value)
    assert main(["race", str(f)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "dual.toml" in err and "boats[0].crew.sails[0].flat.values[1][1]" in err and "[0.1, 1]" in err


_scalar = st.one_of(st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
                    st.text(max_size=5), st.booleans(), st.none(),
                    st.lists(st.one_of(st.integers(-5, 200), st.floats(-1, 2)), max_size=4),
                    st.lists(st.lists(st.floats(-1, 2), max_size=3), max_size=3),
                    st.dictionaries(st.sampled_from(["awa_deg", "aws_ms", "aws_kn", "values", "x"]),
                                    st.lists(st.floats(0, 100), max_size=3), max_size=4))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(where=st.sampled_from(["crew", "sail", "surface"]),
       key=st.sampled_from(["dual_plan", "sails", "tailer", "name", "area_m2", "reef", "flat", "twist_paper",
                            "awa_deg", "aws_ms", "aws_kn", "values"]),
       value=_scalar)
def test_hypothesis_bad_dual_values_give_config_errors(where, key, value):
    d = dual_dict()
    target = {"crew": d["boats"][0]["crew"], "sail": _sail0(d), "surface": _surf(d)}[where]
    target[key] = value
    try:
        sc = scenario_from_dict(d)
    except ConfigError as exc:
        assert exc.field.startswith("boats[0].crew"), exc
        return
    # a value that happens to be valid gives a usable tailer
    c = sc.boats[0].crew
    if c.tailer == "dual":
        r, f, t = DualTailer(c.dual).trim(0.4, 6.0)
        assert 0.0 < r <= 1.0 and 0.0 < f <= 1.0 and 0.0 <= t <= 0.95


def test_crew_spec_needs_the_dual_settings_with_the_dual_tailer_only():
    with pytest.raises(ConfigError, match="crew.dual"):
        CrewSpec(tailer="dual")
    with pytest.raises(ConfigError, match="crew.dual"):
        CrewSpec(tailer="vpp", dual=DualTailer.constant().params)


# ---------------------------------------------------------------------------------------------------
# the compiled port of the tailer
# ---------------------------------------------------------------------------------------------------


def _random_surface(rng, lo, hi):
    nx, ny = rng.integers(1, 6, size=2)
    awa = np.sort(rng.choice(np.arange(0.0, 181.0, 5.0), nx, replace=False)) * DEG
    aws = np.sort(rng.choice(np.arange(0.0, 30.0, 0.5), ny, replace=False))
    vals = rng.uniform(lo, hi, (nx, ny))
    return TrimSurface(awa=tuple(awa), aws=tuple(aws), values=tuple(map(tuple, vals)))


def test_kernel_dual_trim_is_the_python_tailer_bit_for_bit():
    """Random surfaces of different sizes, 1..7 sails, AWA of either sign and outside the grids."""
    rng = np.random.default_rng(7)
    boats = []
    for b in range(40):
        n = 1 + b % K.DUAL_MAX_SAILS
        sails = []
        for k in range(n):
            val = lambda lo, hi: _random_surface(rng, lo, hi) if rng.random() < 0.7 else float(rng.uniform(lo, hi))
            sails.append(SailTrim(name=f"s{k}", area=float(rng.uniform(1.0, 400.0)), reef=val(0.3, 1.0),
                                  flat=val(0.1, 1.0), twist_paper=val(0.0, 1.0)))
        boats.append(SimpleNamespace(tailer="dual", dual=DualTailerParams(sails=tuple(sails), plan=b % 2)))
    boats.append(SimpleNamespace(tailer="vpp", dual=None))
    ip = np.zeros((len(boats), K.NIP), np.int64)
    packed = _pack_dual(boats, ip)
    assert ip[-1, K.IP_DUAL_N] == 0 and ip[3, K.IP_DUAL_N] == 4 and ip[3, K.IP_DUAL_PLAN] == 1
    for i, b in enumerate(boats[:-1]):
        tailer = DualTailer(b.dual)
        for _ in range(25):
            awa = float(rng.uniform(-3.3, 3.3))
            aws = float(rng.uniform(-1.0, 35.0))
            assert K.dual_trim(ip, i, awa, aws, packed) == tailer.trim(awa, aws), (i, awa, aws)


def test_fleet_crew_refuses_more_sails_than_the_kernel_trims():
    sails = tuple(SailTrim(name=f"s{k}", area=10.0) for k in range(K.DUAL_MAX_SAILS + 1))
    boats = [SimpleNamespace(tailer="dual", dual=DualTailerParams(sails=sails))]
    with pytest.raises(ConfigError, match="at most 7"):
        _pack_dual(boats, np.zeros((1, K.NIP), np.int64))


# ---------------------------------------------------------------------------------------------------
# races
# ---------------------------------------------------------------------------------------------------


def _gusty(d, t_max=400.0):
    """Wind from 4 to 10 m/s and back every 100 s, so the apparent wind crosses the surfaces' grids."""
    d["wind"]["tws_ms"] = 7.0
    d["wind"]["tws_oscillation"] = {"amplitude_ms": 3.0, "period_s": 100}
    d["t_max_s"] = t_max
    return d


@pytest.fixture(scope="module")
def depowering():
    """One dual-tailer boat whose main's flat falls with the wind (single sail: the plan's flat is its own)."""
    d = _gusty(dual_dict([{"name": "main", "area_m2": 325.0, "flat": copy.deepcopy(MAIN_FLAT)}]))
    sc = scenario_from_dict(d)
    return sc, run_race(sc)


def test_the_boat_sails_the_flat_of_its_surface(depowering):
    sc, r = depowering
    lg = r.log
    # the steps the crew sailed (the row logged at the finish is after its last step)
    fin = lg.finished[0] if math.isfinite(lg.finished[0]) else math.inf
    ok = np.isfinite(lg.aws[:, 0]) & (lg.t < fin - 1e-9)
    aws, awa = lg.aws[ok, 0], np.abs(lg.awa[ok, 0])
    flat, reef, twist = (lg.controls[k][ok, 0] for k in ("flat", "reef", "twist"))
    # the crew sets, every control step, the surface at the apparent wind it observed
    # (an independent bilinear: np.interp along AWS on each row, then along AWA)
    g_awa, g_aws, vals = np.deg2rad(MAIN_FLAT["awa_deg"]), np.array(MAIN_FLAT["aws_ms"], float), MAIN_FLAT["values"]
    rows = np.array([np.interp(aws, g_aws, v) for v in vals])                  # (n_awa, n_steps)
    expect = np.array([np.interp(a, g_awa, rows[:, k]) for k, a in enumerate(awa)])
    np.testing.assert_allclose(flat, expect, rtol=0, atol=1e-12)             # round-off of two formulas
    assert np.all(reef == 1.0) and np.all(twist == 0.0)
    assert np.all(lg.controls["plan"][ok, 0] == sc.boats[0].crew.dual.plan)
    # and it depowers in more wind: the breeze spans the surface, flat follows it down
    lo, hi = np.quantile(aws, [0.2, 0.8])
    assert aws.max() - aws.min() > 3.0 and flat.max() - flat.min() > 0.1
    assert np.corrcoef(aws, flat)[0, 1] < -0.8          # (AWA moves the surface too)
    assert flat[aws > hi].mean() < flat[aws < lo].mean() - 0.05
    assert r.boats[0]["tacks"] >= 1 and not any(e[2] == "tailer" for e in r.events)


def test_depowering_lowers_heel(depowering):
    """The same race with the reference crew (full sails all the time) heels more in the gusts."""
    sc, r = depowering
    d = _gusty(dual_dict([{"name": "main", "area_m2": 325.0}]))
    full = run_race(scenario_from_dict(d))
    n = min(len(r.log.t), len(full.log.t))
    gust = r.log.aws[:n, 0] > 10.0
    heel_dual = np.abs(r.log.states[:n, 0, 3])[gust].mean()
    heel_full = np.abs(full.log.states[:n, 0, 3])[gust].mean()
    assert heel_dual < heel_full


def _fleet_dict():
    """test_case_1 cut short and gusty, B a two-sail dual tailer, A and C the paper's other tailers."""
    d = tomllib.loads((resources.files("racelab.sim") / "scenarios" / "test_case_1.toml").read_text())
    _gusty(d, t_max=300.0)
    d["boats"][1]["crew"] = {k: v for k, v in d["boats"][1]["crew"].items() if k not in ("reef", "flat",
                                                                                          "twist_paper", "tailer")}
    d["boats"][1]["crew"].update(tailer="dual", sails=[
        {"name": "main", "flat": copy.deepcopy(MAIN_FLAT), "twist_paper": 0.9},
        {"name": "genoa", "reef": {"awa_deg": [15, 30], "aws_kn": [8, 16, 20], "values": [[1, 0.9, 0.8], [1, 1, 0.9]]},
         "flat": 0.85}])
    d["boats"][0]["crew"]["tailer"] = "heel_pid"
    return d


def _same(ref, flt):
    assert ref.log.states.shape == flt.log.states.shape
    np.testing.assert_array_equal(ref.log.states, flt.log.states)
    for k in ref.log.controls:
        np.testing.assert_array_equal(ref.log.controls[k], flt.log.controls[k])
    assert [e[:4] for e in ref.events] == [tuple(e[:4]) for e in flt.events]
    for a, b in zip(ref.events, flt.events):
        assert a[5].keys() == b[5].keys(), a
        np.testing.assert_array_equal(np.array(list(a[5].values()), float), np.array(list(b[5].values()), float))


def test_fleet_engine_is_the_reference_bit_for_bit(depowering):
    sc, ref = depowering
    _same(ref, run_fleet(sc, interactions=None))


def test_mixed_fleet_is_the_reference_bit_for_bit():
    sc = scenario_from_dict(_fleet_dict())
    assert [b.crew.tailer for b in sc.boats] == ["heel_pid", "dual", "vpp"]
    ref = run_race(sc)
    _same(ref, run_fleet(sc, interactions=None))
    b = ref.log.controls
    assert np.ptp(b["flat"][:, 1]) > 0.05 and np.all(b["twist"][:, 1] > 0.0)     # B's surfaces act


@pytest.mark.skipif(not F.COMPILED, reason="the compiled loop needs numba")
@pytest.mark.parametrize("interactions", [None, InteractionParams()], ids=["alone", "interactions"])
def test_compiled_loop_is_the_python_loop(interactions):
    """As tests/sim/test_fleet_loop.py: run_fleet's compiled loop and its Python loop, the same race."""
    sc = scenario_from_dict(_fleet_dict())
    from tests.sim.test_fleet_loop import assert_same_race

    a = run_fleet(sc, compiled=False, interactions=interactions)
    b = run_fleet(sc, compiled=True, interactions=interactions)
    assert_same_race(a, b)
    assert np.ptp(b.log.controls["flat"][:, 1]) > 0.05


@pytest.mark.skipif(not F.COMPILED, reason="the compiled loop needs numba")
def test_a_70_boat_fleet_with_dual_tailers_on_threads():
    """70 boats, every other one a dual tailer sharing one set of surfaces: the compiled loop steps the
    crews on numba's threads (crew_step_parallel, >= 64 boats), the Python loop serially; same race."""
    import dataclasses

    from racelab.sim.fleet import fleet_scenario

    dual = scenario_from_dict(_fleet_dict()).boats[1].crew.dual
    sc = fleet_scenario(70, spacing=60.0, t_max=60.0)
    boats = tuple(dataclasses.replace(b, crew=dataclasses.replace(b.crew, tailer="dual", dual=dual)) if k % 2 else b
                  for k, b in enumerate(sc.boats))
    sc = dataclasses.replace(sc, boats=boats, wind=scenario_from_dict(_fleet_dict()).wind)
    a = run_fleet(sc, compiled=False)
    b = run_fleet(sc, compiled=True)
    np.testing.assert_array_equal(a.log.states, b.log.states)
    for k in a.log.controls:
        np.testing.assert_array_equal(a.log.controls[k], b.log.controls[k])
    assert repr(a.log.events) == repr(b.log.events)
    assert np.ptp(b.log.controls["flat"][:, 1::2]) > 0.05          # the dual boats' surfaces act
