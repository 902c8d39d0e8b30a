"""Benchmark: the closed loop's real-time factor against bare JSBSim, per stage, and scaling.

    python tools/bench.py [--quick] [--json FILE] [--repeats N] [--profile N]

One run prints, side by side (issue 8):

* bare JSBSim: steps per second of the scenario's airframe at the loop's step (1 / rates.fdm_hz),
  autopilot on, only the roll command written between control periods;
* the closed loop, headless: the default `grid_a` mission at the default rates (500 Hz pulses,
  5 divergence rays per beam, Kalman filters, 50 Hz control), as a real-time factor (RTF:
  simulated seconds per wall second) and as a ratio to bare JSBSim;
* the same with a Rerun recording to a file, as a slowdown;
* the time per simulated second of each stage, from one instrumented mission: the stages'
  methods are wrapped with `time.perf_counter_ns` timers here, the loop itself is untouched;
* scaling: the loop's 100-ray batch at about 100, 1,000 and 10,000 buildings, city generation
  and PyBullet load at those sizes, and sweep throughput on 1 and 2 worker processes.

Every figure is the median over repeats. `--json FILE` writes them for machines; `--quick` takes
under a minute. Not a test: the numbers depend on the machine (and on its load, which is
recorded). docs/benchmarks.md holds a reference run and explains the figures.
"""

from __future__ import annotations

import argparse
import contextlib
import cProfile
import dataclasses
import functools
import io
import json
import math
import os
import platform
import pstats
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

import numpy as np

from sim3d.atomic import write_text_atomic
from sim3d.cities.generate import generate_city
from sim3d.config.flight import resolve_mission
from sim3d.config.scenario import MissionConfig, Scenario, WorldConfig
from sim3d.controllers.filters import RangeFilter
from sim3d.controllers.guidance import GuidanceLaw
from sim3d.environment import embree_rays
from sim3d.environment.world import World
from sim3d.loop import build_city, fly
from sim3d.sensors.rangefinder import Rangefinders
from sim3d.sensors.rangefinder_config import RangefinderConfig
from sim3d.vehicle import jsbsim_props as jp
from sim3d.vehicle.jsbsim import JSBSimFDM
from sim3d.vehicle.model import FlightStart

sys.path.insert(0, str(Path(__file__).resolve().parent))  # sibling tools, run as a script or not
from bench_cities import grid_city_spec, street_point, timed

# Targets of issue 17 (docs/benchmarks.md): the ratio and RTF on the default configuration.
TARGET_RATIO = 0.5
TARGET_RTF = 400.0
TARGET_RECORDING_SLOWDOWN = 0.15
TARGET_MISSIONS_PER_MIN_PER_CORE = 200.0
# Grid sizes (blocks per side) of tools/bench_cities.py's grid_a-style city: 95, 1,050 and
# 10,169 buildings.
CITY_BLOCKS = (3, 10, 31)


@dataclass(frozen=True)
class Settings:
    """How much to measure. `time_limit_s` None flies the default mission to its end."""

    repeats: int
    bare_seconds: float
    time_limit_s: float | None
    city_blocks: tuple[int, ...]
    city_repeats: int
    ray_repeats: int
    sweep_missions: int
    sweep_time_limit_s: float | None
    env_steps: int  # learning-environment steps per measurement


FULL = Settings(5, 120.0, None, CITY_BLOCKS, 3, 300, 4, None, 2000)
QUICK = Settings(3, 30.0, 60.0, CITY_BLOCKS[:2], 1, 100, 2, 30.0, 400)
SMOKE = Settings(1, 1.0, 2.0, CITY_BLOCKS[:1], 1, 5, 1, 1.0, 20)  # tests: seconds, not minutes


# -- the machine --------------------------------------------------------------------------------


def machine_info() -> dict[str, object]:
    """CPU model and cores, library versions and the load average, for the record."""
    model = platform.processor() or platform.machine()
    with contextlib.suppress(OSError, subprocess.SubprocessError):
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            if line.startswith("Model name:"):
                model = line.split(":", 1)[1].strip()
    versions = {}
    for package in ("numpy", "pybullet", "jsbsim", "rerun-sdk", "trimesh", "embreex"):
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            versions[package] = "absent"
    return {
        "cpu_model": model,
        "logical_cpus": os.cpu_count(),
        "usable_cpus": len(os.sched_getaffinity(0)),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "load_average_1min": os.getloadavg()[0],
        **versions,
    }


# -- bare JSBSim ----------------------------------------------------------------------------------


def started_fdm(scenario: Scenario, city) -> JSBSimFDM:
    """The scenario's airframe in JSBSim at the loop's step, reset to the mission's start."""
    mission = resolve_mission(scenario.mission, city)
    fdm = JSBSimFDM(scenario.aircraft.name, dt_s=1.0 / scenario.rates.fdm_hz)
    fdm.reset(
        FlightStart(
            mission.start_north_m,
            mission.start_east_m,
            mission.altitude_m,
            mission.heading_rad,
            mission.airspeed_mps,
        )
    )
    return fdm


def bench_bare_jsbsim(scenario: Scenario, city, seconds: float) -> dict[str, float]:
    """Bare JSBSim at the loop's step: the mission's start, the autopilot flying, a slowly
    weaving roll command written once per control period, nothing else in Python."""
    fdm = started_fdm(scenario, city)
    # The raw executive and property node: the floor, without even JSBSimFDM.step's checks.
    run = fdm._fdm.run  # bench-only access to the JSBSim executive
    roll_node = fdm.props.node(jp.ROLL_CMD)
    n = scenario.rates.fdm_steps_per_tick
    ticks = round(seconds * scenario.rates.control_hz)
    commands = [0.3 * math.sin(0.2 * math.pi * i / scenario.rates.control_hz) for i in range(ticks)]
    t0, c0 = time.perf_counter_ns(), time.process_time_ns()
    for cmd in commands:
        roll_node.set_double_value(cmd)
        for _ in range(n):
            run()
    wall_s = (time.perf_counter_ns() - t0) * 1e-9
    cpu_s = (time.process_time_ns() - c0) * 1e-9
    steps = ticks * n
    return {
        "steps_per_s": steps / wall_s,
        "us_per_step": wall_s / steps * 1e6,
        "rtf": steps * fdm.dt_s / wall_s,
        "cpu_rtf": steps * fdm.dt_s / cpu_s,
    }


# -- the closed loop ------------------------------------------------------------------------------


def fly_timed(scenario: Scenario, city, recorder=None) -> tuple[float, float, float, object]:
    """(wall s, CPU s of every thread, simulated s, flight) of one `fly`, with the city already
    generated (the World's load and JSBSim's model load and spin-up are included)."""
    t0, c0 = time.perf_counter_ns(), time.process_time_ns()
    flight = fly(scenario, recorder=recorder, city=city)
    if recorder is not None:
        recorder.close()  # finishing the file is part of recording's cost
    wall_s = (time.perf_counter_ns() - t0) * 1e-9
    cpu_s = (time.process_time_ns() - c0) * 1e-9
    return wall_s, cpu_s, flight.result.metrics.time_s, flight


def fly_recorded(scenario: Scenario, city, folder: Path, i: int) -> tuple[float, float, float, int]:
    """`fly_timed` with a RerunRecorder writing an .rrd; the file's size in bytes last."""
    from sim3d.output.rerun_recorder import RerunRecorder

    path = folder / f"bench_{i}.rrd"
    wall_s, cpu_s, sim_s, _ = fly_timed(scenario, city, RerunRecorder(path=path))
    size = path.stat().st_size
    path.unlink()
    return wall_s, cpu_s, sim_s, size


# -- per-stage instrumentation --------------------------------------------------------------------


class StageClock:
    """Exclusive wall time per stage: a nested stage's time is not also its caller's."""

    def __init__(self) -> None:
        self.ns: dict[str, int] = {}
        self.calls: dict[str, int] = {}
        self._stack: list[list[int]] = []  # [start ns, children's ns]

    def wrap(self, stage: str, fn):
        clock, stack, now = self, self._stack, time.perf_counter_ns

        @functools.wraps(fn)
        def timed_call(*args, **kwargs):
            stack.append([now(), 0])
            try:
                return fn(*args, **kwargs)
            finally:
                start, children = stack.pop()
                elapsed = now() - start
                clock.ns[stage] = clock.ns.get(stage, 0) + elapsed - children
                clock.calls[stage] = clock.calls.get(stage, 0) + 1
                if stack:
                    stack[-1][1] += elapsed

        return timed_call


# (owner, attribute, stage): what each stage of the loop calls. Setup is timed to be excluded.
def _instrumented_points():
    import sim3d.environment.world as world_module

    return (
        (JSBSimFDM, "__init__", "setup"),
        (JSBSimFDM, "reset", "setup"),
        (World, "__init__", "setup"),
        (JSBSimFDM, "step", "jsbsim"),
        (JSBSimFDM, "sample", "state_read"),  # every step (the loop's poses)
        (JSBSimFDM, "state_of", "state_read"),  # the states the loop makes of them
        (Rangefinders, "pulse_times", "sensor_model"),
        (Rangefinders, "rays", "sensor_model"),
        (Rangefinders, "rays_at_poses", "sensor_model"),
        (Rangefinders, "measure", "sensor_model"),
        (World, "cast_rays", "ray_cast_python"),
        (world_module.pybullet, "rayTestBatch", "ray_cast_pybullet"),
        (World, "nearest_obstacle", "clearance"),
        (World, "sweep_sphere", "clearance"),
        (embree_rays.EmbreeRays, "cast", "ray_cast_embree"),
        (RangeFilter, "feed", "filtering"),
        (GuidanceLaw, "step", "guidance_rest"),
    )


@contextlib.contextmanager
def instrumented(clock: StageClock):
    """Temporarily replace the stages' methods with timed ones (restored on exit)."""
    saved = []
    try:
        for owner, name, stage in _instrumented_points():
            original = getattr(owner, name)
            saved.append((owner, name, original))
            setattr(owner, name, clock.wrap(stage, original))
        yield clock
    finally:
        for owner, name, original in reversed(saved):
            setattr(owner, name, original)


def _wrapper_cost_ns() -> float:
    """What one timed call adds over a plain call (subtracted from the loop's own time)."""
    clock = StageClock()

    def plain():
        return None

    wrapped = clock.wrap("x", plain)
    n = 200_000
    t0 = time.perf_counter_ns()
    for _ in range(n):
        plain()
    t1 = time.perf_counter_ns()
    for _ in range(n):
        wrapped()
    t2 = time.perf_counter_ns()
    return max((t2 - t1) - (t1 - t0), 0) / n


STAGE_ROWS = (
    ("jsbsim", "JSBSim steps (FGFDMExec.run)"),
    ("state_read", "state reads (JSBSimFDM.sample, state_of)"),
    ("ray_cast_pybullet", "ray casts: pybullet.rayTestBatch"),
    ("ray_cast_embree", "ray casts: Embree (world.ray_engine)"),
    ("ray_cast_python", "ray casts: World.cast_rays, Python side"),
    ("sensor_model", "sensor model (pulse times, ray poses, returns)"),
    ("filtering", "filtering (Kalman tracks, RangeFilter.feed)"),
    ("guidance_rest", "rest of flight software (guidance law)"),
    ("clearance", "clearance and contact (World.sweep_sphere)"),
    ("loop_overhead", "loop's own work (poses, interpolation, metrics)"),
    ("instrumentation", "timers of this benchmark (estimated)"),
)


def profile_stages(scenario: Scenario, city) -> dict[str, float]:
    """Milliseconds per simulated second of each stage over one mission, setup excluded."""
    clock = StageClock()
    with instrumented(clock):
        wall_s, _, sim_s, flight = fly_timed(scenario, city)
    per_call_ns = _wrapper_cost_ns()
    total_ns = wall_s * 1e9 - clock.ns.get("setup", 0)
    stages = {k: 0 for k, _ in STAGE_ROWS}  # a stage never called (the other engine) is 0
    stages.update({k: v for k, v in clock.ns.items() if k != "setup"})
    instrumentation_ns = per_call_ns * sum(clock.calls.values())
    stages["instrumentation"] = instrumentation_ns
    stages["loop_overhead"] = total_ns - sum(stages.values())
    ms_per_sim_s = {k: v / 1e6 / sim_s for k, v in stages.items()}
    ms_per_sim_s["total"] = total_ns / 1e6 / sim_s
    ms_per_sim_s["setup_ms"] = clock.ns.get("setup", 0) / 1e6
    ms_per_sim_s["ticks"] = float(len(flight.time_s))
    return ms_per_sim_s


def cprofile_top(scenario: Scenario, city, n: int) -> str:
    """cProfile's top `n` functions by own time over one mission, as text."""
    profiler = cProfile.Profile()
    profiler.enable()
    fly(scenario, city=city)
    profiler.disable()
    out = io.StringIO()
    pstats.Stats(profiler, stream=out).strip_dirs().sort_stats("tottime").print_stats(n)
    return out.getvalue()


# -- scaling --------------------------------------------------------------------------------------


def loop_batch(point_ned_m: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """The loop's per-tick batch at a point: 10 pulses x 2 beams x 5 rays, flying north."""
    sensor = Rangefinders(RangefinderConfig(), np.random.default_rng(0))
    times = sensor.pulse_times(0.0, 0.02)
    pos = point_ned_m + np.outer(times, [10.0, 0.0, 0.0])  # 10 m/s northward
    rays = sensor.rays(times, pos, np.zeros((len(times), 3)))
    return rays.origins_ned_m, rays.directions_ned, sensor.config.max_range_m


def bench_city_size(blocks: int, settings: Settings) -> dict[str, float]:
    """Generation, load and the loop's query costs for a grid city of blocks x blocks."""
    spec = grid_city_spec(blocks)
    gen_s = timed(lambda: generate_city(spec), settings.city_repeats)
    city = generate_city(spec)
    load_s = timed(lambda: World.from_city(city).close(), settings.city_repeats)
    origins, directions, max_range_m = loop_batch(street_point(city))
    point = street_point(city)
    with World.from_city(city) as world:
        cast_s = timed(
            lambda: world.cast_rays(origins, directions, max_range_m, check_inside=False),
            settings.ray_repeats,
        )
        clearance_s = timed(lambda: world.nearest_obstacle(point, 20.0), settings.ray_repeats)
    return {
        "blocks": blocks,
        "buildings": len(city.buildings),
        "triangles": sum(len(m.faces) for m in city.meshes_enu.values()),
        "generate_s": gen_s,
        "load_s": load_s,
        "batch_rays": len(origins),
        "batch_us": cast_s * 1e6,
        "clearance_us": clearance_s * 1e6,
    }


# -- sweep ----------------------------------------------------------------------------------------


def _sweep_plan(runs: int, time_limit_s: float | None, ray_engine: str = "pybullet"):
    from sim3d.studies.sweep import SweepPlan, make_settings

    base = _scenario(time_limit_s, ray_engine)
    return SweepPlan(base=base, fixed=(), params=(), settings=make_settings((), ()), runs=runs)


def bench_sweep(workers: int, settings: Settings, ray_engine: str = "pybullet") -> dict[str, float]:
    """`sim3d sweep`'s own machinery (grid_a, baseline setting, drawn missions, each worker
    building its city) on `workers` processes: missions per minute and simulated seconds per
    wall second. A first small sweep starts the pool and its imports before the clock."""
    from sim3d.studies.sweep_exec import open_executor, run_sweep

    with open_executor(workers) as pool, tempfile.TemporaryDirectory() as folder:
        warm, out = Path(folder) / "warm", Path(folder) / "out"
        warm.mkdir()
        out.mkdir()
        run_sweep(_sweep_plan(workers, 0.5, ray_engine), warm, pool)
        plan = _sweep_plan(
            settings.sweep_missions * workers, settings.sweep_time_limit_s, ray_engine
        )
        t0 = time.perf_counter_ns()
        done = run_sweep(plan, out, pool)
        wall_s = (time.perf_counter_ns() - t0) * 1e-9
    sim_s = sum(float(row.time_s or 0.0) for row in done.rows)
    errors = sum(row.outcome == "error" for row in done.rows)
    return {
        "workers": workers,
        "missions": done.new_rows,
        "errors": errors,
        "wall_s": wall_s,
        "missions_per_min": done.new_rows / wall_s * 60.0,
        "sim_s_per_wall_s": sim_s / wall_s,
    }


def bench_env(num_envs: int, steps: int) -> dict[str, float]:
    """sim3d/CityAvoid-v0 (sim3d.envs) with the zero-residual policy (the law): environment
    steps per wall second, one env in this process or `num_envs` in worker processes
    (gymnasium's AsyncVectorEnv); resets (a city each) are inside the clock, as in training."""
    import gymnasium as gym

    import sim3d.envs  # noqa: F401

    if num_envs == 1:
        env = gym.make("sim3d/CityAvoid-v0")
        env.reset(seed=0)
        t0 = time.perf_counter_ns()
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(np.zeros(1, np.float32))
            if terminated or truncated:
                env.reset()
        wall_s = (time.perf_counter_ns() - t0) * 1e-9
        env.close()
    else:
        envs = gym.make_vec("sim3d/CityAvoid-v0", num_envs=num_envs, vectorization_mode="async")
        envs.reset(seed=list(range(num_envs)))
        action = np.zeros((num_envs, 1), np.float32)
        t0 = time.perf_counter_ns()
        for _ in range(steps // num_envs):
            envs.step(action)  # autoreset: a finished env starts its next episode itself
        wall_s = (time.perf_counter_ns() - t0) * 1e-9
        envs.close()
        steps = steps // num_envs * num_envs
    return {"num_envs": num_envs, "steps": steps, "steps_per_s": steps / wall_s}


# -- the run --------------------------------------------------------------------------------------


def _median(values) -> float:
    return float(np.median(np.asarray(values, dtype=float)))


def _scenario(time_limit_s: float | None, ray_engine: str) -> Scenario:
    return Scenario(
        mission=MissionConfig(time_limit_s=time_limit_s), world=WorldConfig(ray_engine=ray_engine)
    )


def run(settings: Settings, progress=print, ray_engine: str = "pybullet") -> dict[str, object]:
    """Measure everything; a dict of medians (and the raw repeats) ready for JSON.

    `ray_engine` is the engine of every closed-loop figure; with the default (PyBullet) and
    embreex installed, the headless mission is also flown with Embree, interleaved."""
    results: dict[str, object] = {
        "machine": machine_info(),
        "settings": dataclasses.asdict(settings),
        "ray_engine": ray_engine,
    }
    scenario = _scenario(settings.time_limit_s, ray_engine)
    city = build_city(scenario)
    fly_timed(scenario, city)  # warm-up: imports, caches
    embree = None
    if ray_engine == "pybullet" and embree_rays.available():
        embree = dataclasses.replace(scenario, world=WorldConfig(ray_engine="embree"))
        fly_timed(embree, city)
    # Repeats interleave the three measurements, so a change in the machine's load (it may be
    # shared) hits all three alike; the slowdown pairs each recorded run with its headless one.
    bare, loop, recorded, loop_embree = [], [], [], []
    with tempfile.TemporaryDirectory() as folder:
        fly_recorded(scenario, city, Path(folder), -1)  # warm-up: rerun's first recording
        for i in range(settings.repeats):
            progress(f"repeat {i + 1} of {settings.repeats}: bare JSBSim, headless, recorded ...")
            bare.append(bench_bare_jsbsim(scenario, city, settings.bare_seconds))
            loop.append(fly_timed(scenario, city)[:3])
            recorded.append(fly_recorded(scenario, city, Path(folder), i))
            if embree is not None:
                loop_embree.append(fly_timed(embree, city)[:3])
    progress("stages ...")
    stages, embree_stages = [], []
    for _ in range(settings.repeats):  # interleaved too: the engines' profiles share the load
        stages.append(profile_stages(scenario, city))
        if embree is not None:
            embree_stages.append(profile_stages(embree, city))

    bare_rtf = _median([b["rtf"] for b in bare])
    bare_cpu_rtf = _median([b["cpu_rtf"] for b in bare])
    loop_rtf = [sim / wall for wall, _, sim in loop]
    loop_cpu_rtf = [sim / cpu for _, cpu, sim in loop]
    rec_rtf = [sim / wall for wall, _, sim, _ in recorded]
    rec_cpu_rtf = [sim / cpu for _, cpu, sim, _ in recorded]
    results.update(
        {
            "bare_jsbsim_rtf": bare_rtf,
            "bare_jsbsim_steps_per_s": _median([b["steps_per_s"] for b in bare]),
            "bare_jsbsim_us_per_step": _median([b["us_per_step"] for b in bare]),
            "fdm_hz": scenario.rates.fdm_hz,
            "mission_sim_s": loop[0][2],
            "closed_loop_wall_s": _median([wall for wall, _, _ in loop]),
            "closed_loop_rtf": _median(loop_rtf),
            "closed_to_bare_ratio": _median(loop_rtf) / bare_rtf,
            "recorded_rtf": _median(rec_rtf),
            # > 0 means slower: the median of each repeat's recorded / headless wall time - 1.
            "recording_slowdown": _median(
                [r[0] / h[0] - 1.0 for r, h in zip(recorded, loop, strict=True)]
            ),
            "recording_bytes": _median([r[3] for r in recorded]),
            # The same on CPU time (all threads): steadier than wall time on a shared machine.
            "cpu": {
                "bare_jsbsim_rtf": bare_cpu_rtf,
                "closed_loop_rtf": _median(loop_cpu_rtf),
                "closed_to_bare_ratio": _median(loop_cpu_rtf) / bare_cpu_rtf,
                "recorded_rtf": _median(rec_cpu_rtf),
                "recording_slowdown": _median(
                    [r[1] / h[1] - 1.0 for r, h in zip(recorded, loop, strict=True)]
                ),
            },
            "stages_ms_per_sim_s": {k: _median([s[k] for s in stages]) for k in stages[0]},
            "repeats": {
                "bare_jsbsim_rtf": [b["rtf"] for b in bare],
                "closed_loop_rtf": loop_rtf,
                "recorded_rtf": rec_rtf,
            },
        }
    )
    if loop_embree:
        results["embree"] = {
            "stages_ms_per_sim_s": {
                k: _median([st[k] for st in embree_stages]) for k in embree_stages[0]
            },
            "mission_sim_s": loop_embree[0][2],
            "closed_loop_rtf": _median([sim / wall for wall, _, sim in loop_embree]),
            "cpu_closed_loop_rtf": _median([sim / cpu for _, cpu, sim in loop_embree]),
        }
        results["embree"]["closed_to_bare_ratio"] = results["embree"]["closed_loop_rtf"] / bare_rtf
        results["embree"]["cpu_closed_to_bare_ratio"] = (
            results["embree"]["cpu_closed_loop_rtf"] / bare_cpu_rtf
        )
    progress("city sizes ...")
    results["scaling"] = [bench_city_size(b, settings) for b in settings.city_blocks]
    progress("sweep ...")
    results["sweep"] = [bench_sweep(w, settings, ray_engine) for w in (1, 2)]
    progress("learning environment ...")
    results["env"] = [bench_env(n, settings.env_steps) for n in (1, 2)]
    results["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return results


def _verdict(ok: bool) -> str:
    return "meets target" if ok else "MISSES target"


def _rtf_row(label: str, r: dict, key: str) -> str:
    wall, cpu = r[key], r["cpu"][key]
    return (
        f"{label:40} {wall:7.1f} {wall / r['bare_jsbsim_rtf']:6.3f}"
        f" {cpu:8.1f} {cpu / r['cpu']['bare_jsbsim_rtf']:6.3f}"
    )


def _sweep_missions(r: dict) -> str:
    limit_s = r["settings"]["sweep_time_limit_s"]
    return "whole missions" if limit_s is None else f"missions cut at {limit_s:g} s"


def _embree_rows(r: dict) -> list[str]:
    e = r.get("embree")
    if not e:
        return []
    return [
        f"{'closed loop, headless, Embree rays':40} {e['closed_loop_rtf']:7.1f}"
        f" {e['closed_to_bare_ratio']:6.3f} {e['cpu_closed_loop_rtf']:8.1f}"
        f' {e["cpu_closed_to_bare_ratio"]:6.3f}   (world.ray_engine = "embree")'
    ]


def report(r: dict) -> str:
    """The table for people."""
    m = r["machine"]
    lines = [
        f"machine: {m['cpu_model']}, {m['usable_cpus']} usable CPUs, python {m['python']}, "
        f"numpy {m['numpy']}, pybullet {m['pybullet']}, jsbsim {m['jsbsim']}, "
        f"rerun {m['rerun-sdk']}; load average at start {m['load_average_1min']:.2f}",
        f"medians of {r['settings']['repeats']} repeats; mission {r['mission_sim_s']:.1f} "
        "simulated s (grid_a, default rates)",
        "",
        f"{'':40} {'RTF':>7} {'ratio':>6} {'CPU RTF':>8} {'ratio':>6}",
        _rtf_row(f"bare JSBSim ({r['fdm_hz']:g} Hz)", r, "bare_jsbsim_rtf")
        + f"   {r['bare_jsbsim_us_per_step']:.2f} us per step",
        _rtf_row("closed loop, headless", r, "closed_loop_rtf")
        + f"   ratio {_verdict(r['cpu']['closed_to_bare_ratio'] >= TARGET_RATIO)} {TARGET_RATIO};"
        f" CPU RTF {_verdict(r['cpu']['closed_loop_rtf'] >= TARGET_RTF)} {TARGET_RTF:g}",
        *_embree_rows(r),
        _rtf_row("closed loop, Rerun recording to a file", r, "recorded_rtf")
        + f"   {100 * r['recording_slowdown']:+.0f}% wall, "
        f"{100 * r['cpu']['recording_slowdown']:+.0f}% CPU "
        f"({_verdict(r['recording_slowdown'] <= TARGET_RECORDING_SLOWDOWN)} "
        f"+{100 * TARGET_RECORDING_SLOWDOWN:.0f}%), {r['recording_bytes'] / 1e6:.1f} MB",
        "",
        f"{'stage (one instrumented mission)':52} {'ms/sim s':>9} {'us/tick':>8} {'share':>6}",
    ]
    st = r["stages_ms_per_sim_s"]
    em = r.get("embree", {}).get("stages_ms_per_sim_s")
    if em:
        lines[-1] += f" {'Embree ms/sim s':>16}"
    per_tick = st["ticks"] / r["mission_sim_s"]  # ticks per simulated second
    for key, label in STAGE_ROWS:
        v = st.get(key, 0.0)
        line = f"{label:52} {v:9.2f} {v * 1e3 / per_tick:8.1f} {100 * v / st['total']:5.1f}%"
        lines.append(line + (f" {em.get(key, 0.0):16.2f}" if em else ""))
    lines.append(
        f"{'total (setup of ' + format(st['setup_ms'], '.0f') + ' ms excluded)':52} "
        f"{st['total']:9.2f} {st['total'] * 1e3 / per_tick:8.1f}"
        + (f" {'':6} {em['total']:16.2f}" if em else "")
    )
    lines += [
        "",
        f"{'blocks':>6} {'buildings':>9} {'triangles':>9} {'generate s':>10} {'load s':>7} "
        f"{'100-ray batch us':>16} {'clearance us':>12}",
    ]
    for s in r["scaling"]:
        lines.append(
            f"{s['blocks']:>6} {s['buildings']:>9} {s['triangles']:>9} {s['generate_s']:>10.2f}"
            f" {s['load_s']:>7.2f} {s['batch_us']:>16.1f} {s['clearance_us']:>12.1f}"
        )
    lines += [
        "",
        "sweep (sim3d.studies.sweep_exec.run_sweep, grid_a, baseline, drawn 600 m missions)",
        f"{'workers':>7} {'missions':>8} {'missions/min':>12} {'sim s/wall s':>12}",
    ]
    for s in r["sweep"]:
        lines.append(
            f"{s['workers']:>7} {s['missions']:>8} {s['missions_per_min']:>12.1f}"
            f" {s['sim_s_per_wall_s']:>12.1f}"
        )
    one = r["sweep"][0]["missions_per_min"]
    lines.append(
        f"per core {one:.1f} missions/min ({_verdict(one >= TARGET_MISSIONS_PER_MIN_PER_CORE)} "
        f"{TARGET_MISSIONS_PER_MIN_PER_CORE:g}; {_sweep_missions(r)}); "
        f"2 workers / 1: {r['sweep'][1]['missions_per_min'] / one:.2f}x "
        "(target 1.8x on an idle machine)"
    )
    lines += [
        "",
        "learning environment (sim3d/CityAvoid-v0, 10 Hz decisions, zero residual: the law)",
        f"{'envs':>7} {'steps':>8} {'steps/s':>12}",
    ]
    for e in r["env"]:
        lines.append(f"{e['num_envs']:>7} {e['steps']:>8} {e['steps_per_s']:>12.1f}")
    lines.append(f"\npeak RSS {r['peak_rss_mb']:.0f} MB")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="under a minute: shorter runs")
    parser.add_argument("--json", type=Path, metavar="FILE", help="also write results as JSON")
    parser.add_argument("--repeats", type=int, help="repeats per figure (median kept)")
    parser.add_argument(
        "--profile", type=int, metavar="N", default=0, help="also print cProfile's top N functions"
    )
    parser.add_argument(
        "--ray-engine",
        choices=("pybullet", "embree"),
        default="pybullet",
        help="world.ray_engine of every closed-loop figure (default: pybullet, the default)",
    )
    args = parser.parse_args(argv)
    settings = QUICK if args.quick else FULL
    if args.repeats:
        settings = dataclasses.replace(settings, repeats=args.repeats)
    results = run(
        settings,
        progress=lambda s: print(s, file=sys.stderr, flush=True),
        ray_engine=args.ray_engine,
    )
    print(report(results))
    if args.profile:
        scenario = _scenario(settings.time_limit_s, args.ray_engine)
        print()
        print(cprofile_top(scenario, build_city(scenario), args.profile))
    if args.json:
        write_text_atomic(args.json, json.dumps(results, indent=2) + "\n")  # whole or not at all


if __name__ == "__main__":
    main()
