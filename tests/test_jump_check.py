"""``hkd jump-check`` (sim/jump_check.py): what a motion's jumps ask of the legs, against closed forms."""

from __future__ import annotations

import math
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from codegen.robot import load_robot
from conftest import REPO
from hkd.abi import GRAVITY, W
from sim.ballistics import touchdown_velocity
from sim.closed_loop import ClosedLoop, SimOptions
from sim.gaits import load_motion
from sim.ballistics import flight_time
from sim.gaits import gait_composer
from sim.config import load_config
from sim.jump_check import (absorbing_touchdown, absorbing_touchdowns, capacity_note, held_apex, jump_demands,
                             landing_ask, landing_capacity, largest_demand, leg_capacity)
from sim.jumps import lowest_offset
from sim.kinematics import LegKinematics

FRACTION = load_config().torque_fraction  # the share of the torque limits a plan uses, as shipped


@pytest.mark.parametrize("robot,motion", [("a1", "leap"), ("a1", "run_jump_run"), ("mini_cheetah", "leap_low")])
def test_a_landing_asks_the_constant_deceleration_of_its_depth(robot, motion):
    """The landing brakes from the touchdown speed v to rest over the depth d from the touchdown height down to the
    lowest height, at a = v^2 / 2 d, and the forward speed over the same time: the largest force is
    m |(a_x, g + a)|, on the motion as the robot runs it (its touchdowns raised where its landings need it)."""
    rb = load_robot(robot)
    mo = absorbing_touchdowns(rb, load_motion(motion), FRACTION)
    (d,) = jump_demands(rb, mo)
    flight, landing = mo.segments[d.flight], mo.segments[d.flight + 1]
    v = -touchdown_velocity(flight.duration, flight.height_offset, flight.touchdown_offset)
    depth = flight.touchdown_offset - lowest_offset(rb.standing_com_height)
    a = v * v / (2.0 * depth)
    ax = abs(flight.vx - landing.vx) / (2.0 * depth / v)
    assert d.touchdown_speed == pytest.approx(v) and d.touchdown_offset == flight.touchdown_offset
    assert d.landing.force == pytest.approx(rb.mass * math.hypot(GRAVITY + a, ax), rel=0.01)
    assert d.landing.capacity == pytest.approx(leg_capacity(rb, d.landing.height_offset))
    assert lowest_offset(rb.standing_com_height) <= d.landing.height_offset <= flight.touchdown_offset


def test_capacity_is_the_weakest_joint_of_each_leg_under_a_vertical_force():
    """By virtual work a vertical foot force f needs tau_i = f dz/dq_i at each joint: each leg holds the smallest
    tau_max_i / |dz/dq_i|, with dz/dq_i by finite differences of the foot's position (not the Jacobian)."""
    rb = load_robot("a1")
    kin = LegKinematics(rb)
    foot, _ = kin.chain(rb.q_default)
    h = 1e-6
    for offset in (-0.05, 0.0, 0.04):
        q, _, _ = kin.inverse(foot - np.array([0.0, 0.0, offset]))
        lever = np.zeros((4, 3))
        for i in range(3):
            dq = np.zeros((4, 3))
            dq[:, i] = h
            lever[:, i] = (kin.chain(q + dq)[0][:, 2] - kin.chain(q - dq)[0][:, 2]) / (2 * h)
        expected = np.sum(np.min(rb.tau_max / np.abs(lever), axis=1))
        assert leg_capacity(rb, offset) == pytest.approx(expected, rel=1e-6)


def test_continuous_jumping_lands_then_pushes_in_each_rebound():
    rb, mo = load_robot("a1"), load_motion("continuous_jumping")
    demands = jump_demands(rb, mo)
    assert len(demands) == sum(s.gait == "flight" for s in mo.segments) == 5
    for before, after in zip(demands, demands[1:]):  # one segment between: its fall lands, its rise pushes
        assert after.flight == before.flight + 2
        assert before.landing.time < after.push.time
        assert mo.index(before.landing.time) == mo.index(after.push.time) == before.flight + 1
    assert [round(d.takeoff_velocity[1], 2) for d in demands] == sorted(round(d.takeoff_velocity[1], 2)
                                                                         for d in demands)  # flights grow


def test_the_robots_that_cannot_hold_a_jump_are_told():
    """Solo12's 2.7 N m joints hold ~80 N: A1's run-jump-run asks 1.6 times that of its 2.5 kg in the push, and its
    landing more than the legs hold even from a touchdown at the take-off height. The Mini Cheetah's lower leap
    is within its legs from the standing height."""
    solo = jump_demands(load_robot("solo12"), load_motion("run_jump_run"))[0]
    cheetah = jump_demands(load_robot("mini_cheetah"), load_motion("leap_low"))[0]
    assert solo.push.ratio > 1.5 and solo.landing.ratio > 1.05
    assert solo.touchdown_offset == pytest.approx(load_motion("run_jump_run").segments[solo.flight].height_offset)
    assert cheetah.landing.ratio < 1.0 and cheetah.push.ratio < 1.0 and cheetah.touchdown_offset == 0.0


def test_the_command_prints_a_table_and_a_verdict(tmp_path):
    env = {"PYTHONPATH": str(REPO), "OPENBLAS_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"}
    run = lambda *a: subprocess.run([sys.executable, "-m", "sim.cli", "jump-check", *a], cwd=tmp_path, env=env,  # noqa: E731
                                    capture_output=True, text=True)
    r = run("--robot", "solo12", "--motion", "run_jump_run")
    assert r.returncode == 0, r.stderr
    assert "| segment 4 |" in r.stdout and "beyond what the legs hold" in r.stdout.splitlines()[-1]
    r = run("--robot", "mini_cheetah", "--motion", "leap_low")
    assert r.returncode == 0 and "within what the legs hold" in r.stdout.splitlines()[-1]
    r = run("--motion", "trot")
    assert r.returncode == 0 and r.stdout.strip() == "trot: no flight segment, nothing to check"


def test_hkd_sim_notes_a_jump_beyond_the_legs_before_it_runs(tmp_path):
    """The note names the motion, the phase, the ratio jump-check computes and the command that explains it; a
    motion within the legs (or without a jump) gets none."""
    solo = load_robot("solo12")
    kind, worst = largest_demand(jump_demands(solo, load_motion("run_jump_run")))
    note = capacity_note(solo, load_motion("run_jump_run"))
    assert note is not None and f"{kind} at t = {worst.time:.2f} s asks {worst.ratio:.2f} x" in note
    assert "hkd jump-check --robot solo12 --motion run_jump_run" in note
    assert capacity_note(load_robot("mini_cheetah"), load_motion("leap_low")) is None
    assert capacity_note(load_robot("a1"), load_motion("trot")) is None
    env = {"PYTHONPATH": str(REPO), "OPENBLAS_NUM_THREADS": "1", "PATH": "/usr/bin:/bin", "MUJOCO_GL": "disable"}
    r = subprocess.run([sys.executable, "-m", "sim.cli", "sim", "--robot", "solo12", "--motion", "run_jump_run",
                        "--duration", "0.02", "--out", str(tmp_path / "out")], cwd=tmp_path, env=env,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert f"hkd sim: note: {note}" in r.stderr.splitlines()


@pytest.mark.parametrize("robot,speed_change", [("a1", 0.0), ("a1", 1.37), ("solo12", 1.37)])
def test_the_held_apex_lands_at_the_plans_share_of_the_capacity(robot, speed_change):
    """From the apex it returns the landing's constant deceleration over its depth asks exactly the plan's share
    of what the legs hold at the lowest height."""
    rb = load_robot(robot)
    apex = held_apex(rb, speed_change, FRACTION)
    v = math.sqrt(2 * GRAVITY * apex)
    depth = -lowest_offset(rb.standing_com_height)
    asks = rb.mass * math.hypot(speed_change * v / (2 * depth), GRAVITY + v * v / (2 * depth))
    assert asks == pytest.approx(FRACTION * leg_capacity(rb, -depth), rel=1e-9)


def test_a1s_leap_touches_down_higher_to_hold_its_landing():
    """Its apex is above what a landing from the standing height holds, so it touches down higher, where the
    reference's landing asks the plan's share of what the legs hold; the Mini Cheetah's leap lands from the
    standing height."""
    (d,) = jump_demands(load_robot("a1"), load_motion("leap"))
    assert d.apex == pytest.approx(0.27)
    assert d.apex_held < d.apex and 0.0 < d.touchdown_offset < 0.07
    assert d.landing.ratio == pytest.approx(FRACTION, abs=0.02)  # the plan's share, on the MPC's steps
    (c,) = jump_demands(load_robot("mini_cheetah"), load_motion("leap_low"))
    assert c.apex_held > c.apex and c.landing.ratio < 1.0 and c.touchdown_offset == 0.0


@pytest.mark.parametrize("robot,motion", [("a1", "leap"), ("a1", "run_jump_run"), ("solo12", "leap")])
def test_an_absorbing_touchdown_asks_exactly_the_plans_share_and_keeps_the_flight(robot, motion):
    """The raised touchdown is where the landing asks the plan's share of what the legs hold; the flight keeps its
    apex and distance, and its ballistic arc from the take-off comes down at that touchdown at the end of its new
    duration."""
    rb, mo = load_robot(robot), load_motion(motion)
    bound = absorbing_touchdowns(rb, mo, FRACTION)
    i = next(k for k, s in enumerate(mo.segments) if s.gait == "flight")
    f, f0, landing = bound.segments[i], mo.segments[i], bound.segments[i + 1]
    capacity = FRACTION * leg_capacity(rb, lowest_offset(rb.standing_com_height))
    assert landing_capacity(rb, FRACTION) == pytest.approx(capacity)
    assert 0.0 < f.touchdown_offset < f.height_offset
    assert landing_ask(rb, f.apex, f.touchdown_offset, abs(f0.vx - landing.vx)) == pytest.approx(capacity, rel=1e-9)
    assert landing_ask(rb, f.apex, 0.0, abs(f0.vx - landing.vx)) > capacity
    assert (f.apex, f.distance) == (f0.apex, f0.distance) and f.vx * f.duration == pytest.approx(f.distance)
    assert f.duration == pytest.approx(flight_time(f.apex, f.height_offset, f.touchdown_offset))
    assert f.duration < f0.duration
    v0 = (0.5 * GRAVITY * f.duration ** 2 + f.touchdown_offset - f.height_offset) / f.duration
    assert f.height_offset + v0 * f.duration - 0.5 * GRAVITY * f.duration ** 2 == pytest.approx(f.touchdown_offset)
    assert absorbing_touchdowns(rb, bound, FRACTION) == bound  # the same motion again: the robot's, once
    higher = absorbing_touchdowns(rb, mo, 0.8 * FRACTION).segments[i]  # a smaller share: more stroke
    assert f.touchdown_offset < higher.touchdown_offset <= f.height_offset


def test_a_landing_beyond_any_touchdown_lands_from_the_take_off_height():
    """No higher than where the legs left the ground: a flight whose landing asks more than the legs hold even
    from there touches down at its take-off height."""
    rb = load_robot("a1")
    mo = gait_composer([{"gait": "stand", "duration": 0.5}, {"gait": "jump", "duration": 0.3, "height_offset": 0.02},
                        {"gait": "flight", "apex": 0.6}, {"gait": "stand", "duration": 0.5}])
    assert absorbing_touchdown(rb, 0.6, 0.02, 0.0, FRACTION) == 0.02
    assert absorbing_touchdowns(rb, mo, FRACTION).segments[2].touchdown_offset == 0.02
    assert absorbing_touchdown(rb, 0.6, 0.0, 0.0, FRACTION) == 0.0  # a take-off from the standing height: no higher


def test_the_loop_binds_the_motion_with_its_own_torque_fraction():
    """ClosedLoop raises each touchdown for the share of the torque limits its configuration gives the plan: a
    smaller share (0.8) touches A1's leap down higher than the shipped 0.9, as absorbing_touchdowns says."""
    cfg = load_config()
    w = cfg.w.copy()
    w[W.torque_fraction.offset] = 0.8
    smaller = replace(cfg, w=w)
    rb, mo = load_robot("a1"), load_motion("leap")
    i = next(k for k, s in enumerate(mo.segments) if s.gait == "flight")
    loops = [ClosedLoop(SimOptions(robot="a1", motion=mo, config=c, duration=0.02)) for c in (cfg, smaller)]
    offsets = [loop.motion.segments[i].touchdown_offset for loop in loops]
    assert offsets == [absorbing_touchdowns(rb, mo, f).segments[i].touchdown_offset for f in (FRACTION, 0.8)]
    assert offsets[1] > offsets[0]
