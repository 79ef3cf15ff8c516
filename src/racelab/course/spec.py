"""Course data: marks, lines (start / finish / gate), legs and the course itself.

Frozen, slotted, keyword-only dataclasses in SI units (metres, radians; STYLE.md section 4). Each
validates itself in ``__post_init__`` and raises :class:`racelab.errors.ConfigError` naming the
field. Derived quantities (leg list, line centre and normal, leg bearing) are properties.

Frame: earth axes x east, y north [m]; bearings and headings clockwise from north [rad];
``twd`` is where the wind blows FROM. See ``docs/course.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from racelab.errors import ConfigError
from racelab.physics.yacht import check_range
from racelab.units import wrap_pi

__all__ = ["ROUNDINGS", "MIN_MARK_SEPARATION", "Mark", "Line", "Leg", "Course", "course_to_dict"]

#: allowed rounding sides of a mark: the side of the BOAT the mark is left on.
ROUNDINGS = ("port", "starboard")

#: two differently named marks closer than this [m] are a configuration error ("coincident").
#: One metre is far below any mark spacing on a real course and well above float noise on
#: coordinates of a few kilometres.
MIN_MARK_SEPARATION = 1.0

#: a line shorter than this [m] is a configuration error (a zero-length start or finish line).
MIN_LINE_LENGTH = 1.0


def _check_name(name) -> str:
    if not isinstance(name, str) or not name.strip():
        raise ConfigError("name", f"expected a non-empty string, got {name!r}")
    return name


@dataclass(frozen=True, slots=True, kw_only=True)
class Mark:
    """A turning mark (a buoy): a point the boats must leave on a given side.

    Parameters
    ----------
    name : str
        Label, unique per position within a course (``"W"``, ``"M2"``).
    x, y : float
        Position, earth frame, x east, y north [m].
    rounding : {"port", "starboard"}
        The side of the boat the mark is left on when it is rounded (``"port"``: the boat passes
        with the mark on its port hand, i.e. goes anticlockwise around it seen from above).
    """

    name: str
    x: float
    y: float
    rounding: str = "port"

    def __post_init__(self):
        _check_name(self.name)
        object.__setattr__(self, "x", check_range("x", self.x, unit="m"))
        object.__setattr__(self, "y", check_range("y", self.y, unit="m"))
        if self.rounding not in ROUNDINGS:
            raise ConfigError("rounding", f"unknown rounding side {self.rounding!r}; allowed: {', '.join(ROUNDINGS)}")

    @property
    def xy(self) -> tuple[float, float]:
        """Position ``(x, y)`` [m]."""
        return (self.x, self.y)

    @property
    def side(self) -> int:
        """Rounding side as a relative-bearing sign: -1 for port, +1 for starboard."""
        return -1 if self.rounding == "port" else 1


@dataclass(frozen=True, slots=True, kw_only=True)
class Line:
    """A straight line between two ends (start line, finish line, gate).

    The line is oriented: its :attr:`normal` is the unit vector to the LEFT of the direction from
    end 1 to end 2. :func:`racelab.course.geometry.crossed` reports a crossing toward the normal
    side as direction ``+1``. :class:`Course` orients its start and finish lines so that ``+1`` is
    the racing direction (toward the first mark, and onward along the last leg).

    Parameters
    ----------
    name : str
        Label (``"start"``, ``"finish"``).
    x1, y1, x2, y2 : float
        The two ends, earth frame [m].
    """

    name: str
    x1: float
    y1: float
    x2: float
    y2: float

    def __post_init__(self):
        _check_name(self.name)
        for f in ("x1", "y1", "x2", "y2"):
            object.__setattr__(self, f, check_range(f, getattr(self, f), unit="m"))
        if self.length < MIN_LINE_LENGTH:
            raise ConfigError("x2", f"line {self.name!r} has (nearly) zero length: {self.length:g} m between "
                              f"(x1, y1) = ({self.x1:g}, {self.y1:g}) and (x2, y2) = ({self.x2:g}, {self.y2:g}); "
                              f"it must be at least {MIN_LINE_LENGTH:g} m")

    @property
    def length(self) -> float:
        """Length [m]."""
        return math.hypot(self.x2 - self.x1, self.y2 - self.y1)

    @property
    def centre(self) -> tuple[float, float]:
        """Mid point ``(x, y)`` [m]."""
        return (0.5 * (self.x1 + self.x2), 0.5 * (self.y1 + self.y2))

    @property
    def normal(self) -> tuple[float, float]:
        """Unit vector to the left of end 1 -> end 2: the side a ``+1`` crossing goes to."""
        L = self.length
        return (-(self.y2 - self.y1) / L, (self.x2 - self.x1) / L)

    def reversed(self) -> Line:
        """The same line with its ends swapped (normal flipped)."""
        return replace(self, x1=self.x2, y1=self.y2, x2=self.x1, y2=self.y1)


@dataclass(frozen=True, slots=True, kw_only=True)
class Leg:
    """One leg: from a point (start-line centre, start mark or previous mark) to a target.

    The *course axis* of the leg is the straight line from ``(x0, y0)`` to the target point
    (the mark, or the finish-line centre). Course bounds are measured from it.

    Parameters
    ----------
    index : int
        0-based leg number.
    x0, y0 : float
        Leg start point [m].
    target : Mark or Line
        The mark to round, or the finish line to cross.
    bound : float or None
        Maximum lateral distance from the leg axis [m] the navigator keeps to when beating or running; ``None``
        = unbounded. (The bound is a course property; the navigator applies it on upwind legs and on runs.)
    """

    index: int
    x0: float
    y0: float
    target: Mark | Line
    bound: float | None = None

    def __post_init__(self):
        if isinstance(self.index, bool) or not isinstance(self.index, int) or self.index < 0:
            raise ConfigError("index", f"expected an integer >= 0, got {self.index!r}")
        object.__setattr__(self, "x0", check_range("x0", self.x0, unit="m"))
        object.__setattr__(self, "y0", check_range("y0", self.y0, unit="m"))
        if not isinstance(self.target, (Mark, Line)):
            raise ConfigError("target", f"expected a Mark or a Line, got {type(self.target).__name__}")
        if self.bound is not None:
            object.__setattr__(self, "bound", check_range("bound", self.bound, 0.0, lo_open=True, unit="m"))
        if self.length < MIN_MARK_SEPARATION:
            raise ConfigError("target", f"leg {self.index} has (nearly) zero length ({self.length:g} m): its "
                              f"target {self.target.name!r} is at its start point ({self.x0:g}, {self.y0:g})")

    @property
    def x1(self) -> float:
        """Target point x [m]: the mark, or the finish-line centre."""
        return self.target.x if isinstance(self.target, Mark) else self.target.centre[0]

    @property
    def y1(self) -> float:
        """Target point y [m]."""
        return self.target.y if isinstance(self.target, Mark) else self.target.centre[1]

    @property
    def length(self) -> float:
        """Axis length [m]."""
        return math.hypot(self.x1 - self.x0, self.y1 - self.y0)

    @property
    def bearing(self) -> float:
        """Bearing of the target from the leg start, clockwise from north, in (-pi, pi] [rad]."""
        return wrap_pi(math.atan2(self.x1 - self.x0, self.y1 - self.y0))

    @property
    def is_finish(self) -> bool:
        """True when the target is a line to cross (the finish)."""
        return isinstance(self.target, Line)

    @property
    def name(self) -> str:
        return f"leg{self.index}:{self.target.name}"


def _as_tuple_of_marks(marks) -> tuple[Mark, ...]:
    if isinstance(marks, Mark):
        marks = (marks,)
    try:
        marks = tuple(marks)
    except TypeError:
        raise ConfigError("marks", f"expected a sequence of Mark, got {type(marks).__name__}") from None
    for i, m in enumerate(marks):
        if not isinstance(m, Mark):
            raise ConfigError(f"marks[{i}]", f"expected a Mark, got {type(m).__name__}")
    return marks


def _orient(line: Line, x: float, y: float, toward: bool, what: str) -> Line:
    """Return ``line`` oriented so its normal points toward (``toward``) or away from point (x, y)."""
    nx, ny = line.normal
    cx, cy = line.centre
    s = nx * (x - cx) + ny * (y - cy)
    if abs(s) < 1e-9 * max(1.0, math.hypot(x - cx, y - cy)):
        raise ConfigError(what, f"line {line.name!r} is collinear with the leg it belongs to "
                                f"(the leg axis runs along the line, so it cannot be crossed)")
    return line if (s > 0) == toward else line.reversed()


@dataclass(frozen=True, slots=True, kw_only=True)
class Course:
    """A race course: a start, marks in rounding order, an optional finish line, lateral bounds.

    Legs (:attr:`legs`) are derived: start point -> marks[0] -> marks[1] -> ... -> finish-line
    centre. Without a finish line the race ends at the last mark (e.g. the paper's Table 1 leg,
    which ends when Mark #2 is about to be rounded).

    A mark rounded more than once (a windward mark on every lap) appears more than once in
    ``marks``; entries with the same name must have the same position.

    Normalisation in the constructor (done once): ``marks`` becomes a tuple; the start line is
    oriented so a ``+1`` crossing goes toward the first target, the finish line so a ``+1`` crossing
    goes along the last leg (away from its start point); ``twd`` is wrapped to (-pi, pi].

    Parameters
    ----------
    name : str
        Label.
    start : Line or Mark
        Start line (its centre starts leg 0) or a start point (the paper's Table 1 starts at Mark 1).
    marks : sequence of Mark
        Marks in rounding order (may be empty when a finish line is given).
    finish : Line or None
        Finish line.
    bound : float or None
        Maximum distance from the course axis of the leg (start point -> next mark) [m] on upwind
        legs; ``None`` = unbounded. > 0.
    twd : float
        Wind direction the course was laid for (FROM, clockwise from north) [rad].
    """

    name: str = "course"
    start: Line | Mark
    marks: tuple[Mark, ...] = field(default=())
    finish: Line | None = None
    bound: float | None = None
    twd: float = 0.0

    def __post_init__(self):
        _check_name(self.name)
        if not isinstance(self.start, (Line, Mark)):
            raise ConfigError("start", f"expected a Line (start line) or a Mark (start point), got "
                                       f"{type(self.start).__name__}")
        marks = _as_tuple_of_marks(self.marks)
        object.__setattr__(self, "marks", marks)
        if self.finish is not None and not isinstance(self.finish, Line):
            raise ConfigError("finish", f"expected a Line or None, got {type(self.finish).__name__}")
        if not marks and self.finish is None:
            raise ConfigError("marks", "a course needs at least one mark or a finish line")
        if self.bound is not None:
            object.__setattr__(self, "bound", check_range("bound", self.bound, 0.0, lo_open=True, unit="m"))
        object.__setattr__(self, "twd", wrap_pi(check_range("twd", self.twd, unit="rad")))
        # marks: same name <-> same place; different marks (and the start mark) not coincident
        seen: dict[str, tuple[int, Mark]] = {}
        named = [(-1, self.start)] if isinstance(self.start, Mark) else []
        for i, m in named + list(enumerate(marks)):
            where = "start" if i < 0 else f"marks[{i}]"
            if m.name in seen:
                j, o = seen[m.name]
                if math.hypot(m.x - o.x, m.y - o.y) > 1e-9:
                    raise ConfigError(f"{where}.x", f"mark {m.name!r} appears twice at different positions "
                                                    f"(({o.x:g}, {o.y:g}) and ({m.x:g}, {m.y:g}))")
                continue
            for j, o in seen.values():
                d = math.hypot(m.x - o.x, m.y - o.y)
                if d < MIN_MARK_SEPARATION:
                    raise ConfigError(f"{where}.x", f"marks {o.name!r} and {m.name!r} are coincident ({d:g} m "
                                                    f"apart; minimum {MIN_MARK_SEPARATION:g} m)")
            seen[m.name] = (i, m)
        self.legs  # noqa: B018 -- builds every Leg once so a zero-length leg fails here, not mid-race
        # orient the lines along the racing direction
        x0, y0 = self.start_point
        first = marks[0].xy if marks else self.finish.centre
        if isinstance(self.start, Line):
            object.__setattr__(self, "start", _orient(self.start, *first, toward=True, what="start"))
        if self.finish is not None:
            px, py = marks[-1].xy if marks else (x0, y0)
            object.__setattr__(self, "finish", _orient(self.finish, px, py, toward=False, what="finish"))

    @property
    def start_point(self) -> tuple[float, float]:
        """Where leg 0 starts [m]: the start-line centre or the start mark."""
        return self.start.centre if isinstance(self.start, Line) else self.start.xy

    @property
    def legs(self) -> tuple[Leg, ...]:
        """The legs in order (start point -> marks -> finish-line centre)."""
        targets: list[Mark | Line] = list(self.marks) + ([self.finish] if self.finish is not None else [])
        legs = []
        x0, y0 = self.start_point
        for i, t in enumerate(targets):
            try:
                leg = Leg(index=i, x0=x0, y0=y0, target=t, bound=self.bound)
            except ConfigError as e:
                where = f"marks[{i}]" if i < len(self.marks) else "finish"
                raise ConfigError(where, e.detail) from None
            legs.append(leg)
            x0, y0 = leg.x1, leg.y1
        return tuple(legs)

    @property
    def length(self) -> float:
        """Sum of the leg axis lengths [m]."""
        return sum(leg.length for leg in self.legs)


def course_to_dict(course: Course) -> dict:
    """The course as a scenario file's ``[course]`` table of kind ``"custom"`` (docs/course.md):
    explicit start, marks and finish, so that any course (built from any kind) is recorded and
    rebuilt exactly: ``racelab.course.from_dict(course_to_dict(c)) == c``."""
    def line(ln: Line) -> dict:
        return {"name": ln.name, "x1_m": ln.x1, "y1_m": ln.y1, "x2_m": ln.x2, "y2_m": ln.y2}

    start = (line(course.start) if isinstance(course.start, Line)
             else {"name": course.start.name, "x_m": course.start.x, "y_m": course.start.y})
    d = {"kind": "custom", "name": course.name, "start": start,
         "marks": [{"name": m.name, "x_m": m.x, "y_m": m.y, "rounding": m.rounding} for m in course.marks],
         "twd_deg": math.degrees(course.twd)}
    if course.finish is not None:
        d["finish"] = line(course.finish)
    if course.bound is not None:
        d["bound_m"] = course.bound
    return d
