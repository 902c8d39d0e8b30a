"""Every results table in the docs, generated from the sweep rows committed under docs/data/.

    python tools/docs_tables.py            # rewrite every generated block in the docs
    python tools/docs_tables.py --check    # exit 1, naming each block that differs

A generated block stands between `<!-- NAME:begin -->` and `<!-- NAME:end -->` in its page;
BLOCKS below says which function writes it from which committed sweeps. Nothing between the
markers is edited by hand: tests/test_docs.py runs `--check`, so a table cannot drift from the
rows behind it (or be copied into a page with no rows behind it).

The rows themselves come from `sim3d sweep` (each folder's sweep.json names the code that flew
them; the page beside each table gives the command). Figures are drawn by the study scripts and
tools/robustness_report.py, not here.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from collections import Counter
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import failure_gallery
import robustness_report
import study_report

from sim3d.studies.sweep_stats import wilson_interval
from sim3d.studies.sweep_table import read_results

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "docs" / "data"


# --- shared pieces ---------------------------------------------------------------------------


def _rows_by_setting(folder: Path) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = {}
    for row in read_results(folder / "results.csv"):
        out.setdefault(row.setting, []).append(row)
    return out


# Sweeps still as flown before issue 15's fixes (the start in the moving air mass, the stall
# protections and coordinated turn, swept collisions), named as such under their tables until
# re-measured rows replace them (tests/test_docs.py holds every other sweep to its code). None
# is left: every sweep the docs cite was re-measured in December 2026.
NOT_REMEASURED: frozenset[str] = frozenset()


OLD_TIME = "the code of its time (before sweeps recorded their code)"


def _code_line(*folders: Path) -> str:
    """Which code flew these rows (their sweep.json), as one line under a table."""
    seen, older = [], []
    for folder in folders:
        code = json.loads((folder / "sweep.json").read_text()).get("code") or {}
        commit = code.get("commit")
        if not commit:
            if _rel(folder).removeprefix("docs/data/") in NOT_REMEASURED:
                older.append(folder)
            elif OLD_TIME not in seen:
                seen.append(OLD_TIME)
            continue
        text = f"commit `{commit[:7]}`"
        if code.get("dirty"):
            text += " (with uncommitted changes)"
        if text not in seen:
            seen.append(text)
    line = f"Rows: `{'`, `'.join(_rel(f) for f in folders)}`"
    if seen:
        line += f"; flown by {', '.join(seen)}"
    if older:
        names = "`, `".join(f.name for f in older)
        line += (
            f"; `{names}`: flown by the code before issue 15's fixes (docs/robustness.md: "
            '"These numbers replace..."), **not yet re-measured**'
        )
    return line + "."


def _rel(folder: Path) -> str:
    return folder.relative_to(ROOT).as_posix()


def _success(rows: list[dict]) -> tuple[int, int, str]:
    n, k = len(rows), sum(r.outcome == "reached" for r in rows)
    lo, hi = wilson_interval(k, n)
    return n, k, f"{lo:.1%} - {hi:.1%}"


def _outcomes(rows: list[dict], split_collisions: bool = False) -> str:
    counts = Counter(r.outcome for r in rows)
    parts = []
    for outcome, count in counts.most_common():
        text = f"{outcome} {count}"
        if outcome == "collision" and split_collisions:
            kinds = Counter(r.collided_with for r in rows if r.outcome == "collision")
            text += " (" + ", ".join(f"{k} {v}" for k, v in kinds.most_common()) + ")"
        parts.append(text)
    return ", ".join(parts)


def _avoiding_share(rows: list[dict]) -> str:
    """Share of flight time in any mode but the autopilot's."""
    total = avoiding = 0.0
    for r in rows:
        modes = r.mode_time_s
        total += sum(modes.values())
        avoiding += sum(v for k, v in modes.items() if k != "autopilot")
    return f"{avoiding / total:.0%}" if total else "-"


def _paired(ref: list[dict], other: list[dict]) -> str:
    a = {r.run: r.outcome == "reached" for r in ref}
    b = {r.run: r.outcome == "reached" for r in other}
    common = sorted(set(a) & set(b))
    gained, lost = study_report.gained_lost(a, b, common)
    p = study_report.sign_test_p(gained, lost)
    p_text = f"p = {p:.2f}"
    if p < 0.05:
        p_text = "**p < 0.001**" if p < 0.001 else f"**p = {p:.3f}**"
    return f"+{gained} / −{lost} ({p_text})"


# --- docs/robustness.md ----------------------------------------------------------------------

ROBUSTNESS = DATA / "robustness"


def robustness() -> str:
    data = robustness_report.load(ROBUSTNESS)
    wind, _ = robustness_report.wind_table(data)
    faults, _, _ = robustness_report.fault_tables(data)
    folders = sorted(p for p in ROBUSTNESS.iterdir() if (p / "results.csv").is_file())
    return "\n".join(
        [
            "![success in wind and turbulence](figures/robustness_wind.png)",
            "",
            "![success against dropout and spike rates](figures/robustness_faults.png)",
            "",
            "Wind and turbulence: the paper's law (`jsbsim_tuned`), `robust` and the default",
            "`robust_3d`:",
            wind,
            "",
            "Sensor faults, `robust` (dropout and spike rate 0 are the same 30 calm, fault-free",
            "missions):",
            faults,
            "",
            _code_line(*folders),
        ]
    )


# --- docs/variants.md ------------------------------------------------------------------------

VARIANTS = DATA / "variants"
VARIANT_SWEEPS = (
    "variants_grid_a_3d", "variants_irregular_3d", "variants_dense_3d",
    "variants_grid_a_robust_3d", "variants_grid_a_presets", "variants_irregular_presets",
    "variants_dense_presets", "variants_grid_a_robust",
)  # fmt: skip
CHOOSING = (
    "explore_3d/robust_grid:controller.return_delay_s=2;controller.rate_horizon_m=30",
    "explore_3d/dep1:sensor.depression_deg=10",
    "explore_3d/dep1:sensor.depression_deg=15",
    "explore_3d/dep1:sensor.depression_deg=20",
    "explore_3d/dep2:sensor.depression_deg=20;controller.return_delay_s=0",
    "explore_3d/dep2:sensor.depression_deg=25;controller.return_delay_s=2",
    "explore_3d/dep2:sensor.depression_deg=25;controller.return_delay_s=0",
    "explore_3d/dep2:sensor.depression_deg=30;controller.return_delay_s=0",
    "explore_3d/bank1:controller.bank_limit_rad=0.6109",
    "explore_3d/bank1:controller.bank_limit_rad=0.6981",
    "explore_3d/combo1:sensor.depression_deg=20;controller.return_delay_s=0",
    "explore_3d/combo1:sensor.depression_deg=20;controller.return_delay_s=1",
    "explore_3d/combo1:sensor.depression_deg=25;controller.return_delay_s=1",
    "explore_3d/combo1:sensor.depression_deg=25;controller.return_delay_s=0",
)


def variants() -> str:
    folders = [VARIANTS / name for name in VARIANT_SWEEPS]
    tables = [study_report.table(f) for f in folders if (f / "results.csv").is_file()]
    return "\n\n".join(tables) + "\n\n" + _code_line(*folders)


def tuning_map() -> str:
    folder = VARIANTS / "robust_grid"
    return study_report.table(folder) + "\n\n" + _code_line(folder)


def choosing() -> str:
    specs = [f"{VARIANTS / spec}" for spec in CHOOSING]
    folders = list(dict.fromkeys(VARIANTS / s.partition(":")[0] for s in CHOOSING))
    text = study_report.compare(specs).replace(f"{VARIANTS}/", "")
    return text + "\n\n" + _code_line(*folders)


GALLERY = (  # (sweep folder under docs/data, setting, label, figure name)
    ("where_users_fly/choose3w_s1_calm", "baseline", "`robust_room` (the default)",
     "failure_robust_room"),
    ("where_users_fly/choose3w_s1_default_mission", "baseline",
     "`robust_room`, `sim3d fly`'s mission", "failure_robust_room_default_mission"),
    ("where_users_fly/choose3w_s1_old_town", "baseline", "`robust_room`, old_town",
     "failure_robust_room_old_town"),
    ("where_users_fly/choose3w_s1_irregular", "baseline", "`robust_room`, irregular",
     "failure_robust_room_irregular"),
    ("where_users_fly/choose3w_s1_wind_5", "wind.from_deg=270",
     "`robust_room`, 5 m/s wind from the west, light turbulence",
     "failure_robust_room_wind_5"),
    ("where_users_fly/hit45_calm", "baseline", "`robust_canyon` (the default before)",
     "failure_robust_canyon"),
    ("where_users_fly/hit45_s1_default_mission", "baseline",
     "`robust_canyon`, `sim3d fly`'s mission", "failure_robust_canyon_default_mission"),
    ("where_users_fly/hit45_old_town", "baseline", "`robust_canyon`, old_town",
     "failure_robust_canyon_old_town"),
    ("where_users_fly/hit45_s1_irregular", "baseline", "`robust_canyon`, irregular",
     "failure_robust_canyon_irregular"),
    ("where_users_fly/hit45_s1_wind_5", "wind.from_deg=270",
     "`robust_canyon`, 5 m/s wind from the west, light turbulence",
     "failure_robust_canyon_wind_5"),
    ("where_users_fly/wp15_calm", "baseline", "`robust_waypoint` (the default before)",
     "failure_robust_waypoint"),
    ("where_users_fly/wp15_default_mission", "baseline",
     "`robust_waypoint`, `sim3d fly`'s mission", "failure_robust_waypoint_default_mission"),
    ("where_users_fly/wp15_old_town", "baseline", "`robust_waypoint`, old_town",
     "failure_robust_waypoint_old_town"),
    ("where_users_fly/n500_irregular", "baseline", "`robust_waypoint`, irregular",
     "failure_robust_waypoint_irregular"),
    ("where_users_fly/n500_wind_5", "wind.from_deg=270",
     "`robust_waypoint`, 5 m/s wind from the west, light turbulence",
     "failure_robust_waypoint_wind_5"),
    ("where_users_fly/swing2_calm", "baseline", "`robust_swing`",
     "failure_robust_swing"),
    ("where_users_fly/swing2_default_mission", "baseline",
     "`robust_swing`, `sim3d fly`'s mission", "failure_robust_swing_default_mission"),
    ("where_users_fly/swing2_old_town", "baseline", "`robust_swing`, old_town",
     "failure_robust_swing_old_town"),
    ("where_users_fly/swing2_s1_irregular", "baseline", "`robust_swing`, irregular",
     "failure_robust_swing_irregular"),
    ("where_users_fly/swing2_s1_wind_5", "wind.from_deg=270",
     "`robust_swing`, 5 m/s wind from the west, light turbulence",
     "failure_robust_swing_wind_5"),
    ("where_users_fly/street_calm", "baseline", "`robust_street`", "failure_robust_street"),
    ("where_users_fly/street_default_mission", "baseline",
     "`robust_street`, `sim3d fly`'s mission", "failure_robust_street_default_mission"),
    ("where_users_fly/street_narrow", "baseline", "`robust_street`, narrow",
     "failure_robust_street_narrow"),
    ("where_users_fly/lead_calm", "baseline", "`robust_lead`", "failure_robust_lead"),
    ("where_users_fly/lead_default_mission", "controller.pan_turn_lead_s=0.3",
     "`robust_lead`, `sim3d fly`'s mission", "failure_robust_lead_default_mission"),
    ("where_users_fly/track_calm", "baseline", "`robust_track`", "failure_robust_track"),
    ("where_users_fly/track_default_mission", "baseline",
     "`robust_track`, `sim3d fly`'s mission", "failure_robust_track_default_mission"),
    ("variants/variants_grid_a_3d", "controller_preset=paper", "`paper`", "failure_paper"),
    ("variants/variants_grid_a_3d", "controller_preset=robust_3d", "`robust_3d`",
     "failure_robust_3d"),
    ("variants/variants_irregular_3d", "controller_preset=robust_3d", "`robust_3d`, irregular",
     "failure_robust_3d_irregular"),
    ("variants/variants_grid_a_presets", "controller_preset=robust", "`robust` (root seed 0)",
     "failure_robust"),
)  # fmt: skip


def gallery() -> str:
    """Each law's failures by mode (tools/failure_gallery.py's grouping) and its typical case."""
    lines = [
        "| law (grid_a unless named) | failures | modes (median end) | typical case | plot |",
        "| --- | ---: | --- | --- | --- |",
    ]
    folders = []
    for sweep, setting, label, figure in GALLERY:
        folder = DATA / sweep
        folders.append(folder)
        rows = _rows_by_setting(folder)[setting]
        failures = [r for r in rows if not r.reached]
        modes = "; ".join(
            f"{mode} {n} ({median_s:.0f} s)"
            for mode, n, median_s in failure_gallery.failure_modes(failures)
        )
        case = failure_gallery.typical_case(failures)
        lines.append(
            f"| {label} | {len(failures)} of {len(rows)} | {modes} | run {case.run}, "
            f"{case.outcome} after {case.time_s:.0f} s | [plot](figures/{figure}.png) |"
        )
    return "\n".join([*lines, "", _code_line(*dict.fromkeys(folders))])


# --- docs/sweeps.md (the first studies, of `robust`) -----------------------------------------

SWEEPS = DATA / "sweeps"
PAPER_LAW = VARIANTS / "variants_grid_a_presets"
_PRESET_NOTES = {
    "paper": "Kownacki's law and parameters: alpha 40°, D_safe 50 m, policy `sum`",
    "jsbsim_tuned": "the law, gains tuned for JSBSim, policy `nearest`",
    "robust": "the law plus commitment logic, 30 m rate horizon, 2 s return delay",
}


def paper_law() -> str:
    by = _rows_by_setting(PAPER_LAW)
    lines = [
        "| preset | N | success | 95% CI | outcomes | paired vs `paper` |",
        "| --- | ---: | ---: | --- | --- | --- |",
    ]
    ref = by["controller_preset=paper"]
    for name in ("paper", "jsbsim_tuned", "robust"):
        rows = by[f"controller_preset={name}"]
        n, k, ci = _success(rows)
        paired = "" if name == "paper" else _paired(ref, rows)
        lines.append(
            f"| `{name}` ({_PRESET_NOTES[name]}) | {n} | **{k / n:.1%}** | {ci} | "
            f"{_outcomes(rows, split_collisions=True)} | {paired} |"
        )
    return "\n".join([*lines, "", _code_line(PAPER_LAW)])


_ABLATION_NOTES = {
    "baseline": "baseline (`robust`)",
    "ablate=no_transform": "`no_transform` (range as if level)",
    "ablate=no_filter": "`no_filter` (raw ranges)",
    "ablate=policy_nearest": "`policy_nearest` (no commitment)",
    "ablate=kinematic": "`kinematic` (paper's eq. 7 model)",
}


def ablations() -> str:
    folder = SWEEPS / "ablations"
    by = _rows_by_setting(folder)
    lines = [
        "| setting | N | success | 95% CI | outcomes | paired vs baseline: + / − "
        "(McNemar exact p) |",
        "| --- | ---: | ---: | --- | --- | --- |",
    ]
    for setting, label in _ABLATION_NOTES.items():
        rows = by[setting]
        n, k, ci = _success(rows)
        paired = "" if setting == "baseline" else _paired(by["baseline"], rows)
        lines.append(f"| {label} | {n} | {k / n:.1%} | {ci} | {_outcomes(rows)} | {paired} |")
    return "\n".join([*lines, "", _code_line(folder)])


def _study_by_value(folder: Path, key: str, unit: str, collisions: bool) -> str:
    by = _rows_by_setting(folder)
    values = sorted(by, key=lambda s: float(s.partition("=")[2]))
    best = max(values, key=lambda s: sum(r.outcome == "reached" for r in by[s]))
    header = "collisions: building / wall" if collisions else "outcomes"
    lines = [
        f"| {key} | N | success | 95% CI | {header} | time in avoidance modes |",
        "| ---: | ---: | ---: | --- | --- | ---: |",
    ]
    for setting in values:
        rows = by[setting]
        n, k, ci = _success(rows)
        rate = f"**{k / n:.1%}**" if setting == best else f"{k / n:.1%}"
        if collisions:
            kinds = Counter(r.collided_with for r in rows if r.outcome == "collision")
            middle = f"{kinds.get('building', 0)} / {kinds.get('wall', 0)}"
        else:
            middle = _outcomes(rows)
        value = f"{float(setting.partition('=')[2]):g}{unit}"
        lines.append(f"| {value} | {n} | {rate} | {ci} | {middle} | {_avoiding_share(rows)} |")
    return "\n".join([*lines, "", _code_line(folder)])


def alpha() -> str:
    return _study_by_value(SWEEPS / "alpha", "alpha", "°", collisions=True)


def d_safe() -> str:
    return _study_by_value(SWEEPS / "d_safe", "D_safe", " m", collisions=False)


# --- README.md -------------------------------------------------------------------------------


# The target distributions as the README's headline names them (DISTRIBUTIONS, below: short).
HEADLINE_LABELS = {
    "calm": "grid_a, calm air, one 600 m leg",
    "default_mission": "grid_a, `sim3d fly`'s own mission (two waypoints, ~1.3 km)",
    "wind_5": "grid_a, 600 m, 5 m/s wind (four directions), light turbulence",
    "wind_7": "grid_a, 600 m, steady 7 m/s wind (four directions)",
    "irregular": "irregular (jittered streets), calm, 600 m",
    "dense": "dense (clutter every 8 m), calm, 600 m",
    "narrow": "narrow (27 m streets, mid-rise), calm, 600 m",
    "old_town": "old_town (crooked 20 m streets, low houses), calm, 600 m",
}


def headline() -> str:
    """The README's headline: the default law (DEFAULT_PRESET) and the paper's, each setting
    named by its distribution, the calm figure first and the harder ones beside it; on the
    missions the variants were judged on and on held-out ones."""
    paper = _rows_by_setting(VARIANTS / "variants_grid_a_3d")["controller_preset=paper"]
    rows = {name: _default_law_rows(name) for name in DEFAULT_LAW}
    held = {name: _default_law_rows(name, HELD_OUT) for name in HELD_OUT}
    median_s = statistics.median(float(r.time_s) for r in rows["calm"] if r.reached)
    labels = dict(HEADLINE_LABELS)
    labels["calm"] += f" (median flight {median_s:.0f} s)"
    table = "\n".join(
        f"| {label} | {_rate(rows[name])} | {_rate(held[name])} |" for name, label in labels.items()
    )
    return (
        f"The default law, `{DEFAULT_PRESET}`, in cities it was never tuned on (10 m/s, 30 m\n"
        "up; [docs/where_users_fly.md](docs/where_users_fly.md)). Root seed 1 is the sample its\n"
        "variants were judged on; root seed 2's cities and missions were held out\n"
        "([docs/where_users_fly.md](docs/where_users_fly.md),\n"
        '"The missions the law was chosen on"):\n\n'
        "| distribution | root seed 1 [95 % CI] | held out: root seed 2 |\n| --- | --- | --- |\n"
        f"{table}\n\n"
        f"The paper's law as published reaches {_rate(paper)} of the calm grid_a missions\n"
        "(rows in `docs/data/variants/variants_grid_a_3d` and `docs/data/where_users_fly`)."
    )


# Distributions whose robust_waypoint rows are the N = 500 ones (n500_*).
N500 = ("irregular", "wind_5", "dense", "wind_7")

# robust_waypoint's rows (robust_street + d_safe_waypoint_margin_m 15, flown so), per
# distribution: (folder under where_users_fly, setting or "*" for all its rows). The variants
# flown on top of robust_waypoint pair with these (on_waypoint_law), whatever the default.
WAYPOINT_ROWS = {
    name: (f"wp15_{name}", "*")
    for name in (
        "calm", "default_mission", "wind_5", "wind_7", "irregular", "dense", "narrow", "old_town"
    )
}  # fmt: skip
# At the N = 500 where the wp15 rows had 200: the same law (robust_waypoint), its first
# 200 missions (50 a direction in wind) the wp15 rows' bit for bit, flown by a later commit.
WAYPOINT_ROWS.update({name: (f"n500_{name}", "*") for name in N500})
# The rows of robust_lead (robust_track + pan_turn_lead_s = 0.3, flown so), two defaults before
# robust_waypoint.
# The same law since the crab wrap fix (issue 18's sixth session): its 5 m/s wind flights are
# the wrap_* rows (4 of 1,500 flights differ). Variants flown before the fix keep pairing with
# WAYPOINT_ROWS, the flights they were flown beside.
NOSE_AT_GOAL_LAW = {**WAYPOINT_ROWS, "wind_5": ("wrap_s1_wind_5", "*")}
# The same law on held-out missions: root seed 2's cities and draws, on which no variant was
# judged (issue 18's seventh session; 5 m/s wind: its seed 2 sample, flown since the wrap fix).
NOSE_AT_GOAL_HELD_OUT = {name: (f"s2_{name}", "*") for name in NOSE_AT_GOAL_LAW}
NOSE_AT_GOAL_HELD_OUT["wind_5"] = ("wrap_s2_wind_5", "*")
# Since issue 18's tenth session a mission in wind starts on course (the draw's crabbed start,
# the crab's low-pass from it): the oncourse_* rows, the same missions. Variants flown before
# it, nose at the goal, keep pairing with the NOSE_AT_GOAL_* rows they were flown beside.
WAYPOINT_LAW = {
    **NOSE_AT_GOAL_LAW, "wind_5": ("oncourse_s1_wind_5", "*"), "wind_7": ("oncourse_wind_7", "*")
}  # fmt: skip
WAYPOINT_HELD_OUT = {
    **NOSE_AT_GOAL_HELD_OUT,
    "wind_5": ("oncourse_s2_wind_5", "*"),
    "wind_7": ("oncourse_s2_wind_7", "*"),
}
# robust_swing's rows, flown as `--controller_preset robust_roof --controller.roof_min_swing_m 2`
# (a test pins the preset to exactly that) on robust_waypoint's missions (in wind on course).
SWING_SEED1_ROWS = {
    "calm": "swing2_calm", "default_mission": "swing2_default_mission",
    "wind_5": "swing2_s1_wind_5", "wind_7": "swing2_wind_7", "irregular": "swing2_s1_irregular",
    "dense": "swing2_dense", "narrow": "swing2_narrow", "old_town": "swing2_old_town",
}  # fmt: skip
SWING_HELD_OUT_ROWS = {name: f"swing2_s2_{name}" for name in SWING_SEED1_ROWS}
# robust_canyon, the default from issue 18's twelfth session to its fourteenth, and its rows:
# flown as `--controller_preset robust_swing` plus its two roof keys (a test pins the preset to
# the rows' own keys), on robust_swing's missions.
CANYON_LAW = {
    name: (f"hit45_{name}" if name in ("calm", "narrow", "old_town") else f"hit45_s1_{name}", "*")
    for name in SWING_SEED1_ROWS
}
CANYON_HELD_OUT = {name: (f"hit45_s2_{name}", "*") for name in SWING_SEED1_ROWS}
# The default law since issue 18's fourteenth session, robust_room, and its rows (the README's
# headline, issue 18's targets): flown as `--controller_preset robust_canyon` plus its two keys
# (a test pins the preset to the rows' own keys), on robust_canyon's missions.
DEFAULT_PRESET = "robust_room"
DEFAULT_LAW = {name: (f"choose3w_s1_{name}", "*") for name in SWING_SEED1_ROWS}
HELD_OUT = {name: (f"choose3w_s2_{name}", "*") for name in SWING_SEED1_ROWS}
DEFAULT_LEAD = {
    "calm": ("lead_calm", "*"),
    "default_mission": ("lead_default_mission", "controller.pan_turn_lead_s=0.3"),
    "wind_5": ("lead_wind_5", "*"),
    "wind_7": ("lead_wind_7", "*"),
    "irregular": ("lead_irregular", "*"),
    "dense": ("lead_dense", "*"),
    "narrow": ("lead_narrow500", "*"),  # its first 60 runs are lead_narrow's, bit for bit
    "old_town": ("lead_old_town500", "*"),  # the same: its first 60 are lead_old_town's
}


def _default_law_rows(name: str, rows: dict = DEFAULT_LAW) -> list:
    folder, setting = rows[name]
    if setting == "*":
        return read_results(WHERE / folder / "results.csv")
    return _rows_by_setting(WHERE / folder)[setting]


WHERE = DATA / "where_users_fly"  # issue 18's baseline: the default law outside that distribution


def _rate(rows) -> str:
    """Success of sweep rows, with its 95 % interval and N."""
    return f"{_rate_ci([r.reached for r in rows])} of {len(rows)}"


# --- docs/where_users_fly.md ----------------------------------------------------------------

WHERE_SWEEPS = ("default_mission", "wind_5_light", "wind_7")
UNSEEN_SWEEPS = ("unseen_helsinki", "unseen_helsinki_10m", "unseen_grid_b")


def _sweep_tables(names: tuple[str, ...]) -> str:
    """Each named where_users_fly sweep's table, and the code that flew them."""
    folders = [WHERE / name for name in names]
    tables = [study_report.table(f) for f in folders]
    return "\n\n".join(tables) + "\n\n" + _code_line(*folders)


def where_users_fly() -> str:
    """The first default law outside grid_a's calm 600 m missions (issue 18's baseline)."""
    return _sweep_tables(WHERE_SWEEPS)


def unseen_families() -> str:
    """The default law in city families it was never tuned or measured on."""
    return _sweep_tables(UNSEEN_SWEEPS)


def track_navigation() -> str:
    """The track-navigation variant in 5 m/s wind: per direction, then pooled and paired."""
    return _pooled_pair(
        WHERE / "track_nav_wind_5",
        ("controller.track_navigation=False", "heading steering"),
        ("controller.track_navigation=True", "track steering"),
    )


def wide_v() -> str:
    """A 60 deg V against 40 deg, both with track navigation, in the same wind."""
    return _pooled_pair(
        WHERE / "wide_v_wind_5",
        ("sensor.alpha_deg=40", "the 40 deg V"),
        ("sensor.alpha_deg=60", "a 60 deg V"),
    )


def _pooled_pair(folder: Path, base: tuple[str, str], variant: tuple[str, str]) -> str:
    """A sweep of direction x two values: its table, then the two values pooled over the
    directions and paired mission by mission."""
    pairs: dict[tuple[int, str], dict[str, bool]] = {}
    for row in read_results(folder / "results.csv"):
        direction, value = row.setting.split(";")
        pairs.setdefault((row.run, direction), {})[value] = row.outcome == "reached"
    (off, off_name), (on, on_name) = base, variant
    k_off = sum(p[off] for p in pairs.values())
    k_on = sum(p[on] for p in pairs.values())
    gained = sum(p[on] and not p[off] for p in pairs.values())
    lost = sum(p[off] and not p[on] for p in pairs.values())
    n, p = len(pairs), study_report.sign_test_p(gained, lost)
    return (
        study_report.table(folder)
        + f"\n\nPooled over the four directions ({n} missions each way): {off_name} "
        f"{k_off / n:.1%}, {on_name} {k_on / n:.1%}; paired, {on_name} gains {gained} "
        f"and loses {lost} (exact sign test, two-sided {_p_text(p)}).\n\n" + _code_line(folder)
    )


def track_sensing() -> str:
    """The beams on the pan mount (track sensing) against body-fixed beams, both with track
    navigation, in the same 5 m/s wind."""
    return _pooled_pair(
        WHERE / "track_sense_wind_5",
        ("controller.track_sensing=False", "beams along the nose"),
        ("controller.track_sensing=True", "beams along the track"),
    )


# (label, robust_3d's sweep and setting, robust_track's sweep and setting); a setting "*" is
# every row, else rows whose setting contains it. Pairs are (run, wind direction).
TRACK_COMPARE = (
    ("grid_a, calm, one 600 m leg", VARIANTS / "variants_grid_a_3d",
     "controller_preset=robust_3d", WHERE / "track_calm", "*"),
    ("grid_a, `sim3d fly`'s mission (two waypoints, ~1.3 km)", WHERE / "default_mission", "*",
     WHERE / "track_default_mission", "*"),
    ("grid_a, 5 m/s wind, light turbulence, 600 m", WHERE / "wind_5_light", "*",
     WHERE / "track_wind_5", "*"),
    ("grid_a, 7 m/s steady wind, 600 m", WHERE / "wind_7", "*", WHERE / "track_wind_7", "*"),
    ("irregular, calm, 600 m", VARIANTS / "variants_irregular_3d",
     "controller_preset=robust_3d", WHERE / "track_irregular", "*"),
    ("dense, calm, 600 m", VARIANTS / "variants_dense_3d", "controller_preset=robust_3d",
     WHERE / "track_dense", "*"),
    # One of robust_track's two additions alone (robust_3d + track navigation)
    ("irregular, calm, 600 m; track navigation alone", VARIANTS / "variants_irregular_3d",
     "controller_preset=robust_3d", WHERE / "irregular_nav_only", "*"),
    # robust_track as first built: the pan followed the raw crab angle (no low-pass, no deadband)
    ("grid_a, `sim3d fly`'s mission; pan on the raw crab", WHERE / "default_mission", "*",
     WHERE / "track_raw_default_mission", "*"),
    ("grid_a, calm, 600 m; pan on the raw crab", VARIANTS / "variants_grid_a_3d",
     "controller_preset=robust_3d", WHERE / "track_raw_calm", "*"),
)  # fmt: skip


def _paired_outcomes(folder: Path, setting: str) -> dict[tuple[int, str], tuple[int, bool]]:
    """(run, wind direction) -> (city seed, reached) of a sweep's rows of `setting`."""
    out = {}
    for row in read_results(folder / "results.csv"):
        if setting != "*" and setting not in row.setting.split(";"):
            continue
        direction = next((p for p in row.setting.split(";") if p.startswith("wind.from_deg")), "")
        out[(row.run, direction)] = (row.seed, row.reached)
    return out


def robust_track() -> str:
    """`robust_track` against `robust_3d` on the same missions, everywhere it was flown."""
    return _paired_table(TRACK_COMPARE, "`robust_3d`", "`robust_track`")


# The closing-only variant on robust_track, (label, base, base setting, variant, setting).
CLOSING_COMPARE = (
    ("grid_a, `sim3d fly`'s mission (two waypoints, ~1.3 km)", WHERE / "track_default_mission",
     "*", WHERE / "closing_default_mission", "*"),
)  # fmt: skip


# The commitment's variants on robust_track: (label, base, base setting, variant, setting).
COMMIT_COMPARE = tuple(
    (f"grid_a, `sim3d fly`'s mission; `{key} = {v}`", WHERE / "track_default_mission", "*",
     WHERE / folder, f"controller.{key}={v}")
    for key, folder, values in (
        ("commit_closing_mps", "commit_closing_default_mission", (2, 5)),
        ("commit_tie_m", "commit_tie_default_mission", (10, 25)),
    )
    for v in values
)  # fmt: skip


# Looking into the turn (the pan leads the V by the turn ahead), on robust_track.
LEAD_COMPARE = tuple(
    (f"{where}; `pan_turn_lead_s = {v}`", WHERE / base, "*", WHERE / folder,
     "*" if folder == "lead_irregular" else f"controller.pan_turn_lead_s={v}")
    for where, base, values in (
        ("grid_a, `sim3d fly`'s mission", "track_default_mission", (
            (0.2, "lead2_default_mission"), (0.3, "lead_default_mission"),
            (0.45, "lead2_default_mission"), (0.6, "lead_default_mission"))),
        ("irregular, calm, 600 m", "track_irregular", (
            (0.2, "lead2_irregular"), (0.3, "lead_irregular"), (0.45, "lead2_irregular"))),
    )
    for v, folder in values
)  # fmt: skip


def turn_lead() -> str:
    """pan_turn_lead_s on top of `robust_track`, on the same missions."""
    return _paired_table(LEAD_COMPARE, "`robust_track`", "+ the turn lead")


def turn_lead_everywhere() -> str:
    """pan_turn_lead_s = 0.3 on top of `robust_track` where the ray-count study flew it (its
    eight distributions, the same missions), pooled."""
    compare = [
        (label, base, setting, WHERE / f"lead_{new.name.removeprefix('rays1_')}",
         "controller.pan_turn_lead_s=0.3" if new.name == "rays1_default_mission" else "*")
        for label, base, setting, new, _ in RAYS_COMPARE
    ]  # fmt: skip
    return _paired_table(compare, "`robust_track`", "+ 0.3 s turn lead", pooled="the turn lead")


# The narrow streets' pilots on robust_lead (the first 60 missions; the long mission's 200):
# the autopilot's say, a fixed shorter D_safe, the street's D_safe (its first version, then
# the one adopted).
STREET_PILOTS = tuple(
    (label, WHERE / base, base_setting, WHERE / folder, setting)
    for label, base, base_setting, folder, setting in (
        ("narrow; `follow_agreeing_autopilot`", "lead_narrow", "*", "follow_narrow", "*"),
        ("narrow; `d_safe_m = 35`", "lead_narrow", "*", "d35_narrow",
         "controller.follow_agreeing_autopilot=False"),
        ("narrow; `d_safe_m = 35`, `follow_agreeing_autopilot`", "lead_narrow", "*",
         "d35_narrow", "controller.follow_agreeing_autopilot=True"),
        ("old_town; `d_safe_m = 35`", "lead_old_town", "*", "d35_old_town", "*"),
        ("grid_a, `sim3d fly`'s mission; `d_safe_m = 35`", "lead_default_mission",
         "controller.pan_turn_lead_s=0.3", "d35_default_mission", "*"),
        ("grid_a, `sim3d fly`'s mission; the street's D_safe, traces not checked parallel",
         "lead_default_mission", "controller.pan_turn_lead_s=0.3", "street1_default_mission",
         "*"),
        ("grid_a, `sim3d fly`'s mission; the street's D_safe (`robust_street`)",
         "lead_default_mission", "controller.pan_turn_lead_s=0.3", "street_default_mission",
         "*"),
    )
)  # fmt: skip


def street_pilots() -> str:
    """The narrow streets' pilots against `robust_lead`, on the same missions."""
    return _paired_table(STREET_PILOTS, "`robust_lead`", "the variant")


def street_everywhere() -> str:
    """`robust_street` against `robust_lead` on the very missions of every default-law table
    (the eight distributions of issue 18), pooled."""
    compare = [
        (label, base, setting, WHERE / f"street_{name}", "*")
        for label, (base, setting), name in zip(
            (row[0] for row in RAYS_COMPARE),
            ((WHERE / DEFAULT_LEAD[n][0], DEFAULT_LEAD[n][1]) for n in DEFAULT_LEAD),
            DEFAULT_LEAD, strict=True,
        )
    ]  # fmt: skip
    return _paired_table(compare, "`robust_lead`", "`robust_street`", pooled="the street's D_safe")


# d_safe_street_min_side_m = 4 on robust_street: a random sample (the first missions of three
# of its distributions), after the pilot on chosen losses.
MIN_SIDE_COMPARE = (
    ("grid_a, calm, one 600 m leg (its first 200)", WHERE / "street_calm", "*",
     WHERE / "side4_calm", "*", "first"),
    ("grid_a, 600 m, steady 7 m/s wind", WHERE / "street_wind_7", "*", WHERE / "side4_wind_7",
     "*"),
    ("narrow, calm, 600 m (its first 200)", WHERE / "street_narrow", "*", WHERE / "side4_narrow",
     "*", "first"),
)  # fmt: skip


def street_min_side() -> str:
    """`d_safe_street_min_side_m = 4` on top of `robust_street`, on the same missions."""
    return _paired_table(
        MIN_SIDE_COMPARE, "`robust_street`", "+ `d_safe_street_min_side_m = 4`", pooled="it"
    )


# Issue 18's eight distributions: (label, name), the name the suffix of their rows' folders.
DISTRIBUTIONS = (
    ("grid_a, calm, one 600 m leg", "calm"),
    ("grid_a, `sim3d fly`'s mission (two waypoints, ~1.3 km)", "default_mission"),
    ("grid_a, 600 m, 5 m/s wind, light turbulence", "wind_5"),
    ("grid_a, 600 m, steady 7 m/s wind", "wind_7"),
    ("irregular, calm, 600 m", "irregular"),
    ("dense, calm, 600 m", "dense"),
    ("narrow, calm, 600 m", "narrow"),
    ("old_town, calm, 600 m", "old_town"),
)


def on_waypoint_law(prefix: str, names: tuple[str, ...]) -> tuple:
    """A variant of robust_waypoint, its rows `{prefix}_{name}` flown on robust_waypoint's very
    missions (WAYPOINT_ROWS), paired with those: one entry per distribution in `names`."""
    return tuple(
        (label, WHERE / WAYPOINT_ROWS[n][0], WAYPOINT_ROWS[n][1], WHERE / f"{prefix}_{n}", "*")
        for label, n in DISTRIBUTIONS
        if n in names
    )


# d_safe_waypoint_margin_m = 15 on robust_street, on the same missions.
WAYPOINT_COMPARE = tuple(
    (label, WHERE / f"street_{name}", "*", WHERE / f"wp15_{name}", "*")
    for label, name in DISTRIBUTIONS
)


def waypoint_d_safe() -> str:
    """`d_safe_waypoint_margin_m = 15` on top of `robust_street`, on the same missions."""
    return _paired_table(
        WAYPOINT_COMPARE, "`robust_street`", "+ `d_safe_waypoint_margin_m = 15`", pooled="it"
    )


# roof_margin_m = 5 on robust_waypoint, on the same missions.
ROOF_COMPARE = tuple(
    (label, wp15, "*", WHERE / wp15.name.replace("wp15_", "roof_"), "*")
    for label, _street, _, wp15, _ in WAYPOINT_COMPARE
)


def roof() -> str:
    """`roof_margin_m = 5` on top of `robust_waypoint`, on the same missions."""
    return _paired_table(ROOF_COMPARE, "`robust_waypoint`", "+ `roof_margin_m = 5`", pooled="it")


# roof_min_swing_m = 2 on robust_roof, on the same missions: the three distributions where
# robust_roof gained or lost most.
SWING_COMPARE = tuple(
    (label, roof_rows, "*", WHERE / roof_rows.name.replace("roof_", "swing2_"), "*")
    for label, _, _, roof_rows, _ in ROOF_COMPARE
    if roof_rows.name in ("roof_calm", "roof_irregular", "roof_narrow")
)


def roof_swing() -> str:
    """`roof_min_swing_m = 2` on top of `robust_roof`, on the same missions."""
    return _paired_table(SWING_COMPARE, "`robust_roof`", "+ `roof_min_swing_m = 2`", pooled="it")


# robust_swing (robust_roof + roof_min_swing_m = 2) against robust_waypoint on held-out
# missions (root seed 2) in all eight distributions, in wind on course (issue 18's tenth
# session). And irregular, the default's weakest family, on root seeds 3 and 4 as well.
SWING_HELD_OUT_COMPARE = tuple(
    (f"{label}; root seed 2", WHERE / WAYPOINT_HELD_OUT[name][0], "*",
     WHERE / SWING_HELD_OUT_ROWS[name], "*")
    for label, name in DISTRIBUTIONS
) + tuple(
    (f"irregular, calm, 600 m; root seed {seed}", WHERE / f"s{seed}_irregular", "*",
     WHERE / f"swing2_s{seed}_irregular", "*")
    for seed in (3, 4)
)  # fmt: skip


# The same on root seed 1, against robust_waypoint's rows.
SWING_SEED1_COMPARE = tuple(
    (f"{label}; root seed 1", WHERE / WAYPOINT_LAW[name][0], "*", WHERE / SWING_SEED1_ROWS[name],
     "*")
    for label, name in DISTRIBUTIONS
)  # fmt: skip


def roof_swing_seed1() -> str:
    """`robust_swing` (`robust_roof` + `roof_min_swing_m = 2`) against `robust_waypoint` on
    root seed 1's missions."""
    return _paired_table(SWING_SEED1_COMPARE, "`robust_waypoint`", "`robust_swing`", pooled="it")


# And in the families nothing was tuned on (robust_waypoint's unseen_* rows, the same missions);
# grid_b on a second sample, both laws, for the loss the first showed.
UNSEEN = (  # (label, robust_waypoint's folder; robust_swing's is swing2_ + it)
    ("grid_b (20 m streets, 60-120 m towers), 600 m; root seed 1", "unseen_grid_b"),
    ("grid_b, 600 m; root seed 2", "unseen_s2_grid_b"),
    ("helsinki (OpenStreetMap), 600 m at 30 m; root seed 1", "unseen_helsinki"),
    ("helsinki, 600 m at 10 m; root seed 1", "unseen_helsinki_10m"),
)
SWING_UNSEEN_COMPARE = tuple(
    (label, WHERE / base, "*", WHERE / f"swing2_{base}", "*") for label, base in UNSEEN
)


def roof_swing_unseen() -> str:
    """`robust_swing` against `robust_waypoint` in the families nothing was tuned on."""
    return _paired_table(
        SWING_UNSEEN_COMPARE,
        "`robust_waypoint`",
        "`robust_swing`",
        pooled="it",
        where="the root seed named",
    )


# roof_not_nearer_than_hit on robust_swing, on its missions: always, and only below a 45 m
# D_safe (roof_at_hit_below_d_safe_m), where the grid_b loss was and where robust_swing gained.
# The missions robust_swing flew (root seed 1's eight distributions, grid_b's two samples), by
# name: (label, robust_waypoint's folder, robust_swing's, the suffix a variant's rows flew as).
SWING_MISSIONS = {
    name: (f"{label}; root seed 1", WAYPOINT_LAW[name][0], SWING_SEED1_ROWS[name],
           name if name in ("calm", "narrow", "old_town") else f"s1_{name}")
    for label, name in DISTRIBUTIONS
} | {base: (label, base, f"swing2_{base}", base) for label, base in UNSEEN}  # fmt: skip


def _on_swing(prefix: str, names: tuple[str, ...], base: int = 2) -> tuple:
    """A variant flown on robust_swing's missions, its rows `{prefix}_{suffix}`, paired with
    robust_swing's (base 2) or robust_waypoint's (base 1) on the same missions."""
    return tuple(
        (m[0], WHERE / m[base], "*", WHERE / f"{prefix}_{m[3]}", "*")
        for m in (SWING_MISSIONS[n] for n in names)
    )


ROOF_HIT_COMPARE = _on_swing("hit", ("calm", "unseen_grid_b", "unseen_s2_grid_b"))


def roof_hit() -> str:
    """`roof_not_nearer_than_hit` on `robust_swing`, on its missions."""
    return _paired_table(
        ROOF_HIT_COMPARE, "`robust_swing`", "+ roof never nearer than its hit", pooled="it",
        where="the root seed named",
    )  # fmt: skip


_HIT45_NAMES = (
    "calm", "default_mission", "wind_5", "wind_7", "dense", "narrow", "old_town", "irregular",
    "unseen_grid_b", "unseen_s2_grid_b",
)  # fmt: skip
ROOF_HIT45_COMPARE = _on_swing("hit45", _HIT45_NAMES)


# The same rows against the default law's (robust_waypoint's rows on those missions).
ROOF_HIT45_DEFAULT_COMPARE = _on_swing("hit45", _HIT45_NAMES, base=1)


def _hit45_table(compare: tuple, against_default: bool, where: str) -> str:
    """hit45's rows paired with robust_waypoint's (the default when it was flown) or
    robust_swing's on the same missions."""
    if against_default:
        labels = ("`robust_waypoint`", "`robust_swing` + roof at its hit below 45 m")
    else:
        labels = ("`robust_swing`", "+ roof at its hit below a 45 m D_safe")
    return _paired_table(compare, *labels, pooled="it", where=where)


def roof_hit45_default() -> str:
    """The same against `robust_waypoint`, the default, on the same missions."""
    return _hit45_table(ROOF_HIT45_DEFAULT_COMPARE, True, "the root seed named")


def roof_hit45() -> str:
    """`roof_not_nearer_than_hit` below a 45 m D_safe on `robust_swing`, on its missions."""
    return _hit45_table(ROOF_HIT45_COMPARE, False, "the root seed named")


def roof_swing_held_out() -> str:
    """`robust_swing` against `robust_waypoint` on root seed 2's missions (held out)."""
    return _paired_table(
        SWING_HELD_OUT_COMPARE, "`robust_waypoint`", "`robust_swing`",
        pooled="it", where="held out",
    )  # fmt: skip


# hit45 held out (root seed 2, the eight distributions), against robust_waypoint's rows and
# robust_swing's on the same missions.
def _hit45_held_out(base_rows: dict[str, str]) -> tuple:
    return tuple(
        (f"{label}; root seed 2", WHERE / base_rows[name], "*", WHERE / f"hit45_s2_{name}", "*")
        for label, name in DISTRIBUTIONS
    )


HIT45_HELD_OUT_DEFAULT_COMPARE = _hit45_held_out({n: r[0] for n, r in WAYPOINT_HELD_OUT.items()})
HIT45_HELD_OUT_COMPARE = _hit45_held_out(SWING_HELD_OUT_ROWS)


# The default in the families nothing was tuned on, against robust_waypoint's rows.
CANYON_UNSEEN_COMPARE = _on_swing("hit45", tuple(base for _, base in UNSEEN), base=1)


def canyon_unseen() -> str:
    """`robust_canyon` against `robust_waypoint` in the families nothing was tuned on."""
    return _hit45_table(CANYON_UNSEEN_COMPARE, True, "the root seed named")


# A pilot: a wider V (sensor.alpha_deg 50 and 60 against the paper's 40) on the default, on
# the first 200 of its calm grid_a and irregular missions (root seed 1).
WIDE_V_COMPARE = tuple(
    (f"{label}, alpha {alpha} deg; root seed 1 (its first 200)", WHERE / base, "*",
     WHERE / f"widev_{name}", f"sensor.alpha_deg={alpha}", "first")
    for label, name, base in (("grid_a, calm, one 600 m leg", "calm", "hit45_calm"),
                              ("irregular, calm, 600 m", "irregular", "hit45_s1_irregular"))
    for alpha in (50, 60)
)  # fmt: skip


def wide_v_default() -> str:
    """A wider V on `robust_canyon`, the default, on its own missions."""
    return _paired_table(
        WIDE_V_COMPARE, "`robust_canyon` (alpha 40 deg)", "wider V", pooled="a wider V"
    )


# A side chosen by the room of its turn: commit_turn_room_choose_s = 3 on robust_canyon, on its
# own missions: held out (root seed 2) in the eight distributions, root seed 1 where its
# failures were not studied (the long mission, irregular, calm grid_a), and grid_b's two.
CHOOSE_COMPARE = (
    *((f"{label}; root seed 2", WHERE / f"hit45_s2_{name}", "*", WHERE / f"choose3_s2_{name}",
       "*") for label, name in DISTRIBUTIONS),
    *((f"{label}; root seed 1", WHERE / CANYON_LAW[name][0], "*", WHERE / f"choose3_s1_{name}",
       "*") for label, name in DISTRIBUTIONS if name in ("calm", "default_mission", "irregular")),
    *((label, WHERE / f"hit45_{base}", "*", WHERE / f"choose3_{base}", "*")
      for label, base in UNSEEN if "grid_b" in base),
    *((f"{label}, the path drifted with the wind; root seed 2", WHERE / f"hit45_s2_{name}", "*",
       WHERE / f"choose3w_s2_{name}", "*") for label, name in DISTRIBUTIONS
      if name in ("calm", "default_mission", "wind_5", "wind_7")),
)  # fmt: skip


def turn_room_choice() -> str:
    """`commit_turn_room_choose_s = 3` on `robust_canyon`, on its own missions."""
    return _paired_table(
        CHOOSE_COMPARE, "`robust_canyon`", "+ side by its turn's room", pooled="",
        where="the root seed named",
    )  # fmt: skip


# robust_room (commit_turn_room_choose_s 3 and commit_turn_room_wind on robust_canyon, flown
# so) against robust_canyon, the default before it, on robust_canyon's own missions: both
# samples of the eight distributions, and the families nothing was tuned on.
ROBUST_ROOM_COMPARE = (
    *((f"{label}; root seed {seed}", WHERE / base[name][0], "*", WHERE / new[name][0], "*")
      for seed, base, new in ((1, CANYON_LAW, DEFAULT_LAW), (2, CANYON_HELD_OUT, HELD_OUT))
      for label, name in DISTRIBUTIONS),
    *((label, WHERE / base, "*", WHERE / new, "*") for label, base, new in (
        (UNSEEN[0][0], "hit45_unseen_grid_b", "choose3w_unseen_grid_b"),
        (UNSEEN[1][0], "hit45_unseen_s2_grid_b", "choose3w_unseen_s2_grid_b"),
        (UNSEEN[2][0], "hit45_unseen_helsinki", "choose3w_unseen_helsinki"),
        (UNSEEN[3][0], "ground50_helsinki_10m", "choose3w_unseen_helsinki_10m"),
    )),
)  # fmt: skip


def room_default() -> str:
    """`robust_room` against `robust_canyon` on robust_canyon's own missions."""
    where = "the root seed named"
    return _paired_table(ROBUST_ROOM_COMPARE, "`robust_canyon`", "`robust_room`", "it", where)


# Beams for a low flight: robust_canyon without and with depression_ground_min_m = 50, below
# the 23 m where it acts (helsinki at 10 m against the default's own rows there; helsinki and
# grid_a at 20 m, both in one sweep) and at the cities' own 25-30 m, where it does not (their
# first 100 missions); and a fixed tilt at 10 m, the pilot before it.
_G = "controller.depression_ground_min_m"
GROUND_COMPARE = (
    ("helsinki, 600 m at 10 m; root seed 1", WHERE / "hit45_unseen_helsinki_10m", "*",
     WHERE / "ground50_helsinki_10m", "*"),
    ("helsinki, 600 m at 20 m; root seed 1", WHERE / "ground50_helsinki_20m", f"{_G}=0",
     WHERE / "ground50_helsinki_20m", f"{_G}=50"),
    ("grid_a, calm, 600 m at 15 m; root seed 1", WHERE / "alt15_grid_a", f"{_G}=0",
     WHERE / "alt15_grid_a", f"{_G}=50"),
    ("grid_a, calm, 600 m at 20 m; root seed 1", WHERE / "ground50_grid_a_20m", f"{_G}=0",
     WHERE / "ground50_grid_a_20m", f"{_G}=50"),
    ("grid_a, calm, one 600 m leg at 30 m; root seed 1 (its first 100)", WHERE / "hit45_calm",
     "*", WHERE / "ground50_calm", "*", "first"),
    ("dense, calm, 600 m at 25 m; root seed 1 (its first 100)", WHERE / "hit45_s1_dense", "*",
     WHERE / "ground50_dense", "*", "first"),
)  # fmt: skip
TILT_PILOT_COMPARE = tuple(
    (f"helsinki, 600 m at 10 m, {deg} deg down; root seed 1", WHERE / "hit45_unseen_helsinki_10m",
     "*", WHERE / "depr_helsinki_10m", f"controller.depression_deg={deg}")
    for deg in (11, 15)
)  # fmt: skip


def ground_low() -> str:
    """`depression_ground_min_m = 50` on `robust_canyon`, below and at the cities' altitudes."""
    return _paired_table(GROUND_COMPARE, "25 deg down", "+ ground no nearer than 50 m", pooled="it")


# The default at the altitude a user flies: (label, folder, setting) of its rows.
ALTITUDES = (
    ("helsinki, 10 m (beams 11.3 deg down)", "ground50_helsinki_10m", "*"),
    ("grid_a, 15 m (16.7 deg)", "alt15_grid_a", f"{_G}=50"),
    ("grid_a, 20 m (21.8 deg)", "ground50_grid_a_20m", f"{_G}=50"),
    ("grid_a, 30 m, the city's own (25 deg)", "hit45_calm", "*"),
    ("grid_a, 45 m (25 deg)", "alt45_grid_a", "*"),
)


def default_altitudes() -> str:
    """The default law's success by the altitude flown (calm, 600 m, root seed 1)."""
    lines = ["| city, altitude (the beams' tilt) | reached [95 % CI] |", "| --- | --- |"]
    for label, folder, setting in ALTITUDES:
        rows = (read_results(WHERE / folder / "results.csv") if setting == "*"
                else _rows_by_setting(WHERE / folder)[setting])  # fmt: skip
        lines.append(f"| {label} | {_rate(rows)} |")
    return "\n".join([*lines, "", _code_line(*(WHERE / f for _, f, _ in ALTITUDES))])


def tilt_pilot() -> str:
    """The default's beams at a fixed lower tilt at 10 m (the pilot)."""
    return _paired_table(TILT_PILOT_COMPARE, "25 deg down", "the tilt named", pooled="")


def roof_hit45_held_out_default() -> str:
    """hit45 against `robust_waypoint` on root seed 2's missions (held out)."""
    return _hit45_table(HIT45_HELD_OUT_DEFAULT_COMPARE, True, "held out")


def roof_hit45_held_out() -> str:
    """hit45 against `robust_swing` on root seed 2's missions (held out)."""
    return _hit45_table(HIT45_HELD_OUT_COMPARE, False, "held out")


# commit_min_room_m = 16 on robust_waypoint, on robust_waypoint's very missions (its N = 500
# rows), in the three distributions whose targets it misses.
ROOM_COMPARE = on_waypoint_law("room", ("calm", "wind_5", "irregular"))


def commit_room() -> str:
    """`commit_min_room_m = 16` on top of `robust_waypoint`, on the same missions."""
    return _paired_table(
        ROOM_COMPARE, "`robust_waypoint`", "+ `commit_min_room_m = 16`", pooled="it"
    )


def _wind_5_samples(pairs) -> tuple:
    """Rows of the 5 m/s wind on root seeds: (seed, base folder, new folder) each."""
    return tuple(
        (f"grid_a, 600 m, 5 m/s wind, light turbulence; root seed {seed}", WHERE / base, "*",
         WHERE / new, "*")
        for seed, base, new in pairs
    )  # fmt: skip


# commit_upwind_s = 2 on robust_waypoint, on robust_waypoint's N = 500 wind missions (calm
# air's flights are the same: the shaped crab is zero there).
UPWIND_COMPARE = (
    *on_waypoint_law("up", ("wind_5", "wind_7")),
    # A second and a third sample: root seeds 2 and 3 (new cities and draws), both laws flown.
    *_wind_5_samples((seed, f"s{seed}_wind_5", f"s{seed}_up_wind_5") for seed in (2, 3)),
)


def commit_upwind() -> str:
    """`commit_upwind_s = 2` on top of `robust_waypoint`, on the same wind missions."""
    return _paired_table(
        UPWIND_COMPARE, "`robust_waypoint`", "+ `commit_upwind_s = 2`", pooled="it"
    )


# The crab wrap fix (commit 0fd61ec): robust_waypoint's three samples of 5 m/s wind flown again.
CRAB_WRAP_COMPARE = _wind_5_samples(
    (seed, before, f"wrap_s{seed}_wind_5")
    for seed, before in ((1, "n500_wind_5"), (2, "s2_wind_5"), (3, "s3_wind_5"))
)


def crab_wrap() -> str:
    """robust_waypoint before and after the crab wrap fix, on the same wind missions."""
    return _paired_table(CRAB_WRAP_COMPARE, "before the fix", "after", pooled="the fix")


# crab_tau_wind_s = 0.25 on robust_waypoint (after the wrap fix), on its root seed 1 wind missions.
CRAB_TAU_COMPARE = (
    ("grid_a, 600 m, 5 m/s wind, light turbulence", WHERE / "wrap_s1_wind_5", "*",
     WHERE / "tau_s1_wind_5", "*"),
)  # fmt: skip


def crab_tau() -> str:
    """`crab_tau_wind_s = 0.25` on top of `robust_waypoint`, on the same wind missions."""
    return _paired_table(CRAB_TAU_COMPARE, "`robust_waypoint`", "+ `crab_tau_wind_s = 0.25`")


# The crab's low-pass started at the start's crab (commit 8e30227, reverted): robust_waypoint's
# wind rows flown again (two samples of 5 m/s and one of 7 m/s; calm air's flights unchanged).
CRAB_START_COMPARE = (
    *_wind_5_samples((seed, f"wrap_s{seed}_wind_5", f"init_s{seed}_wind_5") for seed in (1, 2)),
    ("grid_a, 600 m, steady 7 m/s wind", WHERE / "n500_wind_7", "*", WHERE / "init_wind_7", "*"),
)  # fmt: skip


# Missions in wind started on course (the draw's crabbed start with the crab's low-pass from
# it, issue 18's tenth session) against nose at the goal (the rows before): the default law's
# wind rows on every root seed flown in wind.
ON_COURSE_COMPARE = (
    *_wind_5_samples(
        (seed, f"wrap_s{seed}_wind_5", f"oncourse_s{seed}_wind_5") for seed in (1, 2, 3)
    ),
    ("grid_a, 600 m, steady 7 m/s wind; root seed 1", WHERE / "n500_wind_7", "*",
     WHERE / "oncourse_wind_7", "*"),
    ("grid_a, 600 m, steady 7 m/s wind; root seed 2", WHERE / "s2_wind_7", "*",
     WHERE / "oncourse_s2_wind_7", "*"),
)  # fmt: skip


def on_course() -> str:
    """The default law's wind missions started on course against nose at the goal."""
    return _paired_table(
        ON_COURSE_COMPARE, "nose at the goal", "on course", pooled="the start on course",
        where="root seeds 1-3",
    )  # fmt: skip


def crab_start() -> str:
    """robust_waypoint with its crab's low-pass from 0 and from the start's crab."""
    return _paired_table(
        CRAB_START_COMPARE, "crab from 0", "from the start's crab", pooled="the start's crab"
    )


# commit_bank_limit_deg = 45 on robust_waypoint, on its very missions (three calm distributions).
BANK_COMPARE = on_waypoint_law("bank45", ("calm", "default_mission", "irregular"))


def commit_bank() -> str:
    """`commit_bank_limit_deg = 45` on top of `robust_waypoint`, on the same missions."""
    return _paired_table(
        BANK_COMPARE, "`robust_waypoint`", "+ `commit_bank_limit_deg = 45`", pooled="it"
    )


def commit_closing() -> str:
    """The commitment's variants on top of `robust_track`, on the same missions."""
    return _paired_table(COMMIT_COMPARE, "`robust_track`", "the variant")


# Track navigation through the pan's shaping, on robust_track.
SHAPED_COMPARE = (
    ("irregular, calm, 600 m", WHERE / "track_irregular", "*", WHERE / "shaped_irregular", "*"),
    ("grid_a, 5 m/s wind, light turbulence, 600 m", WHERE / "track_wind_5", "*",
     WHERE / "shaped_wind_5", "*"),
)  # fmt: skip


def shaped_navigation() -> str:
    """track_navigation_shaped on top of `robust_track`, on the same missions."""
    return _paired_table(SHAPED_COMPARE, "`robust_track`", "+ `track_navigation_shaped`")


def closing_only() -> str:
    """closing_only_m = 35 on top of `robust_track`, on the same missions."""
    return _paired_table(CLOSING_COMPARE, "`robust_track`", "+ `closing_only_m = 35`")


# The two commitment switches on robust_waypoint's missions: irregular on root seeds 1-4 (the
# switches were designed on seed 2's failures; the default law was chosen on seed 1's), each
# other distribution on its held-out root seed 2 rows (their first 200; 50 a direction in wind).
def _on_irregular_seeds(prefix: str, seeds: tuple[int, ...], others: tuple[str, ...] = ()) -> tuple:
    irregular = {1: WHERE / "n500_irregular", **{k: WHERE / f"s{k}_irregular" for k in (2, 3, 4)}}
    rows = [
        (f"irregular, calm, 600 m; root seed {seed}", irregular[seed], "*",
         WHERE / f"{prefix}_s{seed}_irregular", "*")
        for seed in seeds
    ]  # fmt: skip
    rows += [
        (f"{label}; root seed 2", WHERE / NOSE_AT_GOAL_HELD_OUT[name][0], "*",
         WHERE / f"{prefix}_s2_{name}", "*", "first")
        for label, name in DISTRIBUTIONS
        if name in others
    ]  # fmt: skip
    return tuple(rows)


COMMIT_HOLD_COMPARE = _on_irregular_seeds("hold1", (1, 2, 3))
FULL_BANK_COMPARE = _on_irregular_seeds("fullbank", (1, 2, 3, 4), ("wind_5",))


def _on_default_law_first(prefix: str, names) -> tuple:
    """Rows `{prefix}_{name}` paired with the default law's root seed 1 rows of each
    distribution in `names` as flown beside them, nose at the goal in wind (their first
    missions where the default's have more)."""
    return tuple(
        (f"{label}; root seed 1", WHERE / NOSE_AT_GOAL_LAW[name][0], "*",
         WHERE / f"{prefix}_{name}", "*", "first")
        for label, name in DISTRIBUTIONS
        if name in names
    )  # fmt: skip


# The turn's room (commit_turn_room_m = 8) on robust_waypoint's missions: irregular on fresh
# root seeds 1, 3 and 4 (seed 2's failures were the screen), every other distribution on the
# default law's root seed 1 rows (their first 200 where those have 500).
TURN_ROOM_COMPARE = _on_irregular_seeds("turn8", (1, 3, 4)) + _on_default_law_first(
    "turn8", {name for _, name in DISTRIBUTIONS} - {"irregular"}
)
# The same with its path drifted in the wind (commit_turn_room_wind), in the two winds.
TURN_WIND_COMPARE = _on_default_law_first("turn8w", ("wind_5", "wind_7"))


# A change that leaves the law alone (range noise 0.100 -> 0.101 m), on irregular root seed 1.
REROLL_COMPARE = (
    ("irregular, calm, 600 m; root seed 1", WHERE / "n500_irregular", "*",
     WHERE / "noise101_s1_irregular", "*"),
)  # fmt: skip


def reroll() -> str:
    """The default law with its range noise 1 % larger: a re-roll, on the same missions."""
    return _paired_table(REROLL_COMPARE, "`robust_waypoint`", "range noise 0.101 m")


def commit_hold() -> str:
    """`commit_hold_s = 1` on top of `robust_waypoint`, on the same missions."""
    return _paired_table(
        COMMIT_HOLD_COMPARE, "`robust_waypoint`", "+ `commit_hold_s = 1`", pooled="the hold",
        where="the root seed named",
    )  # fmt: skip


def commit_turn_room() -> str:
    """`commit_turn_room_m = 8` on top of `robust_waypoint`, on the same missions."""
    return _paired_table(
        TURN_ROOM_COMPARE, "`robust_waypoint`", "+ `commit_turn_room_m = 8`", pooled="it",
        where="the root seed named",
    )  # fmt: skip


def commit_turn_room_wind() -> str:
    """`commit_turn_room_wind` with the turn room on top of `robust_waypoint`, in wind."""
    return _paired_table(
        TURN_WIND_COMPARE, "`robust_waypoint`", "+ the turn room in wind", pooled="it"
    )


def commit_full_bank() -> str:
    """`commit_full_bank` on top of `robust_waypoint`, on the same missions."""
    return _paired_table(
        FULL_BANK_COMPARE, "`robust_waypoint`", "+ `commit_full_bank`", pooled="full bank",
        where="the root seed named",
    )  # fmt: skip


def _paired_table(
    compare, base_name: str, new_name: str, pooled: str = "", where: str = "root seed 1"
) -> str:
    """One row per (label, base folder, setting, new folder, setting) on the same missions;
    `pooled` names the new side in a line pooling every row's missions (none if empty);
    `where` the root seed in the header (each row's label names it where they differ)."""
    lines = [
        f"| where (unseen cities, {where}, 10 m/s) | N | {base_name} | {new_name} | "
        "gained / lost | p |",
        "| --- | ---: | --- | --- | --- | ---: |",
    ]
    folders = []
    totals = [0, 0, 0]  # missions, gained, lost
    for label, base_folder, base_setting, new_folder, new_setting, *first in compare:
        base = _paired_outcomes(base_folder, base_setting)
        new = _paired_outcomes(new_folder, new_setting)
        if first:  # the new side flew the base's first missions only: pair those
            base = {k: v for k, v in base.items() if k in new}
        if base.keys() != new.keys() or any(base[k][0] != new[k][0] for k in base):
            raise SystemExit(f"{new_folder}: its missions are not those of {base_folder}")
        folders += [base_folder, new_folder]
        gained = sum(new[k][1] and not base[k][1] for k in base)
        lost = sum(base[k][1] and not new[k][1] for k in base)
        totals = [totals[0] + len(base), totals[1] + gained, totals[2] + lost]
        p = study_report.sign_test_p(gained, lost)
        lines.append(
            f"| {label} | {len(base)} | {_rate_ci([v[1] for v in base.values()])} | "
            f"{_rate_ci([v[1] for v in new.values()])} | +{gained} / -{lost} | "
            f"{_p_text(p).removeprefix('p = ').removeprefix('p ')} |"
        )
    if pooled:
        n, gained, lost = totals
        p_text = _p_text(study_report.sign_test_p(gained, lost))
        lines += ["", f"Pooled over the {n} paired missions: +{gained} / -{lost} for {pooled} "
                  f"({p_text})."]  # fmt: skip
    return "\n".join([*lines, "", _code_line(*dict.fromkeys(folders))])


FAMILIES = ("families_narrow", "families_old_town")


def families() -> str:
    """The two city families added for issue 18, both presets on the same missions."""
    folders = [WHERE / name for name in FAMILIES]
    return "\n\n".join(study_report.table(f) for f in folders) + "\n\n" + _code_line(*folders)


# Issue 18's targets, against the default law's rows: (setting, target %, folder, setting).
TARGETS = (
    ("grid_a, calm, 600 m legs (N = 500)", 99.0, "calm"),
    ("`sim3d fly`'s mission over 200 grid_a seeds", 97.0, "default_mission"),
    ("grid_a, 5 m/s wind from 4 directions x random headings, light turbulence (N = 500)",
     95.0, "wind_5"),
    ("grid_a, 7 m/s steady wind, 4 directions x random headings (N = 500)", 90.0, "wind_7"),
    ("irregular (N = 500)", 95.0, "irregular"),
    ("dense (N = 500)", 95.0, "dense"),
    ("narrow (25-30 m streets, 20-40 m blocks; N = 500)", 95.0, "narrow"),
    ("old town (18-22 m crooked streets, low houses; N = 500)", 95.0, "old_town"),
)  # fmt: skip


# One ray a beam against the 5-ray cone, both robust_track, on the same missions.
RAYS_COMPARE = tuple(
    (label, WHERE / cone, setting, WHERE / f"rays1_{name}", "*")
    for label, cone, setting, name in (
        ("grid_a, calm, one 600 m leg", "track_calm", "*", "calm"),
        ("grid_a, `sim3d fly`'s mission (two waypoints, ~1.3 km)", "track_default_mission", "*",
         "default_mission"),
        ("grid_a, 600 m, 5 m/s wind, light turbulence", "track_wind_5", "*", "wind_5"),
        ("grid_a, 600 m, steady 7 m/s wind", "track_wind_7", "*", "wind_7"),
        ("irregular, calm, 600 m", "track_irregular", "*", "irregular"),
        ("dense, calm, 600 m", "track_dense", "*", "dense"),
        ("narrow, calm, 600 m", "families_narrow", "controller_preset=robust_track", "narrow"),
        ("old_town, calm, 600 m", "families_old_town", "controller_preset=robust_track",
         "old_town"),
    )
)  # fmt: skip


def ray_count_track() -> str:
    """`robust_track` with one ray a beam against the 5-ray cone, everywhere it was flown,
    with the pooled sign test."""
    return _paired_table(RAYS_COMPARE, "5 rays (the cone)", "1 ray (the axis)", pooled="one ray")


# One ray a beam on robust_waypoint (the default law when flown), on its very missions in all
# eight distributions.
RAYS_WAYPOINT_COMPARE = on_waypoint_law("wp_rays1", tuple(n for _, n in DISTRIBUTIONS))


def ray_count_waypoint() -> str:
    """`robust_waypoint` with one ray a beam against the 5-ray cone, on the default law's
    missions everywhere, with the pooled sign test."""
    return _paired_table(
        RAYS_WAYPOINT_COMPARE, "5 rays (the cone)", "1 ray (the axis)", pooled="one ray"
    )


def _targets(preset: str, law: dict, held_out: dict) -> str:
    """Where a law stands against the issue's targets, on the missions the variants were
    judged on (root seed 1) and on held-out ones (root seed 2)."""
    lines = [
        f"| setting | target | `{preset}`, root seed 1 [95 % CI] | met | "
        "held out: root seed 2 [95 % CI] | met |",
        "| --- | ---: | --- | --- | --- | --- |",
    ]
    folders = []
    for label, target, name in TARGETS:
        cells = []
        for which in (law, held_out):
            rows = _default_law_rows(name, which)
            folders.append(WHERE / which[name][0])
            met = "yes" if sum(r.reached for r in rows) / len(rows) >= target / 100 else "no"
            cells += [_rate(rows), met]
        lines.append(f"| {label} | >= {target:g} % | " + " | ".join(cells) + " |")
    return "\n".join([*lines, "", _code_line(*folders)])


def targets() -> str:
    """`robust_waypoint` (the default until robust_canyon) against the issue's targets."""
    return _targets("robust_waypoint", WAYPOINT_LAW, WAYPOINT_HELD_OUT)


def targets_canyon() -> str:
    """`robust_canyon` (the default until robust_room) against the issue's targets."""
    return _targets("robust_canyon", CANYON_LAW, CANYON_HELD_OUT)


def targets_default() -> str:
    """The default law against the issue's targets."""
    return _targets(DEFAULT_PRESET, DEFAULT_LAW, HELD_OUT)


def chosen_on() -> str:
    """The default law's root seed 1 rows split at the missions the variants were judged on
    (the first 200 of each: 50 a direction in wind) and the rest, beside root seed 2's; in
    wind the rows they were judged on, nose at the goal."""
    lines = [
        "| distribution | first 200 of root seed 1 (most variants judged there) | "
        "the rest of root seed 1 | root seed 2 (held out) |",
        "| --- | --- | --- | --- |",
    ]
    folders = []
    for label, name in DISTRIBUTIONS:
        rows = _default_law_rows(name, NOSE_AT_GOAL_LAW)
        first = 50 if name.startswith("wind") else 200
        rest = [r for r in rows if r.run >= first]
        folders += [WHERE / NOSE_AT_GOAL_LAW[name][0], WHERE / NOSE_AT_GOAL_HELD_OUT[name][0]]
        lines.append(
            f"| {label} | {_rate([r for r in rows if r.run < first])} | "
            f"{_rate(rest) if rest else '(none: N = 200)'} | "
            f"{_rate(_default_law_rows(name, NOSE_AT_GOAL_HELD_OUT))} |"
        )
    # A third sample where the held-out one read lowest.
    third = read_results(WHERE / "s3_irregular" / "results.csv")
    folders.append(WHERE / "s3_irregular")
    lines.append(f"| irregular, calm, 600 m; root seed 3 (held out) | | | {_rate(third)} |")
    return "\n".join([*lines, "", _code_line(*folders)])


def _p_text(p: float) -> str:
    return "p < 0.001" if p < 0.001 else f"p = {p:.3f}"


def _rate_ci(reached: list[bool]) -> str:
    k, n = sum(reached), len(reached)
    lo, hi = wilson_interval(k, n)
    return f"{k / n:.1%} [{lo:.1%}, {hi:.1%}]"


# --- docs/cities.md ----------------------------------------------------------------------------

CITIES = DATA / "cities"


def helsinki() -> str:
    folders = [CITIES / "helsinki", CITIES / "helsinki_low"]
    tables = [study_report.table(f) for f in folders]
    return "\n\n".join(tables) + "\n\n" + _code_line(*folders)


# --- docs/benchmarks.md --------------------------------------------------------------------------


_STAGE_LABELS = (  # tools/bench.py's stage keys, as the page names them
    ("jsbsim", "JSBSim steps (`FGFDMExec.run`, 4 per tick)"),
    ("state_read", "state reads (`JSBSimFDM.sample` every step, `state_of` once a tick)"),
    ("ray_cast_pybullet", "ray casts: `pybullet.rayTestBatch` (100 rays)"),
    ("ray_cast_embree", "ray casts: Embree (`EmbreeRays.cast`, 100 rays)"),
    ("ray_cast_python", "ray casts: `World.cast_rays`, Python side"),
    ("sensor_model", "sensor model (pulse times, ray poses, the return rule)"),
    ("filtering", "filtering (Kalman tracks, `RangeFilter.feed`)"),
    ("guidance_rest", "rest of the flight software (the guidance law)"),
    ("clearance", "clearance and contact (`World.sweep_sphere`)"),
    ("loop_overhead", "loop's own work (poses, interpolation, metrics)"),
    ("instrumentation", "timers of the benchmark (estimated)"),
)


def stages() -> str:
    """The reference run's per-stage table (docs/benchmarks.json), both ray engines."""
    r = json.loads((ROOT / "docs" / "benchmarks.json").read_text())
    runs = [("PyBullet rays (default)", r["stages_ms_per_sim_s"], r["mission_sim_s"])]
    if "embree" in r:
        e = r["embree"]
        runs.append(("Embree rays", e["stages_ms_per_sim_s"], e["mission_sim_s"]))
    head = " | ".join(f"{name}: ms per sim s | us per tick | share" for name, _, _ in runs)
    lines = [f"| stage | {head} |", "|---" + "|---:|---:|---:" * len(runs) + "|"]
    for key, label in _STAGE_LABELS:
        cells = []
        for _, st, sim_s in runs:
            v, per_tick = st.get(key, 0.0), st["ticks"] / sim_s
            cells.append(f"{v:.2f} | {v * 1e3 / per_tick:.1f} | {100 * v / st['total']:.1f} %")
        lines.append(f"| {label} | {' | '.join(cells)} |")
    totals = [
        f"**{st['total']:.1f}** | {st['total'] * 1e3 * sim_s / st['ticks']:.0f} | "
        for _, st, sim_s in runs
    ]
    lines.append(f"| total | {' | '.join(totals)} |")
    return (
        "\n".join(lines)
        + "\n\nFrom `docs/benchmarks.json` (one instrumented mission per repeat, medians)."
    )


def ray_engines() -> str:
    """The paired PyBullet / Embree sweep, and each engine's speed from its rows' wall times."""
    return _paired_with_speed(DATA / "benchmarks" / "ray_engine_ab")


def ray_count() -> str:
    """The paired 5-ray / 1-ray sweep (docs/rangefinder.md), with each setting's speed."""
    return _paired_with_speed(DATA / "rangefinder" / "ray_count")


def _paired_with_speed(folder: Path) -> str:
    speed = []
    for setting, rows in _rows_by_setting(folder).items():
        sim_s = sum(float(r.time_s or 0.0) for r in rows)
        wall_s = sum(float(r.wall_s or 0.0) for r in rows)
        speed.append(f"`{setting}` {sim_s / wall_s:.1f}")
    return (
        study_report.table(folder)
        + "\n\nSimulated seconds per wall second of one worker, from the rows' own wall times "
        + "(city generation and load included; 2 workers side by side): "
        + ", ".join(speed)
        + ".\n\n"
        + _code_line(folder)
    )


# --- the registry ----------------------------------------------------------------------------

BLOCKS: dict[tuple[str, str], Callable[[], str]] = {
    ("docs/robustness.md", "robustness"): robustness,
    ("docs/variants.md", "choosing"): choosing,
    ("docs/variants.md", "study"): variants,
    ("docs/variants.md", "gallery"): gallery,
    ("docs/variants.md", "tuning_map"): tuning_map,
    ("docs/where_users_fly.md", "where_users_fly"): where_users_fly,
    ("docs/where_users_fly.md", "unseen_families"): unseen_families,
    ("docs/where_users_fly.md", "track_navigation"): track_navigation,
    ("docs/where_users_fly.md", "wide_v"): wide_v,
    ("docs/where_users_fly.md", "track_sensing"): track_sensing,
    ("docs/where_users_fly.md", "robust_track"): robust_track,
    ("docs/where_users_fly.md", "families"): families,
    ("docs/where_users_fly.md", "targets"): targets,
    ("docs/where_users_fly.md", "targets_canyon"): targets_canyon,
    ("docs/where_users_fly.md", "targets_default"): targets_default,
    ("docs/where_users_fly.md", "canyon_unseen"): canyon_unseen,
    ("docs/where_users_fly.md", "wide_v_default"): wide_v_default,
    ("docs/where_users_fly.md", "ground_low"): ground_low,
    ("docs/where_users_fly.md", "turn_room_choice"): turn_room_choice,
    ("docs/where_users_fly.md", "room_default"): room_default,
    ("docs/where_users_fly.md", "tilt_pilot"): tilt_pilot,
    ("docs/where_users_fly.md", "default_altitudes"): default_altitudes,
    ("docs/where_users_fly.md", "closing_only"): closing_only,
    ("docs/where_users_fly.md", "shaped_navigation"): shaped_navigation,
    ("docs/sweeps.md", "paper_law"): paper_law,
    ("docs/sweeps.md", "ablations"): ablations,
    ("docs/sweeps.md", "alpha"): alpha,
    ("docs/sweeps.md", "d_safe"): d_safe,
    ("README.md", "headline"): headline,
    ("docs/cities.md", "helsinki"): helsinki,
    ("docs/benchmarks.md", "ray_engines"): ray_engines,
    ("docs/benchmarks.md", "stages"): stages,
    ("docs/rangefinder.md", "ray_count"): ray_count,
    ("docs/rangefinder.md", "ray_count_track"): ray_count_track,
    ("docs/rangefinder.md", "ray_count_waypoint"): ray_count_waypoint,
    ("docs/where_users_fly.md", "commit_closing"): commit_closing,
    ("docs/where_users_fly.md", "turn_lead"): turn_lead,
    ("docs/where_users_fly.md", "turn_lead_everywhere"): turn_lead_everywhere,
    ("docs/where_users_fly.md", "street_pilots"): street_pilots,
    ("docs/where_users_fly.md", "street_everywhere"): street_everywhere,
    ("docs/where_users_fly.md", "street_min_side"): street_min_side,
    ("docs/where_users_fly.md", "waypoint_d_safe"): waypoint_d_safe,
    ("docs/where_users_fly.md", "roof"): roof,
    ("docs/where_users_fly.md", "roof_swing"): roof_swing,
    ("docs/where_users_fly.md", "commit_room"): commit_room,
    ("docs/where_users_fly.md", "commit_upwind"): commit_upwind,
    ("docs/where_users_fly.md", "crab_wrap"): crab_wrap,
    ("docs/where_users_fly.md", "crab_tau"): crab_tau,
    ("docs/where_users_fly.md", "crab_start"): crab_start,
    ("docs/where_users_fly.md", "on_course"): on_course,
    ("docs/where_users_fly.md", "roof_swing_held_out"): roof_swing_held_out,
    ("docs/where_users_fly.md", "roof_swing_seed1"): roof_swing_seed1,
    ("docs/where_users_fly.md", "roof_swing_unseen"): roof_swing_unseen,
    ("docs/where_users_fly.md", "roof_hit"): roof_hit,
    ("docs/where_users_fly.md", "roof_hit45"): roof_hit45,
    ("docs/where_users_fly.md", "roof_hit45_default"): roof_hit45_default,
    ("docs/where_users_fly.md", "roof_hit45_held_out_default"): roof_hit45_held_out_default,
    ("docs/where_users_fly.md", "roof_hit45_held_out"): roof_hit45_held_out,
    ("docs/where_users_fly.md", "chosen_on"): chosen_on,
    ("docs/where_users_fly.md", "commit_hold"): commit_hold,
    ("docs/where_users_fly.md", "commit_full_bank"): commit_full_bank,
    ("docs/where_users_fly.md", "commit_turn_room"): commit_turn_room,
    ("docs/where_users_fly.md", "commit_turn_room_wind"): commit_turn_room_wind,
    ("docs/where_users_fly.md", "reroll"): reroll,
    ("docs/where_users_fly.md", "commit_bank"): commit_bank,
}


def _split(text: str, name: str, page: str) -> tuple[str, str, str]:
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    if text.count(begin) != 1 or text.count(end) != 1:
        raise SystemExit(f"{page}: expected one {begin} and one {end}")
    i, j = text.index(begin) + len(begin), text.index(end)
    return text[:i], text[i:j], text[j:]


def _selected(only: list[str] | None):
    return [(key, make) for key, make in BLOCKS.items() if not only or key[1] in only]


def stale_blocks(root: Path = ROOT, only: list[str] | None = None) -> list[str]:
    """The blocks whose text differs from what the committed rows give."""
    stale = []
    for (page, name), make in _selected(only):
        _, body, _ = _split((root / page).read_text(), name, page)
        if body != "\n" + make().rstrip() + "\n":
            stale.append(f"{page}: {name}")
    return stale


def write_all(root: Path = ROOT, only: list[str] | None = None) -> list[str]:
    changed = []
    for (page, name), make in _selected(only):
        path = root / page
        head, body, tail = _split(path.read_text(), name, page)
        new = "\n" + make().rstrip() + "\n"
        if body != new:
            path.write_text(head + new + tail)
            changed.append(f"{page}: {name}")
    return changed


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="change nothing; exit 1 if stale")
    p.add_argument("--only", action="append", help="a block's name (repeatable); default all")
    args = p.parse_args(argv)
    unknown = set(args.only or ()) - {name for _, name in BLOCKS}
    if unknown:
        p.error(
            f"--only {', '.join(sorted(unknown))}: expected one of the block names "
            + ", ".join(name for _, name in BLOCKS)
        )
    if args.check:
        stale = stale_blocks(only=args.only)
        for block in stale:
            print(f"stale: {block} (python tools/docs_tables.py rewrites it)")
        return 1 if stale else 0
    for block in write_all(only=args.only):
        print(f"rewrote {block}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
