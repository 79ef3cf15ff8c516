"""The Set-up page's model: the paper's five set-up stages (section 4.2a) as editable fields over a
scenario TOML and its yachts, with range checks, a TOML writer and the race subprocess.

Stages: (1) scenario -- limits, wind, course; (2) crew -- per boat; (3) hull, appendages and rudder;
(4) rig and sails -- per yacht; (5) initialisation -- start positions, tacks, initial state.

The dashboard may not import ``racelab.sim`` or ``racelab.yachts``: built-in scenarios and yachts are
read as TOML files (:mod:`racelab.dashboard.data`), and the ranges below repeat those documented in
``docs/scenario.md`` and ``docs/yacht-format.md``. They catch typing slips with a message naming the
field and its allowed range; ``racelab race`` validates the saved file completely before it runs.

Defaults: a field whose key the scenario loader fills in when a file leaves it out has that value
as :attr:`Field.default` (``end = "finish"``, ``seed = 0``, ``dt_s = 0.2``, ``t_max_s = 3600``, a boat's
``tack = "starboard"``, the crew's ``skill = 0.7``): :func:`field_value` shows it for a file without
the key, and a blank input leaves the key out again, so every built-in scenario loads into the form
and saves back as the same race. ``control_dt_s`` left blank is ``dt_s``, as in the loader.

Crew: ``tailer`` is one of :data:`TAILER_KINDS`. A ``dual`` tailer (docs/scenario.md, "Dual tailer")
takes ``dual_plan`` (an index into the yacht's sail plans) and per boat as many sail slots as the
yacht's largest plan has sails, ``boats[i].crew.sails[j].{name, area_m2, reef, flat, twist_paper}``
(trims as numbers; a response-surface table already in the file is kept, not edited); an empty slot
writes no ``[[boats.crew.sails]]`` table. :func:`validate` repeats the loader's rules for it (no
crew-level reef/flat/twist_paper with ``dual``, no sails or dual_plan without it, a yacht's sail must
be in the plan, another name needs ``area_m2``, each name once, at most :data:`DUAL_MAX_SAILS` sails).
"""

from __future__ import annotations

import copy
import math
import re
import subprocess
import sys
import threading
from dataclasses import dataclass
from pathlib import Path

from racelab.errors import ConfigError

__all__ = ["Field", "STAGES", "scenario_fields", "field_value", "get_path", "set_path", "apply_values", "validate",
           "to_toml", "save_scenario", "RaceProcess"]

STAGES = ("1 Scenario", "2 Crew", "3 Hull, appendages and rudder", "4 Rig and sails", "5 Initialisation")


@dataclass(frozen=True)
class Field:
    stage: int            #: index into STAGES
    path: str             #: dotted path: "wind.tws_ms", "boats[1].crew.awa_ref_deg", "yachts.iacc.hull.lwl"
    label: str
    kind: str = "float"   #: float, int, str, choice
    lo: float | None = None
    hi: float | None = None
    unit: str = ""
    choices: tuple = ()
    lo_open: bool = False
    hi_open: bool = False
    optional: bool = False
    #: the scenario loader's value when the file leaves the key out (racelab.sim.scenario; None: no
    #: default). Shown by :func:`field_value`; such a field is optional: blank leaves the key out.
    default: object = None

    def range_text(self) -> str:
        if self.kind == "choice":
            return "one of " + ", ".join(map(str, self.choices))
        if self.lo is None and self.hi is None:
            return ""
        lo = "(" if self.lo_open else "["
        hi = ")" if self.hi_open else "]"
        return f"{lo}{self.lo:g}, {self.hi:g}{hi}" + (f" {self.unit}" if self.unit else "")

    def hint(self) -> str:
        """The allowed range and, if any, the loader's default (the Set-up page shows it beside the input)."""
        r = self.range_text()
        if self.default is None:
            return r
        d = f"{self.default:g}" if isinstance(self.default, float) else str(self.default)
        return f"{r}; default {d}" if r else f"default {d}"


_SCENARIO = [
    Field(0, "name", "name", "str"),
    Field(0, "title", "title", "str", optional=True),
    # the loader's defaults (racelab.sim.scenario.scenario_from_dict): a file may leave these out
    Field(0, "seed", "seed", "int", 0, 2**63 - 1, optional=True, default=0),
    Field(0, "dt_s", "physics step dt", "float", 0, 1, "s", lo_open=True, optional=True, default=0.2),
    Field(0, "control_dt_s", "crew period (multiple of dt; blank: = dt)", "float", 0, 60, "s", lo_open=True,
          optional=True),
    Field(0, "t_max_s", "time limit", "float", 0, 86400, "s", lo_open=True, optional=True, default=3600.0),
    Field(0, "end", "end condition", "choice", choices=("finish", "abeam"), optional=True, default="finish"),
    Field(0, "wind.tws_ms", "true wind speed", "float", 0, 40, "m/s"),
    Field(0, "wind.twd_deg", "true wind direction (from)", "float", 0, 360, "deg", hi_open=True),
    Field(0, "wind.tws_oscillation.amplitude_ms", "TWS oscillation amplitude", "float", 0, 20, "m/s", optional=True),
    Field(0, "wind.tws_oscillation.period_s", "TWS oscillation period", "float", 0, 86400, "s", lo_open=True, optional=True),
    Field(0, "wind.twd_oscillation.amplitude_deg", "TWD oscillation amplitude", "float", 0, 90, "deg", optional=True),
    Field(0, "wind.twd_oscillation.period_s", "TWD oscillation period", "float", 0, 86400, "s", lo_open=True, optional=True),
    Field(0, "course.kind", "course kind", "choice",
          choices=("paper_test_case", "paper_table1", "upwind", "windward_leeward", "triangle", "custom")),
    Field(0, "course.case", "paper test case", "int", 1, 3, optional=True),
    Field(0, "course.length_nm", "course length", "float", 0, 100, "NM", lo_open=True, optional=True),
]

#: the crew's tailers (racelab.sim.scenario.TAILER_KINDS); ``dual`` trims each sail of a sail plan on
#: its own (docs/scenario.md, "Dual tailer"): ``dual_plan`` and one ``[[boats.crew.sails]]`` table per sail
TAILER_KINDS = ("vpp", "heel_pid", "fixed", "dual")
#: a dual tailer's per-sail trims, as numbers (racelab.sim.scenario.SAIL_TRIM_RANGES; a response surface
#: table in a loaded file is kept as it is, not edited here)
DUAL_TRIMS = (("reef", "reef", 0.3, 1.0), ("flat", "flat", 0.1, 1.0),
              ("twist_paper", "twist, paper's convention", 0.0, 1.0))
#: a dual tailer's sail area (0, 5000] m2 and at most this many sails (racelab.crew.fleet_kernels.DUAL_MAX_SAILS)
DUAL_AREA_M2 = (0.0, 5000.0)
DUAL_MAX_SAILS = 7

#: the crew's fleet-tactics skill (racelab.sim.scenario: ``skill``, [0, 1], default 0.7; docs/fleet.md):
#: how early the crew acts at a port/starboard crossing, in the fleet interactions
CREW_SKILL = (0.0, 1.0, 0.7)

_CREW = [
    ("awa_ref_deg", "AWA setpoint upwind", "float", 10, 60, "deg", ()),
    ("header_threshold_deg", "tack on headers of at least", "float", 0.5, 45, "deg", ()),
    ("tack_style", "tack style", "choice", None, None, "", ("pid", "prescribed")),
    ("profile", "prescribed-tack profile", "choice", None, None, "",
     ("come_up_peak", "constant", "linear_ramp", "late_peak", "gentle")),
    ("tailer", "tailer", "choice", None, None, "", TAILER_KINDS),
    ("reef", "fixed tailer: reef (not with dual)", "float", 0.3, 1, "", ()),
    ("flat", "fixed tailer: flat (not with dual)", "float", 0.1, 1, "", ()),
    ("twist_paper", "twist, paper's convention (not with dual)", "float", 0, 1, "", ()),
    ("rudder_rate_deg_s", "helm rate limit", "float", 1, 60, "deg/s", ()),
    ("skill", "fleet-tactics skill (port/starboard crossings)", "float", CREW_SKILL[0], CREW_SKILL[1], "", ()),
]
#: crew fields with the loader's default shown on the form (not reef/flat/twist_paper: a dual crew may
#: not have them)
_CREW_DEFAULTS = {"skill": CREW_SKILL[2]}

_YACHT = [
    (2, "hull.lwl", "waterline length", 0.5, 100, "m"),
    (2, "hull.bwl", "waterline beam (<= 0.8 LWL)", 0.1, 80, "m"),
    (2, "hull.tc", "canoe-body draft (<= 0.5 BWL)", 0.01, 40, "m"),
    (2, "hull.displacement", "displacement without crew", 1, 1e7, "kg"),
    (2, "hull.cp", "prismatic coefficient", 0.40, 0.80, ""),
    (2, "hull.cm", "midship-section coefficient", 0.40, 1.00, ""),
    (2, "keel.span", "keel span", 0.02, 20, "m"),
    (2, "keel.root_chord", "keel root chord", 0.02, 20, "m"),
    (2, "keel.tip_chord", "keel tip chord (<= 1.5 root)", 0, 30, "m"),
    (2, "keel.x_fpp", "keel position from FPP", -5, 120, "m"),
    (2, "keel.sweep_deg", "keel sweep", -30, 70, "deg"),
    (2, "rudder.span", "rudder span", 0.02, 20, "m"),
    (2, "rudder.root_chord", "rudder root chord", 0.02, 20, "m"),
    (2, "rudder.tip_chord", "rudder tip chord (<= 1.5 root)", 0, 30, "m"),
    (2, "rudder.x_fpp", "rudder position from FPP (aft of keel)", -5, 120, "m"),
    (2, "rudder.sweep_deg", "rudder sweep", -30, 70, "deg"),
    (2, "stability.crew_mass", "crew mass", 0, 5e4, "kg"),
    (2, "stability.crew_arm", "crew lever", 0, 20, "m"),
    (3, "rig.mast_height", "mast height", 1, 120, "m"),
    (3, "rig.reef_min", "lowest reef", 0.1, 1, ""),
    (3, "rig.flat_min", "lowest flat", 0.1, 1, ""),
]

_INIT = [
    ("x_m", "start x (east)", "float", -1e5, 1e5, "m", ()),
    ("y_m", "start y (north)", "float", -1e5, 1e5, "m", ()),
    ("tack", "starting tack", "choice", None, None, "", ("starboard", "port")),
    ("initial.heading_deg", "initial heading (optional)", "float", 0, 360, "deg", ()),
    ("initial.speed_kn", "initial speed (optional)", "float", 0, 40, "kn", ()),
]

_TOKEN = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def _tokens(path: str):
    return [int(i) if i else k for k, i in _TOKEN.findall(path)]


def get_path(d, path: str, default=None):
    """Value at a dotted path (``boats[0].crew.awa_ref_deg``), ``default`` if absent."""
    cur = d
    for k in _tokens(path):
        try:
            cur = cur[k]
        except (KeyError, IndexError, TypeError):
            return default
    return cur


def set_path(d, path: str, value) -> None:
    """Set (or, with ``value=None``, delete) the value at a dotted path, creating tables on the way."""
    toks = _tokens(path)
    cur = d
    for k, nxt in zip(toks[:-1], toks[1:], strict=True):
        if isinstance(k, int):
            if k >= len(cur):            # a new table in an array (a dual sail slot): pad with empty ones
                if value is None:
                    return
                cur.extend({} for _ in range(k + 1 - len(cur)))
            cur = cur[k]
        else:
            if k not in cur or not isinstance(cur[k], (dict, list)):
                if value is None:
                    return
                cur[k] = [] if isinstance(nxt, int) else {}
            cur = cur[k]
    last = toks[-1]
    if value is None:
        if isinstance(cur, dict):
            cur.pop(last, None)
    else:
        cur[last] = value


def _plans(yacht: dict | None) -> list[tuple[str, list[str]]]:
    """A parsed yacht TOML's sail plans in file order (the index ``dual_plan`` counts): (name, sail names)."""
    plans = get_path(yacht or {}, "rig.plans", {}) or {}
    if not isinstance(plans, dict):
        return []
    return [(str(k), [v] if isinstance(v, str) else list(v)) for k, v in plans.items()]


def _dual_fields(i: int, name: str, crew: dict, yacht: dict | None, yachts: dict) -> list[Field]:
    """A boat's dual-tailer fields: ``dual_plan`` and sail slots ``sails[j].{name, area_m2, reef, flat,
    twist_paper}`` (as many as the yacht's largest plan has sails, or the crew already has); an empty
    slot writes no table."""
    plans = _plans(yacht)
    # the index range of any known yacht (the boat's yacht may be changed on the same form);
    # validate() checks the index against the boat's yacht as racelab.sim.scenario does
    n_plans = max([len(plans)] + [len(_plans(y)) for y in yachts.values()])
    listing = ", ".join(f"{k} = {p}" for k, (p, _) in enumerate(plans))
    out = [Field(1, f"boats[{i}].crew.dual_plan", f"{name}: dual tailer: sail plan" + (f" ({listing})" if listing else ""),
                 "int", 0, max(n_plans - 1, 0), optional=True)]
    have = crew.get("sails") if isinstance(crew.get("sails"), list) else []
    n_slots = min(max(max((len(s) for _, s in plans), default=2), len(have)), DUAL_MAX_SAILS)
    hint = "; ".join(f"{p}: {', '.join(s)}" for p, s in plans)
    lo, hi = DUAL_AREA_M2
    for j in range(n_slots):
        base, lab = f"boats[{i}].crew.sails[{j}]", f"{name}: dual sail {j + 1}"
        old = have[j] if j < len(have) and isinstance(have[j], dict) else {}
        out.append(Field(1, f"{base}.name", f"{lab}: name" + (f" ({hint})" if hint else ""), "str", optional=True))
        out.append(Field(1, f"{base}.area_m2", f"{lab}: area (default: the yacht's sail)", "float", lo, hi, "m2",
                         lo_open=True, optional=True))
        for key, label, tlo, thi in DUAL_TRIMS:
            if not isinstance(old.get(key), dict):          # a response surface stays as the file has it
                out.append(Field(1, f"{base}.{key}", f"{lab}: {label} (default 1)", "float", tlo, thi, optional=True))
    return out


def scenario_fields(scenario: dict, yachts: dict) -> list[Field]:
    """Every editable field of a scenario and its yachts (``yachts``: name -> parsed yacht TOML)."""
    fields = list(_SCENARIO)
    for i, b in enumerate(scenario.get("boats", [])):
        name = b.get("name", f"boat {i}")
        fields.append(Field(1, f"boats[{i}].yacht", f"{name}: yacht", "choice", choices=tuple(yachts)))
        for key, label, kind, lo, hi, unit, ch in _CREW:
            fields.append(Field(1, f"boats[{i}].crew.{key}", f"{name}: {label}", kind, lo, hi, unit, ch, optional=True,
                                default=_CREW_DEFAULTS.get(key)))
        fields += _dual_fields(i, name, b.get("crew") or {}, yachts.get(b.get("yacht", "iacc")), yachts)
        for key, label, kind, lo, hi, unit, ch in _INIT:
            fields.append(Field(4, f"boats[{i}].{key}", f"{name}: {label}", kind, lo, hi, unit, ch,
                                hi_open=key == "initial.heading_deg", optional=True,
                                default="starboard" if key == "tack" else None))
    used = sorted({b.get("yacht", "iacc") for b in scenario.get("boats", [])} & set(yachts))
    for y in used:
        for stage, key, label, lo, hi, unit in _YACHT:
            fields.append(Field(stage, f"yachts.{y}.{key}", f"{y}: {label}", "float", lo, hi, unit, optional=True))
        for j, s in enumerate(get_path(yachts[y], "rig.sails", []) or []):
            sn = s.get("name", f"sail {j}")
            fields.append(Field(3, f"yachts.{y}.rig.sails[{j}].area", f"{y}: {sn} area", "float", 0.05, 5000, "m2",
                                lo_open=True))
            fields.append(Field(3, f"yachts.{y}.rig.sails[{j}].z_ce", f"{y}: {sn} centre of effort height (< mast)",
                                "float", 0.1, 100, "m"))
    return fields


def field_value(f: Field, scenario: dict, yachts: dict):
    """What the form shows for ``f``: the file's value, or the loader's default (:attr:`Field.default`)
    when the file leaves the key out (None: blank)."""
    v = get_path(yachts, f.path[len("yachts."):]) if f.path.startswith("yachts.") else get_path(scenario, f.path)
    return f.default if v is None else v


def _convert(f: Field, raw):
    if raw is None or (isinstance(raw, str) and raw.strip() == ""):
        if f.optional:
            return None
        raise ConfigError(f.path, f"is required{'; allowed: ' + f.range_text() if f.range_text() else ''}")
    if f.kind == "str":
        return str(raw)
    if f.kind == "choice":
        if raw not in f.choices:
            raise ConfigError(f.path, f"unknown value {raw!r}; allowed: {', '.join(map(str, f.choices))}")
        return raw
    try:
        v = float(raw)
    except (TypeError, ValueError):
        raise ConfigError(f.path, f"expected a number, got {raw!r}; allowed: {f.range_text()}") from None
    if not math.isfinite(v):
        raise ConfigError(f.path, f"expected a finite number; allowed: {f.range_text()}")
    if f.kind == "int":
        if v != int(v):
            raise ConfigError(f.path, f"expected an integer, got {raw!r}; allowed: {f.range_text()}")
        v = int(v)
    bad_lo = f.lo is not None and (v <= f.lo if f.lo_open else v < f.lo)
    bad_hi = f.hi is not None and (v >= f.hi if f.hi_open else v > f.hi)
    if bad_lo or bad_hi:
        raise ConfigError(f.path, f"{v:g} is outside the allowed range {f.range_text()}")
    return v


def apply_values(scenario: dict, yachts: dict, fields: list[Field], values: dict) -> tuple[dict, dict, list[str]]:
    """Apply form ``values`` (path -> raw value) to copies of the scenario and yachts.

    Returns ``(scenario, yachts, errors)``; each error is one line ``field: message (allowed range)``.
    """
    sc, ya = copy.deepcopy(scenario), copy.deepcopy(yachts)
    errors = []
    for f in fields:
        if f.path not in values:
            continue
        try:
            v = _convert(f, values[f.path])
        except ConfigError as exc:
            errors.append(str(exc))
            continue
        if f.path.startswith("yachts."):
            set_path(ya, f.path[len("yachts."):], v)
        else:
            set_path(sc, f.path, v)
    for b in sc.get("boats", []):     # empty dual sail slots write no [[boats.crew.sails]] table
        crew = b.get("crew")
        if isinstance(crew, dict) and isinstance(crew.get("sails"), list):
            crew["sails"] = [s for s in crew["sails"] if s != {}]
            if not crew["sails"]:
                del crew["sails"]
    errors += validate(sc, ya)
    return sc, ya, errors


def _validate_crew(i: int, b: dict, yachts: dict) -> list[str]:
    """The tailer's cross-field rules of racelab.sim.scenario (``dual``: sails and dual_plan, per-sail
    trims instead of the crew-level ones; any other tailer: neither)."""
    crew = b.get("crew") or {}
    p = f"boats[{i}].crew."
    tailer = crew.get("tailer", "vpp")
    if tailer != "dual":
        return [f'{p}{k}: is only used with tailer = "dual" (the crew\'s tailer is {tailer!r})'
                for k in ("sails", "dual_plan") if k in crew]
    err = [f'{p}{k}: is not used with tailer = "dual": give {k} per sail ({p}sails[j].{k})'
           for k in ("reef", "flat", "twist_paper") if k in crew]
    yacht = yachts.get(b.get("yacht", "iacc"))       # None: a yacht file, checked when the race loads it
    plans = _plans(yacht)
    plan = crew.get("dual_plan", 0)
    if plans and isinstance(plan, int) and not 0 <= plan < len(plans):
        listing = ", ".join(f"{k} = {n}" for k, (n, _) in enumerate(plans))
        err.append(f"{p}dual_plan: expected a sail plan index [0, {len(plans) - 1}] ({listing}), got {plan!r}")
        plan = None
    sails = crew.get("sails") or []
    plan_sails = plans[plan][1] if isinstance(plan, int) and 0 <= plan < len(plans) else []
    if not sails:
        return err + [f'{p}sails: is required with tailer = "dual": give at least one sail\'s name '
                      f"({p}sails[0].name" + (f"; plan {plan}: {', '.join(plan_sails)}" if plan_sails else "") + ")"]
    if len(sails) > DUAL_MAX_SAILS:
        err.append(f"{p}sails: {len(sails)} sails: a dual tailer trims at most {DUAL_MAX_SAILS}")
    rig = {s.get("name") for s in get_path(yacht, "rig.sails", []) or []} if yacht is not None else None
    seen = set()
    for j, s in enumerate(sails):
        if not isinstance(s, dict):
            err.append(f"{p}sails[{j}]: expected a [[boats.crew.sails]] table (name, area_m2, reef, flat, twist_paper)")
            continue
        name = s.get("name")
        if not name:
            err.append(f"{p}sails[{j}].name: is required for a sail with trims (a sail of the yacht or any name "
                       "with area_m2)")
            continue
        if name in seen:
            err.append(f"{p}sails[{j}].name: sail {name!r} is given twice: each sail once")
        seen.add(name)
        if rig is None:
            continue
        if name in rig and plan_sails and name not in plan_sails:
            err.append(f"{p}sails[{j}].name: the yacht's sail {name!r} is not in sail plan {plan} "
                       f"({plans[plan][0]}: {', '.join(plan_sails)}): set dual_plan")
        if name not in rig and "area_m2" not in s:
            err.append(f"{p}sails[{j}].area_m2: is required: the yacht has no sail named {name!r} to take it from "
                       f"(its sails: {', '.join(sorted(rig)) or 'none'})")
    return err


def validate(scenario: dict, yachts: dict) -> list[str]:
    """Cross-field checks (the ones a single range cannot express)."""
    err = []
    dt = scenario.get("dt_s", 0.2)
    cdt = scenario.get("control_dt_s", dt)            # the loader's defaults
    if isinstance(dt, (int, float)) and isinstance(cdt, (int, float)) and dt > 0:
        n = cdt / dt
        if abs(n - round(n)) > 1e-9 or round(n) < 1:
            err.append(f"control_dt_s: must be a whole multiple (>= 1) of dt_s = {dt:g} s, got {cdt:g} s")
    names = [b.get("name") for b in scenario.get("boats", [])]
    if len(set(names)) != len(names):
        err.append("boats.name: boat names must be unique")
    for i, b in enumerate(scenario.get("boats", [])):
        ini = b.get("initial") or {}
        if ini and ("heading_deg" in ini) != ("speed_kn" in ini):
            err.append(f"boats[{i}].initial: give both heading_deg and speed_kn, or neither")
        err += _validate_crew(i, b, yachts)
    for y, d in yachts.items():
        h = d.get("hull", {})
        if h.get("bwl") and h.get("lwl") and h["bwl"] > 0.8 * h["lwl"]:
            err.append(f"yachts.{y}.hull.bwl: {h['bwl']:g} m exceeds 0.8 LWL = {0.8 * h['lwl']:g} m")
        if h.get("tc") and h.get("bwl") and h["tc"] > 0.5 * h["bwl"]:
            err.append(f"yachts.{y}.hull.tc: {h['tc']:g} m exceeds 0.5 BWL = {0.5 * h['bwl']:g} m")
        for part in ("keel", "rudder"):
            p = d.get(part, {})
            if p.get("tip_chord") is not None and p.get("root_chord") and p["tip_chord"] > 1.5 * p["root_chord"]:
                err.append(f"yachts.{y}.{part}.tip_chord: {p['tip_chord']:g} m exceeds 1.5 root_chord")
        if d.get("keel", {}).get("x_fpp") is not None and d.get("rudder", {}).get("x_fpp") is not None:
            if d["rudder"]["x_fpp"] <= d["keel"]["x_fpp"]:
                err.append(f"yachts.{y}.rudder.x_fpp: the rudder must lie aft of the keel (x_fpp > {d['keel']['x_fpp']:g} m)")
        mh = d.get("rig", {}).get("mast_height")
        for j, s in enumerate(d.get("rig", {}).get("sails", []) or []):
            if mh is not None and s.get("z_ce") is not None and s["z_ce"] >= mh:
                err.append(f"yachts.{y}.rig.sails[{j}].z_ce: {s['z_ce']:g} m must be below mast_height = {mh:g} m")
    return err


# ---------------------------------------------------------------------- TOML writer (no third-party writer)
def _toml_key(k: str) -> str:
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else _toml_str(k)


def _toml_str(s: str) -> str:
    out = s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t").replace("\r", "\\r")
    return f'"{out}"'


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _toml_str(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _is_table_array(v) -> bool:
    return isinstance(v, list) and len(v) > 0 and all(isinstance(x, dict) for x in v)


def _emit(d: dict, prefix: str, lines: list[str]) -> None:
    simple = {k: v for k, v in d.items() if not isinstance(v, dict) and not _is_table_array(v)}
    for k, v in simple.items():
        lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
    for k, v in d.items():
        name = f"{prefix}.{_toml_key(k)}" if prefix else _toml_key(k)
        if isinstance(v, dict):
            lines.append("")
            lines.append(f"[{name}]")
            _emit(v, name, lines)
        elif _is_table_array(v):
            for item in v:
                lines.append("")
                lines.append(f"[[{name}]]")
                _emit(item, name, lines)


def to_toml(d: dict, header: str = "") -> str:
    """A TOML document for nested dicts/lists of scalars (what scenario and yacht files hold)."""
    lines = [f"# {h}" for h in header.splitlines()] if header else []
    _emit(d, "", lines)
    return "\n".join(lines).strip() + "\n"


def save_scenario(scenario: dict, yachts: dict, original_yachts: dict, folder, name: str | None = None) -> Path:
    """Write the scenario as ``folder/<name>.toml`` (its ``name`` set to ``name``) and every edited
    yacht beside it; returns the scenario path.

    A yacht whose fields were changed is written as ``<scenario>_<yacht>.toml`` and the boats sailing
    it refer to that file (relative to the scenario); unchanged yachts stay built-in names.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    name = name or str(scenario.get("name", "scenario"))
    if not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
        raise ConfigError("name", f"{name!r}: use letters, digits, '_', '-', '.' only")
    sc = copy.deepcopy(scenario)
    sc["name"] = name  # the file's name is the scenario's name (and the run id's prefix)
    for y, d in yachts.items():
        if d != original_yachts.get(y):
            fname = f"{name}_{y}.toml"
            d = dict(d)
            d["name"] = f"{d.get('name', y)}_{name}"
            (folder / fname).write_text(to_toml(d, f"yacht {y} edited in the racelab dashboard for {name}"))
            for b in sc.get("boats", []):
                if b.get("yacht", "iacc") == y:
                    b["yacht"] = fname
    path = folder / f"{name}.toml"
    path.write_text(to_toml(sc, f"scenario {name}, written by the racelab dashboard Set-up page"))
    return path


class RaceProcess:
    """``racelab race FILE --out DIR`` in a subprocess, its output collected in the background."""

    def __init__(self, scenario_file, out_dir):
        self.cmd = [sys.executable, "-m", "racelab.cli", "race", str(scenario_file), "--out", str(out_dir)]
        self.proc = subprocess.Popen(self.cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.output: list[str] = []
        self._t = threading.Thread(target=self._read, daemon=True)
        self._t.start()

    def _read(self):
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self.output.append(line.rstrip("\n"))

    @property
    def returncode(self):
        return self.proc.poll()

    def status(self) -> str:
        rc = self.returncode
        state = "running" if rc is None else ("finished" if rc == 0 else f"failed (exit {rc})")
        return f"{' '.join(self.cmd[2:])}: {state}\n" + "\n".join(self.output[-20:])
