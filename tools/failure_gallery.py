"""The failure gallery (issue 10): a sweep setting's failure modes, and one typical case flown.

    python tools/failure_gallery.py sweeps/variants_grid_a_3d controller_preset=robust_3d \\
        --name failure_robust_3d

Failures (every outcome but "reached") are grouped into modes by outcome, what was hit, and
when: early (the first 30 s, before the first intersection is behind) or later. The typical
case of the most common mode is the one whose end time is that mode's median; it is flown
again with `sim3d fly` (the same city, start, goal and keys, so the same flight) to a top-down
plot, docs/figures/NAME.png, and with `--record` a Rerun recording beside it, NAME.rrd
(recordings are not committed: regenerated on demand, bit for bit the same flight). Printed:
the modes as a markdown list, the logic modes engaged before the end, and the command that
flew the case.
"""

from __future__ import annotations

import argparse
import json
import shlex
import statistics
import sys
from collections import Counter
from pathlib import Path

from sim3d.cli import main as sim3d_main
from sim3d.studies.sweep import ABLATIONS, CITY_PREFIX, resolve_param_name
from sim3d.studies.sweep_row import SweepRow
from sim3d.studies.sweep_table import read_results

ROOT = Path(__file__).resolve().parents[1]
EARLY_S = 30.0


def mode_of(row: SweepRow) -> str:
    """A failure's mode: outcome, what it hit (collisions), early or later."""
    when = "early" if row.time_s < EARLY_S else "later"
    if row.outcome == "collision":
        return f"collision with a {row.collided_with}, {when}"
    return f"{row.outcome}, {when}"


def failure_modes(failures: list[SweepRow]) -> list[tuple[str, int, float]]:
    """(mode, count, median end time s) of the failures, the most common first."""
    modes = Counter(mode_of(r) for r in failures)
    return [
        (mode, n, statistics.median(r.time_s for r in failures if mode_of(r) == mode))
        for mode, n in modes.most_common()
    ]


def typical_case(failures: list[SweepRow]) -> SweepRow:
    """The failure of the most common mode whose end time is that mode's median."""
    top = failure_modes(failures)[0][0]
    cases = sorted((r for r in failures if mode_of(r) == top), key=lambda r: r.time_s)
    return cases[(len(cases) - 1) // 2]


def setting_keys(setting: str) -> list[tuple[str, str]]:
    """A setting id's scenario keys, as the sweep set them: --param names through the sweep's
    own aliases, and an ablation through its table (sim3d.studies.sweep)."""
    keys: list[tuple[str, str]] = []
    for part in setting.split(";"):
        name, _, value = part.partition("=")
        if name == "baseline":
            continue
        if name == "ablate":
            keys += [(k, str(v)) for k, v in ABLATIONS[value]]
            continue
        key = resolve_param_name(name)
        if key.startswith(CITY_PREFIX):
            sys.exit(f"{setting}: {key} changes the city spec, which sim3d fly cannot set")
        keys.append((key, value))
    return keys


def fly_command(
    row: SweepRow,
    setting: str,
    fixed: list,
    figure: Path,
    record: Path | None,
    city_mission: bool = False,
) -> list[str]:
    """`sim3d fly` arguments that fly sweep row `row` again (no recording if `record` is None).
    `city_mission`: the sweep flew each city's own mission (`--mission city`), so the row's
    start and goal are not set (the city's mission has all its waypoints, the row one goal)."""
    keys = [(k, v) for k, v in fixed] + setting_keys(setting)
    argv = ["fly", "--city", row.city, "--seed", str(row.seed)]
    for key, value in keys:
        argv += [f"--{key}", _option_value(value)]
    if not city_mission:
        argv += ["--mission.start_north_m", repr(row.start_north_m)]
        argv += ["--mission.start_east_m", repr(row.start_east_m)]
        argv += ["--mission.heading_deg", repr(row.heading_deg)]
        argv += ["--mission.altitude_m", repr(row.altitude_m)]
        argv += ["--mission.waypoints", f"[[{row.goal_north_m!r}, {row.goal_east_m!r}]]"]
    recording = ["--record", str(record)] if record is not None else ["--no-record"]
    return [*argv, "--plot", str(figure), *recording, "--force"]


def _option_value(value: object) -> str:
    """A key's value as `sim3d fly` takes it: a sweep writes booleans as Python does (True),
    the options take TOML's true / false."""
    if isinstance(value, bool) or value in ("True", "False"):
        return str(value).lower()
    return str(value)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("sweep", type=Path, help="a sweep folder (results.csv, sweep.json)")
    p.add_argument("setting", help="the setting, as in results.csv (e.g. controller_preset=paper)")
    p.add_argument("--name", required=True, help="figure name in docs/figures (no suffix)")
    p.add_argument("--figures", type=Path, default=ROOT / "docs" / "figures")
    p.add_argument("--record", action="store_true", help="also write the Rerun recording NAME.rrd")
    args = p.parse_args()
    rows = [r for r in read_results(args.sweep / "results.csv") if r.setting == args.setting]
    if not rows:
        sys.exit(f"{args.setting}: no such setting in {args.sweep / 'results.csv'}")
    failures = [r for r in rows if r.outcome != "reached"]
    print(f"**{args.setting}** ({args.sweep.name}): {len(failures)} failures of {len(rows)}")
    if not failures:
        return 0
    for mode, n, median_s in failure_modes(failures):
        print(f"- {mode}: {n} (median end {median_s:.0f} s)")
    case = typical_case(failures)
    engaged = {k: v for k, v in case.mode_time_s.items() if v > 0}
    print(f"typical case: run {case.run}, {case.outcome} after {case.time_s:.0f} s; "
          f"logic modes (s): {json.dumps(engaged)}")  # fmt: skip
    sweep = json.loads((args.sweep / "sweep.json").read_text())
    fixed, city_mission = sweep["fixed"], sweep.get("draw", {}).get("source") == "city"
    figure = args.figures / f"{args.name}.png"
    record = args.figures / f"{args.name}.rrd" if args.record else None
    argv = fly_command(case, args.setting, fixed, figure, record, city_mission)
    print("```bash\nsim3d " + shlex.join(argv) + "\n```", flush=True)
    code = sim3d_main(argv)
    return 0 if code == {"collision": 2, "ground": 3, "timeout": 4}.get(case.outcome) else 1


if __name__ == "__main__":
    sys.exit(main())
