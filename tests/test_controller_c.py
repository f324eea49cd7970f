"""The C controller (runtime_c/include/hkd_controller.h) against its Python oracles.

- the gait schedule (contact at a time, the horizon's schedule, stance time) and the nominal footholds against
  sim/gaits.py and sim/reference.py, on every motion file;
- in closed loop, every motion on A1 and the Mini Cheetah: a Python-implementation run (sim/touchdown.py,
  sim/reference.py, sim/legs.py, sim/hkd_mpc.py) with a C controller beside it fed the same inputs each tick, so the
  C motion time, sensed contact, references, stance forces, swing targets and joint torques are compared on the
  loop's own inputs (to 1e-9);
- bad inputs: an error status, the outputs and the swing state untouched.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from hkd.abi import REF
from hkd.controller import ESTIMATE_MODES, ControllerError
from hkd.model import CompiledModel
from hkd.solver import Plan
from sim.closed_loop import ClosedLoop, OptionsError, SimOptions
from sim.config import load_config
from sim.controller_c import LegControllerC, PlanFollowerC, make_controller, motion_segments
from sim.estimation import whole_body_com
from sim.gaits import list_motions, load_motion
from sim.hkd_mpc import plan_stance_forces, planned_body
from sim.reference import nominal_footholds
from sim.rotations import euler_to_rotation

from codegen.robot import load_robot as load_robot_cached

TOLERANCE = 1e-9


@pytest.fixture(scope="module")
def a1():
    return load_robot_cached("a1")


@pytest.mark.parametrize("name", list_motions())
def test_schedule_equals_the_python_gait_composer(a1, name):
    motion = load_motion(name)
    c = make_controller(a1, load_config().scaled_for(a1), motion)
    rng = np.random.default_rng(0)
    times = np.concatenate([rng.uniform(-0.1, motion.duration + 0.5, 300), np.asarray(motion.starts)])
    for t in times:
        assert c.segment_index(t) == motion.index(t), t
        assert np.array_equal(c.contact(t + 1e-9), motion.contact(t + 1e-9)), t
        assert c.stance_time(t) == pytest.approx(motion.stance_time(t), abs=0.0), t
    for t0 in times[:60]:
        assert np.array_equal(c.schedule(t0, 51, 0.01), motion.schedule(t0, 51, 0.01)), t0


@pytest.mark.parametrize("robot", ["a1", "mini_cheetah", "solo12"])
def test_nominal_footholds_equal_the_reference_generators(robot):
    desc = load_robot_cached(robot)
    c = make_controller(desc, load_config().scaled_for(desc), load_motion("trot"))
    assert np.allclose(c.nominal_footholds, nominal_footholds(CompiledModel(robot)), atol=1e-14, rtol=0)


class ShadowReference:
    """The Python reference generator's call, with the C one's on the same inputs compared."""

    def __init__(self, python, controller, diff):
        self.python, self.c, self.diff = python, controller, diff

    def __call__(self, t0, x):
        contacts, refs = self.python(t0, x)
        c_contacts, c_refs = self.c.references(t0, x)
        self.diff("contacts", contacts, c_contacts)
        for seg in REF.segments:
            self.diff(f"ref.{seg.name}", refs[:, seg.slice], c_refs[:, seg.slice])
        return contacts, refs

    def __getattr__(self, name):
        return getattr(self.python, name)


class Shadow:
    """A C controller beside a Python-implementation loop, fed the loop's inputs; the largest differences."""

    def __init__(self, loop: ClosedLoop):
        c = make_controller(loop.robot, loop.cfg, loop.motion)
        self.legs, self.follower = LegControllerC(c), PlanFollowerC(c)
        self.worst = {"lambda": 0.0, "targets": 0.0, "remaining": 0.0, "tau": 0.0, "contacts": 0.0, "clock": 0.0,
                      "touching": 0.0,
                      **{f"ref.{seg.name}": 0.0 for seg in REF.segments}}
        self.ticks = {"swing": 0, "stance": 0}
        mpc, legs = loop.controller, loop.legs
        publish, forces, targets, torques = mpc.publish, mpc.stance_forces, mpc.swing_targets, legs.torques

        def shadow_publish():
            publish()
            if mpc.plan is not None:
                self.follower.publish(mpc.plan)

        def shadow_forces(t, body):
            out = forces(t, body)
            self._diff("lambda", out, self.follower.stance_forces(t, body))
            return out

        def shadow_targets(t, x):
            out = targets(t, x)
            c_out = self.follower.swing_targets(t, x)
            self._diff("targets", out[0], c_out[0])
            self._diff("remaining", out[1], c_out[1])
            return out

        def shadow_torques(m, lam, tg, swing_times):
            out = torques(m, lam, tg, swing_times)
            self._diff("tau", out, self.legs.torques(m, lam, tg, swing_times))
            self.ticks["swing" if not m.contact.all() else "stance"] += 1
            return out

        mpc.publish, mpc.stance_forces, mpc.swing_targets, legs.torques = (shadow_publish, shadow_forces,
                                                                           shadow_targets, shadow_torques)
        loop.reference = ShadowReference(loop.reference, c, self._diff)
        clock_update, sensed = loop.clock.update, loop.sensed_contact

        def shadow_clock(t, dt, body, contact):
            out = clock_update(t, dt, body, contact)
            self._diff("clock", out, c.clock_update(dt, body, contact)[0])
            return out

        def shadow_sensed(normal_force):
            out = sensed(normal_force)
            self._diff("touching", out, c.sensed_contact(normal_force))
            return out

        loop.clock.update, loop.sensed_contact = shadow_clock, shadow_sensed

    def _diff(self, key, a, b):
        self.worst[key] = max(self.worst[key], float(np.max(np.abs(np.asarray(a) - np.asarray(b)))))


# every motion with a swing on both robots (the Mini Cheetah's jumps are the _low versions)
LOOP_CASES = [(r, m) for r in ("a1", "mini_cheetah") for m in list_motions()
              if m != "stand" and not (r == "mini_cheetah" and m in ("leap", "run_jump_run"))]


# and one where the landing's rise is limited by what the legs hold (sim/jumps.py, rise_height; B1's segment leaves
# its rise 20 ms)
@pytest.mark.parametrize("robot,name", LOOP_CASES + [("b1", "run_jump_run_low")])
def test_c_controller_equals_the_python_one_on_the_loops_inputs(robot, name):
    motion = load_motion(name)
    loop = ClosedLoop(SimOptions(robot=robot, motion=motion, implementation="python",
                                 duration=min(motion.duration, 3.5)))
    shadow = Shadow(loop)
    run = loop.run()
    assert shadow.ticks["swing"] > 100, shadow.ticks  # the swing code ran
    assert max(shadow.worst.values()) <= TOLERANCE, (shadow.worst, run.fell_at)


def _run(robot, motion, implementation, duration):
    loop = ClosedLoop(SimOptions(robot=robot, motion=motion, implementation=implementation, duration=duration))
    return loop, loop.run()


@pytest.mark.parametrize("robot,name", LOOP_CASES)
def test_the_c_step_run_is_the_python_run(robot, name):
    """hkd_controller_step (one C call per tick) runs the loop as the Python implementation does: the first 2 s of
    every motion agree to 1e-9 in the body state, which the chaos of contacts would soon amplify from rounding."""
    loop, run = _run(robot, name, "c", 2.0)
    assert loop.step_mode
    _, oracle = _run(robot, name, "python", 2.0)
    assert len(run.x) == len(oracle.x)
    assert np.max(np.abs(run.x - oracle.x)) < TOLERANCE
    assert run.status == oracle.status
    events = [(e["t"], e["kind"]) for e in run.metrics["touchdown_events"]]
    assert events == [(e["t"], e["kind"]) for e in oracle.metrics["touchdown_events"]]


@pytest.mark.parametrize("robot,name", [("a1", "trot"), ("a1", "bound"), ("mini_cheetah", "bound"),
                                        ("mini_cheetah", "leap_low")])
def test_the_c_kalman_filter_runs_the_loop_as_the_python_one(robot, name):
    """With --estimator kf the filter runs in C (hkd_estimator, inside hkd_controller_step or called from the loop)
    on the same simulated sensors: the first 2 s agree to 1e-9 with the Python filter's run (the controller acts on
    the estimate, so a different estimate would show)."""
    loops = [ClosedLoop(SimOptions(robot=robot, motion=name, duration=2.0, estimator="kf", implementation=impl))
             for impl in ("c", "c-parts", "python")]
    assert loops[0].step_mode  # the filter inside hkd_controller_step
    step, parts, python = (loop.run() for loop in loops)
    assert np.array_equal(step.x, parts.x)  # the same C filter, in the step or called from the loop
    assert np.max(np.abs(parts.x - python.x)) < TOLERANCE


def test_the_c_step_run_is_the_c_parts_run():
    """The step and the pieces driven by the Python loop are the same C code in the same order: bit-identical."""
    runs = [_run("a1", "leap", impl, 3.0)[1] for impl in ("c", "c-parts")]
    assert np.array_equal(runs[0].x, runs[1].x) and np.array_equal(runs[0].tau, runs[1].tau)


def test_step_mode_applies_only_where_the_step_does_everything():
    for opts in (dict(simulate_latency=True), dict(controller="cmpc"), dict(swing_state="measured"),
                 dict(implementation="c-parts"), dict(implementation="python")):
        assert not ClosedLoop(SimOptions(robot="a1", motion="trot", **opts)).step_mode, opts
    assert ClosedLoop(SimOptions(robot="a1", motion="trot", estimator="kf")).step_mode


def test_kf_encoders_needs_the_step():
    for opts in (dict(simulate_latency=True), dict(implementation="c-parts"), dict(implementation="python")):
        with pytest.raises(OptionsError, match="kf-encoders"):
            ClosedLoop(SimOptions(robot="a1", motion="trot", estimator="kf-encoders", **opts))


@pytest.mark.parametrize("robot,name", [("a1", "trot"), ("a1", "bound"), ("mini_cheetah", "trot")])
def test_the_step_estimates_from_imu_and_encoders_alone(robot, name):
    """HKD_ESTIMATE_KF_ENCODERS: the step gets the IMU, noisy encoders and foot forces, and the world feet as NaN (so
    reading them would fail the run); it computes the foot kinematics and the feet itself. The estimate follows the
    truth and the run tracks like the ground-truth run. (The Mini Cheetah's bound is left out: its stance feet slip
    backwards in the push, the filter takes them as still and reads the body 0.03 m/s fast, and the run goes 6-8 %
    slower than on ground truth; bench/estimator_study.py shows it.)"""
    loop = ClosedLoop(SimOptions(robot=robot, motion=name, duration=3.0, estimator="kf-encoders", seed=1))
    assert loop.step_mode and loop.legs.c.config.estimate_state == ESTIMATE_MODES["kf-encoders"]
    errors, physics_steps = [], loop.physics_steps

    def compared(tau):  # the last step's estimate - truth (both moved to the whole robot's CoM with that option)
        truth = loop.truth_now[0]
        if loop.cfg.whole_body_com:
            truth = whole_body_com(*loop.truth_now, loop.mj.joint_positions(), loop.mj.data.qvel[loop.mj.dof_adr],
                                   loop.model.fn["com_offset"])
        errors.append(loop.legs.c.command_views["body"] - truth)
        return physics_steps(tau)

    loop.physics_steps = compared
    run = loop.run()
    truth = _run(robot, name, "c", 3.0)[1]
    assert not run.metrics["fell"], run.metrics["fall_reason"]
    err = np.array(errors)[250:]  # after the first 0.5 s
    assert np.all(np.sqrt((err[:, 9:12] ** 2).mean(axis=0)) < 0.05), err[:, 9:12]  # CoM velocity, m/s
    assert np.sqrt((err[:, 5] ** 2).mean()) < 0.03  # height, m, as in test_estimation.py; seen 0.025 (bound)
    assert run.metrics["max_pitch"] < truth.metrics["max_pitch"] + 0.1
    assert abs(run.metrics["mean_forward_velocity"] - truth.metrics["mean_forward_velocity"]) < 0.05


def test_bad_inputs_return_a_status_and_change_nothing(a1):
    motion = load_motion("trot")
    c = make_controller(a1, load_config().scaled_for(a1), motion)
    legs = LegControllerC(c)
    q = a1.q_default.reshape(12)
    args = dict(t=0.3, body=np.r_[0, 0, 0, 0, 0, 0.27, np.zeros(6)], R=np.eye(3), feet=np.zeros((4, 3)), q=q,
                dq=np.zeros(12), contact=np.array([1, 0, 0, 1]), touching=np.zeros(4, int), lam=np.zeros(12),
                targets=np.zeros((4, 3)), swing_times=np.full(4, 0.2))
    good = c.leg_torques(**args)
    bad = dict(args, q=np.r_[q[:11], np.nan])
    with pytest.raises(ControllerError, match="ERR_NONFINITE_INPUT"):
        c.leg_torques(**bad)
    with pytest.raises(ControllerError, match="ERR_BAD_SCHEDULE"):
        c.leg_torques(**dict(args, contact=np.array([1, 0, 2, 1])))
    # the failed calls left the swing state as it was: the next good tick continues the same swing
    fresh = make_controller(a1, load_config().scaled_for(a1), motion)
    fresh.leg_torques(**args)
    assert np.array_equal(c.leg_torques(**dict(args, t=0.302)), fresh.leg_torques(**dict(args, t=0.302)))
    assert np.all(np.isfinite(good))
    with pytest.raises(ControllerError, match="ERR_NONFINITE_INPUT"):
        c.contact(float("nan"))
    assert legs.c is c


def test_bad_motion_segments_are_refused(a1):
    from hkd.controller import Controller
    cfg = make_controller(a1, load_config().scaled_for(a1), load_motion("trot")).config
    segments = motion_segments(load_motion("leap"))
    segments[1].duration = -0.1
    with pytest.raises(ControllerError, match="ERR_BAD_MOTION"):
        Controller("a1", segments, cfg)
    segments = motion_segments(load_motion("leap"))
    segments[0].kind = 7
    with pytest.raises(ControllerError, match="ERR_BAD_MOTION"):
        Controller("a1", segments, cfg)
    with pytest.raises(ControllerError, match="ERR_BAD_MOTION"):
        Controller("a1", [], cfg)


def test_the_exported_header_holds_the_python_configuration_and_motion(a1, tmp_path):
    """`hkd export-c` (examples/mujoco_c's header) gives a C program the configuration and segments the Python side
    hands the binding, every field bit for bit."""
    import subprocess

    from conftest import REPO
    from sim.controller_c import c_header, controller_config

    cfg, motion = load_config().scaled_for(a1), load_motion("leap")
    (tmp_path / "export.h").write_text(c_header(a1, cfg, motion))
    fields = [f for f, _ in controller_config(a1, cfg)._fields_]
    prints = []
    for f, ctype in controller_config(a1, cfg)._fields_:
        n = getattr(ctype, "_length_", 0)
        fmt = "%d" if "int" in str(ctype) else "%.17g"
        prints += ([f'  printf("{f} {fmt}\\n", c.{f}[{i}]);' for i in range(n)] if n
                   else [f'  printf("{f} {fmt}\\n", c.{f});'])
    for i in range(len(motion.segments)):
        for f in ("duration", "period", "duty", "vx", "apex", "distance", "height_offset"):
            prints.append(f'  printf("segment{i} {f} %.17g\\n", export_segments[{i}].{f});')
        prints.append(f'  printf("segment{i} kind %d\\n", export_segments[{i}].kind);')
    settings = cfg.mpc_settings()
    prints += [f'  printf("settings.{k} %.17g\\n", (double)s.{k});' for k in settings]
    (tmp_path / "main.c").write_text('#include <stdio.h>\n#include "export.h"\nint main(void) {\n'
                                     '  hkd_controller_config c;\n  hkd_settings s;\n  export_config(&c);\n'
                                     '  export_settings(&s);\n' + "\n".join(prints)
                                     + "\n  return 0;\n}\n")
    subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", f"-I{REPO / 'runtime_c/include'}", f"-I{REPO / 'generated'}",
                    f"-I{tmp_path}", str(tmp_path / "main.c"), "-o", str(tmp_path / "main")], check=True)
    out = subprocess.run([str(tmp_path / "main")], check=True, capture_output=True, text=True).stdout.splitlines()
    got: dict[str, list[float]] = {}
    for line in out:
        key, value = line.rsplit(" ", 1)
        got.setdefault(key, []).append(float(value))
    want = controller_config(a1, cfg)
    for f in fields:
        v = getattr(want, f)
        assert got[f] == (list(v) if hasattr(v, "__len__") else [v]), f
    for i, seg in enumerate(motion_segments(motion)):
        for f in ("duration", "period", "duty", "vx", "apex", "distance", "height_offset", "kind"):
            assert got[f"segment{i} {f}"] == [getattr(seg, f)], (i, f)
    for k, v in settings.items():
        assert got[f"settings.{k}"] == [v], k


def test_kf_and_kf_encoders_run_the_same_loop():
    """Both read the same simulated IMU and encoders: "kf" computes the kinematics in Python with the generated
    foot_kinematics, "kf-encoders" inside hkd_controller_step with the same function, so the runs are bit-identical."""
    runs = [ClosedLoop(SimOptions(robot="a1", motion="bound", duration=2.0, estimator=e, seed=2)).run()
            for e in ("kf", "kf-encoders")]
    assert np.array_equal(runs[0].x, runs[1].x) and np.array_equal(runs[0].tau, runs[1].tau)


def test_the_c_whole_body_com_is_the_python_one():
    """hkd_controller_whole_body_com (what the step does with config.whole_body_com) against sim.estimation's
    whole_body_com on the same generated com_offset; a NaN input is refused with a status (runtime_c's
    test_controller.c checks that the body is then left as it was)."""
    robot = load_robot_cached("a1")
    c = make_controller(robot, load_config().scaled_for(robot), load_motion("trot"))
    fn = CompiledModel("a1").fn["com_offset"]
    rng = np.random.default_rng(7)
    for _ in range(20):
        body = np.r_[rng.uniform(-0.5, 0.5, 3), rng.uniform(-1, 1, 3), rng.uniform(-3, 3, 6)]
        R = euler_to_rotation(body[0:3])
        q, dq = robot.q_default.reshape(-1) + rng.uniform(-0.5, 0.5, 12), rng.uniform(-10, 10, 12)
        got, want = c.whole_body_com(body, R, q, dq), whole_body_com(body, R, q, dq, fn)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-13)
        assert np.linalg.norm(got[3:6] - body[3:6]) > 1e-4
    with pytest.raises(ControllerError, match="NONFINITE"):
        c.whole_body_com(body, R, np.full(12, np.nan), dq)


@pytest.mark.parametrize("whole_body_com", [True, False], ids=["whole-body CoM", "trunk point"])
def test_the_body_point_runs_in_the_step_as_in_the_parts_and_the_leap_lands(whole_body_com):
    """config.whole_body_com (on by default) and the trunk point: the step and the loop-driven C pieces give the same
    run bit for bit, the Python loop the same to 1e-9 over 2 s, and A1's leap lands. With the whole robot's CoM it
    meets issue 16's targets (>= 0.5 m high and far, whole robot's CoM; 0.49 m high on the trunk point)."""
    config = replace(load_config(), whole_body_com=whole_body_com)
    runs = [ClosedLoop(SimOptions(robot="a1", motion="leap", config=config, implementation=impl)).run()
            for impl in ("c", "c-parts")]
    assert np.array_equal(runs[0].x, runs[1].x) and np.array_equal(runs[0].tau, runs[1].tau)
    short = [ClosedLoop(SimOptions(robot="a1", motion="leap", config=config, implementation=impl,
                                   duration=2.0)).run() for impl in ("c-parts", "python")]
    assert np.max(np.abs(short[0].x - short[1].x)) < TOLERANCE
    m = runs[0].metrics
    assert not m["fell"], m["fall_reason"]
    (flight,) = [f for f in m["flights"] if f["flight_time"] > 0.2]
    if whole_body_com:
        assert flight["com_peak_height"] >= 0.5 and flight["com_distance"] >= 0.5, flight


def _random_plan(rng, N=6, dt=0.01, t0=0.37):
    """A plan with random states, controls and gains: what the follower reads of a published plan."""
    return Plan(t0=t0, dt=dt, contacts=np.ones((N + 1, 4), dtype=np.int32), X=rng.normal(size=(N + 1, 24)),
                U=rng.normal(size=(N, 24)) * 50.0, K=rng.normal(size=(N, 24, 24)), k_ff=np.zeros((N, 24)),
                lambda_td=np.zeros((N, 4)), Vx0=np.zeros(24))


def test_stance_forces_follow_the_plan_between_its_nodes(a1):
    """eq. (5) against the plan's state at the tick's time: a body on the plan's path (linear between nodes, as
    explicit Euler integrates it) gets the planned GRF exactly, anywhere in a step; a deviation from that path gets
    K times it. Until 2026-12-24 the gain compared with the step's first node, and a body on the plan lost force
    through every step. C and Python alike."""
    rng = np.random.default_rng(3)
    plan = _random_plan(rng)
    follower = PlanFollowerC(make_controller(a1, load_config().scaled_for(a1), load_motion("trot")))
    follower.publish(plan)
    for k, along in [(0, 0.0), (0, 0.3), (2, 0.5), (4, 0.99), (5, 0.6)]:
        t = plan.t0 + (k + along) * plan.dt
        on_path = (1 - along) * plan.X[k, :12] + along * plan.X[k + 1, :12]
        np.testing.assert_allclose(planned_body(plan, t), on_path, atol=1e-12)
        for lam in (plan_stance_forces(plan, t, on_path), follower.stance_forces(t, on_path)):
            np.testing.assert_allclose(lam, plan.U[k, :12], atol=1e-9)
        off = rng.normal(size=12) * 0.01
        expected = plan.U[k, :12] + plan.K[k, :12, :12] @ off
        for lam in (plan_stance_forces(plan, t, on_path + off), follower.stance_forces(t, on_path + off)):
            np.testing.assert_allclose(lam, expected, atol=1e-9)
    # the node's own state is not the reference mid-step: a body at x_k halfway through a step is off the plan
    t = plan.t0 + 2.5 * plan.dt
    assert np.abs(plan_stance_forces(plan, t, plan.X[2, :12]) - plan.U[2, :12]).max() > 1.0
