"""HKD-MPC, the controller of the paper, behind the loop's :class:`sim.controller.Controller` interface: the C
HS-DDP solver (:class:`hkd.solver.MPC`), its plan, the stance forces of eq. (5) and the swing targets it plans."""

from __future__ import annotations

import numpy as np

from hkd.abi import NLEG, U, X
from hkd.solver import MPC, Plan

from .config import ControllerConfig
from .controller import Measurement, SolveReport
from .reference import ReferenceGenerator

SWING_STATES = ("plan", "measured")


def next_touchdowns(plan: Plan) -> np.ndarray:
    """(N, 4): for each step k and leg j, the first step >= k at whose end leg j touches down, or -1."""
    N = plan.U.shape[0]
    c = plan.contacts
    out = np.full((N, NLEG), -1, dtype=int)
    for j in range(NLEG):
        nxt = -1
        for k in range(N - 1, -1, -1):
            if c[k, j] == 0 and c[k + 1, j] == 1:
                nxt = k
            out[k, j] = nxt
    return out


def plan_node(plan: Plan, t: float) -> int:
    """The plan's step at time t: floor((t - t0) / dt) within [0, N - 1]."""
    return int(min(max((t - plan.t0) / plan.dt, 0), plan.U.shape[0] - 1))


def planned_body(plan: Plan, t: float) -> np.ndarray:
    """x*_B(t) (12,): the plan's body state at t. The plan holds u over a step and integrates x with explicit Euler,
    so between nodes k and k + 1 its state is linear in t. Against node k alone, the body's own progress through
    the step read as a deviation, and the gain took back up to a third of a push's force (docs/measurements.md)."""
    k = plan_node(plan, t)
    along = min(max((t - plan.t0) / plan.dt - k, 0.0), 1.0)
    body = slice(0, X.feet.offset)
    return (1.0 - along) * plan.X[k, body] + along * plan.X[k + 1, body]


def plan_stance_forces(plan: Plan, t: float, body: np.ndarray, use_ddp_gain: bool = True) -> np.ndarray:
    """(12,) lambda = lambda*_k + K_lambda,B (x_B - x*_B(t)) (eq. 5) at step k of time t."""
    k, grf = plan_node(plan, t), U.grf.slice
    lam = plan.U[k, grf].copy()
    if use_ddp_gain:
        lam += plan.K[k, grf, :X.feet.offset] @ (body - planned_body(plan, t))
    return lam


class HKDMPC:
    """One robot's HS-DDP MPC in the loop. ``swing_state``: the state of a swing leg given to the solver, "plan"
    (the previous plan's joints) or "measured"."""

    def __init__(self, robot: str, cfg: ControllerConfig, reference: ReferenceGenerator, *,
                 use_ddp_gain: bool | None = None, use_feedback_warm_start: bool = True,
                 reuse_multipliers: bool = True, swing_state: str = "plan"):
        if swing_state not in SWING_STATES:
            raise ValueError(f"swing_state must be one of {SWING_STATES}, got {swing_state!r}")
        self.cfg, self.reference, self.swing_state = cfg, reference, swing_state
        self.period = cfg.dt  # the loop replans every period
        self.solver = MPC(robot, **cfg.mpc_settings())
        self.solver.set_switches(use_feedback_warm_start, reuse_multipliers)
        self.use_ddp_gain = cfg.use_ddp_gain if use_ddp_gain is None else use_ddp_gain
        self.plan: Plan | None = None
        self._candidate: Plan | None = None
        self._touchdowns: np.ndarray | None = None
        self.follower = None  # sim/controller_c.py, PlanFollowerC: stance forces and swing targets from C

    @property
    def has_plan(self) -> bool:
        return self.plan is not None

    def _node(self, t: float) -> int:
        return plan_node(self.plan, t)

    def first_step_contact(self, t: float) -> np.ndarray:
        """(4,) the contact of the horizon's first step from t, which the solver reads x's y_j by. The schedule
        samples each step at its middle, so a switch within half a step of t makes it differ from the contact at
        t: built by that, x handed the solver a lifting foot's world position as joint angles (a Mini Cheetah
        landing then planned a roll, and fell)."""
        return self.reference.motion.schedule(t, 1, self.reference.dt)[0]

    def model_state(self, m: Measurement) -> np.ndarray:
        """x (24): the body estimate; y_j the foot of a leg in stance in the horizon's first step, or the leg's
        joints."""
        first = self.first_step_contact(m.t)
        y = np.concatenate([m.feet[j] if first[j] else m.q[3 * j:3 * j + 3] for j in range(NLEG)])
        plan = self.plan
        if plan is not None and self.swing_state == "plan":
            # A swing leg's y in the HKD model is the MPC's own foothold-planning state: the real leg follows the
            # Bezier of the leg controller (lifted by swing_height), not the planned joint path. Feeding the
            # lifted leg back makes every replan lower the body to reach the ground by touchdown.
            k = int(min(max(round((m.t - plan.t0) / plan.dt), 0), plan.X.shape[0] - 1))
            for j in range(NLEG):
                if not first[j] and not plan.contacts[k, j]:
                    y[3 * j:3 * j + 3] = plan.X[k, X.feet.leg(j)]
        return np.concatenate([m.body, y])

    def replan(self, t: float, x: np.ndarray, contacts: np.ndarray, refs: np.ndarray) -> SolveReport:
        w, wt = self.cfg.w, self.cfg.w_terminal
        if self.plan is None:
            info = self.solver.init(x, t, contacts, refs, w, wt)
        else:
            info = self.solver.replan(x, t, contacts, refs, w, wt)
        plan = self.solver.plan() if info.ok else None
        if plan is not None:  # a failed replan leaves a plan that waits for publish in place
            self._candidate = plan
        return SolveReport(ok=plan is not None, status=info.status_name, message=info.message,
                           solve_time=info.solve_time, iterations=info.iterations, cost=info.cost,
                           max_violation=info.max_violation)

    def publish(self) -> None:
        if self._candidate is not None:
            self.plan, self._candidate = self._candidate, None
            if self.follower is not None:  # the C follower finds the touchdowns itself
                self.follower.publish(self.plan)
            else:
                self._touchdowns = next_touchdowns(self.plan)

    def stance_forces(self, t: float, body: np.ndarray) -> np.ndarray:
        """lambda = lambda* + K_lambda,B (x_B - x*_B) (eq. 5): the planned GRF with the DDP gain on the body."""
        if self.follower is not None:
            return self.follower.stance_forces(t, body)
        return plan_stance_forces(self.plan, t, body, self.use_ddp_gain)

    def swing_targets(self, t: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The plan's foothold (its post-reset state) at each leg's next touchdown inside the horizon; beyond the
        horizon, the Raibert foothold of the hip at the end of the horizon."""
        if self.follower is not None:
            return self.follower.swing_targets(t, x)
        plan, node = self.plan, self._node(t)
        N = plan.U.shape[0]
        targets, remaining = np.zeros((NLEG, 3)), np.zeros(NLEG)
        for j in range(NLEG):
            k_td = self._touchdowns[node, j]
            if k_td >= 0:
                targets[j] = plan.X[k_td + 1, X.feet.leg(j)]
                remaining[j] = plan.t0 + (k_td + 1) * plan.dt - t
                continue
            remaining[j] = (N - node) * plan.dt
            targets[j] = self.reference.touchdown_target(j, t, x, remaining[j])
        return targets, remaining
