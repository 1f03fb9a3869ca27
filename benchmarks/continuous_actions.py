"""IRR with continuous actions: the action grid of memories against the plain scan it must equal.

Two IRRs (``memory = "indexed"``: experiences filed by an action grid of cell size
``eps_act``, each cell a k-d tree memory; ``"linear"``: one scan of every experience, filtered
by ``d_act``) learn the same stream of reversibilities — sensor-like 4D states (each component
at the noise floor 0–15 w.p. 0.7, else anywhere in 0–2046) and random wheel moves in
``[-500, 500]`` pulses a wheel — and are asked the same queries (the k = 5 nearest within
``eps_orig``, a random state and move). ``speedup`` is the scan's median query time over the
grid's, per size; ``same_predictions`` is true when every query got identical values from
both.

Run: ``python benchmarks/continuous_actions.py [--sizes 3000,30000] [--queries 200]
[--eps-act 60] [--eps-orig 300]``. The last line is a JSON object of the figures.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np
import scipy.spatial  # noqa: F401  (imported before timing anything)

from pathrev.predictors import PredictorParams, Transition, build
from pathrev.theory.actions import WheelMoves, counter, move


def states(rng: np.random.Generator, n: int) -> list[tuple[float, ...]]:
    floor = rng.integers(0, 16, size=(n, 4))
    spread = rng.integers(0, 2047, size=(n, 4))
    return [tuple(map(float, s)) for s in np.where(rng.random((n, 4)) < 0.7, floor, spread)]


def moves(rng: np.random.Generator, n: int):
    return [move(int(a), int(b)) for a, b in rng.integers(-500, 501, size=(n, 2))]


def measure(size: int, queries: int, eps_act: float, eps_orig: float, seed: int) -> dict:
    rng = np.random.default_rng([seed, size])
    s0, s2, acts = states(rng, size), states(rng, size), moves(rng, size)
    qs, qa = states(rng, queries), moves(rng, queries)
    space = WheelMoves(limit=1000, eps=eps_act)
    out: dict = {"size": size, "queries": queries}
    answers = {}
    for kind in ("indexed", "linear"):
        irr = build("IRR", PredictorParams(components=None, eps_orig=eps_orig, eps_rev=150,
                                           memory=kind), 0, space)  # fmt: skip
        t0 = time.perf_counter()
        for a, x, y in zip(acts, s0, s2, strict=True):
            b = counter(a)
            irr.observe(Transition("action", x, a, x, a.wheels, a.wheels, False))
            irr.observe(Transition("counter", x, b, y, b.wheels, b.wheels, False))
        out[f"{kind}_fill_s"] = round(time.perf_counter() - t0, 3)
        times, got = [], []
        for x, a in zip(qs, qa, strict=True):
            t = time.perf_counter()
            got.append(irr.value(x, a))
            times.append(time.perf_counter() - t)
        out[f"{kind}_us"] = round(1e6 * statistics.median(times), 1)
        answers[kind] = got
    out["answered"] = sum(v is not None for v in answers["indexed"])
    out["same"] = answers["indexed"] == answers["linear"]
    out["speedup"] = round(out["linear_us"] / out["indexed_us"], 1)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="3000,30000")
    ap.add_argument("--queries", type=int, default=200)
    ap.add_argument("--eps-act", type=float, default=60.0)
    ap.add_argument("--eps-orig", type=float, default=300.0)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    results = []
    for size in (int(s) for s in args.sizes.split(",")):
        r = measure(size, args.queries, args.eps_act, args.eps_orig, args.seed)
        results.append(r)
        print(
            f"n={size:>7}: grid {r['indexed_us']:.1f} us, scan {r['linear_us']:.1f} us "
            f"({r['speedup']}x), {r['answered']}/{args.queries} answered, same={r['same']}",
            flush=True,
        )
    print(json.dumps({
        "eps_act": args.eps_act,
        "eps_orig": args.eps_orig,
        "same_predictions": all(r["same"] for r in results),
        "speedup": {str(r["size"]): r["speedup"] for r in results},
        "sizes": results,
    }))  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
