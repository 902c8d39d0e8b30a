"""Benchmark: what one JSBSim step costs inside the closed loop, against bare JSBSim.

    python tools/bench_jsbsim_in_loop.py [--seconds 20] [--repeats 9] [--json FILE]
        [--ray-engine pybullet|embree]

`tools/bench.py`'s stage table times JSBSim's steps in the loop at about twice their bare cost.
This tool finds out why, by timing every `FGFDMExec.run` call by its place in the tick (the
loop makes four steps a tick at 200 Hz) in these runs, interleaved per repeat:

* **bare**: the steps and a roll command written once a tick, nothing else (bench.py's bare run);
* **bare + samples**: the same, with the loop's pose read (`JSBSimFDM.sample`, 17 property
  reads) after every step, as the loop does;
* **bare + samples + N MB**: the same, and between ticks a pass over an N MB array, which
  evicts that much of the CPU caches (the stand-in for the rest of the tick's work);
* **closed loop**: the default grid_a mission of `sim3d fly`, `JSBSimFDM.step` timed per call;
  with `--ray-engine embree` (embreex installed) also the same mission with Embree's rays, whose
  tree is smaller than Bullet's.

Every run times each step alike (one `perf_counter_ns` pair), so the rows compare. The ceiling
it prints is what the closed loop could reach if all its other work cost nothing: bare JSBSim's
time per tick over the loop's JSBSim steps alone.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # sibling tools, run as a script or not
from bench import _median, _scenario, machine_info, started_fdm

from sim3d.atomic import write_text_atomic
from sim3d.environment import embree_rays
from sim3d.loop import build_city, fly
from sim3d.vehicle import jsbsim_props as jp
from sim3d.vehicle.jsbsim import JSBSimFDM

EVICT_MB = (1.0, 16.0)  # array sizes streamed between ticks: within and beyond a core's L2/L3


def bare_steps(scenario, city, seconds: float, sample: bool, evict_mb: float) -> np.ndarray:
    """Microseconds of each step, (ticks, steps per tick), of bare JSBSim at the mission's start."""
    fdm = started_fdm(scenario, city)
    run = fdm._fdm.run  # bench-only access to the JSBSim executive, as in bench.py
    roll_node = fdm.props.node(jp.ROLL_CMD)
    evict = np.ones(int(evict_mb * 1e6) // 8) if evict_mb > 0 else None
    n, now = scenario.rates.fdm_steps_per_tick, time.perf_counter_ns
    ticks = round(seconds * scenario.rates.control_hz)
    out = np.zeros((ticks, n))
    for i in range(ticks):
        roll_node.set_double_value(0.3 * math.sin(0.2 * math.pi * i / scenario.rates.control_hz))
        if evict is not None:
            evict.sum()  # reads every byte: the caches now hold the array, not JSBSim
        for j in range(n):
            t0 = now()
            run()
            out[i, j] = now() - t0
            if sample:
                fdm.sample()
    return out / 1e3


def loop_steps(scenario, city) -> np.ndarray:
    """Microseconds of each JSBSim step, (ticks, steps per tick), in one closed-loop mission."""
    original, times, now = JSBSimFDM.step, [], time.perf_counter_ns

    def timed_step(self, n: int = 1) -> None:
        t0 = now()
        original(self, n)
        times.append(now() - t0)

    JSBSimFDM.step = timed_step
    try:
        fly(scenario, city=city)
    finally:
        JSBSimFDM.step = original
    n = scenario.rates.fdm_steps_per_tick
    return np.array(times[: len(times) // n * n]).reshape(-1, n) / 1e3


def run(seconds: float, repeats: int, progress=print, embree: bool = False) -> dict[str, object]:
    scenario = _scenario(seconds, "pybullet")
    city = build_city(scenario)
    loops = {"closed loop": scenario}
    if embree:
        loops["closed loop, Embree rays"] = _scenario(seconds, "embree")
    for loop_scenario in loops.values():
        fly(loop_scenario, city=city)  # warm-up: imports, caches
    cases = [("bare", False, 0.0), ("bare + samples", True, 0.0)]
    cases += [(f"bare + samples + {mb:g} MB", True, mb) for mb in EVICT_MB]
    by_case: dict[str, list[np.ndarray]] = {name: [] for name, _, _ in cases}
    by_case.update({name: [] for name in loops})
    for i in range(repeats):
        progress(f"repeat {i + 1} of {repeats} ...")
        for name, sample, mb in cases:
            by_case[name].append(bare_steps(scenario, city, seconds, sample, mb).mean(axis=0))
        for name, loop_scenario in loops.items():
            by_case[name].append(loop_steps(loop_scenario, city).mean(axis=0))
    # The least disturbed repeat of each case: on a shared host a neighbour's load only ever
    # adds time, and it comes and goes within a repeat's seconds.
    rows = {name: min(runs, key=np.sum).tolist() for name, runs in by_case.items()}
    medians = {name: _median([float(np.sum(r)) for r in runs]) for name, runs in by_case.items()}
    return {
        "machine": machine_info(),
        "seconds": seconds,
        "repeats": repeats,
        "us_per_step_by_place_in_tick": rows,
        "median_us_per_tick": medians,
        "ceiling_ratio": sum(rows["bare"]) / sum(rows["closed loop"]),
    }


def report(r: dict) -> str:
    rows = r["us_per_step_by_place_in_tick"]
    n = len(rows["bare"])
    head = " ".join(f"{'step ' + str(j + 1):>8}" for j in range(n))
    lines = [
        f"the fastest of {r['repeats']} interleaved repeats, {r['seconds']:g} simulated s each; "
        f"load average at start {r['machine']['load_average_1min']:.2f}",
        "",
        f"{'us per JSBSim step, by its place in the tick':44} {head}"
        f" {'tick':>8} {'x bare':>7} {'median tick':>12}",
    ]
    bare_tick = sum(rows["bare"])
    for name, steps in rows.items():
        cells = " ".join(f"{s:8.1f}" for s in steps)
        median = r["median_us_per_tick"][name]
        lines.append(
            f"{name:44} {cells} {sum(steps):8.1f} {sum(steps) / bare_tick:7.2f} {median:12.1f}"
        )
    lines += [
        "",
        f"ceiling: with every other stage free, the closed loop / bare JSBSim ratio would be "
        f"{r['ceiling_ratio']:.2f} (target 0.5)",
    ]
    return "\n".join(lines)


def _to_stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--seconds",
        type=float,
        default=20.0,
        help="simulated s a run (a few seconds or more: a 0.2 s run printed a ceiling of 3.3)",
    )
    parser.add_argument("--repeats", type=int, default=9, help="repeats (the fastest kept)")
    parser.add_argument("--json", type=Path, metavar="FILE", help="also write results as JSON")
    parser.add_argument(
        "--ray-engine",
        choices=("pybullet", "embree"),
        default="pybullet",
        help="embree: also fly the closed loop with Embree's rays (needs embreex)",
    )
    args = parser.parse_args(argv)
    if not (args.seconds > 0 and args.repeats >= 1):
        parser.error(f"--seconds {args.seconds} --repeats {args.repeats}: expected > 0 and >= 1")
    embree = args.ray_engine == "embree"
    if embree and not embree_rays.available():
        parser.error("--ray-engine embree: embreex is not installed (pip install 'sim3d[embree]')")
    results = run(args.seconds, args.repeats, _to_stderr, embree)
    print(report(results))
    if args.json:
        write_text_atomic(args.json, json.dumps(results, indent=2) + "\n")  # whole or not at all


if __name__ == "__main__":
    main()
