"""Yacht files: TOML and MATLAB ``.mat`` -> :class:`racelab.physics.yacht.Yacht`, and back to TOML.

One loader, one file layout (``docs/yacht-format.md``), one parameterization per quantity
(STYLE.md section 4):

* The keys of every table are the field names of the dataclasses in :mod:`racelab.physics.yacht`;
  values are SI and unsuffixed (m, kg, m2, m3, N, m/s, kg m2).
* The only exception is angles: a file gives them in degrees, and the key says so (``sweep_deg``,
  ``gz_heel_deg``). They are converted to radians here, once, and nowhere else.
* Everything that can go wrong in a file -- a missing key, an unknown key (with a "did you mean"
  suggestion), a wrong type, a value out of range -- raises :class:`racelab.errors.ConfigError`
  whose message names the full dotted path (``hull.displacement``, ``rig.sails[1].area``,
  ``keel.sweep_deg``), the allowed range where there is one, and the file it came from.

A ``.mat`` file holds a struct ``yacht`` whose fields mirror the TOML tables (the "multi-level
structures" of the paper's MATLAB users, section 4.2(a)); it is turned into the same dict and goes
through the same validation.

:func:`yacht_to_dict` / :func:`yacht_to_toml` write the same layout back. The round trip is exact
(``load_yacht(path_of(yacht_to_toml(y))) == y``) for every yacht whose angles are the radians of
some float number of degrees -- which includes every yacht that came from a file. An angle set
programmatically to an arbitrary radian value may come back 1 ulp away (the degree grid is coarser
than the radian grid near some values; see :func:`_deg_for`).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import re
import tomllib
from collections.abc import Iterator, Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from racelab.errors import ConfigError, check_keys, join_path, suggest
from racelab.physics.yacht import SAIL_KINDS, Foil, Hull, Inertia, Rig, Sail, SailPlan, Stability, Yacht

__all__ = [
    "BUILTIN",
    "KNOWN_COEFFICIENT_SETS",
    "builtin_names",
    "builtin_path",
    "coefficient_set_kinds",
    "file_keys",
    "load_yacht",
    "yacht_from_dict",
    "yacht_to_dict",
    "yacht_to_toml",
]

# --------------------------------------------------------------------------------------------
# Schema: derived from the dataclasses, so a field added in yacht.py is picked up automatically.
# --------------------------------------------------------------------------------------------

#: (class, field) pairs that are angles [rad] in the dataclass and ``<field>_deg`` [deg] in files.
_ANGLE_FIELDS = {(Foil, "sweep"), (Stability, "gz_heel")}

#: Sail coefficient sets known when racelab.physics.sails cannot be imported (it normally can; the
#: registry :data:`racelab.physics.sails.COEFFICIENT_SETS` is then the authority).
KNOWN_COEFFICIENT_SETS = (
    "orc2013_main_high", "orc2013_main_low", "orc2013_jib_high", "orc2013_jib_low",
    "orc2013_spinnaker", "orc2013_asym_centreline", "orc2013_asym_pole", "orc2013_code0",
    "ims_main", "ims_jib", "ims_spi", "le1999_main", "le1999_jib", "le1999_spi",
)

#: Which coefficient-set kinds a sail of a given kind may use: mains and jibs only their own kind;
#: the downwind sails (symmetric, asymmetric, code zero) may share tables (Python-VPP, for one,
#: flies its asymmetric A2 on a single "kite" table).
_COMPATIBLE_KINDS = {
    "main": ("main",),
    "jib": ("jib",),
    "spinnaker": ("spinnaker", "asymmetric", "code0"),
    "asymmetric": ("spinnaker", "asymmetric", "code0"),
    "code0": ("spinnaker", "asymmetric", "code0"),
}

_TOP_KEYS = ("name", "title", "source", "hull", "keel", "rudder", "stability", "rig", "inertia")
_REQUIRED_TABLES = ("hull", "keel", "rudder", "stability", "rig")
_RIG_SCALARS = ("mast_height", "reef_min", "flat_min", "twist", "span_correction", "spinnaker_height")


@dataclasses.dataclass(frozen=True, slots=True)
class _Key:
    key: str  # key in the file
    field: str  # dataclass field
    kind: str  # "number" | "numbers" | "string"
    required: bool
    deg: bool  # degrees in the file, radians in the dataclass


def _kind_of(annotation: str) -> str:
    a = annotation.replace(" ", "")
    if a in ("float", "float|None", "int", "int|None"):
        return "number"
    if a in ("tuple[float,...]", "tuple[float,...]|None"):
        return "numbers"
    if a in ("str", "str|None"):
        return "string"
    raise TypeError(f"racelab.yachts.loader has no file representation for annotation {annotation!r}")


@functools.cache
def _schema(cls) -> tuple[_Key, ...]:
    """File keys of a flat dataclass (Hull, Foil, Stability, Inertia, Sail, or Rig's scalars)."""
    keys = []
    for f in dataclasses.fields(cls):
        if cls is Rig and f.name not in _RIG_SCALARS:
            continue
        deg = (cls, f.name) in _ANGLE_FIELDS
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        ann = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type))
        keys.append(_Key(f.name + "_deg" if deg else f.name, f.name, _kind_of(ann), required, deg))
    return tuple(keys)


def file_keys(table: str) -> tuple[str, ...]:
    """Keys accepted in ``table`` ("hull", "keel", "rudder", "stability", "rig", "rig.sails", "inertia")."""
    if table == "rig":
        return (*(k.key for k in _schema(Rig)), "sails", "plans")
    return tuple(k.key for k in _schema(_TABLE_CLASSES[table]))


_TABLE_CLASSES = {"hull": Hull, "keel": Foil, "rudder": Foil, "stability": Stability,
                  "inertia": Inertia, "rig.sails": Sail}


def coefficient_set_kinds() -> dict[str, str | None]:
    """Known sail coefficient sets, name -> kind (``None`` when the registry cannot be imported)."""
    try:
        from racelab.physics.sails import COEFFICIENT_SETS
    except ImportError:
        return {n: None for n in KNOWN_COEFFICIENT_SETS}
    return {n: getattr(c, "kind", None) for n, c in COEFFICIENT_SETS.items()}


# --------------------------------------------------------------------------------------------
# Checking helpers
# --------------------------------------------------------------------------------------------

def _describe(v: Any) -> str:
    """'a string '6500'', 'a table {...}' -- for "expected X, got Y" messages."""
    if isinstance(v, Mapping):
        kind = "a table"
    elif isinstance(v, (list, tuple)):
        kind = "an array"
    elif isinstance(v, str):
        kind = "a string"
    elif isinstance(v, bool):
        kind = "a boolean"
    elif isinstance(v, (int, float)):
        kind = "a number"
    else:
        kind = f"a {type(v).__name__}"
    text = repr(v)
    return f"{kind} {text if len(text) <= 60 else text[:57] + '...'}"


def _table(v: Any, path: str) -> Mapping:
    if not isinstance(v, Mapping):
        raise ConfigError(path, f"expected a table, got {_describe(v)}")
    return v


def _number(v: Any, path: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ConfigError(path, f"expected a number, got {_describe(v)}")
    x = float(v)
    if not math.isfinite(x):
        raise ConfigError(path, f"must be finite, got {x}")
    return x


def _numbers(v: Any, path: str) -> tuple[float, ...]:
    if not isinstance(v, (list, tuple)):
        raise ConfigError(path, f"expected an array of numbers, got {_describe(v)}")
    return tuple(_number(x, f"{path}[{i}]") for i, x in enumerate(v))


def _string(v: Any, path: str) -> str:
    if not isinstance(v, str):
        raise ConfigError(path, f"expected a string, got {_describe(v)}")
    return v


def _choice(v: str, options, path: str, what: str) -> str:
    options = tuple(options)
    if v not in options:
        s = suggest(v, options)
        hint = f"did you mean {s!r}? " if s else ""
        raise ConfigError(path, f"{v!r} is not a known {what}; {hint}known: {', '.join(options)}")
    return v


_RANGE_RE = re.compile(r"([\[(])(-?inf|[-+0-9.e]+), (-?inf|[-+0-9.e]+)([\])])")


def _range_to_deg(detail: str, value_rad: Any) -> str:
    """Rewrite a check_range message about radians into degrees (the unit of the file)."""
    def conv(tok: str) -> str:
        return tok if "inf" in tok else f"{round(math.degrees(float(tok)), 3):g}"

    m = _RANGE_RE.search(detail)
    if not m or " rad " not in detail or not isinstance(value_rad, float):
        return detail
    return (f"{round(math.degrees(value_rad), 9):g} deg is outside the allowed range "
            f"{m.group(1)}{conv(m.group(2))}, {conv(m.group(3))}{m.group(4)} deg")


def _reprefix(e: ConfigError, path: str, cls, kwargs: dict | None = None) -> ConfigError:
    """Re-raise a dataclass's ConfigError (bare field name) under the file's dotted path."""
    m = re.match(r"[A-Za-z_]\w*", e.field)
    head, rest = (m.group(0), e.field[m.end():]) if m else (e.field, "")
    detail = e.detail
    if (cls, head) in _ANGLE_FIELDS:
        value = (kwargs or {}).get(head)
        idx = re.fullmatch(r"\[(\d+)\]", rest)
        if idx and isinstance(value, tuple) and int(idx.group(1)) < len(value):
            value = value[int(idx.group(1))]
        detail = _range_to_deg(detail, value)
        head += "_deg"
    return ConfigError(join_path(path, head + rest), detail)


def _build(cls, kwargs: dict, path: str):
    try:
        return cls(**kwargs)
    except ConfigError as e:
        raise _reprefix(e, path, cls, kwargs) from None


def _parse_flat(cls, d: Any, path: str) -> dict:
    """Check one flat table against the dataclass schema and return the constructor kwargs."""
    d = _table(d, path)
    schema = _schema(cls)
    check_keys(d, [k.key for k in schema], path)
    kwargs = {}
    for k in schema:
        p = join_path(path, k.key)
        if k.key not in d:
            if k.required:
                req = ", ".join(x.key for x in schema if x.required)
                raise ConfigError(p, f"required key is missing (required in [{path}]: {req})")
            continue
        v = d[k.key]
        if k.kind == "number":
            x = _number(v, p)
            kwargs[k.field] = math.radians(x) if k.deg else x
        elif k.kind == "numbers":
            xs = _numbers(v, p)
            kwargs[k.field] = tuple(math.radians(x) for x in xs) if k.deg else xs
        else:
            kwargs[k.field] = _string(v, p)
    return kwargs


# --------------------------------------------------------------------------------------------
# dict -> Yacht
# --------------------------------------------------------------------------------------------

def _parse_sails(v: Any, path: str) -> tuple[Sail, ...]:
    if isinstance(v, Mapping):
        raise ConfigError(path, "expected an array of tables ([[rig.sails]] entries), got a single table")
    if not isinstance(v, (list, tuple)) or not v:
        raise ConfigError(path, f"expected a non-empty array of tables ([[rig.sails]]), got {_describe(v)}")
    sets = coefficient_set_kinds()
    out = []
    for i, s in enumerate(v):
        p = f"{path}[{i}]"
        kw = _parse_flat(Sail, s, p)
        _choice(kw["kind"], SAIL_KINDS, f"{p}.kind", "sail kind")
        _choice(kw["coefficients"], sets, f"{p}.coefficients", "sail coefficient set")
        set_kind = sets[kw["coefficients"]]
        if set_kind is not None and set_kind not in _COMPATIBLE_KINDS[kw["kind"]]:
            ok = [n for n, k in sets.items() if k in _COMPATIBLE_KINDS[kw["kind"]]]
            raise ConfigError(f"{p}.coefficients", f"{kw['coefficients']!r} is a {set_kind} table and does not "
                                                   f"fit a {kw['kind']!r} sail; use one of: {', '.join(ok)}")
        out.append(_build(Sail, kw, p))
    return tuple(out)


def _parse_plans(v: Any, path: str) -> tuple[SailPlan, ...]:
    v = _table(v, path)
    if not v:
        raise ConfigError(path, "a rig needs at least one sail plan, e.g. upwind = [\"main\", \"jib\"]")
    plans = []
    for name, sails in v.items():
        p = join_path(path, str(name))
        if not isinstance(sails, (list, tuple)):
            raise ConfigError(p, f"expected an array of sail names, got {_describe(sails)}")
        names = tuple(_string(s, f"{p}[{i}]") for i, s in enumerate(sails))
        try:
            plans.append(SailPlan(name=str(name), sails=names))
        except ConfigError as e:
            raise ConfigError(p, e.detail) from None
    return tuple(plans)


def _parse_rig(v: Any, path: str) -> Rig:
    d = _table(v, path)
    check_keys(d, file_keys("rig"), path)
    kw = _parse_flat(Rig, {k: d[k] for k in d if k in _RIG_SCALARS}, path)
    for key in ("sails", "plans"):
        if key not in d:
            raise ConfigError(join_path(path, key), "required key is missing"
                              + (" (one [[rig.sails]] table per sail)" if key == "sails" else
                                 " (a [rig.plans] table: plan name = [sail names])"))
    sails = _parse_sails(d["sails"], join_path(path, "sails"))
    plans = _parse_plans(d["plans"], join_path(path, "plans"))
    try:
        return Rig(sails=sails, plans=plans, **kw)
    except ConfigError as e:
        m = re.fullmatch(r"sails\.(.+)\.(\w+)", e.field)
        if m:  # "sails.<name>.z_ce" -> "rig.sails[i].z_ce"
            idx = next((i for i, s in enumerate(sails) if s.name == m.group(1)), None)
            if idx is not None:
                raise ConfigError(f"{path}.sails[{idx}].{m.group(2)}", e.detail) from None
        raise _reprefix(e, path, Rig) from None


def _parse_yacht(d: Any) -> Yacht:
    d = _table(d, "yacht")
    check_keys(d, _TOP_KEYS, "")
    for key in ("name", *_REQUIRED_TABLES):
        if key not in d:
            raise ConfigError(key, "required " + ("key" if key == "name" else "table") + " is missing")
    kw: dict[str, Any] = {"name": _string(d["name"], "name")}
    for key in ("title", "source"):
        if key in d:
            kw[key] = _string(d[key], key)
    kw["hull"] = _build(Hull, _parse_flat(Hull, d["hull"], "hull"), "hull")
    kw["keel"] = _build(Foil, _parse_flat(Foil, d["keel"], "keel"), "keel")
    kw["rudder"] = _build(Foil, _parse_flat(Foil, d["rudder"], "rudder"), "rudder")
    kw["stability"] = _build(Stability, _parse_flat(Stability, d["stability"], "stability"), "stability")
    kw["rig"] = _parse_rig(d["rig"], "rig")
    if "inertia" in d:
        kw["inertia"] = _build(Inertia, _parse_flat(Inertia, d["inertia"], "inertia"), "inertia")
    return _build(Yacht, kw, "")  # Yacht's own errors already carry dotted names ("keel.x_fpp")


def yacht_from_dict(d: Mapping[str, Any], *, origin: str | None = None) -> Yacht:
    """Build and validate a :class:`Yacht` from the file layout (docs/yacht-format.md).

    Parameters
    ----------
    d : mapping
        Top-level ``name``, ``title``, ``source`` and tables ``hull``, ``keel``, ``rudder``,
        ``stability``, ``rig`` (with ``sails``, an array of tables, and ``plans``, a table of
        sail-name arrays) and optional ``inertia``. SI values, angles in degrees (``*_deg`` keys).
    origin : str, optional
        Where ``d`` came from (a file name); appended to every error message.

    Raises
    ------
    ConfigError
        Naming the dotted path of the first missing, unknown, mistyped or out-of-range value.
    """
    try:
        return _parse_yacht(d)
    except ConfigError as e:
        if origin:
            raise ConfigError(e.field, f"{e.detail} (in {origin})") from None
        raise


# --------------------------------------------------------------------------------------------
# Yacht -> dict / TOML
# --------------------------------------------------------------------------------------------

def _deg_for(rad: float) -> float:
    """The shortest decimal number of degrees ``d`` with ``math.radians(d) == rad`` exactly.

    Falls back to ``math.degrees(rad)`` when no float maps back exactly (possible for an angle not
    set from degrees: near some values consecutive degree floats step by more than 1 ulp in radians).
    """
    rad = float(rad)
    d = math.degrees(rad)
    for nd in range(0, 18):
        c = round(d, nd)
        if math.radians(c) == rad:
            return c
    for step in (math.inf, -math.inf):  # the float neighbours of d
        c = d
        for _ in range(8):
            c = math.nextafter(c, step)
            if math.radians(c) == rad:
                return c
    return d


def _flat_to_dict(obj) -> dict:
    out = {}
    for k in _schema(type(obj)):
        v = getattr(obj, k.field)
        if v is None:
            continue
        if k.kind == "number":
            v = float(v)
            out[k.key] = _deg_for(v) if k.deg else v
        elif k.kind == "numbers":
            out[k.key] = [_deg_for(x) if k.deg else float(x) for x in v]
        else:
            out[k.key] = v
    return out


def yacht_to_dict(y: Yacht) -> dict[str, Any]:
    """The file layout of ``y`` (inverse of :func:`yacht_from_dict`): plain dicts, lists, floats, strs.

    ``None`` fields (estimated downstream) are left out; angles are written in degrees.
    """
    rig = {k.key: float(getattr(y.rig, k.field)) for k in _schema(Rig)}
    rig["sails"] = [_flat_to_dict(s) for s in y.rig.sails]
    rig["plans"] = {p.name: list(p.sails) for p in y.rig.plans}
    return {
        "name": y.name,
        "title": y.title,
        "source": y.source,
        "hull": _flat_to_dict(y.hull),
        "keel": _flat_to_dict(y.keel),
        "rudder": _flat_to_dict(y.rudder),
        "stability": _flat_to_dict(y.stability),
        "rig": rig,
        "inertia": _flat_to_dict(y.inertia),
    }


_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")
_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _toml_str(s: str) -> str:
    out = []
    for ch in s:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _toml_key(k: str) -> str:
    return k if _BARE_KEY.fullmatch(k) else _toml_str(k)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return _toml_str(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)  # repr is the shortest round-tripping form; 'inf'/'nan'/'1e-05' are valid TOML
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def yacht_to_toml(y: Yacht) -> str:
    """Write ``y`` as a yacht TOML file (hand-written: no dependency). Round-trips through the loader."""
    d = yacht_to_dict(y)
    lines = ["# racelab yacht file, layout in docs/yacht-format.md (SI units; angles in degrees, *_deg keys)."]
    lines += [f"{k} = {_toml_value(d[k])}" for k in ("name", "title", "source")]
    for table in ("hull", "keel", "rudder", "stability"):
        lines += ["", f"[{table}]"] + [f"{k} = {_toml_value(v)}" for k, v in d[table].items()]
    rig = d["rig"]
    lines += ["", "[rig]"] + [f"{k} = {_toml_value(rig[k])}" for k in _RIG_SCALARS if k in rig]
    lines += ["", "[rig.plans]"] + [f"{_toml_key(n)} = {_toml_value(s)}" for n, s in rig["plans"].items()]
    for s in rig["sails"]:
        lines += ["", "[[rig.sails]]"] + [f"{k} = {_toml_value(v)}" for k, v in s.items()]
    if d["inertia"]:
        lines += ["", "[inertia]"] + [f"{k} = {_toml_value(v)}" for k, v in d["inertia"].items()]
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# Files
# --------------------------------------------------------------------------------------------

def _read_toml(path: Path) -> dict:
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError("yacht", f"{path} is not valid TOML: {e}") from None
    except UnicodeDecodeError as e:
        raise ConfigError("yacht", f"{path} is not UTF-8 text: {e}") from None


def _from_mat(obj: Any) -> Any:
    """scipy.io.loadmat(simplify_cells=True) output -> plain Python (dict, list, float, str, None)."""
    import numpy as np

    if isinstance(obj, Mapping):
        out = {}
        for k, v in obj.items():
            v = _from_mat(v)
            if v is not None:  # an empty MATLAB array [] means "not given"
                out[k] = v
        return out
    if isinstance(obj, np.ndarray):
        if obj.size == 0:
            return None
        if obj.dtype.kind in "US":  # char matrix: rows padded with blanks
            return [str(s).rstrip() for s in obj.ravel()]
        return [_from_mat(x) for x in obj.ravel().tolist()] if obj.dtype == object else obj.ravel().tolist()
    if isinstance(obj, (list, tuple)):
        return [_from_mat(x) for x in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def _mat_shapes(d: dict) -> dict:
    """Undo MATLAB squeezing: a 1-element cell/struct array arrives as its element."""
    rig = d.get("rig")
    if isinstance(rig, dict):
        if isinstance(rig.get("sails"), Mapping):
            rig["sails"] = [rig["sails"]]
        plans = rig.get("plans")
        if isinstance(plans, dict):
            for k, v in plans.items():
                if isinstance(v, str):
                    plans[k] = [v]
    for table in ("hull", "keel", "rudder", "stability", "inertia"):
        t = d.get(table)
        if isinstance(t, dict):
            for k in _schema(_TABLE_CLASSES[table]):
                if k.kind == "numbers" and isinstance(t.get(k.key), (int, float)):
                    t[k.key] = [t[k.key]]
    return d


def _read_mat(path: Path) -> dict:
    import scipy.io

    try:
        m = scipy.io.loadmat(str(path), simplify_cells=True)
    except NotImplementedError as e:  # v7.3 (HDF5) files
        raise ConfigError("yacht", f"{path}: {e}; save it with save(..., '-v7')") from None
    except (ValueError, OSError, TypeError) as e:
        raise ConfigError("yacht", f"{path} is not a readable MATLAB .mat file: {e}") from None
    variables = {k: v for k, v in m.items() if not k.startswith("__")}
    if "yacht" in variables:
        s = variables["yacht"]
    elif len(variables) == 1:
        s = next(iter(variables.values()))
    else:
        raise ConfigError("yacht", f"{path}: expected a struct variable named 'yacht', found variables: "
                                   f"{', '.join(variables) or 'none'}")
    if not isinstance(s, Mapping):
        raise ConfigError("yacht", f"{path}: the variable 'yacht' must be a struct, got {type(s).__name__}")
    return _mat_shapes(_from_mat(s))


def _builtin_dir():
    return resources.files(__package__).joinpath("builtin")


def builtin_names() -> tuple[str, ...]:
    """Names of the built-in yachts (the stems of ``racelab/yachts/builtin/*.toml``), sorted."""
    return tuple(sorted(p.name[:-5] for p in _builtin_dir().iterdir() if p.name.endswith(".toml")))


def builtin_path(name: str):
    """Path (an importlib.resources Traversable) of the built-in yacht ``name``'s TOML file."""
    return _builtin_dir().joinpath(f"{name}.toml")


def _unknown_builtin(name: str) -> str:
    names = builtin_names()
    s = suggest(name, names)
    hint = f"did you mean {s!r}? " if s else ""
    return (f"{name!r} is not a built-in yacht; {hint}built-in: {', '.join(names)}; "
            f"or give the path of a .toml or .mat file")


@functools.cache
def _load_builtin(name: str) -> Yacht:
    p = builtin_path(name)
    try:
        d = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as e:
        raise ConfigError("yacht", f"built-in {name}.toml is not valid TOML: {e}") from None
    return yacht_from_dict(d, origin=f"built-in yacht file {name}.toml")


class _BuiltinYachts(Mapping):
    """Built-in yachts by name: a read-only mapping name -> :class:`Yacht` (pvlib-style registry).

    Each entry is ``racelab/yachts/builtin/<name>.toml``, loaded on first access and cached (the
    yachts are frozen); its ``source`` string cites where every number comes from.
    """

    def __getitem__(self, name: str) -> Yacht:
        if not isinstance(name, str) or name not in builtin_names():
            raise KeyError(_unknown_builtin(str(name)))
        return _load_builtin(name)

    def __iter__(self) -> Iterator[str]:
        return iter(builtin_names())

    def __len__(self) -> int:
        return len(builtin_names())

    def __repr__(self) -> str:
        return f"BUILTIN({', '.join(builtin_names())})"


#: Registry of the built-in yachts, ``BUILTIN["iacc"]`` -> :class:`Yacht`.
BUILTIN: Mapping[str, Yacht] = _BuiltinYachts()


def load_yacht(name_or_path: str | os.PathLike) -> Yacht:
    """Load a yacht: a built-in name (:func:`builtin_names`), or the path of a ``.toml`` or ``.mat`` file.

    A string without a directory part and without a ``.toml``/``.mat`` suffix is a built-in name;
    anything else (including every :class:`os.PathLike`) is a path.

    Raises
    ------
    ConfigError
        For an unknown built-in name (the message lists the known ones), a missing or unreadable
        file, or any invalid content (the message names the dotted key and the file).
    """
    if not isinstance(name_or_path, (str, os.PathLike)):
        raise ConfigError("yacht", f"expected a built-in yacht name or a file path, got {_describe(name_or_path)}")
    s = os.fspath(name_or_path)
    p = Path(s)
    is_path = (isinstance(name_or_path, os.PathLike) or p.suffix.lower() in (".toml", ".mat")
               or os.sep in s or "/" in s)
    if not is_path:
        if s not in builtin_names():
            raise ConfigError("yacht", _unknown_builtin(s))
        return _load_builtin(s)
    if not p.is_file():
        raise ConfigError("yacht", f"no such file: {p}")
    suffix = p.suffix.lower()
    if suffix == ".toml":
        d = _read_toml(p)
    elif suffix == ".mat":
        d = _read_mat(p)
    else:
        raise ConfigError("yacht", f"{p}: unsupported file type {suffix or '(none)'!r}; use .toml or .mat")
    return yacht_from_dict(d, origin=str(p))
