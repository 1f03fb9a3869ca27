"""Two implementations against each other: SimBox directly, and SimBox behind the serial protocol.

The same actions with the same seed, on a SimBox driven directly and on the driver → pty →
VirtualKhepera(SimBox) path, give the same readings and outcomes: the same achieved
travel, the same odometry, and a collision on the Khepera exactly when the simulator's
shortfall exceeds the driver's tolerance (the world's collision model is ``stop``, so a
contact shows as encoders short of their target).
"""

from __future__ import annotations

import dataclasses
import random

import pytest
from backends import FAST

from pathrev.environments.khepera import open_khepera
from pathrev.environments.simbox import SimBox
from pathrev.environments.virtual import VirtualKhepera
from pathrev.scenarios import load
from pathrev.theory.actions import ACTIONS, ACTIONS_1D, ACTIONS_2D, Action


def sequence(n: int, seed: int, names=ACTIONS_2D) -> list[Action]:
    """A random walk of thesis actions, with a few arbitrary arcs."""
    rng = random.Random(seed)
    seq = [ACTIONS[rng.choice(names)] for _ in range(n)]
    seq[n // 3] = Action("arc", 230, 90)
    return seq


def run_both(world, seed: int, seq: list[Action], home_at: int | None = None):
    """(direct, through-serial) traces: one (reading, outcome) pair per action."""
    direct = SimBox(world, seed)
    with (
        VirtualKhepera(SimBox(world, seed)) as vk,
        open_khepera(vk.path, home="virtual", **FAST) as k,
    ):
        traces = []
        for env in (direct, k):
            trace = []
            for i, a in enumerate(seq):
                if i == home_at:
                    env.home()
                trace.append((env.read(), env.act(a)))
            traces.append(trace)
        assert vk.error is None
    return traces, k


@pytest.mark.parametrize("seed", [0, 1, 7], ids=["seed0", "seed1", "seed7"])
def test_direct_and_serial_agree(seed):
    """Readings, achieved travel, odometry and (through the tolerance) collisions agree."""
    world = load(None).world
    assert world.collision == "stop"
    (direct, serial_), k = run_both(world, seed, sequence(60, seed), home_at=30)
    collisions = 0
    for (r0, o0), (r1, o1) in zip(direct, serial_, strict=True):
        assert r1.proximity == r0.proximity
        assert o1.commanded == o0.commanded
        assert o1.achieved == o0.achieved
        assert o1.collided == (max(o0.error) > k.tolerance)
        assert o1.pose.x == pytest.approx(o0.pose.x, abs=1e-6)
        assert o1.pose.y == pytest.approx(o0.pose.y, abs=1e-6)
        assert o1.pose.heading == pytest.approx(o0.pose.heading, abs=1e-9)
        collisions += o0.collided
    assert collisions > 0  # the walk does reach the walls


def test_jams_and_reboots_agree():
    """A world's jams look like collisions and its reboots are reported, on both paths."""
    world = dataclasses.replace(load(None).world, jams=((4, 7),), reboots=(10, 15))
    (direct, serial_), k = run_both(world, 3, sequence(20, 3, ACTIONS_1D))
    for i, ((r0, o0), (r1, o1)) in enumerate(zip(direct, serial_, strict=True)):
        assert r1.proximity == r0.proximity, i
        assert o1.achieved == o0.achieved, i
        assert o1.info["rebooted"] == o0.info["rebooted"] == (i in (10, 15)), i
        if o0.info["jammed"]:
            assert o0.collided and o1.collided
        if o1.info["rebooted"]:
            assert not o1.info["travel_known"] and not o1.collided
    assert k.reboots == 2


def test_ambient_reads_do_not_disturb_the_proximity_stream():
    """Reading N then O through the serial path gives the same proximity as N alone."""
    world = load(None).world
    seq = sequence(12, 5)
    plain, _ = run_both(world, 5, seq)
    with (
        VirtualKhepera(SimBox(world, 5)) as vk,
        open_khepera(vk.path, home="virtual", ambient=True, **FAST) as k,
    ):
        with_light = [(k.read(), k.act(a)) for a in seq]
    assert [r.proximity for r, _ in with_light] == [r.proximity for r, _ in plain[1]]
    assert all(r.ambient == (500,) * 8 for r, _ in with_light)
