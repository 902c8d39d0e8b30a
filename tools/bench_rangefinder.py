"""What the two rangefinders cost per simulated second: rays() + World.cast_rays + measure().

A small city (a grid of boxes and some poles, with the ground) and a banked, pitching circle
flown at 25 m. Each 50 Hz control tick casts all pulses of both beams since the last tick in one
batch, as the loop does. The cast is split into PyBullet's own rayTestBatch time and the rest of
`World.cast_rays` (conversion; no containment test, as in the loop). Bare JSBSim (the
project's airframe and autopilot, 120 Hz) is timed as the reference for the issue's budget:
the sensors should cost at most a quarter of it.

    python tools/bench_rangefinder.py [--seconds 20] [--rays 1 5 7 9] [--aircraft twinstar]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
import trimesh

import sim3d.environment.world as world_module
from sim3d.cities.model import ObstacleKind
from sim3d.environment.world import World
from sim3d.sensors.rangefinder import Rangefinders
from sim3d.sensors.rangefinder_config import RangefinderConfig

CONTROL_HZ = 50.0
ALTITUDE_M = 25.0
SPEED_MPS = 12.0
CIRCLE_RADIUS_M = 60.0


def small_city() -> dict[ObstacleKind, trimesh.Trimesh]:
    """A 5 x 5 grid of 20 m blocks, 30 m streets, heights 15-60 m, and 24 poles (ENU)."""
    rng = np.random.default_rng(3)
    blocks, poles = [], []
    for i in range(5):
        for j in range(5):
            if i == 2 and j == 2:
                continue  # an open square for the circle
            east, north = (i - 2) * 50.0, (j - 2) * 50.0
            height = rng.uniform(15.0, 60.0)
            box = trimesh.creation.box(extents=[20.0, 20.0, height])
            box.apply_translation([east, north, height / 2.0])
            blocks.append(box)
    for k in range(24):
        az = 2.0 * math.pi * k / 24
        pole = trimesh.creation.cylinder(radius=0.15, height=8.0, sections=12)
        pole.apply_translation([75.0 * math.cos(az), 75.0 * math.sin(az), 4.0])
        poles.append(pole)
    return {
        ObstacleKind.BUILDING: trimesh.util.concatenate(blocks),
        ObstacleKind.CLUTTER: trimesh.util.concatenate(poles),
    }


def poses(times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """NED position (K, 3) and roll, pitch, yaw (K, 3) on a coordinated circle, with a wobble."""
    omega = SPEED_MPS / CIRCLE_RADIUS_M
    phase = omega * times_s
    pos = np.stack(
        [
            CIRCLE_RADIUS_M * np.sin(phase),
            CIRCLE_RADIUS_M * (1.0 - np.cos(phase)),
            np.full_like(times_s, -ALTITUDE_M),
        ],
        axis=1,
    )
    roll = math.atan(SPEED_MPS**2 / (9.81 * CIRCLE_RADIUS_M)) + 0.1 * np.sin(3.0 * times_s)
    pitch = 0.05 * np.sin(2.0 * times_s)
    return pos, np.stack([roll, pitch, phase], axis=1)


class _Timed:
    """Wraps a function, adding its wall time to `seconds` (to split PyBullet from the rest)."""

    def __init__(self, fn):
        self.fn, self.seconds, self.calls = fn, 0.0, 0

    def __call__(self, *args, **kwargs):
        t = time.perf_counter()
        try:
            return self.fn(*args, **kwargs)
        finally:
            self.seconds += time.perf_counter() - t
            self.calls += 1


def bench_sensor(world: World, rays_per_beam: int, seconds: float) -> dict[str, float]:
    """Microseconds per simulated second of each stage, over `seconds` of flight."""
    config = RangefinderConfig(divergence_rays=rays_per_beam)
    sensor = Rangefinders(config, np.random.default_rng(0))
    ticks = round(seconds * CONTROL_HZ)
    # The loop's own work (pose interpolation) is precomputed: it is not the sensor's cost.
    schedule = []
    for i in range(ticks):
        times = sensor.pulse_times(i / CONTROL_HZ, (i + 1) / CONTROL_HZ)
        schedule.append((times, *poses(times)))
    spent = dict.fromkeys(("pulse_times", "rays", "cast", "measure"), 0.0)
    raw = _Timed(world_module.pybullet.rayTestBatch)
    world_module.pybullet.rayTestBatch = raw
    returns = 0
    try:
        for i, (times, pos, rpy) in enumerate(schedule):
            t0 = time.perf_counter()
            sensor.pulse_times(i / CONTROL_HZ, (i + 1) / CONTROL_HZ)
            t1 = time.perf_counter()
            rays = sensor.rays(times, pos, rpy)
            t2 = time.perf_counter()
            # As the loop casts them: no containment test (the mount is in free air).
            hits = world.cast_rays(
                rays.origins_ned_m, rays.directions_ned, config.max_range_m, check_inside=False
            )
            t3 = time.perf_counter()
            scan = sensor.measure(rays, hits)
            t4 = time.perf_counter()
            spent["pulse_times"] += t1 - t0
            spent["rays"] += t2 - t1
            spent["cast"] += t3 - t2
            spent["measure"] += t4 - t3
            returns += int(np.isfinite(scan.range_m).sum())
    finally:
        world_module.pybullet.rayTestBatch = raw.fn
    per_s = {k: v / seconds * 1e6 for k, v in spent.items()}
    per_s["cast_pybullet"] = raw.seconds / seconds * 1e6
    per_s["cast_world_rest"] = per_s["cast"] - per_s["cast_pybullet"]
    per_s["own"] = per_s["pulse_times"] + per_s["rays"] + per_s["measure"]
    per_s["total"] = per_s["own"] + per_s["cast"]
    per_s["batches_per_tick"] = raw.calls / ticks
    per_s["return_fraction"] = returns / (2 * len(np.concatenate([s[0] for s in schedule])))
    return per_s


def bench_bare_jsbsim(aircraft: str, seconds: float) -> float:
    """Microseconds of wall time per simulated second of bare JSBSim: the project's airframe
    with its autopilot at the default 120 Hz step, nothing in Python between steps."""
    from sim3d.vehicle.jsbsim import DEFAULT_DT_S, JSBSimFDM
    from sim3d.vehicle.model import FlightStart

    fdm = JSBSimFDM(aircraft)
    fdm.reset(FlightStart(0.0, 0.0, ALTITUDE_M, 0.0, SPEED_MPS))
    steps = round(seconds / DEFAULT_DT_S)
    t = time.perf_counter()
    fdm.step(steps)
    return (time.perf_counter() - t) / seconds * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="simulated seconds per run")
    parser.add_argument("--rays", type=int, nargs="+", default=[1, 5, 7, 9], help="rays per beam")
    parser.add_argument("--aircraft", default="twinstar", help="airframe for the JSBSim reference")
    parser.add_argument("--repeats", type=int, default=3, help="runs per setting; median kept")
    args = parser.parse_args()

    jsbsim_us = float(
        np.median([bench_bare_jsbsim(args.aircraft, args.seconds) for _ in range(args.repeats)])
    )
    print(f"bare JSBSim ({args.aircraft}, 120 Hz): {jsbsim_us / 1e3:.2f} ms per simulated second")
    print(f"budget, a quarter of it: {jsbsim_us / 4e3:.2f} ms per simulated second")
    print(
        f"rangefinders: 500 Hz x 2 beams, one batch per {CONTROL_HZ:.0f} Hz tick; medians of"
        f" {args.repeats} runs of {args.seconds:g} simulated s."
    )
    print("Figures in ms per simulated second, except us/tick.")
    print()
    print(
        "rays/beam  rays/tick | own: rays  measure  total (us/tick) |"
        " cast: pybullet  world rest | total  x budget"
    )
    with World(small_city()) as world:
        for r in args.rays:
            runs = [bench_sensor(world, r, args.seconds) for _ in range(args.repeats)]
            m = {k: float(np.median([run[k] for run in runs])) for k in runs[0]}
            rays_per_tick = r * 2 * round(500.0 / CONTROL_HZ)
            print(
                f"{r:9d}  {rays_per_tick:9d} |"
                f" {m['rays'] / 1e3:9.2f} {m['measure'] / 1e3:8.2f} {m['own'] / 1e3:6.2f}"
                f" ({m['own'] / CONTROL_HZ:5.1f})     |"
                f" {m['cast_pybullet'] / 1e3:14.2f} {m['cast_world_rest'] / 1e3:11.2f} |"
                f" {m['total'] / 1e3:5.2f} {m['total'] / (jsbsim_us / 4):8.1f}"
            )
    print()
    print(
        f"({m['batches_per_tick']:.1f} rayTestBatch calls per tick: the cast and the world's"
        f" containment test; {100 * m['return_fraction']:.0f}% of pulses return)"
    )


if __name__ == "__main__":
    main()
