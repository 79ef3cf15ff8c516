r"""Wind shadow (blanketing) of yachts: the disturbed wind downwind of each yacht's sails.

A yacht's rig leaves a wake along its apparent wind: downstream the wind is slower and, above all,
turned (Richards et al. [1]; Aubin & Le Pelley [2] measured the wake of upwind sails and found the
main effect on a following yacht to be a change of wind direction, plus a loss of speed). Sailors
quote the length of the "bad air" as about 4 mast heights in a strong breeze and 8 or more (8-10 boat
lengths) in light air (MODEL.md section 7). Philpott et al. [3] model covering as weighting factors
that reward a boat for keeping its opponent in such a region; the tactics using it are in
:mod:`racelab.sim.interact`.

Model (:func:`shadow_coefficient`). For a source yacht A at :math:`P_A` with mast height
:math:`h_A`, tack :math:`s_A = \operatorname{sign}(\mathrm{twa}_A)` and apparent wind from the
earth direction :math:`\theta_A = \psi_A + \mathrm{awa}_A`, a point P has the downstream and
cross-stream coordinates

.. math::

    \xi = (P - P_A)\cdot\hat e,\quad \hat e = -(\sin\theta_A, \cos\theta_A), \qquad
    \eta = (P - P_A)\cdot\hat n,\quad \hat n = (\cos\theta_A, -\sin\theta_A),

and the wake strength

.. math::

    f = \Big(1 - \frac{\xi}{L}\Big) \exp\!\Big(-\frac{\eta^2}{w(\xi)^2}\Big)
        \quad (0 < \xi < L,\ |\eta| < 3 w), \qquad f = 0 \text{ otherwise},

    L = h_A\,\ell(\mathrm{TWS}),\qquad w(\xi) = b\,h_A + \sigma\,\xi,

with :math:`\ell` interpolated linearly in TWS from ``length_light`` mast heights at or below
``tws_light`` to ``length_strong`` at or above ``tws_strong``; :math:`b` the wake's half-width at
the source in mast heights and :math:`\sigma` its spreading rate. The wind at P is

.. math::

    \mathrm{TWS}' = \mathrm{TWS}\prod_A (1 - D f_A), \qquad
    \mathrm{TWD}' = \mathrm{TWD} - \sum_A s_A\,H f_A ,

with the peak speed deficit D and the peak direction change H (the strength falls linearly to zero
at the wake's end and as a Gaussian across it). Sign: the sails of a starboard-tack
yacht (wind over its starboard side) lift to leeward, so they turn the air behind them to
windward, i.e. the wind there *backs* (TWD decreases): a header for a boat on the same tack behind
and to windward ("safe leeward" position) and a lift for one on the other tack; mirrored on port.
The model is port/starboard mirror symmetric: mirroring every position, heading and wind direction
leaves the deficits unchanged and flips the sign of every direction change.

Defaults are racelab's estimates from [1]-[2] and the sailors' lengths above (*verify*): D = 15 %,
H = 6 deg, b = 0.5 mast heights, sigma = 0.1 (about 6 deg of spreading each side).

References
----------
.. [1] P. J. Richards et al., wind-tunnel and full-scale studies of yacht sail aerodynamics and wakes,
   Yacht Research Unit, University of Auckland (as cited in MODEL.md section 7; the exact paper and
   its numbers are to be verified -- the defaults here do not depend on a table from it).
.. [2] N. Aubin and D. Le Pelley et al., wind-tunnel studies of the wake of upwind sails (as cited in
   MODEL.md section 7: the deficit is mostly a change of direction plus a loss of speed; verify).
.. [3] A. B. Philpott, S. G. Henderson and D. Teirney, "A simulation model for predicting yacht match
   race outcomes," Operations Research, vol. 52, no. 1, pp. 1-16, 2004.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from racelab._jit import HAVE_NUMBA, njit
from racelab.errors import ConfigError

if HAVE_NUMBA:  # pragma: no cover - depends on the environment
    from numba import prange
else:  # pragma: no cover
    prange = range

__all__ = ["ShadowParams", "shadow_length", "shadow_coefficient", "shadow_field", "fleet_shadow"]

_DEG = math.pi / 180.0


def _check(name, v, lo, hi, *, lo_open=False, unit=""):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ConfigError(name, f"expected a finite number, got {v!r}")
    if v < lo or v > hi or (lo_open and v == lo):
        raise ConfigError(name, f"{v:g}{(' ' + unit) if unit else ''} is outside the allowed range "
                                f"{'(' if lo_open else '['}{lo:g}, {hi:g}]")
    return float(v)


@dataclass(frozen=True, slots=True, kw_only=True)
class ShadowParams:
    """Size and strength of a yacht's wind shadow (SI; lengths in mast heights, see the module docstring)."""

    length_light: float = 8.0     #: wake length in light air [mast heights] (sailors: 8+, 8-10 boat lengths)
    length_strong: float = 4.0    #: wake length in strong air [mast heights] (sailors: ~4)
    tws_light: float = 3.0        #: at or below this TWS the light-air length applies [m/s]
    tws_strong: float = 8.0       #: at or above this TWS the strong-air length applies [m/s]
    width: float = 0.5            #: half-width of the wake at the source [mast heights]
    spread: float = 0.1           #: growth of the half-width per metre downstream [-]
    speed_deficit: float = 0.15   #: peak fractional loss of TWS, D [-]
    header: float = 6.0 * _DEG    #: peak change of wind direction, H [rad]

    def __post_init__(self):
        _check("length_light", self.length_light, 0.0, 30.0, lo_open=True, unit="mast heights")
        _check("length_strong", self.length_strong, 0.0, 30.0, lo_open=True, unit="mast heights")
        _check("tws_light", self.tws_light, 0.0, 30.0, unit="m/s")
        _check("tws_strong", self.tws_strong, 0.0, 40.0, unit="m/s")
        if not self.tws_strong > self.tws_light:
            raise ConfigError("tws_strong", f"{self.tws_strong:g} m/s must be above tws_light {self.tws_light:g} m/s")
        _check("width", self.width, 0.0, 10.0, lo_open=True, unit="mast heights")
        _check("spread", self.spread, 0.0, 1.0)
        _check("speed_deficit", self.speed_deficit, 0.0, 0.9)
        _check("header", self.header, 0.0, math.radians(30.0), unit="rad")

    def as_array(self) -> np.ndarray:
        return np.array([self.length_light, self.length_strong, self.tws_light, self.tws_strong, self.width,
                         self.spread, self.speed_deficit, self.header])


@njit(error_model="numpy")
def _length(par, tws, h):
    """L [m]: wake length for the TWS [m/s] and mast height h [m]."""
    a = min(max((tws - par[2]) / (par[3] - par[2]), 0.0), 1.0)
    return h * (par[0] + a * (par[1] - par[0]))


@njit(error_model="numpy")
def _coef(par, xa, ya, theta, h, length, px, py):
    """f of one source at one point (the module docstring's wake strength)."""
    return _coef_sc(par, xa, ya, math.sin(theta), math.cos(theta), h, length, px, py)


@njit(error_model="numpy")
def _coef_sc(par, xa, ya, st, ct, h, length, px, py):
    """:func:`_coef` with sin and cos of the source's wind direction given (a fleet computes them once)."""
    dx = px - xa
    dy = py - ya
    xi = -(dx * st + dy * ct)
    if not (xi > 0.0 and xi < length):
        return 0.0
    eta = dx * ct - dy * st
    w = par[4] * h + par[5] * xi
    if abs(eta) >= 3.0 * w:
        return 0.0
    return (1.0 - xi / length) * math.exp(-(eta / w) ** 2)


def shadow_length(tws, mast_height, params: ShadowParams = ShadowParams()):
    """Wake length L [m] at TWS [m/s] for a mast height [m] (linear between the light and strong lengths)."""
    par = params.as_array()
    a = np.clip((np.asarray(tws, float) - par[2]) / (par[3] - par[2]), 0.0, 1.0)
    return np.asarray(mast_height, float) * (par[0] + a * (par[1] - par[0]))


def shadow_coefficient(px, py, xa, ya, heading_a, awa_a, tws, mast_height, params: ShadowParams = ShadowParams()):
    r"""Wake strength :math:`f \in [0, 1]` of source yacht A at the points (px, py) (module docstring).

    Parameters
    ----------
    px, py : float or ndarray
        Points [m] (x east, y north).
    xa, ya, heading_a, awa_a : float
        Source position [m], heading [rad] and apparent wind angle [rad, + = starboard tack].
    tws : float
        True wind speed at the source [m/s] (sets the wake length).
    mast_height : float
        Source's mast height [m].
    params : ShadowParams

    Returns
    -------
    ndarray, broadcast shape of px, py: 0 outside the wake, 1 at its root.
    """
    par = params.as_array()
    theta = float(heading_a) + float(awa_a)
    L = float(shadow_length(tws, mast_height, params))
    px, py = np.broadcast_arrays(np.asarray(px, float), np.asarray(py, float))
    dx, dy = px - xa, py - ya
    xi = -(dx * math.sin(theta) + dy * math.cos(theta))
    eta = dx * math.cos(theta) - dy * math.sin(theta)
    w = par[4] * mast_height + par[5] * xi
    with np.errstate(invalid="ignore", divide="ignore"):
        f = (1.0 - xi / L) * np.exp(-(eta / w) ** 2)
    return np.where((xi > 0.0) & (xi < L) & (np.abs(eta) < 3.0 * w), f, 0.0)


def shadow_field(x, y, heading, awa, twa, tws, mast_height, params: ShadowParams = ShadowParams(), *, race=None):
    r"""The fleet's shadows at every yacht, NumPy reference (N x N): ``(speed_factor, dtwd, f_max, source)``.

    ``speed_factor`` :math:`\prod_A (1 - D f_A)` multiplies each yacht's TWS, ``dtwd``
    :math:`-\sum_A s_A H f_A` [rad] is added to its TWD, ``f_max`` is the strongest single wake on it
    and ``source`` the yacht casting it (-1 when none). A yacht does not shadow itself, nor a yacht of
    another race (``race``: per-yacht race ids, default all one race). All inputs are (N,) arrays
    (``mast_height`` may be a scalar); angles in rad, TWS in m/s.
    """
    x, y, heading, awa, twa, tws = (np.asarray(a, float) for a in (x, y, heading, awa, twa, tws))
    n = x.size
    h = np.broadcast_to(np.asarray(mast_height, float), (n,))
    race = np.zeros(n, np.int64) if race is None else np.asarray(race)
    par = params.as_array()
    theta = heading + awa
    L = shadow_length(tws, h, params)
    # rows: points (affected yacht B), columns: sources A
    dx = x[:, None] - x[None, :]
    dy = y[:, None] - y[None, :]
    st, ct = np.sin(theta)[None, :], np.cos(theta)[None, :]
    xi = -(dx * st + dy * ct)
    eta = dx * ct - dy * st
    w = par[4] * h[None, :] + par[5] * xi
    with np.errstate(invalid="ignore", divide="ignore"):
        f = (1.0 - xi / L[None, :]) * np.exp(-(eta / w) ** 2)
    ok = (xi > 0.0) & (xi < L[None, :]) & (np.abs(eta) < 3.0 * w) & (race[:, None] == race[None, :])
    np.fill_diagonal(ok, False)
    f = np.where(ok, f, 0.0)
    s = np.where(twa >= 0.0, 1.0, -1.0)
    speed = np.prod(1.0 - par[6] * f, axis=1)
    dtwd = -np.sum(s[None, :] * par[7] * f, axis=1)
    fmax = f.max(axis=1) if n else np.zeros(0)
    src = np.where(fmax > 0.0, np.argmax(f, axis=1), -1) if n else np.zeros(0, np.int64)
    return speed, dtwd, fmax, src


@njit(error_model="numpy")
def _add(par, x, y, st, ct, h, length, side, a, b, speed, dtwd, fmax, src):
    """Boat a's wake on boat b: multiply b's TWS by (1 - D f), head it by H f (to a's side); keep the strongest
    source. ``st``, ``ct``: sin and cos of each source's wind direction theta."""
    f = _coef_sc(par, x[a], y[a], st[a], ct[a], h[a], length[a], x[b], y[b])
    if f > 0.0:
        speed[b] *= 1.0 - par[6] * f
        dtwd[b] -= side[a] * par[7] * f
        if f > fmax[b]:
            fmax[b] = f
            src[b] = a


@njit(error_model="numpy")
def _shadow_prep(par, x, y, theta, tws, h, race, active, speed, dtwd, fmax, src, brute):
    """Per source: sin/cos of its wind direction, wake length; the cell grid of the sources (sorted by
    (race, cell x, cell y); none for ``brute``); the outputs reset. Returns (st, ct, length, cell, skey,
    order), cell = the largest wake radius (0: no active source)."""
    n = x.size
    length = np.empty(n)
    st = np.empty(n)
    ct = np.empty(n)
    rmax = 0.0
    for a in range(n):
        st[a] = math.sin(theta[a])
        ct[a] = math.cos(theta[a])
        length[a] = _length(par, tws[a], h[a])
        w_end = par[4] * h[a] + par[5] * length[a]
        r = math.sqrt(length[a] ** 2 + (3.0 * w_end) ** 2)
        if active[a] and r > rmax:
            rmax = r
    for b in range(n):
        speed[b] = 1.0
        dtwd[b] = 0.0
        fmax[b] = 0.0
        src[b] = -1
    key = np.empty(n, dtype=np.int64)
    off = 1 << 19
    if rmax > 0.0 and not brute:
        for a in range(n):
            ix = int(math.floor(x[a] / rmax)) + off
            iy = int(math.floor(y[a] / rmax)) + off
            key[a] = (race[a] << 40) + (ix << 20) + iy
    order = np.argsort(key, kind="mergesort")
    return st, ct, length, rmax, key[order], order


@njit(error_model="numpy")
def _shadow_row(par, x, y, st, ct, side, h, length, race, active, brute, cell, skey, order, b, speed, dtwd, fmax,
                src):
    """Every wake on boat b (it writes b's outputs only: rows are independent)."""
    n = x.size
    if brute:
        for a in range(n):
            if a == b or not active[a] or race[a] != race[b]:
                continue
            _add(par, x, y, st, ct, h, length, side, a, b, speed, dtwd, fmax, src)
        return
    # each point visits its 3 x 3 neighbour cells (cells of the largest wake radius)
    off = 1 << 19
    cand = np.empty(n, dtype=np.int64)
    ixb = int(math.floor(x[b] / cell)) + off
    iyb = int(math.floor(y[b] / cell)) + off
    m = 0
    for ddx in range(-1, 2):
        for ddy in range(-1, 2):
            k = (race[b] << 40) + ((ixb + ddx) << 20) + (iyb + ddy)
            lo = np.searchsorted(skey, k)
            while lo < n and skey[lo] == k:
                a = order[lo]
                if a != b and active[a]:
                    cand[m] = a
                    m += 1
                lo += 1
    if m == 0:
        return
    cand[:m].sort()                 # ascending source index: the same sums as the N x N loop
    for q in range(m):
        _add(par, x, y, st, ct, h, length, side, cand[q], b, speed, dtwd, fmax, src)


@njit(error_model="numpy")
def _fleet_shadow(par, x, y, theta, side, tws, h, race, active, speed, dtwd, fmax, src, brute):
    st, ct, length, cell, skey, order = _shadow_prep(par, x, y, theta, tws, h, race, active, speed, dtwd, fmax, src,
                                                        brute)
    if cell <= 0.0:
        return
    for b in range(x.size):
        _shadow_row(par, x, y, st, ct, side, h, length, race, active, brute, cell, skey, order, b, speed, dtwd,
                    fmax, src)


@njit(error_model="numpy", parallel=True)
def _fleet_shadow_parallel(par, x, y, theta, side, tws, h, race, active, speed, dtwd, fmax, src, brute):
    """:func:`_fleet_shadow` with the receiving boats spread over numba's threads (the same numbers: each
    row is one boat's, summed in the same order)."""
    st, ct, length, cell, skey, order = _shadow_prep(par, x, y, theta, tws, h, race, active, speed, dtwd, fmax, src,
                                                        brute)
    if cell <= 0.0:
        return
    for b in prange(x.size):
        _shadow_row(par, x, y, st, ct, side, h, length, race, active, brute, cell, skey, order, b, speed, dtwd,
                    fmax, src)


#: From this many yachts :func:`fleet_shadow` uses its cell grid (measured on 2 cores: 30 yachts 24 us with
#: the grid against 39 us by all pairs, 100 yachts 71 against 370 us); the result is the same either way.
GRID_MIN_BOATS = 16


def fleet_shadow(x, y, heading, awa, twa, tws, mast_height, params: ShadowParams = ShadowParams(), *, race=None,
                 active=None, grid: bool | None = None):
    """:func:`shadow_field` compiled, for large fleets: O(N) with a cell grid (cells of the largest wake
    radius, sources of the 3 x 3 neighbour cells only); ``grid=None`` uses it from :data:`GRID_MIN_BOATS`.
    Inactive yachts (``active`` False, e.g. finished) cast no shadow. Same outputs as :func:`shadow_field`;
    contributions are combined in ascending source order whatever the grid, so the result of a yacht
    depends only on the yachts of its own race."""
    x, y, heading, awa, twa, tws = (np.ascontiguousarray(a, dtype=float) for a in (x, y, heading, awa, twa, tws))
    n = x.size
    h = np.ascontiguousarray(np.broadcast_to(np.asarray(mast_height, float), (n,)))
    race = np.zeros(n, np.int64) if race is None else np.ascontiguousarray(race, dtype=np.int64)
    active = np.ones(n, np.bool_) if active is None else np.ascontiguousarray(active, dtype=np.bool_)
    out = (np.empty(n), np.empty(n), np.empty(n), np.empty(n, np.int64))
    side = np.where(twa >= 0.0, 1.0, -1.0)
    brute = (n < GRID_MIN_BOATS) if grid is None else not grid
    _fleet_shadow(params.as_array(), x, y, heading + awa, side, tws, h, race, active, *out, brute)
    return out
