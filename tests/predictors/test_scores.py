"""Scores that a base rate cannot fake (pathrev.predictors.scores)."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from pathrev.predictors.scores import score

outcomes = st.lists(st.booleans(), min_size=1, max_size=60)


@given(outcomes, st.sampled_from([True, False]))
def test_constant_predictor_scores_one_half(outs, constant):
    """Any constant predictor has balanced accuracy 0.5 when both outcomes occur."""
    s = score([constant] * len(outs), outs)
    if any(outs) and not all(outs):
        assert s.balanced_accuracy == 0.5
    assert 0.0 <= s.success_rate <= 1.0


@given(outcomes)
def test_perfect_predictor_scores_one(outs):
    """A predictor that is always right scores 1 on every figure; its Brier score is 0."""
    s = score(list(outs), outs, values=[1.0 if o else -1.0 for o in outs])
    assert s.success_rate == 1.0 and s.balanced_accuracy == 1.0 and s.brier == 0.0
    if not all(outs):
        assert s.precision == 1.0 and s.recall == 1.0


@given(st.lists(st.tuples(st.sampled_from([True, False, None]), st.booleans()), min_size=1))
def test_counts_add_up(pairs):
    """Predictions and abstentions add up to the scored actions; an abstention is never correct."""
    preds = [p for p, _ in pairs]
    outs = [o for _, o in pairs]
    s = score(preds, outs)
    assert s.predictions + s.abstentions == s.scored == len(pairs)
    assert s.correct <= s.predictions
    assert s.success_rate == s.correct / s.scored
    flipped = score([None if p is None else not p for p in preds], outs)
    if s.balanced_accuracy is not None and s.abstentions == 0 and any(outs) and not all(outs):
        assert abs(s.balanced_accuracy + flipped.balanced_accuracy - 1.0) < 1e-12
