"""Paper Fig. 7: the DDP feedback gain in replanning. The leap with and without the eq. (11) K warm start, and
without multiplier reuse (Sec. V-B.2). Plots body omega_x over time and prints what diverges
(``python -m bench.ablation``; writes build/sim/ablation/)."""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from sim.closed_loop import SimOptions, run  # noqa: E402

OUT = Path(__file__).resolve().parent.parent / "build" / "sim" / "ablation"
VARIANTS = (("default (K warm start, multipliers kept)", {}),
            ("no K warm start", {"use_feedback_warm_start": False}),
            ("no multiplier reuse", {"reuse_multipliers": False}))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.ablation", description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="a1")
    ap.add_argument("--motion", default="leap")
    args = ap.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    OUT.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    rows = []
    for label, kw in VARIANTS:
        r = run(SimOptions(robot=args.robot, motion=args.motion, seed=0, **kw))
        m = r.metrics
        td = r.solve_violation > 0
        row = {"variant": label, "fell": m["fell"], "fell_at": m["fell_at"], "peak_height": m["peak_height"],
               "max_abs_omega_x": float(np.abs(r.x[:, 6]).max()), "max_abs_roll": float(np.abs(r.x[:, 0]).max()),
               "solve_ms_mean": m["solve_ms"]["mean"], "solve_ms_max": m["solve_ms"]["max"],
               "mean_plan_cost": float(np.mean(r.solve_cost)),
               "mean_touchdown_violation": float(np.mean(r.solve_violation[td])) if td.any() else 0.0,
               "max_touchdown_violation": float(np.max(r.solve_violation)),
               "flights": m["flights"]}
        rows.append(row)
        ax[0].plot(r.t, r.x[:, 6], label=label)
        ax[1].plot(r.solve_t, r.solve_violation * 1e3, ".", ms=2, label=label)
        print(f"{label:42s} fell={m['fell']!s:5s} peak={m['peak_height']:.3f} m  max|wx|={row['max_abs_omega_x']:.2f} "
              f"rad/s  max|roll|={row['max_abs_roll']:.3f}  plan cost {row['mean_plan_cost']:.3f}  touchdown viol "
              f"mean {row['mean_touchdown_violation'] * 1e3:.2f} / max {row['max_touchdown_violation'] * 1e3:.1f} mm",
              flush=True)
    ax[0].set_ylabel("body omega_x (rad/s)")
    ax[0].set_title(f"{args.robot} / {args.motion}: DDP feedback gain in replanning (paper Fig. 7)")
    ax[1].set_ylabel("touchdown violation (mm)")
    ax[1].set_xlabel("t (s)")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / f"{args.robot}_{args.motion}_omega_x.png", dpi=110)
    (OUT / f"{args.robot}_{args.motion}.json").write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
