"""The beam health monitor: dead and stuck beams are reported, a stuck beam is withheld, and
healthy beams fly exactly as without the monitor."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from sim3d.config.scenario import Scenario, override
from sim3d.controllers.guidance import GuidanceLaw
from sim3d.controllers.health import BeamHealthMonitor, BeamStatus, HealthConfig
from sim3d.controllers.laws import preset
from sim3d.loop import fly
from sim3d.output.recorder import MemoryRecorder

OK, DEAD, STUCK = BeamStatus.OK, BeamStatus.DEAD, BeamStatus.STUCK
PULSE_S = 0.002  # 500 Hz
TICK_PULSES = 10  # 50 Hz ticks


def _feed(monitor, left, right, t0_s: float, north_m: float = 0.0):
    """Feed pulse arrays left, right (one per pulse) in 50 Hz ticks; return statuses per tick
    and the tick times. The aircraft flies north at 10 m/s from `north_m`."""
    out, times = [], []
    n = len(left)
    for i in range(0, n, TICK_PULSES):
        t = [t0_s + (j + 1) * PULSE_S for j in range(i, min(i + TICK_PULSES, n))]
        cols = [list(left[i : i + TICK_PULSES]), list(right[i : i + TICK_PULSES])]
        out.append(monitor.update(t, cols, north_m + 10.0 * t[-1], 0.0, t[-1]))
        times.append(t[-1])
    return out, np.array(times)


def _noisy_wall(n: int, range_m: float, rng) -> np.ndarray:
    """What a healthy beam reports of a wall: noise 0.1 m, quantised to 0.2 m."""
    return np.rint((range_m + 0.1 * rng.standard_normal(n)) / 0.2) * 0.2


def test_dead_needs_silence_while_the_other_beam_returns_throughout():
    rng = np.random.default_rng(0)
    n = 6000  # 12 s
    wall = _noisy_wall(n, 30.0, rng)
    silent = np.full(n, np.nan)
    status, t = _feed(BeamHealthMonitor(HealthConfig(dead_after_s=5.0)), silent, wall, 0.0)
    first_dead = t[[s[0] is DEAD for s in status].index(True)]
    assert first_dead == pytest.approx(5.0, abs=0.021)
    assert all(s[1] is OK for s in status)
    # Open sky on both sides is no fault; nor is silence while the other beam has gaps.
    both_quiet, _ = _feed(BeamHealthMonitor(HealthConfig(dead_after_s=5.0)), silent, silent, 0.0)
    assert all(s == (OK, OK) for s in both_quiet)
    gappy = wall.copy()
    gappy[::1000] = np.nan
    gappy[1000:1100] = np.nan  # a 0.2 s gap every 2 s
    gappy[3000:3100] = np.nan
    gappy[5000:5100] = np.nan
    interrupted, _ = _feed(BeamHealthMonitor(HealthConfig(dead_after_s=5.0)), silent, gappy, 0.0)
    assert all(s[0] is OK for s in interrupted)


def test_a_dead_beam_recovers_with_its_next_return():
    monitor = BeamHealthMonitor(HealthConfig(dead_after_s=1.0))
    wall = np.full(1000, 30.0) + np.arange(1000) * 0.001  # changing: never stuck
    _feed(monitor, np.full(1000, np.nan), wall, 0.0)
    assert monitor.status == (DEAD, OK)
    status, _ = _feed(monitor, np.r_[25.0, np.full(9, np.nan)], wall[:10], 2.0)
    assert status[-1] == (OK, OK)


def test_stuck_needs_identical_readings_while_moving_and_clears_on_change():
    rng = np.random.default_rng(1)
    wall = _noisy_wall(1000, 40.0, rng)
    stuck = np.full(1000, 12.4)
    status, t = _feed(BeamHealthMonitor(HealthConfig()), stuck, wall, 0.0)
    first = t[[s[0] is STUCK for s in status].index(True)]
    assert first == pytest.approx(250 * PULSE_S, abs=0.021)  # 250 pulses, 5 m flown
    assert all(s[1] is OK for s in status)
    # Standing still, an unchanging reading is no fault (a hovering sensor on a bench).
    monitor = BeamHealthMonitor(HealthConfig())
    for i in range(100):
        t = [i * 0.02 + (j + 1) * PULSE_S for j in range(10)]
        monitor.update(t, [[12.4] * 10, [40.0] * 10], 0.0, 0.0, t[-1])
    assert monitor.status == (OK, OK)
    # The stuck flag clears when the reading changes.
    monitor = BeamHealthMonitor(HealthConfig())
    _feed(monitor, stuck, wall, 0.0)
    status, _ = _feed(monitor, np.r_[12.6, np.full(9, 12.8)], wall[:10], 2.0)
    assert status[-1] == (OK, OK)


def test_a_healthy_noisy_beam_is_never_flagged():
    rng = np.random.default_rng(2)
    n = 50_000  # 100 s of a wall at constant range, the worst case for "stuck"
    status, _ = _feed(
        BeamHealthMonitor(HealthConfig()), _noisy_wall(n, 20.0, rng), _noisy_wall(n, 20.0, rng), 0
    )
    assert all(s == (OK, OK) for s in status)


def test_the_law_withholds_a_stuck_beam_and_flies_on_the_other():
    """A left beam stuck at 10 m (a phantom wall inside D_safe): the left PID acts until the
    monitor flags it, then the reading is withheld and the PID falls silent."""
    law = GuidanceLaw(preset("robust"), [[1000.0, 0.0]])
    pids, statuses = [], []
    for i in range(150):  # 3 s
        t = i * 0.02 + (np.arange(10) + 1) * PULSE_S
        ranges = np.column_stack([np.full(10, 10.0), np.full(10, np.nan)])
        out = law.step(t, ranges, 0.0, 0.0, [10.0 * t[-1], 0.0, -30.0], 0.0, 30.0, 0.02)
        pids.append(out.left.pid_output_rad)
        statuses.append(out.left.status)
    first_stuck = statuses.index(STUCK)
    assert 10 < first_stuck < 30  # 250 pulses = 25 ticks
    assert any(p != 0.0 for p in pids[:first_stuck])  # the phantom acted at first ...
    assert all(p == 0.0 for p in pids[first_stuck + 10 :])  # ... and is gone 0.2 s after
    assert all(s is STUCK for s in statuses[first_stuck:])


def _trajectory(flight):
    return [flight.time_s, flight.pos_ned_m, flight.rpy_rad, flight.roll_cmd_rad, flight.mode]


@pytest.mark.parametrize(
    "keys",
    [
        {},
        {"aircraft.fdm": "kinematic", "city": "paper_fig7"},
        {"controller_preset": "paper", "city": "paper_fig9", "sensor.dropout_rate": 0.3},
    ],
)
def test_healthy_flights_are_bit_identical_with_the_monitor_on_or_off(keys):
    s = override(Scenario(), "mission.time_limit_s", 25.0, "test")
    for k, v in keys.items():
        s = override(s, k, v, "test")
    off = override(s, "controller.health.enabled", False, "test")
    rec = MemoryRecorder()
    on_flight, off_flight = fly(s, recorder=rec), fly(off)
    for a, b in zip(_trajectory(on_flight), _trajectory(off_flight), strict=True):
        np.testing.assert_array_equal(a, b)
    # STUCK, the one flag that acts, is never raised on a healthy beam. (DEAD may be: paper_fig9
    # flies 10 s beside a wall with open space on the other side, which ranges cannot tell from
    # a dead device; it is a report only, as the identical trajectories show.)
    assert not any(STUCK in (o.left.status, o.right.status) for o in rec.outputs)


def test_a_fault_in_flight_is_reported_and_the_flight_goes_on():
    s = override(Scenario(), "mission.time_limit_s", 8.0, "test")
    s = override(s, "faults.right.stuck_at_s", 2.0, "test")
    rec = MemoryRecorder()
    flight = fly(s, recorder=rec)
    flagged = [
        st.time_s for st, o in zip(rec.states, rec.outputs, strict=True) if o.right.status is STUCK
    ]
    assert flagged and 2.0 < flagged[0] < 2.0 + 0.6
    # The flight goes on, one-eyed: a stuck right beam's readings are withheld, and on the
    # README mission a collision ends it (robust_room, robust_canyon and robust_waypoint at
    # 7.0 s, robust_track at 8.7 s) or the time limit does; never the fault itself.
    assert flight.result.outcome.value in ("timeout", "collision")
    assert flight.result.metrics.time_s > flagged[0] + 3.0
    assert all(o.left.status is OK for o in rec.outputs)


def test_health_config_rejects_nonsense():
    for field, value in [("dead_after_s", 0.0), ("stuck_pulses", 1), ("stuck_min_travel_m", -1.0)]:
        with pytest.raises(ValueError, match=field):
            dataclasses.replace(HealthConfig(), **{field: value})


def test_the_recording_shows_the_fault(tmp_path):
    from rerun.chunk import RrdReader

    from sim3d.output.rerun_recorder import RerunRecorder

    s = override(Scenario(), "mission.time_limit_s", 4.0, "test")
    s = override(s, "faults.right.stuck_at_s", 1.0, "test")
    path = tmp_path / "stuck.rrd"
    recorder = RerunRecorder(path=path)
    try:
        fly(s, recorder=recorder)
    finally:
        recorder.close()
    texts, status_rows = [], 0
    for chunk in RrdReader(path).stream():
        if chunk.entity_path == "/log":
            batch = chunk.to_record_batch()
            for name in batch.schema.names:
                if name.endswith("TextLog:text"):
                    texts.extend(t for row in batch.column(name).to_pylist() for t in row or [])
        elif chunk.entity_path == "/plots/beam_status" and not chunk.is_static:
            status_rows += chunk.num_rows
    assert "beam right: stuck (health monitor)" in texts
    assert status_rows >= 150  # a status per tick: 4 s at 50 Hz
