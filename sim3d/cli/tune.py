"""`sim3d tune`: tune a guidance variant's parameters over training cities (sim3d.studies.tune).

    sim3d tune --city grid_a --controller_preset robust_3d --train-runs 24 --budget 30 \\
        --param controller.avoidance_pid.kp=0.01:0.1 --param controller.rate_horizon_m=10:60 \\
        --out tuned_grid_a.toml

The result is a controller preset file named after it (`sim3d fly --controller_preset
tuned_grid_a.toml`; copied into controllers/presets/ it is the preset `tuned_grid_a`); beside
it, `<name>.log.csv` lists every candidate flown.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sim3d.atomic import check_writable
from sim3d.cli.common import HelpFormatter
from sim3d.config.scenario import DEFAULT_CONTROLLER_PRESET, Scenario, load_scenario, override
from sim3d.errors import ConfigError, OutputError
from sim3d.studies.sweep import MissionDraw


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "tune",
        help="search a controller's parameters over training cities (differential evolution)",
        description="Score each candidate by the success rate over the same training "
        "missions (cities from a training seed that evaluation sweeps never use), search with "
        "scipy's differential evolution, and write the best as a named controller preset file.",
        formatter_class=HelpFormatter,
    )
    p.add_argument("--city", default="grid_a", help="training city family (preset or spec)")
    p.add_argument("--scenario", type=Path, help="base scenario file (.toml)")
    p.add_argument(
        "--controller_preset",
        default=DEFAULT_CONTROLLER_PRESET,
        help="the variant to tune (a built-in preset)",
    )
    p.add_argument(
        "--param",
        action="append",
        required=True,
        metavar="KEY=LOW:HIGH[:int]",
        help="a controller.* key to tune and its bounds (repeatable)",
    )
    p.add_argument("--train-runs", type=int, default=24, help="training missions per candidate")
    p.add_argument("--budget", type=int, default=30, help="about this many candidates")
    p.add_argument("--workers", type=int, help="local worker processes (default: every core)")
    p.add_argument("--seed", type=int, default=0, help="the optimiser's seed")
    p.add_argument(
        "--distance-m", type=float, default=MissionDraw().distance_m, help="start to goal"
    )
    p.add_argument(
        "--out", type=Path, required=True, metavar="FILE.toml", help="the preset file written"
    )
    p.add_argument("--name", help="the preset's name (default: the file name without .toml)")
    p.add_argument("--force", action="store_true", help="overwrite --out")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from sim3d.controllers.laws import PRESETS
    from sim3d.errors import UnknownNameError
    from sim3d.studies.sweep_exec import open_executor
    from sim3d.studies.tune import Tuner, parse_tuned_param, write_log, write_result

    if args.controller_preset not in PRESETS:
        raise UnknownNameError(
            f"--controller_preset {args.controller_preset!r}: tune starts from a built-in "
            "preset; expected one of " + ", ".join(sorted(PRESETS))
        )
    if args.out.suffix != ".toml":
        raise ConfigError(f"--out {args.out}: expected a .toml file name")
    name = args.name or args.out.stem
    if not name.isidentifier() or name in PRESETS:
        raise ConfigError(
            f"--name {name!r}: expected a new preset name of letters, digits and _ "
            "(not a built-in one)"
        )
    check_writable(args.out, args.force, "--out")
    log_path = args.out.with_suffix(".log.csv")
    check_writable(log_path, args.force, "tuning log")
    base = load_scenario(args.scenario) if args.scenario else Scenario()
    base = override(base, "city", args.city, "--city")
    base = override(base, "controller_preset", args.controller_preset, "--controller_preset")
    params = [parse_tuned_param(t) for t in args.param]
    draw = MissionDraw(distance_m=args.distance_m, tolerance_m=min(50.0, args.distance_m / 4))

    def report(ev) -> None:
        values = ", ".join(f"{k.split('.')[-1]}={v:g}" for k, v in ev.values.items())
        print(
            f"  {ev.reached:3d}/{ev.missions} reached, median clearance "
            f"{ev.median_clearance_m:5.1f} m   {values}",
            file=sys.stderr,
            flush=True,
        )

    with open_executor(args.workers) as executor:
        tuner = Tuner(base, params, args.train_runs, executor, draw, on_evaluation=report)
        try:
            best = tuner.search(args.budget, seed=args.seed)
        except KeyboardInterrupt:
            if not tuner.evaluations:
                raise
            best = max(tuner.evaluations, key=lambda e: e.score)
            print("sim3d tune: interrupted; writing the best so far", file=sys.stderr)
    note = (
        f"{args.controller_preset} on {args.city}, {len(tuner.evaluations)} candidates x "
        f"{args.train_runs} training missions"
    )
    command = "sim3d tune " + " ".join(sys.argv[2:]) if sys.argv[1:2] == ["tune"] else "sim3d tune"
    best_line = f"best: {best.reached}/{best.missions} training missions reached with " + (
        ", ".join(f"{k}={v:g}" for k, v in best.values.items())
    )
    try:
        write_result(args.out, name, args.controller_preset, best, command, note)
        write_log(log_path, tuner.evaluations)
    except OutputError:
        print(best_line)  # the search's result, kept on stdout when its file cannot be written
        raise
    print(
        best_line + f"\nwrote preset {name}: {args.out} (fly it: sim3d fly --controller_preset "
        f"{args.out}) and {log_path}"
    )
    return 0
