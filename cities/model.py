"""What a generated city is: geometry in ENU (x east, y north, z up; see sim3d.frames)."""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # annotations only: keep `import sim3d.cities.model` light
    import trimesh
    from shapely.geometry import Polygon

    from .spec import CitySpec, MissionSpec


class ObstacleKind(enum.IntEnum):
    """What a ray or a collision touched. Values are stable: they are stored in arrays."""

    NONE = 0  # no hit within range
    GROUND = 1
    BUILDING = 2
    CLUTTER = 3  # lamp posts, traffic-light masts, signs, trees
    WALL = 4  # the map-edge walls


@dataclass(frozen=True)
class Building:
    """One extruded building: a footprint (shapely Polygon, ENU east/north m) and its height."""

    footprint: Polygon
    height_m: float


@dataclass(frozen=True)
class ClutterItem:
    """One piece of street clutter standing on the ground at (east_m, north_m)."""

    type: str  # "lamp_post", "traffic_light", "sign" or "tree"
    east_m: float
    north_m: float
    height_m: float
    heading_deg: float  # where an arm or panel points: from north, positive toward east
    radius_m: float  # plan radius around (east_m, north_m) that contains the whole item
    variant: int = 0  # trees: 0 round crown, 1 conical crown


@dataclass(frozen=True)
class City:
    """A generated city: its spec and seed, what stands in it, and its meshes (ENU metres).

    The map spans east 0..extent_m[0] and north 0..extent_m[1]; the walls (if any) stand just
    outside it. The ground is the plane z = 0 (not a mesh). `mission` is the spec's default.
    """

    spec: CitySpec
    seed: int
    buildings: tuple[Building, ...]
    clutter: tuple[ClutterItem, ...]
    meshes_enu: Mapping[ObstacleKind, trimesh.Trimesh]
    extent_m: tuple[float, float]
    wall_height_m: float  # 0.0 without walls
    mission: MissionSpec | None

    @property
    def name(self) -> str:
        return self.spec.name
