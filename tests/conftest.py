"""Shared fixtures: robot names, compiled models, symbolic functions, the A1 URDF from example-robot-data."""

from __future__ import annotations

import glob
import sysconfig
from pathlib import Path

import pytest

from codegen import list_robots, load_robot
from hkd.model import CompiledModel
from codegen.model import build_functions

ROBOTS = list_robots()  # every robot in robots/: a robot added there is tested without editing a test
REPO = Path(__file__).resolve().parent.parent


def a1_urdf() -> Path:
    hits = glob.glob(f"{sysconfig.get_paths()['purelib']}/cmeel.prefix/share/example-robot-data/robots/"
                     "a1_description/urdf/a1.urdf")
    if not hits:
        raise FileNotFoundError("a1.urdf not found: is example-robot-data installed?")
    return Path(hits[0])


@pytest.fixture(scope="session", params=ROBOTS)
def robot_name(request) -> str:
    return request.param


@pytest.fixture(scope="session")
def compiled(robot_name) -> CompiledModel:
    return CompiledModel(robot_name)


@pytest.fixture(scope="session")
def symbolic(robot_name):
    return build_functions(load_robot(robot_name))


def _repo_state() -> dict:
    """What a test must not change: the entries of robots/ and generated/, and the committed robots' files."""
    state: dict = {d: sorted(p.name for p in (REPO / d).iterdir()) for d in ("robots", "generated")}
    for r in ROBOTS:
        state.update({p: p.read_bytes() for p in (REPO / "robots" / r).iterdir()})
    return state


@pytest.fixture
def repo_untouched():
    """For tests that import or write robots: robots/ and generated/ are as they were afterwards."""
    before = _repo_state()
    yield
    assert _repo_state() == before, "a test changed robots/ or generated/"
