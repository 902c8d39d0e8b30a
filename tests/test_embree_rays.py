"""The optional Embree ray engine against PyBullet, the reference, ray for ray."""

from __future__ import annotations

import numpy as np
import pytest

from sim3d.cities.generate import generate_city
from sim3d.cities.model import ObstacleKind
from sim3d.cities.registry import resolve_city_spec
from sim3d.config.scenario import Scenario
from sim3d.environment import embree_rays
from sim3d.environment.world import World
from sim3d.errors import ConfigError
from sim3d.tomlconfig import from_mapping

RANGE_M = 100.0


def _random_rays(city, n: int, seed: int):
    """Rays from anywhere 2-60 m up over the city (some start inside buildings), mostly
    level and a little downward, as the tilted beams look: many end on walls and the ground."""
    rng = np.random.default_rng(seed)
    lo, hi = city.meshes_enu[ObstacleKind.BUILDING].bounds
    origins_ned = np.column_stack(
        [rng.uniform(lo[1], hi[1], n), rng.uniform(lo[0], hi[0], n), -rng.uniform(2, 60, n)]
    )
    d = rng.normal(size=(n, 3))
    d[:, 2] = 0.3 * d[:, 2] + 0.1
    return origins_ned, d / np.linalg.norm(d, axis=1, keepdims=True)


@pytest.mark.parametrize("family", ["grid_a", "irregular", "dense"])
def test_embree_finds_what_pybullet_finds_ray_for_ray(family):
    spec, _ = resolve_city_spec(family)
    city = generate_city(spec, 3)
    origins, directions = _random_rays(city, 6000, seed=1)
    with World.from_city(city) as reference, World.from_city(city, "embree") as fast:
        a = reference.cast_rays(origins, directions, RANGE_M)
        b = fast.cast_rays(origins, directions, RANGE_M)
    assert np.array_equal(a.started_inside, b.started_inside)  # containment is PyBullet's
    free = ~a.started_inside
    kinds = {int(k) for k in a.kind[free]}
    assert {ObstacleKind.NONE, ObstacleKind.BUILDING, ObstacleKind.GROUND} <= kinds
    agree = (a.kind == b.kind) & (
        (np.isnan(a.distance_m) & np.isnan(b.distance_m))
        | (np.abs(a.distance_m - b.distance_m) < 1e-3)
    )
    # Rays that graze a building's corner edge within millimetres may differ (Bullet's
    # triangle test has a small tolerance, Embree's is watertight): at most 1 in 2,000.
    assert np.count_nonzero(~agree[free]) <= free.sum() / 2000


def test_the_ground_is_an_infinite_plane_at_zero_height():
    with World({}, ground=True, ray_engine="embree") as world:
        origins = np.array([[0.0, 0.0, -30.0], [5e4, -5e4, -10.0], [0.0, 0.0, -30.0]])
        down = np.array([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8], [0.0, 0.0, -1.0]])  # last: up
        hits = world.cast_rays(origins, down, RANGE_M)
    assert hits.distance_m[:2] == pytest.approx([30.0, 12.5], abs=1e-4)
    assert list(hits.kind[:2]) == [ObstacleKind.GROUND] * 2
    assert np.isnan(hits.distance_m[2]) and hits.kind[2] == ObstacleKind.NONE


def test_a_flight_with_embree_follows_pybullets_path():
    # Not bit for bit: float32 distances move a reading across a 0.2 m quantisation step now
    # and then, and the closed loop amplifies it (here the paths first part by 1 mm at 32.1 s
    # with robust_waypoint and robust_street; at 39.9 s with robust_lead, whose D_safe is fixed;
    # with robust_swing they stay within 1 mm to the goal at 94.1 s; with robust_canyon until
    # 83.4 s, reaching the goal together at 93.7 s; with robust_room, the default, until 85.5 s,
    # together at 98.0 s).
    # Until then the paths are one (within 1 mm): a ray engine off by 5 cm parts from the
    # first second and is 0.86 m away by 31 s.
    from sim3d.config.scenario import MissionConfig, WorldConfig
    from sim3d.loop import fly

    base = Scenario(mission=MissionConfig(time_limit_s=31.0))
    pb = fly(base)
    em = fly(Scenario(mission=base.mission, world=WorldConfig(ray_engine="embree")))
    assert pb.result.outcome == em.result.outcome
    gap_m = np.linalg.norm(pb.pos_ned_m[-1] - em.pos_ned_m[-1])
    assert gap_m < 0.05, f"embree's flight ended {gap_m:.3f} m from pybullet's"


def test_without_embreex_the_fix_is_named(monkeypatch):
    monkeypatch.setattr(embree_rays, "rtcore_scene", None)
    with pytest.raises(ConfigError, match=r"world\.ray_engine = 'embree': embreex is not instal"):
        from_mapping(Scenario, {"world": {"ray_engine": "embree"}}, "s.toml")
    with pytest.raises(ImportError, match=r"sim3d\[embree\]"):
        World({}, ray_engine="embree")


def test_an_unknown_engine_is_refused():
    with pytest.raises(ConfigError, match=r"world\.ray_engine = 'optix': expected one of"):
        from_mapping(Scenario, {"world": {"ray_engine": "optix"}}, "s.toml")
    with pytest.raises(ValueError, match="ray_engine = 'optix'"):
        World({}, ray_engine="optix")
