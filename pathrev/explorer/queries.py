"""Questions asked of a sequence tree: the Python API behind ``pathrev tree``.

``safe``
    The nodes whose ``recursive`` *and* ``back_path`` are both ``True``: every step of the
    sequence was undone on the spot, and the whole trivial reverse path brought the robot home.
    HOME, the empty sequence, is reversible by definition and is not among them: what is
    counted is the safe sequences of at least one action, as ``pathrev tree --safe``,
    ``pathrev explore`` and ``summary.json`` count them (HOME is a node of the tree, never a
    count).
``irreversible``
    The *frontier* of failure: the nodes whose ``recursive`` is ``False`` while their parent's
    is not. That is the first failing step along each path; every node below it is
    ``False`` too (monotonicity), so listing them all would repeat one cause many times. Where
    the thesis marks "red" endpoints (Fig. 14), these are they.
``node_info``
    One node: its attributes, its path (the records of HOME..node) and its history (the
    observations of each visit).
``at_depth``
    The nodes whose sequences have ``n`` actions.

Unknown ids and impossible depths raise :class:`QueryError` (a :class:`~pathrev.errors.UsageError`
and a ``ValueError``), with a message naming the value.

>>> from pathrev.explorer.tree import SequenceTree
>>> tree = SequenceTree()
>>> _ = tree.plant(tree.extend(["a5"]), local=True, back_path=True)
>>> _ = tree.plant(tree.extend(["a5", "a5"]), local=False, back_path=False)
>>> _ = tree.plant(tree.extend(["a5", "a5", "a6"]), local=True)
>>> safe(tree), irreversible(tree), at_depth(tree, 2)
([1], [2], [2])
"""

from __future__ import annotations

from typing import Any

from pathrev.errors import UsageError
from pathrev.explorer.tree import HOME, SequenceTree


class QueryError(UsageError, ValueError):
    """A query names a node the tree does not hold, or a depth it cannot have."""


def safe(tree: SequenceTree) -> list[int]:
    """The nodes besides HOME that are recursively *and* back-path reversible, by id."""
    return [
        n
        for n, a in tree.items()
        if n != tree.root and a["recursive"] is True and a["back_path"] is True
    ]


def irreversible(tree: SequenceTree) -> list[int]:
    """The first failures along each path: ``recursive`` False, the parent's not False; by id."""
    rec = [a["recursive"] for a in tree.values()]
    parent = tree.parents()
    return [n for n in range(1, len(rec)) if rec[n] is False and rec[parent[n]] is not False]


def _node(tree: SequenceTree, node: Any) -> int:
    try:
        return tree._check(node)
    except ValueError:
        raise QueryError(f"no node {node!r} in this tree (ids are 0..{len(tree) - 1})") from None


def node_info(tree: SequenceTree, node: int) -> dict:
    """One node's record (``id``, ``depth``, ``sequence``, attributes with ``observations``),
    plus ``path``: the records of HOME..node without their observations.

    >>> from pathrev.explorer.tree import SequenceTree
    >>> t = SequenceTree(); n = t.extend(["a5", "a6"]); _ = t.observe(n, {"run": 0, "local": True})
    >>> info = node_info(t, n)
    >>> [p["id"] for p in info["path"]], info["sequence"], info["observations"]
    ([0, 1, 2], ['a5', 'a6'], [{'run': 0, 'local': True}])
    """
    node = _node(tree, node)
    path = tree.path(node)
    seq = tree.sequence(node)
    steps = []
    for k, n in enumerate(path):
        rec = {"id": n, "depth": k, "sequence": seq[:k], **tree[n]}
        del rec["observations"]
        steps.append(rec)
    return {**record(tree, node, depth=len(seq), sequence=seq), "path": steps}


def at_depth(tree: SequenceTree, depth: int) -> list[int]:
    """The nodes whose sequence has ``depth`` actions, by id; an impossible depth is an error."""
    if isinstance(depth, bool) or not isinstance(depth, int):
        raise QueryError(f"a depth is a whole number, got {depth!r}")
    depths = tree.depths()
    deepest = max(depths)
    if depth < 0 or depth > deepest:
        raise QueryError(f"no depth {depth} in this tree (depths are 0..{deepest})")
    return [n for n, d in enumerate(depths) if d == depth]


def record(
    tree: SequenceTree, node: int, *, depth: int | None = None, sequence: list[str] | None = None
) -> dict:
    """A node as the CLI shows it in JSON: ``id``, ``depth``, ``sequence``, then its attributes."""
    node = _node(tree, node)
    seq = tree.sequence(node) if sequence is None else sequence
    return {
        "id": node,
        "depth": len(seq) if depth is None else depth,
        "sequence": seq,
        **tree[node],
    }


def records(tree: SequenceTree, nodes: list[int] | None = None) -> list[dict]:
    """The records of ``nodes`` (all by default), computing sequences in one pass over the tree."""
    seqs = tree.sequences() if nodes is None or len(nodes) > 64 else None
    chosen = list(tree) if nodes is None else nodes
    return [record(tree, n, sequence=None if seqs is None else seqs[n]) for n in chosen]


def summary(tree: SequenceTree) -> dict:
    """Counts over the tree, HOME left out of every one: nodes, deepest, visited, safe,
    irreversible frontier, and the numbers of True / False / untested ``local``,
    ``back_path`` and ``recursive`` verdicts.

    >>> summary(SequenceTree())["nodes"]
    0
    """
    counts: dict[str, dict[str, int]] = {}
    for key in ("local", "back_path", "recursive"):
        tally = {"true": 0, "false": 0, "untested": 0}
        for n, a in tree.items():
            if n == tree.root:
                continue
            v = a[key]
            tally["untested" if v is None else "true" if v else "false"] += 1
        counts[key] = tally
    return {
        "nodes": len(tree) - 1,
        "deepest": max(tree.depths()),
        "visited": sum(1 for n, a in tree.items() if n != HOME and a["visits"] > 0),
        "safe": len(safe(tree)),
        "irreversible": len(irreversible(tree)),
        **counts,
    }
