"""Contact sensing in MuJoCo: which feet touch the ground and how hard, trunk and other-link contacts, foot slip.

The ground is the geom named ``floor`` and, where the plant has terrain, the heightfield geom ``terrain``."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from .mujoco_robot import FREE_JOINT, MujocoRobot
from .rotations import cross


@dataclass(frozen=True)
class ContactReading:
    feet: np.ndarray  # (4,) 1 where the foot touches the floor
    normal_force: np.ndarray  # (4,) N, per foot
    trunk: bool  # the trunk (the free joint's body or a body welded to it) touches the ground
    other_link: bool  # another leg link touches the ground
    other_bodies: tuple[int, ...] = ()  # the MuJoCo body ids of those links


class ContactSensor:
    """Contacts against the ground geoms (``floor``, and ``terrain`` if there is one)."""

    def __init__(self, mj: MujocoRobot, foot_radius: float):
        self.mj, self.foot_radius = mj, foot_radius
        self.floor = mujoco.mj_name2id(mj.model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        terrain = mujoco.mj_name2id(mj.model, mujoco.mjtObj.mjOBJ_GEOM, "terrain")
        self.ground = frozenset(g for g in (self.floor, terrain) if g >= 0)
        free = mujoco.mj_name2id(mj.model, mujoco.mjtObj.mjOBJ_JOINT, FREE_JOINT)
        self.trunk = int(mj.model.jnt_bodyid[free])  # where a push is applied
        # A1's trunk box sits on `trunk`, welded by a fixed joint to the massless free-joint body `base`: every body
        # welded to the free body is the trunk.
        weld = mj.model.body_weldid
        self.trunk_bodies = frozenset(int(b) for b in range(mj.model.nbody) if weld[b] == weld[self.trunk])
        self._vel6 = np.zeros(6)

    def read(self) -> ContactReading:
        m, d, mj = self.mj.model, self.mj.data, self.mj
        flags, fn = np.zeros(4, dtype=int), np.zeros(4)
        trunk, others = False, []
        ground = self.ground
        for i in range(d.ncon):
            con = d.contact[i]
            g = con.geom2 if con.geom1 in ground else con.geom1 if con.geom2 in ground else -1
            if g < 0 or g in ground:
                continue
            b = m.geom_bodyid[g]
            hit = np.nonzero(mj.foot_body == b)[0]
            if hit.size:
                flags[hit[0]] = 1
                # normal force: the first constraint row of the contact (elliptic cone); mj_contactForce costs 30 us
                fn[hit[0]] += d.efc_force[con.efc_address] if con.efc_address >= 0 else 0.0
            elif b in self.trunk_bodies:
                trunk = True
            else:
                others.append(int(b))
        return ContactReading(flags, fn, trunk, bool(others), tuple(sorted(set(others))))

    def slip_speed(self, j: int) -> float:
        """Horizontal speed of foot j's material point at its contact (rolling is not slip), m/s."""
        m, d = self.mj.model, self.mj.data
        b = int(self.mj.foot_body[j])
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, b, self._vel6, 0)  # at the body CoM
        arm = d.xpos[b] - d.xipos[b] - (0.0, 0.0, self.foot_radius)  # CoM -> contact point
        v_contact = self._vel6[3:6] + cross(self._vel6[0:3], arm)
        return float(np.linalg.norm(v_contact[:2]))
