"""Synthetic trees: their shapes, seeding, and the planted verdicts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pathrev.explorer import synthetic
from pathrev.explorer.tree import HOME, kleene_and

SHAPES = {"chain": synthetic.chain, "fan": synthetic.fan, "random": synthetic.random_tree}


def iterative_recursive(tree) -> list:
    """recursive by the definition, computed in id order (parents first): a reference for deep trees."""
    out = [True] * len(tree)
    for n in range(1, len(tree)):
        out[n] = kleene_and(tree[n]["local"], out[tree.parent(n)])
    return out


@pytest.mark.parametrize("shape", SHAPES, ids=list(SHAPES))
@settings(max_examples=25, deadline=None)
@given(n=st.integers(1, 300), seed=st.integers(0, 2**32 - 1))
def test_size_seed_and_recursive(shape, n, seed):
    """Each shape has exactly n nodes, is reproducible from its seed, and has correct recursive verdicts."""
    tree = SHAPES[shape](n, seed=seed)
    assert len(tree) == n
    assert SHAPES[shape](n, seed=seed).to_json() == tree.to_json()
    assert SHAPES[shape](n, seed=np.random.default_rng(seed)).to_json() == tree.to_json()
    assert [tree[i]["recursive"] for i in tree] == iterative_recursive(tree)
    assert tree.propagate() == 0
    for node in tree:
        kids = tree.children(node)
        assert len(kids) == len(tree.G.succ[node]) and set(kids) <= {"a5", "a6", "a7", "a8"}


@pytest.mark.parametrize("shape", SHAPES, ids=list(SHAPES))
def test_different_seeds_differ(shape):
    """Two seeds give two different trees (shape or verdicts)."""
    assert SHAPES[shape](200, seed=1).to_json() != SHAPES[shape](200, seed=2).to_json()


def test_chain_is_one_path():
    """A chain of n nodes is one sequence of n - 1 actions."""
    tree = synthetic.chain(1000, seed=4)
    assert tree.depth(999) == 999 and all(len(tree.children(n)) == 1 for n in range(999))
    assert tree.find(tree.sequence(999)) == 999


@pytest.mark.parametrize("width", [1, 2, 3, 4], ids=lambda w: f"width-{w}")
def test_fan_is_complete(width):
    """A fan fills each level breadth first: every node but the last level's has `width` children."""
    n = 200
    tree = synthetic.fan(n, seed=5, width=width)
    parents_full = (n - 1) // width
    kids = [len(tree.children(i)) for i in tree]
    assert kids[:parents_full] == [width] * parents_full
    assert sum(kids) == n - 1 and all(k <= width for k in kids)
    depths = tree.depths()
    assert depths == sorted(depths)


def test_random_tree_spreads():
    """A random tree with mean 2 children has nodes of 0..4 children and a logarithmic depth."""
    tree = synthetic.random_tree(5000, seed=6, mean_children=2.0)
    kids = {len(tree.children(i)) for i in tree}
    assert {0, 1, 2, 3} <= kids and max(kids) <= 4
    assert 5 <= max(tree.depths()) <= 60


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), eps=st.floats(0.01, 1000))
def test_planted_distances_agree_with_verdicts(seed, eps):
    """A planted distance is within eps exactly when its verdict is True, and None when untested."""
    tree = synthetic.random_tree(300, seed=seed, eps=eps, p_false=0.3, p_untested=0.2)
    for n in range(1, len(tree)):
        a = tree[n]
        for key, dkey in (("local", "d_local"), ("back_path", "d_back_path")):
            if a[key] is None:
                assert a[dkey] is None
            else:
                assert (a[dkey] < eps) == a[key] and a[dkey] <= 3 * eps
        if a["local"] is False and a["back_path"] is not None:
            assert a["back_path"] is False


def test_planted_rates_follow_parameters():
    """Planted verdict frequencies match the probabilities asked for (10^5 nodes, 4-sigma bounds)."""
    n, p_false, p_untested = 100_000, 0.1, 0.2
    tree = synthetic.random_tree(n, seed=8, p_false=p_false, p_untested=p_untested, decay=1.0)
    local = [tree[i]["local"] for i in range(1, n)]
    for p, value in ((p_false, False), (p_untested, None)):
        share = sum(v is value for v in local) / (n - 1)
        assert abs(share - p) < 4 * math.sqrt(p * (1 - p) / n)
    after_true = [tree[i]["back_path"] for i in range(1, n) if tree[i]["local"] is True]
    assert False not in after_true  # decay 1: a locally reversible step never fails the back path
    share = sum(v is None for v in after_true) / len(after_true)
    assert abs(share - p_untested) < 4 * math.sqrt(p_untested * (1 - p_untested) / len(after_true))


def test_back_path_decays_with_depth():
    """Deep sequences are back-path reversible less often than shallow ones (decay ** depth)."""
    tree = synthetic.chain(10_000, seed=9, decay=0.999, p_false=0.0, p_untested=0.0)
    shallow = sum(tree[i]["back_path"] for i in range(1, 201)) / 200  # expected about 0.90
    deep = sum(tree[i]["back_path"] for i in range(5000, 10_000)) / 5000  # expected about 0.003
    assert shallow > 0.8 and deep < 0.02


def test_home_only():
    """n = 1 is HOME alone."""
    tree = synthetic.random_tree(1, seed=0)
    assert len(tree) == 1 and tree[HOME]["recursive"] is True


@pytest.mark.parametrize(
    ("make", "kwargs", "match"),
    [
        (synthetic.chain, {"n": 0}, "at least one node"),
        (synthetic.chain, {"n": 5, "p_false": 1.5}, "p_false"),
        (synthetic.chain, {"n": 5, "p_false": 0.6, "p_untested": 0.6}, "p_false \\+ p_untested"),
        (synthetic.chain, {"n": 5, "eps": 0.0}, "eps"),
        (synthetic.chain, {"n": 5, "actions": ["a5", "a5"]}, "distinct"),
        (synthetic.fan, {"n": 5, "width": 5}, "width must be 1..4"),
        (synthetic.random_tree, {"n": 5, "mean_children": 0}, "mean_children"),
    ],
    ids=["no-nodes", "probability", "sum", "eps", "actions", "width", "mean"],
)
def test_bad_parameters_are_named(make, kwargs, match):
    """A bad parameter is a ValueError naming it."""
    with pytest.raises(ValueError, match=match):
        make(**kwargs)


@pytest.mark.slow
@pytest.mark.parametrize("shape", SHAPES, ids=list(SHAPES))
def test_a_million_nodes(shape):
    """A million-node tree builds and its bulk verdicts equal a full propagation."""
    tree = SHAPES[shape](1_000_000, seed=10)
    assert len(tree) == 1_000_000 and tree.propagate() == 0
