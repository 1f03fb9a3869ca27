"""Waiting on an event in tests: poll a condition until it holds, with a deadline.

A test waits for something to happen (a file appears, a robot stops, a move completes), never
for a time to pass; the deadline only turns a wait that would hang into a failure with a
message, and is generous so that a loaded machine does not trip it.
"""

from __future__ import annotations

import time
from collections.abc import Callable


def wait_until(
    condition: Callable[[], object], timeout: float, message: str, every: float = 0.01
) -> None:
    """Call ``condition`` every ``every`` s until it is true; fail with ``message`` after
    ``timeout`` s without it."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(message)
        time.sleep(every)
