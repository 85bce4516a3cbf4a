#!/usr/bin/python3
"""hwm-catalogue's throughput on 1 and on 2 Dask workers, side by side on the same catalogue (docs/catalogue.md).

    PYTHONPATH=build/python /usr/bin/python3 bench/catalogue_throughput.py [--models 40] [--levels 4] [--repeat 2]

Each configuration gets a LocalCluster of that many worker processes (one thread each, hwm's own loops
limited to one thread: one model per core), started before the clock; the clock covers `hwm-catalogue mark`
of the whole catalogue (read, mark, write, read back, measure, ledger) into a fresh output folder. The models
are generated semiregular shapes (tests/python/shapes.py). Prints models per second and the ratio."""

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))

import hwm  # noqa: E402
from hwm import catalogue  # noqa: E402
from shapes import semiregular  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--models", type=int, default=40)
    ap.add_argument("--levels", type=int, default=4)
    ap.add_argument("--repeat", type=int, default=2)
    a = ap.parse_args()
    from distributed import Client, LocalCluster
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        src = tmp / "src"
        src.mkdir()
        for i in range(a.models):
            v, f = semiregular(1000 + i, levels=a.levels)
            hwm.write_mesh(src / f"m{i:03d}.off", v, f)
        keys = tmp / "keys.json"
        keys.write_text(json.dumps({"default": "benchmark key"}))
        rate = {}
        for workers in (1, 2):
            with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                              silence_logs=40) as cluster:
                best = None
                for r in range(a.repeat):
                    out = tmp / f"out{workers}_{r}"
                    t0 = time.perf_counter()
                    status = catalogue.main(["mark", str(src), "--out", str(out), "--keys", str(keys),
                                             "--scheduler", cluster.scheduler_address, "--quiet"])
                    dt = time.perf_counter() - t0
                    assert status == 0, f"{workers} workers: some models failed ({out / 'ledger.jsonl'})"
                    best = dt if best is None else min(best, dt)
                rate[workers] = a.models / best
                print(f"{workers} worker{'s' if workers > 1 else ''}: {best:.2f} s for {a.models} models "
                      f"({rate[workers]:.2f} models/s, best of {a.repeat})")
        print(f"2 workers / 1 worker: {rate[2] / rate[1]:.2f}x")


if __name__ == "__main__":
    main()
