"""`sim3d fly`: fly one mission, tell the user what happened, leave a recording.

Every scenario key is an option (``--sensor.alpha_deg 30``), generated from the scenario's
dataclasses, so `--help` shows every default and cannot drift from the code.
"""

from __future__ import annotations

import argparse
import sys
import time
from datetime import datetime
from pathlib import Path

from sim3d.atomic import check_writable, write_text_atomic
from sim3d.cli.common import (
    HelpFormatter,
    ProgressLine,
    add_scenario_keys,
    note_large_city,
    scenario_keys,
)
from sim3d.config.scenario import Scenario, load_scenario, override
from sim3d.errors import ConfigError, OutputError

DEFAULT_RUNS_DIR = Path("sim3d-runs")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "fly",
        help="fly one mission through a city",
        description="Fly one mission through the closed loop (JSBSim, rangefinders, guidance "
        "law) and save a Rerun recording. Exit code: 0 reached, 2 collision, 3 ground, "
        "4 timeout, 5 diverged, 130 interrupted; 64 and up for bad input.",
        formatter_class=HelpFormatter,
    )
    p.add_argument(
        "--city",
        help="city preset name or path to a city spec (.toml); default: the scenario's, grid_a",
    )
    p.add_argument(
        "--seed",
        type=int,
        help="root seed: the city's and every random stream's; default: the city's own seed",
    )
    p.add_argument(
        "--fdm",
        choices=("jsbsim", "kinematic"),
        help="flight model: JSBSim, or the paper's kinematic eq. 7 (alias of --aircraft.fdm)",
    )
    p.add_argument(
        "--scenario",
        type=Path,
        help="scenario file (.toml); keys given as options below override it",
    )
    out = p.add_argument_group("outputs")
    out.add_argument(
        "--record",
        type=Path,
        metavar="FILE.rrd",
        help=f"save the Rerun recording here (default: a new file in {DEFAULT_RUNS_DIR}/)",
    )
    out.add_argument("--no-record", action="store_true", help="save no recording")
    out.add_argument("--spawn", action="store_true", help="stream live to a Rerun viewer it starts")
    out.add_argument(
        "--serve", action="store_true", help="serve the Rerun web viewer on 127.0.0.1 while flying"
    )
    out.add_argument(
        "--plot",
        type=Path,
        metavar="FILE.png",
        help="write a top-down plot of the flight (like the paper's Figs. 7-10)",
    )
    out.add_argument(
        "--summary", type=Path, metavar="FILE.json", help="write the outcome and metrics as JSON"
    )
    out.add_argument("--force", action="store_true", help="overwrite existing output files")
    out.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    add_scenario_keys(
        p,
        "scenario keys",
        "any key of a scenario file, e.g. --controller.d_safe_m 40; values are TOML "
        "(--mission.waypoints '[[100, 200]]'); 'None' means taken from the city",
    )
    p.set_defaults(func=run)


def scenario_from_args(args: argparse.Namespace) -> Scenario:
    scenario = load_scenario(args.scenario) if args.scenario else Scenario()
    if args.city is not None:
        scenario = override(scenario, "city", args.city, "--city")
    if args.seed is not None:
        scenario = override(scenario, "seed", args.seed, "--seed")
    keys = scenario_keys(args)
    if args.fdm is not None:
        # --fdm is an alias of --aircraft.fdm: both, saying different things, is a mistake.
        for key, value in keys:
            if key == "aircraft.fdm" and value != args.fdm:
                raise ConfigError(
                    f"--fdm {args.fdm} and --aircraft.fdm {value}: two flight models asked "
                    "for; give one of them"
                )
        scenario = override(scenario, "aircraft.fdm", args.fdm, "--fdm")
    for key, value in keys:
        scenario = override(scenario, key, value, f"--{key}")
    return scenario


def run(args: argparse.Namespace) -> int:
    # heavy imports only once the arguments are good
    from sim3d.cities.registry import resolve_city_spec
    from sim3d.loop import build_city, check_flyable, fly

    if args.record is not None and args.no_record:
        raise ConfigError(
            f"--record {args.record} and --no-record: a recording asked for and refused; "
            "give one of them"
        )
    scenario = scenario_from_args(args)
    if not args.quiet:
        note_large_city(resolve_city_spec(scenario.city)[0])
    city = build_city(scenario)
    check_flyable(scenario, city)  # every input error before any output is created
    for path, what, suffix in ((args.plot, "plot", ".png"), (args.summary, "summary", ".json")):
        if path is not None:
            check_writable(path, args.force, what, suffix)
    record_path = _record_path(args, city)

    recorder = None
    if record_path is not None or args.spawn or args.serve:
        from sim3d.output.rerun_recorder import RerunRecorder

        recorder = RerunRecorder(path=record_path, spawn=args.spawn, serve=args.serve)
    show_progress = not args.quiet and sys.stderr.isatty()
    bar = _ProgressBar() if show_progress else None
    try:
        if recorder is not None and recorder.web_url and not args.quiet:
            print(f"serving the Rerun web viewer: {recorder.web_url}", file=sys.stderr)
        flight = fly(scenario, recorder=recorder, progress=bar, city=city)
        if bar is not None:
            bar.finish()
            bar = None
        if recorder is not None and recorder.live_error and not args.quiet:
            print(f"sim3d: live viewer unavailable ({recorder.live_error})", file=sys.stderr)
        recording_failed = recorder.file_error if recorder is not None else None
        if recording_failed is not None:
            record_path = None  # the summary must not advertise a file that is not there
        _write_outputs(flight, args, record_path, recording_failed)
        if args.serve and recorder is not None and recorder.web_url:
            _serve_until_interrupted(recorder.web_url)
    finally:
        if bar is not None:
            bar.finish()
        if recorder is not None:
            recorder.close()
    return flight.result.outcome.exit_code


def _write_outputs(
    flight, args: argparse.Namespace, record_path: Path | None, failed: OutputError | None
) -> None:
    """The summary file and the plot; the flight's summary is printed whatever happens to
    them (a write that fails after the up-front checks loses no result: it is on stdout, and
    the error says which file), then the first failure (`failed`: the recording's) is raised."""
    if args.summary is not None:
        try:
            write_text_atomic(args.summary, flight.result.to_json())
        except OutputError as e:
            failed = failed or e
            print(flight.result.to_json(), end="")
    if args.plot is not None:
        from sim3d.output.plot import plot_flight

        try:
            plot_flight(flight, args.plot)
        except OutputError as e:
            failed = failed or e
    if not args.quiet or failed is not None:
        print(_summary_text(flight, record_path, args))
    if failed is not None:
        raise failed


def _serve_until_interrupted(web_url: str) -> None:
    """Keep the web viewer up after the flight, until the user presses Ctrl-C."""
    print(f"flight done; the web viewer stays up at {web_url}  (Ctrl-C to stop)", file=sys.stderr)
    try:
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        pass


def _record_path(args: argparse.Namespace, city) -> Path | None:
    if args.no_record:
        return None
    if args.record is not None:
        return check_writable(args.record, args.force, "recording", ".rrd")
    # The default: a new file each run, so a newcomer never meets "already exists".
    try:
        DEFAULT_RUNS_DIR.mkdir(exist_ok=True)
    except OSError as e:
        msg = f"cannot create {DEFAULT_RUNS_DIR}/ for the recording: {e.strerror}"
        raise OutputError(msg) from None
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    path = DEFAULT_RUNS_DIR / f"{city.name}-seed{city.seed}-{stamp}.rrd"
    n = 1
    while path.exists():
        path = DEFAULT_RUNS_DIR / f"{city.name}-seed{city.seed}-{stamp}-{n}.rrd"
        n += 1
    return check_writable(path, False, "recording")


def _summary_text(flight, record_path: Path | None, args) -> str:
    r, m = flight.result, flight.result.metrics
    verdict = {
        "reached": "REACHED the goal",
        "collision": f"COLLIDED with {m.collided_with}",
        "ground": "hit the GROUND",
        "timeout": "TIMED OUT",
        "diverged": "DIVERGED (flight model state absurd)",
        "interrupted": "INTERRUPTED",
    }[r.outcome.value]
    active = sorted(((t, k) for k, t in m.mode_time_s.items() if t > 0), reverse=True)
    lines = [
        f"{r.city} (seed {r.seed}): {verdict} after {m.time_s:.1f} s",
        f"  path {m.path_length_m:.0f} m (straight line {m.straight_line_m:.0f} m), "
        f"min clearance {m.min_clearance_m:.1f} m, goal distance {m.goal_distance_m:.0f} m, "
        f"waypoints {m.waypoints_reached}/{len(flight.mission.waypoints_ne_m)}",
        "  modes: "
        + ", ".join(f"{k} {t:.0f} s" if t >= 1 else f"{k} {t:.1f} s" for t, k in active),
    ]
    if record_path is not None:
        lines.append(f"  recording: {record_path}   open it with:  rerun {record_path}")
    if args.plot is not None:
        lines.append(f"  plot: {args.plot}")
    if args.summary is not None:
        lines.append(f"  summary: {args.summary}")
    return "\n".join(lines)


class _ProgressBar(ProgressLine):
    """The flight's progress: the bar is the way to the goal covered (as the crow flies from
    where the flight began; against the time limit a good flight ended at ~40 %), the text the
    simulated time against the limit and the distance left."""

    def __init__(self) -> None:
        super().__init__()
        self._start_distance_m: float | None = None

    def __call__(self, time_s: float, goal_distance_m: float, limit_s: float) -> None:
        if self._start_distance_m is None:
            self._start_distance_m = max(goal_distance_m, 1.0)
        fraction = 1.0 - goal_distance_m / self._start_distance_m
        self.show(fraction, f"t {time_s:6.1f}/{limit_s:.0f} s   goal {goal_distance_m:6.0f} m")
