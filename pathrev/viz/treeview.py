"""The sequence tree as a graph that stays readable at 10^4 nodes and more (``/tree``).

Drawing every node of a large tree gives an unreadable cloud, so the view *folds*: a subtree
whose nodes all have the same verdict class (:func:`verdict_class`: safe, irreversible,
back path failing, untested) and that holds more than one node is drawn as one node, its root,
labelled with how many nodes it stands for (``+k``) and how many of them are on the frontier.
Below a first failure every node is irreversible (recursive reversibility is monotone), so the
irreversible part folds into the frontier of failure; a uniformly safe region folds into its
top node. What stays visible is where the verdicts change, which is what a reader looks for.
When that is still more than :data:`BUDGET` nodes, every subtree below the deepest depth that
keeps the drawing within the budget is folded as well, whatever it holds; such a fold is
coloured by its root and its label counts the classes inside (a 10^4-run session of the
default box: about 10^4 nodes drawn as about 300).

Colours (:func:`node_colour`): green safe, red irreversible, blue back path failing only, grey
untested, HOME yellow; a safe node still on the frontier (an action of the session untried
from it) is light green. Folds are drawn larger (by the logarithm of their size).

Fitting the panel: the layered layout (:func:`layout`) is scaled into a fixed :data:`FRAME`,
about the shape of the panel, and the blueprint frames exactly that (:func:`visual_bounds`,
with the graph's forces off), so the whole tree is in view at every snapshot. A frame unit is
about a screen point in the default window, which keeps a label's text legible.

Labels: only what can be read is written out (:func:`readable`): HOME, the first actions (the
largest first), and then the largest folds and the shallowest nodes, each as long as its label does not overlap
one already placed. They are logged to ``/tree/labels`` as text boxes under their nodes. Every
node of ``/tree`` still carries its full label (``id action``, ``+k`` and what a fold holds),
shown when the pointer rests on it and in the selection panel.

Finding a node by its id: every drawn node's graph id *is* its id in the tree (in
``/tree/labels`` too), and labels start with it. A node hidden in a fold sits under the first
node of its path that is drawn: ``pathrev tree DIR --node ID`` prints that path.

Decided here (the thesis draws no tree): the folding rules above, the budget, that folds
need two nodes or more (a single node is drawn as itself), the frame and which labels show.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from pathrev.viz.palette import BLUE, FRONTIER, GREEN, GREY, HOME, RED

#: Verdict classes, in the order :func:`verdict_class` tests them.
CLASSES = ("home", "safe", "irreversible", "back_path_fails", "untested")
COLOURS = {"home": HOME, "safe": GREEN, "irreversible": RED, "back_path_fails": BLUE,
           "untested": GREY}  # fmt: skip
#: Nodes drawn at most (beyond it, subtrees below a depth are folded whatever they hold).
BUDGET = 400
#: The frame the tree is drawn in, in graph units (width, height): the panel's shape, and
#: about a screen point a unit in the default window.
FRAME = (300.0, 460.0)
#: The margin around :data:`FRAME` that the view shows (room for the labels at the edges).
MARGIN = 40.0
#: A label box's width per character, its padding and its height, in graph units (the
#: viewer's default font, measured on a screenshot).
CHAR, PAD, LINE = 8.0, 10.0, 22.0
#: Labels written out at most, and the free space kept between two of them.
MAX_LABELS = 16
GAP = 4.0


def verdict_class(attrs: dict, root: bool = False) -> str:
    """``home``, ``safe`` (recursive and back path true), ``irreversible`` (recursive or local
    false), ``back_path_fails`` (only the back path failed) or ``untested``."""
    if root:
        return "home"
    if attrs.get("recursive") is True and attrs.get("back_path") is True:
        return "safe"
    if attrs.get("recursive") is False or attrs.get("local") is False:
        return "irreversible"
    if attrs.get("back_path") is False:
        return "back_path_fails"
    return "untested"


def node_colour(attrs: dict, root: bool = False) -> tuple[int, int, int]:
    """Green safe, red irreversible, blue locally reversible only, grey untested; HOME yellow."""
    return COLOURS[verdict_class(attrs, root)]


@dataclass(frozen=True)
class Folded:
    """The drawn part of a tree: ``shown`` node ids (parents first), each one's drawn
    ``parent`` (``None`` for HOME), the ``size`` of what it stands for (1 unless folded), the
    ``frontier`` nodes among those, its verdict ``kind``, and for a fold ``mix``: how many of
    its nodes are of each verdict class."""

    shown: tuple[int, ...]
    parent: dict[int, int | None]
    size: dict[int, int]
    frontier: dict[int, int]
    kind: dict[int, str]
    mix: dict[int, dict[str, int]]

    def children(self) -> dict[int, list[int]]:
        kids: dict[int, list[int]] = {n: [] for n in self.shown}
        for n in self.shown:
            p = self.parent[n]
            if p is not None:
                kids[p].append(n)
        return kids


def fold(tree, frontier: Iterable[int] = (), budget: int | None = BUDGET) -> Folded:
    """Fold the uniform subtrees of ``tree`` (a :class:`~pathrev.explorer.tree.SequenceTree`);
    if more than ``budget`` nodes would still be drawn, also fold every subtree below the
    deepest depth that keeps the drawing within it (those folds are mixed: ``mix`` counts
    their classes). ``budget=None`` draws every non-uniform node.

    One pass up (children have larger ids than their parents) and one down: no recursion.

    >>> from pathrev.explorer.tree import SequenceTree
    >>> t = SequenceTree()
    >>> for seq in (["a5"], ["a5", "a5"], ["a5", "a6"], ["a6"]):
    ...     _ = t.plant(t.extend(seq), local=True, back_path=True)
    >>> f = fold(t)
    >>> f.shown, f.size[1], f.kind[1]
    ((0, 1, 4), 3, 'safe')
    >>> fold(t, budget=2).shown, fold(t, budget=2).mix[1]
    ((0, 1, 4), {'safe': 3})
    """
    n = len(tree)
    root = tree.root
    front = set(frontier)
    parents = [-1] * n
    kinds = [""] * n
    depth = [0] * n
    for node in range(n):
        if node != root:
            parents[node] = p = tree.parent(node)
            depth[node] = depth[p] + 1
        kinds[node] = verdict_class(tree[node], node == root)
    size = [1] * n
    inside = [1 if node in front else 0 for node in range(n)]
    uniform = [True] * n
    for node in range(n - 1, 0, -1):
        p = parents[node]
        size[p] += size[node]
        inside[p] += inside[node]
        if not uniform[node] or kinds[node] != kinds[p]:
            uniform[p] = False
    cut = n  # no depth cut
    if budget is not None:
        per_depth: dict[int, int] = {}
        for node in _drawn(parents, uniform, size, root, n, cut):
            per_depth[depth[node]] = per_depth.get(depth[node], 0) + 1
        if sum(per_depth.values()) > budget:
            total, cut = 0, 0
            for d in sorted(per_depth):
                total += per_depth[d]
                if total > budget:
                    break
                cut = d
    shown = _drawn(parents, uniform, size, root, n, cut, depth)
    folded = {m for m in shown if m != root and size[m] > 1 and (uniform[m] or depth[m] >= cut)}
    mix: dict[int, dict[str, int]] = {m: {} for m in folded}
    owner = {m: m for m in folded}
    for node in range(1, n):
        o = owner.get(parents[node]) if node not in owner else None
        if o is not None:
            owner[node] = o
    for node, o in owner.items():
        mix[o][kinds[node]] = mix[o].get(kinds[node], 0) + 1
    return Folded(
        shown=tuple(shown),
        parent={m: (None if m == root else parents[m]) for m in shown},
        size={m: size[m] if m in folded else 1 for m in shown},
        frontier={m: inside[m] if m in folded else int(m in front) for m in shown},
        kind={m: kinds[m] for m in shown},
        mix=mix,
    )


def _drawn(parents, uniform, size, root, n, cut, depth=None) -> list[int]:
    """The nodes drawn: HOME, then every node whose parent is drawn and not folded."""
    shown: list[int] = []
    open_ = [False] * n  # drawn and not folded: its children are drawn
    for node in range(n):
        if node != root and not open_[parents[node]]:
            continue
        shown.append(node)
        stops = uniform[node] or (depth is not None and depth[node] >= cut)
        open_[node] = node == root or not (size[node] > 1 and stops)
    return shown


def layout(root: int, children: Callable[[int], list[int]]) -> dict[int, tuple[float, float]]:
    """A layered layout: ``y`` the depth, ``x`` the leaves in depth-first order (no recursion);
    a parent sits midway over its first and last children."""
    pos: dict[int, tuple[float, float]] = {}
    leaf = 0
    stack: list[tuple[int, int, bool]] = [(root, 0, False)]
    while stack:
        node, depth, done = stack.pop()
        kids = children(node)
        if done or not kids:
            if kids:
                xs = [pos[c][0] for c in kids]
                pos[node] = ((min(xs) + max(xs)) / 2, depth)
            else:
                pos[node] = (float(leaf), depth)
                leaf += 1
            continue
        stack.append((node, depth, True))
        for c in reversed(kids):
            stack.append((c, depth + 1, False))
    return pos


def place(pos: dict[int, tuple[float, float]]) -> dict[int, tuple[float, float]]:
    """``layout``'s positions (leaf order, depth) scaled into :data:`FRAME`: the leaves spread
    over its width, the depths over its height, HOME at the top.

    >>> place({0: (1.0, 0), 1: (0.0, 1), 2: (2.0, 1)})
    {0: (150.0, 0.0), 1: (0.0, 460.0), 2: (300.0, 460.0)}
    >>> place({0: (0.0, 0)})
    {0: (150.0, 0.0)}
    """
    width, height = FRAME
    wide = max(x for x, _ in pos.values())
    deep = max(y for _, y in pos.values())
    return {
        n: (x / wide * width if wide else width / 2, y / deep * height if deep else 0.0)
        for n, (x, y) in pos.items()
    }


def visual_bounds():
    """The blueprint's bounds of the tree's view: :data:`FRAME` and :data:`MARGIN`."""
    import rerun.blueprint as rrb

    width, height = FRAME
    return rrb.VisualBounds2D(
        x_range=[-MARGIN, width + MARGIN], y_range=[-MARGIN - LINE, height + MARGIN + LINE]
    )


def short_label(tree, folded: Folded, node: int) -> str:
    """The label written out: ``id action``, and ``+k`` for a fold (HOME is ``0 HOME``)."""
    text = f"{node} {_label(tree[node].get('action'))}"
    return text + (f" +{folded.size[node] - 1}" if folded.size[node] > 1 else "")


def label_at(x: float, y: float, root: bool = False) -> tuple[float, float]:
    """Where a node's label box is centred: just under the node (above HOME, the top)."""
    return (x, y - LINE / 2 - 6) if root else (x, y + LINE / 2 + 6)


def readable(
    folded: Folded, xy: dict[int, tuple[float, float]], text: Callable[[int], str],
    depth: Callable[[int], int], limit: int = MAX_LABELS,
) -> list[int]:  # fmt: skip
    """The nodes whose labels are written out: HOME and the first actions (the largest folds
    among them first: a session of continuous moves fans out into dozens of first actions, too
    many to label them all), then the deeper folds, largest first, then the other nodes,
    shallowest first; each only if its label, a box of
    ``len(text) * CHAR + PAD`` by ``LINE`` at :func:`label_at`, keeps :data:`GAP` from every
    label already placed and stays within the view. At most ``limit``.

    >>> f = Folded((0, 1, 2), {0: None, 1: 0, 2: 0}, {0: 1, 1: 5, 2: 1}, {0: 0, 1: 0, 2: 0},
    ...            {0: "home", 1: "safe", 2: "safe"}, {1: {"safe": 5}})
    >>> readable(f, {0: (150, 0), 1: (0, 460), 2: (5, 460)}, str, {0: 0, 1: 1, 2: 1}.get)
    [0, 1]
    """
    width, height = FRAME
    first = sorted((n for n in folded.shown if depth(n) <= 1),
                   key=lambda n: (depth(n), -folded.size[n], n))  # fmt: skip
    folds = sorted((n for n in folded.shown if folded.size[n] > 1 and depth(n) > 1),
                   key=lambda n: (-folded.size[n], n))  # fmt: skip
    rest = sorted((n for n in folded.shown if folded.size[n] == 1 and depth(n) > 1),
                  key=lambda n: (depth(n), n))  # fmt: skip
    boxes: list[tuple[float, float, float, float]] = []
    chosen: list[int] = []
    for n in [*first, *folds, *rest]:
        if len(chosen) >= limit:
            break
        x, y = label_at(*xy[n], root=folded.parent[n] is None)
        half, tall = (len(text(n)) * CHAR + PAD) / 2 + GAP / 2, LINE / 2 + GAP / 2
        box = (x - half, y - tall, x + half, y + tall)
        inside = box[0] >= -MARGIN and box[2] <= width + MARGIN and box[3] <= height + MARGIN + LINE
        if inside and not any(
            box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3] for b in boxes
        ):
            boxes.append(box)
            chosen.append(n)
    return chosen


def log_tree(rec: Any, tree, frontier: Iterable[int] = ()) -> Folded:
    """Log the folded tree to ``/tree`` as ``rr.GraphNodes`` (every label for hovering and
    selection, none written out) and ``rr.GraphEdges``, and the readable labels to
    ``/tree/labels``; returns what was drawn. A wheel move's label reads as a turn and a
    distance (``turn 35°, 96 mm``); the thesis' actions keep their names."""
    import rerun as rr

    front = set(frontier)
    f = fold(tree, front)
    kids = f.children()
    xy = place(layout(tree.root, lambda n: sorted(kids[n], key=lambda c: tree[c]["action"])))
    depth: dict[int, int] = {}
    for n in f.shown:  # parents first
        depth[n] = 0 if f.parent[n] is None else depth[f.parent[n]] + 1
    leaves = sum(1 for n in f.shown if not kids[n])
    spacing = FRAME[0] / max(leaves - 1, 1)
    base = min(6.0, max(2.0, 0.45 * spacing))
    ids, labels, colours, radii = [], [], [], []
    for n in f.shown:
        ids.append(str(n))
        name = short_label(tree, f, n)
        if f.size[n] > 1:
            parts = [f"{k} {c}" for c, k in sorted(f.mix[n].items()) if len(f.mix[n]) > 1]
            if f.frontier[n]:
                parts.append(f"{f.frontier[n]} frontier")
            if parts:
                name += f" ({', '.join(parts)})"
        labels.append(name)
        colour = COLOURS[f.kind[n]]
        if f.size[n] == 1 and n in front:
            colour = FRONTIER
        colours.append(colour)
        radii.append(base * min(3.0, 1.0 + 0.4 * math.log2(f.size[n])))
    edges = [(str(f.parent[n]), str(n)) for n in f.shown if f.parent[n] is not None]
    rec.log(
        "/tree",
        rr.GraphNodes(ids, labels=labels, colors=colours, positions=[xy[n] for n in f.shown],
                      radii=radii, show_labels=False),
    )  # fmt: skip
    rec.log("/tree", rr.GraphEdges(edges, graph_type="undirected"))  # HOME on top says it
    named = readable(f, xy, lambda n: short_label(tree, f, n), depth.__getitem__)
    colour_of = dict(zip(f.shown, colours, strict=True))
    rec.log(
        "/tree/labels",
        rr.GraphNodes([str(n) for n in named], labels=[short_label(tree, f, n) for n in named],
                      colors=[colour_of[n] for n in named],
                      positions=[label_at(*xy[n], root=n == tree.root) for n in named],
                      show_labels=True),
    )  # fmt: skip
    return f


def _label(action: str | None) -> str:
    """A node's action as its label shows it: ``HOME`` for the root, a wheel move as a turn and
    a distance, a thesis action by its name.

    >>> _label(None), _label("a5"), _label("(1000,1400)")
    ('HOME', 'a5', 'turn 35°, 96 mm')
    """
    if not action:
        return "HOME"
    from pathrev.environments.robot import kinematics
    from pathrev.theory.actions import describe

    return describe(action, kinematics())
