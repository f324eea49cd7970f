"""``hkd``, the toolchain's one command: the code-generation commands of :mod:`codegen.cli` (robot import,
generate, check, bench) plus the simulator's (``hkd sim``, ``hkd motions``, ``hkd jump-check``,
``hkd ocp-sensitivity``). Each command imports what it needs when it runs."""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import traceback
from pathlib import Path

from codegen.cli import build_parser


def _simulator_environment() -> None:
    """Before MuJoCo and numpy are imported: offscreen rendering without a display, and numpy's BLAS threads
    kept off the solver's core."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


class UserError(Exception):
    """A problem with what the user asked for: printed as one line, exit status 1."""


def _push(text: str) -> tuple[float, tuple[float, float, float], float]:
    try:
        t, fx, fy, fz, dur = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected T,FX,FY,FZ,DURATION, got {text!r}") from None
    if not all(math.isfinite(v) for v in (t, fx, fy, fz, dur)) or t < 0 or dur <= 0:
        raise argparse.ArgumentTypeError(f"need finite numbers, T >= 0 and DURATION > 0, got {text!r}")
    return t, (fx, fy, fz), dur


def _factors(text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None
    if not all(v > 0 and math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"every factor must be a positive finite number, got {text!r}")
    return values


def _duration(text: str) -> float:
    from .gaits import MAX_MOTION_DURATION

    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not (0 < v <= MAX_MOTION_DURATION):
        raise argparse.ArgumentTypeError(f"must be in (0, {MAX_MOTION_DURATION:g}] s, got {text!r}")
    return v


def _writable_folder(path: Path, what: str) -> None:
    """Create ``path`` and check a file can be written there, before any simulation runs."""
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".hkd-write-test-"):
            pass
    except OSError as e:
        raise UserError(f"{what} {path} is not writable: {e.strerror or e}") from None


def cmd_sim(a: argparse.Namespace) -> int:
    _simulator_environment()
    from tqdm import tqdm

    from codegen.robot import load_robot

    from .closed_loop import ClosedLoop, Push, SimOptions
    from .gaits import load_motion
    from .jump_check import capacity_note
    from .report import VideoRecorder, write_metrics, write_plots

    from .plant import parse_plant_args

    robot = load_robot(a.robot)  # every input is checked before the simulation starts
    motion = load_motion(a.motion)
    plant = parse_plant_args(a.plant or [])
    duration = a.duration if a.duration is not None else motion.duration
    suffix = "" if a.controller == "hkd" else f"_{a.controller}"
    out = Path(a.out) if a.out else Path("build") / "sim" / f"{a.robot}_{motion.name}{suffix}"
    _writable_folder(out, "--out")
    if a.video:
        if Path(a.video).suffix.lower() != ".mp4":
            raise UserError(f"--video {a.video}: the file name must end in .mp4")
        _writable_folder(Path(a.video).resolve().parent, "--video folder")
    recorder = None
    frame_callbacks = []
    if a.video:
        import mujoco

        recorder = VideoRecorder(mujoco.MjModel.from_xml_path(str(robot.mjcf)))
        if not recorder.ok:
            print(f"hkd sim: no offscreen GL ({recorder.error}); running without video. Try MUJOCO_GL=egl or "
                  "MUJOCO_GL=osmesa (apt-get install libosmesa6).", file=sys.stderr)
            recorder = None
        else:
            frame_callbacks.append(recorder)
    opts = SimOptions(robot=a.robot, motion=motion, duration=duration, simulate_latency=a.latency,
                      estimator=a.estimator, use_ddp_gain=False if a.no_ddp_gain else None,
                      use_feedback_warm_start=not a.no_warm_start_gain, reuse_multipliers=not a.no_multiplier_reuse,
                      push=Push(a.push[0], a.push[1], a.push[2]) if a.push else None, seed=a.seed,
                      controller=a.controller, plant=plant, implementation=a.implementation)
    if a.viewer:
        try:
            import mujoco.viewer  # noqa: F401

            frame_callbacks.append(_Viewer())
        except Exception as e:  # pragma: no cover - needs a display
            print(f"hkd sim: viewer unavailable ({e}); running headless", file=sys.stderr)
    if frame_callbacks:
        opts.frame_callback = lambda t, model, data: [f(t, model, data) for f in frame_callbacks]
    loop = ClosedLoop(opts, robot)  # refuses a motion it cannot start before the progress bar appears
    note = capacity_note(robot, motion)  # after every input check: a user error stays one line
    if note:
        print(f"hkd sim: note: {note}", file=sys.stderr)
    bar = tqdm(total=round(duration, 3), unit="sim s", desc=f"{a.robot} {motion.name}", bar_format=
               "{l_bar}{bar}| {n:.2f}/{total:.2f} sim s [{elapsed}<{remaining}]")
    opts.progress = lambda dt: bar.update(min(dt, bar.total - bar.n))  # float steps may overshoot the total
    try:
        result = loop.run()
    finally:
        bar.close()
    write_metrics(result, out)
    plots = write_plots(result, out)
    video = recorder.save(Path(a.video)) if recorder else None
    m = result.metrics
    rows = [("fell", m["fell"]), ("forward velocity RMS error (m/s)", f"{m['vel_rms_error']:.3f}"),
            ("height RMS error (m)", f"{m['height_rms_error']:.4f}"), ("peak height (m)", f"{m['peak_height']:.3f}"),
            ("distance (m)", f"{m['distance']:.2f}"),
            ("solve ms mean / max", f"{m['solve_ms']['mean']:.2f} / {m['solve_ms']['max']:.2f}"),
            ("solver status", ", ".join(f"{k} {v}" for k, v in m["status_counts"].items())),
            ("foot slip (m)", f"{m['slip_m']:.3f}"), ("GRF min / max (N)", f"{m['grf_min']:.0f} / {m['grf_max']:.0f}"),
            ("realtime factor", f"{m['realtime_factor']:.2f}")]
    for i, f in enumerate(m["flights"]):
        rows.append((f"flight {i + 1}", f"{f['flight_time']:.2f} s from t = {f['takeoff_t']:.2f}, "
                     f"peak CoM {f['peak_height']:.3f} m, CoM moved {f['distance']:.2f} m, "
                     f"landing impact {f['landing_impact_N']:.0f} N"))
    width = max(len(k) for k, _ in rows)
    print(f"\n{a.robot} / {motion.name}, {m['sim_time']:.2f} s simulated")
    for k, v in rows:
        print(f"  {k:<{width}}  {v}")
    print(f"  wrote {out / 'metrics.json'}, {len(plots)} plots in {out}" + (f", video {video}" if video else ""))
    return 1 if m["fell"] else 0


class _Viewer:  # pragma: no cover - needs a display
    """Passive MuJoCo viewer, opened on the first frame and synced at 30 Hz."""

    def __init__(self):
        self.handle = None

    def __call__(self, t, model, data) -> None:
        import mujoco.viewer

        if self.handle is None:
            self.handle = mujoco.viewer.launch_passive(model, data)
        self.handle.sync()


def cmd_campaign(a: argparse.Namespace) -> int:
    """Run a campaign file's runs (worker processes or Ray), append their records, write the report."""
    _simulator_environment()
    import time

    from .campaign import load_campaign
    from .campaign_report import write_report
    from .campaign_run import run_campaign

    name, runs = load_campaign(a.file)  # every run is checked before any starts
    out = Path(a.out) if a.out else Path("build") / "campaigns" / name
    _writable_folder(out, "--out")
    where = f"Ray ({a.ray})" if a.ray else f"{a.workers} worker process(es)"
    print(f"campaign {name}: {len(runs)} runs on {where}; records in {out}/records.jsonl")
    t0 = time.perf_counter()
    records = run_campaign(runs, out, workers=a.workers, ray_address=a.ray, resume=a.resume,
                           progress=not a.no_progress)
    wall = time.perf_counter() - t0
    from .report import machine_description

    report = write_report(name, records, out, wall, machine_description())
    ok = sum(r["status"] == "ok" and not r["metrics"]["fell"] for r in records)
    errors = sum(r["status"] == "error" for r in records)
    print(f"{len(records)} runs in {wall:.0f} s: {ok} survived, {len(records) - ok - errors} fell, {errors} raised; "
          f"report {report}")
    return 0


def cmd_motions(a: argparse.Namespace) -> int:
    from .gaits import GAITS, list_motions, load_motion

    print("gaits:", ", ".join(sorted(GAITS)))
    for name in list_motions():
        m = load_motion(name)
        print(f"  {name:<22} {m.duration:6.2f} s  " + " -> ".join(s.gait for s in m.segments))
    return 0


def cmd_jump_check(a: argparse.Namespace) -> int:
    from codegen.robot import load_robot

    from .gaits import load_motion
    from .jump_check import describe, jump_demands

    robot, motion = load_robot(a.robot), load_motion(a.motion)
    print(describe(robot, motion, jump_demands(robot, motion)))
    return 0


def cmd_ocp_sensitivity(a: argparse.Namespace) -> int:
    from codegen.robot import load_robot

    from .gaits import load_motion
    from .ocp_sensitivity import capture, describe, sweep

    robot, motion = load_robot(a.robot), load_motion(a.motion)
    if not 0.0 <= a.at < motion.duration:
        raise UserError(f"--at {a.at:g}: not a time of {motion.name} (0 to {motion.duration:.2f} s)")
    try:
        moment = capture(robot.name, motion, a.at)
    except ValueError as e:  # the run fell or ended before that replan
        raise UserError(str(e)) from None
    print(describe(moment, sweep(moment, a.factors) if a.factors else sweep(moment)))
    return 0


def cmd_export_c(a: argparse.Namespace) -> int:
    from pathlib import Path

    from codegen.robot import load_robot

    from .config import load_config
    from .controller_c import c_header
    from .gaits import load_motion
    from .jump_check import absorbing_touchdowns

    robot = load_robot(a.robot)
    cfg = load_config().scaled_for(robot)
    text = c_header(robot, cfg, absorbing_touchdowns(robot, load_motion(a.motion), cfg.torque_fraction))
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(out.suffix + ".tmp")
    tmp.write_text(text)
    tmp.replace(out)  # never a half-written header
    print(f"wrote {out}: the controller configuration for {robot.name} and the motion {a.motion}")
    return 0


def user_errors() -> tuple[type[BaseException], ...]:
    """The exception types that mean the user's input is wrong: one line, no traceback."""
    from codegen.robot import RobotFileError

    from .config import ConfigError
    from .gaits import MotionFileError

    from .campaign import CampaignError
    from .plant import PlantError

    out: list[type[BaseException]] = [UserError, RobotFileError, MotionFileError, ConfigError, FileNotFoundError,
                                      PlantError, CampaignError]
    try:
        from codegen.urdf_import import URDFImportError

        out.append(URDFImportError)
    except ImportError:  # pragma: no cover - Pinocchio missing
        pass
    from .closed_loop import OptionsError, StartError

    return (*out, OptionsError, StartError)


def run_command(a: argparse.Namespace) -> int:
    """Run the parsed command: a user error is one line on stderr and exit status 1; any other error too, with a
    pointer to --debug, which shows the traceback."""
    try:
        return a.func(a)
    except KeyboardInterrupt:
        print(f"hkd {a.cmd}: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # noqa: BLE001 - the command line's last line of defence
        if a.debug:
            traceback.print_exc()
        elif isinstance(e, user_errors()):
            print(f"hkd {a.cmd}: error: {e}", file=sys.stderr)
        else:
            print(f"hkd {a.cmd}: internal error: {type(e).__name__}: {e} (rerun with --debug for the traceback)",
                  file=sys.stderr)
        return 1


def main(argv: list[str] | None = None) -> int:
    from hkd.checks import add_commands

    p, sub = build_parser()
    p.add_argument("--debug", action="store_true", help="show the traceback of an error")
    add_commands(sub)
    s = sub.add_parser("sim", help="run a motion in MuJoCo with the HKD-MPC in the loop")
    s.add_argument("--robot", default="a1")
    s.add_argument("--motion", default="trot", help="name in sim/motions/ or a path to a motion TOML")
    s.add_argument("--duration", type=_duration, default=None,
                   help="simulated seconds (default: the motion's length)")
    s.add_argument("--out", default=None, help="output folder (default build/sim/ROBOT_MOTION)")
    s.add_argument("--video", default=None, metavar="OUT.mp4", help="render an MP4 offscreen")
    s.add_argument("--viewer", action="store_true", help="open the MuJoCo viewer (needs a display)")
    s.add_argument("--latency", action="store_true", help="apply each plan only after its measured solve time")
    s.add_argument("--controller", choices=("hkd", "cmpc"), default="hkd",
                   help="hkd: HKD-MPC with HS-DDP (the paper's); cmpc: the convex MPC baseline on OSQP")
    s.add_argument("--implementation", choices=("c", "c-parts", "python"), default="c",
                   help="the controller in C (one hkd_controller_step per tick where it applies), its C pieces "
                        "driven from Python, or the Python implementation they are tested against")
    s.add_argument("--estimator", choices=("truth", "truth-com", "kf", "kf-encoders"), default="truth",
                   help="state estimate: MuJoCo ground truth (truth-com: with the whole robot's CoM, legs included, "
                        "as the body point), a Kalman filter on a noisy IMU and leg kinematics, or the filter on the "
                        "IMU and joint encoders with the kinematics in C (implementation c)")
    s.add_argument("--no-ddp-gain", action="store_true", help="stance force without the DDP feedback gain (eq. 5)")
    s.add_argument("--no-warm-start-gain", action="store_true", help="replan warm start without K (eq. 11)")
    s.add_argument("--no-multiplier-reuse", action="store_true", help="reset touchdown multipliers every replan")
    s.add_argument("--push", type=_push, default=None, metavar="T,FX,FY,FZ,DURATION",
                   help="external force on the trunk, world frame (N), e.g. 2.0,0,50,0,0.1")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--plant", action="append", default=None, metavar="KEY=VALUE",
                   help="the simulated robot differs from the model (repeatable): payload_mass=2, friction=0.4, "
                        "latency=0.005, terrain.kind=tiles, terrain.height=0.04, ... (sim/plant.py)")
    s.set_defaults(func=cmd_sim)
    c = sub.add_parser("campaign", help="run a validation campaign file (sweeps over plants, pushes, terrain, seeds)")
    c.add_argument("file", help="campaign TOML (see campaigns/ and docs/campaigns.md)")
    c.add_argument("--workers", type=int, default=max(1, len(os.sched_getaffinity(0))),
                   help="worker processes on this machine (default: one per core)")
    c.add_argument("--ray", default=None, metavar="ADDRESS",
                   help="run on Ray instead: 'auto' joins the running cluster, 'local' starts one here, or an address")
    c.add_argument("--resume", action="store_true", help="keep the records already written and run only the rest")
    c.add_argument("--out", default=None, help="output folder (default build/campaigns/NAME)")
    c.add_argument("--no-progress", action="store_true", help="no progress bar")
    c.set_defaults(func=cmd_campaign)
    mo = sub.add_parser("motions", help="list the gaits and motion files")
    mo.set_defaults(func=cmd_motions)
    jc = sub.add_parser("jump-check", help="what a motion's jumps ask of a robot's legs: each push's and landing's "
                                           "largest GRF against what the torque limits hold (no simulation)")
    jc.add_argument("--robot", default="a1")
    jc.add_argument("--motion", default="leap", help="name in sim/motions/ or a path to a motion TOML")
    jc.set_defaults(func=cmd_jump_check)
    os_ = sub.add_parser("ocp-sensitivity", help="which cost term shapes a plan: one replan of the closed loop solved to "
                                                "convergence with each weight group scaled, and the plan's take-off")
    os_.add_argument("--robot", default="a1")
    os_.add_argument("--motion", default="run_jump_run", help="name in sim/motions/ or a path to a motion TOML")
    os_.add_argument("--at", type=float, required=True, help="s: the first replan at or after this motion time")
    os_.add_argument("--factors", type=_factors, default=None,
                     help="comma-separated factors each weight group is scaled by (default 0.1,10)")
    os_.set_defaults(func=cmd_ocp_sensitivity)
    ex = sub.add_parser("export-c", help="write a C header with the controller configuration and a motion, for a "
                                         "C program on hkd_controller.h (examples/mujoco_c)")
    ex.add_argument("--robot", default="a1")
    ex.add_argument("--motion", default="trot_fast", help="name in sim/motions/ or a path to a motion TOML")
    ex.add_argument("--out", required=True, metavar="FILE.h")
    ex.set_defaults(func=cmd_export_c)
    a = p.parse_args(argv)
    return run_command(a)


if __name__ == "__main__":
    sys.exit(main())
