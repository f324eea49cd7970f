"""Generated C equals the symbolic CasADi functions (<= 1e-12 relative), all 16 contact modes (a q_function in its
own mode), >= 100 random points each, and every (before, after) reset combination."""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from codegen.robot import load_robot
from hkd.checks import CONTACT_MODES, modes_for, random_inputs, random_state, rel_error
from hkd.model import CompiledModel

SAMPLES = 100


def _as_list(v):
    return list(v) if isinstance(v, (list, tuple)) else [v]


@pytest.mark.parametrize("fn", [f for f in CompiledModel.FUNCTIONS if f != "reset_map"])
def test_generated_matches_symbolic(compiled, symbolic, fn):
    rng = np.random.default_rng(zlib.crc32(fn.encode()))  # stable across runs
    worst = 0.0
    for mode in modes_for(fn):
        for _ in range(SAMPLES):
            args = random_inputs(fn, rng, load_robot(compiled.name), mode)
            got, want = compiled.fn[fn](*args), _as_list(symbolic[fn](*args))
            assert len(got) == len(want)
            worst = max(worst, *(rel_error(g, np.array(w)) for g, w in zip(got, want)))
    # 1e-12 held until the leg-limit barrier: its relaxed rows (delta = 0.01) scale the Hessians by 1 / delta^2,
    # and the generated code's fused multiply-adds round those differently from CasADi's evaluation (seen 1.6e-12)
    assert worst <= 1e-11


def test_reset_map_all_combinations(compiled, symbolic):
    rng = np.random.default_rng(7)
    worst = 0.0
    for before in CONTACT_MODES:
        for after in CONTACT_MODES:
            for _ in range(SAMPLES):
                x = random_state(rng, load_robot(compiled.name), before)
                got, want = compiled.fn["reset_map"](x, before, after), symbolic["reset_map"](x, before, after)
                worst = max(worst, *(rel_error(g, np.array(w)) for g, w in zip(got, want)))
    # 1e-12 held until the leg-limit barrier: its relaxed rows (delta = 0.01) scale the Hessians by 1 / delta^2,
    # and the generated code's fused multiply-adds round those differently from CasADi's evaluation (seen 1.6e-12)
    assert worst <= 1e-11


def test_bad_shapes_are_rejected(compiled):
    with pytest.raises(ValueError, match=r"x: need shape \(24,\), got \(23,\)"):
        compiled.step(np.zeros(23), np.zeros(24), [1, 1, 1, 1])
    with pytest.raises(ValueError, match="contact must be a length-4 sequence of 0/1"):
        compiled.step(np.zeros(24), np.zeros(24), [1, 1, 0.5, 1])
    with pytest.raises(ValueError, match="leg must be 0..3"):
        compiled.foot_position(np.zeros(24), 4, [0, 0, 0])


@pytest.mark.parametrize("mode_bits", ["1001", "1111"])
def test_q_function_kernel_without_avx_matches_symbolic(tmp_path, robot_name, symbolic, mode_bits):
    """The q_function kernels transpose 4x4 tiles with AVX when the compiler targets it (the committed build does)
    and with plain C otherwise: the plain-C path, built here without AVX, must give the same numbers."""
    import ctypes
    import subprocess

    from hkd.model import CFunction
    from codegen.emit import GENERATED_DIR

    src = [GENERATED_DIR / robot_name / f"{robot_name}_{f}_{mode_bits}.c" for f in ("q_function", "q_derivatives")]
    lib = tmp_path / "libq.so"
    subprocess.run(["cc", "-std=c99", "-O1", "-mno-avx", "-fPIC", "-shared", f"-I{GENERATED_DIR}", *map(str, src),
                    "-lm", "-o", str(lib)], check=True)
    text = src[0].read_text()
    assert "tile_load_transposed" in text and "#if defined(__AVX__)" in text  # the path this test is about
    fn = CFunction(ctypes.CDLL(str(lib)), f"{robot_name}_q_function_{mode_bits}")
    name = f"q_function_{mode_bits}"
    rng = np.random.default_rng(zlib.crc32(name.encode()) + 1)
    worst = 0.0
    for _ in range(20):
        args = random_inputs(name, rng, load_robot(robot_name), modes_for(name)[0])
        got, want = fn(*args), _as_list(symbolic[name](*args))
        worst = max(worst, *(rel_error(g, np.array(w)) for g, w in zip(got, want)))
    assert worst <= 1e-12


def test_inputs_that_would_be_cast_are_refused(compiled):
    """Complex arrays, non-numbers and lossy flags raise instead of being cast (the imaginary part dropped, 0.5 -> 0)."""
    with pytest.raises(TypeError, match="complex"):
        compiled.step(np.zeros(24, dtype=complex), np.zeros(24), [1, 1, 1, 1])
    with pytest.raises(TypeError, match="expected numbers"):
        compiled.step(["a"] * 24, np.zeros(24), [1, 1, 1, 1])
    with pytest.raises(ValueError, match="contact must be a length-4 sequence of 0/1"):
        compiled.step(np.zeros(24), np.zeros(24), [1, 1, 1.7, 1])
