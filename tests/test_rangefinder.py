"""The two laser rangefinders: geometry against real PyBullet casts, and the device model."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import trimesh

from sim3d.cities.model import ObstacleKind
from sim3d.environment.answers import RayHits
from sim3d.environment.world import World
from sim3d.errors import ConfigError
from sim3d.frames import body_to_ned_matrix, ned_to_enu
from sim3d.sensors.rangefinder import Beam, Rangefinders, RangeScan
from sim3d.sensors.rangefinder_config import RangefinderConfig, v_gap_angle_deg
from sim3d.tomlconfig import from_mapping

DEG = math.pi / 180.0
HALF_ALPHA = 20.0 * DEG  # default alpha = 40 degrees
MOUNT_X_M = RangefinderConfig().mount_body_m[0]  # the default mount is on the body x axis
# Exact geometry: noise off and a fine quantisation step, so readings equal the truth.
# The cone (axis + a ring of 4), not the default axis alone: most tests here are about the
# footprint; those about the axis say divergence_rays=1.
EXACT = RangefinderConfig(noise_std_m=0.0, resolution_m=1e-6, divergence_rays=5)
assert RangefinderConfig().mount_body_m[1:] == (0.0, 0.0)


def box_enu(center_ned_m, extents_enu_m) -> trimesh.Trimesh:
    """An axis-aligned box centred at a NED point, extents (east, north, up) in metres."""
    box = trimesh.creation.box(extents=extents_enu_m)
    box.apply_translation(ned_to_enu(np.asarray(center_ned_m, dtype=float)))
    return box


def pole_enu(north_m: float, east_m: float, radius_m: float, height_m: float = 100.0):
    """A vertical cylinder standing on the ground at a NED (north, east)."""
    pole = trimesh.creation.cylinder(radius=radius_m, height=height_m, sections=64)
    pole.apply_translation([east_m, north_m, height_m / 2.0])
    return pole


def scan_once(world: World, config: RangefinderConfig, pos_ned, rpy_rad, seed=0) -> RangeScan:
    """One pulse at one pose, through the whole chain: rays -> world cast -> measure."""
    sensor = Rangefinders(config, np.random.default_rng(seed))
    rays = sensor.rays(np.array([0.002]), np.array([pos_ned], float), np.array([rpy_rad], float))
    hits = world.cast_rays(rays.origins_ned_m, rays.directions_ned, config.max_range_m)
    return sensor.measure(rays, hits)


@pytest.fixture(scope="module")
def north_wall():
    """A wall across the north at 50 m: its south face is the plane north = 50."""
    with World({ObstacleKind.BUILDING: box_enu([51.0, 0.0, -100.0], [400.0, 2.0, 200.0])}) as w:
        yield w


@pytest.fixture(scope="module")
def east_wall():
    """A wall along the north axis, 20 m to the east: its west face is the plane east = 20."""
    with World({ObstacleKind.BUILDING: box_enu([0.0, 21.0, -100.0], [2.0, 400.0, 200.0])}) as w:
        yield w


# -- geometry --------------------------------------------------------------------------------


def test_beams_in_the_wing_plane_at_half_alpha_about_the_nose():
    sensor = Rangefinders(RangefinderConfig(alpha_deg=40.0), np.random.default_rng(0))
    left, right = sensor.beam_directions_body()
    np.testing.assert_allclose(left, [math.cos(HALF_ALPHA), -math.sin(HALF_ALPHA), 0.0])
    np.testing.assert_allclose(right, [math.cos(HALF_ALPHA), math.sin(HALF_ALPHA), 0.0])


def test_depressed_beams_point_down_by_the_depression_angle():
    depression = 20.0 * DEG
    sensor = Rangefinders(RangefinderConfig(depression_deg=20.0), np.random.default_rng(0))
    left, right = sensor.beam_directions_body()
    flat = math.cos(depression)
    np.testing.assert_allclose(
        left, [flat * math.cos(HALF_ALPHA), -flat * math.sin(HALF_ALPHA), math.sin(depression)]
    )
    assert right[1] == pytest.approx(-left[1]) and right[2] == pytest.approx(left[2])


def test_depressed_beams_on_a_wall_ahead_and_the_street_beyond(north_wall):
    config = dataclasses.replace(EXACT, depression_deg=20.0)
    scan = scan_once(north_wall, config, [0.0, 0.0, -50.0], [0.0, 0.0, 0.0])
    expected = (50.0 - MOUNT_X_M) / (math.cos(HALF_ALPHA) * math.cos(20.0 * DEG))
    np.testing.assert_allclose(scan.truth_range_m[0], [expected, expected], atol=1e-9)
    # With no wall, a level aircraft 30 m up sees the street 30 / sin(20 deg) = 87.7 m away.
    with World({}, ground=True) as open_field:
        scan = scan_once(open_field, config, [0.0, 0.0, -30.0], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(scan.truth_range_m[0], 30.0 / math.sin(20.0 * DEG), atol=1e-9)
    assert list(scan.truth_kind[0]) == [ObstacleKind.GROUND] * 2


@pytest.mark.parametrize("depression_deg", [0.0, 20.0])
def test_divergence_ring_sits_on_the_footprint_edge(depression_deg):
    config = RangefinderConfig(
        divergence_mrad=10.0, divergence_rays=7, depression_deg=depression_deg
    )
    fan = Rangefinders(config, np.random.default_rng(0)).fan_body().reshape(2, 7, 3)
    np.testing.assert_allclose(np.linalg.norm(fan, axis=2), 1.0)
    off_axis_rad = np.arccos(np.clip(np.einsum("brk,bk->br", fan, fan[:, 0]), -1.0, 1.0))
    np.testing.assert_allclose(off_axis_rad[:, 0], 0.0, atol=1e-7)
    np.testing.assert_allclose(off_axis_rad[:, 1:], 5e-3, rtol=1e-6)  # half of the full 10 mrad


def test_alpha_from_eq1():
    assert v_gap_angle_deg(10.0, 10.0) == pytest.approx(53.13, abs=0.01)  # the paper's example
    config = RangefinderConfig.from_obstacle_size(10.0, 10.0, pulse_rate_hz=250.0)
    assert config.alpha_deg == pytest.approx(2 * math.degrees(math.atan(0.5)))
    assert config.pulse_rate_hz == 250.0
    with pytest.raises(ValueError, match="width_m"):
        v_gap_angle_deg(0.0, 10.0)


def test_level_beams_on_a_wall_ahead(north_wall):
    scan = scan_once(north_wall, EXACT, [0.0, 0.0, -50.0], [0.0, 0.0, 0.0])
    expected = (50.0 - MOUNT_X_M) / math.cos(HALF_ALPHA)
    np.testing.assert_allclose(scan.truth_range_m[0], [expected, expected], atol=1e-9)
    # The reading is the footprint's nearest point: the ring ray turned 5 mrad toward the
    # wall's normal returns first, about 0.1 m before the axis on this 20 degree incidence.
    near_edge = (50.0 - MOUNT_X_M) / math.cos(HALF_ALPHA - 5e-3)
    np.testing.assert_allclose(scan.range_m[0], [near_edge, near_edge], atol=1e-6)
    assert list(scan.truth_kind[0]) == [ObstacleKind.BUILDING] * 2
    assert list(scan.return_kind[0]) == [ObstacleKind.BUILDING] * 2
    # The hit points are where the sensor believes: on its axis, at the reading.
    hit = scan.hit_point_ned_m[0]
    np.testing.assert_allclose(hit[:, 0], MOUNT_X_M + near_edge * math.cos(HALF_ALPHA))
    assert hit[Beam.LEFT, 1] < 0 < hit[Beam.RIGHT, 1]


def test_yawed_beams_on_a_wall_ahead(north_wall):
    yaw = 10.0 * DEG
    scan = scan_once(north_wall, EXACT, [0.0, 0.0, -50.0], [0.0, 0.0, yaw])
    gap_m = 50.0 - MOUNT_X_M * math.cos(yaw)
    left, right = gap_m / math.cos(yaw - HALF_ALPHA), gap_m / math.cos(yaw + HALF_ALPHA)
    np.testing.assert_allclose(scan.truth_range_m[0], [left, right], atol=1e-9)


@pytest.mark.parametrize("pitch_deg", [-15.0, 10.0, 25.0])
def test_pitched_beams_on_a_wall_ahead(north_wall, pitch_deg):
    pitch = pitch_deg * DEG
    scan = scan_once(north_wall, EXACT, [0.0, 0.0, -50.0], [0.0, pitch, 0.0])
    expected = (50.0 - MOUNT_X_M * math.cos(pitch)) / (math.cos(HALF_ALPHA) * math.cos(pitch))
    np.testing.assert_allclose(scan.truth_range_m[0], [expected, expected], atol=1e-9)
    # Nose up lifts both beams: the hit points are above the aircraft.
    altitude_m = -scan.hit_point_ned_m[0, :, 2]
    assert np.all((altitude_m > 50.0) if pitch_deg > 0 else (altitude_m < 50.0))


@pytest.mark.parametrize("roll_deg", [0.0, 20.0, -35.0])
def test_banked_beam_on_a_side_wall(east_wall, roll_deg):
    """Rolling tilts the right beam out of the horizontal: range = 20 / (sin(a/2) cos(roll))."""
    roll = roll_deg * DEG
    scan = scan_once(east_wall, EXACT, [0.0, 0.0, -60.0], [roll, 0.0, 0.0])
    expected = 20.0 / (math.sin(HALF_ALPHA) * math.cos(roll))
    assert scan.truth_range_m[0, Beam.RIGHT] == pytest.approx(expected, abs=1e-9)
    assert np.isnan(scan.truth_range_m[0, Beam.LEFT])  # to the west there is nothing
    assert scan.truth_kind[0, Beam.LEFT] == ObstacleKind.NONE


def test_banked_inner_beam_points_down_to_the_street_outer_up():
    roll = 45.0 * DEG  # right turn: right wing down, the right beam is the inner one
    sensor = Rangefinders(EXACT, np.random.default_rng(0))
    rays = sensor.rays(np.array([0.002]), np.array([[0.0, 0.0, -20.0]]), np.array([[roll, 0, 0]]))
    z_down = rays.axis_directions_ned[0, :, 2]
    assert z_down[Beam.RIGHT] == pytest.approx(math.sin(HALF_ALPHA) * math.sin(roll))
    assert z_down[Beam.LEFT] == pytest.approx(-math.sin(HALF_ALPHA) * math.sin(roll))
    with World({}, ground=True) as open_field:
        hits = open_field.cast_rays(rays.origins_ned_m, rays.directions_ned, EXACT.max_range_m)
    scan = sensor.measure(rays, hits)
    ground_m = 20.0 / (math.sin(HALF_ALPHA) * math.sin(roll))  # 82.7 m, inside the span
    assert scan.truth_range_m[0, Beam.RIGHT] == pytest.approx(ground_m, abs=1e-9)
    assert scan.truth_kind[0, Beam.RIGHT] == ObstacleKind.GROUND
    assert scan.return_kind[0, Beam.RIGHT] == ObstacleKind.GROUND
    assert np.isnan(scan.range_m[0, Beam.LEFT])  # the outer beam looks at the sky


def test_rays_pose_every_pulse_by_its_own_attitude():
    sensor = Rangefinders(RangefinderConfig(), np.random.default_rng(0))
    rng = np.random.default_rng(1)
    times = sensor.pulse_times(0.0, 0.02)
    pos = rng.normal(size=(len(times), 3)) * 100.0
    rpy = rng.uniform(-1.0, 1.0, size=(len(times), 3))
    rays = sensor.rays(times, pos, rpy)
    r = sensor.rays_per_beam
    assert rays.origins_ned_m.shape == rays.directions_ned.shape == (len(times) * 2 * r, 3)
    np.testing.assert_allclose(np.linalg.norm(rays.directions_ned, axis=1), 1.0)
    for k in (0, 7):
        m = body_to_ned_matrix(*rpy[k])
        np.testing.assert_allclose(rays.axis_directions_ned[k], sensor.beam_directions_body() @ m.T)
        np.testing.assert_allclose(rays.axis_origins_ned_m[k, 1], pos[k] + m @ [MOUNT_X_M, 0, 0])
    with pytest.raises(ValueError, match="one pose per pulse"):
        sensor.rays(times, pos[:-1], rpy)


def test_one_batch_of_random_poses_matches_the_planes(north_wall):
    """200 pulses at random poses in one batch: each axis range is the nearer of the wall's
    plane (north = 50) and the ground's (down = 0), and the reading never exceeds it."""
    rng = np.random.default_rng(5)
    k = 200
    pos = np.column_stack(
        [rng.uniform(-30, 40, k), rng.uniform(-50, 50, k), -rng.uniform(10, 80, k)]
    )
    rpy = np.column_stack(
        [rng.uniform(-1.0, 1.0, k), rng.uniform(-0.5, 0.5, k), rng.uniform(-0.7, 0.7, k)]
    )
    sensor = Rangefinders(EXACT, np.random.default_rng(0))
    rays = sensor.rays(np.arange(1, k + 1) / 500.0, pos, rpy)
    scan = sensor.measure(rays, north_wall.cast_rays(rays.origins_ned_m, rays.directions_ned, 100))
    expected = np.full((k, 2), np.nan)
    for i in range(k):
        m = body_to_ned_matrix(*rpy[i])
        origin = pos[i] + m @ np.array(EXACT.mount_body_m)
        for beam, u in enumerate(sensor.beam_directions_body() @ m.T):
            to_wall = (50.0 - origin[0]) / u[0] if u[0] > 0 else np.inf
            to_ground = -origin[2] / u[2] if u[2] > 0 else np.inf
            nearest = min(to_wall, to_ground)
            expected[i, beam] = nearest if nearest <= 100.0 else np.nan
    np.testing.assert_allclose(scan.truth_range_m, expected, atol=1e-6)
    assert np.isfinite(expected).sum() > 150  # most pulses hit something
    seen = np.isfinite(scan.truth_range_m)
    assert np.all(scan.range_m[seen] <= scan.truth_range_m[seen] + 1e-6)


def test_an_empty_interval_gives_an_empty_scan():
    sensor = Rangefinders(RangefinderConfig(), np.random.default_rng(0))
    times = sensor.pulse_times(1.0, 1.0)
    rays = sensor.rays(times, np.zeros((0, 3)), np.zeros((0, 3)))
    scan = sensor.measure(rays, RayHits(np.zeros(0), np.zeros(0, np.int8), np.zeros(0, bool)))
    assert scan.range_m.shape == (0, 2) and scan.hit_point_ned_m.shape == (0, 2, 3)


# -- divergence and the return rule ----------------------------------------------------------


def right_beam_point(distance_m: float, lateral_m: float) -> tuple[float, float]:
    """NED (north, east) of a point `distance_m` along the level right beam (yaw 0) from the
    mount, `lateral_m` to its left (negative) or right (positive), horizontally."""
    c, s = math.cos(HALF_ALPHA), math.sin(HALF_ALPHA)
    return MOUNT_X_M + distance_m * c - lateral_m * s, distance_m * s + lateral_m * c


@pytest.mark.parametrize(
    ("lateral_m", "seen", "axis_hits"),
    [
        (0.0, True, True),  # a 0.6 m pole centred in the 0.9 m footprint
        (0.7, True, False),  # fills only the footprint's edge: the axis misses, the ring sees it
        (-0.7, True, False),
        (2.0, False, False),  # well outside the footprint
    ],
)
def test_thin_pole_at_90_m(lateral_m, seen, axis_hits):
    north, east = right_beam_point(90.0, lateral_m)
    with World({ObstacleKind.CLUTTER: pole_enu(north, east, radius_m=0.3)}) as world:
        scan = scan_once(world, EXACT, [0.0, 0.0, -30.0], [0.0, 0.0, 0.0])
    right = scan.range_m[0, Beam.RIGHT]
    if seen:
        # The pole's near surface: 89.7 m on the axis, a little further off it.
        assert 89.6 < right < 90.0
        assert scan.return_kind[0, Beam.RIGHT] == ObstacleKind.CLUTTER
    else:
        assert np.isnan(right)
        assert scan.return_kind[0, Beam.RIGHT] == ObstacleKind.NONE
    assert np.isfinite(scan.truth_range_m[0, Beam.RIGHT]) == axis_hits
    assert np.isnan(scan.range_m[0, Beam.LEFT])


def test_axis_only_beam_misses_the_pole_off_axis():
    north, east = right_beam_point(90.0, 0.7)
    with World({ObstacleKind.CLUTTER: pole_enu(north, east, radius_m=0.3)}) as world:
        scan = scan_once(world, dataclasses.replace(EXACT, divergence_rays=1), [0, 0, -30], [0] * 3)
    assert np.isnan(scan.range_m[0, Beam.RIGHT])


def test_beam_grazing_an_edge_reports_the_nearer_surface():
    # A block from 30 m along the level right beam whose edge is 0.1 m right of the axis:
    # inside the 0.15 m footprint radius there, so the beam's edge sees it; the axis passes
    # it and goes on to the wall at 50 m north.
    block = trimesh.creation.box(extents=[10.0, 10.0, 200.0])  # (right of beam, along, up)
    block.apply_translation([0.1 + 5.0, 30.0 + 5.0, 100.0])
    block.apply_transform(trimesh.transformations.rotation_matrix(-HALF_ALPHA, [0, 0, 1]))
    block.apply_translation(ned_to_enu(np.array([MOUNT_X_M, 0.0, 0.0])))
    wall = box_enu([51.0, 0.0, -100.0], [400.0, 2.0, 200.0])
    with World({ObstacleKind.BUILDING: trimesh.util.concatenate([block, wall])}) as world:
        scan = scan_once(world, EXACT, [0.0, 0.0, -50.0], [0.0, 0.0, 0.0])
        axis_only = scan_once(
            world, dataclasses.replace(EXACT, divergence_rays=1), [0, 0, -50], [0] * 3
        )
    wall_m = (50.0 - MOUNT_X_M) / math.cos(HALF_ALPHA)
    assert scan.truth_range_m[0, Beam.RIGHT] == pytest.approx(wall_m)
    assert scan.range_m[0, Beam.RIGHT] == pytest.approx(30.0, abs=1e-3)
    assert axis_only.range_m[0, Beam.RIGHT] == pytest.approx(wall_m)


def fake_hits(distance_m: np.ndarray, kind=ObstacleKind.BUILDING, inside=False) -> RayHits:
    distance_m = np.asarray(distance_m, dtype=float).ravel()
    n = distance_m.size
    kinds = np.where(np.isnan(distance_m) & ~inside, ObstacleKind.NONE, kind).astype(np.int8)
    return RayHits(distance_m, kinds, np.full(n, inside))


def measure_fake(config: RangefinderConfig, distance_m, pulses: int = 1, seed: int = 0, **kw):
    """Measure `pulses` pulses whose every ray hits as `distance_m` (R,) or a scalar says."""
    sensor = Rangefinders(config, np.random.default_rng(seed))
    times = np.arange(1, pulses + 1) / config.pulse_rate_hz
    rays = sensor.rays(times, np.zeros((pulses, 3)), np.zeros((pulses, 3)))
    per_ray = np.broadcast_to(np.asarray(distance_m, float), (config.divergence_rays,))
    return sensor.measure(rays, fake_hits(np.tile(per_ray, 2 * pulses), **kw))


def test_min_return_rays_ignores_a_single_ray_spike():
    one_ray_on_a_pole = [80.0, 40.0, 80.0, 80.0, 80.0]
    any_ray = measure_fake(EXACT, one_ray_on_a_pole)
    two_rays = measure_fake(dataclasses.replace(EXACT, min_return_rays=2), one_ray_on_a_pole)
    assert any_ray.range_m[0, 0] == pytest.approx(40.0)
    assert two_rays.range_m[0, 0] == pytest.approx(80.0)
    # Two rays within the gate (1 m) of each other make one return, at the nearer distance.
    gated = measure_fake(dataclasses.replace(EXACT, min_return_rays=2), [80, 40.6, 40, 80, 80])
    assert gated.range_m[0, 0] == pytest.approx(40.0)
    lonely = measure_fake(
        dataclasses.replace(EXACT, min_return_rays=2), [np.nan, 40] + [np.nan] * 3
    )
    assert np.isnan(lonely.range_m[0, 0])


def test_no_return_beyond_max_or_below_min_range():
    far = box_enu([131.0, 0.0, -100.0], [400.0, 2.0, 200.0])  # 130 m / cos 20 along the beam
    with World({ObstacleKind.BUILDING: far}, ground=False) as world:
        scan = scan_once(world, EXACT, [0.0, 0.0, -50.0], [0.0, 0.0, 0.0])
    assert np.all(np.isnan(scan.range_m)) and np.all(np.isnan(scan.truth_range_m))
    assert np.all(scan.truth_kind == ObstacleKind.NONE)
    # A surface nearer than min_range_m (0.1 m) is blanked: no return, never a made-up value.
    near = measure_fake(EXACT, 0.05)
    assert np.all(np.isnan(near.range_m))
    assert near.truth_range_m[0, 0] == 0.05  # the truth still says what is there
    # A hit just inside the span is reported; one past max_range_m (a longer cast) is not.
    assert measure_fake(EXACT, 99.9).range_m[0, 0] == pytest.approx(99.9)
    assert np.isnan(measure_fake(EXACT, 100.5).range_m[0, 0])


def test_started_inside_a_solid_gives_no_return():
    scan = measure_fake(EXACT, np.nan, inside=True, kind=ObstacleKind.BUILDING)
    assert np.all(np.isnan(scan.range_m))
    assert np.all(scan.truth_kind == ObstacleKind.BUILDING)  # the world says what it is in
    # Raw Bullet reports the wall a ray exits through; an inside ray is blind all the same.
    exit_wall = measure_fake(EXACT, 3.0, inside=True)
    assert np.all(np.isnan(exit_wall.range_m))


# -- device model: noise, quantisation, dropouts, determinism --------------------------------


def test_noise_mean_and_std():
    n = 20_000  # pulses, x 2 beams
    config = RangefinderConfig(noise_std_m=0.1, resolution_m=1e-6)
    error_m = measure_fake(config, 50.0, pulses=n).range_m - 50.0
    assert abs(error_m.mean()) < 4 * 0.1 / math.sqrt(2 * n)
    assert error_m.std() == pytest.approx(0.1, rel=0.02)


def test_quantisation_to_resolution():
    config = RangefinderConfig(noise_std_m=0.1, resolution_m=0.2)
    scan = measure_fake(config, 50.13, pulses=2_000)
    steps = scan.range_m / 0.2
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)
    assert len(np.unique(scan.range_m)) > 3  # noise spreads readings over several steps
    exact = measure_fake(dataclasses.replace(config, noise_std_m=0.0), 50.13)
    np.testing.assert_allclose(exact.range_m, 50.2)  # nearest multiple of 0.2


def test_dropouts_at_the_configured_rate():
    n, rate = 20_000, 0.1
    scan = measure_fake(RangefinderConfig(dropout_rate=rate), 50.0, pulses=n)
    trials = 2 * n
    tolerance = 4 * math.sqrt(trials * rate * (1 - rate))  # 4 binomial sigma
    assert abs(scan.dropped.sum() - trials * rate) < tolerance
    np.testing.assert_array_equal(np.isnan(scan.range_m), scan.dropped)
    assert np.all(scan.return_kind[scan.dropped] == ObstacleKind.NONE)
    assert np.all(np.isfinite(scan.truth_range_m))  # the truth does not drop out


def test_same_seed_same_scans_different_seed_different():
    config = RangefinderConfig(dropout_rate=0.2, divergence_rays=5)
    distances = [50.0, 49.0, np.nan, 50.5, 51.0]
    a, b = (measure_fake(config, distances, pulses=200, seed=7) for _ in range(2))
    c = measure_fake(config, distances, pulses=200, seed=8)
    for field in ("range_m", "dropped", "return_kind", "truth_range_m"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    assert not np.array_equal(a.range_m, c.range_m, equal_nan=True)


# -- pulse timing ----------------------------------------------------------------------------


def test_pulse_grid_is_exact_over_a_long_run():
    sensor = Rangefinders(RangefinderConfig(pulse_rate_hz=500.0), np.random.default_rng(0))
    ticks = 100_000  # 2000 s at a 50 Hz control rate
    times = [sensor.pulse_times(i / 50.0, (i + 1) / 50.0) for i in range(ticks)]
    assert {len(t) for t in times} == {10}
    np.testing.assert_array_equal(np.concatenate(times), np.arange(1, ticks * 10 + 1) / 500.0)


def test_pulse_grid_with_an_uneven_control_rate_and_accumulated_clock():
    sensor = Rangefinders(RangefinderConfig(), np.random.default_rng(0))
    # 60 Hz does not divide 500 Hz: 8 or 9 pulses a tick, none lost or repeated. The clock
    # here accumulates floats on purpose, as a careless loop would.
    t, chunks = 0.0, []
    for _ in range(6_000):  # 100 s
        chunks.append(sensor.pulse_times(t, t + 1.0 / 60.0))
        t += 1.0 / 60.0
    np.testing.assert_array_equal(np.concatenate(chunks), np.arange(1, 50_001) / 500.0)
    assert {len(c) for c in chunks} == {8, 9}
    assert sensor.pulse_times(1.0, 1.0).size == 0


# -- config ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("alpha_deg", 0.0),
        ("alpha_deg", 180.0),
        ("depression_deg", 45.0),
        ("depression_deg", math.nan),
        ("pulse_rate_hz", 0.0),
        ("min_range_m", -0.1),
        ("max_range_m", 0.1),
        ("resolution_m", 0.0),
        ("noise_std_m", -1.0),
        ("noise_std_m", math.nan),
        ("divergence_mrad", -1.0),
        ("divergence_rays", 3),
        ("min_return_rays", 0),
        ("min_return_rays", 6),
        ("return_gate_m", 0.0),
        ("dropout_rate", 1.5),
        ("mount_body_m", (0.0, math.inf, 0.0)),
    ],
)
def test_config_rejects_bad_values(field, value):
    with pytest.raises(ValueError, match=f"^{field} = "):
        RangefinderConfig(**{field: value})


def test_config_from_toml_table():
    config = from_mapping(RangefinderConfig, {"alpha_deg": 53, "mount_body_m": [0.2, 0, 0]})
    assert config.alpha_deg == 53.0 and config.mount_body_m == (0.2, 0.0, 0.0)
    with pytest.raises(ConfigError, match=r"sensor\.dropout_rate = 2"):
        from_mapping(RangefinderConfig, {"dropout_rate": 2.0}, "s.toml", "sensor")
