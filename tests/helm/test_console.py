"""The helm console, headless (SDL dummy driver): keys and joystick -> actions -> the boat; session; recording."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

pygame = pytest.importorskip("pygame")

from racelab.errors import ConfigError  # noqa: E402
from racelab.helm.console import CAMERAS, HelmConsole, InputMapper, check_camera_limits  # noqa: E402
from racelab.helm.inputs import human_navigator, navigators_from_inputs, read_input_log  # noqa: E402
from racelab.helm.session import HelmSession, last_wind, sail  # noqa: E402
from racelab.physics.dynamics import S  # noqa: E402
from racelab.sim.race import run_race  # noqa: E402
from racelab.sim.scenario import load_scenario  # noqa: E402


def _key(k):
    return pygame.event.Event(pygame.KEYDOWN, key=k, mod=0, unicode="", scancode=0)


def _short(t_max=80.0):
    return dataclasses.replace(load_scenario("test_case_1"), t_max=t_max)


# ---- the mapping ----------------------------------------------------------------------------------
@pytest.mark.parametrize("key, mode, expected", [
    ("K_SPACE", "awa", [("tack", 0.0)]),
    ("K_t", "awa", [("tack", 0.0)]),
    ("K_LEFT", "awa", [("steer", -1.0)]),
    ("K_RIGHT", "heading", [("steer", 1.0)]),
    ("K_DOWN", "awa", [("awa_ref", 1.0)]),
    ("K_UP", "awa", [("awa_ref", -1.0)]),
    ("K_m", "awa", [("mode", 1.0)]),
    ("K_m", "heading", [("mode", 0.0)]),
    ("K_p", "awa", [("pause", 1.0)]),
    ("K_3", "awa", [("camera", 2.0)]),
    ("K_a", "awa", []),
])
def test_keys_map_to_actions(key, mode, expected):
    m = InputMapper(cam_min=50, cam_max=5000, mode_now=lambda: mode)
    assert m.handle(_key(getattr(pygame, key))) == expected
    assert not m.quit


@pytest.mark.parametrize("key", ["K_ESCAPE", "K_q"])
def test_escape_and_q_end_the_race(key):
    m = InputMapper()
    assert m.handle(_key(getattr(pygame, key))) == [] and m.quit
    m2 = InputMapper()
    m2.handle(pygame.event.Event(pygame.QUIT))
    assert m2.quit


def test_zoom_stays_within_the_camera_limits():
    m = InputMapper(cam_min=100, cam_max=400, distance=200)
    for _ in range(20):
        out = m.handle(_key(pygame.K_MINUS))
    assert m.distance == 400 and out == [("zoom", 400.0)]
    for _ in range(20):
        m.handle(_key(pygame.K_EQUALS))
    assert m.distance == 100
    assert m.handle(pygame.event.Event(pygame.MOUSEWHEEL, x=0, y=-1, flipped=False)) == [("zoom", 125.0)]


def test_pause_toggles():
    m = InputMapper()
    assert m.handle(_key(pygame.K_p)) == [("pause", 1.0)] and m.paused
    assert m.handle(_key(pygame.K_p)) == [("pause", 0.0)] and not m.paused


@pytest.mark.parametrize("button, expected", [(0, [("tack", 0.0)]), (1, [("mode", 1.0)]), (2, [("steer", -1.0)]),
                                              (3, [("steer", 1.0)]), (4, [("camera", 1.0)]), (7, [("pause", 1.0)]),
                                              (9, [])])
def test_joystick_buttons(button, expected):
    m = InputMapper()
    assert m.handle(pygame.event.Event(pygame.JOYBUTTONDOWN, button=button, joy=0, instance_id=0)) == expected


def test_joystick_hat_and_stick_zoom():
    m = InputMapper(cam_min=100, cam_max=10000)
    hat = pygame.JOYHATMOTION
    assert m.handle(pygame.event.Event(hat, value=(1, 0), hat=0, joy=0, instance_id=0)) == [("steer", 1.0)]
    assert m.handle(pygame.event.Event(hat, value=(0, -1), hat=0, joy=0, instance_id=0)) == [("camera", float(len(CAMERAS) - 1))]
    ax = pygame.JOYAXISMOTION
    assert m.handle(pygame.event.Event(ax, axis=1, value=-1.0, joy=0, instance_id=0)) == [("zoom", 100.0)]   # forward: in
    assert m.handle(pygame.event.Event(ax, axis=1, value=1.0, joy=0, instance_id=0)) == [("zoom", 10000.0)]  # back: out
    assert m.handle(pygame.event.Event(ax, axis=1, value=0.0, joy=0, instance_id=0)) == [("zoom", 1000.0)]
    assert m.handle(pygame.event.Event(ax, axis=0, value=0.5, joy=0, instance_id=0)) == []


@pytest.mark.parametrize("lo, hi, field", [(5, 100, "--camera-min-distance"), (50, 30000, "--camera-max-distance"),
                                           (500, 100, "--camera-max-distance"), (math.nan, 100, "--camera-min-distance")])
def test_camera_limits_are_checked(lo, hi, field):
    with pytest.raises(ConfigError) as exc:
        check_camera_limits(lo, hi)
    assert exc.value.field == field and "m" in exc.value.detail


# ---- the console in a race ------------------------------------------------------------------------
@pytest.fixture(scope="module")
def console_race():
    """A race with synthetic input: Space at step 100 (t = 20 s), joystick button 3 at step 250, the
    '2' key (fleet camera) at step 300; the console drawn each step (dummy display)."""
    sc = _short(80.0)
    nav = human_navigator(sc, "A")
    con = HelmConsole(sc, "A", navigator=nav, size=(900, 600))
    session = HelmSession(nav, console=con, speed=None, fps=1e6)
    posts = {100: _key(pygame.K_SPACE), 250: pygame.event.Event(pygame.JOYBUTTONDOWN, button=3, joy=0, instance_id=0),
             300: _key(pygame.K_2)}

    def hook(t, step, x, controls, ev):
        if step in posts:
            pygame.event.post(posts[step])
        return session(t, step, x, controls, ev)

    res = run_race(sc, navigators={"A": nav}, on_step=hook)
    ins = con.instruments()
    con.close()
    return sc, nav, con, res, ins


def test_tack_key_makes_the_boat_tack_within_15_s(console_race):
    sc, nav, con, res, _ = console_race
    human = [e for e in res.events if e[1] == 0 and e[2] == "human"]
    assert [(round(e[0], 6), e[3]) for e in human] == [(20.2, "tack"), (50.2, "awa_ref"), (60.2, "camera")]
    starts = [e for e in res.events if e[1] == 0 and e[3] == "tack_start"]
    assert len(starts) == 1 and starts[0][0] == human[0][0]
    t = res.log.t
    twa = np.remainder(res.log.twd[:, 0] - res.log.states[:, 0, S.PSI] + np.pi, 2 * np.pi) - np.pi
    assert twa[np.searchsorted(t, 20.0)] > 0 and twa[np.searchsorted(t, 35.0)] < 0
    assert nav.actions[1].value == 1.0                     # stick right on port tack: bear away
    assert con.mapper.camera == 1 and con.frames == len(t)


def test_console_instruments(console_race):
    sc, nav, con, res, ins = console_race
    s = res.log.states[-1, 0]
    assert ins["boat_speed_kn"] == pytest.approx(s[S.U] / 0.514444)
    assert ins["heel_deg"] == pytest.approx(math.degrees(s[S.PHI]))
    assert ins["rudder_deg"] == pytest.approx(math.degrees(res.log.controls["delta"][-1, 0]))
    for k in ("vmg_kn", "awa_deg", "tws_kn", "twd_deg", "target_speed_kn", "target_vmg_kn", "lead_m", "leverage_m"):
        assert math.isfinite(ins[k]), k
    assert 5.0 < ins["target_speed_kn"] < 15.0 and 8.0 < ins["tws_kn"] < 12.0
    assert ins["rival"] in ("B", "C") and ins["leverage_m"] >= 0.0 and ins["mode"] == "awa"


def test_the_console_race_replays_from_its_input_log(console_race, tmp_path):
    from racelab.helm.inputs import write_input_log

    sc, nav, con, res, _ = console_race
    p = write_input_log(tmp_path / "inputs_A.csv", nav.actions, {"scenario": sc.name, "boat": "A"})
    navs = navigators_from_inputs({"A": p}, sc)
    replay = run_race(sc, navigators=navs)
    assert np.array_equal(res.log.states, replay.log.states, equal_nan=True)
    assert res.events == replay.events


def test_closing_the_window_stops_the_race():
    sc = _short(60.0)
    nav = human_navigator(sc, "A")
    con = HelmConsole(sc, "A", navigator=nav, size=(600, 400))
    session = HelmSession(nav, console=con, speed=None)

    def hook(t, step, x, controls, ev):
        if step == 40:
            pygame.event.post(pygame.event.Event(pygame.QUIT))
        return session(t, step, x, controls, ev)

    res = run_race(sc, navigators={"A": nav}, on_step=hook)
    con.close()
    assert res.log.aborted == "stopped by the caller" and res.log.t[-1] == pytest.approx(8.0)


def test_sail_records_the_race_the_input_log_and_the_jitter(tmp_path, monkeypatch):
    """The whole `racelab sail` path, paced at 100x for 30 s (no viewer); a key press on the way."""
    import racelab.helm.console as console

    real_poll = console.HelmConsole.poll
    state = {"n": 0}

    def poll(self):
        state["n"] += 1
        if state["n"] == 50:
            pygame.event.post(_key(pygame.K_DOWN))
        return real_poll(self)

    monkeypatch.setattr(console.HelmConsole, "poll", poll)
    out = sail(_short(30.0), "A", speed=100.0, viewer=None, out=tmp_path, size=(600, 400))
    folder = tmp_path / out["folder"].split("/")[-1]
    assert {p.name for p in folder.iterdir()} >= {"states.parquet", "events.parquet", "meta.parquet", "inputs_A.csv",
                                                  "helm.json"}
    assert (tmp_path / f"{folder.name}.rrd").is_file()
    acts, meta = read_input_log(folder / "inputs_A.csv")
    assert [a.action for a in acts] == ["awa_ref"] and meta["boat"] == "A" and meta["scenario"] == "test_case_1"
    h = json.loads((folder / "helm.json").read_text())
    assert h["jitter"]["steps"] == 151 and len(h["lateness_ms"]) == 151 and h["speed"] == 100.0
    from racelab.record import read_race
    ev = read_race(folder)["events"]
    assert (ev["who"] == "human").sum() == 1 and (ev["who"] == "shadow").sum() == 1
    replay = run_race(_short(30.0), navigators=navigators_from_inputs({"A": folder / "inputs_A.csv"}, _short(30.0)))
    assert np.array_equal(out["result"].log.states, replay.log.states, equal_nan=True)


def test_sail_checks_its_options(tmp_path):
    with pytest.raises(ConfigError, match=r"--speed.*\[0.1, 100\]"):
        sail(_short(10.0), "A", speed=0.0, viewer=None, out=tmp_path)
    with pytest.raises(ConfigError, match="--helm.*no boat named 'Z'"):
        sail(_short(10.0), "Z", viewer=None, out=tmp_path)
    with pytest.raises(ConfigError, match="--camera-max-distance"):
        sail(_short(10.0), "A", cam_min=100, cam_max=50, viewer=None, out=tmp_path)


def test_ctrl_c_mid_race_still_records_what_ran(tmp_path, monkeypatch):
    import racelab.helm.console as console

    real_poll = console.HelmConsole.poll
    state = {"n": 0}

    def poll(self):
        state["n"] += 1
        if state["n"] == 10:
            pygame.event.post(_key(pygame.K_SPACE))
        if state["n"] == 30:
            raise KeyboardInterrupt
        return real_poll(self)

    monkeypatch.setattr(console.HelmConsole, "poll", poll)
    out = sail(_short(60.0), "A", speed=100.0, viewer=None, out=tmp_path, size=(600, 400))
    assert out["aborted"] == "interrupted (Ctrl-C)"
    folder = tmp_path / out["folder"].split("/")[-1]
    from racelab.record import read_race
    meta = read_race(folder)["meta"]
    assert not meta["complete"].any()
    acts, _ = read_input_log(folder / "inputs_A.csv")
    assert [a.action for a in acts] == ["tack"]
    assert json.loads((folder / "helm.json").read_text())["jitter"]["steps"] == 30   # the 30th step was paced, then interrupted


def test_the_sail_command(tmp_path):
    """`racelab sail FILE --helm A --speed 100 --no-viewer` through its argparse handler."""
    import argparse
    from pathlib import Path

    from racelab.helm.cli import register

    src = Path(__file__).parents[2] / "src/racelab/sim/scenarios/test_case_1.toml"
    toml = tmp_path / "short.toml"
    toml.write_text(src.read_text().replace("t_max_s = 3600", "t_max_s = 6"))
    ap = argparse.ArgumentParser()
    register(ap.add_subparsers(dest="cmd"))
    args = ap.parse_args(["sail", str(toml), "--helm", "A", "--speed", "100", "--no-viewer", "--out", str(tmp_path / "rec")])
    assert args.func(args) == 0
    (folder,) = [p for p in (tmp_path / "rec").iterdir() if p.is_dir()]
    assert (folder / "inputs_A.csv").read_text().startswith("# racelab input log v1")


def test_viewer_viewpoint_key_cycles_only_with_a_viewer():
    assert InputMapper().handle(_key(pygame.K_v)) == []                 # no live viewer: nothing to switch
    m = InputMapper(n_views=3)
    assert [m.handle(_key(pygame.K_v)) for _ in range(3)] == [[("view", 1.0)], [("view", 2.0)], [("view", 0.0)]]
    assert m.handle(pygame.event.Event(pygame.JOYBUTTONDOWN, button=5, joy=0, instance_id=0)) == [("view", 1.0)]


def test_the_session_switches_the_live_viewpoint():
    class FakeLive:
        view = 0
        rows = 0

        def set_view(self, k):
            self.view = k

        def log_step(self, *a, **k):
            self.rows += 1

    sc = _short(10.0)
    nav = human_navigator(sc, "A")
    con = HelmConsole(sc, "A", navigator=nav, size=(600, 400), views=("orbit", "chase", "beam"))
    live = FakeLive()
    session = HelmSession(nav, console=con, live=live, speed=None)

    def hook(t, step, x, controls, ev):
        if step in (5, 6):
            pygame.event.post(_key(pygame.K_v))
        return session(t, step, x, controls, ev)

    res = run_race(sc, navigators={"A": nav}, on_step=hook)
    con.close()
    assert live.view == 2 and live.rows == len(res.log.t)
    assert [e[3] for e in res.events if e[2] == "human"] == ["view", "view"]


def test_a_fast_session_streams_fewer_rows_but_every_event():
    """At 50x the live stream is decimated to ~20 rows a second of wall time; no event is lost."""
    class FakeLive:
        view = 0

        def __init__(self):
            self.rows, self.events, self.winds = 0, [], 0

        def set_view(self, k):
            self.view = k

        def log_step(self, t, step, x, controls, events, obs=None, wind=None):
            self.rows += 1
            self.events += list(events)
            self.winds += wind is not None

    sc = _short(20.0)
    nav = human_navigator(sc, "A", [(5.0, "tack", 0)])
    live = FakeLive()
    session = HelmSession(nav, live=live, speed=50.0)
    res = run_race(sc, navigators={"A": nav}, on_step=session)
    lg = res.log
    session.flush_stream(float(lg.t[-1]), len(lg.t) - 1, lg.states[-1], {k: v[-1] for k, v in lg.controls.items()},
                         wind=last_wind(lg))
    assert live.rows < len(lg.t) / 2 and live.events == res.events
    assert live.winds == live.rows                # the engine hands the session every boat's wind


@pytest.mark.parametrize("engine", ["fleet", "reference"])
def test_the_session_streams_every_boats_wind(tmp_path, engine):
    """A person's race through HelmSession into a memory LiveStream, decimated (50x): every boat's
    AWA/TWS/TWD plots at the streamed steps equal the race log's at those steps."""
    pytest.importorskip("rerun")
    from rerun.chunk import RrdReader

    from racelab.record.live import LiveStream
    from racelab.record.rerun_rec import KNOT
    from racelab.sim.run import run

    sc = _short(20.0)
    nav = human_navigator(sc, "A", [(5.0, "tack", 0)])
    live = LiveStream(sc, mode="memory", human="A")
    session = HelmSession(nav, live=live, speed=50.0)
    res = run(sc, engine=engine, navigators={"A": nav}, on_step=session)
    lg = res.log
    session.flush_stream(float(lg.t[-1]), len(lg.t) - 1, lg.states[-1], {k: v[-1] for k, v in lg.controls.items()},
                         wind=last_wind(lg))
    live.close()
    path = tmp_path / "live.rrd"
    path.write_bytes(live.drain())
    got: dict = {}
    for chunk in RrdReader(path).store().stream():
        rb = chunk.to_record_batch()
        ent = str(chunk.entity_path).lstrip("/")
        if ent.startswith("race/plots/") and "step" in rb.schema.names and "Scalars:scalars" in rb.schema.names:
            steps = rb.column("step").to_pylist()
            vals = [float(np.ravel(v)[0]) for v in rb.column("Scalars:scalars").to_pylist()]
            got.setdefault(ent, {}).update(zip(steps, vals))
    for i, b in enumerate(("A", "B", "C")):
        want = {"awa": (np.degrees(lg.awa[:, i]) + 180.0) % 360.0 - 180.0, "tws": lg.tws[:, i] / KNOT,
                "twd": np.degrees(lg.twd[:, i]) % 360.0}
        for q, w in want.items():
            rows = got[f"race/plots/{q}/{b}"]
            assert 2 <= len(rows) == len(got[f"race/plots/speed/{b}"]) < len(lg.t), (b, q)
            k = np.array(sorted(rows))
            np.testing.assert_allclose([rows[j] for j in k], w[k], rtol=0, atol=1e-12, err_msg=f"{b} {q}")
