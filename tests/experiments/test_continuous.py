"""The local experiment with continuous actions: random wheel moves (``actions = "wheels"``)."""

from __future__ import annotations

import json

from pathrev.environments.simbox import SimBox
from pathrev.experiments.actor import TRIES, Actor, RandomMoves, cycle_rng
from pathrev.experiments.local import replay, resume, summarize_dir
from pathrev.experiments.switch import Switch
from pathrev.recording import EVENTS, read_events
from pathrev.theory.actions import counter, parse_move

from observers import EventLog

SCENARIO = "local-2d-continuous.toml"


def actions(events):
    return [e for e in events if e.get("type") == "action"]


def test_a_run_draws_moves_in_range_and_undoes_each(tmp_path, scenario_named, run_local):
    """Each cycle's action is a move within move_range, named so that it parses back; the
    counter-action negates it; the header says the actions are wheel moves."""
    scenario = scenario_named(SCENARIO, move_range=[-120, 80])
    run_local(tmp_path, scenario, seed=1, steps=60, predictors=["IRR", "MAJ"])
    header, events = read_events(tmp_path / EVENTS)
    assert header["actions"] == "wheels"
    acts = actions(events)
    assert len(acts) == 60
    for e in acts:
        m = parse_move(e["action"])
        assert e["commanded"] == list(m.wheels)
        if e["role"] != "counter":
            assert all(-120 <= w <= 80 for w in m.wheels)
    for first, back in zip(acts[0::3], acts[1::3], strict=True):
        assert parse_move(back["action"]) == counter(parse_move(first["action"]))
    assert len({e["action"] for e in acts}) > 30  # moves, not a handful of names


def test_a_cycles_moves_come_from_the_seed_and_the_cycle():
    """The Actor's moves of cycle c are those RandomMoves draws from (seed, c): a resumed
    run draws what the uninterrupted one did."""
    moves = RandomMoves(-500, 500)
    rng = cycle_rng(4, 17)
    first, explore = moves.draw(rng, TRIES), moves.draw(rng, TRIES)
    assert first != explore

    log = EventLog()
    with SimBox.from_scenario(_scenario(), 4) as env:
        actor = Actor(Switch(env, [log]), moves, seed=4)
        actor.cycle = 17
        actor.run_cycle(10)
    done = [e["action"] for e in log.events if e["type"] == "action"]
    assert done == [first[0].name, counter(first[0]).name, explore[0].name]


def _scenario():
    from pathlib import Path

    from pathrev import scenarios

    return scenarios.load(Path(__file__).resolve().parents[2] / "scenarios" / SCENARIO)


def test_summary_has_the_scores_and_replays_alike(tmp_path, scenario_named, run_local):
    """The summary has today's scores; a replay gives the same summary; another eps_act
    changes what the learners predict and is recorded in the summary."""
    scenario = scenario_named(SCENARIO)
    written = run_local(tmp_path, scenario, seed=2, steps=450)
    for name, p in written["predictors"].items():
        for key in ("success_rate", "balanced_accuracy", "predictions", "abstentions", "windows"):
            assert key in p, (name, key)
    assert written["actions"] == {"family": "wheels", "move_range": [-500, 500], "eps_act": 250.0}
    header, events = read_events(tmp_path / EVENTS)
    again, _ = replay(header, events)
    assert json.dumps(again, sort_keys=True) == json.dumps(written, sort_keys=True)
    narrow, _ = replay(header, events, overrides={"eps_act": 0})
    assert narrow["actions"]["eps_act"] == 0.0
    # A random move is never drawn twice: with eps_act = 0 IRR has nothing to go by.
    assert narrow["predictors"]["IRR"]["predictions"] < written["predictors"]["IRR"]["predictions"]
    assert narrow["predictors"]["MAJ"] == written["predictors"]["MAJ"]


def test_a_resumed_continuous_run_equals_the_uninterrupted_one(tmp_path, scenario_named,
                                                               run_local):  # fmt: skip
    """Cut after a third of its events, the run resumed gives the same events and summary."""
    scenario = scenario_named(SCENARIO)
    whole = tmp_path / "whole"
    run_local(whole, scenario, seed=5, steps=150, predictors=["IRR", "RL"])
    text = (whole / EVENTS).read_bytes()
    lines = text.splitlines(keepends=True)
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / EVENTS).write_bytes(b"".join(lines[: len(lines) // 3]))
    with SimBox.from_scenario(scenario, 5) as env:
        resume(cut, env)
    assert (cut / EVENTS).read_bytes() == text
    assert summarize_dir(cut)[0] == summarize_dir(whole)[0]


def test_a_censor_refuses_moves(tmp_path, scenario_named, run_local):
    """A censor with continuous actions refuses drawn moves and tries the cycle's next ones."""
    scenario = scenario_named(SCENARIO)
    s = run_local(tmp_path, scenario, seed=0, steps=600, predictors=["IRR"], censor="IRR")
    _, events = read_events(tmp_path / EVENTS)
    refused = [e for e in events if e["type"] == "refused"]
    assert s["refused"] == len(refused) > 0
    assert all(parse_move(e["action"]) for e in refused)
