"""From blocks to buildings: lots, footprint shapes (rectangles, L, U, irregular), heights.

Plan geometry in ENU metres. Every footprint is a valid simple polygon, at least `alley_m`
from every other footprint (World's containment test needs solids that never touch).
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import LineString, Polygon, box
from shapely.geometry.polygon import orient

from .model import Building
from .spec import BuildingsSpec

_MITRE = {"join_style": "mitre", "mitre_limit": 2.0}


def block_buildings(
    blocks: list[Polygon], spec: BuildingsSpec, rng: np.random.Generator
) -> list[Building]:
    """Split each block into lots and put one building (or nothing) on each."""
    buildings = []
    for block in blocks:
        inner = block.buffer(-spec.setback_m, **_MITRE) if spec.setback_m > 0 else block
        for lot in _split(inner, spec, rng):
            if rng.random() < spec.vacant_fraction:
                continue
            footprint = _shape(lot, spec, rng)
            if footprint is None:
                continue
            buildings.append(Building(footprint=footprint, height_m=_height(spec, rng)))
    return buildings


def clean_footprint(geometry, min_area_m2: float) -> Polygon | None:
    """The largest valid polygon of `geometry`, without collinear or repeated vertices, CCW."""
    if geometry.is_empty:
        return None
    if not geometry.is_valid:
        geometry = shapely.make_valid(geometry)
    parts = [g for g in getattr(geometry, "geoms", [geometry]) if isinstance(g, Polygon)]
    if not parts:
        return None
    poly = max(parts, key=lambda p: p.area)
    # Drops collinear points, which would give earcut zero-area triangles.
    poly = poly.simplify(0.01, preserve_topology=True)
    if not isinstance(poly, Polygon) or poly.is_empty or poly.area < min_area_m2:
        return None
    return orient(Polygon(poly.exterior), sign=1.0)


def _frame(poly: Polygon) -> tuple[float, float, float, float, float]:
    """Oriented bounding rectangle: centre x, y, long-axis angle (deg), long, short side (m)."""
    rect = np.asarray(poly.minimum_rotated_rectangle.exterior.coords)[:4]
    e1, e2 = rect[1] - rect[0], rect[2] - rect[1]
    if np.hypot(*e1) < np.hypot(*e2):
        e1, e2 = e2, e1
    centre = rect.mean(axis=0)
    angle = math.degrees(math.atan2(e1[1], e1[0]))
    return centre[0], centre[1], angle, float(np.hypot(*e1)), float(np.hypot(*e2))


def _split(poly: Polygon, spec: BuildingsSpec, rng: np.random.Generator) -> list[Polygon]:
    """Recursively cut across the long side until lots are about `lot_m` wide."""
    if poly.is_empty or poly.area < spec.min_footprint_m2:
        return []
    cx, cy, angle, long_m, _short = _frame(poly)
    if long_m <= spec.lot_m * rng.uniform(1.2, 2.0):
        return [poly]
    t = rng.uniform(0.35, 0.65) - 0.5
    theta = math.radians(angle)
    u = np.array([math.cos(theta), math.sin(theta)])
    v = np.array([-u[1], u[0]])
    p = np.array([cx, cy]) + t * long_m * u
    cut = LineString([p - 2 * long_m * v, p + 2 * long_m * v]).buffer(
        spec.alley_m / 2.0, cap_style="flat"
    )
    rest = poly.difference(cut)
    lots = []
    for piece in getattr(rest, "geoms", [rest]):
        if isinstance(piece, Polygon):
            lots += _split(piece, spec, rng)
    return lots


def _shape(lot: Polygon, spec: BuildingsSpec, rng: np.random.Generator) -> Polygon | None:
    """The building footprint on a lot: the lot itself, or an L, U or irregular cut of it."""
    r = rng.random()
    cx, cy, angle, long_m, short_m = _frame(lot)
    # Work in the lot's own frame (long side along x, centred on 0), then rotate back.
    local = affinity.rotate(affinity.translate(lot, -cx, -cy), -angle, origin=(0, 0))
    hx, hy = long_m / 2.0, short_m / 2.0
    if r < spec.l_fraction:
        fx, fy = rng.uniform(0.35, 0.6), rng.uniform(0.35, 0.6)
        sx, sy = rng.choice([-1.0, 1.0]), rng.choice([-1.0, 1.0])
        local = local.difference(_corner_box(hx, hy, fx * long_m, fy * short_m, sx, sy))
    elif r < spec.l_fraction + spec.u_fraction:
        w = rng.uniform(0.3, 0.45) * long_m
        d = rng.uniform(0.4, 0.6) * short_m
        side = rng.choice([-1.0, 1.0])
        notch = (
            box(-w / 2.0, hy - d, w / 2.0, hy + 1.0)
            if side > 0
            else box(-w / 2.0, -hy - 1.0, w / 2.0, -hy + d)
        )
        local = local.difference(notch)
    elif r < spec.l_fraction + spec.u_fraction + spec.irregular_fraction:
        # Skewed: keep the part of the lot inside a slightly rotated, shrunken rectangle, and
        # chamfer one corner.
        skew = affinity.rotate(
            box(-hx * rng.uniform(0.75, 0.95), -hy * 1.2, hx * rng.uniform(0.75, 0.95), hy * 1.2),
            rng.uniform(-20.0, 20.0),
            origin=(0, 0),
        )
        c = rng.uniform(0.2, 0.45) * short_m
        sx, sy = rng.choice([-1.0, 1.0]), rng.choice([-1.0, 1.0])
        # Triangle cutting the (sx, sy) corner along the line from (hx - c, hy) to (hx, hy - c),
        # extended outward so it covers the corner completely.
        chamfer = Polygon(
            [
                (sx * (hx - c - 1.0), sy * (hy + 1.0)),
                (sx * (hx + 1.0), sy * (hy - c - 1.0)),
                (sx * (hx + 1.0), sy * (hy + 1.0)),
            ]
        )
        local = local.intersection(skew).difference(chamfer)
    footprint = affinity.translate(affinity.rotate(local, angle, origin=(0, 0)), cx, cy)
    return clean_footprint(footprint, spec.min_footprint_m2)


def _corner_box(hx: float, hy: float, w: float, h: float, sx: float, sy: float) -> Polygon:
    """A box covering the (sx, sy) corner of the rectangle [-hx, hx] x [-hy, hy], w x h inside."""
    x0, x1 = (hx - w, hx + 1.0) if sx > 0 else (-hx - 1.0, -hx + w)
    y0, y1 = (hy - h, hy + 1.0) if sy > 0 else (-hy - 1.0, -hy + h)
    return box(x0, y0, x1, y1)


def _height(spec: BuildingsSpec, rng: np.random.Generator) -> float:
    if rng.random() < spec.low_fraction:
        return float(rng.uniform(spec.low_height_min_m, spec.low_height_max_m))
    return float(rng.uniform(spec.height_min_m, spec.height_max_m))
