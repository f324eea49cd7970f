"""Contact sensing in MuJoCo: which feet touch the ground and how hard, trunk and other-link contacts, foot slip.

The ground is the geom named ``floor`` and, where the plant has terrain, the heightfield geom ``terrain``."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from .mujoco_robot import FREE_JOINT, MujocoRobot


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
        self._foot_of_body = {int(b): j for j, b in reversed(list(enumerate(mj.foot_body)))}  # the first leg wins
        self._geom_body = [int(b) for b in mj.model.geom_bodyid]

    def read(self) -> ContactReading:
        d = self.mj.data
        flags, fn = np.zeros(4, dtype=int), np.zeros(4)
        trunk, others = False, []
        n = d.ncon
        if n:  # the contact list's fields as arrays: a struct per contact cost ~5 us each in Python
            con = d.contact
            geom1, geom2, address = con.geom1.tolist(), con.geom2.tolist(), con.efc_address.tolist()
            ground, efc_force = self.ground, d.efc_force
            for g1, g2, addr in zip(geom1, geom2, address):
                g = g2 if g1 in ground else g1 if g2 in ground else -1
                if g < 0 or g in ground:
                    continue
                b = self._geom_body[g]
                leg = self._foot_of_body.get(b)
                if leg is not None:
                    flags[leg] = 1
                    # normal force: the first constraint row of the contact (elliptic cone); mj_contactForce costs
                    # 30 us
                    fn[leg] += efc_force[addr] if addr >= 0 else 0.0
                elif b in self.trunk_bodies:
                    trunk = True
                else:
                    others.append(b)
        return ContactReading(flags, fn, trunk, bool(others), tuple(sorted(set(others))))

    def slip_speed(self, j: int) -> float:
        """Horizontal speed of foot j's material point at its contact (rolling is not slip), m/s."""
        m, d = self.mj.model, self.mj.data
        b = int(self.mj.foot_body[j])
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, b, self._vel6, 0)  # at the body CoM
        (wx, wy, wz, vx, vy, _), (px, py, pz) = self._vel6.tolist(), d.xpos[b].tolist()
        cx, cy, cz = d.xipos[b].tolist()
        ax, ay, az = px - cx, py - cy, pz - cz - self.foot_radius  # CoM -> contact point
        sx, sy = vx + (wy * az - wz * ay), vy + (wz * ax - wx * az)  # v + omega x arm, horizontal
        return math.sqrt(sx * sx + sy * sy)
