"""The compiled wind (racelab.wind.compiled) gives WindField.sample's numbers bit for bit."""

import math

import numpy as np
import pytest

from racelab.wind.compiled import compile_winds, sample_compiled
from racelab.wind.models import (OUNoise, Oscillation, RealisedNoise, RecordedSeries, Travel, Trend, WindField,
                                 paper_test_case_wind)


def _fields():
    rng = np.random.default_rng(3)
    osc = (Oscillation(quantity="tws", amplitude=0.5, period=320.0, phase=0.3),
           Oscillation(quantity="twd", amplitude=math.radians(15.0), period=320.0))
    noise = WindField(tws=6.0, twd=0.1, components=(OUNoise(quantity="tws", std=0.4, correlation_time=60.0),
                                                    OUNoise(quantity="twd", std=0.1, correlation_time=90.0),
                                                    Trend(quantity="twd", rate=-1e-4)))
    t = np.linspace(0.0, 900.0, 31)
    series = RecordedSeries(time=t, tws=5.0 + np.sin(t / 50.0), twd=np.mod(6.2 + 0.2 * np.cos(t / 70.0), 2 * np.pi))
    return {
        "steady": WindField(tws=5.0, twd=0.0),
        "oscillating": WindField(tws=5.0, twd=6.2, components=osc),
        "trend": WindField(tws=4.0, twd=3.0, components=(Trend(quantity="tws", rate=0.001),
                                                         Trend(quantity="twd", rate=0.002)) + osc),
        "noise": noise.realise(rng, t_end=1000.0, dt=1.0),
        "noise_travel": WindField(tws=6.0, twd=0.5, components=noise.components, travel=Travel()).realise(
            rng, t_end=1000.0, dt=1.0, extent=3000.0),
        "series": WindField(tws=series.mean_tws, twd=series.mean_twd, components=(series,)),
        "series_travel": WindField(tws=series.mean_tws, twd=series.mean_twd, components=(series, osc[1]),
                                   travel=Travel(speed=4.0, x0=10.0, y0=-5.0)),
        "table": WindField(tws=3.0, twd=1.0, components=(RealisedNoise(quantity="tws", t_start=-10.0, dt=2.5,
                                                                        values=rng.normal(0, 2.0, 300)),)),
        "paper": paper_test_case_wind(),
    }


@pytest.mark.parametrize("name", list(_fields()))
def test_compiled_wind_equals_sample_bit_for_bit(name):
    w = _fields()[name]
    prog = compile_winds([WindField(tws=1.0, twd=0.0), w])      # as group 1 of a program
    rng = np.random.default_rng(0)
    t = np.concatenate([np.arange(0.0, 1200.0, 0.2), [-50.0, 0.0, 900.0, 2000.0]])
    x = rng.uniform(-3000.0, 3000.0, t.size)
    y = rng.uniform(-3000.0, 3000.0, t.size)
    ref_tws, ref_twd = w.sample(t, x, y)
    tws, twd = sample_compiled(prog, 1, t, x, y)
    np.testing.assert_array_equal(tws, ref_tws)
    np.testing.assert_array_equal(twd, ref_twd)
    # one time for a fleet (the engine's call), and the scalar path of a uniform field
    for tk in (0.0, 37.4, 600.2):
        a, b = w.sample(tk, x[:7], y[:7])
        c, d = sample_compiled(prog, 1, tk, x[:7], y[:7])
        np.testing.assert_array_equal(c, a)
        np.testing.assert_array_equal(d, b)


def test_clipping_and_wrap_as_the_model():
    w = WindField(tws=0.5, twd=0.05, components=(Oscillation(quantity="tws", amplitude=0.5, period=10.0),
                                                 Trend(quantity="tws", rate=-0.01),
                                                 Oscillation(quantity="twd", amplitude=0.3, period=7.0)))
    prog = compile_winds([w])
    t = np.arange(0.0, 100.0, 0.05)
    tws, twd = sample_compiled(prog, 0, t, 0.0, 0.0)
    a, b = w.sample(t, 0.0, 0.0)
    assert (tws == 0.0).any() and (twd > math.pi).any()        # both the clip and the wrap were exercised
    np.testing.assert_array_equal(tws, a)
    np.testing.assert_array_equal(twd, b)
    assert ((twd >= 0.0) & (twd < 2 * math.pi)).all()


def test_not_compilable():
    class Custom:
        def sample(self, t, x, y):
            return np.full(np.shape(x), 5.0), np.zeros(np.shape(x))

    assert compile_winds([Custom()]) is None
    noisy = WindField(tws=5.0, twd=0.0, components=(OUNoise(quantity="tws", std=0.3, correlation_time=30.0),))
    assert compile_winds([noisy]) is None            # noise not drawn yet
