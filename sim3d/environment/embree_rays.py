"""An optional ray engine for the rangefinders' batch: Intel Embree, through embreex.

The only module that imports embreex (the engine trimesh's ``ray_pyembree`` uses). PyBullet
(`sim3d.environment.world`) stays the reference engine and the world's holder: containment,
clearance and collisions are always its; this engine answers only the question the sensor asks
every tick, "what does each ray hit first, and how far away", about ten times faster than
``rayTestBatch`` for the loop's 100 rays (docs/benchmarks.md), with results as arrays rather
than one Python tuple per ray.

Two differences from PyBullet, both bounded and tested ray for ray against it
(tests/test_embree_rays.py):

* Embree computes in float32. Vertices and ray origins are shifted to the city's centre first
  so that coordinates stay within ~600 m, where a float32 step is ~6e-5 m: distances agree with
  PyBullet's within 1e-3 m, two hundred times finer than the rangefinder's 0.2 m resolution.
* The ground is PyBullet's infinite plane z = 0, intersected here in float64 (exact), not a
  mesh.

ENU metres throughout, as `World` hands it rays.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import trimesh

from sim3d.cities.model import ObstacleKind

try:
    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh
except ImportError:  # an optional extra: World names the fix when the engine is asked for
    rtcore_scene = None

INSTALL_HINT = 'pip install "sim3d[embree]" (embreex, Intel Embree for Python)'


def available() -> bool:
    """Whether embreex is installed."""
    return rtcore_scene is not None


# Half the side of the ground quad (m): PyBullet's ground is an infinite plane; a square this
# large around the city is the same plane for any ray a sensor inside the city can cast. Its
# corners are exact in float32 and it lies at z = 0, so a hit on it is as exact as the ray.
_GROUND_HALF_M = 100_000.0


class EmbreeRays:
    """First hits of rays against static meshes, one Embree scene for every obstacle kind."""

    def __init__(self, meshes_enu: Mapping[ObstacleKind, trimesh.Trimesh], ground: bool = True):
        if rtcore_scene is None:
            raise ImportError(f"the embree ray engine needs embreex: {INSTALL_HINT}")
        meshes = [(ObstacleKind(k), m) for k, m in meshes_enu.items() if len(m.faces)]
        corners = [m.bounds for _, m in meshes] or [np.zeros((2, 3))]
        lo = np.min([b[0] for b in corners], axis=0)
        hi = np.max([b[1] for b in corners], axis=0)
        self._centre = np.array([(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, 0.0])
        self._scene = rtcore_scene.EmbreeScene(robust=True)
        kinds = []
        for kind, mesh in meshes:  # geometry ids are given in creation order: 0, 1, ...
            triangles = (mesh.vertices - self._centre)[mesh.faces]
            TriangleMesh(self._scene, np.ascontiguousarray(triangles, dtype=np.float32))
            kinds.append(kind)
        if ground:
            h = _GROUND_HALF_M
            quad = [
                [[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0]],
                [[-h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]],
            ]
            TriangleMesh(self._scene, np.array(quad, dtype=np.float32))
            kinds.append(ObstacleKind.GROUND)
        # geometry id -> kind, slot 0 for "no hit" (Embree's -1)
        self._kind_of_geom = np.array([ObstacleKind.NONE, *kinds], dtype=np.int8)

    def cast(
        self, from_enu: np.ndarray, directions_enu: np.ndarray, max_range_m: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """(distance_m with NaN on a miss, int8 kind) of the first hit of each (N, 3) ray."""
        n = len(from_enu)
        out = self._scene.run(
            (from_enu - self._centre).astype(np.float32),
            directions_enu.astype(np.float32),
            dists=np.full(n, max_range_m, dtype=np.float32),  # each ray's reach, overwritten
            query="INTERSECT",
            output=1,
        )
        geom = out["geomID"]
        distance = np.where(geom >= 0, out["tfar"], np.nan).astype(float)
        return distance, self._kind_of_geom[geom + 1]
