"""`bhraster bench tables`: the table build timed as a user meets it.

Each build runs in a fresh Python process with an empty table cache: first with an empty numba
cache too (a fresh machine: imports, JIT compilation of the exact solver and the build), then with
the numba cache that run left (a rebuild: compiled code loaded from disk).  Times are wall-clock
seconds of the whole process and of the build inside it, and the process's CPU seconds (user +
system, all threads: on a shared machine the wall clock measures the neighbours too); loads of the
written file are timed in this process.
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

_CHILD = """
import json, time
t0 = time.perf_counter()
from bhraster.tables import get_tables
ts = get_tables(size={size!r}, show_progress=False)
print(json.dumps({{"build_seconds": ts.meta["build_seconds"], "rays": ts.meta["rays"],
                  "megabytes": ts.nbytes() / 2**20, "path": str(ts.path),
                  "inprocess_seconds": time.perf_counter() - t0}}))
"""


def _build_in_child(size, table_cache, numba_cache):
    """Run one build in a fresh process → dict (build/in-process/process seconds, rays, MiB)."""
    import resource

    env = dict(os.environ, BHRASTER_CACHE_DIR=table_cache, NUMBA_CACHE_DIR=numba_cache)
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", _CHILD.format(size=size)], env=env,
                         capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if out.returncode != 0:
        raise RuntimeError(f"table build process failed: {out.stderr.strip().splitlines()[-1:]}")
    res = json.loads(out.stdout.strip().splitlines()[-1])
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    res["process_seconds"] = wall
    res["cpu_seconds"] = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
    return res


def bench_tables(size="default", repeat=3):
    """{fresh: …, rebuild: …, load_seconds, …} for the tables of orders 0, 1 of `size`."""
    from . import load_table_file

    with tempfile.TemporaryDirectory() as tmp:
        numba_cache = os.path.join(tmp, "numba")
        fresh = _build_in_child(size, os.path.join(tmp, "t1"), numba_cache)
        rebuild = _build_in_child(size, os.path.join(tmp, "t2"), numba_cache)
        loads = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            load_table_file(rebuild["path"], size=size)
            loads.append(time.perf_counter() - t0)
    for r in (fresh, rebuild):
        r.pop("path")
    return {"size": size, "threads": os.cpu_count(), "fresh": fresh, "rebuild": rebuild,
            "load_seconds": statistics.median(loads), "rays": rebuild["rays"],
            "megabytes": rebuild["megabytes"]}
