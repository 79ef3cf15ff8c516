"""Fleet interactions (racelab.sim.interact): live Lead/Leverage, crossings, blanketing, tactics."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from racelab.course import lead, leverage
from racelab.crew import fleet_kernels as K
from racelab.errors import ConfigError
from racelab.physics.dynamics import S
from racelab.sim.fleet import fleet_scenario, run_fleet
from racelab.sim.interact import (InteractionParams, Interactions, _capsule_bound, _place, closest_approach,
                                  collisions, hull_outline, pair_metrics, polygon_clearance)
from racelab.sim.loop import RaceLog
from racelab.sim.race import initial_state
from racelab.sim.scenario import load_scenario


def test_pair_metrics_equal_the_course_functions():
    rng = np.random.default_rng(1)
    n = 7
    x = np.zeros((n, 8))
    x[:, 0], x[:, 1] = rng.uniform(-500, 500, n), rng.uniform(-500, 500, n)
    x[:, 2] = rng.uniform(-math.pi, math.pi, n)
    twd = rng.uniform(-0.3, 0.3, n)
    ld, lv = pair_metrics(x, twd)
    for a in range(n):
        for b in range(n):
            if a == b:
                assert math.isnan(ld[a, b])
                continue
            tw = math.atan2(math.sin(twd[a]) + math.sin(twd[b]), math.cos(twd[a]) + math.cos(twd[b]))
            assert ld[a, b] == pytest.approx(float(lead(x[a, 0], x[a, 1], x[b, 0], x[b, 1], tw)), abs=1e-9)
            ref = float(leverage(x[a, 0], x[a, 1], x[b, 0], x[b, 1], x[b, 2], tw))
            assert (math.isnan(ref) and math.isnan(lv[a, b])) or lv[a, b] == pytest.approx(ref, abs=1e-9)
    ld2, _ = pair_metrics(x, twd, race=np.array([0, 0, 0, 1, 1, 1, 1]))
    assert math.isnan(ld2[0, 4]) and not math.isnan(ld2[0, 1])


def test_closest_approach_of_crossing_boats():
    # A eastbound at 3 m/s from (-300, 0), B northbound at 4 m/s from (0, -400): they meet at the origin at t = 100 s
    t, d = closest_approach(-300.0, 0.0, 3.0, 0.0, 0.0, -400.0, 0.0, 4.0)
    assert float(t) == pytest.approx(100.0) and float(d) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("field, value", [("horizon", 0.0), ("clearance", 0.1), ("clear_air_threshold", 1.5),
                                          ("max_duck_twa", 0.1), ("clear_air_time", -1.0)])
def test_parameters_are_validated(field, value):
    with pytest.raises(ConfigError) as e:
        InteractionParams(**{field: value})
    assert e.value.field == field


def test_skill_per_boat_is_validated():
    with pytest.raises(ConfigError) as e:
        InteractionParams(skill={"A": 2.0})
    assert e.value.field == "skill.A"


def _two_boats_one_downwind(distance: float):
    """Two IACC yachts on starboard in table1's wind, B ``distance`` [m] straight down A's apparent wind."""
    sc = load_scenario("table1")
    a = sc.boats[0]
    st, _ = initial_state(a.yacht, 5.0, 0.0, 1.0, 0.0, 0.0)
    theta = st[S.PSI] + math.radians(18.0)          # apparent wind from heading + awa (18 deg at the start)
    bx, by = -distance * math.sin(theta), -distance * math.cos(theta)
    b = dataclasses.replace(a, name="B", x=bx, y=by)
    return dataclasses.replace(sc, boats=(a, b), t_max=90.0)


SHADOW_ONLY = InteractionParams(crossings=False, clean_air=False, cover=False)


def test_a_covered_boat_is_slowed_by_blanketing():
    """B sails in A's wake: less wind and a header. Holding its AWA, B's helmsman bears away with the
    header (so its surge speed barely drops) and B makes measurably less ground to windward."""
    sc = _two_boats_one_downwind(2 * 35.0)          # two mast heights behind: well inside the wake
    alone = run_fleet(sc, interactions=None)
    covered = run_fleet(sc, interactions=SHADOW_ONLY)

    def to_windward(r):                              # table1's wind blows from the north (+/- 5 deg)
        return r.log.states[-1, 1, S.Y] - r.log.states[0, 1, S.Y]

    assert to_windward(covered) < 0.95 * to_windward(alone)       # > 5 % less VMG over 90 s
    assert covered.log.tws[:, 1].mean() < 0.95 * alone.log.tws[:, 1].mean()
    # the leader, upwind, sails in clean air: its race is unchanged
    np.testing.assert_array_equal(alone.log.states[:, 0], covered.log.states[:, 0])


def test_blanketing_fades_beyond_the_wake():
    sc = _two_boats_one_downwind(20 * 35.0)         # 20 mast heights: beyond the light-air length
    np.testing.assert_array_equal(run_fleet(sc, interactions=None).log.states,
                                  run_fleet(sc, interactions=SHADOW_ONLY).log.states)


# ---- collisions: hull outlines and hull-to-hull clearance ------------------------------------------

def _box(x, y, psi, length=10.0, beam=2.0):
    return _place(hull_outline(length, beam, "rectangle"), np.array([x]), np.array([y]), np.array([psi]))


@pytest.mark.parametrize("dx, dy, psi_b, expected", [
    (3.0, 0.0, 0.0, 1.0),            # side by side, 1 m apart (beam 2 m)
    (2.0, 0.0, 0.0, 0.0),            # touching along the sides
    (1.5, 0.0, 0.0, -0.5),           # overlapping by 0.5 m across: minus the penetration depth
    (0.0, 12.0, 0.0, 2.0),           # bow to stern, 2 m apart (length 10 m)
    (0.0, 9.0, 0.0, -1.0),           # bow inside the other's stern by 1 m
    (7.0, 0.0, math.pi / 2, 1.0),    # B turned across A's beam: its end 1 m off A's side
    (6.0, 0.0, math.pi / 2, 0.0),    # ... touching
    (1.0 + 5.0 + 1.0, 0.0, math.pi / 2, 1.0),
])
def test_clearance_of_constructed_rectangles(dx, dy, psi_b, expected):
    """Rectangles 10 m x 2 m (x east, y north, heading north = bow along +y)."""
    c = polygon_clearance(_box(0.0, 0.0, 0.0), _box(dx, dy, psi_b))
    assert float(c[0]) == pytest.approx(expected, abs=1e-9)
    # symmetric in the pair
    assert float(polygon_clearance(_box(dx, dy, psi_b), _box(0.0, 0.0, 0.0))[0]) == pytest.approx(expected, abs=1e-9)


def test_clearance_of_a_rotated_corner():
    """A square of side 2 turned 45 deg, its corner sqrt(2) from its centre, 0.5 m off a flat side."""
    a = _box(0.0, 0.0, 0.0, 2.0, 2.0)
    d = 1.0 + math.sqrt(2.0) + 0.5
    assert float(polygon_clearance(a, _box(d, 0.0, math.pi / 4, 2.0, 2.0))[0]) == pytest.approx(0.5, abs=1e-9)
    # corner to corner (both turned 45 deg): the gap between the corners
    b = _box(0.0, 0.0, math.pi / 4, 2.0, 2.0)
    d = 2.0 * math.sqrt(2.0) + 0.3
    assert float(polygon_clearance(b, _box(d, 0.0, math.pi / 4, 2.0, 2.0))[0]) == pytest.approx(0.3, abs=1e-9)


def test_hull_outline_lies_in_its_box_and_is_convex():
    L, B = 24.5, 4.5
    o = hull_outline(L, B)
    assert o[:, 0].max() == pytest.approx(L / 2) and o[:, 0].min() == pytest.approx(-L / 2)
    assert np.abs(o[:, 1]).max() == pytest.approx(B / 2)
    np.testing.assert_allclose(np.sort(o[:, 1]), np.sort(-o[:, 1]), atol=1e-12)        # symmetric
    e = np.roll(o, -1, axis=0) - o
    cross = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    assert np.all(cross <= 1e-12) or np.all(cross >= -1e-12)                              # convex
    # pointed bow: two hulls bow to bow, 0.5 m apart, and bows side by side miss by the taper
    h = _place(o, np.array([0.0]), np.array([0.0]), np.array([0.0]))
    g = _place(o, np.array([0.0]), np.array([L + 0.5]), np.array([math.pi]))
    assert float(polygon_clearance(h, g)[0]) == pytest.approx(0.5, abs=1e-9)
    with pytest.raises(ConfigError):
        hull_outline(L, B, "ellipse")


def test_capsule_bound_is_a_lower_bound():
    """The sweep test's capsule contains the outline: its distance never exceeds the hulls' clearance."""
    rng = np.random.default_rng(3)
    m = 4000
    xa = np.column_stack([np.zeros(m), np.zeros(m), rng.uniform(-np.pi, np.pi, m)])
    xb = np.column_stack([rng.uniform(-40, 40, m), rng.uniform(-40, 40, m), rng.uniform(-np.pi, np.pi, m)])
    for shape in ("hull", "rectangle"):
        o = hull_outline(24.5, 4.5, shape)
        c = polygon_clearance(_place(o, xa[:, 0], xa[:, 1], xa[:, 2]), _place(o, xb[:, 0], xb[:, 1], xb[:, 2]))
        lb = _capsule_bound(o, o, xa, xb)
        assert np.all(lb[c > 0] <= c[c > 0] + 1e-9)
        assert np.all(lb[c <= 0] <= 1e-9)
        assert (c < 0).any() and (c > 0).any()


def _log(tracks, events=()):
    """A RaceLog of boats on given tracks: tracks (T, N, 3) of x, y, heading; states padded with zeros."""
    tr = np.asarray(tracks, float)
    n_t, n = tr.shape[:2]
    st = np.zeros((n_t, n, 8))
    st[..., :3] = tr
    z = np.zeros((n_t, n))
    return RaceLog(t=np.arange(n_t) * 0.2, states=st, controls={}, aws=z, awa=z, tws=z, twd=z,
                   events=list(events), finished=np.full(n, np.nan), status=["racing"] * n)


def test_collisions_of_constructed_tracks():
    """Three 10 m x 2 m boats: A and B sail through each other head on; C sails parallel to A, 5 m off."""
    t = np.arange(0, 101) * 0.2                       # 20 s
    a = np.column_stack([np.zeros_like(t), 2.0 * t, np.zeros_like(t)])              # north at 2 m/s
    b = np.column_stack([np.zeros_like(t), 60.0 - 2.0 * t, np.full_like(t, math.pi)])  # south, meets A at t = 15 s
    c = np.column_stack([np.full_like(t, 5.0), 2.0 * t, np.zeros_like(t)])
    boats = [(10.0, 2.0)] * 3
    log = _log(np.stack([a, b, c], axis=1))
    r = collisions(log, boats, shape="rectangle", near_miss=0.4)
    tab = r.table()
    assert tab["boat_a"] == ["0", "0", "1"] and tab["boat_b"] == ["1", "2", "2"]
    # A-B: head on, right through each other: at the deepest (centres together) the shortest way apart is
    # sideways by a beam
    assert r.overlap[0] and r.clearance[0] == pytest.approx(-2.0) and 12.5 < r.t_clearance[0] < 17.5
    assert r.distance[0] == pytest.approx(0.0, abs=1e-9) and r.t_distance[0] == pytest.approx(15.0)
    # overlapping while the centres are closer than a length: 20 m of relative track at 4 m/s -> 5 s (+- a row)
    assert abs(r.overlap_s[0] - 5.0) <= 0.2 + 1e-9
    # A-C: parallel, 5 m between centres: 3 m between the hulls, all race long
    assert not r.overlap[1] and r.clearance[1] == pytest.approx(3.0) and r.near_miss[1]
    assert r.encounter.all() and r.n_overlaps == 1 and r.n_encounters == 3      # B passes C 3 m off
    assert r.clearance[2] == pytest.approx(3.0) and r.n_near_misses == 2
    assert r.min_clearance == pytest.approx(-2.0)
    # A finishes at 10 s, before B reaches it: a frozen boat is not a collision
    fin = _log(np.stack([a, b, c], axis=1), events=[(10.0, 0, "race", "finish", "", {"t": 10.0})])
    r2 = collisions(fin, boats, shape="rectangle")
    assert not r2.overlap[0] and r2.clearance[0] == pytest.approx(60.0 - 4.0 * 10.0 - 10.0)
    # the pointed hull: A-C side by side are 5 - 2 = 3 m apart at the widest station too
    assert collisions(log, boats).clearance[1] == pytest.approx(3.0)


def test_collisions_pruning_is_exact():
    """The capsule-bounded search finds the minimum an evaluation of every row finds."""
    rng = np.random.default_rng(7)
    n_t, n = 400, 4
    tr = np.zeros((n_t, n, 3))
    for k in range(n):          # random wandering tracks in a 120 m box
        h = np.cumsum(rng.normal(0, 0.08, n_t)) + rng.uniform(-np.pi, np.pi)
        tr[:, k, 0] = rng.uniform(-60, 60) + np.cumsum(3.0 * 0.2 * np.sin(h))
        tr[:, k, 1] = rng.uniform(-60, 60) + np.cumsum(3.0 * 0.2 * np.cos(h))
        tr[:, k, 2] = h
    log = _log(tr)
    r = collisions(log, [(24.5, 4.5)] * n)
    o = hull_outline(24.5, 4.5)
    for k, (a, b) in enumerate(r.pairs):
        c = polygon_clearance(_place(o, tr[:, a, 0], tr[:, a, 1], tr[:, a, 2]),
                              _place(o, tr[:, b, 0], tr[:, b, 1], tr[:, b, 2]))
        assert r.clearance[k] == pytest.approx(c.min(), abs=1e-9)
        assert r.overlap_s[k] == pytest.approx(0.2 * np.count_nonzero(c < 0))


def test_collisions_need_the_boats_of_a_log():
    log = _log(np.zeros((3, 2, 3)))
    with pytest.raises(ConfigError):
        collisions(log)
    with pytest.raises(ConfigError):
        collisions(log, [(10.0, 2.0)])


def both_tacks(sc, every: int = 2):
    """Every ``every``-th boat of a fleet starts on port: port/starboard crossings from the gun."""
    boats = tuple(dataclasses.replace(b, tack="port" if k % every == 1 else "starboard")
                  for k, b in enumerate(sc.boats))
    return dataclasses.replace(sc, boats=boats, name=sc.name + "-both-tacks")


def port_starboard_decisions(r):
    """The crossing decisions (hold / cross_tack / duck naming the other boat) taken while the two boats
    were on opposite tacks, from the recorded events and states."""
    st, twd, t = r.log.states, r.log.twd, r.log.t
    out = []
    for e in r.events:
        if e[2] == "navigator" and e[3] in ("hold", "cross_tack", "duck") and "other" in e[5]:
            k = min(int(round(e[0] / (t[1] - t[0]))), t.size - 1)
            a, b = e[1], int(e[5]["other"])
            twa = np.mod(twd[k, [a, b]] - st[k, [a, b], S.PSI] + np.pi, 2 * np.pi) - np.pi
            if twa[0] * twa[1] < 0:
                out.append(e)
    return out


#: the 20-boat test fleets: test case 1's course, all on starboard 80 m apart (the benchmark fleet) and
#: alternately on port and starboard 60 m apart (neighbours converge from the first second)
FLEETS = {"starboard-80m": lambda: fleet_scenario(20, spacing=80.0, t_max=3600.0),
          "both-tacks-60m": lambda: both_tacks(fleet_scenario(20, spacing=60.0, t_max=3600.0))}


@pytest.fixture(scope="module", params=sorted(FLEETS))
def fleet20(request):
    sc = FLEETS[request.param]()
    return sc, run_fleet(sc)


def test_twenty_boats_never_collide(fleet20):
    """Port/starboard crossings (and same-tack meetings) are resolved: no two racing hulls overlap, even as
    LOA x BOA boxes, in a race where many pairs meet within three lengths and cross on opposite tacks."""
    sc, r = fleet20
    assert all(b["status"] == "finished" for b in r.boats)
    c = collisions(r)
    assert c.n_encounters >= 10                       # not vacuous: pairs do meet
    assert len(port_starboard_decisions(r)) >= 20     # ... and cross on opposite tacks
    assert c.n_overlaps == 0 and c.min_clearance > 0.0, c.worst(3)
    assert collisions(r, shape="rectangle").n_overlaps == 0


def test_twenty_boats_interaction_events(fleet20):
    _, r = fleet20
    kinds = {e[3] for e in r.events if e[2] == "navigator"}
    assert {"hold", "duck", "duck_end", "cross_tack"} <= kinds
    right_of_way = [e for e in r.events if e[3] == "hold" and "other" in e[5]]   # vs the header 'hold'
    assert right_of_way
    for e in r.events:
        if e[3] in ("duck", "cross_tack", "clear_air_tack", "cover_tack") or e in right_of_way:
            assert 0 <= e[5]["other"] < 20 and int(e[5]["other"]) != e[1]


def test_without_crossing_rules_boats_do_collide():
    """The collision test can fail: with the crossing rules off the both-tacks fleet collides."""
    sc = FLEETS["both-tacks-60m"]()
    off = run_fleet(dataclasses.replace(sc, t_max=600.0),
                    interactions=dataclasses.replace(InteractionParams(), crossings=False))
    assert collisions(off).n_overlaps > 0


def test_detection_with_a_larger_candidate_list_is_the_same():
    """The fleet loop keeps one candidate-pair list for many steps (a Verlet list built beyond the rules'
    reach): any superset of the pairs within reach gives the same decisions, bit for bit; with the
    avoidance courses and tack checks threaded too."""
    from racelab.sim.interact import _detect, _detect_nb, _neighbours, detect_radius
    sc = both_tacks(fleet_scenario(30, spacing=45.0, t_max=120.0))
    r = run_fleet(sc)
    n = len(sc.boats)
    race, active = np.zeros(n, np.int64), np.ones(n, np.bool_)
    bl = np.full(n, 25.0)
    par = Interactions(InteractionParams(), race, bl, np.full(n, 32.0))._par
    z = np.zeros(n, np.int64)
    n_conflicts = 0
    for k in range(50, r.log.t.size, 50):
        x, twd, awa = r.log.states[k], r.log.twd[k], r.log.awa[k]
        fmax, src = np.zeros(n), np.full(n, -1, np.int64)
        tacking = np.zeros(n, np.bool_)
        outs = []
        for variant in range(3):
            code, part, vals = z.copy(), z.copy(), np.zeros((n, K.NIV))
            if variant == 0:
                _detect(x, twd, awa, race, active, bl, z, np.full(n, np.nan), tacking, fmax, src, par, code, part, vals)
            else:
                s, e, nb = _neighbours(x, race, detect_radius(x, active, bl, par) + 500.0 * variant)
                _detect_nb(x, twd, awa, race, active, bl, z, np.full(n, np.nan), tacking, fmax, src, par, code, part, vals,
                           variant == 2, s, e, nb)
            outs.append((code, part, vals))
        for o in outs[1:]:
            for a, b in zip(outs[0], o):
                np.testing.assert_array_equal(a, b)
        n_conflicts += int((outs[0][0] != 0).sum())
    assert n_conflicts > 0                      # not vacuous: boats interact in these states


def test_a_right_of_way_boat_about_to_be_hit_avoids_and_is_marked():
    """RRS 14: on a collision course 8 s out (port boat 0, starboard boat 1), the port boat gives way and
    the starboard boat changes course too, marked IV_AVOID (its event is 'avoid', not 'duck')."""
    from racelab.sim.interact import _detect
    n = 2
    x = np.zeros((n, 8))
    d = 4.0 * math.sin(math.pi / 4) * 8.0
    x[0, [0, 2, 4]] = -d, math.pi / 4, 4.0        # NE on port (wind from the north)
    x[1, [0, 2, 4]] = d, -math.pi / 4, 4.0        # NW on starboard
    twd, awa = np.zeros(n), np.array([-0.4, 0.4])
    race, active, bl = np.zeros(n, np.int64), np.ones(n, np.bool_), np.full(n, 25.0)
    par = Interactions(InteractionParams(), race, bl, np.full(n, 32.0))._par
    z = np.zeros(n, np.int64)
    code, part, vals = z.copy(), np.full(n, -1, np.int64), np.zeros((n, K.NIV))
    _detect(x, twd, awa, race, active, bl, z, np.full(n, np.nan), np.zeros(n, np.bool_), np.zeros(n), np.full(n, -1, np.int64), par,
            code, part, vals)
    assert list(code) == [K.IA_GIVE_WAY, K.IA_GIVE_WAY] and list(part) == [1, 0]
    assert vals[0, K.IV_AVOID] == 0.0 and vals[1, K.IV_AVOID] == 1.0
    # both turn; in a crossing to opposite sides of the wind (the starboard boat luffs if port bears away)
    turn = np.mod(vals[:, K.IV_AIM] - x[:, 2] + math.pi, 2 * math.pi) - math.pi
    assert abs(turn[0]) > 0.05 and abs(turn[1]) > 0.05
    assert np.sign(turn[0]) == np.sign(turn[1])  # NE boat bearing away (+) and NW boat luffing (+): both clockwise


def test_avoid_events_name_a_boat_that_was_not_keeping_clear(fleet20):
    sc, r = fleet20
    avoid = [e for e in r.events if e[3] == "avoid"]
    for e in avoid:
        assert e[2] == "navigator" and 0 <= e[5]["other"] < 20 and int(e[5]["other"]) != e[1]
        assert "RRS 14" in e[4]
    if sc.name.endswith("-both-tacks"):
        assert avoid                   # boats converging from the gun: some right-of-way boats must avoid


def _detect_two(x, *, duck_state=(0, 0), pref=(math.nan, math.nan), before=None, tacking=(False, False)):
    """_detect on constructed boats (wind from the north, 25 m boats): (code, part, vals). ``before``:
    the (code, part, vals) of a previous detection, which _detect reads for its memory; ``tacking``:
    which boats are in a tack."""
    from racelab.sim.interact import _detect
    n = x.shape[0]
    twd = np.zeros(n)
    awa = -np.sign(np.mod(twd - x[:, 2] + math.pi, 2 * math.pi) - math.pi) * 0.4
    race, active, bl = np.zeros(n, np.int64), np.ones(n, np.bool_), np.full(n, 25.0)
    par = Interactions(InteractionParams(), race, bl, np.full(n, 32.0))._par
    code, part, vals = np.zeros(n, np.int64), np.full(n, -1, np.int64), np.zeros((n, K.NIV))
    if before is not None:
        code[:], part[:], vals[:] = before
    _detect(x, twd, awa, race, active, bl, np.asarray(duck_state, np.int64), np.asarray(pref, float),
            np.asarray(tacking, np.bool_), np.zeros(n), np.full(n, -1, np.int64), par, code, part, vals)
    return code, part, vals


def test_side_by_side_the_windward_boat_may_tack_away_the_leeward_may_not():
    """Two boats on port 1.2 lengths abeam: the leeward boat's tack would turn it into the windward boat
    (blocked); the windward boat's tack turns it away from the leeward boat (not blocked). Blocking both
    left pairs side by side unable to tack for a kilometre."""
    x = np.zeros((2, 8))
    psi = math.pi / 4                                      # NE, close-hauled on port
    left = np.array([-math.cos(psi), math.sin(psi)])       # to port of the heading: to windward on port
    x[:, 2], x[:, 4] = psi, 4.0
    x[1, :2] = 30.0 * left                                 # boat 1 abeam to windward of boat 0
    _, _, vals = _detect_two(x)
    assert vals[0, K.IV_BLOCK] == 2.0                      # boat 0 (leeward): blocked by boat 1
    assert vals[1, K.IV_BLOCK] == 0.0                      # boat 1 (windward): free to tack away
    # mirrored onto starboard (x -> -x, headings negated): the same answer
    xm = x.copy()
    xm[:, 0], xm[:, 2] = -x[:, 0], -x[:, 2]
    _, _, vm = _detect_two(xm)
    assert vm[0, K.IV_BLOCK] == 2.0 and vm[1, K.IV_BLOCK] == 0.0


def test_a_duck_lasts_while_the_course_it_returns_to_would_meet_the_other_boat():
    """A port boat that bore away to TWA 135 deg to pass astern of a starboard boat is clear on its new
    heading: without its course to come back to (close-hauled, on which the two would meet) its duck
    ends; with it, it keeps giving way, and its new aim clears the other boat and lies no farther from
    that course than its present heading."""
    T = 40.0
    d = 4.0 * math.sin(math.pi / 4) * T
    x = np.zeros((2, 8))
    x[0, [0, 2, 4]] = -d, 3 * math.pi / 4, 4.0             # port boat, borne away to SE
    x[1, [0, 2, 4]] = d, -math.pi / 4, 4.0                 # starboard boat, NW: the two meet at (0, d) on course
    code, _, _ = _detect_two(x, duck_state=(K.N_DUCK, 0))
    assert code[0] == K.IA_NONE                            # clear as it sails now: the duck would end
    code, part, vals = _detect_two(x, duck_state=(K.N_DUCK, 0), pref=(math.pi / 4, math.nan))
    assert code[0] == K.IA_GIVE_WAY and part[0] == 1
    aim = vals[0, K.IV_AIM]
    turn_now = abs(np.mod(x[0, 2] - math.pi / 4 + math.pi, 2 * math.pi) - math.pi)
    assert abs(np.mod(aim - math.pi / 4 + math.pi, 2 * math.pi) - math.pi) <= turn_now + 1e-9
    p = InteractionParams()
    _, dcpa = closest_approach(x[0, 0], x[0, 1], 4.0 * math.sin(aim), 4.0 * math.cos(aim),
                               x[1, 0], x[1, 1], 4.0 * math.sin(x[1, 2]), 4.0 * math.cos(x[1, 2]))
    assert dcpa >= (1.0 + p.duck_clearance) * p.clearance * 25.0 - 1e-6


def test_a_boat_keeping_clear_on_the_same_tack_goes_on_keeping_clear():
    """Two boats on starboard abeam, 1.2 lengths apart: by RRS 11 the windward boat (0) keeps clear. But
    when boat 1 is already ducking to keep clear of boat 0 (its partner at the last detection), it goes on
    doing so: the roles do not flip with the geometry, so the two do not take turns ducking each other."""
    x = np.zeros((2, 8))
    psi = -math.pi / 4                                     # NW, close-hauled on starboard
    left = np.array([-math.cos(psi), math.sin(psi)])       # to port: to leeward on starboard
    x[:, 2], x[:, 4] = psi, 4.0
    x[1, :2] = 30.0 * left                                 # boat 1 abeam to leeward of boat 0
    code, part, _ = _detect_two(x)
    assert code[0] == K.IA_GIVE_WAY and part[0] == 1 and code[1] == K.IA_STAND_ON   # RRS 11
    vals = np.zeros((2, K.NIV))
    vals[1, K.IV_AIM] = psi - 0.3
    before = (np.array([K.IA_STAND_ON, K.IA_GIVE_WAY]), np.array([1, 0]), vals)
    code, part, _ = _detect_two(x, duck_state=(0, K.N_DUCK), pref=(math.nan, psi), before=before)
    assert code[1] == K.IA_GIVE_WAY and part[1] == 0 and code[0] == K.IA_STAND_ON
    # an RRS 14 avoidance is not a role: the same memory marked IV_AVOID gives the rules' answer
    vals[1, K.IV_AVOID] = 1.0
    code, part, _ = _detect_two(x, duck_state=(0, K.N_DUCK), pref=(math.nan, psi), before=before)
    assert code[0] == K.IA_GIVE_WAY and part[0] == 1


def test_a_port_gybe_boat_on_a_run_keeps_clear_by_gybing_away():
    """Two boats running, converging: the port-gybe boat (TWA -170 deg) has a starboard boat (TWA 170 deg)
    on its windward side. Luffing turns it towards that boat and bearing away stops at the gybe, so it
    keeps clear by gybing away (its new course on starboard), which passes wider than the deepest course
    short of the gybe."""
    x = np.zeros((2, 8))
    x[0, [2, 4]] = math.radians(170.0), 3.0
    x[1, [0, 1, 2, 4]] = 40.0, 20.0, math.radians(190.0), 3.0
    code, part, vals = _detect_two(x)
    assert code[0] == K.IA_GIVE_WAY and part[0] == 1 and vals[0, K.IV_AVOID] == 0.0
    aim = vals[0, K.IV_AIM]
    assert np.mod(0.0 - aim + math.pi, 2 * math.pi) - math.pi > 0.0          # on starboard: gybed

    def cpa(h):
        return closest_approach(x[0, 0], x[0, 1], 3.0 * math.sin(h), 3.0 * math.cos(h),
                                x[1, 0], x[1, 1], 3.0 * math.sin(x[1, 2]), 3.0 * math.cos(x[1, 2]))[1]
    assert cpa(aim) > cpa(math.radians(175.0))


def test_a_boat_near_a_tacking_boat_clears_both_its_new_tack_and_its_present_track():
    """Boat 0 is in a tack, head to wind at 2 m/s, turning onto starboard (as a slow tack from a reach
    lingers); boat 1 on starboard at 3.5 m/s, 40 m to its east, would cross its present track 0.2 m off in
    12 s. Predicted only on its new tack, close-hauled to the north-west, boat 0 looked clear and boat 1
    held on (the both-tacks-70m contact of benchmarks/fleet_collisions.py). Now boat 1 keeps clear, on a
    course that passes both the tacking boat's new tack and its present track; the mirror image on the
    other tack gives the mirrored answer."""
    def run(sgn):
        x = np.zeros((2, 8))
        x[0, [2, 4, 7]] = 0.0, 2.0, -0.15 * sgn
        x[1, [0, 1, 2, 4]] = 40.0 * sgn, 10.0, sgn * math.radians(290.0), 3.5
        code, part, vals = _detect_two(x, tacking=(True, False))
        return x, code, part, vals

    x, code, part, vals = run(1.0)
    assert code[1] == K.IA_GIVE_WAY and part[1] == 0
    aim = vals[1, K.IV_AIM]
    h_new = -math.radians(45.0)                 # the new tack, close-hauled (BEAT_TWA)
    for vx0, vy0 in ((0.0, 2.0), (2.0 * math.sin(h_new), 2.0 * math.cos(h_new))):
        _, d_on = closest_approach(x[1, 0], x[1, 1], 3.5 * math.sin(x[1, 2]), 3.5 * math.cos(x[1, 2]), 0, 0, vx0, vy0)
        _, d_aim = closest_approach(x[1, 0], x[1, 1], 3.5 * math.sin(aim), 3.5 * math.cos(aim), 0, 0, vx0, vy0)
        assert d_aim > 0.75 * 25.0 and d_aim > d_on
    _, code_m, part_m, vals_m = run(-1.0)
    assert code_m[1] == K.IA_GIVE_WAY and part_m[1] == 0
    assert abs(np.mod(vals_m[1, K.IV_AIM] + aim + math.pi, 2 * math.pi) - math.pi) < 1e-9


def test_a_tacking_boat_is_predicted_on_the_tack_of_its_target_heading():
    """A boat ending a tack onto starboard (wind from the north) overshot to 300 deg and heads back up to its
    target, 315 deg: it turns clockwise, the way a tack onto port turns. Predicted from its yaw rate it was
    on port, close-hauled at 45 deg, sailing away from the boats its real course crosses (found tracing a
    windward-mark contact of benchmarks/fleet_traffic.py); from its target heading it is on starboard, at
    315 deg. Without a target the yaw rate still decides; the mirror image gives the mirrored answer."""
    from racelab.sim.interact import BEAT_TWA, _tack_velocity
    for sgn in (1.0, -1.0):
        x = np.zeros((1, 8))
        x[0, [2, 4, 7]] = sgn * math.radians(-60.0), 3.0, sgn * 0.1
        v0 = 3.0 * math.sin(x[0, 2]), 3.0 * math.cos(x[0, 2])            # its present velocity
        ve, vn = _tack_velocity(x, 0, 0.0, sgn * math.radians(-45.0), *v0)
        assert ve == pytest.approx(3.0 * math.sin(-sgn * BEAT_TWA)) and vn == pytest.approx(3.0 * math.cos(BEAT_TWA))
        ve, vn = _tack_velocity(x, 0, 0.0, math.nan, *v0)              # no target: the way it turns
        assert ve == pytest.approx(3.0 * math.sin(sgn * BEAT_TWA)) and vn == pytest.approx(3.0 * math.cos(BEAT_TWA))
        x[0, 7] = 0.0                                                   # neither: its present velocity
        ve, vn = _tack_velocity(x, 0, 0.0, math.nan, *v0)
        assert (ve, vn) == pytest.approx((3.0 * math.sin(x[0, 2]), 3.0 * math.cos(x[0, 2])))


def test_course_prefs_give_a_tacking_boat_its_target_and_a_ducking_boat_its_course_back():
    """The course each boat is about to sail, for the interaction detection: the helm's target heading of a
    boat in a tack (set at the tack's start), the course a ducking boat comes back to (its |TWA| when the
    duck began, on its present tack), NaN for a boat sailing on."""
    fs, is_ = np.full((3, K.NFS), np.nan), np.zeros((3, K.NIS), np.int64)
    x = np.zeros((3, 8))
    x[:, 2] = math.radians(330.0)                                       # all on starboard, wind from the north
    is_[0, K.IS_MODE], fs[0, K.FS_M_HT] = K.M_TACK_PID, math.radians(45.0)
    is_[1, K.IS_N_STATE], fs[1, K.FS_D_TWA] = K.N_DUCK, math.radians(120.0)
    out = np.empty(3)
    K.course_prefs(fs, is_, x, np.zeros(3), out)
    assert out[0] == pytest.approx(math.radians(45.0))
    assert np.mod(out[1], 2 * math.pi) == pytest.approx(math.radians(240.0))    # TWA 120 deg on starboard
    assert math.isnan(out[2])


def test_two_boats_converging_slowly_keep_no_passing_side():
    """Boat 0 runs on port (178 deg, 3.5 m/s), boat 1 on starboard 15 m abeam to its east, converging at
    10 deg and slower (3.3 m/s): they close at 0.7 m/s, with no crossing to pass ahead or astern of. Boat 0
    keeps clear; its memory (a previous aim of 178 deg) does not hold it to that aim's "passing side",
    which flips as either boat turns: its course is the one it would choose afresh (gybing away)."""
    x = np.zeros((2, 8))
    x[0, [2, 4]] = math.radians(178.0), 3.5
    x[1, [0, 2, 4]] = 15.0, math.radians(188.0), 3.3
    code0, _, vals0 = _detect_two(x)
    assert code0[0] == K.IA_GIVE_WAY
    fresh = vals0[0, K.IV_AIM]
    assert np.mod(0.0 - fresh + math.pi, 2 * math.pi) - math.pi > 0.0           # gybed away: on starboard
    vals = np.zeros((2, K.NIV))
    vals[0, K.IV_AIM] = math.radians(178.0)
    before = (np.array([K.IA_GIVE_WAY, K.IA_STAND_ON]), np.array([1, 0]), vals)
    code, part, vals1 = _detect_two(x, duck_state=(K.N_DUCK, 0), pref=(math.radians(178.0), math.nan),
                                    before=before)
    assert code[0] == K.IA_GIVE_WAY and part[0] == 1
    assert vals1[0, K.IV_AIM] == fresh
