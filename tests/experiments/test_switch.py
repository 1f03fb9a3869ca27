"""The Switch: the hub that hands every message, in order, to every observer (thesis §4.4)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pathrev.environments.base import Environment, Outcome, Pose
from pathrev.environments.robot import Reading
from pathrev.experiments.switch import ROLES, Switch
from pathrev.theory.actions import action

from observers import EventLog


class Line(Environment):
    """A robot on a line between two walls 60 mm apart; it counts the calls it gets."""

    def __init__(self, faults: dict[int, dict] | None = None):
        self.x = 30.0
        self.calls: list[str] = []
        self.faults = faults or {}
        self.n = 0

    def read(self):
        self.calls.append("read")
        near = int(1000 - 10 * (60 - self.x)) if self.x > 50 else 40
        return Reading((0, 0, near, near, 0, 0, 40, 40))

    def act(self, act):
        self.calls.append(f"act {act.name}")
        want = self.x + act.left * 0.08
        x = min(max(want, 0.0), 60.0)
        done = round((x - self.x) / 0.08)
        self.x = x
        info = self.faults.get(self.n, {})
        self.n += 1
        return Outcome(
            act, (act.left, act.right), (done, done), x != want, Pose(x, 0.0, 0.0), None, info
        )

    def home(self):
        self.x = 30.0

    def odometry(self):
        return Pose(self.x, 0.0, 0.0)


class Oracle:
    def __init__(self):
        self.asked = []

    def predict_all(self, state, act):
        self.asked.append((tuple(state), act.name))
        return {"A": True, "B": None}


@given(
    st.lists(st.sampled_from(["a1", "a2", "a3", "a4"]), min_size=1, max_size=25), st.integers(1, 5)
)
def test_every_observer_gets_every_message_in_order(names, n_observers):
    """Each observer receives the same messages, in the order the Switch emitted them."""
    observers = [EventLog() for _ in range(n_observers)]
    switch = Switch(Line(), observers)
    switch.read()
    for i, name in enumerate(names):
        switch.act(ROLES[i % 3], action(name), cycle=i // 3)
    first = observers[0].events
    assert [e["type"] for e in first] == ["read"] + ["action"] * len(names)
    assert [e["step"] for e in first[1:]] == list(range(len(names)))
    assert [e["action"] for e in first[1:]] == names
    for other in observers[1:]:
        assert other.events == first


def test_routes_reads_and_actions_to_the_environment():
    """Every act is one environment act followed by one read; before is the previous after."""
    env, rec = Line(), EventLog()
    switch = Switch(env, [rec])
    switch.read()
    switch.act("action", action("a1"), 0)
    switch.act("counter", action("a4"), 0)
    assert env.calls == ["read", "act a1", "read", "act a4", "read"]
    first, second = rec.events[1], rec.events[2]
    assert second["before"] == first["after"]
    assert first["before"] == rec.events[0]["state"]


def test_outcome_fields_are_recorded():
    """The action message carries commanded, achieved, collided and pose as the environment said."""
    rec = EventLog()
    switch = Switch(Line(), [rec])
    switch.read()
    event = switch.act("action", action("a1"), 0)  # 24 mm from x=30: free
    event2 = switch.act("action", action("a1"), 1)  # 24 more: hits the wall at 60
    assert (
        event["commanded"] == [300, 300]
        and event["achieved"] == [300, 300]
        and not event["collided"]
    )
    assert event2["collided"] and event2["achieved"][0] < 300
    assert event2["pose"] == [60.0, 0.0, 0.0] and event2["true_pose"] is None
    assert switch.steps == 2


def test_query_asks_the_predictors_without_them_acting():
    """query returns the predictors' verdicts and touches neither the environment nor observers."""
    env, rec, oracle = Line(), EventLog(), Oracle()
    switch = Switch(env, [rec], predictors=oracle)
    state = switch.read()
    assert switch.query(state, action("a2")) == {"A": True, "B": None}
    assert env.calls == ["read"] and len(rec.events) == 1
    assert oracle.asked == [(state, "a2")]


def test_predictions_only_when_given():
    """Predictions go into the message of a scored action; an explore move has none."""
    rec = EventLog()
    switch = Switch(Line(), [rec])
    switch.read()
    scored = switch.act("action", action("a2"), 0, {"A": True, "B": None})
    explore = switch.act("explore", action("a3"), 0)
    assert scored["predictions"] == {"A": True, "B": None}
    assert "predictions" not in explore


@pytest.mark.parametrize(
    "info, fault",
    [
        ({"jammed": True}, "jam"),
        ({"rebooted": True}, "reboot"),
        ({"faults": [{"kind": "jam", "until": 9}]}, "jam"),
    ],
    ids=["jammed-flag", "rebooted-flag", "fault-list"],
)
def test_faults_become_messages_after_their_action(info, fault):
    """A fault reported with an outcome follows its action message as a fault message."""
    rec = EventLog()
    switch = Switch(Line(faults={1: info}), [rec])
    switch.read()
    switch.act("action", action("a2"), 0)
    switch.act("counter", action("a3"), 0)
    kinds = [e["type"] for e in rec.events]
    assert kinds == ["read", "action", "action", "fault"]
    assert rec.events[-1]["fault"] == fault and rec.events[-1]["step"] == 1


def test_unknown_role_is_refused():
    """A role outside action/counter/explore is an error naming it."""
    switch = Switch(Line(), [])
    switch.read()
    with pytest.raises(ValueError, match="'jump'"):
        switch.act("jump", action("a1"), 0)
