"""Campaigns (sim/campaign*.py, hkd campaign): bad files refused before any run, records appended and resumed, a
run that raises recorded, worker processes and Ray giving the same records, the report's runs replayed alone."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO
from sim.campaign import CampaignError, load_campaign
from sim.campaign_report import write_report
from sim.campaign_run import read_records, run_campaign, run_one, same_results

SMOKE = REPO / "campaigns" / "smoke.toml"
HKD = Path(sys.executable).with_name("hkd")

GOOD = """
[campaign]
robots = ["a1"]
motions = ["trot"]
duration = 1.0
[[sweep]]
grid.push_impulse = [1.0, 2.0]
"""


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace('motions = ["trot"]', 'motions = ["trot"]\nspeed = 2'), "[campaign]: unknown field(s) ['speed']"),
    (lambda t: t.replace('robots = ["a1"]', 'robots = ["b52"]'), "campaign.robots: 'b52' unknown"),
    (lambda t: t.replace('motions = ["trot"]', 'motions = ["moonwalk"]'), "campaign.motions: 'moonwalk' unknown"),
    (lambda t: t.replace("duration = 1.0", 'duration = "long"'), "campaign.duration: must be a number"),
    (lambda t: t.replace("[1.0, 2.0]", "[]"), "sweep[0].grid.push_impulse: must be a non-empty list"),
    (lambda t: t.replace("push_impulse = [1.0, 2.0]", "push_impulse = [5000.0]"), "push_impulse: must be in [0, 1000]"),
    (lambda t: t.replace("push_impulse = [1.0, 2.0]", '"plant.friction" = [0.5, 0.0]'),
     "plant.friction: must be in [0.01, 5]"),
    (lambda t: t.replace("push_impulse", "gravity"), "unknown parameter 'gravity'"),
    (lambda t: t + "\n[extras]\nx = 1\n", "unknown table(s) ['extras']"),
])
def test_bad_campaign_files_fail_before_any_run(tmp_path, edit, message):
    path = tmp_path / "bad.toml"
    path.write_text(edit(GOOD))
    with pytest.raises(CampaignError) as e:
        load_campaign(path)
    assert message in str(e.value) and str(path) in str(e.value)
    out = subprocess.run([str(HKD), "campaign", str(path), "--out", str(tmp_path / "out")], capture_output=True,
                         text=True)
    assert out.returncode == 1 and out.stderr.count("\n") == 1 and message in out.stderr, out.stderr
    assert not (tmp_path / "out" / "records.jsonl").exists()


def test_a_run_that_raises_is_recorded():
    _, runs = load_campaign(SMOKE)
    params = dict(runs[0].params, robot="no_such_robot")
    record = run_one(params)
    assert record["status"] == "error" and "no_such_robot" in record["error"]


@pytest.fixture(scope="module")
def smoke_records(tmp_path_factory):
    _, runs = load_campaign(SMOKE)
    out = tmp_path_factory.mktemp("smoke")
    return runs, run_campaign(runs, out, workers=1, progress=False), out


def test_workers_give_the_same_records(smoke_records, tmp_path):
    runs, serial, _ = smoke_records
    parallel = run_campaign(runs, tmp_path, workers=2, progress=False)
    assert len(serial) == len(runs) and same_results(serial, parallel)
    assert {r["status"] for r in serial} == {"ok"}
    assert any(r["metrics"]["fell"] for r in serial) and not all(r["metrics"]["fell"] for r in serial)


def test_resume_runs_only_what_is_missing(smoke_records, tmp_path):
    runs, serial, out = smoke_records
    lines = (out / "records.jsonl").read_text().splitlines()
    (tmp_path / "records.jsonl").write_text("\n".join(lines[:2]) + "\n{\"cut by an interrup")  # interrupted
    calls = []
    import sim.campaign_run as cr

    original = cr.run_one
    cr.run_one = lambda params: calls.append(params) or original(params)
    try:
        resumed = run_campaign(runs, tmp_path, workers=1, resume=True, progress=False)
    finally:
        cr.run_one = original
    assert len(calls) == len(runs) - 2
    assert same_results(serial, resumed)


def test_report_lists_runs_whose_replay_prints_the_same(smoke_records, tmp_path):
    runs, records, _ = smoke_records
    report = write_report("smoke", records, tmp_path).read_text()
    assert "largest push survived +y" in report
    fell = [r for r in records if r["metrics"]["fell"]][0]
    command = re.search(r"`(\.venv/bin/hkd sim [^`]*)`", report).group(1)
    assert "--push" in command
    out = subprocess.run(command.replace(".venv/bin/hkd", str(HKD)) + f" --out {tmp_path / 'replay'}", shell=True,
                         cwd=REPO, capture_output=True, text=True)
    assert out.returncode == 1, out.stderr  # hkd sim's status for a run that fell
    replay = json.loads((tmp_path / "replay" / "metrics.json").read_text())
    for key in ("fell", "fell_at", "vel_rms_error", "height_rms_error", "fall_reason", "distance"):
        assert replay[key] == fell["metrics"][key], key


def test_ray_gives_the_same_records(smoke_records, tmp_path):
    pytest.importorskip("ray")
    runs, serial, _ = smoke_records
    on_ray = run_campaign(runs, tmp_path, ray_address="local", progress=False)
    assert same_results(serial, on_ray)
    assert len(read_records(tmp_path)) == len(runs)
