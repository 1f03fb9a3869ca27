"""Speed-up of a sweep on 2 workers over 1 (and, with ``--ray``, on a local Ray of 2 workers).

Runs the same sweep of the repository's ``local-1d.toml`` (a grid of ``eps_rev`` values over
seeds, real local runs) on the process pool with 1 worker and with 2, each into a fresh
temporary folder, timing the whole sweep as a user sees it (pool start-up included), twice
each, interleaved, keeping the best. The tables must be identical; the figure is the ratio of
the wall-clock times within this one process. It needs two idle cores to approach 2: the
machine's load average before the timings is reported beside it.

    python benchmarks/sweep.py              # 8 runs of 2000 steps (~40 s)
    python benchmarks/sweep.py --quick      # 4 runs of 300 steps
    python benchmarks/sweep.py --ray        # also a local Ray with 2 workers (~3 s start-up)

The last line of output is one JSON object with the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

from pathrev.scenarios import load
from pathrev.sweep.engines import LocalEngine, RayEngine
from pathrev.sweep.plan import plan, run_sweep

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "local-1d.toml"


def timed(sweep, engine) -> tuple[float, bytes]:
    """Seconds for the whole sweep on ``engine``, and its ``results.csv``."""
    with tempfile.TemporaryDirectory() as tmp:
        started = time.perf_counter()
        run_sweep(sweep, engine, tmp, progress=False)
        seconds = time.perf_counter() - started
        return seconds, (Path(tmp) / "results.csv").read_bytes()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="4 runs of 300 steps")
    parser.add_argument(
        "--repeat", type=int, default=2, help="timings per engine, best kept (default 2)"
    )
    parser.add_argument("--ray", action="store_true", help="also time a local Ray with 2 workers")
    args = parser.parse_args()
    steps, seeds = (300, "0-1") if args.quick else (2000, "0-3")
    sweep = plan(load(SCENARIO), ["eps_rev=50,100"], seeds, steps=steps)
    runs = len(sweep.points)

    load_before = os.getloadavg()[0]
    ones, twos, tables = [], [], set()
    for _ in range(args.repeat):  # interleaved, best of each: other work on the machine adds noise
        seconds, table = timed(sweep, LocalEngine(1))
        ones.append(seconds)
        tables.add(table)
        seconds, table = timed(sweep, LocalEngine(2))
        twos.append(seconds)
        tables.add(table)
    if len(tables) != 1:
        raise SystemExit("the tables of 1 and 2 workers differ")
    table_one = tables.pop()
    one, two = min(ones), min(twos)
    figures = {
        "benchmark": "sweep",
        "runs": runs,
        "steps": steps,
        "cpus": os.cpu_count(),
        "load_before": round(load_before, 2),
        "repeat": args.repeat,
        "workers_1_s": round(one, 3),
        "workers_2_s": round(two, 3),
        "speedup_2_over_1": round(one / two, 3),
    }
    print(
        f"{runs} runs of {steps} steps: 1 worker {one:.2f} s, 2 workers {two:.2f} s, speed-up {one / two:.2f}"
    )
    if args.ray:
        ray_s, table_ray = timed(sweep, RayEngine(workers=2))
        if table_ray != table_one:
            raise SystemExit("the Ray table differs from the pool's")
        figures["ray_2_s"] = round(ray_s, 3)
        figures["speedup_ray_2_over_pool_1"] = round(one / ray_s, 3)
        print(f"local Ray, 2 workers: {ray_s:.2f} s (start-up included)")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
