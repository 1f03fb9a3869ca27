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
"""

from __future__ import annotations

from pathrev.errors import PathrevError

__version__ = "0.1.0"
__all__ = ["PathrevError", "__version__"]
