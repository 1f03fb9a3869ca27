"""A recorded run as an Environment: it serves the recording back, and only the recording."""

from __future__ import annotations

from pathlib import Path

import pytest

from pathrev import scenarios
from pathrev.environments.replay import ReplayEnvironment
from pathrev.environments.simbox import SimBox
from pathrev.errors import RecordingError
from pathrev.environments import logical as sensors
from pathrev.experiments.actor import Actor
from pathrev.experiments.local import LocalConfig, run
from pathrev.experiments.switch import Switch
from pathrev.recording import read_events
from pathrev.theory.actions import action, actions

from observers import EventLog

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "local-2d-tuned.toml"


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    scenario = scenarios.load(SCENARIO)
    out = tmp_path_factory.mktemp("rec")
    with SimBox.from_scenario(scenario, 3) as env:
        run(LocalConfig(scenario, seed=3, steps=90, predictors=("RND",)), env, out)
    return read_events(out)


def test_actor_through_a_replay_remakes_the_run(recording):
    """The same Actor driven by the replayed environment makes exactly the recorded events."""
    header, events = recording
    rec = EventLog()
    env = ReplayEnvironment(events)
    logical = sensors.function(sensors.of_header(header))  # the recording's logical sensors
    switch = Switch(env, [rec], logical=logical)
    Actor(switch, actions(header["actions"]), header["seed"]).run(header["steps"])
    strip = lambda ev: [{k: v for k, v in e.items() if k not in ("i", "predictions")} for e in ev]
    assert strip(rec.events) == strip(events)
    assert env.remaining == 0


def test_other_action_than_recorded_is_an_error(recording):
    """Asking for an action the recording does not have names the step."""
    _, events = recording
    env = ReplayEnvironment(events)
    env.read()
    wrong = next(n for n in ("a5", "a6") if n != events[1]["action"])
    with pytest.raises(RecordingError, match="step 0"):
        env.act(action(wrong))


def test_hands_over_when_used_up(recording):
    """Past the recording, reads and actions go to the environment given as ``then``."""
    _, events = recording
    first_two = [events[0], events[1]]
    live = SimBox.from_scenario(scenarios.load(SCENARIO), 0)
    env = ReplayEnvironment(first_two, then=live)
    env.read()
    env.act(action(events[1]["action"]))
    env.read()
    assert env.remaining == 0 and live.steps == 0
    env.act(action("a6"))
    assert live.steps == 1
    env.close()


def test_used_up_without_successor_is_an_error(recording):
    """A replay with nothing left and nothing after it says so."""
    env = ReplayEnvironment([recording[1][0]])
    env.read()
    with pytest.raises(RecordingError, match="used up"):
        env.read()
