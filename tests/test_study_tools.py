"""tools/study_report.py --compare and tools/failure_gallery.py, on committed sweep rows."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import math
import sys
from pathlib import Path

import pytest

from sim3d.cli import main as sim3d_main
from sim3d.studies.sweep_table import read_results

ROOT = Path(__file__).resolve().parents[1]
PRESETS_SWEEP = ROOT / "docs" / "data" / "variants" / "variants_grid_a_presets"


def _tool(name: str):
    sys.path.insert(0, str(ROOT / "tools"))
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _write_rows(folder: Path, rows: list[tuple[str, int, str]]) -> None:
    folder.mkdir()
    lines = ["setting,run,seed,ablation,outcome"] + [
        f"{s},{r},{r},baseline,{o}" for s, r, o in rows
    ]
    (folder / "results.csv").write_text("\n".join(lines) + "\n")


def test_compare_pairs_settings_of_two_sweeps_on_their_common_runs(tmp_path):
    report = _tool("study_report")
    _write_rows(tmp_path / "a", [("x", 0, "reached"), ("x", 1, "collision"), ("x", 2, "reached")])
    _write_rows(tmp_path / "b", [("y", 0, "reached"), ("y", 1, "reached")])  # run 2 not flown
    text = report.compare([f"{tmp_path / 'a'}:x", f"{tmp_path / 'b'}:y"])
    assert "Runs flown by every setting: 2 (run 0 to 1)" in text
    assert "| a: x | 50.0% |" in text
    assert "| b: y | 100.0% |" in text and "+1 / -0" in text


@pytest.mark.skipif(not PRESETS_SWEEP.exists(), reason="needs the committed sweep rows")
def test_gallery_flies_a_sweep_row_again_to_the_same_end(tmp_path):
    gallery = _tool("failure_gallery")
    rows = read_results(PRESETS_SWEEP / "results.csv")
    # The first committed collision of `robust` that ends early (a short flight to re-fly).
    row = next(
        r for r in rows
        if r.setting == "controller_preset=robust" and r.outcome == "collision"
        and r.time_s < gallery.EARLY_S
    )  # fmt: skip
    assert gallery.mode_of(row) == f"collision with a {row.collided_with}, early"
    later = dataclasses.replace(row, time_s=95.0, outcome="timeout")
    assert gallery.mode_of(later) == "timeout, later"
    assert gallery.setting_keys("alpha_deg=30;ablate=no_commit") == [
        ("sensor.alpha_deg", "30"),
        ("controller.logic_policy", "nearest"),
    ]
    figure, summary = tmp_path / "f.png", tmp_path / "s.json"
    recorded = gallery.fly_command(row, row.setting, [], figure, tmp_path / "f.rrd")
    assert recorded[recorded.index("--record") + 1] == str(tmp_path / "f.rrd")  # on demand
    argv = gallery.fly_command(row, row.setting, [], figure, None)
    assert "--no-record" in argv
    argv = [*(a for a in argv if a != "--force"), "--summary", str(summary)]
    assert sim3d_main(argv) == 2  # the collision exit code, as in the sweep
    flown = json.loads(summary.read_text())
    assert flown["time_s"] == pytest.approx(row.time_s, abs=0.03)
    assert figure.stat().st_size > 10_000


CITY_MISSION_SWEEP = ROOT / "docs" / "data" / "where_users_fly" / "track_default_mission"


@pytest.mark.skipif(not CITY_MISSION_SWEEP.exists(), reason="needs the committed sweep rows")
def test_gallery_flies_a_city_mission_row_on_the_citys_own_waypoints():
    """A `--mission city` sweep's row holds one goal, its city's mission two waypoints: the
    command sets no mission point (setting the row's would fly another mission), and booleans
    go as sim3d fly takes them."""
    gallery = _tool("failure_gallery")
    row = next(r for r in read_results(CITY_MISSION_SWEEP / "results.csv") if not r.reached)
    fixed = [["controller_preset", "robust_track"], ["controller.track_sensing", True]]
    argv = gallery.fly_command(row, row.setting, fixed, Path("f.png"), None, city_mission=True)
    assert not any(a.startswith("--mission.") for a in argv)
    assert argv[argv.index("--controller.track_sensing") + 1] == "true"
    drawn = gallery.fly_command(row, row.setting, fixed, Path("f.png"), None)
    assert "--mission.waypoints" in drawn


def test_commit_room_truth_follows_each_turn_to_the_first_wall():
    """tools/commit_room_truth.py: heading north from the origin, a 10 m wall block 20 m east
    blocks a right turn (radius 12.2 m at 40 deg and 10 m/s, its circle reaching 24.3 m east)
    after less than a half circle and leaves the left turn whole; mirrored, the other way."""
    from shapely.geometry import box
    from shapely.strtree import STRtree

    tool = _tool("commit_room_truth")
    radius_m = tool.turn_radius_m(10.0, 40.0)
    assert radius_m == pytest.approx(12.15, abs=0.01)
    east_wall = [box(20.0, -50.0, 30.0, 50.0)]  # (east, north) bounds
    tree = STRtree(east_wall)
    right = tool.free_arc_deg(0.0, 0.0, 0.0, radius_m, True, tree, east_wall)
    left = tool.free_arc_deg(0.0, 0.0, 0.0, radius_m, False, tree, east_wall)
    assert 30 < right < 180 and left == 360
    west_wall = [box(-30.0, -50.0, -20.0, 50.0)]
    tree = STRtree(west_wall)
    assert tool.free_arc_deg(0.0, 0.0, 0.0, radius_m, False, tree, west_wall) == right
    assert tool.free_arc_deg(0.0, 0.0, 0.0, radius_m, True, tree, west_wall) == 360
    # Which way round: a block ahead and to the right is met within the first quarter turn.
    ahead_right = [box(8.0, 8.0, 30.0, 30.0)]
    tree = STRtree(ahead_right)
    assert tool.free_arc_deg(0.0, 0.0, 0.0, radius_m, True, tree, ahead_right) < 90
    # Heading east (90 deg), the same block lies ahead and to the left.
    assert tool.free_arc_deg(0.0, 0.0, math.pi / 2, radius_m, False, tree, ahead_right) < 90


def test_commit_flip_reverses_only_the_choice_it_names():
    """tools/commit_flip.py: within reversed_choice(1) the second commitment chosen turns the
    other way and the others as the law chose (the list keeps the law's own); outside, the law
    is itself again. closest_m reads the recorder's clearances in the window only."""
    from types import SimpleNamespace

    from sim3d.controllers.logic import LogicController

    tool = _tool("commit_flip")
    law = LogicController("commit", math.radians(40.0))
    with tool.reversed_choice(1) as made:
        sides = [law._choose(20.0, 40.0, 0.0) for _ in range(3)]  # the left nearer: right
    assert sides == [1.0, -1.0, 1.0] and made == [1.0, 1.0, 1.0]
    assert law._choose(20.0, 40.0, 0.0) == 1.0
    recorder = SimpleNamespace(
        states=[SimpleNamespace(time_s=t) for t in (0.0, 1.0, 2.0, 3.0)],
        clearances_m=[0.5, math.nan, 4.0, 2.0],
    )
    assert tool.closest_m(recorder, 1.0, 2.5) == 4.0
    assert tool.closest_m(recorder, 5.0, 9.0) == math.inf
