"""The global explorer: the structure of a run, its verdicts, its choices, territorial mode,
and the thesis' global findings on the simulator (docs/design.md F5 and F6)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pathrev.environments.base import Environment, Outcome, Pose
from pathrev.environments.robot import Reading
from pathrev.environments.simbox import SimBox, simulator
from pathrev.explorer.explorer import (
    Explorer,
    Planned,
    Reseeded,
    plan,
    run_seed,
)
from pathrev.explorer.session import TreeReplay
from pathrev.explorer.strategies import irreversible
from pathrev.scenarios import load
from pathrev.scenarios.explore import ExploreSpec, PredefinedRun
from pathrev.theory.actions import action

# Headings of the grid world: east, north, west, south.
STEPS = ((1, 0), (0, 1), (-1, 0), (0, -1))


class Grid(Environment):
    """A deterministic grid world: the robot occupies a cell of a ``width`` × ``height`` box
    and faces one of four headings. ``a5``/``a8`` move one cell forward/back unless a wall is
    in the way (a collision: the robot stays), ``a6``/``a7`` turn left/right. A logical sensor
    reads 1000 when a wall is in the next cell in its direction, else 0. Every call is logged.
    """

    def __init__(self, width: int = 4, height: int = 3, home=(0, 0, 0)) -> None:
        self.width, self.height, self.start = width, height, home
        self.calls: list[tuple] = []
        self.x, self.y, self.h = home
        self.ox = self.oy = 0
        self.oh = 0

    def _blocked(self, x: int, y: int) -> bool:
        return not (0 <= x < self.width and 0 <= y < self.height)

    def read(self) -> Reading:
        self.calls.append(("read",))

        def wall(turn: int) -> int:
            dx, dy = STEPS[(self.h + turn) % 4]
            return 1000 if self._blocked(self.x + dx, self.y + dy) else 0

        front, left, rear, right = wall(0), wall(1), wall(2), wall(3)
        # logical() takes 8 raw sensors: left = 0, front = mean(2, 3), right = 5, rear = mean(6, 7)
        return Reading((left, 0, front, front, 0, right, rear, rear))

    def act(self, act) -> Outcome:
        self.calls.append(("act", act.name))
        collided = False
        if act.name in ("a5", "a8"):
            sign = 1 if act.name == "a5" else -1
            dx, dy = STEPS[self.h]
            nx, ny = self.x + sign * dx, self.y + sign * dy
            if self._blocked(nx, ny):
                collided = True
            else:
                self.x, self.y = nx, ny
            odx, ody = STEPS[self.oh]
            self.ox, self.oy = self.ox + sign * odx, self.oy + sign * ody
        else:
            turn = 1 if act.name == "a6" else -1
            self.h, self.oh = (self.h + turn) % 4, (self.oh + turn) % 4
        return Outcome(
            act,
            act.wheels,
            (0, 0) if collided else act.wheels,
            collided,
            self.odometry(),
            self.true_pose,
        )

    @property
    def true_pose(self) -> Pose:
        return Pose(float(self.x), float(self.y), self.h * math.pi / 2)

    def odometry(self) -> Pose:
        return Pose(float(self.ox), float(self.oy), self.oh * math.pi / 2)

    def home(self) -> None:
        self.calls.append(("home",))
        self.x, self.y, self.h = self.start
        self.ox = self.oy = self.oh = 0


# The thesis' walk: these tests pin what it does (the directed strategy has tests of its own).
SPEC = ExploreSpec(
    runs=60, p_novel=0.3, max_depth=8, eps_local=100, eps_back_path=100, strategy="thesis"
)


def explore(env, spec=SPEC, seed=0, **kw):
    events: list[dict] = []
    ex = Explorer(env, spec, seed=seed, record=lambda e: (events.append(e), e)[1], **kw)
    ex.explore(plan(spec))
    return ex, events


def predefined(*seqs: tuple[str, ...]) -> list[Planned]:
    return [Planned("predefined", tuple(s), "test") for s in seqs]


def test_run_executes_sequence_then_counter_then_reverse_path():
    """A run: HOME, the sequence, the last action's counter-action, the rest of the reverse path;
    the states read are HOME's, the one before the last action, after the counter, and the end."""
    env = Grid(width=6, height=6, home=(2, 2, 0))
    events: list[dict] = []
    ex = Explorer(env, SPEC, seed=0, record=lambda e: (events.append(e), e)[1])
    ex.run(0, Planned("predefined", ("a5", "a6", "a5")))
    assert env.calls == [
        ("home",),
        ("read",),
        ("act", "a5"),
        ("act", "a6"),
        ("read",),
        ("act", "a5"),
        ("read",),  # between the action and its counter-action: the predictor's lesson
        ("act", "a8"),
        ("read",),
        ("act", "a7"),
        ("act", "a8"),
        ("read",),
    ]
    kinds = [(e["type"], e.get("phase") or e.get("test")) for e in events]
    assert kinds == [
        ("run", None),
        ("action", "forward"),
        ("action", "forward"),
        ("action", "forward"),
        ("action", "reverse"),
        ("test", "local"),
        ("action", "reverse"),
        ("action", "reverse"),
        ("test", "back_path"),
        ("run_end", None),
    ]
    assert [e["action"] for e in events if e["type"] == "action"] == [
        "a5",
        "a6",
        "a5",
        "a8",
        "a7",
        "a8",
    ]


def test_single_action_run_reads_home_as_the_state_before():
    """For a one-action sequence the local test compares with HOME's state, and the back path
    is the counter-action alone."""
    env = Grid(width=6, height=6, home=(2, 2, 0))
    ex = Explorer(env, SPEC, seed=0)
    end = ex.run(0, Planned("predefined", ("a6",)))
    assert env.calls == [
        ("home",),
        ("read",),
        ("act", "a6"),
        ("read",),  # the predictor's lesson: the state between the action and its counter
        ("act", "a7"),
        ("read",),
    ]
    assert end["observation"]["d_local"] == end["observation"]["d_back_path"] == 0.0


@pytest.mark.parametrize(
    "sequence, local, back_path, recursive",
    [
        (("a5",), True, True, True),
        (("a5", "a5", "a5"), True, True, True),
        # into the east wall; the reverse path still ends at HOME
        (("a5", "a5", "a5", "a5"), False, True, False),
        (("a8",), False, False, False),  # backs into the west wall, the counter-action leaves it
        (("a6", "a5", "a5", "a5"), False, True, False),  # north into the top wall
    ],
    ids=["one-step", "to-the-wall", "into-the-wall", "back-into-wall", "north-wall"],
)
def test_verdicts_follow_the_world(sequence, local, back_path, recursive):
    """Local, back-path and recursive verdicts are the ones the grid world implies."""
    env = Grid(width=4, height=3, home=(0, 0, 0))
    ex = Explorer(env, SPEC, seed=0)
    for k in range(1, len(sequence) + 1):
        ex.run(k - 1, Planned("predefined", sequence[:k]))
    node = ex.tree.find(sequence)
    attrs = ex.tree.attrs(node)
    assert (attrs["local"], attrs["back_path"], attrs["recursive"]) == (local, back_path, recursive)
    assert attrs["visits"] == 1 and attrs["d_local"] is not None and attrs["pose"] is not None


def test_observation_records_pose_truth_and_collisions():
    """The observation carries the odometry at the end of the sequence, the ground truth and the
    run's collisions; the tree keeps it."""
    env = Grid(width=4, height=3, home=(0, 0, 0))
    ex = Explorer(env, SPEC, seed=0)
    end = ex.run(0, Planned("predefined", ("a8",)))
    obs = end["observation"]
    assert obs["pose"] == [-1.0, 0.0, 0.0]  # odometry believes it moved
    assert obs["true_pose"] == [0.0, 0.0, 0.0]  # it did not
    assert obs["collisions"] == end["collisions"] == 1
    assert ex.tree.attrs(ex.tree.find(["a8"]))["observations"][0]["true_pose"] == [0.0, 0.0, 0.0]


def test_same_seed_same_session_other_seed_other():
    """The session is a function of the seed: equal events for equal seeds, not for others."""
    _, a = explore(Grid(), seed=3)
    _, b = explore(Grid(), seed=3)
    _, c = explore(Grid(), seed=4)
    assert a == b
    assert a != c


def test_run_is_a_function_of_seed_run_and_tree():
    """Run r chooses the same node whether earlier runs happened in this process or the tree was
    rebuilt from their events (what resuming relies on)."""
    _, events = explore(Grid(), seed=1)
    replay = TreeReplay()
    ends = [e for e in events if e["type"] == "run_end"]
    for e in ends[:30]:
        replay.apply(e)
    fresh = Explorer(Grid(), SPEC, seed=1, tree=replay.tree)
    again = fresh.run(30)
    assert again["sequence"] == ends[30]["sequence"] and again["node"] == ends[30]["node"]


def test_walks_respect_max_depth_and_mostly_test_new_sequences():
    """No tested sequence is longer than max_depth; a run below max_depth tests a new node."""
    _, events = explore(Grid(6, 6, (2, 2, 0)), dataclasses.replace(SPEC, runs=120, max_depth=4))
    ends = [e for e in events if e["type"] == "run_end"]
    assert max(len(e["sequence"]) for e in ends) <= 4
    seen: set[tuple] = set()
    for e in ends:
        seq = tuple(e["sequence"])
        if len(seq) < 4:
            assert seq not in seen
        seen.add(seq)


def test_novel_actions_follow_the_weights():
    """With a zero weight an action is never tried as a novel one."""
    spec = dataclasses.replace(SPEC, runs=80, weights=(1.0, 1.0, 1.0, 0.0))
    _, events = explore(Grid(6, 6, (2, 2, 0)), spec)
    assert all("a8" not in e["sequence"] for e in events if e["type"] == "run_end")


def test_predefined_runs_test_every_prefix_in_order():
    """A predefined path is tested prefix by prefix, before the random runs."""
    spec = ExploreSpec(runs=3, predefined=(PredefinedRun("wall", ("a5", "a5", "a6"), repeat=2),))
    _, events = explore(Grid(), spec)
    seqs = [e["sequence"] for e in events if e["type"] == "run_end"]
    assert seqs[:6] == [["a5"], ["a5", "a5"], ["a5", "a5", "a6"]] * 2
    assert len(seqs) == 9
    assert [e["mode"] for e in events if e["type"] == "run"][5:7] == ["predefined", "random"]


def test_territorial_walks_never_extend_known_irreversible_sequences():
    """In territorial mode no run passes through, or re-tests, a node already known irreversible."""
    spec = dataclasses.replace(SPEC, runs=150, territorial=True)
    _, events = explore(Grid(4, 3, (0, 0, 0)), spec)
    replay = TreeReplay()
    for e in events:
        if e["type"] == "run_end" and e["sequence"]:
            seq = e["sequence"]
            for k in range(1, len(seq) + 1):
                node = replay.tree.find(seq[:k])
                if node is not None:
                    assert not irreversible(replay.tree.attrs(node)), (e["run"], seq[:k])
        replay.apply(e)


def test_run_seed_independent_per_run():
    """Each run gets its own seed from (seed, run)."""
    seeds = {run_seed(7, r) for r in range(100)}
    assert len(seeds) == 100 and run_seed(7, 3) == run_seed(7, 3) != run_seed(8, 3)


def test_reseeded_environment_is_remade_per_run():
    """A Reseeded environment depends on (seed, run) only: run 5 is the same after runs 0..4 or alone."""
    made: list[int] = []
    boxes = simulator(load(None).world)

    def make(s):
        made.append(s)
        return boxes(s)

    a = Reseeded(make, 2)
    for r in range(5):
        a.reseed(r)
        a.home()
        a.act(action("a5"))
    a.reseed(5)
    a.home()
    out_a = a.act(action("a5"))
    b = Reseeded(make, 2)
    b.reseed(5)
    b.home()
    out_b = b.act(action("a5"))
    assert out_a.true_pose == out_b.true_pose
    # run 0's box is made up front and not again when run 0 starts
    assert made == [run_seed(2, r) for r in (0, 1, 2, 3, 4, 5, 0, 5)]


# -- on the simulator: the default box ------------------------------------------------------------


@pytest.fixture(scope="module")
def box():
    return load(None)


def simulate(box, runs: int, territorial: bool, seed: int = 0, strategy: str = "thesis"):
    spec = dataclasses.replace(box.explore, runs=runs, strategy=strategy)
    env = Reseeded(simulator(box.world), seed)
    return explore(env, spec, seed=seed, territorial=territorial)


def test_territorial_mode_has_clearly_fewer_collisions(box):
    """Staying in the safe area: runs that end in a collision are clearly fewer in territorial mode."""
    _, plain = simulate(box, 200, territorial=False)
    _, safe = simulate(box, 200, territorial=True)

    def collision_runs(events):
        return sum(1 for e in events if e["type"] == "run_end" and e["collisions"] > 0)

    assert collision_runs(safe) < 0.6 * collision_runs(plain)


def test_irreversible_endpoints_outline_the_walls(box):
    """docs/design.md F5 (Fig. 14, 15): sequences whose last action is irreversible end against a
    wall; sequences reversible in every sense end inside the box, clear of the walls (HOME is
    5 mm from two of them, so "clear" is measured as more than 1 mm of gap)."""
    ex, _ = simulate(box, 300, territorial=False)
    radius = box.world.radius
    against, inside = [], []
    for node in ex.tree:
        attrs = ex.tree.attrs(node)
        if node == ex.tree.root or attrs["local"] is None:
            continue
        x, y = attrs["observations"][-1]["true_pose"][:2]
        clearance = box.world.clearance(x, y) - radius  # gap between the body and the nearest wall
        if attrs["local"] is False:
            against.append(clearance)
        elif attrs["recursive"] and attrs["back_path"]:
            inside.append(clearance)
    assert len(against) >= 10 and len(inside) >= 30
    assert np.mean(np.array(against) < 1.0) > 0.8  # in contact with a wall
    assert np.mean(np.array(inside) > 1.0) > 0.9  # clear of every wall


def test_long_wall_runs_are_recursively_but_not_back_path_reversible():
    """docs/design.md F6 (Fig. 16–18): along the wall every step undoes itself, so every prefix is
    recursively reversible, but the long prefixes do not bring the robot back HOME: each step's
    small error adds up. Short prefixes still return."""
    from pathlib import Path

    scenario = load(Path(__file__).parents[2] / "scenarios" / "wall-run.toml")
    env = Reseeded(simulator(scenario.world), 0)
    ex, _ = explore(env, scenario.explore)
    (path,) = scenario.explore.predefined
    nodes = [
        ex.tree.attrs(ex.tree.find(path.sequence[:k])) for k in range(1, len(path.sequence) + 1)
    ]
    assert all(n["visits"] == 3 for n in nodes)
    short, long = nodes[:10], nodes[19:]
    assert all(n["back_path"] for n in short)
    assert all(n["recursive"] for n in long)
    assert sum(n["back_path"] is False for n in long) >= 0.6 * len(long)


@pytest.mark.parametrize("seed", [0, 7, 123456789], ids=["seed-0", "seed-7", "seed-large"])
def test_simulator_makes_the_box_of_each_seed(box, seed):
    """A box from simulator(world) acts and reads exactly as SimBox(world, seed), from HOME on."""

    make = simulator(box.world)
    copy, fresh = make(seed), SimBox(box.world, seed=seed)
    trace = []
    for env in (copy, fresh):
        env.home()
        out = [env.read()]
        for name in ("a5", "a5", "a6", "a5", "a8", "a7") * 4:
            o = env.act(action(name))
            out.append((o.true_pose, o.pose, o.collided, o.achieved, env.read()))
        env.home()
        out.append((env.true_pose, env.read()))
        trace.append(out)
    assert trace[0] == trace[1]
    assert make(seed + 1).seed == seed + 1 and make(seed).seed == seed
