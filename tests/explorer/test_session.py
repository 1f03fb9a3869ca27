"""Exploration sessions on disk: the tree derived from the events, resuming, the summary."""

from __future__ import annotations

import dataclasses

import pytest

from pathrev.errors import RecordingError
from pathrev.explorer import session as ses
from pathrev.explorer.explorer import Explorer, Reseeded, plan
from pathrev.environments.simbox import simulator
from pathrev.explorer.tree import SequenceTree
from pathrev.recording import EventLog, read_events
from pathrev.scenarios import load


@pytest.fixture(scope="module")
def box():
    return load(None)


def record(box, out, runs=25, seed=0, start=0, stop=None):
    """Explore ``runs`` runs of the default box into ``out`` (from ``start``; up to ``stop``)."""
    spec = dataclasses.replace(box.explore, runs=runs)
    planned = plan(spec)
    if start == 0:
        header = ses.make_header(seed=seed, runs=runs, scenario=box, options={"territorial": False})
        log, header, events = ses.open_session(out, header, resume=False)
    else:
        log, header, events = ses.open_session(out, None, resume=True)
    env = Reseeded(simulator(box.world), seed)
    ex = Explorer(env, spec, seed=seed, tree=ses.replay(events), record=log.append, events=events)
    ex.explore(planned[: stop or len(planned)], start)
    log.close()
    return ex


def test_replayed_tree_equals_the_live_tree(box, tmp_path):
    """The tree rebuilt from run_end events equals the explorer's own, node for node."""
    ex = record(box, tmp_path)
    _, events = read_events(tmp_path)
    assert ses.replay(events).to_json() == ex.tree.to_json()


def test_write_tree_derives_tree_json_from_the_events(box, tmp_path):
    """tree.json is written from events.jsonl alone and loads back as the same tree."""
    ex = record(box, tmp_path)
    ses.write_tree(tmp_path)
    assert SequenceTree.load(tmp_path / "tree.json").to_json() == ex.tree.to_json()


def test_resumed_session_equals_uninterrupted_one(box, tmp_path):
    """Stopping after run 11 and resuming gives the events and tree of an uninterrupted session."""
    full, cut = tmp_path / "full", tmp_path / "cut"
    record(box, full)
    record(box, cut, stop=12)
    _, part = read_events(cut)
    assert ses.completed_runs(part) == 12
    record(box, cut, start=12)
    _, a = read_events(full)
    _, b = read_events(cut)
    assert [{k: v for k, v in e.items() if k != "i"} for e in a] == [
        {k: v for k, v in e.items() if k != "i"} for e in b
    ]


def test_completed_runs_ignores_a_run_cut_short():
    """A run with no run_end is not complete: the session continues from it."""
    events = [
        {"type": "run", "run": 0},
        {"type": "run_end", "run": 0},
        {"type": "run", "run": 1},
        {"type": "action", "run": 1},
    ]
    assert ses.completed_runs(events) == 1
    assert ses.completed_runs([]) == 0


def test_replay_refuses_events_that_name_another_node():
    """A run_end whose node id disagrees with the replayed tree is a corrupt recording."""
    obs = {"local": True, "back_path": True, "d_local": 1.0, "d_back_path": 1.0, "pose": [0, 0, 0]}
    events = [
        {"type": "run_end", "run": 0, "node": 5, "sequence": ["a5"], "observation": obs, "i": 3}
    ]
    with pytest.raises(RecordingError, match="names node 5"):
        ses.replay(events)


def test_resume_without_a_recording_or_of_another_kind_is_an_error(tmp_path):
    """Resuming needs an exploration's events.jsonl."""
    with pytest.raises(RecordingError, match="nothing to resume"):
        ses.open_session(tmp_path / "none", None, resume=True)
    EventLog.create(tmp_path / "local" / "events.jsonl", {"kind": "local"}).close()
    with pytest.raises(RecordingError, match="not an exploration"):
        ses.open_session(tmp_path / "local", None, resume=True)


def test_summary_counts_the_last_attempt_of_each_run(box, tmp_path):
    """summarize() counts each run once, with the collisions its run_end reports."""
    record(box, tmp_path)
    header, events = read_events(tmp_path)
    tree = ses.replay(events)
    s = ses.summarize(header, events, tree)
    ends = [e for e in events if e["type"] == "run_end"]
    assert s["runs"] == 25 and s["nodes"] == len(tree) - 1
    assert s["collisions"] == sum(e["collisions"] for e in ends)
    assert 0 <= s["safe"] <= s["nodes"] and s["back_path_holds"] <= s["runs"]


def test_robot_time_from_the_events(tmp_path):
    """``robot_time_s`` adds up a Khepera II's time for every commanded move and sensor read
    of the runs; each run_end carries its reads, and the rule for older recordings
    (:func:`reads_of`) counts the same; the simulator records no wall time."""
    from pathrev.environments.khepera.timing import READ_SECONDS, move_seconds

    summary = ses.run(load(None), out=tmp_path, seed=1, runs=15)
    _, events = read_events(tmp_path)
    starts = {e["run"]: e for e in events if e["type"] == "run"}
    ends = [e for e in events if e["type"] == "run_end"]
    assert all(e["reads"] == ses.reads_of(starts[e["run"]], e) for e in ends)
    assert "wall_s" not in ends[0] and summary["wall_time_s"] is None
    moves = sum(move_seconds(*e["commanded"]) for e in events if e["type"] == "action")
    reads = sum(e["reads"] for e in ends)
    assert reads > 2 * len(ends)
    assert summary["robot_time_s"] == pytest.approx(moves + reads * READ_SECONDS, abs=0.01)
    older = [{k: v for k, v in e.items() if k != "reads"} for e in events]
    assert ses.times(older) == ses.times(events)


def test_a_floor_plan_session_finds_its_plan_from_anywhere(tmp_path, monkeypatch):
    """A scenario whose walls are a floor plan is recorded with its file's absolute path, so
    the recording reads its plan again from another working folder (render, resume)."""
    import shutil
    from pathlib import Path

    from pathrev.scenarios import from_dict

    root = Path(__file__).resolve().parents[2] / "scenarios"
    (tmp_path / "mine").mkdir()
    for name in ("floorplan.toml", "floorplan.png"):
        shutil.copy(root / name, tmp_path / "mine" / name)
    monkeypatch.chdir(tmp_path)
    ses.run(load("mine/floorplan.toml"), out=tmp_path / "out", seed=0, runs=2)
    header, _ = read_events(tmp_path / "out")
    assert Path(header["scenario_source"]).is_absolute()
    monkeypatch.chdir(tmp_path / "out")
    world = from_dict(header["scenario"], header["scenario_source"]).world
    assert world.arena == load(root / "floorplan.toml").world.arena


def test_the_predictors_action_threshold_changes_its_answers_not_the_tree(box, tmp_path):
    """``predictor_eps_act`` only changes what the predictor answers (docs/design.md, D20):
    the same tree either way; at the novelty threshold (20 pulses) it abstains on most local
    tests, at the default (2000) on fewer."""
    assert box.explore.predictor_eps_act == 2000
    assert box.explore.predictor_space().eps == 2000 and box.explore.space().eps == 20
    # The thesis walk's a5..a8 stay four actions: matched at eps_act, as in the thesis.
    walk = dataclasses.replace(box.explore, strategy="thesis")
    assert walk.predictor_space().eps == 20
    fine = dataclasses.replace(box, explore=dataclasses.replace(box.explore, predictor_eps_act=20))
    runs = ((box, "coarse"), (fine, "fine"))
    explorers = [record(scenario, tmp_path / name, runs=120) for scenario, name in runs]
    trees = [ex.tree.to_json() for ex in explorers]
    for tree in trees:  # an observation records the predictor's verdict too: leave it out
        for node in tree["nodes"]:
            for obs in node["observations"]:
                del obs["predicted"]
    assert trees[0] == trees[1] and len(trees[0]["nodes"]) == 121

    def abstained(folder) -> int:
        ends = [e for e in read_events(folder / "events.jsonl")[1] if e.get("type") == "run_end"]
        verdicts = [(e.get("observation") or {}).get("predicted", "none") for e in ends]
        return sum(v is None for v in verdicts)

    coarse, fine_abstained = abstained(tmp_path / "coarse"), abstained(tmp_path / "fine")
    assert fine_abstained > 60 and coarse < fine_abstained / 3, (coarse, fine_abstained)
