"""Street clutter: where lamp posts, traffic-light masts, signs and trees stand.

Items stand on a line `offset_m` outside each block's kerb (in the street), in slots
`spacing_m` apart; traffic-light masts stand at the block corners with their arm over the
junction. Each slot holds at most one item, so items never touch (see `ClutterSpec`).
Plan geometry in ENU metres; headings from north toward east.
"""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import Polygon

from .model import ClutterItem
from .spec import ClutterSpec, ExplicitClutter

# Plan reach of each item type around its post (m), matching cities.meshing's templates.
LAMP_ARM_M = 1.6
TRAFFIC_ARM_M = 3.9
SIGN_HALF_WIDTH_M = 0.4
_CORNER_TURN_DEG = 30.0  # a kerb vertex turning more than this is a block corner


def street_clutter(
    blocks: list[Polygon], spec: ClutterSpec, rng: np.random.Generator
) -> list[ClutterItem]:
    """Clutter along the kerbs of `blocks` (the kerb outlines, before any setback)."""
    kinds = [
        k
        for k, on in (("lamp_post", spec.lamp_posts), ("sign", spec.signs), ("tree", spec.trees))
        if on
    ]
    weights = np.array([{"lamp_post": 0.4, "sign": 0.2, "tree": 0.4}[k] for k in kinds])
    items: list[ClutterItem] = []
    for block in blocks:
        line = block.buffer(spec.offset_m, join_style="mitre", mitre_limit=2.0).exterior
        ring = np.asarray(line.coords)[:-1]
        if not line.is_ccw:
            ring = ring[::-1]
        n = len(ring)
        for i in range(n):
            a, b, nxt = ring[i], ring[(i + 1) % n], ring[(i + 2) % n]
            edge = b - a
            length = float(np.hypot(*edge))
            if length < 1e-6:
                continue
            u = edge / length
            outward = np.array([u[1], -u[0]])  # right of a CCW ring's edge: into the street
            # Slots along the edge, away from both ends (corners hold traffic lights).
            slots = int(length // spec.spacing_m) - 1
            if slots > 0 and kinds:
                gap = length / (slots + 1)
                for s in range(1, slots + 1):
                    if rng.random() >= spec.fill_fraction:
                        continue
                    kind = kinds[int(rng.choice(len(kinds), p=weights / weights.sum()))]
                    p = a + u * gap * s
                    items.append(_item(kind, p, outward, spec, rng))
            if spec.traffic_lights and _is_corner(u, nxt - b):
                # Arm along the bisector of the two edges' outward normals: over the junction.
                u2 = (nxt - b) / max(float(np.hypot(*(nxt - b))), 1e-9)
                bisector = outward + np.array([u2[1], -u2[0]])
                bisector /= max(float(np.hypot(*bisector)), 1e-9)
                items.append(
                    ClutterItem(
                        type="traffic_light",
                        east_m=float(b[0]),
                        north_m=float(b[1]),
                        height_m=spec.traffic_light_height_m,
                        heading_deg=_heading_deg(bisector),
                        radius_m=TRAFFIC_ARM_M,
                    )
                )
    return items


def explicit_clutter(items: tuple[ExplicitClutter, ...], crown_radius_m: float) -> list:
    """`ClutterItem`s of an explicit spec's [[clutter_item]] tables."""
    out = []
    for it in items:
        radius = _reach_m(it.type, min(crown_radius_m, it.height_m / 2.0))
        out.append(
            ClutterItem(
                type=it.type,
                east_m=it.east_m,
                north_m=it.north_m,
                height_m=it.height_m,
                heading_deg=it.heading_deg,
                radius_m=radius,
            )
        )
    return out


def _is_corner(u1: np.ndarray, e2: np.ndarray) -> bool:
    length = float(np.hypot(*e2))
    if length < 1e-6:
        return False
    cos_turn = float(np.dot(u1, e2 / length))
    return cos_turn < math.cos(math.radians(_CORNER_TURN_DEG))


def _item(kind: str, p: np.ndarray, outward: np.ndarray, spec: ClutterSpec, rng) -> ClutterItem:
    heading = _heading_deg(outward)
    if kind == "tree":
        height = float(rng.uniform(spec.tree_height_min_m, spec.tree_height_max_m))
        variant = int(rng.integers(0, 2))
        return ClutterItem(
            "tree", float(p[0]), float(p[1]), height, heading, spec.tree_crown_radius_m, variant
        )
    height = spec.lamp_height_m if kind == "lamp_post" else spec.sign_height_m
    return ClutterItem(kind, float(p[0]), float(p[1]), height, heading, _reach_m(kind, 0.0))


def _reach_m(kind: str, crown_radius_m: float) -> float:
    return {
        "lamp_post": LAMP_ARM_M,
        "traffic_light": TRAFFIC_ARM_M,
        "sign": SIGN_HALF_WIDTH_M,
        "tree": crown_radius_m,
    }[kind]


def _heading_deg(direction_en: np.ndarray) -> float:
    """Heading (deg from north toward east) of an ENU plan direction (east, north)."""
    return math.degrees(math.atan2(direction_en[0], direction_en[1]))
