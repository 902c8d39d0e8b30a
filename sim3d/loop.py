"""The closed loop: the one module that wires the stages and owns the rates.

One control tick, in the data-flow order of the paper's Fig. 4 (docs/architecture.md)::

    flight model  ->  poses at each pulse  ->  rays  ->  world hits  ->  range scan
    range scan + attitude  ->  guidance law  ->  roll command  ->  flight model's autopilot
    every tick  ->  outcome checks, metrics, recorder (which only receives)

Three clocks on one simulated time line: the flight model steps at `rates.fdm_hz`, the flight
software ticks at `rates.control_hz` (an integer number of flight-model steps), and the
rangefinders pulse at `sensor.pulse_rate_hz` on their own grid; a pulse between two flight-model
steps sees the pose interpolated between them.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
from collections.abc import Callable, Iterator

import numpy as np

from sim3d import kernels
from sim3d.cities.generate import generate_city
from sim3d.cities.model import City, ObstacleKind
from sim3d.cities.registry import resolve_city_spec
from sim3d.config.flight import FlightConfig, Mission, resolve_flight
from sim3d.config.scenario import Scenario
from sim3d.controllers.guidance import GuidanceLaw, GuidanceOutput
from sim3d.controllers.logic import LogicMode
from sim3d.environment.wind import WindConfig, check_wind_backend, wind_driver
from sim3d.environment.world import World
from sim3d.errors import AircraftError
from sim3d.outcome import Flight, MissionMetrics, MissionResult, Outcome
from sim3d.output.recorder import NullRecorder, Recorder
from sim3d.sensors.faults import fault_injector
from sim3d.sensors.pan_mount import PanMount
from sim3d.sensors.rangefinder import Rangefinders, RangeScan
from sim3d.state import AircraftState, StateSample
from sim3d.vehicle.model import FlightModel, FlightStart

# A state is "absurd" (diverged) outside these bounds even if finite.
_MAX_ABS_ROLL_RAD = math.radians(89.0)
_MAX_AIRSPEED_MPS = 80.0
# The airframe (docs/aircraft.md) is a low-level MAV: at 6 km it no longer holds its altitude at
# 10 m/s (thin air; it sank 56 m in 40 s), at 50 km the model diverges. 3 km leaves it margin.
_MAX_ALTITUDE_M = 3_000.0
_MIN_AIRSPEED_MPS = 1.0
_CLEARANCE_SEARCH_M = 100.0

ProgressFn = Callable[[float, float, float], None]  # (sim time s, goal distance m, limit s)


MODES = tuple(LogicMode)
_MODE_INDEX = {m: i for i, m in enumerate(MODES)}


def seed_streams(root_seed: int) -> dict[str, np.random.Generator]:
    """The run's named random streams, split from one root seed (the city uses the root)."""
    names = ("sensor", "wind", "faults")
    children = np.random.SeedSequence(root_seed).spawn(len(names))
    return {name: np.random.default_rng(s) for name, s in zip(names, children, strict=True)}


def build_city(scenario: Scenario) -> City:
    spec, _source = resolve_city_spec(scenario.city)
    return generate_city(spec, scenario.seed)


def make_fdm(config: Scenario | FlightConfig) -> FlightModel:
    """The flight model the configuration names: JSBSim, or the paper's kinematic model
    (eq. 7), stepping at its rates.fdm_hz."""
    dt_s = 1.0 / config.rates.fdm_hz
    if config.aircraft.fdm == "kinematic":
        from sim3d.vehicle.kinematic import KinematicFDM

        return KinematicFDM(dt_s=dt_s)
    from sim3d.vehicle.jsbsim import JSBSimFDM

    return JSBSimFDM(config.aircraft.name, dt_s=dt_s)


def check_flyable(scenario: Scenario, city: City) -> FlightConfig:
    """Resolve the flight and raise the user's error now (bad mission point, unknown aircraft
    or controller preset, a start the aircraft cannot fly), so a command can refuse before it
    creates any output; the resolved configuration, if all is well."""
    config = resolve_flight(scenario, city)
    check_wind_backend(config.wind, config.aircraft.fdm)
    mission = config.mission
    if not mission.airspeed_mps < _MAX_AIRSPEED_MPS:
        raise AircraftError(
            f"start airspeed {mission.airspeed_mps:g} m/s: expected below "
            f"{_MAX_AIRSPEED_MPS:g} m/s (faster counts as a diverged flight)"
        )
    if not mission.altitude_m <= _MAX_ALTITUDE_M:
        raise AircraftError(
            f"mission.altitude_m = {mission.altitude_m:g}: expected at most {_MAX_ALTITUDE_M:g} m "
            "above the ground (the MAV cannot hold its altitude in the thin air above)"
        )
    # The flight model's own checks (unknown aircraft, too slow to fly, under the ground): a
    # model load and its spin-up, some 30 ms, so a command refuses before it writes anything.
    make_fdm(config).reset(_flight_start(mission, config.wind))
    return config


def _flight_start(m: Mission, wind: WindConfig) -> FlightStart:
    """The mission's start, in the air mass that moves at t = 0 (gusts start later)."""
    wind_n, wind_e, _ = wind.wind_ned_mps(0.0)
    return FlightStart(
        m.start_north_m, m.start_east_m, m.altitude_m, m.heading_rad, m.airspeed_mps,
        wind_north_mps=float(wind_n), wind_east_mps=float(wind_e),
    )  # fmt: skip


def fly(
    scenario: Scenario,
    recorder: Recorder | None = None,
    progress: ProgressFn | None = None,
    city: City | None = None,
    fdm: FlightModel | None = None,
) -> Flight:
    """Fly one mission of `scenario` to its end. Deterministic: same scenario, same flight.

    `city` (already generated) and `fdm` (any `sim3d.vehicle.model.FlightModel`) may be passed
    in; by default both are built from the scenario.
    """
    with open_loop(scenario, recorder, city, fdm) as loop:
        return loop.run(progress)


@contextlib.contextmanager
def open_loop(
    scenario: Scenario,
    recorder: Recorder | None = None,
    city: City | None = None,
    fdm: FlightModel | None = None,
) -> Iterator[ClosedLoop]:
    """A flight of `scenario` wired and started, to step tick by tick (`ClosedLoop`): what
    `fly` runs to the end, and what a learning environment (sim3d.envs) steps with its own
    roll commands. The world is released when the block ends."""
    recorder = recorder or NullRecorder()
    config = resolve_flight(scenario, city or build_city(scenario))  # every value, once
    streams = seed_streams(config.city.seed)
    fdm = fdm or make_fdm(config)
    sensor = Rangefinders(config.sensor, streams["sensor"])
    law = GuidanceLaw(config.controller, config.mission.waypoints_ne_m)
    # Wind and faults: None unless configured, so a calm, fault-free flight is the same as ever.
    wind = wind_driver(config.wind, fdm, streams["wind"])
    faults = fault_injector(config.faults, config.sensor, streams["faults"])
    with World.from_city(config.city, config.world.ray_engine) as world:
        loop = ClosedLoop(config, fdm, sensor, law, world, recorder, wind, faults)
        loop.start()
        yield loop


class ClosedLoop:
    """One flight's wiring: the stages, built by `open_loop`, stepped in data-flow order.

    `run` flies to the end with the law's own commands. Stepping by hand: `tick()` runs one
    control period (flight model, sensors, the law, the outcome checks) and returns the law's
    output; `apply(roll_rad)` commands a roll for the next period (the law's, or any other) and
    logs the tick; `ended` says the flight is over (`outcome`), `time_up` that its time limit
    has come; `finish()` gives the `Flight`.
    """

    def __init__(self, config, fdm, sensor, law, world, recorder, wind=None, faults=None):
        self.config, self.city, self.mission = config, config.city, config.mission
        self.fdm, self.sensor, self.law, self.world = fdm, sensor, law, world
        self.mount = PanMount(
            math.radians(config.sensor.pan_limit_deg), math.radians(config.sensor.pan_rate_dps)
        )  # the beams' pan servo: at 0 (body-fixed) unless the law commands it
        self.recorder: Recorder = recorder
        self.wind = wind  # sim3d.environment.wind.WindDriver, or None in calm air
        self.faults = faults  # sim3d.sensors.faults.FaultInjector, or None without faults
        self.steps_per_tick = config.rates.fdm_steps_per_tick
        self.tick_s = self.steps_per_tick * fdm.dt_s
        self.radius_m = config.aircraft.collision_radius_m
        # The recorder's clearance plot: exact to this distance, on every plot_every-th tick.
        self.plot_clearance_m = max(recorder.clearance_range_m, self.radius_m)
        self.plot_every = max(int(recorder.clearance_every_ticks), 1)

    def start(self) -> None:
        m = self.mission
        self.state = self.fdm.reset(_flight_start(m, self.config.wind))
        self.mount.reset(self.state.time_s)
        self.fdm.set_bank_limit(self.law.config.roll_limit_rad)
        if self.wind is not None:
            self.wind.start()
        self.recorder.begin(self.config, self.sensor)
        self._sample = self.fdm.sample()  # the pose the first tick's path starts from
        self._log = _TrajectoryLog()
        self._mode_ticks = dict.fromkeys(MODES, 0)
        self._path_m, self._min_clearance_m = 0.0, math.inf
        self._max_roll, self._min_alt = 0.0, math.inf
        self.outcome, self.touched = Outcome.TIMEOUT, ObstacleKind.NONE
        self.ended = False
        self._goal = m.waypoints_ne_m[-1]
        self._pending: tuple | None = None  # the last tick's (scan, law output, clearance)
        self._ticks_to_plot = 0  # ticks until the recorder's next clearance sample

    @property
    def time_up(self) -> bool:
        return self.state.time_s >= self.mission.time_limit_s - 1e-9

    def run(self, progress: ProgressFn | None = None) -> Flight:
        """Fly to the end with the law's commands (`fly`)."""
        try:
            while not self.time_up:
                out = self.tick()
                if out is not None:
                    self.apply(out.roll_cmd_rad)
                if self.ended:
                    break
                if progress is not None:
                    progress(self.state.time_s, self.goal_distance_m, self.mission.time_limit_s)
        except KeyboardInterrupt:
            self.outcome, self.ended = Outcome.INTERRUPTED, True
        return self.finish()

    def tick(self) -> GuidanceOutput | None:
        """One control period: the flight model's steps, every pulse since the last tick, the
        law, and the outcome (contact, goal). The law's output; None if the flight diverged."""
        n, fdm, state = self.steps_per_tick, self.fdm, self.state
        # 1. Flight model: one control period of steps, sampling each pose for the pulses; a
        # full state is made only of the samples used (the last, or where a contact was).
        if self.wind is not None:
            self.wind.update(state.time_s)  # gusts
        samples = [self._sample]
        for _ in range(n):
            fdm.step()
            samples.append(fdm.sample())
        self._sample = samples[-1]
        self.state = state = fdm.state_of(self._sample)
        poses = _poses(samples)
        positions = poses[:, 1:4]
        if not _plausible(state):
            self.outcome, self.ended = Outcome.DIVERGED, True
            return None
        # 2. Sensors: every pulse since the last tick, in one batch of rays, posed with the
        # pan mount's angle at each pulse.
        self.mount.advance(state.time_s)
        scan = self._scan(poses)
        roll_rad, pitch_rad = state.roll_rad, state.pitch_rad
        if self.faults is not None:  # what faulty devices tell the flight software
            scan = self.faults.apply(scan)
            roll_rad, pitch_rad = self.faults.attitude(roll_rad, pitch_rad)
        # 3. Flight software: the guidance law's roll command.
        out = self.law.step(
            scan.time_s,
            scan.range_m,
            roll_rad,
            pitch_rad,
            state.pos_ned_m,
            state.yaw_rad,
            state.height_agl_m,
            self.tick_s,
            state.vel_ned_mps,  # the GPS velocity (track navigation and sensing)
            self.mount.angle_rad,  # the pan servo's position feedback
        )
        self.mount.command(out.pan_cmd_rad)
        # 4. Outcome and metrics. One sweep of the aircraft's sphere along the tick's path
        # serves the collision test (nothing tunnels between physics steps, at any rate), the
        # clearance metric and the recorder. Its search radius shrinks with the flight's
        # minimum clearance so far (the query's cost grows with it), never below what the
        # recorder plots on the ticks it samples.
        plotted = self._ticks_to_plot == 0
        self._ticks_to_plot = (self._ticks_to_plot - 1) % self.plot_every
        search_m = min(self._min_clearance_m, _CLEARANCE_SEARCH_M)
        search_m = max(search_m, self.plot_clearance_m) if plotted else search_m
        swept = self.world.sweep_sphere(positions, self.radius_m, search_m)
        clearance, end = swept.clearance_m, n
        if swept.contact is not ObstacleKind.NONE:
            # The flight ends where it touched, not at the tick's end beyond it.
            end = swept.contact_segment
            self.state = state = fdm.state_of(samples[end])
            clearance, _ = self.world.nearest_obstacle(state.pos_ned_m, search_m)
            self.touched = swept.contact
            self.outcome = (
                Outcome.GROUND if self.touched is ObstacleKind.GROUND else Outcome.COLLISION
            )
            self.ended = True
        elif out.mission_complete:
            self.outcome, self.ended = Outcome.REACHED, True
        self.clearance_m = clearance  # this tick's distance to the nearest obstacle
        self._min_clearance_m = min(self._min_clearance_m, clearance)
        self._path_m += float(np.linalg.norm(positions[end] - positions[0]))
        self._mode_ticks[out.mode] += 1
        self._max_roll = max(self._max_roll, abs(state.roll_rad))
        self._min_alt = min(self._min_alt, state.altitude_m)
        # The recorder's sample: exact to its range on its ticks, and at a contact (near 0).
        sampled = plotted or self.touched is not ObstacleKind.NONE
        self._pending = (scan, out, clearance if sampled else math.nan)
        return out

    def apply(self, roll_rad: float) -> None:
        """Command `roll_rad` (limited by the autopilot's bank limit) for the next control
        period, and log the last tick with it (trajectory and recorder)."""
        scan, out, clearance = self._pending
        self._pending = None
        self.fdm.command(roll_rad=roll_rad)
        if roll_rad != out.roll_cmd_rad:  # another policy flew this tick: log what it did
            out = dataclasses.replace(out, roll_cmd_rad=float(roll_rad))
        self._log.append(self.state, roll_rad, _MODE_INDEX[out.mode])
        self.recorder.tick(self.state, scan, out, clearance)

    @property
    def goal_distance_m(self) -> float:
        return _goal_distance(self.state, self._goal)

    def finish(self) -> Flight:
        """The flight as it stands (the end, or an interrupted run): metrics, recorder end."""
        if self._pending is not None:  # a tick never commanded (stepped by hand): log it
            self.apply(self._pending[1].roll_cmd_rad)
        m, state = self.mission, self.state
        metrics = MissionMetrics(
            time_s=float(state.time_s),
            path_length_m=self._path_m,
            straight_line_m=m.straight_line_m(),
            min_clearance_m=float(self._min_clearance_m),
            goal_distance_m=self.goal_distance_m,
            waypoints_reached=int(self.law.waypoints.index),
            mode_time_s={
                mode.name.lower(): c * self.tick_s for mode, c in self._mode_ticks.items()
            },
            max_roll_deg=math.degrees(self._max_roll),
            min_altitude_m=float(self._min_alt),
            collided_with=self.touched.name.lower(),
        )
        result = MissionResult(
            self.outcome,
            metrics,
            self.city.name,
            self.city.seed,
            controller_preset=self.config.controller_preset,
            flight_model=self.config.aircraft.fdm,
        )
        self.recorder.end(result)
        return Flight(result=result, **self._log.arrays(), city=self.city, mission=m)

    def _scan(self, poses: np.ndarray) -> RangeScan:
        times = poses[:, 0]
        pulse_t = self.sensor.pulse_times(times[0], times[-1])
        if kernels.KERNELS is not None:
            pose = kernels.interp_poses(pulse_t, poses)
        else:
            pose = np.empty((len(pulse_t), 6))  # north, east, down, roll, pitch, yaw at each pulse
            for j in range(6):
                pose[:, j] = np.interp(pulse_t, times, poses[:, 1 + j])
        pan = self.mount.angles_at(pulse_t) if self.mount.moving else None
        rays = self.sensor.rays_at_poses(pulse_t, pose, pan)
        # No containment test: the mount is in free air until the loop detects a collision.
        max_range_m = self.sensor.config.max_range_m
        hits = self.world.cast_rays(rays.origins_ned_m, rays.directions_ned, max_range_m, False)
        return self.sensor.measure(rays, hits)


class _TrajectoryLog:
    """The flight's per-tick trajectory in one growing float64 block (80 bytes a tick: a long
    patrol keeps its whole track without a Python object per sample)."""

    _COLUMNS = 10  # t, north, east, down, roll, pitch, yaw, roll command, mode, airspeed

    def __init__(self, capacity: int = 4096) -> None:
        self._rows = np.empty((capacity, self._COLUMNS))
        self._n = 0

    def append(self, state: AircraftState, roll_cmd_rad: float, mode_index: int) -> None:
        if self._n == len(self._rows):
            # Grow by doubling; only the filled rows are copied, so the new block's tail stays
            # untouched (not resident) until it is written.
            grown = np.empty((2 * len(self._rows), self._COLUMNS))
            grown[: self._n] = self._rows
            self._rows = grown
        p = state.pos_ned_m
        self._rows[self._n] = (
            state.time_s, p[0], p[1], p[2], state.roll_rad, state.pitch_rad, state.yaw_rad,
            roll_cmd_rad, mode_index, state.airspeed_mps,
        )  # fmt: skip
        self._n += 1

    def arrays(self) -> dict[str, np.ndarray]:
        r = self._rows[: self._n]
        return {
            "time_s": r[:, 0].copy(),
            "pos_ned_m": r[:, 1:4].copy(),
            "rpy_rad": r[:, 4:7].copy(),
            "roll_cmd_rad": r[:, 7].copy(),
            "mode": r[:, 8].astype(int),
            "airspeed_mps": r[:, 9].copy(),
        }


def _poses(samples: list[StateSample]) -> np.ndarray:
    """(K, 7) time, north, east, down, roll, pitch, yaw of a tick's samples, the yaw unwrapped
    so that interpolation between 359 and 1 degrees goes the short way."""
    poses = np.array([s[:7] for s in samples])  # time, north, east, down, roll, pitch, yaw
    yaw = poses[0, 6]
    for i in range(1, len(samples)):
        yaw += math.remainder(samples[i].yaw_rad - yaw, 2.0 * math.pi)
        poses[i, 6] = yaw
    return poses


def _plausible(state: AircraftState) -> bool:
    return (
        state.is_finite()
        and abs(state.roll_rad) < _MAX_ABS_ROLL_RAD
        and _MIN_AIRSPEED_MPS < state.airspeed_mps < _MAX_AIRSPEED_MPS
    )


def _goal_distance(state: AircraftState, goal_ne_m: np.ndarray) -> float:
    return float(math.hypot(state.pos_ned_m[0] - goal_ne_m[0], state.pos_ned_m[1] - goal_ne_m[1]))


__all__ = [
    "MODES", "ClosedLoop", "Flight", "GuidanceOutput", "build_city", "fly", "open_loop",
    "seed_streams",
]  # fmt: skip
