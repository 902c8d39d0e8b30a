"""Fault injection: each fault's defined behaviour, its rate, the faults stream kept apart
from the sensor's, and the loop handing the faulty scan to the flight software."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim3d.config.scenario import Scenario, override
from sim3d.errors import ConfigError
from sim3d.loop import fly
from sim3d.output.recorder import MemoryRecorder
from sim3d.sensors.faults import BeamFaults, FaultConfig, FaultInjector, fault_injector
from sim3d.sensors.rangefinder import RangeScan
from sim3d.sensors.rangefinder_config import RangefinderConfig

SENSOR = RangefinderConfig()


def _scan(t0_s: float, ranges_m, rate_hz: float = 500.0) -> RangeScan:
    r = np.asarray(ranges_m, dtype=float).reshape(-1, 2)
    k = r.shape[0]
    return RangeScan(
        time_s=t0_s + np.arange(1, k + 1) / rate_hz,
        range_m=r,
        truth_range_m=r.copy(),
        truth_kind=np.zeros((k, 2), np.int8),
        return_kind=np.zeros((k, 2), np.int8),
        dropped=np.zeros((k, 2), bool),
        beam_origin_ned_m=np.zeros((k, 2, 3)),
        beam_axis_ned=np.zeros((k, 2, 3)),
    )


def _injector(seed: int = 0, **faults) -> FaultInjector:
    return FaultInjector(FaultConfig(**faults), SENSOR, np.random.default_rng(seed))


def _walls(k: int, left_m: float = 20.0, right_m: float = 40.0) -> np.ndarray:
    return np.column_stack([np.full(k, left_m), np.full(k, right_m)])


def test_no_faults_no_injector():
    assert FaultConfig().is_off
    assert fault_injector(FaultConfig(), SENSOR, np.random.default_rng(0)) is None
    assert fault_injector(FaultConfig(left=BeamFaults(bias_m=0.2)), SENSOR, None) is not None


def test_a_dead_beam_gives_no_return_from_its_time_on_and_the_other_is_untouched():
    inj = _injector(left=BeamFaults(dead_at_s=1.0))
    out = [inj.apply(_scan(t, _walls(10))) for t in np.arange(0.0, 2.0, 0.02)]
    t = np.concatenate([s.time_s for s in out])
    left = np.concatenate([s.range_m[:, 0] for s in out])
    right = np.concatenate([s.range_m[:, 1] for s in out])
    assert np.all(np.isnan(left[t >= 1.0])) and np.all(left[t < 1.0] == 20.0)
    assert np.all(right == 40.0)


def test_a_stuck_beam_repeats_its_last_return_across_ticks():
    inj = _injector(right=BeamFaults(stuck_at_s=0.1))
    ranges = _walls(10)
    ranges[:, 1] = np.linspace(40.0, 38.2, 10)
    first = inj.apply(_scan(0.0, ranges))  # pulses at 2..20 ms: not stuck yet
    np.testing.assert_array_equal(first.range_m, ranges)
    ranges[-3:, 1] = np.nan  # the last pulses before the fault had no return
    inj.apply(_scan(0.02, ranges))
    later = inj.apply(_scan(0.1, _walls(10, right_m=10.0)))  # a wall appears: the beam is stuck
    np.testing.assert_array_equal(later.range_m[:, 1], np.full(10, ranges[-4, 1]))
    np.testing.assert_array_equal(later.range_m[:, 0], 20.0)


def test_dropouts_come_at_their_rate_on_their_beam_only():
    inj = _injector(seed=3, left=BeamFaults(dropout_rate=0.3))
    out = [inj.apply(_scan(0.02 * i, _walls(10))) for i in range(2000)]
    left = np.concatenate([s.range_m[:, 0] for s in out])
    dropped = np.concatenate([s.dropped for s in out])
    assert np.mean(np.isnan(left)) == pytest.approx(0.3, abs=0.015)  # 20,000 pulses: 5 sigma
    np.testing.assert_array_equal(dropped[:, 0], np.isnan(left))
    assert not np.isnan(np.concatenate([s.range_m[:, 1] for s in out])).any()


def test_spikes_are_short_quantised_and_never_beyond_the_true_return():
    inj = _injector(seed=4, spike_rate=0.1, spike_min_m=2.0, spike_max_m=30.0)
    truth = _walls(10000, left_m=25.0, right_m=math.nan)
    out = inj.apply(_scan(0.0, truth))
    left, right = out.range_m[:, 0], out.range_m[:, 1]
    spiked_l, spiked_r = left != 25.0, np.isfinite(right)
    # A spike nearer than the wall shows (P = 0.1 x 23/28); one beyond it is hidden by it.
    assert np.mean(spiked_l) == pytest.approx(0.1 * 23.0 / 28.0, abs=0.01)
    assert np.mean(spiked_r) == pytest.approx(0.1, abs=0.01)  # open sky: every spike shows
    assert np.all((left[spiked_l] >= 2.0) & (left[spiked_l] < 25.0))
    assert np.all((right[spiked_r] >= 2.0) & (right[spiked_r] <= 30.0))
    np.testing.assert_allclose(right[spiked_r] / 0.2, np.rint(right[spiked_r] / 0.2), atol=1e-9)


def test_bias_shifts_every_return_and_no_return_stays_none():
    inj = _injector(left=BeamFaults(bias_m=-0.6), right=BeamFaults(bias_m=100.0))
    ranges = np.array([[20.0, 40.0], [np.nan, np.nan], [0.3, 1.0]])
    out = inj.apply(_scan(0.0, ranges)).range_m
    np.testing.assert_allclose(out[:, 0], [19.4, np.nan, SENSOR.min_range_m])
    np.testing.assert_allclose(out[:, 1], [140.0, np.nan, 101.0])


def test_draws_do_not_depend_on_what_the_beams_see():
    a = _injector(seed=7, left=BeamFaults(dropout_rate=0.5))
    b = _injector(seed=7, left=BeamFaults(dropout_rate=0.5))
    near = a.apply(_scan(0.0, _walls(50, 5.0, 5.0)))
    far = b.apply(_scan(0.0, _walls(50, math.nan, 90.0)))
    np.testing.assert_array_equal(near.dropped, far.dropped)


def test_attitude_noise_has_its_standard_deviation():
    inj = _injector(seed=5, roll_noise_std_deg=2.0, pitch_noise_std_deg=0.5)
    errors = np.array([inj.attitude(0.1, -0.05) for _ in range(20000)]) - [0.1, -0.05]
    np.testing.assert_allclose(np.degrees(errors.std(axis=0)), [2.0, 0.5], rtol=0.03)
    assert _injector(left=BeamFaults(bias_m=1.0)).attitude(0.1, 0.2) == (0.1, 0.2)


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("faults.spike_rate", 2.0, "faults.spike_rate = 2.0: expected in [0, 1]"),
        ("faults.left.dropout_rate", -0.1, "faults.left.dropout_rate = -0.1: expected a prob"),
        ("faults.right.dead_at_s", -1.0, "faults.right.dead_at_s = -1.0: expected a time >= 0"),
        ("faults.spike_max_m", 0.5, "faults.spike_max_m = 0.5: expected a range >= spike_min_m"),
        ("faults.roll_noise_std_deg", 90.0, "roll_noise_std_deg = 90.0: expected 0 to 45 deg"),
    ],
)
def test_bad_fault_values_name_the_key(key, value, message):
    with pytest.raises(ConfigError) as e:
        override(Scenario(), key, value, "test")
    assert message in str(e.value)


def test_the_loop_hands_the_faulty_scan_to_the_flight_software():
    def flight(**keys):
        s = override(Scenario(), "mission.time_limit_s", 4.0, "test")
        for k, v in keys.items():
            s = override(s, k, v, "test")
        rec = MemoryRecorder()
        fly(s, recorder=rec)
        return rec

    clean = flight()
    faulty = flight(**{"faults.right.dead_at_s": 2.0})
    before = [i for i, sc in enumerate(clean.scans) if sc.time_s.size and sc.time_s[-1] < 2.0]
    for i in before:  # the faults stream is not the sensor's: the same readings until then
        np.testing.assert_array_equal(clean.scans[i].range_m, faulty.scans[i].range_m)
    after = [sc for sc in faulty.scans if sc.time_s.size and sc.time_s[0] >= 2.0]
    assert after and all(np.isnan(sc.range_m[:, 1]).all() for sc in after)
    assert any(np.isfinite(sc.truth_range_m[:, 1]).any() for sc in after)  # the truth is kept
