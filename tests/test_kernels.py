"""The compiled kernels (sim3d/_kernels.c) give the numpy code's numbers bit for bit.

Each kernel against the numpy code it stands in for, on random inputs that reach its edges
(poses at and beyond the samples' times, pans of 0, misses, blanked and out-of-range hits,
rays started inside, dropouts, ties), then whole flights with and without them.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from sim3d import kernels
from sim3d.config.scenario import Scenario, override
from sim3d.environment.answers import RayHits
from sim3d.environment.world import World
from sim3d.frames import ned_to_enu
from sim3d.loop import build_city, fly
from sim3d.sensors.rangefinder import Rangefinders
from sim3d.sensors.rangefinder_config import RangefinderConfig

K = kernels.KERNELS
needs_kernels = pytest.mark.skipif(K is None, reason="SIM3D_NO_KERNELS is set")


def test_the_kernels_are_built():
    """The install built them: pip compiles sim3d/_kernels.c, and an optional extension that
    fails to build is only a warning, which would leave every flight on the slow path."""
    if os.environ.get("SIM3D_NO_KERNELS", "") not in ("", "0"):
        pytest.skip("switched off by SIM3D_NO_KERNELS")
    assert K is not None


@needs_kernels
def test_pose_interpolation_is_np_interp():
    rng = np.random.default_rng(0)
    for trial in range(300):
        # a tick's samples: 5 at 50 Hz control, 101 at 2 Hz
        m = int(rng.integers(2, 7)) if trial % 4 else int(rng.integers(50, 120))
        times = np.cumsum(rng.uniform(0.001, 0.01, m))
        poses = np.column_stack([times, rng.normal(0.0, 100.0, (m, 6))])
        x = np.concatenate(
            [rng.uniform(times[0] - 0.005, times[-1] + 0.005, 8), times[[0, -1]], times[1:-1]]
        )
        out = np.empty((len(x), 6))
        K.interp_poses(x, poses, out)
        for j in range(6):
            np.testing.assert_array_equal(out[:, j], np.interp(x, times, poses[:, 1 + j]))


def _rays(sensor, times, pose, pan):
    r = sensor.rays_at_poses(times, pose, pan)
    return r.origins_ned_m, r.directions_ned


@needs_kernels
@pytest.mark.parametrize("rays_per_beam", [1, 4, 5, 8])
def test_posed_rays_are_the_numpy_rays(rays_per_beam, monkeypatch):
    rng = np.random.default_rng(rays_per_beam)
    cfg = RangefinderConfig(
        divergence_rays=rays_per_beam, depression_deg=25.0, mount_body_m=(0.4, 0.03, -0.05)
    )
    sensor = Rangefinders(cfg, np.random.default_rng(0))
    for trial in range(100):
        k = int(rng.integers(1, 13))
        times = np.arange(k) * 0.002
        pose = np.column_stack(
            [rng.normal(300.0, 200.0, (k, 3)), rng.uniform(-1.2, 1.2, (k, 2)),
             rng.uniform(-7.0, 7.0, k)]
        )  # fmt: skip
        pan = [None, np.zeros(k), rng.uniform(-0.8, 0.8, k)][trial % 3]
        compiled = _rays(sensor, times, pose, pan)
        with monkeypatch.context() as m:
            m.setattr(kernels, "KERNELS", None)
            reference = _rays(sensor, times, pose, pan)
        for a, b in zip(compiled, reference, strict=True):
            np.testing.assert_array_equal(a, b)


@pytest.fixture(scope="module")
def grid_world():
    scenario = Scenario()
    with World.from_city(build_city(scenario)) as world:
        yield world


def _sensor_batch(rng, n_rays):
    """Rays from the air over the grid, many straight down into the ground or out of range."""
    origins = np.column_stack(
        [rng.uniform(0, 600, n_rays), rng.uniform(0, 600, n_rays), rng.uniform(-60, -5, n_rays)]
    )
    directions = rng.normal(size=(n_rays, 3))
    directions[::4] = (0.0, 0.0, 1.0)
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    return origins, directions


@needs_kernels
def test_cast_rays_gives_the_numpy_hits(grid_world, monkeypatch):
    rng = np.random.default_rng(5)
    for max_range_m in (100.0, 7.5):
        origins, directions = _sensor_batch(rng, 400)
        compiled = grid_world.cast_rays(origins, directions, max_range_m, check_inside=False)
        with monkeypatch.context() as m:
            m.setattr(kernels, "KERNELS", None)
            reference = grid_world.cast_rays(origins, directions, max_range_m, check_inside=False)
        assert np.isnan(reference.distance_m).any() and np.isfinite(reference.distance_m).any()
        for name in ("distance_m", "kind", "started_inside"):
            a, b = getattr(compiled, name), getattr(reference, name)
            assert a.dtype == b.dtype, name
            np.testing.assert_array_equal(a, b)


@needs_kernels
def test_ray_segments_refuse_a_direction_that_is_not_unit(grid_world):
    origins, directions = _sensor_batch(np.random.default_rng(1), 10)
    directions[3] *= 1.001
    with pytest.raises(ValueError, match="unit vectors"):
        grid_world.cast_rays(origins, directions, 100.0, check_inside=False)
    start, end = np.empty((10, 3)), np.empty((10, 3))
    assert K.ray_segments_enu(origins, directions / 1.0, 100.0, start, end) is False


@needs_kernels
def test_ray_segments_are_ned_to_enu():
    rng = np.random.default_rng(2)
    origins, directions = _sensor_batch(rng, 50)
    start, end = np.empty((50, 3)), np.empty((50, 3))
    assert K.ray_segments_enu(origins, directions, 100.0, start, end) is True
    np.testing.assert_array_equal(start, ned_to_enu(origins))
    np.testing.assert_array_equal(end, ned_to_enu(origins + directions * 100.0))


def _random_hits(rng, k, r):
    """Hits of k pulses x 2 beams x r rays with every case of the return rule in them."""
    n = 2 * k * r
    distance = rng.choice([0.05, 3.0, 40.0, 40.0, 99.99, 100.0, 100.5], n) + rng.choice(
        [0.0, 0.0, 0.3, 1e-9], n
    )
    distance[rng.random(n) < 0.3] = np.nan  # misses
    kind = rng.integers(0, 4, n).astype(np.int8)
    inside = rng.random(n) < 0.05
    return RayHits(distance, kind, inside)


@needs_kernels
@pytest.mark.parametrize(
    "rays_per_beam, noise_std_m", [(1, 0.1), (5, 0.1), (5, 0.0)]
)  # noiseless: readings land on half steps of the 0.25 m resolution, rounded half to even
def test_measured_returns_are_the_numpy_returns(rays_per_beam, noise_std_m, monkeypatch):
    rng = np.random.default_rng(10 + rays_per_beam)
    cfg = RangefinderConfig(
        divergence_rays=rays_per_beam, dropout_rate=0.2, noise_std_m=noise_std_m,
        resolution_m=0.25,
    )  # fmt: skip
    for trial in range(200):
        k = int(rng.integers(0, 12))
        rays = Rangefinders(cfg, np.random.default_rng(0)).rays(
            np.arange(k) * 0.002, np.zeros((k, 3)), np.zeros((k, 3))
        )
        hits = _random_hits(rng, k, rays_per_beam)
        if noise_std_m == 0.0:
            hits.distance_m[rng.random(hits.distance_m.size) < 0.5] = rng.choice([40.125, 40.375])
        scans = []
        for use_kernels in (True, False):
            with monkeypatch.context() as m:
                if not use_kernels:
                    m.setattr(kernels, "KERNELS", None)
                scans.append(Rangefinders(cfg, np.random.default_rng(trial)).measure(rays, hits))
        for name in ("range_m", "truth_range_m", "truth_kind", "return_kind", "dropped"):
            a, b = getattr(scans[0], name), getattr(scans[1], name)
            assert a.dtype == b.dtype and a.shape == b.shape == (k, 2), name
            np.testing.assert_array_equal(a, b)


def _flight(**keys):
    s = Scenario()
    for key, value in keys.items():
        s = override(s, key.replace("__", "."), value, "test")
    return fly(s)


@needs_kernels
@pytest.mark.parametrize(
    "keys",
    [
        {"mission__time_limit_s": 25.0},  # the default law: the pan mount leads every turn
        {"mission__time_limit_s": 15.0, "wind__speed_mps": 5.0, "wind__from_deg": 250.0},
    ],
)
def test_a_flight_is_the_same_with_and_without_the_kernels(keys, monkeypatch):
    compiled = _flight(**keys)
    monkeypatch.setattr(kernels, "KERNELS", None)
    reference = _flight(**keys)
    for name in ("time_s", "pos_ned_m", "rpy_rad", "roll_cmd_rad", "mode"):
        np.testing.assert_array_equal(getattr(compiled, name), getattr(reference, name))
    assert compiled.result == reference.result
