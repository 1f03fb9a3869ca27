"""``pathrev local``: a recorded run in a folder; bad input is one line, exit 2, nothing written."""

from __future__ import annotations

import io
import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pathrev import cli

ROOT = Path(__file__).resolve().parents[2]
S1D = str(ROOT / "scenarios" / "local-1d.toml")
BOX = str(ROOT / "scenarios" / "box.toml")


def local(*args: str) -> int:
    return cli.main(["local", *args])


def test_run_writes_the_recording_and_says_where(tmp_path, capsys):
    """A run writes events.jsonl, summary.json and session.rrd, and prints how to open it."""
    out = tmp_path / "run"
    assert (
        local(
            "--scenario",
            S1D,
            "--steps",
            "61",
            "--seed",
            "3",
            "--out",
            str(out),
            "--predictors",
            "IRR,RND",
        )
        == 0
    )
    assert sorted(p.name for p in out.iterdir()) == ["events.jsonl", "session.rrd", "summary.json"]
    summary = json.loads((out / "summary.json").read_text())
    assert (
        summary["kind"] == "local"
        and summary["steps"] == 61
        and list(summary["predictors"]) == ["IRR", "RND"]
    )
    assert set(summary["predictors"]["IRR"]) >= {
        "success_rate",
        "predictions",
        "abstentions",
        "windows",
    }
    printed = capsys.readouterr().out
    assert f"rerun {out / 'session.rrd'}" in printed


def test_default_folder_is_under_recordings(tmp_path, monkeypatch):
    """Without --out the run goes to recordings/<time-stamp>/ of the working folder."""
    monkeypatch.chdir(tmp_path)
    assert local("--scenario", S1D, "--steps", "6", "--predictors", "RND") == 0
    (folder,) = (tmp_path / "recordings").iterdir()
    assert (folder / "summary.json").exists()


def test_censor_flag_is_recorded(tmp_path):
    """--censor runs the censor and says so in the summary."""
    out = tmp_path / "c"
    assert (
        local(
            "--scenario",
            S1D,
            "--steps",
            "90",
            "--out",
            str(out),
            "--predictors",
            "IRR",
            "--censor",
            "IRR",
        )
        == 0
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["censor"] == "IRR" and summary["refused"] >= 0


def test_resume_from_the_command_line(tmp_path):
    """A cut recording resumed with --resume ends as the uninterrupted run."""
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    args = ["--scenario", S1D, "--steps", "120", "--seed", "4", "--predictors", "IRR,REW2"]
    assert local(*args, "--out", str(whole)) == 0
    lines = (whole / "events.jsonl").read_bytes().split(b"\n")
    cut.mkdir()
    (cut / "events.jsonl").write_bytes(b"\n".join(lines[:77]) + b"\n")
    assert local("--resume", "--out", str(cut)) == 0
    assert (cut / "events.jsonl").read_bytes() == (whole / "events.jsonl").read_bytes()
    assert (cut / "summary.json").read_text() == (whole / "summary.json").read_text()


@pytest.mark.parametrize(
    "args, says",
    [
        (["--scenario", "no-such.toml", "--out", "OUT"], "no-such.toml"),
        (["--scenario", S1D, "--predictors", "IRR,NOPE", "--out", "OUT"], "'NOPE'"),
        (["--scenario", S1D, "--censor", "NOPE", "--out", "OUT"], "'NOPE'"),
        (["--scenario", BOX, "--out", "OUT"], "no [local] table"),
        (["--out", "OUT"], "--scenario"),
        (["--resume"], "--out"),
    ],
    ids=[
        "missing-scenario",
        "unknown-predictor",
        "unknown-censor",
        "no-local-table",
        "no-scenario",
        "resume-without-out",
    ],
)
def test_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, args, says):
    """Bad input is one stderr line naming the culprit, exit 2, and no output folder."""
    out = tmp_path / "out"
    assert local(*[str(out) if a == "OUT" else a for a in args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and says in err
    assert not out.exists()


def test_resume_of_an_empty_folder_exits_2(tmp_path, capsys):
    """--resume on a folder without a recording is a clear error, exit 2."""
    assert local("--resume", "--out", str(tmp_path)) == 2
    assert "no recording to resume" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_existing_recording_is_not_overwritten(tmp_path, capsys):
    """A folder that holds a recording is refused without --resume and left as it was."""
    out = tmp_path / "r"
    assert local("--scenario", S1D, "--steps", "9", "--out", str(out), "--predictors", "RND") == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()
    assert local("--scenario", S1D, "--steps", "9", "--out", str(out)) == 2
    assert "already there" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_resume_refuses_other_settings(tmp_path, capsys):
    """A resumed run keeps its own seed: another --seed is an error."""
    out = tmp_path / "r"
    assert (
        local(
            "--scenario",
            S1D,
            "--steps",
            "9",
            "--seed",
            "1",
            "--out",
            str(out),
            "--predictors",
            "RND",
        )
        == 0
    )
    capsys.readouterr()
    assert local("--resume", "--out", str(out), "--seed", "2") == 2
    assert "--seed" in capsys.readouterr().err


def test_resume_can_extend_but_not_shorten(tmp_path, capsys):
    """--resume --steps N goes on to N actions; fewer than recorded is an error."""
    out = tmp_path / "r"
    assert local("--scenario", S1D, "--steps", "30", "--out", str(out), "--predictors", "RND") == 0
    assert local("--resume", "--out", str(out), "--steps", "20") == 2
    assert "already has 30 actions" in capsys.readouterr().err
    assert local("--resume", "--out", str(out), "--steps", "45") == 0
    assert json.loads((out / "summary.json").read_text())["steps"] == 45


def test_bad_steps_exit_2_without_traceback(tmp_path):
    """The real command: a bad --steps is argparse's usage error, exit 2."""
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pathrev",
            "local",
            "--scenario",
            S1D,
            "--steps",
            "0",
            "--out",
            str(tmp_path / "x"),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and "--steps" in proc.stderr
    assert not (tmp_path / "x").exists()


@pytest.fixture
def virtual_khepera():
    """A ``pathrev khepera-sim`` of the 1D scenario on a pty; yields its path, stops it afterwards."""
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pathrev",
            "khepera-sim",
            "--scenario",
            S1D,
            "--seed",
            "1",
            "--baud",
            "115200",
            "--time-scale",
            "0",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        yield proc.stdout.readline().strip()
    finally:
        proc.terminate()
        proc.wait(timeout=10)
        proc.stdout.close()
        proc.stderr.close()


def test_run_on_a_port(tmp_path, virtual_khepera):
    """--port drives a (virtual) Khepera through the serial protocol; the run is recorded alike."""
    out = tmp_path / "k"
    assert (
        local(
            "--scenario",
            S1D,
            "--port",
            virtual_khepera,
            "--baud",
            "115200",
            "--steps",
            "12",
            "--out",
            str(out),
            "--predictors",
            "IRR,RND",
        )
        == 0
    )
    summary = json.loads((out / "summary.json").read_text())
    header = json.loads((out / "events.jsonl").read_text().split("\n")[0])
    assert summary["steps"] == 12 and header["environment"] == f"khepera:{virtual_khepera}"


@pytest.mark.slow
def test_resume_on_a_port_serves_the_prefix_from_the_recording(tmp_path, virtual_khepera):
    """Resumed on a port, the recorded prefix is kept as it was and the robot does the rest."""
    out = tmp_path / "k"
    args = ["--port", virtual_khepera, "--baud", "115200", "--predictors", "IRR"]
    assert local("--scenario", S1D, *args, "--steps", "30", "--out", str(out)) == 0
    lines = (out / "events.jsonl").read_bytes().split(b"\n")
    (out / "events.jsonl").write_bytes(b"\n".join(lines[:20]) + b"\n")
    assert local("--resume", "--out", str(out), *args[:4]) == 0
    again = (out / "events.jsonl").read_bytes().split(b"\n")
    assert again[:20] == lines[:20]
    assert json.loads((out / "summary.json").read_text())["steps"] == 30


def test_viewer_that_cannot_start_exits_2_and_writes_nothing(tmp_path, monkeypatch, capsys):
    """--viewer where no viewer can open: one line, exit 2, no recording folder."""
    from pathrev.viz import stream

    fake = tmp_path / "rerun"
    fake.write_text("#!/bin/sh\necho 'Error: no DISPLAY is set.' >&2\nexit 1\n")
    fake.chmod(0o755)
    monkeypatch.setattr(stream, "viewer_binary", lambda: fake)
    out = tmp_path / "v"
    assert local("--scenario", S1D, "--steps", "6", "--viewer", "--out", str(out)) == 2
    err = capsys.readouterr().err
    assert "cannot open the viewer" in err and err.count("\n") == 1
    assert not out.exists()


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_is_labelled_and_can_be_turned_off(tmp_path, monkeypatch):
    """On a terminal the bar is labelled 'local'; --no-progress hides it; never on a pipe."""
    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    assert local("--scenario", S1D, "--steps", "9", "--out", str(tmp_path / "a")) == 0
    assert "local:" in term.getvalue() and "action" in term.getvalue()
    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    argv = ["--scenario", S1D, "--steps", "9", "--out", str(tmp_path / "b"), "--no-progress"]
    assert local(*argv) == 0
    assert term.getvalue() == ""


def test_runs_in_the_same_second_get_their_own_folders(tmp_path, monkeypatch, capsys):
    """Two runs without --out in one second: two folders, the second '-2'."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(time, "strftime", lambda fmt, *a: "20260101-000000")
    assert local("--scenario", "local-1d", "--steps", "6") == 0
    assert local("--scenario", "local-1d", "--steps", "9") == 0
    folders = sorted((tmp_path / "recordings").iterdir())
    assert [f.name for f in folders] == ["20260101-000000", "20260101-000000-2"]
    steps = [json.loads((f / "summary.json").read_text())["steps"] for f in folders]
    assert steps == [6, 9]


def test_summary_lines_count_in_the_singular_and_plural(tmp_path, capsys):
    """'1 action': numbers agree with their nouns (the table's columns count predictions)."""
    from pathrev.cli.local import _print_summary

    summary = {
        "predictors": {"IRR": {"success_rate": 0.5, "predictions": 1, "abstentions": 2}},
        "collisions": 1, "steps": 1, "collisions_per_1000": 1000.0,
    }  # fmt: skip
    _print_summary(summary, tmp_path)
    out = capsys.readouterr().out
    assert "1 of 1 action " in out
    row = next(line for line in out.splitlines() if line.startswith("IRR"))
    assert row.split()[-2:] == ["1", "2"]  # predictions, abstentions


def test_malformed_connect_is_one_line_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        local("--scenario", S1D, "--connect", "localhost", "--out", str(tmp_path / "c"))
    err = capsys.readouterr().err
    assert info.value.code == 2 and err.count("\n") == 1 and "HOST:PORT" in err
    assert not (tmp_path / "c").exists()


def test_resume_of_a_finished_run_says_so_at_once(tmp_path, capsys):
    """--resume on a finished run: 'nothing to do', exit 0, the recording untouched; with more
    --steps it goes on."""
    out = tmp_path / "done"
    assert local("--scenario", S1D, "--steps", "12", "--out", str(out)) == 0
    capsys.readouterr()
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert local("--resume", "--out", str(out)) == 0
    assert capsys.readouterr().out.startswith(f"nothing to do: the run in {out}/ is finished")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert local("--resume", "--out", str(out), "--steps", "15") == 0
    assert json.loads((out / "summary.json").read_text())["steps"] == 15
