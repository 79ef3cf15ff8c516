"""Cost of streaming a fleet race live to Rerun: ms per streamed step and per boat per streamed step.

    .venv/bin/python benchmarks/live_stream.py [--boats 10,20,100] [--steps 100] [--repeats 3]

For each fleet size N, ``fleet_scenario(N)`` (test case 1's boat, wind and crews, every interaction
on) is raced once by the fleet engine with an ``on_step`` hook that keeps a copy of what each step
hands the hook (states, controls, the step's events, ``wind``: the :class:`racelab.sim.loop.StepWind`
the helm session passes on). Those steps are then streamed through
:class:`racelab.record.live.LiveStream` (``mode='memory'``, ``wind=`` given, as the helm session
streams them) and only :meth:`~racelab.record.live.LiveStream.log_step` is timed, so the figures
are the streaming alone, not the physics.

Figures per N (one JSON object per line; the median of ``repeats`` runs of the same steps, with
the min and max: on a shared 2-core machine the spread is the machine's load):

* ``ms_per_step``: wall time of one ``log_step`` call (steps 1 .. ``steps``; step 0, which logs
  every boat's crew lanes and the parts' pivots for the first time, is ``first_step_ms``);
* ``ms_per_boat_step``: the same divided by N;
* ``thread_cpu_ms_per_step``: CPU time of the calling thread alone per step (what the race loop
  pays; less sensitive to the machine's load than the wall time);
* ``cpu_ms_per_step``: process CPU time per step (all threads: it includes the SDK's batcher and
  encoder threads, which compete for the same 2 cores as the race);
* ``drain_ms``: the memory sink's flush and ``drain()`` after the steps; ``mb``: the .rrd size (the
  same rows in fewer, larger chunks when the steps come faster: the SDK's batcher cuts a chunk per
  entity every 200 ms, and these steps are not paced);
* ``load_avg``: the machine's 1-minute load average after the runs.

Measured, never asserted. Figures before and after the fleet-batched ``log_step``: docs/helm.md,
"Live viewer".
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time

import numpy as np

from racelab.record.live import LiveStream
from racelab.sim.fleet import fleet_scenario
from racelab.sim.loop import StepWind
from racelab.sim.run import run


def capture(n_boats: int, n_steps: int) -> tuple:
    """(scenario, steps): the first ``n_steps + 1`` steps of ``fleet_scenario(n_boats)`` (bench_fleet's
    spacing) as the hook got them, copied: (t, step, x, controls, events, wind)."""
    sc = fleet_scenario(n_boats, spacing=max(30.0, 4000.0 / n_boats))
    sc = dataclasses.replace(sc, t_max=(n_steps + 2) * sc.dt)
    steps: list = []

    def on_step(t, step, x, controls, ev, wind):
        steps.append((float(t), int(step), np.array(x), {k: np.array(v) for k, v in controls.items()}, list(ev),
                      StepWind(*(np.array(a) for a in wind))))
        return len(steps) > n_steps

    run(sc, engine="fleet", on_step=on_step)
    return sc, steps


def stream_once(sc, steps) -> dict:
    """Stream ``steps`` through a fresh memory LiveStream; the timings of one run."""
    live = LiveStream(sc, mode="memory", human=sc.boats[0].name)
    t, step, x, c, ev, w = steps[0]
    w0 = time.perf_counter()
    live.log_step(t, step, x, c, ev, wind=w)
    first = time.perf_counter() - w0
    wall = cpu = own = 0.0
    for t, step, x, c, ev, w in steps[1:]:
        c0, o0, w0 = time.process_time(), time.thread_time(), time.perf_counter()
        live.log_step(t, step, x, c, ev, wind=w)
        wall += time.perf_counter() - w0
        own += time.thread_time() - o0
        cpu += time.process_time() - c0
    w0 = time.perf_counter()
    live.close()
    data = live.drain()
    drain = time.perf_counter() - w0
    k = max(len(steps) - 1, 1)
    return {"ms": 1e3 * wall / k, "thread_ms": 1e3 * own / k, "cpu_ms": 1e3 * cpu / k, "first_ms": 1e3 * first,
            "drain_ms": 1e3 * drain, "mb": len(data) / 1e6}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--boats", default="10,20,100", help="fleet sizes, comma-separated")
    ap.add_argument("--steps", type=int, default=100, help="streamed steps per run (after step 0)")
    ap.add_argument("--repeats", type=int, default=3, help="runs per fleet size (median, min, max)")
    args = ap.parse_args(argv)
    for n in (int(s) for s in args.boats.split(",")):
        sc, steps = capture(n, args.steps)
        runs = [stream_once(sc, steps) for _ in range(args.repeats)]
        ms = [r["ms"] for r in runs]
        med = float(np.median(ms))
        print(json.dumps({"boats": n, "steps": len(steps) - 1,
                          "ms_per_step": round(med, 2), "ms_per_step_min": round(min(ms), 2),
                          "ms_per_step_max": round(max(ms), 2), "ms_per_boat_step": round(med / n, 4),
                          "thread_cpu_ms_per_step": round(float(np.median([r["thread_ms"] for r in runs])), 2),
                          "cpu_ms_per_step": round(float(np.median([r["cpu_ms"] for r in runs])), 2),
                          "first_step_ms": round(float(np.median([r["first_ms"] for r in runs])), 1),
                          "drain_ms": round(float(np.median([r["drain_ms"] for r in runs])), 1),
                          "mb": round(runs[0]["mb"], 2), "load_avg": round(os.getloadavg()[0], 2)}), flush=True)


if __name__ == "__main__":
    main()
