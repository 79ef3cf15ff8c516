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
``race/meta``                           a static note: live, who sails which boat
``race/log/{b}``                        the step's events (TextLog; who='human' and 'shadow' included)
``race/boats/{b}/follow``               position + heading (no heel): the chase cameras' frame;
                                        the replay's viewpoint cameras (``.../cams/...``, ``race/cams/...``)

:meth:`LiveStream.set_view` makes one of :data:`VIEWS` the active 3-D tab (the console's V key).

Timelines ``sim_time`` (duration) and ``step`` (sequence), as in the file.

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
from racelab.record.rerun_rec import (APP_ID, CAMERAS, FIXED_CAMERAS, KNOT, SHEET_LIMIT, _course_statics,
                                      _event_text, _LEVELS, _log_boat_cameras, _log_fixed_cameras, _log_yacht_statics,
                                      _pose_quat, _quat_z, _wrap_deg, blueprint, boat_color)

MODES = ("spawn", "serve", "memory")
#: the live viewer's viewpoints (the replay's, :data:`racelab.record.rerun_rec.CAMERAS` on the person's
#: boat and the fixed ones); index 0 is the free orbit view
VIEWS = ("orbit", *CAMERAS, *FIXED_CAMERAS)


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
        who = f"**{human}** is sailed by a person (racelab sail); " if human else ""
        self.rec.log("race/meta", rr.TextDocument(
            f"# {scenario.name} (live)\n\n{who}boats: {', '.join(self.names)}; seed {scenario.seed}; "
            f"dt {scenario.dt} s.\n\nThe full recording is written when the race ends.",
            media_type="text/markdown"), static=True)

    def _statics(self):
        rec, sc = self.rec, self.scenario
        rec.log("race", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        tws, twd = float(getattr(sc.wind, "tws", 5.0)), float(getattr(sc.wind, "twd", 0.0))
        from racelab.sim.race import beat_target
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

    def log_step(self, t: float, step: int, x, controls: dict, events=(), obs=None, wind=None) -> None:
        """Log one step: states ``x`` (N, 8), actuators, the step's events ``(t, i, who, kind, detail,
        values)``.

        ``wind`` (optional): the step's wind at every boat, anything with arrays (N,) ``awa`` [rad],
        ``tws`` [m/s], ``twd`` [rad] (the engines' :class:`racelab.sim.loop.StepWind`, ``aws`` unused):
        then AWA/TWS/TWD/VMG, the sheeting angle and the sails are logged for every boat, as in the
        replay. Without it, ``obs`` (optional: the person's boat's NavContext or Observation) gives
        them for the person's boat only. Everything is logged before returning: nothing is kept.
        """
        rec = self.rec
        rec.set_time("sim_time", duration=float(t))
        rec.set_time("step", sequence=int(step))
        x = np.asarray(x, float)
        delta = np.asarray(controls["delta"], float)
        if wind is not None:
            # every boat's plot values at once (the replay's formulas, rerun_rec._send_race)
            awa = np.asarray(wind.awa, float)
            twd = np.asarray(wind.twd, float)
            twa = np.mod(twd - x[:, S.PSI] + np.pi, 2.0 * np.pi) - np.pi
            beta = -np.clip(awa / 2.0, -SHEET_LIMIT, SHEET_LIMIT)
            rows = {"awa": _wrap_deg(awa), "tws": np.asarray(wind.tws, float) / KNOT, "twd": np.degrees(twd) % 360.0,
                    "vmg": (x[:, S.U] * np.cos(twa) + x[:, S.V] * np.sin(twa)) / KNOT}
        for i, b in enumerate(self.names):
            s = x[i]
            if not np.all(np.isfinite(s)):
                continue
            base = f"race/boats/{b}"
            pos = np.array([s[S.X], s[S.Y], 0.0])
            rec.log(f"{base}/yacht", rr.Transform3D(translation=pos, quaternion=_pose_quat(s[S.PSI], s[S.PHI])))
            rec.log(f"{base}/follow", rr.Transform3D(translation=pos, quaternion=_quat_z(math.pi / 2 - float(s[S.PSI]))))
            g = self._pivots[b]
            rec.log(f"{base}/yacht/rudder", rr.Transform3D(translation=g["rudder_pivot"],
                                                           quaternion=_quat_z(float(delta[i]))))
            if self._prev is not None and np.all(np.isfinite(self._prev[i])):
                p0 = np.array([self._prev[i][S.X], self._prev[i][S.Y], 0.0])
                rec.log(f"{base}/track", rr.LineStrips3D([[p0, pos]]))
            rec.log(f"race/plots/speed/{b}", rr.Scalars(float(s[S.U]) / KNOT))
            rec.log(f"race/plots/heel/{b}", rr.Scalars(math.degrees(float(s[S.PHI]))))
            rec.log(f"race/plots/rudder/{b}", rr.Scalars(math.degrees(float(delta[i]))))
            for q in ("reef", "flat", "twist"):           # slow: logged when they change
                v = float(controls[q][i])
                if self._trim.get((b, q)) != v:
                    self._trim[(b, q)] = v
                    rec.log(f"race/plots/{q}/{b}", rr.Scalars(v))
            if wind is not None:
                self._log_wind(b, g, float(beta[i]), {q: float(v[i]) for q, v in rows.items()})
            elif b == self.human and obs is not None:
                o = getattr(obs, "obs", obs)
                self._log_wind(b, g, -min(max(o.awa / 2.0, -SHEET_LIMIT), SHEET_LIMIT),
                               {"awa": float(_wrap_deg(o.awa)), "tws": o.tws / KNOT, "twd": math.degrees(o.twd) % 360.0,
                                "vmg": (o.u * math.cos(o.twa) + o.v * math.sin(o.twa)) / KNOT})
        dt = float(self.scenario.dt)
        for ev in events:                 # at their own times (a decimated stream hands several steps' events)
            tt, i, who, kind, detail, values = ev
            i = int(i)
            if float(tt) != float(t):
                rec.set_time("sim_time", duration=float(tt))
                rec.set_time("step", sequence=int(round(float(tt) / dt)))
            path = f"race/log/{self.names[i]}" if 0 <= i < len(self.names) else "race/log/race"
            rec.log(path, rr.TextLog(_event_text(who, kind, detail, values), level=_LEVELS.get(who, "INFO")))
        self._prev = x.copy()
        self.rows += 1

    def _log_wind(self, b: str, g: dict, beta: float, rows: dict) -> None:
        """One boat's sails (sheeting angle ``beta`` [rad]) and its wind plots (``rows``: display units)."""
        rec = self.rec
        for sail in ("main", "jib"):
            rec.log(f"race/boats/{b}/yacht/{sail}", rr.Transform3D(translation=g[f"{sail}_pivot"], quaternion=_quat_z(beta)))
        rec.log(f"race/plots/sheet/{b}", rr.Scalars(math.degrees(beta)))
        for q, v in rows.items():
            rec.log(f"race/plots/{q}/{b}", rr.Scalars(v))

    def set_view(self, index: int) -> str:
        """Make viewpoint ``VIEWS[index]`` (modulo their number) the viewer's active 3-D tab; returns its name."""
        self.view = int(index) % len(VIEWS)
        name = VIEWS[self.view]
        bp = blueprint(**self._bp_args, view=None if name == "orbit" else name)
        self.rec.send_blueprint(bp, make_active=True, make_default=False)
        return name

    def drain(self) -> bytes:
        """The memory sink's data so far as .rrd bytes (``mode='memory'`` only)."""
        if self.memory is None:
            raise RuntimeError("drain() needs mode='memory'")
        return self.memory.drain_as_bytes()

    def close(self, timeout: float = 2.0) -> None:
        """Flush (at most ``timeout`` seconds: a viewer that went away must not hang the end of the
        race) and disconnect."""
        try:
            self.rec.flush(timeout_sec=timeout)
        finally:
            if self.memory is None:
                self.rec.disconnect()
