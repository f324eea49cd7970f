"""The Python binding of the solver refuses what would otherwise be cast silently on its way to C: lossy contact
flags, complex or non-numeric arrays, integer settings that wrap in a C int. Each case raises before C is called
and leaves the published plan as it was."""

from __future__ import annotations

import numpy as np
import pytest

from codegen import load_robot
from codegen.reference_ocp import OCPSettings, make_reference, standing_state, trot_schedule
from hkd.abi import NREF
from hkd.solver import MPC


@pytest.fixture(scope="module")
def solved():
    robot, st = load_robot("a1"), OCPSettings()
    c = trot_schedule(st.N, stance_steps=st.N // 2, lead_in=5)
    x0 = standing_state(robot, c[0])
    refs = make_reference(robot, x0, c, st)
    m = MPC("a1")
    assert m.init(x0, 0.0, c, refs, st.w, st.w_terminal).ok
    return m, st, c, x0, refs


@pytest.mark.parametrize("value", [0.5, 1.7, 2.0 ** 32 + 1, np.nan])
def test_lossy_contact_flags_are_refused(solved, value):
    m, st, c, x0, refs = solved
    before = m.plan()
    bad = c.astype(float)
    bad[3, 1] = value
    with pytest.raises(ValueError, match=r"contacts: entry \(3, 1\)"):
        m.replan(x0, 0.01, bad, refs, st.w, st.w_terminal)
    np.testing.assert_array_equal(m.plan().X, before.X)


def test_complex_and_non_numeric_arrays_are_refused(solved):
    m, st, c, x0, refs = solved
    with pytest.raises(TypeError, match="state x: complex"):
        m.replan(x0.astype(complex), 0.01, c, refs, st.w, st.w_terminal)
    with pytest.raises(TypeError, match="refs: complex"):
        m.replan(x0, 0.01, c, refs + 0j, st.w, st.w_terminal)
    with pytest.raises(TypeError, match="w: expected numbers"):
        m.replan(x0, 0.01, c, refs, np.array(["1"] * 25), st.w_terminal)
    with pytest.raises(TypeError, match="t: must be a real number"):
        m.replan(x0, 1j, c, refs, st.w, st.w_terminal)
    with pytest.raises(ValueError, match=rf"refs: need shape \(51, {NREF}\)"):
        m.replan(x0, 0.01, c, refs[:, :40], st.w, st.w_terminal)


@pytest.mark.parametrize("settings, message", [
    (dict(N=2 ** 32 + 50), r"MPC setting N: must be in"),
    (dict(N=50.0), r"MPC setting N: must be an integer"),
    (dict(max_iterations="10"), r"MPC setting max_iterations: must be an integer"),
    (dict(dt=0.01j), r"MPC setting dt: must be a real number"),
    (dict(sparse_kernels=1.5), r"MPC setting sparse_kernels: must be an integer"),
])
def test_settings_that_would_wrap_or_cast_are_refused(settings, message):
    with pytest.raises((TypeError, ValueError), match=message):
        MPC("a1", **settings)


def test_switches_must_be_flags(solved):
    m = solved[0]
    with pytest.raises(ValueError, match="use_feedback_warm_start must be true/false or 0/1"):
        m.set_switches(2, True)
    m.set_switches(True, True)
