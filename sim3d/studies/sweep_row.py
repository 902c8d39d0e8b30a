"""One finished mission of a sweep, typed: `SweepRow`, and its cells in results.csv.

A row says what was flown (the setting, the run and its seed, the parameters, the city, start
and goal) and how it ended (the outcome and the metrics of `sim3d.outcome.MissionMetrics`).
Every reader of a sweep (its summary, `sim3d tune`, the study tools, the docs' tables) reads
these, by attribute; results.csv holds the same values, one column each, parameters as
`p.NAME` columns and the time in each logic mode as a JSON object.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from typing import Any

SUCCESS = "reached"
ERROR = "error"  # the mission raised: `error` holds the exception, one line
KEY_COLUMNS = ("setting", "run", "seed", "ablation")
PARAM_PREFIX = "p."


@dataclass(frozen=True)
class SweepRow:
    setting: str  # the setting's id, e.g. "alpha_deg=30;ablate=no_filter"
    run: int  # run i: the same city, start and goal in every setting
    seed: int  # the city's seed (and the run's root seed)
    ablation: str  # "baseline" or the ablation's name
    params: dict[str, Any] = field(default_factory=dict)  # --param values by name
    city: str = ""
    start_north_m: float | None = None
    start_east_m: float | None = None
    goal_north_m: float | None = None
    goal_east_m: float | None = None
    altitude_m: float | None = None
    heading_deg: float | None = None  # the start's, from north: toward the goal (in wind, crabbed)
    outcome: str = ""  # an Outcome's value, or ERROR
    time_s: float | None = None
    path_length_m: float | None = None
    straight_line_m: float | None = None
    min_clearance_m: float | None = None  # inf if nothing came within range
    goal_distance_m: float | None = None
    waypoints_reached: int | None = None
    max_roll_deg: float | None = None
    min_altitude_m: float | None = None
    collided_with: str = ""  # an ObstacleKind name, "none" if nothing was hit
    mode_time_s: dict[str, float] = field(default_factory=dict)  # s in each logic mode
    wall_s: float | None = None  # the mission's wall time (the one value that varies)
    error: str = ""

    @property
    def reached(self) -> bool:
        return self.outcome == SUCCESS

    def column(self, name: str) -> Any:
        """The value of results.csv's column `name` (a field, or p.NAME for a parameter)."""
        if name.startswith(PARAM_PREFIX):
            return self.params.get(name[len(PARAM_PREFIX) :])
        return getattr(self, name)

    def cells(self, columns: tuple[str, ...]) -> dict[str, str]:
        """This row as results.csv's cells, for `columns` (KEY, p.NAME..., RESULT_COLUMNS)."""
        out = {}
        for c in columns:
            if c.startswith(PARAM_PREFIX):
                out[c] = _cell(self.params.get(c[len(PARAM_PREFIX) :]))
            elif c == "mode_time_s":
                out[c] = json.dumps(self.mode_time_s, sort_keys=True) if self.mode_time_s else ""
            else:
                out[c] = _cell(getattr(self, c))
        return out

    @classmethod
    def from_cells(cls, cells: dict[str, str]) -> SweepRow:
        """A row read back from results.csv's cells (text) into typed values."""
        values: dict[str, Any] = {"params": {}}
        for column, text in cells.items():
            if column.startswith(PARAM_PREFIX):
                values["params"][column[len(PARAM_PREFIX) :]] = _number_or_text(text)
            elif column == "mode_time_s":
                values[column] = json.loads(text) if text else {}
            elif column in _TYPES:
                values[column] = _TYPES[column](text)
        return cls(**values)


def as_read_back(column: str, value: Any) -> Any:
    """`value` in `column` as a row read back from results.csv holds it (a planned parameter
    value, say 40, is 40.0 there): to match planned values against read rows."""
    if column.startswith(PARAM_PREFIX):
        return _number_or_text(_cell(value))
    return _TYPES.get(column, _text)(_cell(value))


def result_columns() -> tuple[str, ...]:
    """The columns after the key and parameter columns, in results.csv's order."""
    skip = {*KEY_COLUMNS, "params"}
    return tuple(f.name for f in dataclasses.fields(SweepRow) if f.name not in skip)


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ("inf" if value > 0 else "-inf")
    return str(value)


def _number_or_text(text: str) -> Any:
    try:
        return float(text)
    except ValueError:
        return text


def _float(text: str) -> float | None:
    return float(text) if text else None


def _int(text: str) -> int | None:
    return int(text) if text else None


def _text(text: str) -> str:
    return text


_TYPES = {
    f.name: {"str": _text, "int": _int, "int | None": _int}.get(str(f.type), _float)
    for f in dataclasses.fields(SweepRow)
    if f.name not in ("params", "mode_time_s")
}
_TYPES["run"] = int
_TYPES["seed"] = int
