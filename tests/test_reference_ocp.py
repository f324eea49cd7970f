"""The CasADi + ipopt reference solution of the HKD-MPC OCP (paper eq. 8) that HS-DDP will be compared against."""

from __future__ import annotations

import numpy as np
import pytest

from codegen import load_robot
from codegen.model import GRAVITY, NGRF, NLEG
from codegen.reference_ocp import (
    OCPSettings,
    default_weights,
    evaluate_objective,
    initial_guess,
    make_reference,
    solve_reference,
    standing_schedule,
    standing_state,
    switches,
    touchdowns,
    trot_schedule,
)

SETTINGS = OCPSettings()


@pytest.fixture(scope="module")
def robot(robot_name):
    return load_robot(robot_name)


@pytest.fixture(scope="module")
def standing(robot):
    x0, c = standing_state(robot), standing_schedule(SETTINGS.N)
    refs = make_reference(robot, x0, c, SETTINGS)
    return x0, c, refs, solve_reference(robot, x0, c, refs, SETTINGS)


@pytest.fixture(scope="module")
def trot(robot):
    x0, c = standing_state(robot), trot_schedule(SETTINGS.N)
    refs = make_reference(robot, x0, c, SETTINGS)
    return x0, c, refs, solve_reference(robot, x0, c, refs, SETTINGS)


def test_default_weights_follow_the_authors_table():
    w, wt = default_weights()
    np.testing.assert_array_equal(w[0:3], [5, 4, 1])  # their (yaw, pitch, roll) = (1, 4, 5), ours (roll, pitch, yaw)
    np.testing.assert_array_equal(w[3:12], [1, 1, 30, 0.2, 0.2, 0.2, 4, 1, 0.5])
    np.testing.assert_array_equal(w[12:25], [0.2] * 3 + [60, 20, 0] + [0.2] * 3 + [0.1] * 3 + [1e-3])
    np.testing.assert_array_equal(wt[0:3], [40, 20, 20])
    np.testing.assert_array_equal(wt[15:18], [1200, 400, 0])
    with pytest.raises(ValueError):
        SETTINGS.w[0] = 1.0  # read-only


def test_schedules():
    c = standing_schedule(50)
    assert c.shape == (51, 4) and c.all() and switches(c) == []
    t = trot_schedule(50)
    assert t.shape == (51, 4)
    assert switches(t) == [4, 29]
    assert touchdowns(t) == [(29, 1), (29, 2)]  # FL and RR land while FR and RL take off
    f = trot_schedule(50, stance_steps=16, flight_steps=4)
    assert (f[21:25] == 0).all() and touchdowns(f)[:2] == [(24, 1), (24, 2)]


def test_standing_solution(robot, standing):
    x0, c, refs, sol = standing
    print(f"{robot.name} standing: {sol.status}, {sol.iterations} it, {sol.solve_time:.3f} s, J = {sol.cost:.8g}")
    assert sol.status == "Solve_Succeeded"
    assert sol.dynamics_defect < 1e-8
    assert sol.touchdowns == () and sol.touchdown_violation == 0.0
    assert np.max(np.abs(sol.X[:, 5] - refs[:, 5])) < 0.01
    fz_total = sol.U[:, [3 * j + 2 for j in range(NLEG)]].sum(axis=1)
    assert abs(fz_total.mean() / (robot.mass * GRAVITY) - 1) < 0.05
    assert sol.cost == pytest.approx(evaluate_objective(robot, sol.X, sol.U, c, refs, SETTINGS), rel=1e-12, abs=1e-12)
    assert sol.cost == pytest.approx(sol.running_cost + sol.barrier_cost + sol.terminal_cost, rel=1e-12)


def test_trot_solution(robot, trot, symbolic):
    x0, c, refs, sol = trot
    print(f"{robot.name} trot: {sol.status}, {sol.iterations} it, {sol.solve_time:.3f} s, J = {sol.cost:.8g}, "
          f"lambda_td = {sol.touchdown_multipliers}")
    assert sol.status == "Solve_Succeeded"
    assert len(sol.touchdowns) >= 1 and all(0 < k < SETTINGS.N - 1 for k, _ in sol.touchdowns)
    assert sol.touchdown_violation < 1e-6
    assert sol.dynamics_defect < 1e-8
    g_fn = symbolic["grf_constraints"]
    for k in range(SETTINGS.N):
        g = np.asarray(g_fn(sol.U[k], c[k].astype(float))[0]).ravel()
        for j in range(NLEG):
            if c[k, j]:
                assert np.all(g[NGRF * j: NGRF * (j + 1)] > 0), (k, j, g[NGRF * j: NGRF * (j + 1)])
    X_roll, U_roll = initial_guess(robot, x0, c, SETTINGS, method="rollout")
    assert sol.cost < evaluate_objective(robot, X_roll, U_roll, c, refs, SETTINGS)
    assert sol.cost == pytest.approx(evaluate_objective(robot, sol.X, sol.U, c, refs, SETTINGS), rel=1e-12, abs=1e-12)


def test_warm_start_from_solution_stays_put(robot, trot):
    x0, c, refs, sol = trot
    again = solve_reference(robot, x0, c, refs, SETTINGS, warm_start=sol)
    assert again.status == "Solve_Succeeded" and again.iterations <= 3
    assert again.cost == pytest.approx(sol.cost, rel=1e-9, abs=1e-9)
    np.testing.assert_allclose(again.U, sol.U, atol=1e-5)


def test_standing_optimum_does_not_depend_on_the_guess(robot, standing):
    x0, c, refs, sol = standing
    other = solve_reference(robot, x0, c, refs, SETTINGS, warm_start=initial_guess(robot, x0, c, SETTINGS, "rollout"))
    assert other.status == "Solve_Succeeded"
    assert other.cost == pytest.approx(sol.cost, rel=1e-8, abs=1e-8)


# ---- fatrop: same OCP, stage-structured ordering; must agree with ipopt ------------------------------------------
@pytest.fixture(scope="module")
def a1():
    return load_robot("a1")


def _fatrop_vs_ipopt(robot, contacts, settings):
    x0 = standing_state(robot)
    refs = make_reference(robot, x0, contacts, settings)
    ip = solve_reference(robot, x0, contacts, refs, settings)
    fa = solve_reference(robot, x0, contacts, refs, settings, solver="fatrop")
    print(f"{robot.name} N={settings.N}: ipopt {ip.iterations} it {ip.solve_time:.3f} s, "
          f"fatrop {fa.iterations} it {fa.solve_time:.3f} s, J = {ip.cost:.10g} / {fa.cost:.10g}")
    assert ip.solver == "ipopt" and fa.solver == "fatrop"
    assert ip.success and fa.success, (ip.status, fa.status)
    assert fa.status == "Solve_Succeeded"
    assert fa.cost == pytest.approx(ip.cost, rel=1e-6)
    assert np.max(np.abs(fa.X - ip.X)) < 1e-4
    assert fa.dynamics_defect < 1e-8
    assert fa.touchdowns == ip.touchdowns
    assert fa.touchdown_violation < 1e-6
    return ip, fa


def test_fatrop_matches_ipopt_standing(a1):
    st = OCPSettings(N=20)
    ip, fa = _fatrop_vs_ipopt(a1, standing_schedule(st.N), st)
    assert fa.touchdowns == () and fa.touchdown_multipliers.shape == (0,)


def test_fatrop_matches_ipopt_trot_with_touchdown(a1):
    st = OCPSettings(N=30)
    c = trot_schedule(st.N, stance_steps=15, lead_in=5)
    assert touchdowns(c) == [(19, 1), (19, 2)]  # inside the horizon
    ip, fa = _fatrop_vs_ipopt(a1, c, st)
    # the interleaved constraint rows of fatrop are mapped back to touchdowns() order
    assert fa.touchdown_multipliers.shape == (2,)
    np.testing.assert_allclose(fa.touchdown_multipliers, ip.touchdown_multipliers, rtol=1e-4, atol=1e-6)
    assert np.all(np.abs(ip.touchdown_multipliers) > 1e-3)  # active: the comparison means something


def test_fatrop_reports_failure_and_unknown_solver(a1):
    st = OCPSettings(N=20, max_iter=1)
    c = trot_schedule(st.N, stance_steps=10, lead_in=5)
    x0 = standing_state(a1)
    refs = make_reference(a1, x0, c, st)
    fa = solve_reference(a1, x0, c, refs, st, solver="fatrop")
    assert not fa.success and fa.status.startswith("Failed")
    with pytest.raises(ValueError, match="'snopt'"):
        solve_reference(a1, x0, c, refs, st, solver="snopt")
