"""Eq. 8: atan2 bearing, wrapped heading error, heading PID, waypoint list."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sim3d.controllers.config import PIDConfig
from sim3d.controllers.waypoint import (
    HeadingAutopilot,
    WaypointList,
    bearing_rad,
    heading_error_rad,
    wrap_pi,
)

D = math.radians


@given(st.floats(-100.0, 100.0))
def test_wrap_pi_range_and_congruence(a):
    w = wrap_pi(a)
    assert -math.pi < w <= math.pi
    assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-9)
    assert math.isclose(math.sin(w), math.sin(a), abs_tol=1e-9)


def test_wrap_pi_edges():
    assert wrap_pi(math.pi) == math.pi
    assert wrap_pi(-math.pi) == math.pi
    assert wrap_pi(0.0) == 0.0


@pytest.mark.parametrize(
    ("bearing_deg", "heading_deg", "err_deg"),
    [(-179.0, 179.0, 2.0), (179.0, -179.0, -2.0), (90.0, -90.0, 180.0), (10.0, 350.0, 20.0)],
)
def test_heading_error_wraps_across_180(bearing_deg, heading_deg, err_deg):
    assert heading_error_rad(D(bearing_deg), D(heading_deg)) == pytest.approx(D(err_deg))


def test_bearing_quadrants_atan2_not_arctan():
    assert bearing_rad(0, 0, 10, 0) == pytest.approx(0.0)  # north
    assert bearing_rad(0, 0, 0, 10) == pytest.approx(D(90))  # east
    assert bearing_rad(0, 0, -10, -10) == pytest.approx(D(-135))  # south-west: arctan says 45
    assert bearing_rad(0, 0, -10, 0) == pytest.approx(math.pi)


def test_waypoint_list_advances_and_reports_done():
    wps = WaypointList([[100.0, 0.0], [100.0, 100.0]], radius_m=10.0)
    assert not wps.update(0.0, 0.0) and wps.current == (100.0, 0.0)
    assert wps.update(95.0, 3.0) and wps.index == 1 and not wps.done
    assert wps.update(100.0, 95.0) and wps.done and wps.current is None
    wps.reset()
    assert wps.index == 0


def test_waypoint_list_rejects_bad_shape():
    with pytest.raises(ValueError, match="waypoints_ne_m"):
        WaypointList([[1.0, 2.0, 3.0]], 10.0)


def test_heading_autopilot_direction_and_limit():
    ap = HeadingAutopilot(PIDConfig(kp=0.7, output_limit=1.0), bank_limit_rad=D(30))
    # waypoint a little to the east of north: roll right (positive), proportional
    assert ap.step((100.0, 10.0), 0.0, 0.0, 0.0, 0.02) == pytest.approx(0.7 * math.atan2(10, 100))
    ap.reset()
    assert ap.step((0.0, -100.0), 0.0, 0.0, 0.0, 0.02) == -D(30)  # due west: limited left
    assert ap.step(None, 0.0, 0.0, 0.0, 0.02) == 0.0  # mission done: wings level
