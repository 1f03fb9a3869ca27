"""``pathrev sweep`` on the command line: a real small sweep, resume, and bad input as exit 2."""

from __future__ import annotations

import csv
import json
import socket
from pathlib import Path

import pytest
from waiting import wait_until

from pathrev import cli

ROOT = Path(__file__).resolve().parents[2]
LOCAL_1D = str(ROOT / "scenarios" / "local-1d.toml")


def _sweep(out, *extra, grid=("eps_rev=50,100",), seeds="0-1", steps="40"):
    argv = [
        "sweep",
        "--scenario",
        LOCAL_1D,
        "--seeds",
        seeds,
        "--steps",
        steps,
        "--out",
        str(out),
        "--workers",
        "2",
        "--no-progress",
    ]
    for g in grid:
        argv += ["--grid", g]
    return cli.main([*argv, *extra])


def test_sweep_writes_rows_and_names_the_best(tmp_path, capsys):
    """Two thresholds x two seeds: four rows, the recording, the best threshold per predictor, and
    a predictor the grid does not affect said to be so."""
    assert _sweep(tmp_path, grid=("eps_rev=0,inf",), steps="100") == 0
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    pairs = [(r["local.eps_rev"], r["seed"]) for r in rows]
    assert pairs == [("0", "0"), ("0", "1"), ("inf", "0"), ("inf", "1")]
    assert all(0 <= float(r["IRR.success_rate"]) <= 1 for r in rows)
    assert (tmp_path / "sweep.rrd").exists()
    out = capsys.readouterr().out
    assert "4 runs" in out and "best IRR.success_rate" in out
    assert "RND.success_rate" in out and "for every combination" in out  # RND ignores eps_rev


def test_objective_picks_the_figure_ranked_and_the_csv_has_every_score(tmp_path, capsys):
    """--objective balanced_accuracy ranks by it; the table has the scores of every predictor,
    the Brier score for IRR (a continuous verdict) and none for MAJ."""
    assert _sweep(tmp_path, "--objective", "balanced_accuracy", steps="150") == 0
    out = capsys.readouterr().out
    assert "IRR.balanced_accuracy" in out and "IRR.success_rate" not in out
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    for col in ("IRR.balanced_accuracy", "IRR.precision", "IRR.recall", "IRR.brier"):
        assert all(r[col] != "" for r in rows), col
    assert all(0 <= float(r["IRR.balanced_accuracy"]) <= 1 for r in rows)
    assert "MAJ.brier" not in rows[0]


def test_same_command_resumes_without_rerunning(tmp_path):
    """Run again, the sweep finds every run done and rewrites the same table."""
    assert _sweep(tmp_path) == 0
    table = (tmp_path / "results.csv").read_bytes()
    stamps = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "runs").glob("*.json")}
    assert _sweep(tmp_path) == 0
    assert (tmp_path / "results.csv").read_bytes() == table
    assert {p.name: p.stat().st_mtime_ns for p in (tmp_path / "runs").glob("*.json")} == stamps


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize(
    ("kwargs", "extra", "message"),
    [
        ({"grid": ("local.eps_rv=1,2",)}, (), "unknown key 'local.eps_rv'"),
        ({"grid": ("eps_rev=200:100:10",)}, (), "is empty"),
        ({"seeds": "4-2"}, (), "--seeds '4-2': empty range"),
        (
            {},
            ("--engine", "ray", "--address", f"127.0.0.1:{_closed_port()}"),
            "cannot reach a Ray cluster",
        ),
        ({}, ("--address", "127.0.0.1:6379"), "--address ADDR is for the Ray engine"),
        ({}, ("--objective", "speed"), "--objective 'speed': unknown figure"),
        (
            {"grid": ("local.logical=sum,max",)},
            (),
            "logical",
        ),
    ],
    ids=[
        "unknown-key",
        "empty-range",
        "empty-seed-range",
        "unreachable-ray",
        "address-without-ray",
        "unknown-objective",
        "unknown-logical",
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, kwargs, extra, message):
    """Bad input: exit 2, one stderr line naming the problem, and nothing written to --out."""
    assert _sweep(tmp_path / "out", *extra, **kwargs) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_resume_with_another_grid_is_exit_2(tmp_path, capsys):
    """The same --out with other parameters is refused."""
    assert _sweep(tmp_path, grid=("eps_rev=50",), seeds="0") == 0
    capsys.readouterr()
    assert _sweep(tmp_path, grid=("eps_rev=60",), seeds="0") == 2
    assert "grid differs" in capsys.readouterr().err


def test_missing_scenario_is_exit_2(tmp_path, capsys):
    """A scenario file that does not exist is named in the error."""
    assert (
        cli.main(
            [
                "sweep",
                "--scenario",
                str(tmp_path / "nope.toml"),
                "--seeds",
                "0",
                "--out",
                str(tmp_path / "o"),
            ]
        )
        == 2
    )
    assert "nope.toml" in capsys.readouterr().err


def test_a_killed_sweep_resumes_to_the_uninterrupted_table(tmp_path):
    """Killed (SIGKILL, workers too) once some runs are saved, the same command completes the
    sweep and writes the table of an uninterrupted one; no half-written run file is left."""
    import os
    import signal
    import subprocess
    import sys

    argv = [
        sys.executable,
        "-m",
        "pathrev",
        "sweep",
        "--scenario",
        LOCAL_1D,
        "--grid",
        "eps_rev=25,100",
        "--seeds",
        "0-5",
        "--steps",
        "200",
        "--workers",
        "2",
        "--no-progress",
    ]
    # The sweep to cut runs at a lower priority (nice 10, its workers too) than this test,
    # which waits for its first saved run: on a loaded machine the waiting test gets the CPU
    # before the sweep can finish its other 11 runs, so the kill always comes mid-sweep.
    proc = subprocess.Popen(
        ["nice", "-n", "10", *argv, "--out", str(tmp_path / "cut")],  # nice execs: same pid
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    runs = tmp_path / "cut" / "runs"
    # Wait for the first saved run (an event, not a time); 11 more runs are left to cut.
    wait_until(
        lambda: proc.poll() is not None or list(runs.glob("*.json")),
        600,
        "the sweep saved no run in 600 s",
    )
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    saved = list(runs.glob("*.json"))
    assert 0 < len(saved) < 12, "the kill came too late to cut the sweep"
    for p in saved:  # every result file is whole (results appear by rename only) ...
        json.loads(p.read_text())
    assert not (tmp_path / "cut" / "results.csv").exists()
    subprocess.run([*argv, "--out", str(tmp_path / "cut")], check=True, capture_output=True)
    # ... and a temporary file the kill may have cut (on a loaded machine the window between
    # writing and renaming is wide) is gone once the sweep has been resumed.
    assert not [p for p in runs.iterdir() if p.name.startswith(".")]
    subprocess.run([*argv, "--out", str(tmp_path / "whole")], check=True, capture_output=True)
    assert (tmp_path / "cut" / "results.csv").read_bytes() == (
        tmp_path / "whole" / "results.csv"
    ).read_bytes()


def test_explorer_scenario_sweep(tmp_path, capsys):
    """An explorer scenario sweeps the explorer: one row per run with its exploration figures."""
    argv = [
        "sweep",
        "--scenario",
        str(ROOT / "scenarios" / "box.toml"),
        "--grid",
        "explore.eps_local=100,200",
        "--seeds",
        "0",
        "--runs",
        "3",
        "--workers",
        "2",
        "--no-progress",
        "--out",
        str(tmp_path),
    ]
    assert cli.main(argv) == 0
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert [r["explore.eps_local"] for r in rows] == ["100", "200"]
    assert all(r["explore.runs"] == "3" for r in rows)
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("2 runs: ")
    safe = [float(r["explore.safe"]) for r in rows]
    assert lines[1] == (
        f"explore, mean of 2 runs: {sum(float(r['explore.nodes']) for r in rows) / 2:.1f} nodes, "
        f"{sum(safe) / 2:.1f} safe, "
        f"{sum(float(r['explore.irreversible_frontier']) for r in rows) / 2:.1f} "
        f"irreversible frontier, {sum(float(r['explore.collisions']) for r in rows) / 2:.1f} "
        "collisions"
    )
    best = [line for line in lines if "explore.safe" in line]
    assert len(best) == 1
    if safe[0] != safe[1]:
        top = rows[safe.index(max(safe))]["explore.eps_local"]
        assert best[0].startswith("most explore.safe") and f"explore.eps_local={top}" in best[0]


def test_keep_runs_keeps_recordings_and_only_them(tmp_path):
    """--keep-runs leaves each run's recording under runs/<grid values and seed>/, without a
    session.rrd."""
    assert _sweep(tmp_path, "--keep-runs", grid=("eps_rev=50",), seeds="0-1") == 0
    kept = sorted(p.name for p in (tmp_path / "runs").iterdir() if p.is_dir())
    assert kept == ["eps_rev=50,seed=0", "eps_rev=50,seed=1"]
    assert all((tmp_path / "runs" / k / "local" / "events.jsonl").exists() for k in kept)
    assert not list((tmp_path / "runs").rglob("*.rrd"))
