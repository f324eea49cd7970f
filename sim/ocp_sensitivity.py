"""Which cost term shapes a plan (``hkd ocp-sensitivity``): the OCP of one closed-loop replan, solved to
convergence as configured and with each weight group of paper eq. (10) scaled, and what each plan does at its first
take-off (or at the horizon's end if it has no flight).

The closed loop runs the motion with the Python controller (the C one's oracle) up to the first replan at or after
``--at``; that replan's state, contact schedule and references are then solved from the loop's plan with
``hkd_mpc_init`` (DDP iterations until it converges or stops) once per weight setting. A group whose scaling moves
the take-off far while the configured solve does not converge is where to look: on 2026-12-24 the terminal foothold
weight did so in A1's run-jump-run and led to a landing foothold read from the flight's duration
(docs/measurements.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hkd.abi import REF, W, WT, X
from hkd.solver import MPC

from .closed_loop import ClosedLoop, SimOptions
from .gaits import Motion

Array = NDArray[np.float64]
FACTORS = (0.1, 10.0)
BODY_PARTS = ("attitude", "position", "angular velocity", "velocity")  # the 4 x 3 blocks of Q_body (paper order)


@dataclass(frozen=True)
class Group:
    name: str
    terminal: bool  # a block of the terminal weights (WT) instead of the running ones (W)
    start: int
    size: int


def weight_groups() -> tuple[Group, ...]:
    """The weight blocks of W and WT (hkd.abi, generated from codegen/layout.py), Q_body split into its four parts;
    the torque and reach fractions are limits, not weights, and are left out."""
    groups = []
    for terminal, layout, prefix in ((False, W, ""), (True, WT, "terminal ")):
        for seg in layout.segments:
            if seg.name in ("torque_fraction", "reach_fraction"):
                continue
            if seg.name == "body":
                groups += [Group(f"{prefix}body {part}", terminal, seg.offset + 3 * i, 3)
                           for i, part in enumerate(BODY_PARTS)]
            else:
                groups.append(Group(f"{prefix}{seg.name}", terminal, seg.offset, seg.size))
    return tuple(groups)


@dataclass(frozen=True)
class Moment:
    """One replan of the closed loop: what the solver was given, and the loop's plan as the initial guess."""

    robot: str
    t: float
    x: Array  # (24,)
    contacts: NDArray[np.int_]  # (N+1, 4)
    refs: Array  # (N+1, NREF)
    u_guess: Array  # (N, 24)
    w: Array
    w_terminal: Array
    settings: dict


class _Reached(Exception):
    pass


def capture(robot: str, motion: Motion, t: float) -> Moment:
    """Run ``motion`` on ``robot`` (ground truth, seed 0, Python controller) to its first replan at or after t."""
    loop = ClosedLoop(SimOptions(robot=robot, motion=motion, implementation="python"))
    replan, cfg, found = loop.replan, loop.controller.cfg, []

    def hooked(t_replan: float, x: np.ndarray) -> None:
        if t_replan >= t - 1e-9 and loop.controller.has_plan:
            contacts, refs = loop.reference(t_replan, x)
            found.append(Moment(robot, t_replan, x.copy(), contacts, refs, loop.controller.plan.U.copy(),
                                cfg.w.copy(), cfg.w_terminal.copy(), cfg.mpc_settings()))
            raise _Reached
        replan(t_replan, x)

    loop.replan = hooked
    try:
        run = loop.run()
    except _Reached:
        return found[0]
    raise ValueError(f"t = {t}: the run of {motion.name} on {robot} ended at {run.t[-1]:.2f} s "
                     f"({'a fall' if run.fell_at is not None else 'the motion ends'}) before replanning there")


@dataclass(frozen=True)
class Outcome:
    label: str
    status: str
    iterations: int
    cost: float
    node: int  # the plan's first flight node (all feet up), or N without a flight
    velocity: Array  # (3,) the plan's CoM velocity at that node
    reference: Array  # (3,) the reference's


def solve(moment: Moment, w: Array, w_terminal: Array, label: str) -> Outcome:
    """The moment's OCP with these weights, from the loop's plan, iterated to convergence (``init``)."""
    solver = MPC(moment.robot, **moment.settings)
    info = solver.init(moment.x, moment.t, moment.contacts, moment.refs, w, w_terminal, u_guess=moment.u_guess)
    plan = solver.plan()
    if plan is None:
        return Outcome(label, info.status_name, info.iterations, float("nan"), 0, np.full(3, np.nan),
                       np.full(3, np.nan))
    flight = np.flatnonzero(plan.contacts.sum(axis=1) == 0)
    node = int(flight[0]) if flight.size else len(plan.X) - 1
    v = X.velocity.slice  # the body reference is laid out as the state's body part
    return Outcome(label, info.status_name, info.iterations, info.cost, node, plan.X[node, v].copy(),
                   moment.refs[node, REF.body.offset:][v].copy())


def sweep(moment: Moment, factors: tuple[float, ...] = FACTORS) -> list[Outcome]:
    """As configured, then every weight group of :func:`weight_groups` scaled by each factor."""
    out = [solve(moment, moment.w, moment.w_terminal, "as configured")]
    for g in weight_groups():
        for f in factors:
            w, wt = moment.w.copy(), moment.w_terminal.copy()
            target = wt if g.terminal else w
            target[g.start:g.start + g.size] *= f
            out.append(solve(moment, w, wt, f"{g.name} x {f:g}"))
    return out


def describe(moment: Moment, outcomes: list[Outcome]) -> str:
    """A markdown table, one row per solve."""
    node = outcomes[0].node
    where = "its first flight node" if moment.contacts[node].sum() == 0 else "the horizon's end"
    lines = [f"# {moment.robot}: the OCP of the replan at t = {moment.t:.3f} s, solved to convergence",
             f"CoM velocity at {where} (node {node}), against the reference's",
             "| weights | status | iterations | cost | vx (ref) m/s | vz (ref) m/s |", "|---|---|---|---|---|---|"]
    for o in outcomes:
        lines.append(f"| {o.label} | {o.status} | {o.iterations} | {o.cost:.3f} | {o.velocity[0]:.3f} "
                     f"({o.reference[0]:.2f}) | {o.velocity[2]:.3f} ({o.reference[2]:.2f}) |")
    return "\n".join(lines)
