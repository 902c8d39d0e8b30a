"""Named controller presets: the built-in ones and preset files.

The built-in presets are code (`sim3d.controllers.laws.PRESETS`). A preset file is TOML:

    name = "robust_3d_tuned"
    base = "robust_3d"                  # a built-in preset
    description = "..."
    [controller]                        # only the keys that differ from the base
    bank_limit_deg = 40.7
    avoidance_pid.kp = 0.05

Files shipped in ``sim3d.controllers/presets/`` are names like the built-ins (`sim3d tune`
writes this format, and a tuned result committed there becomes a preset); any other
``--controller_preset`` ending in ``.toml`` is read from that path.
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from sim3d.atomic import write_text_atomic
from sim3d.controllers.config import GuidanceConfig
from sim3d.controllers.laws import PRESETS
from sim3d.errors import ConfigError, UnknownNameError
from sim3d.tomlconfig import replace_dotted

_PACKAGE = "sim3d.controllers"
_DIR = "presets"
# Keys a preset may not set: the scenario fills them from the sensor and the mission.
OWNED_ELSEWHERE = {
    "alpha_deg": "sensor.alpha_deg",
    "airspeed_cmd_mps": "mission.airspeed_mps",
    "acceptance_radius_m": "mission.acceptance_radius_m",
}


@dataclass(frozen=True)
class _Holder:
    controller: GuidanceConfig


def apply_keys(config: GuidanceConfig, keys: list[tuple[str, Any]], source: str) -> GuidanceConfig:
    """`config` with each (dotted key under controller., value) set, validated as from a file."""
    holder = _Holder(config)
    for key, value in keys:
        if key in OWNED_ELSEWHERE:
            raise ConfigError(
                f"{source}: controller.{key}: set {OWNED_ELSEWHERE[key]} instead "
                "(one value for the whole scenario)"
            )
        holder = replace_dotted(holder, f"controller.{key}", value, source)
    return holder.controller


def file_preset_names() -> list[str]:
    """Names of the preset files shipped with the package, sorted."""
    folder = resources.files(_PACKAGE).joinpath(_DIR)
    if not folder.is_dir():
        return []
    return sorted(p.name[: -len(".toml")] for p in folder.iterdir() if p.name.endswith(".toml"))


def preset_names() -> list[str]:
    """Every controller preset name: built-in and shipped files."""
    return sorted({*PRESETS, *file_preset_names()})


def resolve_controller_preset(name_or_path: str) -> GuidanceConfig:
    """The controller of a built-in preset, a shipped preset file, or a preset file's path."""
    text = str(name_or_path)
    if text in PRESETS:
        return PRESETS[text]
    if text.endswith(".toml") or "/" in text or "\\" in text:
        path = Path(text)
        try:
            data_text = path.read_text(encoding="utf-8")
        except OSError as e:
            raise UnknownNameError(
                f"preset file {text!r}: cannot read it ({e.strerror}); "
                "give a preset name or the path of a preset .toml"
            ) from None
        return _from_text(data_text, str(path), expected_name=None)
    if text in file_preset_names():
        resource = resources.files(_PACKAGE).joinpath(_DIR, f"{text}.toml")
        source = f"controller preset {text} ({_DIR}/{text}.toml)"
        return _from_text(resource.read_text(encoding="utf-8"), source, expected_name=text)
    raise UnknownNameError(
        f"controller preset {text!r} is not registered; expected one of "
        + ", ".join(preset_names())
        + " or the path of a preset .toml"
    )


def _from_text(text: str, source: str, expected_name: str | None) -> GuidanceConfig:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{source}: malformed TOML ({e})") from None
    unknown = set(data) - {"name", "base", "description", "controller"}
    if unknown:
        raise ConfigError(
            f"{source}: {sorted(unknown)[0]}: unknown key; a preset file has name, base, "
            "description and a [controller] table"
        )
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise ConfigError(f"{source}: name = {name!r}: expected the preset's name (a string)")
    if expected_name is not None and name != expected_name:
        raise ConfigError(f"{source}: name = {name!r}: expected {expected_name!r} (the file's)")
    base = data.get("base")
    if base not in PRESETS:
        raise ConfigError(
            f"{source}: base = {base!r}: expected a built-in preset, one of "
            + ", ".join(sorted(PRESETS))
        )
    table = data.get("controller", {})
    if not isinstance(table, dict):
        raise ConfigError(f"{source}: controller = {table!r}: expected a table")
    return apply_keys(PRESETS[base], flatten(table), source)


def flatten(table: dict[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    """A nested TOML table as (dotted key, value) pairs, in order."""
    out = []
    for key, value in table.items():
        if isinstance(value, dict):
            out.extend(flatten(value, f"{prefix}{key}."))
        else:
            out.append((f"{prefix}{key}", value))
    return out


def write_preset_file(
    path: Path, name: str, base: str, description: str, values: dict[str, Any], notes: list[str]
) -> None:
    """A preset file (whole or not at all): `values` are controller keys, dotted below it."""
    if base not in PRESETS:
        raise ValueError(f"base = {base!r}: expected a built-in preset")
    lines = [f"# {note}" for note in notes]
    lines += [
        f"name = {_toml(name)}",
        f"base = {_toml(base)}",
        f"description = {_toml(description)}",
    ]
    lines += ["", "[controller]"]
    for key, value in values.items():
        lines.append(f"{key} = {_toml(value)}")
    text = "\n".join(lines) + "\n"
    _from_text(text, str(path), expected_name=None)  # never write a file that would not load
    write_text_atomic(path, text)


def _toml(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a valid TOML basic string
    if isinstance(value, int | float):
        if math.isfinite(value):
            return repr(value)
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    raise TypeError(f"cannot write {value!r} as TOML")
