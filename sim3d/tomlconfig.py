"""Frozen dataclasses from TOML: one loader for city specs, scenarios and controller presets.

Every config in the project is a frozen dataclass whose fields carry defaults and units. This
module turns a TOML table into such a dataclass and refuses, in one line that names the file, the
key, the bad value and what was expected: unknown keys, wrong types, NaN and infinities.
Range checks belong to each dataclass's ``__post_init__`` (raise ``ValueError("key: ...")``);
the loader re-raises them as `ConfigError` with the file and the dotted key prefixed.

Nothing in a file is ever executed: values are TOML scalars, arrays and tables, nothing else.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import tomllib
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

from sim3d.errors import ConfigError

T = TypeVar("T")

# Keys that were renamed: a file or --param with the old name is told the new one.
RENAMED_KEYS = {"bank_limit_rad": "bank_limit_deg, in degrees (0.6981 rad = 40 deg)"}


def _unknown_key(where: str, name: str, fields: Any) -> ConfigError:
    if name in RENAMED_KEYS:
        return ConfigError(f"{where}{name}: renamed; use {RENAMED_KEYS[name]}")
    return ConfigError(f"{where}{name}: unknown key; expected one of {', '.join(sorted(fields))}")


def finite(value: Any) -> bool:
    """A real, finite number (int or float, not NaN or an infinity)."""
    return isinstance(value, int | float) and math.isfinite(value)


def require(name: str, value: Any, ok: bool, expected: str) -> None:
    """The one check of a config value, for every ``__post_init__`` in sim3d: unless `ok`,
    ``ValueError("name = value: expected ...")``, which the loader names with its file and key.
    (controllers/config.py has its own copy, same signature: flight software imports no sim3d.)
    """
    if not ok:
        raise ValueError(f"{name} = {value!r}: expected {expected}")


def load_toml(path: Path) -> dict[str, Any]:
    """Parse a TOML file, with a one-line `ConfigError` for a missing or malformed file."""
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a directory, expected a .toml file") from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{path}: malformed TOML ({e})") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a UTF-8 text file, expected TOML") from None


def from_mapping(cls: type[T], data: Any, source: str = "<config>", key: str = "") -> T:
    """Build dataclass `cls` from a mapping, checking keys and types recursively.

    `source` names the file in errors; `key` is the dotted path of `data` inside it.
    """
    where = f"{source}: {key}" if key else source
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a table, got {data!r}")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise _unknown_key(f"{where}{'.' if key else ': '}", unknown[0], fields)
    required = [
        name
        for name, f in fields.items()
        if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    ]
    missing = [name for name in required if name not in data]
    if missing:  # a partial table: name every key it lacks, not the constructor's signature
        needs = f"; [{key}] needs {', '.join(required)}" if key and len(required) > 1 else ""
        raise ConfigError(f"{where}: missing {', '.join(missing)}{needs}")
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for name, value in data.items():
        dotted = f"{key}.{name}" if key else name
        kwargs[name] = _convert(hints[name], value, source, dotted)
    try:
        return cls(**kwargs)
    except ValueError as e:
        msg = str(e)
        # __post_init__ messages start with the field name; prefix the table's path.
        raise ConfigError(f"{source}: {key + '.' if key else ''}{msg}") from None
    except TypeError as e:
        raise ConfigError(f"{where}: {e}") from None


def _convert(tp: Any, value: Any, source: str, key: str) -> Any:
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        non_none = [a for a in args if a is not type(None)]
        errors = []
        for arg in non_none:
            try:
                return _convert(arg, value, source, key)
            except ConfigError as e:
                errors.append(e)
        raise errors[0]
    if dataclasses.is_dataclass(tp):
        return from_mapping(tp, value, source, key)
    if origin is tuple:
        if not isinstance(value, list | tuple):
            raise _type_error(source, key, value, "an array")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(args[0], v, source, f"{key}[{i}]") for i, v in enumerate(value))
        if len(args) != len(value):
            raise _type_error(source, key, value, f"an array of {len(args)} values")
        pairs = enumerate(zip(args, value, strict=True))
        return tuple(_convert(a, v, source, f"{key}[{i}]") for i, (a, v) in pairs)
    if origin is typing.Literal:
        if value not in args:
            raise _type_error(source, key, value, "one of " + ", ".join(repr(a) for a in args))
        return value
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        try:
            return tp(value)
        except ValueError:
            names = ", ".join(repr(m.value) for m in tp)
            raise _type_error(source, key, value, f"one of {names}") from None
    if tp is bool:
        if not isinstance(value, bool):
            raise _type_error(source, key, value, "true or false")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise _type_error(source, key, value, "an integer")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise _type_error(source, key, value, "a number")
        if not math.isfinite(value):
            raise _type_error(source, key, value, "a finite number")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise _type_error(source, key, value, "a string")
        return value
    if tp is Any:
        return value
    raise ConfigError(f"{source}: {key}: unsupported config type {tp!r}")


def _type_error(source: str, key: str, value: Any, expected: str) -> ConfigError:
    return ConfigError(f"{source}: {key} = {value!r}: expected {expected}")


def replace_dotted(obj: T, dotted_key: str, value: Any, source: str = "command line") -> T:
    """Return `obj` with the field at `dotted_key` (``"sensor.alpha_deg"``) set to `value`.

    `value` is converted and validated as if it came from a file, so a CLI override gets the
    same one-line errors as a bad TOML key.
    """
    return _replace_path(obj, dotted_key.split("."), value, source, "")


def _replace_path(obj: Any, parts: list[str], value: Any, source: str, parent: str) -> Any:
    head, rest = parts[0], parts[1:]
    full = f"{parent}{head}"
    fields = {f.name: f for f in dataclasses.fields(obj) if f.init}
    if head not in fields:
        raise _unknown_key(f"{source}: {parent}", head, fields)
    current = getattr(obj, head)
    if rest:
        if not dataclasses.is_dataclass(current):
            raise ConfigError(f"{source}: {full} has no sub-keys ({'.'.join(rest)})")
        new = _replace_path(current, rest, value, source, f"{full}.")
    else:
        hint = typing.get_type_hints(type(obj))[head]
        new = _convert(hint, value, source, full)
    try:
        return dataclasses.replace(obj, **{head: new})
    except ValueError as e:
        # __post_init__ messages start with the field name; prefix the table's path.
        raise ConfigError(f"{source}: {parent}{e}") from None


def parse_override(text: str) -> tuple[str, Any]:
    """Parse ``key=value`` from the command line; the value is read as a TOML value.

    Bare words that are not valid TOML (``policy=sum``) are taken as strings.
    """
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"override {text!r}: expected KEY=VALUE, e.g. sensor.alpha_deg=40")
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    return key.strip(), value
