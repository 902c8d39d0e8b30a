"""Mission points against a city: refuse points inside buildings, underground or off the map;
draw free points and start/goal pairs for sweeps.

Works on the city's plan geometry (footprints and clutter reach), not on PyBullet, so it is
cheap and exact for extruded buildings: the clearance of a point is its distance to the
nearest building prism (footprint x [0, height]), clutter cylinder (reach x [0, height]) or
wall. Points are NED-style north/east metres and altitude above the ground.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Point

from sim3d.errors import MissionError

from .model import City
from .spec import MissionSpec


@dataclass(frozen=True)
class Clearance:
    """Clearance of a point: distance to the nearest obstacle (m, negative depth inside one)."""

    distance_m: float
    what: str  # "building 12 (height 55.0 m)", "lamp_post 3", "the map-edge wall"
    inside: bool


class PlanIndex:
    """A city's obstacles as plan shapes with heights, indexed for nearest queries."""

    def __init__(self, city: City):
        self.city = city
        shapes, heights, names = [], [], []
        for i, b in enumerate(city.buildings):
            shapes.append(b.footprint)
            heights.append(b.height_m)
            names.append(f"building {i} (height {b.height_m:.1f} m)")
        for i, c in enumerate(city.clutter):
            shapes.append(Point(c.east_m, c.north_m).buffer(c.radius_m, quad_segs=4))
            heights.append(c.height_m)
            names.append(f"{c.type} {i} (height {c.height_m:.1f} m)")
        self.shapes = shapes
        self.heights_m = np.array(heights, dtype=float)
        self.names = names
        self.tree = shapely.STRtree(shapes)

    def clearance(self, north_m: float, east_m: float, altitude_m: float) -> Clearance:
        """Distance from the point to the nearest prism or wall (ignores the ground)."""
        best = Clearance(math.inf, "nothing", False)
        if self.shapes:
            p = Point(east_m, north_m)
            # Nearest in plan first, then every shape closer in plan than that one's 3D distance.
            idx = int(self.tree.nearest(p))
            bound = self._distance(idx, p, altitude_m)
            candidates = self.tree.query(p.buffer(max(bound, 0.0) + 1e-6, quad_segs=4))
            for i in [idx, *candidates.tolist()]:
                d = self._distance(int(i), p, altitude_m)
                if d < best.distance_m:
                    best = Clearance(d, self.names[int(i)], d < 0.0)
        wall = self._wall_distance(north_m, east_m, altitude_m)
        if wall < best.distance_m:
            best = Clearance(wall, "the map-edge wall", wall < 0.0)
        return best

    def _distance(self, i: int, p: Point, altitude_m: float) -> float:
        shape, height = self.shapes[i], self.heights_m[i]
        if shape.contains(p) and altitude_m <= height:
            # Inside: negative depth to the nearest face (wall or roof).
            return -min(shape.exterior.distance(p), height - altitude_m)
        dxy = shape.distance(p)
        dz = max(0.0, altitude_m - height)
        return math.hypot(dxy, dz)

    def _wall_distance(self, north_m: float, east_m: float, altitude_m: float) -> float:
        if self.city.wall_height_m <= 0.0:
            return math.inf
        east_max, north_max = self.city.extent_m
        dxy = min(east_m, north_m, east_max - east_m, north_max - north_m)
        dz = max(0.0, altitude_m - self.city.wall_height_m)
        return math.hypot(dxy, dz) if dxy >= 0.0 else dxy


_INDEX_CACHE: dict[int, PlanIndex] = {}


def plan_index(city: City) -> PlanIndex:
    """The (cached per city object) `PlanIndex` of a city."""
    index = _INDEX_CACHE.get(id(city))
    if index is None or index.city is not city:
        index = PlanIndex(city)
        _INDEX_CACHE.clear()  # one city at a time is the common case; keep memory bounded
        _INDEX_CACHE[id(city)] = index
    return index


def check_point_free(
    city: City,
    north_m: float,
    east_m: float,
    altitude_m: float,
    what: str,
    min_clearance_m: float = 0.0,
) -> Clearance:
    """Refuse (MissionError) a point off the map, underground, inside or too near an obstacle.

    `what` names the point in the message ("start", "waypoint 2"). Returns its clearance.
    """
    where = f"{what} (north {north_m:.1f} m, east {east_m:.1f} m, altitude {altitude_m:.1f} m)"
    east_max, north_max = city.extent_m
    if not (0.0 <= north_m <= north_max and 0.0 <= east_m <= east_max):
        raise MissionError(
            f"{where} is outside the map of {city.name!r}: expected north in [0, {north_max:g}] "
            f"and east in [0, {east_max:g}] m"
        )
    if not altitude_m > 0.0:
        raise MissionError(f"{where} is underground: expected altitude_m > 0")
    c = plan_index(city).clearance(north_m, east_m, altitude_m)
    if c.inside:
        raise MissionError(
            f"{where} is inside {c.what} of {city.name!r} ({-c.distance_m:.1f} m deep); "
            "move it into a street or above the roof"
        )
    if c.distance_m < min_clearance_m:
        raise MissionError(
            f"{where} has clearance {c.distance_m:.1f} m to {c.what} of {city.name!r}: "
            f"expected >= {min_clearance_m:g} m"
        )
    return c


def check_mission(
    city: City, mission: MissionSpec | None = None, min_clearance_m: float = 0.0
) -> None:
    """Check the start and every waypoint of `mission` (default: the city's) are free."""
    mission = city.mission if mission is None else mission
    if mission is None:
        raise MissionError(f"city {city.name!r} has no default mission: give one in the spec")
    alt = mission.altitude_m
    check_point_free(
        city, mission.start_north_m, mission.start_east_m, alt, "start", min_clearance_m
    )
    for i, (north, east) in enumerate(mission.waypoints):
        check_point_free(city, north, east, alt, f"waypoint {i}", min_clearance_m)


def random_free_point(
    city: City,
    rng: np.random.Generator,
    altitude_m: float,
    min_clearance_m: float,
    max_tries: int = 1000,
) -> tuple[float, float]:
    """A uniformly drawn (north_m, east_m) at `altitude_m` with at least `min_clearance_m`."""
    east_max, north_max = city.extent_m
    index = plan_index(city)
    for _ in range(max_tries):
        north = float(rng.uniform(min_clearance_m, north_max - min_clearance_m))
        east = float(rng.uniform(min_clearance_m, east_max - min_clearance_m))
        if index.clearance(north, east, altitude_m).distance_m >= min_clearance_m:
            return north, east
    raise MissionError(
        f"no point of {city.name!r} at altitude {altitude_m:g} m has clearance >= "
        f"{min_clearance_m:g} m after {max_tries} tries: lower min_clearance_m"
    )


def random_start_goal(
    city: City,
    rng: np.random.Generator,
    altitude_m: float,
    distance_m: float,
    min_clearance_m: float,
    tolerance_m: float = 0.0,
    max_tries: int = 1000,
) -> tuple[tuple[float, float], tuple[float, float]]:
    """A free start and a free goal (north_m, east_m) `distance_m` (+- tolerance_m) apart."""
    index = plan_index(city)
    east_max, north_max = city.extent_m
    for _ in range(max_tries):
        start = random_free_point(city, rng, altitude_m, min_clearance_m, max_tries)
        bearing = rng.uniform(0.0, 2.0 * math.pi)
        d = distance_m + rng.uniform(-tolerance_m, tolerance_m)
        goal = (start[0] + d * math.cos(bearing), start[1] + d * math.sin(bearing))
        on_map = (
            min_clearance_m <= goal[0] <= north_max - min_clearance_m
            and min_clearance_m <= goal[1] <= east_max - min_clearance_m
        )
        if on_map and index.clearance(*goal, altitude_m).distance_m >= min_clearance_m:
            return start, goal
    raise MissionError(
        f"no free start/goal pair {distance_m:g} m apart in {city.name!r} after {max_tries} "
        "tries: lower distance_m or min_clearance_m"
    )
