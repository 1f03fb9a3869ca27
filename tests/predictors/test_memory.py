"""The nearest-experience memories: the indexed search against the plain scan, and both
against a from-the-definition brute force."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pathrev.predictors.memory import IndexedMemory, LinearMemory, _distance, _distances, memory

METRICS = ["euclidean", "manhattan"]


def brute(points, q, metric, components, radius):
    """Every (distance, index) within radius, by the definition: nearest, ties newest first."""
    comps = range(len(q)) if components is None else components
    hits = []
    for i, p in enumerate(points):
        if metric == "euclidean":
            d = math.sqrt(sum((float(p[c]) - float(q[c])) ** 2 for c in comps))
        else:
            d = sum(abs(float(p[c]) - float(q[c])) for c in comps)
        if d <= radius:
            hits.append((d, i))
    return sorted(hits, key=lambda h: (h[0], -h[1]))


# Small integer grids make duplicates and ties in distance common.
coords = st.integers(min_value=0, max_value=4).map(float) | st.sampled_from([0.5, 2.25, 1e3])
dims = st.integers(min_value=1, max_value=4)


@st.composite
def workloads(draw):
    dim = draw(dims)
    point = st.tuples(*[coords] * dim)
    points = draw(st.lists(point, min_size=0, max_size=60))
    queries = draw(st.lists(point, min_size=1, max_size=6))
    comps = draw(
        st.none() | st.lists(st.integers(0, dim - 1), min_size=1, max_size=dim, unique=True)
    )
    metric = draw(st.sampled_from(METRICS))
    radius = draw(st.sampled_from([0.0, 1.0, math.sqrt(2), 2.0, 2.5, math.inf]))
    k = draw(st.integers(min_value=1, max_value=8))
    buffer = draw(st.integers(min_value=1, max_value=8))
    # The size rule: scan below this many distinct points (0: trees from the first point).
    scan = draw(st.sampled_from([0, 1, 7, 30, None]))
    comps = None if comps is None else tuple(comps)
    return dim, points, queries, comps, metric, radius, k, (buffer, scan)


def fill(points, metric, comps, sizes):
    buffer, scan = sizes
    lin = LinearMemory(metric, comps)
    idx = IndexedMemory(metric, comps, buffer=buffer, scan_below=scan)
    for i, p in enumerate(points):
        assert lin.add(p, f"v{i}") == idx.add(p, f"v{i}") == i
    return lin, idx


@settings(max_examples=300, deadline=None)
@given(workloads())
def test_indexed_equals_linear(w):
    """Indexed and linear memories give identical hits (distances, indices, values, order)."""
    _, points, queries, comps, metric, radius, k, buffer = w
    lin, idx = fill(points, metric, comps, buffer)
    for q in queries:
        assert idx.within(q, radius) == lin.within(q, radius)
        assert idx.nearest(q, k, radius) == lin.nearest(q, k, radius)
        assert idx.recent(q, k, radius) == lin.recent(q, k, radius)


@settings(max_examples=200, deadline=None)
@given(workloads())
def test_linear_follows_the_definition(w):
    """The linear scan returns exactly the definition's hits: within, first k, k most recent."""
    _, points, queries, comps, metric, radius, k, _ = w
    lin = LinearMemory(metric, comps)
    lin.extend(points, range(len(points)))
    for q in queries:
        expected = brute(points, q, metric, comps, radius)
        got = lin.within(q, radius)
        assert [(d, i) for d, i, _ in got] == expected
        assert all(v == i for _, i, v in got)
        assert [(d, i) for d, i, _ in lin.nearest(q, k, radius)] == expected[:k]
        newest = sorted(expected, key=lambda h: -h[1])[:k]
        recent = [(d, i) for d, i, _ in lin.recent(q, k, radius)]
        assert recent == sorted(newest, key=lambda h: (h[0], -h[1]))


@settings(max_examples=100, deadline=None)
@given(
    st.lists(st.tuples(coords, coords), min_size=1, max_size=80),
    st.lists(st.tuples(coords, coords), min_size=1, max_size=5),
    st.integers(1, 6),
    st.sampled_from(METRICS),
)
def test_interleaved_adds_and_queries_agree(points, queries, k, metric):
    """Queries between adds (across buffer flushes and tree rebuilds) agree with the scan."""
    lin, idx = LinearMemory(metric), IndexedMemory(metric, buffer=3, scan_below=5)
    for i, p in enumerate(points):
        lin.add(p, i)
        idx.add(p, i)
        for q in queries:
            assert idx.nearest(q, k, 2.0) == lin.nearest(q, k, 2.0)
            assert idx.within(q, 1.0) == lin.within(q, 1.0)


@settings(max_examples=300, deadline=None)
@given(
    st.integers(1, 9).flatmap(
        lambda dim: st.tuples(
            st.lists(
                st.tuples(*[st.floats(-1e6, 1e6, allow_subnormal=True)] * dim),
                min_size=1,
                max_size=40,
            ),
            st.tuples(*[st.floats(-1e6, 1e6)] * dim),
        )
    ),
    st.sampled_from([1, 2]),
)
def test_one_row_and_many_rows_give_the_same_distance(rows_q, p):
    """The plain-Python distance of a row equals the vectorised one, bit for bit, whatever the
    number of rows computed together (any floats, any dimension)."""
    rows, q = rows_q
    qc = np.array(q)[:, None]
    many = _distances(np.array(rows).T, qc, p).tolist()
    alone = [_distances(np.array([r]).T, qc, p)[0] for r in rows]
    assert many == alone == [_distance(r, q, p) for r in rows]


@pytest.mark.parametrize("metric", METRICS)
@pytest.mark.parametrize("size", [3000, 10_000])
def test_large_random_memories_agree(metric, size):
    """On sensor-like points (heavy repeats), scanned or in trees (the size rule), both
    memories answer 200 queries alike."""
    rng = np.random.default_rng(7)
    floor = rng.integers(0, 12, size=(size, 4))
    spread = rng.integers(0, 1024, size=(size, 4))
    pts = np.where(rng.random((size, 1)) < 0.6, floor, spread).astype(float)
    lin, idx = LinearMemory(metric), IndexedMemory(metric)
    for i, p in enumerate(pts):
        lin.add(p, i)
        idx.add(p, i)
    for q in rng.integers(0, 1024, size=(100, 4)).tolist() + floor[:100].tolist():
        assert idx.nearest(q, 5, 1000.0) == lin.nearest(q, 5, 1000.0)
        assert idx.within(q, 25.0) == lin.within(q, 25.0)
        assert idx.recent(q, 3, 300.0) == lin.recent(q, 3, 300.0)


def test_ties_go_to_the_newest():
    """Among experiences at the same distance, the most recent are selected first."""
    for mem in (LinearMemory(), IndexedMemory(buffer=2, scan_below=0)):
        for i in range(10):
            mem.add((0.0, 0.0), i)
        assert [v for _, _, v in mem.nearest((0, 0), 3)] == [9, 8, 7]


def test_components_select_what_the_distance_sees():
    """Only the chosen components count: states differing elsewhere are at distance 0."""
    for mem in (LinearMemory(components=(0, 1)), IndexedMemory(components=(0, 1))):
        mem.add((10, 20, 999, 999), "a")
        assert mem.nearest((10, 20, 0, 0), 1) == [(0.0, 0, "a")]


def test_empty_memory_answers_nothing():
    """An empty memory has no hits for any query."""
    for mem in (LinearMemory(), IndexedMemory()):
        assert mem.within((0, 0)) == mem.nearest((0, 0), 3) == mem.recent((0, 0), 3) == []
        assert len(mem) == 0


@pytest.mark.parametrize("kind", ["linear", "indexed"])
@pytest.mark.parametrize(
    "call, message",
    [
        (lambda m: m.within((0, 0), -1), "radius must be >= 0"),
        (lambda m: m.within((0, 0), math.nan), "radius must be >= 0"),
        (lambda m: m.nearest((0, 0), 0), "k must be an integer >= 1, got 0"),
        (lambda m: m.recent((0, 0), 2.5), "k must be an integer >= 1, got 2.5"),
        (lambda m: m.add((0, 0, 0), 1), "dimension 3 in a memory of dimension 2"),
        (lambda m: m.add((0, math.nan), 1), "must not contain NaN"),
        (lambda m: m.add("ab", 1), "a point must be a sequence of numbers"),
    ],
    ids=["negative-radius", "nan-radius", "k-zero", "k-float", "dimension", "nan", "text"],
)
def test_bad_queries_are_named(kind, call, message):
    """Bad radii, k, dimensions and points raise ValueError naming the value."""
    mem = memory(kind)
    mem.add((1, 2), 0)
    with pytest.raises(ValueError, match=message):
        call(mem)


def test_unknown_metric_and_components_out_of_range():
    """An unknown metric and components beyond the point's dimension are named."""
    with pytest.raises(ValueError, match="unknown memory metric 'rise'"):
        IndexedMemory("rise")
    with pytest.raises(ValueError, match=r"components \(0, 5\) out of range"):
        LinearMemory(components=(0, 5)).add((1, 2), 0)


def test_bad_scan_size_is_named():
    """A size rule that is not a whole number >= 0 is refused, naming the argument."""
    for bad in (-1, 2.5, True):
        with pytest.raises(ValueError, match="scan_below must be an integer >= 0"):
            IndexedMemory(scan_below=bad)


@pytest.mark.parametrize("scan_below", [0, 10, 10_000])
def test_the_size_rule_changes_no_answer(scan_below):
    """Scanned, in trees, or one kind each (a radius search uses the trees from a quarter of
    the size the k-nearest one does): the answers are those of the scan."""
    rng = np.random.default_rng(3)
    pts = rng.integers(0, 6, size=(3000, 3)).astype(float)
    lin, idx = LinearMemory(), IndexedMemory(buffer=64, scan_below=scan_below)
    for i, p in enumerate(pts.tolist()):
        lin.add(p, i)
        idx.add(p, i)
        if i % 97 == 0:
            q = rng.integers(0, 6, size=3).tolist()
            assert idx.nearest(q, 4, 3.0) == lin.nearest(q, 4, 3.0)
            assert idx.within(q, 1.5) == lin.within(q, 1.5)


def test_a_pickled_memory_answers_alike():
    """An indexed memory with both trees and a buffer survives pickling: same answers."""
    import pickle

    rng = np.random.default_rng(11)
    pts = rng.integers(0, 8, size=(400, 3)).astype(float)
    mem = IndexedMemory(buffer=16, scan_below=32)
    for i, p in enumerate(pts.tolist()):
        mem.add(p, i)
        if i % 50 == 0:
            mem.nearest(p, 3)  # builds the trees as it goes
    assert mem._big is not None and mem._small is not None and mem._indexed < len(mem._members)
    copy = pickle.loads(pickle.dumps(mem))
    for q in rng.integers(0, 8, size=(30, 3)).tolist():
        assert copy.nearest(q, 4, 3.0) == mem.nearest(q, 4, 3.0)
        assert copy.within(q, 1.5) == mem.within(q, 1.5)
