"""Wind shadow model (racelab.wind.shadow): parameters, symmetry, NumPy reference == compiled grid."""

from __future__ import annotations

import math

import numpy as np
import pytest

from racelab.errors import ConfigError
from racelab.wind.shadow import ShadowParams, fleet_shadow, shadow_coefficient, shadow_field, shadow_length

MAST = 35.0   # IACC-like mast height [m]


def _fleet(n, seed=0, span=600.0):
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-span, span, n), rng.uniform(-span, span, n)
    heading = rng.choice([-0.75, 0.75], n) + rng.normal(0, 0.05, n)     # beating on either tack
    twd = np.full(n, 0.1)
    twa = np.mod(twd - heading + np.pi, 2 * np.pi) - np.pi
    awa = 0.45 * twa                                                      # apparent wind forward of the true
    tws = rng.uniform(3.0, 9.0, n)
    return x, y, heading, awa, twa, tws


@pytest.mark.parametrize("field, value", [
    ("length_light", 0.0), ("length_strong", -1.0), ("width", 0.0), ("spread", 2.0),
    ("speed_deficit", 0.95), ("header", math.radians(45.0)), ("tws_strong", 2.0),
])
def test_parameters_are_validated(field, value):
    with pytest.raises(ConfigError) as e:
        ShadowParams(**{field: value})
    assert e.value.field == field


def test_length_light_and_strong_air():
    """MODEL.md section 7: ~8 mast heights in light air, ~4 in strong air."""
    p = ShadowParams()
    assert shadow_length(2.0, MAST, p) == pytest.approx(8 * MAST)
    assert shadow_length(12.0, MAST, p) == pytest.approx(4 * MAST)
    assert shadow_length(5.5, MAST, p) == pytest.approx(6 * MAST)


def test_wake_lies_downwind_along_the_apparent_wind():
    # a boat heading north-west on starboard, apparent wind from 20 deg off its bow
    head, awa = -0.7, 0.35
    theta = head + awa                     # where the apparent wind comes from
    down = -np.array([math.sin(theta), math.cos(theta)])
    f_in = shadow_coefficient(*(100.0 * down), 0.0, 0.0, head, awa, 5.0, MAST)
    f_up = shadow_coefficient(*(-100.0 * down), 0.0, 0.0, head, awa, 5.0, MAST)
    f_far = shadow_coefficient(*(400.0 * down), 0.0, 0.0, head, awa, 9.0, MAST)   # beyond 4 mast heights
    assert 0.3 < f_in < 1.0 and f_up == 0.0 and f_far == 0.0


def test_port_starboard_mirror_symmetry():
    """Mirroring the fleet (x -> -x, every angle -> -angle) keeps the deficits and flips the headers."""
    x, y, head, awa, twa, tws = _fleet(40)
    s1, d1, f1, _ = shadow_field(x, y, head, awa, twa, tws, MAST)
    s2, d2, f2, _ = shadow_field(-x, y, -head, -awa, -twa, tws, MAST)
    assert (f1 > 0).sum() >= 3                      # the test fleet does shadow itself
    np.testing.assert_allclose(s2, s1, rtol=0, atol=1e-14)
    np.testing.assert_allclose(d2, -d1, rtol=0, atol=1e-14)


def test_header_sign_same_tack_behind_is_headed():
    """A starboard-tack source backs the wind in its wake: a header for a starboard boat there."""
    head, awa = -0.75, 0.35
    theta = head + awa
    p = 80.0 * -np.array([math.sin(theta), math.cos(theta)])
    x, y = np.array([0.0, p[0]]), np.array([0.0, p[1]])
    twd = 0.0
    heading = np.array([head, head])
    twa = twd - heading
    speed, dtwd, fmax, src = shadow_field(x, y, heading, np.array([awa, awa]), twa, np.array([5.0, 5.0]), MAST)
    assert speed[1] < 1.0 and dtwd[1] < 0.0 and src[1] == 0
    header = -1.0 * dtwd[1]                         # navigator: header = -s * wrap(twd - twd_ref), s = +1
    assert header > 0.0
    assert speed[0] == 1.0 and dtwd[0] == 0.0 and src[0] == -1      # the leader is in clean air


@pytest.mark.parametrize("n", [10, 150])
def test_compiled_and_grid_match_the_numpy_reference(n):
    x, y, head, awa, twa, tws = _fleet(n, seed=n, span=80.0 * math.sqrt(n))
    race = np.arange(n) // max(1, n // 3)
    ref = shadow_field(x, y, head, awa, twa, tws, MAST, race=race)
    brute = fleet_shadow(x, y, head, awa, twa, tws, MAST, race=race, grid=False)
    grid = fleet_shadow(x, y, head, awa, twa, tws, MAST, race=race, grid=True)
    for a, b in zip(ref[:3], brute[:3]):
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-14)
    for a, b in zip(brute, grid):                   # same sums in the same order: identical
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(ref[3][ref[2] > 0], brute[3][ref[2] > 0])


@pytest.mark.parametrize("brute", [False, True])
def test_threaded_shadow_equals_the_serial_one(brute):
    """The fleet loop's threaded shadow (rows spread over numba's threads) gives the serial numbers bit for bit."""
    from racelab.wind.shadow import _fleet_shadow, _fleet_shadow_parallel
    n = 400
    x, y, head, awa, twa, tws = _fleet(n, seed=7, span=40.0 * math.sqrt(n))
    race = (np.arange(n) // 150).astype(np.int64)
    active = np.ones(n, np.bool_)
    active[::13] = False
    h = np.full(n, MAST)
    side = np.where(twa >= 0.0, 1.0, -1.0)
    par = ShadowParams().as_array()
    outs = []
    for fn in (_fleet_shadow, _fleet_shadow_parallel):
        out = (np.empty(n), np.empty(n), np.empty(n), np.empty(n, np.int64))
        fn(par, x, y, head + awa, side, tws, h, race, active, *out, brute)
        outs.append(out)
    assert (outs[0][2] > 0.0).sum() > n // 4          # not vacuous: many boats are shadowed
    for a, b in zip(*outs):
        np.testing.assert_array_equal(a, b)


def test_no_shadow_across_races_or_from_inactive_boats():
    head, awa = -0.75, 0.35
    theta = head + awa
    p = 80.0 * -np.array([math.sin(theta), math.cos(theta)])
    x, y = np.array([0.0, p[0]]), np.array([0.0, p[1]])
    args = (x, y, np.array([head, head]), np.array([awa, awa]), np.array([0.75, 0.75]), np.array([5.0, 5.0]), MAST)
    assert fleet_shadow(*args)[0][1] < 1.0
    assert fleet_shadow(*args, race=np.array([0, 1]))[0][1] == 1.0
    assert fleet_shadow(*args, active=np.array([False, True]))[0][1] == 1.0
