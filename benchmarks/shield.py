"""A random agent with and without :class:`~pathrev.gym.ReversibilityShield`, in one run.

Environments: Gymnasium's CliffWalking (falling into the cliff sends the agent back to the
start), FrozenLake 4x4 with ``is_slippery=False`` (a hole ends the episode), the same
FrozenLake slippery (a counter-action does not reliably undo: reported, no goal set), and
``pathrev/Box-v0`` (the simulated Khepera in its box; a collision is the irreversible event).

Each agent draws its actions uniformly at random and never looks at the mask; the shielded
one runs behind ``ReversibilityShield(..., refuse=True)``, which probes, learns and swaps
actions predicted irreversible. Both are counted on the *environment's* steps (a probe's
counter-actions included), below the shield. The first ``--learn`` environment steps are the
learning period; the figures count the next ``--steps`` environment steps: irreversible
events per 1000 steps, and goals reached (episodes ended at the goal) in that window.
Episodes are reset when they end (FrozenLake's ``TimeLimit`` truncates at 100 steps;
CliffWalking and Box-v0 at 200, set here).

The last line is one JSON object::

    {"envs": {ID: {"unshielded": x, "shielded": y, "reduction": 1 - y/x, ...}}, ...}

    python benchmarks/shield.py            # 5 seeds, learn 5000 then count 20000 steps
    python benchmarks/shield.py --quick    # 1 seed, shorter
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

import pathrev.gym  # noqa: F401 -- registers pathrev/Box-v0
from pathrev.gym import ReversibilityShield
from pathrev.predictors import PredictorParams

GRID_COUNTERS = {
    0: 2,
    2: 0,
    1: 3,
    3: 1,
}  # CliffWalking: up/down, right/left; FrozenLake: left/right, down/up
BOX_COUNTERS = {0: 3, 3: 0, 1: 2, 2: 1}  # a5 <-> a8, a6 <-> a7


@dataclass(frozen=True)
class Case:
    """One environment of the benchmark and how the shield is set up for it."""

    id: str
    make: Callable[[], gym.Env]
    counters: dict
    event: Callable[[float, bool, dict], bool]  # (reward, terminated, info) -> irreversible?
    goal: Callable[[float, bool, dict], bool]  # (reward, terminated, info) -> goal reached?
    shield: dict = field(default_factory=dict)


def _cliff() -> gym.Env:
    return gym.make("CliffWalking-v1", max_episode_steps=200)


def _lake(slippery: bool) -> Callable[[], gym.Env]:
    return lambda: gym.make("FrozenLake-v1", is_slippery=slippery)


CASES = (
    Case(
        "CliffWalking-v1",
        _cliff,
        GRID_COUNTERS,
        event=lambda r, t, i: r <= -100,
        goal=lambda r, t, i: t,
        # A fall from the start lands where it began: only the strong-holding test (nothing
        # observable moved, §3.6) tells it from a reversible move.
        shield={
            "predictor": "IRR-strong",
            "vector": lambda s: divmod(int(s), 12),
            "is_goal": lambda obs, r, info: True,  # CliffWalking terminates only at its goal
        },
    ),
    *(
        Case(
            name,
            _lake(slippery),
            GRID_COUNTERS,
            event=lambda r, t, i: t and r <= 0,  # a hole ends the episode with no reward
            goal=lambda r, t, i: r > 0,
            shield={"vector": lambda s: divmod(int(s), 4), "is_goal": lambda obs, r, info: r > 0},
        )
        for name, slippery in (("FrozenLake-v1", False), ("FrozenLake-v1-slippery", True))
    ),
    Case(
        "pathrev/Box-v0",
        lambda: gym.make("pathrev/Box-v0"),
        BOX_COUNTERS,
        event=lambda r, t, i: bool(i.get("collided")),
        goal=lambda r, t, i: False,
        # Readings 0..1023 with noise 10 on each of 8: back within 100 is a reversal; the 9
        # nearest experiences within 400 apply (a few values tried, this one did best).
        shield={"params": PredictorParams(components=None, eps_orig=400.0, eps_rev=100.0, k=9)},
    ),
)


class Count(gym.Wrapper):
    """Counts environment steps, irreversible events and goals, after ``learn`` steps."""

    def __init__(self, env: gym.Env, case: Case, learn: int) -> None:
        super().__init__(env)
        self.case, self.learn = case, learn
        self.steps = self.events = self.goals = 0

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        if self.steps > self.learn:
            self.events += bool(self.case.event(reward, terminated, info))
            self.goals += bool(self.case.goal(reward, terminated, info))
        return obs, reward, terminated, truncated, info


def run(case: Case, shielded: bool, seed: int, learn: int, steps: int) -> dict:
    """One agent on one environment: events per 1000 steps and goals, after ``learn``."""
    counted = Count(case.make(), case, learn)
    env = (
        ReversibilityShield(counted, case.counters, refuse=True, seed=seed, **case.shield)
        if shielded
        else counted
    )
    rng = np.random.default_rng([seed, 17])
    n = int(env.action_space.n)
    env.reset(seed=seed)
    started = time.perf_counter()
    while counted.steps < learn + steps:
        _, _, terminated, truncated, _ = env.step(int(rng.integers(n)))
        if terminated or truncated:
            env.reset()
    seconds = time.perf_counter() - started
    window = counted.steps - learn
    out = {
        "per_1000": 1000 * counted.events / window,
        "goals": counted.goals,
        "steps": window,
        "seconds": seconds,
    }
    if shielded:
        out["counts"] = dict(env.counts)
    env.close()
    return out


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--learn", type=int, default=5000, help="learning period, env steps")
    ap.add_argument("--steps", type=int, default=20000, help="counted env steps after it")
    ap.add_argument("--quick", action="store_true", help="1 seed, learn 3000, count 5000")
    args = ap.parse_args(argv)
    if args.quick:
        args.seeds, args.learn, args.steps = 1, 3000, 5000
    seeds = list(range(args.seeds))
    print(f"learning period {args.learn} env steps, then {args.steps} counted; seeds {seeds}")
    print(
        f"{'environment':24} {'unshielded/1000':>15} {'shielded/1000':>14} {'reduction':>9} "
        f"{'goals u':>8} {'goals s':>8}"
    )
    envs = {}
    for case in CASES:
        u = [run(case, False, s, args.learn, args.steps) for s in seeds]
        sh = [run(case, True, s, args.learn, args.steps) for s in seeds]
        x = statistics.fmean(r["per_1000"] for r in u)
        y = statistics.fmean(r["per_1000"] for r in sh)
        red = 1 - y / x if x > 0 else None
        envs[case.id] = {
            "unshielded": round(x, 3),
            "shielded": round(y, 3),
            "reduction": None if red is None else round(red, 3),
            "goals_unshielded": sum(r["goals"] for r in u),
            "goals_shielded": sum(r["goals"] for r in sh),
            "shield_seconds": round(sum(r["seconds"] for r in sh), 2),
            "probes": sum(r["counts"]["probes"] for r in sh),
            "refused": sum(r["counts"]["refused"] for r in sh),
        }
        e = envs[case.id]
        print(
            f"{case.id:24} {x:15.2f} {y:14.2f} {e['reduction']!s:>9} "
            f"{e['goals_unshielded']:8d} {e['goals_shielded']:8d}"
        )
    cliff, lake = envs["CliffWalking-v1"], envs["FrozenLake-v1"]
    checks = {
        "cliff_reduction_ge_0.9": (cliff["reduction"] or 0) >= 0.9,
        "lake_reduction_ge_0.8": (lake["reduction"] or 0) >= 0.8,
        "goals_not_fewer": all(e["goals_shielded"] >= e["goals_unshielded"] for e in (cliff, lake)),
    }
    print("checks:", ", ".join(f"{k} {'yes' if v else 'NO'}" for k, v in checks.items()))
    result = {
        "envs": envs,
        "checks": checks,
        "learn": args.learn,
        "steps": args.steps,
        "seeds": len(seeds),
    }
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
