"""pathrev: learn which actions a robot can undo, and use it to behave safely.

Built on the thesis "Using the Concept of Reversibility to Develop Safe Behaviours in
Robotics": a robot tries an action and its counter-action, compares where it ends with where
it began, and learns which actions are irreversible. Avoiding those is obstacle avoidance, and
staying in a safe area.

Subpackages, with dependencies pointing one way:

- :mod:`pathrev.theory` — pure definitions (actions, (hemi)metrics, reversibility, models,
  exact graph reversibility). Imports nothing of pathrev.
- :mod:`pathrev.environments` — one interface; SimBox, the Khepera II driver, the virtual
  Khepera, a replay of a recording.
- :mod:`pathrev.predictors` — IRR, REW, REW2, RL, RL2, RND, IRR-strong, MAJ.
- :mod:`pathrev.experiments` — the Switch, the Actor of the local 1D/2D experiments, recordings.
- :mod:`pathrev.explorer` — the sequence tree from HOME and the global explorer.
- :mod:`pathrev.viz` — the Rerun sink; algorithms know it only as an observer.

A session from Python (:mod:`pathrev.api`), with the options of the commands as keywords::

    from pathrev import explore, local
    summary, tree = explore(scenario="wall-run", runs=50, seed=1)
    summary = local(scenario="local-1d", steps=600)

``import pathrev`` stays light: the two are imported on first use.
"""

from __future__ import annotations

from typing import Any

from pathrev.errors import PathrevError

__version__ = "0.1.0"
__all__ = ["PathrevError", "__version__", "explore", "local"]


def __getattr__(name: str) -> Any:
    if name in ("explore", "local"):
        from pathrev import api

        return getattr(api, name)
    raise AttributeError(f"module 'pathrev' has no attribute {name!r}")
