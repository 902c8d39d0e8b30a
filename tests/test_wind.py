"""Wind: the config, the 1-cosine gust, JSBSim's turbulence (seeded, by severity), drift of
the kinematic model, and beams that follow a buffeted aircraft."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from sim3d.cities.generate import generate_city
from sim3d.cities.spec import city_spec_from_mapping
from sim3d.config.scenario import Scenario, override, scenario_from_mapping
from sim3d.environment.wind import (
    GustConfig,
    WindConfig,
    WindDriver,
    heading_on_course_rad,
    wind_driver,
)
from sim3d.errors import ConfigError
from sim3d.frames import body_to_ned_matrices
from sim3d.loop import check_flyable, fly
from sim3d.output.recorder import MemoryRecorder
from sim3d.vehicle.jsbsim import JSBSimFDM
from sim3d.vehicle.kinematic import KinematicFDM
from sim3d.vehicle.model import FlightStart

# An open 2 km map (walls off): nothing to avoid, so only the air moves the aircraft.
_OPEN = {
    "name": "open",
    "layout": "explicit",
    "extent_east_m": 2000.0,
    "extent_north_m": 2000.0,
    "walls": {"enabled": False},
    "building": [{"footprint_en_m": [[0, 1900], [20, 1900], [20, 1920], [0, 1920]], "height_m": 5}],
    "mission": {
        "start_north_m": 100.0,
        "start_east_m": 1000.0,
        "altitude_m": 30.0,
        "heading_deg": 0.0,
        "waypoints": [[1800.0, 1000.0]],
    },
}


@pytest.fixture(scope="module")
def open_city():
    return generate_city(city_spec_from_mapping(_OPEN, "test"))


def _scenario(**keys) -> Scenario:
    s = Scenario()
    for key, value in keys.items():
        s = override(s, key.replace("__", "."), value, "test")
    return s


def test_steady_wind_is_where_it_blows_from():
    west = WindConfig(speed_mps=5.0, from_deg=270.0).steady_ned_mps()
    np.testing.assert_allclose(west, [0.0, 5.0, 0.0], atol=1e-12)  # from the west: toward east
    north = WindConfig(speed_mps=3.0, from_deg=0.0).steady_ned_mps()
    np.testing.assert_allclose(north, [-3.0, 0.0, 0.0], atol=1e-12)
    assert WindConfig().is_calm and not WindConfig(speed_mps=0.1).is_calm


def test_gust_is_one_minus_cosine_rise_hold_and_fall():
    g = GustConfig(start_s=10.0, east_mps=4.0, rise_s=2.0, hold_s=3.0, fall_s=1.0)
    assert g.end_s == 16.0
    strength = [g.strength(t) for t in (9.0, 10.0, 11.0, 12.0, 14.0, 15.0, 15.5, 16.0, 20.0)]
    np.testing.assert_allclose(strength, [0, 0, 0.5, 1, 1, 1, 0.5, 0, 0], atol=1e-12)
    ts = np.linspace(9.0, 17.0, 8001)
    s = np.array([g.strength(t) for t in ts])
    assert np.max(np.abs(np.diff(s))) < 2e-3  # continuous: no step anywhere
    wind = WindConfig(speed_mps=2.0, from_deg=180.0, gusts=(g,))
    np.testing.assert_allclose(wind.wind_ned_mps(13.0), [2.0, 4.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(wind.wind_ned_mps(20.0), [2.0, 0.0, 0.0], atol=1e-12)


class _WindLog:
    """Stands in for a flight model: records every wind it is given."""

    def __init__(self) -> None:
        self.winds: list[np.ndarray] = []

    def set_wind(self, wind_ned_mps) -> None:
        self.winds.append(np.array(wind_ned_mps))


def test_driver_sets_the_steady_wind_once_and_gusts_while_they_blow():
    assert wind_driver(WindConfig(), _WindLog(), np.random.default_rng(0)) is None
    fdm = _WindLog()
    gust = GustConfig(start_s=1.0, north_mps=3.0, rise_s=0.5, hold_s=0.5, fall_s=0.5)
    driver = WindDriver(WindConfig(speed_mps=1.0, from_deg=270.0, gusts=(gust,)), fdm, None)
    driver.start()
    for t in np.arange(0.02, 4.0, 0.02):
        driver.update(float(t))
    winds = np.array(fdm.winds)
    np.testing.assert_allclose(winds[0], [0.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(winds[-1], [0.0, 1.0, 0.0], atol=1e-12)  # the gust is over
    assert winds[:, 0].max() == pytest.approx(3.0)
    assert len(winds) < 1.5 / 0.02 + 3  # only while the gust changes the wind


def test_turbulence_on_the_kinematic_model_is_refused():
    scenario = _scenario(aircraft__fdm="kinematic", wind__turbulence="light")
    with pytest.raises(ConfigError, match=re.escape("wind.turbulence = 'light' with aircraft.fdm")):
        check_flyable(scenario, generate_city(city_spec_from_mapping(_OPEN, "test")))
    driver = WindDriver(scenario.wind, KinematicFDM(dt_s=0.01), np.random.default_rng(0))
    with pytest.raises(ConfigError, match="has no turbulence"):
        driver.start()


def test_wind_tables_and_options_parse_and_bad_values_name_the_key():
    s = scenario_from_mapping(
        {"wind": {"speed_mps": 5, "turbulence": "moderate", "gusts": [{"start_s": 3}]}}, "f.toml"
    )
    assert s.wind.turbulence == "moderate" and s.wind.gusts == (GustConfig(start_s=3.0),)
    s = override(Scenario(), "wind.gusts", [{"start_s": 2.0, "east_mps": -4.0}], "--wind.gusts")
    assert s.wind.gusts[0].east_mps == -4.0
    for key, value, message in [
        ("wind.turbulence", "extreme", "wind.turbulence = 'extreme': expected one of"),
        ("wind.speed_mps", -1.0, "wind.speed_mps = -1.0: expected 0 to 50 m/s"),
        ("wind.gusts", [{"east_mps": 1.0}], "wind.gusts[0]: missing start_s"),
        ("wind.gusts", [{"start_s": 1.0, "rise_s": 0}], "rise_s = 0.0: expected a duration > 0"),
    ]:
        with pytest.raises(ConfigError, match=re.escape(message)):
            override(Scenario(), key, value, "test")


def test_a_crosswind_drifts_the_kinematic_model(open_city):
    calm = fly(_scenario(aircraft__fdm="kinematic", mission__time_limit_s=10.0), city=open_city)
    windy = fly(
        _scenario(
            aircraft__fdm="kinematic",
            mission__time_limit_s=10.0,
            wind__speed_mps=3.0,
            wind__from_deg=270.0,
        ),
        city=open_city,
    )
    # The autopilot holds the heading to the waypoint (due north), so the wind drifts it east
    # by about 3 m/s x 10 s before it crabs; calm air flies straight.
    assert abs(calm.pos_ned_m[-1, 1] - 1000.0) < 0.1
    assert windy.pos_ned_m[-1, 1] - 1000.0 > 5.0


def _roll_rate_std(turbulence: str, seed: int, seconds: float = 8.0) -> float:
    fdm = JSBSimFDM(dt_s=1.0 / 200.0)
    fdm.reset(FlightStart(0.0, 0.0, 30.0, 0.0, 10.0))
    driver = wind_driver(WindConfig(turbulence=turbulence), fdm, np.random.default_rng(seed))
    if driver is not None:
        driver.start()
    p = []
    for _ in range(round(seconds * 200)):
        fdm.step()
        p.append(fdm.state().rates_body_radps[0])
    return float(np.std(p))


def test_jsbsim_turbulence_is_seeded_and_grows_with_severity():
    calm = _roll_rate_std("none", 0)
    light = _roll_rate_std("light", 0)
    assert light == _roll_rate_std("light", 0)  # same stream, same turbulence
    assert light != _roll_rate_std("light", 1)
    moderate = _roll_rate_std("moderate", 0)
    assert calm < 1e-3 < light < moderate


def test_turbulence_moves_the_beams_with_the_aircraft(open_city):
    # robust_3d: body-fixed beams (the default's pan follows a turbulent crab; tests/
    # test_pan_mount.py poses panned beams).
    def flight(**wind):
        rec = MemoryRecorder()
        s = _scenario(mission__time_limit_s=6.0, controller_preset="robust_3d", **wind)
        fly(s, recorder=rec, city=open_city)
        return rec

    calm, calm_again, rough = flight(), flight(), flight(wind__turbulence="moderate")
    axes = [np.array([s.beam_axis_ned[-1] for s in r.scans]) for r in (calm, calm_again, rough)]
    np.testing.assert_array_equal(axes[0], axes[1])  # deterministic
    angle = np.degrees(np.arccos(np.clip(np.sum(axes[0] * axes[2], axis=-1), -1.0, 1.0)))
    assert angle.max() > 2.0  # the buffeted beams point elsewhere
    # ... because they are posed from the buffeted state: each tick's last pulse is at the
    # tick's time, so its beams are the state's attitude applied to the body-frame beams.
    dep = math.radians(_scenario(controller_preset="robust_3d").controller.depression_deg)
    beams_body = np.array([[math.cos(math.radians(20)) * math.cos(dep),
                            s * math.sin(math.radians(20)) * math.cos(dep), math.sin(dep)]
                           for s in (-1.0, 1.0)])  # fmt: skip
    rpy = np.array([st.rpy_rad for st in rough.states])
    expected = np.einsum("kij,bj->kbi", body_to_ned_matrices(rpy), beams_body)
    np.testing.assert_allclose(axes[2], expected, atol=1e-9)


# --- the start in the moving air (issue: the wind was a step at t = 0) -------------------------


@pytest.mark.parametrize("model", ["jsbsim", "kinematic"])
def test_the_aircraft_starts_moving_with_the_air_mass_at_every_heading(model):
    """At t = 0 and after the first steps the airspeed is the commanded one, along the nose, and
    the ground velocity is air velocity + wind: a 5 m/s wind is not a step the aircraft meets
    at t = 0 (it once dropped a tail-wind start to 5 m/s, below the stall)."""
    wind = np.array([3.0, -4.0, 0.0])  # 5 m/s of air moving north-north-west
    for heading_deg in range(0, 360, 45):
        fdm = JSBSimFDM(dt_s=1 / 200) if model == "jsbsim" else KinematicFDM(dt_s=1 / 200)
        heading = math.radians(heading_deg)
        start = FlightStart(0.0, 0.0, 40.0, heading, 10.0, *wind[:2])
        states = [fdm.reset(start)]
        fdm.set_wind(wind)  # what the loop's wind driver then sets: the same air
        for _ in range(4):  # 0.02 s
            fdm.step()
            states.append(fdm.state())
        nose = np.array([math.cos(heading), math.sin(heading), 0.0])
        for s in states:
            assert s.airspeed_mps == pytest.approx(10.0, abs=0.01), (heading_deg, s.time_s)
            air = s.vel_ned_mps - wind
            np.testing.assert_allclose(air, 10.0 * nose, atol=0.02)
            np.testing.assert_allclose(s.vel_ned_mps, 10.0 * nose + wind, atol=0.02)
            assert math.degrees(abs(math.remainder(s.yaw_rad - heading, 2 * math.pi))) < 0.01


def test_a_tail_wind_start_flies_level_instead_of_stalling(open_city):
    """The 5 m/s tail wind that once stalled the start into the ground at ~10 s: now the first
    20 s hold the airspeed and the altitude (open map, nothing to avoid)."""
    flight = fly(
        _scenario(mission__time_limit_s=20.0, wind__speed_mps=5.0, wind__from_deg=180.0),
        city=open_city,
    )
    assert flight.result.outcome.name == "TIMEOUT"
    assert flight.airspeed_mps.min() > 9.0
    assert np.abs(flight.pos_ned_m[:, 2] + 30.0).max() < 2.0
    ground_speed = np.linalg.norm(np.diff(flight.pos_ned_m[:, :2], axis=0), axis=1) / np.diff(
        flight.time_s
    )
    assert ground_speed[:10].mean() == pytest.approx(15.0, abs=0.3)  # 10 m/s air + 5 m/s wind


def test_a_gust_at_t0_still_rises_from_the_steady_wind():
    """Only the steady wind is in the start; a gust that begins at t = 0 rises as a 1-cosine
    from it, not as a step."""
    gust = GustConfig(start_s=0.0, north_mps=-4.0, rise_s=1.0, hold_s=1.0, fall_s=1.0)
    config = WindConfig(speed_mps=2.0, from_deg=270.0, gusts=(gust,))
    np.testing.assert_allclose(config.wind_ned_mps(0.0), [0.0, 2.0, 0.0], atol=1e-12)
    fdm = JSBSimFDM(dt_s=1 / 200)
    fdm.reset(FlightStart(0.0, 0.0, 40.0, 0.0, 10.0, *config.wind_ned_mps(0.0)[:2]))
    driver = WindDriver(config, fdm, np.random.default_rng(0))
    driver.start()
    airspeed = []
    for i in range(100):
        driver.update(i / 200)
        fdm.step()
        airspeed.append(fdm.state().airspeed_mps)
    # A head-on gust rising over 1 s: the airspeed grows smoothly (no jump over 0.05 m/s a step).
    assert airspeed[0] == pytest.approx(10.0, abs=0.01)
    assert np.max(np.abs(np.diff(airspeed))) < 0.05
    assert airspeed[-1] > 11.0


def test_the_heading_on_course_crabs_into_the_wind():
    """Course north at 10 m/s airspeed, 5 m/s from the west (the air moves east): the nose
    turns 30 deg into it (sin 30 = 5 / 10), and the ground velocity, 10 (cos -30, sin -30) +
    (0, 5) = (8.66, 0), runs north. From the east, the mirror; along the course, no crab."""
    wind_from_west = WindConfig(speed_mps=5.0, from_deg=270.0).steady_ned_mps()
    heading = heading_on_course_rad(0.0, 10.0, wind_from_west)
    assert math.degrees(heading) == pytest.approx(330.0)
    east = heading_on_course_rad(0.0, 10.0, WindConfig(5.0, 90.0).steady_ned_mps())
    assert math.degrees(east) == pytest.approx(30.0)
    tail = heading_on_course_rad(math.radians(45.0), 10.0, WindConfig(5.0, 225.0).steady_ned_mps())
    assert math.degrees(tail) == pytest.approx(45.0)


@pytest.mark.parametrize(("speed_mps", "from_deg"), [(10.0, 90.0), (12.0, 270.0), (11.0, 0.0)])
def test_no_heading_holds_a_course_the_wind_overpowers(speed_mps, from_deg):
    """A crosswind of at least the airspeed, or a headwind above it: None."""
    wind = WindConfig(speed_mps=speed_mps, from_deg=from_deg).steady_ned_mps()
    assert heading_on_course_rad(0.0, 10.0, wind) is None
