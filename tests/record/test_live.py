"""Live streaming to Rerun: a memory sink read back (entities, one row per step, events) and a gRPC server."""

from __future__ import annotations

import dataclasses
import socket
from collections import defaultdict

import numpy as np
import pytest

rr = pytest.importorskip("rerun")
from rerun.chunk import RrdReader  # noqa: E402

from racelab.crew.human import HumanNavigator  # noqa: E402
from racelab.crew.navigator import NavigatorParams  # noqa: E402
from racelab.errors import ConfigError  # noqa: E402
from racelab.record.live import LiveStream  # noqa: E402
from racelab.record.rerun_rec import entity_paths  # noqa: E402
from racelab.sim.race import run_race  # noqa: E402
from racelab.sim.scenario import load_scenario  # noqa: E402


@pytest.fixture(autouse=True)
def _strict():
    rr.set_strict_mode(True)
    yield
    rr.set_strict_mode(False)




def test_memory_sink_gets_every_step_and_the_events(tmp_path):
    sc = dataclasses.replace(load_scenario("test_case_1"), t_max=20.0)
    nav = HumanNavigator([(10.0, "tack", 0)], shadow=NavigatorParams())
    live = LiveStream(sc, mode="memory", human="A")

    def on_step(t, step, x, controls, ev):
        live.log_step(t, step, x, controls, ev, obs=nav.last_ctx)

    res = run_race(sc, navigators={"A": nav}, on_step=on_step)
    live.close()
    path = tmp_path / "live.rrd"
    path.write_bytes(live.drain())
    rows = defaultdict(int)
    times = defaultdict(list)
    texts = []
    for chunk in RrdReader(path).store().stream():
        rb = chunk.to_record_batch()
        ent = str(chunk.entity_path).lstrip("/")
        if "sim_time" not in rb.schema.names:
            continue
        rows[ent] += rb.num_rows
        times[ent] += [td.total_seconds() for td in rb.column("sim_time").to_pandas()]
        if ent == "race/log/A":
            texts += [x for row in rb.column("TextLog:text").to_pylist() for x in (row if isinstance(row, list) else [row])]
    n = len(res.log.t)
    for b in ("A", "B", "C"):
        e = entity_paths(b)
        assert rows[e["pose"]] == n and rows[e["rudder"]] == n and rows[e["track"]] == n - 1
        assert rows[e["plot:speed"]] == n and rows[e["plot:heel"]] == n
        np.testing.assert_allclose(sorted(times[e["pose"]]), res.log.t, atol=1e-6)
    for q in ("awa", "tws", "twd", "vmg"):
        assert rows[entity_paths("A")[f"plot:{q}"]] == n      # from the person's observation
    assert any(t.startswith("[human] tack") for t in texts) and any(t.startswith("[shadow] shadow") for t in texts)


def test_serve_grpc_gives_a_url():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    sc = dataclasses.replace(load_scenario("test_case_1"), t_max=1.0)
    live = LiveStream(sc, mode="serve", port=port, human="A")
    try:
        assert live.url and str(port) in live.url
        res = run_race(sc, on_step=lambda t, step, x, c, ev: live.log_step(t, step, x, c, ev))
        assert live.rows == len(res.log.t)
    finally:
        live.close()


def test_bad_mode():
    with pytest.raises(ConfigError, match="--viewer.*spawn, serve, memory"):
        LiveStream(load_scenario("test_case_1"), mode="window")


def test_viewpoints_follow_the_boat_and_can_be_switched(tmp_path):
    from racelab.record.live import VIEWS
    from racelab.record.rerun_rec import camera_path

    sc = dataclasses.replace(load_scenario("test_case_1"), t_max=2.0)
    live = LiveStream(sc, mode="memory", human="A")
    res = run_race(sc, on_step=lambda t, step, x, c, ev: live.log_step(t, step, x, c, ev))
    assert live.set_view(1) == VIEWS[1] == "chase" and live.view == 1
    assert live.set_view(len(VIEWS)) == "orbit"
    live.close()
    path = tmp_path / "live.rrd"
    path.write_bytes(live.drain())
    ents = defaultdict(int)
    for chunk in RrdReader(path).store().stream():
        ents[str(chunk.entity_path).lstrip("/")] += chunk.to_record_batch().num_rows
    assert ents["race/boats/A/follow"] >= len(res.log.t)
    assert camera_path("A", "chase") in ents and camera_path(None, "committee") in ents


def _scalars(path):
    """entity path -> (sim_time [s], Scalars values), sorted by time, for every temporal Scalars entity."""
    got = defaultdict(lambda: ([], []))
    for chunk in RrdReader(path).store().stream():
        rb = chunk.to_record_batch()
        if "sim_time" not in rb.schema.names or "Scalars:scalars" not in rb.schema.names:
            continue
        ent = str(chunk.entity_path).lstrip("/")
        got[ent][0].extend(td.total_seconds() for td in rb.column("sim_time").to_pandas())
        got[ent][1].extend(float(np.ravel(v)[0]) for v in rb.column("Scalars:scalars").to_pylist())
    out = {}
    for ent, (t, v) in got.items():
        k = np.argsort(t, kind="stable")
        out[ent] = (np.asarray(t)[k], np.asarray(v)[k])
    return out


@pytest.mark.parametrize("engine", ["fleet", "reference"])
def test_every_boats_wind_is_streamed_and_equals_the_logged_one(tmp_path, engine):
    """The engines hand a hook that declares ``wind`` every boat's wind; the live AWA/TWS/TWD/VMG/sheet
    plots of every boat then equal the race log's (and the replay's formulas: rerun_rec._send_race)."""
    from racelab.record.rerun_rec import KNOT, SHEET_LIMIT
    from racelab.physics.dynamics import S
    from racelab.sim.run import run

    sc = dataclasses.replace(load_scenario("test_case_1"), t_max=20.0)   # 3 boats, fleet interactions on
    live = LiveStream(sc, mode="memory", human="A")

    def on_step(t, step, x, controls, ev, wind):
        live.log_step(t, step, x, controls, ev, wind=wind)

    res = run(sc, engine=engine, on_step=on_step)
    live.close()
    path = tmp_path / "live.rrd"
    path.write_bytes(live.drain())
    data = _scalars(path)
    lg = res.log
    n = len(lg.t)
    rows = defaultdict(int)
    for chunk in RrdReader(path).store().stream():
        rb = chunk.to_record_batch()
        if "sim_time" in rb.schema.names:
            rows[str(chunk.entity_path).lstrip("/")] += rb.num_rows
    for i, b in enumerate(("A", "B", "C")):
        e = entity_paths(b)
        awa, tws, twd = lg.awa[:, i], lg.tws[:, i], lg.twd[:, i]
        psi, u, v = lg.states[:, i, S.PSI], lg.states[:, i, S.U], lg.states[:, i, S.V]
        xdot, ydot = u * np.sin(psi) + v * np.cos(psi), u * np.cos(psi) - v * np.sin(psi)
        want = {"awa": (np.degrees(awa) + 180.0) % 360.0 - 180.0, "tws": tws / KNOT, "twd": np.degrees(twd) % 360.0,
                "vmg": (xdot * np.sin(twd) + ydot * np.cos(twd)) / KNOT,
                "sheet": np.degrees(-np.clip(awa / 2, -SHEET_LIMIT, SHEET_LIMIT))}
        for q, w in want.items():
            t_, got = data[e[f"plot:{q}"]]
            np.testing.assert_allclose(t_, lg.t, atol=1e-6, err_msg=f"{b} {q}")
            # the same float64 arithmetic but vmg (u cos twa + v sin twa == the replay's
            # xdot sin twd + ydot cos twd to round-off: 1e-9 kn is far below any display)
            np.testing.assert_allclose(got, w, rtol=0, atol=1e-9 if q == "vmg" else 1e-12, err_msg=f"{b} {q}")
        for sail in ("main", "jib"):
            assert rows[f"race/boats/{b}/yacht/{sail}"] == n


def test_without_wind_the_persons_boat_still_gets_its_observation(tmp_path):
    """An older caller (no ``wind``): the person's boat's wind plots from ``obs``, none for the others."""
    sc = dataclasses.replace(load_scenario("test_case_1"), t_max=4.0)
    nav = HumanNavigator([], shadow=False)
    live = LiveStream(sc, mode="memory", human="A")
    res = run_race(sc, navigators={"A": nav},
                   on_step=lambda t, step, x, c, ev: live.log_step(t, step, x, c, ev, obs=nav.last_ctx))
    live.close()
    path = tmp_path / "live.rrd"
    path.write_bytes(live.drain())
    data = _scalars(path)
    assert len(data["race/plots/awa/A"][1]) == len(res.log.t)
    assert "race/plots/awa/B" not in data and "race/plots/tws/C" not in data


# ---- the replay's per-boat entities, live: wind arrow, laylines, target speed, AWA setpoint, crew lanes
def _rows(path):
    """entity path -> [(sim_time [s], {component: first instance})], temporal rows in logged order
    (stable-sorted by time), and entity path -> {component: value} of its static rows."""
    rows, static = defaultdict(list), defaultdict(dict)
    for chunk in RrdReader(path).store().stream():
        rb = chunk.to_record_batch()
        ent = str(chunk.entity_path).lstrip("/")
        comps = [c for c in rb.schema.names if ":" in c]
        if "sim_time" not in rb.schema.names:
            for c in comps:
                static[ent][c] = rb.column(c).to_pylist()[-1]
            continue
        ts = [td.total_seconds() for td in rb.column("sim_time").to_pandas()]
        cols = {c: rb.column(c).to_pylist() for c in comps}
        for k, tt in enumerate(ts):
            rows[ent].append((tt, {c: v[k][0] for c, v in cols.items() if v[k]}))
    for ent in rows:
        rows[ent].sort(key=lambda r: r[0])
    return rows, static


def _latest(rows, comp, t):
    """Latest-at: the component's value in the last row at or before ``t`` that has it (as the viewer)."""
    out = None
    for tt, vals in rows:
        if tt > t + 1e-9:
            break
        if comp in vals:
            out = vals[comp]
    return out


@pytest.fixture(scope="module")
def live_and_replay(tmp_path_factory):
    """Test case 1's fleet on a short windward-leeward course (0.08 NM, 1 lap, 160 s): marks rounded
    (new legs for the laylines), tacks and a direct-to-mark switch (AWA setpoint changes), a boat
    finished, streamed live with every boat's wind and written as the
    replay (write_rrd) from the same race."""
    from racelab.course import from_dict as course_from_dict
    from racelab.record.rerun_rec import write_rrd
    from racelab.sim.run import run

    rr.set_strict_mode(True)
    base = load_scenario("test_case_1")
    sc = dataclasses.replace(base, t_max=160.0, course=course_from_dict(
        {"kind": "windward_leeward", "length_nm": 0.08, "laps": 1}, path="course"))
    live = LiveStream(sc, mode="memory", human="A")
    res = run(sc, engine="fleet", on_step=lambda t, step, x, c, ev, wind: live.log_step(t, step, x, c, ev, wind=wind))
    live.close()
    d = tmp_path_factory.mktemp("live")
    (d / "live.rrd").write_bytes(live.drain())
    write_rrd(res, d / "replay.rrd")
    rr.set_strict_mode(False)
    return res, _rows(d / "live.rrd"), _rows(d / "replay.rrd")


def test_the_race_exercises_legs_setpoints_and_a_finish(live_and_replay):
    """The comparisons below see leg changes, setpoint changes and a finish."""
    res, _, _ = live_and_replay
    ev = res.log.events
    assert len({int(e[1]) for e in ev if e[2] == "race" and e[3] == "mark"}) >= 2
    assert sum(1 for e in ev if e[2] == "helmsman" and "awa_ref" in (e[5] or {})) >= 4
    assert any(e[2] == "race" and e[3] == "finish" for e in ev)          # a boat finished (lanes: 'finish')


@pytest.mark.parametrize("part", ["wind", "laylines/starboard", "laylines/port", "yacht/rudder", "yacht/main",
                                  "yacht/jib"])
def test_live_transforms_equal_the_replays_at_every_step(live_and_replay, part):
    """``race/boats/{b}/wind`` (true-wind arrow), ``.../laylines/{side}`` (logged only when they
    change) and the pivoted parts (the rotation alone after the first row): what the viewer draws at
    each step (latest-at, per component) is the replay's row. Float32 storage: rtol 1e-6 (5 mm at 5 km)."""
    res, (live, _), (rep, _) = live_and_replay
    t = res.log.t
    for i, b in enumerate(("A", "B", "C")):
        ent = f"race/boats/{b}/{part}"
        ok = np.isfinite(res.log.states[:, i]).all(-1)
        assert len(rep[ent]) == len(t) and 0 < len(live[ent]) <= ok.sum()
        comps = ("Transform3D:translation", "Transform3D:quaternion") + \
            (("Transform3D:scale",) if part.startswith(("wind", "laylines")) else ())
        for k in np.flatnonzero(ok):
            tt, want = rep[ent][k]
            assert tt == pytest.approx(t[k], abs=1e-6)
            for c in comps:
                np.testing.assert_allclose(_latest(live[ent], c, tt), want[c], rtol=1e-6, atol=1e-6,
                                           err_msg=f"{ent} {c} t={tt}")
    if part.startswith("laylines"):        # a rounding moved them to the next target (leg from 'mark' events)
        targets = {tuple(v["Transform3D:translation"]) for _, v in live["race/boats/C/" + part]
                   if "Transform3D:translation" in v}
        assert len(targets) >= 2


def test_live_target_speed_equals_the_replays(live_and_replay):
    res, (live, _), (rep, st_rep) = live_and_replay
    for i, b in enumerate(("A", "B", "C")):
        ent = f"race/plots/speed/{b}/target"
        ok = np.isfinite(res.log.states[:, i]).all(-1)
        got = np.array([v["Scalars:scalars"] for _, v in live[ent]])
        want = np.array([v["Scalars:scalars"] for _, v in rep[ent]])[ok]
        np.testing.assert_allclose([tt for tt, _ in live[ent]], res.log.t[ok], atol=1e-6)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=0, err_msg=b)      # the same float64 formula
        assert st_rep[ent] == live_and_replay[1][1][ent]                           # same SeriesLines style


def test_live_awa_setpoint_is_the_replays_step_line(live_and_replay):
    """The replay's points (the old value just before each change, the new one at it, the last at the
    race's end) are all live; the live ones in between lie on the same step line."""
    res, (live, _), (rep, _) = live_and_replay
    for b in ("A", "B", "C"):
        ent = f"race/plots/awa/{b}/setpoint"
        lp = [(tt, v["Scalars:scalars"]) for tt, v in live[ent]]
        rp = [(tt, v["Scalars:scalars"]) for tt, v in rep[ent]]
        assert len(rp) > 2 or b == "C"                        # a change at least (C finishes first)
        for tt, v in rp:
            assert any(abs(tt - t2) < 1e-9 and v == pytest.approx(v2, abs=1e-12) for t2, v2 in lp), (b, tt, v)
        for tt, v in lp:     # what the viewer shows at tt: the latest row (a change at t = 0 logs two rows there)
            assert _latest(live[ent], "Scalars:scalars", tt) == pytest.approx(
                _latest(rep[ent], "Scalars:scalars", tt), abs=1e-12), (b, tt)
        assert lp[-1][0] == pytest.approx(res.log.t[-1], abs=1e-6) and lp[-1][1] == pytest.approx(rp[-1][1], abs=1e-12)
        gaps = np.diff([tt for tt, _ in lp])
        assert gaps.max() <= 5.0 + 1e-6                      # re-logged every SETPOINT_EVERY_S: it reaches the present


def test_live_crew_lanes_equal_the_replays(live_and_replay):
    """``race/boats/{b}/crew/{who}``: the same StateChange sequence and StateConfiguration."""
    _, (live, st_live), (rep, st_rep) = live_and_replay
    lanes = [e for e in rep if "/crew/" in e]
    assert {e.rsplit("/", 1)[1] for e in lanes} >= {"helmsman", "navigator"}
    for ent in lanes:
        seq = lambda rows: [(round(tt, 6), v["StateChange:state"]) for tt, v in rows]  # noqa: E731
        assert seq(live[ent]) == seq(rep[ent]), ent
        assert st_live[ent] == st_rep[ent], ent
    assert set(e for e in live if "/crew/" in e) == set(lanes)


# ---- the fleet-batched log_step (one encoding per quantity and step, prebuilt rows) against the
# per-call code it replaced
class _PerCallStream(LiveStream):
    """The oracle: :meth:`LiveStream.log_step` as it was before it encoded every quantity once for the
    whole fleet (racelab commit 97c07c8, verbatim but for the names of its two caches, and the per-boat
    values, which both take from :meth:`LiveStream._begin_step`): one archetype built and
    ``rec.log``-ged per boat, entity and step. The new stream must log the same rows."""

    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self._ref_trim: dict = {}
        self._ref_lay: dict = {}

    def log_step(self, t, step, x, controls, events=(), obs=None, wind=None):
        import math

        from racelab.physics.dynamics import S
        from racelab.record.rerun_rec import KNOT

        rec = self.rec
        t = float(t)
        # the values are the stream's own (LiveStream._begin_step): what this oracle checks is the sending
        (x, delta, n, pos, q_pose, q_follow, q_rudder, finite, rows, q_sheet, arrow, target, lay_o, lay_a, lay_len,
         start_sp, first) = self._begin_step(t, step, x, controls, events, wind)
        for i, b in enumerate(self.names):
            s = x[i]
            if not finite[i]:
                continue
            base = f"race/boats/{b}"
            rec.log(f"{base}/yacht", rr.Transform3D(translation=pos[i], quaternion=q_pose[i]))
            rec.log(f"{base}/follow", rr.Transform3D(translation=pos[i], quaternion=q_follow[i]))
            g = self._pivots[b]
            self._turn(f"{base}/yacht/rudder", g["rudder_pivot"], q_rudder[i])
            if self._prev is not None and np.all(np.isfinite(self._prev[i])):
                p0 = np.array([self._prev[i][S.X], self._prev[i][S.Y], 0.0])
                rec.log(f"{base}/track", rr.LineStrips3D([[p0, pos[i]]]))
            rec.log(f"race/plots/speed/{b}", rr.Scalars(float(s[S.U]) / KNOT))
            rec.log(f"race/plots/heel/{b}", rr.Scalars(math.degrees(float(s[S.PHI]))))
            rec.log(f"race/plots/rudder/{b}", rr.Scalars(math.degrees(float(delta[i]))))
            for q in ("reef", "flat", "twist"):           # slow: logged when they change
                v = float(controls[q][i])
                if self._ref_trim.get((b, q)) != v:
                    self._ref_trim[(b, q)] = v
                    rec.log(f"race/plots/{q}/{b}", rr.Scalars(v))
            if wind is not None:
                self._log_sails(b, g, q_sheet[i])
                for q, v in rows.items():
                    rec.log(f"race/plots/{q}/{b}", rr.Scalars(float(v[i])))
                rec.log(f"{base}/wind", rr.Transform3D(translation=arrow[0][i], quaternion=arrow[1][i],
                                                       scale=arrow[2][i]))
                rec.log(f"race/plots/speed/{b}/target", rr.Scalars(float(target[i])))
                self._ref_laylines(b, lay_o[i], lay_a[i], float(lay_len[i]))
            elif b == self.human and obs is not None:
                self._log_person_obs(b, g, obs)
        self._end_step(t, step, x, events, wind, start_sp, finite, first)

    def _ref_laylines(self, b, origin, ang, length):
        from racelab.record.rerun_rec import _quat_z

        q = _quat_z(ang)
        for j, side in enumerate(("starboard", "port")):
            where = (float(origin[0]), float(origin[1]), length)
            last = self._ref_lay.get((b, side))
            path = f"race/boats/{b}/laylines/{side}"
            if last is None or last[0] != where:
                self.rec.log(path, rr.Transform3D(translation=origin, quaternion=q[j],
                                                  scale=(max(length, 1e-3), 1.0, 1.0)))
            elif last[1] != float(ang[j]):
                self.rec.log(path, rr.Transform3D.from_fields(quaternion=q[j]))
            else:
                continue
            self._ref_lay[(b, side)] = (where, float(ang[j]))


def _nan_free(v):
    """A component value (nested lists of numbers) with NaN as a string: rows compare with ``==``."""
    if isinstance(v, list):
        return [_nan_free(u) for u in v]
    return "nan" if isinstance(v, float) and v != v else v


def _content(path):
    """Everything a recording holds, as the viewer reads it: entity path -> its temporal rows in
    logged order (row id) as ``(sim_time [ns], step, {component: value})`` with only the components
    the row has, and entity path -> {component: value} of its static rows."""
    rows, static = defaultdict(list), defaultdict(dict)
    for chunk in RrdReader(path).store().stream():
        rb = chunk.to_record_batch()
        ent = str(chunk.entity_path).lstrip("/")
        comps = [c for c in rb.schema.names if ":" in c]
        cols = {c: rb.column(c).to_pylist() for c in comps}
        if "sim_time" not in rb.schema.names:
            for c in comps:
                static[ent][c] = _nan_free(cols[c][-1])
            continue
        ids = rb.column("rerun.controls.RowId").to_pylist()
        ns = rb.column("sim_time").cast("int64").to_pylist()
        steps = rb.column("step").to_pylist()
        for k in range(rb.num_rows):
            vals = {c: _nan_free(v[k]) for c, v in cols.items() if v[k] is not None}
            rows[ent].append((ids[k], ns[k], steps[k], vals))
    return {e: [r[1:] for r in sorted(v, key=lambda r: r[0])] for e, v in rows.items()}, dict(static)


def _stream_both(sc, tmp_path, *, wind: bool, native: bool, monkeypatch):
    """One race streamed at once by the fleet-batched LiveStream and by the per-call oracle (the same
    hook arguments; boat C's state made NaN at steps 40-44); (result, new content, oracle content)."""
    import racelab.record.live as live_mod
    from racelab.physics.dynamics import S
    from racelab.sim.run import run

    monkeypatch.setattr(live_mod, "NATIVE_SEND", native)
    nav = HumanNavigator([(10.0, "tack", 0)], shadow=NavigatorParams())
    new = LiveStream(sc, mode="memory", human="A", recording_id="new")
    ref = _PerCallStream(sc, mode="memory", human="A", recording_id="ref")

    def on_step(t, step, x, controls, ev, wind=None):
        kw = {"wind": wind} if wind is not None else {}
        if 40 <= step < 45:               # a boat whose state is not finite is not logged (nor its next segment)
            x = np.array(x)
            x[2, S.U] = np.nan
        for s in (new, ref):
            s.log_step(t, step, x, controls, ev, obs=nav.last_ctx, **kw)

    hook = on_step if wind else (lambda t, step, x, c, ev: on_step(t, step, x, c, ev))
    res = run(sc, engine="fleet", navigators={"A": nav}, on_step=hook)
    out = []
    for s, name in ((new, "new"), (ref, "ref")):
        s.close()
        (tmp_path / f"{name}.rrd").write_bytes(s.drain())
        out.append(_content(tmp_path / f"{name}.rrd"))
    return res, out[0], out[1]


@pytest.mark.parametrize("native", [True, False], ids=["native-send", "rr.log"])
@pytest.mark.parametrize("wind", [True, False], ids=["wind", "obs"])
def test_batched_stream_logs_the_per_call_streams_rows(tmp_path, monkeypatch, wind, native):
    """The fleet-batched ``log_step`` (each quantity encoded once per step for every boat, each boat's
    row a slice, sent prebuilt: natively or through ``rr.log``) logs exactly the rows of the per-call
    code it replaced: the same entity paths, and per entity the same rows in the same order (times on
    both timelines, components, values bit for bit: the same SDK encoders), the same statics. The
    race (test case 1 on a 0.08 NM windward-leeward, 160 s) rounds marks (new layline targets),
    trims, finishes boats and has the person's boat tack; a boat with a non-finite state for five
    steps is skipped there."""
    from racelab.course import from_dict as course_from_dict
    from racelab.physics.dynamics import S
    from racelab.record.live import PLOTS
    from racelab.record.rerun_rec import KNOT

    sc = dataclasses.replace(load_scenario("test_case_1"), t_max=160.0 if wind else 20.0, course=course_from_dict(
        {"kind": "windward_leeward", "length_nm": 0.08, "laps": 1}, path="course"))
    res, (rows, static), (ref_rows, ref_static) = _stream_both(sc, tmp_path, wind=wind, native=native,
                                                               monkeypatch=monkeypatch)
    lg = res.log
    states = lg.states.copy()
    states[40:45, 2, S.U] = np.nan                    # as streamed
    # the comparison is not vacuous: every boat's streamed entities are there, with one row a step
    # where the stream logs every step
    parts = ["yacht", "follow", "yacht/rudder", "track"]
    plots = [q for q in PLOTS if q not in ("awa", "tws", "twd", "vmg", "sheet")]
    if wind:
        parts += ["yacht/main", "yacht/jib", "wind", "laylines/starboard", "laylines/port"]
        plots = list(PLOTS)
    for i, b in enumerate(("A", "B", "C")):
        ok = np.isfinite(states[:, i]).all(-1)
        ents = [f"race/boats/{b}/{p}" for p in parts] + [f"race/plots/{q}/{b}" for q in plots]
        for ent in ents + ([f"race/plots/speed/{b}/target", f"race/plots/awa/{b}/setpoint"] if wind else []):
            assert ent in rows, ent
        for ent in [f"race/boats/{b}/yacht", f"race/plots/speed/{b}"] + ([f"race/plots/vmg/{b}"] if wind else []):
            assert len(rows[ent]) == ok.sum(), ent
        # ... and anchored to the race itself: pose translation (float32) and speed at every step
        steps = np.flatnonzero(ok)
        pose = {st: r["Transform3D:translation"][0] for _, st, r in rows[f"race/boats/{b}/yacht"]}
        speed = {st: r["Scalars:scalars"][0] for _, st, r in rows[f"race/plots/speed/{b}"]}
        want = np.stack([states[steps, i, S.X], states[steps, i, S.Y], 0 * steps], 1).astype(np.float32)
        np.testing.assert_array_equal(np.array([pose[k] for k in steps], np.float32), want)
        np.testing.assert_array_equal([speed[k] for k in steps], states[steps, i, S.U] / KNOT)
    # the per-call code's rows, entity by entity
    assert sorted(rows) == sorted(ref_rows)
    for ent in ref_rows:
        assert len(rows[ent]) == len(ref_rows[ent]), ent
        for k, (got, want) in enumerate(zip(rows[ent], ref_rows[ent], strict=True)):
            assert got == want, f"{ent} row {k}: {got} != {want}"
    for st in (static, ref_static):       # the wall-clock time each stream was opened
        st["__properties"].pop("RecordingInfo:start_time")
    assert static == ref_static
