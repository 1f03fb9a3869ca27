"""Nearest-experience search: the k-d tree index against the plain scan it must equal.

Both memories (:mod:`pathrev.predictors.memory`) are filled with the same 2 x 10^3,
5 x 10^3, 10^4, 10^5 and 10^6 sensor-like states (the two smallest are the sizes a session of
1000 to 3000 runs reaches: there the index's size rule answers by a scan) — the 2D setup's four logical sensors, each at the noise floor
(0–15, many exact repeats) with probability 0.7 and anywhere in 0–1023 otherwise — and
asked the same queries, drawn from the same distribution, of IRR's kinds:

- ``nearest``: the k = 5 nearest within ``eps_orig`` = 10000 (the thesis' 2D value, which
  covers the whole sensor space: in effect an unbounded k-nearest search);
- ``within``: every experience within radius 5 (the states "similar" to the query). A radius
  as large as the thesis' ``eps_orig`` would return nearly the whole memory — an answer of
  size O(n) that no index can shorten — so the radius workload uses a small one; its answers
  still grow with the memory (``mean_hits``);
- ``interleaved``: IRR's own rhythm on the filled memory — add one experience, then ask for
  the k nearest — for ``--interleaved`` steps (default 3000), so the index pays for its
  rebuilds as it goes: its buffer holds 512 distinct points, and each time it is full the
  next query rebuilds the small tree (or the large one, when the small one would outgrow a
  quarter of it). The rebuilds are counted (``rebuilds``: ``small``, ``large``), and the
  queries that paid for one show in the p99 and the mean, not in the median. Both memories
  get every addition; the scan is asked at ``linear_queries`` of the steps, evenly spread,
  and those answers are compared.

The memories are filled first (``fill_s``; the index builds its tree at the first query,
included there). Each workload alternates between the memories in blocks of ``--block``
queries (default 25): the index answers a block, then the scan the same block, and so on, so
that a burst of load from other processes on a shared machine falls on both alike, while
within a block the queries of one memory follow each other (a scan streams the whole memory
through the caches; query by query, it would leave every index query cold). The headline
figures are medians over the queries; the p99 is given beside each median (``*_p99_us``). ``speedup`` per size is the scan's summed median time over
the index's.
The linear scan at 10^6 is sampled over fewer queries (``linear_queries``, evenly spread; the
index answers all ``queries``, and its figure is the median over the same sample). ``same_predictions`` is
true when every query asked of both memories gave identical hits (distances, indices, values,
order).

Run: ``python benchmarks/neighbours.py [--sizes 2000,5000,10000,100000,1000000]
[--queries 300] [--interleaved 3000] [--block 25]``.
The last line of output is a JSON object with ``speedup_at_1e5``, ``speedup_by_size`` (the
scan's summed median time over the index's, per size), ``same_predictions``, the index's and
the scan's growth from 10^4 to 10^6 (ratios of the per-size medians, measured minutes apart)
and per-size timings (microseconds per query). ``indexed_growth_1e4_to_1e6_paired`` is the
index's growth measured again at the end, the 10^4 and the 10^6 memories (as the interleaved
workload left them) asked the same fresh queries in alternating blocks. ``within``'s answers
grow with the memory (``mean_hits``), and so does its time; ``nearest``'s do not.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from functools import partial

import numpy as np
import scipy.spatial  # noqa: F401  (imported before timing anything)

from pathrev.predictors.memory import IndexedMemory, LinearMemory

K = 5
EPS_ORIG = 10000.0
RADIUS = 5.0
KINDS = ("nearest", "within", "interleaved")


def states(rng: np.random.Generator, n: int, dim: int = 4) -> np.ndarray:
    """Sensor-like states: each component at the noise floor w.p. 0.7, else anywhere."""
    floor = rng.integers(0, 16, size=(n, dim))
    spread = rng.integers(0, 1024, size=(n, dim))
    return np.where(rng.random((n, dim)) < 0.7, floor, spread).astype(float)


def fill(points: np.ndarray, probe: list[float]):
    lin, idx = LinearMemory(), IndexedMemory()
    t0 = time.perf_counter()
    for i, p in enumerate(points.tolist()):
        lin.add(p, i)
    t1 = time.perf_counter()
    for i, p in enumerate(points.tolist()):
        idx.add(p, i)
    idx.nearest(probe, K, EPS_ORIG)  # builds the tree
    t2 = time.perf_counter()
    return lin, idx, t1 - t0, t2 - t1


def clock(f):
    t0 = time.perf_counter()
    out = f()
    return out, time.perf_counter() - t0


def p99(times) -> float:
    """The 99th percentile (nearest rank) of ``times``."""
    ordered = sorted(times)
    return ordered[min(len(ordered) - 1, math.ceil(0.99 * len(ordered)) - 1)]


def count_rebuilds(mem: IndexedMemory) -> dict[str, int]:
    """Count ``mem``'s tree rebuilds from now on: ``small`` tree and ``large`` tree ones."""
    counts = {"small": 0, "large": 0}
    rebuild = mem._rebuild

    def counted() -> None:
        large = mem._big
        rebuild()
        counts["large" if mem._big is not large else "small"] += 1

    mem._rebuild = counted
    return counts


def figures(t_idx, t_lin, hits) -> dict:
    return {
        "indexed_us": round(1e6 * statistics.median(t_idx), 1),
        "indexed_p99_us": round(1e6 * p99(t_idx), 1),
        "indexed_mean_us": round(1e6 * statistics.fmean(t_idx), 1),
        "linear_us": round(1e6 * statistics.median(t_lin), 1),
        "linear_p99_us": round(1e6 * p99(t_lin), 1),
        "mean_hits": round(sum(map(len, hits)) / len(hits), 1),
    }


def measure(
    size: int, queries: int, linear_queries: int, interleaved: int, seed: int, block: int = 25
) -> dict:
    rng = np.random.default_rng([seed, size])
    qs = states(rng, max(queries, interleaved)).tolist()
    lin, idx, lin_fill, idx_fill = fill(states(rng, size), qs[0])
    new = states(rng, interleaved).tolist()
    out = {
        "size": size,
        "queries": queries,
        "linear_queries": linear_queries,
        "fill_s": {"linear": round(lin_fill, 3), "indexed": round(idx_fill, 3)},
        "distinct_points": len(idx._members),
    }
    same = True
    asks = {
        "nearest": lambda m, j: m.nearest(qs[j], K, EPS_ORIG),
        "within": lambda m, j: m.within(qs[j], RADIUS),
    }
    sample = sorted(set(np.linspace(0, queries - 1, linear_queries).astype(int).tolist()))
    asked = set(sample)
    for kind, ask in asks.items():
        got_idx, t_idx = [None] * queries, [0.0] * queries
        got_lin, t_lin = {}, {}
        for first in range(0, queries, block):
            steps = range(first, min(queries, first + block))
            for j in steps:
                got_idx[j], t_idx[j] = clock(partial(ask, idx, j))
            for j in steps:
                if j in asked:
                    got_lin[j], t_lin[j] = clock(partial(ask, lin, j))
        same = same and all(got_idx[j] == got_lin[j] for j in sample)
        out[kind] = figures([t_idx[j] for j in sample], [t_lin[j] for j in sample], got_idx)
        out[kind]["indexed_all_us"] = round(1e6 * statistics.median(t_idx), 1)
    # Interleaved: every step adds to both memories; the scan answers an even sample of steps.
    sampled = set(np.linspace(0, interleaved - 1, min(linear_queries, interleaved)).astype(int))
    rebuilds = count_rebuilds(idx)
    got_idx, t_idx, got_lin, t_lin = [], [], [], []
    for j in range(interleaved):
        idx.add(new[j], size + j)
        lin.add(new[j], size + j)
        got, t = clock(partial(idx.nearest, qs[j], K, EPS_ORIG))
        got_idx.append(got)
        t_idx.append(t)
        if j in sampled:
            got, t = clock(partial(lin.nearest, qs[j], K, EPS_ORIG))
            same = same and got == got_idx[-1]
            got_lin.append(got)
            t_lin.append(t)
    out["interleaved"] = figures(t_idx, t_lin, got_idx)
    out["interleaved"].update(steps=interleaved, rebuilds=rebuilds)
    for kind in KINDS:
        out[kind]["speedup"] = round(out[kind]["linear_us"] / out[kind]["indexed_us"], 1)
    out["same"] = same
    lin_total = sum(out[kind]["linear_us"] for kind in KINDS)
    idx_total = sum(out[kind]["indexed_us"] for kind in KINDS)
    out["speedup"] = round(lin_total / idx_total, 1)
    return out, idx


def paired_growth(small: IndexedMemory, big: IndexedMemory, queries: int, block: int, seed: int):
    """The index's median query time on ``big`` over that on ``small``, the two asked the same
    queries in alternating blocks (so that a change in the machine's load falls on both)."""
    qs = states(np.random.default_rng([seed, 7]), queries).tolist()
    asks = {
        "nearest": lambda m, j: m.nearest(qs[j], K, EPS_ORIG),
        "within": lambda m, j: m.within(qs[j], RADIUS),
    }
    out = {}
    for kind, ask in asks.items():
        times: dict[int, list[float]] = {0: [], 1: []}
        for first in range(0, queries, block):
            for which, mem in enumerate((small, big)):
                for j in range(first, min(queries, first + block)):
                    times[which].append(clock(partial(ask, mem, j))[1])
        out[kind] = round(statistics.median(times[1]) / statistics.median(times[0]), 2)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="2000,5000,10000,100000,1000000")
    ap.add_argument("--queries", type=int, default=300)
    ap.add_argument(
        "--linear-queries-1e6",
        type=int,
        default=40,
        help="queries the linear scan answers at sizes >= 10^6 (it is slow)",
    )
    ap.add_argument(
        "--interleaved", type=int, default=3000, help="steps of the interleaved workload"
    )
    ap.add_argument(
        "--block", type=int, default=25, help="queries of one memory before the other's turn"
    )
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]
    results = []
    kept: dict[int, IndexedMemory] = {}
    for size in sizes:
        lq = args.queries if size < 1_000_000 else min(args.queries, args.linear_queries_1e6)
        r, mem = measure(size, args.queries, lq, args.interleaved, args.seed, args.block)
        results.append(r)
        if size in (10_000, 1_000_000):
            kept[size] = mem
        cells = "  ".join(
            f"{kind}: {r[kind]['indexed_us']:.1f} vs {r[kind]['linear_us']:.1f} us "
            f"({r[kind]['speedup']}x, p99 {r[kind]['indexed_p99_us']:.1f} vs "
            f"{r[kind]['linear_p99_us']:.1f})"
            for kind in KINDS
        )
        print(
            f"n={size:>8} distinct={r['distinct_points']:>7} fill {r['fill_s']}  {cells}  "
            f"rebuilds={r['interleaved']['rebuilds']} same={r['same']}",
            flush=True,
        )
    by_size = {r["size"]: r for r in results}
    summary = {
        "benchmark": "neighbours",
        "speedup_at_1e5": by_size[100_000]["speedup"] if 100_000 in by_size else None,
        "speedup_by_size": {str(r["size"]): r["speedup"] for r in results},
        "same_predictions": all(r["same"] for r in results),
        "sizes": results,
    }
    if 10_000 in by_size and 1_000_000 in by_size:
        small, big = by_size[10_000], by_size[1_000_000]
        for which, key in (("indexed", "indexed_us"), ("linear", "linear_us")):
            summary[f"{which}_growth_1e4_to_1e6"] = {
                kind: round(big[kind][key] / small[kind][key], 1) for kind in KINDS
            }
    if len(kept) == 2:
        summary["indexed_growth_1e4_to_1e6_paired"] = paired_growth(
            kept[10_000], kept[1_000_000], args.queries, args.block, args.seed
        )
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
