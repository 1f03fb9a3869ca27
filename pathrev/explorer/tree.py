"""The tree of action sequences from HOME and their verdicts (thesis §3.4, §4.6.2).

A node of a :class:`SequenceTree` *is* a sequence of actions from HOME: states are identified by
the sequence that reached them, never by sensors (§4.6.2). The root, node ``0`` (:data:`HOME`),
is the empty sequence. Node ids are integers handed out in creation order, so the same calls in
the same order (a replay of a recording) rebuild the same ids, and a parent's id is always
smaller than its children's.

Each node carries the attributes of ``tree.json`` (docs/design.md, the contract):

``local``, ``back_path``
    The verdicts of the node's visits: ``True``, ``False`` or ``None`` (untested). ``local`` is
    the local reversibility of the *last* action (the action, then its counter-action, compared
    with the state before the action); ``back_path`` the back-path global reversibility of the
    whole sequence (its trivial reverse, compared with HOME).
``recursive``
    Recursive reversibility: ``local(node) AND recursive(parent)`` in Kleene's three-valued
    logic (:func:`kleene_and`), ``True`` at HOME by definition (§3.4, ``n = 0``).
``d_local``, ``d_back_path``
    The ``d_rev`` distances behind the verdicts (see *the rule* below), or ``None``. A ``nan``
    distance in an observation means "not measured" and is stored as ``None``.
``visits``, ``observations``
    How many times the node was observed, and each visit's observation (a dict).
``pose``
    ``[x mm, y mm, heading rad]``: odometry at the end of the sequence, from the *latest* visit
    that recorded one (``None`` before). The latest rather than a mean: it needs no circular
    mean of headings and it is what the map of the last run shows.

In memory a node stores only its last ``action``; its ``sequence`` is derived by walking to the
root (:meth:`SequenceTree.sequence`) and written out in full in ``tree.json``. That keeps a node's
memory constant instead of proportional to its depth: about 1.1 kB a node in all, of which the
DiGraph's own adjacency dicts take about 0.8 kB (a million nodes: about 1.2 GB).

**The rule** (the thesis is silent; decided here). A verdict is the *majority* of the verdicts
of the visits that tested it, and a tie is ``False``: a sequence that failed as often as it
succeeded is not trusted. The distance is the *upper median* of the visits' distances (the
element at index ``n // 2`` of the sorted values). When every visit judged ``d <= eps`` with the
same ``eps``, the upper median is ``<= eps`` exactly when the majority (ties false) holds, so the
distance and the verdict agree.

HOME is reversible by definition: ``local`` is ``None`` (there is no last action),
``back_path`` is ``True`` with ``d_back_path = 0`` (the empty reverse path leaves the robot
where it is, and ``d(s, s) = 0``), ``recursive`` is ``True``; it takes no observations.

>>> tree = SequenceTree()
>>> a5 = tree.child(HOME, "a5")
>>> a5a6 = tree.child(a5, "a6")
>>> tree.sequence(a5a6), tree.find(["a5", "a6"]), tree.path(a5a6)
(['a5', 'a6'], 2, [0, 1, 2])
>>> tree.observe(a5, {"run": 0, "local": True, "d_local": 12.0, "back_path": True})
[1]
>>> tree.observe(a5a6, {"run": 1, "local": False, "d_local": 900.0, "pose": [10, 0, 1.5]})
[2]
>>> tree[a5]["recursive"], tree[a5a6]["recursive"], tree[a5a6]["pose"]
(True, False, [10.0, 0.0, 1.5])
"""

from __future__ import annotations

import functools
import gc
import json
import math
from collections import deque
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np

from pathrev.errors import RecordingError
from pathrev.recording import atomic_write_json

#: The root's node id: HOME, the empty sequence.
HOME = 0
#: ``G.graph["kind"]`` of a pathrev tree, and the version of its layout in ``tree.json``.
KIND = "pathrev-tree"
VERSION = 1
#: The verdict rule, recorded in ``G.graph["rule"]``.
RULE = "majority of visits, ties false; distance = upper median"

#: The verdict attributes, and the distance behind each.
VERDICTS = {"local": "d_local", "back_path": "d_back_path"}
#: The attributes every node has in memory, in the order ``tree.json`` writes them (after
#: ``id`` and ``sequence``).
ATTRIBUTES = (
    "action", "local", "back_path", "recursive", "d_local", "d_back_path", "visits", "pose",
    "observations",
)  # fmt: skip

#: The attributes ``tree.json`` must give for each node (docs/design.md); ``action`` defaults to the
#: sequence's last action and ``observations`` to none.
CONTRACT = (
    "sequence",
    "local",
    "back_path",
    "recursive",
    "d_local",
    "d_back_path",
    "visits",
    "pose",
)

Verdict = bool | None


def kleene_and(a: Verdict, b: Verdict) -> Verdict:
    """Kleene's three-valued AND: ``False`` dominates, then ``None`` (unknown), else ``True``.

    >>> [kleene_and(a, b) for a, b in [(True, True), (True, None), (None, False), (False, True)]]
    [True, None, False, False]
    """
    if a is False or b is False:
        return False
    if a is None or b is None:
        return None
    return True


def majority(votes: Iterable[bool]) -> Verdict:
    """The verdict of several visits: ``True`` if more than half hold, ``None`` if none voted.

    >>> majority([True, True, False]), majority([True, False]), majority([])
    (True, False, None)
    """
    yes = no = 0
    for v in votes:
        if v:
            yes += 1
        else:
            no += 1
    if yes + no == 0:
        return None
    return yes > no


def upper_median(values: Iterable[float]) -> float | None:
    """The element at index ``n // 2`` of the sorted values, ``None`` for none.

    >>> upper_median([3.0, 1.0, 2.0]), upper_median([1.0, 5.0]), upper_median([])
    (2.0, 5.0, None)
    """
    ordered = sorted(values)
    return ordered[len(ordered) // 2] if ordered else None


def _verdict(value: Any, what: str) -> Verdict:
    if value is None or isinstance(value, bool):
        return value
    raise ValueError(f"{what} must be true, false or null, got {value!r}")


def _distance(value: Any, what: str) -> float | None:
    """A distance: a number >= 0 (``inf`` allowed, also as the string ``"inf"``), or ``None``.

    ``nan`` (and ``"nan"``) means "not measured" and becomes ``None``.
    """
    if value is None or value == "nan":
        return None
    if value == "inf":
        return math.inf
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ValueError(f"{what} must be a number >= 0 or null, got {value!r}")
    value = float(value)
    if math.isnan(value):
        return None
    if value < 0:
        raise ValueError(f"{what} must be a number >= 0 or null, got {value!r}")
    return value


def _pose(value: Any, what: str) -> list[float] | None:
    if value is None:
        return None
    if hasattr(value, "as_list"):
        value = value.as_list()
    try:
        pose = [float(v) for v in value]
    except (TypeError, ValueError):
        pose = []
    if len(pose) != 3 or not all(math.isfinite(v) for v in pose):
        raise ValueError(f"{what} must be [x mm, y mm, heading rad] (finite), got {value!r}")
    return pose


def _observation(obs: Any, where: str) -> dict:
    """A checked copy of one visit's observation (known keys typed; other keys kept as given)."""
    if not isinstance(obs, dict):
        raise ValueError(f"{where}: an observation must be a dict, got {obs!r}")
    out = dict(obs)
    for key, dkey in VERDICTS.items():
        if key in out:
            out[key] = _verdict(out[key], f"{where}: observation {key!r}")
        if dkey in out:
            out[dkey] = _distance(out[dkey], f"{where}: observation {dkey!r}")
    if "pose" in out:
        out["pose"] = _pose(out["pose"], f"{where}: observation 'pose'")
    if "collided" in out and not isinstance(out["collided"], bool):
        raise ValueError(
            f"{where}: observation 'collided' must be true or false, got {out['collided']!r}"
        )
    return out


def _pausing_gc(build):
    """Pause the cyclic garbage collector during a bulk build: creating millions of dicts
    otherwise triggers collections that scan them all, again and again (none is garbage).
    """

    @functools.wraps(build)
    def wrapper(*args, **kwargs):
        enabled = gc.isenabled()
        gc.disable()
        try:
            return build(*args, **kwargs)
        finally:
            if enabled:
                gc.enable()

    return wrapper


def _root_attributes() -> dict:
    return {
        "action": None, "local": None, "back_path": True, "recursive": True, "d_local": None,
        "d_back_path": 0.0, "visits": 0, "pose": None, "observations": [],
    }  # fmt: skip


class SequenceTree:
    """The tree of action sequences from HOME, backed by a :class:`networkx.DiGraph` ``G``.

    Edges point from a sequence to its one-action extensions. Change verdicts only through
    :meth:`observe` (or :meth:`plant`), which keep ``recursive`` up to date incrementally;
    read attributes with ``tree[node]`` (the node's live attribute dict: do not write to it).

    >>> tree = SequenceTree()
    >>> tree.extend(["a5", "a5", "a6"])
    3
    >>> len(tree), tree.depth(3), tree.children(1)
    (4, 3, {'a5': 2})
    """

    def __init__(self) -> None:
        self.G = nx.DiGraph(kind=KIND, version=VERSION, rule=RULE)
        self.G.add_node(HOME, **_root_attributes())

    # -- structure -----------------------------------------------------------------------------

    def __len__(self) -> int:
        return self.G.number_of_nodes()

    def __contains__(self, node: object) -> bool:
        return node in self.G._node

    def __getitem__(self, node: int) -> dict:
        return self.G._node[self._check(node)]

    def attrs(self, node: int) -> dict:
        """The node's live attribute dict (``tree[node]``): read it, do not write to it."""
        return self.G._node[self._check(node)]

    @property
    def root(self) -> int:
        """HOME's id, ``0``."""
        return HOME

    def __iter__(self):
        return iter(self.G)

    def _check(self, node: Any) -> int:
        if (
            isinstance(node, bool)
            or not isinstance(node, int | np.integer)
            or node not in self.G._node
        ):
            raise ValueError(f"no node {node!r} in the tree (ids are 0..{len(self) - 1})")
        return int(node)

    def parent(self, node: int) -> int | None:
        """The node's parent, ``None`` for HOME."""
        pred = self.G._pred[self._check(node)]
        return next(iter(pred)) if pred else None

    def children(self, node: int) -> dict[str, int]:
        """The node's known extensions: ``{action: child}``, in creation order."""
        nodes = self.G._node
        return {nodes[c]["action"]: c for c in self.G._succ[self._check(node)]}

    def child(self, node: int, action: str) -> int:
        """The node reached by doing ``action`` after ``node``'s sequence, created if absent.

        The lookup scans the node's children: O(number of children), at most the number of
        actions (8 in the thesis).
        """
        node = self._check(node)
        nodes = self.G._node
        for c in self.G._succ[node]:
            if nodes[c]["action"] == action:
                return c
        if not isinstance(action, str) or not action:
            raise ValueError(f"an action is a non-empty name, got {action!r}")
        new = len(self)
        self.G.add_node(
            new, action=action, local=None, back_path=None, recursive=kleene_and(None, nodes[node]["recursive"]),
            d_local=None, d_back_path=None, visits=0, pose=None, observations=[],
        )  # fmt: skip
        self.G.add_edge(node, new)
        return new

    def extend(self, sequence: Iterable[str], node: int = HOME) -> int:
        """The node of ``sequence`` done after ``node`` (HOME by default), creating what is missing."""
        for action in sequence:
            node = self.child(node, action)
        return node

    def find(self, sequence: Iterable[str]) -> int | None:
        """The node of ``sequence`` from HOME, or ``None`` if the tree does not hold it.

        >>> t = SequenceTree(); _ = t.extend(["a5", "a6"])
        >>> t.find([]), t.find(["a5", "a6"]), t.find(["a6"])
        (0, 2, None)
        """
        nodes, succ = self.G._node, self.G._succ
        node = HOME
        for action in sequence:
            for c in succ[node]:
                if nodes[c]["action"] == action:
                    node = c
                    break
            else:
                return None
        return node

    def path(self, node: int) -> list[int]:
        """The nodes from HOME to ``node``, both included (iterative: any depth)."""
        pred = self.G._pred
        out = [self._check(node)]
        while pred[node]:
            node = next(iter(pred[node]))
            out.append(node)
        out.reverse()
        return out

    def sequence(self, node: int) -> list[str]:
        """The actions from HOME to ``node``: ``[]`` for HOME."""
        nodes = self.G._node
        return [nodes[n]["action"] for n in self.path(node)[1:]]

    def depth(self, node: int) -> int:
        """The length of the node's sequence."""
        return len(self.path(node)) - 1

    def depths(self) -> list[int]:
        """Every node's depth, indexed by id (one pass: parents come before children)."""
        out = [0] * len(self)
        pred = self.G._pred
        for n in self.G:
            if n != HOME:
                out[n] = out[next(iter(pred[n]))] + 1
        return out

    def sequences(self) -> list[list[str]]:
        """Every node's sequence, indexed by id (one pass; memory is the sum of the depths)."""
        nodes, pred = self.G._node, self.G._pred
        out: list[list[str]] = [[] for _ in range(len(self))]
        for n in self.G:
            if n != HOME:
                out[n] = [*out[next(iter(pred[n]))], nodes[n]["action"]]
        return out

    # -- verdicts ------------------------------------------------------------------------------

    def observe(self, node: int, observation: dict) -> list[int]:
        """Add one visit's observation to ``node``; returns the nodes whose ``recursive`` changed.

        Known keys (all optional): ``local``/``back_path`` (bool or ``None``), ``d_local``/
        ``d_back_path`` (distances), ``pose`` ([x, y, heading]), ``collided`` (bool); ``run`` and
        any other keys are kept as given. The node's verdicts, distances and pose are then
        derived from all its observations by the rule of this module, and ``recursive`` is
        updated down the node's subtree (only as far as it changes).

        >>> t = SequenceTree(); n = t.extend(["a5"])
        >>> for ok, d in [(True, 10.0), (False, 300.0)]:
        ...     _ = t.observe(n, {"local": ok, "d_local": d})
        >>> t[n]["local"], t[n]["d_local"], t[n]["visits"]
        (False, 300.0, 2)
        """
        node = self._check(node)
        if node == HOME:
            raise ValueError("HOME is reversible by definition; it takes no observations")
        obs = _observation(observation, f"node {node}")
        attrs = self.G._node[node]
        attrs["observations"].append(obs)
        attrs["visits"] = len(attrs["observations"])
        if obs.get("pose") is not None:
            attrs["pose"] = obs["pose"]
        for key, dkey in VERDICTS.items():
            attrs[key] = majority(o[key] for o in attrs["observations"] if o.get(key) is not None)
            attrs[dkey] = upper_median(
                o[dkey] for o in attrs["observations"] if o.get(dkey) is not None
            )
        return self._update(node)

    def plant(
        self,
        node: int,
        *,
        local: Verdict = None,
        back_path: Verdict = None,
        d_local: float | None = None,
        d_back_path: float | None = None,
    ) -> list[int]:
        """Set a node's verdicts directly, without observations (synthetic trees, tests).

        Returns the nodes whose ``recursive`` changed. A node with observations refuses: its
        verdicts come from them.
        """
        node = self._check(node)
        attrs = self.G._node[node]
        if node == HOME:
            raise ValueError("HOME is reversible by definition; its verdicts cannot be planted")
        if attrs["observations"]:
            raise ValueError(f"node {node} has observations; its verdicts derive from them")
        attrs["local"] = _verdict(local, f"node {node}: local")
        attrs["back_path"] = _verdict(back_path, f"node {node}: back_path")
        attrs["d_local"] = _distance(d_local, f"node {node}: d_local")
        attrs["d_back_path"] = _distance(d_back_path, f"node {node}: d_back_path")
        return self._update(node)

    def _update(self, node: int) -> list[int]:
        """Recompute ``recursive`` from ``node`` down, stopping where nothing changes."""
        nodes, succ, pred = self.G._node, self.G._succ, self.G._pred
        attrs = nodes[node]
        new = kleene_and(attrs["local"], nodes[next(iter(pred[node]))]["recursive"])
        if new is attrs["recursive"]:
            return []
        attrs["recursive"] = new
        changed = [node]
        queue = deque([node])
        while queue:
            n = queue.popleft()
            rec = nodes[n]["recursive"]
            for c in succ[n]:
                ca = nodes[c]
                value = kleene_and(ca["local"], rec)
                if value is not ca["recursive"]:
                    ca["recursive"] = value
                    changed.append(c)
                    queue.append(c)
        return changed

    def propagate(self, node: int = HOME) -> int:
        """Recompute ``recursive`` over the whole subtree of ``node`` (breadth first, no
        recursion); returns how many nodes changed. :meth:`observe` keeps it current already:
        this is the full recomputation that the incremental update must equal.
        """
        nodes, succ, pred = self.G._node, self.G._succ, self.G._pred
        node = self._check(node)
        changed = 0
        if node == HOME:
            value: Verdict = True
        else:
            value = kleene_and(nodes[node]["local"], nodes[next(iter(pred[node]))]["recursive"])
        if value is not nodes[node]["recursive"]:
            nodes[node]["recursive"] = value
            changed += 1
        queue = deque([node])
        while queue:
            n = queue.popleft()
            rec = nodes[n]["recursive"]
            for c in succ[n]:
                ca = nodes[c]
                value = kleene_and(ca["local"], rec)
                if value is not ca["recursive"]:
                    ca["recursive"] = value
                    changed += 1
                queue.append(c)
        return changed

    # -- bulk construction ---------------------------------------------------------------------

    @classmethod
    @_pausing_gc
    def from_parents(
        cls,
        parents: Sequence[int] | np.ndarray,
        actions: Sequence[str | None],
        *,
        local: Sequence[Verdict] | None = None,
        back_path: Sequence[Verdict] | None = None,
        d_local: Sequence[float | None] | None = None,
        d_back_path: Sequence[float | None] | None = None,
    ) -> SequenceTree:
        """A tree built in bulk: node ``i`` has parent ``parents[i]`` and last action ``actions[i]``.

        ``parents[0]`` is ``-1`` (HOME) and ``0 <= parents[i] < i`` otherwise (ids in creation
        order); siblings have distinct actions. The optional lists plant verdicts and distances
        (HOME's entries are ignored); ``recursive`` is computed in one pass. This is how
        synthetic trees of a million nodes are built in seconds.

        >>> t = SequenceTree.from_parents([-1, 0, 1, 0], [None, "a5", "a6", "a7"], local=[None, True, None, False])
        >>> [t[n]["recursive"] for n in t]
        [True, True, None, False]
        """
        par = np.asarray(parents, dtype=np.int64)
        n = len(par)
        if n == 0 or par[0] != -1:
            raise ValueError("parents[0] must be -1: node 0 is HOME")
        if len(actions) != n:
            raise ValueError(f"{len(actions)} actions for {n} nodes")
        if n > 1:
            ids = np.arange(n)
            bad = np.flatnonzero((par[1:] < 0) | (par[1:] >= ids[1:]))
            if len(bad):
                i = int(bad[0]) + 1
                raise ValueError(f"node {i}: parent {int(par[i])} is not an earlier node")
            names = list(actions[1:])
            if not all(isinstance(a, str) and a for a in names):
                raise ValueError("every node but HOME needs a non-empty action name")
            _, codes = np.unique(np.asarray(names, dtype=object).astype(str), return_inverse=True)
            pairs = par[1:] * (int(codes.max()) + 1) + codes
            uniq, first, counts = np.unique(pairs, return_index=True, return_counts=True)
            if len(uniq) != n - 1:
                i = int(first[np.flatnonzero(counts > 1)[0]]) + 1
                raise ValueError(
                    f"node {i}: its parent {int(par[i])} has two children by action {actions[i]!r}"
                )
        columns = {}
        for key, values, check in (
            ("local", local, _verdict), ("back_path", back_path, _verdict),
            ("d_local", d_local, _distance), ("d_back_path", d_back_path, _distance),
        ):  # fmt: skip
            if values is None:
                columns[key] = [None] * n
                continue
            if len(values) != n:
                raise ValueError(f"{len(values)} values of {key} for {n} nodes")
            values = values.tolist() if isinstance(values, np.ndarray) else list(values)
            for i in range(1, n):
                v = values[i]
                if v is not None and not (
                    isinstance(v, bool) if check is _verdict else isinstance(v, float) and v >= 0
                ):
                    values[i] = check(v, f"node {i}: {key}")
            columns[key] = values
        plist = par.tolist()
        loc = columns["local"]
        rec: list[Verdict] = [True] * n
        for i in range(1, n):
            rec[i] = kleene_and(loc[i], rec[plist[i]])
        tree = cls()
        bp, dl, db = columns["back_path"], columns["d_local"], columns["d_back_path"]
        tree.G.add_nodes_from(
            (
                i,
                {
                    "action": actions[i], "local": loc[i], "back_path": bp[i], "recursive": rec[i],
                    "d_local": dl[i], "d_back_path": db[i], "visits": 0, "pose": None, "observations": [],
                },
            )
            for i in range(1, n)
        )  # fmt: skip
        tree.G.add_edges_from(zip(plist[1:], range(1, n), strict=True))
        return tree

    # -- serialization -------------------------------------------------------------------------

    def record(self, node: int, sequence: list[str] | None = None) -> dict:
        """The node as ``tree.json`` writes it: ``id``, ``sequence``, then its attributes."""
        node = self._check(node)
        seq = self.sequence(node) if sequence is None else sequence
        return {"id": node, "sequence": seq, **self.G._node[node]}

    def to_json(self) -> dict:
        """The tree as JSON-ready ``networkx.node_link_data`` (``edges="edges"``), with each
        node's full ``sequence`` materialized. The dict shares lists with the tree: dump it, do
        not modify it.
        """
        data = nx.node_link_data(self.G, edges="edges")
        seqs = self.sequences()
        data["nodes"] = [self.record(d["id"], seqs[d["id"]]) for d in data["nodes"]]
        return data

    def save(self, path: Path | str) -> None:
        """Write ``tree.json`` atomically (strict JSON; infinite distances as ``"inf"``)."""
        atomic_write_json(path, self.to_json())

    @classmethod
    def load(cls, path: Path | str) -> SequenceTree:
        """Read a tree written by :meth:`save`; a missing, corrupt or inconsistent file is a
        :class:`~pathrev.errors.RecordingError` naming it.
        """
        path = Path(path)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise RecordingError(f"{path}: no such tree file") from None
        except (OSError, ValueError) as exc:
            raise RecordingError(f"{path}: not a readable JSON tree ({exc})") from None
        try:
            return cls.from_node_link(data)
        except ValueError as exc:
            raise RecordingError(f"{path}: {exc}") from None

    @classmethod
    @_pausing_gc
    def from_node_link(cls, data: dict) -> SequenceTree:
        """The tree of :meth:`to_json`'s output (``"links"`` is accepted for ``"edges"``).

        Checks what it reads: ids ``0..n-1`` in order, one parent each, sequences that extend
        their parent's by the node's action, and ``recursive`` equal to its definition. Raises
        ``ValueError`` naming the node and key. Only the contract's keys (:data:`CONTRACT`) are
        required: a file without ``action`` or ``observations`` (written by another tool) loads
        with the sequence's last action and no observations; other keys are kept.

        >>> t = SequenceTree(); _ = t.observe(t.extend(["a5", "a6"]), {"local": True, "pose": [1, 2, 0]})
        >>> SequenceTree.from_node_link(t.to_json()).to_json() == t.to_json()
        True
        """
        if not isinstance(data, dict) or not isinstance(data.get("nodes"), list):
            raise ValueError("not a node-link tree (no 'nodes' list)")
        graph = data.get("graph", {})
        if graph.get("kind") != KIND:
            raise ValueError(f"not a pathrev tree (graph kind {graph.get('kind')!r})")
        if graph.get("version") != VERSION:
            raise ValueError(f"tree version {graph.get('version')!r}, this pathrev reads {VERSION}")
        edges = data.get("edges", data.get("links"))
        if not isinstance(edges, list):
            raise ValueError("not a node-link tree (no 'edges' list)")
        records = data["nodes"]
        n = len(records)
        if n == 0:
            raise ValueError("the tree has no nodes (not even HOME)")
        parents = [-1] * n
        for e in edges:
            try:
                s, t = e["source"], e["target"]
            except (TypeError, KeyError):
                raise ValueError(f"edge {e!r}: needs 'source' and 'target'") from None
            if not (isinstance(t, int) and 0 < t < n and isinstance(s, int) and 0 <= s < t):
                raise ValueError(
                    f"edge {s!r} -> {t!r}: a parent's id must be smaller than its child's"
                )
            if parents[t] != -1:
                raise ValueError(f"node {t}: two parents ({parents[t]} and {s})")
            parents[t] = s
        tree = cls()
        tree.G.graph.update(graph)
        nodes = []
        seqs: list[list[str]] = [[] for _ in range(n)]
        for i, rec in enumerate(records):
            if not isinstance(rec, dict) or rec.get("id") != i:
                raise ValueError(
                    f"node record {i}: expected id {i}, got {rec.get('id') if isinstance(rec, dict) else rec!r}"
                )
            missing = [k for k in CONTRACT if k not in rec]
            if missing:
                raise ValueError(f"node {i}: missing {', '.join(missing)}")
            seq = rec["sequence"]
            if not isinstance(seq, list):
                raise ValueError(f"node {i}: sequence must be a list of action names, got {seq!r}")
            defaults = {"action": seq[-1] if seq else None, "observations": []}
            attrs = {k: rec[k] if k in rec else defaults[k] for k in ATTRIBUTES}
            attrs.update(
                (k, v) for k, v in rec.items() if k not in attrs and k not in ("id", "sequence")
            )
            for key, dkey in VERDICTS.items():
                attrs[key] = _verdict(attrs[key], f"node {i}: {key}")
                attrs[dkey] = _distance(attrs[dkey], f"node {i}: {dkey}")
            attrs["recursive"] = _verdict(attrs["recursive"], f"node {i}: recursive")
            attrs["pose"] = _pose(attrs["pose"], f"node {i}: pose")
            if not isinstance(attrs["observations"], list):
                raise ValueError(f"node {i}: observations must be a list")
            attrs["observations"] = [_observation(o, f"node {i}") for o in attrs["observations"]]
            visits = attrs["visits"]
            if isinstance(visits, bool) or not isinstance(visits, int) or visits < 0:
                raise ValueError(f"node {i}: visits must be a whole number >= 0, got {visits!r}")
            if "observations" in rec and visits != len(attrs["observations"]):
                raise ValueError(
                    f"node {i}: visits {visits!r} but {len(attrs['observations'])} observations"
                )
            if i == HOME:
                home = _root_attributes()
                if rec["sequence"] != [] or any(
                    attrs[k] != home[k] for k in ATTRIBUTES if k != "pose"
                ):
                    raise ValueError(
                        "node 0 must be HOME: the empty sequence, reversible by definition"
                    )
                tree.G._node[HOME].update(attrs)
                continue
            if parents[i] == -1:
                raise ValueError(f"node {i}: no parent (every node but HOME has one)")
            action = attrs["action"]
            if not isinstance(action, str) or not action:
                raise ValueError(f"node {i}: action must be a non-empty name, got {action!r}")
            seqs[i] = [*seqs[parents[i]], action]
            if rec["sequence"] != seqs[i]:
                raise ValueError(
                    f"node {i}: sequence {rec['sequence']!r} is not its parent's plus {action!r}"
                )
            want = kleene_and(
                attrs["local"], nodes[parents[i] - 1]["recursive"] if parents[i] else True
            )
            if attrs["recursive"] is not want:
                raise ValueError(
                    f"node {i}: recursive is {attrs['recursive']!r}, local AND parent's gives {want!r}"
                )
            nodes.append(attrs)
        tree.G.add_nodes_from(zip(range(1, n), nodes, strict=True))
        tree.G.add_edges_from((parents[i], i) for i in range(1, n))
        seen: dict[tuple[int, str], int] = {}
        for i in range(1, n):
            key = (parents[i], nodes[i - 1]["action"])
            if key in seen:
                raise ValueError(
                    f"node {i}: its parent {parents[i]} has two children by action {key[1]!r}"
                )
            seen[key] = i
        return tree
