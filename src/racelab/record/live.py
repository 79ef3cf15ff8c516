"""Live streaming of a running race to the Rerun viewer (the person-at-the-helm race, :mod:`racelab.helm`).

:class:`LiveStream` logs one row per simulation step (``rr.log``, ~70 us a call: fine live, see
RECIPES.md; a finished race is written columnar by :func:`racelab.record.rerun_rec.write_rrd`). It uses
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
per yacht for the polar and the laylines); the cost is the ``rr.log`` calls, ~25-55 us each.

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
        self._trim: dict = {}
        self.rows = 0
        nb = len(self.names)
        self._mh = np.array([self._pivots[b]["mh"] for b in self.names])
        # boats grouped by yacht: the polar and the laylines are computed once per yacht and step
        groups: dict = {}
        for i, b in enumerate(scenario.boats):
            groups.setdefault(b.yacht, (b, []))[1].append(i)
        self._groups = [(spec, np.array(idx)) for spec, idx in groups.values()]
        self._leg = np.zeros(nb, dtype=int)            # each boat's leg (the race's 'mark' events)
        self._lay: dict = {}                           # (boat, side) -> the last logged layline transform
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
            for q in ("speed", "heel", "rudder", "reef", "flat", "twist", "awa", "tws", "twd", "vmg", "sheet"):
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
        rec = self.rec
        t = float(t)
        rec.set_time("sim_time", duration=t)
        rec.set_time("step", sequence=int(step))
        x = np.asarray(x, float)
        delta = np.asarray(controls["delta"], float)
        n = len(self.names)
        first = self.rows == 0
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
                if self._trim.get((b, q)) != v:
                    self._trim[(b, q)] = v
                    rec.log(f"race/plots/{q}/{b}", rr.Scalars(v))
            if wind is not None:
                self._log_sails(b, g, q_sheet[i])
                for q, v in rows.items():
                    rec.log(f"race/plots/{q}/{b}", rr.Scalars(float(v[i])))
                rec.log(f"{base}/wind", rr.Transform3D(translation=arrow[0][i], quaternion=arrow[1][i],
                                                       scale=arrow[2][i]))
                rec.log(f"race/plots/speed/{b}/target", rr.Scalars(float(target[i])))
                self._log_laylines(b, lay_o[i], lay_a[i], float(lay_len[i]))
            elif b == self.human and obs is not None:
                o = getattr(obs, "obs", obs)
                beta_h = -min(max(o.awa / 2.0, -SHEET_LIMIT), SHEET_LIMIT)
                self._log_sails(b, g, _quat_z(beta_h))
                for q, v in {"awa": float(_wrap_deg(o.awa)), "tws": o.tws / KNOT, "twd": math.degrees(o.twd) % 360.0,
                             "vmg": (o.u * math.cos(o.twa) + o.v * math.sin(o.twa)) / KNOT,
                             "sheet": math.degrees(beta_h)}.items():
                    rec.log(f"race/plots/{q}/{b}", rr.Scalars(v))
        dt = float(self.scenario.dt)
        if wind is not None:
            self._log_setpoints(t, int(step), events, start_sp, dt, finite)
        for ev in events:                 # at their own times (a decimated stream hands several steps' events)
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

    def _log_laylines(self, b: str, origin, ang, length: float) -> None:
        """One boat's two layline transforms (rerun_rec._send_race), logged only where they changed
        (latest-at keeps the rest): the whole transform when the target or the length changes (a
        new leg; upwind or not), else the rotation alone when the wind turned them."""
        q = _quat_z(ang)
        for j, side in enumerate(("starboard", "port")):
            where = (float(origin[0]), float(origin[1]), length)
            last = self._lay.get((b, side))
            path = f"race/boats/{b}/laylines/{side}"
            if last is None or last[0] != where:
                self.rec.log(path, rr.Transform3D(translation=origin, quaternion=q[j],
                                                  scale=(max(length, 1e-3), 1.0, 1.0)))
            elif last[1] != float(ang[j]):
                self.rec.log(path, rr.Transform3D.from_fields(quaternion=q[j]))
            else:
                continue
            self._lay[(b, side)] = (where, float(ang[j]))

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
