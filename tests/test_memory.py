"""Memory does not grow with run length: the peak resident memory of a 30 s trot is within a few MB of a 5 s one
(each run in a fresh process). The logs are preallocated and hold only what they record (336 bytes per leg tick,
4.2 MB over the extra 25 s); before, every tick kept a whole horizon of references alive, about 2.5 MB per second."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import REPO

PROBE = """
import json, resource, sys
from sim.closed_loop import SimOptions, run
r = run(SimOptions(robot="a1", motion="trot", duration=float(sys.argv[1]), seed=0))
print(json.dumps({"fell": r.metrics["fell"], "peak_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss}))
"""


def _peak_mb(duration: float) -> float:
    out = subprocess.run([sys.executable, "-c", PROBE, str(duration)], cwd=REPO, check=True, capture_output=True,
                         text=True, env={"OPENBLAS_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"}).stdout
    result = json.loads(out.strip().splitlines()[-1])
    assert not result["fell"]
    return result["peak_kb"] / 1024


def test_peak_memory_does_not_grow_with_run_length():
    short, long = _peak_mb(5.0), _peak_mb(30.0)
    assert long - short < 8.0, f"5 s trot peaks at {short:.1f} MB, 30 s at {long:.1f} MB"
