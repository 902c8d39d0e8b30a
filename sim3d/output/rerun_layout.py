"""What a recording holds and how it opens: the per-tick buffer's columns, the time series
drawn from them, the colours of beams and modes, and the default blueprint (the views a
recording opens on). docs/recording.md lists every entity."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import rerun.blueprint as rrb

from sim3d.output.airframe import PORT_RGB as _LEFT_RGB
from sim3d.output.airframe import STARBOARD_RGB as _RIGHT_RGB
from sim3d.output.plot import MODE_STYLE

if TYPE_CHECKING:
    from sim3d.controllers.guidance import GuidanceOutput
    from sim3d.state import AircraftState

TIMELINE = "sim_time"

# Per-tick buffer layout: one float64 column per name.
TICK_COLUMNS = (
    "t",
    "north",
    "east",
    "down",
    "roll",
    "pitch",
    "yaw",
    "roll_cmd",
    "phi_ap",
    "airspeed",
    "altitude",
    "height_agl",
    "clearance",
    "mode",
    "filt_l",
    "filt_r",
    "horiz_l",
    "horiz_r",
    "pid_in_l",
    "pid_in_r",
    "pid_out_l",
    "pid_out_r",
    "health_l",
    "health_r",
    "pan_cmd",
    "d_safe",
)
COLUMN = {name: i for i, name in enumerate(TICK_COLUMNS)}
_DEG = 180.0 / math.pi


# Sampled every few ticks (NaN between): the recorder sends only its measured rows.
CLEARANCE_ENTITY = "plots/clearance_m"


def _series(entity, columns, names, colours, scale=1.0):
    return (entity, [COLUMN[c] for c in columns], names, colours, scale)


# Time series: entity, tick columns, series names, colours, scale (radians to degrees).
SERIES = (
    _series(
        "plots/range/filtered", ("filt_l", "filt_r"), ["left", "right"], [_LEFT_RGB, _RIGHT_RGB]
    ),
    # Beside the beams' distances, the D_safe they are held to (fixed, or following the street).
    _series(
        "plots/horizontal_distance_m",
        ("horiz_l", "horiz_r", "d_safe"),
        ["left", "right", "D_safe"],
        [_LEFT_RGB, _RIGHT_RGB, (150, 150, 150)],
    ),
    _series(
        "plots/pid/input_m", ("pid_in_l", "pid_in_r"), ["left", "right"], [_LEFT_RGB, _RIGHT_RGB]
    ),
    _series(
        "plots/pid/output_deg",
        ("pid_out_l", "pid_out_r"),
        ["left", "right"],
        [_LEFT_RGB, _RIGHT_RGB],
        _DEG,
    ),
    _series(
        "plots/roll_deg",
        ("roll_cmd", "roll", "phi_ap"),
        ["commanded", "actual", "autopilot"],
        [(250, 170, 30), (60, 130, 230), (150, 150, 150)],
        _DEG,
    ),
    _series(
        "plots/altitude_m",
        ("altitude", "height_agl"),
        ["altitude", "height above ground"],
        [(60, 130, 230), (150, 150, 150)],
    ),
    _series("plots/airspeed_mps", ("airspeed",), ["airspeed"], [(60, 130, 230)]),
    _series(CLEARANCE_ENTITY, ("clearance",), ["clearance"], [(200, 80, 200)]),
    _series("plots/mode", ("mode",), ["logic mode"], [(30, 30, 30)]),
    # The beams' pan mount command (track sensing; 0 = body-fixed beams), degrees.
    _series("plots/pan_deg", ("pan_cmd",), ["pan command"], [(120, 90, 40)], _DEG),
    # The flight software's beam health (controllers/health.py): 0 ok, 1 dead, 2 stuck.
    _series(
        "plots/beam_status", ("health_l", "health_r"), ["left", "right"], [_LEFT_RGB, _RIGHT_RGB]
    ),
)
RAW_RANGE_ENTITY = "plots/range/raw"


def tick_row(
    state: AircraftState, guidance: GuidanceOutput, clearance_m: float
) -> tuple[float, ...]:
    """One tick's row of the buffer, in TICK_COLUMNS' order."""
    left, right = guidance.left, guidance.right
    pos = state.pos_ned_m
    return (
        state.time_s, pos[0], pos[1], pos[2], state.roll_rad, state.pitch_rad, state.yaw_rad,
        guidance.roll_cmd_rad, guidance.phi_ap_rad, state.airspeed_mps, -pos[2],
        state.height_agl_m, clearance_m, int(guidance.mode), left.filtered_range_m,
        right.filtered_range_m, left.horizontal_m, right.horizontal_m, left.pid_input_m,
        right.pid_input_m, left.pid_output_rad, right.pid_output_rad, int(left.status),
        int(right.status), guidance.pan_cmd_rad, guidance.d_safe_m,
    )  # fmt: skip


def _pack_rgba(rgb: tuple[int, int, int], alpha: int = 255) -> int:
    return (rgb[0] << 24) | (rgb[1] << 16) | (rgb[2] << 8) | alpha


ACTING_RGBA = np.array([_pack_rgba(_LEFT_RGB), _pack_rgba(_RIGHT_RGB)], dtype=np.uint32)
IDLE_RGBA = np.array([_pack_rgba((170, 200, 255), 200)] * 2, dtype=np.uint32)


def _hex_rgb(colour: str) -> tuple[int, int, int]:
    return tuple(int(colour[i : i + 2], 16) for i in (1, 3, 5))


MODE_RGB = {mode: _hex_rgb(style[1]) for mode, style in MODE_STYLE.items()}


def default_blueprint(
    extent_m: tuple[float, float] | None = None, start_enu_m: np.ndarray | None = None
) -> rrb.Blueprint:
    """The views a recording opens on: the aircraft followed (its eye tracks
    `world/aircraft/airframe`, so the 1.4 m airframe and its beams are in view whatever the city's
    size) above the whole city seen from a corner, the log under them, the time series beside.
    The side panels start collapsed so the 3D views are not cropped; `extent_m` (east, north)
    places the overview's eye, `start_enu_m` the follower's: 45 m above and 20 m south of the
    start, looking steeply down so a wall seldom comes between eye and aircraft (30 m
    behind at 20 m up put the eye inside the street's wall in most grid_a turns)
    (None: Rerun's own framing of the whole scene)."""
    plots = rrb.Vertical(
        rrb.TimeSeriesView(origin="plots/range", name="range along beam (m): raw dots, filtered"),
        rrb.TimeSeriesView(origin="plots/horizontal_distance_m", name="horizontal distance (m)"),
        rrb.TimeSeriesView(origin="plots/pid/input_m", name="PID input (m)"),
        rrb.TimeSeriesView(origin="plots/pid/output_deg", name="PID output (deg)"),
        rrb.TimeSeriesView(origin="plots/roll_deg", name="roll (deg)"),
        rrb.Tabs(
            rrb.TimeSeriesView(origin="plots/mode", name="logic mode"),
            rrb.TimeSeriesView(origin="plots/clearance_m", name="clearance (m)"),
            rrb.TimeSeriesView(origin="plots/altitude_m", name="altitude (m)"),
            rrb.TimeSeriesView(origin="plots/airspeed_mps", name="airspeed (m/s)"),
            rrb.TimeSeriesView(origin="plots/pan_deg", name="beam pan (deg)"),
        ),
    )
    follower = rrb.EyeControls3D(kind="Orbital", tracking_entity="world/aircraft/airframe")
    if start_enu_m is not None:
        start = np.asarray(start_enu_m, dtype=float)
        follower = rrb.EyeControls3D(
            kind="Orbital",
            tracking_entity="world/aircraft/airframe",
            position=tuple(start + np.array([-8.0, -20.0, 45.0])),
            look_target=tuple(start),
            eye_up=(0.0, 0.0, 1.0),
        )
    follow = rrb.Spatial3DView(origin="world", name="following the aircraft", eye_controls=follower)
    overview_eye = None
    if extent_m is not None:
        east, north = extent_m
        overview_eye = rrb.EyeControls3D(
            kind="Orbital",
            position=(-0.35 * east, -0.35 * north, 0.9 * max(east, north)),
            look_target=(0.5 * east, 0.5 * north, 0.0),
            eye_up=(0.0, 0.0, 1.0),
        )
    overview = rrb.Spatial3DView(origin="world", name="city", eye_controls=overview_eye)
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                follow, overview, rrb.TextLogView(origin="log", name="log"), row_shares=[4, 3, 1]
            ),
            plots,
            column_shares=[3, 2],
        ),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        # Open on simulated time (text logs also carry the SDK's own wall-clock timeline).
        rrb.TimePanel(timeline=TIMELINE, state="collapsed"),
    )
