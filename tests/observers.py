"""Observers for tests of the Switch and the Actor (one copy of each).

:class:`EventLog` is an observer as the Switch's are (an ``on_event`` method) that keeps every
event it is given, in order, so that a test can assert what a run reported.
"""

from __future__ import annotations

from typing import Any


class EventLog:
    """Keeps every event in ``events``, in the order they came."""

    def __init__(self) -> None:
        self.events: list[dict[str, Any]] = []

    def on_event(self, event: dict[str, Any]) -> None:
        self.events.append(event)
