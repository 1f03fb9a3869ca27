"""The reversibility pentuple and its verdicts (thesis §3.2, §3.5, §3.6).

A :class:`Reversibility` ``(s0, a0, s1, a1, s2)`` records that the action ``a0`` took the
world from ``s0`` to ``s1`` and its counter-action ``a1`` took it on to ``s2``. The
:class:`Criteria` say when such a record may be used for another state (:func:`applies`) and
whether it :func:`holds` (``d_rev(s0, s2) <= eps_rev``), :func:`fails`, or
:func:`holds_strongly` (it holds *and* something moved: ``d_move(s0, s1) > eps_move`` or
``d_move(s1, s2) > eps_move``). :func:`verdict` is the continuous version in ``[-1, 1]``.

The worked cases of §3.3.1, in the thesis' "comparable units": the state is one proximity
value, the distance to the wall, and moving ``n`` wheel units forward brings the robot ``n``
units nearer. With Euclidean metrics, ``eps_rev = 1`` (a unit of sensor noise is forgiven) and
``eps_move = eps_rev`` (§3.6's own suggestion). In case (4) the robot jams against the object
and stays there through the counter-action, while the timed-out motor commands report
success, so it fails like a push:

>>> f = Action("f", 10, 10)
>>> counter(f)
Action(name='-f', left=-10, right=-10)
>>> criteria = Criteria(eps_rev=1)
>>> free = Reversibility((15,), f, (5,), counter(f), (15,))  # (1) no touch
>>> push = Reversibility((8,), f, (0,), counter(f), (10,))   # (2) the object slides 2 units
>>> slide = Reversibility((8,), f, (0,), counter(f), (10,))  # (3) the wheels slide: the same
>>> jam = Reversibility((8,), f, (0,), counter(f), (0,))     # (4) jams at the object
>>> [holds(r, criteria) for r in (free, push, slide, jam)]
[True, False, False, False]
>>> [round(verdict(r, criteria), 3) for r in (free, push, slide, jam)]
[1.0, -0.333, -0.333, -0.778]

A jam that stalls both wheels changes nothing, so it looks perfectly reversible; only the
strong verdict of §3.6 tells it from a real success:

>>> stall = Reversibility((8,), f, (8,), counter(f), (8,))
>>> holds(stall, criteria), holds_strongly(stall, criteria)
(True, False)
>>> holds_strongly(free, criteria)
True
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from .actions import Action, ActionMetric, Composite, Same, counter, trivial_reverse
from .metrics import Distance, Euclidean, continuous_verdict, threshold, within
from .metrics import as_state as _state

#: A state: a tuple of numbers (for the robot, its logical sensors).
State = tuple[float, ...]


def _is_composite(a: object) -> bool:
    return isinstance(a, tuple) and all(isinstance(x, Action) for x in a)


def _undoes(a0: Action | Composite, a1: Action | Composite) -> bool:
    """Whether ``a1 = -a0``: the counter-action, or the trivial reverse of a composite."""
    if isinstance(a0, Action):
        return isinstance(a1, Action) and counter(a0) == a1
    return _is_composite(a1) and trivial_reverse(a0) == a1


def _name(a: Action | Composite) -> str:
    if isinstance(a, Action):
        return repr(a.name)
    return "(" + " ".join(x.name for x in a) + ")"


@dataclass(frozen=True)
class Reversibility:
    """An experienced reversibility ``(s0, a0, s1, a1, s2)`` with ``a1 = -a0`` (§3.2).

    States are stored as tuples of floats, all of one dimension. ``a0`` is an
    :class:`~pathrev.theory.actions.Action` and ``a1`` its counter-action; for the global
    reversibility of §3.4, ``a0`` may also be a composite action (a tuple of actions) and
    ``a1`` its trivial reverse.

    >>> Reversibility([15], Action("f", 10, 10), [5], Action("-f", -10, -10), [15]).s1
    (5.0,)
    >>> Reversibility((1,), Action("f", 10, 10), (2,), Action("f", 10, 10), (3,))
    Traceback (most recent call last):
    ValueError: a1 = 'f' is not the counter-action of a0 = 'f' (expected '-f')
    >>> Reversibility((1, 2), Action("f", 10, 10), (2,), Action("-f", -10, -10), (3,))
    Traceback (most recent call last):
    ValueError: states of mismatched dimension: s0 has 2, s1 has 1, s2 has 1

    A back-path global reversibility (§3.4): a composite action and its trivial reverse.

    >>> from pathrev.theory.actions import actions
    >>> path = actions(["a5", "a6", "a5"])
    >>> back = Reversibility((0,), path, (9,), trivial_reverse(path), (1,))
    >>> [a.name for a in back.a1]
    ['a8', 'a7', 'a8']
    """

    s0: State
    a0: Action | Composite
    s1: State
    a1: Action | Composite
    s2: State

    def __post_init__(self) -> None:
        for name in ("s0", "s1", "s2"):
            object.__setattr__(self, name, _state(getattr(self, name), name))
        for name in ("a0", "a1"):
            a = getattr(self, name)
            if isinstance(a, list):
                a = tuple(a)
                object.__setattr__(self, name, a)
            if not (isinstance(a, Action) or _is_composite(a)):
                raise ValueError(f"{name} must be an Action or a tuple of Actions, got {a!r}")
        if not _undoes(self.a0, self.a1):
            if isinstance(self.a0, Action):
                expected = _name(counter(self.a0))
            else:
                expected = _name(trivial_reverse(self.a0))
            raise ValueError(
                f"a1 = {_name(self.a1)} is not the counter-action of a0 = {_name(self.a0)}"
                f" (expected {expected})"
            )
        dims = (len(self.s0), len(self.s1), len(self.s2))
        if len(set(dims)) != 1:
            raise ValueError(
                "states of mismatched dimension: s0 has {}, s1 has {}, s2 has {}".format(*dims)
            )


@dataclass(frozen=True)
class Criteria:
    """The (hemi)metrics and thresholds that judge reversibilities (§3.2, §3.5, §3.6).

    - ``d_orig``/``eps_orig``: a reversibility may be used for a new initial state ``x`` when
      ``d_orig(x, s0) <= eps_orig``. Default ``inf``: no state is novel.
    - ``d_dest``/``eps_dest``: and for an intermediate state ``y`` when ``d_dest(y, s1) <=
      eps_dest``. Default ``inf``, as in all of the thesis' experiments (§4.6.1).
    - ``d_rev``/``eps_rev``: it holds when ``d_rev(s0, s2) <= eps_rev``. Default ``0``: only
      an exact return (or, with a hemimetric, a return to a "better" state) holds.
    - ``d_move``/``eps_move``: it holds strongly when it holds and ``d_move(s0, s1) >
      eps_move`` or ``d_move(s1, s2) > eps_move``. The thesis proposes ``d_move = d_rev`` and
      ``eps_move = eps_rev`` (§3.6); they are the defaults (``None`` means "as for d_rev").
    - ``d_act``/``eps_act``: it may answer a query about the action ``a`` only when
      ``d_act(a, a0) <= eps_act`` (thesis §6, further work 2; docs/design.md, "Actions").
      Default: the discrete metric :class:`~pathrev.theory.actions.Same` and ``eps_act = 0``,
      the thesis' "the same action"; continuous moves use
      :class:`~pathrev.theory.actions.WheelDistance`.

    Every distance defaults to :class:`~pathrev.theory.metrics.Euclidean` over all
    components. Thresholds are checked by :func:`~pathrev.theory.metrics.threshold`
    (``0`` and ``inf`` allowed; negative or NaN is a ``ValueError`` naming the value).

    >>> c = Criteria(eps_rev=5)
    >>> c.eps_move, c.eps_orig
    (5.0, inf)
    >>> Criteria(eps_orig=-1)
    Traceback (most recent call last):
    ValueError: eps_orig: a threshold must be >= 0 or inf, got -1
    """

    d_orig: Distance = Euclidean()  # noqa: RUF009 (frozen: sharing one is safe)
    eps_orig: float = math.inf
    d_dest: Distance = Euclidean()  # noqa: RUF009
    eps_dest: float = math.inf
    d_rev: Distance = Euclidean()  # noqa: RUF009
    eps_rev: float = 0.0
    d_move: Distance | None = None
    eps_move: float | None = None
    d_act: ActionMetric = Same()  # noqa: RUF009
    eps_act: float = 0.0

    def __post_init__(self) -> None:
        if self.d_move is None:
            object.__setattr__(self, "d_move", self.d_rev)
        if self.eps_move is None:
            object.__setattr__(self, "eps_move", self.eps_rev)
        for name in ("d_orig", "d_dest", "d_rev", "d_move"):
            if not callable(getattr(self, name)):
                raise ValueError(f"{name} must be a (hemi)metric, got {getattr(self, name)!r}")
        if not callable(self.d_act):
            raise ValueError(f"d_act must be an action metric, got {self.d_act!r}")
        for name in ("eps_orig", "eps_dest", "eps_rev", "eps_move", "eps_act"):
            try:
                object.__setattr__(self, name, threshold(getattr(self, name)))
            except ValueError as e:
                raise ValueError(f"{name}: {e}") from None


#: The defaults: Euclidean everywhere, ``eps_orig = eps_dest = inf``, ``eps_rev = eps_move = 0``.
DEFAULT = Criteria()

#: The thesis' 1D criteria (§5.1): Euclidean over the front and rear logical sensors
#: (components 0 and 1 of ``(front, rear, left, right)``), ``eps_rev = 100``,
#: ``eps_orig = 1000``, ``eps_dest = inf``; raw 0–1023 sensor units.
CRITERIA_1D = Criteria(
    d_orig=Euclidean((0, 1)), eps_orig=1000, d_dest=Euclidean((0, 1)),
    d_rev=Euclidean((0, 1)), eps_rev=100,
)  # fmt: skip

#: The thesis' 2D criteria (§5.1): Euclidean over all four logical sensors,
#: ``eps_rev = 2200``, ``eps_orig = 10000``, ``eps_dest = inf``. With logical sensors in
#: 0–1023 no two states are more than ``2 * 1023 = 2046`` apart, so every 2D reversibility
#: would hold; the thesis' figure fits logical sensors that *sum* their two physical sensors
#: (0–2046 front and rear: at most ~3235 apart), which is what pathrev's local runs use
#: (:mod:`pathrev.environments.logical`).
CRITERIA_2D = Criteria(eps_orig=10000, eps_rev=2200)


def applies(
    rev: Reversibility,
    x: Sequence[float],
    y: Sequence[float] | None = None,
    criteria: Criteria = DEFAULT,
    a: Action | Composite | None = None,
) -> bool:
    """Whether ``rev`` may be used to judge an action from the initial state ``x`` (§3.5).

    True when ``d_orig(x, s0) <= eps_orig``, if an intermediate state ``y`` is given
    ``d_dest(y, s1) <= eps_dest``, and if the queried action ``a`` is given
    ``d_act(a, a0) <= eps_act`` (a composite matches only itself). Without ``a``, whether the
    action matches is the caller's test.

    >>> from pathrev.theory.actions import WheelDistance, move
    >>> near = Criteria(d_act=WheelDistance(), eps_act=30)
    >>> r = Reversibility((1,), move(300, 300), (0,), move(-300, -300), (1,))
    >>> applies(r, (1,), a=move(320, 310), criteria=near), applies(r, (1,), a=move(350, 300))
    (True, False)

    >>> f = Action("f", 10, 10)
    >>> rev = Reversibility((15,), f, (5,), counter(f), (15,))
    >>> c = Criteria(eps_orig=2, eps_dest=1)
    >>> applies(rev, (16,), criteria=c), applies(rev, (18,), criteria=c)
    (True, False)
    >>> applies(rev, (16,), (5.5,), c), applies(rev, (16,), (7,), c)
    (True, False)
    """
    if not criteria.d_orig(x, rev.s0) <= criteria.eps_orig:
        return False
    if y is not None and not criteria.d_dest(y, rev.s1) <= criteria.eps_dest:
        return False
    if a is None:
        return True
    if isinstance(a, Action) and isinstance(rev.a0, Action):
        return criteria.d_act(a, rev.a0) <= criteria.eps_act
    return tuple(a) == rev.a0 if not isinstance(a, Action) else False


def rev_distance(rev: Reversibility, criteria: Criteria = DEFAULT) -> float:
    """``d_rev(s0, s2)``: how far the action and its counter-action left the world from ``s0``.

    >>> f = Action("f", 10, 10)
    >>> rev_distance(Reversibility((8,), f, (0,), counter(f), (10,)))
    2.0
    """
    return float(criteria.d_rev(rev.s0, rev.s2))


def holds(rev: Reversibility, criteria: Criteria = DEFAULT) -> bool:
    """Whether ``rev`` holds: ``d_rev(s0, s2) <= eps_rev`` (§3.2).

    >>> f = Action("f", 10, 10)
    >>> holds(Reversibility((8,), f, (0,), counter(f), (10,)), Criteria(eps_rev=2))
    True
    """
    return within(rev_distance(rev, criteria), criteria.eps_rev)


def fails(rev: Reversibility, criteria: Criteria = DEFAULT) -> bool:
    """Whether ``rev`` fails: it does not hold (§3.2).

    >>> f = Action("f", 10, 10)
    >>> fails(Reversibility((8,), f, (0,), counter(f), (10,)), Criteria(eps_rev=1))
    True
    """
    return not holds(rev, criteria)


def wheels_moved(commanded: Sequence[int], achieved: Sequence[int], fraction: float | None) -> bool:
    """Whether the wheels made at least ``fraction`` of their commanded travel (``None``: the
    test is off and says no). The encoder test of :func:`holds_strongly`'s extension.

    >>> wheels_moved((300, 300), (200, 180), 0.5), wheels_moved((300, 300), (15, 15), 0.5)
    (True, False)
    >>> wheels_moved((300, 300), (300, 300), None), wheels_moved((0, 0), (0, 0), 0.5)
    (False, False)
    """
    if fraction is None:
        return False
    wanted = abs(commanded[0]) + abs(commanded[1])
    done = abs(achieved[0]) + abs(achieved[1])
    return wanted > 0 and done >= fraction * wanted


def sensors_moved(rev: Reversibility, criteria: Criteria = DEFAULT) -> bool:
    """§3.6's test that something moved: ``d_move(s0, s1) > eps_move`` or
    ``d_move(s1, s2) > eps_move``.

    >>> f = Action("f", 10, 10)
    >>> sensors_moved(Reversibility((8,), f, (8,), counter(f), (8,))), sensors_moved(
    ...     Reversibility((15,), f, (5,), counter(f), (15,)))
    (False, True)
    """
    d, eps = criteria.d_move, criteria.eps_move
    return d(rev.s0, rev.s1) > eps or d(rev.s1, rev.s2) > eps


def holds_strongly(rev: Reversibility, criteria: Criteria = DEFAULT, wheels: bool = False) -> bool:
    """Whether ``rev`` holds strongly (§3.6): it holds and something moved on the way.

    The thesis' test is the sensors' (:func:`sensors_moved`); this tells a stalled jam
    (nothing changes, so it "holds") from a real success. ``wheels`` extends it, a decision
    of ours: the caller says the wheels moved (the encoders are an internal sensor in §3.6's
    sense; see :func:`wheels_moved`), and that counts as a move too. Without it every
    reversibility in free space, where the proximity sensors read nothing before and after,
    would pass for a jam: with the sensors alone, IRR-strong's success rate falls to
    0.06–0.36 on open arenas.

    >>> f = Action("f", 10, 10)
    >>> stall = Reversibility((8,), f, (8,), counter(f), (8,))
    >>> holds_strongly(stall), holds_strongly(stall, wheels=True)
    (False, True)
    """
    if not holds(rev, criteria):
        return False
    return wheels or sensors_moved(rev, criteria)


def verdict(rev: Reversibility, criteria: Criteria = DEFAULT) -> float:
    """The continuous verdict in ``[-1, 1]`` of :func:`holds` (§3.5).

    :func:`~pathrev.theory.metrics.continuous_verdict` of ``d_rev(s0, s2)`` and ``eps_rev``:
    ``1`` for an exact return, ``0`` on the threshold, toward ``-1`` the further it misses.
    It is ``>= 0`` exactly when ``rev`` holds.

    >>> f = Action("f", 10, 10)
    >>> verdict(Reversibility((8,), f, (0,), counter(f), (9,)), Criteria(eps_rev=1))
    0.0
    """
    return continuous_verdict(rev_distance(rev, criteria), criteria.eps_rev)
