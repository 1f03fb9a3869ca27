"""``pathrev explore``: the default job's files, the contract of tree.json, resuming, bad input."""

from __future__ import annotations

import io
import json
import shutil
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

from pathrev import cli
from pathrev.explorer.tree import CONTRACT
from pathrev.recording import read_events


def explore(*args: str) -> int:
    return cli.main(["explore", "--no-progress", *args])


@pytest.fixture(scope="module")
def session(tmp_path_factory) -> Path:
    """One uninterrupted session of 30 runs on the default box."""
    out = tmp_path_factory.mktemp("explore") / "full"
    assert explore("--runs", "30", "--seed", "5", "--out", str(out)) == 0
    return out


def test_default_explore_writes_the_recording(tmp_path, monkeypatch, capsys):
    """With no scenario it explores the embedded box into recordings/<time-stamp>/ and says
    where the recording is, how to open it, and what it found."""
    monkeypatch.chdir(tmp_path)
    assert cli.main(["explore", "--runs", "12"]) == 0
    (folder,) = (tmp_path / "recordings").iterdir()
    for name in ("events.jsonl", "tree.json", "summary.json", "session.rrd"):
        assert (folder / name).stat().st_size > 0, name
    captured = capsys.readouterr()
    out = captured.out
    assert "\r" not in captured.err  # stderr is no terminal here: no progress bar frames
    assert len(out.splitlines()) == 4 and "robot time" in out
    assert f"rerun {Path('recordings') / folder.name / 'session.rrd'}" in out
    assert "12 runs (directed)" in out and "nodes" in out and "safe" in out
    assert "irreversible frontier" in out and "whose sequence collided" in out
    assert "predictor IRR: balanced accuracy" in out
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["robot_time_s"] > 0 and summary["wall_time_s"] is None  # the simulator
    assert f"robot time {summary['robot_time_s']:.1f} s" in out  # 12 runs: under a minute
    header, events = read_events(folder)
    assert header["kind"] == "explore" and header["runs"] == 12 and header["seed"] == 0
    assert header["scenario"]["world"]["home"] == [40, 310, 0]
    assert sum(e["type"] == "run_end" for e in events) == 12


def test_tree_json_is_node_link_data_with_the_contract_attributes(session):
    """tree.json is networkx node_link_data; every node has the contract's attributes."""
    import networkx as nx

    data = json.loads((session / "tree.json").read_text())
    G = nx.node_link_graph(data, edges="edges")
    assert G.number_of_nodes() == len(data["nodes"]) > 1
    for node in data["nodes"]:
        for key in CONTRACT:
            assert key in node, key
        assert node["recursive"] in (True, False, None)
    tested = [n for n in data["nodes"] if n["visits"] > 0]
    assert tested and all(len(n["pose"]) == 3 and isinstance(n["local"], bool) for n in tested)
    assert data["nodes"][0]["sequence"] == [] and data["nodes"][0]["recursive"] is True


def test_summary_json_counts_the_session(session):
    """summary.json matches the events it derives from."""
    summary = json.loads((session / "summary.json").read_text())
    _, events = read_events(session)
    ends = [e for e in events if e["type"] == "run_end"]
    assert summary["kind"] == "explore" and summary["runs"] == 30
    assert summary["collision_runs"] == sum(e["collisions"] > 0 for e in ends)
    assert summary["nodes"] == len(json.loads((session / "tree.json").read_text())["nodes"]) - 1


def _cut(src: Path, dst: Path, keep_events: int, torn: bool = False) -> None:
    dst.mkdir()
    lines = (src / "events.jsonl").read_bytes().split(b"\n")
    text = b"\n".join(lines[: keep_events + 1]) + b"\n"
    if torn:
        text += lines[keep_events + 1][: len(lines[keep_events + 1]) // 2]
    (dst / "events.jsonl").write_bytes(text)


def _event_index(src: Path, predicate) -> int:
    _, events = read_events(src)
    return next(i for i, e in enumerate(events) if predicate(e))


@pytest.mark.parametrize(
    "where",
    ["header-only", "after-a-run", "inside-a-run", "torn-line", "before-end", "complete"],
)
def test_resume_after_a_cut_gives_the_same_tree(session, tmp_path, where):
    """A session cut anywhere and resumed ends with the tree.json of the uninterrupted one."""
    _, events = read_events(session)
    n = len(events)
    keep, torn = {
        "header-only": (0, False),
        "after-a-run": (
            _event_index(session, lambda e: e["type"] == "run_end" and e["run"] == 9) + 1,
            False,
        ),
        "inside-a-run": (
            _event_index(session, lambda e: e["type"] == "test" and e["run"] == 17),
            False,
        ),
        "torn-line": (
            _event_index(session, lambda e: e["type"] == "action" and e["run"] == 22),
            True,
        ),
        "before-end": (n - 1, False),
        "complete": (n, False),
    }[where]
    out = tmp_path / "cut"
    _cut(session, out, keep, torn)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the torn line is dropped with a warning
        assert explore("--resume", "--out", str(out)) == 0
    assert json.loads((out / "tree.json").read_text()) == json.loads(
        (session / "tree.json").read_text()
    )
    assert (out / "session.rrd").stat().st_size > 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary == json.loads((session / "summary.json").read_text())


def test_resume_of_a_folder_without_recording_exits_2(tmp_path, capsys):
    """--resume on a folder that holds no recording is a clear error, exit 2, nothing written."""
    assert explore("--resume", "--out", str(tmp_path / "nothing")) == 2
    err = capsys.readouterr().err
    assert "nothing to resume" in err and err.count("\n") == 1
    assert not (tmp_path / "nothing").exists()


def test_resume_needs_out_and_keeps_the_recorded_settings(session, tmp_path, capsys):
    """--resume without --out, or with a new seed, is a usage error (exit 2)."""
    assert explore("--resume") == 2
    assert "--out" in capsys.readouterr().err
    copy = tmp_path / "copy"
    shutil.copytree(session, copy)
    assert explore("--resume", "--out", str(copy), "--seed", "9") == 2
    assert "cannot be changed" in capsys.readouterr().err


def test_existing_recording_is_not_overwritten(session, capsys):
    """Exploring into a folder that already holds a recording is refused (exit 2)."""
    before = (session / "events.jsonl").read_bytes()
    assert explore("--runs", "3", "--out", str(session)) == 2
    assert "already" in capsys.readouterr().err
    assert (session / "events.jsonl").read_bytes() == before


WORLD = "[world]\narena = [[0, 0], [500, 0], [500, 350], [0, 350]]\nhome = [40, 310, 0]\n"


@pytest.mark.parametrize(
    "body, message",
    [
        (WORLD + "[explore]\np_novel = 2\n", "explore.p_novel"),
        (WORLD + '[explore]\nactions = ["a5", "a9"]\n', "explore.actions"),
        (WORLD + "[explore]\nrunz = 3\n", "explore.runz"),
    ],
    ids=["p_novel-above-1", "unknown-action", "unknown-key"],
)
def test_bad_explore_table_exits_2_naming_the_key(tmp_path, capsys, body, message):
    """A bad [explore] table is one line naming file and key, exit 2, no recording."""
    path = tmp_path / "bad.toml"
    path.write_text(body)
    assert explore("--scenario", str(path), "--out", str(tmp_path / "out")) == 2
    err = capsys.readouterr().err
    assert message in err and "bad.toml" in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


def test_territorial_flag_is_recorded(tmp_path):
    """--territorial is part of the session's header, so a resume keeps it."""
    out = tmp_path / "t"
    assert explore("--runs", "5", "--territorial", "--out", str(out)) == 0
    header, _ = read_events(out)
    assert header["options"]["territorial"] is True
    assert json.loads((out / "summary.json").read_text())["territorial"] is True


def test_viewer_that_cannot_start_is_one_line_exit_2(tmp_path, monkeypatch, capsys):
    """--viewer where the viewer cannot open a window: its reason in one line, exit 2, no folder."""
    from pathrev.viz import maps

    fake = tmp_path / "rerun"
    fake.write_text(
        "#!/bin/sh\necho 'Error: winit: neither WAYLAND_DISPLAY nor DISPLAY is set.' >&2\nexit 1\n"
    )
    fake.chmod(0o755)
    monkeypatch.setattr(maps, "viewer_binary", lambda: fake)
    assert explore("--runs", "3", "--viewer", "--out", str(tmp_path / "v")) == 2
    err = capsys.readouterr().err
    assert "cannot open the viewer" in err and "DISPLAY" in err and err.count("\n") == 1
    assert "web viewer" in err and "--connect 127.0.0.1:9876" in err  # what to do instead
    assert not (tmp_path / "v").exists()


def test_missing_port_exits_2_and_records_nothing(tmp_path, capsys):
    """--port naming no device: one line, exit 2, no recording folder."""
    assert (
        explore(
            "--port", str(tmp_path / "no-such-tty"), "--runs", "2", "--out", str(tmp_path / "p")
        )
        == 2
    )
    err = capsys.readouterr().err
    assert "no-such-tty" in err and err.count("\n") == 1
    assert not (tmp_path / "p").exists()


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_shows_on_a_terminal_only(tmp_path, monkeypatch):
    """On a terminal the bar is drawn on stderr, labelled 'explore'; --no-progress hides it."""
    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    assert cli.main(["explore", "--runs", "3", "--out", str(tmp_path / "a")]) == 0
    assert "explore" in term.getvalue() and "\r" in term.getvalue()
    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    assert explore("--runs", "3", "--out", str(tmp_path / "b")) == 0
    assert term.getvalue() == ""


@pytest.mark.parametrize("address", ["localhost", "localhost:99999", "ftp://h:1", "a b:1"])
def test_malformed_connect_address_is_one_line_exit_2(tmp_path, capsys, address):
    """--connect with an address that is no viewer's: one line, exit 2, nothing recorded."""
    with pytest.raises(SystemExit) as info:
        explore("--runs", "2", "--connect", address, "--out", str(tmp_path / "c"))
    err = capsys.readouterr().err
    assert info.value.code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert "HOST:PORT" in err and not (tmp_path / "c").exists()


def test_two_sessions_in_the_same_second_get_two_folders(tmp_path, monkeypatch, capsys):
    """Default folders are named by the second; a second session in that second gets '-2'."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(time, "strftime", lambda fmt, *a: "20260101-000000")
    assert explore("--runs", "3") == 0 and explore("--runs", "4") == 0
    folders = sorted(p.name for p in (tmp_path / "recordings").iterdir())
    assert folders == ["20260101-000000", "20260101-000000-2"]
    for name, runs in zip(folders, (3, 4), strict=True):
        assert read_events(tmp_path / "recordings" / name)[0]["runs"] == runs
        assert (tmp_path / "recordings" / name / "session.rrd").stat().st_size > 0


def test_concurrent_default_sessions_both_complete(tmp_path):
    """Two processes started together without --out: each completes its own recording."""
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", "pathrev", "explore", "--runs", "5", "--seed", str(seed)],
            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )
        for seed in (1, 2)
    ]  # fmt: skip
    results = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], results
    folders = list((tmp_path / "recordings").iterdir())
    assert len(folders) == 2
    assert sorted(read_events(f)[0]["seed"] for f in folders) == [1, 2]
    for f in folders:
        assert sorted(p.name for p in f.iterdir()) == [
            "events.jsonl", "session.rrd", "summary.json", "tree.json"
        ]  # fmt: skip
        assert "WARN" not in results[0][1] + results[1][1]  # Rerun's Rust logging stays quiet


def test_resume_of_a_finished_session_says_so_at_once(session, tmp_path, capsys):
    """--resume on a finished session: 'nothing to do', exit 0, the recording untouched."""
    copy = tmp_path / "done"
    shutil.copytree(session, copy)
    before = {p.name: p.read_bytes() for p in copy.iterdir()}
    assert explore("--resume", "--out", str(copy)) == 0
    out = capsys.readouterr().out
    assert out.startswith("nothing to do: the session in") and "finished (30 runs)" in out
    assert {p.name: p.read_bytes() for p in copy.iterdir()} == before


def test_two_sessions_on_one_out_folder_one_is_refused(tmp_path):
    """Two processes started together on the same --out: one records, the other says so in one
    line with exit 2, and the recording is whole (its session.rrd too)."""
    out = tmp_path / "shared"
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", "pathrev", "explore", "--runs", "20", "--seed", str(seed),
             "--out", str(out)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )
        for seed in (1, 2)
    ]  # fmt: skip
    results = [p.communicate(timeout=300) for p in procs]
    assert sorted(p.returncode for p in procs) == [0, 2], results
    loser = results[[p.returncode for p in procs].index(2)][1]
    assert loser.count("\n") == 1 and "already there" in loser and "Traceback" not in loser
    winner = [p.returncode for p in procs].index(0) + 1
    header, events = read_events(out)
    assert header["seed"] == winner and sum(e["type"] == "run_end" for e in events) == 20
    assert sorted(p.name for p in out.iterdir()) == [
        "events.jsonl", "session.rrd", "summary.json", "tree.json"
    ]  # fmt: skip
    from rerun.chunk import RrdReader

    assert RrdReader(str(out / "session.rrd")).stream().collect() is not None


def test_connect_to_no_viewer_is_one_line_exit_2_before_recording(tmp_path, capsys):
    """--connect HOST:PORT where nothing listens: said at once, exit 2, no folder."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    assert (
        explore("--runs", "2", "--connect", f"127.0.0.1:{port}", "--out", str(tmp_path / "n")) == 2
    )
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no Rerun viewer answers" in err
    assert not (tmp_path / "n").exists()


@pytest.mark.parametrize(
    "argv, key",
    [
        (["--strategy", "spiral"], "--strategy"),
        (["--predictor", "IRR9"], "--predictor"),
        (["--censor", "REX"], "--censor"),
        (["--predictor", "REW", "--censor", "IRR"], "--censor"),
        (["--scenario", "BAD"], "explore.directed.wall_radius"),
    ],
    ids=["strategy", "predictor", "censor", "two-predictors", "strategy-parameter"],
)
def test_bad_strategy_or_predictor_is_one_line_and_writes_nothing(tmp_path, capsys, argv, key):
    """An unknown strategy or predictor, or a bad strategy parameter: one line naming it, exit
    2, and no recording folder."""
    bad = tmp_path / "bad.toml"
    box = (Path(__file__).parents[2] / "scenarios" / "box.toml").read_text()
    bad.write_text(box + "\n[explore.directed]\nwall_radius = -1\n")
    argv = [str(bad) if a == "BAD" else a for a in argv]
    out = tmp_path / "out"
    try:
        code = cli.main(["explore", *argv, "--runs", "3", "--out", str(out)])
    except SystemExit as exit_:
        code = exit_.code
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and key in err, err
    assert "Traceback" not in err and not out.exists()
