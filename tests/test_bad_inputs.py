"""The bad-input catalogue: every way a user can get the input wrong, across the command line,
scenario files and city spec files. Each gets one line on stderr naming the bad value and what
was expected, the exit code of its class (sim3d.errors), no traceback, and no file written.

Run in-process through `sim3d.cli.main` (the same code path as the command, without a Python
start-up per case); tests/test_cli.py runs a few of the same as real subprocesses.
"""

from __future__ import annotations

import pytest

from sim3d.cli import main

USAGE, CONFIG, UNKNOWN, MISSION, OUTPUT, AIRCRAFT = 64, 65, 66, 67, 68, 69

# Files each case may use; the test checks they are all still there, unchanged, and alone.
_FILES: dict[str, bytes] = {
    "exists.rrd": b"keep me",
    "exists.glb": b"keep me too",
    "malformed.toml": b'city = "grid_a"\n[mission\naltitude_m = 30\n',
    "unknown_key.toml": b"[sensor]\nalpha = 40.0\n",
    "wrong_type.toml": b'[mission]\naltitude_m = "high"\n',
    "nan.toml": b"[sensor]\nnoise_std_m = nan\n",
    "binary.toml": b"\xff\xfe\x00\x01 not text",
    "unknown_city.toml": b'city = "paper_fig99"\n',
    "unknown_table.toml": b"[engine]\nthrust_n = 3\n",
    "gust_no_start.toml": b"[[wind.gusts]]\neast_mps = 3.0\n",
    "turbulent_kinematic.toml": b'[aircraft]\nfdm = "kinematic"\n[wind]\nturbulence = "light"\n',
    "bad_preset.toml": b'controller_preset = "fastest"\n',
    "preset_file_bad_base.toml": b'name = "mine"\nbase = "fastest"\n',
    "city_negative_block.toml": b'name = "neg"\n[grid]\nblock_m = -80.0\n',
    "city_absurd_size.toml": b'name = "huge"\n[grid]\nblocks_east = 100000\n',
    "city_unknown_key.toml": b'name = "typo"\n[grid]\nblocks_est = 6\n',
    "city_nan_height.toml": b'name = "nan"\n[buildings]\nheight_max_m = nan\n',
    "city_bad_layout.toml": b'name = "bad"\nlayout = "hexagonal"\n',
    "city_start_in_building.toml": (
        b'name = "walled"\nlayout = "explicit"\nextent_east_m = 200.0\nextent_north_m = 200.0\n'
        b"[[building]]\nfootprint_en_m = [[50, 50], [150, 50], [150, 150], [50, 150]]\n"
        b"height_m = 40.0\n[mission]\nstart_north_m = 100.0\nstart_east_m = 100.0\n"
        b"altitude_m = 30.0\nheading_deg = 0.0\nwaypoints = [[190.0, 190.0]]\n"
    ),
}
_EXPLICIT = (
    b'name = "e"\nlayout = "explicit"\nextent_east_m = 200.0\nextent_north_m = 200.0\n'
    + b"[[building]]\nfootprint_en_m = [[50, 50], [150, 50], [150, 150], [50, 150]]\n"
    + b"height_m = 40.0\n"
)
_FILES.update(
    {
        "city_empty.toml": b"",
        "city_partial_mission.toml": b'name = "p"\n[mission]\naltitude_m = 40.0\n',
        "city_grid_too_small.toml": b'name = "small"\nextent_east_m = 300.0\n',
        "city_grid_in_irregular.toml": (
            b'name = "i"\nlayout = "irregular"\nextent_east_m = 800.0\nextent_north_m = 800.0\n'
            b"[grid]\nblocks_east = 3\n"
        ),
        "city_buildings_in_explicit.toml": _EXPLICIT + b"[buildings]\nlot_m = 30.0\n",
        "city_clutter_spacing_in_explicit.toml": _EXPLICIT + b"[clutter]\nspacing_m = 30.0\n",
        "city_clutter_outside.toml": (
            _EXPLICIT
            + b'[[clutter_item]]\ntype = "tree"\neast_m = 300.0\nnorth_m = 20.0\nheight_m = 8.0\n'
        ),
        "city_clutter_in_building.toml": (
            _EXPLICIT
            + b'[[clutter_item]]\ntype = "sign"\neast_m = 100.0\nnorth_m = 149.8\nheight_m = 3.0\n'
        ),
        "city_waypoint_in_building.toml": (
            _EXPLICIT + b"[mission]\nstart_north_m = 10.0\nstart_east_m = 10.0\naltitude_m = 30.0\n"
            b"heading_deg = 0.0\nwaypoints = [[100.0, 100.0]]\n"
        ),
        "city_tiny_lots.toml": b'name = "tiny"\n[grid]\nblocks_east = 40\nblocks_north = 40\n'
        b"[buildings]\nlot_m = 2.0\n",
        "city_dense_clutter.toml": (
            b'name = "c"\nmargin_m = 0.0\n[grid]\nblocks_east = 200\nblocks_north = 200\n'
            b"block_m = 40.0\nstreet_m = 10.0\n[clutter]\nspacing_m = 5.0\n"
        ),
        "city_tall.toml": b'name = "tall"\n[buildings]\nheight_max_m = 1e9\n',
    }
)
_FLY = ("fly", "--mission.time_limit_s", "0.5")  # a case that wrongly flew would end at once

# (id, argv, exit code, what the one line must say)
CASES = [
    # --- the command line -----------------------------------------------------------------
    ("unknown-option", [*_FLY, "--no-such-option", "1"], USAGE, "unrecognized arguments"),
    ("seed-not-int", [*_FLY, "--seed", "abc"], USAGE, "--seed: invalid int value: 'abc'"),
    ("fdm-choice", [*_FLY, "--fdm", "xplane"], USAGE, "--fdm: invalid choice: 'xplane'"),
    (
        "fdm-conflict",
        [*_FLY, "--fdm", "kinematic", "--aircraft.fdm", "jsbsim"],
        CONFIG,
        "--fdm kinematic and --aircraft.fdm jsbsim: two flight models asked for",
    ),
    ("negative-seed", [*_FLY, "--seed", "-1"], CONFIG, "seed = -1: expected an integer >= 0"),
    ("nan-option", [*_FLY, "--sensor.pulse_rate_hz", "nan"], CONFIG, "= nan: expected a finite"),
    ("float-for-int", [*_FLY, "--sensor.divergence_rays", "2.5"], CONFIG, "= 2.5: expected an int"),
    ("negative-rate", [*_FLY, "--rates.fdm_hz", "-200"], CONFIG, "fdm_hz = -200.0: expected a"),
    ("zero-altitude", [*_FLY, "--mission.altitude_m", "0"], CONFIG, "altitude_m = 0.0: expected"),
    ("bad-turbulence", [*_FLY, "--wind.turbulence", "extreme"], CONFIG, "turbulence = 'extreme'"),
    ("bad-fault-rate", [*_FLY, "--faults.spike_rate", "2"], CONFIG, "spike_rate = 2.0: expected"),
    ("unknown-city", [*_FLY, "--city", "atlantis"], UNKNOWN, "city 'atlantis': no such preset"),
    ("unknown-aircraft", [*_FLY, "--aircraft.name", "cessna"], UNKNOWN, "aircraft 'cessna'"),
    ("unknown-controller", [*_FLY, "--controller_preset", "fastest"], UNKNOWN, "'fastest'"),
    ("missing-preset-file", [*_FLY, "--controller_preset", "no.toml"], UNKNOWN, "cannot read it"),
    (
        "preset-file-bad-base",
        [*_FLY, "--controller_preset", "preset_file_bad_base.toml"],
        CONFIG,
        "base = 'fastest': expected a built-in preset",
    ),
    ("sensor-tilt-elsewhere", [*_FLY, "--controller.depression_deg", "60"], CONFIG, "(-45, 45)"),
    (
        "room-without-street",
        [*_FLY, "--controller_preset", "robust_lead", "--controller.commit_min_room_m", "16"],
        CONFIG,
        "off unless d_safe_street_fraction > 0",
    ),
    (
        "upwind-without-crab",
        [*_FLY, "--controller_preset", "robust_3d", "--controller.commit_upwind_s", "2"],
        CONFIG,
        "0 unless track_sensing or track_navigation_shaped",
    ),
    (
        "start-in-building",
        [*_FLY, "--mission.start_north_m", "115.9", "--mission.start_east_m", "355.5"],
        MISSION,
        "start (north 115.9 m, east 355.5 m, altitude 30.0 m) is inside building",
    ),
    (
        "waypoint-off-map",
        [*_FLY, "--mission.waypoints", "[[1e6, 1e6]]"],
        MISSION,
        "waypoint 0 (north 1000000.0 m, east 1000000.0 m, altitude 30.0 m) is outside the map",
    ),
    ("too-slow", [*_FLY, "--mission.airspeed_mps", "2"], AIRCRAFT, "2.0 m/s is below what"),
    ("too-fast", [*_FLY, "--mission.airspeed_mps", "200"], AIRCRAFT, "200 m/s: expected below 80"),
    ("record-exists", [*_FLY, "--record", "exists.rrd"], OUTPUT, "exists.rrd already exists"),
    (
        "record-and-no-record",
        [*_FLY, "--record", "x.rrd", "--no-record"],
        CONFIG,
        "--record x.rrd and --no-record: a recording asked for and refused",
    ),
    (
        "city-plot-exists",
        ["city", "show", "grid_a", "--plot", "exists.rrd"],
        OUTPUT,
        "plot exists.rrd already exists: pass --force",
    ),
    (
        "city-export-exists",
        ["city", "export", "grid_a", "exists.glb"],
        OUTPUT,
        "export exists.glb already exists: pass --force",
    ),
    (
        "sweep-missions-cannot-be-drawn",
        ["sweep", "--runs", "2", "--workers", "1", "--out", "sw", "--distance-m", "5000"],
        MISSION,
        "no free start/goal pair 5000 m apart in 'grid_a' after 1000 tries: lower distance_m",
    ),
    ("sweep-negative-workers", ["sweep", "--out", "sw", "--workers", "-3"], CONFIG, "--workers -3"),
    (
        "sweep-out-under-proc",
        ["sweep", "--runs", "1", "--workers", "1", "--out", "/proc/sim3d_sweep"],
        OUTPUT,
        "--out /proc/sim3d_sweep: cannot create it",
    ),
    ("fly-plot-under-proc", [*_FLY, "--plot", "/proc/sim3d.png"], OUTPUT, "plot /proc/sim3d.png:"),
    (
        "sweep-resume-and-force",
        ["sweep", "--runs", "1", "--out", "sw", "--resume", "--force"],
        CONFIG,
        "--resume and --force: continue the sweep in --out, or start it again",
    ),
    (
        "sweep-dask-and-workers",
        ["sweep", "--runs", "1", "--out", "sw", "--dask", "tcp://127.0.0.1:1", "--workers", "2"],
        CONFIG,
        "--dask tcp://127.0.0.1:1 and --workers 2: the Dask cluster's workers fly",
    ),
    ("record-is-dir", [*_FLY, "--record", "."], OUTPUT, "recording . is a directory"),
    ("no-such-folder", [*_FLY, "--summary", "no/dir/s.json"], OUTPUT, "folder no/dir does not"),
    ("under-a-file", [*_FLY, "--plot", "exists.rrd/p.png"], OUTPUT, "folder exists.rrd does not"),
    # --- scenario files -------------------------------------------------------------------
    ("scenario-missing", [*_FLY, "--scenario", "none.toml"], CONFIG, "none.toml: no such file"),
    ("malformed-toml", [*_FLY, "--scenario", "malformed.toml"], CONFIG, "malformed TOML"),
    ("scenario-unknown-key", [*_FLY, "--scenario", "unknown_key.toml"], CONFIG, "alpha: unknown"),
    (
        "scenario-unknown-table",
        [*_FLY, "--scenario", "unknown_table.toml"],
        CONFIG,
        "engine: unknown key; expected one of",
    ),
    (
        "scenario-wrong-type",
        [*_FLY, "--scenario", "wrong_type.toml"],
        CONFIG,
        "mission.altitude_m = 'high': expected a number",
    ),
    ("scenario-nan", [*_FLY, "--scenario", "nan.toml"], CONFIG, "noise_std_m = nan: expected a"),
    ("scenario-binary", [*_FLY, "--scenario", "binary.toml"], CONFIG, "not a UTF-8 text file"),
    ("scenario-dir", [*_FLY, "--scenario", "."], CONFIG, ".: is a directory, expected a .toml"),
    ("scenario-city", [*_FLY, "--scenario", "unknown_city.toml"], UNKNOWN, "'paper_fig99'"),
    ("scenario-preset", [*_FLY, "--scenario", "bad_preset.toml"], UNKNOWN, "'fastest'"),
    (
        "gust-without-start",
        [*_FLY, "--scenario", "gust_no_start.toml"],
        CONFIG,
        "gust_no_start.toml: wind.gusts[0]: missing start_s",
    ),
    (
        "turbulence-kinematic",
        [*_FLY, "--scenario", "turbulent_kinematic.toml"],
        CONFIG,
        "wind.turbulence = 'light' with aircraft.fdm = 'kinematic': expected",
    ),
    # --- city spec files ------------------------------------------------------------------
    (
        "city-negative-size",
        [*_FLY, "--city", "city_negative_block.toml"],
        CONFIG,
        "grid.block_m = -80.0: expected > 0",
    ),
    (
        "city-absurd-size",
        ["city", "show", "city_absurd_size.toml"],
        CONFIG,
        "map size 12000080 x 800 m: expected at most 10000 m a side",
    ),
    (
        "city-unknown-key",
        ["city", "show", "city_unknown_key.toml"],
        CONFIG,
        "grid.blocks_est: unknown key; expected one of block_m, blocks_east",
    ),
    (
        "city-nan",
        [*_FLY, "--city", "city_nan_height.toml"],
        CONFIG,
        "buildings.height_max_m = nan: expected a finite number",
    ),
    ("city-layout", ["city", "show", "city_bad_layout.toml"], CONFIG, "layout = 'hexagonal'"),
    (
        "city-start-in-building",
        [*_FLY, "--city", "city_start_in_building.toml"],
        MISSION,
        "start (north 100.0 m, east 100.0 m, altitude 30.0 m) is inside building 0",
    ),
    (
        "city-empty-file",
        ["city", "show", "city_empty.toml"],
        CONFIG,
        "city_empty.toml: missing name",
    ),
    (
        "city-partial-mission",
        ["city", "show", "city_partial_mission.toml"],
        CONFIG,
        "mission: missing start_north_m, start_east_m, heading_deg, waypoints; [mission] needs",
    ),
    (
        "city-grid-bigger-than-map",
        ["city", "show", "city_grid_too_small.toml"],
        CONFIG,
        "extent_east_m = 300.0: the grid needs 680 m (6 blocks of 80 m, 5 streets of 40 m)",
    ),
    (
        "city-grid-table-in-irregular",
        ["city", "show", "city_grid_in_irregular.toml"],
        CONFIG,
        "grid.blocks_east: not used by layout = 'irregular' (it would be ignored)",
    ),
    (
        "city-buildings-table-in-explicit",
        ["city", "show", "city_buildings_in_explicit.toml"],
        CONFIG,
        "buildings.lot_m: not used by layout = 'explicit'",
    ),
    (
        "city-clutter-spacing-in-explicit",
        ["city", "show", "city_clutter_spacing_in_explicit.toml"],
        CONFIG,
        "clutter.spacing_m: not used by layout = 'explicit'",
    ),
    (
        "city-clutter-outside-map",
        ["city", "show", "city_clutter_outside.toml"],
        CONFIG,
        "clutter_item[0] (east 300 m, north 20 m): outside the map",
    ),
    (
        "city-clutter-in-building",
        ["city", "show", "city_clutter_in_building.toml"],
        CONFIG,
        "clutter_item[0] (east 100 m, north 149.8 m): inside or against building[0]",
    ),
    (
        "city-show-waypoint-in-building",
        ["city", "show", "city_waypoint_in_building.toml"],
        MISSION,
        "waypoint 0 (north 100.0 m, east 100.0 m, altitude 30.0 m) is inside building 0",
    ),
    (
        "city-millions-of-lots",
        ["city", "show", "city_tiny_lots.toml"],
        CONFIG,
        "buildings.lot_m = 2.0: about 2,560,000 lots in this city; expected at most 50,000",
    ),
    (
        "city-millions-of-clutter",
        ["city", "show", "city_dense_clutter.toml"],
        CONFIG,
        "clutter.spacing_m = 5.0: about 1,280,000 clutter slots along the kerbs",
    ),
    (
        "city-absurd-height",
        [*_FLY, "--city", "city_tall.toml"],
        CONFIG,
        "buildings.height_max_m = 1000000000.0: expected at most 1000 m",
    ),
    (
        "absurd-altitude",
        [*_FLY, "--mission.altitude_m", "50000"],
        AIRCRAFT,
        "mission.altitude_m = 50000: expected at most 3000 m above the ground",
    ),
    (
        "unbounded-time-limit",
        ["fly", "--mission.time_limit_s", "1e12"],
        CONFIG,
        "mission.time_limit_s = 1e+12: expected at most 14400 s",
    ),
    ("plot-not-png", [*_FLY, "--plot", "flight.txt"], OUTPUT, "plot flight.txt: expected a .png"),
    (
        "record-not-rrd",
        [*_FLY, "--record", "flight.png"],
        OUTPUT,
        "recording flight.png: expected a .rrd file name (it is written as RRD)",
    ),
    ("summary-not-json", [*_FLY, "--summary", "s.csv"], OUTPUT, "summary s.csv: expected a .json"),
    (
        "city-plot-not-png",
        ["city", "show", "grid_a", "--plot", "map.jpg"],
        OUTPUT,
        "plot map.jpg: expected a .png",
    ),
    (
        "rays-unbounded",
        [*_FLY, "--sensor.pulse_rate_hz", "1e9"],
        CONFIG,
        "5e+09 rays a second per beam, expected at most 200,000",
    ),
    ("city-export-format", ["city", "export", "grid_a", "m.xyz"], OUTPUT, "unknown mesh format"),
    # --- sweeps ---------------------------------------------------------------------------
    (
        "sweep-grid-key-on-irregular",
        ["sweep", "--city", "irregular", "--param", "street_m=20,30", "--out", "sw"],
        CONFIG,
        "setting street_m=20: grid.street_m: not used by layout = 'irregular'",
    ),
    ("sweep-no-runs", ["sweep", "--runs", "0", "--out", "sw"], CONFIG, "--runs 0: expected >= 1"),
    (
        "sweep-too-many-runs",
        ["sweep", "--runs", "100000000", "--param", "alpha_deg=30,40", "--out", "sw"],
        CONFIG,
        "--runs 100000000 x 2 settings = 200,000,000 missions: expected at most 1,000,000",
    ),
    (
        "sweep-city-mission-and-distance",
        ["sweep", "--mission", "city", "--distance-m", "300", "--out", "sw"],
        CONFIG,
        "--mission city and --distance-m: the city's own mission has its own start and goal",
    ),
    (
        "sweep-city-mission-and-keep-unreachable",
        ["sweep", "--mission", "city", "--keep-unreachable", "--out", "sw"],
        CONFIG,
        "--mission city and --keep-unreachable: the city's own mission has its own start",
    ),
    (
        "sweep-renamed-param",
        ["sweep", "--param", "controller.bank_limit_rad=0.5,0.6", "--out", "sw"],
        UNKNOWN,
        "bank_limit_rad was renamed; use bank_limit_deg",
    ),
    (
        "sweep-unknown-param",
        ["sweep", "--param", "nosuch=1,2", "--out", "sw"],
        UNKNOWN,
        "--param nosuch: unknown parameter",
    ),
    (
        "sweep-bad-value",
        ["sweep", "--param", "alpha_deg=30,-5", "--out", "sw"],
        CONFIG,
        "setting alpha_deg=-5: sensor.alpha_deg = -5.0: expected in (0, 180) degrees",
    ),
]


def test_the_catalogue_is_broad():
    assert len(CASES) >= 25
    assert len({c[0] for c in CASES}) == len(CASES)
    assert {c[2] for c in CASES} == {USAGE, CONFIG, UNKNOWN, MISSION, OUTPUT, AIRCRAFT}


@pytest.mark.parametrize(
    ("argv", "code", "message"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_bad_input_is_one_line_its_code_and_nothing_written(
    tmp_path, monkeypatch, capsys, argv, code, message
):
    for name, content in _FILES.items():
        (tmp_path / name).write_bytes(content)
    monkeypatch.chdir(tmp_path)
    try:
        rc = main(argv)
    except SystemExit as e:  # argparse's usage errors exit from inside the parser
        rc = e.code
    captured = capsys.readouterr()
    assert rc == code, captured.err
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sim3d: error: "), captured.err
    assert message in lines[0]
    assert "Traceback" not in captured.err and not captured.out
    # Nothing written, nothing half-written, nothing clobbered.
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(_FILES)
    for name, content in _FILES.items():
        assert (tmp_path / name).read_bytes() == content


def test_nothing_in_a_file_is_executed():
    """Specs and scenarios are TOML data (tomllib): the package has no eval, exec or pickle."""
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    banned = re.compile(r"\b(eval|exec)\(|\bimport (pickle|marshal|shelve)\b|yaml\.load\(")
    sources = [p for d in ("sim3d", "cities", "controllers") for p in (root / d).rglob("*.py")]
    assert len(sources) > 20
    offenders = [f"{p}:{i}" for p in sources for i, line in enumerate(p.read_text().splitlines())
                 if banned.search(line)]  # fmt: skip
    assert not offenders
