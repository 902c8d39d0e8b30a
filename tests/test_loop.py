"""The closed loop: rates on one clock, outcomes, metrics, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim3d.cities.generate import generate_city
from sim3d.cities.spec import city_spec_from_mapping
from sim3d.config.scenario import Scenario, override
from sim3d.controllers.logic import LogicMode
from sim3d.loop import MODES, fly, seed_streams
from sim3d.outcome import Outcome
from sim3d.output.recorder import MemoryRecorder
from sim3d.state import AircraftState, sample_of

# A 600 x 300 m map with one 40 m tall slab across the way north at north 300..320 m.
_SLAB_CITY = {
    "name": "slab",
    "layout": "explicit",
    "extent_east_m": 300.0,
    "extent_north_m": 600.0,
    "walls": {"enabled": False},
    "building": [
        {"footprint_en_m": [[50, 300], [250, 300], [250, 320], [50, 320]], "height_m": 40.0}
    ],  # a slab across the map, east 50..250 m
    "mission": {
        "start_north_m": 50.0,
        "start_east_m": 150.0,
        "altitude_m": 25.0,
        "heading_deg": 0.0,
        "waypoints": [[250.0, 150.0]],
    },
}


def _city(**mission):
    data = dict(_SLAB_CITY, mission={**_SLAB_CITY["mission"], **mission})
    return generate_city(city_spec_from_mapping(data, "test"))


def _scenario(**keys) -> Scenario:
    s = Scenario()
    for key, value in keys.items():
        s = override(s, key.replace("__", "."), value, "test")
    return s


def test_reaches_a_waypoint_in_the_open():
    flight = fly(_scenario(), city=_city())
    assert flight.result.outcome is Outcome.REACHED
    m = flight.result.metrics
    assert m.waypoints_reached == 1
    assert m.goal_distance_m <= 20.0  # the acceptance radius
    # About 200 m at 10 m/s, less the acceptance radius.
    assert 15.0 < m.time_s < 25.0
    assert m.path_length_m == pytest.approx(
        np.sum(
            np.linalg.norm(
                np.diff(np.vstack([[50.0, 150.0, -25.0], flight.pos_ned_m]), axis=0), axis=1
            )
        ),
        rel=0.02,
    )
    # The slab's south face is at north 300 m; the waypoint is accepted 20 m short of 250 m.
    assert m.min_clearance_m == pytest.approx(300.0 - flight.pos_ned_m[-1, 0], abs=0.5)
    # Every tick is in exactly one mode.
    assert sum(m.mode_time_s.values()) == pytest.approx(m.time_s, abs=0.05)
    assert m.mode_time_s["autopilot"] > 0.5 * m.time_s


def test_flying_into_a_slab_without_avoidance_is_a_collision():
    flight = fly(
        _scenario(controller__avoidance_pid__kp=0.0, controller__rate_weight_s=0.0),
        city=_city(waypoints=[[500.0, 150.0]]),
    )
    assert flight.result.outcome is Outcome.COLLISION
    assert flight.result.metrics.collided_with == "building"
    # The sphere (0.71 m) touched the slab's south face at north 300 m.
    assert flight.pos_ned_m[-1, 0] == pytest.approx(300.0 - 0.71, abs=0.3)
    assert flight.result.metrics.min_clearance_m <= 0.71


class _SampledClearance(MemoryRecorder):
    clearance_range_m = 30.0
    clearance_every_ticks = 4


def test_the_recorder_gets_the_clearance_on_its_ticks_exact_to_its_range():
    """Straight at the slab: on every 4th tick (the first included) the clearance is the
    distance to its south face when within 30 m (farther: that, or inf for a gap); NaN on the
    ticks between; the contact tick's clearance is sent whatever its place."""
    rec = _SampledClearance()
    flight = fly(
        _scenario(controller__avoidance_pid__kp=0.0, controller__rate_weight_s=0.0),
        city=_city(waypoints=[[500.0, 150.0]]),
        recorder=rec,
    )
    assert flight.result.outcome is Outcome.COLLISION
    clearance = np.array(rec.clearances_m)
    north = np.array([s.pos_ned_m[0] for s in rec.states])
    last = len(clearance) - 1
    for i, (c, n) in enumerate(zip(clearance, north, strict=True)):
        if i % 4 and i != last:
            assert math.isnan(c), i
        elif 300.0 - n <= 30.0:
            assert c == pytest.approx(300.0 - n, abs=0.05), i
        else:  # beyond the range: a gap, or exact where the loop's own search reached
            assert c == math.inf or c == pytest.approx(300.0 - n, abs=0.05), i
    assert np.sum(np.isfinite(clearance)) >= 30 // 0.2 // 4 - 1  # the last 30 m were sampled
    assert last % 4 and clearance[-1] <= 0.71  # the contact, off the 4-tick grid


@pytest.mark.parametrize("control_hz", [2.0, 5.0, 10.0, 50.0])
def test_a_slab_is_a_collision_at_every_control_rate(control_hz):
    """The aircraft cannot tunnel: at 5 Hz a tick is 2 m, at 2 Hz 5 m, and a per-tick test of
    the end point let ticks that ended deep inside the 20 m slab fly on to REACHED. Several
    start offsets put the tick ends at different depths; every flight touches the south face."""
    for offset_m in (0.0, 0.37, 1.3, 2.9):
        flight = fly(
            _scenario(
                controller__avoidance_pid__kp=0.0,
                controller__rate_weight_s=0.0,
                rates__control_hz=control_hz,
            ),
            city=_city(start_north_m=50.0 + offset_m, waypoints=[[500.0, 150.0]]),
        )
        assert flight.result.outcome is Outcome.COLLISION, (offset_m, flight.result.outcome)
        assert flight.result.metrics.collided_with == "building"
        # Ended where the sphere touched the face (within a 200 Hz step), never inside.
        assert flight.pos_ned_m[-1, 0] == pytest.approx(300.0 - 0.71, abs=0.06), offset_m
        assert flight.result.metrics.min_clearance_m <= 0.71


def test_time_limit_ends_in_timeout():
    flight = fly(_scenario(mission__time_limit_s=5.0), city=_city())
    assert flight.result.outcome is Outcome.TIMEOUT
    assert flight.result.metrics.time_s == pytest.approx(5.0, abs=0.021)


def test_rates_share_one_clock():
    rec = MemoryRecorder()
    fly(_scenario(mission__time_limit_s=2.0), city=_city(), recorder=rec)
    ticks = np.array([s.time_s for s in rec.states])
    np.testing.assert_allclose(np.diff(ticks), 0.02, atol=1e-9)  # 50 Hz control
    pulses = np.concatenate([scan.time_s for scan in rec.scans])
    np.testing.assert_allclose(np.diff(pulses), 0.002, atol=1e-9)  # 500 Hz, none lost
    assert len(pulses) == round(ticks[-1] * 500)
    assert all(len(scan.time_s) == 10 for scan in rec.scans)


def test_pulses_see_interpolated_poses():
    """Between two flight-model steps a pulse's beam origin lies between theirs."""
    rec = MemoryRecorder()
    fly(_scenario(mission__time_limit_s=1.0), city=_city(), recorder=rec)
    origins_n = np.concatenate([scan.beam_origin_ned_m[:, 0, 0] for scan in rec.scans])
    assert np.all(np.diff(origins_n) > 0.0)  # flying north: strictly increasing
    np.testing.assert_allclose(np.diff(origins_n), 10.0 * 0.002, rtol=0.05)


def test_avoids_a_slab_the_left_beam_sees():
    """Flying north 12 m east of a slab's east end, the left beam sees it within D_safe: the
    law turns away (an avoidance mode is active) and flies past it to the waypoint."""
    flight = fly(
        _scenario(controller_preset="paper"),
        city=_city(start_east_m=262.0, waypoints=[[450.0, 262.0]]),
    )
    assert flight.result.outcome is Outcome.REACHED, flight.result.metrics
    modes = {MODES[i] for i in flight.mode}
    assert modes - {LogicMode.AUTOPILOT}  # an avoidance mode was active
    assert flight.result.metrics.min_clearance_m > 5.0


def test_the_random_streams_follow_the_root_seed():
    """Same root seed, same noise; another root seed, other noise, in every named stream (a
    stream that ignored the root would pass every determinism test and still be one stream
    for every mission of a sweep)."""
    one, again, two = seed_streams(1), seed_streams(1), seed_streams(2)
    assert set(one) == {"sensor", "wind", "faults"}
    draws = {name: one[name].random(4) for name in one}
    for name, draw in draws.items():
        np.testing.assert_array_equal(draw, again[name].random(4))
        assert not np.array_equal(draw, two[name].random(4)), name
    assert not np.array_equal(draws["sensor"], draws["wind"])  # the streams are distinct

    def ground_ranges(seed):  # the tilted beams see the street: noisy returns every pulse
        # An explicit city: the same geometry whatever its seed, which is the flight's root.
        city = generate_city(city_spec_from_mapping(_SLAB_CITY, "test"), seed)
        rec = MemoryRecorder()
        fly(_scenario(mission__time_limit_s=1.0), city=city, recorder=rec)
        return np.concatenate([scan.range_m for scan in rec.scans])

    first = ground_ranges(11)
    assert np.isfinite(first).mean() > 0.5
    np.testing.assert_array_equal(first, ground_ranges(11))
    assert not np.array_equal(first, ground_ranges(12), equal_nan=True)


def test_same_scenario_gives_identical_flights():
    s = _scenario(mission__time_limit_s=30.0)
    a = fly(s, city=_city(waypoints=[[500.0, 150.0]]))
    b = fly(s, city=_city(waypoints=[[500.0, 150.0]]))
    for name in ("time_s", "pos_ned_m", "rpy_rad", "roll_cmd_rad", "mode"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.result == b.result


class _StubFDM:
    """A flight model that flies north and then does what `fail` says."""

    min_airspeed_mps = 1.0

    def __init__(self, fail: str, dt_s: float = 1 / 200):
        self.dt_s, self.fail, self.t = dt_s, fail, 0.0

    def reset(self, start):
        self.pos = np.array([start.north_m, start.east_m, -start.altitude_m])
        return self.state()

    def set_bank_limit(self, _):
        pass

    def sample(self):
        return sample_of(self.state())

    def state_of(self, sample):
        return sample.record

    def command(self, **_):
        pass

    def step(self, n=1):
        for _ in range(n):
            self.t += self.dt_s
            self.pos = (
                self.pos + np.array([10.0, 0.0, 5.0 if self.fail == "sink" else 0.0]) * self.dt_s
            )

    def state(self):
        bad = self.fail == "nan" and self.t > 1.0
        return AircraftState(
            time_s=self.t,
            pos_ned_m=self.pos.copy(),
            vel_ned_mps=np.array([10.0, 0.0, 0.0]),
            roll_rad=math.nan if bad else 0.0,
            pitch_rad=0.0,
            yaw_rad=0.0,
            rates_body_radps=np.zeros(3),
            airspeed_mps=10.0,
            height_agl_m=-self.pos[2],
        )


def test_sinking_into_the_ground_is_ground():
    flight = fly(_scenario(), city=_city(), fdm=_StubFDM("sink"))
    assert flight.result.outcome is Outcome.GROUND
    assert flight.result.metrics.collided_with == "ground"
    # Struck at the aircraft's size (its 0.71 m sphere touches z = 0), within one 200 Hz step
    # of 2.5 cm of sinking; not when its centre reaches the ground.
    assert 0.71 - 0.026 < -flight.pos_ned_m[-1, 2] <= 0.71


def test_non_finite_state_is_diverged():
    flight = fly(_scenario(), city=_city(), fdm=_StubFDM("nan"))
    assert flight.result.outcome is Outcome.DIVERGED
    assert flight.result.metrics.time_s == pytest.approx(1.0, abs=0.03)


def test_interrupt_ends_cleanly_with_what_was_flown():
    def stop(time_s, *_):
        if time_s > 1.0:
            raise KeyboardInterrupt

    rec = MemoryRecorder()
    flight = fly(_scenario(), city=_city(), recorder=rec, progress=stop)
    assert flight.result.outcome is Outcome.INTERRUPTED
    assert rec.result is flight.result  # the recorder was told the end
    assert 1.0 < flight.result.metrics.time_s < 1.1


def test_outcomes_have_distinct_exit_codes():
    codes = [o.exit_code for o in Outcome]
    assert len(set(codes)) == len(codes)
    assert Outcome.REACHED.exit_code == 0


def test_summary_json_has_the_promised_keys():
    flight = fly(_scenario(mission__time_limit_s=3.0), city=_city())
    d = flight.result.to_json_dict()
    for key in ("outcome", "time_s", "path_length_m", "min_clearance_m", "goal_distance_m"):
        assert key in d
    assert d["outcome"] == "timeout"
    assert d["time_s"] == round(flight.result.metrics.time_s, 6) == 3.0  # rounded: no noise
    # The preset and flight model actually flown, as resolved (never "None").
    assert (d["controller_preset"], d["flight_model"]) == ("robust_room", "jsbsim")
    paper = fly(_scenario(controller_preset="paper", aircraft__fdm="kinematic",
                          mission__time_limit_s=1.0), city=_city())  # fmt: skip
    assert paper.result.to_json_dict()["controller_preset"] == "paper"
    assert paper.result.to_json_dict()["flight_model"] == "kinematic"
