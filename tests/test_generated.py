"""Generated C equals the symbolic CasADi functions (<= 1e-12 relative), all 16 contact modes (a q_function in its
own mode), >= 100 random points each, and every (before, after) reset combination."""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from codegen.checks import CONTACT_MODES, modes_for, random_inputs, random_state, rel_error
from codegen.compiled import CompiledModel

SAMPLES = 100


def _as_list(v):
    return list(v) if isinstance(v, (list, tuple)) else [v]


@pytest.mark.parametrize("fn", [f for f in CompiledModel.FUNCTIONS if f != "reset_map"])
def test_generated_matches_symbolic(compiled, symbolic, fn):
    rng = np.random.default_rng(zlib.crc32(fn.encode()))  # stable across runs
    worst = 0.0
    for mode in modes_for(fn):
        for _ in range(SAMPLES):
            args = random_inputs(fn, rng, compiled.robot, mode)
            got, want = compiled.fn[fn](*args), _as_list(symbolic[fn](*args))
            assert len(got) == len(want)
            worst = max(worst, *(rel_error(g, np.array(w)) for g, w in zip(got, want)))
    assert worst <= 1e-12


def test_reset_map_all_combinations(compiled, symbolic):
    rng = np.random.default_rng(7)
    worst = 0.0
    for before in CONTACT_MODES:
        for after in CONTACT_MODES:
            for _ in range(SAMPLES):
                x = random_state(rng, compiled.robot, before)
                got, want = compiled.fn["reset_map"](x, before, after), symbolic["reset_map"](x, before, after)
                worst = max(worst, *(rel_error(g, np.array(w)) for g, w in zip(got, want)))
    assert worst <= 1e-12


def test_bad_shapes_are_rejected(compiled):
    with pytest.raises(ValueError, match="x must have 24 entries"):
        compiled.step(np.zeros(23), np.zeros(24), [1, 1, 1, 1])
    with pytest.raises(ValueError, match="contact must be a length-4 sequence of 0/1"):
        compiled.step(np.zeros(24), np.zeros(24), [1, 1, 0.5, 1])
    with pytest.raises(ValueError, match="leg must be 0..3"):
        compiled.foot_position(np.zeros(24), 4, [0, 0, 0])
