"""hkd codegen: robot description -> symbolic HKD model (CasADi) -> generated C, plus Python access to it."""

from .compiled import CompiledModel
from .robot import RobotDescription, RobotFileError, list_robots, load_robot

__all__ = ["CompiledModel", "RobotDescription", "RobotFileError", "list_robots", "load_robot"]
