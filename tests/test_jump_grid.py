"""The jump grid (sim/jump_grid.py) in the closed loop: each jump motion with one target changed at a time.

Every leap cell must land, on both robots, with the CoM above 70 % of the standing height after the landing (the
issue's target; the lowest was 0.72 on 2026-12-20) and within 6 cm of the apex it asks.
Every run-jump-run cell must land too, on both robots (issue 16's target: 0 falls in the grid; A1 fell in 1 to 3
cells until 2026-12-21, when a push's dip was limited to half of g)."""

from __future__ import annotations

import pytest

from codegen.robot import load_robot
from sim.closed_loop import SimOptions, run
from sim.gaits import load_motion
from sim.jump_check import jump_demands, largest_demand
from sim.jump_grid import GRID, JUMPS, markdown, run_cell, summary

LEAPS = [(robot, JUMPS[robot][0], cell) for robot in sorted(JUMPS) for cell in GRID]
# Mini Cheetah: 3 of 10 fell until 2026-12-20, in the bound after the landing. The re-timed clock had put a replan
# 3 ms before the rear legs' lift-off, and the HKD state handed the solver their feet as joint angles
# (sim/hkd_mpc.py, first_step_contact); the plan rolled the body.
# The A1's last fall (apex -20 %) came from its push's dip: the smoothstep down asked 1.0 g, the plan gave the feet
# no force, and the rear feet drifted 6 cm off the ground in the stance before the stroke (sim/jumps.py, _dip_depth).
RUN_JUMP_RUN_CELLS = [(robot, JUMPS[robot][1], cell) for robot in sorted(JUMPS) for cell in GRID]
# A cell that lands but misses a bound goes here with the reason (measured on the AMD VM, docs/measurements.md): it
# must still land, its bound is an expected failure, and a listed cell that meets it again fails the test until it
# leaves the list. A1's flight -0.04 s flew 0.26 s of 0.40 s until its push was shortened to 0.2 s, inside the legs'
# reach (0.35 s); its apex +20 % sank to 0.685 of the standing height until the push ended 1 cm lower, inside the
# knees' reach (0.77). When the stance gain came to follow the plan between its nodes (2026-12-24) the take-offs
# flew as high as they asked, and flight +0.04 s and payload +10 % sank to 0.65 and 0.69: their landings asked
# 1.34x and 1.33x what the legs hold. They hold since the touchdowns rise where the landings need the stroke
# (sim/jump_check.py, absorbing_touchdowns).
SHORT_OF_TARGET: dict[tuple[str, str], str] = {}


@pytest.mark.parametrize("robot,motion,cell", LEAPS, ids=[f"{r}-{c.name}" for r, _, c in LEAPS])
def test_leap_lands_in_every_cell(robot, motion, cell):
    r = run_cell(robot, motion, cell)
    assert not r["fell"], r
    assert r["landing_min_fraction"] >= 0.7, r
    assert r["peak_height"] >= r["asked"]["apex"] - 0.06, r


@pytest.mark.parametrize("robot,motion,cell", RUN_JUMP_RUN_CELLS,
                         ids=[f"{r}-{c.name}" for r, _, c in RUN_JUMP_RUN_CELLS])
def test_run_jump_run_lands_in_every_cell(robot, motion, cell):
    r = run_cell(robot, motion, cell)
    assert not r["fell"], r
    # it lands high enough, and it jumps: the flight lasts at least 70 % of what it asks (0.75 at least on
    # 2026-12-21; the Mini Cheetah's weakest were 0.5 when its dip asked 4 g and the feet left the ground before
    # the stroke)
    within = r["landing_min_fraction"] >= 0.7 and r["flight_time"] >= 0.7 * r["asked"]["flight_time"]
    short = SHORT_OF_TARGET.get((robot, cell.name))
    if short is None:
        assert within, r
    elif within:
        pytest.fail(f"{robot} {cell.name} meets its bounds again: take it out of SHORT_OF_TARGET ({r})")
    else:
        pytest.xfail(short)


# Robots the jumps were never tuned on, imported from their URDFs, with every shipped jump motion as A1 runs it, and
# the Mini Cheetah with A1's full-size jumps (it was shipped the _low versions). Where `hkd jump-check` finds a
# motion within the robot's legs (its largest push or landing ratio at most 1), the motion must land, every landing
# above 70 % of the standing height; where it finds the motion beyond them, the test makes no claim (Solo12's
# run-jump-run, 1.6x, falls; its continuous jumping, 1.47x, and mixed hopping, 1.23x, land on 2026-12-24, as do B1's
# run-jump-run, 1.45x, and mixed hopping, 1.09x).
# Go2's run-jump-run fell until the push's dip was limited to half of g (2026-12-21). Go1's fell from the held early
# touchdowns until the reach barrier's Hessian became Gauss-Newton (2026-12-21): its in-flight replans had failed
# (ERR_REGULARIZATION) on the exact Hessian's indefinite attitude curvature.
JUMP_MOTIONS = ("leap", "run_jump_run", "leap_low", "run_jump_run_low", "continuous_jumping", "mixed_hopping")
UNTUNED = ([pytest.param(robot, motion, id=f"{robot}-{motion}") for robot in ("b1", "go1", "go2", "solo12")
            for motion in JUMP_MOTIONS]
           + [pytest.param("mini_cheetah", motion, id=f"mini_cheetah-{motion}") for motion in ("leap", "run_jump_run")])
# The pairs jump-check finds beyond the robot's legs, where the test makes no claim; any other pair it finds beyond
# them fails the test (so the list of what is asserted cannot shrink unseen).
BEYOND_THE_LEGS = {("solo12", "run_jump_run"), ("solo12", "continuous_jumping"), ("solo12", "mixed_hopping"),
                   ("b1", "run_jump_run"), ("b1", "mixed_hopping")}
# Landings that sink below 70 % of the standing height (they must still land); the same rule as SHORT_OF_TARGET.
# Go2's run-jump-run sank to 0.698 once the stance forces followed the plan between its nodes (2026-12-24), and lands
# at 0.76 since a jump's feet reach the ground where the clock expects the touchdown (sim/legs.py, trunk_above_com).
UNTUNED_LOW_LANDINGS: dict[tuple[str, str], str] = {}


@pytest.mark.parametrize("robot,motion", UNTUNED)
def test_robots_not_tuned_for_land_the_jumps_their_legs_hold(robot, motion):
    rb = load_robot(robot)
    kind, worst = largest_demand(jump_demands(rb, load_motion(motion)))
    beyond = worst.ratio > 1.0
    assert beyond == ((robot, motion) in BEYOND_THE_LEGS), (kind, worst)
    if beyond:
        pytest.skip(f"hkd jump-check: its {kind} asks {worst.ratio:.2f}x what {robot}'s legs hold")
    r = run(SimOptions(robot=robot, motion=motion, seed=0))
    assert not r.metrics["fell"], (r.metrics["fell_at"], r.metrics["fall_reason"])
    flights = [f for f in r.metrics["flights"] if f["flight_time"] > 0.1]
    assert flights, r.metrics["flights"]  # it jumped
    lowest = min(f["landing_min_height"] for f in flights) / rb.standing_com_height
    low = UNTUNED_LOW_LANDINGS.get((robot, motion))
    if low is None:
        assert lowest >= 0.7, (lowest, flights)
    elif lowest >= 0.7:
        pytest.fail(f"{robot} {motion} lands above 0.7 again: take it out of UNTUNED_LOW_LANDINGS ({lowest:.3f})")
    else:
        pytest.xfail(low)


# The landings' rear knees touch the ground (measured 2026-12-23): the landing footholds lie 0.17-0.19 m ahead of the
# hips, and with a knee that bends backwards the rear knees come down to 4-8 mm above the floor; their calves then
# carry up to 1.8 kN for 10-16 ms (docs/measurements.md, "Knees on the ground at the landing"). The Mini Cheetah's
# leap keeps them off since its feet come to rest before they touch down (2026-12-24, sim/legs.py touchdown_match).
KNEELING_LANDINGS = [("a1", "leap")]


@pytest.mark.parametrize("robot,motion", KNEELING_LANDINGS, ids=[f"{r}-{m}" for r, m in KNEELING_LANDINGS])
def test_leap_landings_keep_the_knees_off_the_ground(robot, motion):
    """They land; that their knees touch the ground is an expected failure until the landing footholds keep the
    knees clear, and a landing where only the feet touch fails the test until it leaves KNEELING_LANDINGS."""
    r = run(SimOptions(robot=robot, motion=load_motion(motion), seed=0))
    assert not r.metrics["fell"], r.metrics["fell_at"]
    if r.link_contact_s:
        pytest.xfail(f"links other than the feet on the ground (s): {r.link_contact_s}")
    pytest.fail(f"{robot} {motion}: only the feet touch the ground now; take it out of KNEELING_LANDINGS")


def test_a1s_run_jump_run_meets_issue_16s_targets():
    """As shipped, the whole robot's CoM covers >= 1.0 m in the flight and peaks at >= 0.5 m (1.048 m and 0.506 m on
    2026-12-24; the peak was 0.499 m before the stance gain followed the plan between its nodes)."""
    r = run(SimOptions(robot="a1", motion=load_motion("run_jump_run"), seed=0))
    assert not r.metrics["fell"], r.metrics["fell_at"]
    (flight,) = [f for f in r.metrics["flights"] if f["flight_time"] > 0.2]
    assert flight["com_distance"] >= 1.0 and flight["com_peak_height"] >= 0.5, flight


def test_the_summary_averages_the_cells_that_landed():
    def row(cell, fell, distance=None, flight=None, low=None, grf=None, links=None):
        return {"robot": "a1", "motion": "leap", "cell": cell, "fell": fell, "distance": distance, "peak_height": None,
                "flight_time": flight, "asked": {"flight_time": 0.5, "apex": 0.52, "distance": 0.6},
                "landing_min_fraction": low,
                "landing_peak_grf": grf, "grf_capacity": 700.0, "links_on_ground": links or {}}
    rows = [row("x", False, 0.6, 0.4, 0.8, 800.0, {"RR_calf": 0.016}), row("y", True),
            row("z", False, 0.4, 0.5, 0.7, 600.0)]
    assert summary(rows) == ("a1 leap: 1 of 3 fell; mean flight 0.50 m, 0.90 of the asked time; lowest landing "
                             "0.70 of standing; 1 of 2 landings above the capacity; other links on the floor in 1 "
                             "of 3\n")
    table = markdown(rows).splitlines()
    assert table[2].endswith("| RR_calf 0.016 |") and table[4].endswith("| — |")
