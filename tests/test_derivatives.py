"""CasADi derivatives (as compiled into C) against central finite differences of the compiled values.

Random points for every contact mode (and every reset pair). Central differences with step h have error
O(h^2 f''') + O(eps f / h); with h = 1e-6 the tolerance 1e-6 relative to max(1, |J|) leaves a wide margin."""

from __future__ import annotations

import functools

import numpy as np
import pytest

import casadi as ca

from codegen.model import LIMB_BARRIER_DELTA, HKDModel
from codegen.robot import load_robot
from hkd.abi import NW, W, WT
from hkd.checks import CONTACT_MODES, random_inputs, random_state

H = 1e-6
TOL = 1e-6
SAMPLES = 100
_SCALE = 0.0


def fd_jacobian(f, z: np.ndarray) -> np.ndarray:
    """Central differences; also records the value scale, which sets the round-off floor eps |f| / h."""
    global _SCALE
    _SCALE = float(np.max(np.abs(f(z)), initial=0.0))
    cols = []
    for i in range(z.size):
        e = np.zeros_like(z)
        e[i] = H
        cols.append((np.asarray(f(z + e)).ravel(order="F") - np.asarray(f(z - e)).ravel(order="F")) / (2 * H))
    return np.array(cols).T


def assert_close(analytic, numeric, what):
    analytic = np.asarray(analytic).reshape(numeric.shape, order="F")
    roundoff = 10 * np.finfo(float).eps * _SCALE / H
    err = np.max(np.abs(analytic - numeric) / (np.maximum(1.0, np.abs(numeric)) * TOL + roundoff))
    assert err <= 1.0, f"{what}: error {err:.2f} x tolerance (round-off floor {roundoff:.1e})"


def _modes(n_per_mode):
    for mode in CONTACT_MODES:
        for k in range(n_per_mode):
            yield mode, k


def test_step_jacobians(compiled):
    rng = np.random.default_rng(1)
    for mode, _ in _modes(SAMPLES):
        x, u, s, dt = random_inputs("step", rng, load_robot(compiled.name), mode)
        A, B = compiled.step_jacobians(x, u, s, dt)
        assert_close(A, fd_jacobian(lambda z: compiled.step(z, u, s, dt), x), f"A mode {mode}")
        assert_close(B, fd_jacobian(lambda z: compiled.step(x, z, s, dt), u), f"B mode {mode}")


def test_reset_jacobian_all_combinations(compiled):
    rng = np.random.default_rng(2)
    for before in CONTACT_MODES:
        for after in CONTACT_MODES:
            for _ in range(4):  # 256 pairs x 4 = 1024 states (the C-vs-symbolic test covers 100 per pair)
                x = random_state(rng, load_robot(compiled.name), before)
                P = compiled.reset_jacobian(x, before, after)
                assert_close(P, fd_jacobian(lambda z: compiled.reset(z, before, after), x), f"P {before}->{after}")


def test_touchdown_constraint_gradient_and_hessian(compiled):
    rng = np.random.default_rng(3)
    f_h, f_hxx = compiled.fn["touchdown_constraint"], compiled.fn["touchdown_hessian"]
    for _ in range(SAMPLES):
        x, ground = random_inputs("touchdown_constraint", rng, load_robot(compiled.name), (0, 0, 0, 0))
        h, hx = f_h(x, ground)
        assert_close(hx, fd_jacobian(lambda z: f_h(z, ground)[0], x), "h_x")
        w = rng.uniform(-10, 10, 4)
        (hxx,) = f_hxx(x, w)
        assert_close(hxx, fd_jacobian(lambda z: w @ f_h(z, ground)[1], x), "h_xx")
        assert np.allclose(hxx, hxx.T, atol=1e-12)


# A leg-limit row just inside its limit (0 < g < FD_CLEAR) sits in the log barrier's steep part: curvature 1 / g^2
# and more above it, where central differences lose their accuracy. Such samples are left to test_generated.py,
# which compares them with the symbolic derivatives exactly; every other sample is checked here.
FD_CLEAR = 0.05


def _limits_clear(compiled, x, u, s, ref, w) -> bool:
    (g,) = compiled.fn["limb_constraints"](x, u, s, ref, w)
    return not np.any((g > 0) & (g < FD_CLEAR))


def _barrier_slopes(g: float) -> tuple[float, float, float]:
    """(b, b', b'') of the relaxed log barrier at g, written out from its definition (codegen/model.py)."""
    d = LIMB_BARRIER_DELTA
    if g > d:
        return -np.log(g), -1.0 / g, 1.0 / g**2
    return 0.5 * (((g - 2 * d) / d) ** 2 - 1) - np.log(d), (g - 2 * d) / d**2, 1.0 / d**2


@functools.cache
def _abad_to_foot(robot_name: str) -> tuple[list[ca.Function], list[float]]:
    """Per leg x -> (d, J_d, d2 d_i/dx2 for i = 0..2): the abad-to-foot vector and its derivatives; and the legs'
    reach."""
    model = HKDModel(load_robot(robot_name))
    xs = ca.SX.sym("x", 24)
    functions = []
    for j in range(4):
        d = model.abad_to_foot(j, xs)
        second = [ca.hessian(d[i], xs)[0] for i in range(3)]
        functions.append(ca.Function("d", [xs], [d, ca.jacobian(d, xs), *second]))
    return functions, [model.leg_reach(j) for j in range(4)]


def _reach_hessians(compiled, x, s, weight, fraction) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Newton and exact Hessians of weight * sum over stance legs of b(g_j), built independently of the
    generated ones from the kinematics d(x) (abad to foot): Gauss-Newton J_d' phi_dd J_d with phi_dd = b'' grad_d g
    grad_d g' + b' hess_d g, where g = 1 - |d|^2 / r^2 (grad_d g = -2 d / r^2, hess_d g = -2 I / r^2); exact adds
    sum_i b' (grad_d g)_i hess_x d_i, the curvature of d through the attitude."""
    kinematics, reach = _abad_to_foot(compiled.name)
    gauss_newton, exact = np.zeros((24, 24)), np.zeros((24, 24))
    for j in np.flatnonzero(s):
        d, jd, *d_xx = (np.asarray(v) for v in kinematics[j](x))
        d = d.ravel()
        radius = fraction * reach[j]
        _, db, ddb = _barrier_slopes(1 - d @ d / radius**2)
        grad_g = -2 * d / radius**2
        term = weight * jd.T @ (ddb * np.outer(grad_g, grad_g) - db * 2 / radius**2 * np.eye(3)) @ jd
        gauss_newton += term
        exact += term + weight * db * sum(grad_g[i] * d_xx[i] for i in range(3))
    return gauss_newton, exact


def test_reach_curvature_is_gauss_newton_and_positive_semidefinite(compiled):
    """lxx holds the reach rows' Gauss-Newton curvature, never their exact indefinite Hessian: with every weight but
    the limb barrier's at 0 and no load, lxx is that curvature alone, and it is positive semidefinite."""
    rng = np.random.default_rng(6)
    f = compiled.fn["running_cost"]
    for mode, _ in _modes(SAMPLES // 4):
        x, u, s, ref, w, dt = random_inputs("running_cost", rng, load_robot(compiled.name), mode)
        w_limb = np.zeros(NW)
        for k in (W.limb_barrier.offset, W.torque_fraction.offset, W.reach_fraction.offset):
            w_limb[k] = w[k]
        expected, _ = _reach_hessians(compiled, x, s, w[W.limb_barrier.offset], w[W.reach_fraction.offset])
        lxx = np.asarray(f(x, np.zeros(24), s, ref, w_limb, dt)[3]).reshape(24, 24, order="F")
        assert np.allclose(lxx, dt * expected, rtol=1e-5, atol=1e-6 * max(1.0, np.abs(dt * expected).max()))
        assert np.linalg.eigvalsh(0.5 * (lxx + lxx.T)).min() >= -1e-9 * max(1.0, np.abs(lxx).max())


def test_running_cost_derivatives(compiled):
    rng = np.random.default_rng(4)
    f = compiled.fn["running_cost"]
    checked = 0
    for mode, _ in _modes(SAMPLES):
        x, u, s, ref, w, dt = random_inputs("running_cost", rng, load_robot(compiled.name), mode)
        if not _limits_clear(compiled, x, u, s, ref, w):
            continue
        checked += 1
        l, lx, lu, lxx, luu, lux = f(x, u, s, ref, w, dt)
        xu = np.concatenate([x, u])

        def split(z):
            return z[:24], z[24:]

        reach_gn, reach_exact = _reach_hessians(compiled, x, s, w[W.limb_barrier.offset], w[W.reach_fraction.offset])
        grad = fd_jacobian(lambda z: f(*split(z), s, ref, w, dt)[0], xu)
        assert_close(np.concatenate([lx, lu]), grad.ravel(), "lx, lu")
        hess = fd_jacobian(lambda z: np.concatenate(f(*split(z), s, ref, w, dt)[1:3]), xu)
        # lxx is the exact Hessian with the reach rows' curvature through the attitude left out
        assert_close(np.asarray(lxx).reshape(24, 24, order="F") + dt * (reach_exact - reach_gn), hess[:24, :24],
                     "lxx")
        assert_close(luu, hess[24:, 24:], "luu")
        assert_close(lux, hess[24:, :24], "lux")
    assert checked >= SAMPLES // 2, f"only {checked} samples clear of the limits' steep band"


def test_terminal_cost_derivatives(compiled):
    rng = np.random.default_rng(5)
    f = compiled.fn["terminal_cost"]
    checked = 0
    for mode, _ in _modes(SAMPLES):
        x, s, ref, w = random_inputs("terminal_cost", rng, load_robot(compiled.name), mode)
        w_run = np.zeros(NW)  # the terminal reach row is the running one with the terminal fraction
        w_run[W.torque_fraction.offset], w_run[W.reach_fraction.offset] = 1.0, w[WT.reach_fraction.offset]
        if not _limits_clear(compiled, x, np.zeros(24), s, ref, w_run):
            continue
        checked += 1
        l, lx, lxx = f(x, s, ref, w)
        reach_gn, reach_exact = _reach_hessians(compiled, x, s, w[WT.limb_barrier.offset], w[WT.reach_fraction.offset])
        hess = fd_jacobian(lambda z: f(z, s, ref, w)[1], x)
        assert_close(np.asarray(lxx).reshape(24, 24, order="F") + reach_exact - reach_gn, hess, "lxx")
        assert_close(lx, fd_jacobian(lambda z: f(z, s, ref, w)[0], x), "lx")
    assert checked >= SAMPLES // 2, f"only {checked} samples clear of the limits' steep band"


def test_grf_constraint_jacobian_and_barrier(compiled):
    rng = np.random.default_rng(6)
    fg, fb = compiled.fn["grf_constraints"], compiled.fn["grf_barrier"]
    inner = outer = 0
    for mode, _ in _modes(SAMPLES):
        u, s = random_inputs("grf_constraints", rng, load_robot(compiled.name), mode)
        g, gu = fg(u, s)
        assert_close(gu, fd_jacobian(lambda z: fg(z, s)[0], u), "g_u")
        _, _, eps, delta = random_inputs("grf_barrier", rng, load_robot(compiled.name), mode)
        # keep FD steps away from the barrier's switching point g = delta
        if np.min(np.abs(g - delta)[np.repeat(s, 5) > 0], initial=1.0) < 1e-3:
            continue
        b, bu, buu = fb(u, s, eps, delta)
        # the runtime sums grf_barrier_leg over the stance legs instead: the same value and blocks
        legs = [compiled.fn["grf_barrier_leg"](u[3 * j: 3 * j + 3], eps, delta) for j in range(4)]
        assert_close(np.array([sum(legs[j][0][0] for j in range(4) if s[j])]), b, "sum of leg barriers")
        for j in (j for j in range(4) if s[j]):
            assert_close(legs[j][1], bu[3 * j: 3 * j + 3], "leg b_lambda")
            assert_close(legs[j][2], buu[3 * j: 3 * j + 3, 3 * j: 3 * j + 3], "leg b_lambda_lambda")
        assert_close(bu, fd_jacobian(lambda z: fb(z, s, eps, delta)[0], u), "b_u")
        assert_close(buu, fd_jacobian(lambda z: fb(z, s, eps, delta)[1], u), "b_uu")
        active = np.repeat(s, 5) > 0
        inner += int(np.sum(g[active] > delta))
        outer += int(np.sum(g[active] <= delta))
    assert inner > 50 and outer > 50, "both branches of the relaxed barrier must have been exercised"


def test_relaxed_barrier_values(compiled):
    """B(g) = -ln g above delta and its quadratic extension below, continuous with a continuous slope."""
    fb = compiled.fn["grf_barrier"]
    mu, delta, eps = load_robot(compiled.name).mu, 0.1, 1.0
    s = np.array([1.0, 0, 0, 0])

    def barrier_fz(fz):  # leg 0 only, fx = fy = 0: rows fz, mu fz (x4)
        u = np.zeros(24)
        u[2] = fz
        return fb(u, s, eps, delta)[0]

    def ref(g):
        return -np.log(g) if g > delta else 0.5 * (((g - 2 * delta) / delta) ** 2 - 1) - np.log(delta)

    for fz in (5.0, 0.5, 0.12, 0.05, 0.0, -1.0):
        assert barrier_fz(fz) == pytest.approx(ref(fz) + 4 * ref(mu * fz), rel=1e-12)
    # finite (not NaN) deep in the infeasible region, where a plain log barrier is undefined
    assert np.isfinite(barrier_fz(-100.0))
    # swing legs carry no barrier
    assert fb(np.full(24, -5.0), np.zeros(4), eps, delta)[0] == 0.0
