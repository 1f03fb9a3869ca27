"""Test-only task functions for the engines: cheap, deterministic, and able to fail on cue.

They live in their own module so that worker processes (spawned, or Ray's) can import them.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from pathrev.errors import UsageError


def figures(task, fail_seed: int | None = None, calls: str | None = None) -> dict:
    """Figures that depend on the task's parameters and seed only (a stand-in for a run).

    Bind the options with ``functools.partial`` (it pickles): ``fail_seed`` makes that seed's
    run raise; ``calls`` is a folder where each call leaves a file named after its task's key.
    """
    text = repr((task.overrides, task.seed, task.steps))
    h = int(hashlib.sha256(text.encode()).hexdigest()[:8], 16)
    if fail_seed is not None and fail_seed == task.seed:
        raise UsageError(f"seed {task.seed} fails on purpose")
    if calls:
        (Path(calls) / task.key).touch()
    return {
        "steps": task.steps,
        "collisions": h % 7,
        "T.success_rate": (h % 1000) / 1000,
        "U.success_rate": 0.5,
    }


def square(x: int) -> int:
    """x squared, or a PathrevError for a negative x."""
    if x < 0:
        raise UsageError(f"negative: {x}")
    return x * x
