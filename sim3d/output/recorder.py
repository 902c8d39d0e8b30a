"""Recorders receive every tick of a flight; nothing in the loop ever reads back from them.

`Recorder` is the protocol the loop calls; `NullRecorder` drops everything (the fastest run),
`MemoryRecorder` keeps it in lists (tests), and `sim3d.output.rerun_recorder.RerunRecorder` streams
or saves it for the Rerun viewer (the only module that imports rerun).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from sim3d.config.flight import FlightConfig
    from sim3d.controllers.guidance import GuidanceOutput
    from sim3d.outcome import MissionResult
    from sim3d.sensors.rangefinder import Rangefinders, RangeScan
    from sim3d.state import AircraftState


class Recorder(Protocol):
    # The loop passes the clearance, exact up to at least this distance (inf beyond what it
    # searched), on every `clearance_every_ticks`-th tick, the first included, and at a contact;
    # NaN (not measured) on the others.
    clearance_range_m: float
    clearance_every_ticks: int

    def begin(self, config: FlightConfig, sensor: Rangefinders) -> None:
        """Once, before the first tick: the flight as resolved (its city, mission, controller
        preset...) and the sensor whose mounts the scene shows."""

    def tick(
        self, state: AircraftState, scan: RangeScan, guidance: GuidanceOutput, clearance_m: float
    ) -> None:
        """Every control tick: the state at its end, the pulses since the last tick, and the
        flight software's output (with every intermediate signal)."""

    def end(self, result: MissionResult) -> None:
        """Once, after the last tick."""

    def close(self) -> None:
        """Flush and release; safe to call twice, and after an interruption."""


class NullRecorder:
    clearance_range_m = 0.0
    clearance_every_ticks = 1

    def begin(self, config, sensor) -> None:
        pass

    def tick(self, state, scan, guidance, clearance_m) -> None:
        pass

    def end(self, result) -> None:
        pass

    def close(self) -> None:
        pass


class MemoryRecorder:
    """Keeps everything it receives, for tests and plots."""

    clearance_range_m = 100.0
    clearance_every_ticks = 1

    def __init__(self) -> None:
        self.config = None  # the FlightConfig the flight was resolved to
        self.sensor = None
        self.states: list = []
        self.scans: list = []
        self.outputs: list = []
        self.clearances_m: list[float] = []
        self.result = None
        self.closed = False

    def begin(self, config, sensor) -> None:
        self.config, self.sensor = config, sensor

    def tick(self, state, scan, guidance, clearance_m) -> None:
        self.states.append(state)
        self.scans.append(scan)
        self.outputs.append(guidance)
        self.clearances_m.append(clearance_m)

    def end(self, result) -> None:
        self.result = result

    def close(self) -> None:
        self.closed = True
