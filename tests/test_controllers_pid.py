"""The PID: gains, sign, limits, anti-windup, reset on zero, derivative, angular input."""

from __future__ import annotations

import math

import pytest

from sim3d.controllers.config import PIDConfig
from sim3d.controllers.pid import PID


def test_proportional_and_sign():
    cfg = PIDConfig(kp=0.02, output_limit=1.0)
    assert PID(cfg).step(-10.0, 0.02) == pytest.approx(-0.2)
    assert PID(cfg, sign=-1.0).step(-10.0, 0.02) == pytest.approx(0.2)


def test_output_limit():
    pid = PID(PIDConfig(kp=1.0, output_limit=0.5), sign=-1.0)
    assert pid.step(-10.0, 0.02) == 0.5


def test_integral_and_conditional_integration_anti_windup():
    pid = PID(PIDConfig(kp=0.0, ki=1.0, output_limit=0.5))
    for _ in range(10):
        u = pid.step(1.0, 0.01)
    assert u == pytest.approx(0.1)  # ki * sum(e dt)
    for _ in range(1000):  # 10 s of saturation
        u = pid.step(1.0, 0.01)
    assert u == 0.5 and pid.integral == pytest.approx(0.5, abs=0.011)  # no windup
    u = pid.step(-1.0, 0.01)  # reversal leaves saturation at once
    assert u < 0.5


def test_integral_clamp():
    pid = PID(PIDConfig(ki=1.0, output_limit=10.0, integral_limit=0.2))
    for _ in range(100):
        u = pid.step(1.0, 0.01)
    assert u == pytest.approx(0.2)


def test_reset_on_zero_returns_exact_zero_and_forgets():
    pid = PID(PIDConfig(kp=0.1, ki=1.0, kd=0.1, output_limit=1.0), reset_on_zero=True)
    for _ in range(20):
        pid.step(-5.0, 0.02)
    assert pid.step(0.0, 0.02) == 0.0 and pid.integral == 0.0
    # and no derivative kick when it wakes up again
    assert pid.step(-5.0, 0.02) == pytest.approx(0.1 * -5.0 + 1.0 * -5.0 * 0.02)


def test_without_reset_on_zero_the_integral_lingers():
    pid = PID(PIDConfig(ki=1.0, output_limit=1.0))
    for _ in range(20):
        pid.step(-5.0, 0.02)
    assert pid.step(0.0, 0.02) != 0.0


def test_derivative_raw_and_filtered():
    raw = PID(PIDConfig(kd=1.0, output_limit=100.0))
    raw.step(0.0, 0.1)
    assert raw.step(1.0, 0.1) == pytest.approx(10.0)
    filt = PID(PIDConfig(kd=1.0, output_limit=100.0, derivative_tau_s=0.1))
    filt.step(0.0, 0.1)
    assert filt.step(1.0, 0.1) == pytest.approx(5.0)  # dt / (tau + dt) = 0.5


def test_angular_input_has_no_derivative_spike_across_180_deg():
    pid = PID(PIDConfig(kd=1.0, output_limit=100.0), angular=True)
    pid.step(math.radians(179.0), 0.1)
    assert pid.step(math.radians(-179.0), 0.1) == pytest.approx(math.radians(2.0) / 0.1)


def test_bad_sign_and_bad_config():
    with pytest.raises(ValueError, match="sign"):
        PID(PIDConfig(), sign=2.0)
    with pytest.raises(ValueError, match=r"kp = -1\.0: expected"):
        PIDConfig(kp=-1.0)
