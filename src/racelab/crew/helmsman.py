r"""The automatic helmsman (paper section 6.1): PID steering on AWA or heading, and tacks/gybes.

A small explicit state machine. Modes (:attr:`Helmsman.mode`):

``'awa'``
    PID on the apparent wind angle, eq. (1) of [1] (upwind and dead-downwind legs).
``'heading'``
    PID on the heading, eq. (2) of [1] (reaching legs, straight to a mark).
``'tacking_pid'``
    A tack or gybe in the paper's "PID-assisted" mode: the sign of ``awa_ref`` has been flipped and
    the AWA PID steers the boat round.
``'tacking_prescribed'``
    A tack or gybe in the paper's "prescribed delta" mode: the controller is off and the rudder
    follows a named profile (:data:`PROFILES`) of the normalised heading progress, until the boat is
    within ``switch_tolerance`` (15 deg in [1]) of the target heading; then ``'tacking_pid'``.

Transitions (each returns or emits an :class:`~racelab.crew.base.Event`)::

    awa      --tack()/gybe(), tack_style 'pid'-------->  tacking_pid         'tack_start' / 'gybe_start'
    awa      --tack()/gybe(), tack_style 'prescribed'->  tacking_prescribed  'tack_start' / 'gybe_start'
    tacking_prescribed --within switch_tolerance----->  tacking_pid         'tack_switch_to_pid' / 'gybe_...'
    tacking_pid --|awa - awa_ref| < tack_end_awa
                  and |r| < tack_end_yaw_rate-------->  awa                 'tack_end' / 'gybe_end'
    awa      --set_heading()------------------------>  heading             'mode' (+ 'setpoint')
    heading  --set_awa_ref()------------------------>  awa                 'mode' (+ 'setpoint')

A manoeuvre also hands over (prescribed) or ends (PID) after ``tack_timeout`` seconds, with
``timeout = 1`` in the event's values. A request that does not fit the state (a tack while
reaching, a setpoint change mid-tack, a tack with |TWA| >= 90 deg) changes nothing and returns a
``'request_rejected'`` event saying why.

The target heading of a manoeuvre is fixed when it starts: :math:`\psi_{target} = TWD -
TWA_{target}`, with :math:`TWA_{target}` the TWA at which the boat would see the new ``awa_ref``
(:func:`target_twa`: the wind triangle at the current TWS, the current surge speed and the mirrored
sway speed). The prescribed profile's progress is
:math:`s = \mathrm{wrap}(\psi - \psi_{start}) / \mathrm{wrap}(\psi_{target} - \psi_{start})`.

Signs (racelab's, :mod:`racelab.physics`): ``awa``/``twa`` + = starboard tack; heading clockwise
from north; rudder :math:`\delta > 0` yaws the bow to starboard. With these signs eq. (1) holds as
printed,

.. math::  \delta = K_p e_{awa} + K_i \int e_{awa}\,dt + K_d \frac{de_{awa}}{dt},
           \qquad e_{awa} = \mathrm{wrap}(awa - awa_{ref}),

because on starboard tack :math:`awa > awa_{ref}` means sailing too low, and heading up (bow to
starboard, towards the wind) needs :math:`\delta > 0`; on port tack both angles are negative and
:math:`awa > awa_{ref}` means pinching, and bearing away is again bow to starboard. Eq. (2) must
change sign:

.. math::  \delta = -K_p e_\psi - K_i \int e_\psi\,dt - K_d \frac{de_\psi}{dt},
           \qquad e_\psi = \mathrm{wrap}(\psi - \psi_{ref}),

since :math:`\psi > \psi_{ref}` means the bow is too far clockwise and must turn to port. Gains are
per radian of error (the same number per degree): ``kp`` [rad/rad], ``ki`` [1/s], ``kd`` [s]; the
paper's tuned set is Kp = 1.0, Ki = 0.01, Kd = 0.1 [1].

Implementation choices (documented because they are not in [1]):

* Gain schedule: eq. (1) runs with the paper's gains while ``|awa_ref| < off_wind_awa`` (40 deg);
  beyond, and in heading mode, racelab's own sets (:class:`HelmsmanParams`), since the paper's
  Kd = 0.1 leaves the yacht hunting (and gybing) off the wind. See ``docs/crew.md``.
* The derivative acts on the measurement (:math:`d(awa)/dt` or :math:`d\psi/dt`, finite
  differences between control steps), which equals :math:`de/dt` while the setpoint is constant and
  gives no derivative kick when it steps (at a tack the setpoint jumps by 2 |awa_ref|).
* The integral is stored as its rudder contribution :math:`u_I` [rad] (the sign of each mode
  included), clamped to ``integral_limit`` (anti-windup), and frozen while the rudder demand is at
  the angle limit in the direction the error pushes it (conditional integration). Storing the
  contribution makes mode changes bumpless. At a tack or gybe :math:`u_I \to -u_I`: the steady
  weather-helm offset on the new tack is the mirror image of the old one. The integral is also held
  through a manoeuvre and whenever :math:`|e| \ge` ``integral_band`` (10 deg): it is there for the
  steady weather-helm offset, and tens of degrees of transient error for seconds (a tack, a big
  setpoint step) would otherwise leave degrees of spurious rudder offset, which Ki = 0.01 takes
  minutes to unwind.
* The PID output is a demand. The actuator (what :meth:`Helmsman.step` returns) first clips it to
  :math:`\pm` ``max_rudder`` and then moves from the observed rudder position towards it by at most
  ``rudder_rate * dt``: a helmsman cannot slam the rudder over. The angle limit wins if the two
  disagree.

References
----------
.. [1] "Including human performance in the dynamic model
   of a sailing yacht: a MATLAB-Simulink based tool", section 6.1, eqs. (1)-(4), Figure 5.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from racelab.crew.base import Event, Observation, event
from racelab.errors import ConfigError
from racelab.physics.yacht import check_range
from racelab.units import wrap_pi

MODES = ("awa", "heading", "tacking_pid", "tacking_prescribed")
TACK_STYLES = ("pid", "prescribed")
_DEG = math.pi / 180.0


def _wrap(a: float) -> float:
    return float(wrap_pi(a))


# --------------------------------------------------------------------------------------------------
# prescribed-rudder profiles (Figure 5 of [1])
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class RudderProfile:
    """Rudder angle across a prescribed tack, as a fraction of ``max_rudder``, over the normalised
    heading progress s in [0, 1] (0 = heading when the tack starts, 1 = target heading).

    Piecewise linear through the knots ``(s, frac)``; s is clipped to [0, 1]. The sign (the turn
    direction) is applied by the helmsman. ``frac(0) > 0``, or the boat would never start turning.
    """

    name: str
    s: tuple[float, ...]
    frac: tuple[float, ...]
    description: str

    def __post_init__(self):
        if len(self.s) != len(self.frac) or len(self.s) < 2:
            raise ConfigError(f"profile.{self.name}", "needs >= 2 knots, as many s as frac values")
        for i, (si, fi) in enumerate(zip(self.s, self.frac)):
            check_range(f"profile.{self.name}.s[{i}]", si, 0.0, 1.0)
            check_range(f"profile.{self.name}.frac[{i}]", fi, 0.0, 1.0)
        if self.s[0] != 0.0 or self.s[-1] != 1.0 or any(b <= a for a, b in zip(self.s, self.s[1:])):
            raise ConfigError(f"profile.{self.name}.s", "knots must increase strictly from 0 to 1")
        if self.frac[0] <= 0.0:
            raise ConfigError(f"profile.{self.name}.frac[0]", "must be > 0 (the boat must start turning)")

    def __call__(self, s):
        """Fraction of max rudder at progress ``s`` (scalar or array)."""
        out = np.interp(np.clip(np.asarray(s, float), 0.0, 1.0), self.s, self.frac)
        return out if out.ndim else float(out)

    @property
    def peak(self) -> float:
        """Largest fraction of max rudder."""
        return max(self.frac)

    @property
    def s_peak(self) -> float:
        """Progress at which the peak is first reached."""
        return self.s[self.frac.index(self.peak)]


def _profile(name, knots, description):
    return RudderProfile(name=name, s=tuple(k[0] for k in knots), frac=tuple(k[1] for k in knots),
                         description=description)


#: Named prescribed-rudder profiles. Figure 5 of [1] shows five rudder tracks but gives no numbers;
#: these five shapes are racelab's design, chosen to span the styles the paper discusses.
#: ``'come_up_peak'`` follows the text: "peaks of delta in the region of 60 % of the maximum allowed
#: rudder angle" early in the tack ("large rudder angles in the first stages of a tack proved
#: beneficial", [1] citing Masuyama). With the default 15 deg switch tolerance and a ~75-85 deg tack
#: the PID takes over near s = 0.8, so the last part of each profile matters only for wider turns.
PROFILES: dict[str, RudderProfile] = {p.name: p for p in (
    _profile("come_up_peak", [(0.0, 0.25), (0.08, 0.60), (0.25, 0.60), (0.50, 0.35), (0.80, 0.20), (1.0, 0.0)],
             "Large early rudder: 60 % of max by 8 % of the turn, held to 25 %, then eased to 20 % by 80 % "
             "and to zero at the target heading (paper: the best prescribed style, close to the PID)."),
    _profile("constant", [(0.0, 0.35), (1.0, 0.35)],
             "35 % of max rudder throughout; the PID takes over (and takes the rudder off) near the end."),
    _profile("linear_ramp", [(0.0, 0.10), (1.0, 0.50)],
             "Timid start: 10 % of max rudder growing linearly to 50 % at the target heading."),
    _profile("late_peak", [(0.0, 0.10), (0.30, 0.20), (0.60, 0.50), (0.85, 0.30), (1.0, 0.0)],
             "Small rudder while coming up, a 50 % peak at 60 % of the turn, as the bow passes head to wind."),
    _profile("gentle", [(0.0, 0.10), (0.20, 0.20), (0.50, 0.25), (0.80, 0.20), (1.0, 0.0)],
             "Small rudder throughout, at most 25 % of max: a slow, wide tack."),
)}


# --------------------------------------------------------------------------------------------------
# parameters
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class PidGains:
    """One PID gain set, per radian of error: ``kp`` [-], ``ki`` [1/s], ``kd`` [s]."""

    kp: float = 1.0
    ki: float = 0.01
    kd: float = 0.1

    def __post_init__(self):
        check_range("kp", self.kp, 0.0, 50.0)
        check_range("ki", self.ki, 0.0, 10.0, unit="1/s")
        check_range("kd", self.kd, 0.0, 10.0, unit="s")


@dataclass(frozen=True, slots=True, kw_only=True)
class HelmsmanParams:
    """Helmsman settings. SI: angles [rad], rates [rad/s], times [s].

    Gains are per radian of error (equal to per degree). ``kp``, ``ki``, ``kd`` are the AWA-mode
    gains, defaulting to the paper's tuned set Kp = 1.0, Ki = 0.01, Kd = 0.1 ([1], section 6.1a,
    "focused on tacking performance"); they steer whenever ``|awa_ref| < off_wind_awa`` (beating).
    ``off_wind_gains`` (AWA mode, ``|awa_ref| >= off_wind_awa``) and ``heading_gains`` are racelab's:
    the paper gives none for them, and its AWA set is not stable off the wind on racelab's yachts
    (see ``docs/crew.md``, "Gains off the wind"): with Kd = 0.1 the YD-41 with a spinnaker hunts by
    10-25 deg in heading mode and in AWA mode, and gybes back and forth from TWA ~150 deg in 5-8 m/s,
    because downwind the yaw is barely stable and AWA moves 2-3 times faster than the heading.
    """

    kp: float = 1.0
    ki: float = 0.01
    kd: float = 0.1
    off_wind_gains: PidGains = PidGains(kp=0.5, ki=0.01, kd=0.5)
    heading_gains: PidGains = PidGains(kp=1.0, ki=0.01, kd=0.5)
    #: |awa_ref| from which the AWA PID uses ``off_wind_gains`` [rad] (beating is at 18-35 deg)
    off_wind_awa: float = 40.0 * _DEG
    #: default |awa_ref| [rad] (the paper's Table 1 helm sails at 22 deg); the sign is the tack's
    awa_ref: float = 22.0 * _DEG
    max_rudder: float = 30.0 * _DEG         #: rudder angle limit [rad]
    rudder_rate: float = 10.0 * _DEG        #: rudder rate limit [rad/s]
    integral_limit: float = 5.0 * _DEG      #: clamp on the integral's rudder contribution [rad]
    integral_band: float = 10.0 * _DEG      #: the integral runs only while |error| is below this [rad]
    tack_style: str = "pid"                 #: 'pid' (PID-assisted) or 'prescribed' (prescribed delta)
    profile: str = "come_up_peak"           #: key of :data:`PROFILES` for prescribed tacks
    switch_tolerance: float = 15.0 * _DEG   #: prescribed -> PID within this of the target heading [rad]
    tack_end_awa: float = 3.0 * _DEG        #: the tack ends when |awa - awa_ref| is below this [rad]
    tack_end_yaw_rate: float = 2.0 * _DEG   #: ... and |yaw rate| below this [rad/s]
    tack_timeout: float = 60.0              #: a manoeuvre ends (or hands over to the PID) after this [s]

    def __post_init__(self):
        PidGains(kp=self.kp, ki=self.ki, kd=self.kd)   # same ranges
        for name in ("off_wind_gains", "heading_gains"):
            if not isinstance(getattr(self, name), PidGains):
                raise ConfigError(name, f"must be a PidGains, got {type(getattr(self, name)).__name__}")
        check_range("off_wind_awa", self.off_wind_awa, 0.0, math.pi, unit="rad")
        check_range("awa_ref", self.awa_ref, 0.0, math.pi, lo_open=True, hi_open=True, unit="rad")
        check_range("max_rudder", self.max_rudder, 0.0, math.pi / 3, lo_open=True, unit="rad")
        check_range("rudder_rate", self.rudder_rate, 0.0, 2.0, lo_open=True, unit="rad/s")
        check_range("integral_limit", self.integral_limit, 0.0, self.max_rudder, unit="rad")
        check_range("integral_band", self.integral_band, 0.0, math.pi, lo_open=True, unit="rad")
        if self.tack_style not in TACK_STYLES:
            raise ConfigError("tack_style", f"{self.tack_style!r} is not one of {', '.join(TACK_STYLES)}")
        if self.profile not in PROFILES:
            raise ConfigError("profile", f"{self.profile!r} is not one of {', '.join(PROFILES)}")
        check_range("switch_tolerance", self.switch_tolerance, 0.0, math.pi / 2, lo_open=True, unit="rad")
        check_range("tack_end_awa", self.tack_end_awa, 0.0, math.pi / 6, lo_open=True, unit="rad")
        check_range("tack_end_yaw_rate", self.tack_end_yaw_rate, 0.0, 1.0, lo_open=True, unit="rad/s")
        check_range("tack_timeout", self.tack_timeout, 0.0, 600.0, lo_open=True, unit="s")

    def gains(self, mode: str, awa_ref: float) -> PidGains:
        """The gain set that steers in ``mode`` ('awa', 'tacking_pid' or 'heading') at ``awa_ref``."""
        if mode == "heading":
            return self.heading_gains
        if abs(awa_ref) >= self.off_wind_awa:
            return self.off_wind_gains
        return _pid_gains(self.kp, self.ki, self.kd)


@functools.lru_cache(maxsize=64)
def _pid_gains(kp: float, ki: float, kd: float) -> PidGains:
    """One shared (immutable) PidGains per gain triple: the beat gains are asked for every step."""
    return PidGains(kp=kp, ki=ki, kd=kd)


# --------------------------------------------------------------------------------------------------
# the target heading of a manoeuvre
# --------------------------------------------------------------------------------------------------


def target_twa(awa_ref: float, tws: float, u: float, v: float = 0.0) -> float:
    r"""TWA [rad] at which a boat moving at (``u``, ``v``) [m/s] in ``tws`` [m/s] sees ``awa_ref`` [rad].

    The wind triangle in the horizontal body axes: the apparent air velocity is the true wind's minus
    the boat's, so :math:`\tan AWA = (TWS \sin TWA + v)/(TWS \cos TWA + u)`, i.e.
    :math:`TWS \sin(TWA - AWA) = u \sin AWA - v \cos AWA`, and

    .. math::  TWA = AWA + \arcsin\!\left(\frac{u \sin AWA - v \cos AWA}{TWS}\right)

    (signed like ``awa_ref``). With ``v = 0`` this is the no-leeway triangle
    :math:`TWS \sin(TWA - AWA) = V \sin AWA`. The helmsman uses it for the target heading of a
    tack or gybe with the surge speed at the start of the manoeuvre and the *mirrored* sway speed
    (the leeway of the new tack mirrors the old one), i.e. it assumes the boat recovers its speed.
    It ignores the yaw-rate part of the apparent wind and the wind gradient, so it can miss the
    settled TWA by a degree or two; nothing depends on it but the prescribed profile's progress
    variable and the switch-over to the PID, which then settles on ``awa_ref`` itself.
    Returns NaN when no TWA gives that AWA (the arcsine's argument exceeds 1: a fast boat asking
    for an AWA it cannot see); :class:`Helmsman` then mirrors the current TWA instead.
    """
    if not (tws > 0.0):
        return math.nan
    a = abs(awa_ref)
    vs = math.copysign(1.0, awa_ref) * v   # mirrored onto starboard tack (leeway to port: vs < 0)
    x = (u * math.sin(a) - vs * math.cos(a)) / tws
    if abs(x) > 1.0:
        return math.nan
    return math.copysign(a + math.asin(x), awa_ref)


class Manoeuvre(NamedTuple):
    """Bookkeeping of the tack or gybe in progress (fixed when it starts)."""

    kind: str          #: 'tack' or 'gybe'
    style: str         #: 'pid' or 'prescribed'
    t_start: float     #: [s]
    heading_start: float  #: psi at the start [rad]
    heading_target: float  #: psi_target = twd - twa_target [rad]
    turn: float        #: wrap(psi_target - psi_start), + = bow to starboard [rad]
    twa_target: float  #: estimated TWA on the new tack [rad]
    awa_ref_old: float  #: [rad]
    awa_ref_new: float  #: [rad]
    u_start: float     #: surge speed at the start [m/s]


# --------------------------------------------------------------------------------------------------
# the helmsman
# --------------------------------------------------------------------------------------------------


class Helmsman:
    """The automatic helmsman: a PID on AWA or heading with tacks and gybes (see the module docstring).

    Parameters
    ----------
    params : HelmsmanParams, optional
    mode : {'awa', 'heading'}
        Starting mode.
    awa_ref : float, optional
        Signed AWA setpoint [rad]. Default: ``params.awa_ref`` on the tack of the first observation.
    heading_ref : float, optional
        Heading setpoint [rad] for heading mode. Default: the first observed heading.

    Notes
    -----
    Requests (:meth:`tack`, :meth:`gybe`, :meth:`set_awa_ref`, :meth:`set_heading`, :meth:`bear_away`,
    :meth:`head_up`) act on the state at the last :meth:`step` and return their events; ``t``
    defaults to the time of the last observation. :meth:`step` returns the events of the step.
    """

    who = "helmsman"

    def __init__(self, params: HelmsmanParams | None = None, *, mode: str = "awa",
                 awa_ref: float | None = None, heading_ref: float | None = None):
        self.params = params if params is not None else HelmsmanParams()
        if mode not in ("awa", "heading"):
            raise ConfigError("mode", f"a helmsman starts in 'awa' or 'heading' mode, not {mode!r}")
        if awa_ref is not None:
            check_range("awa_ref", abs(awa_ref), 0.0, math.pi, lo_open=True, hi_open=True, unit="rad")
        self.mode: str = mode
        self.awa_ref: float | None = None if awa_ref is None else float(awa_ref)
        self.heading_ref: float | None = None if heading_ref is None else _wrap(heading_ref)
        self.integral: float = 0.0            #: integral's rudder contribution u_I [rad]
        self.manoeuvre: Manoeuvre | None = None
        self.u_min: float = math.nan          #: lowest surge speed seen in the manoeuvre [m/s]
        self.demand: float = 0.0              #: last rudder demand before the actuator limits [rad]
        self.progress: float = math.nan       #: normalised heading progress of a prescribed tack
        self._prev: tuple[float, float] | None = None  # (awa, heading) at the previous step
        self._last: Observation | None = None

    # ---- helpers ---------------------------------------------------------------------------------
    def _t(self, t):
        if t is not None:
            return float(t)
        return self._last.t if self._last is not None else 0.0

    def _reject(self, t, request, reason) -> list[Event]:
        return [event(t, self.who, "request_rejected", f"{request}: {reason}")]

    def _set_mode(self, t, new, why, events, **values):
        old, self.mode = self.mode, new
        events.append(event(t, self.who, "mode", f"{old} -> {new}: {why}",
                            **values))

    @property
    def tacking(self) -> bool:
        return self.mode in ("tacking_pid", "tacking_prescribed")

    # ---- requests -------------------------------------------------------------------------------
    def tack(self, t: float | None = None) -> list[Event]:
        """Request a tack: from AWA mode, sailing upwind (|TWA| < 90 deg at the last observation)."""
        return self._manoeuvre("tack", self._t(t))

    def gybe(self, t: float | None = None) -> list[Event]:
        """Request a gybe: from AWA mode, sailing downwind (|TWA| >= 90 deg at the last observation)."""
        return self._manoeuvre("gybe", self._t(t))

    def _manoeuvre(self, kind: str, t: float) -> list[Event]:
        p = self.params
        if self.mode != "awa":
            return self._reject(t, kind, f"only from AWA mode (mode is {self.mode!r})")
        if self._last is None or self.awa_ref is None:
            return self._reject(t, kind, "no observation yet")
        obs = self._last
        upwind = abs(obs.twa) < math.pi / 2        # the bow (tack) or the stern (gybe) crosses the wind
        if kind == "tack" and not upwind:
            return self._reject(t, kind, f"TWA {math.degrees(obs.twa):.1f} deg is downwind: gybe instead")
        if kind == "gybe" and upwind:
            return self._reject(t, kind, f"TWA {math.degrees(obs.twa):.1f} deg is upwind: tack instead")
        if kind == "tack" and obs.twa * self.awa_ref < 0.0:
            return self._reject(t, kind, "the boat is not yet on the tack of awa_ref")
        old, new = self.awa_ref, -self.awa_ref
        twa_t = target_twa(new, obs.tws, obs.u, -obs.v)   # mirrored leeway
        if math.isnan(twa_t):          # no wind-triangle solution: mirror the current TWA
            twa_t = -obs.twa
        psi_t = _wrap(obs.twd - twa_t)
        turn = _wrap(psi_t - obs.heading)
        self.manoeuvre = Manoeuvre(kind=kind, style=p.tack_style, t_start=t, heading_start=obs.heading,
                                   heading_target=psi_t, turn=turn, twa_target=twa_t, awa_ref_old=old,
                                   awa_ref_new=new, u_start=obs.u)
        self.u_min = obs.u
        self.awa_ref = new
        self.integral = -self.integral        # mirror the weather-helm offset onto the new tack
        self.mode = "tacking_pid" if p.tack_style == "pid" else "tacking_prescribed"
        self.progress = 0.0 if p.tack_style == "prescribed" else math.nan
        detail = (f"{kind} ({'PID-assisted' if p.tack_style == 'pid' else 'prescribed delta, ' + p.profile}): "
                  f"awa_ref {math.degrees(old):.1f} -> {math.degrees(new):.1f} deg, target heading "
                  f"{math.degrees(psi_t) % 360:.1f} deg")
        return [event(t, self.who, f"{kind}_start", detail, awa_ref_old=old, awa_ref=new, heading=obs.heading,
                      heading_target=psi_t, turn=turn, twa=obs.twa, twa_target=twa_t, twd=obs.twd, u=obs.u,
                      prescribed=float(p.tack_style == "prescribed"))]

    def set_awa_ref(self, awa_ref: float, t: float | None = None) -> list[Event]:
        """Set the signed AWA setpoint [rad] (switching to AWA mode if in heading mode).

        The sign must match the current tack: a change of tack is a :meth:`tack` or :meth:`gybe`.
        """
        t = self._t(t)
        check_range("awa_ref", abs(awa_ref), 0.0, math.pi, lo_open=True, hi_open=True, unit="rad")
        if self.tacking:
            return self._reject(t, "set_awa_ref", "a manoeuvre is in progress")
        # the current tack: the setpoint's in AWA mode; the boat's own in heading mode (a heading
        # setpoint may have taken it across the wind)
        if self.mode == "heading" or self.awa_ref is None:
            side = self._last.awa if self._last is not None else None
        else:
            side = self.awa_ref
        if side is not None and side != 0.0 and math.copysign(1.0, awa_ref) != math.copysign(1.0, side):
            return self._reject(t, "set_awa_ref", "the sign of awa_ref is the tack: use tack() or gybe()")
        events: list[Event] = []
        if self.mode == "heading":
            self._set_mode(t, "awa", "set_awa_ref", events, awa_ref=awa_ref)
        old = self.awa_ref
        self.awa_ref = float(awa_ref)
        events.append(event(t, self.who, "setpoint", f"awa_ref -> {math.degrees(awa_ref):.1f} deg",
                            awa_ref=awa_ref, awa_ref_old=math.nan if old is None else old))
        return events

    def set_heading(self, psi_ref: float, t: float | None = None) -> list[Event]:
        """Steer a heading [rad] (switching to heading mode if in AWA mode)."""
        t = self._t(t)
        if not math.isfinite(psi_ref):
            raise ConfigError("psi_ref", f"must be finite, got {psi_ref}")
        if self.tacking:
            return self._reject(t, "set_heading", "a manoeuvre is in progress")
        events: list[Event] = []
        if self.mode == "awa":
            self._set_mode(t, "heading", "set_heading", events, heading_ref=_wrap(psi_ref))
        old = self.heading_ref
        self.heading_ref = _wrap(psi_ref)
        events.append(event(t, self.who, "setpoint", f"heading_ref -> {math.degrees(self.heading_ref) % 360:.1f} deg",
                            heading_ref=self.heading_ref, heading_ref_old=math.nan if old is None else old))
        return events

    def bear_away(self, angle: float, t: float | None = None) -> list[Event]:
        """Turn away from the wind by ``angle`` >= 0 [rad]: |awa_ref| grows, or the heading setpoint
        moves away from the wind (to port on starboard tack)."""
        return self._nudge(+1.0, angle, t, "bear_away")

    def head_up(self, angle: float, t: float | None = None) -> list[Event]:
        """Turn towards the wind by ``angle`` >= 0 [rad] (the opposite of :meth:`bear_away`)."""
        return self._nudge(-1.0, angle, t, "head_up")

    def _nudge(self, away: float, angle: float, t, name: str) -> list[Event]:
        t = self._t(t)
        check_range("angle", angle, 0.0, math.pi, unit="rad")
        if self.tacking:
            return self._reject(t, name, "a manoeuvre is in progress")
        if self.mode == "awa":
            if self.awa_ref is None:
                return self._reject(t, name, "no observation yet")
            mag = min(max(abs(self.awa_ref) + away * angle, 1.0 * _DEG), 179.0 * _DEG)
            return self.set_awa_ref(math.copysign(mag, self.awa_ref), t)
        # heading mode: the side of the wind decides which way is "away"
        if self._last is None or self.heading_ref is None:
            return self._reject(t, name, "no observation yet")
        side = 1.0 if self._last.twa >= 0.0 else -1.0
        return self.set_heading(self.heading_ref - away * side * angle, t)

    def observe(self, obs: Observation) -> None:
        """Take the race's first observation before the first :meth:`step`.

        Requests act on the last observation :meth:`step` took, and a crew asks before it steps the
        helm (the navigator, a person's input), so at the first control step the helm has none and
        rejects a tack ("no observation yet"). A crew calls this before its requests: without an
        observation yet it takes ``obs`` as the last one (and sets ``awa_ref``, if none was given, as
        :meth:`step` would); afterwards it does nothing, and requests still act on the previous step's
        observation. The PID's derivative history (the previous step) is not touched."""
        if self._last is not None:
            return
        if self.awa_ref is None:
            self.awa_ref = math.copysign(self.params.awa_ref, obs.awa if obs.awa != 0.0 else 1.0)
        self._last = obs

    # ---- the step --------------------------------------------------------------------------------
    def step(self, obs: Observation, dt: float) -> tuple[float, list[Event]]:
        """Advance the helm by one control period.

        Parameters
        ----------
        obs : Observation
        dt : float
            Control period [s] (time since the previous step, and the time over which the rudder
            rate limit applies).

        Returns
        -------
        rudder : float
            The new rudder actuator position [rad], within the angle and rate limits.
        events : list of Event
        """
        p = self.params
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ConfigError("dt", f"must be a positive number of seconds, got {dt!r}")
        events: list[Event] = []
        t = obs.t
        if self.awa_ref is None:
            self.awa_ref = math.copysign(p.awa_ref, obs.awa if obs.awa != 0.0 else 1.0)
        if self.heading_ref is None and self.mode == "heading":
            self.heading_ref = _wrap(obs.heading)
        m = self.manoeuvre
        if m is not None:
            self.u_min = min(self.u_min, obs.u)

        # ---- transitions -----------------------------------------------------------------------
        if self.mode == "tacking_prescribed":
            to_go = _wrap(m.heading_target - obs.heading)
            self.progress = _wrap(obs.heading - m.heading_start) / m.turn if m.turn != 0.0 else 1.0
            timeout = t - m.t_start > p.tack_timeout
            if abs(to_go) <= p.switch_tolerance or self.progress >= 1.0 or timeout:
                self.mode = "tacking_pid"
                why = "timeout" if timeout else f"within {math.degrees(p.switch_tolerance):.0f} deg of target"
                events.append(event(t, self.who, f"{m.kind}_switch_to_pid",
                                    f"prescribed delta -> AWA PID ({why}), "
                                    f"{math.degrees(abs(to_go)):.1f} deg to go",
                                    heading=obs.heading, heading_target=m.heading_target, to_go=to_go,
                                    progress=self.progress, rudder=obs.rudder, awa=obs.awa, u=obs.u,
                                    elapsed=t - m.t_start, timeout=float(timeout)))
        elif self.mode == "tacking_pid":
            err = _wrap(obs.awa - self.awa_ref)
            timeout = t - m.t_start > p.tack_timeout
            if (abs(err) < p.tack_end_awa and abs(obs.yaw_rate) < p.tack_end_yaw_rate) or timeout:
                self.mode = "awa"
                events.append(event(t, self.who, f"{m.kind}_end",
                                    f"{m.kind} done in {t - m.t_start:.1f} s"
                                    f"{' (timeout)' if timeout else ''}, heading change "
                                    f"{math.degrees(_wrap(obs.heading - m.heading_start)):.1f} deg",
                                    duration=t - m.t_start, heading=obs.heading,
                                    heading_change=_wrap(obs.heading - m.heading_start),
                                    awa=obs.awa, awa_ref=self.awa_ref, yaw_rate=obs.yaw_rate,
                                    u_start=m.u_start, u=obs.u, u_min=self.u_min, timeout=float(timeout)))
                self.manoeuvre = None
                self.progress = math.nan

        # ---- demand ----------------------------------------------------------------------------
        prev = self._prev
        if self.mode == "tacking_prescribed":
            s = min(max(self.progress, 0.0), 1.0)
            demand = math.copysign(PROFILES[p.profile](s) * p.max_rudder, m.turn)
        else:
            if self.mode == "heading":
                sign, err = -1.0, _wrap(obs.heading - self.heading_ref)          # eq. (2), (4)
                rate = 0.0 if prev is None else _wrap(obs.heading - prev[1]) / dt
            else:
                sign, err = 1.0, _wrap(obs.awa - self.awa_ref)                   # eq. (1), (3)
                rate = 0.0 if prev is None else _wrap(obs.awa - prev[0]) / dt
            g = p.gains(self.mode, self.awa_ref)
            pd = sign * (g.kp * err + g.kd * rate)
            lim = p.integral_limit
            i_new = min(max(self.integral + sign * g.ki * err * dt, -lim), lim)
            demand = pd + i_new
            push = sign * err
            hold = (self.mode == "tacking_pid" or abs(err) >= p.integral_band
                    or (abs(demand) >= p.max_rudder and push * demand > 0.0))
            if hold:
                demand = pd + self.integral      # hold u_I: manoeuvre, big transient, or saturated
            else:
                self.integral = i_new
        self.demand = demand

        # ---- actuator: angle limit, then rate limit from the observed position -----------------
        target = min(max(demand, -p.max_rudder), p.max_rudder)
        step = p.rudder_rate * dt
        rudder = obs.rudder + min(max(target - obs.rudder, -step), step)
        rudder = min(max(rudder, -p.max_rudder), p.max_rudder)

        self._prev = (obs.awa, obs.heading)
        self._last = obs
        return float(rudder), events
