"""The leg limits of the OCP (codegen/model.py, limb_barrier): stance joint torques and the foot's reach.

On problems where the unconstrained optimum breaks a limit, HS-DDP (the generated C) must find the optimum of the
same OCP as ipopt (barrier in the objective), and that optimum must sit at the limit found by ipopt with the limits
as hard constraints. Derivatives of the barrier against finite differences and generated against symbolic are in
test_derivatives.py and test_generated.py, which cover the running cost with random limit weights."""

from __future__ import annotations

import numpy as np
import pytest

from codegen.layout import REFERENCE, TERMINAL_WEIGHTS as WT, WEIGHTS
from codegen.reference_ocp import (OCPSettings, _functions, default_weights, make_reference, solve_reference,
                                   standing_schedule, standing_state)
from codegen.robot import load_robot
from hkd.model import CompiledModel
from hkd.solver import MPC

N = 20
LIMIT_WEIGHT = 0.1  # the shipped controller.toml value


def _problem(kind: str):
    """(robot, x0, contacts, refs, w with the limit active): a push asking for 5 m g and a rise (torque), or a
    height reference 0.2 m above standing (reach)."""
    robot = load_robot("a1")
    x0, c = standing_state(robot), standing_schedule(N)
    w, _ = default_weights()
    w[WEIGHTS.grf.slice] = 1e-3  # the controller's GRF weight: the authors' 0.2 N^-2 pins the forces to eq. (4)
    refs = make_reference(robot, x0, c, OCPSettings(N=N, w=w))
    if kind == "torque":
        refs[:, REFERENCE.grf.slice] *= 5.0
        refs[:, REFERENCE.body.offset + 5] += 0.05
    else:
        refs[:, REFERENCE.body.offset + 5] += 0.2
    return robot, x0, c, refs, w


def _rows(robot, sol, c, refs, w, kind: str) -> np.ndarray:
    """The limit rows of the problem's kind (1 - ratio^2 >= 0) at every stance node of a solution (reach: the
    terminal node too; its row does not depend on the controls)."""
    F = _functions(robot)
    out = []
    for k in range(N if kind == "torque" else N + 1):
        u = sol[1][k] if k < N else np.zeros_like(sol[1][0])
        g = np.asarray(F["limb_constraints"](sol[0][k], u, c[k].astype(float), refs[k], w)).reshape(4, 4)
        out.append(g[:, 0:3] if kind == "torque" else g[:, 3:4])
    return np.array(out)


def _with_limits(w, kind: str, ratio: float, weight: float) -> np.ndarray:
    w = w.copy()
    w[WEIGHTS.limb_barrier.offset] = weight
    w[WEIGHTS.torque_fraction.offset] = ratio if kind == "torque" else 1.0
    w[WEIGHTS.reach_fraction.offset] = ratio if kind == "reach" else 1.0
    return w


def _terminal(w) -> np.ndarray:
    """The terminal weights with the running limit weight and reach fraction, as sim/config.py sets them."""
    _, wt = default_weights()
    wt[WT.limb_barrier.offset], wt[WT.reach_fraction.offset] = w[WEIGHTS.limb_barrier.offset], \
        w[WEIGHTS.reach_fraction.offset]
    return wt


@pytest.mark.parametrize("kind", ["torque", "reach"])
def test_ddp_finds_the_limited_optimum_that_ipopt_finds(kind):
    robot, x0, c, refs, w = _problem(kind)
    # the unconstrained optimum and its largest use of the limit (ratio of torque to tau_max, of reach to reach)
    w0 = _with_limits(w, kind, 1.0, 0.0)
    free = solve_reference(robot, x0, c, refs, OCPSettings(N=N, w=w0, w_terminal=_terminal(w0)))
    used = float(np.sqrt(1 - _rows(robot, (free.X, free.U), c, refs, _with_limits(w, kind, 1.0, 0.0), kind).min()))
    limit = 0.8 * used  # a limit the free optimum breaks by 25 %
    wl = _with_limits(w, kind, limit, LIMIT_WEIGHT)
    wt = _terminal(wl)
    st = OCPSettings(N=N, w=wl, w_terminal=wt)
    soft = solve_reference(robot, x0, c, refs, st)
    hard = solve_reference(robot, x0, c, refs, st, hard_limits=True)
    assert free.success and soft.success and hard.success
    mpc = MPC("a1", N=N, dt=st.dt, replan_iterations=3, barrier_eps=st.eps, barrier_delta=st.delta,
              max_iterations=100)
    info = mpc.init(x0, 0.0, c, refs, wl, wt)
    plan = mpc.plan()
    assert info.ok, info.status_name
    # HS-DDP = ipopt on the same OCP
    assert abs(info.cost - soft.cost) <= 1e-6 * abs(soft.cost)
    assert np.abs(plan.U - soft.U).max() < 1e-2  # N and rad/s
    # the hard optimum sits on the limit; the relaxed barrier's within 3 % of it, on the feasible side
    g_hard = _rows(robot, (hard.X, hard.U), c, refs, wl, kind)
    g_ddp = _rows(robot, (plan.X, plan.U), c, refs, wl, kind)
    assert g_hard.min() > -1e-6 and g_hard.min() < 1e-3
    ratio_ddp = np.sqrt(1 - g_ddp.min())  # of the limit
    assert 0.97 < ratio_ddp <= 1.0, ratio_ddp
    # and the limit changed the plan: the free optimum used 25 % more
    assert used / limit > 1.24


def test_a_zero_weight_switches_the_limits_off_exactly():
    """Weight 0 gives 0 even where the rows overflow (fractions of 0, forces of 1e150): the runtime accepts such
    weights, and 0 * inf would be NaN."""
    robot = load_robot("a1")
    x0 = standing_state(robot)
    w, _ = default_weights()
    w[WEIGHTS.grf.slice] = 1e-3
    refs = make_reference(robot, x0, standing_schedule(1), OCPSettings(N=1, w=w))
    f = CompiledModel("a1").fn["running_cost"]
    u = np.zeros(24)
    u[0:12] = 1e150  # the cost itself stays finite (|u|^2 = 1e300); the limit rows overflow to inf
    s = np.ones(4)
    off = _with_limits(w, "torque", 0.0, 0.0)
    off[WEIGHTS.reach_fraction.offset] = 0.0
    l_off = f(x0, u, s, refs[0], off, 0.01)[0]
    no_limits = w.copy()
    no_limits[WEIGHTS.limb_barrier.offset] = 0.0
    assert np.isfinite(l_off).all() and np.array_equal(l_off, f(x0, u, s, refs[0], no_limits, 0.01)[0])
    on = off.copy()
    on[WEIGHTS.limb_barrier.offset] = LIMIT_WEIGHT
    assert not np.isfinite(f(x0, u, s, refs[0], on, 0.01)[0]).all()  # the rows do overflow: the test can fail
