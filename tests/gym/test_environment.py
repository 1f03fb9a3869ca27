"""pathrev.gym.GymEnvironment under the explorer: every verdict equals the ground truth of the
thesis' definitions, computed apart from pathrev from the environment's own model."""

from __future__ import annotations

import copy
import math

import gymnasium as gym
import pytest

from pathrev import api
from pathrev.errors import ObservationError
from pathrev.explorer import queries, session
from pathrev.gym import GymEnvironment
from pathrev.recording import read_events
from pathrev.scenarios import exploring

#: The grid worlds' actions, in Gymnasium's order, and their counters.
CLIFF_NAMES = ("up", "right", "down", "left")
LAKE_NAMES = ("left", "down", "right", "up")
OPPOSITE = {"up": "down", "down": "up", "left": "right", "right": "left"}
#: MiniGrid: turn around, forward, turn around undoes a step forward (thesis §3.4).
MINIGRID = {"left": "right", "right": "left", "forward": ("left", "left", "forward", "left", "left")}
#: mm a grid cell stands for in the poses the directed strategy sees: about a Khepera's step
#: (16 mm), which its defaults (margin 80 mm, wall radius 15 mm) were chosen for.
CELL = 20.0
SEEDS, RUNS = range(5), 300


def scenario(**keys):
    """The thesis' definitions exactly: the environment's state compared, eps = 0."""
    return exploring("gym", eps_local=0, eps_back_path=0, **keys)


def grid(name: str, seed: int) -> GymEnvironment:
    if name == "CliffWalking-v1":
        env, names, width = gym.make(name), CLIFF_NAMES, 12
    else:
        env, names, width = gym.make(name, is_slippery=False), LAKE_NAMES, 4

    def pose(obs, _env):
        return (int(obs) % width * CELL, -(int(obs) // width) * CELL, 0.0)

    return GymEnvironment(env, OPPOSITE, names=names, seed=seed, pose=pose)


# -- the ground truth, from env.unwrapped.P -------------------------------------------------------


class Model:
    """A deterministic toy-text environment's own model ``P[s][a] = [(1.0, s', r, done)]``: an
    episode's end is absorbing (nothing changes after it until a reset)."""

    def __init__(self, env: GymEnvironment) -> None:
        self.P = env.env.unwrapped.P
        self.names = env.names
        self.home = int(env.env.reset(seed=env.seed)[0])

    def step(self, s: int, done: bool, name: str) -> tuple[int, bool, float]:
        if done:
            return s, True, 0.0
        [(p, s1, reward, end)] = self.P[s][self.names.index(name)]
        assert p == 1.0
        return int(s1), bool(end), float(reward)

    def run(self, s: int, done: bool, names) -> tuple[int, bool]:
        for n in names:
            s, done, _ = self.step(s, done, n)
        return s, done

    def verdicts(self, seq, counters) -> tuple[bool, bool]:
        """Local (the last action, then its counter, against the state before it) and back
        path (the trivial reverse path, against HOME), thesis §3.4–§3.5 with eps = 0."""
        before, done = self.run(self.home, False, seq[:-1])
        mid, done1 = self.run(before, done, [seq[-1]])
        after, _ = self.run(mid, done1, counter(counters, seq[-1]))
        end, done = self.run(self.home, False, seq)
        for a in reversed(seq):
            end, done = self.run(end, done, counter(counters, a))
        return after == before, end == self.home

    def reachable_without_a_fall(self) -> set[int]:
        """The cells reached from HOME by steps that neither end the episode (a hole, the
        goal) nor fall off the cliff (CliffWalking's -100, back to the start)."""
        seen, todo = {self.home}, [self.home]
        while todo:
            s = todo.pop()
            for n in self.names:
                s1, end, reward = self.step(s, False, n)
                if not end and reward > -100 and s1 not in seen:
                    seen.add(s1)
                    todo.append(s1)
        return seen


def counter(counters, name):
    c = counters[name]
    return [c] if isinstance(c, str) else list(c)


def recursive(verdict_of, seq) -> bool:
    """Recursive reversibility: local reversibility of every prefix's last action (§3.4)."""
    return all(verdict_of(tuple(seq[:k]))[0] for k in range(1, len(seq) + 1))


def differences(tree, verdict_of) -> list:
    """The tested nodes whose local, back-path or recursive verdict is not the truth's."""
    out = []
    for node in range(1, len(tree)):
        attrs = tree.attrs(node)
        if attrs["local"] is None:
            continue
        seq = tuple(tree.sequence(node))
        local, back = verdict_of(seq)
        truth = (local, back, recursive(verdict_of, seq))
        got = (attrs["local"], attrs["back_path"], attrs["recursive"])
        if got != truth:
            out.append((seq, got, truth))
    return out


def explore(env, tmp_path, seed, runs=RUNS, **keys):
    out = tmp_path / f"s{seed}"
    session.run(scenario(**keys), out=out, seed=seed, runs=runs, environment=env)
    return session.replay(read_events(out)[1])


@pytest.mark.parametrize("env_id", ["CliffWalking-v1", "FrozenLake-v1"])
def test_grid_verdicts_equal_the_truth_of_the_model(env_id, tmp_path):
    """5 seeds × 300 runs of the directed strategy (its motion learned from the cells'
    poses): every node's local, back-path and recursive verdicts are those computed from
    ``env.unwrapped.P``, and the safe territory (HOME and the cells the safe nodes end in) is
    exactly the cells reachable from HOME without a fall."""
    for seed in SEEDS:
        env = grid(env_id, seed)
        model = Model(env)
        cache: dict = {}

        def verdict_of(seq):
            if seq not in cache:
                cache[seq] = model.verdicts(seq, OPPOSITE)
            return cache[seq]

        tree = explore(env, tmp_path, seed)
        assert len(tree) - 1 > 100
        assert differences(tree, verdict_of) == [], (env_id, seed)
        # HOME (the root, reversible by definition) and where the safe sequences end.
        safe = {model.home} | {
            model.run(model.home, False, tree.sequence(n))[0] for n in queries.safe(tree)
        }
        assert safe == model.reachable_without_a_fall(), (env_id, seed)
        falls = [n for n in range(1, len(tree)) if tree.attrs(n)["local"] is False]
        assert falls  # the walls and the holes (or the cliff) were found


def test_the_thesis_walk_needs_no_poses(tmp_path):
    """Without poses the thesis' walk explores a grid; its verdicts are the truth's too."""
    env = GymEnvironment(gym.make("FrozenLake-v1", is_slippery=False), OPPOSITE, names=LAKE_NAMES)
    model = Model(env)
    tree = explore(env, tmp_path, 0, runs=150, strategy="thesis", p_novel=0.3)
    assert len(tree) > 100
    assert differences(tree, lambda s: model.verdicts(s, OPPOSITE)) == []


# -- MiniGrid: composite counters, ground truth by stepping a copy -----------------------------


def minigrid_state(obs, env):
    u = env.unwrapped
    return (*u.agent_pos, u.agent_dir)


def minigrid_pose(obs, env):
    u = env.unwrapped
    return (u.agent_pos[0] * CELL, -u.agent_pos[1] * CELL, -u.agent_dir * math.pi / 2)


def lava(seed: int) -> GymEnvironment:
    pytest.importorskip("minigrid")
    return GymEnvironment(
        gym.make("MiniGrid-LavaGapS5-v0"), MINIGRID, actions=("left", "right", "forward"),
        seed=seed, state=minigrid_state, pose=minigrid_pose,
    )  # fmt: skip


class Copies:
    """Ground truth by stepping a deep copy of the environment reset to HOME: an episode's
    end is absorbing."""

    def __init__(self, env: GymEnvironment) -> None:
        self.env = env.env
        self.env.reset(seed=env.seed)
        self.home_env = copy.deepcopy(self.env)
        self.index = {n: env.names.index(n) for n in env.names}

    def state(self, e):
        return (*e.unwrapped.agent_pos, e.unwrapped.agent_dir)

    def verdicts(self, seq, counters):
        """One copy driven along the run: the sequence, the last action's counter (the local
        test), the rest of the trivial reverse path (the back-path test)."""
        e = copy.deepcopy(self.home_env)
        done = False

        def do(names):
            nonlocal done
            for a in names:
                if not done:
                    done = bool(e.step(self.index[a])[2])

        home = self.state(e)
        do(seq[:-1])
        before = self.state(e)
        do(seq[-1:])
        do(counter(counters, seq[-1]))
        after = self.state(e)
        for a in reversed(seq[:-1]):
            do(counter(counters, a))
        return after == before, self.state(e) == home


def test_minigrid_lava_verdicts_match_a_copy_stepped_by_hand(tmp_path):
    """5 seeds × 300 runs on MiniGrid-LavaGapS5-v0, ``forward`` undone by the composite
    (left, left, forward, left, left): every verdict matches the ground truth recomputed by
    stepping a deep copy of the environment; the lava and the walls are found."""
    for seed in SEEDS:
        env = lava(seed)
        truth = Copies(env)
        cache: dict = {}

        def verdict_of(seq):
            if seq not in cache:
                cache[seq] = truth.verdicts(seq, MINIGRID)
            return cache[seq]

        tree = explore(env, tmp_path, seed)
        assert len(tree) - 1 > 100
        assert differences(tree, verdict_of) == [], seed
        assert any(tree.attrs(n)["local"] is False for n in range(1, len(tree)))


def test_the_api_queries_and_map_work_on_a_gymnasium_environment(tmp_path, capsys):
    """pathrev.api.explore records a Gymnasium session (header naming it, session.rrd with its
    map), and the tree's queries (pathrev tree) answer on it."""
    from pathrev.cli import main

    result = api.explore(scenario(), environment=grid("FrozenLake-v1", 0), runs=40, seed=0,
                         out=tmp_path / "lake")  # fmt: skip
    header, _ = read_events(result.out)
    assert header["options"]["environment"] == "gym:FrozenLake-v1"
    assert (result.out / "session.rrd").stat().st_size > 0
    assert result.summary["safe"] == len(queries.safe(result.tree)) > 0
    assert header["options"]["actions"] == list(LAKE_NAMES)
    capsys.readouterr()
    assert main(["tree", str(result.out), "--safe", "--json"]) in (0, None)
    printed = capsys.readouterr().out
    assert all(word in printed for word in ("sequence", "recursive"))
    live = (result.out / "session.rrd").stat().st_size
    (result.out / "session.rrd").unlink()
    assert main(["render", str(result.out)]) in (0, None)
    assert abs((result.out / "session.rrd").stat().st_size - live) < 0.2 * live


# -- bad input -------------------------------------------------------------------------------


def test_an_action_space_pathrev_cannot_use_is_a_type_error_naming_it():
    env = gym.make("MountainCarContinuous-v0")
    with pytest.raises(TypeError, match=r"action space Box\(-1\.0, 1\.0, \(1,\), float32\)"):
        GymEnvironment(env, {})


def test_an_observation_space_pathrev_cannot_use_is_a_type_error_naming_it():
    pytest.importorskip("minigrid")
    with pytest.raises(TypeError, match=r"observation space Dict\('direction'"):
        GymEnvironment(gym.make("MiniGrid-LavaGapS5-v0"), MINIGRID,
                       actions=("left", "right", "forward"))  # fmt: skip


def test_a_missing_counter_action_is_a_type_error_naming_the_action():
    env = gym.make("FrozenLake-v1", is_slippery=False)
    with pytest.raises(TypeError, match="counters: action up has no counter-action"):
        GymEnvironment(env, {"left": "right", "right": "left", "down": "up"}, names=LAKE_NAMES)


def test_a_counter_map_that_is_no_involution_is_a_type_error():
    env = gym.make("FrozenLake-v1", is_slippery=False)
    with pytest.raises(TypeError, match="not an involution: left's counter is right, whose counter is up"):
        GymEnvironment(env, {"left": "right", "right": "up", "up": "down", "down": "up"},
                       names=LAKE_NAMES)  # fmt: skip


def test_a_counter_that_is_no_action_is_a_type_error():
    env = gym.make("FrozenLake-v1", is_slippery=False)
    with pytest.raises(TypeError, match=r"counters\[up\]: 'jump' is not an action of Discrete\(4\)"):
        GymEnvironment(env, {**OPPOSITE, "up": "jump"}, names=LAKE_NAMES)


def test_bad_input_records_nothing(tmp_path):
    """The refusal comes when the environment is made: no session folder is written."""
    with pytest.raises(TypeError):
        api.explore(scenario(), environment=GymEnvironment(gym.make("CartPole-v1"), {0: 2}),
                    out=tmp_path / "none")  # fmt: skip
    assert not (tmp_path / "none").exists()


def test_a_state_whose_length_changes_names_the_step(tmp_path):
    env = GymEnvironment(gym.make("FrozenLake-v1", is_slippery=False), OPPOSITE,
                         names=LAKE_NAMES, state=lambda obs, e: (0.0,) * (1 + int(obs) % 2))  # fmt: skip
    with pytest.raises(ObservationError, match=r"run \d+, the read .*: the state has \d components, the environment's earlier states had \d"):
        explore(env, tmp_path, 0, runs=20, strategy="thesis", p_novel=0.5)
    header, events = read_events(tmp_path / "s0")
    assert header["options"]["environment"] == "gym:FrozenLake-v1"


def test_a_gymnasium_environment_passes_the_conformance_checker():
    from pathrev.environments.checker import check_environment

    report = check_environment(grid("CliffWalking-v1", 0))
    assert report == {"acts": 4, "closed": True}
