"""Beam health monitor: the flight software's own check that each rangefinder still works.

It sees only what the flight software sees (each pulse's raw range, the aircraft's position)
and flags a beam

* **DEAD** when it has given no return at all for `dead_after_s` while the other beam
  returned throughout that time (no gap over `_CONTINUITY_GAP_S`): open sky on both sides is
  not a fault. Open space on one side only, the other tracking a long wall, looks the same to
  ranges alone, so the flag is a report, not an action (a dead beam's input is "no return"
  anyway; the law flies on the other beam and the autopilot as it always would), and the
  default wait is long: 10 s gave 2 false reports in 621 s of healthy grid_a flight (4
  missions, docs/robustness.md), 3 s gave 52. The flag clears with the beam's next return.
* **STUCK** when it has repeated one identical reading for `stuck_pulses` pulses while the
  aircraft moved at least `stuck_min_travel_m`. A real reading carries noise and quantisation
  (1 sigma 0.1 m on a 0.2 m step, docs/rangefinder.md), so 250 identical readings are no
  wall; a noise-free sensor (`sensor.noise_std_m = 0`) flying exactly parallel to a wall is the
  one false alarm, hence the long default run. A stuck beam's readings are withheld from its
  filter (as no return), so its phantom obstacle fades within the filter's coast timeout and
  the law flies on the other beam and the autopilot. The flag clears when the reading changes.

Healthy beams are never touched: with no flag raised the law's inputs are exactly the pulses.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass

# Returns closer together than this count as one uninterrupted track (50 pulses at 500 Hz).
_CONTINUITY_GAP_S = 0.1


class BeamStatus(enum.IntEnum):
    """A beam's health as the flight software judges it."""

    OK = 0
    DEAD = 1  # no return for dead_after_s while the other beam returned throughout
    STUCK = 2  # one identical reading for stuck_pulses pulses while moving


@dataclass(frozen=True)
class HealthConfig:
    """Thresholds of the beam health monitor (`enabled = false` switches it off)."""

    enabled: bool = True
    dead_after_s: float = 10.0  # no return this long, the other returning throughout: DEAD
    stuck_pulses: int = 250  # identical readings in a row (0.5 s at 500 Hz): STUCK ...
    stuck_min_travel_m: float = 2.0  # ... if the aircraft moved this far meanwhile

    def __post_init__(self) -> None:
        if not isinstance(self.enabled, bool):
            raise ValueError(f"enabled = {self.enabled!r}: expected true or false")
        if not (math.isfinite(self.dead_after_s) and self.dead_after_s > 0):
            raise ValueError(f"dead_after_s = {self.dead_after_s!r}: expected a time > 0 s")
        if isinstance(self.stuck_pulses, bool) or not (
            isinstance(self.stuck_pulses, int) and self.stuck_pulses >= 2
        ):
            raise ValueError(f"stuck_pulses = {self.stuck_pulses!r}: expected an integer >= 2")
        if not (math.isfinite(self.stuck_min_travel_m) and self.stuck_min_travel_m >= 0):
            raise ValueError(
                f"stuck_min_travel_m = {self.stuck_min_travel_m!r}: expected a distance >= 0 m"
            )


class _BeamTrack:
    """One beam's evidence: its last return, since when it has returned without a gap, and
    the current run of equal readings."""

    __slots__ = (
        "last_return_s", "returning_since_s", "run_count", "run_start_ne", "run_value", "status"
    )  # fmt: skip

    def __init__(self) -> None:
        self.status = BeamStatus.OK
        self.last_return_s: float | None = None
        self.returning_since_s = math.inf
        self.run_value = math.nan
        self.run_count = 0
        self.run_start_ne: tuple[float, float] | None = None


class BeamHealthMonitor:
    """Judges both beams each tick from their raw pulses (see the module docstring)."""

    def __init__(self, config: HealthConfig) -> None:
        self.config = config
        self.reset()

    def reset(self) -> None:
        self._beams = (_BeamTrack(), _BeamTrack())
        self._start_s: float | None = None

    @property
    def status(self) -> tuple[BeamStatus, BeamStatus]:
        return self._beams[0].status, self._beams[1].status

    def update(
        self,
        times_s: Sequence[float],
        columns_m: Sequence[Sequence[float]],
        north_m: float,
        east_m: float,
        now_s: float | None,
    ) -> tuple[BeamStatus, BeamStatus]:
        """Feed one tick: pulse times (K,), per beam the K raw ranges (NaN = no return), the
        aircraft's position at the tick and the flight software's clock (None before any
        pulse). Returns the [left, right] status after these pulses."""
        if not self.config.enabled:
            return self.status
        cfg = self.config
        if self._start_s is None and times_s:
            self._start_s = times_s[0]
        for beam, column in zip(self._beams, columns_m, strict=True):
            for t, z in zip(times_s, column, strict=True):
                if z != z:  # NaN: no return; a run of equal readings ends
                    beam.run_count = 0
                    continue
                last = beam.last_return_s
                if last is None or t - last > _CONTINUITY_GAP_S:
                    beam.returning_since_s = t
                beam.last_return_s = t
                if beam.status is BeamStatus.DEAD:
                    beam.status = BeamStatus.OK
                if z == beam.run_value and beam.run_count:
                    beam.run_count += 1
                else:
                    if beam.status is BeamStatus.STUCK:
                        beam.status = BeamStatus.OK
                    beam.run_value, beam.run_count = z, 1
                    beam.run_start_ne = None  # set from this tick's position below
            if beam.run_count and beam.run_start_ne is None:
                beam.run_start_ne = (north_m, east_m)
            if (
                beam.status is BeamStatus.OK
                and beam.run_count >= cfg.stuck_pulses
                and math.hypot(north_m - beam.run_start_ne[0], east_m - beam.run_start_ne[1])
                >= cfg.stuck_min_travel_m
            ):
                beam.status = BeamStatus.STUCK
        if now_s is not None and self._start_s is not None:
            for beam, other in ((self._beams[0], self._beams[1]), (self._beams[1], self._beams[0])):
                if beam.status is BeamStatus.OK and _quiet_while_other_returns(
                    beam, other, now_s, self._start_s, cfg.dead_after_s
                ):
                    beam.status = BeamStatus.DEAD
        return self.status


def _quiet_while_other_returns(
    beam: _BeamTrack, other: _BeamTrack, now_s: float, start_s: float, wait_s: float
) -> bool:
    quiet_since_s = beam.last_return_s if beam.last_return_s is not None else start_s
    return (
        now_s - quiet_since_s >= wait_s
        and other.status is not BeamStatus.STUCK  # a stuck beam's "returns" are no evidence
        and other.last_return_s is not None
        and now_s - other.last_return_s <= _CONTINUITY_GAP_S
        and now_s - other.returning_since_s >= wait_s
    )
