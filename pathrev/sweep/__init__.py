"""Parameter sweeps: every combination of a grid of scenario values and seeds, one run each.

- :mod:`.grid` — ``--grid KEY=V1,V2,...`` and ``--seeds A-B``: parsing and expansion.
- :mod:`.task` — a run as a picklable :class:`~.task.Task`, and :func:`~.task.run_one`,
  which runs the local experiment (and the explorer) and returns the run's figures.
- :mod:`.engines` — where the runs run: a local process pool or Ray.
- :mod:`.plan` — the validated plan of a sweep and :func:`~.plan.run_sweep`, resumable.
- :mod:`.results` — the sweep's folder: ``sweep.json``, ``runs/<key>.json``, ``results.csv``.
- :mod:`.plot` — ``sweep.rrd``: success rate against each parameter.

Thesis §6 lists "more simulations with many different metrics and many different algorithms
to select reversibilities ... to find the best ones" as further work; §3.6 says the quality of
the approach depends on the choice of (hemi)metrics and thresholds. A sweep is that search.
"""

from __future__ import annotations

from pathrev.sweep.engines import LocalEngine, RayEngine, make_engine
from pathrev.sweep.grid import SHORT_FORMS, Axis, Point, expand, parse_axis, parse_grid, parse_seeds
from pathrev.sweep.plan import SweepPlan, best, plan, run_sweep
from pathrev.sweep.task import Task, run_one

__all__ = [
    "SHORT_FORMS",
    "Axis",
    "LocalEngine",
    "Point",
    "RayEngine",
    "SweepPlan",
    "Task",
    "best",
    "expand",
    "make_engine",
    "parse_axis",
    "parse_grid",
    "parse_seeds",
    "plan",
    "run_one",
    "run_sweep",
]
