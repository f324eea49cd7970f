"""Closed loop of paper Fig. 3 in MuJoCo (HS-DDP MPC + leg controller), short runs with fixed seeds.

Bounds: stand keeps the CoM within 2 cm of its reference height and drifts < 5 cm; trot at 0.5 m/s tracks the
forward velocity within 0.1 m/s RMS and the height within 2 cm RMS, and actually travels (> 60 % of the commanded
distance). Any of these fails if the MPC, the leg controller or the state plumbing is wrong."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import ROBOTS
from sim.closed_loop import SimOptions, run
from sim.gaits import MotionFileError, gait_composer, load_motion
from sim.report import write_metrics, write_plots

METRIC_KEYS = {"fell", "vel_rms_error", "height_rms_error", "solve_ms", "status_counts", "realtime_factor", "slip_m",
               "grf_min", "grf_max", "peak_height", "distance"}


@pytest.fixture(scope="module", params=ROBOTS)
def stand_run(request):
    return run(SimOptions(robot=request.param, motion="stand", duration=2.0, seed=0))


@pytest.fixture(scope="module", params=ROBOTS)
def trot_run(request):
    return run(SimOptions(robot=request.param, motion="trot", duration=3.0, seed=0))


@pytest.fixture(scope="module", params=ROBOTS)
def bound_run(request):
    return run(SimOptions(robot=request.param, motion="bound", duration=4.0, seed=0))


def test_stand_balances(stand_run):
    m = stand_run.metrics
    assert not m["fell"], m
    assert m["height_rms_error"] < 0.02, m
    assert m["distance"] < 0.05, m
    assert set(m["status_counts"]) == {"SUCCESS"}, m["status_counts"]
    assert np.all(stand_run.contact_actual == 1), "a foot left the ground while standing"


def test_trot_tracks_velocity_and_height(trot_run):
    m = trot_run.metrics
    assert not m["fell"], m
    assert m["vel_rms_error"] < 0.1, m
    assert m["height_rms_error"] < 0.02, m
    commanded = 0.5 * (3.0 - 0.3)
    assert m["distance"] > 0.6 * commanded, m
    # the feet actually alternate: every leg spends time both in the air and on the ground
    share = trot_run.contact_actual[len(trot_run.t) // 2:].mean(axis=0)
    assert np.all((share > 0.3) & (share < 0.8)), share
    # only the feet touch the ground (the Mini Cheetah's full-length calf boxes once did in 38-44 % of the ticks)
    assert m["link_contact_s"] == {} and m["leg_scuff_s"] == 0.0, m["link_contact_s"]


def test_bound_runs_with_the_pairs_alternating(bound_run):
    """The shipped bound (0.5 m/s for 1 s, then 1.0 m/s) for 4 s on every robot: no fall, forward progress, and the
    front and rear pairs on the ground in turn. Before the gait composer kept the phase across the speed change, the
    new segment restarted the bound and cut the front swing to 0.04 s; Go2 then pitched onto its nose at 1.5 s."""
    m = bound_run.metrics
    assert not m["fell"], m
    commanded = 0.5 * 1.0 + 1.0 * (4.0 - 1.3)
    assert m["distance"] > 0.6 * commanded, m
    late = bound_run.contact_actual[len(bound_run.t) // 2:].astype(bool)
    front, rear = late[:, 0] & late[:, 1], late[:, 2] & late[:, 3]
    assert front.mean() > 0.2 and rear.mean() > 0.2, (front.mean(), rear.mean())
    # the schedule has no four-leg support; early touchdowns add some (seen: up to 10.5 %, Mini Cheetah), a trot
    # or pace pattern would be near 0 % front-pair and rear-pair stance instead
    assert (front & rear).mean() < 0.2, "a bound has little four-leg support"


def test_outputs_are_written(trot_run, tmp_path):
    path = write_metrics(trot_run, tmp_path)
    data = json.loads(path.read_text())
    assert METRIC_KEYS <= set(data)
    assert set(data["solve_ms"]) == {"mean", "std", "max", "min"}
    plots = write_plots(trot_run, tmp_path)
    assert {p.name for p in plots} == {"body.png", "contacts.png", "grf.png", "solve_times.png"}
    assert all(p.stat().st_size > 10_000 for p in plots)


def test_motion_files_are_validated(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[segments]]\ngait = "gallop"\nduration = 1.0\n')
    with pytest.raises(MotionFileError, match=r"bad.toml: segment 0: gait 'gallop' unknown"):
        load_motion(bad)
    bad.write_text('[[segments]]\ngait = "trot"\nduration = -1\n')
    with pytest.raises(MotionFileError, match="field 'duration' must be > 0"):
        load_motion(bad)
    bad.write_text('[[segments]]\ngait = "trot"\nduration = 1\nspeed = 2\n')
    with pytest.raises(MotionFileError, match=r"unknown field\(s\) \['speed'\]"):
        load_motion(bad)


def test_gait_composer_schedules():
    m = gait_composer([{"gait": "stand", "duration": 0.2}, {"gait": "bound", "duration": 0.4},
                       {"gait": "flight", "duration": 0.1}])
    c = m.schedule(0.0, 70, 0.01)
    assert np.all(c[:20] == 1)
    assert np.all(c[20:36, 0:2] == 1) and np.all(c[20:36, 2:4] == 0)  # front pair 0.16 s
    assert np.all(c[36:40] == 0)  # 0.04 s flight
    assert np.all(c[40:56, 2:4] == 1) and np.all(c[40:56, 0:2] == 0)  # rear pair
    assert np.all(c[60:70] == 0)  # flight segment


def test_gait_composer_keeps_the_phase_when_the_same_gait_continues():
    """A speed change within a bound (0.5 then 1.0 m/s, the second segment starting half a period in) continues the
    bound's rhythm; a change of gait starts the new one at phase 0."""
    same = gait_composer([{"gait": "bound", "duration": 0.6, "vx": 0.5}, {"gait": "bound", "duration": 1.0, "vx": 1}])
    whole = gait_composer([{"gait": "bound", "duration": 1.6}])
    np.testing.assert_array_equal(same.schedule(0.0, 160, 0.01), whole.schedule(0.0, 160, 0.01))
    assert same.segment(0.7).vx == 1.0
    changed = gait_composer([{"gait": "trot", "duration": 0.6}, {"gait": "bound", "duration": 1.0}])
    np.testing.assert_array_equal(changed.schedule(0.6, 40, 0.01), whole.schedule(0.0, 40, 0.01))
