"""Coverage over a session: the walls found, run after run, end at the tree's figure."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pathrev.explorer import coverage, session
from pathrev.recording import read_events
from pathrev.scenarios import load


def test_walls_found_by_run_ends_at_the_trees_figure(tmp_path):
    """Replayed in the order runs happened, the share of the wall band found never falls, and
    after the last run it is what the finished tree measures."""
    scenario = load(None)
    session.run(scenario, out=tmp_path, seed=2, runs=60)
    tree = json.loads((tmp_path / "tree.json").read_text())
    _, events = read_events(tmp_path)
    ends = [e for e in events if e["type"] == "run_end"]
    runs, share = coverage.walls_found_by_run(scenario.world, ends)
    assert runs == list(range(60)) and np.all(np.diff(share) >= 0)
    final = coverage.measure(scenario.world, tree["nodes"]).walls_found
    assert final > 0 and share[-1] == pytest.approx(final)


def test_the_coverage_benchmark_times_a_session_as_the_session_does(monkeypatch):
    """``benchmarks/coverage.py``'s figures of one session: its robot time until the walls goal
    (if reached) is part of the session's own ``robot_time_s``, counted by the same model."""
    import importlib.util
    import sys
    from pathlib import Path

    bench = Path(__file__).resolve().parents[2] / "benchmarks"
    monkeypatch.syspath_prepend(str(bench))
    spec = importlib.util.spec_from_file_location("pathrev_coverage_bench", bench / "coverage.py")
    module = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "pathrev_coverage_bench", module)
    spec.loader.exec_module(module)
    row = module.one("box", "directed", 0, 40)
    assert row["robot_time_s"] > 0 and 0 < row["visited"] <= 1
    to_walls = row["robot_s_to_walls_0.8"]
    assert to_walls is None or 0 < to_walls <= row["robot_time_s"] + 1e-6
