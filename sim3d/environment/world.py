"""The physical world the MAV flies in: a city's meshes in PyBullet, queried by rays and spheres.

The only module that imports pybullet. Geometry lives in ENU (x east, y north, z up) as PyBullet
does; every public method takes and returns NED (see `sim3d.frames`), converting in one place.

Each obstacle kind is loaded as static concave triangle meshes (`GEOM_FORCE_CONCAVE_TRIMESH`
and explicit triangle indices: a mesh given without indices, or loaded from a file without the
flag, becomes its convex hull, which fills the streets). A kind whose mesh exceeds
PyBullet's per-shape limits is split into a few spatially compact bodies. The ground is an
infinite plane at z = 0.

**Inside a solid.** Bullet's ray test does not cull back faces, so a ray that starts inside a
building reports the wall it exits through; containment is by ray parity
(`sim3d.environment.containment`, cast through this module's rays).
"""

from __future__ import annotations

import contextlib
import itertools
import math
from collections.abc import Mapping
from operator import itemgetter
from types import TracebackType

import numpy as np
import trimesh

from sim3d import kernels
from sim3d.quiet import quiet_native

with quiet_native((1, 2)):  # pybullet prints its build time on import
    import pybullet

from sim3d.cities.model import ObstacleKind
from sim3d.environment import embree_rays
from sim3d.environment.answers import RayHits, SweptPath
from sim3d.environment.clearance_field import ClearanceField
from sim3d.environment.containment import ParityContainment
from sim3d.environment.mesh_pieces import mesh_pieces
from sim3d.frames import ned_to_enu, quaternion_z_to

# PyBullet's limit on one rayTestBatch call. pybullet.MAX_RAY_INTERSECTION_BATCH_SIZE says
# 16384, but a batch of exactly 16384 silently returns 16383 results (pybullet 3.2.7), so the
# usable size is one less.
MAX_RAYS_PER_BATCH = 16383
# Bullet's worker threads pay off only for large batches: on 2 cores 100 rays take 61 us on one
# thread and 73 us with numThreads=0; 200 rays 200 -> 140 us with threads.
_THREADED_BATCH_MIN = 150
# Sphere used to measure point clearance with getClosestPoints (its radius is added back).
_PROBE_RADIUS_M = 0.01
# The clearance field's bound must clear the search by this before a query is skipped: far
# more than Bullet's collision margins (4 cm) by which a reported distance may fall short.
_FAR_MARGIN_M = 0.5
# Fields of one rayTestBatch result: (body id, link, hit fraction, position, normal).
_BODY_OF, _FRACTION_OF = itemgetter(0), itemgetter(2)
# Engines for `World.cast_rays`' first hits: PyBullet (the reference, always present) or Embree
# (sim3d.environment.embree_rays, optional; docs/benchmarks.md). Everything else is PyBullet's.
RAY_ENGINES = ("pybullet", "embree")


class World:
    """A PyBullet DIRECT client holding a static city. Use as a context manager or `close()`."""

    def __init__(
        self,
        meshes_enu: Mapping[ObstacleKind, trimesh.Trimesh],
        ground: bool = True,
        ray_engine: str = "pybullet",
    ):
        """Load `meshes_enu` (ENU metres, one mesh per kind; empty meshes are skipped).

        GROUND and NONE may not be keys: the ground is the plane added when `ground` is true.
        `ray_engine` answers `cast_rays`' first hits (`RAY_ENGINES`); containment, clearance
        and collisions are PyBullet's whichever it is.
        """
        if ray_engine not in RAY_ENGINES:
            raise ValueError(f"ray_engine = {ray_engine!r}: expected one of {RAY_ENGINES}")
        # Built first: a missing optional engine fails before PyBullet loads anything.
        self._embree = None
        if ray_engine == "embree":
            self._embree = embree_rays.EmbreeRays(meshes_enu, ground)
        self._client = pybullet.connect(pybullet.DIRECT)
        self._bodies: list[tuple[int, ObstacleKind]] = []
        self._spheres: dict[float, int] = {}
        self._capsules: dict[tuple[float, int], int] = {}
        top_m = 0.0
        try:
            for kind, mesh in meshes_enu.items():
                kind = ObstacleKind(kind)
                if kind in (ObstacleKind.NONE, ObstacleKind.GROUND):
                    raise ValueError(f"meshes_enu key {kind.name}: the ground is added by World")
                if len(mesh.faces) == 0:
                    continue
                top_m = max(top_m, float(mesh.bounds[1, 2]))
                for vertices, faces in mesh_pieces(mesh):
                    self._bodies.append((self._add_static_mesh(vertices, faces), kind))
            if ground:
                plane = pybullet.createCollisionShape(
                    pybullet.GEOM_PLANE, physicsClientId=self._client
                )
                body = pybullet.createMultiBody(0.0, plane, physicsClientId=self._client)
                self._bodies.append((body, ObstacleKind.GROUND))
        except BaseException:
            self.close()
            raise
        # Lookup table body id -> kind, with slot 0 for "no body" (PyBullet's id -1).
        lut = np.zeros(max((b for b, _ in self._bodies), default=-1) + 2, dtype=np.int8)
        for body, kind in self._bodies:
            lut[body + 1] = kind
        self._kind_of_body = lut
        self._solid_bodies = [(b, k) for b, k in self._bodies if k != ObstacleKind.GROUND]
        self._solid_boxes = [(b, k, *self._aabb(b)) for b, k in self._solid_bodies]
        self._solid_box_floats = [
            (b, k, tuple(lo.tolist()), tuple(hi.tolist())) for b, k, lo, hi in self._solid_boxes
        ]
        self._top_m = top_m + 1.0
        # A cheap "nothing within r" for the clearance query (sim3d.environment.clearance_field).
        self._far = ClearanceField(meshes_enu.values())  # solids only: GROUND was refused
        self._containment = ParityContainment(
            self._ray_batch, self._ray_one, self._solid_bodies, self._kind_of_body, self._top_m
        )

    @classmethod
    def from_city(cls, city, ray_engine: str = "pybullet") -> World:
        """The world of a generated `sim3d.cities.City` (its `meshes_enu`), with the ground."""
        return cls(city.meshes_enu, ground=True, ray_engine=ray_engine)

    def _add_static_mesh(self, vertices: np.ndarray, faces: np.ndarray) -> int:
        shape = pybullet.createCollisionShape(
            pybullet.GEOM_MESH,
            vertices=vertices.tolist(),
            indices=faces.ravel().tolist(),
            flags=pybullet.GEOM_FORCE_CONCAVE_TRIMESH,
            physicsClientId=self._client,
        )
        if shape < 0:
            raise RuntimeError("pybullet could not create a mesh collision shape")
        return pybullet.createMultiBody(0.0, shape, physicsClientId=self._client)

    def _aabb(self, body: int) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = pybullet.getAABB(body, physicsClientId=self._client)
        return np.array(lo), np.array(hi)

    # -- rays ---------------------------------------------------------------------------------

    def cast_rays(
        self,
        origins_ned_m: np.ndarray,
        directions_ned: np.ndarray,
        max_range_m: float,
        check_inside: bool = True,
    ) -> RayHits:
        """Cast N rays: origins (N, 3) NED metres, unit directions (N, 3) NED, up to max_range_m.

        `check_inside=False` skips the containment test (about half the cost of a sensor
        batch): for callers that know their origins are free, such as the rangefinders of an
        aircraft the loop has not yet found in collision. `started_inside` is then all False.
        """
        origins = np.asarray(origins_ned_m, dtype=float).reshape(-1, 3)
        directions = np.asarray(directions_ned, dtype=float).reshape(-1, 3)
        if origins.shape != directions.shape or origins.shape[-1] != 3:
            raise ValueError(
                f"origins {origins.shape} and directions {directions.shape}: expected (N, 3) both"
            )
        if not max_range_m > 0.0:
            raise ValueError(f"max_range_m = {max_range_m}: expected > 0")
        if kernels.KERNELS is not None and self._embree is None:
            from_enu, to_enu = kernels.ray_segments_enu(origins, directions, max_range_m)
            distance, kind = self._first_hits_compiled(from_enu, to_enu, float(max_range_m))
            return self._with_containment(from_enu, distance, kind, check_inside)
        # |d|^2 within 1 +- 2e-6 is |d| within 1 +- 1e-6 (einsum: no (N, 3) temporaries).
        if np.any(np.abs(np.einsum("ij,ij->i", directions, directions) - 1.0) > 2e-6):
            raise ValueError("directions_ned: expected unit vectors")
        from_enu = ned_to_enu(origins)
        if self._embree is not None:
            distance, kind = self._embree.cast(from_enu, ned_to_enu(directions), max_range_m)
        else:
            # The frame change only swaps and negates, so converting the far end is exact.
            to_enu = ned_to_enu(origins + directions * max_range_m)
            body, fraction = self._ray_batch(from_enu, to_enu)
            distance = np.where(body >= 0, fraction * max_range_m, np.nan)
            kind = self._kind_of_body[body + 1]
        return self._with_containment(from_enu, distance, kind, check_inside)

    def _with_containment(self, from_enu, distance, kind, check_inside: bool) -> RayHits:
        """The hits, with each ray that started inside a solid marked (`check_inside`)."""
        if not check_inside or len(from_enu) == 0:
            return RayHits(distance, kind, np.zeros(len(from_enu), dtype=bool))
        inside_kind = self._inside_kinds(from_enu)
        inside = inside_kind != ObstacleKind.NONE
        if np.any(inside):
            distance[inside] = np.nan
            kind = np.where(inside, inside_kind, kind).astype(np.int8)
        return RayHits(distance_m=distance, kind=kind, started_inside=inside)

    def _ray_batches(self, from_enu: np.ndarray, to_enu: np.ndarray):
        """rayTestBatch's results in ENU, batch by batch: (slice, the batch's hit tuples)."""
        for start in range(0, len(from_enu), MAX_RAYS_PER_BATCH):
            stop = min(start + MAX_RAYS_PER_BATCH, len(from_enu))
            # pybullet reads (M, 3) float arrays as they are: no tolist() round trip.
            yield (
                slice(start, stop),
                pybullet.rayTestBatch(
                    from_enu[start:stop],
                    to_enu[start:stop],
                    # Bullet's threads pay off only for large batches (measured: 200 rays 200 -> 140
                    # us on 2 cores; 20 rays no gain).
                    numThreads=0 if stop - start > _THREADED_BATCH_MIN else 1,
                    physicsClientId=self._client,
                ),
            )

    def _ray_batch(self, from_enu: np.ndarray, to_enu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Raw rayTestBatch in ENU: (hit body id or -1, hit fraction), split into legal batches."""
        n = len(from_enu)
        body = np.empty(n, dtype=np.int64)
        fraction = np.empty(n, dtype=float)
        for part, results in self._ray_batches(from_enu, to_enu):
            m = part.stop - part.start
            body[part] = np.fromiter(map(_BODY_OF, results), np.int64, m)
            fraction[part] = np.fromiter(map(_FRACTION_OF, results), float, m)
        return body, fraction

    def _first_hits_compiled(self, from_enu, to_enu, max_range_m: float):
        """(distance m, NaN on a miss; int8 kind) of each ray: the batches' tuples parsed by
        sim3d/_kernels.c, the same numbers as `_ray_batch` and the lookup in `cast_rays`."""
        distance, kind = np.empty(len(from_enu)), np.empty(len(from_enu), dtype=np.int8)
        for part, results in self._ray_batches(from_enu, to_enu):
            kernels.KERNELS.hits_from_results(
                results, max_range_m, self._kind_of_body, distance[part], kind[part]
            )
        return distance, kind

    # -- containment --------------------------------------------------------------------------

    def _inside_kinds(self, points_enu: np.ndarray) -> np.ndarray:
        """(N,) int8 kind of the solid containing each ENU point (NONE if free)."""
        return self._containment.inside_kinds(points_enu)

    def _ray_one(self, start_enu: list[float], end_enu: list[float]):
        """(hit body id or -1, hit point ENU) of one ray, without the batch's array work."""
        body, _link, _fraction, hit, _normal = pybullet.rayTestBatch(
            [start_enu], [end_enu], physicsClientId=self._client
        )[0]
        return body, hit

    # -- spheres ------------------------------------------------------------------------------

    def _closest_m(self, position: list[float], radius_m: float, search_m: float):
        """Smallest signed surface distance to the sphere at the ENU `position` and its kind,
        among solid bodies."""
        best, best_kind = np.inf, ObstacleKind.NONE
        shape = self._sphere(radius_m)
        for body, kind in self._solid_bodies_near(position, search_m + radius_m):
            points = pybullet.getClosestPoints(
                bodyA=-1,
                bodyB=body,
                distance=search_m,
                collisionShapeA=shape,
                collisionShapePositionA=position,
                physicsClientId=self._client,
            )
            for p in points:
                if p[8] < best:
                    best, best_kind = p[8], kind
        return best, best_kind

    def _sphere(self, radius_m: float) -> int:
        """A sphere collision shape of this radius, created once (PyBullet cannot free shapes)."""
        shape = self._spheres.get(radius_m)
        if shape is None:
            shape = pybullet.createCollisionShape(
                pybullet.GEOM_SPHERE, radius=radius_m, physicsClientId=self._client
            )
            self._spheres[radius_m] = shape
        return shape

    def nearest_obstacle(
        self, point_ned_m: np.ndarray, search_m: float
    ) -> tuple[float, ObstacleKind]:
        """(distance m, kind) from a free NED point to the nearest building, clutter or wall
        surface within `search_m`; (inf, NONE) if none. The ground does not count. One query,
        no containment test (its cost grows with `search_m`).
        """
        north, east, down = np.asarray(point_ned_m, dtype=float).reshape(3).tolist()
        return self._nearest_enu([east, north, -down], search_m)

    def _nearest_enu(self, point_enu: list[float], search_m: float) -> tuple[float, ObstacleKind]:
        if self._far.lower_bound_m(point_enu[0], point_enu[1]) > search_m + _FAR_MARGIN_M:
            return float("inf"), ObstacleKind.NONE  # what the query would say, without it
        distance, kind = self._closest_m(point_enu, _PROBE_RADIUS_M, search_m)
        if distance > search_m:
            return float("inf"), ObstacleKind.NONE
        return max(float(distance) + _PROBE_RADIUS_M, 0.0), kind

    def sweep_sphere(self, path_ned_m: np.ndarray, radius_m: float, search_m: float) -> SweptPath:
        """Follow a sphere of `radius_m` along a path of NED points (K, 3), K >= 2, whose first
        point is known to be free (the previous check's end): the loop's one collision test.

        The swept volume of each segment is a capsule, so nothing is missed between the
        points, however far apart: a path through a 20 m slab touches its face. A segment
        whose capsule touches a building, clutter or a wall is a contact of that kind; one
        that comes within the radius of z = 0 is a ground contact (a segment's lowest point is
        one of its ends). The capsules are only tested when the end point's clearance cannot
        rule them out (clearance > path length + radius: every point of the path is then
        farther than the radius from every surface), so a path in the open costs one query.
        """
        path = np.asarray(path_ned_m, dtype=float).reshape(-1, 3)
        if len(path) < 2:
            raise ValueError(f"path_ned_m {path.shape}: expected (K, 3) with K >= 2")
        if not radius_m > 0.0:
            raise ValueError(f"radius_m = {radius_m}: expected > 0")
        # Scalar Python on the few points of a tick's path: a fifth of the numpy calls' cost,
        # the same numbers (each length summed x, y, z in order, as numpy's row norm does).
        points = path.tolist()
        reach_m = 0.0
        for (n0, e0, d0), (n1, e1, d1) in itertools.pairwise(points):
            dn, de, dd = n1 - n0, e1 - e0, d1 - d0
            reach_m += math.sqrt(dn * dn + de * de + dd * dd)
        reach_m += radius_m
        # Search at least the path's reach, so an end point with nothing in range proves the
        # whole path free (a larger search only makes the clearance exact further out).
        north, east, down = points[-1]
        clearance, nearest = self._nearest_enu([east, north, -down], max(search_m, reach_m + 1.0))
        ground_segment = next(
            (i for i in range(1, len(points)) if -points[i][2] <= radius_m), len(points)
        )
        if clearance <= reach_m:
            for i in range(1, ground_segment):
                kind = self._capsule_contact(path[i - 1], path[i], radius_m)
                if kind != ObstacleKind.NONE:
                    return SweptPath(clearance, nearest, kind, i)
        if ground_segment < len(path):
            return SweptPath(clearance, nearest, ObstacleKind.GROUND, ground_segment)
        return SweptPath(clearance, nearest, ObstacleKind.NONE, 0)

    def _capsule_contact(self, a_ned: np.ndarray, b_ned: np.ndarray, radius_m: float):
        """The kind of the first solid the capsule of `radius_m` from a to b touches, or NONE."""
        a, b = ned_to_enu(a_ned), ned_to_enu(b_ned)
        axis = b - a
        length = float(np.linalg.norm(axis))
        # The capsule's length is rounded up to the millimetre (a shape per length, and PyBullet
        # cannot free shapes): at most 1 mm longer than the segment, never shorter.
        length_mm = math.ceil(length * 1000.0)
        if length_mm == 0:
            shape, orientation = self._sphere(radius_m), (0.0, 0.0, 0.0, 1.0)
        else:
            shape = self._capsule(radius_m, length_mm)
            orientation = quaternion_z_to(axis / length)
        centre = (0.5 * (a + b)).tolist()
        for body, kind in self._solid_bodies_near(centre, 0.5 * length_mm / 1000.0 + radius_m):
            points = pybullet.getClosestPoints(
                bodyA=-1,
                bodyB=body,
                distance=0.0,
                collisionShapeA=shape,
                collisionShapePositionA=centre,
                collisionShapeOrientationA=orientation,
                physicsClientId=self._client,
            )
            if points:
                return kind
        return ObstacleKind.NONE

    def _solid_bodies_near(self, point_enu: list[float], reach_m: float):
        """Solid (body, kind) pairs whose bounding box is within `reach_m` of the point
        (scalar Python: for a few boxes this costs less than numpy's per-call overhead)."""
        px, py, pz = point_enu
        for body, kind, (lx, ly, lz), (hx, hy, hz) in self._solid_box_floats:
            gx, gy, gz = (
                max(lx - px, px - hx, 0.0),
                max(ly - py, py - hy, 0.0),
                max(lz - pz, pz - hz, 0.0),
            )
            if gx * gx + gy * gy + gz * gz <= reach_m * reach_m:
                yield body, kind

    def _capsule(self, radius_m: float, length_mm: int) -> int:
        """A capsule (axis along its local z) of this radius and length, created once."""
        key = (radius_m, length_mm)
        shape = self._capsules.get(key)
        if shape is None:
            shape = pybullet.createCollisionShape(
                pybullet.GEOM_CAPSULE,
                radius=radius_m,
                height=length_mm / 1000.0,
                physicsClientId=self._client,
            )
            self._capsules[key] = shape
        return shape

    # -- lifetime -----------------------------------------------------------------------------

    def close(self) -> None:
        """Disconnect the PyBullet client (idempotent)."""
        if getattr(self, "_client", -1) >= 0:
            with contextlib.suppress(pybullet.error):  # already gone
                pybullet.disconnect(physicsClientId=self._client)
            self._client = -1

    def __enter__(self) -> World:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
