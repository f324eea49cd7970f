"""The convex MPC's QP (Di Carlo et al., IROS 2018), sparse, on OSQP.

Single rigid body linearised about each step's reference yaw psi_k and footholds r_jk (relative to the CoM), with
the state s = [theta, p, omega_world, v] (12) and the control f = the four world GRFs (12):

    theta' = Rz(psi)^T omega,   p' = v,   omega' = I_w^-1 sum_j r_j x f_j,   v' = sum_j f_j / m + g,

with I_w = Rz(psi) I_body Rz(psi)^T. The continuous A is nilpotent (A^2 = 0), so the zero-order-hold discretisation
is exact in closed form: A_d = I + A dt, B_d = (I dt + A dt^2 / 2) B.

Variables z = [s_1 .. s_H, f_0 .. f_{H-1} / (m g)]: the forces in units of the robot's weight, so that states and
forces are of one magnitude (in newtons, ADMM took 175 iterations against 25 and its forces were 5.5 N off a
1e-9 solve against 1e-3 N). Constraints: s_{k+1} = A_k s_k + B_k f_k + g_k (s_0 the measured state);
per leg and step the friction pyramid |f_x|, |f_y| <= mu f_z and 0 <= f_z <= f_max (0 for a swing leg). Cost:
sum_k (s_k - s_ref,k)^T Q (s_k - s_ref,k) + alpha |f_k|^2.

The sparsity pattern is fixed at construction (every entry the yaw or a foothold can turn nonzero); each solve
writes new values into it (OSQP ``update(Ax=...)``), new bounds and a new linear cost, and warm-starts from the
previous solution shifted by one step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp
from numpy.typing import NDArray

from hkd.abi import GRAVITY, NLEG

from .rotations import rot_z

Array = NDArray[np.float64]
NS = 12  # SRB state
NF = 3 * NLEG  # GRFs
FRICTION_ROWS = 5  # per leg: +-f_x, +-f_y against mu f_z, and 0 <= f_z <= f_max
STATUS_OF_OSQP = {"OSQP_SOLVED": "SUCCESS", "OSQP_MAX_ITER_REACHED": "MAX_ITERATIONS",
                  "OSQP_PRIMAL_INFEASIBLE": "INFEASIBLE", "OSQP_PRIMAL_INFEASIBLE_INACCURATE": "INFEASIBLE",
                  "OSQP_DUAL_INFEASIBLE": "INFEASIBLE", "OSQP_DUAL_INFEASIBLE_INACCURATE": "INFEASIBLE",
                  "OSQP_SOLVED_INACCURATE": "INACCURATE", "OSQP_TIME_LIMIT_REACHED": "MAX_ITERATIONS"}


def skew(r: Array) -> Array:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def srb_dynamics(yaw: float, levers: Array, mass: float, inertia: Array, dt: float) -> tuple[Array, Array, Array]:
    """(A_d (12, 12), B_d (12, 12), g_d (12,)) of one step: the discretised linear SRB model about ``yaw`` with the
    four lever arms ``levers`` (4, 3), contact point minus CoM, world frame."""
    Rz = rot_z(yaw)
    inv_inertia = np.linalg.inv(Rz @ inertia @ Rz.T)
    A = np.zeros((NS, NS))
    A[0:3, 6:9] = Rz.T
    A[3:6, 9:12] = np.eye(3)
    B = np.zeros((NS, NF))
    for j in range(NLEG):
        B[6:9, 3 * j:3 * j + 3] = inv_inertia @ skew(levers[j])
        B[9:12, 3 * j:3 * j + 3] = np.eye(3) / mass
    g = np.zeros(NS)
    g[11] = -GRAVITY
    step = np.eye(NS) * dt + A * dt * dt / 2
    return np.eye(NS) + A * dt, step @ B, step @ g


@dataclass(frozen=True)
class QPSettings:
    horizon: int
    dt: float
    Q: Array  # (12,)
    alpha: float
    mu: float
    f_max: float  # N per leg
    osqp: dict  # OSQP settings


@dataclass
class QPResult:
    status: str  # SUCCESS, MAX_ITERATIONS, INFEASIBLE, INACCURATE, NONFINITE
    forces: Array  # (H, 12) world GRFs per step (valid when status is SUCCESS)
    iterations: int
    cost: float
    solve_time: float  # s, OSQP's own (update + solve)


class ConvexMPCQP:
    """The QP of one robot, built once: ``solve(s0, s_ref, yaws, levers, contacts)`` per MPC update."""

    def __init__(self, mass: float, inertia: Array, settings: QPSettings):
        self.mass, self.inertia, self.st = mass, np.asarray(inertia, dtype=float), settings
        H = settings.horizon
        self.force_unit = mass * GRAVITY  # N per unit of the force variables
        self.n_var = H * (NS + NF)
        self.n_eq, self.n_ineq = H * NS, H * NLEG * FRICTION_ROWS
        generic = self._matrix(np.linspace(0.3, 1.1, H), np.full((H, NLEG, 3), 0.37) + np.arange(3) * 0.11)
        self.rows, self.cols = (v.astype(np.int64) for v in np.nonzero(generic.T)[::-1])  # CSC order
        self._A = sp.csc_matrix((generic[self.rows, self.cols], (self.rows, self.cols)), shape=generic.shape)
        assert self._A.nnz == len(self.rows), "the pattern must hold every structural entry once"
        force_weight = 2 * settings.alpha * self.force_unit ** 2
        self._P = sp.diags(np.concatenate([np.tile(2 * settings.Q, H), np.full(H * NF, force_weight)]),
                           format="csc")
        self._friction_upper = np.tile(np.r_[np.zeros(4), 1.0], H * NLEG)  # x f_max on the f_z rows
        self.solver = osqp.OSQP()
        self.solver.setup(self._P, np.zeros(self.n_var), self._A, np.zeros(self.n_eq + self.n_ineq),
                          np.zeros(self.n_eq + self.n_ineq), verbose=False, **settings.osqp)
        self._previous: Array | None = None

    def _state_columns(self, k: int) -> slice:  # s_{k+1}, k = 0 .. H-1
        return slice(NS * k, NS * (k + 1))

    def _force_columns(self, k: int) -> slice:
        H = self.st.horizon
        return slice(NS * H + NF * k, NS * H + NF * (k + 1))

    def _matrix(self, yaws: Array, levers: Array) -> Array:
        """The dense constraint matrix (equality rows, then friction rows) for these yaws (H,) and levers (H, 4, 3)."""
        H, mu = self.st.horizon, self.st.mu
        M = np.zeros((self.n_eq + self.n_ineq, self.n_var))
        for k in range(H):
            A, B, _ = srb_dynamics(yaws[k], levers[k], self.mass, self.inertia, self.st.dt)
            rows = slice(NS * k, NS * (k + 1))
            M[rows, self._state_columns(k)] = -np.eye(NS)
            if k > 0:
                M[rows, self._state_columns(k - 1)] = A
            M[rows, self._force_columns(k)] = B * self.force_unit
        pyramid = np.array([[1, 0, -mu], [-1, 0, -mu], [0, 1, -mu], [0, -1, -mu], [0, 0, 1]], dtype=float)
        for k in range(H):
            for j in range(NLEG):
                r0 = self.n_eq + FRICTION_ROWS * (NLEG * k + j)
                c0 = self._force_columns(k).start + 3 * j
                M[r0:r0 + FRICTION_ROWS, c0:c0 + 3] = pyramid
        return M

    def _bounds(self, s0: Array, yaw0: float, lever0: Array, contacts: Array) -> tuple[Array, Array]:
        """Equality rows -A_0 s_0 - g_0 (step 0) and -g_k; friction rows (-inf or 0, 0 or f_max s_jk)."""
        H = self.st.horizon
        A0, _, g = srb_dynamics(yaw0, lever0, self.mass, self.inertia, self.st.dt)
        eq = -np.tile(g, H)
        eq[0:NS] -= A0 @ s0
        f_max = self.st.f_max / self.force_unit
        upper_friction = self._friction_upper * np.repeat(contacts.reshape(-1) * f_max, FRICTION_ROWS)
        lower_friction = np.where(self._friction_upper > 0, 0.0, -np.inf)
        return np.r_[eq, lower_friction], np.r_[eq, upper_friction]

    def solve(self, s0: Array, s_ref: Array, yaws: Array, levers: Array, contacts: Array,
              f_ref: Array | None = None) -> QPResult:
        """s0 (12,) the measured state; s_ref (H, 12) the references of s_1 .. s_H; yaws (H,) and levers (H, 4, 3)
        the linearisation of each step; contacts (H, 4) the stance flags of each step."""
        H = self.st.horizon
        values = (s0, s_ref, yaws, levers)
        if not all(np.all(np.isfinite(v)) for v in values):
            return QPResult("NONFINITE", np.zeros((H, NF)), 0, float("nan"), 0.0)
        lower, upper = self._bounds(s0, yaws[0], levers[0], np.asarray(contacts, dtype=float))
        f_ref = np.zeros((H, NF)) if f_ref is None else np.asarray(f_ref, dtype=float)
        q = np.concatenate([(-2 * self.st.Q * s_ref).reshape(-1),
                            (-2 * self.st.alpha * self.force_unit * f_ref).reshape(-1)])
        self.solver.update(q=q, l=lower, u=upper, Ax=self._matrix(yaws, levers)[self.rows, self.cols])
        if self._previous is not None:
            self.solver.warm_start(x=self._shifted(self._previous))
        res = self.solver.solve(raise_error=False)  # a failed solve is a status, not an exception
        status = STATUS_OF_OSQP.get(_status_name(res.info.status_val), "FAILED")
        x = res.x
        if status == "SUCCESS" and not np.all(np.isfinite(x)):
            status = "NONFINITE"
        if status != "SUCCESS":
            return QPResult(status, np.zeros((H, NF)), int(res.info.iter), float("nan"), res.info.run_time)
        self._previous = x.copy()
        forces = x[NS * H:].reshape(H, NF) * self.force_unit
        cost = float(res.info.obj_val + np.sum(self.st.Q * s_ref * s_ref))
        return QPResult(status, forces, int(res.info.iter), cost, res.info.run_time)

    def _shifted(self, z: Array) -> Array:
        """The previous solution one step on: s_2 .. s_H, s_H; f_1 .. f_{H-1}, f_{H-1}."""
        H = self.st.horizon
        states, forces = z[:NS * H].reshape(H, NS), z[NS * H:].reshape(H, NF)
        return np.concatenate([np.r_[states[1:], states[-1:]].reshape(-1), np.r_[forces[1:], forces[-1:]].reshape(-1)])


def _status_name(value: int) -> str:
    for name, member in osqp.SolverStatus.__members__.items():
        if int(member) == int(value):
            return name
    return "OSQP_UNSOLVED"
