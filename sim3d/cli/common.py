"""What the subcommands share: scenario keys as options, and a one-line progress display."""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import Any

from sim3d.config.scenario import leaf_options
from sim3d.tomlconfig import parse_override

_KEY_PREFIX = "key:"
_OWN_OPTIONS = ("city", "seed")  # every subcommand has its own --city and --seed


def add_scenario_keys(parser: argparse.ArgumentParser, title: str, description: str,
                      show_defaults: bool = True) -> None:  # fmt: skip
    """One `--section.key V` option per leaf of the scenario (generated: help cannot drift)."""
    from sim3d.config.controller_presets import preset_names

    group = parser.add_argument_group(title, description)
    for key, default, type_name in leaf_options():
        if key in _OWN_OPTIONS:
            continue
        if key == "controller_preset":
            type_name = f"one of {', '.join(preset_names())}, or a preset file (.toml)"
        shown = type_name
        if show_defaults:
            shown += f" (default: {_default_text(key, default)})"
        group.add_argument(
            f"--{key}", dest=_KEY_PREFIX + key, metavar="V", default=argparse.SUPPRESS, help=shown
        )


def scenario_keys(args: argparse.Namespace) -> list[tuple[str, Any]]:
    """(dotted key, value) of every scenario key given on the command line (values as TOML)."""
    out = []
    for dest, raw in vars(args).items():
        if dest.startswith(_KEY_PREFIX):
            key = dest[len(_KEY_PREFIX) :]
            out.append((key, parse_override(f"{key}={raw}")[1]))
    return out


# What an unset (None) key means, for --help: the value comes from elsewhere.
_UNSET = {
    "controller_preset": "the city's mission's, else robust_3d",
    "mission.time_limit_s": "3 x the straight line / airspeed + 60 s",
}
_UNSET.update(
    {f"mission.{k}": "the city's mission" for k in (
        "start_north_m", "start_east_m", "altitude_m", "heading_deg", "airspeed_mps",
        "waypoints", "acceptance_radius_m",
    )}
)  # fmt: skip


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows "(default: X)" only where it says something: not for None, False or a default the
    help text already names."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if action.default in (None, False, argparse.SUPPRESS) or "default" in text:
            return text
        return super()._get_help_string(action)


def _default_text(key: str, default: Any) -> str:
    if default is not None:
        return _show(default)
    if key.startswith("faults."):  # faults.left.stuck_at_s and the like
        return "never"
    return _UNSET.get(key, "unset")


def _show(value: Any) -> str:
    if isinstance(value, bool):  # as a TOML value is written, the way the option takes it
        return str(value).lower()
    if isinstance(value, float) and math.isfinite(value):
        return f"{value:g}"
    return str(value)


class ProgressLine:
    """One line on stderr, redrawn at most every `min_interval_s`: a bar and a caller's text."""

    def __init__(self, width: int = 30, min_interval_s: float = 0.1) -> None:
        self.width, self.min_interval_s = width, min_interval_s
        self._last = -math.inf
        self._longest = 0

    def show(self, fraction: float, text: str, force: bool = False) -> None:
        now = time.monotonic()
        if not force and now - self._last < self.min_interval_s:
            return
        self._last = now
        filled = int(min(max(fraction, 0.0), 1.0) * self.width)
        line = f"[{'#' * filled}{'.' * (self.width - filled)}] {text} "
        self._longest = max(self._longest, len(line))
        sys.stderr.write("\r" + line)
        sys.stderr.flush()

    def finish(self) -> None:
        sys.stderr.write("\r" + " " * self._longest + "\r")
        sys.stderr.flush()


# Above these estimates a city takes seconds to a minute to generate: say so before the wait.
LARGE_CITY_LOTS, LARGE_CITY_SLOTS = 5_000, 50_000


def note_large_city(spec) -> None:
    """One line on stderr before generating a city that takes a while (a silent minute looks
    like a hang); `spec` is a `CitySpec`."""
    lots, slots = spec.estimated_pieces()
    if lots > LARGE_CITY_LOTS or slots > LARGE_CITY_SLOTS:
        print(
            f"sim3d: generating {spec.name}: about {lots:,} lots and {slots:,} clutter slots "
            "(a large city: up to a minute)",
            file=sys.stderr,
        )
