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


def example_robot_data() -> Path:
    """The robots/ folder of the example-robot-data pip package (a dependency)."""
    hits = glob.glob(f"{sysconfig.get_paths()['purelib']}/cmeel.prefix/share/example-robot-data/robots")
    if not hits:
        raise FileNotFoundError("example-robot-data not found: is it installed?")
    return Path(hits[0])


def a1_urdf() -> Path:
    return example_robot_data() / "a1_description/urdf/a1.urdf"


def source_urdf(name: str) -> Path:
    """The URDF a committed robot was imported from: the example-robot-data file its ``source`` names
    ("example-robot-data 6.0.0: robots/<path>"), else the URDF kept in its robot folder."""
    source = load_robot(name).source
    if source.startswith("example-robot-data ") and ": robots/" in source:
        return example_robot_data() / source.split(": robots/", 1)[1]
    return REPO / "robots" / name / f"{name}.urdf"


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
