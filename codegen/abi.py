"""The C ABI the Python binding needs, described once and emitted as ``generated/hkd_abi.json``.

It holds the model's sizes and vector layouts (from :mod:`codegen.layout`), the runtime's status names and the
fields of the structs that cross the boundary (``runtime_c/include/hkd_mpc.h``, ``runtime_c/include/hkd_controller.h``, ``generated/hkd_model.h``), in
declaration order with their C types. :mod:`hkd.abi` builds its ctypes structures from the file, and
``tests/test_abi.py`` compiles a program against the C headers that checks every size, offset and status value.
"""

from __future__ import annotations

import json

from . import model as hkd
from .layout import LAYOUTS, LEGS

# Every status of hkd_status (runtime_c/include/hkd_mpc.h), in enum order, without the HKD_ prefix.
STATUS_NAMES = (
    "SUCCESS", "MAX_ITERATIONS", "ERR_NULL_ARGUMENT", "ERR_INVALID_SETTINGS", "ERR_BUFFER_TOO_SMALL",
    "ERR_OUT_OF_MEMORY", "ERR_MODEL_MISMATCH", "ERR_BAD_SCHEDULE", "ERR_NONFINITE_INPUT", "ERR_NOT_INITIALIZED",
    "ERR_BAD_TIME", "ERR_MODEL_EVAL", "ERR_REGULARIZATION", "ERR_DIVERGED", "ERR_INVALID_MODEL", "ERR_BAD_WEIGHTS",
    "ERR_BAD_MOTION",
)
USABLE_STATUSES = ("SUCCESS", "MAX_ITERATIONS")  # the statuses that publish a plan


def _fields(text: str) -> list[list[str]]:
    """'type name; type name[n]; ...' -> [[name, type], ...] (types: int, long, double, pointers, arrays, structs)."""
    out = []
    for decl in filter(None, (d.strip() for d in text.split(";"))):
        ctype, name = decl.rsplit(" ", 1)
        if "[" in name:
            name, count = name.rstrip("]").split("[")
            ctype = f"{ctype}[{count}]"
        out.append([name, ctype])
    return out


def _sized(text: str) -> str:
    """The struct text with the model's sizes in place of NW and NWT."""
    return text.replace("[NW]", f"[{hkd.NW}]").replace("[NWT]", f"[{hkd.NWT}]")


STRUCTS = {
    "hkd_solver_variant": _fields("int eliminate_inactive; int sparse_kernels; int generated_q_function"),
    "hkd_settings": _fields(
        "int N; double dt; double ground; double barrier_eps; double barrier_delta; int max_iterations; "
        "int replan_iterations; double cost_tolerance; double al_inner_tolerance; double constraint_tolerance; "
        "double sigma_init; double sigma_growth; double sigma_max; double penalty_threshold; double reg_init; "
        "double reg_min; double reg_floor; double reg_max; double reg_increase; double reg_decrease; "
        "double ls_shrink; double ls_min_step; double ls_armijo; double state_bound; int exact_touchdown_hessian; "
        "int use_feedback_warm_start; int reuse_multipliers; hkd_solver_variant variant"),
    "hkd_problem": _fields(
        "int n_nodes; const int* contacts; const double* refs; const double* w; const double* w_terminal"),
    "hkd_solve_info": _fields(
        "int status; int iterations; int al_updates; int line_search_failures; double cost; double merit; "
        "double max_violation; double regularization; long regularization_retries; double solve_time; "
        "double time_derivatives; double time_backward; double time_forward; long flops_backward"),
    "hkd_plan": _fields(
        "int N; double dt; double t0; const int* contacts; const double* X; const double* U; const double* K; "
        "const double* k_ff; const double* lambda_td; const double* Vx0"),
    # The controller around the solver (runtime_c/include/hkd_controller.h).
    "hkd_segment": _fields(
        "int kind; int contact[4]; double period; double duty; double offsets[4]; double duration; "
        "double height_offset; double vx; double vy; double yaw_rate; double apex; double distance; "
        "double touchdown_offset; double landing_acceleration"),
    "hkd_controller_config": _fields(_sized(
        "double swing_height; double kp_joint[3]; double kd_joint[3]; double kd_stance_joint[3]; "
        "double kp_landing[3]; double kd_landing[3]; double ik_lower[12]; double ik_upper[12]; int use_ddp_gain; "
        "double ground; int N; double dt; double max_lead; int raibert_feedback; double leg_dt; double w[NW]; "
        "double w_terminal[NWT]; int estimate_state; int whole_body_com")),
    "hkd_sensors": _fields(
        "double body[12]; double R[9]; double feet[12]; double q[12]; double dq[12]; double foot_force[4]; "
        "double attitude[3]; double body_rate[3]; double accel_world[3]; double foot_position[12]; "
        "double foot_velocity[12]"),
    "hkd_estimator": _fields(
        "double dt; double s[21]; double P[441]; double in_contact_for[4]; int feet_set"),
    "hkd_estimator_input": _fields(
        "double attitude[3]; double body_rate[3]; double accel_world[3]; double foot_position[12]; "
        "double foot_velocity[12]; int contact[4]; int touching[4]"),
    "hkd_commands": _fields(
        "double tau[12]; double motion_time; int contact[4]; int touching[4]; int event; double event_shift; "
        "int replanned; int solve_status; int iterations; double solve_time; double cost; double max_violation; "
        "int failed_replans; double plan_age; double body[12]"),
    "hkd_leg_sensors": _fields(
        "double t; double body[12]; double R[9]; double feet[12]; double q[12]; double dq[12]; int contact[4]; "
        "int touching[4]"),
    # The constants of a generated model (its dispatch table follows them and is not read from Python).
    "hkd_model_constants": _fields(
        "const char* name; double mass; double inertia[9]; double com_in_trunk[3]; double hip_positions[12]; "
        "double q_default[12]; double q_lower[12]; double q_upper[12]; double dq_max[12]; double tau_max[12]; "
        "double armature[12]; double foot_radius; double mu; double standing_height"),
}
# Structs whose C name differs from the description's key (a prefix of the real struct).
STRUCT_PREFIX_OF = {"hkd_model_constants": "hkd_model"}


def sizes() -> dict[str, int]:
    return {"NX": hkd.NX, "NU": hkd.NU, "NB": hkd.NB, "NLEG": hkd.NLEG, "NREF": hkd.NREF, "NW": hkd.NW,
            "NWT": hkd.NWT, "NGRF": hkd.NGRF, "NMODE": hkd.NMODE, "NKEPT": hkd.NKEPT, "QROW": hkd.QROW}


def layouts() -> dict[str, dict]:
    return {key: {"macro": v.name, "size": v.size,
                  "segments": [[s.name, s.offset, s.size, s.per_leg] for s in v.segments]}
            for key, v in LAYOUTS.items()}


def render_abi(functions: list[str]) -> str:
    """The text of generated/hkd_abi.json: deterministic (sorted nowhere, written in declaration order)."""
    doc = {"legs": list(LEGS), "gravity": hkd.GRAVITY, "sizes": sizes(), "layouts": layouts(), "status_names": list(STATUS_NAMES),
           "usable_statuses": list(USABLE_STATUSES), "structs": STRUCTS, "struct_prefix_of": STRUCT_PREFIX_OF,
           "functions": functions}
    return json.dumps(doc, indent=1) + "\n"
