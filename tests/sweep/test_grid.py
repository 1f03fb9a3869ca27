"""Grid and seeds: parsing, short forms, ranges, expansion order and run keys."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pathrev.errors import UsageError
from pathrev.sweep.grid import (
    SHORT_FORMS,
    Axis,
    expand,
    parse_axis,
    parse_grid,
    parse_range,
    parse_seeds,
    parse_value,
    run_key,
)


@pytest.mark.parametrize("short", sorted(SHORT_FORMS))
def test_short_forms_name_the_local_table(short):
    """Each thesis name is a short form for the [local] key of the same name."""
    assert parse_axis(f"{short}=1").key == f"local.{short}"


@pytest.mark.parametrize(
    ("text", "values"),
    [
        ("local.eps_rev=50,100,inf", (50, 100, math.inf)),
        ("local.join=median,mean", ("median", "mean")),
        ("local.cluster=true,false", (True, False)),
        ("local.components=[front, rear],[0, 1, 2, 3]", (["front", "rear"], [0, 1, 2, 3])),
        ('local.d_rev="euclidean",rise', ("euclidean", "rise")),
        ("local.percentile=0:100:50,75", (0, 50, 100, 75)),
        ("local.alpha=0.1:0.3:0.1", (0.1, 0.2, 0.3)),
    ],
    ids=[
        "numbers-inf",
        "words",
        "booleans",
        "lists",
        "quoted-and-bare",
        "range-plus-value",
        "float-range",
    ],
)
def test_values_parse_as_toml_or_words(text, values):
    """Values are TOML values, bare words, bracketed lists or START:STOP:STEP ranges."""
    assert parse_axis(text).values == values


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("eps_rev", "expected KEY=V1,V2"),
        ("eps_rev=", "no values"),
        ("eps_rev=1,,2", "an empty value"),
        ("eps_rev=1,1", "listed twice"),
        ("eps_rev=100:50:10", "is empty"),
        ("eps_rev=0:100:0", "STEP must be > 0"),
        ("eps_rev=0:x:1", "not a finite number"),
        ("eps_rv=1", "unknown grid key 'eps_rv'"),
        ("=1", "expected KEY=V1,V2"),
    ],
    ids=[
        "no-equals",
        "no-values",
        "empty-item",
        "duplicate",
        "empty-range",
        "zero-step",
        "bad-bound",
        "unknown-short-key",
        "no-key",
    ],
)
def test_bad_grid_is_a_usage_error(text, message):
    """A malformed --grid is a UsageError whose one line says what is wrong."""
    with pytest.raises(UsageError, match=message) as info:
        parse_axis(text)
    assert "\n" not in str(info.value)


def test_a_key_given_twice_is_an_error():
    """The same key twice (even once as a short form) would make duplicate runs."""
    with pytest.raises(UsageError, match="more than once"):
        parse_grid(["eps_rev=1", "local.eps_rev=2"])


@pytest.mark.parametrize(
    ("text", "seeds"),
    [("0-4", (0, 1, 2, 3, 4)), ("7", (7,)), ("0-1,5,8-9", (0, 1, 5, 8, 9)), ("3-3", (3,))],
    ids=["range", "single", "list", "one-long-range"],
)
def test_seeds(text, seeds):
    """Seeds are A-B inclusive, single seeds, or lists of them."""
    assert parse_seeds(text) == seeds


@pytest.mark.parametrize(
    "text",
    ["5-3", "x", "-1", "1-2,2", ""],
    ids=["empty-range", "word", "negative", "duplicate", "blank"],
)
def test_bad_seeds(text):
    """Bad --seeds, including an empty range, is a UsageError."""
    with pytest.raises(UsageError, match="seeds="):
        parse_seeds(text)


@given(
    st.lists(st.lists(st.integers(-1000, 1000), min_size=1, max_size=4, unique=True), max_size=3),
    st.lists(st.integers(0, 50), min_size=1, max_size=4, unique=True),
)
def test_expansion_is_the_full_product_in_order(value_lists, seeds):
    """Expansion: every combination once, first key slowest, seeds innermost; keys are unique."""
    axes = [Axis(f"local.k{i}", tuple(vs)) for i, vs in enumerate(value_lists)]
    points = expand(axes, tuple(seeds))
    assert len(points) == math.prod(len(vs) for vs in value_lists) * len(seeds)
    assert [p.seed for p in points[: len(seeds)]] == seeds
    assert len({p.key for p in points}) == len(points)
    combos = [p.params for p in points[:: len(seeds)]]
    assert all(p.params == combos[i // len(seeds)] for i, p in enumerate(points))
    indices = [tuple(a.values.index(v) for a, (_, v) in zip(axes, c)) for c in combos]
    assert all(a < b for a, b in itertools.pairwise(indices))  # lexicographic: first key slowest


@given(
    st.lists(
        st.tuples(st.sampled_from(["local.eps_rev", "local.join"]), st.integers()), max_size=2
    ),
    st.integers(0, 10**6),
)
def test_run_key_is_a_function_of_parameters_and_seed(params, seed):
    """The run key is the same for equal inputs and names the seed."""
    params = tuple(params)
    assert run_key(params, seed) == run_key(tuple(params), seed)
    assert run_key(params, seed).startswith(f"s{seed}-")
    assert run_key(params, seed) != run_key(params, seed + 1)


def test_int_and_float_values_are_distinct_runs():
    """100 and 100.5 differ; 100 and 100 agree (the key hashes canonical JSON)."""
    assert run_key((("local.eps_rev", 100),), 0) != run_key((("local.eps_rev", 100.5),), 0)


@given(st.floats(-1e6, 1e6, allow_nan=False), st.floats(0.01, 1e3))
def test_range_ends_within_stop(start, step):
    """A range starts at START, steps by STEP and never passes STOP."""
    stop = start + 5 * step
    values = parse_range(f"{start!r}:{stop!r}:{step!r}", "x")
    assert values[0] == pytest.approx(start)
    assert all(v <= stop + 1e-6 * max(1.0, abs(stop)) for v in values)
    assert len(values) in (5, 6)


def test_parse_value_keeps_bare_words():
    """A word that is not TOML is a string, whitespace trimmed."""
    assert parse_value("  nearest ") == "nearest"
