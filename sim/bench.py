"""MPC benchmark (``make bench``): HS-DDP replans along a moving trajectory, next to CasADi + fatrop and ipopt.

For each robot and motion: the first (cold) solve, then one replan per 10 ms step while the plan is rolled out
through the HKD model (``u = u* + K (x - x*)``, reset maps at switches) with noise on the body velocities. Times are
the C solver's own timer. Then the OCP of one horizon in the middle of the run is solved cold by HS-DDP, fatrop
and ipopt from the same symbolic model, and the ratios are printed. Writes ``build/bench.json``.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from codegen.compiled import BUILD_DIR, CompiledModel
from codegen.reference_ocp import OCPSettings, default_weights, solve_reference, standing_state
from codegen.robot import load_robot

from .gaits import load_motion
from .mpc import MPC
from .reference import ReferenceGenerator

PEAK_GFLOPS = 32.0  # one core of this machine: AVX2 + FMA at about 2 GHz (issue 3)
CASES = (("trot", 1.0), ("run_jump_run", 1.55))  # motion, time of the horizon solved by all three solvers


def machine() -> str:
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {platform.system()} {platform.release()}, Python {platform.python_version()}"


def stats(values) -> dict:
    a = np.asarray(values, dtype=float) * 1e3
    return {"mean": float(a.mean()), "std": float(a.std()), "max": float(a.max()), "min": float(a.min())}


def best_of(fn, repeats: int) -> tuple[float, object]:
    best, out = np.inf, None
    for _ in range(repeats):
        t, out = fn()
        best = min(best, t)
    return best, out


def run_case(robot_name: str, motion_name: str, t_compare: float, steps: int, seed: int, repeats: int) -> dict:
    robot = load_robot(robot_name)
    motion = load_motion(motion_name)
    model = CompiledModel(robot_name)
    w, wt = default_weights()
    gen = ReferenceGenerator(robot, motion)
    rng = np.random.default_rng(seed)
    mpc = MPC(robot_name)
    dt, N = mpc.settings.dt, mpc.N

    c, refs = gen(0.0, standing_state(robot, motion.contact(0.5 * dt)))
    x = standing_state(robot, c[0])
    c, refs = gen(0.0, x)
    first = mpc.init(x, 0.0, c, refs, w, wt)
    if not first.ok:
        raise RuntimeError(f"{robot_name}/{motion_name}: first solve failed: {first.status_name}")
    steps = min(steps, int(round(motion.duration / dt)) - N)
    infos, snapshot = [], None
    for i in tqdm(range(1, steps + 1), desc=f"{robot_name} {motion_name}", leave=False):
        plan = mpc.plan()
        u = plan.U[0] + plan.K[0] @ (x - plan.X[0])
        x = model.step(x, u, plan.contacts[0], dt)
        if np.any(plan.contacts[1] != plan.contacts[0]):
            x = model.reset(x, plan.contacts[0], plan.contacts[1])
        x[6:12] += rng.normal(0.0, [0.02, 0.02, 0.02, 0.01, 0.01, 0.01])  # rad/s, m/s per step
        t = i * dt
        c, refs = gen(t, x)
        info = mpc.replan(x, t, c, refs, w, wt)
        infos.append(info)
        if snapshot is None and t >= t_compare - 1e-9:
            snapshot = (x.copy(), c.copy(), refs.copy(), t)
    ok = [i for i in infos if i.ok]
    it = np.array([i.iterations for i in ok], dtype=float)
    per_iter = np.array([i.solve_time for i in ok]) / it
    split = {k: float(np.mean([getattr(i, f"time_{k}") / i.iterations for i in ok]) * 1e3)
             for k in ("derivatives", "backward", "forward")}
    flops = int(np.median([i.flops_backward for i in ok]))

    # the same OCP, cold, three ways
    xs, cs, rs, ts = snapshot
    st = OCPSettings(N=N, dt=dt, tol=1e-6)

    def ddp():
        m = MPC(robot_name)
        r = m.init(xs, ts, cs, rs, w, wt)
        return r.solve_time, r

    def reference(solver):
        def run():
            r = solve_reference(robot, xs, cs, rs, st, solver=solver)
            return r.solve_time, r
        return run

    ddp_ms, ddp_info = best_of(ddp, repeats)
    fatrop_ms, fatrop_sol = best_of(reference("fatrop"), repeats)
    ipopt_ms, ipopt_sol = best_of(reference("ipopt"), repeats)
    statuses = {}
    for i in infos:
        statuses[i.status_name] = statuses.get(i.status_name, 0) + 1
    return {
        "robot": robot_name, "schedule": motion_name, "replans": len(infos), "status_counts": statuses,
        "replan_ms": stats([i.solve_time for i in ok]),
        "iterations_mean": float(it.mean()),
        "iteration_ms": float(per_iter.mean() * 1e3),
        "iteration_split_ms": split,
        "flops_backward_per_iteration": flops,
        "backward_gflops": flops / (split["backward"] * 1e-3) / 1e9,
        "backward_peak_fraction": flops / (split["backward"] * 1e-3) / (PEAK_GFLOPS * 1e9),
        "first_solve_ms": first.solve_time * 1e3,
        "compare_t": ts,
        "ddp_cold_ms": ddp_ms * 1e3, "ddp_cold_iterations": ddp_info.iterations, "ddp_cold_cost": ddp_info.cost,
        "fatrop_ms": fatrop_ms * 1e3, "fatrop_cost": fatrop_sol.cost, "fatrop_iterations": fatrop_sol.iterations,
        "ipopt_ms": ipopt_ms * 1e3, "ipopt_cost": ipopt_sol.cost, "ipopt_iterations": ipopt_sol.iterations,
        "max_violation_max": float(max(i.max_violation for i in ok)),
    }


def print_table(cases: list[dict]) -> None:
    head = (f"{'robot':13s} {'motion':13s} {'replan mean':>11s} {'std':>6s} {'max':>6s} {'min':>6s} {'it/repl':>7s} "
            f"{'ms/it':>6s} {'deriv':>6s} {'bwd':>6s} {'fwd':>6s} {'GF/s':>5s} {'peak':>5s} {'first':>6s}")
    print(head)
    for c in cases:
        r, s = c["replan_ms"], c["iteration_split_ms"]
        print(f"{c['robot']:13s} {c['schedule']:13s} {r['mean']:11.3f} {r['std']:6.3f} {r['max']:6.3f} "
              f"{r['min']:6.3f} {c['iterations_mean']:7.2f} {c['iteration_ms']:6.3f} {s['derivatives']:6.3f} "
              f"{s['backward']:6.3f} {s['forward']:6.3f} {c['backward_gflops']:5.1f} "
              f"{100 * c['backward_peak_fraction']:4.1f}% {c['first_solve_ms']:6.2f}")
    print("\nsame OCP (one horizon of the run), cold, best of repeats, ms [cost]:")
    print(f"{'robot':13s} {'motion':13s} {'HS-DDP':>16s} {'fatrop':>16s} {'ipopt':>16s} {'fatrop/DDP':>10s} "
          f"{'ipopt/DDP':>9s} {'fatrop/replan':>13s}")
    for c in cases:
        print(f"{c['robot']:13s} {c['schedule']:13s} {c['ddp_cold_ms']:7.2f} [{c['ddp_cold_cost']:6.3f}] "
              f"{c['fatrop_ms']:7.2f} [{c['fatrop_cost']:6.3f}] {c['ipopt_ms']:7.2f} [{c['ipopt_cost']:6.3f}] "
              f"{c['fatrop_ms'] / c['ddp_cold_ms']:10.1f} {c['ipopt_ms'] / c['ddp_cold_ms']:9.1f} "
              f"{c['fatrop_ms'] / c['replan_ms']['mean']:13.1f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m sim.bench", description=__doc__.splitlines()[0])
    ap.add_argument("--robot", nargs="*", default=["a1", "mini_cheetah"])
    ap.add_argument("--steps", type=int, default=1000, help="replans per case (capped by the motion length)")
    ap.add_argument("--repeats", type=int, default=3, help="cold solves per solver (best is kept)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=BUILD_DIR / "bench.json")
    args = ap.parse_args(argv)
    t0 = time.time()
    cases = [run_case(r, m, tc, args.steps, args.seed, args.repeats) for r in args.robot for m, tc in CASES]
    result = {"machine": machine(), "peak_gflops_assumed": PEAK_GFLOPS, "cases": cases}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2))
    print(f"machine: {result['machine']} (one core; solver's own timer)")
    print_table(cases)
    print(f"\nwrote {args.out} in {time.time() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
