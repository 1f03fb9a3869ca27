"""Scoring, and the summary derived from a recording by replaying it through fresh predictors."""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pathrev.errors import RecordingError
from pathrev.experiments.local import build_panel, replay, spec_of, summarize_dir
from pathrev.experiments.replay import rescore, summarize, windows
from pathrev.recording import read_events


def scored(collided: bool, **predictions) -> dict:
    return {"type": "action", "role": "action", "collided": collided, "predictions": predictions}


def test_abstention_counts_as_a_miss():
    """A right prediction scores, a wrong one and an abstention do not; counts add up."""
    events = [
        scored(False, RIGHT=True, WRONG=False, SHY=None),
        scored(True, RIGHT=False, WRONG=True, SHY=None),
        {"type": "action", "role": "explore", "collided": True},
        scored(False, RIGHT=True, WRONG=False, SHY=True),
    ]
    s = summarize({"predictors": ["RIGHT", "WRONG", "SHY"]}, events, window=3)
    p = s["predictors"]
    assert (p["RIGHT"]["success_rate"], p["WRONG"]["success_rate"]) == (1.0, 0.0)
    assert p["SHY"]["success_rate"] == pytest.approx(1 / 3)
    assert (p["SHY"]["predictions"], p["SHY"]["abstentions"]) == (1, 2)
    assert p["SHY"]["accuracy_when_predicting"] == 1.0
    assert p["RIGHT"]["windows"] == [1.0]
    assert (s["steps"], s["collisions"], s["scored"]) == (4, 2, 3)


@given(st.lists(st.sampled_from([True, False, None]), max_size=400), st.integers(1, 50))
def test_windows_average_to_the_rate(marks, window):
    """Each window is its block's share of correct marks; complete windows only."""
    ws = windows(marks, window)
    assert len(ws) == len(marks) // window
    covered = marks[: len(ws) * window]
    if ws:
        assert sum(ws) / len(ws) == pytest.approx(sum(1 for m in covered if m) / len(covered))


def test_replay_reproduces_the_live_predictions(tmp_path, scenario_1d, run_local):
    """Fresh predictors fed the recorded run predict exactly what the live ones predicted."""
    run_local(tmp_path, scenario_1d, seed=2, steps=240)
    header, events = read_events(tmp_path)
    panel = build_panel(header["predictors"], spec_of(header), header["seed"])
    again = rescore(events, panel)
    assert [e.get("predictions") for e in again] == [e.get("predictions") for e in events]


def test_summary_of_run_equals_summary_of_replay(tmp_path, scenario_1d, run_local):
    """summary.json of a run is what replaying its recording with its parameters gives."""
    written = run_local(tmp_path, scenario_1d, seed=4, steps=300)
    header, events = read_events(tmp_path)
    again, _ = replay(header, events)
    assert again == written == json.loads((tmp_path / "summary.json").read_text())


def test_replay_with_other_parameters_changes_results(tmp_path, scenario_1d, run_local):
    """A smaller eps_rev makes IRR judge more reversibilities failed: other predictions."""
    run_local(tmp_path, scenario_1d, seed=1, steps=300, predictors=("IRR", "RND"))
    header, events = read_events(tmp_path)
    same, _ = replay(header, events)
    tight, _ = replay(header, events, overrides={"eps_rev": 5})
    assert tight["params"]["eps_rev"] == 5.0 and same["params"]["eps_rev"] == 100.0
    assert tight["predictors"]["IRR"] != same["predictors"]["IRR"]
    assert tight["predictors"]["RND"] == same["predictors"]["RND"]  # RND ignores eps_rev
    assert (tight["steps"], tight["collisions"]) == (same["steps"], same["collisions"])


def test_replay_through_other_predictors(tmp_path, scenario_1d, run_local):
    """Predictors the run did not have can be replayed on it."""
    run_local(tmp_path, scenario_1d, seed=1, steps=150, predictors=("RND",))
    header, events = read_events(tmp_path)
    s, _ = replay(header, events, names=["IRR", "MAJ"])
    assert list(s["predictors"]) == ["IRR", "MAJ"]
    assert s["predictors"]["IRR"]["predictions"] > 0


def test_replay_needs_actions():
    """A recording with no executed action cannot be summarized."""
    with pytest.raises(RecordingError, match="no executed action"):
        replay({"kind": "local", "scenario": {"local": {}}}, [{"type": "read", "i": 0}])


_EVENT = st.builds(
    lambda role, collided, p: {
        "type": "action",
        "role": role,
        "collided": collided,
        **({"predictions": {"X": p}} if role != "explore" else {}),
    },
    st.sampled_from(["action", "counter", "explore"]),
    st.booleans(),
    st.sampled_from([True, False, None]),
)


@given(st.lists(_EVENT, min_size=1, max_size=300))
def test_summary_counts_add_up(events):
    """predictions + abstentions = scored; success_rate = correct / scored; explore never scored."""
    s = summarize({"predictors": ["X"]}, events, window=10)
    x = s["predictors"]["X"]
    scored = sum(1 for e in events if e["role"] != "explore")
    assert s["scored"] == scored and x["predictions"] + x["abstentions"] == scored
    assert x["correct"] <= x["predictions"]
    assert x["success_rate"] == (x["correct"] / scored if scored else 0.0)
    assert s["collisions"] == sum(e["collided"] for e in events) and s["steps"] == len(events)


DATA = Path(__file__).resolve().parent / "data"


@pytest.mark.parametrize("name", ["local-1d-seed4", "local-2d-tuned-seed4"])
def test_a_recording_of_discrete_actions_replays_to_its_summary_byte_for_byte(tmp_path, name):
    """Recordings made before continuous actions existed (450 steps of local-1d and
    local-2d-tuned, seed 4, with their summary.json as it was written then) replay to the
    very same bytes: discrete actions are filed by name as they always were."""
    events = gzip.decompress((DATA / f"{name}.events.jsonl.gz").read_bytes())
    (tmp_path / "events.jsonl").write_bytes(events)
    summarize_dir(tmp_path)
    assert (tmp_path / "summary.json").read_bytes() == (DATA / f"{name}.summary.json").read_bytes()
