"""The indexed choice of the steered strategy equals the exhaustive reference, exactly
(pathrev.explorer.strategies, pathrev.explorer.spatial)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pathrev.explorer import synthetic
from pathrev.explorer.explorer import Explorer, Reseeded, plan
from pathrev.environments.simbox import simulator
from pathrev.explorer.motion import Learned
from pathrev.explorer.spatial import Points
from pathrev.explorer.strategies import Directed, Steered
from pathrev.scenarios import load
from pathrev.scenarios.explore import ExploreSpec


@pytest.fixture(scope="module")
def box():
    return load(None)


def pair(spec, territorial=False, first_k=1, hint=False):
    """An indexed strategy (that asks its index for ``first_k`` nodes first, then twice as
    many: small numbers test the stopping bound often; with ``hint``, as many as the last
    choice took, and clips that many at once) and the exhaustive reference."""
    fast = Steered(spec, territorial)
    fast.first_k, fast.grow_k, fast.hint = first_k, 2, hint
    return fast, Steered(spec, territorial, exhaustive=True)


def posed(nodes, seed, spread):
    """A random tree with poses, some on a small grid (equal end points: ties in cost)."""
    tree = synthetic.random_tree(nodes, seed=seed)
    rng = np.random.default_rng([seed, nodes])
    for n in range(1, nodes):
        a = tree[n]
        if rng.random() < 0.3:
            xy = rng.integers(-3, 4, size=2) * 20.0
            h = float(rng.integers(-2, 3)) * 0.5
        else:
            xy = rng.uniform(-spread, spread, size=2)
            h = float(rng.uniform(-np.pi, np.pi))
        local = a["local"] if rng.random() < 0.8 else False
        tree.observe(n, {"local": local, "back_path": a["back_path"], "pose": [float(xy[0]), float(xy[1]), h]})
    return tree


def same_choices(tree, refused, runs, seed, spec, hazards=(), territorial=False, first_k=1, hint=False):
    """Grow ``tree`` with the indexed strategy's choices, asking both at every run."""
    fast, ref = pair(spec, territorial, first_k, hint)
    rng_pose = np.random.default_rng([seed, 2])
    hazards = list(hazards)
    for r in range(runs):
        if hazards and r % 5 == 0:
            h = hazards.pop()
            for s in (fast, ref):
                for _ in range(spec.directed.hazard_limit or 1):
                    s.hazard(h)
        a = fast.choose(tree, refused, np.random.default_rng([seed, r]))
        b = ref.choose(tree, refused, np.random.default_rng([seed, r]))
        assert a == b, f"run {r}"
        changed = [a.node]
        if a.actions:
            if r % 7 == 3:  # a refusal: a wall point at the move's centre
                refused.setdefault(a.node, set()).add(a.actions[0])
            else:
                child = tree.extend([a.actions[0]], a.node)
                x, y, h = fast.predicted(a.node, a.actions[0])
                dx, dy, dh = rng_pose.normal(0.0, (3.0, 3.0, 0.05))
                local = bool(rng_pose.random() > 0.15)
                obs = {"local": local, "back_path": True, "pose": [x + dx, y + dy, h + dh]}
                tree.observe(child, obs)
                changed.append(child)
        for s in (fast, ref):
            s.changed(changed)


@settings(max_examples=25, deadline=None)
@given(
    nodes=st.integers(2, 400),
    seed=st.integers(0, 2**16),
    spread=st.sampled_from([30.0, 200.0, 800.0]),
    frontier=st.sampled_from([0.0, 0.2, 1.0]),
    territorial=st.booleans(),
    first_k=st.sampled_from([1, 3, 64]),
    hint=st.booleans(),
)
def test_indexed_steered_choice_equals_the_exhaustive_one_on_random_trees(
    nodes, seed, spread, frontier, territorial, first_k, hint
):
    """Random trees with walls (failed local tests), refusals, closed subtrees (hazards),
    equal end points: the indexed choice is the reference's at every run."""
    spec = ExploreSpec()
    spec = dataclasses.replace(spec, directed=dataclasses.replace(spec.directed, frontier=frontier))
    tree = posed(nodes, seed, spread)
    rng = np.random.default_rng(seed)
    refused = {int(n): {"(10,-10)"} for n in rng.integers(0, nodes, size=3)}
    hazards = [int(n) for n in rng.integers(0, nodes, size=4)]
    same_choices(tree, refused, 30, seed, spec, hazards, territorial, first_k, hint)


def test_indexed_choice_equals_the_exhaustive_one_in_an_exploration(box):
    """After a real exploration of the box (contacts, walls, refusals), many targets."""
    spec = dataclasses.replace(box.explore, runs=150)
    ex = Explorer(Reseeded(simulator(box.world), 1), spec, seed=1)
    ex.explore(plan(spec))
    fast, ref = pair(spec, hint=True)
    for r in range(300):
        a = fast.choose(ex.tree, ex.refused, np.random.default_rng([5, r]))
        b = ref.choose(ex.tree, ex.refused, np.random.default_rng([5, r]))
        assert a == b
    assert len(fast._touch) > 0  # walls were there to be checked against


def test_indexed_choice_equals_the_exhaustive_one_past_index_rebuilds():
    """A tree big enough that the indexes rebuild while it grows."""
    tree = posed(3000, 11, 600.0)
    same_choices(tree, {}, 120, 11, ExploreSpec())


def test_indexed_choice_equals_the_exhaustive_one_where_walls_cut_most_moves():
    """A dense tree with one wall point in four nodes: a choice takes dozens of candidates,
    and the next one clips as many at once (``hint``)."""
    tree = posed(1500, 5, 150.0)
    fast, ref = pair(ExploreSpec(), first_k=64, hint=True)
    took = []
    for r in range(60):
        a = fast.choose(tree, {}, np.random.default_rng([9, r]))
        assert a == ref.choose(tree, {}, np.random.default_rng([9, r])), f"run {r}"
        took.append(fast._took)
    assert max(took) > 4  # the hint was used: some choice took more than its first batch


#: Puts (``True``) and drops of keys at small integer points: many rebuilds and duplicates.
OPS = st.lists(
    st.tuples(st.booleans(), st.integers(0, 60), st.integers(-5, 5), st.integers(-5, 5)),
    max_size=300,
)


def replayed(ops) -> tuple[Points, dict]:
    """An index (a buffer of 4, so it rebuilds often) after ``ops``, and its live points."""
    ix, live = Points(buffer=4), {}
    for put, key, x, y in ops:
        if put:
            ix.put(key, x, y)
            live[key] = (x, y)
        else:
            ix.drop(key)
            live.pop(key, None)
    return ix, live


@settings(max_examples=40, deadline=None)
@given(
    ops=OPS,
    q=st.tuples(st.integers(-6, 6), st.integers(-6, 6)),
    r=st.floats(0, 12),
)
def test_points_nearest_is_sure_only_when_nothing_else_lies_within_r(ops, q, r):
    """nearest() returns live points only; when it says ``sure``, every live point within
    ``r`` is among them; the nearest live point is among them unless the tree's k nearest
    were all dropped."""
    ix, live = replayed(ops)
    ids, sure = ix.nearest(q, r)
    got = set(ids.tolist())
    assert got <= set(live)
    inside = {key for key, (x, y) in live.items() if np.hypot(x - q[0], y - q[1]) <= r}
    if sure:
        assert inside <= got
    if inside and not got & inside:
        assert not sure


@settings(max_examples=40, deadline=None)
@given(
    ops=OPS,
    q=st.tuples(st.integers(-6, 6), st.integers(-6, 6)),
    k=st.integers(1, 80),
    r=st.floats(0, 12),
)
def test_points_find_every_live_point_they_promise(ops, q, k, r):
    """near() returns every live point nearer than its radius; ball() every one within r;
    never a dropped point, whatever the rebuilds."""
    ix, live = replayed(ops)
    ids, radius = ix.near(q, k)
    got = set(ids.tolist())
    assert len(got) == len(ids) and got <= set(live)
    for key, (x, y) in live.items():
        if np.hypot(x - q[0], y - q[1]) < radius:
            assert key in got
    inside = {key for key, (x, y) in live.items() if np.hypot(x - q[0], y - q[1]) <= r}
    assert inside <= set(ix.ball(q, r).tolist()) <= set(live)


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**16),
    walls=st.integers(257, 900),
    moves=st.integers(8, 40),  # enough that among 257+ walls within 60 mm one move is cut
    spread=st.sampled_from([60.0, 300.0]),
)
def test_clipping_many_moves_through_the_wall_index_equals_clipping_each_against_every_wall(
    seed, walls, moves, spread
):
    """Beyond 256 known walls the indexed choice clips its moves in batches through the wall
    index (growing stretches of each path, the walls near each): every travel is the one the
    reference's clip against every wall gives."""
    spec = ExploreSpec()
    rng = np.random.default_rng(seed)
    tree = posed(moves + 1, seed, spread)
    s = Steered(spec)
    s.choose(tree, {}, np.random.default_rng(0))
    for i in range(walls):
        x, y = rng.uniform(-spread, spread, size=2)
        r = float(rng.choice([12.0, 32.0]))
        s._touch.append((float(x), float(y), r, float(x), float(y)))
    for x, y in rng.uniform(-spread, spread, size=(3, 2)):  # contacts, checked beside
        s._contacts.append((float(x), float(y), 32.0, float(x) + 5.0, float(y)))
    s._sync(set(), s._travel_of(tree))
    w = s._touch_array()
    nodes = rng.integers(0, moves + 1, size=moves).tolist()
    dists = rng.uniform(0.0, spec.max_move_mm, size=moves).tolist()
    turns = rng.choice([0.0, 0.4, -1.9, 2.0], size=moves).tolist()
    got = s._clip_many(nodes, dists, turns, w, s.contacts())
    want = [s._clip(n, d, t, w, s.contacts()) for n, d, t in zip(nodes, dists, turns)]
    assert got == want
    assert any(g < d for g, d in zip(got, dists)) or spread > 100  # some moves were cut


def discrete_pair(spec, territorial=False, first_k=1, hint=False):
    """The indexed discrete directed strategy and its exhaustive reference (with ``hint``,
    the end points are checked against the walls as many at once as the last choice checked)."""
    fast = Directed(spec, territorial)
    fast.first_k, fast.grow_k, fast.scan_below, fast.hint = first_k, 2, 0, hint
    return fast, Directed(spec, territorial, exhaustive=True)


@settings(max_examples=25, deadline=None)
@given(
    nodes=st.integers(2, 400),
    seed=st.integers(0, 2**16),
    spread=st.sampled_from([30.0, 200.0, 800.0]),
    territorial=st.booleans(),
    first_k=st.sampled_from([1, 3, 64]),
    candidates=st.sampled_from([1, 4]),
)
def test_indexed_discrete_choice_equals_the_exhaustive_one_on_random_trees(
    nodes, seed, spread, territorial, first_k, candidates
):
    """The thesis' actions (``actions = [...]``): random trees with walls, refusals, closed
    subtrees and equal end points; the indexed choice is the reference's at every run."""
    spec = ExploreSpec(strategy="directed", continuous=False)
    spec = dataclasses.replace(spec, directed=dataclasses.replace(spec.directed, candidates=candidates))
    tree = posed(nodes, seed, spread)
    fast, ref = discrete_pair(spec, territorial, first_k)
    rng = np.random.default_rng(seed)
    refused = {int(n): {"a6"} for n in rng.integers(0, nodes, size=3)}
    hazards = [int(n) for n in rng.integers(0, nodes, size=4)]
    rng_pose = np.random.default_rng([seed, 2])
    for r in range(30):
        if hazards and r % 5 == 0:
            h = hazards.pop()
            for s in (fast, ref):
                for _ in range(spec.directed.hazard_limit or 1):
                    s.hazard(h)
        a = fast.choose(tree, refused, np.random.default_rng([seed, r]))
        b = ref.choose(tree, refused, np.random.default_rng([seed, r]))
        assert a == b, f"run {r}"
        changed = [a.node]
        if a.actions:
            if r % 7 == 3:
                refused.setdefault(a.node, set()).add(a.actions[0])
            else:
                child = tree.extend([a.actions[0]], a.node)
                x, y, h = fast.predicted(a.node, a.actions[0])
                dx, dy, dh = rng_pose.normal(0.0, (3.0, 3.0, 0.05))
                obs = {"local": bool(rng_pose.random() > 0.15), "back_path": True, "pose": [x + dx, y + dy, h + dh]}
                tree.observe(child, obs)
                changed.append(child)
        for s in (fast, ref):
            s.changed(changed)


def test_indexed_discrete_choice_equals_the_exhaustive_one_with_many_walls():
    """Beyond 256 known walls the indexed discrete choice asks the wall index; unposed nodes
    (all at HOME's pose) make every cost tie, so the order's tie rule (the pair's index)
    decides. With ``hint`` the end points are checked against the wall index in batches."""
    spec = ExploreSpec(strategy="directed", continuous=False)
    for hint in (False, True):
        for many, tree in ((True, posed(3000, 5, 300.0)), (False, synthetic.random_tree(500, seed=3))):
            fast, ref = discrete_pair(spec, first_k=3, hint=hint)
            checked = []
            for r in range(40):
                a = fast.choose(tree, {}, np.random.default_rng([9, r]))
                assert a == ref.choose(tree, {}, np.random.default_rng([9, r])), f"run {r}"
                checked.append(fast._checked)
            if many:
                assert len(fast.walls()) > 256
                assert max(checked) > 1  # some choice checked several end points


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_indexed_discrete_choice_equals_the_exhaustive_one_with_learned_motion(seed):
    """With motion learned from the tree's poses (random here, so an action's bearing is not
    half its turn), the indexed choice predicts end points as the scan does and is its choice."""
    spec = ExploreSpec(strategy="directed", continuous=False)
    names = spec.space().names
    fast = Directed(spec, motion=Learned(names))
    fast.first_k, fast.grow_k, fast.scan_below = 1, 2, 0
    ref = Directed(spec, exhaustive=True, motion=Learned(names))
    tree = posed(300, seed, 200.0)
    for r in range(20):
        a = fast.choose(tree, {}, np.random.default_rng([seed, r]))
        assert a == ref.choose(tree, {}, np.random.default_rng([seed, r])), f"run {r}"
    table = fast.model.table(names)
    assert not np.allclose(table[:, 2], table[:, 1] / 2)  # the case the test is for
