"""One entry point for a race: the compiled fleet engine by default, the reference loop on request.

``run(sc)`` is what ``racelab race``, ``racelab sail`` and input-log replays call, so that a
person's live race and its replay go through the same engine and agree bit for bit.

* ``engine="fleet"`` (default): :func:`racelab.sim.fleet.run_fleet` with the scenario's fleet
  interactions (``Scenario.interactions``: wind shadows, port/starboard crossings, clean air,
  covering); boats in ``navigators`` are sailed by a Python :class:`~racelab.sim.race.RaceCrew`
  around the given navigator (a person at the helm, an input-log replay), the rest by the compiled
  crews. With interactions off it equals the reference loop's race bit for bit (tests/sim/test_fleet.py).
* ``engine="reference"``: :func:`racelab.sim.race.run_race`, the per-boat Python loop, the reference
  the compiled crews are tested against. It has no fleet interactions: every boat sails as if alone.
"""

from __future__ import annotations

from racelab.errors import ConfigError
from racelab.sim.race import RaceCrew, RaceResult, Scenario, run_race

ENGINES = ("fleet", "reference")


def run(sc: Scenario, *, engine: str = "fleet", navigators: dict | None = None, on_step=None,
        interactions="scenario") -> RaceResult:
    """Run the race ``sc``; the same scenario, seed, engine (and input logs) give the same race.

    Parameters
    ----------
    sc : Scenario
    engine : {'fleet', 'reference'}
    navigators : dict, optional
        Boat name -> a navigator replacing the automatic one (``step(ctx, helm)``, ``new_leg(leg, t)``).
    on_step : callable, optional
        ``on_step(t, step, x, controls, new_events)`` after each step (pacing, live streaming); a
        truthy return stops the race. Both engines also pass ``wind=StepWind(aws, awa, tws, twd)``
        (:class:`racelab.sim.loop.StepWind`: the step's wind at every boat, read-only (N,) arrays in
        m/s and rad, equal to the log's row) to a hook that declares a ``wind`` parameter or
        ``**kwargs`` (the signature is read once, :func:`racelab.sim.loop.step_hook`); 5-argument
        hooks are called as before. The arrays are the engine's working buffers: copy what you keep.
    interactions : 'scenario', None or InteractionParams
        The fleet engine's interactions: the scenario's (default), none, or these.
    """
    if engine not in ENGINES:
        raise ConfigError("engine", f"{engine!r} is not one of {', '.join(ENGINES)}")
    navigators = dict(navigators or {})
    names = {b.name for b in sc.boats}
    unknown = set(navigators) - names
    if unknown:
        raise ConfigError("navigators", f"no boat named {sorted(unknown)} in scenario {sc.name!r} "
                                        f"(boats: {sorted(names)})")
    if engine == "reference":
        return run_race(sc, navigators=navigators, on_step=on_step)
    from racelab.sim.fleet import run_fleet

    inter = sc.interactions if interactions == "scenario" else interactions
    specs = {b.name: b for b in sc.boats}

    def factory(name, nav):
        return lambda sign: RaceCrew(specs[name], sc.course, sign, navigator=nav)

    external = {name: factory(name, nav) for name, nav in navigators.items()}
    return run_fleet(sc, interactions=inter, external=external or None, on_step=on_step)
