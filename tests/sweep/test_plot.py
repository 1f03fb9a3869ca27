"""sweep.rrd: for each grid key, the mean success rate at each value, on a timeline named by the key."""

from __future__ import annotations

import csv
import statistics
from pathlib import Path

import pytest
import sweep_fakes

from pathrev.scenarios import load
from pathrev.sweep.engines import LocalEngine
from pathrev.sweep.plan import plan, run_sweep

ROOT = Path(__file__).resolve().parents[2]


def _series(path: Path) -> dict[str, dict[int, float]]:
    from rerun.chunk import RrdReader

    out: dict[str, dict[int, float]] = {}
    for chunk in RrdReader(str(path)).stream():
        data = chunk.to_record_batch().to_pydict()
        if "Scalars:scalars" not in data:
            continue
        timeline = next(k for k in data if k.startswith("local."))
        series = out.setdefault(chunk.entity_path, {})
        for t, v in zip(data[timeline], data["Scalars:scalars"], strict=True):
            series[t] = v[0]
    return out


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    p = plan(
        load(ROOT / "scenarios" / "local-1d.toml"),
        ["eps_rev=50,100,200", "local.alpha=0.1,0.5"],
        "0-2",
        steps=10,
    )
    from pathrev.viz.sweep import write_rrd

    run_sweep(p, LocalEngine(2), out, fn=sweep_fakes.figures, plot=write_rrd)
    return out, list(csv.DictReader((out / "results.csv").open()))


def test_means_match_the_table(swept):
    """Each plotted point is the mean over the table's rows that have that value."""
    out, rows = swept
    series = _series(out / "sweep.rrd")
    for key, positions in [
        ("local.eps_rev", {"50": 50, "100": 100, "200": 200}),
        ("local.alpha", {"0.1": 0, "0.5": 1}),
    ]:
        for predictor in ("T", "U"):
            plotted = series[f"/sweep/{key}/rates/{predictor}"]
            for value, pos in positions.items():
                rates = [float(r[f"{predictor}.success_rate"]) for r in rows if r[key] == value]
                assert len(rates) == len(rows) // len(positions)
                assert plotted[pos] == pytest.approx(statistics.fmean(rates))
        collisions = series[f"/sweep/{key}/collisions"]
        for value, pos in positions.items():
            assert collisions[pos] == pytest.approx(
                statistics.fmean(float(r["collisions"]) for r in rows if r[key] == value)
            )


def test_whole_number_values_sit_at_themselves_others_at_their_index(swept):
    """eps_rev 50/100/200 are placed at 50/100/200; alpha 0.1/0.5 at 0/1."""
    out, _ = swept
    series = _series(out / "sweep.rrd")
    assert sorted(series["/sweep/local.eps_rev/rates/T"]) == [50, 100, 200]
    assert sorted(series["/sweep/local.alpha/rates/T"]) == [0, 1]
