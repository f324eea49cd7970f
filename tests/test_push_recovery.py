"""Push recovery in the closed loop: a 0.1 s push on the trunk at t = 2 s, in each direction, during a trot and a
bound, on A1 and the Mini Cheetah (ground truth, seed 0, the controller in C).

Each impulse is about half the largest one the robot survived in `make compare`'s bisection (trot) or in
`campaigns/push.toml` (bound) on 2026-12-24 (docs/measurements.md, "Push robustness since 2026-12-16, traced"):
survival is not monotonic in the impulse near that edge (the Mini Cheetah's bound survives 10 and 20 N s sideways
and falls at 15), and these levels and 2 N s either side of them all survive. The run must not fall, and must
recover: over its last second the speed along its heading is back within 15 % of the command and the speed across
it under 0.1 m/s. A controller that did not reject the push (no feedback from the measured
state, a wrong sign in the GRFs, a leg controller that ignores the plan) would fall or drift away."""

from __future__ import annotations

import numpy as np
import pytest

from sim.closed_loop import Push, SimOptions, run
from sim.gaits import load_motion

PUSH_AT, PUSH_FOR, DURATION = 2.0, 0.1, 5.0
DIRECTIONS = {"+x": (1.0, 0.0), "-x": (-1.0, 0.0), "+y": (0.0, 1.0), "-y": (0.0, -1.0)}
# N s per direction (+x, -x, +y, -y), about half the largest survived
IMPULSES = {
    ("a1", "trot"): (17, 20, 12, 12),  # survived 33.5 / >= 41.2 / 24.5 / 25.1 (make compare)
    ("a1", "bound"): (15, 10, 15, 15),  # survived 30 / 20 / 30 / 30 (campaigns/push.toml, 10 N s steps)
    ("mini_cheetah", "trot"): (11, 13, 6, 6),  # survived 21.7 / 25.5 / 12.1 / 12.5 (make compare)
    ("mini_cheetah", "bound"): (10, 5, 10, 10),  # survived 20 / 10 / 20 / 20 (campaigns/push.toml)
}
CASES = [(robot, motion, d, impulse) for (robot, motion), values in IMPULSES.items()
         for d, impulse in zip(DIRECTIONS, values)]


@pytest.mark.parametrize("robot,motion,direction,impulse", CASES,
                         ids=[f"{r}-{m}-{d}-{i}Ns" for r, m, d, i in CASES])
def test_a_push_is_rejected(robot, motion, direction, impulse):
    ex, ey = DIRECTIONS[direction]
    force = impulse / PUSH_FOR
    r = run(SimOptions(robot=robot, motion=motion, duration=DURATION, seed=0,
                       push=Push(t=PUSH_AT, force=(force * ex, force * ey, 0.0), duration=PUSH_FOR)))
    assert not r.metrics["fell"], f"fell at {r.fell_at} s ({r.fall_reason})"
    last = r.t >= DURATION - 1.0
    # in the heading frame: the reference turns with the measured yaw (sim/reference.py), so a push that yaws the
    # body sends it on along its new heading (A1's bound: 0.2 rad, 0.2 m/s sideways in the world)
    yaw = r.x[last, 2]
    vx, vy = r.x[last, 9], r.x[last, 10]
    v = np.array([np.mean(np.cos(yaw) * vx + np.sin(yaw) * vy), np.mean(-np.sin(yaw) * vx + np.cos(yaw) * vy)])
    command = load_motion(motion).segment(DURATION - 0.5).vx  # the motion file's speed in the last second
    assert abs(v[0] - command) <= 0.15 * command, f"forward speed {v[0]:.3f} m/s in the last second"
    assert abs(v[1]) <= 0.1, f"sideways speed {v[1]:.3f} m/s in the last second"
    assert np.isfinite(r.x).all()
