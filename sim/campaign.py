"""Validation campaigns as data (``hkd campaign FILE.toml``): which runs a campaign file asks for.

A campaign file has a ``[campaign]`` table (robots, motions, seeds, controllers, estimators, duration), an optional
``[plant]`` table every run starts from, and ``[[sweep]]`` tables. Each sweep varies some parameters over a
``grid`` (every combination) or ``random`` ranges (``samples`` draws, seeded by the sweep's ``seed``), with
optional ``fixed`` values; its runs are crossed with the campaign's robots, motions, seeds, controllers and
estimators. Sweeps add up (one family of runs each); without any sweep the campaign is the nominal runs.

Parameters a sweep can set:

- ``plant.<field>`` and ``plant.terrain.<field>``: any field of :class:`sim.plant.Plant`;
- ``payload_fraction``: the payload as a fraction of each robot's mass (sets ``plant.payload_mass``);
- ``push_direction`` (``+x``, ``-x``, ``+y``, ``-y`` or an angle in degrees, world frame), ``push_impulse`` (N s),
  ``push_time`` (s, default 2.0), ``push_duration`` (s, default 0.1);
- ``estimator``, ``controller``, ``seed``, ``duration``.

Every run is checked (robot and motion exist, every value in range) before any run starts; the error names the file
and the field. A run is a plain dict (:class:`RunSpec` ``.params``), hashed into a stable id for resuming.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from codegen.robot import list_robots, load_robot

from .closed_loop import CONTROLLERS, Push
from .estimation import ESTIMATORS
from .gaits import MotionFileError, list_motions, load_motion
from .plant import Plant, PlantError, plant_from_dict, plant_to_args

CAMPAIGN_KEYS = {"name", "robots", "motions", "seeds", "controllers", "estimators", "duration"}
SWEEP_KEYS = {"name", "grid", "random", "fixed", "samples", "seed"}
RUN_KEYS = {"payload_fraction", "push_direction", "push_impulse", "push_time", "push_duration", "estimator",
            "controller", "seed", "duration"}
DIRECTIONS = {"+x": 0.0, "+y": 90.0, "-x": 180.0, "-y": 270.0}
MAX_RUNS = 100_000
PUSH_IMPULSE_MAX = 1000.0  # N s
DEFAULT_PUSH_TIME, DEFAULT_PUSH_DURATION = 2.0, 0.1


class CampaignError(ValueError):
    """A campaign file is invalid; the message names the file and the field."""


@dataclass(frozen=True)
class RunSpec:
    params: dict  # robot, motion, seed, controller, estimator, duration, sweep, plant (dict), push (dict | None)

    @property
    def id(self) -> str:
        text = json.dumps(self.params, sort_keys=True, default=str)
        return hashlib.sha1(text.encode()).hexdigest()[:16]

    def plant(self) -> Plant:
        return plant_from_dict(self.params["plant"])

    def push(self) -> Push | None:
        p = self.params["push"]
        if p is None:
            return None
        angle = math.radians(p["direction_deg"])
        force = p["impulse"] / p["duration"]
        fx, fy = (round(force * f(angle), 9) + 0.0 for f in (math.cos, math.sin))  # +x, +y, ... exactly on axis
        return Push(t=p["time"], force=(fx, fy, 0.0), duration=p["duration"])

    def command(self) -> str:
        """The ``hkd sim`` command that replays this run alone (``--video`` renders it)."""
        p = self.params
        parts = [".venv/bin/hkd", "sim", "--robot", p["robot"], "--motion", p["motion"], "--seed", str(p["seed"]),
                 "--controller", p["controller"], "--estimator", p["estimator"]]
        if p["duration"] is not None:
            parts += ["--duration", str(p["duration"])]
        push = self.push()
        if push is not None:
            parts += ["--push", ",".join(f"{v:g}" for v in (push.t, *push.force, push.duration))]
        for a in plant_to_args(self.plant()):
            parts += ["--plant", a]
        return " ".join(parts)


def load_campaign(path: str | Path) -> tuple[str, list[RunSpec]]:
    """(name, runs) of a campaign file; CampaignError (file and field named) before anything runs."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CampaignError(f"{path}: no such campaign file") from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
        raise CampaignError(f"{path}: cannot read: {e}") from None
    where = str(path)
    unknown = set(data) - {"campaign", "plant", "sweep"}
    if unknown:
        raise CampaignError(f"{where}: unknown table(s) {sorted(unknown)}; known: campaign, plant, sweep")
    camp = _table(data.get("campaign"), f"{where}: [campaign]", CAMPAIGN_KEYS)
    base = _base(camp, where)
    try:
        plant_from_dict(data.get("plant", {}), f"{where}: [plant]")
    except PlantError as e:
        raise CampaignError(str(e)) from None
    sweeps = data.get("sweep", [{}])
    if not isinstance(sweeps, list) or not sweeps:
        raise CampaignError(f"{where}: [[sweep]] must be a list of tables")
    runs = []
    for i, sweep in enumerate(sweeps):
        runs += _sweep_runs(sweep, i, base, data.get("plant", {}), where)
    if len(runs) > MAX_RUNS:
        raise CampaignError(f"{where}: {len(runs)} runs; at most {MAX_RUNS}")
    return str(camp.get("name", path.stem)), runs


def _table(value, where: str, keys: set) -> dict:
    if not isinstance(value, dict):
        raise CampaignError(f"{where}: missing or not a table")
    unknown = set(value) - keys
    if unknown:
        raise CampaignError(f"{where}: unknown field(s) {sorted(unknown)}; known: {sorted(keys)}")
    return value


def _list(camp: dict, key: str, where: str, default, allowed=None, kind=str) -> list:
    v = camp.get(key, default)
    v = v if isinstance(v, list) else [v]
    if not v:
        raise CampaignError(f"{where}: campaign.{key}: empty list")
    for item in v:
        if isinstance(item, bool) or not isinstance(item, kind):
            raise CampaignError(f"{where}: campaign.{key}: {item!r} is not a {kind.__name__}")
        if allowed is not None and item not in allowed:
            raise CampaignError(f"{where}: campaign.{key}: {item!r} unknown; known: {sorted(allowed)}")
    return v


def _base(camp: dict, where: str) -> dict:
    robots = _list(camp, "robots", where, None, set(list_robots())) if "robots" in camp else None
    if robots is None:
        raise CampaignError(f"{where}: campaign.robots: missing (e.g. robots = [\"a1\"])")
    motions = _list(camp, "motions", where, ["trot"], set(list_motions()))
    duration = camp.get("duration")
    if duration is not None and (isinstance(duration, bool) or not isinstance(duration, (int, float))
                                 or not 0 < duration <= 3600):
        raise CampaignError(f"{where}: campaign.duration: must be a number of seconds in (0, 3600], got {duration!r}")
    return {"robots": robots, "motions": motions, "seeds": _list(camp, "seeds", where, [0], kind=int),
            "controllers": _list(camp, "controllers", where, ["hkd"], set(CONTROLLERS)),
            "estimators": _list(camp, "estimators", where, ["truth"], set(ESTIMATORS)), "duration": duration}


def _sweep_points(sweep: dict, where: str) -> list[dict]:
    grid, rand, fixed = (sweep.get(k, {}) for k in ("grid", "random", "fixed"))
    for key, table in (("grid", grid), ("random", rand), ("fixed", fixed)):
        if not isinstance(table, dict):
            raise CampaignError(f"{where}.{key}: must be a table")
    points = [dict(fixed)]
    if grid:
        for k, v in grid.items():
            if not isinstance(v, list) or not v:
                raise CampaignError(f"{where}.grid.{k}: must be a non-empty list of values")
        keys = list(grid)
        points = [{**fixed, **dict(zip(keys, combo))} for combo in itertools.product(*(grid[k] for k in keys))]
    if rand:
        samples = sweep.get("samples")
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise CampaignError(f"{where}.samples: random ranges need samples = a positive integer, got {samples!r}")
        rng = np.random.default_rng(sweep.get("seed", 0))
        for k, v in rand.items():
            if not (isinstance(v, list) and len(v) == 2 and all(isinstance(x, (int, float)) for x in v)
                    and v[0] <= v[1]):
                raise CampaignError(f"{where}.random.{k}: must be [low, high], got {v!r}")
        points = [{**p, **{k: float(rng.uniform(*v)) for k, v in rand.items()}} for p in points
                  for _ in range(samples)]
    return points


def _sweep_runs(sweep: dict, i: int, base: dict, plant: dict, file: str) -> list[RunSpec]:
    where = f"{file}: sweep[{i}]"
    sweep = _table(sweep, where, SWEEP_KEYS)
    name = str(sweep.get("name", f"sweep{i}"))
    runs = []
    for point in _sweep_points(sweep, where):
        for key in point:
            if key not in RUN_KEYS and not key.startswith("plant."):
                raise CampaignError(f"{where}: unknown parameter {key!r}; known: {sorted(RUN_KEYS)} and plant.<field>")
        for robot, motion, seed, ctrl, est in itertools.product(base["robots"], base["motions"], base["seeds"],
                                                                base["controllers"], base["estimators"]):
            runs.append(_run(where, name, point, plant, robot, motion, seed, ctrl, est, base["duration"]))
    return runs


def _run(where, name, point, plant, robot, motion, seed, ctrl, est, duration) -> RunSpec:
    p = dict(point)
    plant = {**plant, **{k.split(".", 1)[1]: v for k, v in p.items() if k.startswith("plant.")}}
    if "payload_fraction" in p:
        f = p.pop("payload_fraction")
        if isinstance(f, bool) or not isinstance(f, (int, float)) or not 0 <= f <= 10:
            raise CampaignError(f"{where}: payload_fraction: must be in [0, 10], got {f!r}")
        plant["payload_mass"] = round(float(f) * load_robot(robot).mass, 9)
    nested = _nest(plant)
    terrain = nested.get("terrain", {})
    if terrain.get("kind", "flat") != "flat" and "seed" not in terrain:  # a new terrain per run seed
        nested["terrain"] = {**terrain, "seed": int(p.get("seed", seed))}
    try:
        plant_obj = plant_from_dict(nested, f"{where}: plant")
    except PlantError as e:
        raise CampaignError(str(e)) from None
    params = {"robot": robot, "motion": motion, "seed": int(p.get("seed", seed)),
              "controller": p.get("controller", ctrl),
              "estimator": p.get("estimator", est), "duration": p.get("duration", duration), "sweep": name,
              "point": {k: v for k, v in point.items()}, "plant": _plain(plant_obj), "push": _push(p, where)}
    if params["controller"] not in CONTROLLERS or params["estimator"] not in ESTIMATORS:
        raise CampaignError(f"{where}: controller or estimator unknown in {point}")
    try:
        load_motion(motion)
    except MotionFileError as e:
        raise CampaignError(f"{where}: {e}") from None
    return RunSpec(params)


def _nest(plant: dict) -> dict:
    out = {k: v for k, v in plant.items() if not k.startswith("terrain.")}
    terrain = dict(out.pop("terrain", {}) or {})
    terrain.update({k.split(".", 1)[1]: v for k, v in plant.items() if k.startswith("terrain.")})
    if terrain:
        out["terrain"] = terrain
    return out


def _plain(plant: Plant) -> dict:
    """A Plant as a JSON-able dict that plant_from_dict reads back."""
    from dataclasses import asdict

    d = asdict(plant)
    return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}


def _push(p: dict, where: str) -> dict | None:
    if "push_impulse" not in p and "push_direction" not in p:
        return None
    impulse = p.get("push_impulse", 0.0)
    direction = p.get("push_direction", "+x")
    deg = DIRECTIONS.get(direction, direction) if isinstance(direction, str) else direction
    if isinstance(deg, str) or isinstance(deg, bool) or not isinstance(deg, (int, float)):
        raise CampaignError(f"{where}: push_direction: {direction!r}; use +x, -x, +y, -y or an angle in degrees")
    t, duration = p.get("push_time", DEFAULT_PUSH_TIME), p.get("push_duration", DEFAULT_PUSH_DURATION)
    for key, v, low, high in (("push_impulse", impulse, 0.0, PUSH_IMPULSE_MAX), ("push_time", t, 0.0, 3600.0),
                              ("push_duration", duration, 1e-3, 10.0)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not low <= v <= high:
            raise CampaignError(f"{where}: {key}: must be in [{low:g}, {high:g}], got {v!r}")
    return {"direction": str(direction), "direction_deg": float(deg), "impulse": float(impulse), "time": float(t),
            "duration": float(duration)}
