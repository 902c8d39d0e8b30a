"""The airframe and its JSBSim autopilot: loading, schema, step response and hold targets."""

from __future__ import annotations

import math
from pathlib import Path

import jsbsim
import numpy as np
import pytest

from sim3d import jsbsim_props as jp
from sim3d.errors import AircraftError, UnknownNameError
from sim3d.fdm import FlightStart, GeoReference, JSBSimFDM, aircraft_root, available_aircraft

SCHEMAS = Path(__file__).resolve().parents[2] / "shared" / "schemas" / "jsbsim"
ALTITUDE_M = 60.0


def _fly(airspeed_mps: float, roll_deg_at, duration_s: float, start_altitude_m=ALTITUDE_M):
    """Fly the roll schedule `roll_deg_at(t)` from a level start; return arrays of the state."""
    fdm = JSBSimFDM()
    fdm.reset(FlightStart(0.0, 0.0, start_altitude_m, 0.0, airspeed_mps))
    rows = []
    for i in range(round(duration_s / fdm.dt_s)):
        fdm.command(roll_rad=math.radians(roll_deg_at(i * fdm.dt_s)))
        fdm.step()
        s = fdm.state()
        rows.append((s.time_s, math.degrees(s.roll_rad), s.altitude_m, s.airspeed_mps))
    return np.array(rows)


def test_aircraft_is_shipped_in_the_package():
    assert "twinstar" in available_aircraft()
    assert (aircraft_root() / "twinstar" / "twinstar.xml").is_file()


def test_stock_jsbsim_loads_it_by_aircraft_path_alone():
    jsbsim.FGJSBBase().debug_lvl = 0
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.set_aircraft_path(str(aircraft_root()))
    assert fdm.load_model("twinstar")
    # The system file and both engines came from the aircraft's own folder.
    assert fdm.get_property_manager().hasNode("ap/roll-cmd-rad")
    assert fdm.get_propulsion().get_num_engines() == 2


def _schema(name: str):
    etree = pytest.importorskip("lxml.etree")
    if not (SCHEMAS / name).is_file():
        pytest.skip(f"JSBSim schemas not found at {SCHEMAS} (shared/ absent)")
    return etree, etree.XMLSchema(etree.parse(str(SCHEMAS / name)))


def test_aircraft_file_validates_against_jsbsim_xsd():
    etree, schema = _schema("JSBSim.xsd")
    doc = etree.parse(str(aircraft_root() / "twinstar" / "twinstar.xml"))
    assert schema.validate(doc), schema.error_log


@pytest.mark.parametrize(
    "system", sorted(p.name for p in (aircraft_root() / "twinstar" / "systems").glob("*.xml"))
)
def test_system_files_validate_against_jsbsim_system_xsd(system):
    etree, schema = _schema("JSBSimSystem.xsd")
    doc = etree.parse(str(aircraft_root() / "twinstar" / "systems" / system))
    assert schema.validate(doc), schema.error_log


def test_every_written_property_exists_in_the_model():
    fdm = JSBSimFDM()
    manager = fdm._fdm.get_property_manager()
    for prop in jp.WRITTEN:
        assert manager.hasNode(prop.name), prop.name


def test_catalog_refuses_a_model_without_the_autopilot_interface():
    class _NoAutopilot:
        def get_property_manager(self):
            class _M:
                def hasNode(self, name):  # noqa: N802 (JSBSim's spelling)
                    return not name.startswith("ap/")

            return _M()

    with pytest.raises(AircraftError, match="ap/roll-cmd-rad"):
        jp.BoundProperties(_NoAutopilot(), "bare")


def test_unknown_aircraft_is_a_clear_error():
    with pytest.raises(UnknownNameError, match=r"unknown aircraft 'cessna'.*twinstar"):
        JSBSimFDM("cessna")


@pytest.mark.parametrize(
    ("start", "match"),
    [
        (FlightStart(0, 0, -5.0, 0, 10.0), "under the ground"),
        (FlightStart(0, 0, 50.0, 0, 5.0), "below what 'twinstar' can fly"),
        (FlightStart(0, 0, float("nan"), 0, 10.0), "under the ground"),
    ],
)
def test_unflyable_start_is_refused(start, match):
    with pytest.raises(AircraftError, match=match):
        JSBSimFDM().reset(start)


def test_start_state_is_in_local_ned():
    fdm = JSBSimFDM()
    s = fdm.reset(FlightStart(120.0, -40.0, 55.0, math.radians(90.0), 10.0))
    np.testing.assert_allclose(s.pos_ned_m, [120.0, -40.0, -55.0], atol=0.01)
    assert s.time_s == 0.0
    assert math.isclose(s.yaw_rad, math.radians(90.0), abs_tol=1e-6)
    # Heading east at 10 m/s: velocity points east.
    np.testing.assert_allclose(s.vel_ned_mps[:2], [0.0, 10.0], atol=0.05)
    assert math.isclose(s.height_agl_m, 55.0, abs_tol=0.01)


def test_flying_north_moves_north_in_ned():
    fdm = JSBSimFDM()
    fdm.reset(FlightStart(0.0, 0.0, 60.0, 0.0, 10.0))
    fdm.step(round(5.0 / fdm.dt_s))
    s = fdm.state()
    assert 45.0 < s.pos_ned_m[0] < 55.0
    assert abs(s.pos_ned_m[1]) < 0.5


@pytest.mark.parametrize("north_m, east_m", [(0.0, 0.0), (1234.5, -987.6), (-3000.0, 4000.0)])
def test_geodetic_round_trip(north_m, east_m):
    ref = GeoReference()
    lat, lon = ref.to_geodetic(north_m, east_m)
    n, e = ref.to_local(lat, lon)
    assert math.isclose(n, north_m, abs_tol=1e-6)
    assert math.isclose(e, east_m, abs_tol=1e-6)


def test_ned_position_matches_jsbsims_own_distance_from_start():
    """Our tangent plane agrees with JSBSim's geodesy to centimetres over most of a kilometre."""
    fdm = JSBSimFDM()
    fdm.reset(FlightStart(0.0, 0.0, 60.0, math.radians(45.0), 13.0))
    fdm.step(round(60.0 / fdm.dt_s))
    s = fdm.state()
    jsbsim_distance_m = fdm.props.get(jp.DISTANCE_FROM_START)
    assert jsbsim_distance_m > 600.0
    assert abs(np.hypot(*s.pos_ned_m[:2]) - jsbsim_distance_m) < 0.1
    assert s.pos_ned_m[0] > 0 and s.pos_ned_m[1] > 0  # heading 045: north-east


@pytest.mark.parametrize("airspeed_mps", [10.0, 13.0])
def test_roll_step_settles_fast_without_much_overshoot(airspeed_mps):
    """30 deg step from level: within 3 deg in under 2 s, overshoot under 15 %."""
    log = _fly(airspeed_mps, lambda t: 30.0, 8.0)
    t, roll = log[:, 0], log[:, 1]
    outside = np.flatnonzero(np.abs(roll - 30.0) > 3.0)
    settle_s = t[outside[-1] + 1]
    overshoot = (roll.max() - 30.0) / 30.0
    assert settle_s < 2.0
    assert overshoot < 0.15


@pytest.mark.parametrize("airspeed_mps", [10.0, 13.0])
def test_altitude_and_airspeed_hold_through_turns_and_reversals(airspeed_mps):
    """Sustained 30 deg turns and roll reversals: altitude within 5 m, airspeed within 1.5 m/s."""

    def schedule(t):
        return [30.0, -30.0, 30.0, 0.0, -30.0][min(int(t // 12.0), 4)]

    log = _fly(airspeed_mps, schedule, 60.0)
    assert np.all(np.isfinite(log))
    assert np.abs(log[:, 2] - ALTITUDE_M).max() < 5.0
    assert np.abs(log[:, 3] - airspeed_mps).max() < 1.5


def test_no_stall_in_a_sustained_turn_at_paper_speed():
    fdm = JSBSimFDM()
    fdm.reset(FlightStart(0.0, 0.0, ALTITUDE_M, 0.0, 10.0))
    fdm.command(roll_rad=math.radians(30.0))
    alphas = []
    for _ in range(round(90.0 / fdm.dt_s)):
        fdm.step()
        alphas.append(fdm.state().alpha_rad)
    # The lift table peaks at alpha = 0.19 rad (twinstar.xml); stay well below it.
    assert max(alphas) < 0.15


def test_same_inputs_give_identical_trajectories():
    a = _fly(10.0, lambda t: 30.0 if t > 1.0 else 0.0, 10.0)
    b = _fly(10.0, lambda t: 30.0 if t > 1.0 else 0.0, 10.0)
    np.testing.assert_array_equal(a, b)


def test_step_before_reset_is_refused():
    with pytest.raises(AircraftError, match="before reset"):
        JSBSimFDM().step()
