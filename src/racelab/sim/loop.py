"""The fixed-step simulation loop: physics at ``dt``, crews at a whole multiple of it.

Many yachts are stepped together: the physics state is one (N, 8) array advanced by one vectorised
RK4 call per yacht *type* (yachts that share a :class:`~racelab.physics.dynamics.DynamicModel` are
stepped in one call). Crews act every ``control_dt``; between crew actions the actuators (rudder,
trim, sail plan) are held. Every crew decision is an event; a capsize, a NaN or a runaway state
ends that yacht's race with an event instead of producing garbage.

The loop knows nothing of Rerun or files: it returns a :class:`RaceLog` of arrays and events that
the recording layer (and tests) consume.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass, field
from typing import Callable, NamedTuple, Protocol, Sequence

import numpy as np

from racelab.errors import ConfigError
from racelab.physics.dynamics import (HEALTH_MESSAGES, N_STATE, Controls, DynamicModel, S, Wind, health,
                                      loads, rk4_step)

#: Columns of the per-step control log.
CONTROL_FIELDS = ("delta", "reef", "flat", "twist", "plan")


class CrewLike(Protocol):
    """What the loop needs of a crew (automatic or human): one decision step."""

    def step(self, obs, dt: float):  # -> (delta, reef, flat, twist, plan, events)
        ...


@dataclass
class RaceLog:
    """Everything a run produced, as arrays: time (n_steps+1,), states (n_steps+1, N, 8), controls,
    apparent wind, and the event list (t, boat index, who, kind, detail, values)."""

    t: np.ndarray
    states: np.ndarray
    controls: dict
    aws: np.ndarray
    awa: np.ndarray
    tws: np.ndarray
    twd: np.ndarray
    events: list = field(default_factory=list)
    finished: np.ndarray | None = None       #: time each boat finished [s], NaN if not
    status: list | None = None               #: per boat: 'finished', 'racing', or the failure message
    aborted: str | None = None               #: why the run stopped early (Ctrl-C, a crash), else None


def control_steps(dt: float, control_dt: float) -> int:
    """Number of physics steps per crew step; refuse a control period that is not a whole multiple."""
    if not (dt > 0 and math.isfinite(dt)):
        raise ConfigError("dt_s", f"must be a positive number of seconds, got {dt!r}")
    if dt > 1.0:
        raise ConfigError("dt_s", f"{dt:g} s is outside the allowed range (0, 1] s")
    n = control_dt / dt
    if not math.isfinite(n) or n < 1 or abs(n - round(n)) > 1e-9 * max(1.0, n):
        raise ConfigError("control_dt_s", f"{control_dt:g} s must be a whole multiple (>= 1) of the physics "
                                          f"step dt_s = {dt:g} s")
    return int(round(n))


class StepWind(NamedTuple):
    """The wind of one step at every boat, as an ``on_step`` hook that asks for it gets it (``wind=``).

    Each field is a read-only ndarray (N,) over the race's boats, in the order of ``x``: the values
    the engine logs for the step (``RaceLog.aws/awa/tws/twd`` row ``step``), i.e. the wind the
    physics and the crews use (with the fleet engine's wind shadows, the *effective* true wind).
    The arrays are views of the engine's working buffers, which the next step may overwrite: a hook
    that keeps them past its return must copy them (``np.array(wind.tws)``).
    """

    aws: np.ndarray   #: apparent wind speed [m/s]
    awa: np.ndarray   #: apparent wind angle [rad], + = wind from starboard
    tws: np.ndarray   #: true wind speed at the boat [m/s]
    twd: np.ndarray   #: true wind direction at the boat (from, clockwise from north) [rad]


def _read_only(a) -> np.ndarray:
    v = np.asarray(a).view()
    v.flags.writeable = False
    return v


def hook_takes_wind(on_step) -> bool:
    """True when the callable ``on_step`` accepts a ``wind`` keyword (a parameter named ``wind`` that
    can be passed by keyword, or ``**kwargs``); False for the plain 5-argument hooks, and for callables
    whose signature cannot be read."""
    try:
        params = inspect.signature(on_step).parameters.values()
    except (TypeError, ValueError):
        return False
    return any(p.kind is p.VAR_KEYWORD or (p.name == "wind" and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY))
               for p in params)


def step_hook(on_step):
    """The engines' form of an ``on_step`` hook: ``hook(t, step, x, controls, new_events, aws, awa, tws, twd)``.

    The signature of ``on_step`` is read once, here (:func:`hook_takes_wind`): a hook that takes
    ``wind`` is called ``on_step(t, step, x, controls, new_events, wind=StepWind(...))`` (read-only
    views, see :class:`StepWind`); any other hook ``on_step(t, step, x, controls, new_events)``, as
    before. ``None`` stays ``None``; a hook already in this form is returned as is.
    """
    if on_step is None or getattr(on_step, "_racelab_step_hook", False):
        return on_step
    if hook_takes_wind(on_step):
        def hook(t, step, x, controls, new_events, aws, awa, tws, twd):
            return on_step(t, step, x, controls, new_events,
                           wind=StepWind(_read_only(aws), _read_only(awa), _read_only(tws), _read_only(twd)))
    else:
        def hook(t, step, x, controls, new_events, aws, awa, tws, twd):
            return on_step(t, step, x, controls, new_events)
    hook._racelab_step_hook = True
    return hook


def _observation(t: float, xi: np.ndarray, tws: float, twd: float, aws: float, awa: float, rudder: float):
    """The crew's view of one boat."""
    from racelab.crew.base import Observation  # the crew layer defines it; imported lazily

    return Observation(t=t, heading=float(xi[S.PSI]), heel=float(xi[S.PHI]), u=float(xi[S.U]), v=float(xi[S.V]),
                       yaw_rate=float(xi[S.R]), roll_rate=float(xi[S.P]), sog=math.hypot(xi[S.U], xi[S.V]),
                       tws=float(tws), twd=float(twd), twa=math.remainder(twd - xi[S.PSI], 2.0 * math.pi),
                       aws=float(aws), awa=float(awa), rudder=float(rudder))


def _fleet(a, n: int) -> np.ndarray:
    """A wind value (scalar or per boat) as a fresh float array of the n boats."""
    a = np.asarray(a, float)
    return a.copy() if a.shape == (n,) else np.broadcast_to(a, (n,)).copy()


def simulate(models: Sequence[DynamicModel], x0: np.ndarray, crews: Sequence[CrewLike],
             wind: Callable[[float, np.ndarray, np.ndarray], tuple], *, t_max: float, dt: float = 0.2,
             control_dt: float = 0.2, controls0: dict | None = None,
             finished: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | None = None,
             fast: bool | None = None, abort_returns: bool = True,
             on_step: Callable[..., object] | None = None) -> RaceLog:
    """Run a race.

    Parameters
    ----------
    models : sequence of DynamicModel, one per yacht
    x0 : ndarray (N, 8)
        Initial states.
    crews : sequence, one per yacht
        Objects with ``step(obs, dt) -> (delta, reef, flat, twist, plan, events)``.
    wind : callable
        ``wind(t, x, y) -> (tws, twd)`` for arrays of positions [m] (e.g. a racelab.wind model's sample).
    t_max : float
        Time limit [s].
    dt, control_dt : float
        Physics step and crew period [s]; control_dt must be a whole multiple of dt.
    controls0 : dict, optional
        Initial actuator positions (arrays of N) for delta, reef, flat, twist, plan.
    finished : callable, optional
        ``finished(t, x_prev, x_new) -> bool array (N,)``: True for boats that finish in this step.
    abort_returns : bool
        On Ctrl-C or an exception mid-race, return the log of what ran (``aborted`` says why; the
        last recorded step is complete) instead of raising, so the caller can record it.
    on_step : callable, optional
        ``on_step(t, step, x, controls, new_events)`` after each recorded step (states ``x`` (N, 8),
        the actuator arrays, the events added in this step): the hook for wall-clock pacing and live
        streaming. A truthy return value ends the race there (``aborted`` = 'stopped by the caller').
        A hook that declares a ``wind`` parameter (or ``**kwargs``) is also given
        ``wind=StepWind(aws, awa, tws, twd)``, the step's wind at every boat (read-only arrays (N,),
        SI units and radians, equal to the log's row; see :class:`StepWind` and :func:`step_hook`);
        the signature is read once, before the loop, so 5-argument hooks work unchanged. ``x``,
        ``controls`` and the wind arrays are the loop's working arrays: copy what you keep.
    fast : bool, optional
        Step with the numba kernels of :mod:`racelab.physics.fast` (default: when numba compiled
        them); ``False`` uses the NumPy reference path. Both give the same race to round-off.

    Returns
    -------
    RaceLog
    """
    x = np.array(x0, dtype=float)
    if x.ndim != 2 or x.shape[1] != N_STATE:
        raise ConfigError("x0", f"initial states must have shape (N, {N_STATE}), got {x.shape}")
    n = x.shape[0]
    if len(models) != n or len(crews) != n:
        raise ConfigError("yachts", f"need one model and one crew per yacht: {n} states, {len(models)} models, "
                                    f"{len(crews)} crews")
    if not (t_max > 0 and math.isfinite(t_max)):
        raise ConfigError("t_max_s", f"must be a positive number of seconds, got {t_max!r}")
    k_ctl = control_steps(dt, control_dt)
    n_steps = int(math.ceil(t_max / dt - 1e-9))
    on_step = step_hook(on_step)
    # group yachts by model so that each group steps in one vectorised call
    groups: dict[int, list[int]] = {}
    uniq: dict[int, DynamicModel] = {}
    for i, m in enumerate(models):
        groups.setdefault(id(m), []).append(i)
        uniq[id(m)] = m
    gidx = {k: np.array(v) for k, v in groups.items()}
    # the boats of a group as an index: a plain slice when one group holds the whole fleet (no gathers)
    gsel = {k: slice(None) if len(v) == n else gidx[k] for k, v in groups.items()}
    from racelab.physics import fast as _fast
    use_fast = _fast.COMPILED if fast is None else bool(fast)
    packed = {k: _fast.pack(m) for k, m in uniq.items()} if use_fast else {}

    c = {"delta": np.zeros(n), "reef": np.ones(n), "flat": np.ones(n), "twist": np.zeros(n),
         "plan": np.zeros(n, dtype=np.intp)}
    if controls0:
        for k, v in controls0.items():
            c[k] = np.array(np.broadcast_to(v, (n,)), dtype=c[k].dtype)
    states = np.full((n_steps + 1, n, N_STATE), np.nan)
    ctl_log = {k: np.full((n_steps + 1, n), np.nan) for k in CONTROL_FIELDS}
    aws_log, awa_log = np.full((n_steps + 1, n), np.nan), np.full((n_steps + 1, n), np.nan)
    tws_log, twd_log = np.full((n_steps + 1, n), np.nan), np.full((n_steps + 1, n), np.nan)
    tlog = np.arange(n_steps + 1) * dt
    events: list = []
    active = np.ones(n, dtype=bool)
    fin_t = np.full(n, np.nan)
    status = ["racing"] * n

    def apparent(x_, tws_, twd_):
        aws = np.full(n, np.nan)
        awa = np.full(n, np.nan)
        for key, idx in gsel.items():
            if use_fast:
                xi = x_[idx]
                twa = np.mod(twd_[idx] - xi[:, S.PSI] + np.pi, 2.0 * np.pi) - np.pi
                ld = _fast.loads_fast(packed[key], u=xi[:, S.U], v=xi[:, S.V], phi=xi[:, S.PHI], p=xi[:, S.P],
                                      r=xi[:, S.R], tws=tws_[idx], twa=twa, delta=c["delta"][idx],
                                      reef=c["reef"][idx], flat=c["flat"][idx], twist=c["twist"][idx],
                                      plan=c["plan"][idx])
            else:
                ld = loads(x_[idx], Controls(delta=c["delta"][idx], reef=c["reef"][idx], flat=c["flat"][idx],
                                             twist=c["twist"][idx], plan=c["plan"][idx]),
                           Wind(tws_[idx], twd_[idx]), uniq[key])
            aws[idx], awa[idx] = ld.aws, ld.awa
        return aws, awa

    step = 0
    t = 0.0
    last = 0
    aborted = None
    try:
        while True:
            n_ev = len(events)
            tws, twd = wind(t, x[:, S.X], x[:, S.Y])
            tws, twd = _fleet(tws, n), _fleet(twd, n)
            aws, awa = apparent(x, tws, twd)
            if step % k_ctl == 0:
                for i in np.nonzero(active)[0]:
                    obs = _observation(t, x[i], tws[i], twd[i], aws[i], awa[i], c["delta"][i])
                    if getattr(crews[i], "needs_state", False):
                        delta, reef, flat, twist, plan, evs = crews[i].step(obs, control_dt, state=x[i])
                    else:
                        delta, reef, flat, twist, plan, evs = crews[i].step(obs, control_dt)
                    c["delta"][i], c["reef"][i], c["flat"][i] = delta, reef, flat
                    c["twist"][i], c["plan"][i] = twist, plan
                    for e in evs:
                        events.append((float(e.t), i, e.who, e.kind, e.detail, dict(e.values)))
            states[step] = x
            for k in CONTROL_FIELDS:
                ctl_log[k][step] = c[k]
            aws_log[step], awa_log[step], tws_log[step], twd_log[step] = aws, awa, tws, twd
            last = step
            if on_step is not None and on_step(t, step, x, c, events[n_ev:], aws, awa, tws, twd):
                aborted = "stopped by the caller"
                events.append((t, -1, "race", "aborted", aborted, {}))
                break
            if step == n_steps or not active.any():
                break
            xn = x.copy()
            all_active = active.all()
            for key, idx in gidx.items():
                ia = gsel[key] if all_active else idx[active[idx]]
                if not all_active and ia.size == 0:
                    continue
                if use_fast:
                    xn[ia] = _fast.rk4_step_fast(packed[key], x[ia], c["delta"][ia], c["reef"][ia], c["flat"][ia],
                                                 c["twist"][ia], c["plan"][ia], tws[ia], twd[ia], dt)
                else:
                    xn[ia] = rk4_step(t, x[ia], Controls(delta=c["delta"][ia], reef=c["reef"][ia], flat=c["flat"][ia],
                                                         twist=c["twist"][ia], plan=c["plan"][ia]),
                                      Wind(tws[ia], twd[ia]), uniq[key], dt)
            code = health(xn, models[0]) if len(uniq) == 1 else np.array(
                [health(xn[i], models[i]) for i in range(n)])
            for i in np.nonzero(active & (code != 0))[0]:
                active[i] = False
                status[i] = HEALTH_MESSAGES[int(code[i])]
                events.append((t + dt, int(i), "physics", "race_end", status[i], {"code": int(code[i])}))
                xn[i] = x[i]  # keep the last valid state
            if finished is not None:
                done = np.asarray(finished(t + dt, x, xn), dtype=bool) & active
                for i in np.nonzero(done)[0]:
                    active[i] = False
                    fin_t[i] = t + dt
                    status[i] = "finished"
                    events.append((t + dt, int(i), "race", "finish", f"finished at {t + dt:.1f} s", {"t": t + dt}))
            x = xn
            step += 1
            t = step * dt
    except KeyboardInterrupt:
        aborted = "interrupted (Ctrl-C)"
        events.append((t, -1, "race", "aborted", aborted, {}))
    except Exception as exc:  # a crash mid-race: keep what ran, let the caller record it and re-raise
        aborted = f"crashed: {type(exc).__name__}: {exc}"
        events.append((t, -1, "race", "aborted", aborted, {}))
        if not abort_returns:
            raise
    sl = slice(0, last + 1)
    if aborted:
        status = [st if st != "racing" else aborted for st in status]
    return RaceLog(t=tlog[sl], states=states[sl], controls={k: v[sl] for k, v in ctl_log.items()},
                   aws=aws_log[sl], awa=awa_log[sl], tws=tws_log[sl], twd=twd_log[sl], events=events,
                   finished=fin_t, status=status, aborted=aborted)
