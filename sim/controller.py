"""What the closed loop asks of a model-predictive controller (paper Fig. 3), so that another MPC (a convex MPC,
say) plugs into the same loop, gait composer, reference generator and leg controller.

At the MPC rate (100 Hz) the loop calls :meth:`Controller.replan` with the measured state and the horizon's
schedule and references; a new plan becomes the one in use when the loop calls :meth:`Controller.publish` (at
once, or after the solve time when latency is simulated). At the leg rate (500 Hz) it asks for the stance forces
and the swing touchdown targets of the plan in use.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Measurement:
    """What the loop measured at one leg tick (state estimate and joint sensors)."""

    t: float
    body: Array  # (12,) [theta, p, omega, v] estimate
    R: Array  # (3, 3) world-from-body rotation of the estimate
    feet: Array  # (4, 3) foot-sphere centres, world
    q: Array  # (12,) joint angles
    dq: Array  # (12,) joint rates
    contact: NDArray[np.int_]  # (4,) scheduled contact
    touching: NDArray[np.int_]  # (4,) sensed foot contact after the last physics step
    leg_body: Array | None = None  # (12,) the estimate at the trunk point, for the leg controller, when body is the
    # whole robot's CoM (config whole_body_com); None: body itself

    def for_legs(self) -> "Measurement":
        """The measurement the leg controller works on: its body at the trunk point, which the hips are fixed to."""
        return self if self.leg_body is None else replace(self, body=self.leg_body, leg_body=None)


@dataclass(frozen=True)
class SolveReport:
    """One replan as the loop logs it."""

    ok: bool  # a plan was produced (and waits for publish)
    status: str
    message: str
    solve_time: float  # s
    iterations: int
    cost: float
    max_violation: float  # m, touchdown constraint


class Controller(Protocol):
    period: float  # s between replans (the loop calls replan every period)

    def model_state(self, m: Measurement) -> Array:
        """The controller's state vector from a measurement (the HKD state x (24) for HKD-MPC)."""

    def replan(self, t: float, x: Array, contacts: NDArray[np.int_], refs: Array) -> SolveReport:
        """Plan the horizon from t: contacts (N+1, 4) and refs (N+1, NREF) from the reference generator."""

    def publish(self) -> None:
        """Make the last successful plan the one in use."""

    @property
    def has_plan(self) -> bool:
        """A plan is in use."""

    def stance_forces(self, t: float, body: Array) -> Array:
        """(12,) world GRFs of the four legs at time t (zero rows for swing legs), with the plan's feedback."""

    def swing_targets(self, t: float, x: Array) -> tuple[Array, Array]:
        """Touchdown targets (4, 3) and the time left until each leg's touchdown (4,)."""
