"""Benchmark: `sim3d sweep` throughput, missions per minute on 1 and 2 local workers.

    python tools/bench_sweep.py [--missions 16] [--distance-m 600] [--workers 1,2] [--json F]

The same missions (grid_a, runs 0..N-1 of root seed 0, the baseline setting, start/goal the
sweep's default draw at --distance-m) on each worker count, through the sweep's own machinery
(`open_executor`, `run_sweep`: spawning workers, building each city, the CSV). Two figures
per count: "warm" times the missions only (the pool started, imports done, by a tiny sweep
first); "cold" is what a user sees, pool start-up included. The speedup is warm over warm.
The machine's load average is printed beside: on a shared machine it moves the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from sim3d.atomic import write_text_atomic
from sim3d.config.scenario import Scenario
from sim3d.studies.sweep import MissionDraw, SweepPlan, make_settings
from sim3d.studies.sweep_exec import open_executor, run_sweep


def plan(runs: int, distance_m: float, time_limit_s: float | None = None) -> SweepPlan:
    fixed = () if time_limit_s is None else (("mission.time_limit_s", time_limit_s),)
    draw = MissionDraw(distance_m=distance_m, tolerance_m=min(50.0, distance_m / 4))
    return SweepPlan(Scenario(), fixed, (), make_settings((), ()), runs, 0, draw)


def measure(workers: int, missions: int, distance_m: float) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as folder:
        warm_dir, out = Path(folder) / "warm", Path(folder) / "out"
        warm_dir.mkdir()
        out.mkdir()
        t0 = time.perf_counter()
        with open_executor(workers) as pool:
            run_sweep(plan(workers, distance_m, 0.5), warm_dir, pool)  # start every worker
            t1 = time.perf_counter()
            done = run_sweep(plan(missions, distance_m), out, pool)
            t2 = time.perf_counter()
    outcomes: dict[str, int] = {}
    for r in done.rows:
        outcomes[r.outcome] = outcomes.get(r.outcome, 0) + 1
    return {
        "workers": workers,
        "missions": done.new_rows,
        "warm_wall_s": t2 - t1,
        "warm_missions_per_min": 60.0 * done.new_rows / (t2 - t1),
        "cold_missions_per_min": 60.0 * done.new_rows / (t2 - t0),
        "startup_s": t1 - t0,
        "mission_wall_s_sum": sum(r.wall_s for r in done.rows),
        "sim_s_sum": sum(r.time_s or 0.0 for r in done.rows),
        "outcomes": outcomes,
        "load_avg_1min_after": os.getloadavg()[0],
    }


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--missions", type=int, default=16)
    p.add_argument("--distance-m", type=float, default=600.0)
    p.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    p.add_argument("--json", type=Path, help="write the figures here")
    args = p.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    results = []
    for w in (int(x) for x in args.workers.split(",")):
        r = measure(w, args.missions, args.distance_m)
        results.append(r)
        print(
            f"{w} worker(s): {r['missions']} missions in {r['warm_wall_s']:.1f} s = "
            f"{r['warm_missions_per_min']:.1f} missions/min warm "
            f"(start-up {r['startup_s']:.1f} s; {r['sim_s_sum']:.0f} s simulated; "
            f"load {r['load_avg_1min_after']:.2f})",
            flush=True,
        )
    base = results[0]["warm_missions_per_min"]
    for r in results[1:]:
        print(
            f"speedup {r['workers']} vs {results[0]['workers']}: "
            f"{r['warm_missions_per_min'] / base:.2f}x"
        )
    if args.json:
        write_text_atomic(args.json, json.dumps(results, indent=2) + "\n")  # whole or not at all
    return 0


if __name__ == "__main__":
    sys.exit(main())
