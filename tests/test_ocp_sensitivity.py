"""hkd ocp-sensitivity (sim/ocp_sensitivity.py): the weight groups cover the layouts, and on A1's run-jump-run the
configured OCP before the take-off converges to the asked take-off while a weight that matters moves it."""

from __future__ import annotations

import numpy as np
import pytest

from hkd.abi import NW, NWT, W, WT
from sim.gaits import load_motion
from sim.ocp_sensitivity import capture, describe, solve, sweep, weight_groups


def test_the_groups_cover_every_weight_once_and_no_limit():
    covered = {False: np.zeros(NW, dtype=int), True: np.zeros(NWT, dtype=int)}
    for g in weight_groups():
        covered[g.terminal][g.start:g.start + g.size] += 1
    limits = {False: [W.torque_fraction.offset, W.reach_fraction.offset], True: [WT.reach_fraction.offset]}
    for terminal, counts in covered.items():
        want = np.ones_like(counts)
        want[limits[terminal]] = 0
        np.testing.assert_array_equal(counts, want)


@pytest.fixture(scope="module")
def before_takeoff():
    """A1's run-jump-run 40 ms before its take-off at 2.5 s."""
    return capture("a1", load_motion("run_jump_run"), 2.46)


def test_the_configured_plan_before_the_takeoff_converges_to_the_asked_takeoff(before_takeoff):
    """Until 2026-12-24 this solve stopped at 100 iterations and took off at 2.14 / 1.83 m/s for 2.38 / 2.03: its
    landing footholds were read from the flight's duration (tests/test_kinematics.py)."""
    m = before_takeoff
    assert m.t == pytest.approx(2.46, abs=1e-9) and m.contacts[0].all() and not m.contacts[10].any()
    o = solve(m, m.w, m.w_terminal, "as configured")
    assert o.status == "SUCCESS" and o.iterations < 40, o
    assert m.contacts[o.node].sum() == 0 and m.contacts[o.node - 1].sum() == 4  # the take-off node
    np.testing.assert_allclose(o.velocity[[0, 2]], o.reference[[0, 2]], rtol=0.05)


def test_a_weight_that_matters_moves_the_takeoff_and_the_table_shows_it(before_takeoff):
    """Ten times the terminal position weight pulls the plan towards the horizon-end position it trails, so it takes
    off faster (+0.11 m/s on 2026-12-24); the scaling must reach the solver's terminal weights to do that."""
    outcomes = sweep(before_takeoff, factors=(10.0,))
    by = {o.label: o for o in outcomes}
    assert len(outcomes) == 1 + len(weight_groups())
    base, pulled = by["as configured"], by["terminal body position x 10"]
    assert pulled.velocity[0] > base.velocity[0] + 0.05, (base, pulled)
    text = describe(before_takeoff, outcomes)
    assert "| terminal body position x 10 | SUCCESS |" in text and "first flight node (node 4)" in text


def test_a_time_after_the_run_ends_is_refused():
    with pytest.raises(ValueError, match="before replanning there"):
        capture("a1", load_motion("stand"), 50.0)
