"""The Set-up page's model: field ranges, cross checks, TOML writing (round trip through tomllib and
the real scenario loader)."""

import copy
import tomllib

import pytest

from racelab.dashboard import setup_form as S
from racelab.dashboard.data import builtin_scenarios, builtin_yachts, read_toml_resource


@pytest.fixture
def base():
    sc = read_toml_resource(builtin_scenarios()["test_case_1"])
    ya = {k: read_toml_resource(p) for k, p in builtin_yachts().items()}
    return sc, ya, S.scenario_fields(sc, ya)


def test_five_stages_have_fields(base):
    _, _, fields = base
    assert {f.stage for f in fields} == {0, 1, 2, 3, 4}
    paths = {f.path for f in fields}
    assert {"wind.tws_ms", "boats[1].crew.header_threshold_deg", "yachts.iacc.hull.lwl", "yachts.iacc.rig.mast_height",
            "boats[2].x_m"} <= paths


def test_out_of_range_names_field_and_range(base):
    sc, ya, fields = base
    _, _, err = S.apply_values(sc, ya, fields, {"boats[0].crew.awa_ref_deg": 80, "wind.tws_ms": "fast",
                                                "dt_s": 0.2, "control_dt_s": 0.3, "yachts.iacc.hull.bwl": 16.0})
    text = "\n".join(err)
    assert "boats[0].crew.awa_ref_deg: 80 is outside the allowed range [10, 60] deg" in text
    assert "wind.tws_ms: expected a number" in text
    assert "control_dt_s: must be a whole multiple" in text
    assert "yachts.iacc.hull.bwl" in text and "0.8 LWL" in text


def test_save_round_trip_and_edited_yacht(base, tmp_path):
    sc, ya, fields = base
    new_sc, new_ya, err = S.apply_values(sc, ya, fields, {"boats[0].crew.awa_ref_deg": 24, "yachts.iacc.rig.mast_height": 34.0,
                                                          "seed": 3})
    assert not err
    new_sc["name"] = "edited"
    path = S.save_scenario(new_sc, new_ya, ya, tmp_path, "edited")
    d = tomllib.loads(path.read_text())
    assert d["boats"][0]["crew"]["awa_ref_deg"] == 24 and d["seed"] == 3
    assert d["boats"][0]["yacht"] == "edited_iacc.toml"
    y = tomllib.loads((tmp_path / "edited_iacc.toml").read_text())
    assert y["rig"]["mast_height"] == 34.0 and y["rig"]["sails"][0]["name"] == ya["iacc"]["rig"]["sails"][0]["name"]
    assert y["source"] == ya["iacc"]["source"]  # multi-line strings survive
    # the real loader accepts what the page wrote (tests may import the simulation)
    from racelab.sim.scenario import load_scenario

    loaded = load_scenario(path)
    assert loaded.seed == 3 and loaded.boats[0].crew.awa_ref == pytest.approx(0.41887902, rel=1e-6)


def test_bad_name_refused(base, tmp_path):
    from racelab.errors import ConfigError

    sc, ya, _ = base
    with pytest.raises(ConfigError, match="name"):
        S.save_scenario(sc, ya, ya, tmp_path, "../evil")


def test_start_race_subprocess(tmp_path):
    # the Set-up page's "Start race": save a tiny scenario and run `racelab race FILE --out DIR`
    import time

    sc = read_toml_resource(builtin_scenarios()["table1"])
    ya = {k: read_toml_resource(p) for k, p in builtin_yachts().items()}
    sc["t_max_s"] = 20.0
    path = S.save_scenario(sc, ya, ya, tmp_path / "scen", "tiny")
    proc = S.RaceProcess(path, tmp_path / "rec")
    t0 = time.monotonic()
    while proc.returncode is None and time.monotonic() - t0 < 120:
        time.sleep(0.2)
    proc._t.join(5)
    assert proc.returncode == 0, proc.status()
    assert "finished" in proc.status() and any((tmp_path / "rec").glob("tiny-s0-*/meta.parquet"))


# ---- the dual tailer ------------------------------------------------------------------------------
def _dual_values(boat=1, **extra):
    """Form values that make boat ``boat`` of test_case_1 a dual-tailer crew (iacc, upwind plan): the
    crew-level fixed-tailer trims cleared (as an emptied input submits them), two sails."""
    p = f"boats[{boat}].crew."
    vals = {p + "tailer": "dual", p + "reef": None, p + "flat": "", p + "twist_paper": None, p + "dual_plan": 0,
            p + "sails[0].name": "main", p + "sails[0].reef": 0.9, p + "sails[0].flat": 0.8,
            p + "sails[0].twist_paper": 0.95,
            p + "sails[1].name": "genoa", p + "sails[1].area_m2": 300.0, p + "sails[1].flat": 0.9}
    vals.update(extra)
    return vals


def test_the_dual_tailer_and_its_fields_match_the_scenario_loader(base):
    """The form's tailer kinds and the dual tailer's ranges are racelab.sim.scenario's (the dashboard
    repeats them: it may not import racelab.sim)."""
    from racelab.crew.fleet_kernels import DUAL_MAX_SAILS
    from racelab.sim import scenario as SC

    _, _, fields = base
    by = {f.path: f for f in fields}
    assert by["boats[0].crew.tailer"].choices == SC.TAILER_KINDS == S.TAILER_KINDS
    for key, lo, hi in ((k, *SC.SAIL_TRIM_RANGES[k]) for k in SC.SAIL_TRIM_RANGES):
        f = by[f"boats[2].crew.sails[1].{key}"]
        assert (f.lo, f.hi, f.lo_open, f.hi_open, f.optional) == (lo, hi, False, False, True), key
    a = by["boats[0].crew.sails[0].area_m2"]
    assert (a.lo, a.hi, a.lo_open, a.hi_open, a.unit) == (0.0, 5000.0, True, False, "m2")
    assert by["boats[0].crew.sails[0].name"].kind == "str"
    assert "boats[0].crew.sails[2].name" not in by          # iacc's plans have two sails each
    d = by["boats[0].crew.dual_plan"]
    assert d.kind == "int" and (d.lo, d.hi) == (0, 2) and "0 = upwind, 1 = downwind" in d.label  # yd41 has 3 plans
    assert S.DUAL_MAX_SAILS == DUAL_MAX_SAILS
    assert set(SC.SAIL_KEYS) == {"name", "area_m2", *SC.SAIL_TRIM_RANGES}


def test_a_dual_crew_round_trips_and_the_saved_toml_runs(base, tmp_path):
    import dataclasses
    import math

    sc, ya, fields = base
    new_sc, new_ya, err = S.apply_values(sc, ya, fields, _dual_values())
    assert not err, err
    crew = new_sc["boats"][1]["crew"]
    assert crew["tailer"] == "dual" and not {"reef", "flat", "twist_paper"} & set(crew)
    assert crew["sails"] == [{"name": "main", "reef": 0.9, "flat": 0.8, "twist_paper": 0.95},
                             {"name": "genoa", "area_m2": 300.0, "flat": 0.9}]
    assert S.validate(new_sc, new_ya) == []
    assert "sails" not in new_sc["boats"][0].get("crew", {})      # empty slots write no table
    path = S.save_scenario(new_sc, new_ya, ya, tmp_path, "dual_edit")
    text = path.read_text()
    assert text.count("[[boats.crew.sails]]") == 2
    assert tomllib.loads(text)["boats"][1]["crew"] == crew
    # the real loader accepts it, and the race runs (both engines)
    from racelab.sim.run import run
    from racelab.sim.scenario import load_scenario

    loaded = load_scenario(path)
    c = loaded.boats[1].crew
    assert c.tailer == "dual" and c.dual.plan == 0
    main, genoa = c.dual.sails

    def const(surface):                           # a number in the file is a constant TrimSurface
        assert len(surface.awa) == len(surface.aws) == 1
        return surface.values[0][0]

    assert (main.name, *map(const, (main.reef, main.flat, main.twist_paper))) == ("main", 0.9, 0.8, 0.95)
    assert main.area == pytest.approx(ya["iacc"]["rig"]["sails"][0]["area"])     # the yacht's main
    assert (genoa.name, genoa.area, *map(const, (genoa.reef, genoa.flat, genoa.twist_paper))) == \
        ("genoa", 300.0, 1.0, 0.9, 1.0)
    assert loaded.boats[0].crew.tailer == "vpp" and loaded.boats[2].crew.dual is None
    short = dataclasses.replace(loaded, t_max=10.0)
    for engine in ("fleet", "reference"):
        res = run(short, engine=engine)
        assert res.log.aborted is None and math.isfinite(float(res.log.states[-1, 1, 0]))
    # loading the saved file back into the form shows the sails (and keeps them on a save without edits)
    again = tomllib.loads(text)
    f2 = S.scenario_fields(again, ya)
    assert S.get_path(again, "boats[1].crew.sails[1].area_m2") == 300.0
    shown = {f.path: S.get_path(again, f.path) for f in f2 if not f.path.startswith("yachts.")}
    same, _, err2 = S.apply_values(again, ya, f2, {k: v for k, v in shown.items() if v is not None})
    assert not err2 and same["boats"][1]["crew"] == crew


@pytest.mark.parametrize("extra, message", [
    ({"boats[1].crew.reef": 0.9}, 'boats[1].crew.reef: is not used with tailer = "dual"'),
    ({"boats[1].crew.sails[0].name": None, "boats[1].crew.sails[0].reef": None, "boats[1].crew.sails[0].flat": None,
      "boats[1].crew.sails[0].twist_paper": None, "boats[1].crew.sails[1].name": None,
      "boats[1].crew.sails[1].area_m2": None, "boats[1].crew.sails[1].flat": None},
     'boats[1].crew.sails: is required with tailer = "dual"'),
    ({"boats[1].crew.sails[0].name": None}, "boats[1].crew.sails[0].name: is required"),
    ({"boats[1].crew.sails[1].name": "main"}, "boats[1].crew.sails[1].name: sail 'main' is given twice"),
    ({"boats[1].crew.sails[1].name": "spinnaker"}, "the yacht's sail 'spinnaker' is not in sail plan 0"),
    ({"boats[1].crew.sails[1].name": "code0", "boats[1].crew.sails[1].area_m2": None},
     "boats[1].crew.sails[1].area_m2: is required: the yacht has no sail named 'code0'"),
    ({"boats[1].crew.dual_plan": 2}, "boats[1].crew.dual_plan: expected a sail plan index [0, 1]"),
    ({"boats[1].crew.sails[0].reef": 0.2}, "boats[1].crew.sails[0].reef: 0.2 is outside the allowed range [0.3, 1]"),
    ({"boats[1].crew.sails[1].area_m2": 0}, "boats[1].crew.sails[1].area_m2: 0 is outside the allowed range (0, 5000] m2"),
    ({"boats[1].crew.tailer": "fixed", "boats[1].crew.reef": 0.9},
     "boats[1].crew.sails: is only used with tailer = \"dual\" (the crew's tailer is 'fixed')"),
])
def test_dual_crew_mistakes_name_the_field(base, tmp_path, extra, message):
    """Each refusal of racelab.sim.scenario for a dual crew is caught on the form, naming the field; the
    loader refuses the same file."""
    sc, ya, fields = base
    new_sc, new_ya, err = S.apply_values(sc, ya, fields, _dual_values(**extra))
    assert any(message in e for e in err), err
    if "outside the allowed range" in message:
        return                                    # the form refused the value: it is not in the scenario
    from racelab.errors import ConfigError
    from racelab.sim.scenario import load_scenario

    with pytest.raises(ConfigError):
        load_scenario(S.save_scenario(new_sc, new_ya, ya, tmp_path, "bad_dual"))


def test_set_path_adds_and_skips_array_tables():
    d = {"boats": [{"crew": {}}]}
    S.set_path(d, "boats[0].crew.sails[1].name", "genoa")
    assert d["boats"][0]["crew"]["sails"] == [{}, {"name": "genoa"}]
    S.set_path(d, "boats[0].crew.sails[4].name", None)       # deleting what is not there changes nothing
    assert len(d["boats"][0]["crew"]["sails"]) == 2


# ---- every built-in scenario through the form; loader defaults; crew skill -------------------------
def _shown(sc, ya, fields):
    """The values the Set-up page puts in its inputs (callbacks.setup_form), as submitted unchanged."""
    return {f.path: S.field_value(f, sc, ya) for f in fields}


@pytest.mark.parametrize("name", sorted(builtin_scenarios()))
@pytest.mark.parametrize("how", ["unchanged", "defaults blank"])
def test_every_builtin_scenario_loads_into_the_form_and_saves_back_as_the_same_scenario(name, how, tmp_path):
    """A built-in scenario submitted unchanged (or with every field that shows the loader's default
    emptied: the key is then left out) is valid and
    saves back as the same Scenario (dataclass equality: boats, crews, yachts, wind, course, limits,
    ``end``). Test cases 1-3 have no ``end`` key: the form used to refuse them ("end: is required")."""
    import dataclasses

    from racelab.sim.scenario import load_scenario, scenario_from_dict

    sc = read_toml_resource(builtin_scenarios()[name])
    ya = {k: read_toml_resource(p) for k, p in builtin_yachts().items()}
    fields = S.scenario_fields(sc, ya)
    values = _shown(sc, ya, fields)
    if how == "defaults blank":
        values.update({f.path: None for f in fields if f.default is not None and values[f.path] == f.default})
    new_sc, new_ya, err = S.apply_values(sc, ya, fields, values)
    assert err == [] and S.validate(new_sc, new_ya) == []
    assert new_ya == ya                                   # no yacht edited: built-in names stay
    original = load_scenario(name)
    assert scenario_from_dict(tomllib.loads(S.to_toml(new_sc))) == original
    saved = load_scenario(S.save_scenario(new_sc, new_ya, ya, tmp_path, name))   # the Save button's file
    assert saved == original
    other_end = "abeam" if original.end == "finish" else "finish"
    assert saved != dataclasses.replace(original, end=other_end)          # the comparison sees `end`


def test_a_file_without_end_shows_the_loaders_default():
    from racelab.sim.scenario import load_scenario

    sc = read_toml_resource(builtin_scenarios()["test_case_1"])
    assert "end" not in sc and load_scenario("test_case_1").end == "finish"
    by = {f.path: f for f in S.scenario_fields(sc, {})}
    assert S.field_value(by["end"], sc, {}) == "finish" and by["end"].hint() == "one of finish, abeam; default finish"
    assert S.field_value(by["boats[0].crew.skill"], sc, {}) == 0.7
    assert S.field_value(by["boats[1].crew.reef"], sc, {}) == 0.9      # the file's own value wins
    assert S.field_value(by["boats[0].crew.reef"], sc, {}) is None     # no shown default: a dual crew may not have it


def test_the_setup_page_submitted_unchanged_is_valid_for_every_builtin_scenario(client_app):
    """Through the app's server, as the browser does it: render the form (setup_form callback), send
    every input's value back with Check (setup_action)."""
    for name in builtin_scenarios():
        r = _post(client_app, "..setup-form.children...setup-name.value...setup-out.value..",
                  [{"id": "setup-form", "property": "children"}, {"id": "setup-name", "property": "value"},
                   {"id": "setup-out", "property": "value"}],
                  [{"id": "setup-scenario", "property": "value", "value": name}])
        inputs = list(_setup_inputs(r.get_json()["response"]["setup-form"]["children"]))
        key = next(k for k in client_app.application.dash_app.callback_map if k.startswith("..setup-msg.children"))
        ids, vals = [i for i, _ in inputs], [v for _, v in inputs]
        outs = [dict(zip(("id", "property"), o.split(".", 1))) for o in key.strip(".").split("...")]
        r = _post(client_app, key, outs,
                  [{"id": "setup-check", "property": "n_clicks", "value": 1},
                   {"id": "setup-save", "property": "n_clicks", "value": 0},
                   {"id": "setup-run", "property": "n_clicks", "value": 0}],
                  [{"id": "setup-scenario", "property": "value", "value": name},
                   {"id": "setup-name", "property": "value", "value": f"{name}_edited"},
                   {"id": "setup-dir", "property": "value", "value": ""},
                   {"id": "setup-out", "property": "value", "value": ""},
                   [{"id": i, "property": "value", "value": v} for i, v in zip(ids, vals, strict=True)],
                   [{"id": i, "property": "id", "value": i} for i in ids]],
                  changed="setup-check.n_clicks")
        msg = r.get_json()["response"]["setup-msg"]["children"]
        assert msg.startswith("OK"), (name, msg)
        shown = {i["path"]: v for i, v in inputs}
        assert len(shown) > 40 and shown["end"] == ("abeam" if name == "table1" else "finish")


def _setup_inputs(tree):
    """(id, value) of every setup-field control in a rendered component tree (Dash's JSON)."""
    if isinstance(tree, list):
        for x in tree:
            yield from _setup_inputs(x)
    elif isinstance(tree, dict):
        props = tree.get("props", {})
        cid = props.get("id")
        if isinstance(cid, dict) and cid.get("type") == "setup-field":
            yield cid, props.get("value")
        yield from _setup_inputs(props.get("children"))


def _post(client, output, outputs, inputs, state=(), changed=None):
    body = {"output": output, "outputs": outputs, "inputs": list(inputs), "state": list(state),
            "changedPropIds": [changed or f"{inputs[0]['id']}.{inputs[0]['property']}"]}
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200, r.get_data(as_text=True)[:2000]
    return r


@pytest.fixture(scope="module")
def client_app(tmp_path_factory):
    from racelab.dashboard.app import create_app

    root = tmp_path_factory.mktemp("rec")
    app = create_app([str(root)], scenario_dir=str(root / "scenarios"))
    client = app.server.test_client()
    client.application.dash_app = app
    return client


@pytest.mark.parametrize("value, ok", [(0, True), (0.35, True), (1, True), (-0.1, False), (1.1, False)])
def test_crew_skill_has_the_loaders_range(base, tmp_path, value, ok):
    """``boats[i].crew.skill`` (fleet-tactics skill, docs/fleet.md): [0, 1] as racelab.sim.scenario,
    default 0.7 as CrewSpec; the form refuses what the loader refuses and names the field."""
    from racelab.errors import ConfigError
    from racelab.sim.race import CrewSpec
    from racelab.sim.scenario import load_scenario

    sc, ya, fields = base
    f = {f.path: f for f in fields}["boats[2].crew.skill"]
    assert (f.lo, f.hi, f.lo_open, f.hi_open, f.optional, f.default) == (0.0, 1.0, False, False, True, CrewSpec().skill)
    new_sc, new_ya, err = S.apply_values(sc, ya, fields, {"boats[2].crew.skill": value})
    if ok:
        assert err == []
        loaded = load_scenario(S.save_scenario(new_sc, new_ya, ya, tmp_path, "skill"))
        assert loaded.boats[2].crew.skill == value and loaded.boats[0].crew.skill == CrewSpec().skill
        return
    assert err == [f"boats[2].crew.skill: {value:g} is outside the allowed range [0, 1]"]
    bad = copy.deepcopy(sc)
    S.set_path(bad, "boats[2].crew.skill", value)
    with pytest.raises(ConfigError, match=r"boats\[2\]\.crew\.skill"):        # the loader refuses it too
        load_scenario(S.save_scenario(bad, ya, ya, tmp_path, "skill_bad"))
