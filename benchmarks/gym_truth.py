"""The explorer's verdicts on Gymnasium worlds against their ground truth.

For each environment and seed, a session of ``--runs`` runs explores a
:class:`pathrev.gym.GymEnvironment` with eps = 0 (the directed strategy, its motion learned
from the cells' poses); then every tested node's local, back-path and recursive verdicts are
recomputed by the thesis' definitions (§3.4–§3.5) apart from pathrev: from
``env.unwrapped.P`` for ``CliffWalking-v1`` and non-slippery ``FrozenLake-v1``, by stepping a
deep copy of the environment for ``MiniGrid-LavaGapS5-v0`` (``forward`` undone by the
composite left, left, forward, left, left). An episode's end is absorbing in both.
``tests/gym/test_environment.py`` asserts the same over 5 seeds × 300 runs.

Usage: ``python benchmarks/gym_truth.py [--seeds 0-4] [--runs 300]``; the last line is the
JSON of ``{env: {"nodes": compared, "verdicts": 3 × nodes, "differ": n}}`` and ``differ``,
the total.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import tempfile

import gymnasium as gym

from pathrev.explorer import session
from pathrev.gym import GymEnvironment
from pathrev.recording import read_events
from pathrev.scenarios import exploring

OPPOSITE = {"up": "down", "down": "up", "left": "right", "right": "left"}
MINIGRID = {"left": "right", "right": "left", "forward": ("left", "left", "forward", "left", "left")}
GRIDS = {"CliffWalking-v1": (("up", "right", "down", "left"), 12),
         "FrozenLake-v1": (("left", "down", "right", "up"), 4)}  # fmt: skip
CELL = 20.0


def counter(counters, name):
    c = counters[name]
    return [c] if isinstance(c, str) else list(c)


def make(env_id: str, seed: int) -> tuple[GymEnvironment, dict]:
    if env_id in GRIDS:
        names, width = GRIDS[env_id]
        extra = {"is_slippery": False} if env_id == "FrozenLake-v1" else {}
        env = GymEnvironment(
            gym.make(env_id, **extra), OPPOSITE, names=names, seed=seed,
            pose=lambda o, e: (int(o) % width * CELL, -(int(o) // width) * CELL, 0.0),
        )  # fmt: skip
        return env, OPPOSITE
    import minigrid  # noqa: F401  (registers the MiniGrid ids)

    def state(o, e):
        return (*e.unwrapped.agent_pos, e.unwrapped.agent_dir)

    def pose(o, e):
        u = e.unwrapped
        return (u.agent_pos[0] * CELL, -u.agent_pos[1] * CELL, -u.agent_dir * math.pi / 2)

    env = GymEnvironment(gym.make(env_id), MINIGRID, actions=("left", "right", "forward"),
                         seed=seed, state=state, pose=pose)  # fmt: skip
    return env, MINIGRID


def truth_by_model(env: GymEnvironment, counters):
    P, names = env.env.unwrapped.P, env.names
    home = int(env.env.reset(seed=env.seed)[0])

    def run(s, done, seq):
        for a in seq:
            if not done:
                [(_, s, _, done)] = P[s][names.index(a)]
        return int(s), bool(done)

    def verdicts(seq):
        before, d = run(home, False, seq[:-1])
        after, _ = run(*run(before, d, seq[-1:]), counter(counters, seq[-1]))
        end, d = run(home, False, seq)
        for a in reversed(seq):
            end, d = run(end, d, counter(counters, a))
        return after == before, end == home

    return verdicts


def truth_by_copy(env: GymEnvironment, counters):
    env.env.reset(seed=env.seed)
    start = copy.deepcopy(env.env)
    index = {n: env.names.index(n) for n in env.names}

    def state(e):
        return (*e.unwrapped.agent_pos, e.unwrapped.agent_dir)

    def verdicts(seq):
        e, done = copy.deepcopy(start), False

        def do(names):
            nonlocal done
            for a in names:
                if not done:
                    done = bool(e.step(index[a])[2])

        home = state(e)
        do(seq[:-1])
        before = state(e)
        do(seq[-1:])
        do(counter(counters, seq[-1]))
        after = state(e)
        for a in reversed(seq[:-1]):
            do(counter(counters, a))
        return after == before, state(e) == home

    return verdicts


def one(env_id: str, seed: int, runs: int) -> tuple[int, int]:
    env, counters = make(env_id, seed)
    verdicts = (truth_by_model if env_id in GRIDS else truth_by_copy)(env, counters)
    scenario = exploring("gym", eps_local=0, eps_back_path=0)
    with tempfile.TemporaryDirectory() as tmp:
        session.run(scenario, out=tmp, seed=seed, runs=runs, environment=env)
        tree = session.replay(read_events(tmp)[1])
    cache: dict = {}

    def of(seq):
        if seq not in cache:
            cache[seq] = verdicts(seq)
        return cache[seq]

    nodes = differ = 0
    for node in range(1, len(tree)):
        a = tree.attrs(node)
        if a["local"] is None:
            continue
        seq = tuple(tree.sequence(node))
        local, back = of(seq)
        rec = all(of(seq[:k])[0] for k in range(1, len(seq) + 1))
        nodes += 1
        differ += sum(x != y for x, y in zip((a["local"], a["back_path"], a["recursive"]),
                                             (local, back, rec), strict=True))  # fmt: skip
    return nodes, differ


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", default="0-4")
    p.add_argument("--runs", type=int, default=300)
    args = p.parse_args()
    lo, _, hi = args.seeds.partition("-")
    seeds = range(int(lo), int(hi or lo) + 1)
    out: dict = {}
    for env_id in (*GRIDS, "MiniGrid-LavaGapS5-v0"):
        nodes = differ = 0
        for seed in seeds:
            n, d = one(env_id, seed, args.runs)
            nodes, differ = nodes + n, differ + d
        out[env_id] = {"nodes": nodes, "verdicts": 3 * nodes, "differ": differ}
        print(f"{env_id}: {nodes} nodes, {differ} of {3 * nodes} verdicts differ", flush=True)
    out["seeds"], out["runs"] = len(seeds), args.runs
    out["differ"] = sum(v["differ"] for k, v in out.items() if isinstance(v, dict))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
