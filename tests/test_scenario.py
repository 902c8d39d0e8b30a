"""Scenario files and CLI overrides: defaults, validation, one value per quantity."""

from __future__ import annotations

import dataclasses
import math

import pytest

from sim3d.cities.generate import generate_city
from sim3d.cities.registry import load_preset
from sim3d.config.flight import resolve_flight, resolve_mission
from sim3d.config.scenario import (
    MissionConfig,
    Scenario,
    leaf_options,
    load_scenario,
    override,
)
from sim3d.controllers.laws import preset
from sim3d.errors import ConfigError, MissionError, UnknownNameError


def _write(tmp_path, text: str):
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


def test_defaults_are_the_readme_flight():
    s = Scenario()
    assert s.city == "grid_a"
    assert s.controller == preset("robust_room")
    assert s.controller_preset is None  # the city's suggestion, else robust_room
    assert s.rates.fdm_steps_per_tick == 4
    assert s.sensor.alpha_deg == 40.0


def test_file_sets_nested_keys_and_controller_preset(tmp_path):
    path = _write(
        tmp_path,
        """
city = "grid_b"
seed = 9
controller_preset = "paper"
[sensor]
alpha_deg = 30.0
[controller]
d_safe_m = 35.0
[controller.avoidance_pid]
kp = 0.05
[rates]
fdm_hz = 100.0
""",
    )
    s = load_scenario(path)
    assert (s.city, s.seed, s.controller_preset) == ("grid_b", 9, "paper")
    assert s.sensor.alpha_deg == 30.0
    assert s.controller.d_safe_m == 35.0
    assert s.controller.avoidance_pid.kp == 0.05
    # Keys not given keep the paper preset's values.
    assert s.controller.heading_pid == preset("paper").heading_pid
    assert s.rates.fdm_steps_per_tick == 2


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("citty = 'grid_a'", r"s\.toml: citty: unknown key"),
        ("[sensor]\nalpha_deg = 'wide'", r"sensor\.alpha_deg = 'wide': expected a number"),
        ("[sensor]\nalpha_deg = nan", r"sensor\.alpha_deg = nan: expected a finite number"),
        ("[sensor]\nalpha_deg = -5.0", r"sensor\.alpha_deg = -5\.0: expected in \(0, 180\)"),
        ("[rates]\ncontrol_hz = 70.0", r"control_hz = 70\.0: expected a divisor of fdm_hz"),
        ("[controller]\nalpha_deg = 30.0", r"set sensor\.alpha_deg instead"),
        ("[sensor]\ndepression_deg = 20.0", r"set controller\.depression_deg instead"),
        ("[controller]\nd_safe_m = 0.0", r"d_safe_m = 0\.0"),
        ("[mission]\naltitude_m = -10.0", r"mission\.altitude_m = -10\.0: expected a number > 0"),
        ("seed = -1", r"seed = -1: expected an integer >= 0"),
        ("city = 'grid_a'\n[aircraft]\nfdm = 'xplane'", r"aircraft\.fdm = 'xplane': expected one"),
        ("not toml at all [", r"malformed TOML"),
    ],
)
def test_bad_files_get_one_line_naming_key_and_value(tmp_path, text, match):
    with pytest.raises(ConfigError, match=match) as err:
        load_scenario(_write(tmp_path, text))
    assert "\n" not in str(err.value)


def test_unknown_controller_preset_lists_the_presets(tmp_path):
    with pytest.raises(UnknownNameError, match="jsbsim_tuned"):
        load_scenario(_write(tmp_path, "controller_preset = 'fuzzy'"))


def test_missing_file_is_a_config_error(tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        load_scenario(tmp_path / "nope.toml")


def test_override_converts_and_validates_like_a_file():
    s = override(Scenario(), "controller.logic_policy", "nearest", "--x")
    assert s.controller.logic_policy == "nearest"
    with pytest.raises(ConfigError, match=r"--x: controller\.logic_policy = 'best'"):
        override(Scenario(), "controller.logic_policy", "best", "--x")
    with pytest.raises(ConfigError, match=r"--x: sensor\.colour: unknown key"):
        override(Scenario(), "sensor.colour", 1, "--x")


def test_every_leaf_has_a_cli_option_with_its_default():
    keys = {k for k, _, _ in leaf_options()}
    assert "sensor.alpha_deg" in keys
    assert "controller.avoidance_pid.kp" in keys
    assert "mission.waypoints" in keys
    # Quantities owned elsewhere are not offered twice.
    assert "controller.alpha_deg" not in keys
    assert "controller.airspeed_cmd_mps" not in keys
    assert "sensor.depression_deg" not in keys and "controller.depression_deg" in keys
    defaults = dict((k, v) for k, v, _ in leaf_options())
    assert defaults["controller.avoidance_pid.kp"] == preset("robust").avoidance_pid.kp


def test_mission_resolves_from_the_city_default():
    city = generate_city(load_preset("grid_a"))
    m = resolve_mission(MissionConfig(), city)
    assert (m.start_north_m, m.start_east_m) == (
        city.mission.start_north_m,
        city.mission.start_east_m,
    )
    assert m.heading_rad == pytest.approx(math.radians(city.mission.heading_deg))
    # Default time limit: three times the straight-line flight, plus a minute.
    assert m.time_limit_s == pytest.approx(3 * m.straight_line_m() / m.airspeed_mps + 60)


def test_mission_points_inside_buildings_are_refused():
    city = generate_city(load_preset("grid_a"))
    b = city.buildings[0]
    c = b.footprint.representative_point()
    cfg = MissionConfig(waypoints=((c.y, c.x),), altitude_m=b.height_m / 2)
    with pytest.raises(MissionError, match=r"waypoint 0 .* is inside building"):
        resolve_mission(cfg, city)
    with pytest.raises(MissionError, match="outside the map"):
        resolve_mission(MissionConfig(start_north_m=-500.0), city)


def test_controller_takes_alpha_from_the_sensor_and_speed_from_the_mission():
    city = generate_city(load_preset("grid_a"))
    s = override(Scenario(), "sensor.alpha_deg", 53.0, "t")
    s = override(s, "mission.airspeed_mps", 13.0, "t")
    f = resolve_flight(s, city)
    assert (f.controller.alpha_deg, f.controller.airspeed_cmd_mps) == (53.0, 13.0)
    assert f.controller.acceptance_radius_m == f.mission.acceptance_radius_m


def test_sensor_is_mounted_at_the_depression_the_controller_asks_for():
    city = generate_city(load_preset("grid_a"))
    paper = override(Scenario(), "controller_preset", "paper", "t")
    s = override(paper, "controller.depression_deg", 12.0, "t")
    assert resolve_flight(s, city).sensor.depression_deg == 12.0
    assert resolve_flight(paper, city).sensor.depression_deg == 0.0
    default = resolve_flight(Scenario(), city)
    assert default.sensor.depression_deg == preset("robust_track").depression_deg
    with pytest.raises(ConfigError, match=r"--x: sensor\.depression_deg: set controller\."):
        override(Scenario(), "sensor.depression_deg", 5.0, "--x")


def test_a_controller_key_lands_on_the_named_preset_even_when_made_directly():
    """`Scenario(controller_preset=...)` still holds the default's config in `controller`; a
    [controller] key set on it is validated against, and applied to, the named preset (the law
    that flies), not the default (robust_room's wind switch once failed validation on it)."""
    s = override(Scenario(controller_preset="paper"), "controller.d_safe_m", 40.0, "t")
    assert s.controller == dataclasses.replace(preset("paper"), d_safe_m=40.0)
    assert s.controller_overrides == (("d_safe_m", 40.0),)
    assert override(Scenario(), "controller.d_safe_m", 40.0, "t").controller == (
        dataclasses.replace(preset("robust_room"), d_safe_m=40.0)
    )


def test_the_resolved_flight_names_the_preset_it_flies():
    """Resolution is where the preset is chosen, and it says which: the default, the city's
    suggestion, or the scenario's (recordings and summaries once said "controller None")."""
    grid = generate_city(load_preset("grid_a"))
    fig7 = generate_city(load_preset("paper_fig7"))
    assert resolve_flight(Scenario(), grid).controller_preset == "robust_room"
    assert resolve_flight(Scenario(city="paper_fig7"), fig7).controller_preset == "paper"
    # A Scenario made directly with a preset name flies that preset, not the default's config
    # its `controller` field still holds (it once flew robust_track under the name "paper").
    direct = resolve_flight(Scenario(controller_preset="paper"), grid).controller
    assert direct.logic_policy == "sum" and direct.depression_deg == 0.0
    assert not direct.track_sensing and direct.pan_turn_lead_s == 0.0
    robust = override(Scenario(city="paper_fig7"), "controller_preset", "robust", "t")
    assert resolve_flight(robust, fig7).controller_preset == "robust"
    assert resolve_flight(robust, fig7).controller.logic_policy == preset("robust").logic_policy


def test_a_city_can_name_the_preset_its_mission_was_designed_for():
    city = generate_city(load_preset("paper_fig7"))
    s = override(Scenario(city="paper_fig7"), "controller.d_safe_m", 45.0, "t")
    g = resolve_flight(s, city).controller
    # The city asks for the paper's law; the scenario's own key still applies on top.
    assert g.logic_policy == preset("paper").logic_policy
    assert g.avoidance_pid == preset("paper").avoidance_pid
    assert g.d_safe_m == 45.0
    # A preset the scenario names explicitly wins over the city's.
    s2 = override(s, "controller_preset", "robust", "t")
    g2 = resolve_flight(s2, city).controller
    assert g2.logic_policy == "commit" and g2.d_safe_m == 45.0


def test_low_flights_mount_the_beams_no_steeper_than_meets_the_ground_that_far_ahead():
    """controller.depression_ground_min_m: at 10 m the default's 25 degree beams would meet the
    street 21 m ahead; with 50 m they tilt atan(10 / 50) = 11.3 degrees, the controller and the
    mount alike. At 30 m (atan(30 / 50) = 31 degrees) the 25 degrees stand, and off (0) nothing
    changes at any altitude."""
    grid = generate_city(load_preset("grid_a"))

    def resolved(altitude_m: float, ground_m: float):
        s = override(Scenario(), "mission.altitude_m", altitude_m, "t")
        s = override(s, "controller.depression_ground_min_m", ground_m, "t")
        flight = resolve_flight(s, grid)
        assert flight.sensor.depression_deg == flight.controller.depression_deg
        return flight.controller.depression_deg

    assert resolved(10.0, 50.0) == pytest.approx(math.degrees(math.atan(10.0 / 50.0)))
    assert resolved(10.0, 50.0) == pytest.approx(11.31, abs=0.01)
    assert resolved(30.0, 50.0) == 25.0
    assert resolved(10.0, 0.0) == 25.0
    with pytest.raises(ConfigError, match=r"depression_ground_min_m = -5.0: expected"):
        resolved(10.0, -5.0)
