"""``pathrev render DIR``: session.rrd rebuilt from events.jsonl, dispatched on the header's kind."""

from __future__ import annotations

from pathlib import Path

import pytest

from pathrev import cli
from pathrev.recording import EventLog


def entities(path) -> set[str]:
    from rerun.chunk import RrdReader

    return {chunk.entity_path for chunk in RrdReader(str(path)).stream()}


@pytest.fixture(scope="module")
def explored(tmp_path_factory):
    out = tmp_path_factory.mktemp("render") / "explore"
    assert cli.main(["explore", "--no-progress", "--runs", "15", "--out", str(out)]) == 0
    return out


def test_render_rebuilds_the_maps_of_an_exploration(explored, capsys):
    """With session.rrd gone, render writes it again from the events: maps, tree and metrics."""
    rrd = explored / "session.rrd"
    before = entities(rrd)
    rrd.unlink()
    assert cli.main(["render", str(explored)]) == 0
    assert f"rerun {rrd}" in capsys.readouterr().out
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
