"""Damaged recordings, through the commands that read them: a cut last line of
``events.jsonl`` is dropped on resume with a one-line warning; a corrupt line elsewhere is an
error naming the line that changes nothing; a missing or broken ``session.rrd`` is rebuilt by
``pathrev render``; derived files are replaced atomically or not at all."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from pathrev import cli

ROOT = Path(__file__).resolve().parents[2]
S1D = str(ROOT / "scenarios" / "local-1d.toml")


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """An exploration and a local run, uninterrupted: ``{"explore": dir, "local": dir}``."""
    root = tmp_path_factory.mktemp("recorded")
    explore, local = root / "explore", root / "local"
    assert cli.main(["explore", "--no-progress", "--runs", "20", "--seed", "2",
                     "--out", str(explore)]) == 0  # fmt: skip
    assert cli.main(["local", "--scenario", S1D, "--steps", "60", "--seed", "2",
                     "--predictors", "IRR,RND", "--out", str(local)]) == 0  # fmt: skip
    return {"explore": explore, "local": local}


def copy(recorded, kind: str, tmp_path: Path) -> Path:
    out = tmp_path / kind
    shutil.copytree(recorded[kind], out)
    return out


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


RESUME = {
    "explore": ["explore", "--no-progress", "--resume", "--out"],
    "local": ["local", "--resume", "--out"],
}


@pytest.mark.parametrize("kind", ["explore", "local"])
def test_cut_last_line_is_dropped_on_resume_with_a_one_line_warning(
    recorded, tmp_path, capsys, kind
):
    """A last line cut mid-write: --resume warns once, in one line naming the line, drops
    it, and ends with the uninterrupted run's summary."""
    out = copy(recorded, kind, tmp_path)
    (out / "summary.json").unlink()
    events = (out / "events.jsonl").read_bytes()
    lines = events.split(b"\n")
    cut_at = len(lines) - 4  # keep all but the last three events, and half of the fourth
    (out / "events.jsonl").write_bytes(
        b"\n".join(lines[:cut_at]) + b"\n" + lines[cut_at][: len(lines[cut_at]) // 2]
    )
    capsys.readouterr()
    assert cli.main([*RESUME[kind], str(out)]) == 0
    warnings = [ln for ln in capsys.readouterr().err.splitlines() if "warning" in ln]
    assert warnings == [
        (
            f"pathrev {kind}: warning: {out / 'events.jsonl'}: line {cut_at + 1} is cut "
            "(an interrupted write); dropped"
        )
    ]
    summary = json.loads((out / "summary.json").read_text())
    assert summary == json.loads((recorded[kind] / "summary.json").read_text())


READERS = {
    "explore-resume": ("explore", RESUME["explore"]),
    "local-resume": ("local", RESUME["local"]),
    "render-explore": ("explore", ["render"]),
    "render-local": ("local", ["render"]),
    "replay": ("local", ["replay"]),
}


@pytest.mark.parametrize("reader", list(READERS), ids=list(READERS))
@pytest.mark.parametrize("where", ["second", "middle", "before-last"])
def test_corrupt_line_inside_is_an_error_naming_it(recorded, tmp_path, capsys, reader, where):
    """A corrupt line that is not the last: one stderr line naming the file and the line
    number, exit 2, and every file of the folder as it was."""
    kind, command = READERS[reader]
    out = copy(recorded, kind, tmp_path)
    lines = (out / "events.jsonl").read_text().split("\n")
    n = {"second": 1, "middle": len(lines) // 2, "before-last": len(lines) - 3}[where]
    lines[n] = lines[n][:-7] + "#garbage"
    (out / "events.jsonl").write_text("\n".join(lines))
    before = snapshot(tmp_path)
    capsys.readouterr()
    assert cli.main([*command, str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"line {n + 1} is corrupt" in err and "events.jsonl" in err
    assert snapshot(tmp_path) == before


def entities(path: Path) -> set[str]:
    from rerun.chunk import RrdReader

    return {chunk.entity_path for chunk in RrdReader(str(path)).stream()}


@pytest.mark.parametrize("kind", ["explore", "local"])
@pytest.mark.parametrize("damage", ["garbage", "cut-in-half", "empty", "a-folder"])
def test_broken_session_rrd_is_rebuilt_by_render(recorded, tmp_path, kind, damage):
    """session.rrd replaced by junk, cut in half, emptied or made a folder: render writes a
    whole recording again with the entities of the original, and leaves no temporary."""
    out = copy(recorded, kind, tmp_path)
    rrd = out / "session.rrd"
    original = entities(rrd)
    data = rrd.read_bytes()
    if damage == "a-folder":
        rrd.unlink()
        rrd.mkdir()
    else:
        rrd.write_bytes(
            {
                "garbage": b"\x00not a recording" * 50,
                "cut-in-half": data[: len(data) // 2],
                "empty": b"",
            }[damage]
        )
    if damage == "a-folder":
        # A folder in its place is not overwritten: one line, exit 2, the folder kept.
        assert cli.main(["render", str(out)]) == 2
        assert rrd.is_dir()
        return
    assert cli.main(["render", str(out)]) == 0
    assert entities(rrd) == original
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]


@pytest.mark.parametrize("derived", ["tree", "summary-explore", "summary-local"])
def test_derived_files_are_replaced_whole_or_not_at_all(recorded, tmp_path, monkeypatch, derived):
    """A crash while a derived file is written (the disk fails before the rename) leaves the
    previous file byte for byte and no temporary beside it."""
    import os

    from pathrev import recording
    from pathrev.experiments.local import summarize_dir
    from pathrev.explorer import session

    kind = "local" if derived == "summary-local" else "explore"
    out = copy(recorded, kind, tmp_path)
    name = "tree.json" if derived == "tree" else "summary.json"
    before = (out / name).read_bytes()
    (out / name).write_bytes(before.replace(b"{", b"{ ", 1))  # the previous version differs
    before = (out / name).read_bytes()

    def fail(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(recording.os, "fsync", fail)
    with pytest.raises(OSError, match="No space"):
        if derived == "tree":
            session.write_tree(out)
        elif derived == "summary-explore":
            header, events = recording.read_events(out)
            tree = session.replay(events)
            recording.atomic_write_json(out / name, session.summarize(header, events, tree))
        else:
            summarize_dir(out)
    assert (out / name).read_bytes() == before
    assert sorted(os.listdir(out)) == sorted(os.listdir(recorded[kind]))
