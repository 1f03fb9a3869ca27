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
buffer of the newest points; below a few thousand distinct points, where a tree query costs
more than a scan, it scans (the size rule). The trees only propose candidates; every distance
is computed again by the same formula as the scan (:func:`_distances`, or :func:`_distance`
for a few candidates: the same operations in the same order, on the same stored numbers), so
the two cannot disagree by rounding.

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
from operator import itemgetter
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


def _distances(cols: np.ndarray, q: np.ndarray, p: int) -> np.ndarray:
    """Distances from ``q`` (a column, shape ``(dim, 1)``) to each point of ``cols`` (one
    column a point, shape ``(dim, m)``): the formula both memories use.

    The differences of every component in one vectorised pass, squared (or made absolute),
    then summed in component order, ``((t0 + t1) + t2) + ...``, and for p = 2 the square
    root. The points are stored component by component (one row of ``cols`` a component),
    so that each pass runs along contiguous memory. The result for a point depends only on
    it and ``q``: not on how many points are computed together, nor on the way
    (:func:`_distance` computes the same numbers without numpy, for a handful of points).
    """
    t = cols - q
    if p == 2:
        t *= t
    else:
        np.abs(t, out=t)
    acc = t[0].copy() if len(t) == 1 else t[0] + t[1]
    for j in range(2, len(t)):
        acc += t[j]
    return np.sqrt(acc, out=acc) if p == 2 else acc


def _distance(row: tuple[float, ...], q: tuple[float, ...], p: int) -> float:
    """:func:`_distances` of one row, in plain Python: the same operations in the same order.

    >>> rows = np.array([[0.1, 0.7, 3.3], [1e-3, 2e5, -7.25]])
    >>> q = (0.3, -0.2, 1.0)
    >>> all(_distances(rows.T, np.array(q)[:, None], p)[i] == _distance(tuple(rows[i]), q, p)
    ...     for p in (1, 2) for i in range(2))
    True
    """
    acc = 0.0  # 0.0 + t0 is t0 exactly: the sum is ((t0 + t1) + t2) + ..., as in the arrays
    if p == 2:
        for a, b in zip(row, q):
            t = a - b
            acc += t * t
        return math.sqrt(acc)
    for a, b in zip(row, q):
        acc += abs(a - b)
    return acc


def _flat(points: np.ndarray) -> memoryview:
    """The rows of a C-ordered ``points`` array, one after the other, as a memoryview: its
    slices read a point's coordinates as Python floats from contiguous memory (a tree's
    candidates lie together there, where the tree's copy is in its own order)."""
    return memoryview(points).cast("B").cast("d")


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
                q = tuple(map(float, point))
            else:
                q = tuple([float(point[c]) for c in self.components])
        except IndexError:
            raise ValueError(
                f"components {self.components} out of range for a point of dimension "
                f"{len(point)}"
            ) from None
        except (TypeError, ValueError):
            raise ValueError(f"a point must be a sequence of numbers, got {point!r}") from None
        if len(q) != self._dim:
            if self._dim is not None:
                raise ValueError(
                    f"a point of dimension {len(q)} in a memory of dimension {self._dim}"
                )
            if not q:
                raise ValueError("a point must have at least one component")
            self._dim = len(q)
        s = sum(q)  # NaN if a component is (or if +inf meets -inf: then look closer)
        if s != s and any(map(math.isnan, q)):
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
        if len(d) <= 1:
            return list(zip(d.tolist(), idx.tolist(), map(self._values.__getitem__, idx.tolist())))
        order = np.lexsort((-idx, d))
        il = idx[order].tolist()
        return list(zip(d[order].tolist(), il, itemgetter(*il)(self._values)))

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
        self._cols = np.empty((0, 0))  # the points, one column each

    def add(self, point: Sequence[float], value: V) -> int:
        """Store an experience; return its insertion index."""
        q = self._project(point)
        n = len(self._values)
        if n == self._cols.shape[1]:
            grown = np.empty((len(q), max(16, 2 * n)))
            if n:
                grown[:, :n] = self._cols[:, :n]
            self._cols = grown
        self._cols[:, n] = q
        self._values.append(value)
        return n

    def _scan(self, point: Sequence[float], radius: float):
        radius = _radius(radius)
        n = len(self._values)
        if n == 0:
            return np.empty(0), np.empty(0, dtype=np.intp)
        d = _distances(self._cols[:, :n], np.array(self._project(point))[:, None], self._p)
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
    """The same queries as :class:`LinearMemory`, answered through a k-d tree when it pays.

    The distinct points are numbered in order of first appearance; each keeps the insertion
    indices of its experiences, so repeated readings cost no index work.

    *Size rule.* A k-d tree query has a fixed cost of some tens of microseconds (a
    k-nearest one about three times a radius one), more than a vectorised pass over a few
    thousand points costs. So :meth:`nearest` scans the distinct points of a memory of fewer
    than ``scan_below`` of them (4096 by default), and :meth:`within` one of fewer than a
    quarter of that; the scan works on the distinct points and takes only those up to the
    k-th smallest distance, so it is not slower than :class:`LinearMemory`'s either
    (``benchmarks/neighbours.py`` measures both at 2000 and 5000 experiences).

    Beyond that, a large tree covers the oldest distinct points, a small tree the next ones,
    and a linear buffer of at most ``buffer`` points the newest. When a query finds the
    buffer full, the small tree is rebuilt over itself and the buffer; when the small tree
    would outgrow a quarter of the large one, the large tree is rebuilt over everything (so
    adding many experiences before querying builds once). Each point is thus rebuilt into the
    large tree O(log n) times. A :meth:`nearest` query asks the large tree once for its 2k
    nearest distinct points, scans the buffer (one vectorised pass), and asks the small tree
    only for its points within the bound those give (a radius query, the cheaper kind).

    The trees only propose candidates: every distance is computed again by the scan's own
    formula, and ties (same distance) are resolved by insertion index after asking a tree for
    every point at the tie distance when its candidates might not hold them all. A query's
    cost is mostly fixed (a scipy k-nearest call costs about 15 µs whatever the tree's size),
    and much of the rest is memory latency: the Python objects of 10^5 points lie scattered,
    so a query reads what it needs of a candidate from contiguous memory instead — its
    coordinates from the tree's own copy (a leaf's points side by side, read as floats
    through a memoryview, in plain Python for the few candidates of a k-nearest query; in
    one vectorised pass for many), its count of experiences and first insertion index from
    arrays — and touches the per-point lists only for points seen more than once.

    >>> mem = IndexedMemory(buffer=4, scan_below=16)
    >>> for i in range(100):
    ...     _ = mem.add((i % 10, i // 10), i)
    >>> mem.nearest((4, 4.5), k=3), len(mem.within((0, 0), 1.0))
    ([(0.5, 54, 54), (0.5, 44, 44), (1.118033988749895, 55, 55)], 3)
    """

    #: Distinct points below which :meth:`nearest` scans them instead of asking the trees;
    #: :meth:`within` scans below a quarter of it (the size rule).
    SCAN_BELOW = 4096
    #: Candidates up to which distances are computed without numpy.
    FEW = 8

    def __init__(
        self,
        metric: str = "euclidean",
        components: Sequence[int] | None = None,
        *,
        buffer: int = 512,
        scan_below: int | None = None,
    ):
        super().__init__(metric, components)
        self._buffer = _k(buffer)
        if scan_below is None:
            scan_below = self.SCAN_BELOW
        if isinstance(scan_below, bool) or not isinstance(scan_below, (int, np.integer)) or (
            scan_below < 0
        ):
            raise ValueError(f"scan_below must be an integer >= 0, got {scan_below!r}")
        self._scan_below = int(scan_below)
        self._uid: dict[tuple[float, ...], int] = {}  # distinct point -> its number
        self._ukeys: list[tuple[float, ...]] = []  # distinct points, by number (for Python)
        self._upts = np.empty((0, 0))  # distinct points, one column each, by number (numpy)
        self._members: list[list[int]] = []  # insertion indices of each distinct point
        self._counts = np.empty(0, dtype=np.intp)  # len(_members[u])
        self._first = np.empty(0, dtype=np.intp)  # _members[u][0]
        self._where = np.empty(0, dtype=np.intp)  # distinct point of each insertion index
        self._big = None  # (tree, first number, end, number of each tree point)
        self._small = None
        self._indexed = 0  # distinct points covered by the trees: [0, _indexed)

    # -- storage -------------------------------------------------------------------------

    def __getstate__(self) -> dict:
        """Pickled without the trees' memoryviews (which do not pickle): made again on load."""
        state = self.__dict__.copy()
        for key in ("_big", "_small"):
            if state[key] is not None:
                state[key] = state[key][:4]
        return state

    def __setstate__(self, state: dict) -> None:
        for key in ("_big", "_small"):
            if state[key] is not None:
                points = np.ascontiguousarray(state[key][0].data)
                state[key] = (*state[key], _flat(points))
        self.__dict__.update(state)


    def add(self, point: Sequence[float], value: V) -> int:
        """Store an experience; return its insertion index."""
        q = self._project(point)
        n = len(self._values)
        uid = self._uid.get(q)
        if uid is None:
            uid = len(self._members)
            if uid == self._upts.shape[1]:
                cap = max(16, 2 * uid)
                grown = np.empty((len(q), cap))
                counts = np.zeros(cap, dtype=np.intp)
                first = np.empty(cap, dtype=np.intp)
                if uid:
                    grown[:, :uid] = self._upts[:, :uid]
                    counts[:uid] = self._counts[:uid]
                    first[:uid] = self._first[:uid]
                self._upts, self._counts, self._first = grown, counts, first
            self._upts[:, uid] = q
            self._first[uid] = n
            self._uid[q] = uid
            self._ukeys.append(q)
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

        options = dict(leafsize=64, balanced_tree=False, compact_nodes=False, copy_data=False)
        points = np.ascontiguousarray(self._upts[:, start:end].T)
        tree = cKDTree(points, **options)
        if end - start < self._scan_below * 16:
            return (tree, start, end, np.arange(start, end), _flat(points))
        # A large tree is built again over its points laid out in its own order, so that
        # each leaf's points lie together in memory: a query then reads a few contiguous
        # blocks instead of points scattered over the whole memory (at 10^6 points, a
        # quarter of a query's time). ``numbers`` maps the tree's points back.
        numbers = tree.indices + start
        points = np.ascontiguousarray(points[tree.indices])
        tree = cKDTree(points, **options)
        return (tree, start, end, numbers, _flat(points))

    def _refresh(self) -> None:
        """Index the buffer if it is full (done at query time, so bulk additions build once),
        from a quarter of ``scan_below`` distinct points on."""
        nu = len(self._members)
        if nu >= self._scan_below // 4 and nu - self._indexed >= min(self._buffer, nu):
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

    def _quads(self, d: np.ndarray, uids: np.ndarray) -> list[tuple[float, int, int, int]]:
        """``(distance, number, experiences, first insertion index)`` of the distinct points
        ``uids`` at distances ``d``: all a query needs of them, read in bulk from arrays (the
        per-point Python objects lie scattered in memory: reading them costs cache misses)."""
        return list(
            zip(
                d.tolist(),
                uids.tolist(),
                self._counts.take(uids).tolist(),
                self._first.take(uids).tolist(),
            )
        )

    def _collect(self, quads, k: int | None) -> list[Hit]:
        """Hits of the experiences of the distinct points ``quads`` (see :meth:`_quads`), in
        answer order, the first ``k`` (all when ``None``)."""
        hits = [(du, -f) for du, _, c, f in quads if c == 1]
        if len(hits) < len(quads):
            members = self._members
            for du, u, c, _ in quads:
                if c > 1:
                    hits.extend([(du, -i) for i in (members[u] if k is None else members[u][-k:])])
        hits.sort()
        if k is not None:
            del hits[k:]
        values = self._values
        return [(du, -i, values[-i]) for du, i in hits]

    def _found(self, entry, found, qa, cut: float):
        """Quads of a tree's points ``found`` (indices into the tree) at distance ``<= cut``,
        measured exactly from the tree's copy of them (the same numbers, laid out together)."""
        tree, _, _, numbers, _ = entry
        d = _distances(tree.data[found].T, qa, self._p)
        keep = np.flatnonzero(d <= cut)
        if len(keep) < len(d):
            d, found = d[keep], np.asarray(found, dtype=np.intp)[keep]
        return self._quads(d, numbers.take(found))

    def _few(self, entry, found: list[int], q, cut: float):
        """:meth:`_found`, for a few points in plain Python (cheaper than numpy's passes)."""
        if len(found) > self.FEW:
            return self._found(entry, found, np.array(q)[:, None], cut)
        counts, first, p, m = self._counts, self._first, self._p, len(q)
        numbers, flat = entry[3], entry[4]
        out = []
        for j in found:
            du = _distance(flat[j * m : j * m + m], q, p)
            if du <= cut:
                u = numbers.item(j)
                out.append((du, u, counts.item(u), first.item(u)))
        return out

    def _scan(self, qa, start: int, cut: float, k: int | None):
        """Quads of the distinct points from number ``start`` on at distance ``<= cut``; with
        ``k``, only those up to the k-th smallest of their distances (which bounds the k-th
        experience's distance, each point holding at least one)."""
        nu = len(self._members)
        d = _distances(self._upts[:, start:nu], qa, self._p)
        if k is not None and len(d) > k:
            cut = min(cut, float(np.partition(d, k - 1)[k - 1]))
        at = np.flatnonzero(d <= cut)
        return self._quads(d[at], at + start) if len(at) else []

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
        qa = np.array(q)[:, None]
        nu, p = len(self._members), self._p
        if not self._indexed or math.isinf(radius):
            d = _distances(self._upts[:, :nu], qa, p)
            uids = np.flatnonzero(d <= radius)
            d = d[uids]
        else:
            r = _slack(radius)
            quads, ds, us = [], [], []
            for entry in self._trees():
                found = entry[0].query_ball_point(q, r, p=p)
                if len(found) <= self.FEW:  # a few: measured in plain Python
                    quads.extend(self._few(entry, found, q, radius))
                else:
                    d = _distances(entry[0].data[found].T, qa, p)
                    keep = d <= radius
                    ds.append(d[keep])
                    us.append(entry[3].take(found)[keep])
            if self._indexed < nu:
                d = _distances(self._upts[:, self._indexed : nu], qa, p)
                at = np.flatnonzero(d <= radius)
                if len(at) <= self.FEW:
                    quads.extend(self._quads(d[at], at + self._indexed))
                else:
                    ds.append(d[at])
                    us.append(at + self._indexed)
            if not ds:
                if sum(x[2] for x in quads) <= 64:
                    return self._collect(sorted(quads), None)
                ds, us = [np.array([x[0] for x in quads])], [np.array([x[1] for x in quads])]
            elif quads:
                ds.append(np.array([x[0] for x in quads]))
                us.append(np.array([x[1] for x in quads], dtype=np.intp))
            d, uids = (ds[0], us[0]) if len(ds) == 1 else (np.concatenate(ds), np.concatenate(us))
        counts = self._counts[uids]
        total = int(counts.sum())
        if total == len(uids):  # each point seen once
            return self._hits(d, self._first[uids])
        if total <= 64:
            return self._collect(sorted(self._quads(d, uids)), None)
        if 8 * total > n:
            d = _distances(self._upts[:, self._where[:n]], qa, p)
            idx = np.flatnonzero(d <= radius)
            return self._hits(d[idx], idx)
        members = self._members
        idx = np.fromiter(
            chain.from_iterable([members[u] for u in uids.tolist()]), dtype=np.intp, count=total
        )
        return self._hits(np.repeat(d, counts), idx)

    def nearest(self, point: Sequence[float], k: int, radius: float = math.inf) -> list[Hit]:
        """The ``k`` nearest experiences at distance ``<= radius``, in answer order."""
        k = _k(k)
        radius = _radius(radius)
        if not self._values:
            return []
        q = self._project(point)
        self._refresh()
        nu, p = len(self._members), self._p
        qa = np.array(q)[:, None]
        quads: list[tuple[float, int, int, int]] = []
        bound = radius  # the k-th experience's distance so far (radius until k are found)
        last = None  # the large tree's last distance, when points beyond its answer may tie
        if nu >= self._scan_below and self._big is not None:  # the size rule
            # One k-nearest query of the large tree (2k points, so that ties rarely reach
            # beyond its answer), its points measured exactly in one vectorised pass.
            tree, _, size, numbers, flat = self._big
            kq = min(2 * k, size)
            dd, ii = tree.query(qa[:, 0], kq, p=p, distance_upper_bound=_slack(radius))
            if kq == 1:
                dd, ii = np.atleast_1d(dd), np.atleast_1d(ii)
            dl, il = dd.tolist(), ii.tolist()
            valid = kq if il[-1] < size else il.index(size)  # those within the radius
            counts, first, m = self._counts, self._first, len(q)
            got = j = 0
            while j < valid and got < k:  # in the tree's order, until k experiences
                t = il[j] * m
                du = _distance(flat[t : t + m], q, p)
                j += 1
                if du <= radius:
                    u = numbers.item(il[j - 1])
                    c = counts.item(u)
                    quads.append((du, u, c, first.item(u)))
                    got += c
            if got >= k:
                quads.sort()
                bound = self._bound(quads, k, radius)
                s = _slack(bound)
                grew = False
                while j < valid and dl[j] <= s:  # near ties: measure them too
                    t = il[j] * m
                    du = _distance(flat[t : t + m], q, p)
                    j += 1
                    if du <= bound:
                        u = numbers.item(il[j - 1])
                        quads.append((du, u, counts.item(u), first.item(u)))
                        grew = True
                if grew:
                    quads.sort()
                    bound = self._bound(quads, k, radius)
            if j == valid == kq < size:  # every candidate measured: the tree may hide more
                last = dl[kq - 1]
            start = self._indexed
        else:
            start = 0
        if start < nu:  # the points in no tree (all of them, below the size rule)
            # The k-th smallest of their distances bounds the answer only while the trees'
            # points hold fewer than k experiences.
            more = self._scan(qa, start, bound, k if bound == radius else None)
            if more:
                quads = sorted(quads + more)
                bound = self._bound(quads, k, radius)
        if start and self._small is not None:  # its points within the bound, which may lower it
            found = self._small[0].query_ball_point(q, _slack(bound), p=p)
            if found:
                more = self._few(self._small, found, q, bound)
                if more:
                    quads = sorted(quads + more)
                    bound = self._bound(quads, k, radius)
        if quads and quads[-1][0] > bound:
            quads = [x for x in quads if x[0] <= bound]
        # Points beyond the large tree's answer not clearly beyond the bound may tie: ask.
        if last is not None and last <= _slack(bound):
            found = self._big[0].query_ball_point(q, _slack(bound), p=p)
            seen = {x[1] for x in quads}
            quads.extend(x for x in self._found(self._big, found, qa, bound) if x[1] not in seen)
        return self._collect(quads, k)

    def _bound(self, quads, k: int, radius: float) -> float:
        """The distance of the k-th experience of the sorted ``quads``, or ``radius`` if they
        hold fewer than k: no answer lies beyond it."""
        total = 0
        for dist, _, c, _ in quads:
            total += c
            if total >= k:
                return dist
        return radius

    def recent(self, point: Sequence[float], k: int, radius: float = math.inf) -> list[Hit]:
        """The ``k`` most recent experiences at distance ``<= radius``, in answer order.

        Scans backward from the newest experience in growing chunks until ``k`` are found.
        """
        k = _k(k)
        radius = _radius(radius)
        n = len(self._values)
        if n == 0:
            return []
        qa = np.array(self._project(point))[:, None]
        found_d: list[np.ndarray] = []
        found_i: list[np.ndarray] = []
        total, end, chunk = 0, n, 4 * k + 60
        while end > 0 and total < k:
            start = max(0, end - chunk)
            d = _distances(self._upts[:, self._where[start:end]], qa, self._p)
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
