"""The yacht definition: hull, keel, rudder, stability, rig and sails, inertia.

Frozen, slotted, keyword-only dataclasses in SI units (angles in radians). Each validates its own
ranges in ``__post_init__`` and raises :class:`racelab.errors.ConfigError` naming the field and the
allowed range. Derived quantities are properties, never stored defaults (STYLE.md section 4).
Loading from TOML / .mat / ORC certificates lives in :mod:`racelab.yachts`, not here.

Coordinates: longitudinal positions ``*_fpp`` are measured from the forward perpendicular, positive
aft [m]; heights ``z_*`` are positive up from the waterline [m]; see :mod:`racelab.physics`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from racelab.errors import ConfigError
from racelab.physics.constants import RHO_WATER

SAIL_KINDS = ("main", "jib", "spinnaker", "asymmetric", "code0")


def check_range(name: str, value, lo: float | None = None, hi: float | None = None, *,
                lo_open: bool = False, hi_open: bool = False, unit: str = "") -> float:
    """Return ``float(value)`` or raise ConfigError naming ``name`` and the allowed range."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(name, f"expected a number, got {type(value).__name__} {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ConfigError(name, f"must be finite, got {v}")
    bad = (lo is not None and (v < lo or (lo_open and v == lo))) or (
        hi is not None and (v > hi or (hi_open and v == hi)))
    if bad:
        lb = "-inf" if lo is None else f"{lo:g}"
        hb = "inf" if hi is None else f"{hi:g}"
        rng = f"{'(' if lo_open or lo is None else '['}{lb}, {hb}{')' if hi_open or hi is None else ']'}"
        raise ConfigError(name, f"{v:g}{(' ' + unit) if unit else ''} is outside the allowed range {rng}")
    return v


def _opt(name, value, lo=None, hi=None, **kw):
    return None if value is None else check_range(name, value, lo, hi, **kw)


@dataclass(frozen=True, slots=True, kw_only=True)
class Hull:
    """Canoe body.

    Parameters
    ----------
    lwl, bwl, tc : waterline length, waterline beam, canoe-body draft [m].
    displacement : sailing displacement without crew [kg] (the crew mass is in :class:`Stability`).
    cp, cm : prismatic and midship-section coefficients [-].
    lcb_fpp, lcf_fpp : longitudinal centres of buoyancy and flotation from the FPP, aft + [m].
    aw : waterplane area [m2]; ``None`` -> estimated (see :attr:`waterplane_area`).
    sc : upright canoe-body wetted area [m2]; ``None`` -> DSYHS estimate (:attr:`wetted_area`).
    loa, boa : length and beam overall [m] (geometry, crew lever); ``None`` -> from lwl, bwl.
    freeboard : mean freeboard [m] (rig heights are above the waterline; used for drawing).
    form_factor : (1 + k) applied to the ITTC-57 friction of the canoe body [-].
    residuary_model : ``"dsyhs1998"`` or ``"dsyhs2008"`` upright residuary regression.
    resistance_speed, resistance_force : optional measured upright bare-hull resistance curve
        (towing tank, full scale): speeds [m/s] and total resistance [N]. When given it replaces the
        friction + upright residuary regressions (the paper feeds the M566 tank curve this way).
    """

    lwl: float
    bwl: float
    tc: float
    displacement: float
    cp: float = 0.56
    cm: float = 0.72
    lcb_fpp: float | None = None
    lcf_fpp: float | None = None
    aw: float | None = None
    sc: float | None = None
    loa: float | None = None
    boa: float | None = None
    freeboard: float | None = None
    form_factor: float = 1.06
    residuary_model: str = "dsyhs1998"
    resistance_speed: tuple[float, ...] | None = None
    resistance_force: tuple[float, ...] | None = None

    def __post_init__(self):
        lwl = check_range("lwl", self.lwl, 0.5, 100.0, unit="m")
        check_range("bwl", self.bwl, 0.1, 0.8 * lwl, unit="m")
        check_range("tc", self.tc, 0.01, 0.5 * self.bwl, unit="m")
        check_range("displacement", self.displacement, 1.0, 1e7, lo_open=True, unit="kg")
        check_range("cp", self.cp, 0.40, 0.80)
        check_range("cm", self.cm, 0.40, 1.00)
        _opt("lcb_fpp", self.lcb_fpp, 0.3 * lwl, 0.7 * lwl, unit="m")
        _opt("lcf_fpp", self.lcf_fpp, 0.3 * lwl, 0.75 * lwl, unit="m")
        _opt("aw", self.aw, 0.3 * lwl * self.bwl, 1.0 * lwl * self.bwl, unit="m2")
        _opt("sc", self.sc, 0.5 * lwl * self.bwl, 3.0 * lwl * (self.bwl + 2 * self.tc), unit="m2")
        _opt("loa", self.loa, lwl, 2.0 * lwl, unit="m")
        _opt("boa", self.boa, self.bwl, 3.0 * self.bwl, unit="m")
        _opt("freeboard", self.freeboard, 0.05, 5.0, unit="m")
        check_range("form_factor", self.form_factor, 1.0, 1.5)
        if self.residuary_model not in ("dsyhs1998", "dsyhs2008"):
            raise ConfigError("residuary_model", f"{self.residuary_model!r} is not one of 'dsyhs1998', 'dsyhs2008'")
        if (self.resistance_speed is None) != (self.resistance_force is None):
            raise ConfigError("resistance_speed", "resistance_speed and resistance_force must be given together")
        if self.resistance_speed is not None:
            vs, rs = tuple(self.resistance_speed), tuple(self.resistance_force)
            if len(vs) != len(rs) or len(vs) < 3:
                raise ConfigError("resistance_force", "needs as many values as resistance_speed, at least 3")
            for i, (v, r) in enumerate(zip(vs, rs)):
                check_range(f"resistance_speed[{i}]", v, 0.0, 30.0, unit="m/s")
                check_range(f"resistance_force[{i}]", r, 0.0, 1e8, unit="N")
            if any(b <= a for a, b in zip(vs, vs[1:])):
                raise ConfigError("resistance_speed", "speeds must increase strictly")

    # --- derived -------------------------------------------------------------------------
    @property
    def lcb(self) -> float:
        """LCB from the FPP [m] (default 0.53 LWL, typical of the DSYHS parents)."""
        return 0.53 * self.lwl if self.lcb_fpp is None else self.lcb_fpp

    @property
    def lcf(self) -> float:
        """LCF from the FPP [m] (default 0.55 LWL)."""
        return 0.55 * self.lwl if self.lcf_fpp is None else self.lcf_fpp

    @property
    def waterplane_area(self) -> float:
        """Aw [m2]; default Cwp = 0.70 (DSYHS Series 1-4 range 0.68-0.74) times LWL*BWL."""
        return 0.70 * self.lwl * self.bwl if self.aw is None else self.aw

    @property
    def length_overall(self) -> float:
        return 1.15 * self.lwl if self.loa is None else self.loa

    @property
    def beam_overall(self) -> float:
        return 1.15 * self.bwl if self.boa is None else self.boa


@dataclass(frozen=True, slots=True, kw_only=True)
class Foil:
    """A keel or rudder fin (trapezoidal planform).

    Parameters
    ----------
    span : span below the root [m] (root at the canoe body).
    root_chord, tip_chord : chords [m].
    sweep : quarter-chord sweep angle [rad] (aft +).
    x_fpp : longitudinal position of the mean-chord quarter point from the FPP, aft + [m].
    z_root : depth of the root below the waterline [m]; ``None`` -> the hull's canoe-body draft.
    thickness : thickness-to-chord ratio [-].
    volume : displaced volume [m3] (bulb included); ``None`` -> 0.66 * t/c * mean chord^2 * span.
    cl_max : maximum lift coefficient (stall) [-].
    """

    span: float
    root_chord: float
    tip_chord: float
    x_fpp: float
    sweep: float = 0.0
    z_root: float | None = None
    thickness: float = 0.12
    volume: float | None = None
    cl_max: float = 1.1

    def __post_init__(self):
        check_range("span", self.span, 0.02, 20.0, unit="m")
        check_range("root_chord", self.root_chord, 0.02, 20.0, unit="m")
        check_range("tip_chord", self.tip_chord, 0.0, self.root_chord * 1.5, unit="m")
        check_range("sweep", self.sweep, -math.radians(30), math.radians(70), unit="rad")
        check_range("x_fpp", self.x_fpp, -5.0, 120.0, unit="m")
        _opt("z_root", self.z_root, 0.0, 10.0, unit="m")
        check_range("thickness", self.thickness, 0.02, 0.30)
        _opt("volume", self.volume, 0.0, 1e4, unit="m3")
        check_range("cl_max", self.cl_max, 0.3, 2.0)

    @property
    def area(self) -> float:
        """Planform area [m2]."""
        return 0.5 * (self.root_chord + self.tip_chord) * self.span

    @property
    def mean_chord(self) -> float:
        return 0.5 * (self.root_chord + self.tip_chord)

    @property
    def taper(self) -> float:
        return self.tip_chord / self.root_chord

    @property
    def effective_aspect_ratio(self) -> float:
        """AR_e = 2 s^2 / A: the hull acts as an end plate (MODEL.md section 3)."""
        return 2.0 * self.span**2 / self.area

    @property
    def displaced_volume(self) -> float:
        if self.volume is not None:
            return self.volume
        return 0.66 * self.thickness * self.mean_chord**2 * self.span


@dataclass(frozen=True, slots=True, kw_only=True)
class Stability:
    """Transverse stability.

    Either a GZ table (``gz_heel`` [rad], ``gz`` [m]) or a metacentric height ``gm`` [m]
    (GZ = GM sin(phi)); with both, the table is used. GZ is that of the whole sailing displacement
    (boat + crew, the crew at the centreline): the righting moment is (displacement + crew) g GZ. The crew of total mass
    ``crew_mass`` [kg] sits on the windward rail at lateral lever ``crew_arm`` [m] from the centreline
    (``None`` -> 0.45 * BOA) and adds ``m_crew g crew_arm cos(phi)`` (MODEL.md section 3).
    """

    gz_heel: tuple[float, ...] | None = None
    gz: tuple[float, ...] | None = None
    gm: float | None = None
    crew_mass: float = 0.0
    crew_arm: float | None = None

    def __post_init__(self):
        if self.gz is None and self.gm is None:
            raise ConfigError("gm", "give either a GZ table (gz_heel, gz) or a metacentric height gm")
        if (self.gz is None) != (self.gz_heel is None):
            raise ConfigError("gz", "gz_heel and gz must be given together")
        if self.gz is not None:
            hs, gs = tuple(self.gz_heel), tuple(self.gz)
            if len(hs) != len(gs) or len(hs) < 2:
                raise ConfigError("gz", "needs as many values as gz_heel, at least 2")
            for i, (h, g) in enumerate(zip(hs, gs)):
                check_range(f"gz_heel[{i}]", h, 0.0, math.pi, unit="rad")
                check_range(f"gz[{i}]", g, -5.0, 20.0, unit="m")
            if hs[0] != 0.0 or gs[0] != 0.0:
                raise ConfigError("gz_heel", "the GZ table must start at heel 0 with GZ 0")
            if any(b <= a for a, b in zip(hs, hs[1:])):
                raise ConfigError("gz_heel", "heel angles must increase strictly")
        _opt("gm", self.gm, 0.01, 20.0, unit="m")
        check_range("crew_mass", self.crew_mass, 0.0, 5e4, unit="kg")
        _opt("crew_arm", self.crew_arm, 0.0, 20.0, unit="m")


@dataclass(frozen=True, slots=True, kw_only=True)
class Sail:
    """One sail.

    Parameters
    ----------
    name : unique name within the rig (e.g. ``"main"``, ``"jib"``, ``"a2"``).
    kind : one of ``SAIL_KINDS``.
    area : sail area [m2].
    z_ce : height of its centre of effort above the waterline [m].
    x_ce_fpp : longitudinal position of its centre of effort from the FPP, aft + [m].
    coefficients : name of its CL/CD table in :data:`racelab.physics.sails.COEFFICIENT_SETS`.
    kq : quadratic parasite-drag factor K_q of this sail [-] (the plan's K_q is the sum, paper eq. 9).
    """

    name: str
    kind: str
    area: float
    z_ce: float
    x_ce_fpp: float
    coefficients: str
    kq: float = 0.008

    def __post_init__(self):
        if not self.name or not isinstance(self.name, str):
            raise ConfigError("name", "a sail needs a non-empty name")
        if self.kind not in SAIL_KINDS:
            raise ConfigError("kind", f"{self.kind!r} is not one of {', '.join(SAIL_KINDS)}")
        check_range("area", self.area, 0.05, 5000.0, lo_open=True, unit="m2")
        check_range("z_ce", self.z_ce, 0.1, 100.0, unit="m")
        check_range("x_ce_fpp", self.x_ce_fpp, -20.0, 120.0, unit="m")
        check_range("kq", self.kq, 0.0, 0.1)


@dataclass(frozen=True, slots=True, kw_only=True)
class SailPlan:
    """A named combination of sails set together (e.g. upwind = main + jib), paper eqs. (5)-(7)."""

    name: str
    sails: tuple[str, ...]

    def __post_init__(self):
        if not self.sails:
            raise ConfigError("sails", f"sail plan {self.name!r} has no sails")


@dataclass(frozen=True, slots=True, kw_only=True)
class Rig:
    """Rig: mast height, sails, sail plans and the crew's trim limits.

    ``mast_height`` is the masthead height above the waterline [m]. The effective rig height of the
    induced-drag term follows the ORC VPP 2013 (:func:`racelab.physics.sails.orc_effective_height`):
    ``span_correction`` x kheff(AWA) x ``mast_height`` for main + headsail plans, and
    ``spinnaker_height`` x ``mast_height`` for plans with a sail set flying. ``span_correction`` is
    ORC's effective-span correction (:func:`~racelab.physics.sails.orc_effective_span_correction`
    of roach, I/(P + BAD) and LPG/J); the default 1.03 is that formula for roach 0.2, a 7/8 rig
    and a non-overlapping jib (YD-41 1.029, J/70 1.031). ``spinnaker_height`` is ORC's downwind
    ratio (:func:`~racelab.physics.sails.orc_spinnaker_height_ratio`); default 1.0, a kite hoisted
    to the masthead (built-in yachts 0.98-1.05).
    ``reef_min`` / ``flat_min`` bound the VPP's and tailers' trim (reef r, flat f in (0, 1]);
    ``twist`` is the default twist t in [0, 1) (paper eq. 10).
    """

    mast_height: float
    sails: tuple[Sail, ...]
    plans: tuple[SailPlan, ...]
    reef_min: float = 0.6
    flat_min: float = 0.4
    twist: float = 0.0
    span_correction: float = 1.03
    spinnaker_height: float = 1.0

    def __post_init__(self):
        check_range("mast_height", self.mast_height, 1.0, 120.0, unit="m")
        names = [s.name for s in self.sails]
        if len(set(names)) != len(names):
            raise ConfigError("sails", f"sail names must be unique, got {names}")
        if not self.plans:
            raise ConfigError("plans", "a rig needs at least one sail plan")
        for p in self.plans:
            for s in p.sails:
                if s not in names:
                    raise ConfigError(f"plans.{p.name}", f"sail {s!r} is not defined (sails: {', '.join(names)})")
        for s in self.sails:
            if s.z_ce >= self.mast_height:
                raise ConfigError(f"sails.{s.name}.z_ce", f"{s.z_ce:g} m must be below the mast height {self.mast_height:g} m")
        check_range("reef_min", self.reef_min, 0.1, 1.0)
        check_range("flat_min", self.flat_min, 0.1, 1.0)
        check_range("twist", self.twist, 0.0, 1.0, hi_open=True)
        check_range("span_correction", self.span_correction, 0.5, 1.5)
        check_range("spinnaker_height", self.spinnaker_height, 0.5, 1.5)

    def sail(self, name: str) -> Sail:
        for s in self.sails:
            if s.name == name:
                return s
        raise KeyError(name)

    def plan(self, name: str) -> SailPlan:
        for p in self.plans:
            if p.name == name:
                return p
        raise KeyError(name)


@dataclass(frozen=True, slots=True, kw_only=True)
class Inertia:
    """Mass moments of inertia, added masses and damping for the dynamic model.

    Every ``None`` is estimated by :mod:`racelab.physics.inertia` from the geometry (gyradii for
    the rigid body; strip theory for added mass, MODEL.md section 2).

    ixx, izz : roll and yaw moments of inertia of the yacht [kg m2].
    m_x, m_y : surge and sway added mass [kg]; j_xx, j_zz : roll and yaw added inertia [kg m2].
    roll_damping_quadratic : K_pp in K = -K_pp p|p| [N m s2]; yaw_damping_quadratic : N_rr in N = -N_rr r|r| [N m s2].
    """

    ixx: float | None = None
    izz: float | None = None
    m_x: float | None = None
    m_y: float | None = None
    j_xx: float | None = None
    j_zz: float | None = None
    roll_damping_quadratic: float | None = None
    yaw_damping_quadratic: float | None = None

    def __post_init__(self):
        for n in ("ixx", "izz", "m_x", "m_y", "j_xx", "j_zz", "roll_damping_quadratic", "yaw_damping_quadratic"):
            _opt(n, getattr(self, n), 0.0, 1e12)


@dataclass(frozen=True, slots=True, kw_only=True)
class Yacht:
    """A complete yacht. ``source`` cites where its numbers come from."""

    name: str
    hull: Hull
    keel: Foil
    rudder: Foil
    stability: Stability
    rig: Rig
    inertia: Inertia = field(default_factory=Inertia)
    title: str = ""
    source: str = ""

    def __post_init__(self):
        if not self.name:
            raise ConfigError("name", "a yacht needs a name")
        lwl = self.hull.lwl
        for part, foil in (("keel", self.keel), ("rudder", self.rudder)):
            if not (-0.2 * lwl <= foil.x_fpp <= 1.3 * lwl):
                raise ConfigError(f"{part}.x_fpp", f"{foil.x_fpp:g} m lies outside [-0.2, 1.3] LWL = [{-0.2*lwl:g}, {1.3*lwl:g}] m")
        if self.rudder.x_fpp <= self.keel.x_fpp:
            raise ConfigError("rudder.x_fpp", f"the rudder ({self.rudder.x_fpp:g} m) must be aft of the keel ({self.keel.x_fpp:g} m)")
        if self.canoe_volume <= 0.05 * self.hull.displacement / RHO_WATER:
            raise ConfigError("keel.volume", "keel + rudder volume leaves (almost) no canoe-body volume")

    # --- derived -------------------------------------------------------------------------
    @property
    def mass(self) -> float:
        """Total sailing mass: displacement + crew [kg]."""
        return self.hull.displacement + self.stability.crew_mass

    @property
    def volume(self) -> float:
        """Total displaced volume [m3]."""
        return self.mass / RHO_WATER

    @property
    def canoe_volume(self) -> float:
        """Canoe-body displaced volume Vc = total - keel - rudder [m3] (DSYHS uses Vc)."""
        return self.volume - self.keel.displaced_volume - self.rudder.displaced_volume

    @property
    def draft(self) -> float:
        """Maximum draft T = keel root depth + keel span [m]."""
        z = self.hull.tc if self.keel.z_root is None else self.keel.z_root
        return z + self.keel.span

    @property
    def crew_arm(self) -> float:
        return 0.45 * self.hull.beam_overall if self.stability.crew_arm is None else self.stability.crew_arm

    @property
    def sail_area_upwind(self) -> float:
        """Area of the first sail plan [m2]."""
        return sum(self.rig.sail(s).area for s in self.rig.plans[0].sails)
