"""A cheap lower bound on the distance from a point to every solid: what lets the loop's
clearance query be skipped when nothing can be within its search radius.

Most ticks of a flight nothing solid is within the query's search radius (measured on the
default mission: 94 % of ticks), and PyBullet's `getClosestPoints` still costs tens of
microseconds to say so. The bound answers that case from a grid instead, exactly: a skipped
query is one whose answer was "nothing in range" anyway, so flights do not change.

The bound, in plan (ENU x east, y north; metres):

* every triangle of every solid is marked on a grid of `cell_m` cells by its plan bounding
  box (conservative: the marked cells cover the plan projection of every surface point);
* the Euclidean distance transform gives, per cell, the distance from its centre to the nearest
  marked cell's centre, d_c;
* for a point p in a cell with centre c, the distance to any surface is at least its plan
  distance to the marked cells: d(p) >= d_c - |p - c| - cell_m / sqrt(2) (the last term: from
  a marked cell's centre to its nearest point). Height is ignored, which only weakens the
  bound (over a roof it is 0).

Outside the grid (which spans the solids' plan extent plus a margin) the bound is 0.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
import trimesh

_MARGIN_CELLS = 4  # free cells kept around the solids' extent


class ClearanceField:
    """Plan distance transform of the solids' triangles; `lower_bound_m` per point."""

    def __init__(self, meshes_enu: Iterable[trimesh.Trimesh], cell_m: float = 2.0) -> None:
        from scipy.ndimage import distance_transform_edt  # ~0.1 s import, only when built

        triangles = [np.asarray(m.triangles)[:, :, :2] for m in meshes_enu if len(m.faces)]
        self.cell_m = cell_m
        self._half_diagonal_m = cell_m / math.sqrt(2.0)
        if not triangles:
            self._field = None
            return
        plan = np.concatenate(triangles)  # (T, 3, 2) east, north
        lo = plan.min(axis=(0, 1)) - _MARGIN_CELLS * cell_m
        hi = plan.max(axis=(0, 1)) + _MARGIN_CELLS * cell_m
        shape = np.ceil((hi - lo) / cell_m).astype(int) + 1  # (east cells, north cells)
        first = np.floor((plan.min(axis=1) - lo) / cell_m).astype(int)
        last = np.floor((plan.max(axis=1) - lo) / cell_m).astype(int)
        # Every triangle's box of cells at once: +1 / -1 at its corners, then running sums.
        marks = np.zeros(shape + 1, dtype=np.int32)
        np.add.at(marks, (first[:, 0], first[:, 1]), 1)
        np.add.at(marks, (last[:, 0] + 1, first[:, 1]), -1)
        np.add.at(marks, (first[:, 0], last[:, 1] + 1), -1)
        np.add.at(marks, (last[:, 0] + 1, last[:, 1] + 1), 1)
        occupied = marks.cumsum(axis=0).cumsum(axis=1)[: shape[0], : shape[1]] > 0
        # float32: 4 bytes a cell (a 3 km city at 2 m is 9 MB); its rounding (< 1e-4 m here)
        # is far inside the margin the caller adds.
        self._field = (distance_transform_edt(~occupied) * cell_m).astype(np.float32)
        self._lo_e, self._lo_n = float(lo[0]), float(lo[1])
        self._n_e, self._n_n = int(shape[0]), int(shape[1])

    def lower_bound_m(self, east_m: float, north_m: float) -> float:
        """A distance (m) no solid surface is nearer than to the point (any height); 0 where
        the grid cannot tell (near or over a solid, or outside the grid)."""
        if self._field is None:
            return math.inf
        de, dn = east_m - self._lo_e, north_m - self._lo_n
        if de < 0.0 or dn < 0.0:
            return 0.0
        i, j = int(de / self.cell_m), int(dn / self.cell_m)
        if i >= self._n_e or j >= self._n_n:
            return 0.0
        # The point's own offset from its cell's centre, and half a diagonal for the marked
        # cell's nearest point to its centre.
        offset_m = math.hypot(de - (i + 0.5) * self.cell_m, dn - (j + 0.5) * self.cell_m)
        return max(float(self._field[i, j]) - self._half_diagonal_m - offset_m, 0.0)
