"""The HKD dynamics (paper eq. 1) and the public state/control conventions, against hand-computed physics."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from codegen.model import GRAVITY
from codegen.robot import load_robot

DT = 0.01


def R_of(theta) -> np.ndarray:
    """World-from-body rotation R = Rz(yaw) Ry(pitch) Rx(roll), via scipy's intrinsic 'ZYX'."""
    return Rotation.from_euler("ZYX", [theta[2], theta[1], theta[0]]).as_matrix()


def standing_state(robot, rng, contact=(1, 1, 1, 1)) -> np.ndarray:
    x = np.zeros(24)
    x[0:3] = rng.uniform(-0.3, 0.3, 3)
    x[3:6] = [0.2, -0.1, robot.standing_com_height]
    x[6:9] = rng.uniform(-1, 1, 3)
    x[9:12] = rng.uniform(-1, 1, 3)
    for j in range(4):
        if contact[j]:
            x[12 + 3 * j: 15 + 3 * j] = x[3:6] + robot.hip_positions[j] + [0, 0, -robot.standing_com_height + 0.02]
        else:
            x[12 + 3 * j: 15 + 3 * j] = robot.q_default[j]
    return x


@pytest.mark.parametrize("leg", range(4))
def test_single_stance_leg_newton_euler(compiled, leg):
    """One stance leg pushing: compare (x+ - x)/dt with Newton-Euler computed here by hand."""
    rb = load_robot(compiled.name)
    rng = np.random.default_rng(leg)
    s = np.zeros(4)
    s[leg] = 1
    for _ in range(100):
        x = standing_state(rb, rng, s)
        u = np.zeros(24)
        lam = np.array([rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(0, 150)])
        u[3 * leg: 3 * leg + 3] = lam
        u[12:] = rng.uniform(-3, 3, 12)
        xdot = (compiled.step(x, u, s, DT) - x) / DT
        R, I, om = R_of(x[0:3]), rb.inertia, x[6:9]
        contact = x[12 + 3 * leg: 15 + 3 * leg] - [0, 0, rb.foot_radius]
        torque_world = np.cross(contact - x[3:6], lam)
        omdot = np.linalg.solve(I, R.T @ torque_world - np.cross(om, I @ om))
        vdot = np.array([0, 0, -GRAVITY]) + lam / rb.mass
        np.testing.assert_allclose(xdot[3:6], x[9:12], atol=1e-12)
        np.testing.assert_allclose(xdot[6:9], omdot, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(xdot[9:12], vdot, rtol=1e-12, atol=1e-12)
        for j in range(4):  # stance foot fixed (1e), swing joints integrate uJ (1f)
            want = np.zeros(3) if s[j] else u[12 + 3 * j: 15 + 3 * j]
            np.testing.assert_allclose(xdot[12 + 3 * j: 15 + 3 * j], want, atol=1e-12)


def test_euler_rates_integrate_body_angular_velocity(compiled):
    """theta_dot = T(theta) omega with omega in the body frame: R(theta + dt theta_dot) ~ R(theta) exp(dt [omega])."""
    rng = np.random.default_rng(11)
    for _ in range(50):
        x = standing_state(load_robot(compiled.name), rng, (0, 0, 0, 0))
        h = 1e-6
        x1 = compiled.step(x, np.zeros(24), [0, 0, 0, 0], h)
        want = R_of(x[0:3]) @ Rotation.from_rotvec(h * x[6:9]).as_matrix()
        np.testing.assert_allclose(R_of(x1[0:3]), want, atol=1e-10)


def test_rotation_convention_roll_pitch_yaw(compiled):
    """x[0:3] = (roll, pitch, yaw): a pure yaw turns the FR hip about world z, a pure roll about body x."""
    rb = load_robot(compiled.name)
    q = rb.q_default[0]
    base = np.zeros(24)
    foot0 = compiled.foot_position(base, 0, q)
    yaw = base.copy()
    yaw[2] = np.pi / 2
    np.testing.assert_allclose(compiled.foot_position(yaw, 0, q), [-foot0[1], foot0[0], foot0[2]], atol=1e-12)
    roll = base.copy()
    roll[0] = np.pi / 2
    np.testing.assert_allclose(compiled.foot_position(roll, 0, q), [foot0[0], -foot0[2], foot0[1]], atol=1e-12)


def test_swing_grf_has_no_effect_and_gravity_in_flight(compiled):
    rng = np.random.default_rng(3)
    x = standing_state(load_robot(compiled.name), rng, (0, 0, 0, 0))
    u = rng.uniform(-50, 50, 24)
    x1 = compiled.step(x, u, [0, 0, 0, 0], DT)
    u2 = u.copy()
    u2[0:12] = 0
    np.testing.assert_array_equal(x1, compiled.step(x, u2, [0, 0, 0, 0], DT))
    np.testing.assert_allclose(x1[9:12], x[9:12] + DT * np.array([0, 0, -GRAVITY]), atol=1e-14)


def test_standing_grf_reference_balances_gravity(compiled):
    """Eq. (4): lambda_ref = m g / n_stance; with it, a level standing robot has zero linear acceleration."""
    rb = load_robot(compiled.name)
    for s in ([1, 1, 1, 1], [1, 0, 0, 1], [0, 1, 0, 0]):
        (lam,) = compiled.fn["grf_reference"](np.array(s, dtype=float))
        np.testing.assert_allclose(lam.reshape(4, 3).sum(axis=0), [0, 0, rb.mass * GRAVITY], rtol=1e-14)
        np.testing.assert_array_equal(lam.reshape(4, 3)[np.array(s) == 0], 0)
    (lam,) = compiled.fn["grf_reference"](np.zeros(4))
    assert not lam.any()
