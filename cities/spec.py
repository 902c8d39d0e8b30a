"""City specs: frozen, validated dataclasses loaded from TOML (see docs/cities.md).

A spec names everything a city generator needs; with a seed it fixes the city bit for bit.
Plan coordinates of the map run east 0..extent_east_m and north 0..extent_north_m (ENU x, y);
mission points are given as north/east metres (NED order) and altitude above the ground.

Three layouts:
* ``grid``: a regular street grid (`GridSpec`), blocks split into several buildings;
* ``irregular``: two families of straight streets at jittered angles and spacings
  (`IrregularSpec`); its street network comes from its own ``layout_seed``, so the city seed
  never moves a street;
* ``explicit``: hand-designed cities, a list of building polygons and clutter items.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from sim3d.errors import ConfigError
from sim3d.tomlconfig import from_mapping, load_toml

from .explicit import (
    ExplicitBuilding,
    ExplicitClutter,
    check_explicit_buildings,
    check_explicit_clutter,
)
from .validate import MAX_BUILDINGS, MAX_CLUTTER_ITEMS, MAX_MAP_SIDE_M
from .validate import fraction as _fraction
from .validate import height as _height
from .validate import non_negative as _non_negative
from .validate import ordered as _ordered
from .validate import positive as _positive


@dataclass(frozen=True)
class GridSpec:
    """A regular grid: square blocks separated by streets, centred in the map."""

    blocks_east: int = 6
    blocks_north: int = 6
    block_m: float = 80.0  # block side (kerb to kerb)
    street_m: float = 40.0  # street width (kerb to kerb)

    def __post_init__(self) -> None:
        for name in ("blocks_east", "blocks_north"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} = {getattr(self, name)!r}: expected >= 1")
        _positive("block_m", self.block_m)
        _positive("street_m", self.street_m)


@dataclass(frozen=True)
class IrregularSpec:
    """A non-grid district: two families of straight streets crossing the city area."""

    layout_seed: int = 0  # fixes the streets; the city seed does not move them
    streets_a: int = 5  # streets in the first family
    streets_b: int = 5
    angle_a_deg: float = 15.0  # mean direction of the first family, from east, counter-clockwise
    angle_b_deg: float = 100.0
    angle_jitter_deg: float = 12.0  # each street's direction varies by up to this much
    spacing_jitter: float = 0.3  # fraction of the mean spacing each street may shift
    street_m: float = 30.0

    def __post_init__(self) -> None:
        for name in ("streets_a", "streets_b"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} = {getattr(self, name)!r}: expected >= 0")
        _non_negative("angle_jitter_deg", self.angle_jitter_deg)
        if not 0.0 <= self.spacing_jitter < 0.5:
            raise ValueError(f"spacing_jitter = {self.spacing_jitter!r}: expected in [0, 0.5)")
        _positive("street_m", self.street_m)


@dataclass(frozen=True)
class BuildingsSpec:
    """How blocks become buildings: lots, footprint shapes, heights (metres)."""

    lot_m: float = 40.0  # blocks are split until lots are about this wide
    alley_m: float = 3.0  # gap between neighbouring buildings of a block
    setback_m: float = 2.0  # gap between the kerb and the buildings
    min_footprint_m2: float = 60.0  # smaller pieces are dropped
    height_min_m: float = 40.0
    height_max_m: float = 80.0
    low_fraction: float = 0.15  # share of low buildings, which the MAV overflies
    low_height_min_m: float = 10.0
    low_height_max_m: float = 20.0
    l_fraction: float = 0.2  # share of L-shaped footprints
    u_fraction: float = 0.1  # share of U-shaped footprints
    irregular_fraction: float = 0.1  # share of irregular (chamfered, skewed) footprints
    vacant_fraction: float = 0.0  # share of empty lots (plazas, car parks)

    def __post_init__(self) -> None:
        _positive("lot_m", self.lot_m)
        # Buildings of one mesh must never touch: World's containment test needs the gap.
        if not self.alley_m >= 0.5:
            raise ValueError(f"alley_m = {self.alley_m!r}: expected >= 0.5")
        _non_negative("setback_m", self.setback_m)
        _positive("min_footprint_m2", self.min_footprint_m2)
        _positive("height_min_m", self.height_min_m)
        _ordered("height_max_m", self.height_min_m, self.height_max_m)
        _height("height_max_m", self.height_max_m)
        _positive("low_height_min_m", self.low_height_min_m)
        _ordered("low_height_max_m", self.low_height_min_m, self.low_height_max_m)
        _height("low_height_max_m", self.low_height_max_m)
        for name in (
            "low_fraction",
            "l_fraction",
            "u_fraction",
            "irregular_fraction",
            "vacant_fraction",
        ):
            _fraction(name, getattr(self, name))
        shaped = self.l_fraction + self.u_fraction + self.irregular_fraction
        if shaped > 1.0:
            raise ValueError(
                f"irregular_fraction = {self.irregular_fraction!r}: l_fraction + u_fraction + "
                f"irregular_fraction = {shaped:g}, expected <= 1"
            )


@dataclass(frozen=True)
class ClutterSpec:
    """Street clutter along the kerbs: lamp posts, traffic-light masts, signs and trees."""

    lamp_posts: bool = True
    traffic_lights: bool = True  # at block corners
    signs: bool = True
    trees: bool = True
    spacing_m: float = 15.0  # slots along each kerb; each slot holds at most one item
    fill_fraction: float = 0.7  # share of slots that hold an item
    offset_m: float = 2.5  # from the kerb into the street
    lamp_height_m: float = 8.0
    traffic_light_height_m: float = 6.0
    sign_height_m: float = 3.0
    tree_height_min_m: float = 6.0
    tree_height_max_m: float = 12.0
    tree_crown_radius_m: float = 2.0

    def __post_init__(self) -> None:
        _positive("spacing_m", self.spacing_m)
        _fraction("fill_fraction", self.fill_fraction)
        _positive("offset_m", self.offset_m)
        for name in ("lamp_height_m", "traffic_light_height_m", "sign_height_m"):
            if not getattr(self, name) >= 1.5:
                raise ValueError(f"{name} = {getattr(self, name)!r}: expected >= 1.5")
        for name in ("lamp_height_m", "traffic_light_height_m", "sign_height_m"):
            _height(name, getattr(self, name))
        _positive("tree_height_min_m", self.tree_height_min_m)
        _ordered("tree_height_max_m", self.tree_height_min_m, self.tree_height_max_m)
        _height("tree_height_max_m", self.tree_height_max_m)
        _positive("tree_crown_radius_m", self.tree_crown_radius_m)
        # Crowns must stay in the street and items in their own slot (never touching).
        if self.tree_crown_radius_m > self.offset_m:
            raise ValueError(
                f"tree_crown_radius_m = {self.tree_crown_radius_m!r}: expected <= offset_m "
                f"({self.offset_m!r}) so crowns stay clear of the buildings"
            )
        if self.spacing_m < 2.0 * self.tree_crown_radius_m + 1.0:
            raise ValueError(
                f"spacing_m = {self.spacing_m!r}: expected >= 2 * tree_crown_radius_m + 1"
            )
        if self.tree_height_min_m < 2.0 * self.tree_crown_radius_m:
            raise ValueError(
                f"tree_height_min_m = {self.tree_height_min_m!r}: expected >= "
                "2 * tree_crown_radius_m (the crown sits on a trunk)"
            )

    @property
    def any(self) -> bool:
        """Whether any clutter type is switched on."""
        return self.lamp_posts or self.traffic_lights or self.signs or self.trees


@dataclass(frozen=True)
class WallsSpec:
    """The map-edge walls, just outside the map extent."""

    enabled: bool = True
    height_m: float | None = None  # None: as tall as the tallest building
    thickness_m: float = 2.0

    def __post_init__(self) -> None:
        if self.height_m is not None:
            _height("height_m", self.height_m)
        _positive("thickness_m", self.thickness_m)


@dataclass(frozen=True)
class MissionSpec:
    """A default mission: start, initial heading and altitude, waypoints (NED north/east, m)."""

    start_north_m: float
    start_east_m: float
    altitude_m: float
    heading_deg: float  # from north, positive toward east
    waypoints: tuple[tuple[float, float], ...]  # [north_m, east_m] each
    acceptance_radius_m: float = 20.0
    airspeed_mps: float = 10.0
    # The controller preset this mission was designed for (None: the simulator's default);
    # a scenario that names its own preset wins.
    controller_preset: str | None = None

    def __post_init__(self) -> None:
        _positive("altitude_m", self.altitude_m)
        if not self.waypoints:
            raise ValueError("waypoints = []: expected at least one [north_m, east_m] point")
        _positive("acceptance_radius_m", self.acceptance_radius_m)
        _positive("airspeed_mps", self.airspeed_mps)


@dataclass(frozen=True)
class CitySpec:
    """Everything that defines a city, except the seed (which has a default here)."""

    name: str
    description: str = ""
    attribution: str = ""  # whose data it is (an imported map: OpenStreetMap's licence line)
    seed: int = 0
    layout: Literal["grid", "irregular", "explicit"] = "grid"
    margin_m: float = 60.0  # open ground between the city area and the map edge (grid/irregular)
    extent_east_m: float | None = None  # map size; required for irregular and explicit
    extent_north_m: float | None = None
    grid: GridSpec = field(default_factory=GridSpec)
    irregular: IrregularSpec = field(default_factory=IrregularSpec)
    buildings: BuildingsSpec = field(default_factory=BuildingsSpec)
    clutter: ClutterSpec = field(default_factory=ClutterSpec)
    walls: WallsSpec = field(default_factory=WallsSpec)
    building: tuple[ExplicitBuilding, ...] = ()  # explicit layout: [[building]] tables
    clutter_item: tuple[ExplicitClutter, ...] = ()  # explicit layout: [[clutter_item]] tables
    mission: MissionSpec | None = None

    def __post_init__(self) -> None:
        if not self.name.strip():
            raise ValueError(f"name = {self.name!r}: expected a non-empty name")
        if self.seed < 0:
            raise ValueError(f"seed = {self.seed!r}: expected >= 0")
        _non_negative("margin_m", self.margin_m)
        for name in ("extent_east_m", "extent_north_m"):
            value = getattr(self, name)
            if value is not None:
                _positive(name, value)
            elif self.layout != "grid":
                raise ValueError(
                    f"{name} = None: expected a size in metres for layout = {self.layout!r}"
                )
        if self.layout == "explicit" and not self.building:
            raise ValueError("building = []: expected [[building]] tables for layout = 'explicit'")
        if self.layout == "explicit":
            check_explicit_buildings(self.building, self.extent_m)
        if self.layout != "explicit" and (self.building or self.clutter_item):
            raise ValueError(
                f"layout = {self.layout!r}: [[building]] and [[clutter_item]] need "
                "layout = 'explicit'"
            )
        east, north = self.extent_m
        if max(east, north) > MAX_MAP_SIDE_M:
            raise ValueError(
                f"map size {east:.0f} x {north:.0f} m: expected at most {MAX_MAP_SIDE_M:.0f} m a "
                "side (larger cities do not fit a flight's memory; check the sizes and counts)"
            )
        if self.layout == "grid":
            self._check_grid_fits()
        if self.layout == "explicit":
            check_explicit_clutter(self.building, self.clutter_item, self.extent_m)
        else:
            self._check_piece_counts()

    def _check_grid_fits(self) -> None:
        g = self.grid
        for name, blocks, given in (
            ("extent_east_m", g.blocks_east, self.extent_east_m),
            ("extent_north_m", g.blocks_north, self.extent_north_m),
        ):
            needed = blocks * g.block_m + (blocks - 1) * g.street_m
            if given is not None and given < needed:
                raise ValueError(
                    f"{name} = {given!r}: the grid needs {needed:g} m ({blocks} blocks of "
                    f"{g.block_m:g} m, {blocks - 1} streets of {g.street_m:g} m); expected >= "
                    f"{needed:g}, or fewer or smaller blocks (or leave the extent out)"
                )

    def estimated_pieces(self) -> tuple[int, int]:
        """(lots, clutter slots) this spec asks for, estimated before generation: every block
        cut into lots of lot_m, every kerb into slots of spacing_m (grid_a: 144 lots, 171
        buildings; explicit: the buildings and items listed). What the caps and the CLI's
        "a large city" note go by."""
        if self.layout == "explicit":
            return len(self.building), len(self.clutter_item)
        east, north = self.extent_m
        city_east = max(east - 2.0 * self.margin_m, 0.0)
        city_north = max(north - 2.0 * self.margin_m, 0.0)
        if self.layout == "grid":
            g = self.grid
            blocks = g.blocks_east * g.blocks_north
            lots = blocks * math.ceil(g.block_m / self.buildings.lot_m) ** 2
            kerb_m = blocks * 4.0 * g.block_m
        else:
            lot = self.buildings.lot_m
            lots = math.ceil(city_east / lot) * math.ceil(city_north / lot)
            streets = self.irregular.streets_a + self.irregular.streets_b + 1
            kerb_m = 2.0 * streets * math.hypot(city_east, city_north)
        slots = math.ceil(kerb_m / self.clutter.spacing_m) if self.clutter.any else 0
        return lots, slots

    def _check_piece_counts(self) -> None:
        """Refuse specs whose lots or clutter slots would number in the millions, naming the key
        that makes them so, before anything is generated."""
        lots, slots = self.estimated_pieces()
        if lots > MAX_BUILDINGS:
            raise ValueError(
                f"buildings.lot_m = {self.buildings.lot_m!r}: about {lots:,} lots in this city; "
                f"expected at most {MAX_BUILDINGS:,} (larger lots, or fewer blocks)"
            )
        if slots > MAX_CLUTTER_ITEMS:
            raise ValueError(
                f"clutter.spacing_m = {self.clutter.spacing_m!r}: about {slots:,} clutter "
                f"slots along the kerbs; expected at most {MAX_CLUTTER_ITEMS:,} (a wider spacing)"
            )

    @property
    def extent_m(self) -> tuple[float, float]:
        """(east, north) size of the map in metres."""
        if self.layout == "grid" and (self.extent_east_m is None or self.extent_north_m is None):
            g = self.grid
            east = g.blocks_east * g.block_m + (g.blocks_east - 1) * g.street_m
            north = g.blocks_north * g.block_m + (g.blocks_north - 1) * g.street_m
            return (
                self.extent_east_m or east + 2.0 * self.margin_m,
                self.extent_north_m or north + 2.0 * self.margin_m,
            )
        assert self.extent_east_m is not None and self.extent_north_m is not None
        return (self.extent_east_m, self.extent_north_m)


# What each layout reads beyond the common keys (name, description, seed, layout, walls,
# mission); a table it would ignore is refused rather than silently dropped.
_EXTENT = {"extent_east_m", "extent_north_m"}
_LAYOUT_KEYS = {
    "grid": {"grid", "buildings", "clutter", "margin_m", *_EXTENT},
    "irregular": {"irregular", "buildings", "clutter", "margin_m", *_EXTENT},
    "explicit": {"building", "clutter_item", "clutter", *_EXTENT},
}


def check_keys_used(spec: CitySpec, dotted_keys, source: str) -> None:
    """Refuse a spec key (`grid.street_m`, `margin_m`) that `spec`'s layout does not read: it
    would be silently ignored (a sweep of street_m over an irregular city flies one city)."""
    layout_only = set().union(*_LAYOUT_KEYS.values())
    for dotted in sorted(dotted_keys):
        table, _, rest = dotted.partition(".")
        if table in layout_only and table not in _LAYOUT_KEYS[spec.layout]:
            raise ConfigError(
                f"{source}: {dotted}: not used by layout = {spec.layout!r} (it would be "
                "ignored); remove it, or set the layout that reads it"
            )
        if spec.layout == "explicit" and table == "clutter" and rest != "tree_crown_radius_m":
            # Explicit cities take their clutter items as listed; only the crown radius applies.
            raise ConfigError(
                f"{source}: {dotted}: not used by layout = 'explicit' (its clutter is the "
                "[[clutter_item]] list; only clutter.tree_crown_radius_m applies)"
            )


def city_spec_from_mapping(data: dict, source: str) -> CitySpec:
    """A `CitySpec` from a parsed TOML mapping; `source` names the file in errors."""
    spec = from_mapping(CitySpec, data, source)
    keys = [k for k, v in data.items() if not isinstance(v, dict)]
    keys += [f"{k}.{sub}" for k, v in data.items() if isinstance(v, dict) for sub in v]
    check_keys_used(spec, keys, source)
    return spec


def load_city_spec(path: Path) -> CitySpec:
    """Load and validate a city spec file (raises `ConfigError` naming file, key and value)."""
    return city_spec_from_mapping(load_toml(path), str(path))
