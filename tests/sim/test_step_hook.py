"""The engines' ``on_step`` hook: 5-argument hooks as before; a hook that declares ``wind`` gets the
step's wind at every boat (:class:`racelab.sim.loop.StepWind`), equal to the log's row, read-only."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from racelab.sim.loop import StepWind, hook_takes_wind, step_hook
from racelab.sim.run import run
from racelab.sim.scenario import load_scenario


def _short(t_max=6.0):
    return dataclasses.replace(load_scenario("test_case_1"), t_max=t_max)    # 3 boats, interactions on


def _five(t, step, x, c, ev):
    return None


def _wind(t, step, x, c, ev, wind=None):
    return None


def _kw_only(t, step, x, c, ev, *, wind):
    return None


def _kwargs(*a, **kw):
    return None


class _Method:
    def __call__(self, t, step, x, c, ev, wind=None):
        return None


@pytest.mark.parametrize("hook, takes", [
    (_five, False), (_wind, True), (_kw_only, True), (_kwargs, True), (lambda *a: False, False),
    (_Method(), True), (print, False),
])
def test_which_hooks_take_the_wind(hook, takes):
    assert hook_takes_wind(hook) is takes


def test_step_hook_is_idempotent_and_keeps_none():
    assert step_hook(None) is None
    h = step_hook(_five)
    assert step_hook(h) is h


@pytest.mark.parametrize("engine", ["fleet", "reference"])
def test_an_old_five_argument_hook_still_works(engine):
    seen = []

    def hook(t, step, x, controls, new_events):
        seen.append((t, step, x.shape, len(new_events)))

    res = run(_short(), engine=engine, on_step=hook)
    assert [s[1] for s in seen] == list(range(len(res.log.t)))
    assert all(s[2] == (3, 8) for s in seen)
    np.testing.assert_allclose([s[0] for s in seen], res.log.t)


@pytest.mark.parametrize("engine", ["fleet", "reference"])
def test_a_wind_hook_gets_every_boats_wind_equal_to_the_log(engine):
    got = []

    def hook(t, step, x, controls, new_events, **kw):
        w = kw["wind"]
        assert isinstance(w, StepWind) and all(not a.flags.writeable for a in w)
        with pytest.raises(ValueError):
            w.tws[0] = 0.0                   # the engine's buffer is not the hook's to change
        got.append(StepWind(*(np.array(a) for a in w)))      # copies: the engine reuses its buffers

    res = run(_short(), engine=engine, on_step=hook)
    lg = res.log
    assert len(got) == len(lg.t)
    for q in StepWind._fields:
        np.testing.assert_array_equal(np.stack([getattr(w, q) for w in got]), getattr(lg, q), err_msg=q)


@pytest.mark.parametrize("engine", ["fleet", "reference"])
def test_the_wind_hook_does_not_change_the_race_and_can_stop_it(engine):
    ref = run(_short(), engine=engine)
    with_hook = run(_short(), engine=engine, on_step=lambda t, step, x, c, ev, wind: None)
    np.testing.assert_array_equal(with_hook.log.states, ref.log.states)
    stopped = run(_short(), engine=engine, on_step=lambda t, step, x, c, ev, wind: step == 5)
    assert stopped.log.aborted == "stopped by the caller" and len(stopped.log.t) == 6
