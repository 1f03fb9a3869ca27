"""Laws of the composed predictors' parts: joining, clustering, regions."""

from __future__ import annotations

import itertools
import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from pathrev.predictors import PredictorParams
from pathrev.predictors.composed import Regions, Reward, largest_cluster, percentile

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)
values = st.lists(finite, min_size=1, max_size=12).map(sorted)
qs = st.floats(min_value=0, max_value=100)


@given(values, qs, qs)
def test_percentile_is_monotone_and_bounded(vals, q1, q2):
    """A percentile lies between the min and the max and never decreases with q."""
    lo, hi = sorted((q1, q2))
    a, b = percentile(vals, lo), percentile(vals, hi)
    assert vals[0] <= a <= b <= vals[-1]


@given(values, qs)
def test_percentile_agrees_with_numpy(vals, q):
    """On finite values the percentile is numpy's linear interpolation."""
    assert math.isclose(percentile(vals, q), float(np.percentile(vals, q)), rel_tol=1e-9,
                        abs_tol=1e-6)


@given(st.lists(finite, min_size=1, max_size=5).map(sorted), st.integers(1, 4))
def test_infinite_values_pull_high_percentiles_to_inf(vals, n_inf):
    """With inf values appended (weak holds), the max is inf and the min stays finite."""
    full = vals + [math.inf] * n_inf
    assert percentile(full, 100) == math.inf
    assert percentile(full, 0) == vals[0]


@given(values, st.floats(min_value=0, max_value=1e5), st.booleans())
def test_largest_cluster_is_a_maximal_run(vals, gap, worse_high):
    """The cluster is a contiguous run with inner gaps <= gap, as large as any other such run."""
    c = largest_cluster(vals, gap, worse_high)
    i = vals.index(c[0])
    assert vals[i : i + len(c)] == c
    assert all(b - a <= gap for a, b in itertools.pairwise(c))
    runs, run = [], [vals[0]]
    for a, b in itertools.pairwise(vals):
        if b - a > gap:
            runs.append(run)
            run = [b]
        else:
            run.append(b)
    runs.append(run)
    assert len(c) == max(map(len, runs))


@given(st.lists(st.floats(min_value=-50, max_value=2000), min_size=4, max_size=4),
       st.integers(0, 3), st.floats(min_value=0, max_value=500))
def test_regions_are_monotone_and_in_range(state, axis, bump):
    """Each region index lies in [0, regions) and does not decrease as its sensor rises."""
    params = PredictorParams(components=None)
    reg = Regions(params, Reward(params)).region
    a = reg(state)
    raised = list(state)
    raised[axis] += bump
    b = reg(raised)
    assert all(0 <= i < params.regions for i in a + b)
    assert b[axis] >= a[axis]
    assert all(a[j] == b[j] for j in range(4) if j != axis)
