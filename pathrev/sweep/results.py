"""A sweep's folder: its parameters, one result file per run, the table, the recording.

::

    DIR/sweep.json          the sweep's parameters (a resumed sweep must match them)
    DIR/runs/<key>.json     one finished run: its parameters, seed and figures (atomic)
    DIR/runs/<values,seed>/ the run's recordings, with --keep-runs only (SweepPlan.folders)
    DIR/results.csv         one row per run, rebuilt from runs/ when the sweep is complete
    DIR/sweep.rrd           success rate against each parameter (Rerun)

The per-run files are the record: a sweep killed at any moment loses at most the runs in
flight, and the same command skips the runs already there. ``results.csv`` holds only
parameters and figures (no timings, no host names), rows in the sweep's order, so the same
sweep on any engine writes the same bytes.

>>> import tempfile, pathlib
>>> store = SweepStore(pathlib.Path(tempfile.mkdtemp()))
>>> store.open({"grid": [["local.eps_rev", [50, 100]]], "seeds": [0]})
>>> store.save("s0-abc", {"params": {"local.eps_rev": 50}, "seed": 0, "figures": {"IRR.success_rate": 0.5}})
>>> sorted(store.done())
['s0-abc']
>>> store.open({"grid": [["local.eps_rev", [50, 200]]], "seeds": [0]})
Traceback (most recent call last):
pathrev.sweep.results.SweepMismatch: ...sweep.json: a different sweep is in this folder (grid differs); resume with the same parameters or use another out=DIR
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from pathrev.errors import PathrevError, RecordingError
from pathrev.recording import atomic_write_bytes, atomic_write_json, finite_json

SWEEP = "sweep.json"
RUNS = "runs"
CSV = "results.csv"
RRD = "sweep.rrd"
#: Version of the sweep folder's layout.
VERSION = 1
#: Figures that come first in the table, when present; the others follow in first-seen order.
LEADING = ("steps", "collisions")


class SweepMismatch(PathrevError):
    """``--out`` holds a different sweep than the one asked for."""


class SweepStore:
    """The files of one sweep folder."""

    def __init__(self, root: Path | str) -> None:
        self.root = Path(root)
        self.runs = self.root / RUNS

    def open(self, params: Mapping[str, Any]) -> None:
        """Create the folder with ``sweep.json``, or check that the one there matches."""
        path = self.root / SWEEP
        want = finite_json({"version": VERSION, **params})
        if path.exists():
            try:
                have = json.loads(path.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise RecordingError(f"{path}: not a readable sweep file ({exc})") from None
            if have != want:
                keys = [k for k in sorted(set(have) | set(want)) if have.get(k) != want.get(k)]
                raise SweepMismatch(
                    f"{path}: a different sweep is in this folder ({', '.join(keys)} differs); "
                    "resume with the same parameters or use another out=DIR"
                )
        else:
            if self.root.exists() and any(self.root.iterdir()):
                raise SweepMismatch(
                    f"{self.root}: the folder is not empty and holds no {SWEEP}; use another out=DIR"
                )
            atomic_write_json(path, want)
        self.runs.mkdir(parents=True, exist_ok=True)
        # A kill between writing a run's temporary file and renaming it leaves the temporary
        # file behind (never a torn result: results appear by rename only); it is dropped here.
        for stale in self.runs.glob(".*.json.*"):
            stale.unlink(missing_ok=True)

    def path(self, key: str) -> Path:
        return self.runs / f"{key}.json"

    def done(self) -> set[str]:
        """The keys of the runs that have a result file."""
        if not self.runs.exists():
            return set()
        return {p.stem for p in self.runs.glob("*.json")}

    def save(self, key: str, result: Mapping[str, Any]) -> None:
        """Write one run's result atomically."""
        atomic_write_json(self.path(key), dict(result))

    def load(self, key: str) -> dict:
        """One run's result."""
        path = self.path(key)
        try:
            return json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise RecordingError(f"{path}: not a readable run result ({exc})") from None


def columns(param_keys: Sequence[str], results: Iterable[Mapping[str, Any]]) -> list[str]:
    """The table's columns: the parameters, ``seed``, then the figures.

    >>> columns(["local.eps_rev"], [{"figures": {"IRR.success_rate": 1, "collisions": 2}}])
    ['local.eps_rev', 'seed', 'collisions', 'IRR.success_rate']
    """
    seen: dict[str, None] = {}
    for r in results:
        for k in r["figures"]:
            seen.setdefault(k, None)
    figures = [k for k in LEADING if k in seen] + [k for k in seen if k not in LEADING]
    return [*param_keys, "seed", *figures]


def cell(value: Any) -> str:
    """A value as the table writes it: numbers in full, ``inf``, bare strings, lists as JSON.

    >>> [cell(v) for v in (100, 0.1, float("inf"), "median", True, [0, 1], None)]
    ['100', '0.1', 'inf', 'median', 'true', '[0,1]', '']
    """
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return (
            repr(value)
            if math.isfinite(value)
            else ("inf" if value > 0 else "-inf" if value < 0 else "nan")
        )
    if isinstance(value, str | int):
        return str(value)
    return json.dumps(value, separators=(",", ":"))


def table(param_keys: Sequence[str], results: Sequence[Mapping[str, Any]]) -> str:
    """The CSV text: one row per result, in the order given."""
    cols = columns(param_keys, results)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(cols)
    for r in results:
        row = {**r["params"], "seed": r["seed"], **r["figures"]}
        writer.writerow([cell(row.get(c)) for c in cols])
    return buf.getvalue()


def write_table(
    path: Path | str, param_keys: Sequence[str], results: Sequence[Mapping[str, Any]]
) -> None:
    """Write ``results.csv`` atomically."""
    atomic_write_bytes(path, table(param_keys, results).encode())
