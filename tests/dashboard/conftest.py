"""Fixtures of the dashboard tests: small recordings made once per session, and headless Chromium.

Browser tests (marked ``gui``) use dash[testing]'s ``dash_duo`` with the system Chromium and
chromedriver: SE_OFFLINE stops Selenium's driver manager from downloading anything, and the
``--headless`` option is switched on here so that a plain ``pytest`` works.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

os.environ.setdefault("SE_OFFLINE", "true")
os.environ.setdefault("DASH_TEST_CHROMEPATH", "/usr/bin/chromium")
os.environ.setdefault("BROWSER_PATH", "/usr/bin/chromium")

SHOTS = os.environ.get("RACELAB_DASH_SHOTS", "/tmp/dash_shots")


def pytest_configure(config):
    if hasattr(config.option, "headless"):
        config.option.headless = True


def write_tables(tables: dict, folder) -> None:
    """Write recording tables (DataFrames with the schema's columns) as racelab Parquet files."""
    from racelab.record.schema import SCHEMAS

    folder.mkdir(parents=True, exist_ok=True)
    for name, df in tables.items():
        tab = pa.Table.from_pandas(df[SCHEMAS[name].names], schema=SCHEMAS[name], preserve_index=False)
        pq.write_table(tab, folder / f"{name}.parquet")


def with_human(tables: dict, boat: str = "A") -> dict:
    """The race with ``boat``'s navigator decisions relabelled as a person's, each followed by a shadow
    verdict (agree on the first, disagree on the second ...), and one human 'awa_ref' decision."""
    t = {k: v.copy() for k, v in tables.items()}
    ev = t["events"].copy()
    run_id = ev["run_id"].iloc[0]
    mask = (ev["boat_id"] == boat) & (ev["who"] == "navigator") & (ev["kind"] == "tack")
    ev.loc[mask, "who"] = "human"
    rows = []
    seq = int(ev["seq"].max()) + 1
    bi = int(t["meta"].loc[t["meta"]["boat_id"] == boat, "boat_index"].iloc[0])
    human = ev[mask]
    for k, (_, r) in enumerate(human.iterrows()):
        agree = 1 if k % 2 == 0 else 0
        rows.append({"run_id": run_id, "seq": seq, "time_s": r["time_s"], "boat_index": bi, "boat_id": boat,
                     "who": "shadow", "kind": "shadow", "detail": "shadow verdict",
                     "values_json": json.dumps({"agree": agree, "header": 0.05, "human_seq": int(r["seq"]), "rule": 2.0,
                                                "would_tack": agree})})
        seq += 1
    t_awa = 50.0
    rows.append({"run_id": run_id, "seq": seq, "time_s": t_awa, "boat_index": bi, "boat_id": boat, "who": "human",
                 "kind": "awa_ref", "detail": "human: awa_ref 24 deg", "values_json": json.dumps({"awa_ref": 0.42})})
    rows.append({"run_id": run_id, "seq": seq + 1, "time_s": t_awa, "boat_index": bi, "boat_id": boat, "who": "shadow",
                 "kind": "shadow", "detail": "shadow verdict",
                 "values_json": json.dumps({"agree": 1, "header": 0.0, "human_seq": seq, "rule": 0.0, "would_tack": 0})})
    ev = pd.concat([ev, pd.DataFrame(rows)], ignore_index=True).sort_values(["time_s", "seq"], kind="stable")
    t["events"] = ev.reset_index(drop=True).astype({"seq": "int64", "boat_index": "int32"})
    return t


@pytest.fixture(scope="session")
def race_tables():
    """A 400 s, 3-boat Test case 1 race (a couple of tacks per boat) as recording tables."""
    from racelab.record import race_tables as tables_of
    from racelab.sim.race import run_race
    from racelab.sim.scenario import load_scenario

    sc = dataclasses.replace(load_scenario("test_case_1"), t_max=400.0)
    return tables_of(run_race(sc), run_id="tc1-short")


@pytest.fixture(scope="session")
def person_tables(tmp_path_factory):
    """The same 400 s race with a person at A's helm, replayed from an input log (racelab.helm): real
    'human' decisions, the shadow navigator's verdicts and its own tack decisions."""
    from racelab.helm.inputs import navigators_from_inputs
    from racelab.record import race_tables as tables_of
    from racelab.sim.race import run_race
    from racelab.sim.scenario import load_scenario

    log = tmp_path_factory.mktemp("inputs") / "inputs_A.csv"
    log.write_text("# racelab input log v1\n# scenario=test_case_1 boat=A seed=0 dt_s=0.2 control_dt_s=0.2\n"
                   "time_s,action,value\n120.0,tack,0\n240.4,awa_ref,1\n300.0,tack,0\n")
    sc = dataclasses.replace(load_scenario("test_case_1"), t_max=400.0)
    return tables_of(run_race(sc, navigators=navigators_from_inputs({"A": str(log)}, sc)), run_id="tc1-person")


@pytest.fixture(scope="session")
def recordings(tmp_path_factory, race_tables, person_tables):
    """A recordings folder: the short race, the same race with A's decisions relabelled human (+ shadow
    verdicts), a real person's race (input-log replay), a truncated race, a foreign Parquet folder, a
    stray file, and a sweep table."""
    root = tmp_path_factory.mktemp("recordings")
    write_tables(race_tables, root / "tc1-short")
    human = with_human(race_tables)
    for k in human:
        human[k] = human[k].assign(run_id="tc1-human")
    write_tables(human, root / "tc1-human")
    write_tables(person_tables, root / "tc1-person")
    # truncated: the states file cut in half
    bad = root / "tc1-truncated"
    shutil.copytree(root / "tc1-short", bad)
    data = (bad / "states.parquet").read_bytes()
    (bad / "states.parquet").write_bytes(data[: len(data) // 2])
    # foreign: a Parquet folder that is not a racelab recording
    foreign = root / "foreign"
    foreign.mkdir()
    pq.write_table(pa.table({"a": [1, 2]}), foreign / "meta.parquet")
    (root / "notes.dat").write_text("not a race")
    # a sweep: RT(r, f)
    rows = [{"reef": r, "flat": f, "seed": s, "race_time_s": 600 + 100 * (1 - r) + 50 * (1 - f) + s}
            for r in (0.6, 0.8, 1.0) for f in (0.4, 0.7, 1.0) for s in (0, 1)]
    pd.DataFrame(rows).to_parquet(root / "sweep.parquet")
    return root


#: the marks of a browser test module: ``gui``, skipped without Debian's chromium and chromium-driver
GUI = [pytest.mark.gui, pytest.mark.skipif(
    shutil.which("chromedriver") is None or not os.path.exists(os.environ.get("DASH_TEST_CHROMEPATH", "/usr/bin/chromium")),
    reason="needs Debian's chromium and chromium-driver (.ci/run installs them)")]


@pytest.fixture
def duo(dash_duo, recordings):
    """The dashboard on the test recordings, served to a 1500 x 1100 headless Chromium."""
    from racelab.dashboard.app import create_app

    app = create_app([str(recordings)], scenario_dir=str(recordings / "scenarios"))
    dash_duo.start_server(app)
    dash_duo.driver.set_window_size(1500, 1100)
    return dash_duo
