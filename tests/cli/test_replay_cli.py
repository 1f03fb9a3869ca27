"""``pathrev replay``: a recording through predictors again; events.jsonl is only read."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pathrev import cli

ROOT = Path(__file__).resolve().parents[2]
S1D = str(ROOT / "scenarios" / "local-1d.toml")


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    out = tmp_path_factory.mktemp("rec") / "run"
    assert (
        cli.main(
            [
                "local",
                "--scenario",
                S1D,
                "--steps",
                "240",
                "--seed",
                "2",
                "--out",
                str(out),
                "--predictors",
                "IRR,REW,RND",
            ]
        )
        == 0
    )
    return out


def replay(*args: str) -> int:
    return cli.main(["replay", *args])


def test_replay_in_place_gives_the_same_summary(recording):
    """Replaying with the run's parameters rewrites an identical summary.json; events untouched."""
    events = (recording / "events.jsonl").read_bytes()
    summary = (recording / "summary.json").read_text()
    assert replay(str(recording)) == 0
    assert (recording / "summary.json").read_text() == summary
    assert (recording / "events.jsonl").read_bytes() == events
    assert (recording / "session.rrd").stat().st_size > 0


def test_replay_with_other_parameters_elsewhere(recording, tmp_path):
    """--set changes the predictions; --out writes there and leaves the recording's folder alone."""
    before = {p.name: p.read_bytes() for p in recording.iterdir()}
    out = tmp_path / "tight"
    assert replay(str(recording), "--set", "eps_rev=5", "--set", "k=1", "--out", str(out)) == 0
    assert {p.name: p.read_bytes() for p in recording.iterdir()} == before
    old = json.loads(before["summary.json"])
    new = json.loads((out / "summary.json").read_text())
    assert new["overrides"] == {"eps_rev": 5, "k": 1} and new["params"]["eps_rev"] == 5.0
    assert new["predictors"]["IRR"] != old["predictors"]["IRR"]
    assert sorted(p.name for p in out.iterdir()) == ["events.jsonl", "session.rrd", "summary.json"]


def test_out_is_a_recording_of_its_own(recording, tmp_path, capsys):
    """DIR2 holds its own events.jsonl: replaying DIR2 gives DIR2's predictions again, render
    rebuilds its session.rrd, and the header says what it replays."""
    from pathrev.recording import read_events

    out = tmp_path / "own"
    assert (
        replay(str(recording), "--set", "eps_rev=5", "--predictors", "IRR,MAJ", "--out", str(out))
        == 0
    )
    assert "recording: " + str(out) + "/ (events.jsonl, summary.json, session.rrd)" in (
        capsys.readouterr().out
    )
    first = json.loads((out / "summary.json").read_text())
    header, events = read_events(out)
    assert header["replay_of"] == {
        "source": str(recording), "overrides": {"eps_rev": 5}, "predictors": ["IRR", "MAJ"]
    }  # fmt: skip
    assert header["predictors"] == ["IRR", "MAJ"] and header["scenario"]["local"]["eps_rev"] == 5
    _, recorded = read_events(recording)
    assert len(events) == len(recorded)
    assert [e.get("collided") for e in events] == [e.get("collided") for e in recorded]
    again = tmp_path / "again"
    assert replay(str(out), "--out", str(again)) == 0
    second = json.loads((again / "summary.json").read_text())
    assert second["predictors"] == first["predictors"] and second["params"] == first["params"]
    assert cli.main(["render", str(out)]) == 0


def test_existing_out_is_refused_unless_overwrite(recording, tmp_path, capsys):
    """An --out that holds a recording: one line, exit 2, nothing changed; --overwrite replaces it."""
    out = tmp_path / "taken"
    assert replay(str(recording), "--out", str(out)) == 0
    capsys.readouterr()
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert replay(str(recording), "--set", "eps_rev=5", "--out", str(out)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "already there" in err and "--overwrite" in err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert replay(str(recording), "--set", "eps_rev=5", "--out", str(out), "--overwrite") == 0
    assert json.loads((out / "summary.json").read_text())["overrides"] == {"eps_rev": 5}


def test_replay_with_other_predictors(recording, tmp_path):
    """--predictors replays predictors the run did not have."""
    assert replay(str(recording), "--predictors", "MAJ,RL2", "--out", str(tmp_path / "o")) == 0
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert list(summary["predictors"]) == ["MAJ", "RL2"]


def _empty(d: Path):
    (d / "events.jsonl").write_bytes(b"")


def _header_only(d: Path):
    (d / "events.jsonl").write_text(
        '{"type":"session","version":1,"kind":"local","scenario":{"local":{}}}\n'
    )


def _corrupt(d: Path):
    (d / "events.jsonl").write_text(
        '{"type":"session","version":1,"kind":"local"}\nnot json\n{"i":1}\n'
    )


def _foreign(d: Path):
    (d / "events.jsonl").write_text(
        '{"type":"session","version":1,"kind":"explore"}\n{"type":"run","i":0}\n'
    )


@pytest.mark.parametrize(
    "make, says",
    [
        (None, "no recording"),
        (_empty, "empty"),
        (_header_only, "no executed action"),
        (_corrupt, "line 2"),
        (_foreign, "not a local run"),
    ],
    ids=["missing", "empty", "header-only", "corrupt", "foreign"],
)
def test_unusable_recording_exits_2(tmp_path, capsys, make, says):
    """A missing, empty, action-less, corrupt or foreign recording: one line, exit 2, nothing written."""
    if make:
        make(tmp_path)
    before = sorted(p.name for p in tmp_path.iterdir())
    assert replay(str(tmp_path)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and says in err
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.parametrize(
    "args, says",
    [
        (["--set", "eps_rev=-1"], "local.eps_rev"),
        (["--set", "steps=9"], "steps"),
        (["--set", "eps_rev"], "KEY=VALUE"),
        (["--predictors", "IRR,NOPE"], "'NOPE'"),
    ],
    ids=["negative-threshold", "not-a-parameter", "no-value", "unknown-predictor"],
)
def test_bad_options_exit_2(recording, tmp_path, capsys, args, says):
    """Bad --set or --predictors values: one line naming them, exit 2, nothing written."""
    out = tmp_path / "o"
    assert replay(str(recording), *args, "--out", str(out)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and says in err
    assert not out.exists()


def test_a_continuous_recording_replays(tmp_path, capsys):
    """A recording of random wheel moves replays to its own summary; --set eps_act replays it
    with another action threshold; a negative one is one line naming the key, nothing written."""
    s2dc = str(ROOT / "scenarios" / "local-2d-continuous.toml")
    out = tmp_path / "run"
    argv = ["local", "--scenario", s2dc, "--steps", "150", "--seed", "1", "--out", str(out),
            "--predictors", "IRR,RL2,MAJ"]  # fmt: skip
    assert cli.main(argv) == 0
    written = (out / "summary.json").read_bytes()
    assert cli.main(["replay", str(out)]) == 0
    assert (out / "summary.json").read_bytes() == written
    assert cli.main(["replay", str(out), "--set", "eps_act=inf", "--out", str(tmp_path / "w")]) == 0
    wide = json.loads((tmp_path / "w" / "summary.json").read_text())
    assert wide["actions"]["eps_act"] == "inf"  # strict JSON has no infinity
    capsys.readouterr()
    before = sorted(p.name for p in out.iterdir())
    assert cli.main(["replay", str(out), "--set", "eps_act=-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "local.eps_act" in err
    assert sorted(p.name for p in out.iterdir()) == before
    assert (out / "summary.json").read_bytes() == written
