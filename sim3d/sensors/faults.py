"""Fault injection: what a misbehaving sensor or attitude source tells the flight software.

The scenario's ``[faults]`` table (every key also a ``sim3d fly --faults.KEY`` option)::

    [faults]
    spike_rate = 0.01          # both beams: 1 % of pulses are a spurious short return
    roll_noise_std_deg = 1.0   # noise on the roll and pitch the transform (eq. 3) uses
    [faults.left]              # one beam's own faults
    dead_at_s = 30.0           # the left device dies 30 s into the flight
    [faults.right]
    bias_m = -0.5

The loop applies the `FaultInjector` between the rangefinders' `measure` and the guidance law
(the recorder, too, sees what the flight software saw; the truth stays in the scan beside it),
and to the roll and pitch handed to the law. All defaults: no fault, no injector, the same
flight bit for bit. Random faults draw from the run's own "faults" stream, a fixed number of
values per pulse and beam, so switching faults on never changes the sensor's noise.

Per beam and pulse, in this order (docs/robustness.md):

1. **dead** (from `dead_at_s`): no return, ever again;
2. **stuck** (from `stuck_at_s`): the reading of the last pulse before that time that had a
   return (or `max_range_m` if none had), repeated every pulse; a stuck device reports no
   dropouts or spikes;
3. **dropout** (`dropout_rate`): no return; the both-beams dropout is the sensor's own
   `sensor.dropout_rate`;
4. **spike** (`spike_rate` of the beam, and of both beams): a spurious return at a range
   uniform in [`spike_min_m`, `spike_max_m`], quantised like a reading; a first-return device
   reports it only if it is nearer than the true return;
5. **bias** (`bias_m`): added to every return (kept >= the sensor's minimum range).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from sim3d.sensors.rangefinder import RangeScan
from sim3d.sensors.rangefinder_config import RangefinderConfig
from sim3d.tomlconfig import finite, require

_DRAWS_PER_PULSE_BEAM = 3  # dropout, spike, spike range


def _check_time(name: str, value: float | None) -> None:
    if value is not None:
        require(name, value, finite(value) and (value >= 0), "a time >= 0 s, or None (never)")


@dataclass(frozen=True)
class BeamFaults:
    """One beam's faults. Rates are probabilities per pulse; times are simulated s."""

    dropout_rate: float = 0.0  # no return
    spike_rate: float = 0.0  # a spurious short return
    bias_m: float = 0.0  # added to every return
    stuck_at_s: float | None = None  # from then on the same reading, every pulse
    dead_at_s: float | None = None  # from then on no return at all

    def __post_init__(self) -> None:
        for name in ("dropout_rate", "spike_rate"):
            v = getattr(self, name)
            require(name, v, finite(v) and (0.0 <= v <= 1.0), "a probability in [0, 1]")
        require(
            "bias_m",
            self.bias_m,
            finite(self.bias_m) and (abs(self.bias_m) <= 100.0),
            "a bias within +-100 m",
        )
        _check_time("stuck_at_s", self.stuck_at_s)
        _check_time("dead_at_s", self.dead_at_s)

    @property
    def is_off(self) -> bool:
        return self == BeamFaults()


@dataclass(frozen=True)
class FaultConfig:
    """Sensor and attitude faults; the defaults inject nothing."""

    spike_rate: float = 0.0  # both beams, per pulse (beside each beam's own spike_rate)
    spike_min_m: float = 1.0  # spurious returns lie uniformly in [spike_min_m, spike_max_m]
    spike_max_m: float = 30.0
    left: BeamFaults = field(default_factory=BeamFaults)
    right: BeamFaults = field(default_factory=BeamFaults)
    roll_noise_std_deg: float = 0.0  # white noise on the roll the guidance law is given
    pitch_noise_std_deg: float = 0.0  # and on its pitch

    def __post_init__(self) -> None:
        require(
            "spike_rate",
            self.spike_rate,
            finite(self.spike_rate) and (0.0 <= self.spike_rate <= 1.0),
            "in [0, 1]",
        )
        require(
            "spike_min_m",
            self.spike_min_m,
            finite(self.spike_min_m) and (self.spike_min_m >= 0),
            "a range >= 0 m",
        )
        require(
            "spike_max_m",
            self.spike_max_m,
            finite(self.spike_max_m) and (self.spike_max_m >= self.spike_min_m),
            f"a range >= spike_min_m ({self.spike_min_m} m)",
        )
        for name in ("roll_noise_std_deg", "pitch_noise_std_deg"):
            v = getattr(self, name)
            require(name, v, finite(v) and (0.0 <= v <= 45.0), "0 to 45 degrees")
        for name in ("left", "right"):
            if not isinstance(getattr(self, name), BeamFaults):
                raise ValueError(f"{name} = {getattr(self, name)!r}: expected a table")

    @property
    def is_off(self) -> bool:
        return self == FaultConfig()

    @property
    def beams(self) -> tuple[BeamFaults, BeamFaults]:
        """[left, right], in `sim3d.sensors.rangefinder.Beam` order."""
        return self.left, self.right


class FaultInjector:
    """Applies a `FaultConfig` to each tick's `RangeScan` and attitude. Stateful (a stuck beam
    remembers its reading); `rng` is the run's "faults" stream."""

    def __init__(
        self, config: FaultConfig, sensor: RangefinderConfig, rng: np.random.Generator
    ) -> None:
        self.config = config
        self._rng = rng
        self._sensor = sensor
        beams = config.beams
        self._dead_at_s = np.array([_never(b.dead_at_s) for b in beams])
        self._stuck_at_s = np.array([_never(b.stuck_at_s) for b in beams])
        self._dropout = np.array([b.dropout_rate for b in beams])
        # A spike of the beam or of both beams: independent events, one draw.
        self._spike = np.array(
            [1.0 - (1.0 - b.spike_rate) * (1.0 - config.spike_rate) for b in beams]
        )
        self._bias_m = np.array([b.bias_m for b in beams])
        self._random = bool(self._dropout.any() or self._spike.any())
        self._can_stick = [i for i, b in enumerate(beams) if b.stuck_at_s is not None]
        self._last_return_m = np.full(2, sensor.max_range_m)  # before stuck_at_s
        self._roll_std_rad = math.radians(config.roll_noise_std_deg)
        self._pitch_std_rad = math.radians(config.pitch_noise_std_deg)

    def apply(self, scan: RangeScan) -> RangeScan:
        """The scan as the faulty devices report it (`range_m` and `dropped` replaced)."""
        t = scan.time_s[:, None]  # (K, 1)
        k = t.shape[0]
        if k == 0:
            return scan
        reading = scan.range_m.copy()  # (K, 2)
        dropped = scan.dropped.copy()
        if self._random:
            u = self._rng.random((k, 2, _DRAWS_PER_PULSE_BEAM))
            drop = u[..., 0] < self._dropout
            reading[drop] = np.nan
            dropped |= drop
            spike = u[..., 1] < self._spike
            cfg = self.config
            spike_m = cfg.spike_min_m + u[..., 2] * (cfg.spike_max_m - cfg.spike_min_m)
            res = self._sensor.resolution_m
            spike_m = np.maximum(np.rint(spike_m / res) * res, self._sensor.min_range_m)
            spike &= ~(spike_m >= reading)  # a nearer true return wins (NaN: the spike shows)
            reading[spike] = spike_m[spike]
        finite = np.isfinite(reading)
        reading[finite] = np.maximum((reading + self._bias_m)[finite], self._sensor.min_range_m)
        for beam in self._can_stick:
            self._stick(reading[:, beam], scan.time_s >= self._stuck_at_s[beam], beam)
        reading[t >= self._dead_at_s] = np.nan
        return dataclasses.replace(scan, range_m=reading, dropped=dropped)

    def _stick(self, column: np.ndarray, stuck: np.ndarray, beam: int) -> None:
        """Remember the beam's last return until it sticks; from then on repeat it."""
        first = int(np.argmax(stuck)) if stuck.any() else column.shape[0]
        before = column[:first]
        returned = before[np.isfinite(before)]
        if returned.size:
            self._last_return_m[beam] = returned[-1]
        column[first:] = self._last_return_m[beam]

    def attitude(self, roll_rad: float, pitch_rad: float) -> tuple[float, float]:
        """The roll and pitch the flight software is given (two draws per tick when noisy)."""
        if self._roll_std_rad or self._pitch_std_rad:
            n_roll, n_pitch = self._rng.standard_normal(2)
            return roll_rad + self._roll_std_rad * n_roll, pitch_rad + self._pitch_std_rad * n_pitch
        return roll_rad, pitch_rad


def _never(time_s: float | None) -> float:
    return math.inf if time_s is None else float(time_s)


def fault_injector(
    config: FaultConfig, sensor: RangefinderConfig, rng: np.random.Generator
) -> FaultInjector | None:
    """An injector for `config`, or None when nothing is injected (the loop then skips it)."""
    return None if config.is_off else FaultInjector(config, sensor, rng)
