"""Jumps as physics: the ballistics of a flight segment, the motion file's jump fields, the push-flight-landing
reference, and the motion clock that re-times a flight from the measured state and the sensed touchdown."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from codegen.robot import load_robot
from hkd.abi import GRAVITY
from hkd.model import CompiledModel
from sim.ballistics import TOUCHDOWN_OFFSET, apex_height, flight_time, remaining_flight_time, takeoff_velocity
from sim.closed_loop import SimOptions, run
from sim.config import load_config
from sim.controller import Measurement
from sim.controller_c import make_controller
from sim.gaits import Motion, MotionFileError, Segment, gait_composer, load_motion
from sim.jump_check import absorbing_touchdowns, landing_capacity
from sim.hkd_mpc import HKDMPC
from sim.jumps import DIP_FALL_FRACTION, jump_accelerations, jump_profile, lowest_offset
from sim.legs import MAX_REACH, REACH_SPEED, TOUCHDOWN_MATCH_TIME, LegController, landing_pose, touchdown_match
from sim.reference import ReferenceGenerator
from sim.rotations import euler_to_rotation
from sim.touchdown import MAX_EARLY_TAKEOFF, MAX_LATE, MotionClock

DT = 0.002


def _jump(flight: dict, push_height: float = 0.05):
    return gait_composer([{"gait": "stand", "duration": 0.3, "height_offset": -0.05},
                          {"gait": "jump", "duration": 0.3, "height_offset": push_height},
                          {"gait": "flight", **flight},
                          {"gait": "jump", "duration": 0.3},
                          {"gait": "stand", "duration": 0.5}])


def test_ballistics_round_trip():
    for apex, h_to in ((0.27, 0.07), (0.1, 0.0), (0.5, 0.1)):
        T = flight_time(apex, h_to)
        v0 = takeoff_velocity(T, h_to)
        # the free fall from (h_to, v0) peaks at the apex and comes down to the touchdown height after T
        assert apex_height(T, h_to) == pytest.approx(apex, abs=1e-12)
        assert h_to + v0 ** 2 / (2 * GRAVITY) == pytest.approx(apex, abs=1e-12)
        assert h_to + v0 * T - 0.5 * GRAVITY * T ** 2 == pytest.approx(TOUCHDOWN_OFFSET, abs=1e-12)
        assert remaining_flight_time(h_to, v0, TOUCHDOWN_OFFSET) == pytest.approx(T, abs=1e-12)


def test_flight_fields_resolve_by_ballistics():
    m = _jump({"apex": 0.25, "distance": 0.6})
    f = m.segments[2]
    assert f.duration == pytest.approx(flight_time(0.25, 0.05))
    assert f.vx == pytest.approx(0.6 / f.duration)
    assert f.height_offset == 0.05  # the take-off height
    g = _jump({"duration": 0.3}).segments[2]
    assert g.apex == pytest.approx(apex_height(0.3, 0.05)) and g.distance == 0.0
    # Segment objects compose too: a motion's own (resolved) segments give it again, an unresolved flight resolves
    assert gait_composer(list(m.segments)).segments == m.segments
    plain = gait_composer([Segment("jump", 0.3, height_offset=0.05), Segment("flight", 0.3)]).segments[1]
    assert plain.apex == pytest.approx(apex_height(0.3, 0.05))
    # the shipped motions state their intent: the leap asks 0.27 m over standing and 0.6 m far
    leap = next(s for s in load_motion("leap").segments if s.gait == "flight")
    assert (leap.apex, leap.distance) == (0.27, 0.6)


@pytest.mark.parametrize("segments,message", [
    ([{"gait": "stand", "duration": 0.3}, {"gait": "flight", "apex": 0.2, "duration": 0.3}], "not both"),
    ([{"gait": "jump", "duration": 0.3, "vx": 1.0}, {"gait": "flight", "apex": 0.2}], "ramps to the flight's"),
    ([{"gait": "jump", "duration": 0.3}, {"gait": "flight", "apex": 0.2, "height_offset": 0.1}], "ballistic"),
    ([{"gait": "flight", "apex": 0.2}], "segment before it"),
    ([{"gait": "jump", "duration": 0.3, "height_offset": 0.1}, {"gait": "flight", "apex": 0.05}], "above"),
    ([{"gait": "jump", "duration": 0.3, "height_offset": 0.1}, {"gait": "flight", "duration": 0.05}], "a drop"),
    ([{"gait": "jump", "duration": 0.3}, {"gait": "flight", "apex": 0.2, "distance": 1, "vx": 2}], "'distance'"),
    ([{"gait": "trot", "duration": 0.3, "apex": 0.2}], "belongs to a flight"),
    ([{"gait": "jump", "duration": 0.3}, {"gait": "flight"}], "'apex'"),
])
def test_bad_jump_fields_name_the_problem(segments, message):
    with pytest.raises(MotionFileError, match=message):
        gait_composer(segments, source="jump.toml")


def test_profile_pushes_to_the_takeoff_velocity_and_lands_gently():
    robot = load_robot("a1")
    m = _jump({"apex": 0.25, "distance": 0.6})
    f = m.segments[2]
    dt = 0.01
    t = np.arange(0.0, m.duration, dt)
    _, seg = m.indices(0.0, len(t), dt)
    cmd = m.commands()[seg]
    lowest = lowest_offset(robot.standing_com_height)
    dz, vz, vx, jumping = jump_profile(m, t, seg, cmd[:, 3], cmd[:, 0], lowest, dt)
    v0 = takeoff_velocity(f.duration, f.height_offset)
    takeoff = int(round(m.starts[2] / dt))
    assert vz[takeoff - 1] == pytest.approx(v0) and dz[takeoff] == pytest.approx(f.height_offset)
    assert vx[takeoff - 1] == pytest.approx(f.vx)
    assert lowest - 1e-9 <= dz.min() < lowest + 1e-3  # the landing's lowest point, no lower
    assert jumping[takeoff - 5: takeoff + 5].all() and not jumping[: int(0.3 / dt)].any()
    # the GRF reference's acceleration integrates to the velocity reference over each step (explicit Euler)
    az, ax = jump_accelerations(m, t, seg, cmd[:, 3], cmd[:, 0], lowest, dt)
    k = np.arange(int(0.3 / dt), takeoff - 1)
    np.testing.assert_allclose(vz[k] + dt * az[k], vz[k + 1], atol=1e-9)


def test_a_landing_rises_no_faster_than_the_legs_hold():
    """Solo12's run_jump_run_low: its 0.15 s landing segment leaves the rise 0.08 s, a smoothstep at 24 m/s^2 where
    the legs hold 19 m/s^2 above g at the lowest height. The rise stops short at that acceleration; A1's (20 m/s^2
    against 37) is unchanged, bit for bit."""
    fraction = load_config().torque_fraction
    for name, binds in (("solo12", True), ("a1", False)):
        robot = load_robot(name)
        m = absorbing_touchdowns(robot, load_motion("run_jump_run_low"), fraction)
        i = next(k for k, s in enumerate(m.segments) if s.gait == "flight")
        limit = m.segments[i].landing_acceleration
        assert limit == pytest.approx(landing_capacity(robot, fraction) / robot.mass - GRAVITY)
        unlimited = Motion(name=m.name, segments=tuple(replace(s, landing_acceleration=0.0) if k == i else s
                                                        for k, s in enumerate(m.segments)))
        dt = 1e-3
        t = np.arange(m.starts[i + 1], m.starts[i + 2] - 1e-9, dt)  # the landing segment
        seg = np.full(len(t), i + 1)
        lowest = lowest_offset(robot.standing_com_height)
        (dz, vz, _, _), (dz0, vz0, _, _) = (jump_profile(mo, t, seg, np.zeros(len(t)), np.zeros(len(t)), lowest)
                                            for mo in (m, unlimited))
        rising = np.diff(vz) / dt  # the rise's acceleration (the braking before it decelerates, also upwards)
        rising0 = np.diff(vz0) / dt
        stop = int(np.argmax(vz >= 0.0))
        assert (rising[stop:].max() <= limit * 1.001) and ((rising0[stop:].max() > limit) == binds)
        assert np.array_equal(dz, dz0) != binds and dz[-1] <= dz0[-1] + 1e-12


@pytest.mark.parametrize("robot_name,push,apex", [("a1", 0.3, 0.27), ("a1", 0.3, 0.22), ("mini_cheetah", 0.25, 0.12),
                                                  ("mini_cheetah", 0.25, 0.15), ("a1", 0.15, 0.3)])
def test_a_push_from_a_run_dips_no_faster_than_half_of_g(robot_name, push, apex):
    """A push from the running height dips before its stroke, but never falls faster than DIP_FALL_FRACTION g, so
    the plan keeps every stance foot loaded. The Mini Cheetah's run-jump-run push asked 4 g down (9 g at apex
    -20 %); the plan gave the feet no force, and the limp legs drifted off the ground before the stroke."""
    robot = load_robot(robot_name)
    m = gait_composer([{"gait": "bound", "duration": 1.0, "vx": 1.2}, {"gait": "jump", "duration": push,
                       "height_offset": 0.06}, {"gait": "flight", "apex": apex, "distance": 0.5},
                       {"gait": "jump", "duration": 0.2}])
    dt = 0.001
    t = np.arange(m.starts[1], m.starts[2], dt)
    _, seg = m.indices(t[0], len(t), dt)
    cmd = m.commands()[seg]
    lowest = lowest_offset(robot.standing_com_height)
    dz, vz, _, _ = jump_profile(m, t, seg, cmd[:, 3], cmd[:, 0], lowest, 0.01)
    accel = np.diff(vz) / dt
    assert accel.min() >= -DIP_FALL_FRACTION * GRAVITY - 1e-6
    assert dz.min() < -1e-3  # it still dips: the stroke from the low point is the longer, gentler one
    assert dz.min() >= lowest - 1e-9
    v0 = takeoff_velocity(m.segments[2].duration, 0.06)
    assert vz[-5] == pytest.approx(v0) and dz[-1] == pytest.approx(0.06, abs=2 * v0 * dt)  # takes off as asked


def _ballistic(t_takeoff: float, z0: float, v0: float, t: float) -> np.ndarray:
    body = np.zeros(12)
    tau = t - t_takeoff
    body[5], body[11] = z0 + v0 * tau - 0.5 * GRAVITY * tau ** 2, v0 - GRAVITY * tau
    return body


@pytest.mark.parametrize("speed_factor", [0.9, 1.1])
def test_flight_end_follows_the_measured_state(speed_factor):
    """A take-off slower (faster) than planned lands earlier (later): the clock ends the scheduled flight within a
    tick of the real time the CoM comes down to the touchdown height."""
    robot = load_robot("a1")
    m = _jump({"duration": 0.3})
    clock = MotionClock(m, robot)
    f, start = m.segments[2], m.starts[2]
    h0 = robot.standing_com_height
    z0, v0 = h0 + f.height_offset, speed_factor * takeoff_velocity(f.duration, f.height_offset)
    t_land = start + remaining_flight_time(z0, v0, h0 + TOUCHDOWN_OFFSET)
    t = DT
    while t < t_land - DT / 2:
        body = _ballistic(start, z0, v0, t) if t >= start else np.zeros(12)
        clock.update(t, DT, body, np.zeros(4) if t > start else np.ones(4))
        t += DT
    end = start + f.duration
    assert abs(clock.time - end) < 2 * DT, (clock.time, end, t_land)
    assert abs(t_land - end) > 0.01  # the schedule alone would have been wrong by more than 5 ticks


def test_early_touchdown_starts_the_landing():
    robot = load_robot("a1")
    m = _jump({"duration": 0.3})
    clock = MotionClock(m, robot, time=m.starts[2] + 0.2)
    falling = np.zeros(12)
    falling[5], falling[11] = 0.4, -1.0
    t_motion = clock.update(1.0, DT, falling, np.array([1, 0, 0, 0]))
    assert t_motion >= m.starts[3] and clock.events[-1][1] == "early touchdown"
    assert m.contact(t_motion + 1e-9).all()


def test_touchdown_at_takeoff_is_not_a_landing():
    robot = load_robot("a1")
    m = _jump({"duration": 0.3})
    clock = MotionClock(m, robot, time=m.starts[2] + 0.004)
    rising = np.zeros(12)
    rising[5], rising[11] = 0.3, 1.2
    t_motion = clock.update(1.0, DT, rising, np.ones(4))  # the feet still touch as the legs lift
    assert t_motion < m.starts[3] and not clock.events


def test_late_touchdown_holds_the_landing_at_most_max_late():
    robot = load_robot("a1")
    m = _jump({"duration": 0.3})
    clock = MotionClock(m, robot, time=m.starts[3] - DT / 2)
    falling = np.zeros(12)
    falling[5], falling[11] = 0.3, -1.5
    held = 0
    for k in range(200):
        before = clock.time
        clock.update(1.0 + k * DT, DT, falling, np.zeros(4))
        held += clock.time - before < DT / 2
    assert clock.events[0][1] == "late touchdown"
    assert held == pytest.approx(MAX_LATE / DT, abs=2)
    assert clock.time > m.starts[3] + 0.1  # and then the motion goes on


def _push_end_clocks(robot, m, feet_off_before: float, loaded: bool = True):
    """The Python and the C clock driven through the jump's push with the body at rest and every foot loaded (or
    none), to ``feet_off_before`` s before the flight's start: (Python clock, C controller, real time)."""
    c = make_controller(robot, load_config().scaled_for(robot), m)
    clock = MotionClock(m, robot)
    resting, t = np.zeros(12), 0.0
    resting[5] = robot.standing_com_height
    touching = np.full(4, int(loaded))
    while clock.time < m.starts[2] - feet_off_before - DT / 2:
        t += DT
        clock.update(t, DT, resting, touching)
        c.clock_update(DT, resting, touching)
    return clock, c, t


@pytest.mark.parametrize("before", [0.012, MAX_EARLY_TAKEOFF])  # the update's tick then ends 0.048 s before
def test_early_take_off_starts_the_flight(before):
    """The push's feet all off the ground while the CoM rises, within MAX_EARLY_TAKEOFF of the flight: the motion
    time jumps to the flight's start, so the legs swing (they went on pushing into the air, A1's trunk then pitched
    at up to 1.65 rad/s before its flight); the C clock does the same."""
    robot = load_robot("a1")
    m = _jump({"duration": 0.3})
    clock, c, t = _push_end_clocks(robot, m, before)
    rising = np.zeros(12)
    rising[5], rising[11] = 0.32, 1.5
    t_motion = clock.update(t + DT, DT, rising, np.zeros(4))
    c_time, c_event, c_shift = c.clock_update(DT, rising, np.zeros(4, dtype=int))
    assert clock.events[-1][1] == "early take-off" and m.index(t_motion) == 2
    assert t_motion == pytest.approx(m.starts[2], abs=1e-5) and not m.contact(t_motion + 1e-9).any()
    assert (c_time, c_event) == pytest.approx((t_motion, 3), abs=1e-12)
    assert c_shift == pytest.approx(clock.events[-1][2], abs=1e-12)


@pytest.mark.parametrize("case", ["too early", "a foot loaded", "not rising", "never loaded"])
def test_no_early_take_off_without_a_take_off(case):
    """A foot still loaded, a CoM that does not rise, feet off a tick before the push's last MAX_EARLY_TAKEOFF, or a
    push whose feet never bore load (a bounce off a landing) leave the clock on the schedule, in Python and in C."""
    robot = load_robot("a1")
    m = _jump({"duration": 0.3})
    before = MAX_EARLY_TAKEOFF + 2 * DT if case == "too early" else 0.012  # "too early": the tick ends 0.052 s before
    clock, c, t = _push_end_clocks(robot, m, before, loaded=case != "never loaded")
    body = np.zeros(12)
    body[5], body[11] = 0.32, (0.0 if case == "not rising" else 1.5)
    touching = np.array([0, 0, 1, 0]) if case == "a foot loaded" else np.zeros(4, dtype=int)
    time_before = clock.time
    t_motion = clock.update(t + DT, DT, body, touching)
    c_time, c_event, _ = c.clock_update(DT, body, touching)
    assert t_motion == pytest.approx(time_before + DT) and not clock.events
    assert (c_time, c_event) == pytest.approx((t_motion, 0), abs=1e-12)


@pytest.mark.parametrize("switch", ["lift-off", "touchdown"])
def test_the_hkd_state_follows_the_horizons_first_step(switch):
    """A re-timed clock puts a replan anywhere in a gait's period. When a leg switches within half a step of it, the
    horizon's first step (sampled mid-step) already has the new contact, and x's y_j must be what the solver reads
    it as: the joints of a leg that lifts off, the foot of one that lands. Built from the contact at t, y_j handed
    the solver a lifting foot's world position as joint angles, and a Mini Cheetah landing planned a roll."""
    robot = load_robot("mini_cheetah")
    cfg = load_config().scaled_for(robot)
    motion = load_motion("bound")
    model = CompiledModel(robot.name)
    ctrl = HKDMPC(robot.name, cfg, ReferenceGenerator(robot, motion, model, N=cfg.N, dt=cfg.dt))
    # the first instant after the stand at which some leg switches, and a replan 0.3 dt before it
    times = np.arange(0.0, motion.duration, 1e-4)
    flags = np.array([motion.contact(t + 1e-9) for t in times])
    k = next(i for i in range(1, len(times)) if (flags[i] != flags[i - 1]).any()
             and (flags[i] < flags[i - 1] if switch == "lift-off" else flags[i] > flags[i - 1]).any())
    t = times[k] - 0.3 * cfg.dt
    now, first = motion.contact(t + 1e-9), ctrl.first_step_contact(t)
    legs = np.nonzero(now != first)[0]
    assert legs.size and (first[legs] == (switch == "touchdown")).all()
    q = np.tile(robot.q_default.reshape(4, 3)[0], 4) + 0.01 * np.arange(12)
    feet = robot.hip_positions + np.array([0.0, 0.0, -robot.standing_com_height])
    m = Measurement(t=t, body=np.zeros(12), R=np.eye(3), feet=feet, q=q, dq=np.zeros(12), contact=now,
                    touching=now)
    x = ctrl.model_state(m)
    for j in range(4):
        expected = feet[j] if first[j] else q[3 * j:3 * j + 3]
        assert np.array_equal(x[12 + 3 * j:15 + 3 * j], expected), (j, now, first)


def _leg_controller(robot_name: str):
    robot = load_robot(robot_name)
    cfg = load_config().scaled_for(robot)
    return robot, LegController(robot, CompiledModel(robot.name), cfg)


def _measure(robot, t: float, contact) -> Measurement:
    q = robot.q_default.reshape(-1).copy()
    body = np.zeros(12)
    body[5], body[11] = robot.standing_com_height, 1.5  # rising at a take-off speed
    feet = robot.hip_positions + np.array([0.0, 0.0, -robot.standing_com_height])
    contact = np.asarray(contact)
    return Measurement(t=t, body=body, R=np.eye(3), feet=feet, q=q, dq=np.zeros(12), contact=contact,
                       touching=contact)


def test_a_jump_take_off_swings_the_feet_with_the_body():
    """All four legs lifting at once is a jump's take-off: each foot starts where it was relative to its abad joint,
    at rest relative to the body (a world-fixed start held the feet on the ground while the body rose), and ends in
    the landing pose under the body at the flight's touchdown height. Two legs lifting (a trot) keep the Bezier."""
    robot, legs = _leg_controller("a1")
    targets, times = robot.hip_positions + np.array([0.1, 0.0, 0.0]), np.full(4, 0.3)
    targets[:, 2] = robot.foot_radius
    lam = np.tile([0.0, 0.0, robot.mass * GRAVITY / 4], 4)
    legs.torques(_measure(robot, 0.0, [1, 1, 1, 1]), lam, targets, times)
    m = _measure(robot, 0.002, [0, 0, 0, 0])
    legs.torques(m, np.zeros(12), targets, times)
    rel, _ = legs.leg_kinematics(m.q)
    for j in range(4):
        sw = legs.swing[j]
        assert sw.jump
        r0, v0 = legs.swing_path(j, sw.t_lift, m.R, m.body)
        assert np.allclose(r0, rel[j]) and np.allclose(v0, 0.0)
        r1, v1 = legs.swing_path(j, sw.t_lift + sw.duration, m.R, m.body)
        land = landing_pose(robot, robot.hip_positions[j], m.R, m.body, targets[j], 0.0)
        assert np.allclose(r1, land) and np.allclose(v1, 0.0)
        assert land[2] == pytest.approx(robot.foot_radius - robot.standing_com_height - TOUCHDOWN_OFFSET
                                        - robot.hip_positions[j][2])
    _, trot = _leg_controller("a1")
    trot.torques(_measure(robot, 0.0, [1, 1, 1, 1]), lam, targets, times)
    trot.torques(_measure(robot, 0.002, [0, 1, 1, 0]), lam, targets, times)
    assert not trot.swing[0].jump and not trot.swing[3].jump


@pytest.mark.parametrize("robot", ["a1", "mini_cheetah"])
def test_jump_feet_leave_the_ground_at_the_scheduled_take_off(robot):
    """In the closed loop the feet come off within 10 ms of the schedule's take-off (on 2026-12-20 before the
    body-frame flight swing and the stiffer contact: 18 ms on A1, 28 ms on the Mini Cheetah; feet that leave before
    it start the flight, sim/touchdown.py) and each flight of continuous jumping lasts within 0.03 s of what it asks,
    issue 16's target (met since the whole robot's CoM is the HKD body point, 2026-12-23: 0.028 s short at most,
    on the Mini Cheetah; 0.042 s on the trunk point, 0.1 s before 2026-12-20)."""
    r = run(SimOptions(robot=robot, motion="continuous_jumping", seed=0))
    assert not r.metrics["fell"]
    air_plan, air = ~r.contact_plan.any(axis=1), ~r.contact_actual.any(axis=1)
    starts = np.nonzero(air_plan[1:] & ~air_plan[:-1])[0] + 1
    assert len(starts) == 5
    for k in starts:
        lift = k + int(np.argmax(air[k:]))
        assert r.t[lift] - r.t[k] <= 0.01 + 1e-9, (r.t[k], r.t[lift])
    asked = [s.duration for s in load_motion("continuous_jumping").segments if s.gait == "flight"]
    flights = [f["flight_time"] for f in r.metrics["flights"]]
    assert len(flights) == len(asked)
    assert np.max(np.abs(np.array(flights) - asked)) <= 0.03, (flights, asked)


def test_an_early_touchdown_holds_the_foot_where_it_met_the_ground():
    """A trot's swing foot that bears load in the second half of its swing stays at that world point until its
    stance begins: the desired foot moves relative to the body at -v - omega x r, at rest in the world. (It went on
    along the Bezier, or held its joints in a gait's flight phase, and scuffed forward over the ground: A1's bound
    touches down 18-28 ms early, and ran 14 % under its command.) A jump's early landing still holds its joints."""
    robot, legs = _leg_controller("a1")
    targets, times = robot.hip_positions + np.array([0.1, 0.0, 0.0]), np.full(4, 0.3)
    targets[:, 2] = robot.foot_radius
    lam = np.tile([0.0, 0.0, robot.mass * GRAVITY / 4], 4)
    legs.torques(_measure(robot, 0.0, [1, 1, 1, 1]), lam, targets, times)
    legs.torques(_measure(robot, 0.002, [0, 1, 1, 0]), lam, targets, times)  # FR and RL lift off
    m = _measure(robot, 0.2, [0, 1, 1, 0])
    m.body[0:3], m.body[6:9], m.body[9:12] = (0.05, -0.15, 0.3), (0.4, 0.5, -0.2), (1.0, 0.1, -0.2)  # turned, moving
    # FR is on the ground at 2/3 of its swing; RL is not
    m = replace(m, R=euler_to_rotation(m.body[0:3]), touching=np.array([1, 1, 1, 0]),
                feet=m.feet + np.array([0.05, 0.0, 0.0]))
    legs.torques(m, lam, targets, times)
    held, free = legs.swing[0], legs.swing[3]
    assert held.held and not held.landed and np.allclose(held.p_hold, m.feet[0]) and not free.held
    r, v = legs.swing_path(0, m.t, m.R, m.body)
    r_body = r + robot.hip_positions[0]  # from the body point, body axes
    np.testing.assert_allclose(m.body[3:6] + m.R @ r_body, m.feet[0], atol=1e-12)  # where it met the ground
    omega_world = m.R @ m.body[6:9]  # the body rate is in body axes
    foot_velocity = m.body[9:12] + np.cross(omega_world, m.R @ r_body) + m.R @ v
    np.testing.assert_allclose(foot_velocity, 0.0, atol=1e-12)  # at rest in the world
    r_free, _ = legs.swing_path(3, m.t, m.R, m.body)
    assert not np.allclose(m.body[3:6] + m.R @ (r_free + robot.hip_positions[3]), m.feet[3])  # on its Bezier
    # a jump's early landing (no leg in stance) holds the joints instead
    _, jump = _leg_controller("a1")
    jump.torques(_measure(robot, 0.0, [1, 1, 1, 1]), lam, targets, times)
    jump.torques(_measure(robot, 0.002, [0, 0, 0, 0]), lam, targets, times)
    late = replace(_measure(robot, 0.2, [0, 0, 0, 0]), touching=np.array([1, 0, 0, 0]))
    jump.torques(late, lam, targets, times)
    assert jump.swing[0].landed and not jump.swing[0].held


def test_a_jumps_foot_comes_to_rest_in_the_world_as_it_touches_down():
    """touchdown_match: over the flight's last TOUCHDOWN_MATCH_TIME the foot's offset e(u) from the landing pose
    grows from 0 and returns to 0 at the touchdown, where its rate cancels the body's ballistic velocity: the foot
    touches down at rest in the world (it struck the ground at the body's 2.2 m/s). Zero before; never more than
    0.15 v T beyond the landing pose."""
    R = euler_to_rotation(np.array([0.05, -0.2, 0.1]))
    body = np.zeros(12)
    body[9:12] = (2.4, 0.1, -1.9)
    T = TOUCHDOWN_MATCH_TIME
    for left in (T, T + 0.01, 0.0, -0.01):
        e, de = touchdown_match(R, body, left)
        assert not e.any() and not de.any()
    v_td = body[9:12] - np.array([0.0, 0.0, GRAVITY * 1e-9])
    e, de = touchdown_match(R, body, 1e-9)
    np.testing.assert_allclose(e, 0.0, atol=1e-8)
    np.testing.assert_allclose(v_td + R @ de, 0.0, atol=1e-6)  # the foot's world velocity at the touchdown
    e, de = touchdown_match(R, body, T * (1 - 1e-9))
    np.testing.assert_allclose(de, 0.0, atol=1e-6)  # joins the landing-pose path smoothly
    u = np.linspace(1e-4, T - 1e-4, 200)
    reach = max(np.linalg.norm(touchdown_match(R, body, x)[0]) for x in u)
    v_m = np.linalg.norm(body[9:12] - np.array([0.0, 0.0, GRAVITY * T / 3]))
    assert 0.0 < reach <= 0.15 * v_m * T
    def falling(u):  # the ballistic body u before its touchdown at (2.4, 0.1, -2.3) m/s
        b = body.copy()
        b[9:12] = (2.4, 0.1, -2.3 + GRAVITY * u)
        return b
    h = 1e-6  # de is the time derivative of e along the flight (u counts down as the body falls)
    for x in (0.005, 0.02, 0.035):
        e_before, e_after = touchdown_match(R, falling(x + h), x + h)[0], touchdown_match(R, falling(x - h), x - h)[0]
        np.testing.assert_allclose((e_after - e_before) / (2 * h), touchdown_match(R, falling(x), x)[1], atol=1e-6)


def test_a_late_touchdown_reaches_down_before_it_takes_the_plans_force():
    """A jump's leg whose stance begins with its foot still in the air reaches down at REACH_SPEED in the world
    from where the stance found it (stance torques on a leg in the air drove the foot into the ground at 2 m/s);
    it takes the plan's force once it senses the ground, its foot is down at its target's height, or after
    MAX_REACH. A foot already on the ground takes it at once."""
    robot, legs = _leg_controller("a1")
    targets, times = robot.hip_positions + np.array([0.1, 0.0, 0.0]), np.full(4, 0.3)
    targets[:, 2] = robot.foot_radius
    lam = np.tile([0.0, 0.0, robot.mass * GRAVITY / 4], 4)
    legs.torques(_measure(robot, 0.0, [1, 1, 1, 1]), lam, targets, times)
    legs.torques(_measure(robot, 0.002, [0, 0, 0, 0]), lam, targets, times)  # a jump's take-off
    legs.torques(_measure(robot, 0.2, [0, 0, 0, 0]), lam, targets, times)
    m = _measure(robot, 0.3, [1, 1, 1, 1])
    feet = m.feet.copy()
    feet[:, 2] = targets[:, 2] + 0.006  # three feet 6 mm above the ground, the first on it
    feet[0, 2] = targets[0, 2]
    m = replace(m, feet=feet, touching=np.array([0, 0, 0, 0]))
    m.body[9:12] = (1.0, 0.0, -2.0)
    tau = legs.torques(m, lam, targets, times)
    assert not legs.swing[0].reaching and all(legs.swing[j].reaching for j in (1, 2, 3))
    rel, J = legs.leg_kinematics(m.q)
    stance = -J[0].T @ (m.R.T @ lam[0:3])
    np.testing.assert_allclose(tau[0:3], np.clip(stance, -robot.tau_max[0], robot.tau_max[0]))  # the plan's force
    r, v = legs.swing_path(1, m.t, m.R, m.body)
    p = m.body[3:6] + m.R @ (r + robot.hip_positions[1])
    np.testing.assert_allclose(p, feet[1] - np.array([0.0, 0.0, REACH_SPEED * legs.cfg.leg_dt]), atol=1e-12)
    np.testing.assert_allclose(m.body[9:12] + m.R @ v, [0.0, 0.0, -REACH_SPEED], atol=1e-12)
    legs.torques(replace(m, touching=np.array([0, 1, 0, 0])), lam, targets, times)  # leg 1 senses the ground
    assert not legs.swing[1].reaching and legs.swing[2].reaching
    for _ in range(int(round(MAX_REACH / legs.cfg.leg_dt)) + 1):
        legs.torques(replace(m, touching=np.array([0, 1, 0, 0])), lam, targets, times)
    assert not legs.swing[2].reaching and not legs.swing[3].reaching  # no longer than MAX_REACH
