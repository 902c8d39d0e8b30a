"""Stream a flight to the Rerun viewer or save it as an .rrd recording.

`RerunRecorder` implements `sim3d.output.recorder.Recorder`: it only receives. Rerun is
imported by it and by its three helpers only: `rerun_layout` (what a recording holds: buffer
columns, series, colours, blueprint), `rerun_scene` (the static scene) and `rrd_file` (the
file checked whole before it takes its name); the web viewer's
process is `web_viewer`'s, the airframe mesh `airframe`'s, the quaternions `sim3d.frames`'.
Everything timed sits on the `sim_time` timeline (seconds of simulated time, a duration
timeline); docs/recording.md lists every entity and what it shows.

Speed: `tick` only appends to buffers; every `flush_every_ticks` ticks they go out as one
columnar `send_columns` per entity (Rerun's cost is per chunk, not per row: a file gets a
minute a block, a live viewer 2 s). All is recorded but the beams, drawn for each tick's last
pulse, and the clearance, sampled at 10 Hz (its query is the loop's costliest extra;
docs/recording.md). The trail is one entity per second (`world/trail/NNNNN`), logged once, so
the viewer draws the path to the time cursor at linear cost.

Frames (sim3d.frames): the scene is ENU (x east, y north, z up), which is Rerun's
RIGHT_HAND_Z_UP. The aircraft entity's transform takes *body* coordinates (x forward, y right
wing, z down) to ENU, so the airframe mesh and the sensor mounts below it are in the body frame.
"""

from __future__ import annotations

import weakref
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import rerun as rr
import rerun_bindings

from sim3d.atomic import temp_beside
from sim3d.controllers.logic import LogicMode
from sim3d.errors import OutputError
from sim3d.frames import body_to_enu_quaternions, ned_to_enu
from sim3d.output.airframe import PORT_RGB, STARBOARD_RGB
from sim3d.output.plot import MODE_STYLE, mode_runs
from sim3d.output.rerun_layout import (
    ACTING_RGBA,
    CLEARANCE_ENTITY,
    COLUMN,
    IDLE_RGBA,
    MODE_RGB,
    RAW_RANGE_ENTITY,
    SERIES,
    TIMELINE,
    default_blueprint,
    tick_row,
)
from sim3d.output.rerun_scene import log_aircraft_static, log_city, log_mission
from sim3d.output.rrd_file import place_recording, remove_quietly
from sim3d.output.web_viewer import WebViewer

if TYPE_CHECKING:
    from sim3d.config.flight import FlightConfig
    from sim3d.controllers.guidance import GuidanceOutput
    from sim3d.outcome import MissionResult
    from sim3d.sensors.rangefinder import Rangefinders, RangeScan
    from sim3d.state import AircraftState


LIVE_FLUSH_TICKS = 100  # a live viewer sees the flight at most this late (2 s at 50 Hz)
FILE_FLUSH_TICKS = 3000  # a file-only recording's blocks (60 s at 50 Hz)


class RerunRecorder:
    """Receives a flight and sends it to an .rrd file and/or live viewers.

    path: record to this .rrd (written to a temporary file beside it, moved into place when the
    flight ends or at `close`, so the path never holds a half-written recording).
    spawn: start the native viewer (`rerun`) and stream to it on `spawn_port`.
    serve: host the web viewer and a gRPC server bound to `serve_host` (loopback by default) on
    `web_port` / `grpc_port`; `web_url` is what to open. The server lives until `close`.
    flush_every_ticks: ticks buffered per columnar send; None: `LIVE_FLUSH_TICKS` (2 s of flight
    at 50 Hz) when streaming to a viewer, `FILE_FLUSH_TICKS` (60 s) to a file alone (fewer,
    larger sends cost less; a file is read after the flight). trail_piece_ticks: ticks per
    trail entity (the trail lags the aircraft by at most this, 1 s).
    A recording that cannot be written whole (a full disk: Rerun's writer thread stops, and its
    file has no footer) is not moved into place: `file_error` holds the OutputError to report
    once the flight's result is out, and the temporary file is removed.
    clearance_range_m: the clearance plot is exact up to this distance (the loop's query
    costs more the farther it looks); farther is a gap. clearance_every_ticks: measured on
    every this many ticks (5: 10 Hz at 50 Hz control, a metre of flight apart).
    """

    def __init__(
        self,
        path: Path | None = None,
        spawn: bool = False,
        serve: bool = False,
        serve_host: str = "127.0.0.1",
        application_id: str = "sim3d",
        recording_name: str | None = None,
        *,
        spawn_port: int = 9876,
        grpc_port: int = 9877,
        web_port: int = 9090,
        flush_every_ticks: int | None = None,
        trail_piece_ticks: int = 50,
        clearance_range_m: float = 20.0,
        clearance_every_ticks: int = 5,
    ) -> None:
        if path is None and not (spawn or serve):
            raise ValueError("RerunRecorder: give a path, spawn=True or serve=True")
        if flush_every_ticks is None:
            flush_every_ticks = LIVE_FLUSH_TICKS if spawn or serve else FILE_FLUSH_TICKS
        if flush_every_ticks < 1 or trail_piece_ticks < 1 or clearance_every_ticks < 1:
            raise ValueError(
                f"flush_every_ticks = {flush_every_ticks}, trail_piece_ticks = "
                f"{trail_piece_ticks}, clearance_every_ticks = {clearance_every_ticks}: "
                "expected >= 1"
            )
        self.path = Path(path) if path is not None else None
        self.recording_name = recording_name
        # Read by the loop: the clearance it passes is exact up to here, inf (a gap) beyond.
        self.clearance_range_m = clearance_range_m
        self.clearance_every_ticks = clearance_every_ticks
        self.web_url: str | None = None
        self.live_error: str | None = None  # why streaming to a live viewer failed, if it did
        self._tmp_path: Path | None = None
        self._viewer: WebViewer | None = None
        self._closed = False
        self._file_done = self.path is None
        self._n_flush = flush_every_ticks
        self._trail_piece_ticks = trail_piece_ticks
        self._ticks: list[tuple] = []  # one row of TICK_COLUMNS per tick since the last flush
        self._pulses: list[tuple] = []  # per tick: (time_s, range_m, origin_ned, axis_ned)
        self._log_lines: list[tuple[float, str, str]] = []  # (time s, text, level) to send
        self._last_mode: LogicMode | None = None
        self._last_health = (0, 0)
        self._trail_last_enu: np.ndarray | None = None
        self._trail_index = 0
        self._max_range_m = 100.0
        self._last_time_s = 0.0

        self.file_error: OutputError | None = None
        self._live = spawn or serve
        self._rec = rr.RecordingStream(application_id, recording_id=_new_recording_id())
        sinks = []
        try:
            if self.path is not None:
                self._tmp_path = temp_beside(self.path)
                sinks.append(rr.FileSink(str(self._tmp_path)))
            if spawn:
                self._rec.spawn(port=spawn_port, connect=False)
                sinks.append(rr.GrpcSink(f"rerun+http://127.0.0.1:{spawn_port}/proxy"))
            if serve:
                self._viewer = WebViewer(serve_host, grpc_port, web_port)
                sinks.append(rr.GrpcSink(self._viewer.grpc_url))
                self.web_url = self._viewer.url
            self._rec.set_sinks(*sinks)  # the blueprint follows in begin(), framed on the city
        except BaseException:
            self._discard()
            raise
        # Dropped without close() (a crash): leave no temporary file behind.
        self._cleanup = weakref.finalize(self, remove_quietly, self._tmp_path)

    # --- Recorder protocol -------------------------------------------------------------------

    def begin(self, config: FlightConfig, sensor: Rangefinders) -> None:
        city, mission = config.city, config.mission
        rec = self._rec
        if self.recording_name is None:
            self.recording_name = f"{city.name} seed {city.seed}"
        rec.send_recording_name(self.recording_name)
        # The views framed on this city and this start.
        rec.send_blueprint(default_blueprint(city.extent_m, ned_to_enu(mission.start_ned_m)))
        self._max_range_m = sensor.config.max_range_m
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        log_city(rec, city)
        log_mission(rec, mission)
        log_aircraft_static(rec, sensor)
        for entity, _cols, names, colours, _scale in SERIES:
            rec.log(entity, rr.SeriesLines(names=names, colors=colours), static=True)
        rec.log(
            RAW_RANGE_ENTITY,
            rr.SeriesPoints(
                names=["left", "right"], colors=[PORT_RGB, STARBOARD_RGB], marker_sizes=1
            ),
            static=True,
        )
        modes = ", ".join(f"{int(m)} {MODE_STYLE[m][0]}" for m in LogicMode)
        # At t = 0, not static: in Rerun a static row on an entity hides every timed row of
        # it, so a static first line left the log panel empty all flight.
        rec.set_time(TIMELINE, duration=0.0)
        rec.log(
            "log",
            rr.TextLog(
                f"city {city.name} seed {city.seed}, aircraft {config.aircraft.name} "
                f"({config.aircraft.fdm}), controller {config.controller_preset}; "
                f"plots/mode: {modes}"
                + (f"; map data {city.spec.attribution}" if city.spec.attribution else ""),
                level=rr.TextLogLevel.INFO,
            ),
        )
        self._trail_last_enu = ned_to_enu(mission.start_ned_m)

    def tick(
        self, state: AircraftState, scan: RangeScan, guidance: GuidanceOutput, clearance_m: float
    ) -> None:
        self._ticks.append(tick_row(state, guidance, clearance_m))
        left, right = guidance.left, guidance.right
        self._pulses.append((scan.time_s, scan.range_m, scan.beam_origin_ned_m, scan.beam_axis_ned))
        if guidance.mode != self._last_mode:
            self._log_lines.append((state.time_s, f"mode: {MODE_STYLE[guidance.mode][0]}", "DEBUG"))
            self._last_mode = guidance.mode
        health = (left.status, right.status)
        if health != self._last_health:
            for side, old, new in zip(("left", "right"), self._last_health, health, strict=True):
                if old != new:
                    text = f"beam {side}: {new.name.lower()} (health monitor)"
                    self._log_lines.append((state.time_s, text, "WARN" if new else "INFO"))
            self._last_health = health
        if len(self._ticks) == self._n_flush:
            self._flush()

    def end(self, result: MissionResult) -> None:
        self._flush()
        rec = self._rec
        rec.set_time(TIMELINE, duration=self._last_time_s)
        m = result.metrics
        level = rr.TextLogLevel.INFO if result.outcome.value == "reached" else rr.TextLogLevel.WARN
        modes = ", ".join(f"{k} {v:.1f} s" for k, v in m.mode_time_s.items() if v > 0)
        rec.log(
            "log",
            rr.TextLog(
                f"outcome: {result.outcome.value} after {m.time_s:.1f} s; path "
                f"{m.path_length_m:.0f} m (straight line {m.straight_line_m:.0f} m), min clearance "
                f"{m.min_clearance_m:.1f} m, goal distance {m.goal_distance_m:.1f} m, waypoints "
                f"{m.waypoints_reached}, max roll {m.max_roll_deg:.0f} deg, collided with "
                f"{m.collided_with}; modes: {modes}",
                level=level,
            ),
        )
        if self._trail_last_enu is not None:
            rec.log(
                "world/outcome",
                rr.Points3D(
                    [self._trail_last_enu],
                    radii=2.0,
                    colors=[(40, 160, 90) if level == rr.TextLogLevel.INFO else (220, 30, 30)],
                    # Reached ends within the goal's acceptance circle: its label would sit on
                    # the waypoint's. The green ball says it; other outcomes are labelled.
                    labels=[] if result.outcome.value == "reached" else [result.outcome.value],
                ),
            )
        self._finish_file()

    def close(self) -> None:
        """Flush, move the recording into place (also after an interrupted flight), stop."""
        if self._closed:
            return
        self._closed = True
        try:
            self._flush()
            self._finish_file()
        finally:
            self._rec.disconnect()
            self._stop_server()

    # --- internals ---------------------------------------------------------------------------

    def _flush(self) -> None:
        if not self._ticks:
            return
        rows = np.array(self._ticks, dtype=float)  # (n, len(TICK_COLUMNS))
        rec = self._rec
        times = rr.TimeColumn(TIMELINE, duration=rows[:, COLUMN["t"]])
        for entity, cols, _names, _colours, scale in SERIES:
            values = rows[:, cols] * scale
            at = times
            if entity == CLEARANCE_ENTITY:  # only the ticks the loop measured it on
                measured = ~np.isnan(values[:, 0])
                values = values[measured]
                at = rr.TimeColumn(TIMELINE, duration=rows[measured, COLUMN["t"]])
            values[~np.isfinite(values)] = np.nan  # inf = "no obstacle": a gap, not a spike
            rec.send_columns(entity, [at], rr.Scalars.columns(scalars=values))

        pos_enu = ned_to_enu(rows[:, COLUMN["north"] : COLUMN["down"] + 1])
        quats = body_to_enu_quaternions(rows[:, COLUMN["roll"] : COLUMN["yaw"] + 1])
        rec.send_columns(
            "world/aircraft",
            [times],
            rr.Transform3D.columns(translation=pos_enu, quaternion=quats),
        )
        self._send_pulses(times, rows)
        mode = rows[:, COLUMN["mode"]].astype(int)
        for i in range(0, len(rows), self._trail_piece_ticks):
            piece = slice(i, i + self._trail_piece_ticks)
            self._send_trail(pos_enu[piece], mode[piece], rows[piece, COLUMN["t"]][-1])
        if self._log_lines:  # mode and beam-health changes, in the order they came
            times_s, texts, levels = zip(*self._log_lines, strict=True)
            rec.send_columns(
                "log",
                [rr.TimeColumn(TIMELINE, duration=times_s)],
                rr.TextLog.columns(text=texts, level=levels),
            )
            self._log_lines.clear()
        self._last_time_s = float(rows[-1, COLUMN["t"]])
        self._ticks.clear()
        self._pulses.clear()

    def _send_pulses(self, times: rr.TimeColumn, rows: np.ndarray) -> None:
        """Every pulse's raw readings and hit points; both beams of each tick's last pulse.

        The beams are decimated to one pulse per tick (the viewer shows one tick at a time, and
        a tick's 10 pulses lie within 2 cm of each other); readings and hits are not.
        """
        rec = self._rec
        counts = np.array([p[0].shape[0] for p in self._pulses])
        if counts.sum() == 0:
            return
        pulse_t = np.concatenate([p[0] for p in self._pulses])
        range_m = np.concatenate([p[1] for p in self._pulses])  # (P, 2)
        origin = ned_to_enu(np.concatenate([p[2] for p in self._pulses]))  # (P, 2, 3)
        axis = ned_to_enu(np.concatenate([p[3] for p in self._pulses]))
        rec.send_columns(
            RAW_RANGE_ENTITY,
            [rr.TimeColumn(TIMELINE, duration=pulse_t)],
            rr.Scalars.columns(scalars=range_m),
        )
        returned = np.isfinite(range_m)
        end = origin + axis * np.where(returned, range_m, self._max_range_m)[..., None]
        # Colour: a side whose PID is acting in its side colour, an idle one pale blue; beams
        # without a return are faint.
        acting = np.repeat(
            rows[:, [COLUMN["pid_out_l"], COLUMN["pid_out_r"]]] != 0.0, counts, axis=0
        )
        colours = np.where(acting, ACTING_RGBA, IDLE_RGBA)  # (P, 2) packed RGBA
        colours = np.where(returned, colours, colours & 0xFFFFFF00 | 0x30)
        tick_of_pulse = np.repeat(np.arange(len(counts)), counts)
        hits_per_tick = np.bincount(tick_of_pulse, returned.sum(axis=1), minlength=len(counts))
        rec.send_columns(
            "world/beams/hits",
            [times],
            rr.Points3D.columns(positions=end[returned], colors=colours[returned]).partition(
                hits_per_tick.astype(int)
            ),
        )
        has_pulse = counts > 0
        last = np.cumsum(counts)[has_pulse] - 1  # each tick's last pulse
        # Arrows, not line strips: their columns convert without a Python loop per beam.
        rec.send_columns(
            "world/beams",
            [rr.TimeColumn(TIMELINE, duration=rows[has_pulse, COLUMN["t"]])],
            rr.Arrows3D.columns(
                origins=origin[last].reshape(-1, 3),
                vectors=(end[last] - origin[last]).reshape(-1, 3),
                colors=colours[last].ravel(),
            ).partition(np.full(len(last), 2)),
        )

    def _send_trail(self, pos_enu: np.ndarray, mode: np.ndarray, t_end_s: float) -> None:
        """One piece of trail from the previous piece's last point, cut where the logic mode
        changes and coloured by mode (the plot's `mode_runs`)."""
        points = np.vstack([self._trail_last_enu[None, :], pos_enu])
        strips, modes = mode_runs(points, np.r_[mode[0], mode])
        colours = [MODE_RGB[m] for m in modes]
        self._rec.set_time(TIMELINE, duration=t_end_s)
        self._rec.log(
            f"world/trail/{self._trail_index:05d}",
            rr.LineStrips3D(strips, colors=colours, radii=0.4),
        )
        self._trail_index += 1
        self._trail_last_enu = pos_enu[-1]

    def _finish_file(self) -> None:
        """Finalise the .rrd (footer), check it reads whole, move it over `path`; live sinks
        stay connected. A failure is kept in `file_error` (the loop must not lose the flight's
        result to it) and leaves nothing under `path`."""
        if self._file_done:
            return
        self._file_done = True
        try:
            self._rec.flush()
        except RuntimeError as e:
            # A live viewer that never connected fails the flush (rerun logs it too); the file
            # sink is finalised below all the same: keep the recording. Without a live sink the
            # failure is the file's, and the check below names it.
            if self._live:
                self.live_error = str(e)
        finally:
            # Drops the file sink only (writing its footer); live sinks stay connected.
            rerun_bindings.finalize_deferred_sinks(recording=self._rec.to_native())
        if self._tmp_path is None:
            return
        try:
            place_recording(self._tmp_path, self.path)
            self._cleanup.detach()
        except OutputError as e:
            self.file_error = e

    def _discard(self) -> None:
        self._closed = True
        self._rec.disconnect()
        if self._tmp_path is not None:
            self._tmp_path.unlink(missing_ok=True)
        self._stop_server()

    def _stop_server(self) -> None:
        """Stop the web viewer; returns once its ports are closed (`WebViewer.stop`)."""
        if self._viewer is not None:
            self._viewer.stop()
        self._viewer = None


def _new_recording_id() -> str:
    import uuid

    return uuid.uuid4().hex
