"""The rangefinders' pan mount (hardware) and track sensing (the law that commands it)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from sim3d.cities.generate import generate_city
from sim3d.cities.spec import city_spec_from_mapping
from sim3d.config.scenario import Scenario, override
from sim3d.controllers.conditioning import RIGHT, body_hit_point
from sim3d.controllers.guidance import GuidanceLaw
from sim3d.controllers.laws import ROBUST_3D
from sim3d.loop import fly
from sim3d.output.recorder import MemoryRecorder
from sim3d.sensors.pan_mount import PanMount
from sim3d.sensors.rangefinder import Rangefinders
from sim3d.sensors.rangefinder_config import RangefinderConfig


def test_the_servo_slews_at_its_rate_and_stops_at_its_travel():
    mount = PanMount(limit_rad=math.radians(45.0), rate_radps=math.radians(300.0))
    mount.command(math.radians(90.0))  # beyond the travel: clipped to 45 deg
    assert mount.target_rad == pytest.approx(math.radians(45.0))
    angle = mount.advance(0.1)  # 0.1 s at 300 deg/s: 30 deg, not yet there
    assert math.degrees(angle) == pytest.approx(30.0)
    # Within the step the angle grows linearly from 0.
    np.testing.assert_allclose(np.degrees(mount.angles_at([0.05, 0.1])), [15.0, 30.0])
    angle = mount.advance(0.2)  # reaches 45 deg at 0.15 s, then holds
    assert math.degrees(angle) == pytest.approx(45.0)
    np.testing.assert_allclose(np.degrees(mount.angles_at([0.125, 0.15, 0.2])), [37.5, 45, 45])
    mount.command(math.nan)  # a bad command holds the angle
    assert math.degrees(mount.advance(0.3)) == pytest.approx(45.0)
    mount.command(math.radians(-45.0))
    assert math.degrees(mount.advance(0.4)) == pytest.approx(15.0)  # 30 deg back in 0.1 s


def test_a_never_commanded_mount_is_body_fixed():
    mount = PanMount(limit_rad=1.0, rate_radps=1.0)
    mount.command(0.0)
    mount.advance(0.02)
    assert not mount.moving
    mount.command(0.1)
    assert mount.moving


def test_panned_rays_turn_about_body_z_toward_the_right_wing():
    """Level, heading north, panned +30 deg: each beam's axis turns 30 deg toward east."""
    cfg = RangefinderConfig(alpha_deg=40.0, divergence_rays=1)
    sensor = Rangefinders(cfg, np.random.default_rng(0))
    pose = (np.array([0.002]), np.zeros((1, 3)), np.zeros((1, 3)))
    fixed = sensor.rays(*pose)
    panned = sensor.rays(*pose, np.array([math.radians(30.0)]))
    az = np.degrees(np.arctan2(panned.directions_ned[:, 1], panned.directions_ned[:, 0]))
    np.testing.assert_allclose(az, [-20.0 + 30.0, 20.0 + 30.0])
    np.testing.assert_array_equal(panned.origins_ned_m, fixed.origins_ned_m)  # same mount point
    # A zero pan is the body-fixed fan, bit for bit.
    zero = sensor.rays(*pose, np.zeros(1))
    np.testing.assert_array_equal(zero.directions_ned, fixed.directions_ned)


def test_eq2_hit_point_follows_the_pan():
    alpha = math.radians(40.0)
    x, y, z = body_hit_point(10.0, alpha, RIGHT, 0.0, math.radians(-20.0))
    # The right beam at +20 deg, panned -20 deg: straight ahead.
    assert (x, y, z) == pytest.approx((10.0, 0.0, 0.0), abs=1e-12)


def _pan_after(law, crab_deg: float, seconds: float) -> float:
    """The law's pan command (deg) after `seconds` of a steady crab: nose north, ground track
    `crab_deg` to the right."""
    c = math.radians(crab_deg)
    velocity = (10.0 * math.cos(c), 10.0 * math.sin(c), 0.0)
    args = (np.zeros(0), np.zeros((0, 2)), 0.0, 0.0, np.array([0.0, 0.0, -30.0]), 0.0, 30.0)
    out = None
    for _ in range(round(seconds / 0.02)):
        out = law.step(*args, 0.02, velocity)
    return math.degrees(out.pan_cmd_rad)


def _on_a_straight_track(**keys) -> GuidanceLaw:
    """A law with track sensing whose first tick saw no crab (the low-pass starts at 0)."""
    law = GuidanceLaw(override_config(track_sensing=True, **keys), [[1000.0, 0.0]])
    _pan_after(law, 0.0, 0.02)
    return law


def test_track_sensing_commands_a_steady_crab_angle():
    """A steady 30 deg crab that sets in (a crosswind): the pan command follows it through the
    1 s low-pass (63 % after 1 s; all of it after 8 s); without track sensing, nothing."""
    assert _pan_after(_on_a_straight_track(), 30.0, 8.0) == pytest.approx(30.0, abs=0.05)
    share = 1 - math.exp(-1)
    assert _pan_after(_on_a_straight_track(), 30.0, 1.0) == pytest.approx(30.0 * share, abs=0.6)
    assert _pan_after(_on_a_straight_track(), -30.0, 8.0) == pytest.approx(-30.0, abs=0.05)
    off = GuidanceLaw(override_config(track_sensing=False), [[1000.0, 0.0]])
    assert _pan_after(off, 30.0, 8.0) == 0.0


@pytest.mark.parametrize("crab_deg", [30.0, -30.0])
def test_a_flight_that_starts_crabbed_pans_to_its_crab_from_the_first_tick(crab_deg):
    """A mission that starts in wind, already tracking its course (the draw's crabbed start):
    the low-pass starts from the first course it is given, not from a calm 0, so the beams
    look along the track at once instead of along the nose for the first second or two."""
    law = GuidanceLaw(override_config(track_sensing=True), [[1000.0, 0.0]])
    assert _pan_after(law, crab_deg, 0.02) == pytest.approx(crab_deg, abs=1e-9)
    assert _pan_after(law, crab_deg, 1.0) == pytest.approx(crab_deg, abs=1e-9)


@pytest.mark.parametrize(("crab_deg", "pan_deg"), [(4.0, 0.0), (7.5, 3.75), (12.0, 12.0)])
def test_track_sensing_ignores_a_sideslip_sized_crab(crab_deg, pan_deg):
    """Below the 5 deg deadband the beams stay on the nose; faded in up to twice it."""
    law = GuidanceLaw(override_config(track_sensing=True), [[1000.0, 0.0]])
    assert _pan_after(law, crab_deg, 20.0) == pytest.approx(pan_deg, abs=0.01)


def test_a_crab_that_turns_through_180_degrees_pans_by_the_crab_not_a_turn_more():
    """A wind near the airspeed (grid_a wind run 34: 10 m/s from the south in a gust, the
    nose into it) can carry the course round through the tail. The low-passed crab follows
    the shorter way; back on a 12 deg crab the pan must be 12 deg, not 372 deg (which the
    mount would hold at its +45 deg travel limit, beams off the track)."""
    law = GuidanceLaw(override_config(track_sensing=True), [[1000.0, 0.0]])
    for crab_deg in range(0, 361, 2):  # the course walks once round, to the right
        _pan_after(law, float(crab_deg), 0.5)
    assert _pan_after(law, 12.0, 10.0) == pytest.approx(12.0, abs=0.05)


def test_a_winds_crab_is_followed_with_its_own_time_constant():
    """crab_tau_wind_s: once the low-passed crab is a wind's (beyond twice the 5 deg deadband),
    a change of crab (a turn in the wind, 30 -> 40 deg) is followed with its time constant
    (0.25 s: 63 % in 0.25 s) instead of the calm-air 1 s (22 % in 0.25 s). Below the deadband
    the 1 s low-pass is untouched, so calm air's sideslip stays off the beams."""
    for tau_s, share in ((0.25, 1 - math.exp(-1)), (1.0, 1 - math.exp(-0.25))):
        law = _on_a_straight_track(crab_tau_wind_s=tau_s)
        _pan_after(law, 30.0, 20.0)
        assert _pan_after(law, 40.0, 0.25) == pytest.approx(30.0 + 10.0 * share, abs=0.1)
    calm = _on_a_straight_track(crab_tau_wind_s=0.25)
    reference = _on_a_straight_track()
    assert _pan_after(calm, 8.0, 0.5) == _pan_after(reference, 8.0, 0.5) == 0.0
    assert calm._crab_rad == reference._crab_rad > math.radians(3.0)  # the same 1 s low-pass


def test_a_course_too_slow_to_know_brings_the_beams_back():
    law = GuidanceLaw(override_config(track_sensing=True), [[1000.0, 0.0]])
    _pan_after(law, 30.0, 8.0)
    args = (np.zeros(0), np.zeros((0, 2)), 0.0, 0.0, np.array([0.0, 0.0, -30.0]), 0.0, 30.0)
    assert law.step(*args, 0.02, (0.5, 0.5, 0.0)).pan_cmd_rad == 0.0


@pytest.mark.parametrize("roll_deg", [30.0, -30.0])
def test_the_turn_lead_pans_toward_the_lower_wing_by_the_turn_ahead(roll_deg):
    """Banked 30 deg at 10 m/s the coordinated turn is g tan(30 deg) / 10 = 0.566 rad/s; a
    0.5 s lead pans the V 16.2 deg into the turn (right wing down: toward the right); off, or
    wings level, nothing."""
    args = (np.zeros(0), np.zeros((0, 2)))
    pose = (np.array([0.0, 0.0, -30.0]), 0.0, 30.0, 0.02, (10.0, 0.0, 0.0))
    roll = math.radians(roll_deg)
    lead = GuidanceLaw(override_config(pan_turn_lead_s=0.5), [[1000.0, 0.0]])
    expected = 0.5 * 9.80665 * math.tan(roll) / 10.0
    assert lead.step(*args, roll, 0.0, *pose).pan_cmd_rad == pytest.approx(expected, rel=1e-12)
    assert math.degrees(expected) == pytest.approx(math.copysign(16.22, roll_deg), abs=0.01)
    assert lead.step(*args, 0.0, 0.0, *pose).pan_cmd_rad == 0.0
    off = GuidanceLaw(override_config(pan_turn_lead_s=0.0), [[1000.0, 0.0]])
    assert off.step(*args, roll, 0.0, *pose).pan_cmd_rad == 0.0


def override_config(**fields):
    return dataclasses.replace(ROBUST_3D, **fields)


_OPEN_FIELD = {
    "name": "open",
    "layout": "explicit",
    "extent_east_m": 800.0,
    "extent_north_m": 800.0,
    "walls": {"enabled": False},
    "building": [  # one hut in a corner, far from the flight
        {"footprint_en_m": [[10, 10], [20, 10], [20, 20], [10, 20]], "height_m": 5.0}
    ],
    "mission": {
        "start_north_m": 100.0,
        "start_east_m": 400.0,
        "altitude_m": 30.0,
        "heading_deg": 0.0,
        "waypoints": [[700.0, 400.0]],
    },
}


def _crosswind_flight(track_sensing: bool) -> MemoryRecorder:
    city = generate_city(city_spec_from_mapping(_OPEN_FIELD, "test"))
    s = Scenario()
    for key, value in {
        "wind.speed_mps": 5.0,
        "wind.from_deg": 270.0,  # from the west: the track drifts east of the nose
        "controller.track_navigation": True,
        "controller.track_sensing": track_sensing,
        "mission.time_limit_s": 20.0,
    }.items():
        s = override(s, key, value, "test")
    rec = MemoryRecorder()
    fly(s, city=city, recorder=rec)
    return rec


@pytest.mark.parametrize("track_sensing", [True, False])
def test_in_a_crosswind_the_v_looks_along_the_track_only_with_track_sensing(track_sensing):
    """Flown in a 5 m/s wind from the west, steering the track north: the V's centre line (the
    mean of the two beam axes, in NED) points along the course with track sensing, and along
    the crabbed nose (about 30 deg off the course) without it."""
    rec = _crosswind_flight(track_sensing)
    late = range(len(rec.states) // 2, len(rec.states))  # after the first turn has settled
    gaps = []
    for i in late:
        state, scan = rec.states[i], rec.scans[i]
        if scan.n_pulses == 0:
            continue
        centre = scan.beam_axis_ned[-1].sum(axis=0)
        v_azimuth = math.atan2(centre[1], centre[0])
        course = math.atan2(state.vel_ned_mps[1], state.vel_ned_mps[0])
        gaps.append(math.degrees(math.remainder(v_azimuth - course, 2 * math.pi)))
    gap = float(np.median(np.abs(gaps)))
    if track_sensing:
        assert gap < 3.0
    else:
        assert 20.0 < gap < 40.0  # asin(5 / 10) = 30 deg of crab


@pytest.mark.parametrize("pan_deg", [0.0, -20.0, 25.0])
def test_the_law_places_each_hit_with_the_angle_the_mount_reports(pan_deg):
    """A 20 m return on the right beam (at +20 deg in the V): in the level frame the hit is
    at azimuth 20 deg + the reported pan, i.e. straight ahead when panned -20 deg."""
    law = GuidanceLaw(dataclasses.replace(ROBUST_3D, depression_deg=0.0), [[5000.0, 0.0]])
    out = None
    for i in range(20):
        times = (i * 10 + np.arange(10)) * 0.002
        ranges = np.column_stack([np.full(10, np.nan), np.full(10, 20.0)])
        pos = np.array([0.0, 0.0, -30.0])
        out = law.step(times, ranges, 0.0, 0.0, pos, 0.0, 30.0, 0.02, None, math.radians(pan_deg))
    azimuth = math.degrees(math.atan2(out.right.y_level_m, out.right.x_level_m))
    assert azimuth == pytest.approx(20.0 + pan_deg, abs=1e-6)
    assert out.right.horizontal_m == pytest.approx(20.0, abs=0.05)


def _phi_ap_after(cfg, crab_deg: float, seconds: float = 8.0) -> float:
    """The autopilot's roll after `seconds` of a steady crab, nose north, waypoint north-east."""
    c = math.radians(crab_deg)
    velocity = (10.0 * math.cos(c), 10.0 * math.sin(c), 0.0)
    law = GuidanceLaw(cfg, [[1000.0, 300.0]])
    args = (np.zeros(0), np.zeros((0, 2)), 0.0, 0.0, np.array([0.0, 0.0, -30.0]), 0.0, 30.0)
    out = None
    for _ in range(round(seconds / 0.02)):
        out = law.step(*args, 0.02, velocity)
    return out.phi_ap_rad


@pytest.mark.parametrize(("crab_deg", "steers"), [(3.0, "heading"), (30.0, "course")])
def test_shaped_track_navigation_steers_the_course_only_in_a_winds_crab(crab_deg, steers):
    heading = dataclasses.replace(ROBUST_3D, track_navigation=False)
    course = dataclasses.replace(ROBUST_3D, track_navigation=True)
    shaped = dataclasses.replace(course, track_navigation_shaped=True)
    expected = _phi_ap_after(heading if steers == "heading" else course, crab_deg)
    assert _phi_ap_after(shaped, crab_deg) == pytest.approx(expected, abs=1e-3)
    assert _phi_ap_after(heading, crab_deg) != pytest.approx(_phi_ap_after(course, crab_deg))
