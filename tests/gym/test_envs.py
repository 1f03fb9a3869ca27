"""The Gymnasium environments of the simulated box: API conformance, seeding, worlds, info."""

from __future__ import annotations

import warnings
from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pathrev.gym
from pathrev.errors import ScenarioError
from pathrev.gym import IDS, MAX_EPISODE_STEPS, BoxEnv, Corridor1DEnv
from pathrev.scenarios import load

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


@pytest.mark.parametrize("env_id", sorted(IDS))
def test_check_env_passes_with_warnings_as_errors(env_id):
    """Gymnasium's own checker finds nothing to warn about on every registered id."""
    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize(
    ("env_id", "names"),
    [
        ("pathrev/Box-v0", ["a5", "a6", "a7", "a8"]),
        ("pathrev/Corridor1D-v0", ["a1", "a2", "a3", "a4"]),
    ],
)
def test_action_sets(env_id, names):
    """Box-v0 has the 2D actions a5-a8, Corridor1D-v0 the 1D actions a1-a4, as Discrete(4)."""
    env = gym.make(env_id)
    assert env.action_space == gym.spaces.Discrete(4)
    assert [a.name for a in env.unwrapped.actions] == names
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs) and obs.shape == (8,)
    env.close()


def _run(env: gym.Env, seed: int, steps: int = 60) -> list:
    obs, info = env.reset(seed=seed)
    out = [(obs.tolist(), info["true_pose"])]
    rng = np.random.default_rng(99)
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(int(rng.integers(4)))
        out.append((obs.tolist(), reward, info["collided"], info["pose"], info["true_pose"]))
        if terminated or truncated:
            obs, info = env.reset()
            out.append((obs.tolist(), info["true_pose"]))
    return out


@pytest.mark.parametrize("env_id", sorted(IDS))
def test_reset_with_a_seed_reproduces_the_run(env_id):
    """The same seed gives the same observations, poses and collisions; another seed does not."""
    env = gym.make(env_id, max_episode_steps=25)
    first = _run(env, seed=5)
    again = _run(env, seed=5)
    other = _run(env, seed=6)
    assert first == again
    assert first != other
    env.close()


def test_unseeded_reset_continues_the_seeded_stream():
    """Resets without a seed after a seeded one are reproducible too (Gymnasium's rule)."""
    a, b = gym.make("pathrev/Box-v0"), gym.make("pathrev/Box-v0")
    a.reset(seed=3)
    b.reset(seed=3)
    for _ in range(3):
        oa, ia = a.reset()
        ob, ib = b.reset()
        assert oa.tolist() == ob.tolist() and ia == ib


def test_episodes_are_truncated_never_terminated():
    """An episode is truncated after max_episode_steps; the box never terminates."""
    env = gym.make("pathrev/Corridor1D-v0")
    env.reset(seed=1)
    ends = []
    for _ in range(MAX_EPISODE_STEPS):
        _, _, terminated, truncated, _ = env.step(0)
        ends.append((terminated, truncated))
    assert ends[-1] == (False, True)
    assert all(e == (False, False) for e in ends[:-1])


def test_info_holds_collision_and_both_poses():
    """Driving forward in the corridor collides; info says so, odometry and truth both move."""
    env = gym.make("pathrev/Corridor1D-v0")
    _, info = env.reset(seed=2)
    assert info["pose"] == (0.0, 0.0, 0.0) and not info["collided"]
    start = info["true_pose"]
    collided, reward = [], []
    for _ in range(6):  # a1 = 24 mm, 30 mm of free travel ahead
        _, r, _, _, info = env.step(0)
        collided.append(info["collided"])
        reward.append(r)
    assert not collided[0] and collided[-1]
    assert reward == [-1.0 if c else 0.0 for c in collided]
    assert info["pose"][0] > 20 and info["true_pose"][0] > start[0] + 20
    assert info["action"] == "a1"


def test_corridor_is_the_local_1d_world_without_its_jams():
    """The packaged corridor equals the [world] of scenarios/local-1d.toml, jams removed."""
    world = load(SCENARIOS / "local-1d.toml").world
    assert world.jams  # the file schedules jams; the default environment drops them
    assert Corridor1DEnv().world == replace(world, jams=())


def test_box_defaults_to_the_embedded_box_and_takes_a_scenario_file(tmp_path):
    """Box-v0's default world is the embedded box; scenario=PATH replaces it."""
    assert BoxEnv().world == load(None).world
    env = gym.make("pathrev/Box-v0", scenario=SCENARIOS / "triangle.toml")
    assert env.unwrapped.world == load(SCENARIOS / "triangle.toml").world
    env.close()
    path = tmp_path / "small.toml"
    path.write_text(
        "[world]\narena = [[0, 0], [200, 0], [200, 200], [0, 200]]\nhome = [100, 100, 0]\n"
    )
    env = gym.make("pathrev/Corridor1D-v0", scenario=str(path))
    assert env.unwrapped.world.arena[1] == (200.0, 0.0)
    env.reset(seed=0)
    env.step(0)
    env.close()


def test_bad_scenario_is_one_clear_error(tmp_path):
    """A missing scenario file is a ScenarioError naming it, raised by gym.make."""
    with pytest.raises(ScenarioError, match="no such scenario file"):
        gym.make("pathrev/Box-v0", scenario=tmp_path / "nope.toml")


def test_invalid_actions_are_refused():
    """An action outside the space is a ValueError; stepping before reset asks for a reset."""
    env = BoxEnv()
    with pytest.raises(gym.error.ResetNeeded):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not in Discrete"):
        env.step(4)


def test_registering_again_is_harmless():
    """register() can run twice (e.g. after a reload) without Gymnasium complaining."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pathrev.gym.register()
    assert all(env_id in gym.registry for env_id in IDS)
