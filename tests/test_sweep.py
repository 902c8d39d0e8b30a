"""Sweeps: the plan (params, ablations, seeds), the executor path (1 vs 2 workers, Dask), the
results file (incremental, resume, torn lines, interrupt), errors as rows, and the CLI."""

from __future__ import annotations

import dataclasses
import functools
import json
import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from sim3d.cli import main
from sim3d.config.scenario import Scenario
from sim3d.errors import ConfigError, OutputError, UnknownNameError
from sim3d.studies import sweep_exec
from sim3d.studies.sweep import (
    ABLATIONS,
    MissionDraw,
    SweepPlan,
    check_ablation,
    make_settings,
    mission_seed,
    parse_param,
    run_task,
)
from sim3d.studies.sweep_exec import RecyclingProcessPool, open_executor, run_sweep
from sim3d.studies.sweep_table import ResultsTable, read_results

# Short missions: 150 m apart, 30 s at most (about 0.3 s of wall time each).
DRAW = MissionDraw(distance_m=150.0, tolerance_m=20.0, min_clearance_m=15.0, runway_m=40.0)
FIXED = (("mission.time_limit_s", 30.0),)
CLI_SHORT = ["--distance-m", "150", "--tolerance-m", "20", "--runway-m", "40"]
CLI_SHORT += ["--mission.time_limit_s", "30", "--quiet"]


def small_plan(runs: int = 3, params=("alpha_deg=25,40",), ablations=(), draw=DRAW) -> SweepPlan:
    ps = tuple(parse_param(p) for p in params)
    return SweepPlan(Scenario(), FIXED, ps, make_settings(ps, ablations), runs, 7, draw)


def read_back(tmp_path, rows, plan):
    """Rows flown in this process, as they read back from a results file."""
    table = ResultsTable(tmp_path / "local.csv", sweep_exec.result_columns(plan))
    table.prepare(resume=False, force=True)
    for r in rows:
        table.append(r)
    table.close()
    return read_results(table.path)


def comparable(rows):
    """The table without its one measured column, in (setting, run) order."""
    rows = sorted(rows, key=lambda r: (r.setting, r.run))
    return [dataclasses.replace(r, wall_s=None) for r in rows]


# --- the plan ----------------------------------------------------------------------------


def test_param_aliases_keys_and_values():
    p = parse_param("alpha_deg=20,30.5,40")
    assert (p.key, p.values) == ("sensor.alpha_deg", (20, 30.5, 40))
    assert parse_param("street_m=30,50").key == "city.grid.street_m"
    assert parse_param("controller.logic_policy=sum,nearest").values == ("sum", "nearest")
    assert parse_param("controller_preset=paper").values == ("paper",)


@pytest.mark.parametrize(
    ("text", "error", "words"),
    [
        ("alpha_deg", ConfigError, "expected NAME=V1,V2"),
        ("alpha_deg=", ConfigError, "expected NAME=V1,V2"),
        ("alpha_deg=20,,30", ConfigError, "empty value"),
        ("alpha_deg=20,20", ConfigError, "repeated"),
        ("wingspan=1,2", UnknownNameError, "--param wingspan: unknown parameter"),
        ("sensor.nope=1", UnknownNameError, "sensor.nope"),
        ("city.grid.nope=1", UnknownNameError, "city.grid.nope"),
        ("seed=1,2", ConfigError, "--seed"),
    ],
)
def test_param_errors_are_one_line(text, error, words):
    with pytest.raises(error) as e:
        parse_param(text)
    assert words in str(e.value) and "\n" not in str(e.value)


def test_ablation_names():
    assert check_ablation("no_filter") == "no_filter"
    with pytest.raises(UnknownNameError, match="expected one of no_transform"):
        check_ablation("no_wings")


def test_settings_are_the_product_with_baseline_and_ablations():
    ps = (parse_param("alpha_deg=20,40"), parse_param("d_safe_m=30,50,70"))
    settings = make_settings(ps, ("no_filter", "kinematic", "no_filter"))
    assert len(settings) == 2 * 3 * 3
    ids = [s.id for s in settings]
    assert len(set(ids)) == len(ids)
    assert ids[:3] == [
        "alpha_deg=20;d_safe_m=30",
        "alpha_deg=20;d_safe_m=30;ablate=no_filter",
        "alpha_deg=20;d_safe_m=30;ablate=kinematic",
    ]
    assert [s.id for s in make_settings((), ())] == ["baseline"]


def test_setting_inputs_apply_keys_ablation_and_city_spec():
    ps = (parse_param("street_m=30"), parse_param("controller_preset=paper"))
    plan = SweepPlan(
        Scenario(),
        (("controller.logic_policy", "nearest"),),  # fixed: must survive the swept preset
        ps,
        make_settings(ps, ("no_transform",)),
        1,
    )
    scenario, spec = plan.setting_inputs(plan.settings[1])
    assert spec.grid.street_m == 30.0
    assert scenario.controller_preset == "paper"
    assert scenario.controller.logic_policy == "nearest"
    assert scenario.controller.transform_enabled is False
    assert plan.setting_inputs(plan.settings[0])[0].controller.transform_enabled is True


@functools.cache
def _grid_a():
    from sim3d.cities.generate import generate_city
    from sim3d.cities.registry import load_preset

    return generate_city(load_preset("grid_a"))


# Ablations that set what the default already flies (docs/sweeps.md says so): robust_3d
# dropped the return delay, and the default commits.
SAME_ON_THE_DEFAULT = {"no_return_delay", "policy_commit"}


@pytest.mark.parametrize("name", sorted(ABLATIONS))
def test_every_ablation_builds_on_the_default_and_changes_its_flight(name):
    """An ablation switches one of the default's parts back (or the flight model): it must be
    valid on the default law (`no_room_choice` leaves its wind switch on, with nothing to
    shape) and must change the flight's configuration, or it would measure nothing; the two
    that set what the default flies already are named, and must stay so."""
    from sim3d.config.flight import resolve_flight

    plan = SweepPlan(Scenario(), (), (), make_settings((), (name,)), 1)
    flights = [resolve_flight(plan.setting_inputs(s)[0], _grid_a()) for s in plan.settings]
    baseline, ablated = ((f.controller, f.sensor, f.aircraft) for f in flights)
    assert (ablated == baseline) == (name in SAME_ON_THE_DEFAULT), name


def test_bad_value_is_refused_before_any_mission(capsys, tmp_path):
    code = main(["sweep", "--runs", "1", "--out", str(tmp_path), "--param", "alpha_deg=20,-5"])
    err = capsys.readouterr().err.strip()
    assert code == ConfigError.exit_code
    assert err.startswith("sim3d: error: setting alpha_deg=-5: sensor.alpha_deg")
    assert "\n" not in err
    assert not (tmp_path / "results.csv").exists()


def test_mission_seed_is_spawned_and_stable():
    spawned = np.random.SeedSequence(7).spawn(5)[3].generate_state(1, np.uint32)[0]
    assert mission_seed(7, 3) == int(spawned)
    assert len({mission_seed(7, i) for i in range(100)}) == 100
    assert mission_seed(7, 3) != mission_seed(8, 3)


# --- one task ----------------------------------------------------------------------------


def test_run_is_paired_across_settings():
    tasks = small_plan(runs=1, ablations=("no_filter",)).tasks()
    rows = [run_task(t) for t in tasks[:2]]
    keys = ("seed", "start_north_m", "start_east_m", "goal_north_m", "goal_east_m")
    assert [getattr(rows[0], k) for k in keys] == [getattr(rows[1], k) for k in keys]
    r = rows[0]
    assert r.outcome in {"reached", "collision", "ground", "timeout", "diverged"}
    dist = np.hypot(r.goal_north_m - r.start_north_m, r.goal_east_m - r.start_east_m)
    assert 130.0 <= dist <= 170.0
    bearing = np.degrees(
        np.arctan2(r.goal_east_m - r.start_east_m, r.goal_north_m - r.start_north_m)
    )
    assert r.heading_deg == pytest.approx(bearing % 360.0)
    assert r.time_s <= 30.0 + 1e-6 and set(r.mode_time_s) >= {"autopilot"}


def test_a_failing_mission_is_an_error_row():
    far = MissionDraw(distance_m=5000.0, tolerance_m=0.0, min_clearance_m=15.0, runway_m=0.0)
    row = run_task(small_plan(runs=1, draw=far).tasks()[0])
    assert row.outcome == "error"
    assert row.error.startswith("MissionError: no free start/goal pair 5000 m apart")


# --- the executor path -------------------------------------------------------------------


def test_recycling_pool_replaces_its_workers():
    # ProcessPoolExecutor(max_tasks_per_child=2) would hang here on CPython 3.11 (gh-115634).
    with RecyclingProcessPool(workers=1, tasks_per_worker=2) as pool:
        pids = [f.result(timeout=60) for f in [pool.submit(os.getpid) for _ in range(6)]]
    assert len(set(pids)) == 3 and pids[0] == pids[1] != pids[2] == pids[3]


def test_same_table_with_one_or_two_workers(tmp_path, monkeypatch):
    plan = small_plan(runs=2)
    tables = []
    for workers in (1, 2):
        # Two workers are also replaced after each one's first mission: the table is the same.
        monkeypatch.setattr(sweep_exec, "WORKER_MISSIONS", 1 if workers == 2 else 40)
        out = tmp_path / f"w{workers}"
        out.mkdir()
        with open_executor(workers) as ex:
            done = run_sweep(plan, out, ex)
        assert done.new_rows == 4
        tables.append(comparable(done.rows))
    assert tables[0] == tables[1]
    assert [(r.setting, r.run) for r in tables[0]] == [
        (s, i) for s in ("alpha_deg=25", "alpha_deg=40") for i in range(2)
    ]


def test_resume_after_interrupt_and_torn_line(tmp_path):
    plan = small_plan(runs=4)
    calls = []

    def stop_after_one(done, total, elapsed_s):
        calls.append(done)
        raise KeyboardInterrupt

    with ProcessPoolExecutor(1) as ex, pytest.raises(KeyboardInterrupt):
        run_sweep(plan, tmp_path, ex, progress=stop_after_one)
    path = tmp_path / "results.csv"
    first = read_results(path)
    # The first row, plus the missions already in flight (kept); the rest were cancelled.
    assert calls == [1] and 1 <= len(first) < 8
    with path.open("a") as f:  # a mission killed mid-write
        f.write("alpha_deg=40,1,123,baseline,40,grid_a,1.0,2.")

    with pytest.raises(OutputError, match="--resume"):
        run_sweep(plan, tmp_path, ex)

    bigger = small_plan(runs=5)  # a resumed sweep may add runs
    with open_executor(1) as ex:
        done = run_sweep(bigger, tmp_path, ex, resume=True)
    assert done.new_rows == 10 - len(first)
    assert len(done.rows) == 10 == len(read_results(path))
    assert len({(r.setting, r.run) for r in done.rows}) == 10
    assert comparable(first)[0] in comparable(done.rows)

    other = SweepPlan(Scenario(), FIXED, bigger.params, bigger.settings, 5, root_seed=8, draw=DRAW)
    with pytest.raises(ConfigError, match="root_seed differs"):
        run_sweep(other, tmp_path, ex, resume=True)


def test_sweep_json_names_the_code_and_a_resume_by_other_code_is_refused(tmp_path):
    """Every number traces to the code that flew it: sweep.json carries the version, the
    source fingerprint and (in a checkout) the commit; rows of other code are never mixed."""
    from sim3d.studies.provenance import code_identity

    plan = small_plan(runs=1, params=("alpha_deg=40",))
    with open_executor(1) as ex:
        run_sweep(plan, tmp_path, ex)
    written = json.loads((tmp_path / "sweep.json").read_text())
    code = code_identity()
    assert written["code"] == code
    assert len(code["source_sha256"]) == 64 and code["version"]
    if code["commit"] is not None:  # a checkout (CI's clone is one)
        assert len(code["commit"]) == 40
    written["code"]["source_sha256"] = "0" * 64  # as if flown by an edited copy
    (tmp_path / "sweep.json").write_text(json.dumps(written))
    with open_executor(1) as ex, pytest.raises(ConfigError, match="flown by other code"):
        run_sweep(plan, tmp_path, ex, resume=True)


def test_dask_local_cluster_gives_the_local_rows(tmp_path):
    distributed = pytest.importorskip("distributed")
    plan = small_plan(runs=2, params=("alpha_deg=40",))
    expected = comparable(read_back(tmp_path, [run_task(t) for t in plan.tasks()], plan))
    remote = tmp_path / "dask"
    with distributed.LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        processes=False,  # the worker is a thread of this process; tcp so the CLI connects
        protocol="tcp://",
        host="127.0.0.1",
        scheduler_port=0,
        dashboard_address=None,
    ) as cluster:
        argv = ["sweep", "--runs", "2", "--seed", "7", "--param", "alpha_deg=40", *CLI_SHORT]
        code = main([*argv, "--out", str(remote), "--dask", cluster.scheduler_address])
    assert code == 0
    assert comparable(read_results(remote / "results.csv")) == expected


# --- the command -------------------------------------------------------------------------


def test_cli_writes_summary_and_plots(tmp_path, capsys):
    argv = ["sweep", "--runs", "2", "--workers", "1", "--out", str(tmp_path), *CLI_SHORT]
    argv += ["--param", "alpha_deg=25,40", "--ablate", "no_filter"]
    assert main(argv) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["runs"] == 8 and 0.0 <= s["success_rate"] <= 1.0
    assert s["successes"] == sum(v for k, v in s["outcomes"].items() if k == "reached")
    assert set(s["settings"]) == {
        "alpha_deg=25",
        "alpha_deg=25;ablate=no_filter",
        "alpha_deg=40",
        "alpha_deg=40;ablate=no_filter",
    }
    one = s["settings"]["alpha_deg=25"]
    assert one["runs"] == 2 and one["success_ci95"][0] <= one["success_rate"] <= 1.0
    assert s["missions_per_minute"] > 0
    for name in ("success_vs_alpha_deg.png", "success_vs_ablation.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(argv) == OutputError.exit_code  # exists: needs --resume or --force
    assert "pass --resume" in capsys.readouterr().err
    assert main([*argv, "--resume"]) == 0  # nothing left to fly: summary again
    _parquet_matches_the_csv(tmp_path)


def _parquet_matches_the_csv(out):
    """results.parquet holds results.csv's rows, typed: numbers as numbers, not text."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from sim3d.studies.sweep_parquet import MODE_PREFIX, MODES
    from sim3d.studies.sweep_table import read_results

    table = pq.read_table(out / "results.parquet")
    rows = read_results(out / "results.csv")
    assert table.num_rows == len(rows) == 8
    schema = table.schema
    assert schema.field("run").type == pa.int64() and schema.field("seed").type == pa.int64()
    assert schema.field("time_s").type == pa.float64()
    assert schema.field("p.alpha_deg").type == pa.float64()
    assert schema.field("outcome").type == pa.string()
    assert {f"{MODE_PREFIX}{m}" for m in MODES} <= set(schema.names)
    by_key = {(r.setting, r.run): r for r in rows}
    for record in table.to_pylist():
        row = by_key[(record["setting"], record["run"])]
        assert record["seed"] == row.seed and record["outcome"] == row.outcome
        assert record["time_s"] == row.time_s and record["p.alpha_deg"] == row.params["alpha_deg"]
        assert record["min_clearance_m"] == row.min_clearance_m
        modes = {m: record[MODE_PREFIX + m] for m in MODES if record[MODE_PREFIX + m]}
        assert modes == {k: v for k, v in row.mode_time_s.items() if v}


def test_a_sweep_with_missions_that_could_not_be_flown_is_an_error_after_saving_its_rows():
    """Every row is kept (finished work is never lost), and the exit says how many failed and
    why: a MissionError's exit code when no start and goal could be drawn, 70 for a bug."""
    from sim3d.cli.sweep import _refuse_unflown
    from sim3d.errors import MissionError, SoftwareError
    from sim3d.studies.sweep_row import SweepRow

    ok = SweepRow("s", 0, 1, "baseline", outcome="reached")
    drawn = SweepRow("s", 1, 2, "baseline", outcome="error", error="MissionError: no free pair")
    bug = SweepRow("s", 2, 3, "baseline", outcome="error", error="ZeroDivisionError: x")
    _refuse_unflown([ok], "out")  # nothing failed: no error
    with pytest.raises(MissionError, match=r"1 of 2 missions could not be flown \(run 1: Mis"):
        _refuse_unflown([ok, drawn], "out")
    with pytest.raises(SoftwareError, match=r"2 of 3 missions") as e:
        _refuse_unflown([ok, drawn, bug], "out")
    assert e.value.exit_code == 70


def test_a_full_disk_while_appending_a_row_leaves_every_earlier_row_whole(tmp_path, monkeypatch):
    """ENOSPC mid-row once left a torn last line and a two-part traceback: now the file is cut
    back to the rows before it and the error says how to go on (an OutputError, exit 68)."""
    from sim3d.studies.sweep_row import SweepRow

    columns = ("setting", "run", "seed", "ablation", "outcome", "wall_s")
    table = ResultsTable(tmp_path / "results.csv", columns)
    table.prepare(resume=False, force=False)
    table.append(SweepRow("s", 0, 1, "baseline", outcome="reached", wall_s=1.0))
    before = (tmp_path / "results.csv").read_text()

    def no_space(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", no_space)
    with pytest.raises(OutputError, match=r"No space left on device.*--resume"):
        table.append(SweepRow("s", 1, 2, "baseline", outcome="collision", wall_s=1.0))
    table.close()
    assert (tmp_path / "results.csv").read_text() == before
    assert [r.run for r in read_results(tmp_path / "results.csv")] == [0]


# --- the city's own mission ----------------------------------------------------------------


def test_city_missions_fly_the_specs_mission_in_each_seeds_city():
    draw = MissionDraw(source="city")
    fixed = (("mission.time_limit_s", 6.0),)
    plan = SweepPlan(Scenario(), fixed, (), make_settings((), ()), 2, 7, draw)
    rows = [run_task(t) for t in plan.tasks()]
    assert [r.outcome for r in rows] == ["timeout", "timeout"], [r.error for r in rows]
    for r in rows:  # grid_a's [mission]: the south perimeter street, across to the far corner
        where = (r.start_north_m, r.start_east_m, r.goal_north_m, r.goal_east_m)
        assert where == (40.0, 160.0, 760.0, 640.0)
        assert (r.heading_deg, r.altitude_m) == (0.0, 30.0)
    assert rows[0].seed != rows[1].seed
    assert rows[0].min_clearance_m != rows[1].min_clearance_m  # two cities, not one


def test_city_missions_need_a_city_with_one(tmp_path, capsys):
    spec = tmp_path / "bare.toml"
    spec.write_text('name = "bare"\nlayout = "grid"\n[grid]\nblocks_east = 2\nblocks_north = 2\n')
    out = str(tmp_path / "sw")
    code = main(["sweep", "--city", str(spec), "--mission", "city", "--out", out, "--quiet"])
    assert code == 67
    err = capsys.readouterr().err
    assert "city 'bare' has no default mission to fly: sweep it with --mission drawn" in err
    assert "Traceback" not in err and not (tmp_path / "sw").exists()


# --- the worker's city cache -----------------------------------------------------------------


def test_a_worker_generates_a_run_s_city_once_and_flies_it_the_same(monkeypatch):
    import sim3d.studies.sweep as sweep_module

    calls = []

    def counting(spec, seed):
        from sim3d.cities.generate import generate_city

        calls.append(seed)
        return generate_city(spec, seed)

    monkeypatch.setattr(sweep_module, "_CITIES", {})
    plan = small_plan(runs=2)  # two settings of each run, run-major
    tasks = plan.tasks()
    cities = [sweep_module._worker_city(t.city_spec, t.seed, counting) for t in tasks]
    assert calls == [tasks[0].seed, tasks[2].seed]  # one generation per run, not per setting
    assert cities[0] is cities[1] and cities[2] is cities[3] and cities[0] is not cities[2]
    assert len(sweep_module._CITIES) <= sweep_module._CITIES_KEPT
    # A reused city flies as a fresh one: the same row, bit for bit (wall time aside).
    first = run_task(tasks[0])
    again = run_task(tasks[0])  # its city now comes from the cache
    monkeypatch.setattr(sweep_module, "_CITIES", {})
    fresh = run_task(tasks[0])
    assert comparable([first]) == comparable([again]) == comparable([fresh])
