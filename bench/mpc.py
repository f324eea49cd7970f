"""MPC benchmark (``make bench``): HS-DDP replans along a moving trajectory, next to CasADi + fatrop and ipopt.

For each robot and motion: the first (cold) solve, then one replan per 10 ms step while the plan is rolled out
through the HKD model (``u = u* + K (x - x*)``, reset maps at switches) with noise on the body velocities. Times are
the C solver's own timer. The same sequence is run in several passes, interleaved across the cases, and the
statistics pool all passes: this VM has slow spells of seconds, which would otherwise land on whichever case
runs. Then the OCP of one horizon in the middle of the run is solved cold by HS-DDP, fatrop
and ipopt from the same symbolic model, and the ratios are printed. Writes ``build/bench.json``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # numpy's BLAS threads spin and steal the solver's core

import argparse  # noqa: E402
from collections import Counter  # noqa: E402
from dataclasses import dataclass  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from tqdm import tqdm

from codegen.reference_ocp import OCPSettings, solve_reference, standing_state  # noqa: E402
from codegen.robot import load_robot  # noqa: E402
from hkd.model import CompiledModel  # noqa: E402
from hkd.paths import BUILD_DIR  # noqa: E402
from hkd.solver import MPC  # noqa: E402
from sim.config import load_config
from sim.gaits import load_motion  # noqa: E402
from sim.report import machine_description  # noqa: E402
from sim.reference import ReferenceGenerator  # noqa: E402

CASES = (("trot", 1.0), ("run_jump_run", 1.75))  # motion, time of the horizon solved by all three solvers


def machine() -> str:
    return machine_description()


def stats(values) -> dict:
    a = np.asarray(values, dtype=float) * 1e3
    return {"mean": float(a.mean()), "std": float(a.std()), "max": float(a.max()), "min": float(a.min())}


def advance(model: CompiledModel, plan, x: np.ndarray, dt: float, rng: np.random.Generator) -> np.ndarray:
    """One 10 ms step of the moving trajectory: u = u* + K (x - x*) through the HKD model (reset at a switch),
    then noise on the body rates and velocities."""
    x = model.step(x, plan.U[0] + plan.K[0] @ (x - plan.X[0]), plan.contacts[0], dt)
    if np.any(plan.contacts[1] != plan.contacts[0]):
        x = model.reset(x, plan.contacts[0], plan.contacts[1])
    x[6:12] += rng.normal(0.0, [0.02, 0.02, 0.02, 0.01, 0.01, 0.01])  # rad/s, m/s per step
    return x


def best_of_interleaved(fns, repeats: int) -> list[tuple[float, object]]:
    """Best time and a result of each solve, run in rounds (one of each per round), so that a slow spell of the
    machine hits every solver alike. The solves are deterministic, so any round's result stands for all."""
    best = [(np.inf, None)] * len(fns)
    for _ in range(repeats):
        for k, fn in enumerate(fns):
            t, out = fn()
            best[k] = (min(best[k][0], t), out)
    return best


@dataclass
class ReplanPass:
    """One pass along a case's moving trajectory: the cold first solve, then one replan per step."""
    infos: list
    start: tuple      # (x, contacts, refs) of the first solve
    snapshot: tuple   # (x, contacts, refs, t, shifted previous plan (X, U), replan info) at the compared horizon
    problems: list    # (x, t, contacts, refs) of every replan, if asked for (bench/replay.py)


def replan_pass(robot_name: str, motion_name: str, t_compare: float, steps: int, seed: int, label: str,
                keep_problems: bool = False, settings: dict | None = None) -> ReplanPass:
    robot, motion, model = load_robot(robot_name), load_motion(motion_name), CompiledModel(robot_name)
    cfg = load_config().scaled_for(robot)
    w, wt = cfg.w, cfg.w_terminal
    gen = ReferenceGenerator(robot, motion, model, N=cfg.N, dt=cfg.dt)
    rng = np.random.default_rng(seed)
    mpc = MPC(robot_name, **{**cfg.mpc_settings(), **(settings or {})})
    dt, N = mpc.settings.dt, mpc.N

    x = standing_state(robot, motion.contact(0.5 * dt))
    c, refs = gen(0.0, x)
    start = (x.copy(), c.copy(), refs.copy())
    first = mpc.init(x, 0.0, c, refs, w, wt)
    if not first.ok:
        raise RuntimeError(f"{robot_name}/{motion_name}: first solve failed: {first.status_name}")
    steps = min(steps, int(round(motion.duration / dt)) - N)
    infos, snapshot, problems = [], None, []
    for i in tqdm(range(1, steps + 1), desc=label, leave=False):
        plan = mpc.plan()
        x = advance(model, plan, x, dt, rng)
        t = i * dt
        c, refs = gen(t, x)
        if snapshot is None and t >= t_compare - 1e-9:
            previous = (np.vstack([plan.X[1:], plan.X[-1:]]), np.vstack([plan.U[1:], plan.U[-1:]]))
            previous[0][0] = x
        info = mpc.replan(x, t, c, refs, w, wt)
        infos.append(info)
        if keep_problems:
            problems.append((x.copy(), t, c.copy(), refs.copy()))
        if snapshot is None and t >= t_compare - 1e-9:
            snapshot = (x.copy(), c.copy(), refs.copy(), t, previous, info)
    if snapshot is None:
        raise ValueError(f"{robot_name}/{motion_name}: --steps {steps} ends before the compared horizon at "
                         f"t = {t_compare} s; use at least {int(t_compare / dt) + 1} steps")
    return ReplanPass(infos, start, snapshot, problems)


def run_case(robot_name: str, motion_name: str, t_compare: float, passes: list[ReplanPass], repeats: int) -> dict:
    """Replan statistics pooled over the passes (the same replans, repeated), then the three-solver comparison."""
    robot = load_robot(robot_name)
    cfg = load_config().scaled_for(robot)
    w, wt = cfg.w, cfg.w_terminal
    N, dt = cfg.N, cfg.dt
    infos = [i for p in passes for i in p.infos]
    start, snapshot = passes[0].start, passes[0].snapshot
    ok = [i for i in infos if i.ok]
    it = np.array([i.iterations for i in ok], dtype=float)
    per_iter = np.array([i.solve_time for i in ok]) / it
    split = {k: float(np.mean([getattr(i, f"time_{k}") / i.iterations for i in ok]) * 1e3)
             for k in ("derivatives", "backward", "forward")}
    flops = int(np.median([i.flops_backward for i in ok]))
    sweep_ms = split["derivatives"] + split["backward"]  # the flops are those of the whole sweep

    # The same OCPs three ways: the first-solve problem (t = 0) and one horizon in the middle of the run, cold
    # (ipopt/fatrop from their default "hold" guess, HS-DDP from its balanced-GRF rollout), and the mid-run one
    # warm: fatrop from the previous plan shifted by one step, HS-DDP as the replan itself.
    st = OCPSettings(N=N, dt=dt, eps=cfg.barrier_eps, delta=cfg.barrier_delta, w=w, w_terminal=wt, tol=1e-6)

    def ddp(x_, t_, c_, r_):
        def run():
            r = MPC(robot_name, **cfg.mpc_settings()).init(x_, t_, c_, r_, w, wt)
            return r.solve_time, r
        return run

    def reference(solver, x_, c_, r_, warm=None):
        def run():
            r = solve_reference(robot, x_, c_, r_, st, solver=solver, warm_start=warm)
            return r.solve_time, r
        return run

    x_first, c_first, r_first = start
    compare = {}
    for tag, (x_, c_, r_, t_) in (("first", (x_first, c_first, r_first, 0.0)), ("mid", snapshot[:4])):
        (d_ms, d_info), (f_ms, f_sol), (i_ms, i_sol) = best_of_interleaved(
            [ddp(x_, t_, c_, r_), reference("fatrop", x_, c_, r_), reference("ipopt", x_, c_, r_)], repeats)
        compare[tag] = {"ddp_ms": d_ms * 1e3, "ddp_cost": d_info.cost, "ddp_iterations": d_info.iterations,
                        "ddp_status": d_info.status_name, "fatrop_ms": f_ms * 1e3, "fatrop_cost": f_sol.cost,
                        "fatrop_iterations": f_sol.iterations, "ipopt_ms": i_ms * 1e3, "ipopt_cost": i_sol.cost,
                        "ipopt_iterations": i_sol.iterations}
    Xw, Uw = snapshot[4]
    ((fw_ms, fw_sol),) = best_of_interleaved([reference("fatrop", *snapshot[:3], warm=(Xw, Uw))], repeats)
    replan_ms = min(p.snapshot[5].solve_time for p in passes)  # the same replan in every pass: its best, like fatrop's
    compare["mid"].update({"fatrop_warm_ms": fw_ms * 1e3, "fatrop_warm_cost": fw_sol.cost,
                           "ddp_replan_ms": replan_ms * 1e3, "ddp_replan_cost": snapshot[5].cost})
    statuses = dict(Counter(i.status_name for i in infos))
    return {
        "robot": robot_name, "schedule": motion_name, "replans": len(infos), "passes": len(passes),
        "distinct_replans": len(passes[0].infos), "replans_over_1_5_ms": sum(i.solve_time > 1.5e-3 for i in ok),
        "status_counts": statuses,
        "replan_ms": stats([i.solve_time for i in ok]),
        "pass_mean_ms": [float(np.mean([i.solve_time for i in p.infos if i.ok]) * 1e3) for p in passes],
        "iterations_mean": float(it.mean()),
        "iteration_ms": float(per_iter.mean() * 1e3),
        "iteration_split_ms": split,
        "flops_sweep_per_iteration": flops,
        "sweep_gflops": flops / (sweep_ms * 1e-3) / 1e9,
        "replan_p99_ms": float(np.percentile([i.solve_time for i in ok], 99) * 1e3),
        "first_solve_ms": compare["first"]["ddp_ms"],
        "fatrop_ms": compare["first"]["fatrop_ms"],
        "ipopt_ms": compare["first"]["ipopt_ms"],
        "compare": compare, "compare_mid_t": snapshot[3],
        "max_violation_max": float(max(i.max_violation for i in ok)),
    }


VARIANTS = (("default: generated Q-function per contact mode", {}),
            ("hand-written sparse Q assembly", {"generated_q_function": 0}),
            ("all 24 controls in the sweep", {"eliminate_inactive": 0}),
            ("dense A/B products", {"sparse_kernels": 0}),
            ("both", {"eliminate_inactive": 0, "sparse_kernels": 0}))


def variant_study(robot_name: str, motion_name: str, steps: int, seed: int, passes: int) -> list[dict]:
    """Replan time of the solver variants on one run (same references and noise), in passes interleaved across the
    variants and pooled: the effect of eliminating the controls a mode cannot use and of the sparse kernels."""
    runs: dict[str, list[ReplanPass]] = {label: [] for label, _ in VARIANTS}
    for k in range(passes):
        for label, extra in VARIANTS:
            runs[label].append(replan_pass(robot_name, motion_name, 0.0, steps, seed, f"pass {k + 1}/{passes} {label}",
                                           settings=extra))
    out = []
    for label, extra in VARIANTS:
        times = [i.solve_time for p in runs[label] for i in p.infos]
        costs = [i.cost for i in runs[label][0].infos]
        out.append({"variant": label, "settings": extra, "passes": passes,
                    "replan_median_ms": float(np.median(times) * 1e3), "replan_mean_ms": float(np.mean(times) * 1e3),
                    "mean_cost": float(np.mean(costs))})
    return out


def print_table(cases: list[dict]) -> None:
    head = (f"{'robot':13s} {'motion':13s} {'replan mean':>11s} {'std':>6s} {'max':>6s} {'min':>6s} {'p99':>6s} "
            f"{'pass means':>11s} {'it/repl':>7s} {'ms/it':>6s} {'deriv':>6s} {'bwd':>6s} {'fwd':>6s} {'GF/s':>5s} "
            f"{'peak':>5s} {'first':>6s}")
    print(head)
    for c in cases:
        r, s = c["replan_ms"], c["iteration_split_ms"]
        pm = f"{min(c['pass_mean_ms']):.3f}-{max(c['pass_mean_ms']):.3f}"
        print(f"{c['robot']:13s} {c['schedule']:13s} {r['mean']:11.3f} {r['std']:6.3f} {r['max']:6.3f} "
              f"{r['min']:6.3f} {c['replan_p99_ms']:6.3f} {pm:>11s} {c['iterations_mean']:7.2f} "
              f"{c['iteration_ms']:6.3f} {s['derivatives']:6.3f} {s['backward']:6.3f} {s['forward']:6.3f} "
              f"{c['sweep_gflops']:5.1f} {100 * c['sweep_peak_fraction']:4.1f}% {c['first_solve_ms']:6.2f}")
    print("\nsame OCP, three solvers, best of interleaved rounds: ms [cost]; first = the t = 0 problem, "
          "mid = a horizon of the run")
    print(f"{'robot':13s} {'motion':13s} {'OCP':5s} {'HS-DDP':>18s} {'fatrop':>18s} {'ipopt':>18s} "
          f"{'fatrop/DDP':>10s} {'ipopt/DDP':>9s}")
    for c in cases:
        for tag in ("first", "mid"):
            v = c["compare"][tag]
            print(f"{c['robot']:13s} {c['schedule']:13s} {tag:5s} {v['ddp_ms']:8.2f} [{v['ddp_cost']:7.2f}] "
                  f"{v['fatrop_ms']:8.2f} [{v['fatrop_cost']:7.2f}] {v['ipopt_ms']:8.2f} [{v['ipopt_cost']:7.2f}] "
                  f"{v['fatrop_ms'] / v['ddp_ms']:10.1f} {v['ipopt_ms'] / v['ddp_ms']:9.1f}")
    print("\nMPC use, mid-run horizon: HS-DDP replan (3 iterations) vs fatrop warm-started from the shifted plan")
    for c in cases:
        v = c["compare"]["mid"]
        print(f"{c['robot']:13s} {c['schedule']:13s} replan {v['ddp_replan_ms']:6.2f} ms [{v['ddp_replan_cost']:7.2f}]"
              f"  fatrop warm {v['fatrop_warm_ms']:6.2f} ms [{v['fatrop_warm_cost']:7.2f}]"
              f"  ratio {v['fatrop_warm_ms'] / v['ddp_replan_ms']:5.1f}x;"
              f"  fatrop cold / mean replan {v['fatrop_ms'] / c['replan_ms']['mean']:5.1f}x")


def measure_peak_gflops(n: int = 384, repeats: int = 20) -> float:
    """Double-precision GFLOP/s of one core in a matrix product (numpy's BLAS, one thread), best of ``repeats``:
    what this machine's core delivers on dense FMA code, the yardstick of the sweep's rate."""
    rng = np.random.default_rng(0)
    a, b = rng.standard_normal((n, n)), rng.standard_normal((n, n))
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        a @ b
        best = min(best, time.perf_counter() - t0)
    return 2.0 * n ** 3 / best / 1e9


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.mpc", description=__doc__.splitlines()[0])
    ap.add_argument("--robot", nargs="*", default=["a1", "mini_cheetah"])
    ap.add_argument("--steps", type=int, default=1000, help="replans per case (capped by the motion length)")
    ap.add_argument("--repeats", type=int, default=5,
                    help="rounds of the three-solver comparison, solvers interleaved (each one's best is kept)")
    ap.add_argument("--passes", type=int, default=5,
                    help="passes over each case's replans, interleaved across the cases so that a slow spell of the "
                         "machine is spread over all of them; statistics pool every pass")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--peak-gflops", type=float, default=None,
                    help="one core's peak double GFLOP/s for the sweep's fraction of peak (default: measured with a "
                         "one-thread matrix product)")
    ap.add_argument("--out", type=Path, default=BUILD_DIR / "bench.json")
    ap.add_argument("--cpu", type=int, default=max(os.sched_getaffinity(0)),
                    help="core to pin the benchmark to (default: the last one; -1 leaves it unpinned)")
    args = ap.parse_args(argv)
    if args.cpu >= 0:  # one core, as the targets are stated; no migration between cores mid-run
        os.sched_setaffinity(0, {args.cpu})
    t0 = time.time()
    todo = [(r, m, tc) for r in args.robot for m, tc in CASES]
    passes: dict[tuple, list[ReplanPass]] = {case: [] for case in todo}
    for k in range(args.passes):
        for case in todo:
            label = f"pass {k + 1}/{args.passes} {case[0]} {case[1]}"
            passes[case].append(replan_pass(*case, args.steps, args.seed, label))
    cases = [run_case(*case, passes[case], args.repeats) for case in todo]
    variants = variant_study(args.robot[0], "trot", min(args.steps, 300), args.seed, args.passes)
    peak = args.peak_gflops or measure_peak_gflops()
    for c in cases:
        c["sweep_peak_fraction"] = c["sweep_gflops"] / peak
    result = {"machine": machine(), "pinned_cpu": args.cpu, "peak_gflops": peak,
              "peak_gflops_source": "given" if args.peak_gflops else "measured (one-thread matrix product)",
              "cases": cases, "variants": variants}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2))
    print(f"machine: {result['machine']} (one core; solver's own timer); peak {peak:.1f} GFLOP/s, "
          f"{result['peak_gflops_source']}")
    print_table(cases)
    print(f"\nsolver variants, {args.robot[0]} trot, {min(args.steps, 300)} replans x {args.passes} passes (pooled):")
    base = variants[0]["replan_median_ms"]
    for v in variants:
        print(f"  {v['variant']:42s} median {v['replan_median_ms']:6.3f} ms  ({v['replan_median_ms'] / base:4.2f}x)"
              f"  mean cost {v['mean_cost']:.4f}")
    print(f"\nwrote {args.out} in {time.time() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
