"""RerunRecorder: real short flights recorded, verified by `rerun rrd verify`, read back."""

from __future__ import annotations

import collections
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim3d.config.scenario import Scenario, override
from sim3d.errors import OutputError
from sim3d.frames import body_to_enu_quaternions, body_to_ned_matrix, ned_to_enu
from sim3d.loop import build_city, fly
from sim3d.outcome import Outcome
from sim3d.output.airframe import AIRFRAME_SCALE
from sim3d.output.rerun_recorder import RerunRecorder

FLIGHT_S = 8.0
TICKS = round(FLIGHT_S * 50)  # the default control rate
PULSES = round(FLIGHT_S * 500)  # the default pulse rate


def _rotate(q_xyzw: np.ndarray, v: np.ndarray) -> np.ndarray:
    """v rotated by the unit quaternion q (x, y, z, w): v + 2w (u x v) + 2 u x (u x v)."""
    u, w = q_xyzw[:3], q_xyzw[3]
    return v + 2.0 * w * np.cross(u, v) + 2.0 * np.cross(u, np.cross(u, v))


def _scenario(time_limit_s: float) -> Scenario:
    return override(Scenario(city="grid_a"), "mission.time_limit_s", time_limit_s, "test")


@pytest.fixture(scope="module")
def city():
    return build_city(Scenario(city="grid_a"))


@pytest.fixture(scope="module")
def recorded(tmp_path_factory, city):
    """One 8 s flight of grid_a's default mission, recorded."""
    path = tmp_path_factory.mktemp("rrd") / "flight.rrd"
    rec = RerunRecorder(path)
    try:
        flight = fly(_scenario(FLIGHT_S), recorder=rec, city=city)
    finally:
        rec.close()
    return path, flight


def _verify(path: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "rerun", "rrd", "verify", str(path)],
        capture_output=True,
        text=True,
        timeout=60,
    )


def _rows_by_entity(path: Path) -> dict[str, int]:
    """Rows on the sim_time timeline per entity; static entities count as -1."""
    from rerun.chunk import RrdReader

    rows: dict[str, int] = collections.defaultdict(int)
    for chunk in RrdReader(path).stream():
        if chunk.is_static:
            rows.setdefault(chunk.entity_path, -1)
        elif "sim_time" in chunk.timeline_names:
            rows[chunk.entity_path] = max(rows.get(chunk.entity_path, 0), 0) + chunk.num_rows
    return dict(rows)


def _texts(path: Path) -> list[str]:
    from rerun.chunk import RrdReader

    out = []
    for chunk in RrdReader(path).stream():
        if chunk.entity_path == "/log":
            batch = chunk.to_record_batch()
            for name in batch.schema.names:
                if name.endswith("TextLog:text"):
                    out.extend(t for row in batch.column(name).to_pylist() for t in row or [])
    return out


# --- attitude -------------------------------------------------------------------------------


def test_known_attitudes_pose_the_body_axes_in_enu():
    fwd, right, down = (1, 0, 0), (0, 1, 0), (0, 0, 1)  # body axes
    s30, c30 = math.sin(math.radians(30)), math.cos(math.radians(30))
    s10, c10 = math.sin(math.radians(10)), math.cos(math.radians(10))
    cases = [
        # heading east: nose east, right wing south, belly down
        ((0.0, 0.0, math.pi / 2), {fwd: (1, 0, 0), right: (0, -1, 0), down: (0, 0, -1)}),
        # heading north, 30 deg right wing down: the right wing points east and below level
        ((math.radians(30), 0.0, 0.0), {fwd: (0, 1, 0), right: (c30, 0, -s30)}),
        # heading north, 10 deg nose up
        ((0.0, math.radians(10), 0.0), {fwd: (0, c10, s10), right: (1, 0, 0)}),
        # heading west
        ((0.0, 0.0, -math.pi / 2), {fwd: (-1, 0, 0), right: (0, 1, 0)}),
    ]
    for rpy, expected in cases:
        q = body_to_enu_quaternions(np.array([rpy]))[0]
        for axis_body, axis_enu in expected.items():
            got = _rotate(q, np.array(axis_body, dtype=float))
            np.testing.assert_allclose(got, axis_enu, atol=1e-12, err_msg=str(rpy))


@settings(max_examples=200, deadline=None)
@given(
    st.floats(-math.pi, math.pi),
    st.floats(-math.pi / 2 + 1e-3, math.pi / 2 - 1e-3),
    st.floats(-math.pi, math.pi),
)
def test_quaternion_agrees_with_frames_for_any_attitude(roll, pitch, yaw):
    q = body_to_enu_quaternions(np.array([[roll, pitch, yaw]]))[0]
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12 and q[3] >= 0.0
    m_enu = np.array([ned_to_enu(c) for c in body_to_ned_matrix(roll, pitch, yaw).T]).T
    for axis in np.eye(3):
        np.testing.assert_allclose(_rotate(q, axis), m_enu @ axis, atol=1e-9)


# --- a recorded flight ----------------------------------------------------------------------


def test_recording_passes_rerun_verify(recorded):
    path, flight = recorded
    assert flight.result.outcome == Outcome.TIMEOUT  # 8 s is short of any waypoint
    done = _verify(path)
    assert done.returncode == 0, done.stderr
    assert "verified without error" in done.stdout + done.stderr


def test_recording_holds_the_scene_and_every_tick(recorded):
    path, _flight = recorded
    rows = _rows_by_entity(path)
    static = [
        "/world",
        "/world/city/buildings",
        "/world/city/clutter",
        "/world/city/walls",
        "/world/ground",
        "/world/mission/start",
        "/world/mission/waypoints",
        "/world/mission/acceptance",
        "/world/aircraft/airframe",
        "/world/aircraft/sensors/left",
        "/world/aircraft/sensors/right",
    ]
    for entity in static:
        assert rows.get(entity) == -1, entity
    per_tick = [
        "/world/aircraft",
        "/world/beams",
        "/world/beams/hits",
        "/plots/range/filtered",
        "/plots/horizontal_distance_m",
        "/plots/pid/input_m",
        "/plots/pid/output_deg",
        "/plots/roll_deg",
        "/plots/altitude_m",
        "/plots/airspeed_mps",
        "/plots/mode",
    ]
    for entity in per_tick:
        assert rows.get(entity) == TICKS, (entity, rows.get(entity))
    assert rows["/plots/clearance_m"] == TICKS // 5  # measured on every 5th tick
    assert rows["/plots/range/raw"] == PULSES  # every pulse's reading
    trail = sorted(e for e in rows if e.startswith("/world/trail/"))
    assert len(trail) == TICKS // 50  # one piece per flush (50 ticks)


def test_recording_values_match_the_flight(recorded):
    from rerun.chunk import RrdReader

    path, flight = recorded
    translations = []
    for chunk in RrdReader(path).stream():
        if chunk.entity_path == "/world/aircraft" and not chunk.is_static:
            col = chunk.to_record_batch().column("Transform3D:translation").to_pylist()
            translations.extend(row[0] for row in col)
    np.testing.assert_allclose(
        np.array(translations), ned_to_enu(flight.pos_ned_m), atol=1e-3
    )  # stored as float32


def test_the_horizontal_distance_plot_carries_the_d_safe_the_beams_were_held_to(recorded):
    """Per tick: left, right, D_safe; the default law's D_safe starts at the configured 50 m
    and follows the street, never below its 25 m floor."""
    from rerun.chunk import RrdReader

    path, _flight = recorded
    rows = []
    for chunk in RrdReader(path).stream():
        if chunk.entity_path == "/plots/horizontal_distance_m" and not chunk.is_static:
            rows += chunk.to_record_batch().column("Scalars:scalars").to_pylist()
    assert len(rows) == TICKS and all(len(r) == 3 for r in rows)
    assert rows[0][2] == 50.0 and all(25.0 <= r[2] <= 50.0 for r in rows)


def test_recording_holds_the_blueprint_and_the_outcome(recorded):
    from rerun.chunk import RrdReader

    path, _flight = recorded
    assert len(RrdReader(path).blueprints()) == 1
    texts = _texts(path)
    assert any(t.startswith("outcome: timeout after 8.0 s") for t in texts), texts[-3:]
    assert any(t.startswith("city grid_a") for t in texts)


def test_airframe_is_drawn_three_times_its_span():
    from sim3d.output.airframe import airframe_mesh_body

    positions, normals, colours = airframe_mesh_body()
    span_m = positions[:, 1].max() - positions[:, 1].min()
    assert span_m == pytest.approx(1.42 * AIRFRAME_SCALE, rel=0.01)
    assert positions[:, 2].min() < -0.2 * AIRFRAME_SCALE  # the fin stands up (-z body)
    assert len(positions) == len(normals) == len(colours)
    # The right wing (y > 0) is green, the left red.
    wing_tips = np.abs(positions[:, 1]) > 0.6 * AIRFRAME_SCALE
    right_green = colours[wing_tips & (positions[:, 1] > 0)]
    assert (right_green[:, 1] > right_green[:, 0]).all()


# --- interruptions and errors ---------------------------------------------------------------


def test_interrupted_flight_leaves_a_valid_file_and_no_temp(tmp_path, city):
    path = tmp_path / "stopped.rrd"
    rec = RerunRecorder(path)

    def stop_at_2_s(t_s, _goal_m, _limit_s):
        if t_s >= 2.0:
            raise KeyboardInterrupt

    try:
        flight = fly(_scenario(30.0), recorder=rec, progress=stop_at_2_s, city=city)
    finally:
        rec.close()
    assert flight.result.outcome == Outcome.INTERRUPTED
    assert _verify(path).returncode == 0
    assert [p.name for p in tmp_path.iterdir()] == ["stopped.rrd"]
    assert _rows_by_entity(path)["/world/aircraft"] == len(flight.time_s)


def test_crash_without_end_is_still_finalised_by_close(tmp_path, city):
    path = tmp_path / "crash.rrd"
    rec = RerunRecorder(path)

    def crash(t_s, _goal_m, _limit_s):
        if t_s >= 1.0:
            raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        try:
            fly(_scenario(30.0), recorder=rec, progress=crash, city=city)
        finally:
            rec.close()
    assert _verify(path).returncode == 0
    assert [p.name for p in tmp_path.iterdir()] == ["crash.rrd"]
    rec.close()  # twice is fine


def test_a_dropped_recorder_leaves_no_temp_file(tmp_path):
    import gc

    rec = RerunRecorder(tmp_path / "never.rrd")
    assert len(list(tmp_path.iterdir())) == 1  # the temporary file, hidden
    del rec
    gc.collect()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("where", ["missing folder", "folder is a file", "path is a folder"])
def test_unwritable_path_is_a_one_line_output_error(tmp_path, where):
    (tmp_path / "afile").write_text("x")
    (tmp_path / "adir").mkdir()
    path = {
        "missing folder": tmp_path / "nope" / "x.rrd",
        "folder is a file": tmp_path / "afile" / "x.rrd",
        "path is a folder": tmp_path / "adir",
    }[where]
    with pytest.raises(OutputError) as err:
        RerunRecorder(path)
    assert "\n" not in str(err.value) and str(path) in str(err.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir", "afile"]
    assert list((tmp_path / "adir").iterdir()) == []


def test_two_recorders_in_one_process_write_their_own_flights(tmp_path, city):
    a, b = RerunRecorder(tmp_path / "a.rrd"), RerunRecorder(tmp_path / "b.rrd")
    try:
        fa = fly(_scenario(1.0), recorder=a, city=city)
        fb = fly(_scenario(2.0), recorder=b, city=city)
    finally:
        a.close()
        b.close()
    assert _rows_by_entity(tmp_path / "a.rrd")["/world/aircraft"] == len(fa.time_s) == 50
    assert _rows_by_entity(tmp_path / "b.rrd")["/world/aircraft"] == len(fb.time_s) == 100


def test_a_recorder_needs_somewhere_to_send():
    with pytest.raises(ValueError, match="path, spawn=True or serve=True"):
        RerunRecorder()


# --- live: the web viewer -------------------------------------------------------------------


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _listening_addresses(port: int) -> set[str]:
    """Local IPv4 addresses (hex, as /proc/net/tcp writes them) listening on `port`."""
    out = set()
    for line in Path("/proc/net/tcp").read_text().splitlines()[1:]:
        local, state = line.split()[1], line.split()[3]
        ip, hex_port = local.split(":")
        if state == "0A" and int(hex_port, 16) == port:
            out.add(ip)
    return out


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="reads Linux's socket table")
def test_serve_binds_the_web_viewer_to_loopback_only_and_stops_at_close(tmp_path, city):
    grpc_port, web_port = _free_port(), _free_port()
    rec = RerunRecorder(tmp_path / "live.rrd", serve=True, grpc_port=grpc_port, web_port=web_port)
    try:
        assert rec.web_url == (
            f"http://127.0.0.1:{web_port}/?url=rerun+http://127.0.0.1:{grpc_port}/proxy"
        )
        loopback = "0100007F"  # 127.0.0.1
        assert _listening_addresses(web_port) == {loopback}
        assert _listening_addresses(grpc_port) == {loopback}
        fly(_scenario(1.0), recorder=rec, city=city)
        assert (tmp_path / "live.rrd").exists()  # the file is in place when the flight ends
        assert _listening_addresses(web_port) == {loopback}  # the viewer still serves
    finally:
        rec.close()
    # close() returns once the ports are closed (it waits on that, not on a sleep).
    assert _listening_addresses(web_port) == set()
    assert _listening_addresses(grpc_port) == set()
    assert _verify(tmp_path / "live.rrd").returncode == 0


def test_the_log_has_no_static_row_to_hide_its_timed_rows(tmp_path, city):
    """In Rerun a static row on an entity hides all its time-stamped rows: the first line was
    static and the log panel showed nothing. It is logged at t = 0 now, with the preset flown."""
    from rerun.chunk import RrdReader

    path = tmp_path / "log.rrd"
    rec = RerunRecorder(path)
    try:
        fly(_scenario(3.0), recorder=rec, city=city)
    finally:
        rec.close()
    log_chunks = [c for c in RrdReader(path).stream() if c.entity_path == "/log"]
    assert log_chunks and not any(c.is_static for c in log_chunks)
    texts = _texts(path)
    first = next(t for t in texts if t.startswith("city "))
    assert first.startswith("city grid_a") and "controller robust_room" in first
    assert any(t.startswith("outcome: timeout") for t in texts)
