"""pathrev: learn which actions a robot can undo, and use it to behave safely.

Built on the thesis "Using the Concept of Reversibility to Develop Safe Behaviours in
Robotics": a robot tries an action and its counter-action, compares where it ends with where
it began, and learns which actions are irreversible. Avoiding those is obstacle avoidance, and
staying in a safe area.

Layers, each importing only those below it (checked by the import-linter contracts of
``pyproject.toml``, run in the tests):

- :mod:`pathrev.cli` — the commands: each parses, calls one function of the API, prints.
- :mod:`pathrev.api` — the sessions as typed functions (``explore``, ``local``, ``sweep``...).
- :mod:`pathrev.viz` — Rerun: the sinks, the maps; algorithms know it only as an observer.
- :mod:`pathrev.sweep` — parameter sweeps on a process pool or Ray.
- :mod:`pathrev.explorer` (the sequence tree from HOME and the global explorer),
  :mod:`pathrev.experiments` (the Switch and Actor of the local 1D/2D experiments) and
  :mod:`pathrev.gym` (Gymnasium environments and a reversibility shield), side by side.
- :mod:`pathrev.scenarios` — scenario files, validated once at load.
- :mod:`pathrev.environments` (one interface; SimBox, the Khepera II driver, the virtual
  Khepera, a replay, a robot on a port) and :mod:`pathrev.predictors` (IRR, REW, REW2, RL,
  RL2, RND, IRR-strong, MAJ), side by side.
- :mod:`pathrev.theory` — pure definitions (actions, (hemi)metrics, reversibility, models,
  exact graph reversibility). Imports nothing of pathrev.
- :mod:`pathrev.recording` (``events.jsonl``), then :mod:`pathrev.errors` at the bottom.

The explorer knows no particular robot: its environment declares its actions, motion and
timing models, and the simulator comes from the scenario
(:meth:`~pathrev.scenarios.Scenario.simulator`).

A session from Python::

    import pathrev
    result = pathrev.explore("wall-run", runs=50, seed=1)
    result.summary, result.tree, result.out
    pathrev.local("local-1d", steps=600).summary

``import pathrev`` stays light: the API is imported on first use.
"""

from __future__ import annotations

from typing import Any

from pathrev.errors import PathrevError

__version__ = "0.1.0"
#: The functions of :mod:`pathrev.api`, importable from ``pathrev`` (a sweep is
#: ``pathrev.api.sweep``: ``pathrev.sweep`` is the package).
API = ("explore", "resume_explore", "local", "resume_local")
__all__ = ["PathrevError", "__version__", *API]


def __getattr__(name: str) -> Any:
    if name in API:
        from pathrev import api

        return getattr(api, name)
    raise AttributeError(f"module 'pathrev' has no attribute {name!r}")
