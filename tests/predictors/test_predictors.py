"""Each predictor on small synthetic streams where the right answer is known."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pathrev.predictors import AXES, NAMES, PredictorParams, Transition, build, build_all
from pathrev.predictors.composed import percentile, reward
from pathrev.theory.actions import action

FREE = (0.0, 0.0, 0.0, 0.0)
LEARNERS = ("IRR", "REW", "REW2", "RL", "RL2", "IRR-strong")


def step(role, name, before, after, collided=False, achieved=None):
    a = action(name)
    return Transition(role, before, a, after, a.wheels, a.wheels if achieved is None else achieved,
                      collided)


def cycle(p, s0, s1, s2, hit=False, name="a1", back="a4", achieved=None):
    """Teach ``p`` one action/counter pair (s0 -a-> s1 -back-> s2)."""
    p.observe(step("action", name, s0, s1, hit, achieved))
    p.observe(step("counter", back, s1, s2, False, achieved))


def wall_stream(n, seed=0):
    """a1 collides (and is irreversible) exactly when front > 500; every other move succeeds."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        front = float(rng.integers(0, 1024))
        rear = float(rng.integers(0, 300))
        s0 = (front, rear, 0.0, 0.0)
        hit = front > 500
        s1 = (min(1023.0, front + 150), rear, 0.0, 0.0)
        s2 = (max(0.0, front - 250), rear, 0.0, 0.0) if hit else s0
        out.append(step("action", "a1", s0, s1, hit, (100, 100) if hit else None))
        out.append(step("counter", "a4", s1, s2))
        out.append(step("explore", "a2", s2, s2))
    return out


# -- IRR ----------------------------------------------------------------------------------


def test_irr_learns_that_a1_fails_near_the_wall(run):
    """IRR trained where a1 collides beyond front 500 predicts failure there, success elsewhere."""
    irr = build("IRR", PredictorParams(), 0)
    rate, _ = run(irr, wall_stream(400), roles=("action",))
    assert rate > 0.9
    assert irr.predict((900.0, 100.0, 0.0, 0.0), "a1") is False
    assert irr.predict((100.0, 100.0, 0.0, 0.0), "a1") is True


def test_irr_compares_the_joined_value_with_eps_rev():
    """v = d_rev(s0, s2) is compared with eps_rev, not eps_orig: at eps_rev 100, 101 fails."""
    for d, expected in ((99.0, True), (100.0, True), (101.0, False)):
        irr = build("IRR", PredictorParams(k=1), 0)
        cycle(irr, FREE, FREE, (d, 0.0, 0.0, 0.0))
        assert irr.predict(FREE, "a1") is expected
        assert irr.value(FREE, "a1") == d


def test_irr_abstains_beyond_eps_orig_and_for_unseen_actions():
    """No reversibility with d_orig(S, s0) <= eps_orig, or none for this action: None (§5.1.2)."""
    irr = build("IRR", PredictorParams(eps_orig=50), 0)
    cycle(irr, FREE, FREE, FREE)
    assert irr.predict((40.0, 0.0, 0.0, 0.0), "a1") is True
    assert irr.predict((60.0, 0.0, 0.0, 0.0), "a1") is None
    assert irr.predict(FREE, "a2") is None


def test_irr_learns_only_from_the_forward_action_of_a_pair():
    """IRR files a reversibility under its forward action only; explore moves teach it nothing."""
    irr = build("IRR", PredictorParams(), 0)
    irr.observe(step("explore", "a1", FREE, FREE))
    irr.observe(step("explore", "a4", FREE, FREE))
    assert irr.predict(FREE, "a1") is None
    cycle(irr, FREE, FREE, FREE)
    assert irr.predict(FREE, "a1") is True
    assert irr.predict(FREE, "a4") is None


@pytest.mark.parametrize(
    "select, expected",
    [("nearest", True), ("within", False), ("count", False)],
    ids=["nearest", "within", "count"],
)
def test_selection_methods(select, expected):
    """nearest takes the k nearest; within all within eps_orig; count the k most recent."""
    p = PredictorParams(select=select, k=1, join="mean")
    irr = build("IRR", p, 0)
    cycle(irr, (10.0, 0, 0, 0), FREE, (10.0, 0, 0, 0))  # near the query, holds
    for _ in range(3):
        cycle(irr, (300.0, 0, 0, 0), FREE, (800.0, 0, 0, 0))  # farther, fails
    assert irr.predict(FREE, "a1") is expected


@pytest.mark.parametrize(
    "join, pct, expected",
    [("median", 50, False), ("mean", 50, False), ("percentile", 0, True),
     ("percentile", 100, False), ("percentile", 30, True), ("percentile", 40, False)],
    ids=["median", "mean", "p0-min", "p100-max", "p30", "p40"],
)
def test_join_methods(join, pct, expected):
    """Joining d_rev values 0, 0, 300, 300, 300 by median/mean/percentile decides the verdict."""
    irr = build("IRR", PredictorParams(k=5, join=join, percentile=pct), 0)
    for d in (0.0, 0.0, 300.0, 300.0, 300.0):
        cycle(irr, FREE, FREE, (d, 0, 0, 0))
    assert irr.predict(FREE, "a1") is expected


def test_percentile_matches_numpy():
    """The pure-Python percentile equals numpy's linear interpolation on finite values."""
    rng = np.random.default_rng(0)
    for _ in range(200):
        vals = sorted(rng.normal(0, 100, rng.integers(1, 9)).tolist())
        q = float(rng.uniform(0, 100))
        assert percentile(vals, q) == pytest.approx(float(np.percentile(vals, q)), rel=1e-12)


def test_cluster_keeps_the_largest_group():
    """With cluster, three failing reversibilities outvote two holding ones even at percentile 0."""
    p = PredictorParams(k=5, join="percentile", percentile=0, cluster=True)
    irr = build("IRR", p, 0)
    for d in (0.0, 10.0, 400.0, 420.0, 430.0):
        cycle(irr, FREE, FREE, (d, 0, 0, 0))
    assert irr.value(FREE, "a1") == 400.0
    assert irr.predict(FREE, "a1") is False


# -- IRR-strong and jams ------------------------------------------------------------------


def test_irr_strong_flags_a_jam_that_irr_calls_reversible():
    """A jam (s0 = s1 = s2, wheels stalled, collided) holds for IRR, not strongly for IRR-strong."""
    irr, strong = build("IRR"), build("IRR-strong")
    s = (300.0, 200.0, 0.0, 0.0)
    for p in (irr, strong):
        cycle(p, s, s, s, hit=True, achieved=(0, 0))
    assert irr.predict(s, "a1") is True
    assert strong.predict(s, "a1") is False


def test_irr_strong_trusts_free_space_moves():
    """Sensors unchanged but wheels turning (free space) is a real reversal for IRR-strong."""
    strong = build("IRR-strong")
    cycle(strong, FREE, FREE, FREE)
    assert strong.predict(FREE, "a1") is True


def test_irr_strong_sensor_only_test_needs_the_sensors_to_move():
    """With move_fraction None (the sensors-only test of §3.6) a free-space reversal is weak."""
    strong = build("IRR-strong", PredictorParams(move_fraction=None))
    cycle(strong, FREE, FREE, FREE)
    assert strong.predict(FREE, "a1") is False
    moved = (200.0, 0.0, 0.0, 0.0)
    strong2 = build("IRR-strong", PredictorParams(move_fraction=None))
    cycle(strong2, FREE, moved, FREE)
    assert strong2.predict(FREE, "a1") is True


def test_jam_period_irr_drops_reward_learners_and_irr_strong_hold(corridor, run):
    """In a jam IRR keeps predicting success; REW, REW2, IRR-strong see the failures (§5.1.2)."""
    world = corridor(seed=4, noise=0)
    names = ("IRR", "REW", "REW2", "IRR-strong")
    preds = build_all(names, PredictorParams(), 0)
    warmup = world.cycles(400)
    for p in preds.values():
        run(p, warmup)
    world.jam = True
    jam = world.cycles(60)
    rates = {n: run(p, jam)[0] for n, p in preds.items()}
    assert rates["IRR"] < 0.3
    for n in ("REW", "REW2", "IRR-strong"):
        assert rates[n] >= 0.7 and rates[n] > rates["IRR"] + 0.5, (n, rates)


# -- REW, REW2 ----------------------------------------------------------------------------


def test_rew_stores_both_triplets_of_a_reversibility():
    """REW learns the action's and the counter's rewards when the pair completes, not before."""
    rew = build("REW")
    s1 = (500.0, 0.0, 0.0, 0.0)
    rew.observe(step("action", "a1", FREE, s1))
    assert rew.predict(FREE, "a1") is None
    rew.observe(step("counter", "a4", s1, FREE, collided=True, achieved=(-100, -100)))
    assert rew.predict(FREE, "a1") is True  # +6
    assert rew.predict(s1, "a4") is False  # -4
    assert rew.value(s1, "a4") == pytest.approx(-4.0)


def test_rew2_learns_every_step_including_explore():
    """REW2 learns from an explore move at once; REW does not learn from it at all."""
    rew, rew2 = build("REW"), build("REW2")
    for p in (rew, rew2):
        p.observe(step("explore", "a2", FREE, FREE))
    assert rew.predict(FREE, "a2") is None
    assert rew2.predict(FREE, "a2") is True


def test_rew_predicts_success_only_for_positive_rewards():
    """A joined reward of exactly 0 (a collision with no wheel error) predicts failure."""
    rew2 = build("REW2", PredictorParams(k=1))
    rew2.observe(step("explore", "a1", FREE, FREE, collided=True))
    assert rew2.value(FREE, "a1") == 0.0
    assert rew2.predict(FREE, "a1") is False


@pytest.mark.parametrize("name", ["REW", "REW2"])
def test_reward_learners_learn_the_wall(name, run):
    """REW and REW2 learn a1's failures near the wall on the wall stream."""
    p = build(name)
    rate, _ = run(p, wall_stream(400), roles=("action",))
    assert rate > 0.9
    assert p.predict((900.0, 100.0, 0.0, 0.0), "a1") is False
    assert p.predict((100.0, 100.0, 0.0, 0.0), "a1") is True


# -- RL, RL2 ------------------------------------------------------------------------------


def test_reward_signs():
    """A success earns (|w_L|+|w_R|-e_L-e_R)/100 > 0; a collision -(e_L+e_R)/100 < 0."""
    ok = step("action", "a2", FREE, FREE, achieved=(90, 100))
    bad = step("action", "a1", FREE, FREE, collided=True, achieved=(200, 100))
    assert reward(ok) == pytest.approx((200 - 10) / 100)
    assert reward(bad) == pytest.approx(-(100 + 200) / 100)


def test_rl_q_accumulates_alpha_times_reward():
    """Q <- alpha*r + Q (not TD): its sign after successes and collisions decides the prediction."""
    rl = build("RL", PredictorParams(alpha=0.1))
    assert rl.predict(FREE, "a1") is None  # Q = 0
    rl.observe(step("explore", "a1", FREE, FREE))  # r = +6
    assert rl.value(FREE, "a1") == pytest.approx(0.6)
    assert rl.predict(FREE, "a1") is True
    for _ in range(2):  # r = -4 each
        rl.observe(step("action", "a1", FREE, FREE, collided=True, achieved=(100, 100)))
    assert rl.value(FREE, "a1") == pytest.approx(0.1 * (6 - 8))
    assert rl.predict(FREE, "a1") is False


def test_rl_regions_cut_each_sensor_in_six():
    """1D regions see front and rear only (36 regions); 2D all four (1296); 6 per sensor."""
    rl = build("RL")
    rl.observe(step("explore", "a1", (100.0, 100.0, 0.0, 0.0), FREE))
    assert rl.predict((169.0, 0.0, 900.0, 900.0), "a1") is True  # same region, sides ignored
    assert rl.predict((171.0, 0.0, 0.0, 0.0), "a1") is None  # next front region
    rl2d = build("RL", PredictorParams.thesis(2))
    rl2d.observe(step("explore", "a5", (100.0, 100.0, 0.0, 0.0), FREE))
    assert rl2d.predict((100.0, 100.0, 900.0, 0.0), "a5") is None
    regions = {rl2d.representation.region((x, y, z, w))
               for x in range(0, 1024, 100) for y in range(0, 1024, 100)
               for z in range(0, 1024, 100) for w in range(0, 1024, 100)}
    assert len(regions) == 6**4


def test_rl2_learns_the_reversibility_verdict_per_reversibility():
    """RL2: a failed reversibility makes Q(region(s0), a0) negative; explore moves teach nothing."""
    rl2 = build("RL2")
    rl2.observe(step("explore", "a1", FREE, FREE))
    assert rl2.predict(FREE, "a1") is None
    cycle(rl2, FREE, FREE, (400.0, 0.0, 0.0, 0.0))  # d_rev = 400 > 100: fails
    assert rl2.value(FREE, "a1") == pytest.approx(0.1 * (100 - 400) / (100 + 400))
    assert rl2.predict(FREE, "a1") is False
    assert rl2.predict(FREE, "a4") is None  # the counter is not credited


def test_rl_learns_the_wall(run):
    """RL learns a1's failures beyond front 500 (region boundaries 512 and 682 close to it)."""
    rl = build("RL")
    rate, _ = run(rl, wall_stream(600), roles=("action",))
    assert rate > 0.85
    assert rl.predict((900.0, 100.0, 0.0, 0.0), "a1") is False
    assert rl.predict((100.0, 100.0, 0.0, 0.0), "a1") is True


# -- baselines ----------------------------------------------------------------------------


def test_rnd_is_seeded_and_fair(run, corridor):
    """RND: same seed, same answers; another seed, other answers; about half right."""
    stream = corridor(seed=2).cycles(300)
    a, b = build("RND", seed=5), build("RND", seed=5)
    seq_a = [a.predict(t.before, t.action) for t in stream]
    seq_b = [b.predict(t.before, t.action) for t in stream]
    assert seq_a == seq_b
    c = build("RND", seed=6)
    assert seq_a != [c.predict(t.before, t.action) for t in stream]
    rate, abstain = run(build("RND", seed=9), stream)
    assert 0.4 < rate < 0.6 and abstain == 0


def test_maj_predicts_the_most_frequent_scored_outcome():
    """MAJ: abstains at first, then the majority outcome among scored transitions; ties succeed."""
    maj = build("MAJ")
    assert maj.predict(FREE, "a1") is None
    maj.observe(step("action", "a1", FREE, FREE, collided=True))
    assert maj.predict(FREE, "a1") is False
    maj.observe(step("counter", "a4", FREE, FREE))
    assert maj.predict(FREE, "a3") is True  # 1 - 1: a tie
    for _ in range(5):
        maj.observe(step("explore", "a2", FREE, FREE, collided=True))  # not scored
    assert maj.predict(FREE, "a3") is True


# -- all together ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", [n for n in NAMES if n != "RND"])
def test_abstain_when_nothing_is_known(name):
    """Every predictor but RND abstains before it has learned anything (on_unknown = abstain)."""
    assert build(name).predict(FREE, "a1") is None


@pytest.mark.parametrize("name", [n for n in NAMES if n != "RND"])
def test_random_on_unknown_is_a_seeded_coin(name):
    """With on_unknown = random, unknown situations get a coin reproducible by seed."""
    params = PredictorParams(on_unknown="random")

    def draws(seed):
        p = build(name, params, seed)
        return [p.predict(FREE, "a1") for _ in range(30)]

    assert all(isinstance(v, bool) for v in draws(0))
    assert draws(3) == draws(3)
    assert draws(3) != draws(4)


@pytest.mark.parametrize("name", NAMES)
def test_replay_is_deterministic(name, corridor):
    """The same seed and stream give the same predictions twice (a replay equals the live run)."""
    stream = corridor(seed=11, noise=5).cycles(200)
    params = PredictorParams(on_unknown="random")

    def answers():
        p = build(name, params, 7)
        out = []
        for t in stream:
            out.append(p.predict(t.before, t.action))
            p.observe(t)
        return out

    assert answers() == answers()


@pytest.mark.parametrize("select", ["nearest", "within", "count"])
@pytest.mark.parametrize("name", ["IRR", "IRR-strong", "REW", "REW2"])
def test_indexed_and_linear_memories_predict_alike(name, select, corridor):
    """IRR (and the other continuous predictors) answer identically with either memory."""
    stream = corridor(seed=13, noise=3).cycles(700)
    got = {}
    for kind in ("indexed", "linear"):
        p = build(name, PredictorParams(memory=kind, select=select, k=3, eps_orig=60), 1)
        answers = []
        for t in stream:
            answers.append((p.predict(t.before, t.action), p.value(t.before, t.action)))
            p.observe(t)
        got[kind] = answers
    assert got["indexed"] == got["linear"]
    assert any(v is not None for v, _ in got["linear"])


def test_learners_beat_rnd_on_the_corridor(corridor, run):
    """On a noisy corridor every learner beats RND by far; IRR reaches the thesis' 1D level."""
    stream = corridor(seed=21, noise=8).cycles(1500)
    rates = {n: run(p, stream)[0] for n, p in build_all(NAMES, PredictorParams(), 3).items()}
    for n in LEARNERS:
        assert rates[n] > rates["RND"] + 0.3, rates
    assert rates["IRR"] > 0.8


def test_axes_compose_the_five_thesis_predictors():
    """IRR, REW, REW2, RL, RL2 and IRR-strong differ only along the three axes of docs/design.md."""
    for name, (rep, fb, learns, strong) in AXES.items():
        p = build(name)
        assert (p.representation.name, p.feedback.name, p.learns) == (rep, fb, learns)
        assert getattr(p.feedback, "strong", False) is strong


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: build("IRR2"), "unknown predictor 'IRR2' \\(known: IRR, REW, REW2, RL, RL2, RND"),
        (lambda: build("IRR", {"k": 3}), "params must be PredictorParams"),
        (lambda: build("IRR", seed=-2), "a seed must be an integer >= 0, got -2"),
        (lambda: build_all("IRR,FOO"), "unknown predictor 'FOO'"),
        (lambda: build_all(["RL", "RL"]), "predictor 'RL' named twice"),
    ],
    ids=["unknown-name", "bad-params", "bad-seed", "unknown-in-list", "twice"],
)
def test_bad_builds_are_named(call, message):
    """Unknown names, bad params or seeds raise ValueError listing or naming them."""
    with pytest.raises(ValueError, match=message):
        call()


def test_infinite_thresholds():
    """eps_rev = inf: every reversibility holds; eps_orig = 0: only the same state applies."""
    irr = build("IRR", PredictorParams(eps_rev=math.inf, eps_orig=0))
    cycle(irr, FREE, FREE, (1000.0, 1000.0, 0.0, 0.0))
    assert irr.predict(FREE, "a1") is True
    assert irr.predict((1.0, 0.0, 0.0, 0.0), "a1") is None
