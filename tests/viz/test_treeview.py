"""The folded tree view: what it draws stands for the whole tree, and stays small at 10^4 nodes."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pathrev.explorer import queries, synthetic
from pathrev.explorer.tree import SequenceTree
from pathrev.viz import treeview


def first_drawn(tree: SequenceTree, folded: treeview.Folded, node: int) -> int:
    """The first node of ``node``'s path from HOME that is drawn and folded (or ``node``)."""
    drawn = set(folded.shown)
    for n in tree.path(node):
        if n in drawn and folded.size[n] > 1:
            return n
    return node


def check_laws(tree: SequenceTree, folded: treeview.Folded, frontier: set[int]) -> None:
    drawn = set(folded.shown)
    assert folded.shown[0] == tree.root and folded.parent[tree.root] is None
    assert sum(folded.size.values()) == len(tree)  # every node is drawn once, or in one fold
    assert sum(folded.frontier.values()) == len(frontier)
    owners: dict[int, int] = {}
    for n in tree:
        owner = first_drawn(tree, folded, n)
        assert owner in drawn  # a hidden node is found under the first drawn node of its path
        owners[owner] = owners.get(owner, 0) + 1
    assert owners == {n: folded.size[n] for n in folded.shown if folded.size[n] > 1} | {
        n: 1 for n in folded.shown if folded.size[n] == 1
    }
    for n in folded.shown:
        if folded.size[n] > 1:
            assert sum(folded.mix[n].values()) == folded.size[n]
        if folded.parent[n] is not None:
            assert folded.parent[n] == tree.parent(n) and folded.size[folded.parent[n]] == 1


@settings(max_examples=40, deadline=None)
@given(n=st.integers(1, 300), seed=st.integers(0, 1000), p_false=st.floats(0, 0.5))
def test_uniform_folds_are_uniform_and_everything_else_is_drawn(n, seed, p_false):
    """Without a budget a fold is a uniform subtree of two nodes or more, and a drawn node that
    is not a fold has children of another class or a mixed subtree below it."""
    tree = synthetic.random_tree(n, seed=seed, p_false=p_false)
    safe = set(queries.safe(tree))
    folded = treeview.fold(tree, safe, budget=None)
    check_laws(tree, folded, safe)
    classes = {m: treeview.verdict_class(tree[m], m == tree.root) for m in tree}
    for m in folded.shown:
        below = [d for d in tree if m in tree.path(d)]
        uniform = len({classes[d] for d in below}) == 1
        if folded.size[m] > 1:
            assert uniform and len(below) == folded.size[m]
        elif m != tree.root:
            assert len(below) == 1 or not uniform


@pytest.mark.parametrize("nodes", [10_000, 30_000])
def test_a_large_tree_is_drawn_within_the_budget(nodes):
    """At 10^4 nodes and more the view draws no more than its budget, and still stands for
    every node."""
    tree = synthetic.random_tree(nodes, seed=1)
    safe = set(queries.safe(tree))
    folded = treeview.fold(tree, safe)
    assert len(folded.shown) <= treeview.BUDGET
    assert sum(folded.size.values()) == len(tree)
    assert sum(folded.frontier.values()) == len(safe)
    assert len(treeview.fold(tree, safe, budget=None).shown) > treeview.BUDGET  # the cut mattered


def test_graph_ids_are_tree_ids_and_labels_name_them():
    """Each drawn node's graph id is its id in the tree; its label starts with it; a fold's
    label says how many nodes it stands for."""

    class Rec:
        def __init__(self):
            self.logged = []

        def log(self, path, archetype):
            self.logged.append((path, archetype))

    tree = SequenceTree()
    for seq in (["a5"], ["a5", "a5"], ["a5", "a6"], ["a6"]):
        tree.plant(tree.extend(seq), local=True, back_path=True)
    tree.plant(tree.extend(["a6", "a7"]), local=False, back_path=False)
    rec = Rec()
    folded = treeview.log_tree(rec, tree, frontier={2, 3})
    nodes = next(a for p, a in rec.logged if type(a).__name__ == "GraphNodes")
    ids = nodes.node_ids.as_arrow_array().to_pylist()
    labels = nodes.labels.as_arrow_array().to_pylist()
    assert [int(i) for i in ids] == list(folded.shown) == [0, 1, 4, 5]
    assert all(lb.startswith(f"{i} ") for i, lb in zip(ids, labels))
    assert labels[1] == "1 a5 +2 (2 frontier)"
