"""A sweep from start to end: the plan (every run, validated up front) and its execution.

:func:`plan` expands the grid and the seeds into runs and checks every combination
against the scenario before anything runs, so a bad key or value is an error at once, not
after an hour. :func:`run_sweep` skips the runs whose result is already in the folder, hands
the others to an engine, saves each result as it arrives, and writes ``results.csv`` and
``sweep.rrd`` once every run is done.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pathrev.errors import ScenarioError, UsageError
from pathrev.recording import dumps, finite_json
from pathrev.sweep.engines import Engine
from pathrev.sweep.grid import Axis, Point, expand, parse_grid, parse_seeds
from pathrev.sweep.results import CSV, RRD, SweepStore, write_table
from pathrev.sweep.task import KINDS, Task, run_one


@dataclass(frozen=True)
class SweepPlan:
    """Every run of a sweep, in the table's order."""

    scenario: Any
    axes: tuple[Axis, ...]
    seeds: tuple[int, ...]
    points: tuple[Point, ...]
    kinds: tuple[str, ...]
    steps: int | None = None
    runs: int | None = None

    @property
    def keys(self) -> list[str]:
        """The grid's dotted keys, in order."""
        return [a.key for a in self.axes]

    def identity(self) -> dict[str, Any]:
        """What ``sweep.json`` holds: a resumed sweep must have the same."""
        raw = json.dumps(finite_json(self.scenario.raw), sort_keys=True, separators=(",", ":"))
        return {
            "scenario": {
                "name": self.scenario.name,
                "sha256": hashlib.sha256(raw.encode()).hexdigest(),
            },
            "grid": [[a.key, list(a.values)] for a in self.axes],
            "seeds": list(self.seeds),
            "steps": self.steps,
            "runs": self.runs,
            "kinds": list(self.kinds),
        }

    def tasks(self, keep: Path | None = None) -> list[Task]:
        """One :class:`Task` per run; ``keep`` is the folder under which to keep recordings
        (one sub-folder per run, named by :meth:`folders`)."""
        folders = self.folders()
        return [
            Task(
                scenario=self.scenario.raw,
                source=self.scenario.source,
                overrides=p.params,
                seed=p.seed,
                steps=self.steps,
                runs=self.runs,
                kinds=self.kinds,
                keep=None if keep is None else str(keep / folders[p.key]),
                key=p.key,
            )
            for p in self.points
        ]


    def folders(self) -> dict[str, str]:
        """Each run's folder name under ``runs/`` with ``--keep-runs``, by its key: its grid
        values as typed and its seed, e.g. ``eps_rev=50,eps_orig=inf,seed=3``.

        Characters other than letters, digits and ``._=,+-`` become ``_``; where two runs
        would then share a name, or a name is longer than 120 characters, the run's key
        (its seed and a hash of its values) is added, so names are unique and stable.

        >>> from pathrev.scenarios import load
        >>> sweep = plan(load("local-1d"), ["eps_rev=50,inf", "local.join=mean"], "0-1")
        >>> list(sweep.folders().values())[:2]
        ['eps_rev=50,local.join=mean,seed=0', 'eps_rev=50,local.join=mean,seed=1']
        """
        from pathrev.sweep.results import cell

        given = {a.key: a.given for a in self.axes}
        names = {}
        for p in self.points:
            parts = [f"{given.get(k, k)}={cell(v)}" for k, v in p.params] + [f"seed={p.seed}"]
            names[p.key] = re.sub(r"[^A-Za-z0-9._=,+-]", "_", ",".join(parts))
        taken = Counter(names.values())
        return {
            key: name if taken[name] == 1 and len(name) <= 120 else f"{name[:120]}-{key}"
            for key, name in names.items()
        }


def _check(scenario, overrides: Mapping[str, Any], where: str) -> None:
    try:
        scenario.with_overrides(dict(overrides))
    except ScenarioError as exc:
        raise UsageError(f"{where}: {exc}") from None


def plan(
    scenario,
    grid: Sequence[str] | Sequence[Axis],
    seeds: str | Sequence[int],
    *,
    steps: int | None = None,
    runs: int | None = None,
    kinds: Sequence[str] | None = None,
) -> SweepPlan:
    """Expand and validate a sweep of ``scenario`` (a :class:`~pathrev.scenarios.Scenario`).

    ``kinds`` defaults to every experiment the scenario has a table for: ``local`` for a
    ``[local]`` table, ``explore`` for an ``[explore]`` table.
    """
    axes = tuple(a if isinstance(a, Axis) else None for a in grid)
    if any(a is None for a in axes):
        axes = tuple(parse_grid(list(grid)))
    seed_list = parse_seeds(seeds) if isinstance(seeds, str) else tuple(seeds)
    if kinds is None:
        kinds = tuple(k for k in KINDS if getattr(scenario, k, None) is not None)
    kinds = tuple(kinds)
    if not kinds:
        raise UsageError(
            f"{scenario.source}: the scenario has neither a [local] nor an [explore] table: nothing to sweep"
        )
    for k in kinds:
        if k not in KINDS:
            raise UsageError(f"unknown experiment {k!r} (known: {', '.join(KINDS)})")
    for axis in axes:
        for value in axis.values:
            _check(scenario, {axis.key: value}, f"grid={axis.given}={dumps(value)}")
    points = expand(list(axes), seed_list)
    if len(axes) > 1:
        seen: set[tuple] = set()
        for p in points:
            if p.params not in seen:
                seen.add(p.params)
                _check(
                    scenario,
                    p.overrides(),
                    "grid=" + " ".join(f"{k}={dumps(v)}" for k, v in p.params),
                )
    return SweepPlan(
        scenario=scenario,
        axes=axes,
        seeds=seed_list,
        points=tuple(points),
        kinds=kinds,
        steps=steps,
        runs=runs,
    )


def _result(point: Point, figures: Mapping[str, Any]) -> dict[str, Any]:
    return {
        "key": point.key,
        "params": dict(point.params),
        "seed": point.seed,
        "figures": dict(figures),
    }


def run_sweep(
    sweep: SweepPlan,
    engine: Engine,
    out: Path | str,
    *,
    keep_runs: bool = False,
    progress: Callable[[int, int], object] | None = None,
    fn: Callable[[Task], Mapping[str, Any]] = run_one,
    plot: Callable[[Path, Sequence[Axis], list[dict[str, Any]]], object] | None = None,
) -> list[dict[str, Any]]:
    """Run every run of ``sweep`` not yet done in ``out``; return all results in order.

    ``fn`` is the function a worker calls on a task (:func:`~pathrev.sweep.task.run_one`).
    ``progress(done, total)`` is called at the start and after each run. Once every run is
    done, ``results.csv`` is written, and ``plot(path, axes, results)`` draws ``sweep.rrd``
    (:func:`pathrev.viz.sweep.write_rrd`, which :func:`pathrev.api.sweep` passes: the sweep
    knows no drawing).
    """
    out = Path(out)
    engine.check()
    store = SweepStore(out)
    store.open(sweep.identity())
    tasks = sweep.tasks(store.runs if keep_runs else None)
    done = store.done()
    pending = [t for t in tasks if t.key not in done]
    by_key = {p.key: p for p in sweep.points}
    finished = len(tasks) - len(pending)
    if progress:
        progress(finished, len(tasks))
    for i, figures in engine.map(fn, pending):
        key = pending[i].key
        store.save(key, finite_json(_result(by_key[key], figures)))
        finished += 1
        if progress:
            progress(finished, len(tasks))
    results = [_result(p, store.load(p.key)["figures"]) for p in sweep.points]
    write_table(out / CSV, sweep.keys, results)
    if plot is not None:
        plot(out / RRD, sweep.axes, results)
    return results


#: The figures a sweep may rank by (``--objective``), each with whether higher is better.
OBJECTIVES: dict[str, bool] = {
    "success_rate": True,
    "balanced_accuracy": True,
    "precision": True,
    "recall": True,
    "brier": False,
}


def check_objective(name: str) -> str:
    """``name`` if a sweep can rank by it, else a :class:`UsageError` naming it.

    >>> check_objective("brier")
    'brier'
    >>> check_objective("speed")
    Traceback (most recent call last):
    pathrev.errors.UsageError: objective='speed': unknown figure 'speed' (known: success_rate, balanced_accuracy, precision, recall, brier)
    """
    if name not in OBJECTIVES:
        raise UsageError(f"objective={name!r}: unknown figure {name!r} (known: {', '.join(OBJECTIVES)})")
    return name


def group_means(
    results: Sequence[Mapping[str, Any]], figure: str
) -> list[tuple[dict[str, Any], float, int]]:
    """Each grid combination's mean of ``figure`` over its seeds: ``(params, mean, runs)``, in grid order.

    >>> rows = [{"params": {"e": e}, "seed": s, "figures": {"x": v}} for e, s, v in [(1, 0, 2), (1, 1, 4), (2, 0, 5)]]
    >>> group_means(rows, "x")
    [({'e': 1}, 3.0, 2), ({'e': 2}, 5.0, 1)]
    """
    groups: dict[str, tuple[dict, list[float]]] = {}
    for r in results:
        v = r["figures"].get(figure)
        if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v):
            groups.setdefault(dumps(r["params"]), (dict(r["params"]), []))[1].append(float(v))
    return [(params, round(math.fsum(vs) / len(vs), 12), len(vs)) for params, vs in groups.values()]


def best(
    results: Sequence[Mapping[str, Any]], figure: str, higher: bool | None = None
) -> tuple[dict[str, Any], float, int] | None:
    """The parameters with the best mean of ``figure`` over seeds: ``(params, mean, runs)``.

    Best is highest, or lowest where ``higher`` is false; by default as :data:`OBJECTIVES`
    says of the figure's last part (the Brier score is better low), else highest. Ties go to
    the combination listed first in the grid.

    >>> rows = [{"params": {"eps_rev": e}, "seed": s, "figures": {"IRR.success_rate": r}}
    ...         for e, s, r in [(50, 0, 0.6), (50, 1, 0.8), (100, 0, 0.9), (100, 1, 0.9)]]
    >>> best(rows, "IRR.success_rate")
    ({'eps_rev': 100}, 0.9, 2)
    """
    if higher is None:
        higher = OBJECTIVES.get(figure.rsplit(".", 1)[-1], True)
    top = None
    for params, mean, n in group_means(results, figure):
        if top is None or (mean > top[1] if higher else mean < top[1]):
            top = (params, mean, n)
    return top
