"""What a generated city is: geometry in ENU (x east, y north, z up; see sim3d.frames)."""

from __future__ import annotations

import enum


class ObstacleKind(enum.IntEnum):
    """What a ray or a collision touched. Values are stable: they are stored in arrays."""

    NONE = 0  # no hit within range
    GROUND = 1
    BUILDING = 2
    CLUTTER = 3  # lamp posts, traffic-light masts, signs, trees
    WALL = 4  # the map-edge walls
