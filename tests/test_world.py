"""Exact-geometry tests of sim3d.environment.world: rays, containment, clearance and the
swept-sphere collision test the loop runs."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

import sim3d.environment.mesh_pieces as mesh_pieces_module
from sim3d.cities.model import ObstacleKind
from sim3d.environment.world import World


def box_enu(east: tuple[float, float], north: tuple[float, float], up: tuple[float, float]):
    """Axis-aligned box between the given ENU bounds (metres)."""
    lo = np.array([east[0], north[0], up[0]])
    hi = np.array([east[1], north[1], up[1]])
    box = trimesh.creation.box(extents=hi - lo)
    box.apply_translation((lo + hi) / 2.0)
    return box


def two_blocks_with_street():
    """Two 40 m tall blocks, east 0..20 and 40..60, north 0..100: a 20 m street between."""
    return trimesh.util.concatenate(
        [box_enu((0, 20), (0, 100), (0, 40)), box_enu((40, 60), (0, 100), (0, 40))]
    )


@pytest.fixture(scope="module")
def street_world():
    with World({ObstacleKind.BUILDING: two_blocks_with_street()}) as world:
        yield world


def test_ray_down_an_empty_street_misses(street_world):
    # Along the street's centre line (east 30), at 20 m altitude, northward through the city.
    hits = street_world.cast_rays(np.array([[-10.0, 30.0, -20.0]]), np.array([[1.0, 0, 0]]), 200.0)
    assert np.isnan(hits.distance_m[0])
    assert hits.kind[0] == ObstacleKind.NONE
    assert not hits.started_inside[0]


def test_ray_across_the_street_lands_on_the_facade_within_a_millimetre(street_world):
    # From the street centre east: the eastern block's west face is at east = 40.
    hits = street_world.cast_rays(np.array([[50.0, 30.0, -20.0]]), np.array([[0, 1.0, 0]]), 200.0)
    assert hits.distance_m[0] == pytest.approx(10.0, abs=1e-3)
    assert hits.kind[0] == ObstacleKind.BUILDING


@settings(max_examples=60, deadline=None)
@given(
    north=st.floats(5.0, 95.0),
    up=st.floats(1.0, 39.0),
    elevation_deg=st.floats(-60.0, 60.0),
    azimuth_deg=st.floats(-60.0, 60.0),
)
def test_oblique_rays_land_on_the_face_within_a_millimetre(
    street_world, north, up, elevation_deg, azimuth_deg
):
    # From the street centre (east 30) toward the eastern block's face at east = 40.
    el, az = np.radians(elevation_deg), np.radians(azimuth_deg)
    d_ned = np.array([np.sin(az) * np.cos(el), np.cos(az) * np.cos(el), -np.sin(el)])
    origin = np.array([north, 30.0, -up])
    hits = street_world.cast_rays(origin[None], d_ned[None], 500.0)
    end = origin + 10.0 / d_ned[1] * d_ned  # where the ray meets the plane east = 40
    hits_face = 0.0 <= end[0] <= 100.0 and 0.0 <= -end[2] <= 40.0
    if hits_face:
        assert hits.distance_m[0] == pytest.approx(10.0 / d_ned[1], abs=1e-3)
        assert hits.kind[0] == ObstacleKind.BUILDING
    elif -end[2] < 0.0:
        assert hits.kind[0] == ObstacleKind.GROUND


def test_rays_hit_the_ground_at_its_true_distance(street_world):
    # 45 degrees down from 20 m altitude: the ground is 20 * sqrt(2) away.
    d = np.array([[1.0, 0.0, 1.0]]) / np.sqrt(2.0)
    hits = street_world.cast_rays(np.array([[-50.0, 30.0, -20.0]]), d, 100.0)
    assert hits.distance_m[0] == pytest.approx(20.0 * np.sqrt(2.0), abs=1e-3)
    assert hits.kind[0] == ObstacleKind.GROUND


def test_ray_beyond_range_misses(street_world):
    hits = street_world.cast_rays(np.array([[50.0, 30.0, -20.0]]), np.array([[0, 1.0, 0]]), 9.99)
    assert np.isnan(hits.distance_m[0]) and hits.kind[0] == ObstacleKind.NONE


def test_rays_starting_inside_a_building_are_reported_not_hit_at_zero(street_world):
    # Inside the western block, including its exact centre (on the roof's diagonal, in plan).
    origins = np.array([[50.0, 10.0, -20.0], [50.0, 10.0, -20.0], [37.0, 3.0, -39.5]])
    dirs = np.array([[0, 1.0, 0], [0, -1.0, 0], [0, 0, -1.0]])
    hits = street_world.cast_rays(origins, dirs, 200.0)
    assert hits.started_inside.all()
    assert np.isnan(hits.distance_m).all()
    assert (hits.kind == ObstacleKind.BUILDING).all()


def test_mixed_origins_inside_and_outside_are_told_apart(street_world):
    origins = np.array(
        [
            [50.0, 10.0, -20.0],  # inside west block
            [50.0, 30.0, -20.0],  # street
            [50.0, 50.0, -39.9],  # inside east block, just under the roof
            [50.0, 50.0, -40.1],  # just above the east block's roof
            [50.0, 30.0, 5.0],  # underground
        ]
    )
    dirs = np.tile([[0.0, 1.0, 0.0]], (5, 1))
    hits = street_world.cast_rays(origins, dirs, 200.0)
    assert hits.started_inside.tolist() == [True, False, True, False, True]
    assert hits.kind.tolist() == [2, 2, 2, 0, 1]
    assert hits.distance_m[1] == pytest.approx(10.0, abs=1e-3)


def test_batches_over_pybullets_limit_are_split(street_world):
    # Rays from the street east toward the face at east = 40, from distinct origins, so the
    # expected distance of every ray is known: a mis-joined batch would shift the values.
    n = 2 * 16384 + 123  # pybullet's advertised limit is 16384
    rng = np.random.default_rng(7)
    east = rng.uniform(21.0, 39.0, n)
    origins = np.c_[rng.uniform(1.0, 99.0, n), east, -rng.uniform(1.0, 39.0, n)]
    dirs = np.tile([[0.0, 1.0, 0.0]], (n, 1))
    hits = street_world.cast_rays(origins, dirs, 100.0)
    np.testing.assert_allclose(hits.distance_m, 40.0 - east, atol=1e-3)
    assert (hits.kind == ObstacleKind.BUILDING).all()


def test_kinds_are_reported_per_mesh():
    meshes = {
        ObstacleKind.BUILDING: box_enu((10, 20), (-5, 5), (0, 30)),
        ObstacleKind.CLUTTER: box_enu((-5, 5), (10, 11), (0, 30)),
        ObstacleKind.WALL: box_enu((-5, 5), (-21, -20), (0, 30)),
    }
    with World(meshes) as world:
        origin = np.tile([[0.0, 0.0, -10.0]], (4, 1))
        dirs = np.array([[0, 1.0, 0], [1.0, 0, 0], [-1.0, 0, 0], [0, -1.0, 0]])
        hits = world.cast_rays(origin, dirs, 100.0)
    assert hits.kind.tolist() == [
        ObstacleKind.BUILDING,
        ObstacleKind.CLUTTER,
        ObstacleKind.WALL,
        ObstacleKind.NONE,
    ]
    np.testing.assert_allclose(hits.distance_m[:3], [10.0, 10.0, 20.0], atol=1e-3)


def _clearance(world: World, point_ned, search_m: float = 100.0) -> float:
    return world.nearest_obstacle(np.asarray(point_ned, dtype=float), search_m)[0]


def test_clearance_is_the_distance_to_the_nearest_face(street_world):
    assert _clearance(street_world, [50.0, 30.0, -20.0]) == pytest.approx(10, abs=1e-3)
    assert _clearance(street_world, [50.0, 23.0, -20.0]) == pytest.approx(3, abs=1e-3)
    # Above a roof: vertical distance. The ground (2 m below) does not count.
    assert _clearance(street_world, [50.0, 10.0, -45.0]) == pytest.approx(5, abs=1e-3)
    assert _clearance(street_world, [50.0, 30.0, -2.0]) == pytest.approx(10, abs=1e-3)
    # Off a corner: Euclidean distance to the edge.
    assert _clearance(street_world, [103.0, 24.0, -20.0]) == pytest.approx(5.0, abs=1e-3)
    kind = street_world.nearest_obstacle(np.array([50.0, 30.0, -20.0]), 100.0)[1]
    assert kind == ObstacleKind.BUILDING


def test_clearance_beyond_the_search_is_inf(street_world):
    assert _clearance(street_world, [500.0, 30.0, -20.0], 100.0) == float("inf")
    far = _clearance(street_world, [300.0, 30.0, -20.0], 250.0)
    assert far == pytest.approx(np.hypot(200.0, 10.0), abs=1e-2)


def _line(a, b, n: int) -> np.ndarray:
    """n + 1 points from a to b (NED): a path of n equal segments."""
    return np.linspace(np.asarray(a, dtype=float), np.asarray(b, dtype=float), n + 1)


def test_the_swept_sphere_touches_a_face_at_its_radius(street_world):
    # Toward the eastern block's west face (east = 40) along the street at 20 m: the sphere's
    # surface reaches the face when its centre is 0.71 m away.
    near = street_world.sweep_sphere(_line([50, 30, -20], [50, 39.28, -20], 4), 0.71, 5.0)
    assert near.contact == ObstacleKind.NONE and near.contact_segment == 0
    assert near.clearance_m == pytest.approx(0.72, abs=1e-3)
    touch = street_world.sweep_sphere(_line([50, 30, -20], [50, 39.30, -20], 4), 0.71, 5.0)
    assert touch.contact == ObstacleKind.BUILDING and touch.contact_segment == 4


def test_a_path_through_a_building_is_a_contact_however_long_its_steps(street_world):
    """The slab case: from the street (east 30) through the western block (east 0..20) to the
    open west of it, in one segment or several, every end point outside any face's radius:
    the per-point test missed this; the capsules do not."""
    for n in (1, 2, 3, 7):
        path = _line([50, 30, -20], [50, -10, -20], n)
        swept = street_world.sweep_sphere(path, 0.71, 5.0)
        assert swept.contact == ObstacleKind.BUILDING, n
        # The first segment whose capsule reaches east = 20 + 0.71.
        first = next(i for i in range(1, n + 1) if path[i, 1] <= 20.71)
        assert swept.contact_segment == first, n
    # Over the roof (40 m) at 45 m: free; at 40.5 m the sphere grazes the roof.
    over = street_world.sweep_sphere(_line([50, 30, -45], [50, -10, -45], 2), 0.71, 5.0)
    assert over.contact == ObstacleKind.NONE
    roof = street_world.sweep_sphere(_line([50, 30, -40.5], [50, -10, -40.5], 2), 0.71, 5.0)
    assert roof.contact == ObstacleKind.BUILDING


def test_the_ground_is_touched_at_the_aircraft_size_not_at_zero(street_world):
    # Descending in the street: 0.72 m above the ground is free, 0.70 m is a ground contact
    # (a test of z < 0 alone would let the sphere sink 0.7 m into the ground).
    free = street_world.sweep_sphere(_line([50, 30, -5], [60, 30, -0.72], 3), 0.71, 5.0)
    assert free.contact == ObstacleKind.NONE
    low = street_world.sweep_sphere(_line([50, 30, -5], [60, 30, -0.70], 3), 0.71, 5.0)
    assert low.contact == ObstacleKind.GROUND and low.contact_segment == 3
    # A building before the ground, in path order, is reported first.
    into = street_world.sweep_sphere(_line([50, 25, -3], [50, 10, 1.0], 3), 0.71, 5.0)
    assert into.contact == ObstacleKind.BUILDING


def test_a_mesh_too_big_for_one_pybullet_shape_is_split_and_still_exact(monkeypatch):
    # 3000 boxes (36000 faces) exceed a (lowered) per-shape budget; containment sums over
    # the pieces, which split some boxes between bodies.
    monkeypatch.setattr(mesh_pieces_module, "_MAX_FACES_PER_SHAPE", 5000)
    boxes = [
        box_enu((i * 4.0, i * 4.0 + 2.0), (j * 4.0, j * 4.0 + 2.0), (0, 10))
        for i in range(60)
        for j in range(50)
    ]
    with World({ObstacleKind.BUILDING: trimesh.util.concatenate(boxes)}) as world:
        assert len(world._solid_bodies) >= 8
        # Points inside boxes near chunk seams and in the gaps between them.
        # Points along east = 101 (inside box column 25), in boxes and in the gaps between,
        # looking north: from a gap the next box is 1.5 m away.
        north = np.arange(0.5, 190.0, 2.0)
        points = np.c_[north, np.full_like(north, 101.0), np.full_like(north, -5.0)]
        hits = world.cast_rays(points, np.tile([[1.0, 0.0, 0.0]], (len(north), 1)), 10.0)
        expect_inside = (north % 4.0) < 2.0
        assert hits.started_inside.tolist() == expect_inside.tolist()
        np.testing.assert_allclose(hits.distance_m[~expect_inside], 1.5, atol=1e-3)
        # The scalar path (one origin) agrees with the batched one.
        for p, inside in zip(points[:20], expect_inside[:20], strict=True):
            assert (
                world.cast_rays(p[None], np.array([[1.0, 0, 0]]), 10.0).started_inside[0] == inside
            )


def test_worlds_are_independent_clients():
    a = World({ObstacleKind.BUILDING: box_enu((10, 20), (-5, 5), (0, 30))})
    b = World({}, ground=False)
    origin, d = np.array([[0.0, 0.0, -10.0]]), np.array([[0.0, 1.0, 0.0]])
    assert a.cast_rays(origin, d, 50.0).distance_m[0] == pytest.approx(10.0, abs=1e-3)
    assert np.isnan(b.cast_rays(origin, d, 50.0).distance_m[0])
    b.close()
    b.close()  # idempotent
    assert a.cast_rays(origin, d, 50.0).distance_m[0] == pytest.approx(10.0, abs=1e-3)
    a.close()


def test_bad_inputs_are_refused(street_world):
    with pytest.raises(ValueError, match="unit"):
        street_world.cast_rays(np.zeros((1, 3)), np.array([[2.0, 0, 0]]), 10.0)
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        street_world.cast_rays(np.zeros((2, 3)), np.array([[1.0, 0, 0]]), 10.0)
    with pytest.raises(ValueError, match="GROUND"):
        World({ObstacleKind.GROUND: box_enu((0, 1), (0, 1), (0, 1))})


# -- the clearance field: a lower bound that lets a query with nothing in range be skipped ----


@pytest.mark.parametrize("family", ["grid_a", "dense", "irregular"])
def test_the_clearance_bound_never_exceeds_the_exact_distance(family):
    """Near walls, over roofs, between poles: the field's bound is below PyBullet's exact
    distance everywhere (a skipped query would otherwise hide an obstacle)."""
    from sim3d.cities.generate import generate_city
    from sim3d.cities.registry import resolve_city_spec
    from sim3d.environment.world import _PROBE_RADIUS_M

    city = generate_city(resolve_city_spec(family)[0], 4)
    rng = np.random.default_rng(2)
    with World.from_city(city) as world:
        bounds = [m.bounds for m in city.meshes_enu.values() if len(m.faces)]
        (e0, n0, _), (e1, n1, _) = (
            np.min([b[0] for b in bounds], 0),
            np.max([b[1] for b in bounds], 0),
        )
        points = np.column_stack(
            [rng.uniform(e0, e1, 600), rng.uniform(n0, n1, 600), rng.uniform(2.0, 45.0, 600)]
        )
        tight = 0
        for east, north, up in points.tolist():
            exact, _ = world._closest_m([east, north, up], _PROBE_RADIUS_M, 25.0)  # inf beyond
            bound = world._far.lower_bound_m(east, north)
            assert bound <= exact + _PROBE_RADIUS_M, (east, north, up, bound, exact)
            tight += exact - bound < 3.0
        assert tight > 100  # the bound is close, not merely safe (it must skip queries)


def test_skipping_queries_changes_no_flight(monkeypatch):
    """The default mission's first 40 s with the field and without it: the same flight."""
    from sim3d.config.scenario import MissionConfig, Scenario
    from sim3d.environment.clearance_field import ClearanceField
    from sim3d.loop import fly

    scenario = Scenario(mission=MissionConfig(time_limit_s=40.0))
    with_field = fly(scenario)
    monkeypatch.setattr(ClearanceField, "lower_bound_m", lambda self, e, n: 0.0)  # never skip
    exact = fly(scenario)
    np.testing.assert_array_equal(with_field.pos_ned_m, exact.pos_ned_m)
    assert with_field.result == exact.result
