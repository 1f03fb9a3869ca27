"""How the explorer chooses what to try next: the thesis' walk, or a directed strategy.

A strategy answers one question per run: *from which known sequence, with which new action?*
It returns a :class:`Choice` — a node of the tree and the actions to try there, best first —
and the explorer executes the node's sequence, asks its local predictor about the first
action (a censoring explorer may refuse it and take the next, see
:mod:`pathrev.explorer.explorer`), executes it, and tests it. Strategies are pure: they read
the tree and the explorer's record of refusals, draw from the run's generator, and keep no
state that the tree and the recorded events do not determine (so a resumed session, whose
tree is rebuilt from its events, chooses exactly as an uninterrupted one).

``thesis``
    The pseudo-random walk of thesis §4.6.2, kept as the baseline: from HOME, at each node,
    with probability ``p_novel`` an untried action (drawn by the action ``weights``), else a
    known child (by subtree size or by weight); a walk that reaches ``max_depth`` re-tests
    the node it stands on.

``directed``
    "First return, then explore" (Go-Explore: Ecoffet et al., 2021) with a frontier-seeking
    choice of where to explore (Yamauchi, 1997), done the way a rapidly-exploring random tree
    grows (LaValle, 1998), since the sequence tree *is* a tree of poses:

    1. A target point is drawn uniformly in the box around every end point known so far
       (odometry, the robot's own estimate), widened by ``margin`` mm on each side. Big empty
       regions draw more targets, so the tree is pulled towards the unknown; as the walls are
       found, the box stops growing.
    2. Every known node that may be extended (not known locally or recursively irreversible;
       in territorial mode not back-path irreversible either; shorter than ``max_depth``) is
       scored with each action not yet tried (nor refused) there, by where the action would
       take the robot by the wheels' nominal kinematics: the distance from that pose to the
       target, plus ``turn_cost`` mm per radian it would still have to turn to face it,
       ``depth_cost`` mm per action of the sequence (short sequences drift less and come
       back more reliably) and ``back_path_cost`` mm where the node's back path failed.
    3. A candidate whose predicted end point lies within ``wall_radius`` mm of a known wall
       (the end point of a locally irreversible action, or of an action the predictor
       refused) is dropped: that wall is found already, and hitting it again teaches
       nothing. The best candidates left, at most ``candidates``, are returned, those of the
       best node only (the robot can only be at one node): the executing explorer tries them
       in that order.

    4. A node whose way back collided ``hazard_limit`` times, and in at least ``hazard_rate``
       of the runs that retraced it, is closed with its subtree (in territorial mode, at the
       first such collision): its sequence passed its tests, but the robot does not retrace
       it reliably (odometry drift along a wall or through a gap). The thesis is silent here;
       the tree's verdicts are not changed.

    Return is along the node's own sequence, which the tree knows to be reversible (or at
    least not known not to be); the new action is the "explore" step. The defaults
    (:class:`~pathrev.scenarios.explore.DirectedParams`) were chosen on the default box and
    checked on two other arenas (``benchmarks/coverage.py``).

Continuous actions (:class:`Steered`, the default when a scenario names no ``actions``)
    The directed strategy *steers*, as a rapidly-exploring random tree does: the action is
    computed from the target, not picked from a list. From every open node it takes **one
    wheel move**: the arc tangent to the node's heading that passes through the target,
    ``(left, right) = (s - θb/2, s + θb/2) / (mm per pulse)`` for a turn ``θ`` of twice the
    bearing and an arc length ``s``, cut at ``max_move_mm``; a target more than ``arc_deg``
    off the heading gets a turn in place to face it instead (the next run goes on from the
    turned node). The robot's motion model (mm per pulse, wheel base, wheel limit, body
    radius) is the :class:`~pathrev.theory.actions.Kinematics` the scenario gives
    (``spec.kinematics``), never the robot's constants imported here.

    *Why one combined move, not a turn and a straight move as two actions (two tree levels).*
    The turn and the move of one arc are one local test and one node: a turn in place,
    tested alone, teaches nothing about walls (the round body touches nothing turning) and
    its end point is its parent's, so it would spend every other run without seeing new
    ground, and make sequences twice as deep (each action is a start, a stop and a sensor
    read). The arc's counter-action (both wheels negated) retraces the same arc backward, so
    the reverse path is as exact as a straight one's. Turns in place remain for targets
    behind the robot, where an arc would sweep a half circle.

    Candidates are scored as in the discrete case: the distance from the arc's end to the
    target, plus ``depth_cost`` per action, ``travel_cost`` per mm the sequence travels from
    HOME (drift grows with travel) and the back-path penalty; every term but the distance is
    ``>= 0``. A move is novel at a node when no child's (nor refused) move lies within
    ``eps_act`` of it (``space.near``). Best first, each candidate's path is checked against
    the known wall points and **cut** ``clearance`` mm before the first one it approaches
    rather than dropped (doorways: in a gap a little wider than the robot, a contact at its
    edge would otherwise veto every move through it). A wall point is put ``ahead`` mm in
    front of (behind, moving backward) the centre of a move that collided, with radius
    ``ahead + clearance``; a failed local test without contact, a turn, or a refused move
    marks the centre. A move that collided but passed its local test (it stalled far from
    where it started, so the sensors before and after it agree) is a *contact*: its node is
    not extended (its way back is off by the travel the wall held), and a node within
    ``probe`` mm of it may still move into it, so that the wall is tested from near.

    Targets: with probability ``frontier``, a point a move away from an open node drawn in
    inverse proportion to the square of its crowd (end points within ``spread``), outward
    from that crowd (a corridor's far end, a doorway's other side); else, with probability
    ``resolve`` while there is a contact no failed local test has confirmed (no known wall
    point's centre within ``reach`` of its centre), that contact's wall point, so that the wall
    is approached (cut short by it) and then tested from near; otherwise a *novel* point of
    the box around the end points, widened by ``margin``: up to ``novel_tries`` are drawn
    uniformly and the first kept that lies further than ``reach`` from every end point (in the
    margin: further than ``margin`` plus a body plus ``clearance`` from every known wall point,
    since beyond a found wall nothing is left to find). When none is novel the run refines
    where it costs least, at the draw nearest HOME. Why: the robot comes back to HOME with
    the error its wheels made on the whole way, which grows with how far it went (a heading
    error made at ``p`` moves its arrival by that error times ``|p - HOME|``), and HOME stands
    near walls; uniform targets keep sending most runs far long after the far part is mapped
    (``docs/design.md``, D17).

>>> from pathrev.explorer.tree import SequenceTree
>>> from pathrev.scenarios.explore import ExploreSpec
>>> tree = SequenceTree()
>>> s = build(ExploreSpec(strategy="directed", continuous=False))
>>> c = s.choose(tree, {}, np.random.default_rng(0))
>>> c.node, c.actions[0] in ("a5", "a6", "a7", "a8")
(0, True)
>>> c = build(ExploreSpec()).choose(tree, {}, np.random.default_rng(0))
>>> c.node, c.actions[0].startswith("(")
(0, True)
>>> build(ExploreSpec(strategy="thesis")).choose(tree, {}, np.random.default_rng(0)).node
0
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pathrev.explorer.motion import Learned, Nominal
from pathrev.explorer.spatial import Points
from pathrev.explorer.tree import SequenceTree
from pathrev.scenarios.explore import STRATEGIES, DirectedParams
from pathrev.theory.actions import Kinematics, move_name, parse_move

Refused = Mapping[int, frozenset[str] | set[str]]


@dataclass(frozen=True)
class Choice:
    """What a run tries: ``actions`` at ``node``, in order of preference.

    With no ``actions`` the run re-tests ``node`` itself (a walk that reached ``max_depth``,
    or nothing is left to try there).
    """

    node: int
    actions: tuple[str, ...] = ()


class Strategy(Protocol):
    """Chooses, before each run, the node to return to and the actions to try there."""

    name: str

    def choose(self, tree: SequenceTree, refused: Refused, rng: np.random.Generator) -> Choice:
        """The choice of one run, from the tree, the refusals so far and the run's generator."""
        ...

    def changed(self, nodes) -> None:
        """Told which nodes' verdicts, children or refusals changed since the last choice."""
        ...

    def hazard(self, node: int) -> None:
        """Told that a run collided on its way back to a node, at the action that makes ``node``."""
        ...

    def passed(self, nodes) -> None:
        """Told that a run retraced ``nodes`` (the nodes of the sequence it returned along)."""
        ...


def irreversible(attrs: Mapping) -> bool:
    """Whether a node is known irreversible: ``recursive`` or ``back_path`` is false."""
    return attrs.get("recursive") is False or attrs.get("back_path") is False


def untried(tree: SequenceTree, node: int, names, refused: Refused) -> list[str]:
    """The actions of ``names`` neither tried at ``node`` nor refused there, in that order."""
    kids = tree.children(node)
    no = refused.get(node, ())
    return [a for a in names if a not in kids and a not in no]


# -- the thesis' walk ---------------------------------------------------------------------------


class ThesisWalk:
    """The thesis' pseudo-random walk from HOME (see the module docstring).

    ``territorial`` walks never enter or extend a node known to be irreversible; when
    nothing is left to choose at a node (every action tried, every child irreversible) the
    run re-tests that node, and at HOME does nothing.
    """

    name = "thesis"

    def __init__(self, spec, territorial: bool = False) -> None:
        self.spec = spec
        self.territorial = bool(territorial)
        self.weights = dict(zip(spec.actions, spec.action_weights(), strict=True))
        self._sizes: list[int] = []

    def changed(self, nodes) -> None:
        """The walk reads the tree afresh at every choice: nothing to bring up to date."""

    def hazard(self, node: int) -> None:
        """The thesis' walk takes no account of collisions on the way (the baseline)."""

    def passed(self, nodes) -> None:
        """Nor of the sequences retraced."""

    def choose(self, tree: SequenceTree, refused: Refused, rng: np.random.Generator) -> Choice:
        spec, weights = self.spec, self.weights
        node, depth = tree.root, 0
        while depth < spec.max_depth:
            known = sorted(tree.children(node).items())
            novel = [a for a in untried(tree, node, spec.actions, refused) if weights[a] > 0]
            if self.territorial:
                known = [(a, c) for a, c in known if not irreversible(tree.attrs(c))]
            if novel and (not known or rng.random() < spec.p_novel):
                w = np.array([weights[a] for a in novel])
                first = int(rng.choice(len(novel), p=w / w.sum()))
                # The fallbacks, should a censor refuse the drawn action: the other novel
                # actions, by weight, heaviest first (no draw: the generator's sequence stays
                # that of an uncensored walk).
                rest = sorted(
                    (a for i, a in enumerate(novel) if i != first), key=lambda a: -weights[a]
                )
                return Choice(node, (novel[first], *rest))
            if not known:
                return Choice(node)
            if spec.follow == "subtree":
                w = np.array([self._size(tree, c) for _, c in known], dtype=float)
            else:
                w = np.array([weights.get(a, 0.0) for a, _ in known])
                if not w.sum() > 0:
                    w = np.ones(len(known))
            node = known[int(rng.choice(len(known), p=w / w.sum()))][1]
            depth += 1
        return Choice(node)

    def _size(self, tree: SequenceTree, node: int) -> int:
        """The number of nodes in ``node``'s subtree (kept up to date as nodes are created)."""
        sizes = self._sizes
        have = len(sizes)
        if have < len(tree):
            if have == 0:  # a tree given to the explorer: one pass, children after parents
                sizes.extend([1] * len(tree))
                for n in range(len(tree) - 1, 0, -1):
                    sizes[tree.parent(n)] += sizes[n]
            else:
                for n in range(have, len(tree)):
                    sizes.append(1)
                    p = tree.parent(n)
                    while p is not None:
                        sizes[p] += 1
                        p = tree.parent(p)
        return sizes[node]


# -- the directed strategy ----------------------------------------------------------------------


def motion(name: str, kinematics: Kinematics) -> tuple[float, float]:
    """The nominal ``(distance mm, turn rad)`` of an action, by its wheels and the robot's
    ``kinematics`` (an arc's chord length is close to its arc length at these sizes; the
    thesis' actions are straight steps or turns in place).

    >>> from pathrev.environments.robot import kinematics
    >>> [tuple(round(v, 3) for v in motion(a, kinematics())) for a in ("a5", "a6", "a7", "a8")]
    [(16.0, 0.0), (0.0, 0.604), (0.0, -0.604), (-16.0, 0.0)]
    """
    return kinematics.motion(parse_move(name))


def _wider(a: np.ndarray, n: int) -> np.ndarray:
    """``a`` lengthened to ``n`` with zeros: a view of a buffer whose capacity doubles, so that
    growing by one each run does not copy the whole array each run.

    >>> b = _wider(np.ones(2), 3)
    >>> b.tolist(), _wider(b, 4).base is b.base
    ([1.0, 1.0, 0.0], True)
    """
    base = a.base if a.base is not None else a
    if n <= len(base):
        out = base[:n]
        out[len(a) :] = 0.0
        return out
    grown = np.zeros(max(n, 2 * len(base), 64), dtype=a.dtype)
    grown[: len(a)] = a
    return grown[:n]


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


class Directed:
    """The directed strategy (see the module docstring): return to a known node, then explore.

    It keeps arrays of every node's odometry pose, depth and standing, brought up to date
    from the tree before each choice (only the nodes created or changed since), so a choice
    costs a few vectorised passes over the nodes and no Python loop over them.
    """

    name = "directed"

    first_k = 64  # the nearest open nodes the indexed choice scores first
    grow_k = 4  # and the factor by which it asks for more while the bound allows
    #: Nodes below which the discrete choice scans every pair (a few vectorised passes cost
    #: less than the index's queries there; the choice is the same either way).
    scan_below = 2048

    def __init__(
        self,
        spec,
        territorial: bool = False,
        params: DirectedParams | None = None,
        exhaustive: bool = False,
        motion: Nominal | Learned | None = None,
    ):
        self.spec = spec
        # The indexed choice (see :meth:`choose`); ``exhaustive`` keeps the reference scan.
        self.exhaustive = bool(exhaustive)
        self._nodes_index = Points(dim=3, p=math.inf)  # open nodes as (x, y, base cost)
        self._walls_index = Points()  # the known walls, by their number in ``_walls``
        self._walls_put = 0
        self.territorial = bool(territorial)
        self.params = params or spec.directed
        self.kinematics: Kinematics = spec.kinematics
        self.names = tuple(spec.actions)
        # Where each action goes (:mod:`pathrev.explorer.motion`): by the robot's wheels, or
        # learned from the tree's poses.
        self.model = motion if motion is not None else Nominal(self.kinematics)
        self.moves = self.model.table(self.names)  # (A, 3): distance, turn, bearing
        # An action of weight 0 is never tried as a novel one (the thesis walk's rule too).
        self._never = np.array([w <= 0 for w in spec.action_weights()], dtype=bool)
        self._n = 0
        self._pose = np.zeros((0, 3))
        self._depth = np.zeros(0, dtype=int)
        self._open = np.zeros(0, dtype=bool)  # may be extended
        self._penalty = np.zeros(0)
        self._tried = np.zeros((0, len(self.names)), dtype=bool)
        self._walls: list[tuple[float, float]] = []
        self._wall_nodes: set[int] = set()
        self._refusals_seen: dict[int, frozenset[str]] = {}
        self._lo = np.zeros(2)
        self._hi = np.zeros(2)
        self._dirty: set[int] = set()
        self._hazards: list[int] = []
        self._hazard_count: dict[int, int] = {}
        self._passes: dict[int, int] = {}
        self._blocked = np.zeros(0, dtype=bool)
        self._walls_array: np.ndarray | None = None
        self._full = True
        self._checked = 1  # the end points the last indexed choice checked against the walls
        self.hint = True  # size batches of work by the last choice's (speed only)

    # -- the arrays, kept up to date -----------------------------------------------------------
    def _grow(self, tree: SequenceTree) -> None:
        """Make room for the tree's new nodes (capacity doubles: a run adds one node, and
        copying every array at each run would cost the square of the session)."""
        n = len(tree)
        if n <= self._n:
            return
        if n > len(self._depth):
            size = max(n, 2 * len(self._depth), 64)

            def wider(a: np.ndarray) -> np.ndarray:
                out = np.zeros((size, *a.shape[1:]), dtype=a.dtype)
                out[: len(a)] = a
                return out

            self._pose, self._depth, self._open = map(wider, (self._pose, self._depth, self._open))
            self._penalty, self._tried, self._blocked = map(
                wider, (self._penalty, self._tried, self._blocked)
            )
        for node in range(self._n, n):
            parent = tree.parent(node)
            self._depth[node] = 0 if parent is None else self._depth[parent] + 1
            self._blocked[node] = parent is not None and self._blocked[parent]
        self._n = n

    def changed(self, nodes) -> None:
        """Mark ``nodes`` to be read again from the tree before the next choice."""
        self._dirty.update(int(n) for n in nodes)

    def passed(self, nodes) -> None:
        """Count a retracing of each of ``nodes``."""
        for n in nodes:
            self._passes[int(n)] = self._passes.get(int(n), 0) + 1

    def hazard(self, node: int) -> None:
        """Count a collision on the way back to ``node``; once there are ``hazard_limit`` of
        them and they are at least ``hazard_rate`` of the times it was retraced, close
        ``node`` and its subtree: returning through it runs into something. In territorial
        mode ("stay in the safe area") the first such collision closes it.

        Its sequence passed its local tests, but the robot does not retrace it reliably
        (odometry drift along a wall or through a gap), so extending it or anything beyond it
        would make runs collide on the way; the tree's verdicts are not changed.
        """
        node = int(node)
        count = self._hazard_count[node] = self._hazard_count.get(node, 0) + 1
        limit, rate = self.params.hazard_limit, self.params.hazard_rate
        if self.territorial and limit:
            limit, rate = 1, 0.0  # stay in the safe area: the first collision on the way closes
        if limit and count >= limit and count >= rate * self._passes.get(node, count):
            self._hazards.append(node)  # closed at the next choice

    def _refresh(self, tree: SequenceTree, refused: Refused) -> set[int]:
        """Read the nodes created or changed since the last choice into the arrays; returns
        the nodes read."""
        first = self._n
        self._grow(tree)
        todo = set(range(first, self._n)) | self._dirty
        self._dirty = set()
        for root in self._hazards:
            if not self._blocked[root]:
                stack = [root]
                while stack:  # the subtree, iteratively (trees can be deep)
                    n = stack.pop()
                    self._blocked[n] = True
                    self._open[n] = False
                    stack.extend(tree.children(n).values())
        self._hazards = []
        if self._full:  # a tree given at the start: read it whole, once
            todo, self._full = set(range(self._n)), False
        index = {a: i for i, a in enumerate(self.names)}
        poses = self._pose
        learns = self.model.learns
        for node in sorted(todo):
            attrs = tree.attrs(node)
            pose = attrs.get("pose")
            if pose is not None:
                poses[node] = pose
                if learns and node != tree.root:
                    self.model.observe(node, attrs.get("action"), poses[tree.parent(node)], pose)
            for a in tree.children(node):
                if a in index:
                    self._tried[node, index[a]] = True
            bad = attrs.get("recursive") is False or attrs.get("local") is False
            if self.territorial and attrs.get("back_path") is False:
                bad = True
            self._open[node] = (
                not bad and not self._blocked[node] and self._depth[node] < self.spec.max_depth
            )
            self._penalty[node] = (
                self.params.back_path_cost if attrs.get("back_path") is False else 0.0
            )
            if attrs.get("local") is False and node not in self._wall_nodes:
                self._wall_nodes.add(node)
                self._walls.append((float(poses[node, 0]), float(poses[node, 1])))
            seen = self._refusals_seen.get(node, frozenset())
            for a in sorted(set(refused.get(node, ())) - seen):
                if a in index:
                    self._tried[node, index[a]] = True
                if a in index or self.spec.continuous:
                    x, y, _ = self.predicted(node, a)
                    self._walls.append((x, y))
            if node in refused:
                self._refusals_seen[node] = frozenset(refused[node])
            if first == 0 and node == 0:
                self._lo = poses[0, :2].copy()
                self._hi = poses[0, :2].copy()
            else:
                self._lo = np.minimum(self._lo, poses[node, :2])
                self._hi = np.maximum(self._hi, poses[node, :2])
        return todo

    def predicted(self, node: int, name: str) -> tuple[float, float, float]:
        """Where ``name`` would take the robot from ``node``'s odometry pose (nominally)."""
        dist, turn, bearing = self.moves[self.names.index(name)]
        x, y, h = self._pose[node]
        h1 = h + turn
        return (
            float(x + dist * math.cos(h + bearing)),
            float(y + dist * math.sin(h + bearing)),
            float(h1),
        )

    def walls(self) -> np.ndarray:
        """The known wall points: end points of locally irreversible and refused actions."""
        if self._walls_array is None or len(self._walls_array) != len(self._walls):
            self._walls_array = np.array(self._walls, dtype=float).reshape(-1, 2)
        return self._walls_array

    # -- the choice ----------------------------------------------------------------------------
    def choose(self, tree: SequenceTree, refused: Refused, rng: np.random.Generator) -> Choice:
        """The run's choice (see the module docstring): the (node, action) pairs by
        ``(cost, node, action)``, the first whose end point keeps ``wall_radius`` from every
        known wall decides the node; its other pairs so kept follow, up to ``candidates``,
        among the first 64 pairs (or 8 times as many, until one keeps clear).

        Every term of the cost but the distance to the target is ``>= 0``, and an action
        ends within ``D`` (the longest of the actions' moves) of its node, so a node ``far``
        from the target costs at least ``max(0, far - D)`` plus its depth and back-path terms
        (``base``). The pairs are therefore scored nearest first through a spatial index of
        the open nodes as ``(x, y, base)`` (as in :class:`Steered`), the first pairs in
        order only as far as needed. The choice is exactly that of the exhaustive scan
        (``exhaustive=True``, kept as the reference), which scores every pair.
        """
        if not self.exhaustive:
            todo = self._refresh(tree, refused)
            self._sync_index(todo)
        else:
            self._refresh(tree, refused)
        if self.model.learns:  # the moves learned so far (the index holds nodes, not ends)
            self.moves = self.model.table(self.names)
        if not self.exhaustive and self._n >= self.scan_below:
            return self._choose_indexed(tree, refused, rng)
        p = self.params
        n = self._n
        lo, hi = self._lo - p.margin, self._hi + p.margin
        target = lo + rng.random(2) * (hi - lo)
        cost, x1, y1 = self._pair_costs(np.arange(n), target)
        walls = self.walls()
        flat = cost.ravel()
        finite = int(np.isfinite(flat).sum())
        if finite == 0:
            return Choice(tree.root)  # nothing at all is left to try
        width = len(self.names)
        top = min(finite, 64)
        while True:
            # The first ``top`` pairs by (cost, index): those below the top-th cost, and the
            # lowest indexes of those equal to it.
            if top < flat.size:
                kth = np.partition(flat, top - 1)[top - 1]
                below = np.flatnonzero(flat < kth)
                head = np.concatenate([below, np.flatnonzero(flat == kth)[: top - len(below)]])
            else:
                head = np.arange(flat.size)
            order = head[np.lexsort((head, flat[head]))]
            order = order[np.isfinite(flat[order])]
            chosen = self._clear(order, x1, y1, walls, cost)
            if chosen is not None or top >= finite:
                break
            top = min(finite, top * 8)
        if chosen is None:
            # Everything left is next to a known wall: take the best of it all the same.
            node, a = divmod(int(order[0]), width)
            return Choice(node, (self.names[a],))
        return chosen

    def _pair_costs(self, ids: np.ndarray, target) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(cost, x1, y1)``: the cost of every action at each of ``ids`` (``inf`` where the
        action may not be taken) and its predicted end point, arrays ``(len(ids), A)``; the one
        scoring of both the scan in :meth:`choose` and the indexed choice."""
        p = self.params
        pose = self._pose[ids]
        dist = self.moves[:, 0][None, :]
        turn = self.moves[:, 1][None, :]
        mid = pose[:, 2:3] + self.moves[:, 2][None, :]  # the bearing: half the turn for an arc
        x1 = pose[:, 0:1] + dist * np.cos(mid)
        y1 = pose[:, 1:2] + dist * np.sin(mid)
        h1 = pose[:, 2:3] + turn
        dx, dy = target[0] - x1, target[1] - y1
        gap = np.hypot(dx, dy)
        facing = np.abs(_wrap(np.arctan2(dy, dx) - h1))
        cost = (
            gap
            + p.turn_cost * facing * (gap > abs(self.moves[:, 0]).max())
            + p.depth_cost * self._depth[ids, None]
            + self._penalty[ids, None]
        )
        cost[~self._open[ids]] = np.inf
        cost[self._tried[ids]] = np.inf
        cost[:, self._never] = np.inf
        return cost, x1, y1

    def _pairs(self, target):
        """The (node, action) pairs in the reference's order, ``(cost, node * A + action)``,
        lazily: yields ``(cost, index, x1, y1)`` (see :meth:`choose` for the bound)."""
        reach = float(abs(self.moves[:, 0]).max())
        q = (float(target[0]), float(target[1]), -reach)
        k = self.first_k
        width = len(self.names)
        self._stamp = getattr(self, "_stamp", 0) + 1
        marks = self._marks = _wider(getattr(self, "_marks", np.zeros(0, dtype=np.int64)), self._n)
        pend = (np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0))
        while True:
            ids, r = self._nodes_index.near(q, k)
            ids = ids[self._open[ids] & (marks[ids] != self._stamp)]
            if len(ids):
                marks[ids] = self._stamp
                cost, x1, y1 = self._pair_costs(ids, target)
                flat = (ids[:, None] * width + np.arange(width)[None, :]).ravel()
                cost, x1, y1 = cost.ravel(), x1.ravel(), y1.ravel()
                keep = np.isfinite(cost)
                parts = zip(pend, (cost[keep], flat[keep], x1[keep], y1[keep]))
                pend = tuple(np.concatenate(pair) for pair in parts)
                o = np.lexsort((pend[1], pend[0]))
                pend = tuple(a[o] for a in pend)
            bound = r - reach - 1e-6 * (1.0 + r) if r < math.inf else math.inf
            m = int(np.searchsorted(pend[0], bound, side="left"))
            yield from zip(pend[0][:m].tolist(), pend[1][:m].tolist(), pend[2][:m].tolist(), pend[3][:m].tolist())
            pend = tuple(a[m:] for a in pend)
            if r == math.inf:
                return
            k *= self.grow_k

    def _sync_index(self, todo) -> None:
        """Bring the node and wall indexes up to date with the nodes just read."""
        p = self.params
        allowed = ~self._never
        ix = self._nodes_index
        ix.defer = True
        for node in sorted(todo):
            if self._open[node] and (allowed & ~self._tried[node]).any():
                base = p.depth_cost * self._depth[node] + self._penalty[node]
                ix.put(node, float(self._pose[node, 0]), float(self._pose[node, 1]), float(base))
            else:
                ix.drop(node)
        ix.settle()
        for i in range(self._walls_put, len(self._walls)):
            self._walls_index.put(i, *self._walls[i])
        self._walls_put = len(self._walls)

    def _choose_indexed(self, tree: SequenceTree, refused: Refused, rng: np.random.Generator) -> Choice:
        p = self.params
        lo, hi = self._lo - p.margin, self._hi + p.margin
        target = lo + rng.random(2) * (hi - lo)
        walls = self.walls()
        radius = self.params.wall_radius
        width = len(self.names)
        stream = self._pairs(target)
        order: list[tuple[float, int, float, float]] = []
        clear: dict[int, bool] = {}

        # How many end points to check at once: as many as the last choice checked, then 4
        # times as many (speed only: the same end points are found clear either way).
        ask = [max(self._checked, 1) if self.hint else 1]
        calls = [0]

        def free(j: int) -> bool:  # whether order[j]'s end point keeps clear of every wall
            calls[0] += 1
            self._checked = calls[0]
            if j not in clear:
                if len(walls) > 256:
                    # The end points from j on, a batch at a time through the wall index: the
                    # walls within ``radius`` of each, the same distances as one by one.
                    rows = [i for i in range(j, min(len(order), j + ask[0])) if i not in clear]
                    ask[0] = min(ask[0] * 4, 256)
                    ends = np.array([order[i][2:] for i in rows], dtype=float)
                    who, keys = self._walls_index.balls(ends, radius)
                    d = np.hypot(walls[keys, 0] - ends[who, 0], walls[keys, 1] - ends[who, 1])
                    hit = np.zeros(len(rows), dtype=bool)
                    hit[who[d < radius]] = True
                    clear.update(zip(rows, (~hit).tolist()))
                else:
                    _, _, x1, y1 = order[j]
                    clear[j] = not len(walls) or not np.hypot(walls[:, 0] - x1, walls[:, 1] - y1).min() < radius
            return clear[j]

        top, done = 64, False
        while True:
            while len(order) < top and not done:
                item = next(stream, None)
                if item is None:
                    done = True
                else:
                    order.append(item)
            if not order:
                return Choice(tree.root)  # nothing at all is left to try
            best: int | None = None
            chosen: list[str] = []
            for j in range(min(top, len(order))):
                node, a = divmod(order[j][1], width)
                if best is not None and node != best:
                    continue
                if not free(j):
                    continue
                best = node
                chosen.append(self.names[a])
                if len(chosen) >= self.params.candidates:
                    break
            if best is not None:
                return Choice(best, tuple(chosen))
            if done:
                # Everything left is next to a known wall: take the best of it all the same.
                node, a = divmod(order[0][1], width)
                return Choice(node, (self.names[a],))
            top *= 8

    def _clear(self, order, x1, y1, walls, cost) -> Choice | None:
        """The best node of ``order`` with its candidates clear of the known walls, if any."""
        width, radius = len(self.names), self.params.wall_radius
        best: int | None = None
        chosen: list[str] = []
        for k in order:
            node, a = divmod(int(k), width)
            if best is not None and node != best:
                continue
            if len(walls):
                near = np.hypot(walls[:, 0] - x1[node, a], walls[:, 1] - y1[node, a]).min()
                if near < radius:
                    continue
            best = node
            chosen.append(self.names[a])
            if len(chosen) >= self.params.candidates:
                break
        if best is None:
            return None
        return Choice(best, tuple(chosen))


class Steered(Directed):
    """The directed strategy with continuous actions: it steers (see the module docstring,
    "Continuous actions").

    Beside :class:`Directed`'s arrays it keeps each node's tried and refused wheel moves (for
    novelty under ``eps_act``), the known wall points (end points of locally irreversible
    actions and refused ones) and the contacts (end points of actions that collided while their
    local test held: the robot stalled far from where it started, so the test could not see
    the wall). A contact's node is closed: its way back is off by the travel the wall held.
    """

    def __init__(
        self,
        spec,
        territorial: bool = False,
        params: DirectedParams | None = None,
        exhaustive: bool = False,
    ):
        super().__init__(spec, territorial, params, exhaustive)
        self.space = spec.space()
        self.max_move = float(spec.max_move_mm)
        self._kids: dict[int, list[tuple[int, int]]] = {}
        self._touch: list[tuple[float, ...]] = []  # known walls: (x, y, radius, cx, cy)
        self._contacts: list[tuple[float, ...]] = []
        self._touched_nodes: set[int] = set()
        self._refused_seen: dict[int, list[str]] = {}
        self._travel = np.zeros(0)
        self._crowd = np.zeros(0)  # end points within ``spread`` of each node's
        # The indexed choice (see :meth:`choose`); ``exhaustive`` keeps the reference scan.
        self.exhaustive = bool(exhaustive)
        self._every = Points()  # every node's end point
        # The open nodes as (x, y, base cost), by the largest coordinate: see :meth:`_ordered`.
        self._opened = Points(dim=3, p=math.inf)
        self._wall_index = Points()  # the known wall points, by their number in ``_touch``
        self._contact_index = Points()  # the contacts, by their number in ``_contacts``
        self._contacts_indexed = 0
        self._walls_indexed = 0
        self._reach = 0.0  # the largest radius of a known wall point or contact
        self._took = 1  # the stream items the last indexed choice took (its first batch's size)
        # The nodes whose sensors read no wall at their end point (below ``quiet``): see
        # :meth:`_scout`.
        self._quiet = np.zeros(0)
        self._quiet_index = Points()

    def predicted(self, node: int, name: str) -> tuple[float, float, float]:
        """Where ``name`` would take the robot from ``node``'s odometry pose (along its arc)."""
        return self.kinematics.end(self._pose[node], parse_move(name))

    def _refresh(self, tree: SequenceTree, refused: Refused) -> set[int]:
        todo = super()._refresh(tree, refused)
        for node in sorted(todo):
            no = sorted(refused.get(node, ()))
            self._kids[node] = [parse_move(a).wheels for a in (*tree.children(node), *no)]
            for a in no[len(self._refused_seen.get(node, ())):]:
                self._touch.append(self._touched(self.predicted(node, a), parse_move(a)))
            self._refused_seen[node] = no
            attrs = tree.attrs(node)
            obs = attrs.get("observations") or ()
            state = obs[-1].get("end_state") if obs else None
            quiet = bool(state) and node != tree.root and max(state) < self.params.quiet
            self._quiet = _wider(self._quiet, node + 1) if len(self._quiet) <= node else self._quiet
            self._quiet[node] = quiet
            if quiet:
                self._quiet_index.put(node, float(self._pose[node, 0]), float(self._pose[node, 1]))
            else:
                self._quiet_index.drop(node)
            if node == tree.root or node in self._touched_nodes:
                continue
            contact = bool(obs) and bool(obs[-1].get("contact"))
            if attrs.get("local") is False or contact:
                self._touched_nodes.add(node)
                # A failed local test without a contact (the sensors changed, nothing was
                # touched: a narrow corridor's walls read steeply) marks the centre only.
                act = parse_move(attrs["action"]) if contact else parse_move("(0,0)")
                point = self._touched(self._pose[node], act, obs[-1].get("end_state"))
                if attrs.get("local") is False:
                    self._touch.append(point)
                else:  # a contact: closed, and a wall point a probe from nearby may test
                    self._open[node] = False
                    self._contacts.append(point)
        return todo

    def _touched(self, pose, act, state=None) -> tuple[float, float, float, float, float]:
        """The wall an action ending at ``pose`` ran into: ``(x, y, radius, cx, cy)``.

        A move that travelled (forward or backward) touched it with the front (or the back)
        of the body, one radius ahead of the centre: no centre may come within a radius plus
        ``clearance`` of that point. A turn in place (a round body touches nothing turning;
        drift did) keeps ``clearance`` from the centre. ``(cx, cy)`` is the centre.
        """
        x, y, h = (float(v) for v in pose)
        dist, _ = self.kinematics.motion(act)
        r, c = self.kinematics.radius_mm, self.params.clearance
        r = min(self.params.ahead, r)
        if abs(dist) < 1.0 or r <= 0:
            return (x, y, c, x, y)
        side = 0.0 if dist > 0 else math.pi
        if state is not None and len(state) == 4:
            # The logical sensors front, rear, left, right: the wall is where the nearest
            # reads (a swipe along a corridor's side touches it with the flank, not the front).
            side = (0.0, math.pi, math.pi / 2, -math.pi / 2)[int(np.argmax(state))]
        return (x + r * math.cos(h + side), y + r * math.sin(h + side), r + c, x, y)

    def _target(self, rng: np.random.Generator) -> np.ndarray:
        """The run's target: with probability ``frontier``, a point a move away from an open
        node drawn in inverse proportion to the square of the end points within ``spread`` of
        it (the sparse edge of what is known: a doorway's far side, the way down a corridor);
        otherwise a point drawn uniformly in the box around the end points, widened by
        ``margin``."""
        p, n = self.params, self._n
        if n > len(self._crowd):
            crowd = _wider(self._crowd, n)
            for node in range(len(self._crowd), n):
                if self.exhaustive:
                    near = np.hypot(*(self._pose[:node, :2] - self._pose[node, :2]).T) < p.spread
                    crowd[:node] += near
                    crowd[node] = 1 + near.sum()
                    continue
                ids = self._every.ball(self._pose[node, :2], p.spread)
                ids = ids[ids < node]
                ids = ids[np.hypot(*(self._pose[ids, :2] - self._pose[node, :2]).T) < p.spread]
                crowd[ids] += 1
                crowd[node] = 1 + len(ids)
            self._crowd = crowd
        u = rng.random(4)
        open_ = np.flatnonzero(self._open[:n]) if u[0] < p.frontier else ()
        if u[0] < p.frontier and len(open_):
            w = 1.0 / self._crowd[open_] ** 2
            c = np.cumsum(w)
            node = int(open_[min(int(np.searchsorted(c, u[1] * c[-1], side="right")), len(c) - 1)])
            x, y = self._pose[node, :2]
            # Outward: away from the end points around it, within 60 degrees either side.
            if self.exhaustive:
                d = self._pose[:n, :2] - self._pose[node, :2]
            else:  # the same rows, in the same order, found through the index
                ids = np.sort(self._every.ball(self._pose[node, :2], 3 * p.spread))
                d = self._pose[ids[ids < n], :2] - self._pose[node, :2]
            around = np.hypot(d[:, 0], d[:, 1]) < 3 * p.spread
            mx, my = -d[around].mean(axis=0)
            out = math.atan2(my, mx) if mx or my else 2 * math.pi * u[2]
            angle = out + (u[2] - 0.5) * (2 * math.pi / 3)
            reach = p.spread + u[3] * max(self.max_move - p.spread, 0.0)
            return np.array([x + reach * math.cos(angle), y + reach * math.sin(angle)])
        if p.resolve and len(self._contacts) and rng.random() < p.resolve:
            open_ = self._unresolved()
            if len(open_):
                c = open_[int(rng.integers(len(open_)))]
                return np.array([c[0], c[1]])
        lo, hi = self._lo - p.margin, self._hi + p.margin
        first = lo + u[1:3] * (hi - lo)
        if not p.novel_tries:
            return first
        draws = [first, *(lo + rng.random((p.novel_tries - 1, 2)) * (hi - lo))]
        for t in draws:
            if self._novel_target(t):
                return t
        # Nothing novel among the draws: the map is complete at that resolution here; refine
        # where it costs least, the draw nearest HOME.
        home = self._pose[0, :2]
        return min(draws, key=lambda t: float(np.hypot(*(t - home))))

    def _unresolved(self) -> np.ndarray:
        """The contacts no failed local test has confirmed yet: no known wall point's centre
        within ``reach`` of theirs."""
        contacts = self.contacts()
        walls = self._touch_array()
        if not len(walls):
            return contacts
        d = np.hypot(contacts[:, None, 3] - walls[None, :, 3], contacts[:, None, 4] - walls[None, :, 4])
        return contacts[~(d <= self.params.reach).any(axis=1)]

    def _novel_target(self, t: np.ndarray) -> bool:
        """Whether a target lies where nothing is known yet: inside the end points' box, further
        than ``reach`` from every end point; in the margin around it, further than the margin
        and a body from every known wall point's centre (beyond a found wall nothing is left to
        find)."""
        p, n = self.params, self._n
        inside = bool(np.all(t >= self._lo) and np.all(t <= self._hi))
        if inside:
            r = p.reach
            if self.exhaustive:
                d = np.hypot(*(self._pose[:n, :2] - t).T)
                return not bool((d <= r).any())
            # The nearest end point decides, where the index tells it without doubt;
            # otherwise every end point within ``r``, as the reference.
            ids, sure = self._every.nearest(t, r)
            d = np.hypot(*(self._pose[ids, :2] - t).T)
            if bool((d <= r).any()):
                return False
            if sure:
                return True
            ids = self._every.ball(t, r)
            ids = ids[ids < n]
            d = np.hypot(*(self._pose[ids, :2] - t).T)
            return not bool((d <= r).any())
        walls = self._touch_array()
        if not len(walls):
            return True
        r = p.margin + self.kinematics.radius_mm + p.clearance
        return not bool((np.hypot(walls[:, 3] - t[0], walls[:, 4] - t[1]) <= r).any())

    def _travel_of(self, tree: SequenceTree) -> np.ndarray:
        """Each node's sequence's travel from HOME: the centre's path, mm (turns in place count
        their wheels' travel)."""
        have = len(self._travel)
        if have < self._n:
            out = _wider(self._travel, self._n)
            k = self.kinematics.mm_per_pulse
            for node in range(max(have, 1), self._n):
                act = parse_move(tree.attrs(node)["action"])
                out[node] = out[tree.parent(node)] + (abs(act.left) + abs(act.right)) / 2 * k
            self._travel = out
        return self._travel

    def _novel(self, node: int, wheels: tuple[int, int]) -> bool:
        eps = self.space.eps
        return all(math.hypot(wheels[0] - l, wheels[1] - r) > eps for l, r in self._kids.get(node, ()))

    def _path(self, node: int, dist: float, turn: float):
        """The arc ``(dist, turn)`` from ``node`` sampled every 2 mm: ``(t, px, py)``."""
        x, y, h = self._pose[node]
        t = np.arange(2.0, dist + 1e-9, 2.0)
        if abs(turn) < 1e-12:
            px, py = x + t * math.cos(h), y + t * math.sin(h)
        else:
            rad = dist / turn
            hh = h + turn * t / dist
            px, py = x + rad * (np.sin(hh) - math.sin(h)), y - rad * (np.cos(hh) - math.cos(h))
        return t, px, py

    def _first_bad(self, node: int, px, py, points, exempt: float, upto: int) -> int:
        """The first of the samples ``px[:upto], py[:upto]`` that comes within its radius of
        one of ``points`` it approaches (nearer than from the start), ignoring the points
        whose centre lies within ``exempt`` of the start; ``upto`` if none does."""
        if not len(points) or upto <= 0:
            return upto
        x, y = self._pose[node, 0], self._pose[node, 1]
        keep = np.hypot(points[:, 3] - x, points[:, 4] - y) > exempt
        if not keep.any():
            return upto
        pts = points[keep]
        d0 = np.hypot(pts[:, 0] - x, pts[:, 1] - y)
        d = np.hypot(px[:upto, None] - pts[None, :, 0], py[:upto, None] - pts[None, :, 1])
        bad = ((d < pts[None, :, 2]) & (d < d0[None, :])).any(axis=1)
        return int(np.argmax(bad)) if bad.any() else upto

    def _clip(self, node: int, dist: float, turn: float, walls, contacts) -> float:
        """The longest part of the arc ``(dist, turn)`` from ``node`` that keeps out of the
        known walls it approaches (and of the contacts whose centre lies further than
        ``probe`` from its start): its travel in mm."""
        t, px, py = self._path(node, dist, turn)
        if not len(t):
            return dist
        stop = len(t)
        for points, exempt in ((walls, -1.0), (contacts, self.params.probe)):
            stop = min(stop, self._first_bad(node, px, py, points, exempt, len(t)))
        return dist if stop == len(t) else (float(t[stop - 1]) if stop > 0 else 0.0)

    def _scout(self, node: int, dist: float, turn: float, upto: float) -> float:
        """The longest part (at most ``upto`` mm) of the arc ``(dist, turn)`` from ``node``
        whose every sample lies within ``scout`` mm of a *quiet* end point, one whose sensors
        read no wall (all below ``quiet``): how far the move may go into space where no run
        has sensed free room (``scout`` 0: as far as it goes).

        A move's first ``scout`` mm always qualify. Of a wall further than that beyond the
        quiet end points the robot knows nothing; a move that stalls against it far from its
        start passes its local test (a contact, not a wall found), so the explorer advances
        into the unknown a short step at a time and meets a wall from near, where the test
        fails. An end point whose sensors read a wall vouches for nothing around it."""
        s = self.params.scout
        if not s or upto <= s:
            return upto
        t, px, py = self._path(node, dist, turn)
        m = (t > s) & (t <= upto + 1e-9)
        if not m.any():
            return upto
        first = int(np.argmax(m))
        qs = np.stack([px[m], py[m]], axis=1)
        n = self._n
        if self.exhaustive:
            q = np.flatnonzero(self._quiet[:n])
            d = np.hypot(qs[:, None, 0] - self._pose[None, q, 0], qs[:, None, 1] - self._pose[None, q, 1])
            ok = (d <= s).any(axis=1)
        else:
            owner, keys = self._quiet_index.balls(qs, s)
            live = keys < n
            owner, keys = owner[live], keys[live]
            near = np.hypot(qs[owner, 0] - self._pose[keys, 0], qs[owner, 1] - self._pose[keys, 1]) <= s
            ok = np.zeros(len(qs), dtype=bool)
            ok[owner[near]] = True
        if ok.all():
            return upto
        k = first + int(np.argmin(ok))  # the first sample too far from every end point
        return float(t[k - 1]) if k > 0 else 0.0

    def _stage(self, geometry, stop, points, index, exempt: float):
        """The first sample of each move (before ``stop``) that one of ``points`` (held in
        ``index`` by row) cuts, ignoring those whose centre lies within ``exempt`` of the
        start: stretches of 8, 16, 32... samples, each against the points near it."""
        if not len(points):
            return stop
        start, x, y, px, py = geometry
        reach = self._reach
        stop = stop.copy()
        lo = np.zeros(len(stop), dtype=np.int64)  # each move's samples decided so far
        size = 8
        active = np.flatnonzero(lo < stop)
        while len(active):
            a = lo[active]
            b = np.minimum(stop[active], a + size)
            mid = (a + b - 1) // 2
            span = 2.0 * np.maximum(mid - a, b - 1 - mid)  # arc length from mid to either end
            c = start[active] + mid
            who, keys = index.balls(np.stack([px[c], py[c]], axis=1), span + reach + 1.0)
            nwall = np.bincount(who, minlength=len(active))
            wstart = np.cumsum(nwall) - nwall
            pairs = (b - a) * nwall
            item = np.repeat(np.arange(len(active)), pairs)
            local = np.arange(int(pairs.sum())) - np.repeat(np.cumsum(pairs) - pairs, pairs)
            per = np.maximum(nwall[item], 1)
            i = a[item] + local // per
            w = points[keys[wstart[item] + local % per]]
            j = active[item]
            sf = start[j] + i
            d = np.hypot(px[sf] - w[:, 0], py[sf] - w[:, 1])
            d0 = np.hypot(w[:, 0] - x[j], w[:, 1] - y[j])
            bad = (d < w[:, 2]) & (d < d0)
            if exempt >= 0:
                bad &= np.hypot(w[:, 3] - x[j], w[:, 4] - y[j]) > exempt
            first = b.copy()
            np.minimum.at(first, item[bad], i[bad])
            stop[active] = np.where(first < b, first, stop[active])
            lo[active] = b
            active = active[lo[active] < stop[active]]
            size *= 2
        return stop

    def _clip_many(self, nodes, dists, turns, walls, contacts) -> list[float]:
        """:meth:`_clip` of several moves at once, through the wall index: the same travels.

        The walls are asked for in growing discs around each start: a wall ``rho`` or more
        from the start lies further than its radius from every sample less than
        ``rho - reach`` along the arc (``reach``: the largest wall radius), so the first
        sample that such a disc's walls cut is the first that any wall cuts, if it lies
        within that length; otherwise that move's disc doubles. A move into a crowd of walls
        is decided by the few nearest, a clear one by those within its reach, as before; the
        samples and distances are those :meth:`_clip` computes, element by element.
        """
        m = len(nodes)
        if not m:
            return []
        nodes = np.asarray(nodes, dtype=np.int64)
        dist = np.asarray(dists, dtype=float)
        turn = np.asarray(turns, dtype=float)
        count = np.array([max(0, math.ceil((d + 1e-9 - 2.0) / 2.0)) for d in dists], dtype=np.int64)
        start = np.concatenate([[0], np.cumsum(count)[:-1]])
        owner = np.repeat(np.arange(m), count)
        t = 2.0 + 2.0 * (np.arange(int(count.sum())) - start[owner])  # arange(2, d, 2) per move
        pose = self._pose[nodes]
        x, y, h = pose[:, 0], pose[:, 1], pose[:, 2]
        cos_h = np.array([math.cos(v) for v in h.tolist()])
        sin_h = np.array([math.sin(v) for v in h.tolist()])
        straight = np.array([abs(v) < 1e-12 for v in turns])
        px, py = np.empty_like(t), np.empty_like(t)
        line = straight[owner]
        o = owner[line]
        px[line], py[line] = x[o] + t[line] * cos_h[o], y[o] + t[line] * sin_h[o]
        arc = ~line
        if arc.any():
            o = owner[arc]
            rad = np.array([d / v if abs(v) >= 1e-12 else 0.0 for d, v in zip(dists, turns)])[o]
            hh = h[o] + turn[o] * t[arc] / dist[o]
            px[arc] = x[o] + rad * (np.sin(hh) - sin_h[o])
            py[arc] = y[o] - rad * (np.cos(hh) - cos_h[o])
        stop = count.copy()
        geometry = (start, x, y, px, py)
        stop = self._stage(geometry, stop, contacts, self._contact_index, self.params.probe)
        stop = self._stage(geometry, stop, walls, self._wall_index, -1.0)
        out = []
        for j in range(m):
            k = int(stop[j])
            d = float(dists[j])
            out.append(d if k == count[j] else (float(t[start[j] + k - 1]) if k > 0 else 0.0))
        return out

    def choose(self, tree: SequenceTree, refused: Refused, rng: np.random.Generator) -> Choice:
        """The run's choice: the best open node's steered move (see the module docstring).

        Every cost term but the distance from the move's end to the target is ``>= 0``
        (:class:`~pathrev.scenarios.explore.DirectedParams` refuses negative ones), and a
        move's end lies within ``max_move_mm`` of its node, so a node's distance to the target
        plus its own terms (depth, travel, back path: ``base``), less ``max_move_mm``, bounds
        its cost from below. The nodes are therefore scored nearest first, through a spatial
        index of the open nodes as points ``(x, y, base)`` (:meth:`_ordered`), and only until
        that bound passes the candidates still wanted; the walls a move is checked against are
        those an index finds within its reach. The choice is exactly that of the exhaustive
        scan (``exhaustive=True``, kept as the reference), which scores every open node.
        """
        if self.exhaustive:
            return self._choose_reference(tree, refused, rng)
        return self._choose_indexed(tree, refused, rng)

    def _score(self, nodes, target, travel):
        """The steered move of each of ``nodes`` towards ``target`` and its cost:
        ``(cost, ahead, dist, theta, length, bearing, base)``, arrays over ``nodes``."""
        p = self.params
        pose = self._pose[nodes]
        dx, dy = target[0] - pose[:, 0], target[1] - pose[:, 1]
        far = np.hypot(dx, dy)
        bearing = _wrap(np.arctan2(dy, dx) - pose[:, 2])
        ahead = np.abs(bearing) <= math.radians(p.arc_deg)
        # The arc tangent to the heading through the target turns twice the bearing.
        theta = 2 * bearing
        half = np.where(np.abs(theta) < 1e-9, 1.0, np.sin(theta / 2) / np.where(theta == 0, 1, theta / 2))
        length = far / half
        dist = np.minimum(length, self.max_move)
        base = p.depth_cost * self._depth[nodes] + self._penalty[nodes] + p.travel_cost * travel[nodes]
        cost = np.where(ahead, self._gap(pose, dist, theta * dist / np.maximum(length, 1e-9), target), far)
        cost = cost + base
        return cost, ahead, dist, theta, length, bearing, base

    def _sync(self, todo, travel) -> None:
        """Bring the indexes up to date with the nodes just read and the walls found."""
        p = self.params
        self._every.defer = self._opened.defer = True
        for node in sorted(todo):
            x, y = float(self._pose[node, 0]), float(self._pose[node, 1])
            self._every.put(node, x, y)
            if self._open[node]:
                base = p.depth_cost * self._depth[node] + self._penalty[node] + p.travel_cost * travel[node]
                self._opened.put(node, x, y, float(base))
            else:
                self._opened.drop(node)
        self._every.settle()
        self._opened.settle()
        for i in range(self._walls_indexed, len(self._touch)):
            w = self._touch[i]
            self._wall_index.put(i, w[0], w[1])
            self._reach = max(self._reach, float(w[2]))
        self._walls_indexed = len(self._touch)
        for i in range(self._contacts_indexed, len(self._contacts)):
            c = self._contacts[i]
            self._contact_index.put(i, c[0], c[1])
            self._reach = max(self._reach, float(c[2]))
        self._contacts_indexed = len(self._contacts)

    def _ordered(self, target, travel):
        """The open nodes as the reference orders them, by ``(cost, node)``, lazily:
        yields ``(cost, node, dist, turn)``.

        A move's end lies within ``max_move_mm`` (``M``) of its node, and every term of the
        cost but the distance to the target is ``>= 0``, so a node ``far`` from the target
        costs at least ``max(0, far - M) + base``. The index holds each open node as
        ``(x, y, base)`` and is asked for the nearest to ``(target, -M)`` by the largest
        coordinate difference: a node it did not return, at ``r`` or beyond, lies ``r`` or
        more from the target along ``x`` or ``y`` (so ``far >= r``), or has ``base + M >= r``;
        either way it costs at least ``r - M``, and every node cheaper than that has been
        scored. (Within a move of the target, where many nodes reach it exactly, this metric
        returns them by their base cost, cheapest first; a Euclidean ball would return all of
        them.)
        """
        q = (float(target[0]), float(target[1]), -self.max_move)
        # A choice that took many asks for many at once (``hint``; the same nodes either way).
        k = max(self.first_k, 4 * self._took) if self.hint else self.first_k
        self._stamp = getattr(self, "_stamp", 0) + 1
        marks = self._marks = _wider(getattr(self, "_marks", np.zeros(0, dtype=np.int64)), self._n)
        pend = (np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0))
        while True:
            ids, r = self._opened.near(q, k)
            ids = ids[self._open[ids] & (marks[ids] != self._stamp)]
            if len(ids):
                marks[ids] = self._stamp
                cost, ahead, dist, theta, length, bearing, _ = self._score(ids, target, travel)
                turn = np.where(ahead, theta * dist / np.maximum(length, 1e-9), bearing)
                d = np.where(ahead, dist, 0.0)
                keep = np.isfinite(cost)
                parts = zip(pend, (cost[keep], ids[keep], d[keep], turn[keep]))
                pend = tuple(np.concatenate(pair) for pair in parts)
                o = np.lexsort((pend[1], pend[0]))
                pend = tuple(a[o] for a in pend)
            bound = r - self.max_move - 1e-6 * (1.0 + r) if r < math.inf else math.inf
            m = int(np.searchsorted(pend[0], bound, side="left"))
            yield from zip(pend[0][:m].tolist(), pend[1][:m].tolist(), pend[2][:m].tolist(), pend[3][:m].tolist())
            pend = tuple(a[m:] for a in pend)
            if r == math.inf:
                return
            k *= self.grow_k

    def _touch_array(self) -> np.ndarray:
        """The known wall points as an array (rows appended as walls are found)."""
        have = getattr(self, "_touch_rows", None)
        if have is None or len(have) != len(self._touch):
            rows = np.array(self._touch[len(have) if have is not None else 0 :], dtype=float)
            rows = rows.reshape(-1, 5)
            self._touch_rows = rows if have is None else np.concatenate([have, rows])
        return self._touch_rows

    def _choose_indexed(self, tree: SequenceTree, refused: Refused, rng: np.random.Generator) -> Choice:
        import heapq
        from collections import deque
        from itertools import islice

        todo = self._refresh(tree, refused)
        travel = self._travel_of(tree)
        self._sync(todo, travel)
        p, kin = self.params, self.kinematics
        target = self._target(rng)
        walls = self._touch_array()
        contacts = self.contacts()
        stream = self._ordered(target, travel)
        heap: list[tuple[float, float, int, float, float]] = []  # cost, first cost, node, dist, turn
        # The nodes the stream yields, in its order, each with what the loop below asks of it
        # (its move, whether that is novel, its clipped travel and cost), worked out for a
        # few at a time: as many as the last choice took, then 4, 16, 32 (a move into a crowd
        # of walls is often cut; where walls cut most moves a choice takes dozens, and one
        # batch clips them at about the cost of one). What is clipped and not taken costs time
        # only, never changes the choice.
        ahead: deque = deque()
        pulled, batch, taken = 0, min(max(self._took, 1), 256) if self.hint else 1, 0
        head = None
        clipped: set[int] = set()
        fallback = None
        while True:
            if head is None and not ahead and pulled < 256:
                items = list(islice(stream, min(batch, 256 - pulled)))
                pulled = pulled + len(items) if items else 256
                batch = min(max(batch * 4, 4), 32)
                ahead.extend(zip(items, self._prepare(items, walls, contacts, target, travel)))
            if head is None and ahead:
                head = ahead.popleft()
            if head is not None and (not heap or (head[0][0], head[0][0], head[0][1]) < heap[0][:3]):
                (c, node, d, turn), (name, ok, short, cost, t) = head
                head = None
                taken += 1
                self._took = taken
                if not ok:
                    continue
                if fallback is None:
                    fallback = (node, name)
                if d > 0:
                    clipped.add(node)
                    if short < d:
                        if short >= p.clearance:
                            heapq.heappush(heap, (cost, c, node, short, t))
                        continue
                return Choice(node, (name,))
            if not heap:
                break
            c, first, node, d, turn = heapq.heappop(heap)
            act = kin.wheels(d, turn)
            if act.left == act.right == 0 or not self._novel(node, act.wheels):
                continue
            if fallback is None:
                fallback = (node, act.name)
            return Choice(node, (act.name,))
        if fallback is None:
            return Choice(tree.root)
        # Every way on keeps too close to a known wall: the best of them all the same.
        return Choice(fallback[0], (fallback[1],))

    def _prepare(self, items, walls, contacts, target, travel) -> list[tuple]:
        """For stream items ``(cost, node, dist, turn)``: ``(name, ok, short, cost, turn)``,
        the move's name, whether it moves and is novel, the travel :meth:`_clip` leaves it
        and, where that cuts it, its cost and turn cut to that travel."""
        kin = self.kinematics
        out, clip = [], []
        if not items:
            return out
        # ``kin.wheels`` of every item at once: the same operations, element by element, and
        # ``rint`` rounds halves to even as ``round`` does.
        d_all = np.array([it[2] for it in items], dtype=float)
        half = np.array([it[3] for it in items], dtype=float) * kin.wheel_base_mm / 2
        lefts = np.rint((d_all - half) / kin.mm_per_pulse).astype(np.int64).tolist()
        rights = np.rint((d_all + half) / kin.mm_per_pulse).astype(np.int64).tolist()
        for j, ((_, node, d, _), left, right) in enumerate(zip(items, lefts, rights)):
            ok = not (left == right == 0) and self._novel(node, (left, right))
            out.append([move_name(left, right), ok, d, None, None])
            if ok and d > 0:
                clip.append(j)
        if not clip:
            return out
        nodes = [items[j][1] for j in clip]
        if len(clip) == 1 and len(walls) + len(contacts) <= 256:  # one move, few walls: as the reference
            shorts = [self._clip(n, items[j][2], items[j][3], walls, contacts) for j, n in zip(clip, nodes)]
        else:
            shorts = self._clip_many(nodes, [items[j][2] for j in clip], [items[j][3] for j in clip], walls, contacts)
        if self.params.scout:
            shorts = [self._scout(n, items[j][2], items[j][3], s) for j, n, s in zip(clip, nodes, shorts)]
        cut = [(j, n, s) for j, n, s in zip(clip, nodes, shorts) if s < items[j][2]]
        for j, s in zip(clip, shorts):
            out[j][2] = s
        keep = [(j, n, s) for j, n, s in cut if s >= self.params.clearance]
        if keep:
            idx = np.array([n for _, n, _ in keep], dtype=np.int64)
            short = np.array([s for _, _, s in keep])
            turn = np.array([items[j][3] * s / items[j][2] for j, _, s in keep])
            gap = self._gap(self._pose[idx], short, turn, target)
            p = self.params
            base = p.depth_cost * self._depth[idx] + self._penalty[idx] + p.travel_cost * travel[idx]
            for (j, _, _), g, b, tt in zip(keep, (gap + base).tolist(), base.tolist(), turn.tolist()):
                out[j][3], out[j][4] = g, tt
        return out

    def _choose_reference(self, tree: SequenceTree, refused: Refused, rng: np.random.Generator) -> Choice:
        """The exhaustive choice: every open node scored (the reference of the indexed one)."""
        import heapq

        self._refresh(tree, refused)
        p, kin = self.params, self.kinematics
        n = self._n
        pose = self._pose[:n]
        target = self._target(rng)
        dx, dy = target[0] - pose[:, 0], target[1] - pose[:, 1]
        far = np.hypot(dx, dy)
        bearing = _wrap(np.arctan2(dy, dx) - pose[:, 2])
        ahead = np.abs(bearing) <= math.radians(p.arc_deg)
        # The arc tangent to the heading through the target turns twice the bearing.
        theta = 2 * bearing
        half = np.where(np.abs(theta) < 1e-9, 1.0, np.sin(theta / 2) / np.where(theta == 0, 1, theta / 2))
        length = far / half
        dist = np.minimum(length, self.max_move)
        travel = self._travel_of(tree)
        base = p.depth_cost * self._depth[:n] + self._penalty[:n] + p.travel_cost * travel
        cost = np.where(ahead, self._gap(pose, dist, theta * dist / np.maximum(length, 1e-9), target), far)
        cost = cost + base
        cost[~self._open[:n]] = np.inf
        order = np.argsort(cost, kind="stable")
        order = order[np.isfinite(cost[order])]
        walls = np.array(self._touch, dtype=float).reshape(-1, 5)
        contacts = self.contacts()
        heap: list[tuple[float, int, int, float, float]] = []  # cost, rank, node, dist, turn
        for rank, node in enumerate(order[:256].tolist()):
            if ahead[node]:
                d = float(dist[node])
                item = (float(cost[node]), rank, node, d, float(theta[node] * d / max(length[node], 1e-9)))
            else:
                item = (float(cost[node]), rank, node, 0.0, float(bearing[node]))
            heap.append(item)
        heapq.heapify(heap)
        clipped: set[int] = set()
        fallback = None
        while heap:
            c, rank, node, d, turn = heapq.heappop(heap)
            act = kin.wheels(d, turn)
            if act.left == act.right == 0 or not self._novel(node, act.wheels):
                continue
            if fallback is None:
                fallback = (node, act.name)
            if d > 0 and node not in clipped:
                clipped.add(node)
                short = self._scout(node, d, turn, self._clip(node, d, turn, walls, contacts))
                if short < d:
                    if short < p.clearance:
                        continue
                    t = turn * short / d
                    gap = float(self._gap(pose[node : node + 1], np.array([short]), np.array([t]), target)[0])
                    heapq.heappush(heap, (gap + float(base[node]), rank, node, short, t))
                    continue
            return Choice(node, (act.name,))
        if fallback is None:
            return Choice(tree.root)
        # Every way on keeps too close to a known wall: the best of them all the same.
        return Choice(fallback[0], (fallback[1],))

    def _gap(self, pose: np.ndarray, dist: np.ndarray, turn: np.ndarray, target) -> np.ndarray:
        """The distance from the end of each arc ``(dist, turn)`` from ``pose`` to ``target``."""
        small = np.abs(turn) < 1e-9
        chord = np.where(small, dist, 2 * dist / np.where(small, 1.0, turn) * np.sin(turn / 2))
        mid = pose[:, 2] + turn / 2
        x1, y1 = pose[:, 0] + chord * np.cos(mid), pose[:, 1] + chord * np.sin(mid)
        return np.hypot(target[0] - x1, target[1] - y1)

    def contacts(self) -> np.ndarray:
        """The contacts: end points of actions that collided while their local test held."""
        return np.array(self._contacts, dtype=float).reshape(-1, 5)


def build(
    spec,
    territorial: bool | None = None,
    exhaustive: bool = False,
    motion: Nominal | Learned | None = None,
) -> Strategy:
    """The strategy ``spec.strategy`` names, for ``spec`` (an ``ExploreSpec``); with
    ``exhaustive`` the directed strategy scores every open node (the reference of its indexed
    choice, which makes the same choices). ``motion`` is the discrete directed strategy's
    motion model (default: by ``spec.kinematics``; :mod:`pathrev.explorer.motion`).

    >>> from pathrev.scenarios.explore import ExploreSpec
    >>> build(ExploreSpec(strategy="thesis")).name
    'thesis'
    """
    territorial = spec.territorial if territorial is None else bool(territorial)
    if spec.strategy == "thesis":
        return ThesisWalk(spec, territorial)
    if spec.strategy == "directed":
        if spec.continuous:
            return Steered(spec, territorial, exhaustive=exhaustive)
        return Directed(spec, territorial, exhaustive=exhaustive, motion=motion)
    raise ValueError(f"unknown strategy {spec.strategy!r} (known: {', '.join(STRATEGIES)})")
