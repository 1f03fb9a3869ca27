"""One run of a sweep: a picklable :class:`Task` and :func:`run_one`, which any engine calls.

A task carries the scenario as parsed TOML (not a path), so a worker on another machine
needs nothing but pathrev; the grid values are applied there with
``Scenario.with_overrides``. :func:`run_one` runs the local experiment (and the explorer,
for a scenario with an ``[explore]`` table) into a recording folder and reduces the
recording to a flat dict of figures, the row of the sweep's table.

Where the recording goes is the task's ``keep``: a folder to keep it in, or ``None`` for a
temporary folder that is removed once the figures are read — sweeps of hundreds of runs do
not fill the disk with recordings.

>>> figures_from_summary({"kind": "local", "steps": 300, "collisions": 4,
...     "predictors": {"IRR": {"success_rate": 0.75, "predictions": 200, "abstentions": 8}}})
{'steps': 300, 'collisions': 4, 'IRR.success_rate': 0.75, 'IRR.abstentions': 8}
>>> figures_from_summary({"kind": "local", "steps": 3, "collisions": 1, "predictors": {"MAJ": {
...     "success_rate": 0.5, "balanced_accuracy": 0.5, "brier": None, "abstentions": 0}}})
{'steps': 3, 'collisions': 1, 'MAJ.success_rate': 0.5, 'MAJ.balanced_accuracy': 0.5, 'MAJ.abstentions': 0}
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pathrev.errors import RecordingError

#: The experiments a sweep can run, in the order a run does them.
KINDS: tuple[str, ...] = ("local", "explore")
#: The predictor figures that go into the table, in this order: the scores of
#: :func:`pathrev.predictors.scores.score` (``brier`` only for predictors with a continuous
#: verdict) and the abstentions.
PREDICTOR_FIGURES: tuple[str, ...] = (
    "success_rate",
    "balanced_accuracy",
    "precision",
    "recall",
    "brier",
    "abstentions",
)


@dataclass(frozen=True)
class Task:
    """Everything a worker needs for one run; plain data, so it pickles.

    ``scenario`` is the scenario's parsed TOML and ``source`` its name in messages;
    ``overrides`` the grid values as ``(dotted key, value)`` pairs; ``steps`` the local
    experiment's steps and ``runs`` the explorer's runs (``None``: the scenario's);
    ``kinds`` which experiments to run; ``keep`` where to keep the recordings (``None``:
    a temporary folder).
    """

    scenario: dict
    source: str
    overrides: tuple[tuple[str, Any], ...]
    seed: int
    steps: int | None = None
    runs: int | None = None
    kinds: tuple[str, ...] = ("local",)
    keep: str | None = None
    key: str = field(default="", compare=False)


def figures_from_summary(summary: Mapping[str, Any]) -> dict[str, Any]:
    """The figures of a local run's ``summary.json``: steps, collisions, per-predictor rates."""
    if summary.get("kind") != "local" or "predictors" not in summary:
        raise RecordingError(f"not a local summary: {sorted(summary)}")
    out: dict[str, Any] = {"steps": summary.get("steps"), "collisions": summary.get("collisions")}
    for name, figures in summary["predictors"].items():
        for fig in PREDICTOR_FIGURES:
            if figures.get(fig) is not None:
                out[f"{name}.{fig}"] = figures[fig]
    return out


#: The figures of an exploration's ``summary.json`` that go into the table (under ``explore.``).
EXPLORE_FIGURES: tuple[str, ...] = (
    "runs",
    "nodes",
    "safe",
    "irreversible_frontier",
    "collision_runs",
    "collisions",
    "local_holds",
    "back_path_holds",
    "max_depth",
)


def figures_from_explore(summary: Mapping[str, Any]) -> dict[str, Any]:
    """The figures of an exploration's ``summary.json``, under ``explore.``.

    >>> figures_from_explore({"kind": "explore", "seed": 1, "runs": 20, "nodes": 14, "safe": 9,
    ...     "collisions": 3, "territorial": False})
    {'explore.runs': 20, 'explore.nodes': 14, 'explore.safe': 9, 'explore.collisions': 3}
    """
    if summary.get("kind") != "explore":
        raise RecordingError(f"not an exploration summary: {sorted(summary)}")
    return {f"explore.{k}": summary[k] for k in EXPLORE_FIGURES if k in summary}


def _simbox(scenario, seed: int):
    from pathrev.environments.simbox import SimBox

    return SimBox.from_scenario(scenario, seed)


def _run_local(scenario, task: Task, out: Path) -> dict[str, Any]:
    """The local experiment on the scenario's simulator, as ``pathrev local`` runs it (no Rerun view)."""
    from pathrev.experiments import local

    config = local.LocalConfig(scenario, seed=task.seed, steps=task.steps)
    environment = _simbox(scenario, task.seed)
    try:
        summary = local.run(config, environment, out)
    finally:
        environment.close()
    return figures_from_summary(summary)


def _run_explore(scenario, task: Task, out: Path) -> dict[str, Any]:
    """An exploration session on the simulator, as ``pathrev explore`` runs it (no Rerun view)."""
    from pathrev.explorer import session

    return figures_from_explore(session.run(scenario, out=out, seed=task.seed, runs=task.runs))


_RUNNERS = {"local": _run_local, "explore": _run_explore}


def run_one(task: Task) -> dict[str, Any]:
    """Run one task and return its figures (a flat dict of numbers)."""
    from pathrev.scenarios import from_dict

    scenario = from_dict(task.scenario, task.source).with_overrides(dict(task.overrides))
    figures: dict[str, Any] = {}
    if task.keep is None:
        with tempfile.TemporaryDirectory(prefix="pathrev-sweep-") as tmp:
            for kind in task.kinds:
                figures.update(_RUNNERS[kind](scenario, task, Path(tmp) / kind))
        return figures
    keep = Path(task.keep)
    shutil.rmtree(keep, ignore_errors=True)  # a run cut short before its result was saved
    for kind in task.kinds:
        figures.update(_RUNNERS[kind](scenario, task, keep / kind))
    return figures
