"""PredictorParams: the thesis' defaults, and bad values named."""

from __future__ import annotations

import math

import pytest

from pathrev.predictors import PredictorParams


def test_defaults_are_the_thesis_1d_setup():
    """Defaults: Euclidean, eps_orig 1000, eps_rev 100, eps_dest inf, alpha 0.1, 6 regions, 1D."""
    p = PredictorParams()
    assert (p.d_orig, p.d_rev) == ("euclidean", "euclidean")
    assert (p.eps_orig, p.eps_rev, p.eps_dest) == (1000.0, 100.0, math.inf)
    assert (p.alpha, p.regions, p.sensor_max, p.components) == (0.1, 6, 1023.0, (0, 1))
    assert p == PredictorParams.thesis(1)


def test_thesis_2d_setup():
    """2D: all four sensors, eps_orig 10000, eps_rev 2200 (§5.1)."""
    p = PredictorParams.thesis(2)
    assert (p.components, p.eps_orig, p.eps_rev) == (None, 10000.0, 2200.0)


def test_move_test_follows_rev_unless_set():
    """d_move and eps_move default to d_rev and eps_rev, also after a replace (§3.6)."""
    p = PredictorParams(eps_rev=50, d_rev="manhattan")
    assert (p.move_metric, p.move_threshold) == ("manhattan", 50.0)
    q = p.replace(eps_rev=70)
    assert q.move_threshold == 70.0
    assert PredictorParams(eps_move=5, d_move="rise").move_threshold == 5.0


def test_components_and_numbers_are_normalised():
    """A list of components becomes a tuple; integers become floats; inf is allowed."""
    p = PredictorParams(components=[2, 0], eps_orig=math.inf, alpha=1, percentile=0)
    assert p.components == (2, 0) and p.eps_orig == math.inf
    assert isinstance(p.alpha, float) and p.join_percentile == 50.0


BAD = [
        ({"d_orig": "rise"}, "unknown d_orig metric 'rise'"),
        ({"d_rev": "cosine"}, "unknown d_rev metric 'cosine'"),
        ({"d_move": "l3"}, "unknown d_move metric 'l3'"),
        ({"eps_orig": -1}, "eps_orig: a threshold must be >= 0 or inf, got -1"),
        ({"eps_rev": math.nan}, "eps_rev: a threshold must be >= 0 or inf, got nan"),
        ({"eps_move": -0.5}, "eps_move: a threshold must be >= 0 or inf, got -0.5"),
        ({"eps_dest": 10}, "eps_dest must be inf"),
        ({"alpha": 0}, "alpha must be in \\(0, 1\\], got 0"),
        ({"alpha": 1.5}, "alpha must be in \\(0, 1\\], got 1.5"),
        ({"regions": 0}, "regions must be an integer >= 1, got 0"),
        ({"sensor_max": math.inf}, "sensor_max must be a finite number > 0, got inf"),
        ({"select": "best"}, "unknown select 'best'"),
        ({"k": 0}, "k must be an integer >= 1, got 0"),
        ({"join": "mode"}, "unknown join 'mode'"),
        ({"percentile": 101}, "percentile must be in \\[0, 100\\], got 101"),
        ({"on_unknown": "guess"}, "unknown on_unknown 'guess'"),
        ({"memory": "octree"}, "unknown memory 'octree'"),
        ({"components": ()}, "components must be indices >= 0, at least one"),
        ({"components": (0, -1)}, "components must be indices >= 0"),
        ({"components": (1, 1)}, "components must not repeat"),
        ({"components": "front"}, "components must be a sequence of indices"),
        ({"cluster": "yes"}, "cluster must be true or false, got 'yes'"),
        ({"cluster_gap": -2}, "cluster_gap: a threshold must be >= 0"),
        ({"move_fraction": 0}, "move_fraction must be in \\(0, 1\\] or None, got 0"),
]


@pytest.mark.parametrize(
    "kwargs, message", BAD, ids=[",".join(f"{k}={v!r}" for k, v in kw.items()) for kw, _ in BAD]
)
def test_bad_params_are_named(kwargs, message):
    """Each bad parameter raises ValueError whose message names the parameter and the value."""
    with pytest.raises(ValueError, match=message):
        PredictorParams(**kwargs)


def test_from_dict_rejects_unknown_keys():
    """A mapping with an unknown key is an error naming the key; known keys are validated."""
    assert PredictorParams.from_dict({"k": 3}).k == 3
    with pytest.raises(ValueError, match="unknown predictor parameter 'epsilon'"):
        PredictorParams.from_dict({"epsilon": 1})
    with pytest.raises(ValueError, match="k must be"):
        PredictorParams.from_dict({"k": -3})


def test_thesis_rejects_other_dimensions():
    """Only the 1D and 2D setups exist."""
    with pytest.raises(ValueError, match="dimension must be 1 or 2, got 3"):
        PredictorParams.thesis(3)
