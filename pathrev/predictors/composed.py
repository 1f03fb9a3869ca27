"""IRR, REW, REW2, RL, RL2 and IRR-strong as one predictor composed along three axes.

The thesis implements all its learning predictors with one class and different "calculators"
(§4.6.1), and calls IRR "RL with reversibility as a reward signal" (§4.3). The axes:

============  ==============================  ==========================  ==================
predictor     state representation            feedback                    learns
============  ==============================  ==========================  ==================
IRR           continuous, nearest experiences reversibility (``d_rev``)   per reversibility
REW           continuous, nearest experiences reward                      per reversibility
REW2          continuous, nearest experiences reward                      every step
RL            discrete regions                reward                      every step
RL2           discrete regions                reversibility               per reversibility
IRR-strong    as IRR, with the strong-holding test of §3.6 (``d_move``)
============  ==============================  ==========================  ==================

Feedback — what one experience is worth:

- *reversibility* (:class:`Reversibility`): an experienced reversibility ``(s0, a0, s1, a1,
  s2)`` gives one experience, for the forward action ``a0`` from ``s0``, valued ``d_rev(s0,
  s2)`` (the counter-action is not credited: IRR and RL2 get the same information, §5.1,
  which leaves RL2's table sparse — a region-action pair is learned only where the Actor's
  random action started). The verdicts are :mod:`pathrev.theory.reversibility`'s, on the
  experience as a :class:`~pathrev.theory.reversibility.Reversibility`: with ``strong``, a
  reversibility that :func:`~pathrev.theory.reversibility.holds` but not
  :func:`~pathrev.theory.reversibility.holds_strongly` (nothing moved: a jam — the sensors'
  ``d_move`` test of §3.6 fails, and, the theory's documented extension, neither action's
  wheels achieved ``move_fraction`` of their command, see
  :func:`~pathrev.theory.reversibility.wheels_moved`) is valued ``inf``, i.e. irreversible.
  A joined value ``v`` predicts success when ``v <= eps_rev`` (the threshold of §4.2.2 step
  4 is ``eps_rev``, not the ``eps_orig`` the text prints: docs/design.md R2) and ``v`` is finite; its
  continuous verdict (§3.5, :func:`~pathrev.theory.metrics.continuous_verdict`) is what
  :meth:`Composed.verdict` answers, and what the Brier score scores.
- *reward* (:class:`Reward`): each transition gives an experience for its own action from its
  own ``before`` state, valued by RL's reward (:func:`reward`). A joined value predicts
  success when it is ``> 0``.

Learning — when experiences are taken: *per reversibility* (IRR, REW, RL2: when a
``"counter"`` transition completes the pending ``"action"`` one, see
:class:`~pathrev.predictors.base.Pairing`; reward feedback then takes both transitions'
triplets, the action's and the counter's) or *every step* (REW2, RL: every transition,
explore moves included) — who learns when as in §5.1. Reversibility feedback exists only per
reversibility.

State representation — how experiences answer a query:

- *continuous* (:class:`NearestExperiences`): per action, the experiences with ``d_orig(S,
  s0) <= eps_orig`` are selected (``select``: the ``k`` nearest, all, or the ``k`` most
  recent; optionally only their largest ``cluster``) and their values joined (``join``:
  percentile, mean, median) into ``v_prediction``. None within ``eps_orig``: unknown.
- *regions* (:class:`Regions`): RL's table. Each component is cut into ``regions`` equal
  intervals of ``[0, sensor_max]`` (6⁴ = 1296 regions in 2D, 6² = 36 in 1D); experiences
  accumulate ``Q(region, action) <- alpha * r + Q(region, action)`` — the thesis' accumulating
  update, not a temporal-difference one. ``Q > 0`` predicts success, ``Q < 0`` a collision,
  ``Q = 0`` is unknown. With reversibility feedback ``r`` is the continuous verdict
  ``(eps_rev - d) / (eps_rev + d)`` in ``[-1, 1]`` of §3.5 (``-1`` for an infinite value), a
  decision of ours: RL2 weighs a clear reversal more than a marginal one, as RL's reward does.

Actions — which experiences answer a query about the action ``a`` (the pentuple's fourth
test, docs/design.md "Actions"): with discrete actions (``space`` ``None`` or a
:class:`~pathrev.theory.actions.Discrete` space), the experiences of ``a`` itself, filed by
name — the thesis, unchanged. With continuous actions (a
:class:`~pathrev.theory.actions.WheelMoves` space), the experiences of every move ``a'`` with
``d_act(a, a') <= eps_act``:

- *continuous* states file each experience in the memory of its move's cell of an
  :class:`~pathrev.predictors.grid.ActionGrid` (square cells of side ``eps_act`` over the
  wheel plane; ``eps_act = 0``: one memory per move, ``inf``: one memory). A query asks the
  memories of the at most 3 × 3 cells the ball around ``a`` touches for their nearest (or
  most recent, or all) experiences within ``eps_orig``, keeps those with ``d_act <=
  eps_act`` — asking a memory for more when too few pass — and merges them by distance, the
  newer first, as one memory of all experiences would answer. ``memory = "linear"`` is the
  reference: one scan of every experience, filtered by ``d_act``; both select the same
  experiences.
- *regions*: ``Q(region, a)`` is the sum, in the order learned, of the updates ``alpha * r``
  of the region's experiences whose action lies within ``eps_act`` of ``a`` (filed by
  region, then by the same grid). With ``eps_act = 0`` it is the thesis' table of each move;
  a move drawn at random is rarely drawn again, so it is ``eps_act`` that lets RL and RL2
  learn anything.

Unknown situations are answered by ``on_unknown``: ``None`` (abstain) or a coin from the
predictor's own generator.

A stream where ``a1`` collides near the wall (front > 500) and succeeds elsewhere:

>>> from pathrev.predictors.base import Transition
>>> from pathrev.predictors.params import PredictorParams
>>> irr = compose("IRR", PredictorParams(), seed=0, representation="continuous",
...               feedback="reversibility", learns="reversibility")
>>> irr.predict((700, 0, 0, 0), "a1") is None  # nothing known yet: abstain
True
>>> def cycle(front, hit):
...     back = front + 300 if not hit else front + 150
...     end = front if not hit else front + 120  # the wall was pushed: no way back
...     irr.observe(Transition("action", (front, 0, 0, 0), "a1", (back, 0, 0, 0),
...                            (300, 300), (150, 150) if hit else (300, 300), hit))
...     irr.observe(Transition("counter", (back, 0, 0, 0), "a4", (end, 0, 0, 0),
...                            (-300, -300), (-300, -300), False))
>>> for f in (100, 200, 600, 650, 150, 700):
...     cycle(f, f > 500)
>>> irr.predict((680, 0, 0, 0), "a1"), irr.predict((120, 0, 0, 0), "a1")
(False, True)
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

from pathrev.predictors.base import (
    Experienced,
    Pairing,
    State,
    Transition,
    action_name,
    generator,
)
from pathrev.predictors.grid import ActionGrid
from pathrev.predictors.memory import memory as _memory
from pathrev.predictors.params import PredictorParams
from pathrev.theory import reversibility as theory
from pathrev.theory.actions import Action, Same, WheelDistance, parse_move
from pathrev.theory.metrics import continuous_verdict, distance, within

REPRESENTATIONS: tuple[str, ...] = ("continuous", "regions")
FEEDBACKS: tuple[str, ...] = ("reversibility", "reward")
LEARNS: tuple[str, ...] = ("reversibility", "step")

#: One experience: (state, action, value).
Experience = tuple[State, Action, float]


def reward(transition: Transition) -> float:
    """RL's reward for one transition (§4.2.1, signs as docs/design.md R4 reads them).

    A success earns ``(|w_L| + |w_R| - e_L - e_R) / 100`` — more for a longer move, less for
    a sloppier one; a collision costs ``(e_L + e_R) / 100``, so ``Q > 0`` predicts success.
    ``w`` are the commanded pulses, ``e`` the position errors. A collision with no position
    error earns 0: it carries no information for this signal. Decided for a robot without
    wheel counters (``commanded`` is ``None``): a success earns 1 and a collision -1.

    >>> t = Transition("action", (0, 0), "a1", (0, 0), (300, 300), (280, 300), False)
    >>> reward(t)
    5.8
    >>> reward(Transition("action", (0, 0), "a1", (0, 0), (300, 300), (100, 120), True))
    -3.8
    >>> from pathrev.theory.actions import Action
    >>> reward(Transition("action", (0,), Action("up"), (1,), None, None, False))
    1.0
    """
    if transition.commanded is None:
        return -1.0 if transition.collided else 1.0
    e_l, e_r = transition.error
    if transition.collided:
        return -(e_l + e_r) / 100
    w_l, w_r = transition.commanded
    return (abs(w_l) + abs(w_r) - e_l - e_r) / 100


# -- feedback -----------------------------------------------------------------------------


class Reversibility:
    """Reversibility feedback: ``d_rev(s0, s2)`` of each experienced reversibility."""

    name = "reversibility"
    #: Larger values are worse (used to break ties between clusters pessimistically).
    worse_high = True

    def __init__(self, params: PredictorParams, strong: bool = False, space=None):
        self.eps_rev = params.eps_rev
        self.strong = strong
        self.move_fraction = params.move_fraction
        #: The theory's criteria (``eps_orig`` is the memory's search radius and ``d_act``,
        #: ``eps_act`` the action index's, not used here; they are recorded for the reader).
        continuous = _continuous(space)
        self.criteria = theory.Criteria(
            d_rev=distance(params.d_rev, params.components),
            eps_rev=params.eps_rev,
            d_move=distance(params.move_metric, params.components),
            eps_move=params.move_threshold,
            d_act=WheelDistance() if continuous else Same(),
            eps_act=space.eps if continuous else 0.0,
        )
        self.gap = params.eps_rev if params.cluster_gap is None else params.cluster_gap

    @staticmethod
    def record(r: Experienced) -> theory.Reversibility:
        """The experience as the theory's pentuple ``(s0, a0, s1, a1, s2)``."""
        return theory.Reversibility(r.s0, r.a0, r.s1, r.a1, r.s2)

    def wheels(self, r: Experienced) -> bool:
        """Whether either action's wheels made ``move_fraction`` of their command."""
        f = self.move_fraction
        if r.forward.commanded is None or r.reverse.commanded is None:
            return False  # no wheel counters: the wheel test says no, as when it is off
        return theory.wheels_moved(
            r.forward.commanded, r.forward.achieved, f
        ) or theory.wheels_moved(r.reverse.commanded, r.reverse.achieved, f)

    def value(self, r: Experienced) -> float:
        """``d_rev(s0, s2)``; ``inf`` for a weak hold when ``strong`` (§3.6)."""
        rev = self.record(r)
        v = theory.rev_distance(rev, self.criteria)
        if (
            self.strong
            and within(v, self.eps_rev)
            and not theory.holds_strongly(rev, self.criteria, self.wheels(r))
        ):
            return math.inf
        return v

    def from_step(self, t: Transition) -> list[Experience]:  # pragma: no cover - guarded
        raise ValueError("reversibility feedback can only learn per reversibility")

    def from_reversibility(self, r: Experienced) -> list[Experience]:
        return [(r.s0, r.a0, self.value(r))]

    def success(self, v: float) -> bool:
        return within(v, self.eps_rev) and not math.isinf(v)

    def signed(self, v: float) -> float:
        """The value as a reward in ``[-1, 1]`` for the regions: the continuous verdict."""
        if math.isinf(v):
            return -1.0
        return continuous_verdict(v, self.eps_rev)

    def verdict(self, v: float) -> float:
        """The continuous verdict (§3.5) of a joined value: :meth:`signed`."""
        return self.signed(v)


class Reward:
    """Reward feedback: RL's :func:`reward` of each transition."""

    name = "reward"
    worse_high = False

    def __init__(self, params: PredictorParams):
        self.gap = 1.0 if params.cluster_gap is None else params.cluster_gap

    def from_step(self, t: Transition) -> list[Experience]:
        return [(t.before, t.action, reward(t))]

    def from_reversibility(self, r: Experienced) -> list[Experience]:
        return [
            (r.forward.before, r.a0, reward(r.forward)),
            (r.reverse.before, r.a1, reward(r.reverse)),
        ]

    def success(self, v: float) -> bool:
        return v > 0

    def signed(self, v: float) -> float:
        return v

    def verdict(self, v: float) -> float | None:
        """Rewards have no continuous verdict of reversibility."""
        return None


# -- joining ------------------------------------------------------------------------------


def percentile(values: Sequence[float], q: float) -> float:
    """The ``q``-th percentile of sorted ``values`` by linear interpolation (numpy's default).

    Infinite values are allowed: interpolating toward ``inf`` gives ``inf``, an exact rank
    gives its value.

    >>> percentile([1.0, 2.0, 4.0, 8.0], 50), percentile([1.0, 2.0], 0), percentile([1.0], 70)
    (3.0, 1.0, 1.0)
    >>> percentile([0.0, 5.0, math.inf], 50), percentile([0.0, 5.0, math.inf], 60)
    (5.0, inf)
    """
    h = (len(values) - 1) * q / 100
    lo = math.floor(h)
    frac = h - lo
    a = values[lo]
    if frac == 0:
        return a
    b = values[lo + 1]
    if a == b:
        return a
    if math.isinf(b):
        return b
    return a + frac * (b - a)


def largest_cluster(values: Sequence[float], gap: float, worse_high: bool) -> list[float]:
    """The largest group of sorted ``values`` split where neighbours differ by more than ``gap``.

    Ties between groups go to the worse one (the higher for distances, the lower for
    rewards): when the evidence is split evenly, expect the worse.

    >>> largest_cluster([0.0, 1.0, 50.0, 52.0, 53.0], 10, True)
    [50.0, 52.0, 53.0]
    >>> largest_cluster([0.0, 1.0, 50.0, 52.0], 10, True), largest_cluster([-6.0, 6.0], 1, False)
    ([50.0, 52.0], [-6.0])
    """
    groups: list[list[float]] = [[values[0]]]
    for prev, v in itertools.pairwise(values):
        if v - prev > gap or (math.isinf(v) and not math.isinf(prev)):
            groups.append([v])
        else:
            groups[-1].append(v)
    if worse_high:
        return max(reversed(groups), key=len)
    return max(groups, key=len)


# -- state representations ----------------------------------------------------------------


def _continuous(space) -> bool:
    """Whether ``space`` is a continuous family (its actions are matched by ``d_act``)."""
    return space is not None and bool(space.continuous)


def _answer_order(hits: list) -> list:
    """Hits ``(distance, n, item)`` sorted as a memory answers: by distance, newer first."""
    return sorted(hits, key=lambda h: (h[0], -h[1]))


class NearestExperiences:
    """Continuous states: the experiences of the queried action, searched by ``d_orig``.

    Discrete actions (``space`` ``None`` or discrete): one memory per action name, as in the
    thesis. Continuous actions: the experiences of every move whose ``d_act`` to the queried
    move is at most ``eps_act``; see the module docstring for the index.
    """

    name = "continuous"

    def __init__(self, params: PredictorParams, feedback, space=None):
        self.params = params
        self.feedback = feedback
        self._memories: dict = {}
        self._select = params.select
        self._k = params.k
        self._radius = params.eps_orig
        self._join = params.join
        self._pct = params.join_percentile
        self._cluster = params.cluster
        self.space = space if _continuous(space) else None
        self._count = 0  # experiences learned: the global insertion order of a continuous memory
        self._grid = None
        self._all = None
        if self.space is not None:
            p = params
            if p.memory == "linear":
                self._all = _memory("linear", p.d_orig, p.components)
            else:
                self._grid = ActionGrid(
                    self.space.eps, lambda: _memory(p.memory, p.d_orig, p.components)
                )

    def learn(self, state: State, act: Action | str, value: float) -> None:
        if self.space is not None:
            item = (self._count, act, value)
            self._count += 1
            mem = self._all if self._grid is None else self._grid.bucket(act)
            mem.add(state, item)
            return
        name = action_name(act)
        mem = self._memories.get(name)
        if mem is None:
            p = self.params
            mem = self._memories[name] = _memory(p.memory, p.d_orig, p.components)
        mem.add(state, value)

    def hits(self, state: State, act: Action | str) -> list:
        """The selected experiences as hits ``(distance, n, value)`` in answer order.

        ``n`` is the insertion index among the experiences of the action's memory (discrete
        actions) or among all experiences (continuous actions).
        """
        if self.space is not None:
            return self._hits_continuous(state, act)
        mem = self._memories.get(action_name(act))
        if mem is None:
            return []
        if self._select == "nearest":
            return mem.nearest(state, self._k, self._radius)
        if self._select == "within":
            return mem.within(state, self._radius)
        return mem.recent(state, self._k, self._radius)

    def _hits_continuous(self, state: State, act: Action) -> list:
        space, k, radius, select = self.space, self._k, self._radius, self._select
        eps, dist = space.eps, space.distance

        def near(item) -> bool:
            return dist(act, item[1]) <= eps

        found: list = []
        if self._grid is None:  # the reference: one scan of every experience
            found = [(d, item[0], item) for d, _, item in self._all.within(state, radius)
                     if near(item)]  # fmt: skip
            if select == "nearest":
                return [(d, n, item[2]) for d, n, item in found[:k]]
        else:
            for mem in self._grid.near(act):
                found.extend(_select_in(mem, state, select, k, radius, near))
        if select == "count":
            found = sorted(found, key=lambda h: h[1])[-k:]
        found = _answer_order(found)
        if select == "nearest":
            found = found[:k]
        return [(d, n, item[2]) for d, n, item in found]

    def value(self, state: State, act: Action | str) -> float | None:
        """The joined value ``v_prediction`` of the selected experiences, or ``None``."""
        hits = self.hits(state, act)
        if not hits:
            return None
        values = sorted(h[2] for h in hits)
        if self._cluster:
            values = largest_cluster(values, self.feedback.gap, self.feedback.worse_high)
        if self._join == "mean":
            return math.fsum(values) / len(values)
        return percentile(values, self._pct)

    def estimate(self, state: State, act: Action | str) -> bool | None:
        v = self.value(state, act)
        return None if v is None else self.feedback.success(v)

    def size(self) -> int:
        """Experiences stored, over all actions."""
        if self.space is not None:
            return self._count
        return sum(len(m) for m in self._memories.values())


def _select_in(mem, state: State, select: str, k: int, radius: float, near) -> list:
    """One bucket's share of a continuous query: hits ``(distance, n, item)`` whose item
    passes ``near``, enough of them for the merged answer.

    ``"within"``: all of them. ``"nearest"`` (``"count"``): the first ``k`` in the bucket's
    answer (recency) order. A bucket is asked for ``k`` hits, then four times as many until
    ``k`` pass ``near`` or the bucket has no more within ``radius``: the hits that pass are a
    prefix of the bucket's order, so its first ``k`` passing hits are the answer's candidates.
    """
    if select == "within":
        return [(d, item[0], item) for d, _, item in mem.within(state, radius) if near(item)]
    ask = mem.nearest if select == "nearest" else mem.recent
    want = k
    while True:
        hits = ask(state, want, radius)
        good = [(d, item[0], item) for d, _, item in hits if near(item)]
        if len(good) >= k or len(hits) < want:
            if select == "nearest":
                return good[:k]
            return sorted(good, key=lambda h: h[1])[-k:]
        want *= 4


class Regions:
    """Discrete states: RL's accumulating table ``Q(region, action)``.

    With continuous actions, ``Q(region, a)`` is the sum, in the order learned, of the updates
    ``alpha * r`` of the experiences in the region whose action lies within ``eps_act`` of
    ``a``: with ``eps_act = 0`` exactly the thesis' table of each move, with ``eps_act = inf``
    one value per region. The updates are filed by region and, within it, by the action grid
    (:class:`~pathrev.predictors.grid.ActionGrid`; ``memory = "linear"``: a plain list).
    """

    name = "regions"

    def __init__(self, params: PredictorParams, feedback, space=None):
        self.params = params
        self.feedback = feedback
        self._alpha = params.alpha
        self._width = (params.sensor_max + 1) / params.regions
        self._top = params.regions - 1
        self._components = params.components
        self._q: dict[tuple, float] = {}
        self.space = space if _continuous(space) else None
        self._linear = params.memory == "linear"
        self._updates: dict[tuple, object] = {}  # region -> ActionGrid of lists, or a list
        self._count = 0

    def region(self, state: State) -> tuple[int, ...]:
        """The region of ``state``: one interval index per component, clamped to the range.

        >>> Regions(PredictorParams(), Reward(PredictorParams())).region((0, 1023, 5, 5))
        (0, 5)
        >>> Regions(PredictorParams(components=None), None).region((170, 171, 512, 2000))
        (0, 1, 3, 5)
        """
        comps = self._components
        xs = state if comps is None else [state[c] for c in comps]
        w, top = self._width, self._top
        return tuple(min(top, max(0, int(x // w))) for x in xs)

    def learn(self, state: State, act: Action | str, value: float) -> None:
        if self.space is not None:
            region = self.region(state)
            store = self._updates.get(region)
            if store is None:
                store = self._updates[region] = [] if self._linear else ActionGrid(
                    self.space.eps, list
                )
            update = (self._count, act, self._alpha * self.feedback.signed(value))
            self._count += 1
            (store if self._linear else store.bucket(act)).append(update)
            return
        key = (self.region(state), action_name(act))
        self._q[key] = self._alpha * self.feedback.signed(value) + self._q.get(key, 0.0)

    def q(self, state: State, act: Action | str) -> float:
        """``Q(region(state), action)``: 0 when never updated."""
        if self.space is None:
            return self._q.get((self.region(state), action_name(act)), 0.0)
        store = self._updates.get(self.region(state))
        if store is None:
            return 0.0
        eps, dist = self.space.eps, self.space.distance
        lists = [store] if self._linear else store.near(act)
        updates = sorted(u for b in lists for u in b if dist(act, u[1]) <= eps)
        q = 0.0
        for _, _, du in updates:
            q = du + q
        return q

    def value(self, state: State, act: Action | str) -> float | None:
        """``Q(region(state), action)``; ``None`` while it is 0 (never updated, or cancelled)."""
        q = self.q(state, act)
        return None if q == 0 else q

    def estimate(self, state: State, act: Action | str) -> bool | None:
        q = self.q(state, act)
        if q > 0:
            return True
        if q < 0:
            return False
        return None

    def size(self) -> int:
        """Region-action pairs with a value (continuous actions: updates stored)."""
        if self.space is not None:
            return self._count
        return len(self._q)


# -- the composed predictor ---------------------------------------------------------------


class Composed:
    """A learning predictor made of a state representation, a feedback and a schedule.

    See the module docstring for the axes; build the thesis' predictors with
    :func:`pathrev.predictors.build`, or any combination with :func:`compose`.
    """

    def __init__(self, name: str, representation, feedback, learns: str, rng, on_unknown: str):
        self.name = name
        self.representation = representation
        self.feedback = feedback
        self.learns = learns
        self._rng = rng
        self._abstain = on_unknown == "abstain"
        self._pairing = Pairing()
        self._every_step = learns == "step"
        self._continuous = getattr(representation, "space", None) is not None

    @property
    def space(self):
        """The continuous action space the predictor matches actions in (``None``: by name)."""
        return getattr(self.representation, "space", None)

    def _act(self, action: Action | str) -> Action | str:
        """The queried action as the representation files it: a move parsed from its name
        with continuous actions, else the action (or its name) as given."""
        if self._continuous and isinstance(action, str):
            return parse_move(action)
        return action

    def predict(self, state: State, action: Action | str) -> bool | None:
        """``True`` = success predicted, ``False`` = collision, ``None`` = abstain."""
        est = self.representation.estimate(state, self._act(action))
        if est is None and not self._abstain:
            return bool(self._rng.random() < 0.5)
        return est

    def value(self, state: State, action: Action | str) -> float | None:
        """The number behind the prediction (``v_prediction`` or ``Q``), ``None`` if unknown."""
        return self.representation.value(state, self._act(action))

    def verdict(self, state: State, action: Action | str) -> float | None:
        """The continuous verdict in ``[-1, 1]`` (§3.5) of ``v_prediction``: for continuous
        states with reversibility feedback (IRR, IRR-strong); ``None`` for the others (RL2's
        ``Q`` sums verdicts and is no verdict itself; rewards have none) and when unknown."""
        if not isinstance(self.representation, NearestExperiences):
            return None
        v = self.representation.value(state, self._act(action))
        return None if v is None else self.feedback.verdict(v)

    def observe(self, transition: Transition) -> None:
        """Learn from ``transition`` (every step, or when it completes a reversibility)."""
        if self._every_step:
            learned = self.feedback.from_step(transition)
        else:
            r = self._pairing.push(transition)
            if r is None:
                return
            learned = self.feedback.from_reversibility(r)
        learn = self.representation.learn
        for state, act, value in learned:
            learn(state, act, value)

    def __repr__(self) -> str:
        return (
            f"<{self.name}: {self.representation.name}, {self.feedback.name} feedback, "
            f"learns per {self.learns}>"
        )


def _choice(what: str, value, known: tuple[str, ...]) -> None:
    if value not in known:
        raise ValueError(f"unknown {what} {value!r} (known: {', '.join(known)})")


def compose(
    name: str,
    params: PredictorParams,
    seed: int,
    *,
    representation: str,
    feedback: str,
    learns: str,
    strong: bool = False,
    space=None,
) -> Composed:
    """A predictor named ``name`` made along the three axes.

    ``space`` is the :class:`~pathrev.theory.actions.ActionSpace` of the actions it is asked
    about: ``None`` or a discrete one files experiences by action name (the thesis); a
    continuous one (:class:`~pathrev.theory.actions.WheelMoves`) matches them by its
    ``d_act`` and ``eps_act``.

    >>> compose("X", PredictorParams(), 0, representation="regions", feedback="reward",
    ...         learns="reversibility")
    <X: regions, reward feedback, learns per reversibility>
    >>> compose("Y", PredictorParams(), 0, representation="continuous",
    ...         feedback="reversibility", learns="step")
    Traceback (most recent call last):
    ValueError: reversibility feedback learns per reversibility, not learns='step'
    """
    _choice("representation", representation, REPRESENTATIONS)
    _choice("feedback", feedback, FEEDBACKS)
    _choice("learning schedule", learns, LEARNS)
    if feedback == "reversibility" and learns != "reversibility":
        raise ValueError(f"reversibility feedback learns per reversibility, not learns={learns!r}")
    if strong and feedback != "reversibility":
        raise ValueError("the strong-holding test needs reversibility feedback")
    fb = Reversibility(params, strong=strong, space=space) if feedback == "reversibility" else (
        Reward(params)
    )
    rep_cls = NearestExperiences if representation == "continuous" else Regions
    rep = rep_cls(params, fb, space)
    return Composed(name, rep, fb, learns, generator(seed, name), params.on_unknown)
