"""A kill -9 at any moment of ``pathrev explore`` or ``pathrev local``, then the same command
with ``--resume``: the session ends as the uninterrupted one of the same seed.

Real subprocesses, killed with SIGKILL when their ``events.jsonl`` reaches a given number of
lines (or as soon as they exist, before anything is written), not truncated files. No test
waits on the clock: each waits for the line count it needs (with a generous deadline), and
checks from the exit status that the kill landed, so a loaded machine only makes them slower.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from waiting import wait_until

ROOT = Path(__file__).resolve().parents[2]
S1D = str(ROOT / "scenarios" / "local-1d.toml")
S2DC = str(ROOT / "scenarios" / "local-2d-continuous.toml")

EXPLORE = ["explore", "--no-progress", "--runs", "120", "--seed", "5"]
#: The thesis' walk with a censor: every strategy, and the predictor's refusals, resume too.
EXPLORE_THESIS = [*EXPLORE, "--strategy", "thesis", "--censor", "IRR", "--territorial"]
LOCAL = ["local", "--scenario", S1D, "--steps", "1500", "--seed", "2", "--predictors", "IRR,REW2"]
#: Continuous actions: each cycle's random wheel moves come from (seed, cycle) too.
LOCAL_CONTINUOUS = [
    "local", "--scenario", S2DC, "--steps", "900", "--seed", "3", "--predictors", "IRR,RL2",
]  # fmt: skip
COMMANDS = {
    "explore": EXPLORE,
    "local": LOCAL,
    "explore-thesis-censor": EXPLORE_THESIS,
    "local-continuous": LOCAL_CONTINUOUS,
}

#: Kill points: ``("start", 0)``, as soon as the process exists (nothing written yet), or
#: ``("lines", fraction)`` of the uninterrupted run's lines written (``1.0``: every event
#: written, the derived files not yet).
POINTS = {
    "at-start": [("start", 0)],
    "header": [("lines", 0.0)],
    "a-tenth": [("lines", 0.1)],
    "half": [("lines", 0.5)],
    "nine-tenths": [("lines", 0.9)],
    "all-events": [("lines", 1.0)],
    "twice": [("lines", 0.3), ("lines", 0.7)],
}


#: How long a run may take to reach a kill point, or to end, before the test gives up (a
#: loaded machine is slow; a hung run is a failure, not a wait forever).
DEADLINE = 300.0


def pathrev(*args: str, nice: int = 0) -> subprocess.Popen:
    """``pathrev args`` in a process of its own (at ``nice``: ``nice`` execs, the pid stays)."""
    return subprocess.Popen(
        [*(["nice", "-n", str(nice)] if nice else []), sys.executable, "-m", "pathrev", *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )


def to_kill(*args: str) -> subprocess.Popen:
    """``pathrev args``, to be killed at a point of its run: at a lower priority (nice 5) than
    this test, which watches for the point, so that on a loaded machine the watcher gets the
    CPU before the run can get far past the point (or to its end)."""
    return pathrev(*args, nice=5)


def finish(proc: subprocess.Popen, timeout: float = DEADLINE) -> tuple[int, str]:
    _, err = proc.communicate(timeout=timeout)
    return proc.returncode, err.decode()


def lines(path: Path) -> int:
    try:
        return path.read_bytes().count(b"\n")
    except FileNotFoundError:
        return 0


def wait_for_lines(proc: subprocess.Popen, path: Path, target: int) -> None:
    """Until ``path`` holds ``target`` lines or ``proc`` has ended (the deadline is a failure)."""
    wait_until(
        lambda: lines(path) >= target or proc.poll() is not None,
        DEADLINE,
        f"the run wrote fewer than {target} lines in {DEADLINE} s",
        every=0.002,
    )


def kill_at(args: list[str], out: Path, point: tuple[str, float], total: int) -> int:
    """Start ``pathrev args``, SIGKILL it at ``point``; returns its exit status (-9 if killed)."""
    events = out / "events.jsonl"
    before = lines(events)
    proc = to_kill(*args)
    kind, where = point
    if kind == "lines":
        # The header is line 1; "lines" counts the events after it.
        wait_for_lines(proc, events, 1 + int(where * (total - 1)))
    if proc.poll() is None:
        os.kill(proc.pid, signal.SIGKILL)
    finish(proc)
    if kind == "start":
        assert lines(events) == before, "killed at the start, yet it wrote events"
    return proc.returncode


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    """Uninterrupted runs of both commands: their folders and their events' line counts."""
    root = tmp_path_factory.mktemp("whole")
    runs = {}
    for name, args in COMMANDS.items():
        out = root / name
        code, err = finish(pathrev(*args, "--out", str(out)))
        assert code == 0, err
        runs[name] = (out, lines(out / "events.jsonl"))
    return runs


def _json(path: Path):
    return json.loads(path.read_text())


@pytest.mark.parametrize(
    "command, point",
    [(c, p) for c in ("explore", "local") for p in POINTS]
    + [(c, p) for c in ("explore-thesis-censor", "local-continuous") for p in ("half", "twice")],
    ids=[f"{c}-{p}" for c in ("explore", "local") for p in POINTS]
    + [f"{c}-{p}" for c in ("explore-thesis-censor", "local-continuous")
       for p in ("half", "twice")],
)
def test_killed_then_resumed_equals_uninterrupted(whole, tmp_path, command, point):
    """SIGKILL at this point, then the same command with --resume: tree.json (explore),
    summary.json and (local, which re-drives the same steps) events.jsonl equal the
    uninterrupted run's, and no temporary file is left behind."""
    reference, total = whole[command]
    out = tmp_path / "run"
    args = [*COMMANDS[command], "--out", str(out)]
    for kill in POINTS[point]:
        status = kill_at(
            args if kill is POINTS[point][0] else [*args, "--resume"], out, kill, total
        )
        if point != "all-events":  # there the run may finish before the kill lands
            assert status == -signal.SIGKILL
    code, err = finish(pathrev(*args, "--resume"))
    assert code == 0, err
    assert "Traceback" not in err
    assert _json(out / "summary.json") == _json(reference / "summary.json")
    if command.startswith("explore"):
        assert _json(out / "tree.json") == _json(reference / "tree.json")
    else:
        assert (out / "events.jsonl").read_bytes() == (reference / "events.jsonl").read_bytes()
    assert (out / "session.rrd").stat().st_size > 0
    assert sorted(p.name for p in out.iterdir() if p.name.startswith(".")) == []


@pytest.fixture
def faulty_robot():
    """A ``pathrev khepera-sim`` of the 1D world that reboots, garbles and drops replies."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "pathrev", "khepera-sim", "--scenario", S1D, "--seed", "4",
         "--reboot-every", "40:120", "--corrupt", "0.001", "--drop", "0.01", "--time-scale", "0"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        yield proc.stdout.readline().strip()
    finally:
        proc.terminate()
        proc.communicate(timeout=10)


ON_A_PORT = {
    "local": ["local", "--scenario", S1D, "--steps", "400", "--predictors", "IRR"],
    "explore": ["explore", "--no-progress", "--scenario", S1D, "--runs", "60", "--home", "virtual"],
}


@pytest.mark.parametrize("command", ["local", "explore"])
def test_killed_on_a_faulty_port_then_resumed_records_every_step_once(
    faulty_robot, tmp_path, command
):
    """On a robot's port with line faults, SIGKILL halfway, then the same command with
    --resume: the recorded prefix (with its 'line' fault events) is kept byte for byte and
    the session completes with every step once (local: steps 0..N-1; explore: each run's
    last attempt whole, a run the kill cut done again from its start)."""
    from pathrev.recording import read_events

    out = tmp_path / "run"
    args = [*ON_A_PORT[command], "--port", faulty_robot, "--timeout", "0.25", "--retries", "12",
            "--stall-time", "0.005", "--out", str(out)]  # fmt: skip
    proc = to_kill(*args)
    wait_for_lines(proc, out / "events.jsonl", 300)  # of some 600-800
    if proc.poll() is None:
        os.kill(proc.pid, signal.SIGKILL)
    finish(proc)
    assert proc.returncode == -signal.SIGKILL, "the run ended before the kill"
    prefix = (out / "events.jsonl").read_bytes()
    prefix = prefix[: prefix.rfind(b"\n") + 1]
    code, err = finish(pathrev(*args, "--resume"))
    assert code == 0, err
    assert (out / "events.jsonl").read_bytes().startswith(prefix)
    _, events = read_events(out)
    assert any(e["type"] == "line" for e in events)  # the faults were recorded
    actions = [e for e in events if e["type"] == "action"]
    if command == "local":
        assert [e["step"] for e in actions] == list(range(400))
        return
    last_start = {e["run"]: e["i"] for e in events if e["type"] == "run"}
    ends = {e["run"]: e for e in events if e["type"] == "run_end"}
    assert sorted(ends) == list(range(60))
    for r, end in ends.items():
        made = [(e["phase"], e["k"]) for e in actions if e["run"] == r and e["i"] > last_start[r]]
        n = len(end["sequence"])
        assert made == [("forward", k) for k in range(n)] + [("reverse", k) for k in range(n)]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"] == 60
    # On a port each run records the time it really took, beside a Khepera II's robot time.
    assert all(end["wall_s"] >= 0 for end in ends.values())
    assert summary["wall_time_s"] > 0 and summary["robot_time_s"] > 0
