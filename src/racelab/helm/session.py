"""A person's race: the console, the paced loop, live streaming and the recording, joined by ``on_step``.

:class:`HelmSession` builds the :func:`racelab.sim.race.run_race` ``on_step`` hook. Each step:

1. wait for the step's wall-clock time (:class:`~racelab.helm.pacing.Pacer`, ``speed`` x real time;
   ``speed=None`` runs unpaced, for tests) and record the lateness;
2. read the keyboard / joystick (:meth:`HelmConsole.poll`), which queues the actions on the
   :class:`~racelab.crew.human.HumanNavigator` (they apply at the next control step); while paused,
   keep polling and drawing, then shift the pacing origin by the pause;
3. update and (at most ``fps`` times a second of wall time) redraw the console;
4. stream the step live (:class:`racelab.record.live.LiveStream`), if any, at most ``stream_hz``
   rows a second of wall time (every step at 1x; events of skipped steps go with the next row), with
   the step's wind at every boat (the hook's ``wind``, :class:`racelab.sim.loop.StepWind`, which the
   engines hand to it because it declares the parameter), so every boat's AWA/TWS/TWD/VMG and sails
   are streamed;
5. return True (stop the race) when the window was closed or Esc pressed.

:func:`sail` runs the whole thing and records the race like any other (``write_race`` + ``write_rrd``)
plus ``inputs_<boat>.csv`` (the input log, replayable with ``racelab race SCENARIO --inputs``) and
``helm.json`` (pacing figures, settings) in the race folder, also when the race was stopped by
closing the window or Ctrl-C (then marked incomplete).
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

from racelab.helm.pacing import Pacer, format_stats


class HelmSession:
    """The per-step hook of a person's race (see the module docstring)."""

    def __init__(self, navigator, *, console=None, live=None, speed: float | None = 1.0, fps: float = 30.0,
                 human_index: int = 0, stream_hz: float = 20.0):
        self.nav = navigator
        self.console = console
        self.live = live
        self.pacer = Pacer(speed) if speed is not None else None
        self.fps = float(fps)
        self._last_draw = -math.inf
        self.human_index = human_index
        self.stream_hz = float(stream_hz)
        self._last_stream = -math.inf
        self._pending: list = []
        self.steps = 0
        self.streamed = 0

    @property
    def speed_is_unpaced(self) -> bool:
        return self.pacer is None

    def flush_stream(self, t, step, x, controls, wind=None):
        """Stream the last step if it was skipped (call after the race; ``wind``: that step's
        :class:`~racelab.sim.loop.StepWind`, e.g. :func:`last_wind` of the log, optional)."""
        if self.live is not None and self._pending:
            self._stream(t, step, x, controls, wind)

    def _stream(self, t, step, x, controls, wind):
        kw = {} if wind is None else {"wind": wind}    # a live sink without ``wind`` still works without it
        self.live.log_step(t, step, x, controls, self._pending, obs=self.nav.last_ctx, **kw)
        self._pending = []

    def __call__(self, t, step, x, controls, new_events, wind=None):
        if self.pacer is not None:
            self.pacer.wait(t)
        con = self.console
        if con is not None:
            con.poll()
            if self.live is not None and con.mapper.view != self.live.view:
                self.live.set_view(con.mapper.view)
            if con.paused:
                if self.pacer is not None:
                    self.pacer.pause()
                while con.paused and not con.quit:
                    con.draw()
                    time.sleep(1.0 / self.fps)
                    con.poll()
                if self.pacer is not None:
                    self.pacer.resume()
            con.update(t, x, controls, new_events)
            now = time.perf_counter()
            if now - self._last_draw >= 1.0 / self.fps:
                self._last_draw = now
                con.draw()
        if self.live is not None:
            # at most stream_hz rows a second of wall time (all steps at 1x with 0.2 s steps; every
            # k-th at higher speeds); the skipped steps' events go with the next row, at their times
            self._pending.extend(new_events)
            now = time.perf_counter()
            if now - self._last_stream >= 1.0 / self.stream_hz - 1e-4 or self.speed_is_unpaced:
                self._last_stream = now
                self._stream(t, step, x, controls, wind)   # logged now: the engine's arrays need no copy
                self.streamed += 1
        self.steps += 1
        return bool(con is not None and con.quit)


def last_wind(log):
    """The wind of a :class:`~racelab.sim.loop.RaceLog`'s last row as a :class:`~racelab.sim.loop.StepWind`
    (what the ``on_step`` hook got at that step)."""
    from racelab.sim.loop import StepWind

    return StepWind(log.aws[-1], log.awa[-1], log.tws[-1], log.twd[-1])


def sail(scenario, boat: str, *, speed: float = 1.0, cam_min: float = 50.0, cam_max: float = 5000.0,
         viewer: str | None = "spawn", out="recordings", seed: int | None = None, record: bool = True,
         size=(1200, 720), engine: str = "fleet", priority: str | None = None) -> dict:
    """Sail ``boat`` of ``scenario`` (a name, a file or a Scenario) in the console; returns a summary dict.

    ``viewer``: None (no live stream) or a :class:`~racelab.record.live.LiveStream` mode
    (``'spawn'``, ``'serve'``, ``'memory'``, a URL). ``engine``: :func:`racelab.sim.run.run`'s (the
    fleet engine, with the scenario's interactions, by default); the input log records it, and
    ``racelab race --inputs`` replays with it. ``priority``: how hard to ask the OS for an on-time
    wake-up (:func:`racelab.helm.pacing.raise_priority`: 'normal', 'high', 'realtime'; None =
    :func:`~racelab.helm.pacing.auto_priority` of the speed; restored after the race; the summary's
    ``priority`` says what was granted).
    """
    import dataclasses

    from racelab.errors import ConfigError
    from racelab.helm.console import HelmConsole, check_camera_limits
    from racelab.helm.inputs import human_navigator, write_input_log
    from racelab.helm.pacing import PRIORITIES, auto_priority, check_speed, raise_priority, restore_priority
    from racelab.sim.run import ENGINES, run
    from racelab.sim.scenario import load_scenario

    if engine not in ENGINES:
        raise ConfigError("--engine", f"{engine!r} is not one of {', '.join(ENGINES)}")
    sc = load_scenario(scenario) if isinstance(scenario, (str, Path)) else scenario
    if seed is not None:
        if not isinstance(seed, int) or seed < 0:
            raise ConfigError("--seed", f"expected an integer >= 0, got {seed!r}")
        sc = dataclasses.replace(sc, seed=seed)
    speed = check_speed(speed)
    priority = auto_priority(speed) if priority is None else priority
    if priority not in PRIORITIES:
        raise ConfigError("--priority", f"{priority!r} is not one of {', '.join(PRIORITIES)}")
    cam_min, cam_max = check_camera_limits(cam_min, cam_max)
    nav = human_navigator(sc, boat)
    names = [b.name for b in sc.boats]
    live = None
    if viewer:
        from racelab.record.live import LiveStream
        for mode in (viewer, "serve") if viewer == "spawn" else (viewer,):
            try:
                live = LiveStream(sc, mode=mode, human=boat)
            except ConfigError:
                raise
            except Exception as exc:     # no display, no viewer binary, port taken...: fall back, or sail without
                print(f"racelab: live viewer ({mode}) unavailable: {exc}", file=sys.stderr)
                continue
            if live.url:
                print(f"live viewer ({mode}): {live.url}" + (f"  (connect: rerun {live.url})" if mode == "serve" else ""))
            break
        else:
            print("racelab: sailing without the live viewer", file=sys.stderr)
    views = ("orbit",)
    if live is not None:
        from racelab.record.live import VIEWS as views
    try:
        console = HelmConsole(sc, boat, navigator=nav, cam_min=cam_min, cam_max=cam_max, size=size, views=views)
    except BaseException:
        if live is not None:
            live.close()
        raise
    session = HelmSession(nav, console=console, live=live, speed=speed, human_index=names.index(boat))
    w0 = time.perf_counter()
    granted = raise_priority(priority)
    try:
        res = run(sc, engine=engine, navigators={boat: nav}, on_step=session)
        lg = res.log
        if len(lg.t):
            session.flush_stream(float(lg.t[-1]), len(lg.t) - 1, lg.states[-1], {k: v[-1] for k, v in lg.controls.items()},
                                 wind=last_wind(lg))
    finally:
        restore_priority(granted)
        console.close()
        if live is not None:
            live.close()
    wall = time.perf_counter() - w0
    stats = session.pacer.stats()
    print(res.summary())
    print(format_stats(stats))
    summary = {"scenario": sc.name, "seed": sc.seed, "boat": boat, "speed": speed, "camera_limits_m": [cam_min, cam_max],
               "wall_s": wall, "sim_s": float(res.log.t[-1]) if len(res.log.t) else 0.0, "jitter": stats,
               "actions": len(nav.actions), "aborted": res.log.aborted, "folder": None, "priority": granted}
    if record:
        from racelab.record import write_race
        from racelab.record.rerun_rec import write_rrd

        out = Path(out)
        complete = res.log.aborted is None
        folder = write_race(res, out, complete=complete)
        rrd = write_rrd(res, out / f"{folder.name}.rrd")
        write_input_log(folder / f"inputs_{boat}.csv", nav.actions,
                        meta={"scenario": sc.name, "boat": boat, "seed": sc.seed, "dt_s": sc.dt,
                              "control_dt_s": sc.control_dt, "engine": engine})
        lat = [round(v * 1e3, 3) for v in session.pacer.lateness]
        (folder / "helm.json").write_text(json.dumps({**summary, "folder": str(folder), "lateness_ms": lat},
                                                     default=str))
        summary["folder"] = str(folder)
        state = "complete" if complete else f"INCOMPLETE ({res.log.aborted})"
        print(f"recorded ({state}): {rrd} and tables in {folder}/; input log {folder / f'inputs_{boat}.csv'} "
              f"(replay: racelab race {sc.name} --seed {sc.seed} --inputs {boat}={folder / f'inputs_{boat}.csv'})")
    summary["result"] = res
    return summary
