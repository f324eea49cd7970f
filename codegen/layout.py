"""The vector layouts of the HKD model, written once (paper eqs. 6, 7 and 10).

Every other place reads them from here: ``codegen/model.py`` slices with them, ``templates/hkd_model.h.mako`` emits
them as ``HKD_<VECTOR>_<SEGMENT>`` offsets, and ``generated/hkd_abi.json`` carries them to the Python binding
(:mod:`hkd.abi`), the runtime and the controller.
"""

from __future__ import annotations

from dataclasses import dataclass

LEGS = ("FR", "FL", "RR", "RL")
NLEG = len(LEGS)


@dataclass(frozen=True)
class Segment:
    """``size`` entries from ``offset``; ``per_leg``: 3 entries per leg, leg after leg."""

    name: str
    offset: int
    size: int
    per_leg: bool = False

    @property
    def slice(self) -> slice:
        return slice(self.offset, self.offset + self.size)

    def leg(self, j: int) -> slice:
        """The 3 entries of leg j of a per-leg segment."""
        if not self.per_leg:
            raise ValueError(f"segment {self.name!r} is not per leg")
        return slice(self.offset + 3 * j, self.offset + 3 * j + 3)


@dataclass(frozen=True)
class VectorLayout:
    """A vector as consecutive named segments."""

    name: str  # the C macro stem: HKD_<name>_<SEGMENT>
    segments: tuple[Segment, ...]

    @staticmethod
    def of(name: str, *parts: tuple[str, int] | tuple[str, int, bool]) -> "VectorLayout":
        segments, offset = [], 0
        for part in parts:
            seg = Segment(part[0], offset, part[1], bool(part[2]) if len(part) > 2 else False)
            segments.append(seg)
            offset += seg.size
        return VectorLayout(name, tuple(segments))

    @property
    def size(self) -> int:
        return sum(s.size for s in self.segments)

    def __getattr__(self, key: str) -> Segment:
        for s in self.__dict__.get("segments", ()):
            if s.name == key:
                return s
        raise AttributeError(f"{self.__dict__.get('name', '?')} has no segment {key!r}")


# x = [theta, p, omega, v, y_1..y_4] (eq. 6); y_j: stance foothold (world) or swing joint angles.
STATE = VectorLayout.of("X", ("theta", 3), ("position", 3), ("omega", 3), ("velocity", 3), ("feet", 12, True))
# u = [lambda_1..lambda_4 (world), uJ_1..uJ_4] (eq. 7).
CONTROL = VectorLayout.of("U", ("grf", 12, True), ("joint_velocity", 12, True))
# Per-node reference: body state, swing joint angles, stance foothold relative to p (p_f - p), GRF (eq. 4), and
# per leg the 3x3 map M_j = J_j(q)^T R(theta)^T (column-major) from its GRF to its joint torques (tau = -M lambda)
# at the reference's stance pose: generated as stance_torque_map, evaluated by the reference generator.
REFERENCE = VectorLayout.of("REF", ("body", 12), ("joint", 12, True), ("foothold", 12, True), ("grf", 12, True),
                            ("torque_map", 36))
# Running weights of eq. (10): Q_b, Q_J, Q_f, R_lambda, R_J (per axis, the same for every leg) and w_inactive;
# then the leg-limit barrier (codegen/model.py, limb_barrier): its weight, and the fractions of the joint torque
# limits and of the leg's reach that a stance leg may use.
WEIGHTS = VectorLayout.of("W", ("body", 12), ("joint", 3), ("foothold", 3), ("grf", 3), ("joint_velocity", 3),
                          ("inactive", 1), ("limb_barrier", 1), ("torque_fraction", 1), ("reach_fraction", 1))
# Terminal weights: Q_b, Q_J, Q_f, and the reach part of the leg-limit barrier (its weight and fraction; the terminal
# node has no controls, hence no torques).
TERMINAL_WEIGHTS = VectorLayout.of("WT", ("body", 12), ("joint", 3), ("foothold", 3), ("limb_barrier", 1),
                                   ("reach_fraction", 1))

LAYOUTS = {"x": STATE, "u": CONTROL, "ref": REFERENCE, "w": WEIGHTS, "w_terminal": TERMINAL_WEIGHTS}
