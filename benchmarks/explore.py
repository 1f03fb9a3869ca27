"""Benchmark: what the Rerun sink costs an exploration, whether the cost per action stays flat,
and what the directed strategy's choice costs as the tree grows.

On the default box, with one seed, it runs sessions of 1000 and 10,000 runs, each once
without the sink (:func:`pathrev.explorer.session.run`, the events only) and once with it
(``pathrev explore``, which also draws ``session.rrd`` as the runs go), then ``pathrev render``
of the 10,000-run recording, then a session of 30,000 runs with the sink only (``--long``).
Times are this process' CPU time (every thread, Rerun's encoder and writer included), steadier
on a shared machine than wall time, which is printed beside. Rerun is imported before the
first timing (``pathrev explore`` pays it once at start-up).

The choice: synthetic trees of 10^3, 10^4 and 10^5 nodes (:func:`pathrev.explorer.synthetic.
random_tree`'s shape and planted verdicts, each node given an odometry pose drawn uniformly in
a 1000 x 700 mm box, or with ``--choice-box scaled`` in a box of that shape that grows with
the tree, 1000 nodes per 1000 x 700 mm: a large tree maps a large arena) are handed to the default scenario's strategy
(with ``--choice-actions discrete``, the directed strategy over the thesis' actions a5–a8), built and asked through
its public interface only (``strategies.build``, ``choose``, ``changed``), so that the same
harness measures any strategy behind it. After one choice that reads the whole tree, each of
``--choice-runs`` runs asks for a choice (timed, CPU), grows the chosen node by the first
chosen action (its pose that of its parent moved by a few mm, its local test passed) and tells
the strategy which nodes changed, as the explorer does.

Prints one line per figure and, last, one JSON line with ``s_per_action`` (``{"with_sink":
{runs: s}, "without_sink": {runs: s}}``, CPU seconds per executed action), ``sink_overhead``
(with the sink / without, at the largest of ``--runs``), ``growth`` (``s_per_action`` with the
sink at the largest of ``--runs`` / at the smallest), ``growth_3e4`` (the same at 30,000 runs /
at the smallest), ``render_overhead`` (``pathrev render`` of the largest recording of
``--runs`` / its session without the sink), ``rrd_bytes_per_run`` (of that one),
``choice_s_per_run`` (``{nodes: s}``, mean CPU seconds of one choice), ``choice_growth``
(at the most nodes / at the fewest), ``choice_reference_s_per_run`` (the same of the
exhaustive reference scoring, ``build(spec, exhaustive=True)``, asked in lock-step with the
same generators) and ``choice_same_as_reference`` (every choice was the reference's), and, per size of ``--runs``, ``bytes_per_run_N``: what
the recording folder holds a run, file by file (``events.jsonl``, the record; ``tree.json``,
``summary.json`` and ``session.rrd``, derived) and in ``all``.

    python benchmarks/explore.py [--runs 1000,10000] [--long 30000] [--seed S]
        [--choice-nodes 1000,10000,100000] [--choice-runs 200] [--choice-box fixed|scaled]
        [--choice-actions continuous|discrete]
        [--parts sessions,choice]
"""

from __future__ import annotations

import argparse
import dataclasses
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


def posed_tree(nodes: int, seed: int, box: str = "fixed"):
    """A synthetic tree of ``nodes`` nodes whose nodes (but HOME) have odometry poses, drawn
    in a 1000 x 700 mm box (``fixed``) or in a box of that shape holding 1000 nodes per
    1000 x 700 mm whatever ``nodes`` (``scaled``: a large tree maps a large arena)."""
    import numpy as np

    from pathrev.explorer import synthetic

    tree = synthetic.random_tree(nodes, seed=seed)
    rng = np.random.default_rng([seed, nodes])
    grow = max(1.0, (nodes / 1000) ** 0.5) if box == "scaled" else 1.0
    xy = rng.uniform((-500.0 * grow, -350.0 * grow), (500.0 * grow, 350.0 * grow), size=(nodes, 2))
    heading = rng.uniform(-np.pi, np.pi, size=nodes)
    for n in range(1, nodes):
        a = tree[n]
        pose = [float(xy[n, 0]), float(xy[n, 1]), float(heading[n])]
        tree.observe(n, {"local": a["local"], "back_path": a["back_path"], "pose": pose})
    return tree


def choice_cost(
    nodes: int, runs: int, seed: int, box: str = "fixed", actions: str = "continuous"
) -> tuple[float, float, bool]:
    """Mean CPU seconds of one choice of the default scenario's strategy on a tree of
    ``nodes`` nodes that grows by one node a run (see the module docstring), the same of its
    exhaustive reference asked in lock-step, and whether every choice was the reference's."""
    import numpy as np

    from pathrev.explorer import strategies
    from pathrev.scenarios import load
    from pathrev.scenarios.explore import ExploreSpec

    spec = load(None).explore or ExploreSpec()
    if actions == "discrete":  # the thesis' actions (a scenario's ``actions = [...]``)
        spec = dataclasses.replace(spec, continuous=False, actions=ExploreSpec(continuous=False).actions)
    tree = posed_tree(nodes, seed, box)
    strategy = strategies.build(spec)
    reference = strategies.build(spec, exhaustive=True)
    jitter = np.random.default_rng([seed, 1])
    refused: dict = {}
    same = strategy.choose(tree, refused, np.random.default_rng([seed, 0])) == reference.choose(
        tree, refused, np.random.default_rng([seed, 0])
    )  # each reads the whole tree once
    spent = spent_ref = 0.0
    for r in range(runs):
        c0 = time.process_time()
        choice = strategy.choose(tree, refused, np.random.default_rng([seed, r + 1]))
        c1 = time.process_time()
        expected = reference.choose(tree, refused, np.random.default_rng([seed, r + 1]))
        c2 = time.process_time()
        spent += c1 - c0
        spent_ref += c2 - c1
        same = same and choice == expected
        changed = [choice.node]
        if choice.actions:
            child = tree.extend([choice.actions[0]], choice.node)
            x, y, h = tree[choice.node]["pose"] or (0.0, 0.0, 0.0)
            dx, dy, dh = jitter.normal(0.0, (10.0, 10.0, 0.3))
            pose = [x + float(dx), y + float(dy), h + float(dh)]
            tree.observe(child, {"local": True, "back_path": True, "pose": pose})
            changed.append(child)
        strategy.changed(changed)
        reference.changed(changed)
    return spent / runs, spent_ref / runs, bool(same)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", default="1000,10000", help="session sizes, comma-separated")
    p.add_argument(
        "--long", type=int, default=30000, help="runs of the sink-only long session (0: none)"
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--choice-nodes", default="1000,10000,100000", help="tree sizes, comma-separated")
    p.add_argument("--choice-runs", type=int, default=200, help="choices timed per tree size")
    p.add_argument("--parts", default="sessions,choice", help="sessions, choice or both")
    p.add_argument(
        "--choice-actions",
        default="continuous",
        choices=("continuous", "discrete"),
        help="the strategy whose choice is timed: steered moves (the default), or the thesis' actions",
    )
    p.add_argument(
        "--choice-box",
        default="fixed",
        choices=("fixed", "scaled"),
        help="the synthetic trees' poses: in one 1000 x 700 mm box, or in a box that grows with the tree",
    )
    args = p.parse_args()
    sizes = sorted(int(v) for v in args.runs.split(","))
    parts = set(args.parts.split(","))
    figures: dict[str, object] = {"seed": args.seed}
    if "choice" in parts:
        trees = sorted(int(v) for v in args.choice_nodes.split(","))
        measured = {
            n: choice_cost(n, args.choice_runs, args.seed, args.choice_box, args.choice_actions)
            for n in trees
        }
        figures["choice_box"] = args.choice_box
        figures["choice_actions"] = args.choice_actions
        per_run = {n: m[0] for n, m in measured.items()}
        figures["choice_s_per_run"] = {str(n): float(f"{v:.3g}") for n, v in per_run.items()}
        figures["choice_growth"] = round(per_run[trees[-1]] / per_run[trees[0]], 2)
        figures["choice_reference_s_per_run"] = {
            str(n): float(f"{m[1]:.3g}") for n, m in measured.items()
        }
        figures["choice_same_as_reference"] = all(m[2] for m in measured.values())
        print(f"choice: {figures['choice_s_per_run']}, growth {figures['choice_growth']}", flush=True)
    if "sessions" in parts:
        figures.update(sessions(sizes, args.long, args.seed))
    for key, value in figures.items():
        print(f"{key:>24}: {value}")
    print(json.dumps(figures))
    return 0


def sessions(sizes: list[int], long: int, seed: int) -> dict:
    """The session figures (see the module docstring)."""
    import rerun  # noqa: F401  (imported once, outside the timings)

    from pathrev import cli
    from pathrev.explorer import session as ses
    from pathrev.scenarios import load

    box = load(None)
    per_action: dict[str, dict[int, float]] = {"with_sink": {}, "without_sink": {}}
    figures: dict[str, object] = {}
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        for n in sizes:
            bare, drawn = root / f"bare{n}", root / f"drawn{n}"
            c0, w0 = timed(ses.run, box, out=bare, seed=seed, runs=n)
            argv = ["explore", "--no-progress", "--runs", str(n), "--seed", str(seed)]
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
        if long:
            drawn = root / f"drawn{long}"
            argv = ["explore", "--no-progress", "--runs", str(long), "--seed", str(seed)]
            c3, w3 = timed(cli.main, [*argv, "--out", str(drawn)])
            k = actions(drawn)
            per_action["with_sink"][long] = c3 / k
            figures[f"actions_{long}"] = k
            figures[f"with_sink_s_{long}"] = round(c3, 2)
            figures[f"with_sink_wall_s_{long}"] = round(w3, 2)
    if long:
        figures["growth_3e4" if long == 30000 else f"growth_{long}"] = round(
            per_action["with_sink"][long] / per_action["with_sink"][sizes[0]], 3
        )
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
    return figures


if __name__ == "__main__":
    raise SystemExit(main())
