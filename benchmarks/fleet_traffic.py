"""Traffic on a windward-leeward course: how often 20-boat fleets collide, fail to finish, and luff off the wind.

    .venv/bin/python benchmarks/fleet_traffic.py [--spacings 40,42.5,...,97.5] [--boats 20] [--laps 2]

The stress test of the interaction rules beyond the test fleets of ``tests/sim/test_interact.py`` (which
beat to one mark): ``fleet_scenario(N, spacing)`` (test case 1's boat, wind and crews) on a 1 NM
``windward_leeward_course`` of ``laps`` laps, one race per start spacing, every interaction on. Runs on
the fleets meet at both marks, boats bearing away onto the run meet boats still beating, and the
runs of the first lap meet the beats of the second.

Per race and in total (one JSON object per line, then a ``total`` line):

* ``overlaps`` / ``box_overlaps``: pairs whose hulls (outlines, :func:`racelab.sim.interact.collisions`)
  or LOA x BOA boxes overlapped while both raced; ``min_clearance_m``; ``near_misses``;
* ``unfinished``: boats not finished by ``t_max`` (3600 s);
* ``mean_elapsed_s`` of the finishers;
* ``offwind_ducks`` / ``offwind_luff_gt60``: ducks and avoidances begun at |TWA| > 100 deg, and how
  many luffed more than 60 deg above that course before their ``duck_end``;
* ``overlaps_at``: the hull overlaps by where the pair was at its closest (``W`` / ``L``: one boat within
  150 m of that mark, else ``leg``) and ``overlaps_opposite``: those with the two on opposite tacks or gybes;
* ``returns_wrong_side`` / ``returns_beyond_gate``: navigator ``return`` events (rule 7b), a mark passed on
  the wrong side or outside its gate radius, and ``finish_returns``. In 20-boat races nearly every
  windward-mark rounding had one (about 30 a race, against 3 with the interactions off): boats keeping
  clear near the mark pass it on the wrong side, and sail back round it through the fleet;
* the count of each interaction event kind.

The races are deterministic (the same code gives the same figures), but the outcome of one race is
chaotic in the rules' details: compare versions on the total over many spacings, not on one race
(the default is 24 races, about 2-3 minutes; twelve proved too few). Measured, never asserted.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time

import numpy as np

from racelab.course import windward_leeward_course
from racelab.physics.dynamics import S
from racelab.sim.fleet import fleet_scenario, run_fleet
from racelab.sim.interact import collisions

KINDS = ("hold", "duck", "avoid", "mark_room", "cross_tack", "clear_air_tack", "cover_tack", "suppressed",
         "finish_return")


def offwind_luffs(result, *, start_twa_deg: float = 100.0, luff_deg: float = 60.0) -> tuple[int, int]:
    """(ducks and avoidances begun at |TWA| > start_twa_deg, those that luffed more than luff_deg above
    their starting |TWA| before their duck_end)."""
    st, twd, t = result.log.states, result.log.twd, result.log.t
    dt = t[1] - t[0]
    ends: dict[int, list[float]] = {}
    for e in result.events:
        if e[3] == "duck_end":
            ends.setdefault(e[1], []).append(e[0])
    n = big = 0
    for e in result.events:
        if e[2] != "navigator" or e[3] not in ("duck", "avoid", "mark_room"):
            continue
        i, k = e[1], min(int(round(e[0] / dt)), t.size - 1)
        twa = np.abs(np.mod(twd[:, i] - st[:, i, S.PSI] + np.pi, 2 * np.pi) - np.pi)
        if twa[k] <= math.radians(start_twa_deg):
            continue
        n += 1
        t_end = min([x for x in ends.get(i, []) if x > e[0]] or [e[0] + 60.0])
        seg = twa[k:int(round(t_end / dt)) + 1]
        if math.degrees(twa[k] - np.nanmin(seg)) > luff_deg:
            big += 1
    return n, big


def overlap_places(result, c, marks, *, near: float = 150.0) -> tuple[dict, int]:
    """The hull overlaps of ``c`` (:func:`collisions`) by place ({mark name or 'leg': count}: a mark when one
    boat of the pair was within ``near`` [m] of it at the closest point) and how many were between boats
    on opposite tacks or gybes."""
    st, twd, t = result.log.states, result.log.twd, result.log.t
    where: dict = {}
    opposite = 0
    for k in np.nonzero(c.overlap)[0]:
        a, b = c.pairs[k]
        j = min(int(round(c.t_clearance[k] / (t[1] - t[0]))), t.size - 1)
        place = "leg"
        for name, mx, my in marks:
            if min(math.hypot(st[j, a, 0] - mx, st[j, a, 1] - my), math.hypot(st[j, b, 0] - mx, st[j, b, 1] - my)) < near:
                place = name
                break
        where[place] = where.get(place, 0) + 1
        tw = [np.mod(twd[j, i] - st[j, i, S.PSI] + np.pi, 2 * np.pi) - np.pi for i in (a, b)]
        opposite += int((tw[0] >= 0.0) != (tw[1] >= 0.0))
    return where, opposite


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spacings", default=",".join(f"{40 + 2.5 * k:g}" for k in range(24)),
                    help="start spacings [m], comma-separated")
    ap.add_argument("--boats", type=int, default=20)
    ap.add_argument("--laps", type=int, default=2)
    args = ap.parse_args()
    total: dict = {"races": 0, "overlaps": 0, "box_overlaps": 0, "unfinished": 0, "near_misses": 0,
                   "offwind_ducks": 0, "offwind_luff_gt60": 0, "overlaps_opposite": 0, "returns_wrong_side": 0,
                   "returns_beyond_gate": 0, "finish_returns": 0, "overlaps_at": {}, "min_clearance_m": math.inf}
    elapsed = []
    for sp in (float(s) for s in args.spacings.split(",")):
        sc = fleet_scenario(args.boats, spacing=sp, t_max=3600.0)
        sc = dataclasses.replace(sc, course=windward_leeward_course(1852.0, laps=args.laps), name=f"wl{sp:g}")
        t0 = time.perf_counter()
        r = run_fleet(sc)
        wall = time.perf_counter() - t0
        c, box = collisions(r), collisions(r, shape="rectangle")
        fin = [b["elapsed_s"] for b in r.boats if b["status"] == "finished"]
        n_off, n_big = offwind_luffs(r)
        kinds = {k: sum(1 for e in r.events if e[2] == "navigator" and e[3] == k) for k in KINDS}
        marks = {(m.name, m.x, m.y) for m in sc.course.marks}
        where, opposite = overlap_places(r, c, sorted(marks))
        rets = [e for e in r.events if e[2] == "navigator" and e[3] == "return"]
        wrong = sum(1 for e in rets if e[5].get("gate_offset", 0.0) < 0.0)
        row = {"spacing_m": sp, "overlaps": c.n_overlaps, "box_overlaps": box.n_overlaps,
               "min_clearance_m": round(float(c.min_clearance), 2), "near_misses": c.n_near_misses,
               "unfinished": args.boats - len(fin), "mean_elapsed_s": round(float(np.mean(fin)), 1) if fin else None,
               "offwind_ducks": n_off, "offwind_luff_gt60": n_big, "overlaps_at": where,
               "overlaps_opposite": opposite, "returns_wrong_side": wrong, "returns_beyond_gate": len(rets) - wrong,
               "finish_returns": kinds["finish_return"], "events": kinds, "wall_s": round(wall, 1)}
        print(json.dumps(row), flush=True)
        total["races"] += 1
        for k in ("overlaps", "box_overlaps", "unfinished", "near_misses", "offwind_ducks", "offwind_luff_gt60",
                  "overlaps_opposite", "returns_wrong_side", "returns_beyond_gate", "finish_returns"):
            total[k] += row[k]
        for k, v in where.items():
            total["overlaps_at"][k] = total["overlaps_at"].get(k, 0) + v
        total["min_clearance_m"] = min(total["min_clearance_m"], row["min_clearance_m"])
        elapsed += fin
    total["mean_elapsed_s"] = round(float(np.mean(elapsed)), 1) if elapsed else None
    print(json.dumps({"total": total}))


if __name__ == "__main__":
    main()
