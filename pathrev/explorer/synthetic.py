"""Synthetic sequence trees with planted verdicts, for tests and benchmarks.

Three shapes, each seeded (an ``int`` or a :class:`numpy.random.Generator`) and built in bulk
(:meth:`SequenceTree.from_parents`), so a million nodes take seconds:

- :func:`chain`: one long sequence (depth ``n - 1``);
- :func:`fan`: a complete tree, every node extended by ``width`` actions (breadth first);
- :func:`random_tree`: a Galton–Watson tree, each node extended by a binomial number of
  distinct actions (mean ``mean_children``), grown level by level until it has ``n`` nodes.

Siblings always have distinct actions, chosen at random from ``actions`` (the thesis' 2D set by
default). Ids are in breadth-first creation order.

The planted verdicts (a model decided here; the thesis gives none): each node's ``local`` is
``False`` with probability ``p_false``, untested with ``p_untested``, else ``True``.
``back_path`` is untested with ``p_untested``; otherwise it is ``False`` when ``local`` is, and
else ``True`` with probability ``decay ** depth`` — errors add up along long sequences, which
is why they stop being back-path reversible (thesis Fig. 16–18). Distances agree with the
verdicts for the threshold ``eps``: uniform in ``[0, eps)`` when true, in ``(eps, 3 eps]`` when
false, ``None`` when untested.

>>> tree = random_tree(1000, seed=7)
>>> len(tree), tree[0]["recursive"]
(1000, True)
>>> random_tree(1000, seed=7).to_json() == tree.to_json()
True
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pathrev.explorer.tree import SequenceTree
from pathrev.theory.actions import ACTIONS_2D

_VERDICTS = (False, True, None)  # codes 0, 1, 2


def _rng(seed: int | np.random.Generator) -> np.random.Generator:
    return seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)


def _check(
    n: int, actions: Sequence[str], p_false: float, p_untested: float, decay: float, eps: float
) -> None:
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise ValueError(f"a tree has at least one node (HOME), got n={n!r}")
    if (
        not actions
        or len(set(actions)) != len(actions)
        or not all(isinstance(a, str) and a for a in actions)
    ):
        raise ValueError(f"actions must be distinct non-empty names, got {actions!r}")
    for name, p in (("p_false", p_false), ("p_untested", p_untested), ("decay", decay)):
        if not 0 <= p <= 1:
            raise ValueError(f"{name} must be a probability in [0, 1], got {p!r}")
    if p_false + p_untested > 1:
        raise ValueError(f"p_false + p_untested must be <= 1, got {p_false} + {p_untested}")
    if not eps > 0:
        raise ValueError(f"eps must be > 0, got {eps!r}")


def _grow(
    n: int, rng: np.random.Generator, n_actions: int, counts
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Breadth-first growth: ``(parents, action codes, depths)``; ``counts(level_size)`` gives
    each node's number of children (<= n_actions)."""
    parents = np.empty(n, dtype=np.int64)
    codes = np.zeros(n, dtype=np.int64)
    depths = np.zeros(n, dtype=np.int64)
    parents[0] = -1
    level = np.array([0], dtype=np.int64)
    size, depth = 1, 0
    while size < n:
        k = counts(len(level))
        if not k.any():  # the process died out: keep it growing from one random node
            k[rng.integers(len(level))] = 1
        order = np.argsort(rng.random((len(level), n_actions)), axis=1)
        take = np.arange(n_actions)[None, :] < k[:, None]
        new_parents = np.repeat(level, k)[: n - size]
        new_codes = order[take][: n - size]
        m = len(new_parents)
        depth += 1
        parents[size : size + m] = new_parents
        codes[size : size + m] = new_codes
        depths[size : size + m] = depth
        level = np.arange(size, size + m, dtype=np.int64)
        size += m
    return parents, codes, depths


def _build(
    parents: np.ndarray,
    codes: np.ndarray,
    depths: np.ndarray,
    rng: np.random.Generator,
    actions: Sequence[str],
    p_false: float,
    p_untested: float,
    decay: float,
    eps: float,
) -> SequenceTree:
    n = len(parents)
    u = rng.random(n)
    local = np.where(u < p_false, 0, np.where(u < p_false + p_untested, 2, 1))
    v = rng.random(n)
    w = rng.random(n)
    back = np.where(
        v < p_untested,
        2,
        np.where(local == 0, 0, (w < decay ** depths.astype(float)).astype(np.int64)),
    )
    dists = []
    for verdict in (local, back):
        d = np.where(verdict == 1, rng.random(n) * eps, eps * (1 + 2 * (1 - rng.random(n))))
        dists.append(np.where(verdict == 2, np.nan, d).tolist())
    names = list(actions)
    action_names = [None, *(names[c] for c in codes[1:].tolist())]
    return SequenceTree.from_parents(
        parents,
        action_names,
        local=[_VERDICTS[c] for c in local.tolist()],
        back_path=[_VERDICTS[c] for c in back.tolist()],
        d_local=dists[0],
        d_back_path=dists[1],
    )


def chain(
    n: int,
    *,
    seed: int | np.random.Generator = 0,
    actions: Sequence[str] = ACTIONS_2D,
    p_false: float = 0.001,
    p_untested: float = 0.05,
    decay: float = 0.999,
    eps: float = 1.0,
) -> SequenceTree:
    """One sequence of ``n - 1`` random actions from HOME (``n`` nodes).

    >>> t = chain(5, seed=1)
    >>> t.depth(4), [len(t.children(i)) for i in t]
    (4, [1, 1, 1, 1, 0])
    """
    _check(n, actions, p_false, p_untested, decay, eps)
    rng = _rng(seed)
    parents = np.arange(-1, n - 1, dtype=np.int64)
    codes = rng.integers(len(actions), size=n)
    return _build(parents, codes, np.arange(n), rng, actions, p_false, p_untested, decay, eps)


def fan(
    n: int,
    *,
    seed: int | np.random.Generator = 0,
    width: int | None = None,
    actions: Sequence[str] = ACTIONS_2D,
    p_false: float = 0.02,
    p_untested: float = 0.01,
    decay: float = 0.95,
    eps: float = 1.0,
) -> SequenceTree:
    """A complete tree of ``n`` nodes, each extended by ``width`` actions (all of them by default).

    >>> t = fan(1 + 4 + 16, seed=1)
    >>> max(t.depths()), sorted(len(t.children(i)) for i in range(5))
    (2, [4, 4, 4, 4, 4])
    """
    _check(n, actions, p_false, p_untested, decay, eps)
    width = len(actions) if width is None else width
    if isinstance(width, bool) or not isinstance(width, int) or not 1 <= width <= len(actions):
        raise ValueError(f"width must be 1..{len(actions)} (the number of actions), got {width!r}")
    rng = _rng(seed)
    parents, codes, depths = _grow(
        n, rng, len(actions), lambda m: np.full(m, width, dtype=np.int64)
    )
    return _build(parents, codes, depths, rng, actions, p_false, p_untested, decay, eps)


def random_tree(
    n: int,
    *,
    seed: int | np.random.Generator = 0,
    mean_children: float = 1.5,
    actions: Sequence[str] = ACTIONS_2D,
    p_false: float = 0.02,
    p_untested: float = 0.01,
    decay: float = 0.95,
    eps: float = 1.0,
) -> SequenceTree:
    """A random tree of ``n`` nodes: each node has Binomial(len(actions), mean/len) children.

    >>> t = random_tree(50, seed=3, mean_children=2.0)
    >>> len(t), all(len(t.children(i)) <= 4 for i in t)
    (50, True)
    """
    _check(n, actions, p_false, p_untested, decay, eps)
    if not 0 < mean_children <= len(actions):
        raise ValueError(f"mean_children must be in (0, {len(actions)}], got {mean_children!r}")
    rng = _rng(seed)
    p = mean_children / len(actions)
    parents, codes, depths = _grow(
        n, rng, len(actions), lambda m: rng.binomial(len(actions), p, size=m)
    )
    return _build(parents, codes, depths, rng, actions, p_false, p_untested, decay, eps)
