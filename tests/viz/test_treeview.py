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


class Logged:
    """A stand-in for a recording stream that keeps what is logged, by entity path."""

    def __init__(self):
        self.logged: dict[str, list] = {}

    def log(self, path, archetype):
        self.logged.setdefault(path, []).append(archetype)

    def nodes(self, path: str) -> dict[str, list]:
        a = next(x for x in self.logged[path] if type(x).__name__ == "GraphNodes")
        out = {"ids": a.node_ids.as_arrow_array().to_pylist()}
        for key in ("labels", "positions", "show_labels"):
            value = getattr(a, key)
            out[key] = None if value is None else value.as_arrow_array().to_pylist()
        return out


@settings(max_examples=25, deadline=None)
@given(n=st.integers(1, 3000), seed=st.integers(0, 1000))
def test_the_whole_tree_fits_the_frame_and_the_written_labels_never_overlap(n, seed):
    """Every drawn node lies within the frame the view shows; the labels written out are at
    most MAX_LABELS, HOME's among them, inside the view, keeping clear of each other; every
    node still carries its full label for hovering and selection."""
    tree = synthetic.random_tree(n, seed=seed)
    rec = Logged()
    folded = treeview.log_tree(rec, tree, set(queries.safe(tree)))
    width, height = treeview.FRAME
    nodes = rec.nodes("/tree")
    assert [int(i) for i in nodes["ids"]] == list(folded.shown)
    assert all(-1e-9 <= x <= width + 1e-9 and -1e-9 <= y <= height + 1e-9
               for x, y in nodes["positions"])  # fmt: skip
    assert nodes["show_labels"] == [False]
    assert all(lb.startswith(f"{i} ") for i, lb in zip(nodes["ids"], nodes["labels"]))
    named = rec.nodes("/tree/labels")
    assert named["show_labels"] == [True] and "0" in named["ids"]
    assert set(named["ids"]) <= set(nodes["ids"]) and len(named["ids"]) <= treeview.MAX_LABELS
    boxes = []
    for text, (x, y) in zip(named["labels"], named["positions"]):
        half = (len(text) * treeview.CHAR + treeview.PAD) / 2
        boxes.append((x - half, y - treeview.LINE / 2, x + half, y + treeview.LINE / 2))
    m = treeview.MARGIN
    for i, a in enumerate(boxes):
        assert a[0] >= -m and a[2] <= width + m and a[1] >= -m - treeview.LINE
        assert a[3] <= height + m + treeview.LINE
        for b in boxes[:i]:
            assert a[2] <= b[0] or b[2] <= a[0] or a[3] <= b[1] or b[3] <= a[1]
    if len(boxes) < treeview.MAX_LABELS:  # room left: a node without a label has no room
        spaced, tall = [], (treeview.LINE + treeview.GAP) / 2  # as readable() spaces them
        for text, (x, y) in zip(named["labels"], named["positions"]):
            half = (len(text) * treeview.CHAR + treeview.PAD + treeview.GAP) / 2
            spaced.append((x - half, y - tall, x + half, y + tall))
        labelled = {int(i) for i in named["ids"]}
        for k, (x0, y0) in zip(folded.shown, nodes["positions"]):
            if k in labelled:
                continue
            text = treeview.short_label(tree, folded, k)
            x, y = treeview.label_at(x0, y0, root=k == tree.root)
            half = (len(text) * treeview.CHAR + treeview.PAD + treeview.GAP) / 2
            box = (x - half, y - tall, x + half, y + tall)
            outside = box[0] < -m or box[2] > width + m or box[3] > height + m + treeview.LINE
            assert outside or any(
                box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3]
                for b in spaced
            ), (k, text)


def test_the_tree_view_frames_the_whole_tree_and_keeps_the_layout():
    """The blueprint's tree view shows exactly the frame the tree is scaled into (plus its
    margin) and turns the graph's forces off, so the layered layout is what is seen."""
    from pathrev.viz import maps

    bp = maps.blueprint()
    right = bp.root_container.contents[1]
    graph = next(v for v in right.contents if type(v).__name__ == "GraphView")
    bounds = graph.properties["VisualBounds2D"].range.as_arrow_array().to_pylist()[0]
    width, height = treeview.FRAME
    assert bounds["x_range"][0] < 0 and bounds["x_range"][1] > width
    assert bounds["y_range"][0] < 0 and bounds["y_range"][1] > height
    for force in ("ForceLink", "ForceManyBody", "ForcePosition", "ForceCollisionRadius",
                  "ForceCenter"):  # fmt: skip
        assert graph.properties[force].enabled.as_arrow_array().to_pylist() == [False]


def test_the_counts_plot_shows_every_run_with_its_legend_at_the_top_left():
    """Both plots show the whole run range (not a window at the time cursor) and put the
    legend in the top-left corner, where the counts, all rising from zero, are still low."""
    from pathrev.viz import maps

    bp = maps.blueprint()
    tabs = bp.root_container.contents[0].contents[1]
    plots = [v for v in tabs.contents if type(v).__name__ == "TimeSeriesView"]
    assert [p.origin for p in plots] == ["/metrics", "/distances"]
    for plot in plots:
        corner = plot.properties["PlotLegend"].corner.as_arrow_array().to_pylist()
        assert corner == [1]  # Corner2D.LeftTop
        assert "VisibleTimeRanges" in plot.properties and "TimeAxis" in plot.properties


def test_a_fan_of_first_actions_labels_its_largest_folds_first():
    """A tree that fans out from HOME (as continuous moves do: dozens of first actions, too many
    to label on one row) writes out the labels of its largest first folds, not of its first ids."""
    tree = SequenceTree()
    sizes = [2, 3, 2, 4, 2, 3, 2, 7, 2, 2, 9, 2, 2, 5, 2, 2, 2, 3, 2, 2]
    for i, size in enumerate(sizes):
        first = f"({100 + i},{200 + i})"
        tree.plant(tree.extend([first]), local=True, back_path=True)
        for j in range(size - 1):
            tree.plant(tree.extend([first, f"({300 + j},{300 + j})"]), local=True, back_path=True)
    rec = Logged()
    folded = treeview.log_tree(rec, tree)
    firsts = [n for n in folded.shown if folded.parent[n] == tree.root]
    assert len(firsts) == len(sizes) and all(folded.size[n] > 1 for n in firsts)
    named = [int(i) for i in rec.nodes("/tree/labels")["ids"]]
    assert named[0] == tree.root and 1 < len(named) < len(firsts)
    assert folded.size[named[1]] == max(sizes)  # the largest fold comes right after HOME
    labelled = [folded.size[n] for n in named[1:]]
    unlabelled = [folded.size[n] for n in firsts if n not in named]
    assert sum(labelled) / len(labelled) > sum(unlabelled) / len(unlabelled)
