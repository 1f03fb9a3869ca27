"""Benchmark: a synthetic sequence tree of 10^6 nodes — build, verdict propagation, safe query.

Prints one line per figure and, last, one JSON line with ``nodes``, ``build_s``,
``propagate_s`` (a full recomputation of ``recursive`` from HOME), ``incremental_s`` (one
verdict flipped near HOME, its subtree updated), ``safe_query_s``, ``irreversible_query_s``
and ``peak_mb`` (the process' peak resident memory, from ``getrusage``). Times are wall
clock; the ``*_cpu_s`` twins are this process' CPU time, steadier on a busy machine.

    python benchmarks/tree.py [--nodes N] [--shape random|fan|chain] [--seed S]
"""

from __future__ import annotations

import argparse
import gc
import json
import resource
import sys
import time

from pathrev.explorer import queries, synthetic


def peak_mb() -> float:
    """Peak resident memory of this process, MB (Linux reports kB, macOS bytes)."""
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss / 1e6 if sys.platform == "darwin" else rss / 1e3


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--nodes", type=int, default=1_000_000)
    p.add_argument("--shape", choices=["random", "fan", "chain"], default="random")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    make = {"random": synthetic.random_tree, "fan": synthetic.fan, "chain": synthetic.chain}[
        args.shape
    ]
    base_mb = peak_mb()

    t, c = time.perf_counter(), time.process_time()
    tree = make(args.nodes, seed=args.seed)
    gc.collect()  # the collection the bulk build deferred belongs to the build
    build_s, build_cpu_s = time.perf_counter() - t, time.process_time() - c

    t, c = time.perf_counter(), time.process_time()
    changed = tree.propagate()
    propagate_s, propagate_cpu_s = time.perf_counter() - t, time.process_time() - c
    assert changed == 0, "bulk construction and full propagation disagree"

    first = next(iter(tree.children(0).values()))
    before = tree[first]["local"]
    t = time.perf_counter()
    flipped = tree.plant(first, local=not before if before is not None else False)
    incremental_s = time.perf_counter() - t

    t, c = time.perf_counter(), time.process_time()
    safe = queries.safe(tree)
    safe_query_s, safe_query_cpu_s = time.perf_counter() - t, time.process_time() - c
    t = time.perf_counter()
    frontier = queries.irreversible(tree)
    irreversible_query_s = time.perf_counter() - t

    figures = {
        "nodes": len(tree),
        "shape": args.shape,
        "deepest": max(tree.depths()),
        "build_s": round(build_s, 3),
        "build_cpu_s": round(build_cpu_s, 3),
        "propagate_s": round(propagate_s, 3),
        "propagate_cpu_s": round(propagate_cpu_s, 3),
        "incremental_s": round(incremental_s, 3),
        "incremental_changed": len(flipped),
        "safe_query_s": round(safe_query_s, 3),
        "safe_query_cpu_s": round(safe_query_cpu_s, 3),
        "safe": len(safe),
        "irreversible_query_s": round(irreversible_query_s, 3),
        "irreversible": len(frontier),
        "peak_mb": round(peak_mb(), 1),
        "baseline_mb": round(base_mb, 1),
    }
    for k, v in figures.items():
        print(f"{k:>22}: {v}")
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
