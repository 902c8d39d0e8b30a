"""The per-beam range filter: spikes, steps, no-returns, dropouts, filterpy parity and traps."""

from __future__ import annotations

import math

import numpy as np
import pytest
from filterpy.kalman import KalmanFilter

from sim3d.controllers.config import FilterConfig
from sim3d.controllers.filters import FilterpyKalmanCore, RangeFilter, RawRange

DT = 0.002  # 500 Hz pulses (MRL100, paper Table 1)
CFG = FilterConfig()


def feed_series(f, z, t0=0.0):
    """Feed pulses one by one; return the filtered range after each."""
    out = []
    for i, zi in enumerate(z):
        f.feed([t0 + i * DT], [float(zi)])
        out.append(f.range_m)
    return np.array(out)


def noisy(level, n, seed=0):
    return level + np.random.default_rng(seed).normal(0.0, 0.1, n)


@pytest.mark.parametrize("kind", ["kalman", "lowpass"])
@pytest.mark.parametrize("spike_len", [1, 2, 3])
def test_pole_spikes_against_a_wall_are_rejected(kind, spike_len):
    z = noisy(60.0, 600)
    for start in (200, 300, 400):  # a spike train: three poles at 8 m
        z[start : start + spike_len] = 8.0
    out = feed_series(RangeFilter(FilterConfig(kind=kind)), z)
    assert np.all(np.abs(out[100:] - 60.0) < 0.5)


def test_pole_spikes_against_open_sky_are_rejected():
    z = np.full(600, np.nan)
    for start in (100, 250, 400):
        z[start : start + 3] = 8.0
    out = feed_series(RangeFilter(CFG), z)
    assert np.all(out == math.inf)


@pytest.mark.parametrize("kind", ["kalman", "lowpass"])
@pytest.mark.parametrize(("before", "after"), [(100.0, 40.0), (40.0, 100.0)])
def test_wall_step_is_followed_within_confirm_pulses(kind, before, after):
    # Stated bound: a true step is followed within confirm_pulses (8) pulses, 16 ms at 500 Hz.
    z = noisy(before, 400)
    z[200:] += after - before
    out = feed_series(RangeFilter(FilterConfig(kind=kind)), z)
    n = CFG.confirm_pulses
    assert np.all(np.abs(out[200 : 200 + n - 1] - before) < 1.0)  # not before confirmation
    assert np.all(np.abs(out[200 + n - 1 :] - after) < 1.0)


def test_new_wall_after_open_sky_is_acquired_within_confirm_pulses():
    z = np.concatenate([np.full(100, np.nan), noisy(45.0, 100)])
    out = feed_series(RangeFilter(CFG), z)
    assert np.all(out[: 100 + CFG.confirm_pulses - 1] == math.inf)
    assert np.all(np.abs(out[100 + CFG.confirm_pulses - 1 :] - 45.0) < 1.0)


def test_no_returns_coast_then_mean_no_obstacle():
    f = RangeFilter(CFG)
    feed_series(f, noisy(50.0, 100))
    t = 100 * DT
    n_coast = int(CFG.coast_timeout_s / DT)
    for i in range(n_coast - 1):
        f.feed([t + i * DT], [math.nan])
    assert abs(f.range_m - 50.0) < 1.0  # predict only, still tracking
    assert math.isnan(f.last_raw_m)
    for i in range(n_coast - 1, n_coast + 5):
        f.feed([t + i * DT], [math.nan])
    assert f.range_m == math.inf and f.rate_mps == 0.0


def test_dropout_without_pulses_times_out_through_coast_to():
    f = RangeFilter(CFG)
    feed_series(f, noisy(50.0, 100))
    f.coast_to(99 * DT + 0.5 * CFG.coast_timeout_s)
    assert f.tracking
    f.coast_to(99 * DT + 1.5 * CFG.coast_timeout_s)
    assert f.range_m == math.inf


def test_rate_of_a_closing_wall_is_estimated():
    n = 1000
    t = np.arange(n) * DT
    z = noisy(80.0, n) - 9.4 * t
    f = RangeFilter(CFG)
    rates = []
    for ti, zi in zip(t, z, strict=True):
        f.feed([ti], [zi])
        rates.append(f.rate_mps)
    rates = np.array(rates[300:])
    assert abs(rates.mean() + 9.4) < 0.2
    assert rates.std() < 1.0


def test_dropout_between_pulses_predicts_with_the_rate():
    f = RangeFilter(CFG)
    t = np.arange(500) * DT
    for ti in t:
        f.feed([ti], [80.0 - 10.0 * ti])
    f.feed([t[-1] + 0.05], [80.0 - 10.0 * (t[-1] + 0.05)])  # 50 ms gap, then on the line
    assert abs(f.range_m - (80.0 - 10.0 * (t[-1] + 0.05))) < 0.05


@pytest.mark.parametrize("kind", ["kalman", "lowpass"])
def test_batch_feed_equals_pulse_by_pulse(kind):
    rng = np.random.default_rng(3)
    z = noisy(60.0, 300)
    z[rng.random(300) < 0.2] = np.nan
    t = np.arange(300) * DT
    a, b = RangeFilter(FilterConfig(kind=kind)), RangeFilter(FilterConfig(kind=kind))
    a.feed(t.tolist(), z.tolist())
    for ti, zi in zip(t, z, strict=True):
        b.feed([ti], [zi])
    assert (a.range_m, a.rate_mps) == (b.range_m, b.rate_mps)


def test_time_going_backwards_raises():
    f = RangeFilter(CFG)
    f.feed([1.0], [10.0])
    with pytest.raises(ValueError, match="precedes"):
        f.feed([0.5], [10.0])


def test_closed_form_equals_filterpy_reference():
    rng = np.random.default_rng(7)
    n = 2000
    t = np.cumsum(rng.uniform(0.5, 1.5, n) * DT)
    z = np.where(np.arange(n) < 1000, 90.0, 35.0) - 5.0 * t + rng.normal(0, 0.1, n)
    z[rng.random(n) < 0.1] = np.nan
    z[rng.random(n) < 0.02] = 7.0  # spikes
    fast = RangeFilter(FilterConfig(implementation="closed_form"))
    ref = RangeFilter(FilterConfig(implementation="filterpy"))
    for i in range(0, n, 10):
        fast.feed(t[i : i + 10].tolist(), z[i : i + 10].tolist())
        ref.feed(t[i : i + 10].tolist(), z[i : i + 10].tolist())
        assert fast.tracking == ref.tracking
        if fast.tracking:
            assert fast.range_m == pytest.approx(ref.range_m, rel=1e-9)
            assert fast.rate_mps == pytest.approx(ref.rate_mps, rel=1e-6, abs=1e-9)
    assert ref._core.filter.x.shape == (2, 1)


def test_filterpy_shape_trap_is_real_and_avoided():
    # The trap: a 1-D state updated with a column z and an explicit H broadcasts to (2, 2).
    kf = KalmanFilter(dim_x=2, dim_z=1)
    kf.x = np.array([10.0, 0.0])
    kf.H = np.array([[1.0, 0.0]])
    kf.predict()
    kf.update(np.array([[10.5]]), H=kf.H)
    assert kf.x.shape == (2, 2)
    # The reference core keeps a (2, 1) state and full 2x2 Q (a scalar Q would fill P).
    core = FilterpyKalmanCore(CFG)
    core.reset(10.0)
    for i in range(50):
        core.predict(DT)
        y, s = core.innovation(10.0 + 0.01 * i)
        core.update(y, s)
    kf = core.filter
    assert kf.x.shape == (2, 1) and kf.P.shape == (2, 2) and kf.R.shape == (1, 1)
    assert kf.P[0, 1] == pytest.approx(kf.P[1, 0]) and np.all(np.linalg.eigvalsh(kf.P) > 0)


def test_raw_range_passes_through_with_finite_difference_rate():
    f = RawRange()
    f.feed([0.0, 0.1], [50.0, 49.0])
    assert f.range_m == 49.0 and f.rate_mps == pytest.approx(-10.0)
    f.feed([0.2], [8.0])  # no gating: a spike passes
    assert f.range_m == 8.0
    f.feed([0.3], [math.nan])
    assert f.range_m == math.inf and f.rate_mps == 0.0
    f.feed([0.4], [30.0])
    assert f.range_m == 30.0 and f.rate_mps == 0.0
