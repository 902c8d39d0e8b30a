"""Soak test: one long patrol flight, watched for leaks, clock drift and NaN.

    python tools/soak.py                   # one simulated hour over grid_a (a few minutes)
    python tools/soak.py --minutes 5 --json soak.json

The MAV flies laps of grid_a's perimeter streets (a waypoint circuit, JSBSim, the default
controller and sensor) for `--minutes` of simulated time in one `fly` call: one World, one
JSBSim instance, one guidance law. A recorder that only watches samples, every
`--sample-s` simulated seconds, the process's resident memory (RSS) and checks

* **memory**: the RSS growth after `--warmup-min` minutes, less what the loop keeps by design
  (the trajectory `fly` returns: a few numbers per control tick, counted here exactly as the
  loop appends them), per simulated hour: flat means no leak;
* **clock**: the simulated time equals ticks x tick length (no drift of the flight model's
  clock against the loop's), and the pulses tile the 500 Hz grid (exactly rate x time, none
  lost or repeated);
* **NaN**: every state is finite, every scan's time stamps too.

Prints a report (and writes it as JSON with `--json`); the exit code is 0 when every check
passes. tests/test_soak.py runs a shortened soak. docs/robustness.md gives a reference run.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import asdict, dataclass

import numpy as np

from sim3d.config.scenario import Scenario, override
from sim3d.loop import fly

# grid_a's perimeter streets (centre lines 40 m and 760 m, north and east): 2,880 m a lap.
_CORNERS_NE_M = ((40.0, 40.0), (760.0, 40.0), (760.0, 760.0), (40.0, 760.0))
_PAGE_B = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096


def rss_bytes() -> int:
    """Resident memory of this process (Linux /proc; 0 where unavailable)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * _PAGE_B
    except OSError:
        return 0


def patrol_scenario(minutes: float, airspeed_mps: float = 10.0) -> Scenario:
    """Laps of the perimeter from its south-west corner, enough for `minutes` of flight."""
    ring = _CORNERS_NE_M[1:] + _CORNERS_NE_M[:1]
    lap_m = sum(math.dist(a, b) for a, b in zip(_CORNERS_NE_M, ring, strict=True))
    laps = math.ceil(minutes * 60.0 * airspeed_mps / lap_m) + 1
    waypoints = [list(c) for c in ring * laps]
    s = Scenario()
    for key, value in (
        ("city", "grid_a"),
        ("mission.start_north_m", 100.0),  # on the west perimeter street, heading north
        ("mission.start_east_m", 40.0),
        ("mission.heading_deg", 0.0),
        ("mission.waypoints", waypoints),
        ("mission.airspeed_mps", airspeed_mps),
        ("mission.time_limit_s", minutes * 60.0),
    ):
        s = override(s, key, value, "soak")
    return s


class SoakWatcher:
    """A recorder that keeps nothing but counts: memory samples, ticks, pulses, NaN."""

    clearance_range_m = 0.0
    clearance_every_ticks = 1

    def __init__(self, sample_s: float) -> None:
        self.sample_s = sample_s
        self.ticks = 0
        self.pulses = 0
        self.non_finite_ticks = 0
        self.samples: list[tuple[float, int, int]] = []  # (sim time s, RSS bytes, ticks)
        self.tick_s = math.nan
        self.pulse_rate_hz = math.nan
        self._next_sample_s = 0.0
        self.wall_start_s = time.perf_counter()
        self.last_time_s = 0.0
        self.max_clock_error_s = 0.0

    def begin(self, config, sensor) -> None:
        self.tick_s = 1.0 / config.rates.control_hz
        self.pulse_rate_hz = sensor.config.pulse_rate_hz
        self.samples.append((0.0, rss_bytes(), 0))
        self._next_sample_s = self.sample_s

    def tick(self, state, scan, guidance, clearance_m) -> None:
        self.ticks += 1
        self.pulses += scan.n_pulses
        self.last_time_s = state.time_s
        self.max_clock_error_s = max(
            self.max_clock_error_s, abs(state.time_s - self.ticks * self.tick_s)
        )
        if not (state.is_finite() and np.isfinite(scan.time_s).all()):
            self.non_finite_ticks += 1
        if state.time_s >= self._next_sample_s:
            self.samples.append((state.time_s, rss_bytes(), self.ticks))
            self._next_sample_s += self.sample_s

    def end(self, result) -> None:
        self.result = result

    def close(self) -> None:
        pass


def retained_bytes_per_tick() -> float:
    """What `fly` keeps per control tick for the trajectory it returns: one row of its
    float64 block (sim3d.loop._TrajectoryLog). The block's capacity doubles as it fills, but
    pages of an `np.empty` block become resident only when written, so the resident cost is
    the rows written."""
    from sim3d.loop import _TrajectoryLog

    return 8.0 * _TrajectoryLog._COLUMNS


@dataclass(frozen=True)
class SoakReport:
    minutes: float
    outcome: str
    waypoints_reached: int
    wall_s: float
    rtf: float
    ticks: int
    pulses: int
    expected_pulses: int
    max_clock_error_s: float
    non_finite_ticks: int
    rss_start_mb: float
    rss_after_warmup_mb: float
    rss_end_mb: float
    growth_after_warmup_mb_per_h: float  # fitted slope of RSS after the warm-up
    retained_by_design_mb_per_h: float  # the trajectory the loop keeps (fly returns it)
    leak_mb_per_h: float  # growth less the trajectory
    samples: list[tuple[float, float]]  # (sim time s, RSS MB)

    def passed(self, max_leak_mb_per_h: float) -> dict[str, bool]:
        return {
            "no NaN": self.non_finite_ticks == 0,
            "no clock drift": self.max_clock_error_s < 1e-6 and self.pulses == self.expected_pulses,
            "memory flat": self.leak_mb_per_h < max_leak_mb_per_h,
            "flew the whole time": self.outcome == "timeout",
        }


def soak(minutes: float, sample_s: float = 10.0, warmup_min: float = 2.0) -> SoakReport:
    """Fly the patrol for `minutes` simulated minutes and measure it (see the module doc)."""
    watcher = SoakWatcher(sample_s)
    flight = fly(patrol_scenario(minutes), recorder=watcher)
    wall_s = time.perf_counter() - watcher.wall_start_s
    t = np.array([s[0] for s in watcher.samples])
    rss = np.array([s[1] for s in watcher.samples], dtype=float) / 1e6
    late = t >= warmup_min * 60.0
    enough = late.sum() >= 3
    slope_mb_per_s = float(np.polyfit(t[late], rss[late], 1)[0]) if enough else math.nan
    tick_rate_hz = 1.0 / watcher.tick_s
    retained_mb_per_h = retained_bytes_per_tick() * tick_rate_hz * 3600.0 / 1e6
    growth_mb_per_h = slope_mb_per_s * 3600.0
    m = flight.result.metrics
    return SoakReport(
        minutes=minutes,
        outcome=flight.result.outcome.value,
        waypoints_reached=m.waypoints_reached,
        wall_s=wall_s,
        rtf=m.time_s / wall_s,
        ticks=watcher.ticks,
        pulses=watcher.pulses,
        expected_pulses=round(watcher.last_time_s * watcher.pulse_rate_hz),
        max_clock_error_s=watcher.max_clock_error_s,
        non_finite_ticks=watcher.non_finite_ticks,
        rss_start_mb=float(rss[0]),
        rss_after_warmup_mb=float(rss[late][0]) if late.any() else math.nan,
        rss_end_mb=float(rss[-1]),
        growth_after_warmup_mb_per_h=growth_mb_per_h,
        retained_by_design_mb_per_h=retained_mb_per_h,
        leak_mb_per_h=growth_mb_per_h - retained_mb_per_h,
        samples=[(float(a), float(b)) for a, b in zip(t, rss, strict=True)],
    )


def format_report(r: SoakReport, checks: dict[str, bool]) -> str:
    lines = [
        f"soak: {r.minutes:g} simulated min over grid_a's perimeter, outcome {r.outcome}, "
        f"{r.waypoints_reached} waypoints, {r.wall_s:.0f} s wall (RTF {r.rtf:.1f})",
        f"  clock: {r.ticks} ticks, max |sim time - ticks x tick| = {r.max_clock_error_s:.2e} s; "
        f"pulses {r.pulses} of {r.expected_pulses} expected",
        f"  NaN: {r.non_finite_ticks} ticks with a non-finite state or pulse time",
        f"  memory: RSS {r.rss_start_mb:.0f} MB at start, {r.rss_after_warmup_mb:.0f} MB after "
        f"warm-up, {r.rss_end_mb:.0f} MB at the end; growth after warm-up "
        f"{r.growth_after_warmup_mb_per_h:+.1f} MB/h, of which the returned trajectory "
        f"{r.retained_by_design_mb_per_h:.1f} MB/h: leak {r.leak_mb_per_h:+.1f} MB/h",
    ]
    lines += [f"  {'PASS' if ok else 'FAIL'}  {name}" for name, ok in checks.items()]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--minutes", type=float, default=60.0, help="simulated minutes of patrol")
    p.add_argument("--sample-s", type=float, default=10.0, help="simulated s between samples")
    p.add_argument("--warmup-min", type=float, default=2.0, help="minutes before the slope")
    p.add_argument("--max-leak-mb-per-h", type=float, default=10.0, help="pass threshold")
    p.add_argument("--json", help="also write the report here")
    args = p.parse_args(argv)
    report = soak(args.minutes, args.sample_s, args.warmup_min)
    checks = report.passed(args.max_leak_mb_per_h)
    print(format_report(report, checks))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({**asdict(report), "checks": checks}, f, indent=1)
    return 0 if all(checks.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
