"""A campaign's report from its records: survival per parameter (Markdown tables), plots (survival against each
swept parameter, lines per category, heatmaps for two numeric parameters), the headline limits, and the worst runs
with the command that replays each alone."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .campaign import RunSpec  # noqa: E402

WORST = 10  # runs listed


def survived(record: dict) -> bool:
    return record["status"] == "ok" and not record["metrics"]["fell"]


def varied_keys(records: list[dict]) -> list[str]:
    """The sweep parameters that take more than one value among ``records``."""
    values = defaultdict(set)
    for r in records:
        for k, v in r["params"]["point"].items():
            values[k].add(str(v))
    return sorted(k for k, v in values.items() if len(v) > 1)


def _groups(records: list[dict], keys: list[str]) -> dict:
    out = defaultdict(list)
    for r in records:
        out[(r["params"]["robot"], r["params"]["motion"], *(r["params"]["point"].get(k) for k in keys))].append(r)
    return out


def _rate(records: list[dict]) -> tuple[int, int]:
    return sum(survived(r) for r in records), len(records)


def survival_tables(records: list[dict]) -> list[str]:
    lines = []
    by_sweep = defaultdict(list)
    for r in records:
        by_sweep[r["params"]["sweep"]].append(r)
    for sweep, recs in by_sweep.items():
        keys = varied_keys(recs) or sorted(recs[0]["params"]["point"])
        lines += [f"### {sweep}", "", "| robot | motion | " + " | ".join(keys or ["(nominal)"]) + " | survived |",
                  "|---|---|" + "---|" * (len(keys or [1])) + "---|"]
        for group, rs in sorted(_groups(recs, keys).items(), key=lambda kv: tuple(map(str, kv[0]))):
            ok, n = _rate(rs)
            lines.append(f"| {group[0]} | {group[1]} | " + " | ".join(_fmt(v) for v in group[2:] or ["-"])
                         + f" | {ok}/{n} |")
        lines.append("")
    return lines


def _fmt(v) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def headline(records: list[dict]) -> list[str]:
    """Per robot: the largest push survived (every seed) per direction, payload, friction and terrain limits, and
    the falls of each estimator."""
    lines = ["| robot | motion | figure | value |", "|---|---|---|---|"]
    for robot, motion in sorted({(r["params"]["robot"], r["params"]["motion"]) for r in records}):
        mine = [r for r in records if (r["params"]["robot"], r["params"]["motion"]) == (robot, motion)]
        for label, key, direction in (("largest push survived", "push_impulse", "push_direction"),
                                      ("largest payload survived (fraction of mass)", "payload_fraction", None),
                                      ("lowest friction survived", "plant.friction", None),
                                      ("highest terrain survived (m)", "plant.terrain.height", None)):
            rows = [r for r in mine if key in r["params"]["point"]]
            if not rows:
                continue
            cats = sorted({r["params"]["point"].get(direction) for r in rows}) if direction else [None]
            for cat in cats:
                sel = [r for r in rows if direction is None or r["params"]["point"].get(direction) == cat]
                lines.append(f"| {robot} | {motion} | {label}{f' {cat}' if cat else ''} | {_limit(sel, key)} |")
        for est in sorted({r["params"]["estimator"] for r in mine}):
            ok, n = _rate([r for r in mine if r["params"]["estimator"] == est])
            lines.append(f"| {robot} | {motion} | runs survived with estimator {est} | {ok}/{n} |")
    return lines


def _limit(records: list[dict], key: str) -> str:
    """The value furthest from nominal at which every run survived, with every value before it surviving too."""
    values = sorted({float(r["params"]["point"][key]) for r in records}, reverse=key == "plant.friction")
    best = None
    for v in values:
        if all(survived(r) for r in records if float(r["params"]["point"][key]) == v):
            best = v
        else:
            return f"{best:g} (first fall at {v:g})" if best is not None else f"falls already at {v:g}"
    return f"≥ {best:g} (no fall)"


def worst_runs(records: list[dict]) -> list[str]:
    fell = [r for r in records if not survived(r)]
    fell.sort(key=lambda r: (r["status"] != "error", r.get("metrics", {}).get("fell_at") or 0.0))
    lines = ["| run | robot / motion | what happened | replay |", "|---|---|---|---|"]
    for r in fell[:WORST]:
        p, m = r["params"], r.get("metrics", {})
        what = r["error"] if r["status"] == "error" else f"fell at {m['fell_at']:.2f} s ({m.get('fall_reason')})"
        point = ", ".join(f"{k}={_fmt(v)}" for k, v in p["point"].items())
        lines.append(f"| {point or 'nominal'} | {p['robot']} / {p['motion']} | {what} | "
                     f"`{RunSpec(p).command()}` |")
    return lines


def plots(records: list[dict], out: Path) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    by_sweep = defaultdict(list)
    for r in records:
        by_sweep[r["params"]["sweep"]].append(r)
    for sweep, recs in by_sweep.items():
        keys = varied_keys(recs)
        numeric = [k for k in keys if all(isinstance(r["params"]["point"].get(k), (int, float)) for r in recs)]
        category = [k for k in keys if k not in numeric]
        if len(numeric) == 1:
            paths.append(_line_plot(recs, numeric[0], category[0] if category else None, out / f"{sweep}.png", sweep))
        elif len(numeric) == 2:
            paths += _heatmaps(recs, numeric, out, sweep)
    return paths


def _line_plot(recs, key: str, category: str | None, path: Path, title: str) -> Path:
    """Survival against ``key``: one line per robot and motion; with a ``category`` (push direction), one panel per
    robot and motion and a line per category."""
    pairs = sorted({(r["params"]["robot"], r["params"]["motion"]) for r in recs})
    panels = pairs if category else [None]
    cols = min(len(panels), 2)
    rows = -(-len(panels) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 3.4 * rows), squeeze=False, sharey=True)
    for ax, panel in zip(axes.ravel(), panels):
        lines = [(pair, cat) for pair in ([panel] if panel else pairs)
                 for cat in (sorted({r["params"]["point"].get(category) for r in recs}) if category else [None])]
        for (robot, motion), cat in lines:
            sel = [r for r in recs if (r["params"]["robot"], r["params"]["motion"]) == (robot, motion)
                   and (category is None or r["params"]["point"].get(category) == cat)]
            xs = sorted({float(r["params"]["point"][key]) for r in sel})
            ys = [np.mean([survived(r) for r in sel if float(r["params"]["point"][key]) == x]) for x in xs]
            ax.plot(xs, ys, marker="o", label=str(cat) if panel else f"{robot} {motion}")
        ax.set_title(f"{title}: {panel[0]} {panel[1]}" if panel else title, fontsize=10)
        ax.set_xlabel(key)
        ax.set_ylabel("survival rate")
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    for ax in axes.ravel()[len(panels):]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _heatmaps(recs, keys: list[str], out: Path, sweep: str) -> list[Path]:
    paths = []
    for robot in sorted({r["params"]["robot"] for r in recs}):
        mine = [r for r in recs if r["params"]["robot"] == robot]
        xs = sorted({float(r["params"]["point"][keys[0]]) for r in mine})
        ys = sorted({float(r["params"]["point"][keys[1]]) for r in mine})
        grid = np.full((len(ys), len(xs)), np.nan)
        for i, y in enumerate(ys):
            for j, x in enumerate(xs):
                sel = [r for r in mine if float(r["params"]["point"][keys[0]]) == x
                       and float(r["params"]["point"][keys[1]]) == y]
                grid[i, j] = np.mean([survived(r) for r in sel]) if sel else np.nan
        fig, ax = plt.subplots(figsize=(5.6, 4.2))
        im = ax.imshow(grid, origin="lower", vmin=0, vmax=1, cmap="RdYlGn", aspect="auto")
        ax.set_xticks(range(len(xs)), [f"{x:g}" for x in xs])
        ax.set_yticks(range(len(ys)), [f"{y:g}" for y in ys])
        ax.set_xlabel(keys[0])
        ax.set_ylabel(keys[1])
        ax.set_title(f"{sweep}: {robot}")
        fig.colorbar(im, label="survival rate")
        fig.tight_layout()
        path = out / f"{sweep}_{robot}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def write_report(name: str, records: list[dict], out: Path, wall_s: float | None = None, machine: str = "") -> Path:
    ok, n = _rate(records)
    errors = sum(r["status"] == "error" for r in records)
    figures = plots(records, out / "plots")
    lines = [f"# Campaign {name}", "", f"{n} runs: {ok} survived, {n - ok - errors} fell, {errors} raised."]
    if wall_s is not None:
        lines.append(f"Wall time {wall_s:.0f} s{f' on {machine}' if machine else ''}.")
    lines += ["", "## Headline", ""] + headline(records) + ["", "## Survival per parameter", ""]
    lines += survival_tables(records) + ["## Worst runs", ""] + worst_runs(records) + ["", "## Plots", ""]
    lines += [f"![{p.stem}](plots/{p.name})" for p in figures]
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
