"""``racelab sail``: a person at the helm; and the ``--inputs`` replay helper for ``racelab race``.

    racelab sail SCENARIO --helm BOAT [--speed X] [--priority normal|high|realtime] [--camera-min-distance M] [--camera-max-distance M]
                 [--no-viewer | --viewer spawn|serve|URL] [--out DIR] [--seed N] [--no-record]

Wire it in ``racelab.cli.build_parser``: ``from racelab.helm.cli import register; register(sub)``.
For ``racelab race SCENARIO --inputs A=FILE`` (repeatable): ``navigators_from_inputs(
parse_inputs_option(args.inputs), scenario)`` gives ``run_race``'s ``navigators``.
pygame and rerun are imported inside the handler only.
"""

from __future__ import annotations

from racelab.helm.inputs import navigators_from_inputs, parse_inputs_option  # noqa: F401 (re-exported)


def register(subparsers) -> None:
    """Add the ``sail`` sub-command to ``racelab``'s sub-parsers."""
    ps = subparsers.add_parser("sail", help="sail a boat yourself: the helm console, paced to the wall clock")
    ps.add_argument("scenario", help="built-in name (see 'racelab scenarios') or a scenario .toml file")
    ps.add_argument("--helm", required=True, metavar="BOAT", help="the boat you sail (e.g. A in test_case_1)")
    ps.add_argument("--speed", type=float, default=1.0, help="x real time, 0.1..100 (>1 for practice) [1]")
    ps.add_argument("--camera-min-distance", type=float, default=50.0, metavar="M",
                    help="closest camera distance [m], 10..20000 [50]")
    ps.add_argument("--camera-max-distance", type=float, default=5000.0, metavar="M",
                    help="farthest camera distance [m], 10..20000 [5000]; limits the overview of the race")
    ps.add_argument("--viewer", default="spawn",
                    help="live Rerun view: 'spawn' a viewer, 'serve' gRPC, or a rerun+http://host:port/proxy URL [spawn]")
    ps.add_argument("--no-viewer", action="store_true", help="no live Rerun view")
    ps.add_argument("--out", default="recordings", help="folder for the recording [recordings]")
    ps.add_argument("--seed", type=int, help="override the scenario's seed")
    ps.add_argument("--no-record", action="store_true", help="do not write a recording")
    ps.add_argument("--engine", choices=("fleet", "reference"), default="fleet",
                    help="race engine: the compiled fleet engine with the scenario's interactions, or the "
                         "reference Python loop (no interactions) [fleet]")
    ps.add_argument("--priority", choices=("normal", "high", "realtime"), default=None,
                    help="how hard to ask the OS to wake the paced loop on time: 'high' = nice -10, 'realtime' = "
                         "SCHED_RR (Linux); falls back where not permitted [realtime at up to 1x, else high]")
    ps.set_defaults(func=_cmd_sail)


def _cmd_sail(args) -> int:
    import sys

    from racelab.helm.session import sail

    out = sail(args.scenario, args.helm, speed=args.speed, cam_min=args.camera_min_distance,
               cam_max=args.camera_max_distance, viewer=None if args.no_viewer else args.viewer, out=args.out,
               seed=args.seed, record=not args.no_record, engine=args.engine, priority=args.priority)
    aborted = out["aborted"]
    if aborted and aborted.startswith("interrupted"):
        print(f"racelab: race stopped early: {aborted}", file=sys.stderr)
        return 130
    if aborted and aborted != "stopped by the caller":
        print(f"racelab: race stopped early: {aborted}", file=sys.stderr)
        return 1
    return 0
