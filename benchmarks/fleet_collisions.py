"""Collisions on the 29 upwind test fleets of docs/fleet.md ("Collisions"): hull and box overlaps per race.

    .venv/bin/python benchmarks/fleet_collisions.py

The fleets (20 IACC yachts of test case 1 on its course and wind, t_max 3600 s, every interaction on):
``fleet_scenario(20, spacing=s)`` all on starboard and with every second boat on port, s = 50, 60, 70,
80, 90, 100, 120 m; for s = 60, 80, 100 m every third boat on port, every second on port 50, 100 and
150 m behind the line, and an 800 m finish line. One JSON object per race (``hull`` / ``box``: pairs
whose hull outlines / LOA x BOA boxes overlapped, ``min_clearance_m``, ``encounters`` within three
lengths, the crossing decisions, ``dnf``), then a ``total`` line: races with a hull / box overlap,
the smallest and the median of the races' smallest clearances, encounters, decisions, DNF boats.
About 2-4 minutes. Measured, never asserted (tests/sim/test_interact.py asserts two of these races).
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np

from racelab.sim.fleet import fleet_scenario, run_fleet
from racelab.sim.interact import collisions


def both_tacks(sc, every: int = 2, behind: float = 0.0):
    """Every ``every``-th boat on port, ``behind`` [m] further from the line."""
    return dataclasses.replace(sc, boats=tuple(
        dataclasses.replace(b, tack="port" if k % every == 1 else "starboard", y=b.y - behind * (k % every))
        for k, b in enumerate(sc.boats)))


def fleets():
    """(name, scenario) of the 29 races."""
    def base(s, **kw):
        return fleet_scenario(20, spacing=s, t_max=3600.0, **kw)
    out = []
    for s in (50, 60, 70, 80, 90, 100, 120):
        out += [(f"starboard-{s}m", base(s)), (f"both-tacks-{s}m", both_tacks(base(s)))]
    for s in (60, 80, 100):
        out.append((f"every-third-port-{s}m", both_tacks(base(s), every=3)))
        out += [(f"port-{b:g}m-behind-{s}m", both_tacks(base(s), behind=b)) for b in (50.0, 100.0, 150.0)]
        out.append((f"finish-800m-{s}m", base(s, finish_width=800.0)))
    return out


def main() -> None:
    tot = {"races": 0, "races_hull_overlap": 0, "races_box_overlap": 0, "encounters": 0, "cross_tack": 0,
           "duck": 0, "hold": 0, "dnf": 0}
    mins = []
    for name, sc in fleets():
        r = run_fleet(sc)
        c, box = collisions(r), collisions(r, shape="rectangle")
        kinds = {k: sum(1 for e in r.events if e[2] == "navigator" and e[3] == k and "other" in (e[5] or {}))
                 for k in ("cross_tack", "duck", "hold")}
        dnf = sum(1 for b in r.boats if b["status"] != "finished")
        print(json.dumps({"race": name, "hull": c.n_overlaps, "box": box.n_overlaps,
                          "min_clearance_m": round(float(c.min_clearance), 2), "encounters": c.n_encounters,
                          **kinds, "dnf": dnf}), flush=True)
        tot["races"] += 1
        tot["races_hull_overlap"] += int(c.n_overlaps > 0)
        tot["races_box_overlap"] += int(box.n_overlaps > 0)
        tot["encounters"] += c.n_encounters
        tot["dnf"] += dnf
        for k, v in kinds.items():
            tot[k] += v
        mins.append(float(c.min_clearance))
    tot["min_clearance_m"] = round(min(mins), 2)
    tot["median_min_clearance_m"] = round(float(np.median(mins)), 2)
    print(json.dumps({"total": tot}))


if __name__ == "__main__":
    main()
