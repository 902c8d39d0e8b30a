"""`sim3d sweep`: many missions over unseen cities, a parameter grid and ablations.

    sim3d sweep --city grid_a --runs 200 --out runs/law --ablate no_filter
    sim3d sweep --runs 50 --out runs/alpha --param alpha_deg=20,30,40,50 --workers 2
    sim3d sweep --runs 1000 --out runs/big --dask tcp://scheduler:8786

Writes DIR/results.csv (a row per mission, as it finishes), DIR/results.parquet (the finished
table, typed; with pyarrow), DIR/summary.json, DIR/sweep.json
(what a --resume must match) and DIR/success_vs_<param>.png. See docs/sweeps.md.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sim3d.atomic import check_writable, write_text_atomic
from sim3d.cli.common import HelpFormatter, ProgressLine, add_scenario_keys, scenario_keys
from sim3d.config.scenario import Scenario, load_scenario, override
from sim3d.errors import ConfigError, MissionError, OutputError, SoftwareError
from sim3d.studies.sweep import (
    ABLATIONS,
    ALIASES,
    MissionDraw,
    SweepPlan,
    check_ablation,
    make_settings,
    parse_param,
)

EXIT_INTERRUPTED = 130


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "sweep",
        help="fly many missions: unseen cities x parameter grid x ablations",
        description="Monte Carlo over seeds of a city family, with random free start/goal "
        "pairs, across a grid of parameters and ablations; locally on a process pool or on a "
        "Dask cluster. Rows are saved as each mission ends; --resume continues a sweep. "
        "Exit code: 0 done, 130 interrupted, 64 and up for bad input.",
        formatter_class=HelpFormatter,
    )
    p.add_argument("--city", default="grid_a", help="city family: preset name or spec (.toml)")
    p.add_argument("--runs", type=int, default=20, help="missions per setting (run indices)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=V1,V2",
        help="swept parameter (repeatable; settings are the product): a scenario key or "
        f"one of {', '.join(ALIASES)}",
    )
    p.add_argument(
        "--ablate",
        action="append",
        default=[],
        metavar="NAME",
        help=f"add an ablation beside the baseline (repeatable): {', '.join(ABLATIONS)}",
    )
    p.add_argument("--seed", type=int, default=0, help="root seed; run i's seed derives from it")
    p.add_argument("--workers", type=int, help="local worker processes (default: every core)")
    p.add_argument("--dask", metavar="ADDRESS", help="a Dask scheduler, e.g. tcp://host:8786")
    d = MissionDraw()
    p.add_argument(
        "--mission",
        choices=("drawn", "city"),
        default=d.source,
        help="drawn: a random free start and goal per run (the options below); city: every "
        "run flies its city's own default mission (sim3d fly's), in the city of its seed",
    )
    # The draw's options default to None, so that one given with --mission city is refused.
    p.add_argument("--distance-m", type=float, help=f"start to goal (default: {d.distance_m:g})")
    p.add_argument("--tolerance-m", type=float, help=f"+- on distance (default: {d.tolerance_m:g})")
    p.add_argument(
        "--min-clearance-m",
        type=float,
        help=f"of start and goal (default: {d.min_clearance_m:g})",
    )
    p.add_argument(
        "--runway-m",
        type=float,
        help=f"free straight run ahead of the start (default: {d.runway_m:g}, clearance "
        f"{d.runway_clearance_m:g} m)",
    )
    p.add_argument(
        "--keep-unreachable",
        action="store_const",
        const=True,
        help="keep start/goal pairs no law can fly (a dead end too narrow to turn in, a closed "
        "courtyard; docs/sweeps.md), as sweeps drew them before the rule",
    )
    p.add_argument(
        "--nose-at-goal",
        action="store_const",
        const=True,
        help="in wind, start with the nose at the goal rather than crabbed along the course "
        "to it (docs/sweeps.md), as sweeps drew them before the rule",
    )
    p.add_argument("--scenario", type=Path, help="base scenario file (.toml)")
    p.add_argument("--resume", action="store_true", help="continue the sweep in DIR")
    p.add_argument("--force", action="store_true", help="start again over an existing DIR")
    p.add_argument("--quiet", action="store_true", help="no progress line and no table")
    add_scenario_keys(
        p,
        "scenario keys",
        "fixed for every setting, e.g. --controller.logic_policy nearest",
        show_defaults=False,
    )
    p.set_defaults(func=run)


def plan_from_args(args: argparse.Namespace) -> SweepPlan:
    """Validate everything before any mission flies (one-line errors)."""
    base = load_scenario(args.scenario) if args.scenario else Scenario()
    base = override(base, "city", args.city, "--city")
    fixed = scenario_keys(args)
    params = tuple(parse_param(text) for text in args.param)
    ablations = tuple(check_ablation(a) for a in args.ablate)
    given = {name: getattr(args, name) for name in _DRAW_OPTIONS}
    draw = MissionDraw(
        args.mission,
        **{name: v for name, v in given.items() if v is not None and name not in _DRAW_SWITCHES},
        refuse_unreachable=not args.keep_unreachable,
        start_on_course=not args.nose_at_goal,
    )
    plan = SweepPlan(
        base, tuple(fixed), params, make_settings(params, ablations), args.runs, args.seed, draw
    )
    for s in plan.settings:
        plan.setting_inputs(s)  # every setting's keys and values checked now
    return plan


_DRAW_SWITCHES = ("keep_unreachable", "nose_at_goal")
_DRAW_OPTIONS = ("distance_m", "tolerance_m", "min_clearance_m", "runway_m", *_DRAW_SWITCHES)


def _refuse_conflicts(args: argparse.Namespace) -> None:
    """Options that contradict each other: one line, before anything is done."""
    given = [name for name in _DRAW_OPTIONS if getattr(args, name) is not None]
    if args.mission == "city" and given:
        option = "--" + given[0].replace("_", "-")
        raise ConfigError(
            f"--mission city and {option}: the city's own mission has its own start and goal; "
            "give one of them"
        )
    if args.resume and args.force:
        raise ConfigError(
            "--resume and --force: continue the sweep in --out, or start it again over it; "
            "give one of them"
        )
    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers {args.workers}: expected an integer >= 1")
    if args.dask is not None and args.workers is not None:
        raise ConfigError(
            f"--dask {args.dask} and --workers {args.workers}: the Dask cluster's workers fly "
            "the missions, not local ones; give one of them"
        )


def run(args: argparse.Namespace) -> int:
    from sim3d.studies.sweep_exec import open_executor, run_sweep

    _refuse_conflicts(args)
    plan = plan_from_args(args)
    plan.check_first_draw()
    if args.out.exists() and not args.out.is_dir():
        raise OutputError(f"--out {args.out}: exists and is not a folder")
    total = len(plan.settings) * plan.runs
    bar = _Progress() if not args.quiet and sys.stderr.isatty() else None
    try:
        with open_executor(args.workers, args.dask) as executor:
            # The folder only once the workers are there (an unreachable scheduler leaves none).
            _make_out_dir(args.out)
            if not args.quiet:
                where = (
                    f"Dask {args.dask}" if args.dask else f"{args.workers or 'all'} local workers"
                )
                print(
                    f"sweep: {len(plan.settings)} settings x {plan.runs} runs = {total} missions "
                    f"of {args.city} on {where} -> {args.out}",
                    file=sys.stderr,
                )
            done = run_sweep(plan, args.out, executor, args.resume, args.force, bar)
    except KeyboardInterrupt:
        if bar is not None:
            bar.finish()
        print(
            f"sim3d: interrupted: finished missions are saved in {args.out}/results.csv; "
            "run the same command with --resume to continue",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    if bar is not None:
        bar.finish()
    summary = write_outputs(plan, args.out, done.rows, done.missions_per_minute)
    if not args.quiet:
        from sim3d.studies.sweep_stats import summary_table

        print(summary_table(summary))
        from sim3d.studies.sweep_parquet import parquet_available

        table = f"{args.out}/results.csv"
        if parquet_available():
            table += f" and {args.out}/results.parquet"
        else:
            table += " (results.parquet too with pip install 'sim3d[parquet]')"
        print(f"results: {table}   summary: {args.out}/summary.json")
    _refuse_unflown(done.rows, args.out)
    return 0


def _make_out_dir(out: Path) -> None:
    try:
        out.mkdir(parents=True, exist_ok=True)
        check_writable(out / "results.csv", force=True, what="--out")
    except OSError as e:
        raise OutputError(f"--out {out}: cannot create it ({e.strerror})") from None


def _refuse_unflown(rows, out: Path) -> None:
    """A sweep some of whose missions could not be flown did not measure what it says: after
    its rows and summary are saved, that is an error (exit 67 if no start and goal could be
    drawn, as for a mission; 1 otherwise), naming how many and the first reason."""
    from sim3d.studies.sweep_row import ERROR

    failed = [r for r in rows if r.outcome == ERROR]
    if not failed:
        return
    text = (
        f"{len(failed)} of {len(rows)} missions could not be flown (run {failed[0].run}: "
        f"{failed[0].error}); their rows in {out}/results.csv say why"
    )
    if all(r.error.startswith("MissionError") for r in failed):
        raise MissionError(text)
    raise SoftwareError(text)


def write_outputs(plan: SweepPlan, out: Path, rows, missions_per_minute) -> dict:
    """summary.json and the success_vs_*.png plots of a finished table."""
    from sim3d.studies.sweep_stats import plot_success_vs, summarise

    summary = summarise(rows, [s.id for s in plan.settings], missions_per_minute)
    summary["city"] = plan.base.city
    summary["root_seed"] = plan.root_seed
    summary["params"] = {p.name: list(p.values) for p in plan.params}
    summary["ablations"] = sorted({s.ablation for s in plan.settings})
    write_text_atomic(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    from sim3d.studies.sweep_parquet import parquet_available, write_parquet

    if parquet_available():
        write_parquet(rows, out / "results.parquet")
    param_cols = [f"p.{p.name}" for p in plan.params]
    ablations = list(dict.fromkeys(s.ablation for s in plan.settings))
    for p in plan.params:
        col = f"p.{p.name}"
        others = [c for c in param_cols if c != col] + (["ablation"] if len(ablations) > 1 else [])
        plot_success_vs(rows, col, list(p.values), others, out / f"success_vs_{p.name}.png")
    if len(ablations) > 1:
        plot_success_vs(rows, "ablation", ablations, param_cols, out / "success_vs_ablation.png")
    return summary


class _Progress(ProgressLine):
    """The sweep's progress: missions done of total, rate, time left."""

    def __init__(self) -> None:
        super().__init__(width=24, min_interval_s=0.2)

    def __call__(self, done: int, total: int, elapsed_s: float) -> None:
        rate = done / elapsed_s * 60.0 if elapsed_s > 0 else 0.0
        eta_s = (total - done) / (done / elapsed_s) if done and elapsed_s > 0 else float("nan")
        eta = f"{int(eta_s // 60)}m{int(eta_s % 60):02d}s" if eta_s == eta_s else "?"
        text = f"{done}/{total} missions  {rate:.1f}/min  ETA {eta}"
        self.show(done / total if total else 1.0, text, force=done >= total)
