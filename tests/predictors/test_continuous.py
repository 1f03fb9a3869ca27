"""The predictors with continuous actions: an experience of ``a'`` answers a query about ``a``
only when ``d_act(a, a') <= eps_act`` (docs/design.md, "Actions").

The laws: with ``eps_act = 0`` the continuous code path predicts what the discrete one does on
the thesis' actions; with ``eps_act = inf`` a predictor is blind to the action; the action
grid and the plain scan of every experience select the same experiences, which are the ones
the theory's :func:`~pathrev.theory.reversibility.applies` admits.
"""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from pathrev.predictors import AXES, NAMES, PredictorParams, Transition, build
from pathrev.predictors.grid import ActionGrid
from pathrev.theory import reversibility as theory
from pathrev.theory.actions import (
    ACTIONS,
    WheelDistance,
    WheelMoves,
    action,
    counter,
    move,
)
from pathrev.theory.metrics import Euclidean, continuous_verdict

LEARNERS = tuple(AXES)
#: Readings from a few values, so that equal distances (ties) are common.
reading = st.sampled_from([0.0, 40.0, 90.0, 300.0, 700.0, 1023.0])
state = st.tuples(reading, reading, reading, reading)
#: Wheel moves on a coarse lattice, so that moves at exactly eps_act from each other occur.
pulses = st.integers(-6, 6).map(lambda v: 50 * v)
moves = st.builds(move, pulses, pulses)
thesis = st.sampled_from(sorted(ACTIONS)).map(action)


def cycles(acts):
    """Actor cycles: (action, s0, s1, s2, collided, achieved fraction, explore action)."""
    return st.lists(
        st.tuples(acts, state, state, state, st.booleans(), st.sampled_from([0.0, 0.4, 1.0]),
                  acts),
        min_size=1,
        max_size=40,
    )  # fmt: skip


def transitions(stream):
    """The transitions of the cycles, in order."""
    out = []
    for a, s0, s1, s2, hit, frac, explore in stream:
        done = (round(a.left * frac), round(a.right * frac))
        back = counter(a)
        out.append(Transition("action", s0, a, s1, a.wheels, done, hit))
        out.append(Transition("counter", s1, back, s2, back.wheels, back.wheels, False))
        out.append(Transition("explore", s2, explore, s0, explore.wheels, explore.wheels, False))
    return out


def answers(predictor, stream, queries):
    """Predict each query (and the scored transitions) before observing each transition."""
    out = []
    for t in stream:
        for s, a in [(t.before, t.action), *queries]:
            out.append((predictor.predict(s, a), predictor.value(s, a)))
        predictor.observe(t)
    return out


params = st.builds(
    PredictorParams,
    components=st.sampled_from([None, (0, 1), (2,)]),
    eps_orig=st.sampled_from([0.0, 50.0, 400.0, math.inf]),
    eps_rev=st.sampled_from([0.0, 60.0, 500.0]),
    select=st.sampled_from(["nearest", "within", "count"]),
    k=st.integers(1, 4),
    on_unknown=st.sampled_from(["abstain", "random"]),
)


@settings(max_examples=60, deadline=None)
@given(
    stream=cycles(thesis),
    queries=st.lists(st.tuples(state, thesis), max_size=3),
    p=params,
    eps=st.sampled_from([0.0, 1.0, 140.0]),
    name=st.sampled_from(NAMES),
)
def test_below_the_thesis_spacing_continuous_equals_discrete(stream, queries, p, eps, name):
    """On the thesis' actions (at least 141 pulses apart), any eps_act < 141 — 0 included —
    gives the continuous code path exactly the discrete one's predictions and values."""
    ts = transitions(stream)
    discrete = build(name, p, seed=3)
    wheels = build(name, p, seed=3, space=WheelMoves(limit=1000, eps=eps))
    if name in LEARNERS:
        assert wheels.space is not None and discrete.space is None
    if name in ("RND", "MAJ"):
        discrete.value = wheels.value = lambda s, a: None
    assert answers(discrete, ts, queries) == answers(wheels, ts, queries)


@settings(max_examples=60, deadline=None)
@given(
    stream=cycles(moves),
    queries=st.lists(st.tuples(state, moves), max_size=3),
    p=params,
    name=st.sampled_from(["IRR", "IRR-strong", "RL2"]),
)
def test_eps_act_inf_is_blind_to_the_action(stream, queries, p, name):
    """With eps_act = inf a predictor that learns from the forward action (IRR, IRR-strong,
    RL2) predicts for every move what the discrete one predicts for a1 when every forward
    action was a1 (and its counter a4): the action does not matter."""
    ts = transitions(stream)
    blind = build(name, p, seed=1, space=WheelMoves(limit=1000, eps=math.inf))
    a1, a4 = action("a1"), action("a4")
    renamed = [
        Transition(t.role, t.before, {"action": a1, "counter": a4}.get(t.role, a1), t.after,
                   t.commanded, t.achieved, t.collided)
        for t in ts
    ]  # fmt: skip
    reference = build(name, p, seed=1)
    got, expected = [], []
    for t, r in zip(ts, renamed, strict=True):
        for s, a in [(t.before, t.action), *queries]:
            got.append((blind.predict(s, a), blind.value(s, a)))
            expected.append((reference.predict(s, a1), reference.value(s, a1)))
        blind.observe(t)
        reference.observe(r)
    assert got == expected


@settings(max_examples=60, deadline=None)
@given(stream=cycles(moves), queries=st.lists(st.tuples(state, moves), max_size=3), p=params,
       eps=st.sampled_from([0.0, 49.0, 50.0, 70.71, 120.0, 400.0, math.inf]),
       name=st.sampled_from(LEARNERS))  # fmt: skip
def test_the_action_grid_and_the_plain_scan_agree(stream, queries, p, eps, name):
    """memory = "indexed" (the action grid of memories) and "linear" (one scan of every
    experience, filtered by d_act) answer every query alike."""
    ts = transitions(stream)
    space = WheelMoves(limit=1000, eps=eps)
    indexed = build(name, p.replace(memory="indexed"), seed=2, space=space)
    linear = build(name, p.replace(memory="linear"), seed=2, space=space)
    assert answers(indexed, ts, queries) == answers(linear, ts, queries)


@settings(max_examples=80, deadline=None)
@given(stream=cycles(moves), x=state, a=moves,
       eps=st.sampled_from([0.0, 50.0, 75.0, 150.0, math.inf]),
       eps_orig=st.sampled_from([0.0, 400.0, 900.0, math.inf]),
       select=st.sampled_from(["nearest", "within", "count"]), k=st.integers(1, 4))  # fmt: skip
def test_the_selection_is_the_theorys(stream, x, a, eps, eps_orig, select, k):
    """IRR's selected experiences are those the theory admits (``applies`` with ``d_orig``,
    ``eps_orig``, ``d_act``, ``eps_act``), then the k nearest (ties: the newer) or the k
    most recent of them, or all."""
    ts = transitions(stream)
    p = PredictorParams(components=None, eps_orig=eps_orig, select=select, k=k)
    irr = build("IRR", p, seed=0, space=WheelMoves(limit=1000, eps=eps))
    for t in ts:
        irr.observe(t)
    criteria = theory.Criteria(eps_orig=eps_orig, d_act=WheelDistance(), eps_act=eps)
    forward = ts[0::3]
    revs = [theory.Reversibility(t.before, t.action, t.after, counter(t.action), (0,) * 4)
            for t in forward]  # fmt: skip
    # Ranked by the distance as the memories compute it (a square root of the exact sum of
    # squares of these whole readings), so that ties are ties for both.
    admitted = [
        (math.sqrt(sum((u - v) ** 2 for u, v in zip(x, r.s0, strict=True))), i)
        for i, r in enumerate(revs)
        if theory.applies(r, x, None, criteria, a)
    ]
    if select == "nearest":
        expected = sorted(admitted, key=lambda h: (h[0], -h[1]))[:k]
    elif select == "count":
        expected = sorted(admitted, key=lambda h: h[1])[-k:]
    else:
        expected = admitted
    got = [(d, n) for d, n, _ in irr.representation.hits(x, a)]
    assert sorted(n for _, n in got) == sorted(i for _, i in expected)
    assert got == sorted(got, key=lambda h: (h[0], -h[1]))  # the answer order


@settings(max_examples=60, deadline=None)
@given(stream=cycles(moves), x=state, a=moves, eps=st.sampled_from([0.0, 50.0, 150.0, math.inf]))
def test_rl2_sums_the_updates_of_the_region_within_eps_act(stream, x, a, eps):
    """RL2's Q(region, a) is the sum, in the order learned, of alpha * verdict over the
    reversibilities that started in x's region with an action within eps_act of a."""
    ts = transitions(stream)
    p = PredictorParams(components=None, eps_rev=60.0)
    rl2 = build("RL2", p, seed=0, space=WheelMoves(limit=1000, eps=eps))
    for t in ts:
        rl2.observe(t)
    region = rl2.representation.region
    q = 0.0
    for f, c in zip(ts[0::3], ts[1::3], strict=True):
        if region(f.before) == region(x) and WheelDistance()(a, f.action) <= eps:
            d = Euclidean()(f.before, c.after)
            q = 0.1 * continuous_verdict(d, 60.0) + q
    assert rl2.representation.q(x, a) == q


any_move = st.one_of(moves, st.builds(move, st.integers(-1000, 1000), st.integers(-1000, 1000)))


@given(
    points=st.lists(any_move, max_size=30),
    query=any_move,
    eps=st.sampled_from(
        [0.0, 1e-300, 0.5, 49.0, 50.0, 50.000001, 70.71, 100.0, 333.3, 1e300, math.inf]
    ),
)
def test_the_grid_never_hides_a_near_action(points, query, eps):
    """Every stored move within eps_act of the query is in a bucket the grid proposes."""
    grid = ActionGrid(eps, list)
    for m in points:
        grid.bucket(m).append(m)
    proposed = [m for b in grid.near(query) for m in b]
    for m in points:
        if WheelDistance()(query, m) <= eps:
            assert m in proposed


def test_a_near_move_answers_a_far_one_does_not():
    """An experience of (300,300) that failed answers (320,290) at eps_act = 30, not (360,300)."""
    irr = build("IRR", PredictorParams(eps_orig=math.inf), space=WheelMoves(limit=1000, eps=30))
    a = move(300, 300)
    irr.observe(Transition("action", (500, 0, 0, 0), a, (900, 0, 0, 0), a.wheels, (90, 90), True))
    irr.observe(Transition("counter", (900, 0, 0, 0), counter(a), (100, 0, 0, 0), (-300, -300),
                           (-300, -300), False))  # fmt: skip
    assert irr.predict((500, 0, 0, 0), move(320, 290)) is False
    assert irr.predict((500, 0, 0, 0), "(320,290)") is False  # by name, parsed back
    assert irr.predict((500, 0, 0, 0), move(360, 300)) is None
    assert irr.verdict((500, 0, 0, 0), move(360, 300)) is None


def test_baselines_take_continuous_actions():
    """RND and MAJ never look at the action: moves are as good as names to them."""
    space = WheelMoves(limit=1000, eps=10)
    for name in ("RND", "MAJ"):
        p = build(name, PredictorParams(on_unknown="random"), seed=0, space=space)
        a = move(120, -40)
        p.observe(Transition("action", (0, 0, 0, 0), a, (0, 0, 0, 0), a.wheels, a.wheels, True))
        assert p.predict((0, 0, 0, 0), move(-7, 900)) in (True, False)


def test_transitions_take_move_names():
    """A transition's action may be a move's name; it parses back to the move."""
    t = Transition("explore", (0,), "(120,-35)", (0,), (120, -35), (120, -35), False)
    assert t.action == move(120, -35)
