"""How long an exploration takes on a robot: runs on the real-time virtual Khepera, scaled up.

Starts ``pathrev khepera-sim`` on the default box in real time (it moves as fast as a Khepera
II, see ``benchmarks/virtual_realtime.py``), explores ``--runs`` runs on it with
``pathrev explore --port PTY --home virtual`` and times each run (wall clock, when its
``run_end`` reaches ``events.jsonl``: a robot's time is the line's and the wheels').

Two estimates of the whole default session (which the simulator records in a few seconds):

- *From the robot-time model, checked on the robot.* Every summary carries ``robot_time_s``,
  the nominal duration of its commanded moves and sensor reads (the same profile code as the
  virtual Khepera), and a session on a port records ``wall_time_s`` beside it. Their ratio
  on the timed runs (``clock_ratio``, wall over nominal) scales the whole session's
  ``robot_time_s``: ``session_hours``. This is the estimate to quote.
- *From a per-action fit* (``fit_hours``, kept for comparison): a least squares fit of each
  run's seconds as ``s_per_action`` × its executed actions + ``s_per_run``, applied to the
  session's actions and runs. It understates: seconds per action is no constant, since a
  steered move's duration grows with its length, and the first runs' moves are shorter than
  the session's average move.

With ``--home prompt`` every run also starts with the operator placing the robot at HOME: one
placement a run, not counted in the hours.

Prints one line per figure and, last, one JSON line: ``runs_timed``, ``s_per_run_timed`` (their
mean), ``timed_robot_time_s``, ``timed_wall_time_s``, ``clock_ratio``, ``s_per_action``,
``s_per_run``, ``session_runs``, ``session_actions``, ``session_robot_hours`` (the summary's
``robot_time_s``), ``session_hours``, ``fit_hours`` and ``placements``.

    python benchmarks/robot_time.py [--runs 20] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

# benchmarks/serial.py shares its name with pyserial's module: keep this folder off the path.
_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != _HERE]


def actions(folder: Path) -> int:
    """The actions a recording executed (``action`` events, every phase)."""
    with open(folder / "events.jsonl", encoding="utf-8") as f:
        return sum(1 for line in f if '"type":"action"' in line)


def actions_per_run(folder: Path) -> list[int]:
    """Each run's executed actions, in run order."""
    counts: dict[int, int] = {}
    with open(folder / "events.jsonl", encoding="utf-8") as f:
        for line in f:
            if '"type":"action"' in line:
                run = json.loads(line)["run"]
                counts[run] = counts.get(run, 0) + 1
    return [counts.get(r, 0) for r in range(max(counts) + 1)]


def watch(path: Path, ends: list[float], stop: threading.Event) -> None:
    """Append the wall time at which each ``run_end`` line appears in ``path`` to ``ends``."""
    seen = 0
    while not stop.wait(0.02):
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            continue
        now = time.perf_counter()
        for _ in range(text.count('"type":"run_end"') - seen):
            ends.append(now)
        seen = len(ends)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=20, help="runs timed on the virtual robot")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()

    from pathrev import cli
    from pathrev.explorer import session as ses
    from pathrev.scenarios import load

    box = load(None)
    figures: dict[str, object] = {"seed": args.seed, "runs_timed": args.runs}
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        sim = subprocess.Popen(
            [sys.executable, "-m", "pathrev", "khepera-sim", "--seed", str(args.seed)],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
        )  # fmt: skip
        try:
            port = sim.stdout.readline().strip()
            out = root / "robot"
            argv = ["explore", "--no-progress", "--runs", str(args.runs), "--seed", str(args.seed),
                    "--port", port, "--home", "virtual", "--out", str(out)]  # fmt: skip
            ends: list[float] = []
            stop = threading.Event()
            watcher = threading.Thread(target=watch, args=(out / "events.jsonl", ends, stop))
            began = time.perf_counter()
            watcher.start()
            try:
                status = cli.main(argv)
            finally:
                stop.set()
                watcher.join()
            seconds = time.perf_counter() - began
        finally:
            sim.terminate()
            sim.wait(10)
            sim.stdout.close()
        if status != 0:
            raise SystemExit(f"pathrev explore on {port} exited with {status}")
        per_run = actions_per_run(out)
        timed = json.loads((out / "summary.json").read_text(encoding="utf-8"))
        session = root / "session"
        summary = ses.run(box, out=session, seed=args.seed)
        total = actions(session)
    import numpy as np

    # the first run's time includes opening the robot: fit the runs after it
    durations = np.diff(ends)
    counts = np.asarray(per_run[1 : len(ends)], dtype=float)
    design = np.column_stack([counts, np.ones_like(counts)])
    (per_action, per_run_s), *_ = np.linalg.lstsq(design, durations, rcond=None)
    ratio = timed["wall_time_s"] / timed["robot_time_s"]
    figures.update(
        s_per_run_timed=round(seconds / args.runs, 2),
        timed_robot_time_s=timed["robot_time_s"],
        timed_wall_time_s=timed["wall_time_s"],
        clock_ratio=round(ratio, 3),
        s_per_action=round(float(per_action), 3),
        s_per_run=round(float(per_run_s), 2),
        session_runs=summary["runs"],
        session_actions=total,
        session_robot_hours=round(summary["robot_time_s"] / 3600, 2),
        session_hours=round(ratio * summary["robot_time_s"] / 3600, 2),
        fit_hours=round((per_action * total + per_run_s * summary["runs"]) / 3600, 2),
        placements=summary["runs"],
    )
    for key, value in figures.items():
        print(f"{key:>16}: {value}")
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
