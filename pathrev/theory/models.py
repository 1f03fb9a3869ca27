"""Reversibility models, refinement and the initial refined model (thesis §3.3, §4.6.1).

A reversibility model is a set of reversibilities expected to hold (:class:`ReversibilityModel`).
A refinement from a world ``W`` to a world ``W'`` is a surjective state map ``p`` from the
states of ``W'`` onto those of ``W`` (:class:`Refinement`). The initial refined model ``R'``
holds every pentuple whose image under ``p`` is in ``R``; it quantifies over all states of
``W'``, so it is a rule, not a set (:class:`InitialRefinedModel`). The robot then removes
the reversibilities it finds to fail (:class:`LearnedModel`: the rule minus the failures).

The thesis' experiments start from a world with the single state ``S' = ()`` and the models
:data:`R_1D`, :data:`R_2D`; adding the sensors refines it by the projection ``p(S) = S'``:

>>> from pathrev.theory.actions import action
>>> from pathrev.theory.reversibility import Criteria, Reversibility
>>> a1, a4, a5, a8 = (action(n) for n in ("a1", "a4", "a5", "a8"))
>>> len(R_1D), Reversibility((), a1, (), a4, ()) in R_1D
(4, True)
>>> free = Reversibility((10, 5, 0, 0), a1, (40, 5, 0, 0), a4, (12, 5, 0, 0))
>>> bump = Reversibility((900, 5, 0, 0), a1, (1023, 5, 0, 0), a4, (400, 5, 0, 0))
>>> free in R_1D_REFINED, bump in R_1D_REFINED, free in R_2D_REFINED
(True, True, False)
>>> learned = R_1D_REFINED.prune([free, bump], Criteria(eps_rev=100))
>>> free in learned, bump in learned, bump in R_1D_REFINED
(True, False, True)
"""

from __future__ import annotations

from collections.abc import Callable, Container, Hashable, Iterable, Iterator, Sequence
from dataclasses import dataclass

from .actions import ACTIONS_1D, ACTIONS_2D, action, counter
from .reversibility import DEFAULT, Criteria, Reversibility, fails

#: The single state of the thesis' initial worlds ``W_1D`` and ``W_2D`` (no sensors).
SINGLE_STATE: tuple[float, ...] = ()


@dataclass(frozen=True)
class ReversibilityModel:
    """A finite set of reversibilities expected to hold (§3.3), as an immutable value.

    >>> from pathrev.theory.reversibility import Criteria
    >>> f = action("a2")
    >>> m = ReversibilityModel().add(Reversibility((5,), f, (9,), counter(f), (5,)))
    >>> m = m.add(Reversibility((5,), f, (9,), counter(f), (7,)))
    >>> len(m), len(m.prune(Criteria(eps_rev=1)))
    (2, 1)
    """

    reversibilities: frozenset[Reversibility] = frozenset()

    def __post_init__(self) -> None:
        revs = frozenset(self.reversibilities)
        for rev in revs:
            if not isinstance(rev, Reversibility):
                raise ValueError(f"a reversibility model holds Reversibility values, got {rev!r}")
        object.__setattr__(self, "reversibilities", revs)

    def __contains__(self, rev: object) -> bool:
        return rev in self.reversibilities

    def __iter__(self) -> Iterator[Reversibility]:
        return iter(self.reversibilities)

    def __len__(self) -> int:
        return len(self.reversibilities)

    def add(self, *revs: Reversibility) -> ReversibilityModel:
        """This model with ``revs`` added."""
        return ReversibilityModel(self.reversibilities | frozenset(revs))

    def discard(self, *revs: Reversibility) -> ReversibilityModel:
        """This model without ``revs``."""
        return ReversibilityModel(self.reversibilities - frozenset(revs))

    def prune(self, criteria: Criteria = DEFAULT) -> ReversibilityModel:
        """This model without the reversibilities that fail under ``criteria``."""
        return ReversibilityModel(frozenset(r for r in self if not fails(r, criteria)))


def single_state_model(names: Iterable[str]) -> ReversibilityModel:
    """The model ``{(S', a, S', -a, S')}`` of a world with one state, for the named actions.

    >>> sorted(r.a0.name + "/" + r.a1.name for r in single_state_model(["a5", "a6"]))
    ['a5/a8', 'a6/a7']
    """
    revs = (
        Reversibility(SINGLE_STATE, a, SINGLE_STATE, counter(a), SINGLE_STATE)
        for a in (action(n) for n in names)
    )
    return ReversibilityModel(frozenset(revs))


#: ``R_1D`` of §4.6.1: a1/a4, a4/a1, a2/a3, a3/a2 in the single state ``S'``.
R_1D = single_state_model(ACTIONS_1D)
#: ``R_2D`` of §4.6.1: a5/a8, a8/a5, a6/a7, a7/a6 in the single state ``S'``.
R_2D = single_state_model(ACTIONS_2D)


@dataclass(frozen=True)
class Refinement:
    """A refinement of states (§3.3): the map ``p`` from the states of ``W'`` to those of ``W``.

    ``p`` must be surjective; on finite sets of states that can be checked with
    :func:`is_surjective`. A refinement maps states and, component-wise, reversibilities
    (:meth:`project`).

    >>> p = Refinement.projection((0,))  # W' adds a second sensor to W's first
    >>> p((7, 300))
    (7.0,)
    >>> Refinement.projection(())((7, 300)) == SINGLE_STATE
    True
    """

    p: Callable[[Sequence[float]], Sequence[float]]

    def __post_init__(self) -> None:
        if not callable(self.p):
            raise ValueError(f"a refinement needs a state function p, got {self.p!r}")

    def __call__(self, state: Sequence[float]) -> tuple[float, ...]:
        return tuple(float(v) for v in self.p(state))

    @classmethod
    def projection(cls, components: Sequence[int]) -> Refinement:
        """The refinement that forgets every component but ``components``, in that order."""
        return cls(_Projection(tuple(int(i) for i in components)))

    def project(self, rev: Reversibility) -> Reversibility:
        """The image ``(p(s0), a0, p(s1), a1, p(s2))`` of a reversibility of ``W'`` in ``W``."""
        return Reversibility(self(rev.s0), rev.a0, self(rev.s1), rev.a1, self(rev.s2))


@dataclass(frozen=True)
class _Projection:
    """``p(s) = (s[i] for i in components)``: a named, comparable state function."""

    components: tuple[int, ...]

    def __call__(self, state: Sequence[float]) -> tuple[float, ...]:
        for i in self.components:
            if not -len(state) <= i < len(state):
                raise ValueError(
                    f"component {i} out of range for a state of dimension {len(state)}"
                )
        return tuple(state[i] for i in self.components)


def is_surjective(
    p: Callable[[Sequence[float]], Hashable],
    states_refined: Iterable[Sequence[float]],
    states_coarse: Iterable[Sequence[float]],
) -> bool:
    """Whether ``p`` maps ``states_refined`` onto ``states_coarse``.

    Every image must be a coarse state (else ``p`` is no map into ``W``) and every coarse
    state must be an image. States compare as tuples of floats.

    >>> p = Refinement.projection((0,))
    >>> is_surjective(p, [(1, 5), (1, 6), (2, 5)], [(1,), (2,)])
    True
    >>> is_surjective(p, [(1, 5), (1, 6)], [(1,), (2,)])
    False
    """

    def key(state: Iterable[float]) -> tuple[float, ...]:
        return tuple(float(v) for v in state)

    image = {key(p(s)) for s in states_refined}
    return image == {key(s) for s in states_coarse}


@dataclass(frozen=True)
class InitialRefinedModel:
    """The initial refined model ``R'`` of §3.3, as a rule over all states of ``W'``.

    ``(s0, a0, s1, a1, s2) in R'`` iff ``(p(s0), a0, p(s1), a1, p(s2)) in R``. It cannot be
    listed (it ranges over every state of ``W'``); only membership is asked.

    >>> from pathrev.theory.actions import action
    >>> a2, a3 = action("a2"), action("a3")
    >>> Reversibility((1, 2, 3, 4), a2, (5, 6, 7, 8), a3, (0, 0, 0, 0)) in R_1D_REFINED
    True
    >>> Reversibility((1, 2, 3, 4), a3, (5, 6, 7, 8), a2, (0, 0, 0, 0)) in R_1D_REFINED
    True
    """

    model: Container[Reversibility]
    refinement: Refinement

    def __contains__(self, rev: object) -> bool:
        if not isinstance(rev, Reversibility):
            return False
        try:
            image = self.refinement.project(rev)
        except ValueError:  # p does not apply to this state: not a state of W'
            return False
        return image in self.model

    def prune(
        self, observed: Iterable[Reversibility], criteria: Criteria = DEFAULT
    ) -> LearnedModel:
        """The refined model: this rule minus the ``observed`` reversibilities that fail."""
        return LearnedModel(self).prune(observed, criteria)


@dataclass(frozen=True)
class LearnedModel:
    """A rule (such as :class:`InitialRefinedModel`) minus the reversibilities found to fail.

    ``rev in model`` iff ``rev in rule`` and ``rev`` is not among ``failed``. Pruning removes
    exactly the observed pentuples; judging *similar* ones (§4.6.1: "to prevent the robot to
    make similar actions") is the predictors' work, through
    :func:`~pathrev.theory.reversibility.applies`.

    >>> from pathrev.theory.actions import action
    >>> from pathrev.theory.reversibility import Criteria
    >>> a5, a8 = action("a5"), action("a8")
    >>> bump = Reversibility((900, 0, 0, 0), a5, (1000, 0, 0, 0), a8, (100, 0, 0, 0))
    >>> model = LearnedModel(R_2D_REFINED).prune([bump], Criteria(eps_rev=2200))
    >>> bump in model, len(model.failed)
    (True, 0)
    >>> model = model.prune([bump], Criteria(eps_rev=100))
    >>> bump in model, len(model.failed)
    (False, 1)
    """

    rule: Container[Reversibility]
    failed: frozenset[Reversibility] = frozenset()

    def __post_init__(self) -> None:
        object.__setattr__(self, "failed", frozenset(self.failed))

    def __contains__(self, rev: object) -> bool:
        return rev not in self.failed and rev in self.rule

    def prune(
        self, observed: Iterable[Reversibility], criteria: Criteria = DEFAULT
    ) -> LearnedModel:
        """This model without the ``observed`` reversibilities that fail under ``criteria``.

        Only reversibilities the rule expects are recorded: one the rule never held needs no
        removing.
        """
        new = frozenset(r for r in observed if r in self.rule and fails(r, criteria))
        return LearnedModel(self.rule, self.failed | new)


#: ``R'_1D`` of §4.6.1: ``R_1D`` refined by the projection onto the single state.
R_1D_REFINED = InitialRefinedModel(R_1D, Refinement.projection(()))
#: ``R'_2D`` of §4.6.1: ``R_2D`` refined by the projection onto the single state.
R_2D_REFINED = InitialRefinedModel(R_2D, Refinement.projection(()))
