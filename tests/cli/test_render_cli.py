"""``pathrev render DIR``: session.rrd rebuilt from events.jsonl, dispatched on the header's kind."""

from __future__ import annotations

from pathlib import Path

import pytest

from pathrev import cli
from pathrev.recording import EventLog


def entities(path) -> set[str]:
    """The recording's entities, a layer's blocks (``/map/reversible/ends/3``) as the layer."""
    from rerun.chunk import RrdReader

    out = set()
    for chunk in RrdReader(str(path)).stream():
        head, _, tail = chunk.entity_path.rpartition("/")
        out.add(head if tail.isdigit() else chunk.entity_path)
    return out


@pytest.fixture(scope="module")
def explored(tmp_path_factory):
    out = tmp_path_factory.mktemp("render") / "explore"
    assert cli.main(["explore", "--no-progress", "--runs", "40", "--out", str(out)]) == 0
    return out


def test_render_rebuilds_the_maps_of_an_exploration(explored, capsys):
    """With session.rrd gone, render writes it again from the events: maps, tree and metrics."""
    rrd = explored / "session.rrd"
    before = entities(rrd)
    rrd.unlink()
    assert cli.main(["render", str(explored)]) == 0
    captured = capsys.readouterr()
    assert f"rerun {rrd}" in captured.out
    assert captured.err == ""  # a whole recording: nothing to say about where it stops
    after = entities(rrd)
    assert after == before
    for path in (
        "/map/reversible/walls",
        "/map/irreversible/walls",
        "/map/reversible/ends",
        "/tree",
        "/metrics/nodes",
    ):
        assert path in after
    assert not list(explored.glob(".session.rrd*"))  # no temporary left behind


def test_render_to_another_file(explored, tmp_path):
    """--out writes the recording elsewhere and leaves the folder's own alone."""
    before = (explored / "session.rrd").read_bytes()
    assert cli.main(["render", str(explored), "--out", str(tmp_path / "copy.rrd")]) == 0
    assert "/map/reversible/ends" in entities(tmp_path / "copy.rrd")
    assert (explored / "session.rrd").read_bytes() == before


def test_render_dispatches_local_recordings(tmp_path):
    """A "local" recording is drawn by the local experiments' renderer."""
    out = tmp_path / "local"
    scenario = Path(__file__).parents[2] / "scenarios" / "local-2d.toml"
    assert cli.main(["local", "--scenario", str(scenario), "--steps", "30", "--out", str(out)]) == 0
    (out / "session.rrd").unlink()
    assert cli.main(["render", str(out)]) == 0
    assert (out / "session.rrd").stat().st_size > 0
    assert not any(p.startswith("/map/reversible") for p in entities(out / "session.rrd"))


def test_render_of_a_folder_without_recording_exits_2(tmp_path, capsys):
    """No events.jsonl: one line, exit 2."""
    assert cli.main(["render", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "no recording" in err and err.count("\n") == 1


def test_render_of_an_unknown_kind_exits_2(tmp_path, capsys):
    """A recording of a kind no renderer knows is refused with its kind named."""
    EventLog.create(tmp_path / "events.jsonl", {"kind": "dance"}).close()
    assert cli.main(["render", str(tmp_path)]) == 2
    assert "'dance'" in capsys.readouterr().err
    assert not (tmp_path / "session.rrd").exists()


def _copy(explored, dst: Path, lines: int | None = None, tail: bytes = b"") -> Path:
    dst.mkdir()
    data = (explored / "events.jsonl").read_bytes().split(b"\n")
    keep = data if lines is None else data[:lines]
    (dst / "events.jsonl").write_bytes(
        b"\n".join(keep) + (b"\n" if lines is not None else b"") + tail
    )
    return dst


def test_a_recording_cut_by_a_kill_renders_its_complete_events(explored, tmp_path, capsys):
    """A last line cut mid-write: every complete event is drawn, and stderr says where the
    recording stopped (the run and the event), in a line or two, no traceback."""
    lines = (explored / "events.jsonl").read_bytes().split(b"\n")
    cut = _copy(explored, tmp_path / "cut", lines=120, tail=lines[120][:17])
    assert cli.main(["render", str(cut)]) == 0
    captured = capsys.readouterr()
    assert "(119 events)" in captured.out
    assert "stops after run" in captured.err and "at event 118" in captured.err
    assert "Traceback" not in captured.err and captured.err.count("\n") <= 2
    assert "/map/reversible/ends" in entities(cut / "session.rrd")


@pytest.mark.parametrize(
    "damage",
    ["corrupt-middle-line", "missing-key", "wrong-node"],
)
def test_a_damaged_recording_exits_2_and_changes_nothing(explored, tmp_path, capsys, damage):
    """A corrupt line inside, an event missing what the maps need, or a node id the replay
    contradicts: one line, exit 2, and the folder's session.rrd is left as it was."""
    import json

    out = _copy(explored, tmp_path / damage)
    lines = (out / "events.jsonl").read_text().splitlines()
    ends = [k for k, line in enumerate(lines) if '"type":"run_end"' in line]
    k = ends[3]
    if damage == "corrupt-middle-line":
        lines[k] = lines[k][:40]
    else:
        event = json.loads(lines[k])
        if damage == "missing-key":
            del event["sequence"]
        else:
            event["node"] = 999
        lines[k] = json.dumps(event, separators=(",", ":"))
    (out / "events.jsonl").write_text("\n".join(lines) + "\n")
    (out / "session.rrd").write_bytes(b"the previous recording")
    assert cli.main(["render", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error" in err
    assert (out / "session.rrd").read_bytes() == b"the previous recording"
    assert sorted(p.name for p in out.iterdir()) == ["events.jsonl", "session.rrd"]
