"""Random test points for every generated function, and the C-vs-symbolic check and speed benchmark built on them.

The tests use the same samplers, so what ``hkd check`` prints is what pytest asserts."""

from __future__ import annotations

import argparse
import itertools
import subprocess
import time

import numpy as np

from codegen.layout import REFERENCE, TERMINAL_WEIGHTS, WEIGHTS
from codegen.model import NLEG, NREF, NU, NW, NWT, NX, build_functions
from codegen.robot import RobotDescription, list_robots, load_robot

CONTACT_MODES = [tuple(float(b) for b in bits) for bits in itertools.product((0, 1), repeat=NLEG)]


def modes_for(name: str) -> list[tuple[float, ...]]:
    """Contact modes to test a function in: all 16, or the one a q_function_/stage_<mode> is specialised to."""
    for prefix in ("q_function_", "stage_"):
        if name.startswith(prefix):
            return [tuple(float(b) for b in name.removeprefix(prefix))]
    return CONTACT_MODES


def random_state(rng: np.random.Generator, robot: RobotDescription, contact) -> np.ndarray:
    """A plausible HKD state: tilted body near standing height, stance feet near the ground, swing legs near the
    standing pose. Every entry is perturbed so no derivative is tested at a special point."""
    x = np.zeros(NX)
    x[0:3] = rng.uniform(-0.4, 0.4, 3)
    x[3:6] = [rng.uniform(-1, 1), rng.uniform(-1, 1), robot.standing_com_height + rng.uniform(-0.08, 0.08)]
    x[6:9] = rng.uniform(-2, 2, 3)
    x[9:12] = rng.uniform(-1.5, 1.5, 3)
    for j in range(NLEG):
        if contact[j]:
            x[12 + 3 * j: 15 + 3 * j] = x[3:6] + robot.hip_positions[j] + [rng.uniform(-0.1, 0.1),
                                                                              rng.uniform(-0.1, 0.1), 0.0]
            x[14 + 3 * j] = rng.uniform(-0.01, 0.03)
        else:
            x[12 + 3 * j: 15 + 3 * j] = robot.q_default[j] + rng.uniform(-0.3, 0.3, 3)
    return x


def random_control(rng: np.random.Generator, robot: RobotDescription) -> np.ndarray:
    u = np.zeros(NU)
    for j in range(NLEG):
        u[3 * j: 3 * j + 3] = [rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-5, robot.mass * 9.81)]
    u[12:] = rng.uniform(-5, 5, 12)
    return u


def random_inputs(name: str, rng: np.random.Generator, robot: RobotDescription, contact) -> list:
    """Inputs for the named generated function, in its argument order."""
    s = np.asarray(contact, dtype=float)
    x, u = random_state(rng, robot, s), random_control(rng, robot)
    ref = rng.uniform(-1, 1, NREF)
    ref[REFERENCE.torque_map.slice] = rng.uniform(-0.3, 0.3, REFERENCE.torque_map.size)  # levers of a leg, m
    w = rng.uniform(0.1, 5, NW)
    # the leg limits where a controller keeps them: fractions of 0.5-1 and a weight of 0.01-0.5. (Fractions of 0.1
    # put every row deep in the relaxed quadratic, where its 1e8-sized Hessian leaves the comparisons no digits.)
    w[WEIGHTS.limb_barrier.offset] = rng.uniform(0.01, 0.5)
    w[WEIGHTS.torque_fraction.offset], w[WEIGHTS.reach_fraction.offset] = rng.uniform(0.5, 1.0, 2)
    if name in ("step", "step_derivatives"):
        return [x, u, s, rng.uniform(0.005, 0.02)]
    if name == "reset_map":
        return [x, s, np.asarray(CONTACT_MODES[rng.integers(16)])]
    if name == "touchdown_constraint":
        return [random_state(rng, robot, np.zeros(4)), rng.uniform(-0.05, 0.05)]
    if name == "touchdown_hessian":
        return [random_state(rng, robot, np.zeros(4)), rng.uniform(-50, 50, NLEG)]
    if name == "running_cost":
        return [x, u, s, ref, w, rng.uniform(0.005, 0.02)]
    if name == "terminal_cost":
        wt = rng.uniform(0.1, 5, NWT)
        wt[TERMINAL_WEIGHTS.limb_barrier.offset] = rng.uniform(0.01, 0.5)
        wt[TERMINAL_WEIGHTS.reach_fraction.offset] = rng.uniform(0.5, 1.0)
        return [x, s, ref, wt]
    if name == "grf_constraints":
        return [u, s]
    if name == "grf_barrier":
        return [u, s, rng.uniform(0.01, 0.1), rng.uniform(0.05, 0.2)]
    if name == "grf_barrier_leg":
        return [u[0:3], rng.uniform(0.01, 0.1), rng.uniform(0.05, 0.2)]
    if name.startswith("stage_"):
        return [x, u, ref, w, rng.uniform(0.005, 0.02), rng.uniform(0.01, 0.1), rng.uniform(0.05, 0.2)]
    if name.startswith("q_function_"):  # the mode is part of the name; V's lower triangle like a value Hessian's
        G = rng.standard_normal((NX, NX))
        junk = np.triu(rng.standard_normal((NX, NX)), 1)  # the upper triangle must not be read
        return [x, u, ref, w, rng.uniform(0.005, 0.02), rng.uniform(0.01, 0.1), rng.uniform(0.05, 0.2),
                rng.standard_normal(NX), np.tril(G @ G.T / NX + np.eye(NX)) + junk]
    if name == "limb_constraints":
        return [x, u, s, ref, w]
    if name == "stance_torque_map":
        return [rng.uniform(-0.5, 0.5, 3), robot.q_default.reshape(-1) + rng.uniform(-0.4, 0.4, 12)]
    if name == "grf_reference":
        return [s]
    if name == "foot_positions":
        return [x[0:6], robot.q_default.reshape(-1) + rng.uniform(-0.4, 0.4, 12)]
    if name == "leg_kinematics":
        return [robot.q_default.reshape(-1) + rng.uniform(-0.4, 0.4, 12)]
    if name == "com_offset":
        return [robot.q_default.reshape(-1) + rng.uniform(-0.4, 0.4, 12)]
    if name == "foot_kinematics":
        q = robot.q_default.reshape(-1) + rng.uniform(-0.4, 0.4, 12)
        return [rng.uniform(-0.5, 0.5, 3), rng.uniform(-3, 3, 3), q, rng.uniform(-10, 10, 12)]
    raise KeyError(name)


def rel_error(a, b) -> float:
    a = np.asarray(a, dtype=float).flatten(order="F")
    b = np.asarray(b, dtype=float).flatten(order="F")
    return float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b)))) if a.size else 0.0


def check_robot(name: str, samples: int = 20, seed: int = 0) -> list[tuple[str, float]]:
    """Max relative error (|a-b| / max(1, |b|)) of compiled C against CasADi, per function."""
    from .model import CompiledModel

    robot, cm = load_robot(name), CompiledModel(name)
    sym = build_functions(robot)
    rng = np.random.default_rng(seed)
    rows = []
    for key in cm.FUNCTIONS:
        worst = 0.0
        for mode in modes_for(key):
            for _ in range(samples):
                args = random_inputs(key, rng, robot, mode)
                got = cm.fn[key](*args)
                want = sym[key](*args)
                want = [want] if not isinstance(want, (list, tuple)) else want
                worst = max(worst, max(rel_error(g, np.array(wv)) for g, wv in zip(got, want)))
        rows.append((key, worst))
    return rows


def bench_robot(name: str, reps: int = 2000) -> list[tuple[str, float, float, float]]:
    """(function, pure C us, ctypes us, CasADi VM us) per generated function."""
    from .model import CompiledModel
    from .paths import BUILD_DIR

    exe = BUILD_DIR / name / "bench_model"
    c_times: dict[str, float] = {}
    if exe.is_file():
        out = subprocess.run([str(exe), str(reps * 10)], check=True, capture_output=True, text=True).stdout
        for line in out.splitlines():
            fn, us = line.split()
            c_times[fn.removeprefix(f"{name}_")] = float(us)
    robot, cm = load_robot(name), CompiledModel(name)
    sym = build_functions(robot)
    rng = np.random.default_rng(1)
    rows = []
    for key in cm.FUNCTIONS:
        args = random_inputs(key, rng, robot, (1.0, 0.0, 0.0, 1.0))
        t0 = time.perf_counter()
        for _ in range(reps):
            cm.fn[key](*args)
        t_py = (time.perf_counter() - t0) / reps * 1e6
        vm_reps = max(reps // 10, 20)
        t0 = time.perf_counter()
        for _ in range(vm_reps):
            sym[key](*args)
        t_vm = (time.perf_counter() - t0) / vm_reps * 1e6
        rows.append((key, c_times.get(key, float("nan")), t_py, t_vm))
    return rows


def cmd_check(a: argparse.Namespace) -> int:
    rc = 0
    for r in a.robots or list_robots():
        rows = check_robot(r, a.samples)
        print(f"\n{r}: compiled C vs symbolic CasADi, {a.samples} random points x 16 contact modes")
        print(f"  {'function':<22} {'max rel. error':>14}  ok")
        for name, err in rows:
            ok = err <= 1e-12
            rc |= 0 if ok else 1
            print(f"  {name:<22} {err:14.2e}  {'yes' if ok else 'NO'}")
    return rc


def cmd_bench(a: argparse.Namespace) -> int:
    for r in a.robots or list_robots():
        print(f"\n{r}: evaluation time per call (microseconds)")
        print(f"  {'function':<22} {'C':>8} {'ctypes':>8} {'CasADi VM':>10} {'VM/C':>7}")
        for name, t_c, t_py, t_vm in bench_robot(r):
            print(f"  {name:<22} {t_c:8.2f} {t_py:8.2f} {t_vm:10.2f} {t_vm / t_c:7.0f}")
    return 0


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text!r}")
    return v


def add_commands(sub) -> None:
    """``hkd check`` and ``hkd bench`` on the ``hkd`` command's subparsers."""
    c = sub.add_parser("check", help="compiled C vs symbolic model on random points")
    c.add_argument("robots", nargs="*")
    c.add_argument("--samples", type=_positive_int, default=20, help="random points per function and mode")
    c.set_defaults(func=cmd_check)
    b = sub.add_parser("bench", help="evaluation speed of the generated functions")
    b.add_argument("robots", nargs="*")
    b.set_defaults(func=cmd_bench)
