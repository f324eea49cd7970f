"""The runtime's hand-written Q-function assembly (hkd_step_derivatives + hkd_q_assembly, sparse kernels over the
kept controls) equals a CasADi-generated one built independently from the symbolic model: Qx, Qxx, and the kept
rows of Qu, Quu, Qux, for the runtime-status and the trot-specialised generated variants and for the model's
q_function_1001 (CasADi derivatives + the pattern kernel)."""

from __future__ import annotations

import pytest

from bench.q_study import study


@pytest.mark.parametrize("robot", ["a1", "mini_cheetah"])
def test_hand_q_assembly_matches_generated(robot):
    r = study(robot, reps=2, opt=("-O0",))  # -O0: seconds to compile; the timings are not used here
    assert r["max_rel_diff_rt"] <= 1e-12
    assert r["max_rel_diff_mode"] <= 1e-12
    assert r["max_rel_diff_model"] <= 1e-12
