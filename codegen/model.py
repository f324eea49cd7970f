"""Symbolic hybrid kinodynamic (HKD) model of paper Sec. II and IV, in CasADi SX.

Conventions (public API, see docs/conventions.md):
  x (24) = [theta(3), p(3), omega(3), v(3), y_1..y_4 (3 each)]        paper eq. (6)
  u (24) = [lambda_1..lambda_4 (3 each), uJ_1..uJ_4 (3 each)]          paper eq. (7)
  theta = (roll, pitch, yaw), R = Rz(yaw) Ry(pitch) Rx(roll) maps body to world; omega in the body frame;
  p (the body-frame origin = the SRB CoM), v, lambda and foot positions in the world frame;
  y_j = foot-sphere centre (world) while leg j is in stance, its joint angles (abad, hip, knee) while in swing.
  Leg order FR, FL, RR, RL. Contact status s in {0,1}^4 is a runtime input (see docs/conventions.md).

Every function here is built once per robot by :func:`build_functions` and is the single source of both the
generated C and the symbolic reference the tests compare against.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from .layout import CONTROL, NLEG, REFERENCE, STATE, TERMINAL_WEIGHTS, WEIGHTS
from .robot import RobotDescription

NX, NU = STATE.size, CONTROL.size
NB = STATE.feet.offset  # body state [theta, p, omega, v]
NREF, NW, NWT = REFERENCE.size, WEIGHTS.size, TERMINAL_WEIGHTS.size  # layouts in codegen/layout.py
NGRF = 5  # GRF inequality rows per leg: fz >= 0 and the 4 faces of the friction pyramid
NMODE = 2 ** NLEG  # contact modes; mode m has leg j in stance when bit j of m is set
NKEPT = 3 * NLEG  # controls a contact mode keeps: per leg its GRF in stance, its joint-velocity command in swing
QROW = NX + 4  # rows of a q_function R block: [Qux_a (24); Qu_a; 0; 0; 0] per kept control a (the runtime's layout)
GRAVITY = 9.81
MIN_LIMIT_FRACTION = 1e-3  # smallest torque or reach fraction (weights of 0 would divide by zero)
LIMB_BARRIER_DELTA = 0.01  # relaxation point of the leg-limit barrier, in its normalised rows: about 1 % of a limit

TH, POS, OM, VEL = STATE.theta.slice, STATE.position.slice, STATE.omega.slice, STATE.velocity.slice
y_slice, lam_slice, uj_slice = STATE.feet.leg, CONTROL.grf.leg, CONTROL.joint_velocity.leg


def rot_x(a):
    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))


def rot_y(a):
    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))


def rot_z(a):
    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def rot_axis(axis, a):
    """Rotation about a constant unit axis (Rodrigues); exact axes give the sparse elementary rotations."""
    ax = tuple(float(v) for v in axis)
    for fn, e in ((rot_x, (1, 0, 0)), (rot_y, (0, 1, 0)), (rot_z, (0, 0, 1))):
        if ax == e:
            return fn(a)
        if ax == tuple(-v for v in e):
            return fn(-a)
    K = ca.DM([[0, -ax[2], ax[1]], [ax[2], 0, -ax[0]], [-ax[1], ax[0], 0]])
    return ca.DM.eye(3) + ca.sin(a) * K + (1 - ca.cos(a)) * (K @ K)


def euler_to_rotation(theta):
    """World-from-body rotation for theta = (roll, pitch, yaw): R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return rot_z(theta[2]) @ rot_y(theta[1]) @ rot_x(theta[0])


def euler_rate_matrix(theta):
    """T(theta) of paper eq. (1a): theta_dot = T omega, omega in the body frame (ZYX Euler angles)."""
    r, p = theta[0], theta[1]
    sr, cr, tp, cp = ca.sin(r), ca.cos(r), ca.tan(p), ca.cos(p)
    return ca.vertcat(
        ca.horzcat(1, sr * tp, cr * tp),
        ca.horzcat(0, cr, -sr),
        ca.horzcat(0, sr / cp, cr / cp),
    )


def relaxed_log_barrier(g, delta):
    """-ln g for g > delta, else the quadratic 0.5 [((g - 2 delta)/delta)^2 - 1] - ln delta that continues it with
    the same value, slope and curvature at delta: finite and convex for every g (Hauser and Saccon's relaxation)."""
    inner = -ca.log(ca.fmax(g, delta))  # fmax keeps the unused branch finite
    outer = 0.5 * (((g - 2 * delta) / delta) ** 2 - 1) - ca.log(delta)
    return ca.if_else(g > delta, inner, outer)


def weighted(weight, cost):
    """weight * cost, and exactly 0 for a weight of 0, even where the cost overflows (0 * inf is NaN)."""
    return ca.if_else(weight > 0, weight * cost, 0)


@dataclass(frozen=True)
class HKDModel:
    """Symbolic building blocks for one robot; all CasADi SX expressions of fresh symbols."""

    robot: RobotDescription

    # ---- kinematics --------------------------------------------------------------------------------------------
    def joint_frames(self, j: int, q):
        """(Ra, Rh, Rk): the body-axes rotations of leg j's abad, thigh and shank links at joint angles q (3)."""
        leg = self.robot.legs[j]
        Ra = rot_axis(leg.abad_axis, q[0])
        Rh = Ra @ rot_axis(leg.hip_axis, q[1])
        return Ra, Rh, Rh @ rot_axis(leg.knee_axis, q[2])

    def leg_chain(self, j: int, q):
        """Foot-sphere centre relative to the abad joint, body axes, for leg j at joint angles q (3)."""
        leg = self.robot.legs[j]
        Ra, Rh, Rk = self.joint_frames(j, q)
        return Ra @ ca.DM(leg.thigh_offset) + Rh @ ca.DM(leg.knee_offset) + Rk @ ca.DM(leg.foot_offset)

    def leg_reach(self, j: int) -> float:
        """Largest distance (m) from leg j's abad joint to its foot-sphere centre: the straight knee."""
        leg = self.robot.legs[j]
        q = ca.DM([0.0, 0.0, leg.knee_straight])
        return float(ca.norm_2(ca.DM(self.leg_chain(j, q))))

    def abad_to_foot(self, j: int, x):
        """Stance foot j relative to its abad joint, world axes: y_j - p - R hip_j (3,). (The same length as the
        body-axes R^T (y_j - p) - hip_j; with R on a constant the derivatives take a sixth fewer operations.)"""
        return x[y_slice(j)] - x[POS] - euler_to_rotation(x[TH]) @ ca.DM(self.robot.hip_positions[j])

    def foot_in_body(self, j: int, q):
        return ca.DM(self.robot.hip_positions[j]) + self.leg_chain(j, q)

    def shank_rate(self, j: int, omega, q, dq):
        """Angular velocity of leg j's last link (the one that carries the foot), body axes: the trunk's omega plus
        each joint's rate about its axis as the joints before it turn it."""
        leg = self.robot.legs[j]
        Ra, Rh, _ = self.joint_frames(j, q)
        return (omega + ca.DM(leg.abad_axis) * dq[0] + Ra @ ca.DM(leg.hip_axis) * dq[1]
                + Rh @ ca.DM(leg.knee_axis) * dq[2])

    def foot_kinematics(self, j: int, theta, omega, q, dq):
        """The state estimator's leg-kinematics measurement of leg j, world axes, from the IMU (attitude theta, body
        rate omega) and the joint encoders (q, dq of the leg, 3 each): (the foot-sphere centre minus the CoM, the
        velocity of the sphere's lowest point minus the CoM's). A rolling foot's lowest point is still on the ground
        while its centre moves, so it is the point whose velocity is -v in stance."""
        R = euler_to_rotation(theta)
        foot = self.foot_in_body(j, q)
        lowest = R.T @ ca.DM([0.0, 0.0, -self.robot.foot_radius])  # centre to lowest point, body axes
        rolling = ca.cross(self.shank_rate(j, omega, q, dq), lowest)
        velocity = ca.cross(omega, foot) + ca.jacobian(foot, q) @ dq + rolling
        return R @ foot, R @ velocity

    def link_centres(self, j: int, q):
        """CoMs of what leg j's three joints move (robot.toml's link_coms), relative to its abad joint, body axes,
        at joint angles q (3): a list of three (3,) expressions."""
        leg = self.robot.legs[j]
        frames = self.joint_frames(j, q)
        joints = [ca.DM.zeros(3), frames[0] @ ca.DM(leg.thigh_offset),
                  frames[0] @ ca.DM(leg.thigh_offset) + frames[1] @ ca.DM(leg.knee_offset)]
        return [joints[i] + frames[i] @ ca.DM(leg.link_coms[i]) for i in range(3)]

    def com_offset(self, q):
        """The whole robot's CoM minus the HKD body point (where that CoM is in the standing pose), body axes (3,),
        for the twelve joint angles q: sum over the legs' links of m_i (c_i(q) - c_i(q_default)) / m. Zero for a
        robot.toml without link inertials (the body point is then the trunk point, as before they existed)."""
        legs = self.robot.legs
        if legs[0].link_masses is None:
            return ca.SX.zeros(3)
        total = ca.SX.zeros(3)
        for j, leg in enumerate(legs):
            moved = self.link_centres(j, q[3 * j: 3 * j + 3])
            standing = self.link_centres(j, ca.DM(leg.q_default))
            total += sum(leg.link_masses[i] * (moved[i] - standing[i]) for i in range(3))
        return total / self.robot.mass

    def forward_kinematics(self, j: int, theta, p, q):
        """FW_j(theta, p, q_j): world position of leg j's foot-sphere centre (paper eq. 2)."""
        return p + euler_to_rotation(theta) @ self.foot_in_body(j, q)

    # ---- continuous dynamics, paper eq. (1) --------------------------------------------------------------------
    def dynamics(self, x, u, s):
        rb = self.robot
        theta, p, om, v = x[TH], x[POS], x[OM], x[VEL]
        R = euler_to_rotation(theta)
        I = ca.DM(rb.inertia)
        moment = ca.SX.zeros(3)
        force = ca.SX.zeros(3)
        ez = ca.DM([0, 0, 1])
        ydot = []
        for j in range(NLEG):
            lam = u[lam_slice(j)]
            # The GRF acts at the contact point, the bottom of the foot sphere whose centre y_j stores.
            contact_point = x[y_slice(j)] - rb.foot_radius * ez
            moment += s[j] * ca.cross(contact_point - p, lam)
            force += s[j] * lam
            ydot.append((1 - s[j]) * u[uj_slice(j)])  # (1e) stance: fixed foothold; (1f) swing: q_dot = uJ
        thetadot = euler_rate_matrix(theta) @ om  # (1a)
        omdot = ca.solve(I, -ca.cross(om, I @ om) + R.T @ moment)  # (1c)
        vdot = ca.DM([0, 0, -GRAVITY]) + force / rb.mass  # (1d)
        return ca.vertcat(thetadot, v, omdot, vdot, *ydot)  # (1b) p_dot = v

    def step(self, x, u, s, dt):
        """Explicit Euler: x+ = x + dt f(x, u, s)."""
        return x + dt * self.dynamics(x, u, s)

    # ---- reset maps, paper eqs. (2) and (3) --------------------------------------------------------------------
    def reset(self, x, s_before, s_after):
        """Any set of legs may switch at once: touchdown y_j <- FW_j(q_j-) (2), takeoff y_j <- q_default (3)."""
        parts = [x[0:NB]]
        for j in range(NLEG):
            y = x[y_slice(j)]
            td = (1 - s_before[j]) * s_after[j]
            to = s_before[j] * (1 - s_after[j])
            fw = self.forward_kinematics(j, x[TH], x[POS], y)
            qd = ca.DM(self.robot.q_default[j])
            parts.append((1 - td - to) * y + td * fw + to * qd)
        return ca.vertcat(*parts)

    # ---- touchdown constraint, paper eq. (9) -------------------------------------------------------------------
    def touchdown_constraint(self, x, ground):
        """h_j = lowest point of foot sphere j above the ground, with y_j read as swing joint angles (4,)."""
        return ca.vertcat(*[
            self.forward_kinematics(j, x[TH], x[POS], x[y_slice(j)])[2] - self.robot.foot_radius - ground
            for j in range(NLEG)
        ])

    # ---- cost, paper eq. (10) ----------------------------------------------------------------------------------
    def running_cost(self, x, u, s, ref, w, dt):
        """dt * [ |dx_B|^2_Qb + sum_swing |dq|^2_QJ + sum_stance |d(p_f - p)|^2_Qf + sum_stance |dlambda|^2_Rl
        + sum_swing |uJ|^2_RJ + w_inactive (|lambda_swing|^2 + |uJ_stance|^2) + limb_barrier ].

        The w_inactive term is the documented cost on controls that have no effect in the current mode (the GRF of
        a swing leg, the joint-velocity command of a stance leg); it keeps Quu positive definite."""
        return dt * (self.tracking_cost(x, u, s, ref, w) + self.limb_barrier(x, u, s, ref, w))

    def running_cost_xx(self, x, u, s, ref, w, dt):
        """The solver's d2/dx2 of :meth:`running_cost`: exact but for the reach rows' Gauss-Newton curvature (the
        torque rows and the GRF barrier do not depend on x)."""
        W = WEIGHTS
        tracking = self.tracking_cost(x, u, s, ref, w)
        frac_r = ca.fmax(w[W.reach_fraction.offset], MIN_LIMIT_FRACTION)
        return dt * (ca.hessian(tracking, x)[0] + self.reach_curvature(x, s, w[W.limb_barrier.offset], frac_r))

    def tracking_cost(self, x, u, s, ref, w):
        """The bracket of :meth:`running_cost` without the limb barrier, per second."""
        W = WEIGHTS
        qb, qj, qf, rl, rj = (w[W.body.slice], w[W.joint.slice], w[W.foothold.slice], w[W.grf.slice],
                              w[W.joint_velocity.slice])
        w_in = w[W.inactive.offset]
        dxb = x[0:NB] - ref[REFERENCE.body.slice]
        c = ca.sum1(qb * dxb**2)
        for j in range(NLEG):
            y, lam, uj = x[y_slice(j)], u[lam_slice(j)], u[uj_slice(j)]
            dq = y - ref[REFERENCE.joint.leg(j)]
            dfoot = (y - x[POS]) - ref[REFERENCE.foothold.leg(j)]
            dlam = lam - ref[REFERENCE.grf.leg(j)]
            c += (1 - s[j]) * (ca.sum1(qj * dq**2) + ca.sum1(rj * uj**2) + w_in * ca.sumsqr(lam))
            c += s[j] * (ca.sum1(qf * dfoot**2) + ca.sum1(rl * dlam**2) + w_in * ca.sumsqr(uj))
        return c

    # ---- leg limits in stance ----------------------------------------------------------------------------------
    def torque_map(self, j: int, theta, q):
        """M_j = J_j(q)^T R(theta)^T (3x3): stance leg j's joint torques are tau_j = -M_j lambda_j."""
        return ca.jacobian(self.leg_chain(j, q), q).T @ euler_to_rotation(theta).T

    def limb_constraints(self, j: int, x, u, ref, w):
        """g >= 0 rows of stance leg j, normalised (4,): 1 - (tau_i / (torque_fraction tau_max_i))^2 for its three
        joints (tau = -M_j lambda_j with M_j the reference's torque map, the map at the reference's stance pose; one
        row holds both signs: -ln(1 - r^2) = -ln(1 - r) - ln(1 + r)), and 1 - |foot - abad|^2 / (reach_fraction
        reach)^2 (the foot within the leg's reach). Each row is 1 at no load and 0 at its limit, for any fraction."""
        W = WEIGHTS
        # a fraction below MIN_LIMIT_FRACTION counts as that: the rows stay finite for any weights the runtime accepts
        frac_t = ca.fmax(w[W.torque_fraction.offset], MIN_LIMIT_FRACTION)
        frac_r = ca.fmax(w[W.reach_fraction.offset], MIN_LIMIT_FRACTION)
        start = REFERENCE.torque_map.offset + 9 * j
        tau = -ca.reshape(ref[start:start + 9], 3, 3) @ u[lam_slice(j)]
        r = tau / (frac_t * ca.DM(self.robot.legs[j].tau_max))
        return ca.vertcat(1 - r ** 2, self.reach_constraint(j, x, frac_r))

    def reach_constraint(self, j: int, x, frac_r):
        """1 - |foot - abad|^2 / (frac_r reach)^2 >= 0: stance foot j within its leg's reach."""
        return 1 - ca.sumsqr(self.abad_to_foot(j, x)) / (frac_r * self.leg_reach(j)) ** 2

    def reach_curvature(self, x, s, weight, frac_r):
        """Gauss-Newton Hessian in x of the stance reach rows' barrier, weight * sum_j s_j J_d' phi_dd J_d, with
        d = abad_to_foot(j, x) and phi(d) = b(1 - |d|^2 / (frac_r reach)^2). phi is convex in d (b is convex and
        nonincreasing, its argument concave), so this is positive semidefinite at every x. The exact Hessian adds
        b'(g) times the curvature of d through the attitude, which is indefinite: in flight replans it left Quu
        indefinite at the regularisation cap (docs/measurements.md). The gradient stays exact, so the optimum does
        not move; only the Newton model does."""
        total = ca.SX.zeros(NX, NX)
        for j in range(NLEG):
            d = self.abad_to_foot(j, x)
            z = ca.SX.sym("d", 3)
            phi = relaxed_log_barrier(1 - ca.sumsqr(z) / (frac_r * self.leg_reach(j)) ** 2, LIMB_BARRIER_DELTA)
            phi_dd = ca.substitute(ca.hessian(phi, z)[0], z, d)
            jd = ca.jacobian(d, x)
            total += s[j] * (jd.T @ phi_dd @ jd)
        return weight * total

    def limb_barrier(self, x, u, s, ref, w):
        """w_limb * sum over stance legs of the relaxed log barrier of :meth:`limb_constraints` (delta =
        LIMB_BARRIER_DELTA). It keeps the plan's stance torques within the joints' limits and the stance feet
        within reach, so that a jump's take-off is one the legs can push (a weight of 0 switches it off)."""
        total = 0
        for j in range(NLEG):
            g = self.limb_constraints(j, x, u, ref, w)
            total += s[j] * sum(relaxed_log_barrier(g[i], LIMB_BARRIER_DELTA) for i in range(g.numel()))
        return weighted(w[WEIGHTS.limb_barrier.offset], total)

    def terminal_cost(self, x, s, ref, w, reach: bool = True):
        """Paper eq. (10) terminal cost: body tracking and foot regularisation, no GRF term; plus the reach rows of
        the leg-limit barrier (without it the terminal body cost pulled the last nodes beyond reach)."""
        WT = TERMINAL_WEIGHTS
        qb, qj, qf = w[WT.body.slice], w[WT.joint.slice], w[WT.foothold.slice]
        c = ca.sum1(qb * (x[0:NB] - ref[REFERENCE.body.slice]) ** 2)
        frac_r = ca.fmax(w[WT.reach_fraction.offset], MIN_LIMIT_FRACTION)
        weight = w[WT.limb_barrier.offset]
        for j in range(NLEG):
            y = x[y_slice(j)]
            c += (1 - s[j]) * ca.sum1(qj * (y - ref[REFERENCE.joint.leg(j)]) ** 2)
            c += s[j] * ca.sum1(qf * ((y - x[POS]) - ref[REFERENCE.foothold.leg(j)]) ** 2)
            if reach:
                c += s[j] * weighted(weight, relaxed_log_barrier(self.reach_constraint(j, x, frac_r),
                                                                 LIMB_BARRIER_DELTA))
        return c

    def terminal_cost_xx(self, x, s, ref, w):
        """The solver's d2/dx2 of :meth:`terminal_cost`: exact for the tracking terms, Gauss-Newton for the reach
        rows (:meth:`reach_curvature`)."""
        WT = TERMINAL_WEIGHTS
        frac_r = ca.fmax(w[WT.reach_fraction.offset], MIN_LIMIT_FRACTION)
        tracking = self.terminal_cost(x, s, ref, w, reach=False)
        return ca.hessian(tracking, x)[0] + self.reach_curvature(x, s, w[WT.limb_barrier.offset], frac_r)

    # ---- Q-function of one DDP step, paper Sec. V-A -------------------------------------------------------------
    def stage_derivatives(self, x, u, s, ref, w, dt, eps, delta):
        """What one DDP step needs of the dynamics and of the stage cost l(x, u) + dt B(u), over all 24 controls:
        (A, B, lx, lu, lxx, luu, lux), with A = dx+/dx, B = dx+/du (Gauss-Newton: no second derivatives of x+)."""
        xn = self.step(x, u, s, dt)
        A, B = ca.jacobian(xn, x), ca.jacobian(xn, u)
        l = self.running_cost(x, u, s, ref, w, dt) + dt * self.grf_barrier(u, s, eps, delta)
        lx, lu = ca.gradient(l, x), ca.gradient(l, u)
        lxx = self.running_cost_xx(x, u, s, ref, w, dt)
        return A, B, lx, lu, lxx, ca.jacobian(lu, u), ca.jacobian(lu, x)

    def q_function(self, x, u, s, ref, w, dt, eps, delta, vx, V):
        """(Qx, Qxx, Qu, Quu, Qux) of l(x, u) + dt B(u) + V'(step(x, u)) to second order with V' = (vx, V) and
        the Gauss-Newton model of the dynamics (iLQR): Qx = lx + A'vx, Qxx = lxx + A'VA, Qu = lu + B'vx,
        Quu = luu + B'VB, Qux = lux + B'VA."""
        A, B, lx, lu, lxx, luu, lux = self.stage_derivatives(x, u, s, ref, w, dt, eps, delta)
        VA = V @ A
        return lx + A.T @ vx, lxx + A.T @ VA, lu + B.T @ vx, luu + B.T @ V @ B, lux + B.T @ VA

    def grf_reference(self, s):
        """Paper eq. (4): lambda_ref_j = m g / (number of stance legs), zero for swing legs and in flight."""
        n = ca.fmax(ca.sum1(s), 1)
        return ca.vertcat(*[s[j] * ca.DM([0, 0, self.robot.mass * GRAVITY]) / n for j in range(NLEG)])

    # ---- GRF inequalities --------------------------------------------------------------------------------------
    def grf_constraints(self, u, s):
        """g(u) >= 0 per stance leg: [fz, mu fz - fx, mu fz + fx, mu fz - fy, mu fz + fy]; swing rows are 0 (20,)."""
        mu = self.robot.mu
        rows = []
        for j in range(NLEG):
            fx, fy, fz = u[3 * j], u[3 * j + 1], u[3 * j + 2]
            rows.append(s[j] * ca.vertcat(fz, mu * fz - fx, mu * fz + fx, mu * fz - fy, mu * fz + fy))
        return ca.vertcat(*rows)

    def grf_barrier_leg(self, lam, eps, delta):
        """Relaxed log barrier (quadratic extension below delta) over one stance leg's GRF rows g(lam):
        B(g) = -ln g for g > delta, else 0.5 [((g - 2 delta)/delta)^2 - 1] - ln delta; weighted by eps."""
        mu = self.robot.mu
        fx, fy, fz = lam[0], lam[1], lam[2]
        rows = (fz, mu * fz - fx, mu * fz + fx, mu * fz - fy, mu * fz + fy)
        return eps * sum(relaxed_log_barrier(gi, delta) for gi in rows)

    def grf_barrier(self, u, s, eps, delta):
        """The barrier of every stance leg: sum_j s_j grf_barrier_leg(lambda_j)."""
        return sum(s[j] * self.grf_barrier_leg(u[lam_slice(j)], eps, delta) for j in range(NLEG))


def _dense(e):
    return ca.densify(e)


def _sparse(e):
    """Matrix outputs keep CasADi's structural sparsity: the generated code then writes only the nonzeros (A has
    98 of 576, lux none), which the runtime scatters into blocks that are zero elsewhere."""
    return ca.sparsify(e)


def mode_status(mode: int) -> list[float]:
    """Contact status s of mode number ``mode``: leg j in stance when bit j is set (the runtime's numbering)."""
    return [float((mode >> j) & 1) for j in range(NLEG)]


def mode_bits(mode: int) -> str:
    """<s_FR s_FL s_RR s_RL>, e.g. 1001 for the trot pair FR + RL in stance."""
    return "".join(str(int(b)) for b in mode_status(mode))


def kept_controls(mode: int) -> list[int]:
    """The controls a mode can use, in the runtime's order: per leg, its GRF in stance or its joint-velocity
    command in swing (3 each, 12 in all)."""
    sm = mode_status(mode)
    return [(lam_slice(j) if sm[j] else uj_slice(j)).start + i for j in range(NLEG) for i in range(3)]


def q_function_name(mode: int) -> str:
    return "q_function_" + mode_bits(mode)


def stage_name(mode: int) -> str:
    return "stage_" + mode_bits(mode)


def build_functions(robot: RobotDescription) -> dict[str, ca.Function]:
    """All CasADi functions that are emitted as C, named without the robot prefix.

    Vector outputs are dense. Matrix outputs of the solver's derivatives are sparse (CasADi's compressed-column
    nonzeros, pattern from ``sparsity_out``); densified they are column-major, e.g. A (24x24) with
    A[i + 24 j] = dx+_i/dx_j. ``grf_barrier_leg`` is one stance leg's barrier, which the runtime calls for stance
    legs only. ``q_function_<mode>`` (16) give the backward sweep's Q-function of one step in the runtime's layout:
    Qx, Qxx (24x24), R (QROW x 12: column a = [Qux_a; Qu_a; 0]) and Quu (12x12) over the mode's kept controls; they
    are the reference of the emitted kernels (codegen/q_kernel.py). ``stage_<mode>`` (16) are one rollout step: x+
    and the stage cost, values only."""
    m = HKDModel(robot)
    SX = ca.SX
    x, u, s = SX.sym("x", NX), SX.sym("u", NU), SX.sym("s", NLEG)
    s_before, s_after = SX.sym("s_before", NLEG), SX.sym("s_after", NLEG)
    dt, ground = SX.sym("dt"), SX.sym("ground")
    ref, w, wt = SX.sym("ref", NREF), SX.sym("w", NW), SX.sym("w_terminal", NWT)
    q, hw = SX.sym("q", 12), SX.sym("h_weight", NLEG)
    eps, delta = SX.sym("eps"), SX.sym("delta")
    opts = dict(cse=True)
    F: dict[str, ca.Function] = {}

    xn = m.step(x, u, s, dt)
    F["step"] = ca.Function("step", [x, u, s, dt], [xn], ["x", "u", "s", "dt"], ["x_next"], opts)
    F["step_derivatives"] = ca.Function(
        "step_derivatives", [x, u, s, dt], [xn, _sparse(ca.jacobian(xn, x)), _sparse(ca.jacobian(xn, u))],
        ["x", "u", "s", "dt"], ["x_next", "A", "B"], opts)

    xp = m.reset(x, s_before, s_after)
    F["reset_map"] = ca.Function(
        "reset_map", [x, s_before, s_after], [xp, _sparse(ca.jacobian(xp, x))],
        ["x", "s_before", "s_after"], ["x_plus", "P"], opts)

    h = m.touchdown_constraint(x, ground)
    F["touchdown_constraint"] = ca.Function(
        "touchdown_constraint", [x, ground], [h, _sparse(ca.jacobian(h, x))], ["x", "ground"], ["h", "h_x"], opts)
    hsum = ca.dot(hw, h)
    F["touchdown_hessian"] = ca.Function(
        "touchdown_hessian", [x, hw], [_sparse(ca.hessian(hsum, x)[0])], ["x", "weight"], ["h_xx"], opts)

    lr = m.running_cost(x, u, s, ref, w, dt)
    lx, lu = ca.gradient(lr, x), ca.gradient(lr, u)
    F["running_cost"] = ca.Function(
        "running_cost", [x, u, s, ref, w, dt],
        [lr, _dense(lx), _dense(lu), _sparse(m.running_cost_xx(x, u, s, ref, w, dt)), _sparse(ca.jacobian(lu, u)),
         _sparse(ca.jacobian(lu, x))],
        ["x", "u", "s", "ref", "w", "dt"], ["l", "lx", "lu", "lxx", "luu", "lux"], opts)
    lt = m.terminal_cost(x, s, ref, wt)
    ltx = ca.gradient(lt, x)
    F["terminal_cost"] = ca.Function(
        "terminal_cost", [x, s, ref, wt], [lt, _dense(ltx), _sparse(m.terminal_cost_xx(x, s, ref, wt))],
        ["x", "s", "ref", "w"], ["l", "lx", "lxx"], opts)

    g = m.grf_constraints(u, s)
    F["grf_constraints"] = ca.Function(
        "grf_constraints", [u, s], [g, _dense(ca.jacobian(g, u))], ["u", "s"], ["g", "g_u"], opts)
    b = m.grf_barrier(u, s, eps, delta)
    bu = ca.gradient(b, u)
    F["grf_barrier"] = ca.Function(
        "grf_barrier", [u, s, eps, delta], [b, _dense(bu), _sparse(ca.jacobian(bu, u))],
        ["u", "s", "eps", "delta"], ["b", "bu", "buu"], opts)
    lam = SX.sym("lambda", 3)
    bl = m.grf_barrier_leg(lam, eps, delta)
    blam = ca.gradient(bl, lam)
    F["grf_barrier_leg"] = ca.Function(
        "grf_barrier_leg", [lam, eps, delta], [bl, _dense(blam), _sparse(ca.jacobian(blam, lam))],
        ["lambda", "eps", "delta"], ["b", "b_lambda", "b_lambda_lambda"], opts)
    lg = ca.vertcat(*[s[j] * m.limb_constraints(j, x, u, ref, w) for j in range(NLEG)])
    F["limb_constraints"] = ca.Function(
        "limb_constraints", [x, u, s, ref, w], [lg], ["x", "u", "s", "ref", "w"], ["g"], opts)
    theta = SX.sym("theta", 3)
    tmap = ca.vertcat(*[ca.vec(m.torque_map(j, theta, q[3 * j: 3 * j + 3])) for j in range(NLEG)])
    F["stance_torque_map"] = ca.Function(
        "stance_torque_map", [theta, q], [tmap], ["theta", "q"], ["torque_map"], opts)
    F["grf_reference"] = ca.Function("grf_reference", [s], [m.grf_reference(s)], ["s"], ["lambda_ref"], opts)

    base = SX.sym("base", 6)  # [theta, p]
    feet = ca.vertcat(*[m.forward_kinematics(j, base[0:3], base[3:6], q[3 * j: 3 * j + 3]) for j in range(NLEG)])
    F["foot_positions"] = ca.Function("foot_positions", [base, q], [feet], ["base", "q"], ["p_feet"], opts)
    chain = ca.vertcat(*[m.leg_chain(j, q[3 * j: 3 * j + 3]) for j in range(NLEG)])
    J = ca.horzcat(*[ca.jacobian(chain[3 * j: 3 * j + 3], q[3 * j: 3 * j + 3]) for j in range(NLEG)])
    F["leg_kinematics"] = ca.Function(
        "leg_kinematics", [q], [chain, _dense(J)], ["q"], ["p_hip", "J"], opts)
    omega, dq = SX.sym("omega", 3), SX.sym("dq", 12)
    measured = [m.foot_kinematics(j, theta, omega, q[3 * j: 3 * j + 3], dq[3 * j: 3 * j + 3]) for j in range(NLEG)]
    F["foot_kinematics"] = ca.Function(
        "foot_kinematics", [theta, omega, q, dq], [ca.vertcat(*[a for a, _ in measured]),
                                                   ca.vertcat(*[b for _, b in measured])],
        ["theta", "omega", "q", "dq"], ["foot_position", "foot_velocity"], opts)

    com = m.com_offset(q)
    F["com_offset"] = ca.Function("com_offset", [q], [_dense(com), _dense(ca.jacobian(com, q))], ["q"],
                                  ["c", "c_q"], opts)

    # One Q-function per contact mode (the mode fixed at generation: the s products vanish and the code is about 3x
    # faster than with a runtime s; see bench/q_study.py), over the mode's kept controls in the runtime's order:
    # per leg, its GRF in stance or its joint-velocity command in swing.
    vx, Vin = SX.sym("vx", NX), SX.sym("vxx", NX, NX)
    V = ca.tril2symm(ca.tril(Vin))  # only the lower triangle of vxx is read

    def sym(e):  # symmetric from the lower triangle: each pair computed once
        return _dense(ca.tril2symm(ca.tril(e)))

    for mode in range(NMODE):
        kept = kept_controls(mode)
        Qx, Qxx, Qu, Quu, Qux = m.q_function(x, u, ca.DM(mode_status(mode)), ref, w, dt, eps, delta, vx, V)
        R = ca.vertcat(Qux[kept, :].T, Qu[kept].T, ca.DM.zeros(QROW - NX - 1, NKEPT))
        F[q_function_name(mode)] = ca.Function(
            q_function_name(mode), [x, u, ref, w, dt, eps, delta, vx, Vin],
            [_dense(Qx), sym(Qxx), _dense(R), sym(Quu[kept, kept])],
            ["x", "u", "ref", "w", "dt", "eps", "delta", "vx", "vxx"], ["Qx", "Qxx", "R", "Quu"], opts)
    # One rollout step per contact mode: x+ and the stage cost (running cost + dt * barrier), values only.
    for mode in range(NMODE):
        sm = ca.DM(mode_status(mode))
        F[stage_name(mode)] = ca.Function(
            stage_name(mode), [x, u, ref, w, dt, eps, delta],
            [m.step(x, u, sm, dt), m.running_cost(x, u, sm, ref, w, dt) + dt * m.grf_barrier(u, sm, eps, delta)],
            ["x", "u", "ref", "w", "dt", "eps", "delta"], ["x_next", "l"], opts)
    return F
