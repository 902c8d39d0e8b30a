"""The small checks every city spec table uses, and the caps on a city's size."""

from __future__ import annotations


def positive(name: str, value: float) -> None:
    if not value > 0.0:
        raise ValueError(f"{name} = {value!r}: expected > 0")


def non_negative(name: str, value: float) -> None:
    if not value >= 0.0:
        raise ValueError(f"{name} = {value!r}: expected >= 0")


def fraction(name: str, value: float) -> None:
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{name} = {value!r}: expected a fraction in [0, 1]")


def ordered(name: str, lo: float, hi: float) -> None:
    if not lo <= hi:
        raise ValueError(f"{name} = {hi!r}: expected >= the matching _min ({lo!r})")


# An absurd size (a typo of a few zeros) is refused before any mesh is built: 10 km a side is
# ~6 times the area of the largest city benchmarked (tools/bench_cities.py, 17,003 buildings).
MAX_MAP_SIDE_M = 10_000.0
# Within 10 km a tiny lot or clutter spacing still asks for millions of pieces (hours of
# meshing). The caps are on the estimate (`CitySpec.estimated_pieces`): 80 x 80 blocks of grid_a
# (25,600 lots, 136,533 slots) gave 21,735 buildings in 17 s and 0.76 GB; at the caps, about a
# minute and a few GB.
MAX_BUILDINGS = 50_000
MAX_CLUTTER_ITEMS = 500_000
# Taller than any building standing (828 m); a height of 1e9 m is a typo, not a city.
MAX_HEIGHT_M = 1_000.0


def height(name: str, value: float) -> None:
    positive(name, value)
    if value > MAX_HEIGHT_M:
        raise ValueError(f"{name} = {value!r}: expected at most {MAX_HEIGHT_M:g} m")
