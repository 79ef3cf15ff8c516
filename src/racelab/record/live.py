"""Live streaming of a running race to the Rerun viewer (the person-at-the-helm race, :mod:`racelab.helm`).

:class:`LiveStream` logs one row per simulation step and entity (row by row: fine live, see RECIPES.md;
a finished race is written columnar by :func:`racelab.record.rerun_rec.write_rrd`). It uses
the file recording's entity paths, statics and blueprint (:mod:`racelab.record.rerun_rec`), so the
live view and the replay look the same (and the same formulas: sheeting
``beta = -clip(awa / 2, -80 deg, 80 deg)``, awa in (-180, 180] deg, tws in kn, twd in [0, 360) deg,
vmg = ``u cos twa + v sin twa`` in kn, which is the replay's ``xdot sin twd + ydot cos twd``):

``race/boats/{b}/yacht``                pose (Transform3D) and the static yacht
``race/boats/{b}/yacht/rudder|main|jib``  rudder angle; sheeting (from the boat's AWA: ``wind``)
``race/boats/{b}/track``                one two-point segment per step
``race/plots/{speed,heel,rudder,reef,flat,twist}/{b}``  every boat
``race/plots/{awa,tws,twd,vmg,sheet}/{b}``  every boat, from the step's wind (``log_step(..., wind=)``:
                                        the engines' :class:`racelab.sim.loop.StepWind`, handed to an
                                        ``on_step`` hook that declares ``wind``); without it, the
                                        person's boat only, from its observation ``obs``
``race/boats/{b}/wind``                 with ``wind``: the true-wind arrow above the masthead (static
                                        unit arrow moved, turned, stretched by a Transform3D per step)
``race/boats/{b}/laylines/{starboard,port}``  with ``wind``: the boat's own laylines to its current
                                        target in the wind at the boat (``rerun_rec._boat_laylines``; the
                                        leg from the race's ``mark`` events; logged when they change)
``race/plots/speed/{b}/target``         with ``wind``: the polar's target speed (:func:`racelab.sim.race.target_speed`)
``race/plots/awa/{b}/setpoint``         with ``wind``: the helmsman's AWA setpoint as the replay's step
                                        series (:func:`~racelab.record.rerun_rec._setpoints` on each
                                        step's events), re-logged every :data:`SETPOINT_EVERY_S` of
                                        race time so the line reaches the present, closed at :meth:`close`
``race/boats/{b}/crew/{who}``           the crew state lanes (StateChange, :func:`~racelab.record.rerun_rec._lanes`
                                        on the boat's events so far, only the new entries logged; the
                                        StateConfiguration re-logged when a new state appears)
``race/meta``                           a static note: live, who sails which boat
``race/log/{b}``                        the step's events (TextLog; who='human' and 'shadow' included)
``race/boats/{b}/follow``               position + heading (no heel): the chase cameras' frame;
                                        the replay's viewpoint cameras (``.../cams/...``, ``race/cams/...``)

:meth:`LiveStream.set_view` makes one of :data:`VIEWS` the active 3-D tab (the console's V key).

Timelines ``sim_time`` (duration) and ``step`` (sequence), as in the file.

Per step the per-boat numbers are computed for all boats at once (one NumPy call per quantity, one
per yacht for the polar and the laylines) and encoded to Arrow once for all boats, by the SDK's own
encoders (``rr.Transform3D.from_fields``, ``rr.Scalars``, ``rr.LineStrips3D`` of N rows: the same
descriptors, dtypes and float32 rounding as one archetype per boat). Each boat's row is a zero-copy
slice of those arrays, sent prebuilt (:func:`_sender`: the SDK's native log call): about 21 sends per
boat and step at ~10 us each, most of it the native call (~5 us per Arrow array), where one archetype
built and ``rr.log``-ged per boat and entity cost 25-55 us. The viewer gets the same rows (the test
``test_batched_stream_logs_the_per_call_streams_rows`` compares them, row by row and bit for bit,
with the per-call code's). ``benchmarks/live_stream.py`` (a ``fleet_scenario`` with ``wind``, memory
sink, 2-core machine at load 2-4): 0.30-0.36 ms per boat and step, 3.1 / 6.0 / 36 ms a step for
10 / 20 / 100 boats (per-call: 0.9-1.3 ms per boat, 9.2 / 20.7 / 131 ms); docs/helm.md has the table.

Sinks (``mode``)
    ``'spawn'``  start a viewer (the ``rerun`` binary in the wheel) and stream to it;
    ``'serve'``  serve gRPC on ``port`` (connect a viewer with ``rerun <url>``; :attr:`url`);
    ``'memory'`` an in-memory sink (tests, benchmarks: :meth:`LiveStream.drain` gives .rrd bytes);
    a URL     (``rerun+http://host:port/proxy``) connect to a running viewer.
"""

from __future__ import annotations

import math

import numpy as np
import rerun as rr

from racelab.physics.dynamics import S
from racelab.record.rerun_rec import (APP_ID, CAMERAS, FIXED_CAMERAS, KNOT, SHEET_LIMIT, _STATE_COLORS,
                                      _boat_laylines, _course_statics, _event_text, _lanes, _LEVELS,
                                      _log_boat_cameras, _log_fixed_cameras, _log_yacht_statics, _pose_quat, _quat_z,
                                      _setpoints, _shade, _wrap_deg, blueprint, boat_color)
from racelab.sim.race import beat_target, target_speed

MODES = ("spawn", "serve", "memory")
#: the live viewer's viewpoints (the replay's, :data:`racelab.record.rerun_rec.CAMERAS` on the person's
#: boat and the fixed ones); index 0 is the free orbit view
VIEWS = ("orbit", *CAMERAS, *FIXED_CAMERAS)
#: the AWA setpoint line is re-logged at its current value this often [s of race time] (between its
#: changes), so that it reaches the present in the live view (the replay draws it to the race's end)
SETPOINT_EVERY_S = 5.0
#: the plot series of every boat (``race/plots/{q}/{b}``)
PLOTS = ("speed", "heel", "rudder", "reef", "flat", "twist", "awa", "tws", "twd", "vmg", "sheet")


class _Batch:
    """One component batch already in Arrow form, as ``rec.log(path, [batches])`` takes it (the SDK's
    ``DescribedComponentBatch`` protocol: ``component_descriptor()`` and ``as_arrow_array()``)."""

    __slots__ = ("_descriptor", "_array")

    def __init__(self, descriptor, array):
        self._descriptor = descriptor
        self._array = array

    def component_descriptor(self):
        return self._descriptor

    def as_arrow_array(self):
        return self._array


def _fleet(archetype) -> list[tuple]:
    """``[(descriptor, pyarrow array (N,))]`` of an archetype built with every boat's values at once:
    the SDK's own encoding (dtype, float32 rounding), done once per step for the whole fleet."""
    return [(c.component_descriptor(), c.as_arrow_array()) for c in archetype.as_component_batches()]


def _row(fleet: list[tuple], i: int) -> dict:
    """Boat ``i``'s components of :func:`_fleet`'s output: ``{descriptor: 1-row slice}`` (zero-copy)."""
    return {d: a.slice(i, 1) for d, a in fleet}


def _scalars(v):
    """Every boat's value of one plot series as one float64 Arrow array (``rr.Scalars``' encoding)."""
    return _fleet(rr.Scalars(np.asarray(v, float)))[0][1]


#: send prebuilt rows through the SDK's native call (``rr.bindings.log_arrow_msg``, what ``rr.log``
#: ends with); False: through ``rr.log`` (tests run both)
NATIVE_SEND = True


def _sender(rec):
    """``send(path, {descriptor: pyarrow array})``: one temporal row of prebuilt components on ``rec``
    at its current times (``set_time``), as ``rec.log(path, archetype)`` would log it.

    With :data:`NATIVE_SEND` the row goes straight to ``rr.bindings.log_arrow_msg`` (typed in the
    SDK's stubs; rerun-sdk is pinned): ``rr.log``'s own last call, without its per-call Python
    (argument checks, descriptor gathering, the error-catching wrapper), about a third of the
    calling thread's time per row. Data errors then raise instead of warning; the components are
    the SDK's own encodings (:func:`_fleet`), so there are none to expect.
    """
    native = getattr(getattr(rr, "bindings", None), "log_arrow_msg", None) if NATIVE_SEND else None
    if native is None:
        def send(path: str, comps: dict) -> None:
            rec.log(path, [_Batch(d, a) for d, a in comps.items()])
        return send
    handle = rec.to_native()

    def send(path: str, comps: dict) -> None:
        native(path, components=comps, static_=False, recording=handle)
    return send


class LiveStream:
    """Stream a race to a Rerun sink step by step (see the module docstring).

    Parameters
    ----------
    scenario : racelab.sim.race.Scenario
    mode : str
        ``'spawn'``, ``'serve'``, ``'memory'`` or a ``rerun+http://.../proxy`` URL.
    human : str, optional
        The person's boat (its AWA/TWS/TWD/VMG come from ``obs`` when :meth:`log_step` is given no ``wind``).
    port : int
        gRPC port for ``'serve'`` / ``'spawn'``.
    """

    def __init__(self, scenario, *, mode: str = "spawn", human: str | None = None, port: int = 9876,
                 recording_id: str | None = None):
        from racelab.errors import ConfigError

        if mode not in MODES and "://" not in str(mode):
            raise ConfigError("--viewer", f"{mode!r} is not one of {', '.join(MODES)} or a rerun+http://host:port/proxy URL")
        self.scenario = scenario
        self.names = [b.name for b in scenario.boats]
        self.human = human
        self.rec = rr.RecordingStream(APP_ID, recording_id=recording_id or f"{scenario.name}-seed{scenario.seed}-live")
        self.rec.set_log_time_enabled(False)
        self.memory = None
        self.url: str | None = None
        st = [(b.x, b.y) for b in scenario.boats]
        xs = [p[0] for p in st]
        ys = [p[1] for p in st]
        legs = scenario.course.legs
        bbox = (min(xs + [leg.x1 for leg in legs]) - 300.0, min(ys + [leg.y1 for leg in legs]) - 300.0,
                max(xs + [leg.x1 for leg in legs]) + 300.0, max(ys + [leg.y1 for leg in legs]) + 300.0)
        hi = self.names.index(human) if human in self.names else 0
        names = [self.names[hi]] + [n for n in self.names if n != self.names[hi]]
        self._bp_args = dict(boat_ids=names, bbox=bbox, follow=st[hi], playback_speed=1.0, play_state="following",
                             focus=names[0])
        self._bbox = bbox
        self.view = 0
        bp = blueprint(**self._bp_args)
        if mode == "memory":
            self.memory = self.rec.memory_recording()
            self.rec.send_blueprint(bp)
        elif mode == "serve":
            self.url = self.rec.serve_grpc(grpc_port=port, default_blueprint=bp)
        elif mode == "spawn":
            # the viewer binary ships in the wheel, beside this interpreter (not always on PATH)
            import shutil
            import sys
            from pathlib import Path

            import os

            if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or sys.platform in ("darwin", "win32")):
                raise RuntimeError("no display for a viewer window (DISPLAY is not set): use mode 'serve'")
            exe = shutil.which("rerun", path=str(Path(sys.executable).parent)) or shutil.which("rerun")
            rr.spawn(port=port, executable_path=exe, default_blueprint=bp, recording=self.rec)
            self.url = f"rerun+http://127.0.0.1:{port}/proxy"
        else:
            self.rec.connect_grpc(mode, default_blueprint=bp)
            self.url = mode
        self.rec.send_recording_name(f"{scenario.name} (seed {scenario.seed}, live)")
        self._statics()
        self._prev = None
        self.rows = 0
        nb = len(self.names)
        # the per-boat paths, built once (log_step's loop only indexes them)
        self._base = [f"race/boats/{b}" for b in self.names]
        self._plot_paths = {q: [f"race/plots/{q}/{b}" for b in self.names] for q in PLOTS}
        self._target_paths = [f"race/plots/speed/{b}/target" for b in self.names]
        self._scalars_desc = _fleet(rr.Scalars(0.0))[0][0]
        self._send = _sender(self.rec)
        self._trim = {q: np.full(nb, np.nan) for q in ("reef", "flat", "twist")}   # last logged [boat]
        self._mh = np.array([self._pivots[b]["mh"] for b in self.names])
        # boats grouped by yacht: the polar and the laylines are computed once per yacht and step
        groups: dict = {}
        for i, b in enumerate(scenario.boats):
            groups.setdefault(b.yacht, (b, []))[1].append(i)
        self._groups = [(spec, np.array(idx)) for spec, idx in groups.values()]
        self._leg = np.zeros(nb, dtype=int)            # each boat's leg (the race's 'mark' events)
        self._lay_where = np.full((nb, 3), np.nan)     # the last logged layline target x, y and length
        self._lay_ang = np.full((nb, 2), np.nan)        # ... and angles (starboard, port)
        self._lay_paths = [(f"race/boats/{b}/laylines/starboard", f"race/boats/{b}/laylines/port")
                           for b in self.names]
        self._pivoted: set = set()                     # parts whose pivot (translation) has been logged
        self._sp: list = [None] * nb                   # current AWA setpoint [rad] (None: not started)
        self._sp_t = np.zeros(nb)                      # when it was last logged [s]
        self._t_last = 0.0
        self._lane_ev: list[list] = [[] for _ in range(nb)]   # each boat's events so far (for _lanes)
        self._lane_n: list[dict] = [{} for _ in range(nb)]    # who -> lane entries logged
        self._lane_states: dict = {}                   # (boat, who) -> the states in its StateConfiguration
        who = f"**{human}** is sailed by a person (racelab sail); " if human else ""
        self.rec.log("race/meta", rr.TextDocument(
            f"# {scenario.name} (live)\n\n{who}boats: {', '.join(self.names)}; seed {scenario.seed}; "
            f"dt {scenario.dt} s.\n\nThe full recording is written when the race ends.",
            media_type="text/markdown"), static=True)

    def _statics(self):
        rec, sc = self.rec, self.scenario
        rec.log("race", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        tws, twd = float(getattr(sc.wind, "tws", 5.0)), float(getattr(sc.wind, "twd", 0.0))
        _course_statics(rec, sc.course, tws_mean=tws, twd_mean=twd, beat_angle=beat_target(sc.boats[0].yacht, tws)[0])
        _log_fixed_cameras(rec, sc.course, self._bbox)
        self._pivots = {}
        for b in sc.boats:
            color = boat_color(b.name)
            base = f"race/boats/{b.name}"
            g = _log_yacht_statics(rec, f"{base}/yacht", b.yacht, color)
            self._pivots[b.name] = g
            _log_boat_cameras(rec, base, g)
            rec.log(f"{base}/yacht", rr.Points3D([(0.0, 0.0, g["mh"] * 1.1)], labels=[b.name], colors=[color],
                                                 radii=[0.01], show_labels=True), static=True)
            rec.log(f"{base}/track", rr.LineStrips3D.from_fields(colors=[color], radii=[0.4]), static=True)
            for q in PLOTS:
                rec.log(f"race/plots/{q}/{b.name}", rr.SeriesLines(colors=[color], names=[b.name], widths=[1.5]),
                        static=True)
            # the replay's statics of the wind arrow, the laylines and the two reference lines
            # (rerun_rec._send_race), moved per step by log_step
            rec.log(f"{base}/wind", rr.Arrows3D(vectors=[(1.0, 0.0, 0.0)], origins=[(-0.5, 0.0, 0.0)],
                                                colors=[(120, 170, 255, 255)], radii=[0.01]), static=True)
            lay_color = _shade(color, 0.9)[:3] + (150,)
            for side in ("starboard", "port"):
                rec.log(f"{base}/laylines/{side}", rr.LineStrips3D([[(0.0, 0.0, 0.05), (1.0, 0.0, 0.05)]],
                                                                   colors=[lay_color],
                                                                   radii=[rr.Radius.ui_points(1.2)]), static=True)
            rec.log(f"race/plots/speed/{b.name}/target",
                    rr.SeriesLines(colors=[_shade(color, 0.6)], names=[f"{b.name} target"], widths=[1.0]), static=True)
            rec.log(f"race/plots/awa/{b.name}/setpoint",
                    rr.SeriesLines(colors=[_shade(color, 0.6)], names=[f"{b.name} awa_ref"], widths=[1.0]), static=True)

    def _begin_step(self, t: float, step: int, x, controls: dict, events, wind):
        """A step's times set on the recording, and every boat's values of it at once (one NumPy call per
        quantity, one per yacht for the polar and the laylines; the replay's formulas,
        ``rerun_rec._send_race``), after folding the step's events into each boat's leg and crew-lane
        history: ``(x, delta, n, pos, q_pose, q_follow, q_rudder, finite, rows, q_sheet, arrow, target,
        lay_o, lay_a, lay_len, start_sp, first)``, the wind's entries None without ``wind``, ``first``
        on the stream's first row. What :meth:`log_step` then sends."""
        self.rec.set_time("sim_time", duration=t)
        self.rec.set_time("step", sequence=int(step))
        first = self.rows == 0
        x = np.asarray(x, float)
        delta = np.asarray(controls["delta"], float)
        n = len(self.names)
        for ev in events:                 # legs (for the laylines) and the crew lanes' event history
            i = int(ev[1])
            if 0 <= i < n:
                self._lane_ev[i].append(ev)
                if ev[2] == "race" and ev[3] == "mark":          # as rerun_rec._leg_per_step
                    self._leg[i] = int((ev[5] or {}).get("leg", 0))
        # every boat's values at once (the replay's formulas, rerun_rec._send_race)
        psi = x[:, S.PSI]
        pos = np.stack([x[:, S.X], x[:, S.Y], np.zeros(n)], 1)
        q_pose, q_follow, q_rudder = _pose_quat(psi, x[:, S.PHI]), _quat_z(np.pi / 2 - psi), _quat_z(delta)
        finite = np.isfinite(x).all(1)
        if wind is not None:
            awa = np.asarray(wind.awa, float)
            tws = np.asarray(wind.tws, float)
            twd = np.asarray(wind.twd, float)
            twa = np.mod(twd - psi + np.pi, 2.0 * np.pi) - np.pi
            beta = -np.clip(awa / 2.0, -SHEET_LIMIT, SHEET_LIMIT)
            q_sheet = _quat_z(beta)
            rows = {"awa": _wrap_deg(awa), "tws": tws / KNOT, "twd": np.degrees(twd) % 360.0,
                    "vmg": (x[:, S.U] * np.cos(twa) + x[:, S.V] * np.sin(twa)) / KNOT,
                    "sheet": np.degrees(beta)}
            # the true-wind arrow: 10 m per knot, downwind, above the masthead (rerun_rec._send_race)
            L = 10.0 * tws / KNOT
            arrow = (pos + np.stack([np.zeros(n), np.zeros(n), self._mh * 1.3], 1),
                     _quat_z(np.pi / 2 - (twd + np.pi)), np.stack([L, 0.6 * L / 10.0 + 1.0, np.ones(n)], 1))
            target = np.full(n, np.nan)
            lay_o, lay_a, lay_len = np.zeros((n, 3)), np.zeros((n, 2)), np.zeros(n)
            for spec, idx in self._groups:
                target[idx] = target_speed(spec.yacht, tws[idx], twa[idx]) / KNOT
                lay_o[idx], lay_a[idx], lay_len[idx] = _boat_laylines(spec, self.scenario.course, np.full(len(idx), t),
                                                                      tws[idx], twd[idx], self._leg[idx])
            start_sp = self._sp[0] is None
            if start_sp:                  # awa_ref signed by the starting tack (rerun_rec._send_race)
                self._sp = [float(b.crew.awa_ref) * (1.0 if twa[i] >= 0 else -1.0)
                            for i, b in enumerate(self.scenario.boats)]
        else:
            rows = q_sheet = arrow = target = lay_o = lay_a = lay_len = None
            start_sp = False
        return (x, delta, n, pos, q_pose, q_follow, q_rudder, finite, rows, q_sheet, arrow, target, lay_o, lay_a,
                lay_len, start_sp, first)

    def log_step(self, t: float, step: int, x, controls: dict, events=(), obs=None, wind=None) -> None:
        """Log one step: states ``x`` (N, 8), actuators, the step's events ``(t, i, who, kind, detail,
        values)``.

        ``wind`` (optional): the step's wind at every boat, anything with arrays (N,) ``awa`` [rad],
        ``tws`` [m/s], ``twd`` [rad] (the engines' :class:`racelab.sim.loop.StepWind`, ``aws`` unused):
        then AWA/TWS/TWD/VMG, the sheeting angle and the sails, the wind arrow, the laylines, the
        target speed and the AWA setpoint are logged for every boat, as in the replay. Without it,
        ``obs`` (optional: the person's boat's NavContext or Observation) gives the wind plots and
        the sails for the person's boat only. The crew lanes come from the events either way. The
        arrays are logged before returning, never kept (the events are: the lanes are a fold over
        each boat's events so far).
        """
        t = float(t)
        (x, delta, n, pos, q_pose, q_follow, q_rudder, finite, rows, q_sheet, arrow, target, lay_o, lay_a, lay_len,
         start_sp, first) = self._begin_step(t, step, x, controls, events, wind)
        # Each quantity is encoded to Arrow once for the whole fleet (the SDK's own encoders: the same
        # descriptors, dtypes and float32 rounding as one archetype per boat and call); each boat's row
        # is a zero-copy slice of it, sent by self._send (see _sender). Per boat and step that leaves
        # ~20 sends of prebuilt components instead of ~20 archetypes built, converted and logged.
        send = self._send
        tr = _fleet(rr.Transform3D.from_fields(translation=pos))
        pose, follow = (tr + _fleet(rr.Transform3D.from_fields(quaternion=q)) for q in (q_pose, q_follow))
        rudder_q = _fleet(rr.Transform3D.from_fields(quaternion=q_rudder))
        series = [(self._plot_paths["speed"], x[:, S.U] / KNOT), (self._plot_paths["heel"], np.degrees(x[:, S.PHI])),
                  (self._plot_paths["rudder"], np.degrees(delta))]
        track = None
        if self._prev is not None:
            ok_prev = np.isfinite(self._prev).all(1)
            p0 = np.stack([self._prev[:, S.X], self._prev[:, S.Y], np.zeros(n)], 1)
            track = _fleet(rr.LineStrips3D(np.stack([p0, pos], 1)))
        trims = []
        for q in ("reef", "flat", "twist"):               # slow: logged when they change
            v = np.asarray(controls[q], float)
            last = self._trim[q]
            changed = finite & ~(v == last)                # NaN never equals: logged (as before)
            if changed.any():
                last[changed] = v[changed]
                trims.append((self._plot_paths[q], _scalars(v), changed))
        if wind is not None:
            sheet_q = _fleet(rr.Transform3D.from_fields(quaternion=q_sheet))
            series += [(self._plot_paths[q], v) for q, v in rows.items()]
            series.append((self._target_paths, target))
            arrow_b = _fleet(rr.Transform3D.from_fields(translation=arrow[0], quaternion=arrow[1], scale=arrow[2]))
            self._log_laylines(lay_o, lay_a, lay_len, finite)
        dS = self._scalars_desc
        series = [(paths, _scalars(v)) for paths, v in series]
        for i in np.flatnonzero(finite).tolist():
            b = self.names[i]
            base = self._base[i]
            send(base + "/yacht", _row(pose, i))
            send(base + "/follow", _row(follow, i))
            g = self._pivots[b]
            self._turn_row(base + "/yacht/rudder", g["rudder_pivot"], q_rudder[i], rudder_q, i)
            if track is not None and ok_prev[i]:
                send(base + "/track", _row(track, i))
            for paths, arr in series:
                send(paths[i], {dS: arr.slice(i, 1)})
            for paths, arr, changed in trims:
                if changed[i]:
                    send(paths[i], {dS: arr.slice(i, 1)})
            if wind is not None:
                for sail in ("main", "jib"):
                    self._turn_row(f"{base}/yacht/{sail}", g[f"{sail}_pivot"], q_sheet[i], sheet_q, i)
                send(base + "/wind", _row(arrow_b, i))
            elif b == self.human and obs is not None:
                self._log_person_obs(b, g, obs)
        self._end_step(t, step, x, events, wind, start_sp, finite, first)

    def _log_person_obs(self, b: str, g: dict, obs) -> None:
        """Without the step's wind: the person's boat's sails and wind plots from its observation ``obs``
        (a NavContext or an Observation), one ``rr.log`` each."""
        rec = self.rec
        o = getattr(obs, "obs", obs)
        beta_h = -min(max(o.awa / 2.0, -SHEET_LIMIT), SHEET_LIMIT)
        self._log_sails(b, g, _quat_z(beta_h))
        for q, v in {"awa": float(_wrap_deg(o.awa)), "tws": o.tws / KNOT, "twd": math.degrees(o.twd) % 360.0,
                     "vmg": (o.u * math.cos(o.twa) + o.v * math.sin(o.twa)) / KNOT,
                     "sheet": math.degrees(beta_h)}.items():
            rec.log(f"race/plots/{q}/{b}", rr.Scalars(v))

    def _end_step(self, t: float, step: int, x, events, wind, start_sp: bool, finite, first: bool) -> None:
        """The rest of a step after the boats' rows: the AWA setpoints (with ``wind``), the events as text
        at their own times (a decimated stream hands several steps' events), the crew lanes of the boats
        the events touched (every boat's on the first row), and the step's state kept for the next
        track segment."""
        rec = self.rec
        n = len(self.names)
        dt = float(self.scenario.dt)
        if wind is not None:
            self._log_setpoints(t, int(step), events, start_sp, dt, finite)
        for ev in events:
            tt, i, who, kind, detail, values = ev
            i = int(i)
            rec.set_time("sim_time", duration=float(tt))
            rec.set_time("step", sequence=int(step) if float(tt) == t else int(round(float(tt) / dt)))
            path = f"race/log/{self.names[i]}" if 0 <= i < n else "race/log/race"
            rec.log(path, rr.TextLog(_event_text(who, kind, detail, values), level=_LEVELS.get(who, "INFO")))
        touched = range(n) if first else sorted({int(ev[1]) for ev in events if 0 <= int(ev[1]) < n})
        for i in touched:
            self._log_lanes(i, dt)
        self._prev = x.copy()
        self._t_last = t
        self.rows += 1

    def _turn(self, path: str, pivot, quat) -> None:
        """A part turned about its fixed pivot (rudder, sails): the whole transform the first time,
        then the rotation alone (``Transform3D.from_fields``: the translation stays, latest-at; the
        same pose in the viewer as the replay's full rows, at ~30 us a call instead of ~50 us)."""
        if path in self._pivoted:
            self.rec.log(path, rr.Transform3D.from_fields(quaternion=quat))
        else:
            self._pivoted.add(path)
            self.rec.log(path, rr.Transform3D(translation=pivot, quaternion=quat))

    def _log_sails(self, b: str, g: dict, quat) -> None:
        """One boat's main and jib turned to the sheeting angle (``quat``: about z, as rerun_rec)."""
        for sail in ("main", "jib"):
            self._turn(f"race/boats/{b}/yacht/{sail}", g[f"{sail}_pivot"], quat)

    def _turn_row(self, path: str, pivot, quat, fleet_q, i: int) -> None:
        """:meth:`_turn` with the rotation as boat ``i``'s row of the fleet's encoded quaternions
        ``fleet_q`` (:func:`_fleet`); ``quat`` (4,) for the first, whole transform."""
        if path in self._pivoted:
            self._send(path, _row(fleet_q, i))
        else:
            self._pivoted.add(path)
            self.rec.log(path, rr.Transform3D(translation=pivot, quaternion=quat))

    def _log_laylines(self, origin, ang, length, finite) -> None:
        """Every boat's two layline transforms (rerun_rec._send_race), logged only where they changed
        (latest-at keeps the rest): the whole transform when the target or the length changes (a new
        leg; upwind or not), else the rotation alone (a prebuilt row) when the wind turned them.
        ``origin`` (n, 3), ``ang`` (n, 2) [rad], ``length`` (n,); boats not ``finite`` get none and
        keep their last logged values. NaN equals nothing, so a NaN value is logged every step."""
        q = _quat_z(ang)                                  # (n, 2, 4)
        where = np.stack([origin[:, 0], origin[:, 1], length], 1)
        full = finite & ~(where == self._lay_where).all(1)
        turned = (finite & ~full)[:, None] & ~(ang == self._lay_ang)
        self._lay_where[full] = where[full]
        self._lay_ang[full] = ang[full]
        self._lay_ang[turned] = ang[turned]
        for i in np.flatnonzero(full).tolist():
            scale = (max(float(length[i]), 1e-3), 1.0, 1.0)
            for j in (0, 1):
                self.rec.log(self._lay_paths[i][j],
                             rr.Transform3D(translation=origin[i], quaternion=q[i, j], scale=scale))
        for j in (0, 1):
            if turned[:, j].any():
                rot = _fleet(rr.Transform3D.from_fields(quaternion=q[:, j]))
                for i in np.flatnonzero(turned[:, j]).tolist():
                    self._send(self._lay_paths[i][j], _row(rot, i))

    def _log_setpoints(self, t: float, step: int, events, first: bool, dt: float, ok) -> None:
        """The AWA setpoint lines: the replay's step series (rerun_rec._setpoints on this step's events:
        the old value just before a change, the new one at it), plus the current value every
        :data:`SETPOINT_EVERY_S`."""
        rec = self.rec
        for i, b in enumerate(self.names):
            path = f"race/plots/awa/{b}/setpoint"
            pts = [(0.0, self._sp[i])] if first else []
            if events:
                tt, vv = _setpoints(events, i, t, self._sp[i])
                pts += list(zip(tt[1:-1], vv[1:-1], strict=True))
                self._sp[i] = float(vv[-1])
            if not pts and ok[i] and t - self._sp_t[i] > SETPOINT_EVERY_S - 0.5 * dt:
                pts = [(t, self._sp[i])]
            for tp, v in pts:
                rec.set_time("sim_time", duration=float(tp))
                rec.set_time("step", sequence=int(round(float(tp) / dt)))
                rec.log(path, rr.Scalars(math.degrees(float(v))))
                self._sp_t[i] = max(self._sp_t[i], float(tp))
        rec.set_time("sim_time", duration=t)
        rec.set_time("step", sequence=step)

    def _log_lanes(self, i: int, dt: float) -> None:
        """Boat ``i``'s crew state lanes: rerun_rec._lanes over its events so far (a fold whose earlier
        entries never change), only the entries not logged yet."""
        rec, b = self.rec, self.names[i]
        lanes = _lanes(self._lane_ev[i], len(self.names))[i]
        for who, lane in lanes.items():
            n0 = self._lane_n[i].get(who, 0)
            if len(lane) <= n0:
                continue
            self._lane_n[i][who] = len(lane)
            path = f"race/boats/{b}/crew/{who}"
            states = self._lane_states.setdefault((b, who), set())
            new = {st for _, st in lane[n0:]} - states
            if new:                       # the replay's configuration of the states seen so far
                states |= new
                vals = sorted(states)
                rec.log(path, rr.StateConfiguration(values=vals, labels=[f"{who}: {v}" for v in vals],
                                                    colors=np.array([_STATE_COLORS.get(v, 0x90A4AEFF) for v in vals],
                                                                    dtype=np.uint32)), static=True)
            for tt, st in lane[n0:]:
                rec.set_time("sim_time", duration=float(tt))
                rec.set_time("step", sequence=int(round(float(tt) / dt)))
                rec.log(path, rr.StateChange(state=st))

    def set_view(self, index: int) -> str:
        """Make viewpoint ``VIEWS[index]`` (modulo their number) the viewer's active 3-D tab; returns its name."""
        self.view = int(index) % len(VIEWS)
        name = VIEWS[self.view]
        bp = blueprint(**self._bp_args, view=None if name == "orbit" else name)
        self.rec.send_blueprint(bp, make_active=True, make_default=False)
        return name

    def _close_setpoints(self) -> None:
        """The setpoint lines' last point, at the last step's time (the replay's ``t_end``)."""
        if self.rows == 0 or all(v is None for v in self._sp):
            return
        dt = float(self.scenario.dt)
        self.rec.set_time("sim_time", duration=self._t_last)
        self.rec.set_time("step", sequence=int(round(self._t_last / dt)))
        for i, b in enumerate(self.names):
            if self._sp[i] is not None and self._sp_t[i] < self._t_last:
                self.rec.log(f"race/plots/awa/{b}/setpoint", rr.Scalars(math.degrees(self._sp[i])))
                self._sp_t[i] = self._t_last

    def drain(self) -> bytes:
        """The memory sink's data so far as .rrd bytes (``mode='memory'`` only)."""
        if self.memory is None:
            raise RuntimeError("drain() needs mode='memory'")
        return self.memory.drain_as_bytes()

    def close(self, timeout: float = 2.0) -> None:
        """Flush (at most ``timeout`` seconds: a viewer that went away must not hang the end of the
        race) and disconnect."""
        try:
            self._close_setpoints()
            self.rec.flush(timeout_sec=timeout)
        finally:
            if self.memory is None:
                self.rec.disconnect()
