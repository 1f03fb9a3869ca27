"""The [local] table: shorthands, the thesis' defaults per dimension, and errors naming the key."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from pathrev import scenarios
from pathrev.errors import ScenarioError
from pathrev.predictors import NAMES
from pathrev.scenarios._table import Table
from pathrev.scenarios.local import parse

ROOT = Path(__file__).resolve().parents[2] / "scenarios"


def spec(**table):
    t = Table(table, "x.toml", "local")
    s = parse(t)
    t.done()
    return s


@pytest.mark.parametrize(
    "actions, names, dim",
    [
        ("1d", ("a1", "a2", "a3", "a4"), 1),
        ("2d", ("a5", "a6", "a7", "a8"), 2),
        (["a2", "a3"], ("a2", "a3"), 1),
        (["a1", "a6"], ("a1", "a6"), 2),
    ],
    ids=["1d", "2d", "list-1d", "list-mixed"],
)
def test_action_sets(actions, names, dim):
    """Shorthands and lists give the action names and the dimension."""
    s = spec(actions=actions)
    assert (s.actions, s.dimension) == (names, dim)


def test_thesis_defaults_per_dimension():
    """Without thresholds, 1D and 2D get the thesis' §5.1 values."""
    one, two = spec(actions="1d"), spec(actions="2d")
    assert (one.params.eps_rev, one.params.eps_orig, one.params.components) == (
        100.0,
        1000.0,
        (0, 1),
    )
    assert (two.params.eps_rev, two.params.eps_orig, two.params.components) == (
        2200.0,
        10000.0,
        None,
    )
    assert one.params.eps_dest == math.inf and one.params.alpha == 0.1
    assert (
        one.predictors == NAMES and one.steps == 3000 and one.window == 100 and one.censor is None
    )


def test_parameters_under_thesis_names():
    """Thresholds, metrics, selection and joining are read under the thesis' names."""
    s = spec(
        eps_rev=50,
        eps_orig="inf",
        eps_move=20,
        d_rev="rise",
        alpha=0.5,
        components=["rear"],
        select="within",
        k=3,
        join="percentile",
        percentile=90,
        on_unknown="random",
        predictors=["IRR", "RND"],
        censor="IRR",
        steps=12,
        window=10,
    )
    p = s.params
    assert (p.eps_rev, p.eps_orig, p.eps_move, p.d_rev, p.alpha, p.components) == (
        50,
        math.inf,
        20,
        "rise",
        0.5,
        (1,),
    )
    assert (p.select, p.k, p.join, p.percentile, p.on_unknown) == (
        "within",
        3,
        "percentile",
        90,
        "random",
    )
    assert (s.predictors, s.censor, s.steps, s.window) == (("IRR", "RND"), "IRR", 12, 10)


@pytest.mark.parametrize(
    "table, key",
    [
        ({"actions": "3d"}, "local.actions"),
        ({"actions": ["a1", "a9"]}, "local.actions"),
        ({"actions": ["a1", "a1"]}, "local.actions"),
        ({"predictors": ["IRR", "XYZ"]}, "local.predictors"),
        ({"censor": "XYZ"}, "local.censor"),
        ({"eps_rev": -1}, "local.eps_rev"),
        ({"eps_orig": "lots"}, "local.eps_orig"),
        ({"eps_dest": 5}, "local.eps_dest"),
        ({"alpha": 0}, "local.alpha"),
        ({"components": ["nose"]}, "local.components"),
        ({"d_rev": "cosine"}, "local.d_rev"),
        ({"steps": 0}, "local.steps"),
        ({"k": 0}, "local.k"),
    ],
    ids=[
        "actions-3d",
        "unknown-action",
        "twice",
        "unknown-predictor",
        "unknown-censor",
        "negative-eps",
        "eps-not-number",
        "finite-eps-dest",
        "alpha-zero",
        "unknown-sensor",
        "unknown-metric",
        "steps-0",
        "k-0",
    ],
)
def test_errors_name_the_key(table, key):
    """Each bad value is an error naming the file and the key."""
    with pytest.raises(ScenarioError, match=rf"x\.toml.*'{key}'"):
        spec(**table)


def test_none_unsets_optional_parameters():
    """``"none"`` stands for TOML's missing null where a parameter may be unset."""
    s = spec(move_fraction="none", eps_move="none", d_move="none")
    assert (s.params.move_fraction, s.params.eps_move, s.params.d_move) == (None, None, None)
    with pytest.raises(ScenarioError, match="local.eps_rev"):
        spec(eps_rev="none")


def test_unknown_key_is_caught():
    """A typo in the table is an error, not silently ignored."""
    with pytest.raises(ScenarioError, match="local.eps_reverse"):
        spec(eps_reverse=3)


@pytest.mark.parametrize(
    "name, eps_rev, eps_orig, dim",
    [
        ("local-1d.toml", 100, 1000, 1),
        ("local-2d.toml", 2200, 10000, 2),
        ("local-2d-tuned.toml", 150, 600, 2),
    ],
    ids=["1d", "2d", "2d-tuned"],
)
def test_repository_scenarios(name, eps_rev, eps_orig, dim):
    """The shipped scenarios load, with Euclidean metrics, eps_dest = inf and their thresholds."""
    s = scenarios.load(ROOT / name)
    p = s.local.params
    assert (p.eps_rev, p.eps_orig, s.local.dimension) == (eps_rev, eps_orig, dim)
    assert p.d_orig == p.d_rev == "euclidean" and p.eps_dest == math.inf and p.alpha == 0.1
    assert s.world.jams


# -- continuous actions ---------------------------------------------------------------------


def test_wheels_are_continuous_2d_actions():
    """actions = "wheels": random moves in move_range, matched within eps_act, 2D defaults."""
    from pathrev.theory.actions import WheelMoves

    s = spec(actions="wheels", move_range=[-400, 250], eps_act=75)
    assert s.continuous and s.actions == () and s.move_range == (-400, 250)
    assert isinstance(s.space, WheelMoves) and s.space.eps == 75.0 and s.dimension == 2
    assert s.params.eps_orig == 10000.0
    assert spec(actions="wheels", eps_act="inf").space.eps == math.inf
    assert not spec(actions="2d").continuous


@pytest.mark.parametrize(
    "table, says",
    [
        ({"move_range": [-2000000, 300]}, "beyond the robot's limit"),
        ({"move_range": [0, 1048577]}, "beyond the robot's limit"),
        ({"move_range": [300, -300]}, "low must be <= high"),
        ({"move_range": [0, 0]}, "null move"),
        ({"move_range": [1.5, 300]}, "whole numbers"),
        ({"move_range": [100]}, "[low, high]"),
        ({"eps_act": -1}, "must be >= 0"),
        ({"eps_act": "far"}, "expected a number"),
    ],
    ids=["beyond-limit-low", "beyond-limit-high", "reversed", "null", "fraction", "one-number",
         "negative-eps-act", "eps-act-not-a-number"],
)  # fmt: skip
def test_continuous_errors_name_the_key(table, says):
    """A move range the robot cannot execute, a negative eps_act: errors naming the key."""
    key = "local." + next(iter(table))
    with pytest.raises(ScenarioError, match=rf"x\.toml: key '{key}': .*{re.escape(says)}"):
        spec(actions="wheels", **table)


@pytest.mark.parametrize("key, value", [("move_range", [-300, 300]), ("eps_act", 50)])
def test_discrete_actions_take_no_action_threshold(key, value):
    """move_range and eps_act belong to continuous actions: with "2d" they are errors."""
    with pytest.raises(ScenarioError, match=rf"'local.{key}': only continuous actions"):
        spec(actions="2d", **{key: value})


def test_the_continuous_scenario():
    """local-2d-continuous.toml: the 2D world of local-2d.toml with random wheel moves."""
    s = scenarios.load(ROOT / "local-2d-continuous.toml")
    two = scenarios.load(ROOT / "local-2d.toml")
    assert s.local.continuous and s.local.steps == two.local.steps
    assert s.raw["world"] == two.raw["world"]
