"""Wall-clock pacing of a race and its jitter.

:class:`Pacer` holds the simulation to ``speed`` x real time: step ``k`` at simulation time ``t`` is
due at wall time ``t0 + (t - t_sim0) / speed``; :meth:`Pacer.wait` sleeps until then and records the
*lateness* (wall time after the wait minus the due time, >= 0; a step whose computation, drawing and
streaming took longer than its share arrives late). A pause shifts the origin, so the time spent
paused is not counted. :meth:`Pacer.stats` summarises the lateness (the step jitter) in ms.

:func:`bench_realtime` runs a scenario paced, optionally streaming live to a memory sink, and
returns the figures (no window: the console's drawing is measured separately in
:func:`racelab.helm.console.bench_console`).
"""

from __future__ import annotations

import math
import time

import numpy as np

from racelab.errors import ConfigError

SPEED_RANGE = (0.1, 100.0)
PRIORITIES = ("normal", "high", "realtime")


def auto_priority(speed: float) -> str:
    """The default: 'realtime' when the race runs at up to 1x real time (the loop sleeps most of each
    step, and on-time steps are what a real-time study needs), 'high' when faster (a practice run that
    may keep a core busy should not preempt the rest of the machine)."""
    return "realtime" if check_speed(speed) <= 1.0 else "high"


def raise_priority(priority: str = "high") -> str:
    """Ask the OS to wake the paced loop on time; returns what was granted ('normal', 'high', 'realtime').

    On a busy machine the scheduler, not the race, makes steps late: at load 6-7 on 2 cores (other
    jobs in other containers) the paced loop with the console and the live stream was late by more
    than 20 ms on 2.7 % of its steps at normal priority, 2.0 % at nice -15, 0.7 % (max 29 ms) under
    round-robin real-time scheduling (``racelab bench --realtime``). ``'high'``: nice -10 (helps against
    load in the same session only); ``'realtime'``: ``SCHED_RR`` at the lowest real-time priority (it
    preempts ordinary processes; the loop sleeps between steps, and Linux keeps 5 % of each second for
    the rest). Each falls back to the next lower level where the OS refuses (no privilege, not Linux).
    """
    import os

    if priority not in PRIORITIES:
        raise ConfigError("--priority", f"{priority!r} is not one of {', '.join(PRIORITIES)}")
    if priority != "normal" and hasattr(os, "getpriority"):
        _SAVED.setdefault("nice", os.getpriority(os.PRIO_PROCESS, 0))
    if priority == "realtime" and hasattr(os, "sched_setscheduler"):
        try:
            os.sched_setscheduler(0, os.SCHED_RR, os.sched_param(os.sched_get_priority_min(os.SCHED_RR)))
            return "realtime"
        except (PermissionError, OSError):
            priority = "high"
    if priority in ("high", "realtime"):
        try:
            if os.getpriority(os.PRIO_PROCESS, 0) > -10:
                os.setpriority(os.PRIO_PROCESS, 0, -10)
            return "high"
        except (PermissionError, OSError, AttributeError):
            pass
    return "normal"


_SAVED: dict = {}     # the process's nice value before raise_priority


def restore_priority(granted: str) -> None:
    """Undo :func:`raise_priority` for the rest of the process (normal scheduling, the nice value it had)."""
    import os

    try:
        if granted == "realtime":
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
        if granted in ("high", "realtime") and "nice" in _SAVED:
            os.setpriority(os.PRIO_PROCESS, 0, _SAVED.pop("nice"))
    except (PermissionError, OSError, AttributeError):
        pass


def check_speed(speed: float) -> float:
    try:
        s = float(speed)
    except (TypeError, ValueError):
        raise ConfigError("--speed", f"must be a number in [{SPEED_RANGE[0]:g}, {SPEED_RANGE[1]:g}], got {speed!r}") from None
    if not (math.isfinite(s) and SPEED_RANGE[0] <= s <= SPEED_RANGE[1]):
        raise ConfigError("--speed", f"must lie in [{SPEED_RANGE[0]:g}, {SPEED_RANGE[1]:g}] x real time, got {speed!r}")
    return s


class Pacer:
    """Hold simulation time to ``speed`` x the wall clock and measure each step's lateness."""

    def __init__(self, speed: float = 1.0, clock=time.perf_counter, sleep=time.sleep):
        self.speed = check_speed(speed)
        self.clock, self.sleep = clock, sleep
        self._origin: tuple[float, float] | None = None   # (wall, sim) of the pacing origin
        self.lateness: list[float] = []                    #: per step [s]
        self.slept: list[float] = []                       #: time spent waiting, per step [s]
        self.sim_times: list[float] = []
        self._pause_wall: float | None = None

    def wait(self, t: float) -> float:
        """Sleep until simulation time ``t`` is due; returns (and records) the lateness [s]."""
        now = self.clock()
        if self._origin is None:
            self._origin = (now, float(t))
        due = self._origin[0] + (float(t) - self._origin[1]) / self.speed
        slept = 0.0
        if due > now:
            self.sleep(due - now)
            slept = self.clock() - now
            now += slept
        late = max(0.0, now - due)
        self.lateness.append(late)
        self.slept.append(slept)
        self.sim_times.append(float(t))
        return late

    def pause(self) -> None:
        if self._pause_wall is None:
            self._pause_wall = self.clock()

    def resume(self) -> None:
        if self._pause_wall is not None and self._origin is not None:
            self._origin = (self._origin[0] + self.clock() - self._pause_wall, self._origin[1])
        self._pause_wall = None

    def set_speed(self, speed: float, t: float) -> None:
        """Change the speed from simulation time ``t`` on (re-anchors the origin)."""
        self.speed = check_speed(speed)
        self._origin = (self.clock(), float(t))

    def stats(self) -> dict:
        """Step lateness figures in ms: mean, p50, p95, p99, max; steps; fraction late by > 20 ms."""
        a = np.asarray(self.lateness, float) * 1e3
        if a.size == 0:
            return {"steps": 0}
        return {"steps": int(a.size), "speed": self.speed, "mean_ms": float(a.mean()),
                "p50_ms": float(np.percentile(a, 50)), "p95_ms": float(np.percentile(a, 95)),
                "p99_ms": float(np.percentile(a, 99)), "max_ms": float(a.max()),
                "late_over_20ms": float(np.mean(a > 20.0))}


def format_stats(s: dict) -> str:
    if not s.get("steps"):
        return "step jitter: no paced steps"
    return (f"step jitter at {s['speed']:g}x over {s['steps']} steps: mean {s['mean_ms']:.2f} ms, "
            f"p95 {s['p95_ms']:.2f} ms, p99 {s['p99_ms']:.2f} ms, max {s['max_ms']:.2f} ms, "
            f"{100 * s['late_over_20ms']:.2f} % of steps > 20 ms late")


def machine_stalls(duration: float = 20.0, period: float = 0.005) -> dict:
    """How late the OS wakes a process that does nothing: ``time.sleep(period)`` in a loop for ``duration``
    seconds, each wake-up's lateness (the time slept beyond ``period``) in ms. The paced loop's late
    steps can be no rarer than these stalls (measured on the 2-core VM of session 5: with SCHED_FIFO
    priority and no load, 5 wake-ups in 40 s more than 20 ms late, the worst 34 ms). Returns
    ``machine_probe_s``, ``machine_wakeups``, ``machine_late_p99_ms``, ``machine_late_max_ms`` and
    ``machine_late_over_20ms_per_min``."""
    if not (isinstance(duration, (int, float)) and 0.0 < duration <= 3600.0):
        raise ConfigError("duration", f"{duration!r} s is outside the allowed range (0, 3600] s")
    if not (isinstance(period, (int, float)) and 0.0 < period <= 1.0):
        raise ConfigError("period", f"{period!r} s is outside the allowed range (0, 1] s")
    late = []
    prev = time.perf_counter()
    end = prev + duration
    while prev < end:
        time.sleep(period)
        now = time.perf_counter()
        late.append(now - prev - period)
        prev = now
    g = 1e3 * np.asarray(late)
    return {"machine_probe_s": float(duration), "machine_wakeups": int(g.size),
            "machine_late_p99_ms": float(np.percentile(g, 99)), "machine_late_max_ms": float(g.max()),
            "machine_late_over_20ms_per_min": float(np.count_nonzero(g > 20.0)) * 60.0 / float(duration)}


def bench_realtime(scenario="test_case_1", *, boat: str | None = "A", speed: float = 1.0, t_max: float = 60.0,
                   stream: str | None = "memory", console: bool = False, priority: str = "normal",
                   probe_s: float = 20.0) -> dict:
    """Run ``t_max`` seconds of ``scenario`` paced at ``speed`` and return the jitter figures.

    ``stream``: None, ``'memory'`` (live Rerun logging to an in-memory sink: the logging cost
    without a viewer) or ``'serve'`` (a local gRPC server). ``console=True`` also draws the helm
    console in a (dummy if no display) pygame window each step. ``boat`` gets a HumanNavigator
    (with its shadow) so that the person's navigator is measured too; 2 s of the race run unpaced first
    (compiling or loading the kernels is not jitter). ``cpu_s`` is this process's
    CPU time (all threads), ``load_avg_1min`` the machine's load at the end: lateness on a loaded
    machine is the scheduler's, not the race's. ``priority``: :func:`raise_priority` for the run (restored
    after it); ``priority_granted`` says what the OS allowed. ``probe_s`` seconds before the run, at
    the same priority, :func:`machine_stalls` measures how late the OS wakes an idle process
    (``machine_*``; 0 = no probe): compare ``machine_late_over_20ms_per_min`` with the loop's
    ``late_over_20ms_per_min``, the same count per minute of wall time.
    """
    import dataclasses

    from racelab.helm.inputs import human_navigator
    from racelab.sim.run import run
    from racelab.sim.scenario import load_scenario

    sc = load_scenario(scenario) if isinstance(scenario, str) else scenario
    sc = dataclasses.replace(sc, t_max=float(t_max))
    from racelab.crew.human import HumanNavigator
    from racelab.helm.session import HelmSession

    nav = human_navigator(sc, boat) if boat else HumanNavigator(shadow=False)
    navs = {boat: nav} if boat else {}
    live = None
    if stream:
        from racelab.record.live import LiveStream
        live = LiveStream(sc, mode=stream, human=boat)
    view = None
    if console:
        from racelab.helm.console import HelmConsole
        view = HelmConsole(sc, boat, navigator=nav)
    session = HelmSession(nav, console=view, live=live, speed=speed)
    pacer = session.pacer
    busy: list[float] = []

    def on_step(t, step, x, controls, new_events, wind=None):     # ``wind``: every boat's, for the stream
        w0 = time.perf_counter()
        out = session(t, step, x, controls, new_events, wind=wind)
        busy.append(time.perf_counter() - w0 - pacer.slept[-1])     # the hook's work, not its wait
        return out

    # warm-up: 2 s of the same race unpaced (numba compiles or loads the per-step engine's kernels at
    # their first call: seconds that are not the loop's jitter)
    run(dataclasses.replace(sc, t_max=min(2.0, float(t_max))),
        navigators={boat: human_navigator(sc, boat)} if boat else {})
    granted = raise_priority(priority)
    try:
        stalls = machine_stalls(probe_s) if probe_s else {}
        w, cpu = time.perf_counter(), time.process_time()
        run(sc, navigators=navs, on_step=on_step)
        wall, cpu = time.perf_counter() - w, time.process_time() - cpu
    finally:
        restore_priority(granted)
    if live is not None:
        live.close()
    if view is not None:
        view.close()
    out = pacer.stats()
    import os

    out.update({"streamed_rows": session.streamed, "scenario": sc.name, "sim_s": float(t_max), "wall_s": wall, "cpu_s": cpu,
                "load_avg_1min": os.getloadavg()[0], "cores": os.cpu_count(), "stream": stream or "none",
                "console": bool(console), "priority_granted": granted, "hook_mean_ms": 1e3 * float(np.mean(busy)) if busy else math.nan,
                "hook_max_ms": 1e3 * float(np.max(busy)) if busy else math.nan})
    late = out.get("late_over_20ms")
    if late is not None and wall > 0:
        out["late_over_20ms_per_min"] = float(late) * float(out.get("steps", 0)) * 60.0 / wall
    out.update(stalls)
    return out
