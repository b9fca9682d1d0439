"""PID: step response, clamp, anti-windup, no derivative kick, dt from stamps."""

from __future__ import annotations

import pytest

from floorsight.control.pid import PID
from floorsight.errors import InvalidParameterError

DT = 50_000_000  # 50 ms


def simulate(pid: PID, setpoint: float, steps: int, tau: float = 0.5,
             disturbance: float = 0.0) -> list[float]:
    """A first-order plant y' = (u + disturbance - y) / tau under the controller."""
    y, ys = 0.0, []
    for k in range(steps):
        u = pid.update(setpoint, y, k * DT)
        y += (u + disturbance - y) / tau * DT * 1e-9
        ys.append(y)
    return ys


def test_p_only_leaves_a_steady_error_and_pi_removes_it():
    p_only = simulate(PID(kp=2.0), 1.0, 400)
    assert p_only[-1] == pytest.approx(2.0 / 3.0, abs=0.01)         # kp / (1 + kp)
    pi = simulate(PID(kp=2.0, ki=2.0), 1.0, 400)
    assert pi[-1] == pytest.approx(1.0, abs=0.01)


def test_pid_step_response_settles_without_large_overshoot():
    ys = simulate(PID(kp=3.0, ki=3.0, kd=0.1), 1.0, 400)
    assert max(ys) < 1.15 and abs(ys[-1] - 1.0) < 0.01


def test_output_is_clamped():
    pid = PID(kp=100.0, output_limit=1.82)
    assert pid.update(1.0, 0.0, 0) == 1.82
    assert pid.update(-1.0, 0.0, DT) == -1.82


def test_anti_windup_recovers_quickly_after_saturation():
    pid = PID(kp=1.0, ki=5.0, output_limit=1.0)
    for k in range(200):                    # a long time far from the setpoint, saturated
        pid.update(10.0, 0.0, k * DT)
    assert abs(pid.integral) <= 1.0
    # The error changes sign: the output must follow within a few steps, not unwind a
    # huge integral first.
    outs = [pid.update(-1.0, 0.0, (200 + k) * DT) for k in range(5)]
    assert outs[-1] < 0


def test_no_derivative_kick_on_a_setpoint_jump():
    pid = PID(kp=1.0, kd=5.0)
    pid.update(0.0, 0.0, 0)
    u = pid.update(1.0, 0.0, DT)             # setpoint jumps, measurement unchanged
    assert u == pytest.approx(1.0)           # kp * error only
    u = pid.update(1.0, 0.1, 2 * DT)         # measurement moves: damping
    assert u == pytest.approx(0.9 - 5.0 * 0.1 / 0.05)


def test_time_step_comes_from_the_stamps():
    a, b = PID(kp=0.0, ki=1.0), PID(kp=0.0, ki=1.0)
    for k in range(11):
        a.update(1.0, 0.0, k * DT)
        b.update(1.0, 0.0, k * 2 * DT)
    assert a.integral == pytest.approx(0.5) and b.integral == pytest.approx(1.0)
    assert a.update(1.0, 0.0, 10 * DT) == pytest.approx(0.5)   # a repeated stamp adds nothing


def test_bad_limit():
    with pytest.raises(InvalidParameterError):
        PID(kp=1.0, output_limit=0.0)
