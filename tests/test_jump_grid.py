"""The jump grid (sim/jump_grid.py) in the closed loop: each jump motion with one target changed at a time.

Every leap cell must land, on both robots, with the CoM above 70 % of the standing height after the landing (the
issue's target; the lowest was 0.72 on 2026-12-20) and within 6 cm of the apex it asks.
Every Mini Cheetah run-jump-run cell must land too. A1's are not all there yet (issue 16's target is 0 falls): their
test holds the number of falls to what it was last, so that it can only get better, and A1's shipped run-jump-run
must land (test_shipped_run_jump_run_lands)."""

from __future__ import annotations

import pytest

from sim.jump_grid import GRID, JUMPS, run_cell

LEAPS = [(robot, JUMPS[robot][0], cell) for robot in sorted(JUMPS) for cell in GRID]
# Mini Cheetah: 3 of 10 fell until 2026-12-20, in the bound after the landing. The re-timed clock had put a replan
# 3 ms before the rear legs' lift-off, and the HKD state handed the solver their feet as joint angles
# (sim/hkd_mpc.py, first_step_contact); the plan rolled the body.
RUN_JUMP_RUN_CELLS = [("mini_cheetah", JUMPS["mini_cheetah"][1], cell) for cell in GRID]
A1_RUN_JUMP_RUN_FALLS = 1  # of 10, on 2026-12-20 (apex -20 %; 3 on 2026-12-16)
SHIPPED_RUN_JUMP_RUN = [("a1", JUMPS["a1"][1])]  # the Mini Cheetah's is a cell of test_run_jump_run_lands_in_every_cell


@pytest.mark.parametrize("robot,motion,cell", LEAPS, ids=[f"{r}-{c.name}" for r, _, c in LEAPS])
def test_leap_lands_in_every_cell(robot, motion, cell):
    r = run_cell(robot, motion, cell)
    assert not r["fell"], r
    assert r["landing_min_fraction"] >= 0.7, r
    assert r["peak_height"] >= r["asked"]["apex"] - 0.06, r


@pytest.mark.parametrize("robot,motion,cell", RUN_JUMP_RUN_CELLS, ids=[f"{r}-{c.name}" for r, _, c in RUN_JUMP_RUN_CELLS])
def test_run_jump_run_lands_in_every_cell(robot, motion, cell):
    r = run_cell(robot, motion, cell)
    assert not r["fell"], r
    assert r["landing_min_fraction"] >= 0.7, r


def test_a1_run_jump_run_falls_no_more_than_recorded():
    rows = [run_cell("a1", JUMPS["a1"][1], cell) for cell in GRID]
    falls = [r["cell"] for r in rows if r["fell"]]
    assert len(falls) <= A1_RUN_JUMP_RUN_FALLS, falls


@pytest.mark.parametrize("robot,motion", SHIPPED_RUN_JUMP_RUN, ids=[r for r, _ in SHIPPED_RUN_JUMP_RUN])
def test_shipped_run_jump_run_lands(robot, motion):
    # On 2026-12-19, on a 2-core AMD EPYC VM, A1's fell (it landed on the Intel Xeon VM): its 0.3 s push from 1.2 to
    # 2.4 m/s moved the body 0.5 m over feet planted v T / 2 ahead of the hip at the push's first speed, and the rear
    # legs ran out of reach. The footholds now take the reference's mean speed over the stance (sim/reference.py).
    r = run_cell(robot, motion, GRID[0])
    assert r["cell"] == "as shipped"
    assert not r["fell"], r
