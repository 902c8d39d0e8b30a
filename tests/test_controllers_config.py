"""Guidance config: validation messages, presets, TOML loading, and the import boundary."""

from __future__ import annotations

import ast
import dataclasses
import math
from pathlib import Path

import pytest

from sim3d.controllers import config as cc
from sim3d.controllers.config import FilterConfig, GuidanceConfig, PIDConfig
from sim3d.controllers.laws import JSBSIM_TUNED, PAPER, UnknownPresetError, preset
from sim3d.errors import ConfigError
from sim3d.tomlconfig import from_mapping

CONTROLLERS = Path(cc.__file__).parent


def test_paper_preset_has_the_papers_values():
    assert (PAPER.alpha_deg, PAPER.d_safe_m, PAPER.airspeed_cmd_mps) == (40.0, 50.0, 10.0)
    assert preset("paper") is PAPER and preset("jsbsim_tuned") is JSBSIM_TUNED


def test_robust_3d_is_robust_with_tilted_beams_a_steeper_bank_and_no_return_delay():
    robust, robust_3d = preset("robust"), preset("robust_3d")
    changed = {
        f.name
        for f in dataclasses.fields(GuidanceConfig)
        if getattr(robust, f.name) != getattr(robust_3d, f.name)
    }
    assert changed == {"depression_deg", "bank_limit_deg", "return_delay_s"}
    assert robust_3d.depression_deg == 25.0 and robust.depression_deg == 0.0
    assert robust_3d.bank_limit_deg == 40.0
    assert robust_3d.bank_limit_rad == pytest.approx(math.radians(40.0))
    assert robust_3d.return_delay_s == 0.0


def test_unknown_preset_lists_the_names():
    with pytest.raises(UnknownPresetError, match="jsbsim_tuned, paper") as e:
        preset("fast")
    assert isinstance(e.value, ValueError)


@pytest.mark.parametrize(
    ("cls", "field", "value"),
    [
        (GuidanceConfig, "alpha_deg", 180.0),
        (GuidanceConfig, "d_safe_m", 0.0),
        (GuidanceConfig, "bank_limit_deg", 90.0),
        (GuidanceConfig, "logic_policy", "fuzzy"),
        (GuidanceConfig, "rate_weight_s", -1.0),
        (GuidanceConfig, "commit_hold_s", -1.0),
        (GuidanceConfig, "commit_hold_s", math.inf),
        (GuidanceConfig, "commit_full_bank", 1),
        (GuidanceConfig, "commit_turn_room_m", -1.0),
        (GuidanceConfig, "commit_turn_room_m", math.inf),
        (GuidanceConfig, "commit_turn_room_wind", 1),
        (GuidanceConfig, "commit_turn_room_choose_s", -1.0),
        (GuidanceConfig, "commit_turn_room_choose_s", math.inf),
        (GuidanceConfig, "depression_ground_min_m", -1.0),
        (GuidanceConfig, "depression_ground_min_m", math.nan),
        (FilterConfig, "kind", "median"),
        (FilterConfig, "confirm_pulses", 0),
        (FilterConfig, "range_sigma_m", math.nan),
        (PIDConfig, "output_limit", 0.0),
    ],
)
def test_validation_names_field_and_value(cls, field, value):
    with pytest.raises(ValueError, match=rf"^{field} = .*: expected "):
        cls(**{field: value})


def test_loads_from_toml_mapping_with_key_prefixed_errors():
    data = {"d_safe_m": 40, "logic_policy": "nearest", "filter": {"kind": "lowpass"}}
    cfg = from_mapping(GuidanceConfig, data, "x.toml", "guidance")
    assert cfg == dataclasses.replace(
        PAPER, d_safe_m=40.0, logic_policy="nearest", filter=FilterConfig(kind="lowpass")
    )
    with pytest.raises(ConfigError, match=r"x\.toml: guidance\.filter\.gate_sigma = -1"):
        from_mapping(GuidanceConfig, {"filter": {"gate_sigma": -1.0}}, "x.toml", "guidance")


def _imported_roots(path: Path) -> set[str]:
    roots = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            roots |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            roots.add(node.module.split(".")[0])
    return roots


def test_controllers_import_only_numpy_filterpy_and_the_standard_library():
    import sys

    files = sorted(CONTROLLERS.glob("*.py"))
    assert len(files) >= 8
    for path in files:
        foreign = {
            r
            for r in _imported_roots(path)
            if r not in {"numpy", "filterpy"} and r not in sys.stdlib_module_names
        }
        assert not foreign, f"{path.name} imports {sorted(foreign)}"
