"""hkd codegen: robot description -> symbolic HKD model (CasADi) -> generated C (the bindings are in hkd/)."""

from .robot import RobotDescription, RobotFileError, list_robots, load_robot

__all__ = ["RobotDescription", "RobotFileError", "list_robots", "load_robot"]
