"""Whole local runs: the recording, resume after an interruption, and censoring."""

from __future__ import annotations

import json

import pytest

from pathrev.environments.simbox import SimBox
from pathrev.errors import RecordingError, ScenarioError, UsageError
from pathrev.experiments.local import LocalConfig, make_header, resume
from pathrev.recording import read_events

STEPS = 240


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory, scenario_1d):
    """A run of the 1D scenario, recorded once, to compare resumed runs with."""
    from pathrev.experiments.local import run

    out = tmp_path_factory.mktemp("whole")
    config = LocalConfig(scenario_1d, seed=5, steps=STEPS, predictors=("IRR", "REW2", "RND", "MAJ"))
    with SimBox.from_scenario(scenario_1d, 5) as env:
        run(config, env, out)
    return out


def _lines(path):
    return (path / "events.jsonl").read_bytes().split(b"\n")


@pytest.mark.parametrize(
    "keep, torn",
    [
        (1, False),
        (2, False),
        (3, False),
        (4, False),
        (5, False),
        (150, False),
        (151, True),
        (STEPS, False),
        (STEPS + 2, False),
    ],
    ids=[
        "header-only",
        "after-read",
        "after-action",
        "after-counter",
        "after-explore",
        "mid-run",
        "torn-line",
        "one-action-left",
        "complete",
    ],
)
def test_resume_equals_uninterrupted(tmp_path, scenario_1d, uninterrupted, keep, torn):
    """A run cut after ``keep`` lines (the last possibly half-written) and resumed gives the same
    events.jsonl and summary.json as the run that was never interrupted."""
    whole = _lines(uninterrupted)
    cut = b"\n".join(whole[:keep]) + b"\n"
    if torn:
        cut += whole[keep][: len(whole[keep]) // 2]
    (tmp_path / "events.jsonl").write_bytes(cut)
    with (
        SimBox.from_scenario(scenario_1d, 5) as env,
        pytest.warns(RuntimeWarning) if torn else _nothing(),
    ):
        summary = resume(tmp_path, env)
    assert (tmp_path / "events.jsonl").read_bytes() == (uninterrupted / "events.jsonl").read_bytes()
    assert summary == json.loads((uninterrupted / "summary.json").read_text())


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def test_resume_of_a_censored_run(tmp_path_factory, scenario_1d, run_local):
    """A censored run, cut and resumed, equals the uninterrupted censored run."""
    whole = tmp_path_factory.mktemp("censored")
    run_local(whole, scenario_1d, seed=2, steps=180, predictors=("IRR",), censor="IRR")
    cut = tmp_path_factory.mktemp("cut")
    lines = _lines(whole)
    (cut / "events.jsonl").write_bytes(b"\n".join(lines[: len(lines) // 2]) + b"\n")
    with SimBox.from_scenario(scenario_1d, 2) as env:
        resume(cut, env)
    assert (cut / "events.jsonl").read_bytes() == (whole / "events.jsonl").read_bytes()


def test_resume_detects_a_changed_world(tmp_path, scenario_1d, uninterrupted):
    """Re-driving a different world does not silently continue a recording made in another."""
    lines = _lines(uninterrupted)
    (tmp_path / "events.jsonl").write_bytes(b"\n".join(lines[:60]) + b"\n")
    other = scenario_1d.with_overrides(
        {"world.arena": [[0, 0], [400, 0], [400, 90], [0, 90]], "world.home": [200, 45, 0]}
    )
    with (
        SimBox.from_scenario(other, 5) as env,
        pytest.raises(RecordingError, match="cannot resume"),
    ):
        resume(tmp_path, env)


def test_resume_needs_a_recording(tmp_path, scenario_1d):
    """Resuming a folder without events.jsonl is a clear error."""
    with (
        SimBox.from_scenario(scenario_1d, 0) as env,
        pytest.raises(RecordingError, match="no recording"),
    ):
        resume(tmp_path, env)


def test_header_holds_what_the_run_depends_on(scenario_1d):
    """The session header records kind, seed, steps, scenario, predictors, parameters, censor."""
    h = make_header(LocalConfig(scenario_1d, seed=9, steps=12, predictors=("IRR",), censor="REW2"))
    assert (h["kind"], h["seed"], h["steps"], h["predictors"], h["censor"]) == (
        "local",
        9,
        12,
        ["IRR"],
        "REW2",
    )
    assert h["scenario"]["local"]["eps_rev"] == 100 and h["params"]["eps_dest"] == "inf"
    assert h["actions"] == ["a1", "a2", "a3", "a4"]


@pytest.mark.parametrize(
    "config, error",
    [
        ({"predictors": ("IRR", "NOPE")}, UsageError),
        ({"censor": "NOPE"}, UsageError),
    ],
    ids=["unknown-predictor", "unknown-censor"],
)
def test_header_rejects_bad_input(scenario_1d, config, error):
    """Unknown predictor names are refused before anything runs."""
    with pytest.raises(error, match="NOPE"):
        make_header(LocalConfig(scenario_1d, **config))


def test_scenario_without_local_table_is_refused(scenario_1d):
    """A scenario with no [local] table cannot drive a local run."""
    from dataclasses import replace

    with pytest.raises(ScenarioError, match=r"no \[local\] table"):
        make_header(LocalConfig(replace(scenario_1d, local=None)))


def test_faults_are_recorded(tmp_path, scenario_named, run_local):
    """Scheduled jams and reboots show as fault events at their steps."""
    scenario = scenario_named("local-1d.toml").with_overrides(
        {"world.jams": [[10, 14]], "world.reboots": [20]}
    )
    run_local(tmp_path, scenario, seed=0, steps=30, predictors=("IRR",))
    _, events = read_events(tmp_path)
    faults = [(e["fault"], e["step"]) for e in events if e["type"] == "fault"]
    assert faults == [("jam", 10), ("jam", 11), ("jam", 12), ("jam", 13), ("reboot", 20)]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["faults"] == {"jam": 4, "reboot": 1}


@pytest.mark.parametrize("seed", [0, 1, 2], ids=lambda s: f"seed-{s}")
def test_censoring_lowers_collisions(tmp_path, scenario_1d, run_local, seed):
    """Refusing what IRR predicts irreversible avoids obstacles: at least a fifth fewer
    collisions per 1000 actions than the same run uncensored (thesis §6, conclusion 1)."""
    plain = run_local(tmp_path / "plain", scenario_1d, seed=seed, steps=600, predictors=("IRR",))
    censored = run_local(
        tmp_path / "censored", scenario_1d, seed=seed, steps=600, predictors=("IRR",), censor="IRR"
    )
    assert censored["refused"] > 0 and censored["censor"] == "IRR"
    assert censored["collisions_per_1000"] <= 0.8 * plain["collisions_per_1000"]


def test_logical_sensors_are_sums_and_the_header_says_so(uninterrupted):
    """Front and rear are the sums of their two sensors, side sensors as read; the header names
    the definition."""
    header, events = read_events(uninterrupted)
    assert header["logical"] == "sum"
    acts = [e for e in events if e["type"] == "action"]
    for e in acts:
        p = e["proximity"]
        assert e["after"] == [p[2] + p[3], p[6] + p[7], p[0], p[5]]
    assert max(e["after"][0] for e in acts) > 1023  # a sum goes beyond one sensor's range


def test_a_mean_recording_replays_with_its_own_definition(uninterrupted, tmp_path):
    """A recording made before the key (no "logical" in its header, states as means) replays
    with its recorded states, and its spec reads as "mean"; a run asked to use means records them."""
    from pathrev.experiments.local import replay, spec_of

    header, events = read_events(uninterrupted)
    legacy = {k: v for k, v in header.items() if k != "logical"}
    assert spec_of(legacy).logical == "mean" and spec_of(header).logical == "sum"
    summary, _ = replay(legacy, events)
    assert summary["predictors"]["IRR"]["success_rate"] == pytest.approx(
        replay(header, events)[0]["predictors"]["IRR"]["success_rate"]
    )
    with pytest.raises(UsageError, match="logical"):
        spec_of(legacy, {"logical": "sum"})


def test_mean_runs_record_means(tmp_path, scenario_1d):
    """logical = "mean" in [local]: the states are the means, and the header says "mean"."""
    from pathrev.experiments.local import run

    scenario = scenario_1d.with_overrides({"local.logical": "mean"})
    with SimBox.from_scenario(scenario, 2) as env:
        run(LocalConfig(scenario, seed=2, steps=30, predictors=("IRR",)), env, tmp_path)
    header, events = read_events(tmp_path)
    assert header["logical"] == "mean"
    e = next(e for e in events if e["type"] == "action")
    p = e["proximity"]
    assert e["after"] == [(p[2] + p[3]) / 2, (p[6] + p[7]) / 2, p[0], p[5]]


def test_an_unknown_logical_definition_names_the_key(scenario_1d):
    with pytest.raises(ScenarioError, match=r"local\.logical.*'max'"):
        scenario_1d.with_overrides({"local.logical": "max"})


def test_windows_count_steps(uninterrupted):
    """One window per 100 steps (240 steps: 2), each scoring the scored actions of its steps."""
    from pathrev.experiments.replay import step_windows

    summary = json.loads((uninterrupted / "summary.json").read_text())
    irr = summary["predictors"]["IRR"]
    assert len(irr["windows"]) == len(irr["window_scores"]) == STEPS // 100
    _, events = read_events(uninterrupted)
    blocks = step_windows(events, 100)
    assert [len(b) for b in blocks] == [
        sum(
            1
            for e in events
            if e["type"] == "action"
            and e["role"] != "explore"
            and w * 100 <= e["step"] < (w + 1) * 100
        )
        for w in range(2)
    ]
    assert irr["window_scores"][0]["scored"] == len(blocks[0])


@pytest.mark.parametrize(
    "name, censor, steps",
    [("local-1d.toml", None, 700), ("local-2d-tuned.toml", "IRR", 700), ("local-2d.toml", None, 900)],
    ids=["1d-all-predictors", "2d-censored", "2d"],
)
def test_live_summary_equals_a_replay_of_the_recording(tmp_path, name, censor, steps):
    """The summary a run keeps up to date as it goes (no replay at its end) is the
    summary.json that a replay of its recording through fresh predictors derives, key for key
    (the windows, the Brier scores, the jams, the refusals)."""
    from pathrev import scenarios
    from pathrev.experiments.local import summarize_dir

    scenario = scenarios.load(name.removesuffix(".toml"))
    scenario = scenario.with_overrides({"world.jams": [[300, 450]], "world.reboots": [500]})
    config = LocalConfig(scenario, seed=3, steps=steps, censor=censor)
    with SimBox.from_scenario(scenario, 3) as env:
        from pathrev.experiments.local import run

        live = run(config, env, tmp_path / "run")
    written = json.loads((tmp_path / "run" / "summary.json").read_text())
    replayed = summarize_dir(tmp_path / "run", out=tmp_path)[0]
    assert json.loads(json.dumps(replayed)) == written == json.loads(json.dumps(live))
    assert live["steps"] == steps and live["predictors"]
    assert any(p["brier"] is not None for p in live["predictors"].values())
    assert live["during_jams"]["scored"] > 0 and live["faults"]
    assert (live["refused"] > 0) == (censor is not None)
    assert len(next(iter(live["predictors"].values()))["windows"]) == steps // live["window"]
