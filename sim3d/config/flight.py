"""The flight as it will be flown: a `Scenario` (the request: names and overrides) resolved
once, against its city, into a frozen `FlightConfig`.

Resolution is the one place where values meet: the controller preset is the scenario's, else
the one the city's default mission names (the paper's cities name "paper"), else "robust_room",
with the scenario's [controller] keys on top; the beams are mounted at the depression that
controller asks for (no steeper than its `depression_ground_min_m` allows at the mission's
altitude); the controller flies the sensor's gap angle and the mission's airspeed
and acceptance radius; the mission is the scenario's [mission] over the city's default. The
loop, the recorder, the summary and a sweep row read this, never the request, so no value is
overwritten after it is read, and `controller_preset` names the preset actually flown.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from sim3d.cities.mission import check_point_free
from sim3d.cities.model import City
from sim3d.config.scenario import (
    DEFAULT_CONTROLLER_PRESET,
    AircraftConfig,
    MissionConfig,
    RatesConfig,
    Scenario,
    WorldConfig,
    controller_of_preset,
)
from sim3d.controllers.config import GuidanceConfig
from sim3d.environment.wind import WindConfig
from sim3d.errors import MissionError
from sim3d.sensors.faults import FaultConfig
from sim3d.sensors.rangefinder_config import RangefinderConfig


@dataclass(frozen=True)
class Mission:
    """A mission with every value resolved (NED metres, radians, seconds)."""

    start_north_m: float
    start_east_m: float
    altitude_m: float
    heading_rad: float
    airspeed_mps: float
    waypoints_ne_m: np.ndarray  # (N, 2) north, east
    acceptance_radius_m: float
    time_limit_s: float

    @property
    def start_ned_m(self) -> np.ndarray:
        return np.array([self.start_north_m, self.start_east_m, -self.altitude_m])

    def straight_line_m(self) -> float:
        pts = np.vstack([[self.start_north_m, self.start_east_m], self.waypoints_ne_m])
        return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))


def resolve_mission(config: MissionConfig, city: City) -> Mission:
    """Fill the scenario's mission from the city's default and check every point is free."""
    default = city.mission

    def pick(name: str, default_name: str | None = None):
        value = getattr(config, name)
        if value is not None:
            return value
        if default is None:
            raise MissionError(
                f"mission.{name} is not set and city {city.name!r} has no default mission: "
                "give it in the scenario's [mission] table or on the command line"
            )
        return getattr(default, default_name or name)

    mission = Mission(
        start_north_m=float(pick("start_north_m")),
        start_east_m=float(pick("start_east_m")),
        altitude_m=float(pick("altitude_m")),
        heading_rad=math.radians(float(pick("heading_deg"))),
        airspeed_mps=float(pick("airspeed_mps")),
        waypoints_ne_m=np.array(pick("waypoints"), dtype=float).reshape(-1, 2),
        acceptance_radius_m=float(pick("acceptance_radius_m")),
        time_limit_s=0.0,
    )
    limit = config.time_limit_s
    if limit is None:
        limit = 3.0 * mission.straight_line_m() / mission.airspeed_mps + 60.0
    mission = dataclasses.replace(mission, time_limit_s=float(limit))
    check_point_free(city, mission.start_north_m, mission.start_east_m, mission.altitude_m, "start")
    for i, (north, east) in enumerate(mission.waypoints_ne_m):
        check_point_free(city, north, east, mission.altitude_m, f"waypoint {i}")
    return mission


@dataclass(frozen=True)
class FlightConfig:
    """Every value a flight uses, each in one place (units in the nested configs' fields)."""

    city: City
    controller_preset: str  # the preset flown: the scenario's, the city's, or the default
    mission: Mission
    aircraft: AircraftConfig
    sensor: RangefinderConfig  # mounted at controller.depression_deg
    controller: GuidanceConfig  # with the sensor's alpha, the mission's airspeed and radius
    rates: RatesConfig
    wind: WindConfig
    faults: FaultConfig
    world: WorldConfig


def beams_for_altitude(controller: GuidanceConfig, altitude_m: float) -> GuidanceConfig:
    """`controller` with its beams tilted no steeper than meets level ground
    `depression_ground_min_m` ahead at `altitude_m` (0: off). 25 degrees down meets the ground
    21 m ahead at 10 m, inside D_safe, and a ground return is no obstacle: a wall is seen only
    nearer than that (docs/where_users_fly.md, "Beams for a low flight")."""
    ground_m = controller.depression_ground_min_m
    if ground_m <= 0.0:
        return controller
    steepest_deg = math.degrees(math.atan2(altitude_m, ground_m))
    if controller.depression_deg <= steepest_deg:
        return controller
    return dataclasses.replace(controller, depression_deg=steepest_deg)


def resolve_flight(scenario: Scenario, city: City) -> FlightConfig:
    """`scenario` resolved against `city` (already generated). Raises the user's error (a bad
    mission point, an unknown controller preset) with one line."""
    mission = resolve_mission(scenario.mission, city)
    suggested = city.mission.controller_preset if city.mission else None
    if scenario.controller_preset is not None:
        # Built from the name, not read from `scenario.controller`: `Scenario(controller_preset=
        # "paper")`, made directly rather than through `override`, still holds the default's.
        preset = scenario.controller_preset
        controller = controller_of_preset(preset, scenario.controller_overrides, "scenario")
    elif suggested is not None:
        preset = suggested
        controller = controller_of_preset(
            suggested, scenario.controller_overrides, f"city {city.name}"
        )
    else:
        preset, controller = DEFAULT_CONTROLLER_PRESET, scenario.controller
    controller = beams_for_altitude(controller, mission.altitude_m)
    sensor = dataclasses.replace(scenario.sensor, depression_deg=controller.depression_deg)
    controller = dataclasses.replace(
        controller,
        alpha_deg=sensor.alpha_deg,
        airspeed_cmd_mps=mission.airspeed_mps,
        acceptance_radius_m=mission.acceptance_radius_m,
    )
    return FlightConfig(
        city=city,
        controller_preset=preset,
        mission=mission,
        aircraft=scenario.aircraft,
        sensor=sensor,
        controller=controller,
        rates=scenario.rates,
        wind=scenario.wind,
        faults=scenario.faults,
        world=scenario.world,
    )
