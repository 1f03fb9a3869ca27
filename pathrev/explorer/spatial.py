"""A dynamic index of points for the directed strategy: nearest-first and ball queries.

Points are keyed by an integer (a node, a wall's number). A k-d tree (``scipy``'s
``cKDTree``) holds the points as of its last build; points put since then sit in a small
buffer that every query scans; a point dropped or moved is only marked dead in the tree
(lazy deletion). The tree is rebuilt, from the live points in key order, when the buffer
or the dead outgrow a share of it, so a query costs a tree query plus a short scan, and
rebuilds cost a constant per point put. The index only ever speeds a search up: what a
caller concludes from it does not depend on when it was rebuilt.

>>> ix = Points()
>>> for i, (x, y) in enumerate([(0, 0), (10, 0), (0, 30)]):
...     ix.put(i, x, y)
>>> ids, r = ix.near((1.0, 0.0), 2)
>>> sorted(ids.tolist()), r
([0, 1, 2], inf)
>>> ix.drop(2)
>>> sorted(ix.ball((0.0, 0.0), 15.0).tolist())
[0, 1]
"""

from __future__ import annotations

import math
from itertools import chain

import numpy as np
from scipy.spatial import cKDTree


class Points:
    """Live points ``key -> (x, y)``; see the module docstring."""

    def __init__(self, buffer: int = 64, dim: int = 2, p: float = 2.0) -> None:
        self._buffer_min = int(buffer)
        self.dim = int(dim)
        self.p = float(p)  # the metric of :meth:`near`: 2 Euclidean, ``inf`` the largest coordinate
        self._live: dict[int, tuple[float, ...]] = {}
        self._tree: cKDTree | None = None
        self._keys = np.zeros(0, dtype=np.int64)
        self._alive = np.zeros(0, dtype=bool)
        self._slot: dict[int, int] = {}
        self._dead = 0
        self._new: dict[int, tuple[float, ...]] = {}
        self._new_arrays: tuple[np.ndarray, np.ndarray] | None = None
        self.defer = False  # while True, no rebuild: a batch of puts ends with settle()

    def __len__(self) -> int:
        return len(self._live)

    def put(self, key: int, *xy: float) -> None:
        """Add the point ``key`` at ``xy`` (``dim`` coordinates), or move it there."""
        xy = tuple(float(v) for v in xy)
        if self._live.get(key) == xy:
            return
        self._live[key] = xy
        self._kill(key)
        self._new[key] = xy
        self._new_arrays = None
        self._settle()

    def drop(self, key: int) -> None:
        """Remove the point ``key`` (nothing if it is not there)."""
        if self._live.pop(key, None) is None:
            return
        self._kill(key)
        if self._new.pop(key, None) is not None:
            self._new_arrays = None
        self._settle()

    def _kill(self, key: int) -> None:
        s = self._slot.pop(key, None)
        if s is not None:
            self._alive[s] = False
            self._dead += 1

    def settle(self) -> None:
        """Rebuild now if the buffer or the dead have outgrown their share."""
        self.defer = False
        self._settle()

    def _settle(self) -> None:
        if self.defer:
            return
        built = len(self._keys)
        limit = max(self._buffer_min, int(4 * math.sqrt(built + 1)))
        if len(self._new) > limit or (self._dead > 64 and self._dead * 2 > built):
            self._rebuild()

    def _rebuild(self) -> None:
        keys = sorted(self._live)
        self._keys = np.array(keys, dtype=np.int64)
        self._alive = np.ones(len(keys), dtype=bool)
        self._slot = {k: i for i, k in enumerate(keys)}
        self._dead = 0
        self._new = {}
        self._new_arrays = None
        if keys:
            self._tree = cKDTree(np.array([self._live[k] for k in keys], dtype=float))
        else:
            self._tree = None

    def _buffered(self) -> tuple[np.ndarray, np.ndarray]:
        if self._new_arrays is None:
            keys = np.array(list(self._new), dtype=np.int64)
            xy = np.array(list(self._new.values()), dtype=float).reshape(-1, self.dim)
            self._new_arrays = (keys, xy)
        return self._new_arrays

    def near(self, q, k: int) -> tuple[np.ndarray, float]:
        """Keys of at least every live point nearer to ``q`` than the returned radius ``r``
        (``inf``: every live point), from the ``k`` nearest of the tree and the buffer, by
        the metric ``p`` (``inf``: the largest coordinate difference).
        The keys come without duplicates, in no particular order."""
        q = np.array(q, dtype=float)
        r = math.inf
        out = []
        tree = self._tree
        if tree is not None:
            m = tree.n
            kk = min(int(k), m)
            d, s = tree.query(q, kk, p=self.p)
            d, s = np.atleast_1d(d), np.atleast_1d(s)
            if kk < m:
                r = float(d[-1])
            s = s[self._alive[s]]
            out.append(self._keys[s])
        keys, xy = self._buffered()
        if len(keys):
            if r < math.inf:
                gap = np.abs(xy - q)
                far = gap.max(axis=1) if self.p == math.inf else np.sqrt((gap**2).sum(axis=1))
                keys = keys[far < r]
            out.append(keys)
        ids = np.concatenate(out) if out else np.zeros(0, dtype=np.int64)
        return ids, r

    def nearest(self, q, r: float) -> tuple[np.ndarray, bool]:
        """``(keys, sure)``: the keys of the tree's nearest live point and of the buffer's points
        within ``r`` of ``q``; ``sure`` when no live point left out lies within ``r`` (the
        tree's nearest lies clearly beyond it, or the tree is empty). When ``sure`` is false
        and no key returned lies within ``r`` by the caller's own distance, ask :meth:`ball`.

        >>> ix = Points()
        >>> for i, (x, y) in enumerate([(0, 0), (10, 0), (0, 30)]):
        ...     ix.put(i, x, y)
        >>> ids, sure = ix.nearest((9.0, 0.0), 5.0)
        >>> sorted(ids.tolist()), sure
        ([1], True)
        """
        q = np.array(q, dtype=float)
        wide = r * (1 + 1e-9) + 1e-9
        out = []
        sure = True
        tree = self._tree
        if tree is not None:
            k = min(8, tree.n)
            d, s = tree.query(q, k)
            d, s = np.atleast_1d(d), np.atleast_1d(s)
            live = self._alive[s]
            if live.any():
                first = int(np.argmax(live))
                out.append(self._keys[s[first : first + 1]])
                sure = bool(d[first] > wide)
            else:
                sure = bool(d[-1] > wide)  # every point nearer than the k-th is dead
        keys, xy = self._buffered()
        if len(keys):
            out.append(keys[np.sqrt(((xy - q) ** 2).sum(axis=1)) <= wide])
        return (np.concatenate(out) if out else np.zeros(0, dtype=np.int64)), sure

    def ball(self, q, r: float) -> np.ndarray:
        """Keys of at least every live point within ``r`` of ``q`` (a few just beyond may
        come too: callers test the distance themselves)."""
        q = np.array(q, dtype=float)
        out = []
        if self._tree is not None:
            s = np.asarray(self._tree.query_ball_point(q, r * (1 + 1e-9) + 1e-9), dtype=np.int64)
            if len(s):
                s = s[self._alive[s]]
                out.append(self._keys[s])
        keys, xy = self._buffered()
        if len(keys):
            out.append(keys[np.sqrt(((xy - q) ** 2).sum(axis=1)) <= r * (1 + 1e-9) + 1e-9])
        return np.concatenate(out) if out else np.zeros(0, dtype=np.int64)

    def balls(self, qs, rs) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`ball` for many centres ``qs`` (one row each) and radii ``rs`` at once:
        ``(owner, keys)``, the keys found and the row of the centre that found each, by row.

        >>> ix = Points()
        >>> for i, (x, y) in enumerate([(0, 0), (10, 0), (0, 30)]):
        ...     ix.put(i, x, y)
        >>> owner, keys = ix.balls([(0.0, 0.0), (0.0, 29.0)], [11.0, 2.0])
        >>> owner.tolist(), keys.tolist()
        ([0, 0, 1], [0, 1, 2])
        """
        qs = np.asarray(qs, dtype=float).reshape(-1, self.dim)
        rs = np.broadcast_to(np.asarray(rs, dtype=float), (len(qs),))
        wide = rs * (1 + 1e-9) + 1e-9
        owners, found = [], []
        if self._tree is not None and len(qs):
            lists = self._tree.query_ball_point(qs, wide, return_sorted=False)
            sizes = np.fromiter(map(len, lists), dtype=np.int64, count=len(lists))
            s = np.fromiter(chain.from_iterable(lists), dtype=np.int64, count=int(sizes.sum()))
            row = np.repeat(np.arange(len(qs), dtype=np.int64), sizes)
            live = self._alive[s]
            owners.append(row[live])
            found.append(self._keys[s[live]])
        keys, xy = self._buffered()
        if len(keys) and len(qs):
            d = np.sqrt(((xy[None, :, :] - qs[:, None, :]) ** 2).sum(axis=2))
            row, col = np.nonzero(d <= wide[:, None])
            owners.append(row.astype(np.int64))
            found.append(keys[col])
        if not owners:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        owner, keys = np.concatenate(owners), np.concatenate(found)
        order = np.argsort(owner, kind="stable")
        return owner[order], keys[order]
