"""tools/bench.py: a smoke run of the benchmark gives every figure the docs and JSON promise.

Not a timed test: speed targets are measured by running the benchmark, never asserted here.
"""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import pytest

_TOOLS = Path(__file__).resolve().parents[1] / "tools"


@pytest.fixture(scope="module")
def bench():
    sys.path.insert(0, str(_TOOLS))  # bench imports its sibling bench_cities; workers too
    spec = importlib.util.spec_from_file_location("bench", _TOOLS / "bench.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["bench"] = module  # the sweep's spawned workers unpickle bench._sweep_mission
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def results(bench):
    return bench.run(bench.SMOKE, progress=lambda _: None)


def test_headline_figures_are_positive_finite(results):
    for key in ("bare_jsbsim_rtf", "closed_loop_rtf", "closed_to_bare_ratio", "recorded_rtf"):
        assert math.isfinite(results[key]) and results[key] > 0, key
    assert math.isfinite(results["recording_slowdown"])
    ratio = results["closed_loop_rtf"] / results["bare_jsbsim_rtf"]
    assert results["closed_to_bare_ratio"] == pytest.approx(ratio)
    embree = results["embree"]  # the [test] extra installs embreex: Embree is flown beside
    ratio = embree["closed_loop_rtf"] / results["bare_jsbsim_rtf"]
    assert embree["closed_loop_rtf"] > 0 and embree["closed_to_bare_ratio"] == pytest.approx(ratio)


def test_stages_add_up_to_the_total(results, bench):
    st = results["stages_ms_per_sim_s"]
    parts = [k for k, _ in bench.STAGE_ROWS]
    assert set(parts) <= set(st)
    assert sum(st[k] for k in parts) == pytest.approx(st["total"], rel=1e-9)
    for key in ("jsbsim", "ray_cast_pybullet", "filtering", "sensor_model", "loop_overhead"):
        assert st[key] > 0, key


def test_scaling_and_sweep_rows(results, bench):
    (size,) = results["scaling"]
    assert size["blocks"] == bench.SMOKE.city_blocks[0]
    assert size["buildings"] > 0 and size["batch_rays"] == 100
    assert size["batch_us"] > 0 and size["generate_s"] > 0 and size["load_s"] > 0
    assert [s["workers"] for s in results["sweep"]] == [1, 2]
    assert all(s["sim_s_per_wall_s"] > 0 and s["errors"] == 0 for s in results["sweep"])


def test_report_and_json(results, bench, tmp_path):
    text = bench.report(results)
    assert "bare JSBSim" in text and "closed loop, headless" in text and "sweep" in text.lower()
    path = tmp_path / "bench.json"
    path.write_text(json.dumps(results))
    back = json.loads(path.read_text())
    assert back["machine"]["cpu_model"]
    assert back["repeats"]["closed_loop_rtf"]


def _instructions_tool():
    spec = importlib.util.spec_from_file_location(
        "bench_instructions", _TOOLS / "bench_instructions.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_instruction_count_is_read_from_callgrind_and_a_bad_window_refused(capsys):
    tool = _instructions_tool()
    stderr = "==1== Events    : Ir\n==1== Collected : 6024271239\n==1==\n==1== I   refs: 6,0"
    assert tool.collected(stderr) == 6024271239
    with pytest.raises(RuntimeError, match="no instruction count"):
        tool.collected("valgrind: command not found")
    with pytest.raises(SystemExit):
        tool.main(["--start-s", "5", "--seconds", "2"])
    assert "expected 0 < start < end" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        tool.main(["--preset", "no_such_law"])
    assert "no_such_law" in capsys.readouterr().err


def test_the_split_by_function_reads_each_entry_points_inclusive_count():
    """callgrind_annotate's inclusive listing: an entry point's own line counts, not a line
    that merely ends in the same name (an inlined header's share), nor a call line."""
    tool = _instructions_tool()
    listing = "\n".join(
        [
            "7,392,624,792 (100.0%)  PROGRAM TOTALS",
            "  807,026,172 (10.92%)  /io/dev/bullet3/examples/pybullet/pybullet.c:"
            "pybullet_rayTestBatch [/venv/pybullet.cpython-311-x86_64-linux-gnu.so]",
            "      7,200 ( 0.00%)  /opt/include/python3.11/object.h:pybullet_rayTestBatch",
            "  192,874,374 ( 2.61%)  ???:JSBSim::FGFDMExec::Run() [/venv/jsbsim/_jsbsim.so]",
            "  279,130 ( 0.00%)  => /work/sim3d/_kernels.c:pose_rays (600x)",
            "   12,094,128 ( 0.16%)  /work/sim3d/_kernels.c:pose_rays [/work/sim3d/_kernels.so]",
        ]
    )
    found = tool.parse_inclusive(listing)
    assert found["pybullet.c:pybullet_rayTestBatch"] == 807_026_172
    assert found["JSBSim::FGFDMExec::Run()"] == 192_874_374
    assert found["sim3d/_kernels.c:pose_rays"] == 12_094_128
    assert found["pybullet.c:pybullet_getClosestPointData"] == 0  # absent


def test_the_measured_child_flies_recorded_and_headless():
    """The child process the tool runs under valgrind, without valgrind: both kinds fly."""
    tool = _instructions_tool()
    for record in ([], ["--record"]):
        assert tool.main(["--child", "0.5", *record]) == 0


def test_jsbsim_in_the_loop_times_every_step_by_its_place_in_the_tick(bench, capsys):
    """tools/bench_jsbsim_in_loop.py: each case times each of the tick's four steps, the closed
    loop all of its steps (4 a tick), and the ceiling is bare JSBSim's tick over the loop's."""
    spec = importlib.util.spec_from_file_location(
        "bench_jsbsim_in_loop", _TOOLS / "bench_jsbsim_in_loop.py"
    )
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    scenario = bench._scenario(1.0, "pybullet")
    city = bench.build_city(scenario)
    assert tool.loop_steps(scenario, city).shape == (50, 4)  # 1 s at 50 Hz, 4 steps a tick
    assert tool.bare_steps(scenario, city, 1.0, sample=True, evict_mb=1.0).shape == (50, 4)
    r = tool.run(0.5, 1, progress=lambda _: None, embree=True)  # [test] installs embreex
    rows = r["us_per_step_by_place_in_tick"]
    assert list(rows) == ["bare", "bare + samples", "bare + samples + 1 MB",
                          "bare + samples + 16 MB", "closed loop",
                          "closed loop, Embree rays"]  # fmt: skip
    assert all(len(steps) == 4 and min(steps) > 0 for steps in rows.values())
    assert r["ceiling_ratio"] == pytest.approx(sum(rows["bare"]) / sum(rows["closed loop"]))
    text = tool.report(r)
    assert "closed loop" in text and "ceiling" in text
    with pytest.raises(SystemExit):
        tool.main(["--repeats", "0"])
    assert "expected > 0 and >= 1" in capsys.readouterr().err
