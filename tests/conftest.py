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
