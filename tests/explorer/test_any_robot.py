"""The explorer on a robot pathrev does not define: a state vector of its own length, named
actions with their counter-actions (one composite), no wheels, optional odometry."""

from __future__ import annotations

import json

import pytest

from pathrev import api
from pathrev.environments.base import Environment, Observation, Outcome, Pose
from pathrev.errors import ObservationError
from pathrev.explorer.explorer import Explorer, Planned
from pathrev.explorer.strategies import Choice
from pathrev.recording import read_events
from pathrev.scenarios import exploring
from pathrev.theory.actions import Action, Discrete

#: The cells of the toy's world: x in 0..5, y in 0..3. Column 4 is a pit: a robot that
#: enters it stays there (an irreversible fall). Walls around: a move into one does nothing.
WIDTH, HEIGHT, PIT = 6, 4, 4
MOVES = {"east": (1, 0), "west": (-1, 0), "north": (0, 1), "south": (0, -1), "leap": (2, 0)}


class Toy(Environment):
    """A point robot on a grid, three sensors ``(x, y, fallen)``; ``leap`` moves two cells
    east and its counter-action is the composite ``(west, west)``."""

    name = "toy"
    actions = Discrete(
        tuple(Action(n) for n in MOVES),
        {"east": "west", "west": "east", "north": "south", "south": "north", "leap": ("west", "west")},
    )

    def __init__(self, odometry: bool = False, home=(0, 1)) -> None:
        self.start = home
        self.has_odometry = odometry
        self.home()

    def home(self) -> None:
        self.x, self.y = self.start
        self.fallen = False

    def read(self) -> Observation:
        return Observation((self.x, self.y, float(self.fallen)), ("x", "y", "fallen"))

    def step(self, name: str) -> bool:
        """Move (the world's rule, shared with the ground truth); returns a collision."""
        if self.fallen:
            return False
        dx, dy = MOVES[name]
        for _ in range(abs(dx) or 1):
            nx, ny = self.x + (1 if dx > 0 else -1 if dx < 0 else 0), self.y + dy
            if not (0 <= nx < WIDTH and 0 <= ny < HEIGHT):
                return True
            self.x, self.y = nx, ny
            if self.x == PIT:
                self.fallen = True
                return False
        return False

    def act(self, action: Action) -> Outcome:
        hit = self.step(action.name)
        return Outcome(action, collided=hit, pose=self.odometry())

    def odometry(self):
        """10 cm a cell, from HOME."""
        if not self.has_odometry:
            return None
        return Pose((self.x - self.start[0]) * 100.0, (self.y - self.start[1]) * 100.0, 0.0)


def truth(sequence) -> tuple[bool, bool]:
    """Local and back-path reversibility of ``sequence`` in the toy world, exactly (eps = 0):
    the states before and after the last action and its counter, HOME's and the end's."""
    env = Toy()
    for name in sequence[:-1]:
        env.step(name)
    before = env.read().state
    env.step(sequence[-1])
    counters = {"east": ["west"], "west": ["east"], "north": ["south"], "south": ["north"],
                "leap": ["west", "west"]}  # fmt: skip
    for name in counters[sequence[-1]]:
        env.step(name)
    local = env.read().state == before
    env = Toy()
    home = env.read().state
    for name in sequence:
        env.step(name)
    for name in reversed(sequence):
        for c in counters[name]:
            env.step(c)
    return local, env.read().state == home


def scenario(**keys):
    return exploring("toy", eps_local=0, eps_back_path=0, **keys)


def test_a_three_sensor_robot_runs_through_the_api(tmp_path):
    """pathrev.api.explore explores the toy: the header names it, the tree's actions are its
    own, every tested node's verdicts are the ground truth, HOME fans out into its actions."""
    result = api.explore(
        scenario(strategy="thesis", p_novel=0.5), environment=Toy(), runs=80, seed=3,
        out=tmp_path / "toy",
    )
    header, events = read_events(result.out)
    assert header["options"]["environment"] == "toy"
    assert result.summary["runs"] == 80 and result.summary["robot_time_s"] is None
    tree = result.tree
    tested = 0
    for node in range(1, len(tree)):
        attrs = tree.attrs(node)
        if attrs["local"] is None:
            continue
        tested += 1
        seq = tree.sequence(node)
        assert set(seq) <= set(MOVES)
        assert (attrs["local"], attrs["back_path"]) == truth(seq), seq
    assert tested > 20
    assert set(tree.children(tree.root)) == set(MOVES)
    states = [e["before"] for e in events if e.get("type") == "test"]
    assert states and all(len(s) == 3 for s in states)


def test_a_composite_counter_is_executed_in_turn():
    """``leap``'s counter-action is ``(west, west)``: its run's reverse phase executes both,
    and the local test compares after the second."""
    events = []
    explorer = Explorer(Toy(), scenario(strategy="thesis").explore, seed=0,
                        record=lambda e: events.append(e) or e)
    end = explorer.run(0, Planned("predefined", ("leap",)))
    reverse = [e["action"] for e in events if e["type"] == "action" and e["phase"] == "reverse"]
    assert reverse == ["west", "west"]
    assert end["observation"]["local"] is True  # (0,1) -> (2,1) -> (0,1)
    assert all(e["commanded"] is None for e in events if e["type"] == "action")
    end = explorer.run(1, Planned("predefined", ("east", "east", "leap")))  # (2,1) -> pit
    assert end["observation"]["local"] is False and end["observation"]["back_path"] is False
    assert explorer.tree.attrs(end["node"])["recursive"] is False


def test_the_directed_strategy_learns_the_motion_from_the_odometry(tmp_path):
    """With odometry but no motion model, the directed strategy learns each action's mean
    odometry change from the tree; it explores, and a resumed session equals an
    uninterrupted one."""
    full = api.explore(scenario(), environment=Toy(odometry=True), runs=40, seed=1,
                       out=tmp_path / "full")
    api.explore(scenario(), environment=Toy(odometry=True), runs=20, seed=1, out=tmp_path / "cut")
    again = api.resume_explore(tmp_path / "cut", runs=40, environment=Toy(odometry=True))
    assert json.dumps(full.tree.to_json(), sort_keys=True) == json.dumps(
        again.tree.to_json(), sort_keys=True
    )
    cells = {tuple(full.tree.attrs(n)["pose"][:2]) for n in range(1, len(full.tree))
             if full.tree.attrs(n)["pose"] is not None}
    assert len(cells) >= 8  # it spread over the grid, not around HOME only
    for node in range(1, len(full.tree)):
        attrs = full.tree.attrs(node)
        if attrs["local"] is not None:
            assert (attrs["local"], attrs["back_path"]) == truth(full.tree.sequence(node))


class Breadth:
    """A strategy of our own: the shallowest node with an untried action, actions in order."""

    name = "breadth"

    def __init__(self) -> None:
        self.told = 0

    def choose(self, tree, refused, rng):
        frontier = [tree.root]
        while frontier:
            for node in frontier:
                left = [a for a in MOVES if a not in tree.children(node)]
                if left and tree.attrs(node)["local"] is not False:
                    return Choice(node, (left[0],))
            frontier = [c for n in frontier for c in tree.children(n).values()]
        return Choice(tree.root)

    def changed(self, nodes):
        self.told += 1

    def hazard(self, node):
        pass

    def passed(self, nodes):
        pass


class Counting:
    """A predictor of our own: says every action is reversible, counts what it is told."""

    name = "optimist"

    def __init__(self) -> None:
        self.asked: list[str] = []
        self.seen = 0

    def predict(self, state, action):
        self.asked.append(action.name)
        return True

    def observe(self, transition):
        self.seen += 1


def test_strategies_and_predictors_are_injected_as_objects(tmp_path):
    """An object implementing Strategy chooses the runs, one implementing Predictor is asked
    and taught; the recording names both."""
    strategy, predictor = Breadth(), Counting()
    result = api.explore(scenario(), environment=Toy(), runs=5, seed=0, out=tmp_path / "mine",
                         strategy=strategy, predictor=predictor)
    header, _ = read_events(result.out)
    assert header["options"]["strategy"] == "breadth"
    assert header["options"]["predictor"] == "optimist"
    assert [result.tree.sequence(n) for n in range(1, 6)] == [[a] for a in MOVES]
    assert predictor.asked == list(MOVES) and predictor.seen == 10  # two transitions a test
    assert strategy.told == 5
    assert result.summary["predictor"]["name"] == "optimist"


class Shrinking(Toy):
    """Loses a sensor after its third action."""

    def act(self, action):
        self.count = getattr(self, "count", 0) + 1
        return super().act(action)

    def read(self):
        obs = super().read()
        return Observation(obs.state[:2]) if getattr(self, "count", 0) >= 3 else obs


def test_a_state_whose_length_changes_is_an_error_naming_the_step(tmp_path):
    with pytest.raises(ObservationError, match=r"run \d+, the read .*: the state has 2 components, the environment's earlier states had 3"):
        api.explore(scenario(strategy="thesis"), environment=Shrinking(), runs=5, seed=0,
                    out=tmp_path / "bad")


def test_an_environment_that_reads_no_observation_is_an_error(tmp_path):
    class Raw(Toy):
        def read(self):
            return (self.x, self.y)

    with pytest.raises(ObservationError, match="run 0, the read at HOME: read\\(\\) must return an Observation"):
        api.explore(scenario(), environment=Raw(), runs=2, seed=0, out=tmp_path / "raw")


def test_a_session_resumes_only_with_the_environment_it_was_recorded_with(tmp_path):
    """Resuming a toy's session without the toy, or with another environment, is refused
    before anything is written."""
    from pathrev.errors import UsageError

    api.explore(scenario(strategy="thesis"), environment=Toy(), runs=3, seed=0,
                out=tmp_path / "toy")
    before = (tmp_path / "toy" / "events.jsonl").read_bytes()
    with pytest.raises(UsageError, match="recorded with the environment 'toy'; give it again"):
        api.resume_explore(tmp_path / "toy", runs=6)

    class Other(Toy):
        name = "other"

    with pytest.raises(UsageError, match="environment='other': the session was recorded with 'toy'"):
        api.resume_explore(tmp_path / "toy", runs=6, environment=Other())
    assert (tmp_path / "toy" / "events.jsonl").read_bytes() == before
    again = api.resume_explore(tmp_path / "toy", runs=6, environment=Toy())
    assert again.summary["runs"] == 6


def test_the_toy_passes_the_conformance_checker():
    from pathrev.environments.checker import ConformanceError, check_environment

    assert check_environment(Toy(odometry=True))["acts"] == len(MOVES)
    assert check_environment(Toy())["acts"] == len(MOVES)
    with pytest.raises(ConformanceError, match="the state has 2 components, an earlier one had 3"):
        check_environment(Shrinking())


@pytest.mark.parametrize("name", ["IRR", "REW", "REW2", "RL", "RL2", "RND", "IRR-strong", "MAJ"])
def test_every_predictor_learns_from_a_robot_without_wheels(name):
    """Each of pathrev's predictors, as the explorer's, learns from the toy's local tests (no
    wheel counters, three sensors) and answers about its actions."""
    explorer = Explorer(Toy(), scenario(strategy="thesis", p_novel=0.5).explore, seed=0,
                        predictor=name)
    for r in range(30):
        explorer.run(r)
    verdicts = {explorer.learner.predict((1.0, 1.0, 0.0), a) for a in MOVES}
    assert verdicts <= {True, False, None}
    assert explorer.learner.name == name


def test_a_wheeled_robot_of_its_own_steers_by_its_own_kinematics():
    """A Khepera-like robot (no declared actions) with a motion model of its own: the
    steered strategy's moves are computed with its wheels, not the Khepera's."""
    from pathrev.environments.simbox import SimBox
    from pathrev.scenarios import load
    from pathrev.theory.actions import Kinematics

    class Big(SimBox):
        motion = Kinematics(mm_per_pulse=0.5, wheel_base_mm=300.0, limit=100_000, radius_mm=35.0)

    box = load(None)
    explorer = Explorer(Big(box.world, seed=0), box.explore, seed=0)
    assert explorer.spec.kinematics == Big.motion
    assert explorer.strategy.kinematics == Big.motion


def test_an_action_space_the_explorer_cannot_use_is_refused_before_recording(tmp_path):
    class Odd(Toy):
        actions = ("east", "west")

    with pytest.raises(TypeError, match=r"actions: \('east', 'west'\) is not an action space"):
        api.explore(scenario(), environment=Odd(), runs=2, out=tmp_path / "odd")
    assert not (tmp_path / "odd").exists()
    from pathrev.explorer import session

    with pytest.raises(TypeError, match="is not an action space"):
        session.run(scenario(), out=tmp_path / "odd2", environment=Odd(), runs=2)
    assert not (tmp_path / "odd2" / "events.jsonl").exists()


def test_a_declared_family_of_wheel_moves_is_steered_with_the_robot_motion_model():
    """An environment that declares the continuous family (WheelMoves) and its motion model
    is explored by the steered strategy with that model; without a motion model the space is
    refused (it cannot be steered)."""
    from pathrev.environments.simbox import SimBox
    from pathrev.explorer.strategies import Steered
    from pathrev.scenarios import load
    from pathrev.theory.actions import WheelMoves

    box = load(None)

    class Declaring(SimBox):
        actions = WheelMoves(limit=20_000, eps=20)

    explorer = Explorer(Declaring(box.world, seed=0), box.explore, seed=0)
    assert isinstance(explorer.strategy, Steered) and explorer.spec.space() is Declaring.actions
    end = explorer.run(0)
    assert end["sequence"] and end["sequence"][0].startswith("(")

    class Unsteerable(Declaring):
        motion = None

    with pytest.raises(TypeError, match="needs the environment's motion model"):
        Explorer(Unsteerable(box.world, seed=0), box.explore, seed=0)
