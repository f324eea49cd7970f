"""The command line answers bad input in one line on stderr, without a traceback: exit status 2 for usage errors
(argparse), 1 for a failure; every argument is checked before a simulation starts; --debug shows the traceback."""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import REPO


def hkd(*args: str, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sim.cli", *args], cwd=cwd, capture_output=True, text=True,
                          env={"PYTHONPATH": str(REPO), "OPENBLAS_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"})


def _one_line(r: subprocess.CompletedProcess, status: int, pattern: str) -> None:
    assert r.returncode == status, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr, r.stderr
    lines = [ln for ln in r.stderr.strip().splitlines() if not ln.startswith(("usage:", " "))]
    assert len(lines) <= 2 and pattern in lines[0], r.stderr  # (generate adds: "generated/ was left unchanged")


@pytest.mark.parametrize("args, status, pattern", [
    (("sim", "--robot", "nosuch"), 1, "robots/nosuch/robot.toml: (file): not found; known robots: a1"),
    (("sim", "--duration", "-1"), 2, "argument --duration: must be in (0, 3600] s, got '-1'"),
    (("sim", "--duration", "0"), 2, "argument --duration"),
    (("sim", "--duration", "inf"), 2, "argument --duration"),
    (("sim", "--duration", "nan"), 2, "argument --duration"),
    (("sim", "--motion", "nosuch"), 1, "no such motion file"),
    (("sim", "--push", "1,0,nan,0,0.1"), 2, "argument --push: need finite numbers"),
    (("sim", "--push", "1,0,50,0,-0.1"), 2, "argument --push: need finite numbers"),
    (("sim", "--estimator", "kf-encoders", "--implementation", "python", "--duration", "0.1"), 1,
     "estimator 'kf-encoders' runs inside hkd_controller_step"),
    (("jump-check", "--robot", "nosuch"), 1, "robots/nosuch/robot.toml: (file): not found; known robots: a1"),
    (("jump-check", "--motion", "nosuch"), 1, "no such motion file"),
    (("ocp-sensitivity", "--at", "99"), 1, "--at 99: not a time of run_jump_run"),
    (("ocp-sensitivity", "--at", "1", "--factors", "0.1,-2"), 2, "every factor must be a positive finite number"),
    (("ocp-sensitivity", "--at", "1", "--robot", "nosuch"), 1, "robots/nosuch/robot.toml: (file): not found"),
    (("check", "nosuch"), 1, "robots/nosuch/robot.toml: (file): not found"),
    (("check", "--samples", "-1"), 2, "argument --samples: must be >= 1"),
    (("generate", "nosuch"), 1, "robots/nosuch/robot.toml"),
    (("export-c", "--motion", "nosuch", "--out", "x.h"), 1, "no such motion file"),
    (("export-c", "--robot", "nosuch", "--out", "x.h"), 1, "robots/nosuch/robot.toml"),
    (("export-c",), 2, "the following arguments are required: --out"),
])
def test_bad_arguments_are_one_line(tmp_path, args, status, pattern):
    _one_line(hkd(*args, cwd=tmp_path), status, pattern)


def test_unwritable_outputs_are_found_before_the_simulation(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    t0 = time.perf_counter()
    _one_line(hkd("sim", "--duration", "5", "--out", str(blocker / "out"), cwd=tmp_path), 1, "--out")
    _one_line(hkd("sim", "--duration", "5", "--video", str(blocker / "v.mp4"), cwd=tmp_path), 1, "--video folder")
    _one_line(hkd("sim", "--duration", "5", "--video", str(tmp_path / "v.avi"), cwd=tmp_path), 1, "must end in .mp4")
    assert time.perf_counter() - t0 < 30  # no 5 s simulation ran first (each call is a few seconds of start-up)


@pytest.mark.parametrize("content, pattern", [
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00", "not a text file"),
    (b'[[segments]]\ngait = 3\nduration = 1.0\n', "gait 3 unknown"),
    (b'[[segments]]\ngait = "trot"\nduration = "long"\n', "field 'duration' must be a finite number"),
    (b'[[segments]]\ngait = "trot"\nduration = 1e300\n', "field 'duration' must be in [0.0, 3600.0]"),
    (b'[[segments]]\ngait = "trot"\nduration = 1.0\nvx = 80\n', "field 'vx' must be in"),
    (b'segments = 3\n', "segments must be a non-empty list"),
    (b'title = "x"\n[[segments]]\ngait = "trot"\nduration = 1.0\n', "unknown top-level field(s) ['title']"),
    (b'[[segments]]\ngait = "trot"\nduration = 3.0\n', "begins with legs in the air (gait 'trot' at t = 0)"),
])
def test_bad_motion_files_are_one_line(tmp_path, content, pattern):
    f = tmp_path / "bad.toml"
    f.write_bytes(content)
    _one_line(hkd("sim", "--motion", str(f), cwd=tmp_path), 1, pattern)


def test_debug_shows_the_traceback(tmp_path):
    r = hkd("--debug", "sim", "--robot", "nosuch", cwd=tmp_path)
    assert r.returncode == 1 and "Traceback" in r.stderr


def test_a_failed_first_solve_is_a_start_error():
    """The loop stops at once with a StartError that names the robot and motion when the first solve fails."""
    from sim.closed_loop import ClosedLoop, SimOptions, StartError
    from sim.controller import SolveReport

    class Failing:
        has_plan = False
        period = 0.01

        def __init__(self, *args):
            pass

        def model_state(self, m):
            return np.zeros(24)

        def replan(self, t, x, contacts, refs):
            return SolveReport(False, "ERR_DIVERGED", "rollout diverged", 1e-3, 1, np.nan, 0.0)

        def publish(self):
            pass

    loop = ClosedLoop(SimOptions(robot="a1", motion="trot", duration=1.0), controller_factory=Failing)
    with pytest.raises(StartError, match="first MPC solve of a1 / trot failed with ERR_DIVERGED"):
        loop.run()
