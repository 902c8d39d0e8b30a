"""A discrete PID with output limits, anti-windup and a filtered derivative.

Used three times: the left and right avoidance PIDs (identical but for their output sign,
paper sec. 2.4) and the waypoint autopilot's heading PID (eq. 8).
"""

from __future__ import annotations

import math

from .config import PIDConfig

TWO_PI = 2.0 * math.pi


class PID:
    """u = sign * (kp e + ki integral(e) + kd de/dt), limited to +/- output_limit.

    * Anti-windup by conditional integration: the integral does not grow while the output is
      saturated in the direction the error pushes; it is also clamped to
      ``|ki * integral| <= integral_limit``.
    * The derivative is of the input, first-order filtered with ``derivative_tau_s`` (0 = raw);
      the first sample after a reset has no derivative (no kick on activation).
    * ``reset_on_zero``: an input of exactly 0 resets the state and outputs exactly 0. The
      avoidance PIDs need it: their input is 0 whenever the saturation (eq. 5) sees no threat,
      and the logic controller returns to the autopilot only on a PID output of exactly 0,
      which a lingering integral would otherwise prevent.
    * ``angular``: the input is an angle; its differences are wrapped to (-pi, pi] so a heading
      error crossing +/-180 deg gives no derivative spike.
    """

    def __init__(
        self,
        cfg: PIDConfig,
        sign: float = 1.0,
        reset_on_zero: bool = False,
        angular: bool = False,
    ) -> None:
        if sign not in (1.0, -1.0):
            raise ValueError(f"sign = {sign!r}: expected +1 or -1")
        self.cfg = cfg
        self.sign = sign
        self.reset_on_zero = reset_on_zero
        self.angular = angular
        self.reset()

    def reset(self) -> None:
        self.integral = 0.0
        self.derivative = 0.0
        self._prev: float | None = None

    def step(self, e: float, dt_s: float) -> float:
        """Advance by `dt_s` seconds with input `e`; returns the limited output."""
        cfg = self.cfg
        if self.reset_on_zero and e == 0.0:
            self.reset()
            return 0.0
        if self._prev is not None and dt_s > 0.0:
            de = e - self._prev
            if self.angular:
                de = math.pi - (math.pi - de) % TWO_PI
            raw = de / dt_s
            if cfg.derivative_tau_s > 0.0:
                self.derivative += dt_s / (cfg.derivative_tau_s + dt_s) * (raw - self.derivative)
            else:
                self.derivative = raw
        self._prev = e
        limit = cfg.output_limit
        pd = cfg.kp * e + cfg.kd * self.derivative
        if cfg.ki > 0.0 and dt_s > 0.0:
            unsat = pd + cfg.ki * self.integral
            # Conditional integration: skip while saturated and e pushes further out.
            if abs(unsat) < limit or unsat * e < 0.0:
                self.integral += e * dt_s
                i_max = cfg.integral_limit / cfg.ki
                self.integral = min(max(self.integral, -i_max), i_max)
        u = pd + cfg.ki * self.integral
        u = min(max(u, -limit), limit)
        return self.sign * u
