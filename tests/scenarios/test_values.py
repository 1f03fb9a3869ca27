"""One reading of command-line values for ``sweep --grid`` and ``replay --set``."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pathrev import cli
from pathrev.cli.replay import parse_overrides
from pathrev.scenarios.values import parse_value
from pathrev.sweep.grid import parse_axis

ROOT = Path(__file__).resolve().parents[2]
S1D = str(ROOT / "scenarios" / "local-1d.toml")

CASES = [
    ("100", 100),
    ("2.5", 2.5),
    ("true", True),
    ('"median"', "median"),
    ("median", "median"),
    ("[0, 1]", [0, 1]),
    ("[front,rear]", ["front", "rear"]),
    ("[front, 3]", ["front", 3]),
    ("[]", []),
]


@pytest.mark.parametrize(("text", "expected"), CASES)
def test_both_entry_points_read_a_value_alike(text, expected):
    """``--grid components=V`` and ``--set components=V`` give the same value."""
    assert parse_value(text) == expected
    assert parse_axis(f"local.components={text}").values == (expected,)
    assert parse_overrides([f"components={text}"]) == {"components": expected}


def test_inf_is_a_float():
    value = parse_value("inf")
    assert isinstance(value, float) and math.isinf(value)


@given(st.integers(min_value=-(10**12), max_value=10**12))
def test_integers_stay_integers(n):
    value = parse_value(str(n))
    assert value == n and isinstance(value, int)


@given(st.lists(st.sampled_from(["front", "rear", "left", "right"]), max_size=4))
def test_bare_word_lists_are_lists_of_strings(words):
    assert parse_value("[" + ",".join(words) + "]") == words


def test_replay_set_accepts_sensor_names(tmp_path):
    """``replay --set components=[front,rear]`` runs (it used to be rejected as a string)."""
    run = tmp_path / "run"
    args = ["local", "--scenario", S1D, "--steps", "60", "--seed", "1", "--out", str(run)]
    assert cli.main([*args, "--predictors", "IRR"]) == 0
    out = tmp_path / "again"
    assert cli.main(["replay", str(run), "--set", "components=[rear]", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["overrides"] == {"components": ["rear"]}
