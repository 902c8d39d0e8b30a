"""What the world answers: the hits of a batch of rays and the sweep of a sphere along a path
(`sim3d.environment.world.World`), in NED; frozen records with their units."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim3d.cities.model import ObstacleKind


@dataclass(frozen=True)
class RayHits:
    """Results of `World.cast_rays`, one entry per ray.

    distance_m: (N,) float, metres along the ray to the first surface; NaN on a miss within
        range or when the ray starts inside a solid.
    kind: (N,) int8 `ObstacleKind` values: what was hit (NONE on a miss), or the solid the ray
        started inside.
    started_inside: (N,) bool, the ray's origin is inside a solid (including below the ground).
    """

    distance_m: np.ndarray
    kind: np.ndarray
    started_inside: np.ndarray


@dataclass(frozen=True)
class SweptPath:
    """What `World.sweep_sphere` found along a path.

    clearance_m: the path end's distance to the nearest building, clutter or wall surface
        (inf if none within the search); nearest: that surface's kind.
    contact: what the swept sphere touched first (NONE if nothing); contact_segment: the index
        i of the first segment path[i-1] -> path[i] that touches it, 0 if none.
    """

    clearance_m: float
    nearest: ObstacleKind
    contact: ObstacleKind
    contact_segment: int
