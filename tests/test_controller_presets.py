"""Controller presets: built-in names, shipped preset files, preset files on disk, errors."""

from __future__ import annotations

import pytest

from sim3d.config.controller_presets import (
    file_preset_names,
    preset_names,
    resolve_controller_preset,
    write_preset_file,
)
from sim3d.controllers.laws import PRESETS
from sim3d.errors import ConfigError, UnknownNameError


def _write(tmp_path, text: str):
    path = tmp_path / "mine.toml"
    path.write_text(text)
    return str(path)


def test_builtin_and_shipped_names_resolve():
    assert set(PRESETS) <= set(preset_names())
    for name in preset_names():
        assert resolve_controller_preset(name) is not None
    assert resolve_controller_preset("paper") is PRESETS["paper"]


def test_robust_lead_is_robust_track_with_the_measured_turn_lead():
    """docs/where_users_fly.md measured `robust_lead` as robust_track + pan_turn_lead_s = 0.3 (the
    rows were flown that way): the preset must be exactly that."""
    from dataclasses import asdict

    lead, track = asdict(PRESETS["robust_lead"]), asdict(PRESETS["robust_track"])
    assert {k for k in lead if lead[k] != track[k]} == {"pan_turn_lead_s"}
    assert (lead["pan_turn_lead_s"], track["pan_turn_lead_s"]) == (0.3, 0.0)


def test_robust_street_is_robust_lead_with_the_measured_street_d_safe():
    """docs/where_users_fly.md measured `robust_street` as robust_lead + d_safe_street_fraction =
    0.86 (the rows were flown that way): the preset must be exactly that."""
    from dataclasses import asdict

    street, lead = asdict(PRESETS["robust_street"]), asdict(PRESETS["robust_lead"])
    assert {k for k in street if street[k] != lead[k]} == {"d_safe_street_fraction"}
    assert (street["d_safe_street_fraction"], lead["d_safe_street_fraction"]) == (0.86, 0.0)


def test_robust_waypoint_is_robust_street_with_the_measured_waypoint_margin():
    """docs/where_users_fly.md measured `robust_waypoint` as robust_street +
    d_safe_waypoint_margin_m = 15 (flown that way): the preset must be exactly that."""
    from dataclasses import asdict

    wp, street = asdict(PRESETS["robust_waypoint"]), asdict(PRESETS["robust_street"])
    assert {k for k in wp if wp[k] != street[k]} == {"d_safe_waypoint_margin_m"}
    assert (wp["d_safe_waypoint_margin_m"], street["d_safe_waypoint_margin_m"]) == (15.0, 0.0)


def test_robust_roof_is_robust_waypoint_with_the_measured_roof_margin():
    """docs/where_users_fly.md measured `robust_roof` as robust_waypoint + roof_margin_m = 5 (flown
    that way): the preset must be exactly that."""
    from dataclasses import asdict

    roof, wp = asdict(PRESETS["robust_roof"]), asdict(PRESETS["robust_waypoint"])
    assert {k for k in roof if roof[k] != wp[k]} == {"roof_margin_m"}
    assert (roof["roof_margin_m"], wp["roof_margin_m"]) == (5.0, 0.0)


def test_robust_swing_is_robust_roof_with_the_measured_swing():
    """docs/where_users_fly.md measured `robust_swing` as `--controller_preset robust_roof
    --controller.roof_min_swing_m 2` (the rows were flown that way): the preset must be exactly
    that."""
    from dataclasses import asdict

    swing, roof = asdict(PRESETS["robust_swing"]), asdict(PRESETS["robust_roof"])
    assert {k for k in swing if swing[k] != roof[k]} == {"roof_min_swing_m"}
    assert (swing["roof_min_swing_m"], roof["roof_min_swing_m"]) == (2.0, 0.0)


def test_robust_canyon_is_the_law_its_rows_flew():
    """robust_canyon's rows (docs/data/where_users_fly/hit45_*, the default's until robust_room)
    were flown as robust_swing plus two roof keys, at the cities' own 25-30 m. Resolved for such a
    flight, the preset must be that law exactly, key for key (the keys read from the rows' own
    sweep.json): its third key, the beams' tilt for a low flight, does not act there. And
    robust_swing plus those three only."""
    import json
    from dataclasses import asdict, replace
    from pathlib import Path

    from sim3d.cities.generate import generate_city
    from sim3d.cities.registry import load_preset
    from sim3d.config.flight import resolve_flight
    from sim3d.config.scenario import Scenario, override

    rows = Path(__file__).parents[1] / "docs/data/where_users_fly"
    city = generate_city(load_preset("grid_a"))
    for folder in ("hit45_calm", "hit45_s2_calm", "hit45_unseen_grid_b"):
        flown = Scenario()
        for key, value in json.loads((rows / folder / "sweep.json").read_text())["fixed"]:
            flown = override(flown, key, value, folder)
        for altitude_m in (25.0, 30.0):
            at = override(Scenario(), "mission.altitude_m", altitude_m, "t")
            flown_at = override(flown, "mission.altitude_m", altitude_m, "t")
            canyon = resolve_flight(override(at, "controller_preset", "robust_canyon", "t"), city)
            assert canyon.controller.depression_deg == 25.0  # the tilt the rows flew
            same_law = replace(canyon.controller, depression_ground_min_m=0.0)
            assert same_law == resolve_flight(flown_at, city).controller, folder
    canyon, swing = asdict(PRESETS["robust_canyon"]), asdict(PRESETS["robust_swing"])
    assert {k for k in canyon if canyon[k] != swing[k]} == {
        "roof_not_nearer_than_hit",
        "roof_at_hit_below_d_safe_m",
        "depression_ground_min_m",
    }


def test_robust_room_is_the_law_its_rows_flew_and_the_default():
    """robust_room is robust_canyon and the two keys its rows (docs/data/where_users_fly/
    choose3w_*, the README's headline) flew on top of it, read from their own sweep.json; a
    mission flown under either name is the same law, key for key."""
    import json
    from dataclasses import asdict
    from pathlib import Path

    from sim3d.cities.generate import generate_city
    from sim3d.cities.registry import load_preset
    from sim3d.config.flight import resolve_flight
    from sim3d.config.scenario import DEFAULT_CONTROLLER_PRESET, Scenario, override

    rows = Path(__file__).parents[1] / "docs/data/where_users_fly"
    city = generate_city(load_preset("grid_a"))
    for folder in ("choose3w_s1_calm", "choose3w_s2_calm", "choose3w_unseen_grid_b"):
        fixed = json.loads((rows / folder / "sweep.json").read_text())["fixed"]
        assert dict(fixed) == {
            "controller_preset": "robust_canyon",
            "controller.commit_turn_room_choose_s": 3,
            "controller.commit_turn_room_wind": True,
        }, folder
        flown = Scenario()
        for key, value in fixed:
            flown = override(flown, key, value, folder)
        assert resolve_flight(flown, city).controller == resolve_flight(Scenario(), city).controller
    room, canyon = asdict(PRESETS["robust_room"]), asdict(PRESETS["robust_canyon"])
    assert {k: room[k] for k in room if room[k] != canyon[k]} == {
        "commit_turn_room_choose_s": 3.0,
        "commit_turn_room_wind": True,
    }
    assert DEFAULT_CONTROLLER_PRESET == "robust_room"


def test_shipped_files_name_themselves_and_differ_from_their_base():
    for name in file_preset_names():
        config = resolve_controller_preset(name)
        assert config not in PRESETS.values(), f"{name} is a copy of a built-in preset"


def test_a_preset_file_sets_keys_on_its_base(tmp_path):
    path = _write(
        tmp_path,
        'name = "mine"\nbase = "robust"\ndescription = "t"\n'
        "[controller]\nbank_limit_deg = 34.0\navoidance_pid.kp = 0.05\n",
    )
    config = resolve_controller_preset(path)
    assert config.bank_limit_deg == 34.0 and config.avoidance_pid.kp == 0.05
    assert config.logic_policy == PRESETS["robust"].logic_policy


@pytest.mark.parametrize(
    "text, match",
    [
        ('name = "m"\nbase = "best"\n', r"base = 'best': expected a built-in preset"),
        ('base = "robust"\n', r"name = None: expected the preset's name"),
        ('name = "m"\nbase = "robust"\ncolour = 1\n', r"colour: unknown key"),
        ('name = "m"\nbase = "robust"\n[controller]\nkpp = 1\n', r"controller\.kpp"),
        ('name = "m"\nbase = "robust"\n[controller]\nalpha_deg = 30\n', r"set sensor\.alpha"),
        ('name = "m"\nbase = "robust"\n[controller]\nbank_limit_deg = 95\n', r"bank_limit_deg"),
        # the key's old name, in radians, is told the new one rather than "unknown key"
        ('name = "m"\nbase = "robust"\n[controller]\nbank_limit_rad = 0.7\n', r"renamed; use bank"),
        ("name = ", r"malformed TOML"),
    ],
)
def test_bad_preset_files_get_one_line_errors(tmp_path, text, match):
    with pytest.raises(ConfigError, match=match):
        resolve_controller_preset(_write(tmp_path, text))


def test_unknown_names_and_missing_files_list_the_fix(tmp_path):
    with pytest.raises(UnknownNameError, match=r"'fastest' is not registered; expected one of"):
        resolve_controller_preset("fastest")
    with pytest.raises(UnknownNameError, match=r"preset file .*missing.toml.: cannot read it"):
        resolve_controller_preset(str(tmp_path / "missing.toml"))


def test_write_then_read_round_trips_and_refuses_a_bad_file(tmp_path):
    path = tmp_path / "t.toml"
    values = {"bank_limit_deg": 37.0, "filter.confirm_pulses": 6, "filtering_enabled": True}
    write_preset_file(path, "t", "robust", 'say "hi"', values, ["a note"])
    config = resolve_controller_preset(str(path))
    assert (config.bank_limit_deg, config.filter.confirm_pulses) == (37.0, 6)
    with pytest.raises(ConfigError, match="bank_limit_deg"):
        write_preset_file(tmp_path / "bad.toml", "b", "robust", "", {"bank_limit_deg": 95.0}, [])
    assert not (tmp_path / "bad.toml").exists()  # never written when it would not load
