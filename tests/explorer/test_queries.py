"""Queries on a sequence tree: safe nodes, the irreversible frontier, one node, a depth."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pathrev.errors import UsageError
from pathrev.explorer import queries, synthetic
from pathrev.explorer.tree import HOME, SequenceTree

SYNTHETIC = st.builds(
    synthetic.random_tree,
    st.integers(1, 120),
    seed=st.integers(0, 2**32 - 1),
    mean_children=st.floats(0.5, 3.0),
    p_false=st.floats(0, 0.4),
    p_untested=st.floats(0, 0.4),
    decay=st.floats(0.5, 1.0),
)


@pytest.fixture
def small() -> SequenceTree:
    """HOME -> a5 (ok, home) -> a5 a6 (ok, not home) -> a5 a6 a7 (fails); HOME -> a7 (fails) -> a7 a5."""
    tree = SequenceTree()
    tree.observe(tree.extend(["a5"]), {"run": 0, "local": True, "back_path": True})
    tree.observe(tree.extend(["a5", "a6"]), {"run": 1, "local": True, "back_path": False})
    tree.observe(tree.extend(["a5", "a6", "a7"]), {"run": 2, "local": False, "back_path": False})
    tree.observe(tree.extend(["a7"]), {"run": 3, "local": False, "back_path": False})
    tree.extend(["a7", "a5"])
    return tree


def test_small_tree_answers(small):
    """On a hand-made tree, each query gives the ids worked out by hand."""
    assert queries.safe(small) == [1]
    assert queries.irreversible(small) == [3, 4]
    assert queries.at_depth(small, 0) == [0]
    assert queries.at_depth(small, 1) == [1, 4]
    assert queries.at_depth(small, 3) == [3]


@settings(max_examples=60, deadline=None)
@given(SYNTHETIC)
def test_safe_is_recursive_and_back_path(tree):
    """safe() lists exactly the nodes besides HOME whose recursive and back_path are both True
    (HOME, reversible by definition, is never counted)."""
    expected = [n for n in tree if tree[n]["recursive"] is True and tree[n]["back_path"] is True]
    assert tree.root == HOME and expected[0] == HOME
    assert queries.safe(tree) == expected[1:]


@settings(max_examples=60, deadline=None)
@given(SYNTHETIC)
def test_irreversible_is_the_first_failure_on_each_path(tree):
    """Every recursively irreversible node has exactly one frontier node on its path: the first False."""
    frontier = set(queries.irreversible(tree))
    for node in tree:
        path = tree.path(node)
        on_frontier = [n for n in path if n in frontier]
        if tree[node]["recursive"] is False:
            first_false = next(n for n in path if tree[n]["recursive"] is False)
            assert on_frontier == [first_false]
        else:
            assert on_frontier == []
    assert all(tree[tree.parent(n)]["recursive"] is not False for n in frontier)


@settings(max_examples=40, deadline=None)
@given(SYNTHETIC)
def test_depths_partition_the_tree(tree):
    """The nodes at depths 0..deepest are each node exactly once, with its sequence's length."""
    deepest = queries.summary(tree)["deepest"]
    layers = [queries.at_depth(tree, d) for d in range(deepest + 1)]
    assert sorted(n for layer in layers for n in layer) == list(tree)
    assert all(tree.depth(n) == d for d, layer in enumerate(layers) for n in layer)
    assert all(layers)


@settings(max_examples=30, deadline=None)
@given(SYNTHETIC)
def test_records_in_one_pass_equal_records_one_by_one(tree):
    """records() (one pass over the tree) equals record() node by node."""
    assert queries.records(tree) == [queries.record(tree, n) for n in tree]
    some = list(tree)[::3]
    assert queries.records(tree, some) == [queries.record(tree, n) for n in some]


@settings(max_examples=30, deadline=None)
@given(SYNTHETIC)
def test_summary_counts_agree_with_queries(tree):
    """The summary's counts equal the sizes of the queries and the verdict tallies, HOME left
    out of every one."""
    s = queries.summary(tree)
    assert s["nodes"] == len(tree) - 1
    assert s["safe"] == len(queries.safe(tree)) and s["irreversible"] == len(
        queries.irreversible(tree)
    )
    for key in ("local", "back_path", "recursive"):
        assert sum(s[key].values()) == len(tree) - 1
        assert s[key]["false"] == sum(1 for n in tree if n != HOME and tree[n][key] is False)


def test_node_info_has_path_and_history(small):
    """node_info gives the node's record, the records of its path from HOME, and its observations."""
    node = small.find(["a5", "a6", "a7"])
    info = queries.node_info(small, node)
    assert info["id"] == node and info["depth"] == 3 and info["sequence"] == ["a5", "a6", "a7"]
    assert [p["id"] for p in info["path"]] == [0, 1, 2, 3]
    assert [p["sequence"] for p in info["path"]] == [[], ["a5"], ["a5", "a6"], ["a5", "a6", "a7"]]
    assert [p["recursive"] for p in info["path"]] == [True, True, True, False]
    assert all("observations" not in p for p in info["path"])
    assert (
        info["observations"] == [{"run": 2, "local": False, "back_path": False}]
        and info["visits"] == 1
    )


@pytest.mark.parametrize(
    "node", [-1, 6, 100, "2", None], ids=["negative", "one-past", "far", "str", "none"]
)
def test_unknown_node_is_a_usage_error(small, node):
    """An id the tree does not hold is a QueryError (a UsageError and a ValueError) naming it."""
    with pytest.raises(
        queries.QueryError, match=rf"no node {node!r} in this tree \(ids are 0\.\.5\)"
    ) as info:
        queries.node_info(small, node)
    assert isinstance(info.value, UsageError) and isinstance(info.value, ValueError)


@pytest.mark.parametrize(
    ("depth", "match"),
    [
        (-1, "no depth -1"),
        (4, "no depth 4 in this tree \\(depths are 0..3\\)"),
        (1.5, "whole number"),
        (True, "whole number"),
    ],
    ids=["negative", "beyond-deepest", "float", "bool"],
)
def test_impossible_depth_is_a_usage_error(small, depth, match):
    """A negative depth, one beyond the deepest node, or a non-integer is a QueryError."""
    with pytest.raises(queries.QueryError, match=match):
        queries.at_depth(small, depth)


def test_home_only_tree():
    """A tree that holds only HOME: no safe node is counted (HOME is reversible by definition,
    not a count), nothing is irreversible, depth 0 is HOME."""
    tree = SequenceTree()
    assert tree[tree.root]["recursive"] is True and tree[tree.root]["back_path"] is True
    assert queries.summary(tree)["safe"] == 0
    assert (
        queries.safe(tree) == []
        and queries.irreversible(tree) == []
        and queries.at_depth(tree, 0) == [0]
    )
    with pytest.raises(queries.QueryError, match="depths are 0..0"):
        queries.at_depth(tree, 1)
