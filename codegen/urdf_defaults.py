"""The importer's defaults and thresholds users see (re-exported by codegen.urdf_import); shared by the urdf_*
modules, so they live apart from the orchestration."""

from __future__ import annotations

import math


DEFAULT_MU = 0.7  # the HKD-MPC authors' value (the authors' implementation notes)
DUMMY_MASS_FRACTION = 1e-3  # a link lighter than this fraction of the total mass is a dummy (inertia not checked)
UNLIMITED_RANGE = math.pi  # rad: the limit written for an unlimited side (continuous, or beyond +-2 pi in the URDF)
DEFAULT_FOOT_RADIUS_FRACTION = 0.05  # foot radius without a foot sphere: 5 % of thigh + calf (A1: 0.02 m, as its URDF)
STAND_EXTENSION = 0.7  # inferred standing pose: feet under the hip joints at 70 % of the (shortest) leg's reach
PLACEHOLDER_LIMIT = 1000.0  # effort (N m) or velocity (rad/s) limits this large are reported as likely placeholders
