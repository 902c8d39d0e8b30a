"""Street layouts: which parts of the map are blocks (built on) and which are streets.

Plan geometry in ENU metres (x east, y north). The layout depends on the spec only, never on
the city seed: `--seed N` changes buildings and clutter, the streets stay where they are.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon, box

from .spec import CitySpec


def city_blocks(spec: CitySpec) -> list[Polygon]:
    """Block polygons (kerb outlines) of a grid or irregular spec, in a fixed order."""
    if spec.layout == "grid":
        return _grid_blocks(spec)
    if spec.layout == "irregular":
        return _irregular_blocks(spec)
    return []


def _grid_origin(spec: CitySpec) -> tuple[float, float, float]:
    """South-west corner (east, north) of the grid's first block, and the block pitch (m)."""
    g = spec.grid
    east_m, north_m = spec.extent_m
    pitch = g.block_m + g.street_m
    width = g.blocks_east * pitch - g.street_m
    height = g.blocks_north * pitch - g.street_m
    return (east_m - width) / 2.0, (north_m - height) / 2.0, pitch


def _grid_blocks(spec: CitySpec) -> list[Polygon]:
    g = spec.grid
    x0, y0, pitch = _grid_origin(spec)
    return [
        box(x0 + i * pitch, y0 + j * pitch, x0 + i * pitch + g.block_m, y0 + j * pitch + g.block_m)
        for j in range(g.blocks_north)
        for i in range(g.blocks_east)
    ]


def grid_street_centres_m(spec: CitySpec) -> tuple[np.ndarray, np.ndarray]:
    """Grid layout: east coordinates of north-south street centre lines, and north coordinates
    of east-west ones, including the two perimeter streets just outside the outer blocks."""
    g = spec.grid
    x0, y0, pitch = _grid_origin(spec)
    east = x0 - g.street_m / 2.0 + pitch * np.arange(g.blocks_east + 1)
    north = y0 - g.street_m / 2.0 + pitch * np.arange(g.blocks_north + 1)
    return east, north


def _irregular_blocks(spec: CitySpec) -> list[Polygon]:
    irr = spec.irregular
    east_m, north_m = spec.extent_m
    m = spec.margin_m
    area = box(m, m, east_m - m, north_m - m)
    if area.is_empty:
        return []
    # Own generator: the layout is part of the spec, independent of the city seed.
    rng = np.random.default_rng(irr.layout_seed)
    streets = []
    for count, angle_deg in ((irr.streets_a, irr.angle_a_deg), (irr.streets_b, irr.angle_b_deg)):
        streets += _street_family(area, count, angle_deg, irr, rng)
    if not streets:
        return [area]
    street_area = shapely.union_all(
        [s.buffer(irr.street_m / 2.0, cap_style="flat") for s in streets]
    )
    rest = area.difference(street_area)
    pieces = list(getattr(rest, "geoms", [rest]))
    blocks = [p for p in pieces if isinstance(p, Polygon) and p.area > 1.0]
    # Fixed order whatever shapely returns: by centroid north, then east.
    blocks.sort(key=lambda p: (round(p.centroid.y, 6), round(p.centroid.x, 6)))
    return blocks


def _street_family(area: Polygon, count: int, angle_deg: float, irr, rng) -> list[LineString]:
    """`count` roughly parallel straight streets across `area`, jittered in angle and offset."""
    if count == 0:
        return []
    cx, cy = area.centroid.x, area.centroid.y
    xmin, ymin, xmax, ymax = area.bounds
    reach = math.hypot(xmax - xmin, ymax - ymin)
    theta = math.radians(angle_deg)
    normal = np.array([-math.sin(theta), math.cos(theta)])
    corners = np.array([[xmin, ymin], [xmin, ymax], [xmax, ymin], [xmax, ymax]]) - [cx, cy]
    lo, hi = (corners @ normal).min(), (corners @ normal).max()
    spacing = (hi - lo) / (count + 1)
    lines = []
    for i in range(count):
        offset = lo + (i + 1) * spacing + irr.spacing_jitter * spacing * rng.uniform(-1.0, 1.0)
        t = theta + math.radians(irr.angle_jitter_deg) * rng.uniform(-1.0, 1.0)
        d = np.array([math.cos(t), math.sin(t)])
        p = np.array([cx, cy]) + offset * normal
        lines.append(LineString([p - reach * d, p + reach * d]))
    return lines
