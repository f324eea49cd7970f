"""The import report printed by ``hkd robot import``: what the import found, inferred, merged and ignored."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from .urdf_defaults import PLACEHOLDER_LIMIT
from .urdf_text import _g, _shorten

if TYPE_CHECKING:  # annotations only: those modules fill the report
    from .urdf_legs import _Leg
    from .urdf_pinocchio import _Composite


@dataclass
class _Report:
    """What the import inferred, merged and ignored; printed by ``hkd robot import``."""

    merged: list[str] = field(default_factory=list)
    ignored: list[str] = field(default_factory=list)
    limits: list[tuple[str, str]] = field(default_factory=list)  # (joint, what was done)
    visual_meshes: int = 0
    notes: list[str] = field(default_factory=list)
    body: list[str] = field(default_factory=list)


def report_lines(model, legs: dict[str, _Leg], radius: float, radius_how: str, body: _Composite, rep: _Report,
                 continuous: list[str], rotated: bool) -> list[str]:
    """The import report: what was found and computed, then what was inferred, merged and ignored."""
    out = ["legs (found by structure; FR, FL, RR, RL from the abad joint positions, x forward, y left):"]
    for ln, L in legs.items():
        c = L.chain
        out.append(f"  {ln}: joints {', '.join(model.names[j] for j in c.joints)}; foot {c.foot.name} "
                   f"({c.foot.how})")
    out.append(f"feet: spheres of radius {_g(radius)} m ({radius_how})")
    out.append(f"total mass {_g(body.mass, 6)} kg (= SRB mass); CoM in trunk {_g(body.com, 4)} m")
    rows = "; ".join(" ".join(f"{v: .5f}" for v in row) for row in body.inertia)
    out.append(f"SRB inertia about the CoM at the standing pose, trunk axes (kg m^2): [{rows}]")
    out.append(f"standing height {_g(body.standing_height, 5)} m (trunk origin above flat ground, feet touching); "
               f"pose (abad, hip, knee):")
    for ln, L in legs.items():
        out.append(f"  {ln}: {_g(L.q, 6)} rad, knee {L.branch} ({L.branch_why})")
    if rotated:
        out.append("joint frames with rotations: folded into trunk axes at q = 0")
    if continuous:
        out.append(f"continuous joints, treated as revolute: {_shorten(continuous)}")
    return out + _changes_lines(model, legs, rep)


def _changes_lines(model, legs: dict[str, _Leg], rep: _Report) -> list[str]:
    """The report's lines on merged links, substituted limits, ignored elements and placeholder limits."""
    out = []
    pin_merged = [f.name for f in model.frames if str(f.type) == "BODY" and _on_fixed_joint(model, f)]
    if pin_merged:
        out.append(f"merged: {len(pin_merged)} links on fixed joints into their moving parent (Pinocchio; welded "
                   f"bodies in the MJCF): {_shorten(pin_merged)}")
    for m in rep.merged:
        out.append(f"merged: {m}")
    for b in rep.body:
        out.append(b)
    grouped: dict[str, list[str]] = {}
    for jn, what in rep.limits:
        grouped.setdefault(what, []).append(jn)
    for what, names in grouped.items():
        out.append(f"limits: {_shorten(names, 4)}: {what}")
    out.append(f"ignored: visual geometry ({rep.visual_meshes} visual meshes, not read; the MJCF has no visuals)")
    for i in rep.ignored:
        out.append(f"ignored: {i}")
    for what, attr, option in (("effort", "tau", "--tau-max"), ("velocity", "dq", "--dq-max")):
        big = sorted({model.names[j] for L in legs.values() for k, j in enumerate(L.chain.joints)
                      if getattr(L, attr)[k] >= PLACEHOLDER_LIMIT})
        if big:
            unit = "N m" if attr == "tau" else "rad/s"
            out.append(f"note: {what} limits >= {PLACEHOLDER_LIMIT:g} {unit} look like placeholders, on "
                       f"{_shorten(big, 4)}: pass the real ones with {option} ABAD,HIP,KNEE")
    return out


def _on_fixed_joint(model, f) -> bool:
    """A BODY frame Pinocchio merged into its joint's body: its parent frame is a FIXED_JOINT frame."""
    return str(model.frames[f.parentFrame].type) == "FIXED_JOINT"
