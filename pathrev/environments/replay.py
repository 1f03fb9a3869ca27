"""A recorded local run as an :class:`~pathrev.environments.base.Environment`.

It serves, in order, the sensor readings and action outcomes of the ``"read"`` and
``"action"`` events of a recording: the first :meth:`~ReplayEnvironment.read` returns the
run's first reading, each :meth:`~ReplayEnvironment.act` the recorded outcome of the next
action — which must be the action asked for — and each later read the reading taken after it.
An Actor with the recording's seed (and no new censor) asks for exactly the recorded actions,
so driving it through a replay reproduces the run; any other request is a
:class:`~pathrev.errors.RecordingError` naming the step.

``then``: an environment to hand over to once the recording is used up (resuming a run on a
robot, which cannot be put back where the recording left it: the recorded prefix is served
from the file and the robot takes over).

>>> events = [
...     {"type": "read", "proximity": [0] * 8, "state": [0, 0, 0, 0]},
...     {"type": "action", "step": 0, "action": "a1", "proximity": [5] * 8, "commanded": [300, 300],
...      "achieved": [300, 300], "collided": False, "pose": [24.0, 0.0, 0.0], "true_pose": None,
...      "info": {}},
... ]
>>> env = ReplayEnvironment(events)
>>> env.read().state
(0.0, 0.0, 0.0, 0.0)
>>> from pathrev.theory.actions import action
>>> env.act(action("a1")).collided, env.read().state, env.odometry().x
(False, (5.0, 5.0, 5.0, 5.0), 24.0)
>>> env.remaining
0
"""

from __future__ import annotations

from collections.abc import Iterable

from pathrev.environments.base import Environment, Outcome, Pose
from pathrev.environments.robot import Reading
from pathrev.errors import RecordingError
from pathrev.theory.actions import Action


def _pose(value) -> Pose | None:
    return None if value is None else Pose(float(value[0]), float(value[1]), float(value[2]))


class ReplayEnvironment(Environment):
    """Serves a recording's readings and outcomes; optionally continues with ``then``."""

    name = "replay"

    def __init__(self, events: Iterable[dict], then: Environment | None = None) -> None:
        self._items: list[tuple[str, object]] = []
        for event in events:
            kind = event.get("type")
            if kind == "read":
                self._items.append(("read", Reading(tuple(int(v) for v in event["proximity"]))))
            elif kind == "action":
                self._items.append(("act", event))
                self._items.append(("read", Reading(tuple(int(v) for v in event["proximity"]))))
        self._next = 0
        self.then = then
        self._pose = Pose(0.0, 0.0, 0.0)

    @property
    def remaining(self) -> int:
        """Recorded actions not served yet."""
        return sum(1 for kind, _ in self._items[self._next :] if kind == "act")

    def _take(self, kind: str, what: str):
        if self._next >= len(self._items):
            return None
        got, item = self._items[self._next]
        if got != kind:
            raise RecordingError(f"replay: asked to {what} where the recording has an {got}")
        self._next += 1
        return item

    def read(self) -> Reading:
        item = self._take("read", "read the sensors")
        if item is None:
            if self.then is None:
                raise RecordingError("replay: the recording is used up")
            return self.then.read()
        return item

    def act(self, action: Action) -> Outcome:
        if self._next < len(self._items) and self._items[self._next][0] == "act":
            event = self._items[self._next][1]
            if event["action"] != action.name:
                raise RecordingError(
                    f"replay: step {event.get('step')}: asked for {action.name}, the recording has {event['action']}"
                )
        event = self._take("act", f"execute {action.name}")
        if event is None:
            if self.then is None:
                raise RecordingError("replay: the recording is used up")
            return self.then.act(action)
        self._pose = _pose(event["pose"])
        return Outcome(
            action=action,
            commanded=tuple(event["commanded"]),
            achieved=tuple(event["achieved"]),
            collided=bool(event["collided"]),
            pose=self._pose,
            true_pose=_pose(event.get("true_pose")),
            info=dict(event.get("info") or {}),
        )

    def home(self) -> None:
        """A local run never goes HOME; forwarded to ``then`` once the recording is used up."""
        if self._next >= len(self._items) and self.then is not None:
            self.then.home()

    def odometry(self) -> Pose:
        if self._next >= len(self._items) and self.then is not None:
            return self.then.odometry()
        return self._pose

    def close(self) -> None:
        if self.then is not None:
            self.then.close()
