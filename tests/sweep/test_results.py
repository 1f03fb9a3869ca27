"""The sweep folder: sweep.json guards resumes, run files are atomic, the table is deterministic."""

from __future__ import annotations

import csv
import io
import math

import pytest

from pathrev.errors import PathrevError
from pathrev.sweep.results import SweepMismatch, SweepStore, columns, table, write_table

PARAMS = {
    "scenario": {"name": "x", "sha256": "0" * 64},
    "grid": [["local.eps_rev", [50, math.inf]]],
    "seeds": [0, 1],
    "steps": 10,
    "runs": None,
    "kinds": ["local"],
}


def _rows():
    return [
        {
            "params": {"local.eps_rev": 50},
            "seed": 0,
            "figures": {"IRR.success_rate": 0.1, "collisions": 3},
        },
        {
            "params": {"local.eps_rev": math.inf},
            "seed": 0,
            "figures": {"collisions": 2, "IRR.success_rate": 1 / 3},
        },
    ]


def test_reopening_with_the_same_parameters_is_fine(tmp_path):
    """The same sweep opens its folder again (that is how a resume starts)."""
    store = SweepStore(tmp_path / "s")
    store.open(PARAMS)
    store.save("s0-a", {"figures": {}})
    SweepStore(tmp_path / "s").open(dict(PARAMS))
    assert SweepStore(tmp_path / "s").done() == {"s0-a"}


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("grid", [["local.eps_rev", [50, 100]]]),
        ("seeds", [0, 1, 2]),
        ("steps", 20),
        ("scenario", {"name": "x", "sha256": "1" * 64}),
    ],
    ids=["grid", "seeds", "steps", "scenario-changed"],
)
def test_a_different_sweep_in_the_folder_is_an_error(tmp_path, field, value):
    """Resuming with other parameters is refused and the message names what differs."""
    SweepStore(tmp_path).open(PARAMS)
    with pytest.raises(SweepMismatch, match=f"{field} differs") as info:
        SweepStore(tmp_path).open({**PARAMS, field: value})
    assert isinstance(info.value, PathrevError) and "\n" not in str(info.value)


def test_a_foreign_non_empty_folder_is_refused(tmp_path):
    """A folder with other files and no sweep.json is not taken over."""
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(SweepMismatch, match="not empty"):
        SweepStore(tmp_path).open(PARAMS)
    assert not (tmp_path / "sweep.json").exists()


def test_save_leaves_no_temporary_files(tmp_path):
    """A run's result is written atomically: only the final file remains."""
    store = SweepStore(tmp_path)
    store.open(PARAMS)
    store.save("s1-b", {"figures": {"x": 1}})
    assert sorted(p.name for p in store.runs.iterdir()) == ["s1-b.json"]
    assert store.load("s1-b") == {"figures": {"x": 1}}


def test_columns_put_parameters_seed_then_leading_figures():
    """Columns: grid keys, seed, steps/collisions first, then figures in first-seen order."""
    assert columns(["local.eps_rev"], _rows()) == [
        "local.eps_rev",
        "seed",
        "collisions",
        "IRR.success_rate",
    ]


def test_table_round_trips_values_exactly():
    """Floats are written in full (repr), inf as 'inf', so a re-read equals the figures."""
    rows = list(csv.DictReader(io.StringIO(table(["local.eps_rev"], _rows()))))
    assert rows[1]["local.eps_rev"] == "inf"
    assert float(rows[1]["IRR.success_rate"]) == 1 / 3
    assert [r["seed"] for r in rows] == ["0", "0"]


def test_table_does_not_depend_on_figure_dict_order(tmp_path):
    """Two runs whose figures arrive in other orders still give identical tables."""
    a, b = _rows()
    b2 = {**b, "figures": dict(reversed(list(b["figures"].items())))}
    assert table(["local.eps_rev"], [a, b]) == table(["local.eps_rev"], [a, b2])
    write_table(tmp_path / "r.csv", ["local.eps_rev"], [a, b])
    assert (tmp_path / "r.csv").read_text() == table(["local.eps_rev"], [a, b])


def test_opening_a_store_drops_the_temporary_files_a_kill_left(tmp_path):
    """A run's temporary file cut by a kill (before its rename) is removed when the sweep is
    opened again; finished results stay."""
    from pathrev.sweep.results import SweepStore

    store = SweepStore(tmp_path)
    store.open({"grid": {"eps_rev": [1, 2]}})
    store.save("a", {"figures": {}})
    stale = store.runs / ".b.json.x1y2z3"
    stale.write_text('{"fig')
    SweepStore(tmp_path).open({"grid": {"eps_rev": [1, 2]}})
    assert not stale.exists() and store.done() == {"a"}
