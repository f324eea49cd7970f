"""Outputs of a closed-loop run: metrics JSON, matplotlib plots, an optional offscreen MP4."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .metrics import Run

LEGS = ("FR", "FL", "RR", "RL")


def machine_description() -> str:
    """CPU model, OS and Python: what every measured time is reported with."""
    import platform

    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {platform.system()} {platform.release()}, Python {platform.python_version()}"


def write_metrics(run: Run, out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    path = out / "metrics.json"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(run.metrics, indent=2))
    tmp.replace(path)
    return path


def write_plots(run: Run, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    t, x, ref = run.t, run.x, run.ref
    paths = []
    title = f"{run.robot} / {run.motion}"

    fig, ax = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    ax[0].plot(t, x[:, 5], label="CoM height")
    ax[0].plot(t, ref[:, 5], "--", label="reference")
    ax[0].set_ylabel("z (m)")
    heading = x[:, 2]
    ax[1].plot(t, np.cos(heading) * x[:, 9] + np.sin(heading) * x[:, 10], label="forward velocity")
    ax[1].plot(t, np.cos(heading) * ref[:, 9] + np.sin(heading) * ref[:, 10], "--", label="reference")
    ax[1].set_ylabel("v (m/s)")
    for i, name in enumerate(("roll", "pitch", "yaw")):
        ax[2].plot(t, x[:, i], label=name)
    ax[2].set_ylabel("angle (rad)")
    ax[2].set_xlabel("t (s)")
    for a in ax:
        a.legend(loc="upper right", fontsize=8)
        a.grid(alpha=0.3)
    ax[0].set_title(title)
    paths.append(_save(fig, out / "body.png"))

    fig, ax = plt.subplots(figsize=(8, 3))
    for j in range(4):
        ax.fill_between(t, 2 * j + 0.05, 2 * j + 0.05 + 0.8 * run.contact_plan[:, j], step="post", alpha=0.5,
                        color="C0", label="planned" if j == 0 else None)
        ax.fill_between(t, 2 * j + 0.95, 2 * j + 0.95 + 0.8 * run.contact_actual[:, j], step="post", alpha=0.5,
                        color="C1", label="actual (MuJoCo)" if j == 0 else None)
    ax.set_yticks([2 * j + 0.9 for j in range(4)], LEGS)
    ax.set_xlabel("t (s)")
    ax.set_title(f"{title}: contact schedule")
    ax.legend(loc="upper right", fontsize=8)
    paths.append(_save(fig, out / "contacts.png"))

    fig, ax = plt.subplots(figsize=(8, 3.5))
    for j in range(4):
        ax.plot(t, run.grf[:, j], label=LEGS[j], lw=0.8)
    ax.set_ylabel("normal GRF (N)")
    ax.set_xlabel("t (s)")
    ax.set_title(f"{title}: ground reaction forces (MuJoCo contacts)")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    paths.append(_save(fig, out / "grf.png"))

    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot(run.solve_t, run.solve_ms, ".", ms=2)
    ax.set_ylabel("solve time (ms)")
    ax.set_xlabel("t (s)")
    ax.set_title(f"{title}: MPC solve time per replan (C timer)")
    ax.grid(alpha=0.3)
    paths.append(_save(fig, out / "solve_times.png"))
    return paths


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


class VideoRecorder:
    """Offscreen frames at 30 Hz into an MP4 (MUJOCO_GL=egl + imageio-ffmpeg). ``ok`` is False, with ``error``
    explaining why, when no GL context can be made; the run then goes on without video."""

    def __init__(self, model, width: int = 480, height: int = 352):
        import mujoco

        self.frames: list[np.ndarray] = []
        self.error = ""
        self.renderer = None
        try:
            model.vis.quality.shadowsize = 0
            model.vis.quality.offsamples = 0
            self.renderer = mujoco.Renderer(model, height=height, width=width)
        except Exception as e:  # no GL: egl/osmesa missing
            self.error = f"{type(e).__name__}: {e}"
        self.camera = mujoco.MjvCamera()
        self.camera.distance, self.camera.elevation, self.camera.azimuth = 1.4, -15.0, 120.0

    @property
    def ok(self) -> bool:
        return self.renderer is not None

    def __call__(self, t, model, data) -> None:
        if not self.ok:
            return
        self.camera.lookat[:] = [data.qpos[0], data.qpos[1], 0.2]
        self.renderer.update_scene(data, self.camera)
        self.frames.append(self.renderer.render().copy())

    def save(self, path: Path) -> Path | None:
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None
        if not self.frames:
            return None
        import imageio.v3 as iio

        path.parent.mkdir(parents=True, exist_ok=True)
        iio.imwrite(path, np.stack(self.frames), fps=30, codec="libx264")
        return path
