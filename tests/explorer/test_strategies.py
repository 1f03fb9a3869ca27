"""The explorer's strategies, its local predictor and its censor (pathrev.explorer.strategies)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from pathrev.errors import ScenarioError
from pathrev.explorer import coverage, session
from pathrev.explorer.explorer import Explorer, Reseeded, plan
from pathrev.environments.simbox import simulator
from pathrev.environments.robot import kinematics
from pathrev.explorer.strategies import Directed, Steered, build, irreversible, motion
from pathrev.explorer.tree import SequenceTree
from pathrev.predictors import NAMES
from pathrev.recording import read_events
from pathrev.scenarios import load
from pathrev.scenarios._table import Table
from pathrev.scenarios.explore import PREDICTORS, ExploreSpec, parse


@pytest.fixture(scope="module")
def box():
    return load(None)


@pytest.fixture(scope="module")
def discrete():
    """The default box with the thesis' discrete actions."""
    return load(None).with_overrides({"explore.actions": ["a5", "a6", "a7", "a8"]})


def grow(box, runs=80, seed=0, **options):
    spec = dataclasses.replace(box.explore, runs=runs, **options)
    ex = Explorer(Reseeded(simulator(box.world), seed), spec, seed=seed)
    ex.explore(plan(spec))
    return ex


def test_explorer_predictors_are_the_predictor_names():
    """The scenario's list of explorer predictors is pathrev.predictors' own."""
    assert PREDICTORS == NAMES


@pytest.mark.parametrize("strategy", ["directed", "thesis"])
def test_choice_is_never_a_tried_refused_or_irreversible_extension(discrete, strategy):
    """A novel action is never one already tried or refused at the node, nor at a node known
    irreversible (territorial) or locally irreversible (directed)."""
    ex = grow(discrete, runs=60, strategy=strategy, territorial=True)
    tree = ex.tree
    refused = {0: {"a5"}}
    for r in range(40):
        c = ex.strategy.choose(tree, refused, np.random.default_rng([7, r]))
        kids = tree.children(c.node)
        assert not irreversible(tree.attrs(c.node)) or not c.actions
        for a in c.actions:
            if strategy == "directed":
                assert a not in kids
            assert not (c.node == 0 and a == "a5")


def test_steered_choice_is_novel_under_eps_act_and_never_extends_a_closed_node(box):
    """With continuous actions, a chosen move lies further than eps_act from every action
    tried or refused at its node, and the node is neither locally irreversible nor a contact."""
    from pathrev.theory.actions import parse_move

    ex = grow(box, runs=80, territorial=True)
    assert isinstance(ex.strategy, Steered)
    tree, space = ex.tree, ex.spec.space()
    first = parse_move(tree.sequence(1)[0])
    refused = {0: {first.name}}
    for r in range(40):
        c = ex.strategy.choose(tree, refused, np.random.default_rng([7, r]))
        attrs = tree.attrs(c.node)
        assert attrs["local"] is not False and not irreversible(attrs)
        obs = attrs["observations"]
        assert c.node == 0 or not obs[-1].get("contact")
        for a in c.actions:
            act = space.parse(a)
            others = [*tree.children(c.node), *refused.get(c.node, ())]
            assert all(space.distance(act, parse_move(b)) > space.eps for b in others)


@pytest.mark.parametrize("scenario", ["box", "discrete"])
def test_directed_read_whole_equals_directed_kept_up_to_date(scenario, request):
    """A directed strategy that reads a finished tree at once chooses as the one that saw it grow."""
    ex = grow(request.getfixturevalue(scenario), runs=120)
    fresh = type(ex.strategy)(ex.spec, ex.territorial)
    for node in ex.hazards:
        fresh.hazard(node)
    for r in range(30):
        a = ex.strategy.choose(ex.tree, ex.refused, np.random.default_rng([3, r]))
        b = fresh.choose(ex.tree, ex.refused, np.random.default_rng([3, r]))
        assert a == b


def test_directed_stops_when_nothing_is_left():
    """With every action tried at HOME and every child irreversible, there is nothing to try."""
    tree = SequenceTree()
    for a in ("a5", "a6", "a7", "a8"):
        n = tree.extend([a])
        tree.observe(n, {"local": False, "back_path": False, "pose": [0.0, 0.0, 0.0]})
    c = Directed(ExploreSpec(continuous=False)).choose(tree, {}, np.random.default_rng(0))
    assert c.node == tree.root and c.actions == ()


def test_weightless_actions_are_never_tried_by_the_directed_strategy(discrete):
    """An action of weight 0 is never a novel action of the directed strategy either."""
    ex = grow(discrete, runs=60, weights=(1.0, 1.0, 1.0, 0.0))
    assert all(e != "a8" for n in range(1, len(ex.tree)) for e in ex.tree.sequence(n)[-1:])


def test_motion_is_the_wheels_nominal_kinematics():
    """A step is 16 mm, a turn about 35 degrees, as the Khepera's 200 pulses make them."""
    k = kinematics()
    assert motion("a5", k) == (16.0, 0.0) and motion("a8", k) == (-16.0, 0.0)
    assert motion("a6", k)[0] == 0.0 and 0.6 < motion("a6", k)[1] < 0.61
    assert motion("a7", k)[1] < 0


def test_directed_maps_more_of_the_box_than_the_thesis_walk(box, tmp_path):
    """On the same seeds, the directed strategy visits more of the free area and finds more wall."""
    grid = coverage.Grid.of(box.world)
    figures = {}
    for strategy in ("thesis", "directed"):
        out = tmp_path / strategy
        session.run(box, out=out, seed=1, runs=300, strategy=strategy)
        nodes = json.loads((out / "tree.json").read_text())["nodes"]
        figures[strategy] = coverage.measure(box.world, nodes, grid=grid)
    assert figures["directed"].visited > 1.5 * figures["thesis"].visited
    assert figures["directed"].walls_found > figures["thesis"].walls_found


@pytest.mark.parametrize(
    "options",
    [
        {"strategy": "thesis"},
        {"strategy": "directed"},
        {"strategy": "directed", "censor": True, "territorial": True},
        {"strategy": "thesis", "censor": True, "predictor": "REW2"},
    ],
    ids=["thesis", "directed", "directed-censor-territorial", "thesis-censor-REW2"],
)
@pytest.mark.parametrize("scenario", ["box", "discrete"])
def test_resumed_session_equals_uninterrupted_with_every_strategy(
    scenario, request, tmp_path, options
):
    """Stopping half-way and resuming gives the same tree and summary, with every strategy,
    with continuous actions (the default box) and with the thesis' discrete ones."""
    box = request.getfixturevalue(scenario)
    full = session.run(box, out=tmp_path / "full", seed=2, runs=40, **options)
    session.run(box, out=tmp_path / "cut", seed=2, runs=20, **options)
    again = session.run(box, out=tmp_path / "cut", runs=40, resume=True)
    assert (tmp_path / "cut" / "tree.json").read_text() == (
        tmp_path / "full" / "tree.json"
    ).read_text()
    assert again == full


def test_every_novel_action_is_predicted_and_scored(box, tmp_path):
    """Each run that tries a novel action records the predictor's verdict first, and the
    summary scores those verdicts against the local tests."""
    s = session.run(box, out=tmp_path, seed=0, runs=60)
    _, events = read_events(tmp_path)
    ends = [e for e in events if e.get("type") == "run_end"]
    scored = [e for e in ends if "predicted" in (e["observation"] or {})]
    assert len(scored) == s["predictor"]["scored"] > 50
    assert s["predictor"]["predictions"] + s["predictor"]["abstentions"] == len(scored)
    assert s["predictor"]["name"] == "IRR" and s["predictor"]["refused"] == 0
    for e in scored:
        assert e["predictions"][-1]["action"] == e["sequence"][-1]


def test_the_censor_refuses_and_never_executes_what_it_refused(discrete, tmp_path):
    """A refused action is recorded, counted and never tried at that node in the same run; the
    predictor learns from every local test, so it does come to refuse."""
    s = session.run(discrete, out=tmp_path, seed=3, runs=300, censor=True)
    _, events = read_events(tmp_path)
    refusals = [e for e in events if e.get("type") == "refusal"]
    assert s["predictor"]["refused"] == len(refusals) > 0
    ends = {e["run"]: e for e in events if e.get("type") == "run_end"}
    for r in refusals:
        end = ends[r["run"]]
        assert r["action"] in end["refused"]
        assert not (
            end["parent"] == r["node"]
            and end["sequence"][-1:] == [r["action"]]
            and end["node"] != end["parent"]
        )


def test_censoring_cuts_the_failed_local_tests_of_the_thesis_walk(box, tmp_path):
    """Refusing what IRR predicts irreversible makes fewer novel actions fail their local test
    (thesis' walk, 400 runs; the walk's other collisions, on known prefixes, it cannot stop)."""
    plain = session.run(box, out=tmp_path / "plain", seed=0, runs=400, strategy="thesis")
    censored = session.run(
        box, out=tmp_path / "censored", seed=0, runs=400, strategy="thesis", censor=True
    )
    failed = {
        k: s["runs"] - s["local_holds"] for k, s in (("plain", plain), ("censored", censored))
    }
    assert censored["predictor"]["refused"] > 0
    assert failed["censored"] < 0.8 * failed["plain"], failed


def test_partition_closes_off_the_free_area_beyond_it():
    """The free area is the part connected to HOME: right of the partition is not counted."""
    whole = coverage.Grid.of(load(None).world)
    part = coverage.Grid.of(load("scenarios/box-partition.toml").world)
    assert 0.45 < part.free.sum() / whole.free.sum() < 0.6
    assert part.points(part.free)[:, 0].max() < 300


@pytest.mark.parametrize(
    "table, key",
    [
        ({"strategy": "rrt"}, "explore.strategy"),
        ({"predictor": "IRR3"}, "explore.predictor"),
        ({"directed": {"margin": -1}}, "explore.directed.margin"),
        ({"directed": {"wall_radius": "inf"}}, "explore.directed.wall_radius"),
        ({"directed": {"candidates": 0}}, "explore.directed.candidates"),
        ({"directed": {"hazard_limit": -1}}, "explore.directed.hazard_limit"),
        ({"directed": {"margn": 3}}, "explore.directed.margn"),
    ],
)
def test_bad_strategy_settings_name_the_key(table, key):
    """An unknown strategy, predictor or strategy parameter is an error naming its key."""
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        parse(Table(table, "box.toml", "explore"))


def test_unknown_strategy_is_refused_by_build():
    """build() knows the strategies by name."""
    spec = dataclasses.replace(ExploreSpec(), strategy="spiral")
    with pytest.raises(ValueError, match="unknown strategy 'spiral'"):
        build(spec)


def test_collisions_on_the_way_back_close_the_subtree_to_the_directed_strategy():
    """Once runs collided twice on their way back through a node, neither it nor anything below
    it is extended again (the tree's verdicts stay as they were)."""
    tree = SequenceTree()
    a = tree.extend(["a5"])
    b = tree.extend(["a5", "a5"])
    for n, x in ((a, 16.0), (b, 32.0)):
        tree.observe(n, {"local": True, "back_path": True, "pose": [x, 0.0, 0.0]})
    s = Directed(ExploreSpec())
    first = s.choose(tree, {}, np.random.default_rng(0))
    s.hazard(a)
    assert any(s.choose(tree, {}, np.random.default_rng(r)).node != tree.root for r in range(20))
    s.hazard(a)  # the second time: hazard_limit
    for r in range(20):
        c = s.choose(tree, {}, np.random.default_rng(r))
        assert c.node == tree.root, (first, c)
    assert tree.attrs(a)["recursive"] is True


def test_hazards_are_recorded_and_replayed(box, tmp_path):
    """The nodes a run collided at on its way back are in its run_end event, and a resumed
    explorer knows them all."""
    s = session.run(box, out=tmp_path, seed=4, runs=200)
    _, events = read_events(tmp_path)
    recorded = [n for e in events if e.get("type") == "run_end" for n in e.get("hazards", [])]
    ex = Explorer(
        Reseeded(simulator(box.world), 4),
        box.explore,
        seed=4,
        tree=session.replay(events),
        events=events,
    )
    assert ex.hazards == recorded
    prefix_collided = sum(1 for e in events if e.get("type") == "run_end" and e["hazards"])
    assert prefix_collided <= s["sequence_collision_runs"]


def test_a_recording_made_before_strategies_resumes_as_the_thesis_walk(box, tmp_path):
    """A header without strategy, predictor and censor (an older recording) resumes as the
    thesis' walk: the same tree as an uninterrupted thesis session."""
    session.run(box, out=tmp_path / "full", seed=5, runs=30, strategy="thesis")
    session.run(box, out=tmp_path / "old", seed=5, runs=15, strategy="thesis")
    path = tmp_path / "old" / "events.jsonl"
    lines = path.read_text().splitlines()
    header = json.loads(lines[0])
    for key in ("strategy", "predictor", "censor"):
        del header["options"][key]
    path.write_text("\n".join([json.dumps(header), *lines[1:]]) + "\n")
    s = session.run(box, out=tmp_path / "old", runs=30, resume=True)
    assert s["strategy"] == "thesis"
    full = json.loads((tmp_path / "full" / "tree.json").read_text())
    old = json.loads((tmp_path / "old" / "tree.json").read_text())
    assert [n["sequence"] for n in old["nodes"]] == [n["sequence"] for n in full["nodes"]]


def test_a_wall_point_beside_a_doorway_cuts_no_path_through_it_and_one_ahead_cuts_it_short():
    """A steered path keeps `clearance` from the wall points it approaches: one 20 mm beside
    the line (the edge of a doorway) leaves the move whole; one on the line cuts it before it."""
    spec = ExploreSpec()
    s = Steered(spec)
    tree = SequenceTree()
    s._refresh(tree, {})
    clear = spec.directed.clearance
    beside = np.array([[100.0, 20.0, clear, 100.0, 20.0]])
    ahead = np.array([[100.0, 3.0, clear, 100.0, 3.0]])
    none = np.zeros((0, 5))
    assert s._clip(0, 180.0, 0.0, beside, none) == 180.0
    cut = s._clip(0, 180.0, 0.0, ahead, none)
    assert 100.0 - clear - 3.0 < cut < 100.0 - clear + 3.0
    # A contact within `probe` of the start does not cut: the wall is tested from near.
    near = np.array([[20.0, 0.0, clear, 10.0, 0.0]])
    assert s._clip(0, 180.0, 0.0, none, near) == 180.0
    assert s._clip(0, 180.0, 0.0, near, none) < 20.0


def test_a_scouted_move_goes_no_further_than_scout_from_a_quiet_end_point():
    """With `scout`, a move's samples past its first `scout` mm keep within `scout` of an end
    point whose sensors read no wall; one that read a wall vouches for nothing."""
    spec = ExploreSpec()
    spec = dataclasses.replace(spec, directed=dataclasses.replace(spec.directed, scout=40.0))
    quiet = [40.0, 40.0, 40.0, 40.0]
    loud = [40.0, 900.0, 40.0, 40.0]

    def scouted(state):
        s = Steered(spec)
        tree = SequenceTree()
        child = tree.extend(["(1000,1000)"], tree.root)
        tree.observe(child, {"local": True, "back_path": True, "pose": [70.0, 0.0, 0.0], "end_state": state})
        s._refresh(tree, {})
        return s._scout(0, 180.0, 0.0, 180.0)

    alone = scouted(loud)
    assert 38.0 <= alone <= 40.0  # nothing vouches for the way beyond the first 40 mm
    # The quiet end point at 70 mm vouches for the way to 110 mm, not beyond.
    assert 108.0 <= scouted(quiet) <= 110.0
    s = Steered(ExploreSpec())  # scout 0: the move is left whole
    s._refresh(SequenceTree(), {})
    assert s._scout(0, 180.0, 0.0, 150.0) == 150.0


def test_indexed_choice_equals_the_exhaustive_one_with_scout(box):
    """With `scout` on, the indexed choice still makes the exhaustive reference's choices."""
    directed = dataclasses.replace(box.explore.directed, scout=50.0)
    spec = dataclasses.replace(box.explore, runs=120, directed=directed)
    ex = Explorer(Reseeded(simulator(box.world), 2), spec, seed=2)
    ex.explore(plan(spec))
    fast, ref = Steered(spec), Steered(spec, exhaustive=True)
    for r in range(200):
        a = fast.choose(ex.tree, ex.refused, np.random.default_rng([7, r]))
        b = ref.choose(ex.tree, ex.refused, np.random.default_rng([7, r]))
        assert a == b
    assert fast._quiet[: fast._n].any()  # quiet end points were there to vouch


def test_steered_moves_stay_within_max_move_and_the_wheels_limit(box):
    """Every move the steered strategy chose travels at most max_move_mm (plus a pulse's
    rounding) and lies within the robot's wheel limit."""
    from pathrev.theory.actions import parse_move

    ex = grow(box, runs=60, max_move_mm=120.0)
    k = ex.spec.kinematics
    for n in range(1, len(ex.tree)):
        act = parse_move(ex.tree.attrs(n)["action"])
        assert abs(k.motion(act)[0]) <= 120.0 + k.mm_per_pulse
        assert ex.spec.space().contains(act)


def _known_square(spec, hole=None):
    """A steered strategy (the exhaustive reference) over end points on a 20 mm grid of the
    square 0..200 mm, without those in ``hole`` ((x0, x1, y0, y1)), all reached from HOME."""
    tree = SequenceTree()
    for i, (x, y) in enumerate((x, y) for x in range(0, 201, 20) for y in range(0, 201, 20)):
        if hole and hole[0] <= x <= hole[1] and hole[2] <= y <= hole[3]:
            continue
        n = tree.extend([f"({1000 + i},{1000 + i})"])
        tree.observe(n, {"local": True, "back_path": True, "pose": [float(x), float(y), 0.0]})
    s = Steered(spec, exhaustive=True)
    s._refresh(tree, {})
    return s, tree


def _novel(s, t):
    """Brute force: the definition of a novel target (see Steered._target)."""
    p, n = s.params, s._n
    if np.all(t >= s._lo) and np.all(t <= s._hi):
        return bool(np.hypot(*(s._pose[:n, :2] - t).T).min() > p.reach)
    walls = s._touch_array()
    r = p.margin + s.kinematics.radius_mm + p.clearance
    return not len(walls) or bool(np.hypot(walls[:, 3] - t[0], walls[:, 4] - t[1]).min() > r)


@pytest.mark.parametrize("margin", [0.0, 80.0])
def test_steered_targets_are_novel_while_a_draw_is(margin):
    """With a hole in what is known, every target drawn in the box is novel: in the hole, or
    in the margin beyond the end points (no wall known there); without novelty many are not."""
    base = ExploreSpec()
    params = dataclasses.replace(base.directed, frontier=0.0, resolve=0.0, margin=margin)
    s, _ = _known_square(dataclasses.replace(base, directed=params), hole=(60, 200, 60, 200))
    targets = [s._target(np.random.default_rng(r)) for r in range(40)]
    assert all(_novel(s, t) for t in targets)
    plain = dataclasses.replace(params, novel_tries=0)
    s0, _ = _known_square(dataclasses.replace(base, directed=plain), hole=(60, 200, 60, 200))
    assert sum(not _novel(s0, s0._target(np.random.default_rng(r))) for r in range(40)) >= 3


def test_steered_target_refines_nearest_home_when_nothing_is_novel():
    """Everything within the end points' box known, no margin: the target is a draw no further
    from HOME than the first (the draw without novelty, from the same generator)."""
    base = ExploreSpec()
    params = dataclasses.replace(base.directed, frontier=0.0, resolve=0.0, margin=0.0)
    s, _ = _known_square(dataclasses.replace(base, directed=params))
    s0, _ = _known_square(dataclasses.replace(base, directed=dataclasses.replace(params, novel_tries=0)))
    nearer = 0
    for r in range(30):
        t = s._target(np.random.default_rng(r))
        t0 = s0._target(np.random.default_rng(r))
        assert not _novel(s, t)
        assert np.hypot(*t) <= np.hypot(*t0) + 1e-9
        nearer += bool(np.hypot(*t) < np.hypot(*t0))
    assert nearer >= 20


def test_an_unconfirmed_contact_draws_targets_until_a_failed_test_confirms_it():
    """With `resolve` = 1 the target is the wall point of a contact no failed local test has
    confirmed; once one near it has failed, targets are drawn in the box again."""
    base = ExploreSpec()
    params = dataclasses.replace(base.directed, frontier=0.0, resolve=1.0)
    spec = dataclasses.replace(base, directed=params)
    tree = SequenceTree()
    a = tree.extend(["(1500,1500)"])
    tree.observe(a, {"local": True, "back_path": True, "pose": [100.0, 0.0, 0.0], "contact": True,
                     "end_state": [900.0, 60.0, 60.0, 60.0]})
    s = Steered(spec, exhaustive=True)
    s._refresh(tree, {})
    (wall,) = s.contacts()
    assert wall[0] > 100.0  # ahead of the centre: the front touched it
    for r in range(10):
        assert s._target(np.random.default_rng(r)).tolist() == [wall[0], wall[1]]
    b = tree.extend(["(1400,1400)"])
    tree.observe(b, {"local": False, "back_path": False, "pose": [105.0, 0.0, 0.0],
                     "end_state": [900.0, 60.0, 60.0, 60.0]})
    s.changed([b])
    s._refresh(tree, {})
    assert len(s._unresolved()) == 0
    assert all(s._target(np.random.default_rng(r)).tolist() != [wall[0], wall[1]] for r in range(10))
