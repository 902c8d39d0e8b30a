"""Benchmark: instructions per simulated second, counted by callgrind, for A/B runs a shared
host cannot blur.

    python tools/bench_instructions.py [--seconds 32] [--start-s 2] [--record] [--json F]
        [--preset NAME] [--by-function]

CPU time on a shared VM moves by +-20 % between runs minutes apart (docs/benchmarks.md); the
instructions a flight executes do not. Each configuration (headless; with `--record` also
recording an .rrd) flies `sim3d fly`'s default mission twice under `valgrind --tool=callgrind`,
cut at `--start-s` and at `--seconds` simulated seconds, and the difference over the
difference in time is the steady cost of a simulated second: imports, city generation,
model load and spin-up cancel out. Every thread counts (Rerun's writer included), run one at a
time by valgrind, so a change's count is the same on every run of the same code. Instructions
are not time (a cache miss costs more than an add): use it to rank changes, and CPU time on a
quiet machine for the targets. `--preset` flies another controller preset (default: the
default law); SIM3D_NO_KERNELS=1 counts the numpy code in place of the compiled kernels
(sim3d/kernels.py), an A/B of the two in one environment. `--by-function` also splits the
headless count by who executes it: the inclusive instructions of the calls into the two
engines we do not own (Bullet's ray batch and closest points, JSBSim's step) and into the
compiled kernels, and the rest (our Python and numpy, with the interpreter running them), from
`callgrind_annotate`'s inclusive listing of each flight. Needs valgrind (`apt-get install
valgrind`); a 30 s window takes about three minutes per configuration.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from sim3d.atomic import write_text_atomic

_COLLECTED = re.compile(r"Collected\s*:\s*(\d+)")
# --by-function: (label, the symbol callgrind_annotate names, matched at a line's end). Each is
# an entry point whose inclusive count holds all it calls; none calls another of them.
ENTRY_POINTS = (
    ("Bullet: the rangefinders' rays (pybullet.rayTestBatch)", "pybullet.c:pybullet_rayTestBatch"),
    ("Bullet: clearance and contact (pybullet.getClosestPoints)",
     "pybullet.c:pybullet_getClosestPointData"),
    ("JSBSim: the flight model's steps (FGFDMExec::Run)", "JSBSim::FGFDMExec::Run()"),
    *(
        (f"compiled kernels: {name}", f"sim3d/_kernels.c:{name}")
        for name in ("pose_rays", "hits_from_results", "returns", "ray_segments_enu",
                     "interp_poses")
    ),
)  # fmt: skip
_INCLUSIVE_LINE = re.compile(r"^\s*([\d,]+) \(\s*[\d.]+%\)\s+(\S.*?)(?: \[[^\]]*\])?\s*$")


def fly_child(seconds: float, record: bool, preset: str | None = None) -> None:
    """The measured process: the default mission cut at `seconds`, recorded or not."""
    os.environ.setdefault("RERUN_TELEMETRY_ENABLED", "0")
    from sim3d.config.scenario import MissionConfig, Scenario
    from sim3d.loop import build_city, fly

    scenario = Scenario(controller_preset=preset, mission=MissionConfig(time_limit_s=seconds))
    city = build_city(scenario)
    import rerun  # noqa: F401  (imported either way: the import is not what is compared)

    if not record:
        fly(scenario, city=city)
        return
    from sim3d.output.rerun_recorder import RerunRecorder

    with tempfile.TemporaryDirectory() as folder:
        recorder = RerunRecorder(Path(folder) / "bench.rrd")
        try:
            fly(scenario, recorder=recorder, city=city)
        finally:
            recorder.close()


def collected(stderr: str) -> int:
    """The instruction count callgrind prints at exit ("Collected : N")."""
    match = _COLLECTED.search(stderr)
    if match is None:
        raise RuntimeError(f"no instruction count in valgrind's output: {stderr[-300:]!r}")
    return int(match.group(1))


def count(
    seconds: float, record: bool, preset: str | None = None, out_file: str = "/dev/null"
) -> int:
    """Instructions of one child flight, every thread (callgrind's profile to `out_file`)."""
    argv = [
        "valgrind", "--tool=callgrind", f"--callgrind-out-file={out_file}",
        sys.executable, __file__, "--child", str(seconds), *(["--record"] if record else []),
        *(["--preset", preset] if preset else []),
    ]  # fmt: skip
    done = subprocess.run(argv, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"the flight under valgrind failed: {done.stderr[-500:]}")
    return collected(done.stderr)


def per_sim_second(start_s: float, seconds: float, record: bool, preset: str | None) -> float:
    """M instructions per simulated second between `start_s` and `seconds`."""
    counts = count(seconds, record, preset) - count(start_s, record, preset)
    return counts / (seconds - start_s) / 1e6


def inclusive_counts(profile: str) -> dict[str, int]:
    """Per ENTRY_POINTS symbol, its inclusive instructions in a callgrind profile."""
    listing = subprocess.run(
        ["callgrind_annotate", "--inclusive=yes", "--threshold=100", "--auto=no", profile],
        capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    return parse_inclusive(listing)


def parse_inclusive(listing: str) -> dict[str, int]:
    """Per ENTRY_POINTS symbol, its count in callgrind_annotate's inclusive listing (lines
    "  807,026,172 (10.92%)  dir/pybullet.c:pybullet_rayTestBatch [object]"); 0 if absent."""
    found = dict.fromkeys((symbol for _, symbol in ENTRY_POINTS), 0)
    for line in listing.splitlines():
        match = _INCLUSIVE_LINE.match(line)
        if match is None:
            continue
        for symbol in found:
            if match.group(2).endswith(symbol):
                found[symbol] = max(found[symbol], int(match.group(1).replace(",", "")))
    return found


def by_function(start_s: float, seconds: float, preset: str | None) -> dict[str, float]:
    """M instructions per simulated second of each ENTRY_POINTS label, and of the rest."""
    with tempfile.TemporaryDirectory() as folder:
        totals, entries = [], []
        for t in (start_s, seconds):
            profile = str(Path(folder) / f"callgrind_{t:g}.out")
            totals.append(count(t, False, preset, profile))
            entries.append(inclusive_counts(profile))
    window_s = seconds - start_s
    out = {
        label: (entries[1][symbol] - entries[0][symbol]) / window_s / 1e6
        for label, symbol in ENTRY_POINTS
    }
    whole = (totals[1] - totals[0]) / window_s / 1e6
    out["the rest: our Python and numpy, the interpreter, allocation"] = whole - sum(out.values())
    out["total"] = whole
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=32.0, help="the longer flight, sim s")
    p.add_argument("--start-s", type=float, default=2.0, help="the shorter flight, sim s")
    p.add_argument("--record", action="store_true", help="also a flight recording an .rrd")
    p.add_argument("--json", type=Path, help="write the figures here")
    p.add_argument("--preset", help="controller preset to fly (default: the default law)")
    p.add_argument(
        "--by-function", action="store_true", help="split the headless count by who executes it"
    )
    p.add_argument("--child", type=float, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child is not None:
        fly_child(args.child, args.record, args.preset)
        return 0
    if not 0.0 < args.start_s < args.seconds:
        p.error(f"--start-s {args.start_s} and --seconds {args.seconds}: expected 0 < start < end")
    if args.preset is not None:
        from sim3d.config.controller_presets import resolve_controller_preset
        from sim3d.errors import Sim3dError

        try:
            resolve_controller_preset(args.preset)
        except Sim3dError as e:
            p.error(f"--preset {args.preset}: {e}")
    for tool in ("valgrind", *(["callgrind_annotate"] if args.by_function else [])):
        if shutil.which(tool) is None:
            print(f"{tool} not found: install valgrind (apt-get install valgrind)", file=sys.stderr)
            return 69
    out = {"window_s": [args.start_s, args.seconds], "preset": args.preset}
    window = (args.start_s, args.seconds)
    if args.by_function:
        split = by_function(*window, args.preset)
        out["headless_minstr_per_sim_s"] = split.pop("total")
        out["by_function_minstr_per_sim_s"] = split
    else:
        out["headless_minstr_per_sim_s"] = per_sim_second(*window, False, args.preset)
    whole = out["headless_minstr_per_sim_s"]
    print(f"headless: {whole:.1f} M instructions per simulated second")
    for label, value in out.get("by_function_minstr_per_sim_s", {}).items():
        print(f"  {value:7.2f} M  {100 * value / whole:5.1f} %  {label}")
    if args.record:
        out["recorded_minstr_per_sim_s"] = per_sim_second(
            args.start_s, args.seconds, True, args.preset
        )
        out["recording_extra"] = (
            out["recorded_minstr_per_sim_s"] / out["headless_minstr_per_sim_s"] - 1.0
        )
        print(
            f"recorded: {out['recorded_minstr_per_sim_s']:.1f} M "
            f"({100 * out['recording_extra']:+.1f} % instructions)"
        )
    if args.json is not None:
        write_text_atomic(args.json, json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
