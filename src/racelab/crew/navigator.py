r"""The automatic navigator (paper section 6.3(a)): race strategy on one boat, as a small state machine.

Each control step :meth:`Navigator.step` looks at the boat (a :class:`NavContext`) and, through the
helm's requests (``tack``, ``set_heading``, ``set_awa_ref``; :class:`~racelab.crew.base.HelmLike`),
applies the paper's six rules, a seventh of racelab's (not in [1]), and racelab's downwind strategy
(the upwind rules mirrored onto runs; see "Downwind strategy" below):

1. **bounds** -- on upwind legs keep within ``bound`` of the course axis: outside it and heading
   further out, tack;
2. **header** -- tack on a header (a shift that forces the helmsman, who holds ``awa_ref``, to bear
   away) of at least ``header_threshold``, measured from the reference TWD of the current tack;
3. **layline** -- tack onto the layline of the upwind mark when the boat reaches it;
4. **recovery** -- no new tack before the VMG is back to ``recovery_fraction`` of the target VMG and
   ``min_tack_interval`` has passed since the last tack ended;
5. **approach** -- within ``mark_approach_distance`` of an upwind mark look for the favoured layline
   (the port-tack layline for a port rounding) and ignore headers whose tack would lead away from it;
6. **direct** -- within ``direct_distance`` of the mark, if bearing away is needed to point at it, sail
   straight to it in heading mode; back to AWA mode when the mark can no longer be fetched, or on the
   next leg;
7. **overstood / passed mark** (``RULE_OVERSTOOD``) -- (a) a layline tack no longer waits for rule 4's
   VMG recovery once the boat is ``overstand_margin`` beyond the layline (only for
   ``min_tack_interval``); (b) a boat beyond its mark's gate line that has not rounded it (passed it
   on the wrong side, or outside the gate radius) sails back round it through a *return point*, and
   a target lying abaft the beam is tacked for (across the wind) or headed for (on this side).
   See "Rule 7" below.

States (:attr:`Navigator.state`) and transitions, each with the :class:`~racelab.crew.base.Event`
``kind`` it emits (``who='navigator'``)::

    beat    --rule 1, 3 or 2 fires, helm accepts the tack-->  tacking   'tack'
    tacking --helm.tacking turns False------------------->  beat      (recovering latch set)
    beat    --recovering and VMG/interval recovered------>  beat      'recovered'
    beat    --settle_time on the new tack elapsed-------->  beat      'reference'
    beat    --mark fetchable by bearing away (rule 6)
              or off-wind leg with the target fetchable->  direct    'direct'  (+ helm 'mode')
    direct  --the target moved above close-hauled,
              farther than direct_commit_distance------->  beat      'direct_off' (+ helm 'mode')
    beat    --off-wind leg, the target deeper than the
              run angle, farther than direct_distance--->  run       'run'     (+ helm 'mode')
    direct  --the same, deeper by direct_exit_tolerance-->  run       'run'
    run     --downwind rule 3, 1 or 2 fires------------->  gybing    'gybe'    (a heading setpoint)
    gybing  --on the new gybe, or min_gybe_interval----->  run       'gybe_end'
    run     --within direct_distance, fetching on this
              gybe, or no longer a run----------------->  direct    'direct'  (rule 6)
    any     --new_leg(leg, t)-------------------------->  (same)    'new_leg'

The rule-7 return latch (:attr:`Navigator.returning`) is a flag beside the state, like rule 4's
recovering latch::

    not returning --on or beyond the mark's gate line----------->  returning      'return'
    returning     --return_distance / 2 behind the gate line----->  not returning  'return_end'
    not returning --beyond the finish line outside an end-------->  returning      'finish_return'
    returning     --return_distance / 2 behind the finish line--->  not returning  'finish_return_end'
    any           --new_leg(leg, t)----------------------------->  not returning

Status events, each once per episode (emitted when a condition starts, again only after it has
lapsed and returned): ``'approach'`` (entered the approach zone), ``'layline'`` (fetching the mark on
the current tack), ``'bound'`` (outside the bound but heading back in), ``'hold'`` (a header a rule
chose to ignore, with the reason) and ``'suppressed'`` (a tack rule 4 forbade: "header 6.1 deg but
recovering: VMG 78 % < 90 %"). Every event carries the numbers behind it in ``values``.

Priority, evaluated each step in this order (the first that acts ends the step):

0. a tack in progress (the helm's ``tacking``): wait; nothing else is evaluated; likewise a gybe in
   progress (state ``gybing``);
1. the run state's step (downwind rules, below); direct-mode upkeep (update the heading setpoint, or
   leave direct mode; or enter the run state);
2. rule 6, enter direct mode;
3. rule 1, bounds (gated by ``min_tack_interval`` only: the paper calls crossing the bound "too
   risky", so safety is not made to wait for the VMG to recover);
4. rule 3, layline (gated by rule 4);
5. rule 2, header (gated by rule 4; vetoed by rule 5 in the approach zone, when the boat still
   fetches the mark on the current tack, or when the tack would head further out of bounds).

Rule 7 acts inside this order: the return latch is updated before the geometry (so every rule sees
the return point as the target while it is set); 7a is part of step 4 (the layline tack, gated by
``min_tack_interval`` instead of rule 4 once overstood); the rule-7 direct entry is the last case of
step 2; the rule-7 tack towards a target abaft the beam across the wind comes between steps 4 and 5.

Rule 7: overstood and passed marks
----------------------------------
Rule 4 can hold a layline tack back until the boat has sailed far past the layline, and the leg
advances only through the mark's rounding gate (:func:`racelab.course.passed_mark`), so a boat that
then passes the mark on the wrong side used to sail on until ``t_max`` (none of rules 1-6 acts on a
mark lying abaft the beam across the wind). Rule 7 closes both holes; it is racelab's, not [1]'s.

* **7a, overstood.** Every second spent beyond the other tack's layline adds about
  :math:`2\sin^2\beta` seconds of sailing to the leg (the extra distance is :math:`d\tan\beta` for
  an overstand :math:`d`, gained at :math:`V\sin 2\beta`): 0.8 s per s at :math:`\beta` = 40 deg,
  while a tack from 85 % instead of 90 % of the target VMG costs hardly more than any other tack. So
  once ``distance_to_layline(..., -s) >= layline_margin + overstand_margin`` the layline tack is made
  although rule 4 still reports the boat as recovering (``min_tack_interval`` still applies, against
  tack-in-tack loops, as for rule 1). Event ``'tack'`` with ``rule = 7``, ``overstand_margin`` and
  ``vmg_fraction``: "tack: overstood the port layline of M2 by 10.3 m >= 10.0 m, although recovering:
  VMG 88 % < 90 %".
* **7b, passed.** With the leg's bearing :math:`b`, :math:`\hat e = (\sin b, \cos b)`, the boat is on
  or beyond the gate line when :math:`f = (P - M)\cdot\hat e \ge 0`. Since the leg would have
  advanced had the boat crossed the gate ray, :math:`f \ge 0` on the same leg means the mark was
  passed on the wrong side (gate offset :math:`g < 0`, the ``passed_mark`` ray coordinate) or outside
  the gate's radius. The latch is set ('return', with ``beyond_gate`` = f, ``gate_offset`` = g and
  the return point) and the target becomes the return point
  :math:`R = M + c\,(\sigma\cos b - \sin b,\; -\sigma\sin b - \cos b)`, ``c = return_distance``
  behind the gate line and as far to the rounding side (:math:`\sigma` = +1 port rounding: to the
  right looking along the leg); from there the boat beats up through the correct gate ray (for a
  windward mark, R lies on or just beyond the layline of the rounding side when
  :math:`\beta \le 45` deg). All rules then work on R (no mark clearance, no approach zone). The
  latch clears ('return_end') once :math:`f \le -c/2`, and on a new leg.
* **7b, abaft the beam.** On an upwind leg a target with :math:`|\mathrm{TWA}_{needed}| \ge 90` deg
  (level with or above the boat) on the other side of the wind: tack ('tack', ``rule = 7``, gated by
  ``min_tack_interval`` only; 'suppressed' otherwise) -- not within ``direct_commit_distance`` of the
  target (its bearing swings fast there) and only at :math:`|\mathrm{TWA}| <` ``RULE7_MAX_TWA``
  (85 deg: a boat still heading up from a run would have the tack rejected by the helm). On this side,
  when rule 6 does not go direct (``fetch_bear_away_angle`` None and farther than
  ``direct_distance``): go direct ('direct', ``rule = 7``). While returning the direct-mode exit test
  uses :math:`|\mathrm{TWA}_{needed}|` (the return point may lie dead downwind, where the sign flips).
* **7b, the finish line passed outside an end.** Crossing the line's extension beyond an end does not
  finish (:func:`racelab.course.crossed`), and a boat doing so (a duck, a shift, a start beyond it)
  used to sail on until ``t_max``, or, heading for the line from the far side, cross it backwards
  (which the race's finish test, of either direction, counts). A real crew comes back round that end
  and crosses from the course side (RRS: finishing). With :math:`Q_1, Q_2` the ends,
  :math:`\hat e = (Q_2 - Q_1)/L`, the line's normal :math:`\hat n` (the far side, where a ``+1``
  crossing goes), :math:`s = \hat n\cdot(P - Q_1)` and :math:`u = \hat e\cdot(P - Q_1)`: a boat
  with :math:`s \ge` ``FINISH_RETURN_MARGIN`` (0.1) boat lengths and :math:`u < 0` (end 1) or
  :math:`u > L` (end 2) has passed outside that end (closer to the extension it is sailing along the
  line, part of its hull still on the course side). The latch is set ('finish_return', with ``end``,
  ``end_offset`` = how far outside, ``beyond_line`` = s and the return point) and the target becomes
  :math:`R = Q_k + c\,(o\,\hat e - \hat n)`, ``c = return_distance`` out beyond that end
  (:math:`o` = +1 at end 2, -1 at end 1) and as far behind the line, so that the way there passes
  outside the end again; all rules then work on R, as for a mark. The latch clears
  ('finish_return_end') once :math:`s \le -c/2`, and the boat sails for the line as usual, crossing
  it from the course side; if it is in direct mode then (running for R) it keeps heading for the line
  (through a heading-mode gybe if need be) until it is on the tack that leads there, instead of
  leaving direct mode on whichever side of dead downwind it happens to be. (A course's lines other
  than the finish are its start line, never a target: ``Course.legs`` lead to marks and the finish.)

``overstand_margin = None`` turns 7a off; ``return_distance = None`` turns 7b off, the finish return
included (the navigator of racelab <= session 2).

Downwind strategy (racelab's, not in [1])
-----------------------------------------
A run is sailed like a beat turned upside down. With :math:`r` = ``NavContext.run_angle`` (the
VPP's best-VMG run TWA at the current TWS, in (pi/2, pi]; NaN = unknown, no strategy) and
:math:`n` = ``twa_needed`` (the TWA that points at the aim point):

* **entry (state 'run', ``RULE_DOWNWIND`` = 8).** On an off-wind leg, not returning (rule 7b), farther
  than ``direct_distance``, with :math:`|n| > r` (the target deeper than the run angle), the boat
  sails heading mode at the TWA setpoint :math:`r` (heading ``twd - s r``, re-sent when it moves by
  ``direct_heading_tolerance``) on the gybe :math:`s = \operatorname{sign}(n)` whose heading points
  closer to the target (:math:`|n| - r` off it instead of :math:`2\pi - |n| - r`). From direct mode
  the entry needs :math:`|n| > r +` ``direct_exit_tolerance`` (hysteresis against the exit below).
* **rule 6 mirror (back to 'direct').** Within ``direct_distance`` of the target, when the target
  needs no more than the run angle on this gybe (:math:`\operatorname{sign}(n) = s`,
  :math:`|n| \le r`: fetching it), or when the leg is no longer a run: direct mode, so that the
  rounding is exactly that of rules 1-7.
* **rule 3 mirror, downwind laylines.** The layline of gybe :math:`o` is the line through the target
  along the heading ``twd - o r`` that fetches it on that gybe. A boat on gybe :math:`s` has
  reached the other gybe's layline (:math:`o = -s`) when the target lies on that side,
  :math:`q = -s\,n > 0`, and :math:`d = D \sin(r - q) \ge` ``downwind_layline_margin`` (:math:`D`
  the distance to the aim point; :math:`d` is the signed distance beyond that layline): gybe (``rule
  = 3``). At the layline no header gybe is evaluated, as upwind.
* **rule 1 mirror, bounds.** Outside the bound and heading further out: gybe (``rule = 1``); outside
  and heading in: the 'bound' status; a header gybe is then held ('hold').
* **rule 2 mirror, headers.** Holding the TWA, the heading is ``twd - s r``; with the shift
  :math:`\Delta = \mathrm{wrap}(\mathrm{twd} - \mathrm{twd}_{ref})` the target (near bearing
  :math:`\mathrm{twd}_{ref} + \pi`) is :math:`\pi - r + s\Delta` off the bow: a shift with
  :math:`s\Delta > 0` (starboard gybe: the wind veers; port: it backs) makes the boat head up, away
  from the target -- downwind the unfavourable shift, the one to gybe on. So the downwind header is

  .. math::  \mathrm{header}_{dw} = s\,\mathrm{wrap}(\mathrm{twd} - \mathrm{twd}_{ref}) = -\mathrm{header},

  the upwind lift (sailors: "gybe on the lifts"). Gybe (``rule = 2``) when it reaches
  ``gybe_header_threshold``; ``'max_lift'`` follows the downwind lifts (header > 0) on a run. The
  reference is rule 2's (settled on each gybe).
* **rule 4 mirror, interval.** No gybe within ``min_gybe_interval`` of the last gybe request
  ('suppressed', once per episode: "gybe: header 6.1 deg >= 5.0 deg but only 8.0 s since the last gybe
  < 20 s"). A heading-mode gybe costs little speed, so there is no VMG gate.
* **the gybe.** A heading setpoint on the other gybe at the run angle (``twd + s r``); state
  'gybing' until the observed TWA is on the new gybe (or ``min_gybe_interval`` has passed), then
  'gybe_end'. In heading mode a gybe is a heading change for the helmsman (as in direct mode); the
  run stays in heading mode so that the hand-over to rule 6's direct mode needs no mode switch, and
  a TWA setpoint does not move with the boat speed as an AWA setpoint would.

Order within the run state: rule 6 mirror, rule 3 mirror, rule 1 mirror, rule 2 mirror, else hold
the run angle. Events: "run: L lies 176.0 deg off the wind, deeper than the run angle 147.5 deg:
starboard gybe at TWA 147.5 deg, heading 212.5 deg; 1600 m to go", "gybe: downwind port layline of L
reached, 10.3 m beyond >= margin 10.0 m; to port at TWA 147.5 deg, heading 147.5 deg", "gybe: header
6.1 deg >= 5.0 deg; ...", "direct: fetching on starboard at TWA 146.2 deg <= run angle 147.5 deg;
...", "direct: within 50 m of the target on the run; ...". ``downwind = False`` (or a NaN run angle)
gives the navigator of session 3 back.

Header sign
-----------
With racelab's signs (:mod:`racelab.physics`) ``twa = wrap(twd - heading)``, so a helmsman holding
``awa_ref`` (a constant TWA to first order) steers ``heading = twd - twa``. Let the wind shift by
:math:`\Delta = \mathrm{wrap}(\mathrm{twd} - \mathrm{twd}_{ref})`:

* at a fixed heading the TWA becomes :math:`\mathrm{twa} + \Delta`. On starboard tack
  (:math:`\mathrm{twa} > 0`) a shift :math:`\Delta < 0` (the wind *backs*, anticlockwise) makes
  :math:`|\mathrm{twa}|` smaller: the boat is pinching and the helmsman must bear away (turn to port,
  the heading falls by :math:`|\Delta|`) to get ``awa_ref`` back;
* the mark lies upwind, near bearing :math:`\mathrm{twd}_{ref}`; close-hauled on starboard the boat
  heads :math:`\mathrm{twd}_{ref} - \beta`; after the shift it heads
  :math:`\mathrm{twd}_{ref} - \beta + \Delta`, i.e. :math:`\beta - \Delta = \beta + |\Delta|` off the
  mark: it is pointing further away from it -- a header;
* on port tack (:math:`\mathrm{twa} < 0`, heading :math:`\mathrm{twd} + \beta`) everything mirrors: the
  header is the wind *veering*, :math:`\Delta > 0`.

Hence, with :math:`s = \operatorname{sign}(\mathrm{twa})` the current tack,

.. math::  \mathrm{header} = -s\,\mathrm{wrap}(\mathrm{twd} - \mathrm{twd}_{ref}),

positive for a header, negative for a lift. Rule 2 fires when ``header >= header_threshold``.

Reference TWD (``shift_reference``)
-----------------------------------
``'settled'`` (default): the circular mean of the (optionally low-pass filtered) TWD over the first
``settle_time`` seconds after the boat settles on a tack -- from the step at which the helm's tack
ends, or from the first step, a new leg or a change of tack the navigator did not ask for. There is
no reference (and so no header) until that window has elapsed. ``'max_lift'``: the same, then the
reference follows every lift, so that headers are measured from the most favourable direction seen
on this tack. ``shift_filter_time`` > 0 low-passes the TWD (first order, on the unit vector)
before either use; the paper's navigator reacts to the raw wind (default 0 = off).

Implementation choices (not in [1])
-----------------------------------
* Bearings use libm's ``math.atan2`` (as the compiled port does; NumPy's ``arctan2`` differs in the last
  bit for some arguments); distances NumPy's ``hypot`` (as numba's ``math.hypot``).
* Laylines use the instantaneous TWD at the boat and the VPP beat angle at the current TWS ("given the
  present wind speed and angle", [1]) through :func:`racelab.course.distance_to_layline` and the leg's
  target point (the mark, or the finish-line centre). A boat on tack ``s`` tacks when it reaches the
  *other* tack's layline (the one it will sail up), ``distance_to_layline(..., -s) >= layline_margin``.
* Rule 6 also enters direct mode anywhere on an upwind leg when the mark can be fetched by bearing
  away at least ``fetch_bear_away_angle`` (default 10 deg; ``None`` = only within
  ``direct_distance``), so a big lift does not carry the boat far to windward of the mark. It aims at a
  point ``mark_clearance`` to the correct side of the mark (to the boat's starboard for a port
  rounding), so that the rounding gate ray (:func:`racelab.course.passed_mark`) is crossed cleanly,
  and allows for leeway: its heading is the one whose course through the water points there
  (:func:`direct_heading`; racelab's, [1] does not say).
* Off-wind legs (the leg is not UPWIND by :func:`racelab.course.leg_type` at the current TWD): the
  navigator sails straight to the target in heading mode whenever it lies at least ``beat_angle``
  off the wind and no deeper than the VPP run angle; deeper, the downwind strategy sails the run
  (below); above ``beat_angle`` it beats to it (rules 2-4; rules 1 and 5 are upwind-only). [1] has no
  downwind strategy.
* The VMG for rule 4 is the velocity made good into the wind, ``u cos(twa) + v sin(twa)`` (surge and
  sway in horizontal body axes). The target VMG is ``NavContext.target_vmg``, else the observation's
  ``vmg_target``; when neither is finite only the interval is checked. ``recovery_timeout`` declares
  the boat recovered anyway after that long (a sub-optimally trimmed boat, Team B of the paper's
  Table 2, may never reach 90 % of the optimum-trim target VMG and would otherwise never tack again).
  The race starts in the recovering state (nothing is known of the boat's speed yet).
* A header is ignored (``'hold'``) while the boat still fetches the mark on its current tack: tacking
  would only sail it away from the mark.
* A tack the helm rejects (``'request_rejected'``, e.g. mid-manoeuvre or in heading mode) is not
  retried for ``max(min_tack_interval, 1 s)``.
* :meth:`step` must be called *before* the crew's ``step`` at each control step, so that a request
  acts in the same step (the helm acts on its last observation, as a human's requests do). At the
  first step the helm has none yet: :class:`racelab.sim.race.RaceCrew` hands it the first
  observation first (:meth:`racelab.crew.helmsman.Helmsman.observe`), so that a tack asked for at
  t = 0 is made then, not rejected and retried ``min_tack_interval`` later. The start does not count
  as a tack: the interval runs from the last tack's end (none: ``-inf``), and rule 4's recovery latch
  (the race starts recovering) gates the VMG-gated rules as before.

References
----------
.. [1] "Including human performance in the dynamic model
   of a sailing yacht: a MATLAB-Simulink based tool" (Robo-Race), section 6.3(a); Tables 2-3
   ("Navigator tacks on headers >= 5 deg / >= 10 deg").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

from racelab.course import (Course, Leg, LegType, Line, Mark, distance_to, distance_to_layline,
                            lateral_offset, leg_type)
from racelab.crew.base import Event, Observation, event
from racelab.errors import ConfigError
from racelab.physics.yacht import check_range
from racelab.units import wrap_pi

_DEG = math.pi / 180.0

#: Navigator states (:attr:`Navigator.state`).
STATES = ("beat", "tacking", "direct", "run", "gybing")
#: Allowed ``NavigatorParams.shift_reference`` values.
SHIFT_REFERENCES = ("settled", "max_lift")
#: Allowed ``NavigatorParams.favoured_layline`` values.
FAVOURED_LAYLINES = ("rounding", "opposite", "port", "starboard", "none")
#: Rule numbers (paper 6.3(a) list order), stored as ``values['rule']`` in tack / hold / suppressed events.
RULE_BOUND, RULE_HEADER, RULE_LAYLINE, RULE_RECOVERY, RULE_APPROACH, RULE_DIRECT = 1, 2, 3, 4, 5, 6
#: racelab's rule 7 (not in [1]): overstood / passed-mark recovery (see the module docstring)
RULE_OVERSTOOD = 7
#: racelab's downwind strategy (not in [1]): the 'run' entry; its gybes carry the number of the upwind rule
#: they mirror (RULE_BOUND, RULE_HEADER, RULE_LAYLINE; see "Downwind strategy" in the module docstring)
RULE_DOWNWIND = 8
#: |awa_ref| restored after direct mode when the helm exposes none [rad] (the paper's Table 1 helm).
#: rule 7 asks for a tack only at |TWA| below this [rad]: the helm tacks only from |TWA| < 90 deg on
#: its previous observation, and a boat still heading up from a run (after direct mode) must not
#: have its tack rejected (a rejected request waits ``max(min_tack_interval, 1 s)``)
RULE7_MAX_TWA = 85.0 * _DEG
DEFAULT_AWA_REF = 22.0 * _DEG
#: rule 7b at the finish: a boat counts as beyond its finish line's extension (outside an end) once its
#: centre is this many boat lengths on the far side [-]. Closer, it is sailing along the line (a boat
#: beside the line aims along it, at the point 10 % in from the end, in the fleet engine), with part of
#: its hull still on the course side (a tenth of a length is about half the beam of a racing yacht)
FINISH_RETURN_MARGIN = 0.1

_TACK_NAME = {1: "starboard", -1: "port"}


def _wrap(a: float) -> float:
    return float(wrap_pi(a))


def _bearing(x: float, y: float, tx: float, ty: float) -> float:
    """Bearing of (tx, ty) from (x, y) [rad], as :func:`racelab.course.bearing_to` but with libm's
    ``math.atan2``: the compiled port (numba) calls the same function, while NumPy's ``arctan2`` differs
    from it in the last bit for some 8 % of arguments, enough to split the two engines on a heading setpoint."""
    return _wrap(math.atan2(float(tx) - float(x), float(ty) - float(y)))


def _deg(a: float) -> float:
    return math.degrees(a)


def _opt(name, value, lo=None, hi=None, **kw):
    return None if value is None else check_range(name, value, lo, hi, **kw)


# --------------------------------------------------------------------------------------------------
# parameters and context
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class NavigatorParams:
    """Navigator settings. SI: angles [rad], distances [m], times [s].

    The paper's test cases (section 7, Tables 2-3) use ``header_threshold`` 5 deg (and 10 deg for
    Team B of Test Case #1); the other values are racelab's (the paper gives none).
    """

    #: rule 2: tack on a header of at least this [rad]
    header_threshold: float = 5.0 * _DEG
    #: rule 1: lateral bound from the course axis [m]; None = the leg's (the course's) bound
    bound: float | None = None
    #: rule 4: no new tack before VMG >= this fraction of the target VMG [-]
    recovery_fraction: float = 0.9
    #: rule 4: ... and before this long after the last tack ended [s]
    min_tack_interval: float = 20.0
    #: rule 4: recovered anyway this long after the tack ended [s]; None = wait for the VMG forever
    recovery_timeout: float | None = 120.0
    #: rule 3: tack this far beyond the layline [m] (overstand allowance; < 0 tacks short of it)
    layline_margin: float = 0.0
    #: rule 5: the approach zone's radius around an upwind mark [m] (6 IACC lengths)
    mark_approach_distance: float = 150.0
    #: rule 5: which layline to look for: 'rounding' (port rounding -> port layline, [1]),
    #: 'opposite' (port rounding -> starboard layline), 'port', 'starboard' or 'none'
    favoured_layline: str = "rounding"
    #: rule 6: within this of the mark sail straight to it if that means bearing away [m]
    direct_distance: float = 50.0
    #: rule 6: anywhere on an upwind leg, go direct if it means bearing away at least this [rad];
    #: None = only within direct_distance
    fetch_bear_away_angle: float | None = 10.0 * _DEG
    #: rule 6: aim this far to the correct side of the mark [m]
    mark_clearance: float = 5.0
    #: rule 6: leave direct mode when the target is this far above the TWA it entered at [rad]
    direct_exit_tolerance: float = 3.0 * _DEG
    #: rule 6: within this of the mark direct mode is kept whatever the wind: the boat shoots the
    #: mark rather than tacking at it (close to the mark its bearing swings fast) [m]
    direct_commit_distance: float = 25.0
    #: rule 6: re-send the heading setpoint when the bearing to the aim point moved this much [rad]
    direct_heading_tolerance: float = 1.0 * _DEG
    #: rule 2: 'settled' or 'max_lift' (see the module docstring)
    shift_reference: str = "settled"
    #: rule 2: the reference is the mean TWD over this long after settling on a tack [s]
    settle_time: float = 10.0
    #: rule 2: first-order low-pass time constant on the TWD [s]; 0 = raw
    shift_filter_time: float = 0.0
    #: rule 7a: this far beyond ``layline_margin`` the layline tack waits for ``min_tack_interval``
    #: only, not for the VMG to recover [m]; None = always wait (rule 4)
    overstand_margin: float | None = 10.0
    #: rule 7b: a boat beyond its mark's gate line without having rounded it sails back through a
    #: point this far behind the gate line and this far to the rounding side of the mark [m]; a boat
    #: beyond its finish line outside an end, through a point this far out beyond that end and this
    #: far behind the line; None = no return (nor the rule-7 tack and direct entry for a mark abaft the beam)
    return_distance: float | None = 50.0
    #: downwind strategy (racelab's): on a leg whose target lies deeper than the VMG-run angle, sail
    #: the run angle and gybe on laylines, headers and bounds; False = straight at the target (session 3)
    downwind: bool = True
    #: downwind rule 2: gybe on a downwind header (a shift that makes the boat head up, away from the
    #: leeward mark) of at least this [rad]
    gybe_header_threshold: float = 5.0 * _DEG
    #: downwind rule 3: gybe this far beyond the other gybe's downwind layline [m] (< 0: short of it)
    downwind_layline_margin: float = 10.0
    #: downwind rule 4: no new gybe before this long after the last gybe request [s]
    min_gybe_interval: float = 20.0

    def __post_init__(self):
        check_range("header_threshold", self.header_threshold, 0.0, math.pi / 2, lo_open=True, unit="rad")
        object.__setattr__(self, "bound", _opt("bound", self.bound, 0.0, lo_open=True, unit="m"))
        check_range("recovery_fraction", self.recovery_fraction, 0.0, 1.5)
        check_range("min_tack_interval", self.min_tack_interval, 0.0, 3600.0, unit="s")
        _opt("recovery_timeout", self.recovery_timeout, 0.0, 3600.0, lo_open=True, unit="s")
        check_range("layline_margin", self.layline_margin, -1000.0, 1000.0, unit="m")
        check_range("mark_approach_distance", self.mark_approach_distance, 0.0, 1.0e5, unit="m")
        if self.favoured_layline not in FAVOURED_LAYLINES:
            raise ConfigError("favoured_layline",
                              f"{self.favoured_layline!r} is not one of {', '.join(FAVOURED_LAYLINES)}")
        check_range("direct_distance", self.direct_distance, 0.0, 1.0e5, unit="m")
        _opt("fetch_bear_away_angle", self.fetch_bear_away_angle, 0.0, math.pi, lo_open=True, unit="rad")
        check_range("mark_clearance", self.mark_clearance, 0.0, 1000.0, unit="m")
        check_range("direct_exit_tolerance", self.direct_exit_tolerance, 0.0, math.pi / 6, unit="rad")
        check_range("direct_commit_distance", self.direct_commit_distance, 0.0, 1.0e4, unit="m")
        check_range("direct_heading_tolerance", self.direct_heading_tolerance, 0.0, math.pi / 6,
                    lo_open=True, unit="rad")
        if self.shift_reference not in SHIFT_REFERENCES:
            raise ConfigError("shift_reference",
                              f"{self.shift_reference!r} is not one of {', '.join(SHIFT_REFERENCES)}")
        check_range("settle_time", self.settle_time, 0.0, 600.0, unit="s")
        check_range("shift_filter_time", self.shift_filter_time, 0.0, 600.0, unit="s")
        _opt("overstand_margin", self.overstand_margin, 0.0, 1000.0, unit="m")
        _opt("return_distance", self.return_distance, 0.0, 1.0e4, lo_open=True, unit="m")
        if not isinstance(self.downwind, bool):
            raise ConfigError("downwind", f"must be True or False, got {self.downwind!r}")
        check_range("gybe_header_threshold", self.gybe_header_threshold, 0.0, math.pi / 2, lo_open=True, unit="rad")
        check_range("downwind_layline_margin", self.downwind_layline_margin, -1000.0, 1000.0, unit="m")
        check_range("min_gybe_interval", self.min_gybe_interval, 0.0, 3600.0, unit="s")


class NavContext(NamedTuple):
    """What the navigator sees at one control step (one boat; plain floats)."""

    obs: Observation     #: the crew's observation (time, heading, twd, twa, u, v...)
    x: float             #: boat position, east [m]
    y: float             #: boat position, north [m]
    leg: Leg             #: the current leg (its target: the mark to round or the finish line)
    course: Course | None  #: the course (for its bound when the leg has none); may be None
    beat_angle: float    #: the yacht's best-VMG beat TWA at the current TWS, from the VPP (> 0) [rad]
    target_vmg: float    #: target upwind VMG from the VPP [m/s]; NaN = unknown
    boat_length: float   #: [m] (distances are also reported in boat lengths)
    #: the yacht's best-VMG run TWA at the current TWS, from the VPP, in (pi/2, pi] [rad]; NaN = unknown
    #: (no downwind strategy)
    run_angle: float = math.nan


#: below this surge speed [m/s] the leeway angle is not allowed for (a boat nearly stopped drifts anyhow)
LEEWAY_MIN_U = 0.5


def direct_heading(aim: float, u: float, v: float) -> float:
    """The heading [rad] whose course through the water is the bearing ``aim`` [rad]: rule 6's direct mode
    allows for leeway. The course is the heading plus the drift angle atan2(v, u) (sway v, + to starboard;
    surge u), so the heading is ``aim - atan2(v, u)``; at surge below LEEWAY_MIN_U, ``aim``. Steered at
    the aim bearing itself, a boat close-hauled 50 m from the mark (leeway 6-7 deg) made 6 m to leeward
    and passed it on the wrong side."""
    if u < LEEWAY_MIN_U:
        return aim
    return _wrap(aim - math.atan2(v, u))


class _Geo(NamedTuple):
    """Per-step geometry (internal)."""

    s: int             # current tack: +1 starboard, -1 port
    tx: float          # target point
    ty: float
    dist: float        # to the target point [m]
    aim_bearing: float  # bearing of the aim point [rad]
    twa_needed: float  # wrap(twd - aim_bearing): the TWA that points at the aim [rad]
    upwind_leg: bool
    d_own: float       # distance_to_layline for the current tack (>= 0: fetching)
    d_other: float     # ... for the other tack (>= margin: tack onto it)
    offset: float      # lateral offset from the leg axis [m]
    bound: float | None
    vmg: float
    vmg_target: float


# --------------------------------------------------------------------------------------------------
# the navigator
# --------------------------------------------------------------------------------------------------


class Navigator:
    """Rule-based race strategy for one boat (see the module docstring for rules, priority and signs).

    Parameters
    ----------
    params : NavigatorParams, optional

    Notes
    -----
    Call :meth:`step` once per control step, before the crew's own ``step``; call :meth:`new_leg`
    when the boat rounds a mark (the simulation detects it with :func:`racelab.course.passed_mark`).
    A change of ``ctx.leg`` without :meth:`new_leg` is detected and handled the same way; the first
    step adopts ``ctx.leg`` silently.
    """

    who = "navigator"

    def __init__(self, params: NavigatorParams | None = None):
        self.params = params if params is not None else NavigatorParams()
        if not isinstance(self.params, NavigatorParams):
            raise ConfigError("params", f"must be a NavigatorParams, got {type(self.params).__name__}")
        self.state: str = "beat"
        self.leg: Leg | None = None
        self.side: int = 0                     #: tack the references belong to (+1 / -1; 0 = none yet)
        self.twd_ref: float | None = None      #: reference TWD of the current tack [rad]
        self.twd_filtered: float | None = None  #: the (filtered) TWD the header is measured on [rad]
        self.header: float = math.nan          #: last header angle, + = header [rad]
        self.recovering: bool = True           #: rule 4 latch
        self.returning: bool = False           #: rule 7b latch: sailing back round a mark not rounded
        #: (or round the end of a finish line passed outside it)
        self._return_end: int = 0              # the finish line's end the boat returns round (1, 2; 0 = none)
        self._rounding_end: bool = False       # finish return over, in direct mode, not yet on the line's tack
        self.t_tack_end: float = -math.inf     #: when the last tack ended [s]
        self._t_recovering: float | None = None  # when the recovering latch was set (timeout origin)
        self.tacks: int = 0                    #: tacks the navigator called
        self.gybes: int = 0                    #: gybes the navigator called (downwind strategy)
        self._gybe_side: int = 0               # the gybe the run state sails (+1 starboard, -1 port)
        self._t_gybe: float = -math.inf        # when the last gybe was requested [s]
        self._collect: list | None = None      # [t0, sum sin, sum cos, n] of the reference window
        self._filt: tuple[float, float] | None = None
        self._t_prev: float | None = None
        self._retry_t: float = -math.inf
        self._active: set = set()              # episode keys active at the previous step
        self._now: set = set()
        self._first = True                     # the first step adopts a helm already in heading mode
        self._expected: int = 0                # the tack a tack in progress leads onto
        # direct mode
        self._twa_close: float | None = None   # |TWA| the boat entered direct mode at (exit reference)
        self._heading_sent: float | None = None
        self._awa_mag: float | None = None     # |awa_ref| to restore after direct mode

    # ---- public ----------------------------------------------------------------------------------
    def note_tack_end(self, t: float) -> None:
        """A tack this navigator did not call has ended at ``t`` (a person's, when it shadows one):
        rule 4's recovery latch starts from here, as after its own tacks."""
        self.recovering = True
        self.t_tack_end = float(t)
        self._t_recovering = float(t)

    def new_leg(self, leg: Leg, t: float) -> list[Event]:
        """The boat starts ``leg`` at ``t`` (a mark was passed): reset the shift reference, episodes,
        approach and retry state. Rule 4's recovery latch survives (a boat slowed by a tack is still
        slow). If the navigator is in direct mode it stays there until the next :meth:`step` decides:
        straight on to a fetchable target, or back to AWA mode for a beat."""
        if not isinstance(leg, Leg):
            raise ConfigError("leg", f"expected a racelab.course.Leg, got {type(leg).__name__}")
        return self._new_leg(leg, float(t), detected=False)

    def step(self, ctx: NavContext, helm: Any) -> list[Event]:
        """Apply the rules once; returns the navigator's events followed by those of the helm's
        requests (``tack_start``, ``mode``, ``setpoint``, ``request_rejected``...)."""
        events: list[Event] = []
        self._now = set()
        try:
            self._step(ctx, helm, events)
        finally:
            self._active = self._now
        return events

    # ---- episodes --------------------------------------------------------------------------------
    def _once(self, events: list[Event], key, t: float, kind: str, detail: str, **values) -> None:
        """Emit a status / suppressed event once per episode of ``key``."""
        self._now.add(key)
        if key not in self._active:
            events.append(event(t, self.who, kind, detail, **values))

    def _keep_episodes(self) -> None:
        """Episodes span the steps in which nothing is evaluated (a tack in progress)."""
        self._now |= self._active

    # ---- references ------------------------------------------------------------------------------
    def _start_reference(self, t: float, side: int) -> None:
        self.side = side
        self.twd_ref = None
        self._collect = [t, 0.0, 0.0, 0]

    def _new_leg(self, leg: Leg, t: float, detected: bool) -> list[Event]:
        old = self.leg
        self.leg = leg
        self.twd_ref = None
        self._collect = None
        self.side = 0
        self.header = math.nan
        self._retry_t = -math.inf
        self._active = set()
        self._now = set()
        self._twa_close = None
        self._heading_sent = None
        self.returning = False
        self._return_end = 0
        self._rounding_end = False
        name = leg.target.name
        frm = "" if old is None else f"{old.target.name} -> "
        detail = (f"new leg {leg.index}: {frm}{name}, bearing {_deg(leg.bearing) % 360:.1f} deg, "
                  f"{leg.length:.0f} m{' (detected)' if detected else ''}")
        return [event(t, self.who, "new_leg", detail, leg=leg.index, bearing=leg.bearing, length=leg.length,
                      detected=float(detected))]

    def _update_twd(self, twd: float, dt: float) -> float:
        tau = self.params.shift_filter_time
        sx, cx = math.sin(twd), math.cos(twd)
        if self._filt is None or tau <= 0.0:
            self._filt = (sx, cx)
        else:
            a = 1.0 - math.exp(-dt / tau) if dt > 0.0 else 0.0
            fs, fc = self._filt
            self._filt = (fs + a * (sx - fs), fc + a * (cx - fc))
        self.twd_filtered = math.atan2(*self._filt)
        return self.twd_filtered

    def _reference(self, t: float, twd_f: float, events: list[Event]) -> None:
        """Collect the settled reference; track lifts for 'max_lift'."""
        p = self.params
        c = self._collect
        if c is not None:
            c[1] += math.sin(twd_f)
            c[2] += math.cos(twd_f)
            c[3] += 1
            if t - c[0] >= p.settle_time - 1e-9:
                self.twd_ref = math.atan2(c[1], c[2])
                self._collect = None
                events.append(event(t, self.who, "reference",
                                    f"reference TWD {_deg(self.twd_ref) % 360:.1f} deg on {_TACK_NAME[self.side]} "
                                    f"(mean of {c[3]} samples over {t - c[0]:.1f} s)",
                                    twd_ref=self.twd_ref, samples=c[3], window=t - c[0], tack=self.side))
        if self.twd_ref is not None:
            self.header = -self.side * _wrap(twd_f - self.twd_ref)
            # downwind the favourable shift is the upwind header (see "Downwind strategy")
            lift = -self.header if self.state in ("run", "gybing") else self.header
            if p.shift_reference == "max_lift" and lift < 0.0:
                self.twd_ref = twd_f
                self.header = 0.0
        else:
            self.header = math.nan

    # ---- helm ------------------------------------------------------------------------------------
    @staticmethod
    def _helm_tacking(helm, obs: Observation, expected: int) -> bool:
        tacking = getattr(helm, "tacking", None)
        if tacking is not None:
            return bool(tacking)
        # a helm without a 'tacking' flag: over once on the new tack and no longer turning fast
        return not ((1 if obs.twa >= 0.0 else -1) == expected and abs(obs.yaw_rate) < 2.0 * _DEG)

    @staticmethod
    def _helm_awa_magnitude(helm) -> float:
        """|awa_ref| of the helm (its setpoint, else its params' default, else DEFAULT_AWA_REF) [rad]."""
        for mag in (getattr(helm, "awa_ref", None), getattr(getattr(helm, "params", None), "awa_ref", None)):
            if isinstance(mag, (int, float)) and math.isfinite(mag) and mag != 0.0:
                return abs(float(mag))
        return DEFAULT_AWA_REF

    @staticmethod
    def _rejected(evs: list[Event]) -> bool:
        return any(e.kind == "request_rejected" for e in evs)

    def _tack(self, ctx: NavContext, helm, g: _Geo, rule: int, detail: str, events: list[Event],
              **values) -> bool:
        t = ctx.obs.t
        evs = list(helm.tack(t))
        events.append(event(t, self.who, "tack", f"tack: {detail}", rule=rule, tack=g.s, twd=ctx.obs.twd,
                            vmg=g.vmg, vmg_target=g.vmg_target, dist_to_mark=g.dist, **values))
        events.extend(evs)
        if self._rejected(evs):
            self._retry_t = t + max(self.params.min_tack_interval, 1.0)
            return False
        self.state = "tacking"
        self.tacks += 1
        self._expected = -g.s
        self.recovering = False
        self.twd_ref = None
        self._collect = None
        self.header = math.nan
        return True

    def _to_direct(self, ctx: NavContext, helm, g: _Geo, why: str, events: list[Event], twa_close: float,
                   rule: int = RULE_DIRECT) -> bool:
        t = ctx.obs.t
        self._awa_mag = self._helm_awa_magnitude(helm)
        h = direct_heading(g.aim_bearing, ctx.obs.u, ctx.obs.v)
        evs = list(helm.set_heading(h, t))
        events.append(event(t, self.who, "direct",
                            f"direct: {why}; {g.dist:.0f} m ({g.dist / ctx.boat_length:.1f} lengths) from "
                            f"{ctx.leg.target.name}, heading {_deg(h) % 360:.1f} deg",
                            dist_to_mark=g.dist, heading_ref=h, twa_needed=g.twa_needed,
                            twa=ctx.obs.twa, bear_away=abs(g.twa_needed) - abs(ctx.obs.twa), rule=rule))
        events.extend(evs)
        if self._rejected(evs):
            self._retry_t = t + max(self.params.min_tack_interval, 1.0)
            return False
        self.state = "direct"
        self._twa_close = twa_close
        self._heading_sent = h
        return True

    # ---- geometry --------------------------------------------------------------------------------
    def _geometry(self, ctx: NavContext) -> _Geo:
        p, obs, leg = self.params, ctx.obs, ctx.leg
        s = 1 if obs.twa >= 0.0 else -1
        tx, ty = (leg.x1, leg.y1) if not self.returning else self._return_point(leg)
        dist = float(distance_to(ctx.x, ctx.y, tx, ty))
        b = _bearing(ctx.x, ctx.y, tx, ty)
        ax, ay = tx, ty
        if isinstance(leg.target, Mark) and p.mark_clearance > 0.0 and not self.returning:
            sig = 1.0 if leg.target.rounding == "port" else -1.0   # pass to the right of a port mark
            ax, ay = tx + sig * p.mark_clearance * math.cos(b), ty - sig * p.mark_clearance * math.sin(b)
        aim = _bearing(ctx.x, ctx.y, ax, ay)
        beta = ctx.beat_angle
        upwind = leg_type(obs.twd, leg.bearing, 2.0 * beta) == LegType.UPWIND
        d_own = float(distance_to_layline(ctx.x, ctx.y, (tx, ty), obs.twd, beta, s))
        d_other = float(distance_to_layline(ctx.x, ctx.y, (tx, ty), obs.twd, beta, -s))
        bound = p.bound if p.bound is not None else (
            leg.bound if leg.bound is not None else (ctx.course.bound if ctx.course is not None else None))
        vmg = obs.u * math.cos(obs.twa) + obs.v * math.sin(obs.twa)
        target = ctx.target_vmg if math.isfinite(ctx.target_vmg) else obs.vmg_target
        return _Geo(s=s, tx=tx, ty=ty, dist=dist, aim_bearing=aim, twa_needed=_wrap(obs.twd - aim),
                    upwind_leg=bool(upwind), d_own=d_own, d_other=d_other,
                    offset=float(lateral_offset(ctx.x, ctx.y, leg)), bound=bound, vmg=vmg,
                    vmg_target=float(target))

    def _favoured(self, leg: Leg) -> int | None:
        """Tack sign of the favoured layline (rule 5), None when there is none."""
        mode = self.params.favoured_layline
        if mode == "none":
            return None
        if mode in ("port", "starboard"):
            return -1 if mode == "port" else 1
        if not isinstance(leg.target, Mark):
            return None                                       # a finish line has no rounding side
        f = -1 if leg.target.rounding == "port" else 1
        return f if mode == "rounding" else -f

    # ---- rule 7b ---------------------------------------------------------------------------------
    def _return_point(self, leg: Leg) -> tuple[float, float]:
        """The point the boat sails back to when returning round ``leg``'s mark (rule 7b):
        ``return_distance`` behind the gate line and as far to the rounding side [m]; for a finish line
        passed outside an end, :meth:`_finish_return_point`."""
        if isinstance(leg.target, Line):
            return self._finish_return_point(leg.target, self._return_end)
        c = self.params.return_distance
        b = leg.bearing
        cb, sb = math.cos(b), math.sin(b)
        sig = 1.0 if leg.target.rounding == "port" else -1.0
        return leg.x1 + c * (sig * cb - sb), leg.y1 - c * (sig * sb + cb)

    def _finish_return_point(self, line: Line, end: int) -> tuple[float, float]:
        """The point a boat that passed the finish line outside end ``end`` (1 or 2) sails back to (rule
        7b, finish): ``return_distance`` out beyond that end along the line and as far behind the line,
        on the course side [m]."""
        c = self.params.return_distance
        ex, ey = line.x2 - line.x1, line.y2 - line.y1
        n = math.hypot(ex, ey)
        ex, ey = ex / n, ey / n                          # along the line, end 1 -> end 2
        nx, ny = -ey, ex                                 # line.normal: the far side (+1 crossing)
        qx, qy, o = (line.x2, line.y2, 1.0) if end == 2 else (line.x1, line.y1, -1.0)
        return qx + c * (o * ex - nx), qy + c * (o * ey - ny)

    def _finish_return_latch(self, ctx: NavContext, t: float, events: list[Event]) -> None:
        """Set the return latch when the boat is on the far side of its finish line beyond an end (it
        passed the line's extension there, which does not finish it); clear it once the boat is half
        ``return_distance`` back behind the line, on the course side."""
        p, line = self.params, ctx.leg.target
        ex, ey = line.x2 - line.x1, line.y2 - line.y1
        L = math.hypot(ex, ey)
        dx, dy = ctx.x - line.x1, ctx.y - line.y1
        s = (-ey * dx + ex * dy) / L                     # >= 0: on the far side (line.normal)
        u = (ex * dx + ey * dy) / L                      # along the line from end 1 [m]
        c = p.return_distance
        if not self.returning:
            if s < FINISH_RETURN_MARGIN * ctx.boat_length or (u >= 0.0 and u <= L):
                return
            end = 2 if u > L else 1
            out = u - L if end == 2 else -u              # how far outside that end [m]
            self.returning = True
            self._return_end = end
            rx, ry = self._finish_return_point(line, end)
            qx, qy = (line.x2, line.y2) if end == 2 else (line.x1, line.y1)
            events.append(event(t, self.who, "finish_return",
                                f"finish return: passed {line.name} {out:.0f} m outside its end {end} "
                                f"({qx:.0f}, {qy:.0f}), {s:.1f} m beyond the line: back round that end via a point "
                                f"{c:.0f} m outside it and {c:.0f} m behind the line",
                                dist_to_end=float(distance_to(ctx.x, ctx.y, qx, qy)), beyond_line=s,
                                end_offset=out, end=float(end), return_x=rx, return_y=ry, return_distance=c,
                                rule=RULE_OVERSTOOD))
        elif s <= -0.5 * c:
            end = self._return_end
            self.returning = False
            self._return_end = 0
            # in direct mode the boat is running for the return point: it keeps heading for the line
            # (through a heading-mode gybe if need be) until it is on the tack that leads there, instead
            # of dropping back to AWA mode on whichever side of dead downwind it happens to be
            self._rounding_end = self.state == "direct"
            qx, qy = (line.x2, line.y2) if end == 2 else (line.x1, line.y1)
            events.append(event(t, self.who, "finish_return_end",
                                f"finish return over: {-s:.1f} m behind {line.name}, round its end {end}: "
                                f"to the line from the course side",
                                dist_to_end=float(distance_to(ctx.x, ctx.y, qx, qy)), beyond_line=s,
                                end=float(end), rule=RULE_OVERSTOOD))

    def _return_latch(self, ctx: NavContext, t: float, events: list[Event]) -> None:
        """Set the return latch when the boat is beyond its mark's gate line (the leg did not advance:
        it has not rounded the mark); clear it once the boat is half ``return_distance`` back behind.
        A finish line: :meth:`_finish_return_latch`."""
        p, leg = self.params, ctx.leg
        if p.return_distance is None:
            return
        if isinstance(leg.target, Line):
            self._finish_return_latch(ctx, t, events)
            return
        if not isinstance(leg.target, Mark):
            return
        b = leg.bearing
        cb, sb = math.cos(b), math.sin(b)
        dx, dy = ctx.x - leg.x1, ctx.y - leg.y1
        f = dx * sb + dy * cb                             # >= 0: on or beyond the gate line
        name = leg.target.name
        if not self.returning:
            if f < 0.0:
                return
            sig = 1.0 if leg.target.rounding == "port" else -1.0
            g = dx * (sig * cb) + dy * (-sig * sb)        # along the rounding-side gate ray: < 0 wrong side
            self.returning = True
            rx, ry = self._return_point(leg)
            c = p.return_distance
            side = "right" if sig > 0.0 else "left"
            how = (f"passed on the wrong side ({-g:.0f} m off it)" if g < 0.0 else
                   f"passed {g:.0f} m out on the rounding side, beyond the gate")
            events.append(event(t, self.who, "return",
                                f"return: {name} {how}, {f:.1f} m beyond its gate line: back round it via a point "
                                f"{c:.0f} m behind it and {c:.0f} m to its {side}",
                                dist_to_mark=float(distance_to(ctx.x, ctx.y, leg.x1, leg.y1)), beyond_gate=f,
                                gate_offset=g, return_x=rx, return_y=ry, return_distance=c, rule=RULE_OVERSTOOD))
        elif f <= -0.5 * p.return_distance:
            self.returning = False
            events.append(event(t, self.who, "return_end",
                                f"return over: {-f:.1f} m behind the gate line of {name}, rounding it again",
                                dist_to_mark=float(distance_to(ctx.x, ctx.y, leg.x1, leg.y1)), beyond_gate=f,
                                rule=RULE_OVERSTOOD))

    # ---- rule 4 ----------------------------------------------------------------------------------
    def _recovery(self, t: float, g: _Geo, events: list[Event]) -> None:
        if not self.recovering:
            return
        p = self.params
        since = t - self.t_tack_end
        if self._t_recovering is None:
            self._t_recovering = t                 # the start: the timeout runs from the first step
        frac = g.vmg / g.vmg_target if math.isfinite(g.vmg_target) and g.vmg_target > 0.0 else math.nan
        speed_ok = math.isnan(frac) or frac >= p.recovery_fraction
        timeout = p.recovery_timeout is not None and t - self._t_recovering >= p.recovery_timeout
        if (speed_ok and since >= p.min_tack_interval) or timeout:
            self.recovering = False
            self._t_recovering = None
            why = ("timeout" if timeout and not speed_ok else
                   "target VMG unknown" if math.isnan(frac) else
                   f"VMG {g.vmg:.2f} m/s = {100 * frac:.0f} % >= {100 * p.recovery_fraction:.0f} % of target")
            when = "since the start" if math.isinf(since) else f"{since:.1f} s after the tack"
            events.append(event(t, self.who, "recovered", f"recovered: {why}, {when}", vmg=g.vmg,
                                vmg_target=g.vmg_target, vmg_fraction=frac, since_tack=since,
                                timeout=float(timeout and not speed_ok), rule=RULE_RECOVERY))

    def _gate(self, t: float, g: _Geo, *, speed: bool) -> tuple[str, str, dict] | None:
        """Why rule 4 forbids a tack now (reason code, text, numbers), or None. ``speed=False``:
        only the interval (rule 1)."""
        p = self.params
        since = t - self.t_tack_end
        if t < self._retry_t:
            return "retry", f"the helm rejected the last request: retry in {self._retry_t - t:.1f} s", {}
        if since < p.min_tack_interval:
            return ("interval", f"only {since:.1f} s since the last tack < {p.min_tack_interval:.0f} s",
                    {"since_tack": since, "min_tack_interval": p.min_tack_interval})
        if speed and self.recovering:
            frac = g.vmg / g.vmg_target if g.vmg_target > 0.0 else math.nan
            return ("recovering", f"recovering: VMG {100 * frac:.0f} % < {100 * p.recovery_fraction:.0f} %",
                    {"vmg": g.vmg, "vmg_target": g.vmg_target, "vmg_fraction": frac,
                     "recovery_fraction": p.recovery_fraction, "since_tack": since})
        return None

    # ---- the step --------------------------------------------------------------------------------
    def _step(self, ctx: NavContext, helm, events: list[Event]) -> None:
        p, obs = self.params, ctx.obs
        t = float(obs.t)
        if not (ctx.beat_angle > 0.0 and ctx.beat_angle < math.pi / 2):
            raise ConfigError("beat_angle", f"must be in (0, pi/2) rad, got {ctx.beat_angle!r}")
        if not (ctx.boat_length > 0.0):
            raise ConfigError("boat_length", f"must be > 0 m, got {ctx.boat_length!r}")
        if self.leg is None:
            self.leg = ctx.leg
        elif ctx.leg != self.leg:
            events += self._new_leg(ctx.leg, t, detected=True)
        dt = 0.0 if self._t_prev is None else t - self._t_prev
        self._t_prev = t
        twd_f = self._update_twd(obs.twd, dt)
        if self._first:
            self._first = False
            if getattr(helm, "mode", "awa") == "heading":
                self.state = "direct"              # adopt a helm that starts in heading mode

        # 0. a tack in progress ----------------------------------------------------------------
        if self.state == "tacking":
            if self._helm_tacking(helm, obs, self._expected):
                self._keep_episodes()
                return
            self.state = "beat"
            self.t_tack_end = t
            self.recovering = True
            self._t_recovering = t
            self._start_reference(t, 1 if obs.twa >= 0.0 else -1)
        # 0b. a gybe in progress (a heading-mode gybe: over once the boat is on the new gybe)
        if self.state == "gybing":
            over = (1 if obs.twa >= 0.0 else -1) == self._gybe_side
            if not over and t - self._t_gybe < p.min_gybe_interval:
                self._keep_episodes()
                return
            self.state = "run"
            events.append(event(t, self.who, "gybe_end",
                                f"gybe over: on {_TACK_NAME[self._gybe_side]} {t - self._t_gybe:.1f} s after the request"
                                + ("" if over else " (timeout: not on it yet)"), gybe=float(self._gybe_side),
                                duration=t - self._t_gybe, timeout=float(not over)))

        self._return_latch(ctx, t, events)
        g = self._geometry(ctx)
        if g.s != self.side:                         # first step, new leg, or a tack we did not call
            self._start_reference(t, g.s)
        self._reference(t, twd_f, events)
        self._recovery(t, g, events)

        # 1. direct-mode upkeep (or the run strategy, downwind) ----------------------------------
        if self.state != "direct":
            self._rounding_end = False
        if self.state == "run":
            self._run_step(ctx, helm, g, events)
            return
        if self.state == "direct":
            if self._deep(ctx, g, p.direct_exit_tolerance) and obs.t >= self._retry_t:
                self._to_run(ctx, helm, g, events)
                return
            self._direct_upkeep(ctx, helm, g, events)
            return

        # 2. rule 6: direct -----------------------------------------------------------------------
        if self._direct_entry(ctx, helm, g, events):
            return

        # rule 5 status, layline status
        favoured = self._favoured(ctx.leg) if g.upwind_leg else None
        approach = g.upwind_leg and not self.returning and g.dist <= p.mark_approach_distance
        if approach:
            d_f = (float(distance_to_layline(ctx.x, ctx.y, (g.tx, g.ty), obs.twd, ctx.beat_angle, favoured))
                   if favoured is not None else math.nan)
            look = (f"looking for the {_TACK_NAME[favoured]} layline ({d_f:+.0f} m)" if favoured is not None
                    else "no favoured layline")
            self._once(events, "approach", t, "approach",
                       f"approach: {g.dist:.0f} m ({g.dist / ctx.boat_length:.1f} lengths) from "
                       f"{ctx.leg.target.name}, {look}", dist_to_mark=g.dist,
                       favoured=0 if favoured is None else favoured, dist_to_favoured_layline=d_f,
                       rule=RULE_APPROACH)
        fetching = g.d_own >= 0.0 and abs(g.twa_needed) < math.pi / 2
        if fetching and g.upwind_leg and not self.returning:
            self._once(events, ("layline", g.s), t, "layline",
                       f"layline: fetching {ctx.leg.target.name} on {_TACK_NAME[g.s]} "
                       f"({g.d_own:.0f} m beyond, {g.dist:.0f} m to go)", distance_to_layline=g.d_own,
                       dist_to_mark=g.dist, tack=g.s, rule=RULE_LAYLINE)

        # 3. rule 1: bounds -----------------------------------------------------------------------
        outside = g.upwind_leg and g.bound is not None and abs(g.offset) > g.bound
        heading_out = outside and (1 if g.offset > 0 else -1) * math.sin(obs.heading - ctx.leg.bearing) > 0.0
        if outside and heading_out:
            why = f"outside bound {abs(g.offset):.1f} m > {g.bound:g} m, heading further out"
            gate = self._gate(t, g, speed=False)
            if gate is None:
                if self._tack(ctx, helm, g, RULE_BOUND, why, events, lateral_offset=g.offset, bound=g.bound):
                    return
            else:
                self._once(events, ("suppressed", RULE_BOUND, gate[0]), t, "suppressed", f"{why} but {gate[1]}",
                           rule=RULE_BOUND, lateral_offset=g.offset, bound=g.bound, **gate[2])
        elif outside:
            self._once(events, "bound", t, "bound",
                       f"bound: outside {abs(g.offset):.1f} m > {g.bound:g} m, heading back in",
                       lateral_offset=g.offset, bound=g.bound, rule=RULE_BOUND)

        # 4. rule 3: layline ----------------------------------------------------------------------
        if g.upwind_leg or abs(g.twa_needed) < ctx.beat_angle:
            if g.d_other >= p.layline_margin and abs(g.twa_needed) < math.pi / 2:
                other = _TACK_NAME[-g.s]
                why = (f"{other} layline of {ctx.leg.target.name} reached, {g.d_other:.1f} m beyond "
                       f">= margin {p.layline_margin:.1f} m")
                vals = dict(distance_to_layline=g.d_other, layline_margin=p.layline_margin, layline=-g.s)
                gate = self._gate(t, g, speed=True)
                over = (p.overstand_margin is not None and gate is not None and gate[0] == "recovering"
                        and g.d_other >= p.layline_margin + p.overstand_margin and abs(obs.twa) < RULE7_MAX_TWA)
                if gate is None:
                    if self._tack(ctx, helm, g, RULE_LAYLINE, why, events, **vals):
                        return
                elif over:
                    # rule 7a: overstanding further costs more than tacking before the VMG is back
                    why = (f"overstood the {other} layline of {ctx.leg.target.name} by {g.d_other:.1f} m >= "
                           f"{p.layline_margin + p.overstand_margin:.1f} m, although {gate[1]}")
                    if self._tack(ctx, helm, g, RULE_OVERSTOOD, why, events, **vals,
                                  overstand_margin=p.overstand_margin, vmg_fraction=gate[2]["vmg_fraction"]):
                        return
                else:
                    self._once(events, ("suppressed", RULE_LAYLINE, gate[0]), t, "suppressed",
                               f"{why} but {gate[1]}", rule=RULE_LAYLINE, **vals, **gate[2])
                return                                   # at the layline: no header tack either

        # rule 7b: the target abaft the beam across the wind (overstood or passed): tack towards it
        # (not within direct_commit_distance, where the bearing swings fast; not before the boat has come
        # up from a run, see RULE7_MAX_TWA)
        if (p.return_distance is not None and g.upwind_leg and abs(g.twa_needed) >= math.pi / 2
                and math.copysign(1.0, g.twa_needed) != g.s and g.dist > p.direct_commit_distance
                and abs(obs.twa) < RULE7_MAX_TWA):
            what = f"the return point of {ctx.leg.target.name}" if self.returning else ctx.leg.target.name
            why = (f"{what} lies abaft the beam across the wind (TWA {_deg(g.twa_needed):.0f} deg needed, "
                   f"{g.dist:.0f} m away): tack to head for it")
            vals = dict(twa_needed=g.twa_needed, returning=float(self.returning))
            gate = self._gate(t, g, speed=False)
            if gate is None:
                self._tack(ctx, helm, g, RULE_OVERSTOOD, why, events, **vals)
            else:
                self._once(events, ("suppressed", RULE_OVERSTOOD, gate[0]), t, "suppressed", f"{why} but {gate[1]}",
                           rule=RULE_OVERSTOOD, **vals, **gate[2])
            return

        # 5. rule 2: header -----------------------------------------------------------------------
        h = self.header
        if self.twd_ref is not None and h >= p.header_threshold:
            why = f"header {_deg(h):.1f} deg >= {_deg(p.header_threshold):.1f} deg"
            vals = dict(header=h, header_threshold=p.header_threshold, twd_ref=self.twd_ref, twd_filtered=twd_f)
            hold = None
            if fetching:
                hold = ("fetching", f"still fetching {ctx.leg.target.name} on {_TACK_NAME[g.s]} "
                                    f"({g.d_own:.0f} m beyond the layline)", RULE_LAYLINE)
            elif approach and favoured is not None and g.s == -favoured:
                hold = ("approach", f"approaching {ctx.leg.target.name}: tacking would lead away from the "
                                    f"{_TACK_NAME[favoured]} layline", RULE_APPROACH)
            elif outside and not heading_out:
                hold = ("bound", f"tacking would head further out of bounds ({abs(g.offset):.1f} m > "
                                 f"{g.bound:g} m)", RULE_BOUND)
            if hold is not None:
                self._once(events, ("hold", hold[0]), t, "hold", f"{why} ignored: {hold[1]}", rule=hold[2],
                           **vals)
                return
            gate = self._gate(t, g, speed=True)
            if gate is None:
                self._tack(ctx, helm, g, RULE_HEADER, why, events, **vals)
            else:
                self._once(events, ("suppressed", RULE_HEADER, gate[0]), t, "suppressed", f"{why} but {gate[1]}",
                           rule=RULE_HEADER, **vals, **gate[2])

    # ---- rule 6 ----------------------------------------------------------------------------------
    def _direct_entry(self, ctx: NavContext, helm, g: _Geo, events: list[Event]) -> bool:
        p, obs = self.params, ctx.obs
        if obs.t < self._retry_t:
            return False
        if not g.upwind_leg:
            if self._deep(ctx, g, 0.0):
                return self._to_run(ctx, helm, g, events)
            if abs(g.twa_needed) >= ctx.beat_angle:
                return self._to_direct(ctx, helm, g, "off-wind leg, the target can be fetched", events,
                                       twa_close=ctx.beat_angle)
            return False
        if math.copysign(1.0, g.twa_needed) != g.s:
            return False                                   # the mark is across the wind: tack first
        bear = abs(g.twa_needed) - abs(obs.twa)            # >= 0: bearing away is needed
        if bear < 0.0:
            return False
        if g.dist <= p.direct_distance:
            why = f"within {p.direct_distance:.0f} m and bearing away {_deg(bear):.1f} deg fetches it"
        elif p.fetch_bear_away_angle is not None and bear >= p.fetch_bear_away_angle:
            why = f"fetching by bearing away {_deg(bear):.1f} deg >= {_deg(p.fetch_bear_away_angle):.1f} deg"
        elif p.return_distance is not None and abs(g.twa_needed) >= math.pi / 2:
            # rule 7b: overstood or passed, the target lies abaft the beam on this side: head for it
            why = f"the target lies abaft the beam (TWA {_deg(g.twa_needed):.0f} deg needed)"
            return self._to_direct(ctx, helm, g, why, events, twa_close=abs(obs.twa), rule=RULE_OVERSTOOD)
        else:
            return False
        return self._to_direct(ctx, helm, g, why, events, twa_close=abs(obs.twa))

    def _direct_upkeep(self, ctx: NavContext, helm, g: _Geo, events: list[Event]) -> None:
        p, obs = self.params, ctx.obs
        t = obs.t
        close = self._twa_close if self._twa_close is not None else ctx.beat_angle
        # (returning, the target may lie dead downwind, where the sign of its TWA flips: use |TWA|; likewise
        # just round a finish line's end, until on the tack that leads to the line)
        if self._rounding_end and math.copysign(1.0, g.twa_needed) == g.s:
            self._rounding_end = False
        need = (g.s * g.twa_needed if g.upwind_leg and not self.returning and not self._rounding_end
                else abs(g.twa_needed))
        lost = need < close - p.direct_exit_tolerance and g.dist > p.direct_commit_distance
        if lost:
            if t < self._retry_t:
                return
            mag = self._awa_mag if self._awa_mag is not None else self._helm_awa_magnitude(helm)
            side = obs.awa if obs.awa != 0.0 else (obs.twa if obs.twa != 0.0 else 1.0)
            awa = math.copysign(mag, side)          # the helmsman takes the tack from the observed AWA
            evs = list(helm.set_awa_ref(awa, t))
            events.append(event(t, self.who, "direct_off",
                                f"direct off: {ctx.leg.target.name} needs TWA {_deg(abs(g.twa_needed)):.2f} deg "
                                f"< {_deg(close - p.direct_exit_tolerance):.2f} deg, back to AWA mode "
                                f"(awa_ref {_deg(awa):.1f} deg)",
                                twa_needed=g.twa_needed, twa_close=close, awa_ref=awa, dist_to_mark=g.dist,
                                rule=RULE_DIRECT))
            events.extend(evs)
            if self._rejected(evs):
                self._retry_t = t + max(p.min_tack_interval, 1.0)
                return
            self.state = "beat"
            self._twa_close = None
            self._heading_sent = None
            return
        h = direct_heading(g.aim_bearing, obs.u, obs.v)
        if self._heading_sent is None or abs(_wrap(h - self._heading_sent)) >= p.direct_heading_tolerance:
            evs = list(helm.set_heading(h, t))
            if not self._rejected(evs):
                self._heading_sent = h
            events.extend(evs)

    # ---- downwind strategy -----------------------------------------------------------------------
    def _deep(self, ctx: NavContext, g: _Geo, margin: float) -> bool:
        """The run strategy applies: an off-wind leg whose target lies more than ``margin`` deeper than
        the run angle, farther than ``direct_distance``, not returning (rule 7b)."""
        p, r = self.params, ctx.run_angle
        if not p.downwind or math.isnan(r):
            return False
        if not (r > math.pi / 2 and r <= math.pi):
            raise ConfigError("run_angle", f"must be in (pi/2, pi] rad or NaN, got {r!r}")
        return (not g.upwind_leg and not self.returning and abs(g.twa_needed) > r + margin
                and g.dist > p.direct_distance)

    def _to_run(self, ctx: NavContext, helm, g: _Geo, events: list[Event]) -> bool:
        """Enter the run state on the gybe that points closer to the target (the side it lies on)."""
        p, obs, r = self.params, ctx.obs, ctx.run_angle
        t = obs.t
        side = 1 if math.copysign(1.0, g.twa_needed) > 0.0 else -1
        h = _wrap(obs.twd - side * r)
        self._awa_mag = self._helm_awa_magnitude(helm)
        evs = list(helm.set_heading(h, t))
        events.append(event(t, self.who, "run",
                            f"run: {ctx.leg.target.name} lies {_deg(abs(g.twa_needed)):.1f} deg off the wind, deeper "
                            f"than the run angle {_deg(r):.1f} deg: {_TACK_NAME[side]} gybe at TWA {_deg(r):.1f} deg, "
                            f"heading {_deg(h) % 360:.1f} deg; {g.dist:.0f} m to go",
                            dist_to_mark=g.dist, twa_needed=g.twa_needed, run_angle=r, heading_ref=h,
                            gybe=float(side), rule=RULE_DOWNWIND))
        events.extend(evs)
        if self._rejected(evs):
            self._retry_t = t + max(p.min_tack_interval, 1.0)
            return False
        self.state = "run"
        self._gybe_side = side
        self._heading_sent = h
        self._twa_close = None
        return True

    def _gybe_gate(self, t: float) -> tuple[str, str, dict] | None:
        """Why the downwind rule 4 forbids a gybe now (reason code, text, numbers), or None."""
        p = self.params
        since = t - self._t_gybe
        if t < self._retry_t:
            return "retry", f"the helm rejected the last request: retry in {self._retry_t - t:.1f} s", {}
        if since < p.min_gybe_interval:
            return ("interval", f"only {since:.1f} s since the last gybe < {p.min_gybe_interval:.0f} s",
                    {"since_gybe": since, "min_gybe_interval": p.min_gybe_interval})
        return None

    def _gybe(self, ctx: NavContext, helm, g: _Geo, rule: int, detail: str, events: list[Event], **values) -> bool:
        """Gybe (in heading mode: the heading of the other gybe at the run angle), or report it suppressed."""
        p, obs, r = self.params, ctx.obs, ctx.run_angle
        t = obs.t
        s = self._gybe_side
        gate = self._gybe_gate(t)
        if gate is not None:
            self._once(events, ("gybe_suppressed", rule, gate[0]), t, "suppressed", f"gybe: {detail} but {gate[1]}",
                       rule=rule, gybe=float(s), **values, **gate[2])
            return False
        h = _wrap(obs.twd + s * r)
        evs = list(helm.set_heading(h, t))
        events.append(event(t, self.who, "gybe",
                            f"gybe: {detail}; to {_TACK_NAME[-s]} at TWA {_deg(r):.1f} deg, heading {_deg(h) % 360:.1f} deg",
                            rule=rule, gybe=float(s), twd=obs.twd, dist_to_mark=g.dist, run_angle=r, heading_ref=h,
                            **values))
        events.extend(evs)
        if self._rejected(evs):
            self._retry_t = t + max(p.min_tack_interval, 1.0)
            return False
        self.state = "gybing"
        self.gybes += 1
        self._gybe_side = -s
        self._t_gybe = t
        self._heading_sent = h
        self.twd_ref = None
        self._collect = None
        self.header = math.nan
        return True

    def _run_step(self, ctx: NavContext, helm, g: _Geo, events: list[Event]) -> None:
        """The run state: downwind rules 6 (back to direct), 3 (layline), 1 (bounds), 2 (header), else hold
        the run angle on the current gybe."""
        p, obs, r = self.params, ctx.obs, ctx.run_angle
        t = obs.t
        s = self._gybe_side
        name = ctx.leg.target.name
        # downwind rule 6: near the target, or fetching it on this gybe, or no longer a run: direct
        fetch = math.copysign(1.0, g.twa_needed) == s and abs(g.twa_needed) <= r
        if not self._deep(ctx, g, -math.pi) or fetch:
            if g.dist <= p.direct_distance:
                why = f"within {p.direct_distance:.0f} m of the target on the run"
            elif fetch:
                why = (f"fetching on {_TACK_NAME[s]} at TWA {_deg(abs(g.twa_needed)):.1f} deg <= run angle "
                       f"{_deg(r):.1f} deg")
            else:
                why = "the leg is no longer a run"
            if t >= self._retry_t:
                self._to_direct(ctx, helm, g, why, events, twa_close=ctx.beat_angle)
            return
        # downwind rule 3: the other gybe's layline (the line through the target at the run angle)
        q = -s * g.twa_needed                 # > 0: the target lies on the other gybe's side
        if q > 0.0:
            d = g.dist * math.sin(r - q)      # signed distance beyond that layline [m]
            if d >= p.downwind_layline_margin:
                why = (f"downwind {_TACK_NAME[-s]} layline of {name} reached, {d:.1f} m beyond >= margin "
                       f"{p.downwind_layline_margin:.1f} m")
                self._gybe(ctx, helm, g, RULE_LAYLINE, why, events, distance_to_layline=d,
                           layline_margin=p.downwind_layline_margin, layline=float(-s))
                return
        # downwind rule 1: bounds
        outside = g.bound is not None and abs(g.offset) > g.bound
        heading_out = outside and (1 if g.offset > 0 else -1) * math.sin(obs.heading - ctx.leg.bearing) > 0.0
        if outside and heading_out:
            why = f"outside bound {abs(g.offset):.1f} m > {g.bound:g} m, heading further out"
            if self._gybe(ctx, helm, g, RULE_BOUND, why, events, lateral_offset=g.offset, bound=g.bound):
                return
        elif outside:
            self._once(events, "bound", t, "bound",
                       f"bound: outside {abs(g.offset):.1f} m > {g.bound:g} m, heading back in",
                       lateral_offset=g.offset, bound=g.bound, rule=RULE_BOUND)
        # downwind rule 2: header (the shift that makes the boat head up, away from the target)
        h = -self.header
        if self.twd_ref is not None and h >= p.gybe_header_threshold:
            why = f"header {_deg(h):.1f} deg >= {_deg(p.gybe_header_threshold):.1f} deg"
            vals = dict(header=h, header_threshold=p.gybe_header_threshold, twd_ref=self.twd_ref,
                        twd_filtered=self.twd_filtered)
            if outside and not heading_out:
                self._once(events, ("gybe_hold", RULE_BOUND), t, "hold",
                           f"gybe: {why} ignored: gybing would head further out of bounds "
                           f"({abs(g.offset):.1f} m > {g.bound:g} m)", rule=RULE_BOUND, **vals)
            elif self._gybe(ctx, helm, g, RULE_HEADER, why, events, **vals):
                return
        # hold the run angle on this gybe (heading mode at the TWA setpoint)
        hd = _wrap(obs.twd - s * r)
        if self._heading_sent is None or abs(_wrap(hd - self._heading_sent)) >= p.direct_heading_tolerance:
            evs = list(helm.set_heading(hd, t))
            if not self._rejected(evs):
                self._heading_sent = hd
            events.extend(evs)
