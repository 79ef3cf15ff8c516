r"""Wind fields compiled: :meth:`racelab.wind.models.WindField.sample` as a numba scalar function.

The fleet engine's compiled race loop (:mod:`racelab.sim.fleet_loop`) needs the true wind at every
boat at every step without returning to Python. :func:`compile_winds` flattens one or more realised
:class:`~racelab.wind.models.WindField` objects into a :class:`WindProgram` (plain arrays), and
:func:`wind_at` evaluates group ``g`` of it at ``(t, x, y)`` with *the same floating-point operations
in the same order* as ``WindField.sample``:

.. math::
    \tau = t + c_x (x - x_0) + c_y (y - y_0) \;(\text{travel}),\quad \tau = t \;(\text{uniform})

    \Delta q = \sum_k \Delta q_k(\tau)\ \text{(TWS parts, TWD parts, then recorded series, in component order)}

    TWS = \max(0, TWS_0 + \Delta TWS),\qquad TWD = (TWD_0 + \Delta TWD) \bmod 2\pi \in [0, 2\pi)

with :class:`~racelab.wind.models.Oscillation` ``A sin(omega tau + phi)`` (omega = 2 pi / T computed
as the model computes it), :class:`~racelab.wind.models.Trend` ``r tau``, and the tabulated
:class:`~racelab.wind.models.RealisedNoise` / :class:`~racelab.wind.models.RecordedSeries` through
:func:`racelab.crew.fleet_kernels.np_interp`'s twin :func:`_interp` (numpy.interp's formula and end
handling). ``sin`` is the C library's in both NumPy and numba, so the two agree bit for bit
(``tests/wind/test_compiled.py`` checks it on every component type, with and without travel).

A field that is not a :class:`~racelab.wind.models.WindField` (any object with ``sample``) cannot be
compiled: :func:`compile_winds` returns None and the engine keeps its per-step Python loop.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from racelab._jit import njit
from racelab.wind.models import Oscillation, RealisedNoise, RecordedSeries, Trend, WindField

__all__ = ["WindProgram", "compile_winds", "wind_at", "sample_compiled"]

TWO_PI = 2.0 * math.pi

# component kinds
K_OSC, K_TREND, K_TABLE, K_SERIES = 0, 1, 2, 3


class WindProgram(NamedTuple):
    """Wind fields as arrays. Group ``g``: mean ``base[g] = (tws, twd)``, travel ``travel[g] = (on, cx,
    cy, x0, y0)``, components ``comp[comp_off[g]:comp_off[g + 1]]`` = (kind, quantity (0 tws, 1 twd),
    a, b, c, table offset, table length): an oscillation (A, omega, phi), a trend (r), a table
    (x = grid, y = values) or a series (x = time, y = dtws, y2 = dtwd)."""

    base: np.ndarray       # (G, 2)
    travel: np.ndarray     # (G, 5)
    comp_off: np.ndarray   # (G + 1,) int64
    comp: np.ndarray       # (C, 7)
    tab_x: np.ndarray      # concatenated table abscissae
    tab_y: np.ndarray      # concatenated values (series: dtws)
    tab_y2: np.ndarray     # series: dtwd (zeros elsewhere)


def compile_winds(winds) -> WindProgram | None:
    """One program for the fields ``winds`` (group g = ``winds[g]``), or None when one of them is
    not a realised :class:`WindField`."""
    base, travel, comp, offs = [], [], [], [0]
    tx, ty, ty2 = [], [], []
    n_tab = 0
    for w in winds:
        if type(w) is not WindField or not w.is_realised:
            return None
        base.append((float(w.tws), float(w.twd)))
        if w._travel_coef is None:
            travel.append((0.0, 0.0, 0.0, 0.0, 0.0))
        else:
            cx, cy, x0, y0 = w._travel_coef
            travel.append((1.0, cx, cy, x0, y0))
        for c in w._tws_parts + w._twd_parts + w._both_parts:
            q = 1.0 if getattr(c, "quantity", "tws") == "twd" else 0.0
            if type(c) is Oscillation:
                comp.append((K_OSC, q, c.amplitude, c.angular_frequency, c.phase, 0, 0))
            elif type(c) is Trend:
                comp.append((K_TREND, q, c.rate, 0.0, 0.0, 0, 0))
            elif type(c) is RealisedNoise:
                comp.append((K_TABLE, q, 0.0, 0.0, 0.0, n_tab, c.values.size))
                tx.append(np.asarray(c._grid, float))
                ty.append(np.asarray(c.values, float))
                ty2.append(np.zeros(c.values.size))
                n_tab += c.values.size
            elif type(c) is RecordedSeries:
                comp.append((K_SERIES, 0.0, 0.0, 0.0, 0.0, n_tab, c.time.size))
                tx.append(np.asarray(c.time, float))
                ty.append(np.asarray(c._dtws, float))
                ty2.append(np.asarray(c._dtwd, float))
                n_tab += c.time.size
            else:                                   # pragma: no cover - WindField admits no other kind
                return None
        offs.append(len(comp))
    cat = (lambda parts: np.ascontiguousarray(np.concatenate(parts)) if parts else np.zeros(1))
    return WindProgram(base=np.array(base, float).reshape(-1, 2), travel=np.array(travel, float).reshape(-1, 5),
                       comp_off=np.array(offs, np.int64), comp=np.array(comp, float).reshape(-1, 7),
                       tab_x=cat(tx), tab_y=cat(ty), tab_y2=cat(ty2))


@njit(error_model="numpy")
def _interp(x, xp, fp, off, n):
    """numpy.interp of a scalar on xp[off:off + n] (its formula and end handling; NaN stays NaN)."""
    if x != x:
        return x
    last = off + n - 1
    if x >= xp[last]:
        return fp[last]
    if x < xp[off]:
        return fp[off]
    lo, hi = off, last
    while hi - lo > 1:                   # xp[lo] <= x < xp[hi]
        mid = (lo + hi) // 2
        if xp[mid] <= x:
            lo = mid
        else:
            hi = mid
    j = lo
    if xp[j] == x:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    r = slope * (x - xp[j]) + fp[j]
    if r != r:
        r = slope * (x - xp[j + 1]) + fp[j + 1]
        if r != r and fp[j] == fp[j + 1]:
            r = fp[j]
    return r


@njit(error_model="numpy")
def wind_at(base, travel, comp_off, comp, tab_x, tab_y, tab_y2, g, t, x, y):
    """(tws [m/s], twd [rad]) of group g at time t [s] and point (x, y) [m]: WindField.sample's numbers."""
    if travel[g, 0] != 0.0:
        tau = t + travel[g, 1] * (x - travel[g, 3]) + travel[g, 2] * (y - travel[g, 4])
    else:
        tau = t
    dtws = 0.0
    dtwd = 0.0
    for k in range(comp_off[g], comp_off[g + 1]):
        kind = int(comp[k, 0])
        if kind == K_SERIES:
            off, n = int(comp[k, 5]), int(comp[k, 6])
            dtws = dtws + _interp(tau, tab_x, tab_y, off, n)
            dtwd = dtwd + _interp(tau, tab_x, tab_y2, off, n)
            continue
        if kind == K_OSC:
            v = comp[k, 2] * math.sin(comp[k, 3] * tau + comp[k, 4])
        elif kind == K_TREND:
            v = comp[k, 2] * tau
        else:
            v = _interp(tau, tab_x, tab_y, int(comp[k, 5]), int(comp[k, 6]))
        if comp[k, 1] == 0.0:
            dtws = dtws + v
        else:
            dtwd = dtwd + v
    s = base[g, 0] + dtws
    if not (s > 0.0 or s != s):
        s = 0.0
    d = (base[g, 1] + dtwd) % TWO_PI
    if d >= TWO_PI:
        d = 0.0
    return s, d


def sample_compiled(prog: WindProgram, g: int, t, x, y) -> tuple[np.ndarray, np.ndarray]:
    """:func:`wind_at` over arrays (t, x, y broadcast): for tests and for checking a program."""
    t, x, y = np.broadcast_arrays(np.asarray(t, float), np.asarray(x, float), np.asarray(y, float))
    tws = np.empty(t.shape)
    twd = np.empty(t.shape)
    for k in np.ndindex(t.shape):
        tws[k], twd[k] = wind_at(*prog, int(g), float(t[k]), float(x[k]), float(y[k]))
    return tws, twd
