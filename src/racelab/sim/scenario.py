"""Scenario files (TOML): yachts and crews, wind, course, start positions and tacks, seed, limits.

Layout (every key documented in ``docs/scenario.md``)::

    name = "table1"            # required
    title = "..."              # optional
    seed = 0                   # integer >= 0
    dt_s = 0.2                 # physics step (0, 1] s
    control_dt_s = 0.2         # crew period, a whole multiple of dt_s
    t_max_s = 1800             # time limit (0, 86400] s
    end = "finish"             # or "abeam": the paper's Table 1 end of leg
    [wind]                     # racelab.wind.from_dict keys (docs/wind.md)
    [course]                   # racelab.course.from_dict keys (docs/course.md)
    [[boats]]                  # one table per boat
    name = "A"; yacht = "iacc"; x_m = 0; y_m = 0; tack = "starboard"
    [boats.crew]               # awa_ref_deg, header_threshold_deg, tack_style, profile, tailer,
                               # reef, flat, twist_paper, rudder_rate_deg_s, skill, dual_plan
    [[boats.crew.sails]]       # tailer = "dual": name, area_m2, reef, flat, twist_paper per sail
                               # (a number or a response surface {awa_deg, aws_ms | aws_kn, values})

Every problem is refused before anything runs, with a :class:`~racelab.errors.ConfigError` naming the
file, the dotted field and what is allowed.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

from racelab._toml import builtin_names, read_builtin_or_file
from racelab.errors import ConfigError, check_keys
from racelab.physics.yacht import check_range

TOP_KEYS = ("name", "title", "seed", "dt_s", "control_dt_s", "t_max_s", "end", "wind", "course", "boats",
            "interactions")
INTERACTION_KEYS = ("enabled", "crossings", "clean_air", "cover", "horizon_s", "clearance_lengths",
                    "tack_distance_lengths", "duck_clearance_lengths", "max_duck_twa_deg", "clear_air_threshold",
                    "clear_air_time_s", "cover_range_lengths", "shadow")
SHADOW_KEYS = ("enabled", "length_light_mast_heights", "length_strong_mast_heights", "tws_light_ms", "tws_strong_ms",
               "width_mast_heights", "spread", "speed_deficit", "header_deg")
BOAT_KEYS = ("name", "yacht", "x_m", "y_m", "tack", "crew", "initial")
INITIAL_KEYS = ("heading_deg", "speed_kn", "sway_kn", "heel_deg")
CREW_KEYS = ("awa_ref_deg", "header_threshold_deg", "tack_style", "profile", "tailer", "reef", "flat",
             "twist_paper", "rudder_rate_deg_s", "skill", "dual_plan", "sails")
TAILER_KINDS = ("vpp", "heel_pid", "fixed", "dual")
SAIL_KEYS = ("name", "area_m2", "reef", "flat", "twist_paper")
SURFACE_KEYS = ("awa_deg", "aws_ms", "aws_kn", "values")
#: allowed values of a dual tailer's per-sail trims: the ranges of the fixed tailer's reef, flat and
#: twist_paper keys (the same quantities, so one range each in the file format)
SAIL_TRIM_RANGES = {"reef": (0.3, 1.0), "flat": (0.1, 1.0), "twist_paper": (0.0, 1.0)}
#: response-surface grid ranges: |AWA| [deg], AWS [m/s] or [kn]
SURFACE_GRID_RANGES = {"awa_deg": (0.0, 180.0, "deg"), "aws_ms": (0.0, 60.0, "m/s"), "aws_kn": (0.0, 120.0, "kn")}


def builtin_scenarios() -> tuple[str, ...]:
    """Names of the built-in scenarios (files in ``racelab/sim/scenarios``)."""
    return builtin_names("racelab.sim", "scenarios")


def _num(d, key, path, default, lo=None, hi=None, **kw):
    if key not in d:
        if default is None:
            raise ConfigError(f"{path}{key}", "is required")
        return default
    try:
        return check_range(f"{path}{key}", d[key], lo, hi, **kw)
    except ConfigError:
        raise
    except Exception as exc:  # pragma: no cover - defensive
        raise ConfigError(f"{path}{key}", str(exc)) from None


def _str(d, key, path, default, choices=None):
    v = d.get(key, default)
    if v is None:
        raise ConfigError(f"{path}{key}", "is required")
    if not isinstance(v, str) or not v:
        raise ConfigError(f"{path}{key}", f"expected a non-empty string, got {type(v).__name__} {v!r}")
    if choices is not None and v not in choices:
        raise ConfigError(f"{path}{key}", f"{v!r} is not one of {', '.join(repr(c) for c in choices)}")
    return v


def _crew(d: Any, path: str, yacht=None):
    from racelab.crew.helmsman import PROFILES
    from racelab.sim.race import CrewSpec

    if d is None:
        return CrewSpec()
    if not isinstance(d, Mapping):
        raise ConfigError(path.rstrip("."), f"expected a table, got {type(d).__name__}")
    check_keys(d, CREW_KEYS, path.rstrip("."))
    tailer = _str(d, "tailer", path, "vpp", TAILER_KINDS)
    dual = None
    if tailer == "dual":
        for k in ("reef", "flat", "twist_paper"):
            if k in d:
                raise ConfigError(f"{path}{k}", 'is not used with tailer = "dual": give reef, flat and twist_paper '
                                                "per sail, in the [[boats.crew.sails]] tables")
        dual = _dual(d, path, yacht)
    else:
        for k in ("sails", "dual_plan"):
            if k in d:
                raise ConfigError(f"{path}{k}", f'is only used with tailer = "dual" (the crew\'s tailer is {tailer!r})')
    t_paper = _num(d, "twist_paper", path, 1.0, 0.0, 1.0)
    return CrewSpec(
        awa_ref=math.radians(_num(d, "awa_ref_deg", path, 22.0, 10.0, 60.0, unit="deg")),
        header_threshold=math.radians(_num(d, "header_threshold_deg", path, 5.0, 0.5, 45.0, unit="deg")),
        tack_style=_str(d, "tack_style", path, "pid", ("pid", "prescribed")),
        profile=_str(d, "profile", path, "come_up_peak", tuple(PROFILES)),
        tailer=tailer, dual=dual,
        reef=_num(d, "reef", path, 1.0, 0.3, 1.0), flat=_num(d, "flat", path, 1.0, 0.1, 1.0),
        twist=min(1.0 - t_paper, 0.95),
        rudder_rate=math.radians(_num(d, "rudder_rate_deg_s", path, 20.0, 1.0, 60.0, unit="deg/s")),
        skill=_num(d, "skill", path, 0.7, 0.0, 1.0))


def _grid(d: Mapping, key: str, path: str) -> list[float]:
    """A response surface's grid: a non-empty, strictly ascending list of numbers in its range."""
    lo, hi, unit = SURFACE_GRID_RANGES[key]
    field = f"{path}{key}"
    v = d[key]
    if not isinstance(v, list) or not v:
        raise ConfigError(field, f"expected a non-empty list of numbers, got {type(v).__name__} {v!r}")
    g = [check_range(f"{field}[{k}]", x, lo, hi, unit=unit) for k, x in enumerate(v)]
    for k in range(1, len(g)):
        if not g[k] > g[k - 1]:
            raise ConfigError(f"{field}[{k}]", f"the grid must be strictly ascending: {g[k]:g} {unit} follows "
                                               f"{g[k - 1]:g} {unit}")
    return g


def _trim_value(v: Any, path: str, key: str):
    """One sail's reef, flat or twist_paper: a number, or a response surface table
    ``{awa_deg = [...], aws_ms = [...] (or aws_kn), values = [[...], ...]}`` (one row per awa_deg,
    one column per aws) -> float or :class:`~racelab.crew.tailer.TrimSurface` (SI)."""
    from racelab.crew.tailer import TrimSurface
    from racelab.units import KNOT

    lo, hi = SAIL_TRIM_RANGES[key]
    field = f"{path}{key}"
    if not isinstance(v, Mapping):
        if isinstance(v, list):
            raise ConfigError(field, f"expected a number in [{lo:g}, {hi:g}] or a response surface table "
                                     "{awa_deg = [...], aws_ms = [...], values = [[...], ...]}, got a list")
        return check_range(field, v, lo, hi)
    check_keys(v, SURFACE_KEYS, field)
    sp = field + "."
    speed = [k for k in ("aws_ms", "aws_kn") if k in v]
    if len(speed) != 1:
        raise ConfigError(sp + "aws_ms", "a response surface needs exactly one of aws_ms, aws_kn"
                          + (" (got both)" if speed else ""))
    for k in ("awa_deg", "values"):
        if k not in v:
            raise ConfigError(sp + k, "is required in a response surface table (awa_deg, aws_ms or aws_kn, values)")
    awa = _grid(v, "awa_deg", sp)
    sk = speed[0]
    aws = _grid(v, sk, sp)
    vals = v["values"]
    shape = f"{len(awa)} rows (one per awa_deg) of {len(aws)} numbers (one per {sk})"
    if not isinstance(vals, list) or len(vals) != len(awa):
        got = f"{len(vals)} rows" if isinstance(vals, list) else f"{type(vals).__name__} {vals!r}"
        raise ConfigError(sp + "values", f"expected {shape}, got {got}")
    rows = []
    for r, row in enumerate(vals):
        if not isinstance(row, list) or len(row) != len(aws):
            got = f"{len(row)} numbers" if isinstance(row, list) else f"{type(row).__name__} {row!r}"
            raise ConfigError(f"{sp}values[{r}]", f"expected {len(aws)} numbers (one per {sk}), got {got}")
        rows.append(tuple(check_range(f"{sp}values[{r}][{c}]", x, lo, hi) for c, x in enumerate(row)))
    scale = KNOT if sk == "aws_kn" else 1.0
    try:
        return TrimSurface(awa=tuple(math.radians(a) for a in awa), aws=tuple(a * scale for a in aws),
                           values=tuple(rows))
    except ConfigError as exc:   # e.g. two grid points that coincide once converted
        raise ConfigError(sp + {"awa": "awa_deg", "aws": sk}.get(exc.field, exc.field), exc.detail) from None


def _dual(d: Mapping, path: str, yacht):
    """``tailer = "dual"``: the crew's ``dual_plan`` and ``[[boats.crew.sails]]`` -> DualTailerParams."""
    from racelab.crew.fleet_kernels import DUAL_MAX_SAILS
    from racelab.crew.tailer import DualTailerParams, SailTrim

    plans = yacht.rig.plans if yacht is not None else ()
    plan = d.get("dual_plan", 0)
    listing = ", ".join(f"{k} = {p.name}" for k, p in enumerate(plans))
    if isinstance(plan, bool) or not isinstance(plan, int) or plan < 0 or (plans and plan >= len(plans)):
        rng = f"[0, {len(plans) - 1}]" if plans else ">= 0"
        raise ConfigError(f"{path}dual_plan", f"expected a sail plan index {rng}"
                          + (f" ({listing})" if plans else "") + f", got {plan!r}")
    field = f"{path}sails"
    v = d.get("sails")
    if v is None:
        raise ConfigError(field, 'is required with tailer = "dual": one [[boats.crew.sails]] table per sail '
                                 "(name, area_m2, reef, flat, twist_paper)")
    if not isinstance(v, list) or not v or not all(isinstance(s, Mapping) for s in v):
        raise ConfigError(field, "expected one or more [[boats.crew.sails]] tables (name, area_m2, reef, flat, "
                                 f"twist_paper), got {type(v).__name__} {v!r}")
    if len(v) > DUAL_MAX_SAILS:
        raise ConfigError(field, f"{len(v)} sails: a dual tailer trims at most {DUAL_MAX_SAILS}")
    rig_sails = {s.name: s for s in yacht.rig.sails} if yacht is not None else {}
    plan_sails = plans[plan].sails if plans else ()
    sails, seen = [], set()
    for k, s in enumerate(v):
        sp = f"{field}[{k}]."
        check_keys(s, SAIL_KEYS, sp.rstrip("."))
        name = _str(s, "name", sp, None)
        if name in seen:
            raise ConfigError(f"{sp}name", f"sail {name!r} is given twice: each sail once")
        seen.add(name)
        if name in rig_sails and name not in plan_sails:
            raise ConfigError(f"{sp}name", f"the yacht's sail {name!r} is not in sail plan {plan} "
                                           f"({plans[plan].name}: {', '.join(plan_sails)}): set dual_plan ({listing})")
        if "area_m2" in s or name not in rig_sails:
            if "area_m2" not in s:
                have = ", ".join(rig_sails) or "none"
                raise ConfigError(f"{sp}area_m2", f"is required: the yacht has no sail named {name!r} to take it "
                                                  f"from (its sails: {have})")
            area = _num(s, "area_m2", sp, None, 0.0, 5000.0, lo_open=True, unit="m2")
        else:
            area = float(rig_sails[name].area)
        trims = {key: _trim_value(s.get(key, 1.0), sp, key) for key in SAIL_TRIM_RANGES}
        sails.append(SailTrim(name=name, area=area, **trims))
    return DualTailerParams(sails=tuple(sails), plan=plan)


def _bool(d, key, path, default):
    v = d.get(key, default)
    if not isinstance(v, bool):
        raise ConfigError(f"{path}{key}", f"expected true or false, got {type(v).__name__} {v!r}")
    return v


def _interactions(d: Any, n_boats: int, path: str = "interactions."):
    """The ``[interactions]`` table -> InteractionParams (or None = off). Absent: on for a fleet
    (more than one boat), off for a solo race. Field ranges are InteractionParams' own."""
    from racelab.sim.interact import InteractionParams
    from racelab.wind.shadow import ShadowParams

    if d is None:
        return InteractionParams() if n_boats > 1 else None
    if not isinstance(d, Mapping):
        raise ConfigError(path.rstrip("."), f"expected a table, got {type(d).__name__}")
    check_keys(d, INTERACTION_KEYS, path.rstrip("."))
    if not _bool(d, "enabled", path, True):
        return None
    dflt, deg = InteractionParams(), math.pi / 180.0
    sh = d.get("shadow", {})
    shadow = dflt.shadow
    if sh is False:
        shadow = None
    elif isinstance(sh, Mapping):
        check_keys(sh, SHADOW_KEYS, path + "shadow")
        sp = path + "shadow."
        if not _bool(sh, "enabled", sp, True):
            shadow = None
        else:
            s0 = ShadowParams()
            try:
                shadow = ShadowParams(
                    length_light=_num(sh, "length_light_mast_heights", sp, s0.length_light, 0.0, 50.0),
                    length_strong=_num(sh, "length_strong_mast_heights", sp, s0.length_strong, 0.0, 50.0),
                    tws_light=_num(sh, "tws_light_ms", sp, s0.tws_light, 0.0, 30.0, unit="m/s"),
                    tws_strong=_num(sh, "tws_strong_ms", sp, s0.tws_strong, 0.0, 40.0, unit="m/s"),
                    width=_num(sh, "width_mast_heights", sp, s0.width, 0.0, 10.0),
                    spread=_num(sh, "spread", sp, s0.spread, 0.0, 2.0),
                    speed_deficit=_num(sh, "speed_deficit", sp, s0.speed_deficit, 0.0, 1.0),
                    header=_num(sh, "header_deg", sp, s0.header / deg, -45.0, 45.0, unit="deg") * deg)
            except ConfigError as exc:
                if exc.field.startswith(sp):
                    raise
                raise ConfigError(sp + exc.field, exc.detail) from None
    elif sh is not True:
        raise ConfigError(path + "shadow", f"expected a table or true/false, got {type(sh).__name__} {sh!r}")
    try:
        return InteractionParams(
            shadow=shadow, crossings=_bool(d, "crossings", path, dflt.crossings),
            clean_air=_bool(d, "clean_air", path, dflt.clean_air), cover=_bool(d, "cover", path, dflt.cover),
            horizon=_num(d, "horizon_s", path, dflt.horizon, unit="s"),
            clearance=_num(d, "clearance_lengths", path, dflt.clearance),
            tack_distance=_num(d, "tack_distance_lengths", path, dflt.tack_distance),
            duck_clearance=_num(d, "duck_clearance_lengths", path, dflt.duck_clearance),
            max_duck_twa=_num(d, "max_duck_twa_deg", path, dflt.max_duck_twa / deg, unit="deg") * deg,
            clear_air_threshold=_num(d, "clear_air_threshold", path, dflt.clear_air_threshold),
            clear_air_time=_num(d, "clear_air_time_s", path, dflt.clear_air_time, unit="s"),
            cover_range=_num(d, "cover_range_lengths", path, dflt.cover_range))
    except ConfigError as exc:
        if exc.field.startswith(path):
            raise
        names = {"horizon": "horizon_s", "clearance": "clearance_lengths", "tack_distance": "tack_distance_lengths",
                 "duck_clearance": "duck_clearance_lengths", "max_duck_twa": "max_duck_twa_deg",
                 "clear_air_time": "clear_air_time_s", "cover_range": "cover_range_lengths"}
        raise ConfigError(path + names.get(exc.field, exc.field), exc.detail) from None


def _initial(d: Any, path: str):
    """A given initial state (heading, surge, sway, heel) instead of the VPP regime values."""
    if d is None:
        return None
    if not isinstance(d, Mapping):
        raise ConfigError(path.rstrip("."), f"expected a table, got {type(d).__name__}")
    check_keys(d, INITIAL_KEYS, path.rstrip("."))
    heading = _num(d, "heading_deg", path, None, 0.0, 360.0, hi_open=True, unit="deg")
    speed = _num(d, "speed_kn", path, None, 0.0, 40.0, unit="kn")
    sway = _num(d, "sway_kn", path, 0.0, -5.0, 5.0, unit="kn")
    heel = _num(d, "heel_deg", path, 0.0, -60.0, 60.0, unit="deg")
    kn = 1852.0 / 3600.0
    return (math.radians(heading), speed * kn, sway * kn, math.radians(heel))


def scenario_from_dict(d: Mapping, *, base_dir: str | Path | None = None):
    """Build a :class:`racelab.sim.race.Scenario` from a plain dict (a parsed TOML file)."""
    from racelab.course import from_dict as course_from_dict
    from racelab.sim.loop import control_steps
    from racelab.sim.race import BoatSpec, Scenario
    from racelab.wind import from_dict as wind_from_dict
    from racelab.yachts import load_yacht

    if not isinstance(d, Mapping):
        raise ConfigError("scenario", "a scenario is a TOML table")
    check_keys(d, TOP_KEYS, "")
    name = _str(d, "name", "", None)
    seed = d.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError("seed", f"expected an integer >= 0, got {seed!r}")
    dt = _num(d, "dt_s", "", 0.2, 0.0, 1.0, lo_open=True, unit="s")
    cdt = _num(d, "control_dt_s", "", dt, 0.0, 60.0, lo_open=True, unit="s")
    control_steps(dt, cdt)
    t_max = _num(d, "t_max_s", "", 3600.0, 0.0, 86400.0, lo_open=True, unit="s")
    end = _str(d, "end", "", "finish", ("finish", "abeam"))
    if "wind" not in d:
        raise ConfigError("wind", "is required (a [wind] table)")
    if "course" not in d:
        raise ConfigError("course", "is required (a [course] table)")
    wind = wind_from_dict(d["wind"], path="wind", base_dir=base_dir)
    course = course_from_dict(d["course"], path="course")
    boats_d = d.get("boats")
    if not isinstance(boats_d, list) or not boats_d:
        raise ConfigError("boats", "needs at least one [[boats]] table")
    boats = []
    for i, b in enumerate(boats_d):
        path = f"boats[{i}]."
        if not isinstance(b, Mapping):
            raise ConfigError(path.rstrip("."), f"expected a table, got {type(b).__name__}")
        check_keys(b, BOAT_KEYS, path.rstrip("."))
        yname = _str(b, "yacht", path, None)
        try:
            yacht = load_yacht(yname if base_dir is None or not yname.endswith((".toml", ".mat"))
                               else str(Path(base_dir) / yname))
        except ConfigError as exc:
            raise ConfigError(f"{path}yacht", str(exc)) from None
        boats.append(BoatSpec(name=_str(b, "name", path, f"boat{i + 1}"), yacht=yacht,
                              x=_num(b, "x_m", path, 0.0, -1e5, 1e5, unit="m"),
                              y=_num(b, "y_m", path, 0.0, -1e5, 1e5, unit="m"),
                              tack=_str(b, "tack", path, "starboard", ("starboard", "port")),
                              crew=_crew(b.get("crew"), path + "crew.", yacht),
                              initial=_initial(b.get("initial"), path + "initial.")))
    return Scenario(name=name, title=str(d.get("title", "")), boats=tuple(boats), wind=wind, course=course,
                    seed=seed, dt=dt, control_dt=cdt, t_max=t_max, end=end,
                    interactions=_interactions(d.get("interactions"), len(boats)))


def load_scenario(name_or_path: str | Path):
    """A built-in scenario by name, or a TOML file."""
    d, origin, base = read_builtin_or_file("scenario", name_or_path, "racelab.sim", "scenarios")
    try:
        return scenario_from_dict(d, base_dir=base)
    except ConfigError as exc:
        raise ConfigError(exc.field, f"{exc.detail} (in {origin})") from None
