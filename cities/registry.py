"""Named city presets: TOML specs shipped in ``sim3d.cities/presets/``, found through
importlib.resources so they load from a wheel as well as from a checkout."""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

from sim3d.errors import ConfigError, UnknownNameError

from .spec import CitySpec, city_spec_from_mapping, load_city_spec

_PACKAGE = "sim3d.cities"
_DIR = "presets"


def preset_names() -> list[str]:
    """Names of the registered presets, sorted."""
    folder = resources.files(_PACKAGE).joinpath(_DIR)
    return sorted(p.name[: -len(".toml")] for p in folder.iterdir() if p.name.endswith(".toml"))


def load_preset(name: str) -> CitySpec:
    """The spec of preset `name` (UnknownNameError listing the presets if there is none)."""
    names = preset_names()
    if name not in names:
        raise UnknownNameError(
            f"city {name!r}: no such preset; expected one of {', '.join(names)}"
            " or a path to a .toml spec"
        )
    resource = resources.files(_PACKAGE).joinpath(_DIR, f"{name}.toml")
    source = f"preset {name} ({_DIR}/{name}.toml)"
    try:
        data = tomllib.loads(resource.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{source}: malformed TOML ({e})") from None
    spec = city_spec_from_mapping(data, source)
    if spec.name != name:
        raise ConfigError(f"{source}: name = {spec.name!r}: expected {name!r} (the file's name)")
    return spec


def resolve_city_spec(name_or_path: str | Path) -> tuple[CitySpec, str]:
    """A preset name or a path to a .toml spec -> (spec, where it came from)."""
    text = str(name_or_path)
    looks_like_path = text.endswith(".toml") or "/" in text or "\\" in text
    if looks_like_path or (isinstance(name_or_path, Path) and Path(text).exists()):
        path = Path(text)
        return load_city_spec(path), str(path)
    return load_preset(text), f"preset {text}"
