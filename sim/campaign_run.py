"""Running a campaign's runs: in worker processes on this machine, or on a Ray cluster; one JSON record per run.

Records are appended to ``records.jsonl`` as runs finish, so an interrupted campaign resumes where it stopped
(``resume``: runs whose id has a record are skipped). A run that raises is recorded with its error. Runs are
deterministic by their seed, so a run gives the same metrics on any worker; only wall times differ.
"""

from __future__ import annotations

import json
import os
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from tqdm import tqdm

from .campaign import RunSpec

RECORDS = "records.jsonl"
TIMING_KEYS = ("realtime_factor", "solve_ms")  # metrics that depend on the machine, not on the run
# What the Ray workers do not need of the repository: the built libraries (build/<robot>/*.so) and the code go.
RAY_EXCLUDES = [".git", ".venv", "__pycache__", "*.o", "*.mp4", "*.png", "build/asan", "build/sim", "build/compare",
                "build/campaigns", "build/demo", "build/install", "build/show", "build/test_*", "build/stand_replan"]


def run_one(params: dict) -> dict:
    """One run: its record (id, params, status ok/error, metrics or error, wall time)."""
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from .closed_loop import SimOptions, run

    spec = RunSpec(params)
    t0 = time.perf_counter()
    try:
        r = run(SimOptions(robot=params["robot"], motion=params["motion"], duration=params["duration"],
                           seed=params["seed"], controller=params["controller"], estimator=params["estimator"],
                           push=spec.push(), plant=spec.plant()))
        return {"id": spec.id, "params": params, "status": "ok", "metrics": dict(r.metrics),
                "wall_s": time.perf_counter() - t0}
    except Exception as e:  # a run that raises is a record, not the end of the campaign
        return {"id": spec.id, "params": params, "status": "error", "error": f"{type(e).__name__}: {e}",
                "traceback": traceback.format_exc(limit=5), "wall_s": time.perf_counter() - t0}


def read_records(out: Path) -> list[dict]:
    path = out / RECORDS
    if not path.is_file():
        return []
    records = []
    for line in path.read_text().splitlines():
        if line.strip():
            try:
                records.append(json.loads(line))
            except json.JSONDecodeError:  # a line cut by an interruption: that run runs again
                continue
    return records


def run_campaign(runs: list[RunSpec], out: Path, workers: int = 1, ray_address: str | None = None,
                 resume: bool = False, progress: bool = True) -> list[dict]:
    """Run what is not yet recorded (with ``resume``) and return every record of the campaign."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / RECORDS
    if not resume and path.exists():
        path.unlink()
    kept = read_records(out) if resume else []
    if resume and path.exists():  # drop a line an interruption cut, so that appended records start on a new line
        path.write_text("".join(json.dumps(r, default=str) + "\n" for r in kept))
    done = {r["id"] for r in kept}
    todo = [r for r in runs if r.id not in done]
    with path.open("a") as sink, tqdm(total=len(todo), desc="campaign", unit="run", disable=not progress) as bar:
        def keep(record: dict) -> None:
            sink.write(json.dumps(record, default=str) + "\n")
            sink.flush()
            bar.update(1)

        if ray_address is not None:
            _on_ray(todo, ray_address, keep)
        elif workers <= 1:
            for r in todo:
                keep(run_one(r.params))
        else:
            _on_processes(todo, workers, keep)
    wanted = {r.id for r in runs}
    return [r for r in read_records(out) if r["id"] in wanted]


def _on_processes(todo: list[RunSpec], workers: int, keep) -> None:
    import multiprocessing

    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = [pool.submit(run_one, r.params) for r in todo]
        for f in as_completed(futures):
            keep(f.result())


def _on_ray(todo: list[RunSpec], address: str, keep) -> None:
    """Every run as a Ray task. ``address``: ``local`` starts a Ray instance on this machine, ``auto`` joins the
    running cluster, anything else is a cluster address. The repository (code, generated C and built libraries)
    goes to the workers as the job's working directory."""
    os.environ["RAY_RUNTIME_ENV_IGNORE_GITIGNORE"] = "1"  # build/ is git-ignored, and the workers need its libraries
    import ray

    repo = Path(__file__).resolve().parent.parent
    runtime_env = {"working_dir": str(repo), "excludes": RAY_EXCLUDES}
    if address == "local":
        ray.init(runtime_env=runtime_env, include_dashboard=False, log_to_driver=False)
    else:
        ray.init(address=address, runtime_env=runtime_env, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=1)(run_one)
        pending = [task.remote(r.params) for r in todo]
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            keep(ray.get(ready[0]))
    finally:
        ray.shutdown()


def same_results(a: list[dict], b: list[dict]) -> bool:
    """Two sets of records have the same runs with the same status and metrics (timings aside)."""
    def key(records):
        return {r["id"]: (r["status"], {k: v for k, v in r.get("metrics", {}).items() if k not in TIMING_KEYS})
                for r in records}
    return key(a) == key(b)
