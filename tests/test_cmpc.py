"""The convex MPC baseline (sim/cmpc.py, sim/cmpc_qp.py): its QP's dynamics rows against a linearised SRB model
written here, its OSQP solution against a KKT solve, against the HKD model's own dynamics, failure handling, and
stand and trot closed loops."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg

from codegen.robot import load_robot
from conftest import ROBOTS
from hkd.abi import GRAVITY
from hkd.model import CompiledModel
from sim.closed_loop import ClosedLoop, SimOptions, run
from sim.cmpc import ConvexMPC, load_cmpc_config
from sim.cmpc_qp import NF, NS, ConvexMPCQP, QPSettings
from sim.rotations import euler_to_rotation

H = 10


def qp_for(robot_name: str, **osqp) -> tuple[ConvexMPCQP, object]:
    robot = load_robot(robot_name)
    cfg = load_cmpc_config()
    settings = QPSettings(horizon=H, dt=cfg.dt, Q=cfg.Q, alpha=cfg.alpha, mu=robot.mu,
                          f_max=cfg.f_max * robot.mass * GRAVITY, osqp={**cfg.osqp, **osqp})
    return ConvexMPCQP(robot.mass, robot.inertia, settings), robot


def standing_levers(robot) -> np.ndarray:
    """(4, 3) contact points minus CoM at the standing pose (hips over the feet)."""
    feet = robot.hip_positions + np.array([0.0, 0.0, 0.0])
    feet[:, 2] = -robot.standing_com_height
    return feet


def independent_zoh(yaw, levers, mass, inertia, dt):
    """A_d, B_d, g_d by the matrix exponential of the continuous SRB model [A B g; 0 0 0]: Euler rates
    Rz(yaw)^T omega, p' = v, omega' = I_w^-1 sum r x f, v' = sum f / m + g."""
    c, s = np.cos(yaw), np.sin(yaw)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    Iw_inv = np.linalg.inv(Rz @ inertia @ Rz.T)
    n = NS + NF + 1
    M = np.zeros((n, n))
    M[0:3, 6:9] = Rz.T
    M[3:6, 9:12] = np.eye(3)
    for j, r in enumerate(levers):
        cross = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        M[6:9, NS + 3 * j:NS + 3 * j + 3] = Iw_inv @ cross
        M[9:12, NS + 3 * j:NS + 3 * j + 3] = np.eye(3) / mass
    M[11, n - 1] = -GRAVITY
    E = scipy.linalg.expm(M * dt)
    return E[:NS, :NS], E[:NS, NS:NS + NF], E[:NS, n - 1]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_qp_dynamics_rows_are_the_exact_discretisation(seed):
    qp, robot = qp_for("a1")
    rng = np.random.default_rng(seed)
    yaws = rng.uniform(-np.pi, np.pi, H)
    levers = standing_levers(robot)[None] + rng.uniform(-0.1, 0.1, (H, 4, 3))
    M = qp._matrix(yaws, levers)
    for k in range(1, H):
        A, B, g = independent_zoh(yaws[k], levers[k], robot.mass, robot.inertia, qp.st.dt)
        rows = slice(NS * k, NS * (k + 1))
        np.testing.assert_allclose(M[rows, qp._state_columns(k - 1)], A, rtol=0, atol=1e-12)
        np.testing.assert_allclose(M[rows, qp._force_columns(k)] / qp.force_unit, B, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(M[rows, qp._state_columns(k)], -np.eye(NS))
    s0 = rng.standard_normal(NS)
    lower, upper = qp._bounds(s0, yaws[0], levers[0], np.ones((H, 4)))
    A0, _, g0 = independent_zoh(yaws[0], levers[0], robot.mass, robot.inertia, qp.st.dt)
    np.testing.assert_allclose(lower[:NS], -A0 @ s0 - g0, atol=1e-12)
    np.testing.assert_allclose(lower[NS:2 * NS], -g0, atol=1e-12)
    np.testing.assert_array_equal(lower[:qp.n_eq], upper[:qp.n_eq])
    # the fixed sparsity pattern holds every nonzero of any yaw and levers
    mask = np.zeros_like(M, dtype=bool)
    mask[qp.rows, qp.cols] = True
    assert not np.any(M[~mask]), "an entry outside the pattern OSQP was set up with"


def test_qp_model_predicts_the_hkd_step():
    """One QP step from a moving, tilted state against 30 steps of 1 ms of the generated HKD model (the project's
    nonlinear SRB) under the same forces: equal to linearisation error."""
    qp, robot = qp_for("a1")
    model = CompiledModel("a1")
    levers = standing_levers(robot)
    feet = levers + np.array([0.0, 0.0, robot.standing_com_height + robot.foot_radius])
    x = np.zeros(24)
    x[0:3], x[3:6] = [0.05, -0.03, 0.4], [0.0, 0.0, robot.standing_com_height]
    x[6:9], x[9:12] = [0.3, -0.2, 0.1], [0.2, 0.1, 0.0]
    R = euler_to_rotation(x[0:3])
    feet_world = x[3:6] + (np.array([[np.cos(0.4), -np.sin(0.4), 0], [np.sin(0.4), np.cos(0.4), 0], [0, 0, 1]])
                           @ (feet - x[3:6] * 0).T).T
    x[12:24] = feet_world.ravel()
    u = np.zeros(24)
    u[0:12] = np.tile([2.0, -1.0, robot.mass * GRAVITY / 4], 4) + np.random.default_rng(0).uniform(-5, 5, 12)
    xn = x.copy()
    for _ in range(30):
        xn = model.step(xn, u, [1, 1, 1, 1], 0.001)
    lever_now = feet_world - np.array([0.0, 0.0, robot.foot_radius]) - x[3:6]
    A, B, g = independent_zoh(x[2], lever_now, robot.mass, robot.inertia, 0.03)
    s1 = A @ np.concatenate([x[0:6], R @ x[6:9], x[9:12]]) + B @ u[0:12] + g
    Rn = euler_to_rotation(xn[0:3])
    np.testing.assert_allclose(s1[3:6], xn[3:6], atol=2e-5)  # position
    np.testing.assert_allclose(s1[9:12], xn[9:12], atol=2e-5)  # velocity
    np.testing.assert_allclose(s1[6:9], Rn @ xn[6:9], atol=0.05)  # angular velocity: small-angle model
    np.testing.assert_allclose(s1[0:3], xn[0:3], atol=2e-3)


def test_osqp_solution_solves_the_kkt_system():
    """Standing, all feet inside their friction cones at the optimum: OSQP's solution with tight tolerances is the
    solution of the equality-constrained QP's KKT system (numpy)."""
    qp, robot = qp_for("a1", eps_abs=1e-9, eps_rel=1e-9, max_iter=100000)
    s0 = np.zeros(NS)
    s0[5] = robot.standing_com_height
    s0[9] = 0.1
    s_ref = np.tile(s0, (H, 1))
    s_ref[:, 3] = 0.1 * qp.st.dt * np.arange(1, H + 1)  # moving on at 0.1 m/s
    levers = np.tile(standing_levers(robot), (H, 1, 1))
    f_ref = np.tile([0.0, 0.0, robot.mass * GRAVITY / 4], (H, 4))
    res = qp.solve(s0, s_ref, np.zeros(H), levers, np.ones((H, 4)), f_ref)
    assert res.status == "SUCCESS"
    z = qp._previous
    M = qp._matrix(np.zeros(H), levers)
    lower, _ = qp._bounds(s0, 0.0, levers[0], np.ones((H, 4)))
    friction = M[qp.n_eq:] @ z
    assert np.all(friction[np.arange(len(friction)) % 5 < 4] < -1e-3), "a friction constraint is active"
    A_eq, b_eq = M[:qp.n_eq], lower[:qp.n_eq]
    P = qp._P.toarray()
    q = np.concatenate([(-2 * qp.st.Q * s_ref).ravel(), (-2 * qp.st.alpha * qp.force_unit * f_ref).ravel()])
    kkt = np.block([[P, A_eq.T], [A_eq, np.zeros((qp.n_eq, qp.n_eq))]])
    z_ref = np.linalg.solve(kkt, np.concatenate([-q, b_eq]))[:qp.n_var]
    np.testing.assert_allclose(res.forces.ravel(), z_ref[NS * H:] * qp.force_unit, atol=1e-4)


@pytest.fixture(scope="module")
def a1_controller():
    loop = ClosedLoop(SimOptions(robot="a1", motion="trot", duration=1.0, controller="cmpc"))
    loop.run()
    return loop


def test_a_failed_qp_keeps_the_previous_forces(a1_controller):
    loop = a1_controller
    ctrl: ConvexMPC = loop.controller
    m = loop.measure(1.0)
    x = ctrl.model_state(m)
    contacts, refs = loop.reference(1.0, x)
    before, forces_before = ctrl.plan, ctrl.stance_forces(1.0, m.body).copy()
    bad = x.copy()
    bad[9] = np.nan
    report = ctrl.replan(1.0, bad, contacts, refs)
    assert (report.ok, report.status) == (False, "NONFINITE")
    ctrl.publish()
    assert ctrl.plan is before
    np.testing.assert_array_equal(ctrl.stance_forces(1.0, m.body), forces_before)
    capped = ConvexMPC(loop.robot, loop.cfg, loop.reference,
                       dataclasses.replace(load_cmpc_config(), osqp={**load_cmpc_config().osqp, "max_iter": 1}))
    capped.plan = before
    report = capped.replan(1.0, x, contacts, refs)
    assert (report.ok, report.status) == (False, "MAX_ITERATIONS")
    capped.publish()
    assert capped.plan is before


@pytest.mark.parametrize("robot_name", [pytest.param(r, marks=pytest.mark.xfail(
    strict=True, reason="cmpc's trot falls on Solo12 (docs/cmpc.md)")) if r == "solo12" else r for r in ROBOTS])
def test_cmpc_stands_and_trots(robot_name):
    stand = run(SimOptions(robot=robot_name, motion="stand", duration=2.0, controller="cmpc")).metrics
    assert not stand["fell"] and stand["height_rms_error"] < 0.02 and stand["distance"] < 0.05, stand
    trot = run(SimOptions(robot=robot_name, motion="trot", duration=4.0, controller="cmpc")).metrics
    assert not trot["fell"], trot
    assert trot["vel_rms_error"] < 0.1 and trot["height_rms_error"] < 0.02, trot
    assert trot["distance"] > 0.8 * 0.5 * (4.0 - 0.3), trot
    assert set(trot["status_counts"]) == {"SUCCESS"}, trot["status_counts"]


def test_push_bisection_finds_the_threshold(monkeypatch):
    """sim.compare's largest_push brackets the impulse at which a run starts to fall, to PUSH_MAX / 2^steps."""
    import sim.compare as compare

    threshold = 17.3
    monkeypatch.setattr(compare, "survives_push", lambda robot, ctrl, d, impulse, mass: impulse <= threshold)
    mass = 13.741
    found = compare.largest_push("a1", "hkd", (1.0, 0.0), mass)
    assert threshold - compare.PUSH_MAX * mass / 2 ** compare.PUSH_STEPS <= found <= threshold
    monkeypatch.setattr(compare, "survives_push", lambda *a: True)
    assert compare.largest_push("a1", "hkd", (1.0, 0.0), mass) == compare.PUSH_MAX * mass
