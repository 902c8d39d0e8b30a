"""Per-beam range filter, fed by every time-stamped pulse (paper Fig. 5, first block).

The paper asks for "a low pass filter or better a Kalman filter" that removes the spikes small
street objects (lamp posts, signs, trees) cause. Here one `RangeFilter` per beam manages a
*track* of the surface the beam sees, around an estimator core:

* ``KalmanCore``: state [range m, range rate m/s], constant-velocity model, process noise a
  white acceleration of spectral density q, dt from the pulse time stamps. Closed-form scalar
  arithmetic (a 2-state, 1-measurement filter needs no matrices), checked in the tests to equal
  ``FilterpyKalmanCore``, the same filter on filterpy's `KalmanFilter` (the reference; 5-10x
  slower, see docs/controllers.md for the measured cost).
* ``LowPassCore``: the paper's simpler alternative, a first-order low-pass on the range, the
  rate being the low-passed derivative of the filtered range.

Track management, common to both:

* **gate**: a return whose innovation exceeds ``gate_sigma * sqrt(S)`` (and ``gate_floor_m``)
  is not used; the low-pass filter, having no S, gates on ``gate_floor_m`` alone.
* **(re)acquisition**: ``confirm_pulses`` gated returns in a row, each within
  ``confirm_tol_m`` of the previous one, are a real surface (a wall appearing or
  disappearing): the track restarts on them. A spike shorter than that (a pole crossing the
  beam) never enters the estimate. Short no-returns do not break the row; a gap longer than
  ``confirm_max_gap_s`` does (so poles seen one after another never add up). The first
  surface after "no obstacle" is acquired the same way: a spike against open sky is
  rejected too.
* **no return** (NaN): predict only. No accepted return for ``coast_timeout_s`` means
  "no obstacle": `range_m` is ``inf`` and `rate_mps` 0, so the saturation (eq. 5) gives 0.

`RawRange` is the "filtering off" switch: the last pulse passes through, NaN is "no obstacle",
and the rate is the finite difference of consecutive valid pulses.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .config import FilterConfig

INF = math.inf


class KalmanCore:
    """Constant-velocity Kalman filter on one range, closed form (floats only, for speed)."""

    __slots__ = ("p00", "p01", "p11", "q", "r", "range_m", "rate_mps", "rate_var0")

    def __init__(self, cfg: FilterConfig) -> None:
        self.q = cfg.accel_psd_m2ps3
        self.r = cfg.range_sigma_m**2
        self.rate_var0 = cfg.initial_rate_sigma_mps**2
        self.reset(0.0)

    def reset(self, z_m: float) -> None:
        self.range_m, self.rate_mps = z_m, 0.0
        self.p00, self.p01, self.p11 = self.r, 0.0, self.rate_var0

    def predict(self, dt_s: float) -> None:
        q, p01, p11 = self.q, self.p01, self.p11
        self.range_m += self.rate_mps * dt_s
        # P = F P F' + Q with F = [[1, dt], [0, 1]], Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]]
        self.p00 += dt_s * (2.0 * p01 + dt_s * p11) + q * dt_s**3 / 3.0
        self.p01 = p01 + dt_s * p11 + 0.5 * q * dt_s * dt_s
        self.p11 = p11 + q * dt_s

    def innovation(self, z_m: float) -> tuple[float, float]:
        """(residual m, its variance S m^2) of measurement `z_m` against the prediction."""
        return z_m - self.range_m, self.p00 + self.r

    def update(self, y_m: float, s_m2: float) -> None:
        k0, k1 = self.p00 / s_m2, self.p01 / s_m2
        self.range_m += k0 * y_m
        self.rate_mps += k1 * y_m
        self.p11 -= k1 * self.p01
        self.p01 *= 1.0 - k0
        self.p00 *= 1.0 - k0


class FilterpyKalmanCore:
    """The same filter on filterpy's `KalmanFilter`: the reference implementation.

    filterpy traps avoided here: F, Q, R are assigned as full matrices (a scalar assigned to
    `kf.Q` or passed as `Q` is added to, or fills, every element), the state is a (2, 1)
    column and z is passed as shape (1,) without an explicit H, so filterpy's `reshape_z`
    checks it (with H given, a mismatched z silently broadcasts the state to (2, 2)).
    """

    __slots__ = ("_f", "_kf", "_q", "rate_var0")

    def __init__(self, cfg: FilterConfig) -> None:
        # Imported here: filterpy (with scipy) takes ~0.5 s to import, the fast core needs none.
        from filterpy.kalman import KalmanFilter

        self._q = cfg.accel_psd_m2ps3
        self.rate_var0 = cfg.initial_rate_sigma_mps**2
        kf = KalmanFilter(dim_x=2, dim_z=1)
        kf.H = np.array([[1.0, 0.0]])
        kf.R = np.array([[cfg.range_sigma_m**2]])
        self._kf = kf
        self._f = np.eye(2)
        self.reset(0.0)

    @property
    def range_m(self) -> float:
        return float(self._kf.x[0, 0])

    @property
    def rate_mps(self) -> float:
        return float(self._kf.x[1, 0])

    @property
    def filter(self):  # filterpy.kalman.KalmanFilter
        """The underlying filterpy object (for inspection in tests)."""
        return self._kf

    def reset(self, z_m: float) -> None:
        self._kf.x = np.array([[z_m], [0.0]])
        self._kf.P = np.array([[self._kf.R[0, 0], 0.0], [0.0, self.rate_var0]])

    def predict(self, dt_s: float) -> None:
        f = self._f
        f[0, 1] = dt_s
        q = self._q
        qm = q * np.array([[dt_s**3 / 3.0, dt_s**2 / 2.0], [dt_s**2 / 2.0, dt_s]])
        self._kf.predict(F=f, Q=qm)

    def innovation(self, z_m: float) -> tuple[float, float]:
        kf = self._kf
        return z_m - float(kf.x[0, 0]), float(kf.P[0, 0] + kf.R[0, 0])

    def update(self, y_m: float, s_m2: float) -> None:
        kf = self._kf
        kf.update(np.array([y_m + float(kf.x[0, 0])]))


class LowPassCore:
    """First-order low-pass on the range (time constant tau); rate = low-passed derivative."""

    __slots__ = ("_pending_s", "range_m", "rate_mps", "tau_s")

    def __init__(self, cfg: FilterConfig) -> None:
        self.tau_s = cfg.lowpass_tau_s
        self.reset(0.0)

    def reset(self, z_m: float) -> None:
        self.range_m, self.rate_mps, self._pending_s = z_m, 0.0, 0.0

    def predict(self, dt_s: float) -> None:
        self._pending_s += dt_s  # time since the last accepted return

    def innovation(self, z_m: float) -> tuple[float, float]:
        return z_m - self.range_m, 0.0  # no variance: the gate is gate_floor_m alone

    def update(self, y_m: float, s_m2: float) -> None:
        dt = self._pending_s
        self._pending_s = 0.0
        if dt <= 0.0:
            return
        a = 1.0 - math.exp(-dt / self.tau_s)
        step = a * y_m
        self.range_m += step
        self.rate_mps += a * (step / dt - self.rate_mps)


def make_core(cfg: FilterConfig) -> KalmanCore | FilterpyKalmanCore | LowPassCore:
    """The estimator core `cfg` names."""
    if cfg.kind == "lowpass":
        return LowPassCore(cfg)
    if cfg.implementation == "filterpy":
        return FilterpyKalmanCore(cfg)
    return KalmanCore(cfg)


class RangeFilter:
    """One beam's gated, self-(re)acquiring range track. See the module docstring.

    Feed pulses in time order with `feed`; read `range_m` (inf = no obstacle), `rate_mps`
    (negative = closing) and `last_raw_m` (the last pulse, NaN = no return).
    """

    def __init__(self, cfg: FilterConfig) -> None:
        self.cfg = cfg
        self._core = make_core(cfg)
        self._gate2 = cfg.gate_sigma**2
        self.reset()

    def reset(self) -> None:
        """Forget everything: no track, no pulse seen."""
        self._core.reset(0.0)
        self.tracking = False
        self.last_raw_m = math.nan
        self._t_last_s: float | None = None
        self._t_accept_s = -INF
        self._cand_t: list[float] = []
        self._cand_z: list[float] = []

    @property
    def range_m(self) -> float:
        return self._core.range_m if self.tracking else INF

    @property
    def rate_mps(self) -> float:
        return self._core.rate_mps if self.tracking else 0.0

    def feed(self, times_s: Sequence[float], ranges_m: Sequence[float]) -> None:
        """Process pulses (time stamps s, non-decreasing; ranges m, NaN = no return)."""
        cfg = self.cfg
        core = self._core
        t_last = self._t_last_s
        for t, z in zip(times_s, ranges_m, strict=True):
            if t_last is not None:
                dt = t - t_last
                if dt < 0.0:
                    raise ValueError(f"pulse time {t} s precedes the previous pulse {t_last} s")
                if self.tracking and dt > 0.0:
                    core.predict(dt)
            t_last = t
            self.last_raw_m = z
            if z != z:  # NaN: no return
                self._check_timeout(t)
                continue
            if self.tracking:
                y, s = core.innovation(z)
                if abs(y) <= cfg.gate_floor_m or y * y <= self._gate2 * s:
                    core.update(y, s)
                    self._t_accept_s = t
                    if self._cand_z:
                        self._cand_t.clear()
                        self._cand_z.clear()
                    continue
            self._candidate(t, z)
            self._check_timeout(t)
        self._t_last_s = t_last

    def coast_to(self, t_s: float) -> None:
        """No pulses up to `t_s` (a dropout): only the loss-of-track timeout can change."""
        self._check_timeout(t_s)

    def _check_timeout(self, t_s: float) -> None:
        if self.tracking and t_s - self._t_accept_s > self.cfg.coast_timeout_s:
            self.tracking = False

    def _candidate(self, t_s: float, z_m: float) -> None:
        cz, ct = self._cand_z, self._cand_t
        if cz and (
            abs(z_m - cz[-1]) > self.cfg.confirm_tol_m or t_s - ct[-1] > self.cfg.confirm_max_gap_s
        ):
            cz.clear()
            ct.clear()
        cz.append(z_m)
        ct.append(t_s)
        if len(cz) >= self.cfg.confirm_pulses:
            # A new surface: restart on the confirming returns, replayed in order.
            core = self._core
            core.reset(cz[0])
            for i in range(1, len(cz)):
                dt = ct[i] - ct[i - 1]
                if dt > 0.0:
                    core.predict(dt)
                y, s = core.innovation(cz[i])
                core.update(y, s)
            self.tracking = True
            self._t_accept_s = t_s
            cz.clear()
            ct.clear()


class RawRange:
    """Filtering switched off: the last pulse is the range, the rate a finite difference."""

    def __init__(self, cfg: FilterConfig | None = None) -> None:
        self.reset()

    def reset(self) -> None:
        self.range_m = INF
        self.rate_mps = 0.0
        self.last_raw_m = math.nan
        self.tracking = False
        self._t_valid_s: float | None = None

    def feed(self, times_s: Sequence[float], ranges_m: Sequence[float]) -> None:
        """Process pulses (time stamps s; ranges m, NaN = no return)."""
        for t, z in zip(times_s, ranges_m, strict=True):
            self.last_raw_m = z
            if z != z:
                self.range_m, self.rate_mps, self.tracking = INF, 0.0, False
                self._t_valid_s = None
                continue
            if self._t_valid_s is not None and t > self._t_valid_s:
                self.rate_mps = (z - self.range_m) / (t - self._t_valid_s)
            else:
                self.rate_mps = 0.0
            self.range_m, self._t_valid_s, self.tracking = z, t, True

    def coast_to(self, t_s: float) -> None:
        """Nothing to do: without pulses the last one stands."""
