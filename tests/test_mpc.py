"""HS-DDP runtime (runtime_c/) against references: dense KKT on an LQ problem, CasADi + ipopt on the HKD OCP,
finite differences of the optimal cost, the converged solution for replans; and its error handling."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from codegen import load_robot
from hkd.paths import BUILD_DIR
from codegen.reference_ocp import (
    OCPSettings,
    make_reference,
    solve_reference,
    standing_schedule,
    standing_state,
    touchdowns,
    trot_schedule,
)
from conftest import ROBOTS
from lq_model import LQModel, lq_reference, random_lq
from sim.config import load_config
from hkd.abi import NREF, NW, NWT, STATUS, STATUS_NAMES
from hkd.solver import MPC

SET = OCPSettings()
TIGHT = dict(cost_tolerance=1e-12, constraint_tolerance=1e-8)
REPLAN_MARGIN = 0.02  # documented in README: 3-iteration replan cost within 2% of the converged optimum


def schedule(name: str, N: int) -> np.ndarray:
    if name == "stand":
        return standing_schedule(N)
    if name == "trot":  # 5 steps of four legs, diagonal pairs of N/2 steps: a touchdown inside the horizon
        return trot_schedule(N, stance_steps=N // 2, lead_in=5)
    raise ValueError(name)


def case(robot_name: str, sched: str, N: int = 50, vx: float = 0.0):
    robot = load_robot(robot_name)
    st = OCPSettings(N=N)
    c = schedule(sched, N)
    x0 = standing_state(robot, c[0])
    refs = make_reference(robot, x0, c, st, vx=vx)
    return robot, st, c, x0, refs


# ---- linear-quadratic problem: one sweep is exact ---------------------------------------------------------------
@pytest.mark.parametrize("seed", [0, 1])
def test_lq_one_sweep_matches_dense_kkt(seed):
    p = random_lq(seed)
    N = 20
    lq = LQModel(p)
    m = MPC("a1", model=lq.address, N=N, dt=p.dt, max_iterations=1)
    x0 = np.random.default_rng(100 + seed).standard_normal(24)
    c = np.ones((N + 1, 4), dtype=int)  # all stance: the 12 GRF controls act, the joint commands are eliminated
    info = m.init(x0, 0.0, c, np.zeros((N + 1, NREF)), np.zeros(NW), np.zeros(NWT), u_guess=np.zeros((N, 24)))
    assert info.iterations == 1 and info.ok, info
    X, U, cost, grad, K0 = lq_reference(p, x0, N, np.arange(12))
    plan = m.plan()
    for name, got, want in (("X", plan.X, X), ("U", plan.U, U), ("K0", plan.K[0], K0), ("Vx0", plan.Vx0, grad)):
        err = np.max(np.abs(got - want))
        assert err <= 1e-9 * max(1.0, np.max(np.abs(want))), f"{name}: max error {err:.3g}"
    assert abs(info.cost - cost) <= 1e-9 * max(1.0, abs(cost))
    assert np.all(plan.U[:, 12:] == 0.0), "eliminated controls must stay exactly zero"


# ---- the HKD OCP against CasADi + ipopt ---------------------------------------------------------------------------
@pytest.mark.parametrize("robot_name", ROBOTS)
@pytest.mark.parametrize("sched,weights", [("stand", "authors"), ("trot", "authors"), ("trot", "controller")])
def test_converged_solution_matches_ipopt(robot_name, sched, weights):
    """authors: the weight table of the authors' implementation notes; controller: sim/controller.toml (what runs)."""
    robot, st, c, x0, refs = case(robot_name, sched, vx=0.3 if sched == "trot" else 0.0)
    if weights == "controller":
        cfg = load_config()
        st = OCPSettings(N=st.N, w=cfg.w, w_terminal=cfg.w_terminal)
    m = MPC(robot_name, constraint_tolerance=1e-4)
    info = m.init(x0, 0.0, c, refs, st.w, st.w_terminal)
    assert info.status == STATUS["SUCCESS"], info
    ref = solve_reference(robot, x0, c, refs, st)
    assert ref.success, ref.status
    assert abs(info.cost - ref.cost) <= 1e-3 * max(1.0, abs(ref.cost)), (info.cost, ref.cost)
    assert info.max_violation <= 1e-3 and ref.touchdown_violation <= 1e-3
    if sched == "trot":
        assert len(touchdowns(c)) > 0
        plan = m.plan()
        lam = np.array([plan.lambda_td[k, j] for k, j in touchdowns(c)])
        # AL multipliers approach ipopt's (same sign convention J + lambda h)
        np.testing.assert_allclose(lam, ref.touchdown_multipliers, rtol=0.05, atol=0.05)


@pytest.mark.parametrize("robot_name", ROBOTS)
def test_value_gradient_across_reset_matches_finite_differences(robot_name):
    """Vx0 of the backward sweep (propagated through the touchdown/takeoff reset Jacobians and the AL terms)
    is the gradient of the optimal cost w.r.t. the initial state."""
    robot, st, c, x0, refs = case(robot_name, "trot", N=30, vx=0.3)
    assert touchdowns(c), "the horizon must contain a touchdown"
    m = MPC(robot_name, N=30, **TIGHT)
    info = m.init(x0, 0.0, c, refs, st.w, st.w_terminal)
    assert info.status == STATUS["SUCCESS"], info
    g = m.plan().Vx0
    eps = 1e-5
    fd = np.zeros(24)
    for i in range(24):
        costs = []
        for sgn in (1, -1):
            x = x0.copy()
            x[i] += sgn * eps
            r = MPC(robot_name, N=30, **TIGHT).init(x, 0.0, c, refs, st.w, st.w_terminal)
            assert r.status == STATUS["SUCCESS"], r
            costs.append(r.cost)
        fd[i] = (costs[0] - costs[1]) / (2 * eps)
    np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-5 * np.max(np.abs(fd)))


@pytest.mark.parametrize("robot_name", ROBOTS)
def test_inexact_inner_solves_reach_the_exact_schedules_solution(robot_name):
    """al_inner_tolerance (inexact inner solves while a touchdown is violated) ends at a solution as converged as the
    exact schedule's (al_inner_tolerance = cost_tolerance): both SUCCESS within the touchdown tolerance, both costs
    within 1e-4 relative of a tight reference solve (cost and inner tolerance 1e-12; seen: at most 6e-7 on A1, Mini
    Cheetah, Go1 and Go2, 4e-5 on Solo12, whose small cost moves with the touchdown violation left inside the 1e-3
    tolerance), and no more iterations (Mini Cheetah: 8 against 10)."""
    robot, st, c, x0, refs = case(robot_name, "trot", vx=0.3)
    assert touchdowns(c)
    runs = {}
    for label, cost_tol, inner_tol in (("reference", 1e-12, 1e-12), ("exact", 1e-6, 1e-6), ("inexact", 1e-6, 1e-4)):
        m = MPC(robot_name, cost_tolerance=cost_tol, al_inner_tolerance=inner_tol, max_iterations=200)
        runs[label] = m.init(x0, 0.0, c, refs, st.w, st.w_terminal)
        assert runs[label].status == STATUS["SUCCESS"], (label, runs[label])
        assert runs[label].max_violation <= 1e-3
    reference, exact, inexact = runs["reference"], runs["exact"], runs["inexact"]
    assert inexact.al_updates >= 1, "the case must exercise the outer loop"
    for label in ("exact", "inexact"):
        gap = abs(runs[label].cost - reference.cost) / abs(reference.cost)
        assert gap <= 1e-4, (label, runs[label].cost, reference.cost)
    assert inexact.iterations <= exact.iterations, (inexact.iterations, exact.iterations)


@pytest.mark.parametrize("robot_name", ROBOTS)
def test_generated_q_function_gives_the_hand_kernels_plan(robot_name):
    """The two ways of assembling each step's Q-function (generated q_function_<mode> by default, the hand-written
    sparse kernels with generated_q_function = 0) solve a trot with touchdowns and takeoffs to the same plan."""
    robot, st, c, x0, refs = case(robot_name, "trot", vx=0.3)
    plans, infos = [], []
    for gen in (1, 0):
        m = MPC(robot_name, generated_q_function=gen, **TIGHT)
        infos.append(m.init(x0, 0.0, c, refs, st.w, st.w_terminal))
        assert infos[-1].status == STATUS["SUCCESS"], infos[-1]
        plans.append(m.plan())
    assert infos[0].iterations == infos[1].iterations
    assert abs(infos[0].cost - infos[1].cost) <= 1e-9 * max(1.0, abs(infos[1].cost))
    for name in ("X", "U", "K"):
        a, b = getattr(plans[0], name), getattr(plans[1], name)
        np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-8 * np.max(np.abs(b)), err_msg=name)


# ---- MPC replanning ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("robot_name", ROBOTS)
def test_replan_after_perturbation_is_close_to_converged(robot_name):
    robot, st, c, x0, refs = case(robot_name, "trot", vx=0.3)
    m = MPC(robot_name)
    assert m.init(x0, 0.0, c, refs, st.w, st.w_terminal).ok
    x = x0.copy()
    x[5] -= 0.01  # 1 cm lower
    x[6] += 0.3  # roll rate, rad/s
    x[9] += 0.1  # forward velocity, m/s
    info = m.replan(x, 0.0, c, refs, st.w, st.w_terminal)
    assert info.status == STATUS["SUCCESS"] and info.iterations == 3, info
    best = MPC(robot_name, **TIGHT).init(x, 0.0, c, refs, st.w, st.w_terminal)
    assert best.status == STATUS["SUCCESS"]
    # below the optimum is possible while the touchdown is still slightly violated
    gap = (info.cost - best.cost) / max(1.0, abs(best.cost))
    assert abs(gap) <= REPLAN_MARGIN, (info.cost, best.cost)
    print(f"{robot_name}: replan gap {gap:+.2e}, violation {info.max_violation:.2e}")
    assert info.max_violation <= 0.01


@pytest.mark.parametrize("robot_name", ROBOTS)
def test_replan_shifts_the_plan_in_time(robot_name):
    """Replanning 2 steps later from the planned state: the shifted warm start is already near the new optimum, so
    3 iterations reproduce a fresh converged solve of the same problem."""
    robot, st, c, x0, refs = case(robot_name, "stand")
    m = MPC(robot_name, **TIGHT)
    assert m.init(x0, 0.0, c, refs, st.w, st.w_terminal).status == STATUS["SUCCESS"]
    p0 = m.plan()
    info = m.replan(p0.X[2], 0.02, c, refs, st.w, st.w_terminal)
    assert info.ok
    p1 = m.plan()
    assert p1.t0 == pytest.approx(0.02)
    fresh = MPC(robot_name, **TIGHT)
    assert fresh.init(p0.X[2], 0.02, c, refs, st.w, st.w_terminal).status == STATUS["SUCCESS"]
    assert np.max(np.abs(p1.X - fresh.plan().X)) < 1e-4
    assert np.max(np.abs(p1.U - fresh.plan().U)) < 1e-2  # N


@pytest.mark.parametrize("robot_name", ROBOTS)
def test_gains_of_inactive_controls_stay_zero_across_replans(robot_name):
    """K has zero rows for the controls a step's mode cannot use (a swing leg's GRF, a stance leg's joint velocity),
    through init and replans whose shifted schedules change leg status (the runtime relies on it)."""
    robot, st, c, x0, refs = case(robot_name, "trot", vx=0.3)
    m = MPC(robot_name)
    assert m.init(x0, 0.0, c, refs, st.w, st.w_terminal).ok
    dt = m.settings.dt
    for i in range(1, 16):
        # the trot moves through the horizon with time, and its tail turns to four-leg stance two steps earlier at
        # every replan: there the shifted plan's swing legs are stance legs in the new schedule
        sched = np.vstack([c[i:], np.repeat(c[-1:], i, axis=0)])
        sched[m.N - 2 * i:] = 1
        plan = m.plan()
        info = m.replan(plan.X[1], i * dt, sched, np.vstack([refs[i:], np.repeat(refs[-1:], i, axis=0)]), st.w,
                        st.w_terminal)
        assert info.ok, info
        plan = m.plan()
        for k in range(m.N):
            for j in range(4):
                rows = slice(12 + 3 * j, 15 + 3 * j) if sched[k, j] else slice(3 * j, 3 * j + 3)
                assert not np.any(plan.K[k][rows]), (i, k, j)
                assert np.any(plan.K[k][slice(3 * j, 3 * j + 3) if sched[k, j] else slice(12 + 3 * j, 15 + 3 * j)])


def test_feedback_warm_start_switch_changes_first_rollout():
    robot, st, c, x0, refs = case("a1", "trot", vx=0.3)
    x = x0.copy()
    x[6] += 0.5
    results = {}
    for fb in (True, False):
        m = MPC("a1", replan_iterations=1)
        assert m.init(x0, 0.0, c, refs, st.w, st.w_terminal).ok
        m.set_switches(use_feedback_warm_start=fb, reuse_multipliers=True)
        results[fb] = m.replan(x, 0.0, c, refs, st.w, st.w_terminal)
    assert results[True].ok and results[False].ok
    assert results[True].cost != results[False].cost


# ---- error handling ------------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def solved():
    robot, st, c, x0, refs = case("a1", "trot")
    m = MPC("a1")
    assert m.init(x0, 0.0, c, refs, st.w, st.w_terminal).ok
    return m, st, c, x0, refs


def _assert_rejected(m, info, status, before):
    assert info.status == STATUS[status], (info.status_name, info.message)
    after = m.plan()
    np.testing.assert_array_equal(after.X, before.X)
    np.testing.assert_array_equal(after.U, before.U)
    assert after.t0 == before.t0


def test_nan_state_is_rejected_and_plan_kept(solved):
    m, st, c, x0, refs = solved
    before = m.plan()
    x = x0.copy()
    x[3] = np.nan
    _assert_rejected(m, m.replan(x, 0.01, c, refs, st.w, st.w_terminal), "ERR_NONFINITE_INPUT", before)
    x[3] = np.inf
    _assert_rejected(m, m.replan(x, 0.01, c, refs, st.w, st.w_terminal), "ERR_NONFINITE_INPUT", before)
    bad_refs = refs.copy()
    bad_refs[7, 5] = np.nan
    _assert_rejected(m, m.replan(x0, 0.01, c, bad_refs, st.w, st.w_terminal), "ERR_NONFINITE_INPUT", before)
    w = st.w.copy()
    w[0] = np.inf
    _assert_rejected(m, m.replan(x0, 0.01, c, refs, w, st.w_terminal), "ERR_NONFINITE_INPUT", before)
    _assert_rejected(m, m.replan(x0, np.nan, c, refs, st.w, st.w_terminal), "ERR_NONFINITE_INPUT", before)


def test_bad_schedule_is_rejected(solved):
    m, st, c, x0, refs = solved
    before = m.plan()
    short = c[:-1]
    _assert_rejected(m, m.replan(x0, 0.01, short, refs[:-1], st.w, st.w_terminal), "ERR_BAD_SCHEDULE", before)
    bad = c.copy()
    bad[3, 1] = 2
    _assert_rejected(m, m.replan(x0, 0.01, bad, refs, st.w, st.w_terminal), "ERR_BAD_SCHEDULE", before)


def test_time_going_backwards_is_rejected(solved):
    m, st, c, x0, refs = solved
    before = m.plan()
    _assert_rejected(m, m.replan(x0, -0.5, c, refs, st.w, st.w_terminal), "ERR_BAD_TIME", before)


def test_invalid_settings_and_uninitialised():
    for bad in (dict(dt=-0.01), dict(dt=0.0), dict(N=0), dict(dt=float("nan")), dict(ls_shrink=1.5),
                dict(al_inner_tolerance=0.0)):
        with pytest.raises(ValueError, match="ERR_INVALID_SETTINGS"):
            MPC("a1", **bad)
    m = MPC("a1")
    robot, st, c, x0, refs = case("a1", "stand")
    info = m.replan(x0, 0.0, c, refs, st.w, st.w_terminal)
    assert info.status == STATUS["ERR_NOT_INITIALIZED"]
    assert m.plan() is None


def test_divergence_is_an_error_and_keeps_the_plan(solved):
    m, st, c, x0, refs = solved
    before = m.plan()
    x = x0.copy()
    x[9] = 2e4  # beyond the state bound after one step: the rollout diverges
    info = m.replan(x, 0.01, c, refs, st.w, st.w_terminal)
    _assert_rejected(m, info, "ERR_DIVERGED", before)


def test_status_message_table():
    m = MPC("a1")
    messages = [m.message(i) for i in range(len(STATUS_NAMES))]
    assert len(set(messages)) == len(messages) and "unknown status" not in messages
    assert m.message(len(STATUS_NAMES)) == "unknown status" and m.message(-1) == "unknown status"


# ---- engineering rules, checked on the objects ----------------------------------------------------------------------
def _undefined_symbols(obj) -> set[str]:
    out = subprocess.run(["nm", "-u", str(obj)], check=True, capture_output=True, text=True).stdout
    return {line.split()[-1] for line in out.splitlines() if line.strip()}


FORBIDDEN_ALLOC = {"malloc", "calloc", "realloc", "free", "aligned_alloc", "posix_memalign"}
FORBIDDEN_IO = {"printf", "fprintf", "puts", "putchar", "fputs", "fwrite", "perror", "exit", "abort", "_exit",
                "__printf_chk", "__fprintf_chk"}


def test_runtime_never_allocates_prints_or_exits():
    objs = sorted((BUILD_DIR / "runtime").glob("*.o"))
    assert {o.name for o in objs} >= {"hkd_mpc.o", "hkd_backward.o", "hkd_rollout.o", "hkd_alloc.o"}
    for o in objs:
        used = _undefined_symbols(o)
        assert not used & FORBIDDEN_IO, f"{o.name} uses {used & FORBIDDEN_IO}"
        if o.name != "hkd_alloc.o":  # the single allocation of hkd_mpc_new lives there
            assert not used & FORBIDDEN_ALLOC, f"{o.name} uses {used & FORBIDDEN_ALLOC}"
    for robot in ROBOTS:  # generated code is called in the hot loop too
        for o in (BUILD_DIR / robot).glob("*.o"):
            used = _undefined_symbols(o)
            assert not used & (FORBIDDEN_ALLOC | FORBIDDEN_IO), f"{o.name} uses {used & (FORBIDDEN_ALLOC | FORBIDDEN_IO)}"


# ---- input checks of the C library (runtime_c/src/hkd_mpc.c, docs/c-api.md) ----------------------------------------
def test_negative_weights_are_rejected_and_plan_kept(solved):
    """A negative weight makes the cost unbounded below (every w = -1 used to return SUCCESS, cost -336)."""
    m, st, c, x0, refs = solved
    before = m.plan()
    _assert_rejected(m, m.replan(x0, 0.01, c, refs, -np.ones_like(st.w), st.w_terminal), "ERR_BAD_WEIGHTS", before)
    wt = st.w_terminal.copy()
    wt[0] = -1e-9
    _assert_rejected(m, m.replan(x0, 0.01, c, refs, st.w, wt), "ERR_BAD_WEIGHTS", before)
    assert "ERR_BAD_WEIGHTS" in STATUS_NAMES and m.message(STATUS["ERR_BAD_WEIGHTS"]) != "unknown status"
