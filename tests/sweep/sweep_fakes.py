"""Test-only task functions for the engines: cheap, deterministic, and able to fail on cue.

They live in their own module so that worker processes (spawned, or Ray's) can import them.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from pathrev.errors import UsageError

#: A seed whose run raises (set in the environment before the engine starts its workers).
FAIL_SEED = "PATHREV_TEST_FAIL_SEED"
#: A folder where each call leaves a file named after its task's key.
CALLS = "PATHREV_TEST_CALLS"


def figures(task) -> dict:
    """Figures that depend on the task's parameters and seed only (a stand-in for a run)."""
    text = repr((task.overrides, task.seed, task.steps))
    h = int(hashlib.sha256(text.encode()).hexdigest()[:8], 16)
    fail = os.environ.get(FAIL_SEED)
    if fail is not None and int(fail) == task.seed:
        raise UsageError(f"seed {task.seed} fails on purpose")
    calls = os.environ.get(CALLS)
    if calls:
        (Path(calls) / task.key).touch()
    return {"steps": task.steps, "collisions": h % 7, "T.success_rate": (h % 1000) / 1000, "U.success_rate": 0.5}


def square(x: int) -> int:
    """x squared, or a PathrevError for a negative x."""
    if x < 0:
        raise UsageError(f"negative: {x}")
    return x * x
