"""Can any law fly a mission? A search of the paths a fixed-wing aircraft can fly at the
mission's altitude, from its start (position and heading) to within its goal's acceptance
radius: what lets the mission draw refuse a start or goal no reactive law can reach (a dead end
too narrow to turn in, a closed courtyard) before anything flies, instead of after the fact.

The aircraft is a point that moves forward only, turns no tighter than `turn_radius_m` and
keeps `clearance_m` from every obstacle whose top is above the altitude less `height_margin_m`
(lower roofs are flown over at a held altitude), and from the map-edge wall. Calm air: a wind
moves the turn circle, which no static rule can know in advance. Within these limits the rule
is permissive: a mission is refused only when the search proves that no path exists. Where
it cannot tell within its budget, it keeps the mission.

Two steps, cheapest first:

* plan connectivity: the free cells (clearance >= `clearance_m` on a `cell_m` grid) are
  labelled by connected component; start and goal in different components cannot be joined
  by any path (a closed courtyard, a street walled off at both ends);
* forward search over (north, east, heading): arcs of `step_m` at curvature -1/R, 0 or +1/R
  from the start's heading, each arc's middle and end free; states pruned on a grid of
  `prune_cell_m` cells and `heading_bins` headings; expanded greedily, first by the straight
  distance to the goal, then (if that has not decided in a few thousand expansions) by the
  distance through the free cells (Dijkstra on the grid, 8 neighbours). A reachable goal is
  found in about the mission's length in steps; a pocket the aircraft cannot leave is
  exhausted in about its area times the headings.

Frames: plan north/east metres (NED-style, as sim3d.cities.mission), heading from north toward
east (radians). The grid's distances are good to one cell; an obstacle thinner than a cell
(a lamp post) may cover no cell's centre and go unseen, which errs the permissive way.
"""

from __future__ import annotations

import enum
import heapq
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .model import City

_WALL_PAD_CELLS = 4  # grid cells kept beyond a walled map's edge (blocked)
_QUICK_BUDGET = 3000  # expansions of the first, straight-line guided search


class Reach(enum.Enum):
    """What the search found for a mission."""

    REACHABLE = "reachable"  # a flyable path ends within the goal's acceptance radius
    DISCONNECTED = "disconnected"  # start and goal lie in different free regions
    TRAPPED = "trapped"  # every path from the start's state ends against an obstacle
    UNDECIDED = "undecided"  # the budget ran out first (the mission is kept)


@dataclass(frozen=True)
class ReachRule:
    """The aircraft's limits and the search's resolution (metres, radians)."""

    # v^2 / (g tan 45 deg) at the cities' 10 m/s: tighter than the default law's 40 deg bank
    # limit (12.2 m), well inside the airframe's load-factor limit at that speed (~60 deg).
    turn_radius_m: float = 10.2
    clearance_m: float = 1.0  # the aircraft's 0.71 m sphere, with a margin
    height_margin_m: float = 2.0  # a roof this far below the altitude is flown over
    cell_m: float = 1.0  # of the free-space grid
    step_m: float = 2.0  # an arc's length: at the turn radius, one heading bin
    prune_cell_m: float = 2.0  # states this near in plan and in one heading bin are one
    heading_bins: int = 32
    max_expansions: int = 400_000

    def __post_init__(self) -> None:
        for name in ("turn_radius_m", "cell_m", "step_m", "prune_cell_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value}: expected a length > 0 m")
        if not (self.clearance_m >= 0 and self.height_margin_m >= 0):
            raise ValueError("clearance_m and height_margin_m: expected >= 0 m")
        if self.heading_bins < 8 or self.max_expansions < 1:
            raise ValueError("heading_bins: expected >= 8; max_expansions: expected >= 1")


class FreeSpace:
    """A city's plan at one altitude: which grid cells the aircraft's centre may occupy."""

    def __init__(self, city: City, altitude_m: float, rule: ReachRule) -> None:
        import shapely
        from scipy import ndimage  # only where missions are checked

        from .mission import plan_index

        self.cell_m = c = rule.cell_m
        east_max, north_max = city.extent_m
        walled = city.wall_height_m > altitude_m - rule.height_margin_m
        # Without a wall the aircraft may turn beyond the map's edge: room for a U-turn there.
        pad = (
            _WALL_PAD_CELLS
            if walled
            else _WALL_PAD_CELLS + math.ceil((2.0 * rule.turn_radius_m + rule.clearance_m) / c)
        )
        self.origin_m = -pad * c  # the grid's first cell centre, north and east
        n_north = math.ceil(north_max / c) + 2 * pad + 1
        n_east = math.ceil(east_max / c) + 2 * pad + 1
        north = self.origin_m + c * np.arange(n_north)
        east = self.origin_m + c * np.arange(n_east)
        blocked = np.zeros((n_north, n_east), dtype=bool)
        if walled:
            blocked[north < 0.0, :] = blocked[north > north_max, :] = True
            blocked[:, east < 0.0] = blocked[:, east > east_max] = True
        # The obstacles as the mission checks know them (footprints, clutter reach discs).
        index = plan_index(city)
        top_m = altitude_m - rule.height_margin_m
        shapes = [s for s, h in zip(index.shapes, index.heights_m, strict=True) if h > top_m]
        for shape in shapes:
            e0, n0, e1, n1 = shape.bounds
            rows = np.flatnonzero((north >= n0 - c) & (north <= n1 + c))
            cols = np.flatnonzero((east >= e0 - c) & (east <= e1 + c))
            if rows.size and cols.size:
                nn, ee = np.meshgrid(north[rows], east[cols], indexing="ij")
                inside = shapely.contains_xy(shape, ee, nn)
                blocked[np.ix_(rows, cols)] |= inside
        # Free: no blocked cell's centre nearer than the clearance plus half a cell.
        k = math.ceil(rule.clearance_m / c + 0.5)
        offsets = np.arange(-k, k + 1) * c
        disc = np.hypot(offsets[:, None], offsets[None, :]) < rule.clearance_m + 0.5 * c
        self.free = ~ndimage.binary_dilation(blocked, structure=disc)
        self.regions, _ = ndimage.label(self.free)
        self._index = np.full(self.free.shape, -1, dtype=np.int64)
        self._index[self.free] = np.arange(int(self.free.sum()))

    def path_distances_m(self, cells: list[tuple[int, int]]) -> np.ndarray:
        """Per grid cell, the length (m) of the shortest 8-neighbour path through free cells
        to the nearest of `cells` (inf where none leads)."""
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import dijkstra

        free, index = self.free, self._index
        n_rows, n_cols = free.shape
        heads, tails, lengths = [], [], []
        for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
            a = (slice(0, n_rows - di), slice(max(0, -dj), n_cols - max(0, dj)))
            b = (slice(di, n_rows), slice(max(0, dj), n_cols - max(0, -dj)))
            both = free[a] & free[b]
            heads.append(index[a][both])
            tails.append(index[b][both])
            lengths.append(np.full(heads[-1].size, self.cell_m * math.hypot(di, dj)))
        n = int(free.sum())
        graph = coo_matrix(
            (np.concatenate(lengths), (np.concatenate(heads), np.concatenate(tails))),
            shape=(n, n),
        ).tocsr()
        sources = [int(index[ij]) for ij in cells if index[ij] >= 0]
        out = np.full(free.shape, np.inf)
        if sources:
            out[free] = dijkstra(graph, directed=False, indices=sources, min_only=True)
        return out

    def cell(self, north_m: float, east_m: float) -> tuple[int, int] | None:
        """The grid cell (row, column) of a point, None off the grid."""
        i = round((north_m - self.origin_m) / self.cell_m)
        j = round((east_m - self.origin_m) / self.cell_m)
        if 0 <= i < self.free.shape[0] and 0 <= j < self.free.shape[1]:
            return i, j
        return None

    def is_free(self, north_m: float, east_m: float) -> bool:
        ij = self.cell(north_m, east_m)
        return ij is not None and bool(self.free[ij])

    def region(self, north_m: float, east_m: float) -> int:
        """The free region's label at a point (0: blocked or off the grid)."""
        ij = self.cell(north_m, east_m)
        return 0 if ij is None else int(self.regions[ij])


def mission_reach(
    space: FreeSpace,
    start_ne_m: tuple[float, float],
    heading_rad: float,
    goal_ne_m: tuple[float, float],
    acceptance_radius_m: float,
    rule: ReachRule,
    visited: list[tuple[float, float]] | None = None,
) -> Reach:
    """Whether a path within `rule`'s limits leads from the start (position and heading) to
    within `acceptance_radius_m` of the goal in `space`. `visited`, if given, gets the
    (north, east) of every state the last search reached (for figures)."""
    sn, se = start_ne_m
    gn, ge = goal_ne_m
    if not space.is_free(sn, se):
        return Reach.TRAPPED
    if math.hypot(gn - sn, ge - se) <= acceptance_radius_m:
        return Reach.REACHABLE
    goal_cells = _free_cells_near(space, gn, ge, acceptance_radius_m)
    if space.region(sn, se) not in {int(space.regions[ij]) for ij in goal_cells}:
        return Reach.DISCONNECTED
    search = (space, sn, se, heading_rad, gn, ge, acceptance_radius_m, visited)
    # Most missions: a search guided by the straight line finds the goal in a few hundred
    # expansions. Where a block stands between, the straight line leads into a pocket the
    # search would flood; guided by the distance through the streets it follows them.
    budget = min(_QUICK_BUDGET, rule.max_expansions)
    quick = _search(*search, lambda n, e: math.hypot(gn - n, ge - e), budget, rule)
    if quick is not Reach.UNDECIDED:
        return quick
    if visited is not None:
        visited.clear()
    to_goal_m = space.path_distances_m(goal_cells)

    def through_streets_m(n: float, e: float) -> float:
        return float(to_goal_m[space.cell(n, e)])  # the search's states are free: on the grid

    return _search(*search, through_streets_m, rule.max_expansions, rule)


def _free_cells_near(
    space: FreeSpace, north_m: float, east_m: float, radius_m: float
) -> list[tuple[int, int]]:
    """The free grid cells within `radius_m` of a point (the goal's disc)."""
    c = space.cell_m
    ij = space.cell(north_m, east_m)
    if ij is None:
        return []
    k = math.ceil(radius_m / c)
    i0, j0 = max(ij[0] - k, 0), max(ij[1] - k, 0)
    window = space.free[i0 : ij[0] + k + 1, j0 : ij[1] + k + 1]
    di = (np.arange(window.shape[0]) + i0 - ij[0])[:, None]
    dj = (np.arange(window.shape[1]) + j0 - ij[1])[None, :]
    rows, cols = np.nonzero(window & (np.hypot(di, dj) * c <= radius_m))
    return [(int(i) + i0, int(j) + j0) for i, j in zip(rows, cols, strict=True)]


def _search(space, sn, se, heading_rad, gn, ge, radius_m, visited, guide, budget, rule) -> Reach:
    """Greedy search from the start's state, expanding first the state `guide(north, east)`
    ranks lowest; REACHABLE, TRAPPED once every state is expanded, or UNDECIDED after
    `budget` expansions."""
    step, bins, p = rule.step_m, rule.heading_bins, rule.prune_cell_m
    turn = step / rule.turn_radius_m  # heading change of one arc (rad)
    bin_rad = 2.0 * math.pi / bins
    lo = space.origin_m
    seen = np.zeros(
        (
            bins,
            int(space.free.shape[0] * space.cell_m / p) + 1,
            int(space.free.shape[1] * space.cell_m / p) + 1,
        ),
        dtype=bool,
    )

    def key(n: float, e: float, h: float) -> tuple[int, int, int]:
        return round(h / bin_rad) % bins, int((n - lo) / p), int((e - lo) / p)

    frontier = [(guide(sn, se), sn, se, heading_rad)]
    seen[key(sn, se, heading_rad)] = True
    for _ in range(budget):
        if not frontier:
            return Reach.TRAPPED
        _, n, e, h = heapq.heappop(frontier)
        for sign in (-1.0, 0.0, 1.0):
            n1, e1, h1, nm, em = _arc(n, e, h, sign * turn, step, rule.turn_radius_m)
            if not (space.is_free(nm, em) and space.is_free(n1, e1)):
                continue
            if math.hypot(gn - n1, ge - e1) <= radius_m:
                return Reach.REACHABLE
            k = key(n1, e1, h1)
            if not seen[k]:
                seen[k] = True
                heapq.heappush(frontier, (guide(n1, e1), n1, e1, h1))
                if visited is not None:
                    visited.append((n1, e1))
    return Reach.TRAPPED if not frontier else Reach.UNDECIDED


def _arc(n, e, h, dh, step, radius_m):
    """End (north, east, heading) and middle (north, east) of an arc of length `step` turning
    by `dh` (rad) from heading `h`."""
    if dh == 0.0:
        cn, ce = math.cos(h), math.sin(h)
        return n + step * cn, e + step * ce, h, n + 0.5 * step * cn, e + 0.5 * step * ce
    r = math.copysign(radius_m, dh)  # signed: right turns (dh > 0) toward east of north
    h1, hm = h + dh, h + 0.5 * dh
    return (
        n + r * (math.sin(h1) - math.sin(h)),
        e + r * (math.cos(h) - math.cos(h1)),
        h1,
        n + r * (math.sin(hm) - math.sin(h)),
        e + r * (math.cos(h) - math.cos(hm)),
    )
