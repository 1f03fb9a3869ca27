"""Nearest-experience search: the hot path of IRR, REW and REW2 (thesis §4.2.2).

A memory holds experiences ``(point, value)`` in insertion order and answers three queries
about a query point ``q``, each as a list of hits ``(distance, index, value)`` in *answer
order*: by distance, ties broken by insertion order, the more recent first (in a changing
world — a jam — the newest of equally similar experiences is the likeliest to hold again;
with exact repeats of a reading, common where the sensors see nothing, oldest-first would
never let new experience in):

- :meth:`~LinearMemory.within` — every experience with ``d(q, point) <= radius``;
- :meth:`~LinearMemory.nearest` — the first ``k`` of those;
- :meth:`~LinearMemory.recent` — the ``k`` most recently added of those.

``d`` is the Euclidean (``"euclidean"``, Minkowski p = 2) or Manhattan (``"manhattan"``,
p = 1) distance over the chosen ``components`` of the points (all when ``None``).

:class:`LinearMemory` is the plain (vectorised) scan, kept as the reference.
:class:`IndexedMemory` answers the same queries exactly — same hits, same order, same
floating-point distances — using scipy's ``cKDTree`` over the distinct points (a sensor that
reads the same value again costs no index work), rebuilt in batches, with a small linear
buffer of the newest points. The trees only propose candidates; every distance is computed
again by the same code as the scan, so the two cannot disagree by rounding.

>>> for mem in (LinearMemory(), IndexedMemory()):
...     for i, p in enumerate([(0, 0), (3, 4), (0, 0), (6, 8)]):
...         _ = mem.add(p, f"v{i}")
...     print(mem.nearest((0, 0), 3), mem.within((3, 4), 5.0)[-1], mem.recent((0, 0), 1, 5.0))
[(0.0, 2, 'v2'), (0.0, 0, 'v0'), (5.0, 1, 'v1')] (5.0, 0, 'v0') [(0.0, 2, 'v2')]
[(0.0, 2, 'v2'), (0.0, 0, 'v0'), (5.0, 1, 'v1')] (5.0, 0, 'v0') [(0.0, 2, 'v2')]
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from itertools import chain
from typing import Generic, TypeVar

import numpy as np

V = TypeVar("V")
#: A hit: ``(distance, insertion index, value)``.
Hit = tuple[float, int, V]

#: Minkowski exponent of each supported metric.
METRICS: dict[str, int] = {"euclidean": 2, "manhattan": 1}


def _p(metric: str) -> int:
    try:
        return METRICS[metric]
    except (KeyError, TypeError):
        known = ", ".join(METRICS)
        raise ValueError(f"unknown memory metric {metric!r} (known: {known})") from None


def _radius(radius: float) -> float:
    r = float(radius)
    if math.isnan(r) or r < 0:
        raise ValueError(f"a radius must be >= 0 or inf, got {radius!r}")
    return r


def _k(k: int) -> int:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"k must be an integer >= 1, got {k!r}")
    return int(k)


def _distances(rows: np.ndarray, q: tuple[float, ...], p: int) -> np.ndarray:
    """Distances from ``q`` to each row: the one formula both memories use.

    Column by column, in component order, so the floating-point result of a row does not
    depend on how many rows are computed together.
    """
    acc = None
    for j, qj in enumerate(q):
        d = rows[:, j] - qj
        t = d * d if p == 2 else np.abs(d)
        acc = t if acc is None else acc + t
    if acc is None:
        return np.zeros(len(rows))
    return np.sqrt(acc) if p == 2 else acc


def _slack(r: float) -> float:
    """A radius a little larger than ``r``: tree distances may differ from ours by rounding."""
    return r + abs(r) * 1e-9 + 1e-9


class _Base(Generic[V]):
    """Storage of the points (projected on the components) and values, in insertion order."""

    def __init__(self, metric: str = "euclidean", components: Sequence[int] | None = None):
        self.metric = metric
        self._p = _p(metric)
        self.components = None if components is None else tuple(int(c) for c in components)
        self._values: list[V] = []
        self._dim: int | None = None

    def _project(self, point: Sequence[float]) -> tuple[float, ...]:
        try:
            if self.components is None:
                q = tuple(float(x) for x in point)
            else:
                q = tuple(float(point[c]) for c in self.components)
        except IndexError:
            raise ValueError(
                f"components {self.components} out of range for a point of dimension "
                f"{len(point)}"
            ) from None
        except (TypeError, ValueError):
            raise ValueError(f"a point must be a sequence of numbers, got {point!r}") from None
        if self._dim is None:
            if not q:
                raise ValueError("a point must have at least one component")
            self._dim = len(q)
        elif len(q) != self._dim:
            raise ValueError(f"a point of dimension {len(q)} in a memory of dimension {self._dim}")
        if any(math.isnan(x) for x in q):
            raise ValueError(f"a point must not contain NaN, got {point!r}")
        return q

    def __len__(self) -> int:
        return len(self._values)

    def values(self) -> list[V]:
        """All values, in insertion order."""
        return list(self._values)

    def extend(self, points: Iterable[Sequence[float]], values: Iterable[V]) -> None:
        """Add many experiences, in order."""
        for point, value in zip(points, values, strict=True):
            self.add(point, value)

    def _hits(self, d: np.ndarray, idx: np.ndarray) -> list[Hit]:
        """Hits for insertion indices ``idx`` at distances ``d``, in answer order."""
        order = np.lexsort((-idx, d))
        values = self._values
        return [(dd, i, values[i]) for dd, i in zip(d[order].tolist(), idx[order].tolist())]

    def add(self, point: Sequence[float], value: V) -> int:  # pragma: no cover - abstract
        raise NotImplementedError


class LinearMemory(_Base[V]):
    """The plain scan: every query computes the distance to every stored point.

    >>> mem = LinearMemory("manhattan", components=(1,))
    >>> mem.add((99, 2), "a"), mem.add((-5, 7), "b")
    (0, 1)
    >>> mem.nearest((0, 3), k=1)
    [(1.0, 0, 'a')]
    """

    def __init__(self, metric: str = "euclidean", components: Sequence[int] | None = None):
        super().__init__(metric, components)
        self._rows = np.empty((0, 0))

    def add(self, point: Sequence[float], value: V) -> int:
        """Store an experience; return its insertion index."""
        q = self._project(point)
        n = len(self._values)
        if n == len(self._rows):
            grown = np.empty((max(16, 2 * n), len(q)))
            if n:
                grown[:n] = self._rows[:n]
            self._rows = grown
        self._rows[n] = q
        self._values.append(value)
        return n

    def _scan(self, point: Sequence[float], radius: float):
        radius = _radius(radius)
        n = len(self._values)
        if n == 0:
            return np.empty(0), np.empty(0, dtype=np.intp)
        d = _distances(self._rows[:n], self._project(point), self._p)
        idx = np.flatnonzero(d <= radius)
        return d[idx], idx

    def within(self, point: Sequence[float], radius: float = math.inf) -> list[Hit]:
        """Every experience at distance ``<= radius``, in answer order."""
        d, idx = self._scan(point, radius)
        return self._hits(d, idx)

    def nearest(self, point: Sequence[float], k: int, radius: float = math.inf) -> list[Hit]:
        """The ``k`` nearest experiences at distance ``<= radius``, in answer order."""
        k = _k(k)
        d, idx = self._scan(point, radius)
        if len(d) > k:
            kth = np.partition(d, k - 1)[k - 1]
            keep = d <= kth
            d, idx = d[keep], idx[keep]
        return self._hits(d, idx)[:k]

    def recent(self, point: Sequence[float], k: int, radius: float = math.inf) -> list[Hit]:
        """The ``k`` most recent experiences at distance ``<= radius``, in answer order."""
        k = _k(k)
        d, idx = self._scan(point, radius)
        return self._hits(d[-k:], idx[-k:])


class IndexedMemory(_Base[V]):
    """The same queries as :class:`LinearMemory`, answered through k-d trees.

    The distinct points are numbered in order of first appearance; each keeps the insertion
    indices of its experiences, so repeated readings cost no index work. A large tree covers
    the oldest distinct points, a small tree the next ones, and a linear buffer the newest (a
    memory with fewer than ``buffer`` distinct points is a plain scan). When a query finds the
    buffer full, the small tree is rebuilt over itself and the buffer; when the small tree
    would outgrow a quarter of the large one, the large tree is rebuilt over everything (so
    adding many experiences before querying builds once).
    Each point is thus rebuilt into the large tree O(log n) times, and a query visits at most
    two trees and the buffer. The trees only propose candidates: distances are recomputed by
    the scan's own formula and ties (same distance) are resolved by insertion index after
    asking the trees for every point at the tie distance.

    >>> mem = IndexedMemory(buffer=4)
    >>> for i in range(100):
    ...     _ = mem.add((i % 10, i // 10), i)
    >>> mem.nearest((4, 4.5), k=3), len(mem.within((0, 0), 1.0))
    ([(0.5, 54, 54), (0.5, 44, 44), (1.118033988749895, 55, 55)], 3)
    """

    def __init__(
        self,
        metric: str = "euclidean",
        components: Sequence[int] | None = None,
        *,
        buffer: int = 512,
    ):
        super().__init__(metric, components)
        self._buffer = _k(buffer)
        self._uid: dict[tuple[float, ...], int] = {}  # distinct point -> its number
        self._upts = np.empty((0, 0))  # distinct points, by number
        self._members: list[list[int]] = []  # insertion indices of each distinct point
        self._counts = np.empty(0, dtype=np.intp)  # len(_members[u])
        self._where = np.empty(0, dtype=np.intp)  # distinct point of each insertion index
        self._big = None  # (tree, first number, end)
        self._small = None
        self._indexed = 0  # distinct points covered by the trees: [0, _indexed)

    # -- storage -------------------------------------------------------------------------

    def add(self, point: Sequence[float], value: V) -> int:
        """Store an experience; return its insertion index."""
        q = self._project(point)
        n = len(self._values)
        uid = self._uid.get(q)
        if uid is None:
            uid = len(self._members)
            if uid == len(self._upts):
                cap = max(16, 2 * uid)
                grown = np.empty((cap, len(q)))
                counts = np.zeros(cap, dtype=np.intp)
                if uid:
                    grown[:uid] = self._upts[:uid]
                    counts[:uid] = self._counts[:uid]
                self._upts, self._counts = grown, counts
            self._upts[uid] = q
            self._uid[q] = uid
            self._members.append([n])
        else:
            self._members[uid].append(n)
        self._counts[uid] += 1
        if n == len(self._where):
            grown_w = np.empty(max(16, 2 * n), dtype=np.intp)
            grown_w[:n] = self._where[:n]
            self._where = grown_w
        self._where[n] = uid
        self._values.append(value)
        return n

    def _tree(self, start: int, end: int):
        from scipy.spatial import cKDTree

        tree = cKDTree(self._upts[start:end], balanced_tree=False, compact_nodes=False)
        return (tree, start, end)

    def _refresh(self) -> None:
        """Index the buffer if it is full (done at query time, so bulk additions build once)."""
        if len(self._members) - self._indexed >= self._buffer:
            self._rebuild()

    def _rebuild(self) -> None:
        nu = len(self._members)
        big_n = 0 if self._big is None else self._big[2]
        if self._big is None or 4 * (nu - big_n) > big_n:
            self._big, self._small = self._tree(0, nu), None
        else:
            self._small = self._tree(big_n, nu)
        self._indexed = nu

    def _trees(self):
        return [t for t in (self._big, self._small) if t is not None]

    # -- queries -------------------------------------------------------------------------

    def _exact(self, q, uids: np.ndarray, radius: float):
        """``uids`` with their exact distances, kept within ``radius``."""
        d = _distances(self._upts[uids], q, self._p)
        keep = d <= radius
        return uids[keep], d[keep]

    def _ball(self, q, radius: float) -> np.ndarray:
        """Distinct points that may lie within ``radius`` (a superset), as numbers."""
        nu = len(self._members)
        if math.isinf(radius) or not self._indexed:
            return np.arange(nu)
        parts = [np.arange(self._indexed, nu)]
        r = _slack(radius)
        for tree, start, _ in self._trees():
            found = tree.query_ball_point(q, r, p=self._p)
            if found:
                parts.append(np.asarray(found, dtype=np.intp) + start)
        return np.concatenate(parts)

    def _collect(self, uids: np.ndarray, d: np.ndarray, per_point: int | None, k: int | None):
        """Hits of the experiences of ``uids`` (at distances ``d``), sorted, the first ``k``."""
        members, values = self._members, self._values
        if len(uids) <= 64:
            pairs = []
            for u, du in zip(uids.tolist(), d.tolist()):
                m = members[u] if per_point is None else members[u][-per_point:]
                pairs.extend((du, -i) for i in m)
            pairs.sort()
            if k is not None:
                pairs = pairs[:k]
            return [(du, -i, values[-i]) for du, i in pairs]
        lists = [members[u] if per_point is None else members[u][-per_point:] for u in uids]
        counts = np.fromiter(map(len, lists), dtype=np.intp, count=len(lists))
        idx = np.fromiter(chain.from_iterable(lists), dtype=np.intp, count=int(counts.sum()))
        hits = self._hits(np.repeat(d, counts), idx)
        return hits if k is None else hits[:k]

    def within(self, point: Sequence[float], radius: float = math.inf) -> list[Hit]:
        """Every experience at distance ``<= radius``, in answer order.

        When the candidates hold many of the experiences (a wide radius), a scan of every
        experience is cheaper than expanding the candidates: the answer is the same.
        """
        radius = _radius(radius)
        n = len(self._values)
        if not n:
            return []
        q = self._project(point)
        self._refresh()
        uids, d = self._exact(q, self._ball(q, radius), radius)
        if len(uids) > 64 and 8 * int(self._counts[uids].sum()) > n:
            d = _distances(self._upts[self._where[:n]], q, self._p)
            idx = np.flatnonzero(d <= radius)
            return self._hits(d[idx], idx)
        return self._collect(uids, d, None, None)

    def nearest(self, point: Sequence[float], k: int, radius: float = math.inf) -> list[Hit]:
        """The ``k`` nearest experiences at distance ``<= radius``, in answer order."""
        k = _k(k)
        radius = _radius(radius)
        if not self._values:
            return []
        q = self._project(point)
        self._refresh()
        nu = len(self._members)
        members = self._members
        # Candidates: the whole buffer, and the k + 1 nearest distinct points of each tree.
        uids = np.arange(self._indexed, nu)
        d = _distances(self._upts[self._indexed : nu], q, self._p)
        open_trees = []  # trees whose unseen points may still lie within the bound
        if self._indexed:
            ub = _slack(radius)
            cand: list[int] = []
            for tree, start, end in self._trees():
                size = end - start
                kq = min(k + 1, size)
                dd, ii = tree.query(q, k=kq, p=self._p, distance_upper_bound=ub)
                if kq == 1:
                    dd, ii = [float(dd)], [int(ii)]
                else:
                    dd, ii = dd.tolist(), ii.tolist()
                found = [i + start for i in ii if i < size]
                cand.extend(found)
                if len(found) == kq and kq < size:
                    open_trees.append((tree, start, dd[kq - 1]))
            if cand:
                c = np.array(cand, dtype=np.intp)
                uids = np.concatenate((uids, c))
                d = np.concatenate((d, _distances(self._upts[c], q, self._p)))
        if radius != math.inf:
            keep = d <= radius
            uids, d = uids[keep], d[keep]
        if not len(uids) and not open_trees:
            return []
        # The distance of the k-th experience among the candidates bounds the answer; the
        # k nearest distinct candidates hold at least k experiences.
        if len(uids) > k:
            near = np.argpartition(d, k - 1)[:k]
            pairs = sorted(zip(d[near].tolist(), uids[near].tolist()))
        else:
            pairs = sorted(zip(d.tolist(), uids.tolist()))
        bound, total = radius, 0
        for dist, u in pairs:
            total += len(members[u])
            if total >= k:
                bound = dist
                break
        # A tree whose (k + 1)-th point is not clearly beyond the bound may hide ties: ask it.
        keep = d <= bound
        uids, d = uids[keep], d[keep]
        extra = []
        for tree, start, last in open_trees:
            if last <= _slack(bound):
                found = tree.query_ball_point(q, _slack(bound), p=self._p)
                if found:
                    extra.append(np.asarray(found, dtype=np.intp) + start)
        if extra:
            uids, d = self._exact(q, np.unique(np.concatenate([uids, *extra])), bound)
        return self._collect(uids, d, k, k)

    def recent(self, point: Sequence[float], k: int, radius: float = math.inf) -> list[Hit]:
        """The ``k`` most recent experiences at distance ``<= radius``, in answer order.

        Scans backward from the newest experience in growing chunks until ``k`` are found.
        """
        k = _k(k)
        radius = _radius(radius)
        n = len(self._values)
        if n == 0:
            return []
        q = self._project(point)
        found_d: list[np.ndarray] = []
        found_i: list[np.ndarray] = []
        total, end, chunk = 0, n, 4 * k + 60
        while end > 0 and total < k:
            start = max(0, end - chunk)
            d = _distances(self._upts[self._where[start:end]], q, self._p)
            idx = np.flatnonzero(d <= radius)
            found_d.append(d[idx])
            found_i.append(idx + start)
            total += len(idx)
            end, chunk = start, chunk * 2
        d = np.concatenate(found_d)
        idx = np.concatenate(found_i)
        top = np.argsort(idx)[-k:]
        return self._hits(d[top], idx[top])


def memory(kind: str, metric: str = "euclidean", components: Sequence[int] | None = None):
    """A new, empty memory of ``kind`` (``"indexed"`` or ``"linear"``).

    >>> type(memory("linear")).__name__
    'LinearMemory'
    >>> memory("octree")
    Traceback (most recent call last):
    ValueError: unknown memory 'octree' (known: indexed, linear)
    """
    if kind == "indexed":
        return IndexedMemory(metric, components)
    if kind == "linear":
        return LinearMemory(metric, components)
    raise ValueError(f"unknown memory {kind!r} (known: indexed, linear)")
