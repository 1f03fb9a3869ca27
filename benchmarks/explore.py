"""Benchmark: what the Rerun sink costs an exploration, and whether the cost per action stays flat.

On the default box, with one seed, it runs sessions of 1000 and 10,000 runs, each once
without the sink (:func:`pathrev.explorer.session.run`, the events only) and once with it
(``pathrev explore``, which also draws ``session.rrd`` as the runs go), then ``pathrev render``
of the 10,000-run recording. Times are this process' CPU time (every thread, Rerun's encoder
and writer included), steadier on a shared machine than wall time, which is printed beside.
Rerun is imported before the first timing (``pathrev explore`` pays it once at start-up).

Prints one line per figure and, last, one JSON line with ``s_per_action`` (``{"with_sink":
{runs: s}, "without_sink": {runs: s}}``, CPU seconds per executed action), ``sink_overhead``
(with the sink / without, at the largest size), ``growth`` (``s_per_action`` with the sink at
the largest size / at the smallest), ``render_overhead`` (``pathrev render`` of the largest
recording / its session without the sink), ``rrd_bytes_per_run`` (of the largest) and, per size,
``bytes_per_run_N``: what the recording folder holds a run, file by file (``events.jsonl``, the
record; ``tree.json``, ``summary.json`` and ``session.rrd``, derived) and in ``all``.

    python benchmarks/explore.py [--runs 1000,10000] [--seed S]
"""

from __future__ import annotations

import argparse
import json
import resource
import tempfile
import time
from pathlib import Path


def cpu() -> float:
    """CPU seconds of this process so far, all threads (user + system)."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def timed(fn, *args, **kwargs) -> tuple[float, float]:
    """``fn(*args, **kwargs)``'s CPU and wall seconds."""
    c, t = cpu(), time.perf_counter()
    fn(*args, **kwargs)
    return cpu() - c, time.perf_counter() - t


def actions(directory: Path) -> int:
    """The actions executed in a recording (forward and reverse)."""
    from pathrev.recording import read_events

    _, events = read_events(directory)
    return sum(1 for e in events if e.get("type") == "action")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", default="1000,10000", help="session sizes, comma-separated")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    sizes = sorted(int(v) for v in args.runs.split(","))

    import rerun  # noqa: F401  (imported once, outside the timings)

    from pathrev import cli
    from pathrev.explorer import session as ses
    from pathrev.scenarios import load

    box = load(None)
    per_action: dict[str, dict[int, float]] = {"with_sink": {}, "without_sink": {}}
    figures: dict[str, object] = {"seed": args.seed}
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        for n in sizes:
            bare, drawn = root / f"bare{n}", root / f"drawn{n}"
            c0, w0 = timed(ses.run, box, out=bare, seed=args.seed, runs=n)
            argv = ["explore", "--no-progress", "--runs", str(n), "--seed", str(args.seed)]
            c1, w1 = timed(cli.main, [*argv, "--out", str(drawn)])
            k = actions(bare)
            assert k == actions(drawn), "the two sessions differ"
            assert (bare / "tree.json").read_bytes() == (drawn / "tree.json").read_bytes()
            per_action["without_sink"][n] = c0 / k
            per_action["with_sink"][n] = c1 / k
            figures[f"actions_{n}"] = k
            figures[f"without_sink_s_{n}"] = round(c0, 2)
            figures[f"with_sink_s_{n}"] = round(c1, 2)
            figures[f"without_sink_wall_s_{n}"] = round(w0, 2)
            figures[f"with_sink_wall_s_{n}"] = round(w1, 2)
            files = {f.name: f.stat().st_size for f in drawn.iterdir() if f.is_file()}
            figures[f"bytes_per_run_{n}"] = {
                **{name: round(size / n) for name, size in sorted(files.items())},
                "all": round(sum(files.values()) / n),
            }
        big = sizes[-1]
        drawn = root / f"drawn{big}"
        rrd_bytes = (drawn / "session.rrd").stat().st_size
        (drawn / "session.rrd").unlink()
        c2, w2 = timed(cli.main, ["render", str(drawn)])
        figures[f"render_s_{big}"] = round(c2, 2)
        figures[f"render_wall_s_{big}"] = round(w2, 2)
        bare_s = per_action["without_sink"][big] * figures[f"actions_{big}"]
    figures.update(
        s_per_action={
            key: {str(n): float(f"{v:.3g}") for n, v in sorted(d.items())}
            for key, d in per_action.items()
        },
        sink_overhead=round(per_action["with_sink"][big] / per_action["without_sink"][big], 3),
        growth=round(per_action["with_sink"][big] / per_action["with_sink"][sizes[0]], 3),
        render_overhead=round(c2 / bare_s, 3),
        rrd_bytes_per_run=round(rrd_bytes / big),
    )
    for key, value in figures.items():
        print(f"{key:>24}: {value}")
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
