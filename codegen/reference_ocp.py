"""Reference solver: the HKD-MPC optimal control problem (paper eq. 8) solved by CasADi + ipopt.

This is the problem the C HS-DDP solver must reproduce ("cost within 1e-3 relative, touchdown violation <= 1e-3"),
built from the very same symbolic functions as the generated C (:func:`codegen.model.build_functions`). The
definition below is the contract; the DDP side must mirror every point of it.

Horizon and contact schedule
  N steps of dt (default 50 x 0.01 s). ``contacts`` has shape (N+1, 4) of 0/1: row k is the contact status s_k
  during step k; row N is only used by the terminal cost. A phase (eq. 8) ends wherever a row changes.

Decision variables (multiple shooting)
  X_0..X_N (24 each) and U_0..U_{N-1} (24 each), with X_0 = x0 (fixed by equal bounds).

Dynamics (eqs. 1-3, 8b, 8c), for k < N with x_pre_k = step(X_k, U_k, s_k, dt) (explicit Euler):
  X_{k+1} = reset_map(x_pre_k, s_k, s_{k+1})   if s_{k+1} != s_k (a switch at the end of step k),
  X_{k+1} = x_pre_k                            otherwise.
  All legs that switch at one node are reset at once (touchdown eq. 2, takeoff eq. 3).

Touchdown constraint (eq. 9, 8d), an equality on the PRE-reset state:
  h_j(x_pre_k) = 0 for every leg j with s_k[j] = 0 and s_{k+1}[j] = 1 (output h[j] of "touchdown_constraint",
  ground height ``settings.ground``). Takeoffs carry no constraint.

Objective (eqs. 8a, 10) -- the barrier is part of the objective, scaled by dt like the running cost:
  J = sum_{k<N} [ running_cost(X_k, U_k, s_k, ref_k, w, dt)            (already multiplied by dt, eq. 10)
                  + dt * grf_barrier(U_k, s_k, eps, delta) ]           (relaxed log barrier, GRF pyramid, 8e)
      + terminal_cost(X_N, s_N, ref_N, w_terminal).
  So the DDP running cost at node k is l_k = running_cost + dt * b and its derivatives lu += dt * b_u,
  luu += dt * b_uu. There is no intermediate terminal cost Phi_i at switches: only the one at node N. The GRF
  inequalities have no hard constraint here; the relaxed barrier (finite for every g) is their only treatment,
  exactly as in HS-DDP. The barrier parameters (eps, delta) are fixed, not driven to zero.

Reference (``ref_k``, 84) = [x_B ref (12), swing joint ref (12), stance foothold ref as p_f - p (12), GRF ref (12),
stance torque maps (36)] and weights ``w`` (28) = [Qb, QJ, Qf, R_lambda, R_J, w_inactive, limb barrier weight,
torque fraction, reach fraction], ``w_terminal`` (20) = [Qb, QJ, Qf, limb barrier weight, reach fraction]; see
docs/conventions.md. The running cost
includes the leg-limit barrier (codegen/model.py, limb_barrier); ``hard_limits`` replaces it by the constraints
themselves (limb_constraints >= 0 on every stance leg), the optimum the relaxed barrier approximates.

Everything here works in numpy float64 and returns numpy arrays; no CasADi object leaks out.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from functools import lru_cache

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .layout import REFERENCE, TERMINAL_WEIGHTS, WEIGHTS
from .model import NLEG, NREF, NU, NW, NWT, NX, HKDModel, build_functions, y_slice
from .robot import RobotDescription

Array = NDArray[np.float64]


# ---- weights and settings ------------------------------------------------------------------------------------------
def default_weights() -> tuple[Array, Array]:
    """(w (25), w_terminal (18)) from the authors' table (the authors' implementation notes), mapped onto our layout.

    Their Euler weights (1, 4, 5) are listed in their order (yaw, pitch, roll); ours is (roll, pitch, yaw), hence
    (5, 4, 1); likewise their terminal (1, 1, 2) becomes (2, 1, 1). Stance foothold 20 diag(3, 1, 0), terminal 20x
    larger; their terminal y weight 20 * 0.01 is used for the swing joints; w_inactive = 1e-3."""
    qb = [5, 4, 1, 1, 1, 30, 0.2, 0.2, 0.2, 4, 1, 0.5]
    qj, qf = [0.2] * 3, [60, 20, 0]
    r_lambda, r_j, w_inactive = [0.2] * 3, [0.1] * 3, [1e-3]
    limits = [0.0, 1.0, 1.0]  # the leg-limit barrier is ours, not the authors': off here (weight 0)
    w = np.array(qb + qj + qf + r_lambda + r_j + w_inactive + limits, dtype=float)
    qb_t = 20 * np.array([2, 1, 1, 1, 1, 20, 0.3, 0.3, 0.3, 1, 3, 1], dtype=float)
    w_terminal = np.concatenate([qb_t, [20 * 0.01] * 3, 20 * np.array(qf, dtype=float), [0.0, 1.0]])
    assert w.shape == (NW,) and w_terminal.shape == (NWT,)
    return w, w_terminal


def _readonly(a: ArrayLike, shape: tuple[int, ...], name: str) -> Array:
    arr = np.array(a, dtype=float)
    if arr.shape != shape:
        raise ValueError(f"OCPSettings.{name}: shape {arr.shape}, expected {shape}")
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True)
class OCPSettings:
    """Problem data shared by the reference solver and HS-DDP. The weight arrays are stored read-only."""

    N: int = 50  # horizon steps (paper Sec. VI: 0.5 s / 0.01 s)
    dt: float = 0.01  # s
    ground: float = 0.0  # ground height in the touchdown constraint (eq. 9), m
    eps: float = 0.01  # barrier weight (paper-era value of the authors' code)
    delta: float = 0.1  # barrier relaxation threshold
    w: Array = field(default_factory=lambda: default_weights()[0])
    w_terminal: Array = field(default_factory=lambda: default_weights()[1])
    tol: float = 1e-8  # ipopt tol
    max_iter: int = 500  # ipopt max_iter

    def __post_init__(self) -> None:
        if self.N < 1 or self.dt <= 0 or self.eps < 0 or self.delta <= 0:
            raise ValueError(f"OCPSettings: need N >= 1, dt > 0, eps >= 0, delta > 0, got {self}")
        object.__setattr__(self, "w", _readonly(self.w, (NW,), "w"))
        object.__setattr__(self, "w_terminal", _readonly(self.w_terminal, (NWT,), "w_terminal"))


# ---- contact schedules ---------------------------------------------------------------------------------------------
def standing_schedule(N: int) -> NDArray[np.int_]:
    """All four legs in stance for N steps (+ the terminal row): (N+1, 4)."""
    return np.ones((N + 1, NLEG), dtype=int)


def trot_schedule(N: int, stance_steps: int = 25, flight_steps: int = 0, lead_in: int = 5,
                  first_pair: tuple[int, int] = (0, 3)) -> NDArray[np.int_]:
    """Trot: ``lead_in`` steps of four-leg stance, then diagonal pairs alternating ``stance_steps`` each, with
    ``flight_steps`` of flight between them (0: plain trot; the authors use 16 + 4 for the flying trot).

    The default (N=50) gives four legs for k < 5, FR+RL for 5 <= k < 30, FL+RR from k = 30 on: a takeoff at the
    end of step 4 and a touchdown (with a simultaneous takeoff) at the end of step 29."""
    if stance_steps < 1 or flight_steps < 0 or lead_in < 0:
        raise ValueError("trot_schedule: need stance_steps >= 1, flight_steps >= 0, lead_in >= 0")
    pair_a = np.zeros(NLEG, dtype=int)
    pair_a[list(first_pair)] = 1
    pair_b = 1 - pair_a
    rows = [np.ones(NLEG, dtype=int)] * lead_in
    pair = pair_a
    while len(rows) < N + 1:
        rows += [pair] * stance_steps + [np.zeros(NLEG, dtype=int)] * flight_steps
        pair = pair_b if pair is pair_a else pair_a
    return np.array(rows[: N + 1], dtype=int)


def switches(contacts: ArrayLike) -> list[int]:
    """Steps k < N with a switch at their end (contacts[k+1] != contacts[k])."""
    c = np.asarray(contacts)
    return [k for k in range(len(c) - 1) if np.any(c[k + 1] != c[k])]


def touchdowns(contacts: ArrayLike) -> list[tuple[int, int]]:
    """(k, leg) for every swing -> stance switch at the end of step k: where eq. (9) is enforced."""
    c = np.asarray(contacts)
    return [(k, j) for k in range(len(c) - 1) for j in range(NLEG) if c[k, j] == 0 and c[k + 1, j] == 1]


# ---- states and references -----------------------------------------------------------------------------------------
def nominal_footholds(robot: RobotDescription) -> Array:
    """(4, 3) foot-sphere centres of the standing pose relative to the CoM, world-aligned at zero attitude.

    This is FW_j(0, 0, q_default_j) -- under the hip, displaced outwards by the abad link, at z = r - h_stand (the
    sphere touches flat ground) -- with the pattern shifted horizontally so that its centre lies under the CoM.
    With footholds centred on the CoM the equal GRFs of eq. (4) produce no moment; A1's hips sit 1.7 cm ahead of
    its CoM, and without the shift every stance phase pitches the body forward (-0.3 rad in a standing solve).
    The shift is at most a few centimetres, so a touchdown at q_default still lands close to the reference."""
    F = _functions(robot)
    feet = np.asarray(F["foot_positions"](np.zeros(6), robot.q_default.ravel())).reshape(NLEG, 3)
    feet[:, 0:2] -= feet[:, 0:2].mean(axis=0)
    return feet


def standing_state(robot: RobotDescription, contact: ArrayLike = (1, 1, 1, 1)) -> Array:
    """x0 (24): level body at rest at the standing CoM height above (0, 0); stance feet at the nominal footholds on
    the ground (ground = 0), swing legs at q_default."""
    s = np.asarray(contact)
    x = np.zeros(NX)
    x[5] = robot.standing_com_height
    feet = nominal_footholds(robot)
    for j in range(NLEG):
        x[y_slice(j)] = x[3:6] + feet[j] if s[j] else robot.q_default[j]
    return x


def make_reference(robot: RobotDescription, x0: ArrayLike, contacts: ArrayLike, settings: OCPSettings,
                   vx: float = 0.0) -> Array:
    """Per-step reference (N+1, NREF) (layout in the module docstring, paper eq. 10).

    Body: zero angles and rates, height = standing CoM height, x = x0_x + vx k dt, y = x0_y, v = (vx, 0, 0).
    Swing joints: q_default. Stance footholds p_f - p: :func:`nominal_footholds` (no Raibert term). GRF: eq. (4).
    Torque maps: ``stance_torque_map`` at the standing pose (zero attitude, q_default)."""
    x0 = np.asarray(x0, dtype=float)
    c = _check_contacts(contacts, settings.N)
    F = _functions(robot)
    feet = nominal_footholds(robot).ravel()
    torque_map = np.asarray(F["stance_torque_map"](np.zeros(3), robot.q_default.ravel())).ravel()
    refs = np.zeros((settings.N + 1, NREF))
    body = REFERENCE.body.offset
    for k in range(settings.N + 1):
        refs[k, body + 3:body + 6] = [x0[3] + vx * k * settings.dt, x0[4], robot.standing_com_height]
        refs[k, body + 9] = vx
        refs[k, REFERENCE.joint.slice] = robot.q_default.ravel()
        refs[k, REFERENCE.foothold.slice] = feet
        refs[k, REFERENCE.grf.slice] = np.asarray(F["grf_reference"](c[k].astype(float))).ravel()
        refs[k, REFERENCE.torque_map.slice] = torque_map
    return refs


# ---- the OCP itself ------------------------------------------------------------------------------------------------
@lru_cache(maxsize=8)
def _functions(robot: RobotDescription) -> dict[str, ca.Function]:
    return build_functions(robot)


def _check_contacts(contacts: ArrayLike, N: int) -> NDArray[np.int_]:
    c = np.asarray(contacts)
    if c.shape != (N + 1, NLEG) or not np.all((c == 0) | (c == 1)):
        raise ValueError(f"contacts: need an (N+1, 4) = ({N + 1}, 4) array of 0/1, got shape {c.shape}")
    return c.astype(int)


def _transition(F: dict[str, ca.Function], x, u, c: NDArray[np.int_], k: int, dt: float):
    """(x_pre, X_{k+1}) for step k: Euler step (eq. 1), then the reset map (eqs. 2, 3) if the mode switches."""
    s, s_next = ca.DM(c[k].astype(float)), ca.DM(c[k + 1].astype(float))
    x_pre = F["step"](x, u, s, dt)
    if np.any(c[k + 1] != c[k]):
        return x_pre, F["reset_map"](x_pre, s, s_next)[0]
    return x_pre, x_pre


def _objective_terms(F: dict[str, ca.Function], X: list, U: list, c: NDArray[np.int_], refs: Array,
                     st: OCPSettings) -> tuple:
    """(running, barrier, terminal) parts of the objective; works on SX symbols and on numbers alike."""
    w, wt = ca.DM(st.w), ca.DM(st.w_terminal)
    running, barrier = 0, 0
    for k in range(st.N):
        s = ca.DM(c[k].astype(float))
        running += F["running_cost"](X[k], U[k], s, ca.DM(refs[k]), w, st.dt)[0]
        barrier += st.dt * F["grf_barrier"](U[k], s, st.eps, st.delta)[0]
    terminal = F["terminal_cost"](X[st.N], ca.DM(c[st.N].astype(float)), ca.DM(refs[st.N]), wt)[0]
    return running, barrier, terminal


def evaluate_objective(robot: RobotDescription, X: ArrayLike, U: ArrayLike, contacts: ArrayLike, refs: ArrayLike,
                       settings: OCPSettings) -> float:
    """The objective J of the module docstring at the trajectory (X (N+1, 24), U (N, 24))."""
    st = settings
    c = _check_contacts(contacts, st.N)
    X, U = np.asarray(X, dtype=float), np.asarray(U, dtype=float)
    terms = _objective_terms(_functions(robot), list(X), list(U), c, np.asarray(refs, dtype=float), st)
    return float(sum(float(t) for t in terms))


def rollout(robot: RobotDescription, x0: ArrayLike, U: ArrayLike, contacts: ArrayLike,
            settings: OCPSettings) -> Array:
    """Single-shooting rollout (N+1, 24) of the hybrid dynamics (with resets) under U (N, 24)."""
    F, c = _functions(robot), _check_contacts(contacts, settings.N)
    X = np.zeros((settings.N + 1, NX))
    X[0] = np.asarray(x0, dtype=float)
    for k in range(settings.N):
        X[k + 1] = np.asarray(_transition(F, X[k], np.asarray(U)[k], c, k, settings.dt)[1]).ravel()
    return X


def initial_guess(robot: RobotDescription, x0: ArrayLike, contacts: ArrayLike, settings: OCPSettings,
                  method: str = "hold") -> tuple[Array, Array]:
    """Initial guess (X (N+1, 24), U (N, 24)) with U = [GRF reference (eq. 4), uJ = 0].

    ``"hold"`` (default): the body of x0 held still and only the reset maps (eqs. 2, 3) applied at the switches, so
    stance feet stay put, lifted legs sit at q_default and touchdowns land at FW(q_default), exactly on the ground
    at the standing pose (h = 0). Not dynamically feasible (multiple shooting closes the defects).
    ``"rollout"``: the dynamically feasible rollout of U. On A1 the nominal footholds are centred 3.4 cm ahead of the
    CoM, so equal GRFs pitch the body over; from that guess ipopt needs 173 iterations on the default trot and ends
    in a local minimum 7x costlier (J = 59.5 vs 8.14, a swing hip driven to 9.6 rad), hence "hold"."""
    F, c = _functions(robot), _check_contacts(contacts, settings.N)
    U = np.zeros((settings.N, NU))
    for k in range(settings.N):
        U[k, :12] = np.asarray(F["grf_reference"](c[k].astype(float))).ravel()
    if method == "rollout":
        return rollout(robot, x0, U, c, settings), U
    if method != "hold":
        raise ValueError(f"initial_guess: method must be 'hold' or 'rollout', got {method!r}")
    X = np.zeros((settings.N + 1, NX))
    X[0] = np.asarray(x0, dtype=float)
    for k in range(settings.N):
        X[k + 1] = X[k]
        if np.any(c[k + 1] != c[k]):
            X[k + 1] = np.asarray(F["reset_map"](X[k], c[k].astype(float), c[k + 1].astype(float))[0]).ravel()
    return X, U


def touchdown_residuals(robot: RobotDescription, X: ArrayLike, U: ArrayLike, contacts: ArrayLike,
                        settings: OCPSettings) -> Array:
    """h_j(x_pre_k) (eq. 9) for every (k, j) of :func:`touchdowns`, in that order."""
    F, c = _functions(robot), _check_contacts(contacts, settings.N)
    X, U = np.asarray(X, dtype=float), np.asarray(U, dtype=float)
    out = []
    for k, j in touchdowns(c):
        x_pre = _transition(F, X[k], U[k], c, k, settings.dt)[0]
        out.append(float(F["touchdown_constraint"](x_pre, settings.ground)[0][j]))
    return np.array(out)


def dynamics_defects(robot: RobotDescription, x0: ArrayLike, X: ArrayLike, U: ArrayLike, contacts: ArrayLike,
                     settings: OCPSettings) -> Array:
    """(N+1, 24): row 0 = X_0 - x0, row k+1 = X_{k+1} - transition(X_k, U_k)."""
    F, c = _functions(robot), _check_contacts(contacts, settings.N)
    X, U = np.asarray(X, dtype=float), np.asarray(U, dtype=float)
    d = np.zeros((settings.N + 1, NX))
    d[0] = X[0] - np.asarray(x0, dtype=float)
    for k in range(settings.N):
        d[k + 1] = X[k + 1] - np.asarray(_transition(F, X[k], U[k], c, k, settings.dt)[1]).ravel()
    return d


@dataclass(frozen=True)
class ReferenceSolution:
    """The NLP solver's answer. ``touchdown_multipliers`` are the solver's lam_g of the eq. (9) rows, in
    :func:`touchdowns` order, for the Lagrangian J + lam^T h: the AL multipliers of HS-DDP should converge to them."""

    X: Array  # (N+1, 24)
    U: Array  # (N, 24)
    cost: float  # objective J
    running_cost: float  # sum of running_cost (dt included)
    barrier_cost: float  # sum of dt * grf_barrier
    terminal_cost: float
    touchdowns: tuple[tuple[int, int], ...]  # (k, leg) of every eq. (9) row
    touchdown_violation: float  # max |h| over touchdowns, 0 if none
    touchdown_multipliers: Array
    dynamics_defect: float  # max |defect|, X_0 - x0 included
    status: str  # ipopt return_status, e.g. "Solve_Succeeded"; fatrop: "Solve_Succeeded" or "Failed (...)"
    iterations: int
    solve_time: float  # wall time of the solver call, s
    build_time: float  # wall time to build the NLP and the solver, s
    solver: str = "ipopt"  # "ipopt" or "fatrop"

    @property
    def success(self) -> bool:
        return self.status == "Solve_Succeeded"


SOLVERS = ("ipopt", "fatrop")


def _solver_status(name: str, stats: dict) -> str:
    """ipopt: its return_status string. fatrop reports an integer return_status (0 on success): map casadi's
    ``success`` flag onto ipopt's "Solve_Succeeded", anything else to "Failed (...)" with the raw codes."""
    rs = stats.get("return_status")
    if isinstance(rs, str):
        return rs
    if stats.get("success", False):
        return "Solve_Succeeded"
    return f"Failed ({name} return_status {rs}, {stats.get('unified_return_status', '?')})"


def solve_reference(robot: RobotDescription, x0: ArrayLike, contacts: ArrayLike, refs: ArrayLike,
                    settings: OCPSettings = OCPSettings(),
                    warm_start: ReferenceSolution | tuple[ArrayLike, ArrayLike] | None = None,
                    solver: str = "ipopt", hard_limits: bool = False) -> ReferenceSolution:
    """Solve the OCP of the module docstring (paper eq. 8) with ipopt or fatrop, exact Hessian.

    The NLP is built in SX from the symbolic functions with the schedule substituted, so each step is specialised
    to its mode. Variables are stacked [X_0, U_0, X_1, U_1, ..., X_N] for both solvers.

    X_0 = x0 by equal variable bounds for both solvers. ``solver="ipopt"``: constraints are the N dynamics defects
    followed by the touchdown rows. ``solver="fatrop"``: fatrop's stage structure (found by
    ``structure_detection="auto"``) needs the constraints interleaved per stage: for each k the defect
    X_{k+1} - transition(X_k, U_k), then the touchdown rows of step k (they depend on X_k, U_k only). CasADi's
    fatrop interface turns the equal bounds on X_0 into equality rows of stage 0 itself. Same NLP up to the row
    order, hence the same optimum.

    ``warm_start``: (X, U) or a previous solution; default :func:`initial_guess` ("hold"). Only primal values are
    warm-started. ``settings.tol`` and ``settings.max_iter`` go to either solver.

    ``hard_limits`` (ipopt only): the leg limits as inequality constraints limb_constraints(X_k, U_k) >= 0 on the
    stance legs instead of their barrier (whose weight is then set to 0 in the objective)."""
    if solver not in SOLVERS:
        raise ValueError(f"solve_reference: solver must be one of {SOLVERS}, got {solver!r}")
    if hard_limits and solver != "ipopt":
        raise ValueError("solve_reference: hard_limits needs solver='ipopt'")
    st = settings
    if hard_limits:
        w_soft, wt_soft = np.array(st.w), np.array(st.w_terminal)
        w_soft[WEIGHTS.limb_barrier.offset] = wt_soft[TERMINAL_WEIGHTS.limb_barrier.offset] = 0.0
        st = replace(st, w=w_soft, w_terminal=wt_soft)
    t_build = time.perf_counter()
    F = _functions(robot)
    c = _check_contacts(contacts, st.N)
    refs = np.asarray(refs, dtype=float)
    if refs.shape != (st.N + 1, NREF):
        raise ValueError(f"refs: need shape ({st.N + 1}, {NREF}), got {refs.shape}")
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (NX,):
        raise ValueError(f"x0: need shape ({NX},), got {x0.shape}")

    X = [ca.SX.sym(f"X{k}", NX) for k in range(st.N + 1)]
    U = [ca.SX.sym(f"U{k}", NU) for k in range(st.N)]
    z = ca.vertcat(*[v for k in range(st.N) for v in (X[k], U[k])], X[st.N])
    td = touchdowns(c)
    defects, h_by_step = [], [[] for _ in range(st.N)]
    for k in range(st.N):
        x_pre, x_next = _transition(F, X[k], U[k], c, k, st.dt)
        defects.append(X[k + 1] - x_next)
        for kk, j in td:
            if kk == k:
                h_by_step[k].append(F["touchdown_constraint"](x_pre, st.ground)[0][j])
    running, barrier, terminal = _objective_terms(F, X, U, c, refs, st)
    f_terms = ca.Function("terms", [z], [running, barrier, terminal])

    lbx = np.full(z.numel(), -np.inf)
    ubx = np.full(z.numel(), np.inf)
    lbx[:NX] = ubx[:NX] = x0  # X_0 = x0 (fatrop turns equal bounds into stage-0 equality rows itself)
    limits, n_limits = [], 0
    if hard_limits:
        model = HKDModel(robot)
        for k in range(st.N):
            rows = F["limb_constraints"](X[k], U[k], ca.DM(c[k].astype(float)), ca.DM(refs[k]), settings.w)
            limits += [rows[4 * j:4 * j + 4] for j in range(NLEG) if c[k, j]]
        frac_r = float(settings.w_terminal[TERMINAL_WEIGHTS.reach_fraction.offset])
        limits += [model.reach_constraint(j, X[st.N], frac_r) for j in range(NLEG) if c[st.N, j]]
        n_limits = sum(r.numel() for r in limits)
    if solver == "ipopt":
        g = ca.vertcat(*defects, *[hi for hk in h_by_step for hi in hk], *limits)
        td_rows = np.arange(st.N * NX, st.N * NX + len(td))
        opts = {"ipopt.tol": st.tol, "ipopt.max_iter": st.max_iter, "ipopt.print_level": 0, "print_time": False,
                "ipopt.sb": "yes"}
    else:
        rows, td_rows = [], []
        for k in range(st.N):  # stage k: defect X_{k+1} - transition(X_k, U_k), then the touchdown rows of step k
            rows.append(defects[k])
            for hi in h_by_step[k]:
                td_rows.append(sum(r.numel() for r in rows))
                rows.append(hi)
        g = ca.vertcat(*rows)
        td_rows = np.array(td_rows, dtype=int)
        # "equality" (all rows are equalities) is required by structure_detection="auto"; fatrop.print_level 0
        # silences fatrop's banner, iteration log and timing table, print_time casadi's own timing table.
        opts = {"structure_detection": "auto", "equality": [True] * g.numel(), "print_time": False,
                "fatrop.tol": st.tol, "fatrop.max_iter": st.max_iter, "fatrop.print_level": 0}
    name = "hkd_reference" if solver == "ipopt" else "hkd_reference_fatrop"
    nlp_solver = ca.nlpsol(name, solver, {"x": z, "f": running + barrier + terminal, "g": g}, opts)
    build_time = time.perf_counter() - t_build

    if warm_start is None:
        Xg, Ug = initial_guess(robot, x0, c, st)
    elif isinstance(warm_start, ReferenceSolution):
        Xg, Ug = warm_start.X, warm_start.U
    else:
        Xg, Ug = np.asarray(warm_start[0], dtype=float), np.asarray(warm_start[1], dtype=float)
    Xg = np.array(Xg, dtype=float)
    Xg[0] = x0
    z0 = np.concatenate([v for k in range(st.N) for v in (Xg[k], Ug[k])] + [Xg[st.N]])

    t_solve = time.perf_counter()
    n_eq = g.numel() - n_limits
    ubg = np.concatenate([np.zeros(n_eq), np.full(n_limits, np.inf)])
    res = nlp_solver(x0=z0, lbx=lbx, ubx=ubx, lbg=0, ubg=ubg)
    solve_time = time.perf_counter() - t_solve
    stats = nlp_solver.stats()

    zs = np.asarray(res["x"]).ravel()
    stride = NX + NU
    Xs = np.array([zs[k * stride: k * stride + NX] for k in range(st.N + 1)])
    Us = np.array([zs[k * stride + NX: (k + 1) * stride] for k in range(st.N)])
    r, b, t = (float(v) for v in f_terms(zs))
    hres = touchdown_residuals(robot, Xs, Us, c, st)
    lam = np.asarray(res["lam_g"]).ravel()[td_rows]
    return ReferenceSolution(
        X=Xs, U=Us, cost=r + b + t, running_cost=r, barrier_cost=b, terminal_cost=t,
        touchdowns=tuple(td), touchdown_violation=float(np.max(np.abs(hres))) if len(hres) else 0.0,
        touchdown_multipliers=lam,
        dynamics_defect=float(np.max(np.abs(dynamics_defects(robot, x0, Xs, Us, c, st)))),
        status=_solver_status(solver, stats), iterations=int(stats["iter_count"]),
        solve_time=solve_time, build_time=build_time, solver=solver,
    )
