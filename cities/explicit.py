"""The explicit layout's pieces: hand-placed (or imported) buildings and clutter items, and the
checks a whole list of them must pass (inside the map, apart, clutter in the open)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .validate import height as _height


@dataclass(frozen=True)
class ExplicitBuilding:
    """One hand-placed building: a footprint polygon ([east_m, north_m] vertices), its
    courtyards (`holes_en_m`: rings inside it, open to the sky) and its height."""

    footprint_en_m: tuple[tuple[float, float], ...]
    height_m: float
    holes_en_m: tuple[tuple[tuple[float, float], ...], ...] = ()

    def __post_init__(self) -> None:
        if len(self.footprint_en_m) < 3 or not self.polygon().is_valid or not self.polygon().area:
            raise ValueError(
                f"footprint_en_m = {[list(v) for v in self.footprint_en_m]!r}: expected >= 3 "
                "vertices of a simple polygon (no self-intersection) with non-zero area, its "
                "holes_en_m inside it"
            )
        _height("height_m", self.height_m)

    def polygon(self):
        """The footprint as a shapely Polygon (ENU east/north metres), courtyards as holes."""
        from shapely.geometry import Polygon  # shapely only when explicit specs are used

        return Polygon(self.footprint_en_m, self.holes_en_m)


ClutterType = Literal["lamp_post", "traffic_light", "sign", "tree"]


@dataclass(frozen=True)
class ExplicitClutter:
    """One hand-placed clutter item at [east_m, north_m]."""

    type: ClutterType
    east_m: float
    north_m: float
    height_m: float
    heading_deg: float = 0.0  # where an arm or panel points, from north toward east

    def __post_init__(self) -> None:
        if not self.height_m >= 1.5:
            raise ValueError(f"height_m = {self.height_m!r}: expected >= 1.5")
        _height("height_m", self.height_m)


def check_explicit_buildings(
    buildings: tuple[ExplicitBuilding, ...], extent_m: tuple[float, float]
) -> None:
    """Every footprint inside the map, no two closer than 0.5 m."""
    east_m, north_m = extent_m
    polygons = [b.polygon() for b in buildings]
    for i, p in enumerate(polygons):
        xmin, ymin, xmax, ymax = p.bounds
        if xmin < 0.0 or ymin < 0.0 or xmax > east_m or ymax > north_m:
            raise ValueError(
                f"building[{i}].footprint_en_m bounds {p.bounds}: expected inside the map "
                f"[0, {east_m:g}] x [0, {north_m:g}]"
            )
    # World's containment test needs solids of one mesh that never touch. An STRtree finds
    # the close pairs: an imported city has hundreds of buildings.
    import shapely

    tree = shapely.STRtree(polygons)
    near = tree.query(polygons, predicate="dwithin", distance=0.5)
    pairs = sorted((int(i), int(j)) for i, j in zip(*near, strict=True) if j < i)
    if pairs:
        i, j = pairs[0]
        raise ValueError(
            f"building[{i}].footprint_en_m: touches or overlaps building[{j}]; "
            "expected >= 0.5 m apart (merge them into one polygon)"
        )


def check_explicit_clutter(
    buildings: tuple[ExplicitBuilding, ...],
    items: tuple[ExplicitClutter, ...],
    extent_m: tuple[float, float],
) -> None:
    """Every clutter item inside the map and in the open, >= 0.5 m from every footprint."""
    from shapely.geometry import Point

    east_m, north_m = extent_m
    polygons = [b.polygon() for b in buildings]
    for i, item in enumerate(items):
        where = f"clutter_item[{i}] (east {item.east_m:g} m, north {item.north_m:g} m)"
        if not (0.0 <= item.east_m <= east_m and 0.0 <= item.north_m <= north_m):
            raise ValueError(
                f"{where}: outside the map; expected inside [0, {east_m:g}] x [0, {north_m:g}]"
            )
        point = Point(item.east_m, item.north_m)
        for j, polygon in enumerate(polygons):
            if polygon.distance(point) < 0.5:
                raise ValueError(
                    f"{where}: inside or against building[{j}]; expected in the open, "
                    ">= 0.5 m from every footprint"
                )
