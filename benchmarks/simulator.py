"""How fast the simulated box runs: actions per second, each an act followed by a read.

Two worlds: the thesis' box (the embedded default) and the same box with a dozen extra wall
segments (three square posts). Random 2D actions (a5..a8) drive the robot; each action is
``act`` then ``read`` of the 8 sensors. The same actions then drive a differential-drive
robot in an equivalent box in ir-sim (``pip install ir-sim``; a benchmark-only dependency),
set up as closely as it allows: a disc of the Khepera's radius, 8 ``lidar2d`` sensors of 5
beams over the same cone, mounted by offsets at the Khepera's sensor angles, headless, and
speed and acceleration limits raised so that one action is one step, its collision mode
``contact`` (an immovable wall stops the robot, the nearest to SimBox's ``stop``). SimBox
runs its world's sensor model (3 rays a cone by default), ir-sim 5 beams a sensor.

SimBox's figure is over ``--walks`` random walks (seeds ``seed``, ``seed + 1``, ...), all
their actions over all their time: a walk that happens to linger among the posts reads more
walls, so one walk alone moves by ±10% with its seed or any change to the physics.

Both run in this process on one core, in interleaved rounds (a busy spell of a shared
machine then slows both), timed in process CPU time; each figure is the best of the rounds
(the medians are reported too).

Prints one JSON line last: ``actions_per_s`` and ``ratio_vs_irsim`` (each the lower of the
two worlds), plus the details. If ir-sim cannot be set up, ``ratio_vs_irsim`` is ``null``
and ``irsim_error`` says why.

    python benchmarks/simulator.py [--actions N] [--walks W] [--irsim-actions M] [--rounds R]
                                   [--seed S]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import sys
import tempfile
import time
from dataclasses import replace

from pathrev.environments.robot import MM_PER_PULSE, RADIUS_MM, SENSOR_ANGLES_DEG, WHEEL_BASE_MM
from pathrev.environments.simbox import SimBox, WorldSpec
from pathrev.scenarios import load
from pathrev.theory.actions import ACTIONS, ACTIONS_2D, Action

#: Three square posts, 40 mm wide: twelve extra wall segments inside the 500 x 350 mm box.
POSTS = (
    ((150, 110), (190, 110), (190, 150), (150, 150)),
    ((310, 220), (350, 220), (350, 260), (310, 260)),
    ((360, 70), (400, 70), (400, 110), (360, 110)),
)
#: One ir-sim step per action.
STEP_TIME = 0.1


def worlds() -> dict[str, WorldSpec]:
    """The two benchmark worlds: the default box, and the box with the posts."""
    box = load(None).world
    return {"box": box, "box+12": replace(box, obstacles=POSTS)}


def random_actions(n: int, seed: int) -> list[Action]:
    """``n`` random 2D actions."""
    rng = random.Random(seed)
    return [ACTIONS[rng.choice(ACTIONS_2D)] for _ in range(n)]


def _clock() -> float:
    """CPU time of this process: the machine may be shared, and wall time would count the others."""
    return time.process_time()


def simbox_round(world: WorldSpec, seq: list[Action], seed: int) -> tuple[float, int]:
    """One timed SimBox run of ``seq`` (act + read each): ``(CPU seconds, collisions)``."""
    env = SimBox(world, seed=seed)
    act, read = env.act, env.read
    collisions = 0
    start = _clock()
    for a in seq:
        collisions += act(a).collided
        read()
    return _clock() - start, collisions


def irsim_yaml(world: WorldSpec, half_angle_deg: float, beams: int) -> str:
    """An ir-sim world file (YAML, metres) equivalent to ``world``."""
    m = 0.001

    def pts(poly, close):
        vs = [[round(x * m, 6), round(y * m, 6)] for x, y in poly]
        return vs + [vs[0]] if close else vs

    xs = [p[0] for p in world.arena]
    ys = [p[1] for p in world.arena]
    hx, hy, hdeg = world.home
    sensors = []
    for a in SENSOR_ANGLES_DEG:
        phi = math.radians(a)
        sensors.append(
            {
                "name": "lidar2d",
                "range_min": 0.0,
                "range_max": world.sensors.range_mm * m,
                "angle_range": 2 * math.radians(half_angle_deg),
                "number": beams,
                "offset": [RADIUS_MM * m * math.cos(phi), RADIUS_MM * m * math.sin(phi), phi],
            }
        )
    obstacles = [
        {"shape": {"name": "linestring", "vertices": pts(world.arena, True)}, "state": [0, 0, 0]}
    ]
    obstacles += [
        {"shape": {"name": "polygon", "vertices": pts(p, False)}, "state": [0, 0, 0]}
        for p in world.obstacles
    ]
    doc = {
        "world": {
            "height": max(ys) * m,
            "width": max(xs) * m,
            "step_time": STEP_TIME,
            "collision_mode": "contact",
        },
        "robot": [
            {
                "kinematics": {"name": "diff"},
                "shape": {"name": "circle", "radius": RADIUS_MM * m},
                "state": [hx * m, hy * m, math.radians(hdeg)],
                "vel_max": [100.0, 1000.0],
                "vel_min": [-100.0, -1000.0],
                "acce": [1e6, 1e6],
                "sensors": sensors,
            }
        ],
        "obstacle": obstacles,
    }
    return json.dumps(doc)  # JSON is YAML


class IrSimRunner:
    """The equivalent robot in ir-sim, built once; :meth:`round` times one run of actions."""

    def __init__(self, world: WorldSpec, half_angle_deg: float, beams: int = 5) -> None:
        import irsim
        import numpy as np

        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "box.yaml")
            with open(path, "w", encoding="utf-8") as f:
                f.write(irsim_yaml(world, half_angle_deg, beams))
            self.env = irsim.make(path, headless=True, log_level="ERROR")
        self.robot = self.env.robot
        self.lidars = [s for s in self.robot.sensors if s.sensor_type == "lidar2d"]
        if len(self.lidars) != 8:
            raise RuntimeError(f"ir-sim built {len(self.lidars)} lidar2d sensors, expected 8")
        self._np = np

    def command(self, a: Action):
        """The (v, w) that makes one ir-sim step of STEP_TIME the action's move."""
        ds = (a.left + a.right) / 2 * MM_PER_PULSE / 1000
        dth = (a.right - a.left) * MM_PER_PULSE / WHEEL_BASE_MM
        return self._np.array([[ds / STEP_TIME], [dth / STEP_TIME]])

    def round(self, seq: list[Action]) -> tuple[float, int]:
        """One timed run of ``seq`` (a step, then a read of the 8 lidars, each)."""
        commands = {a: self.command(a) for a in set(seq)}
        env, lidars, robot = self.env, self.lidars, self.robot
        flags = 0
        start = _clock()
        for a in seq:
            env.step(commands[a])
            [s.range_data.copy() for s in lidars]
            flags += bool(robot.collision)
        return _clock() - start, flags

    def pose(self) -> list[float]:
        return [round(v, 4) for v in self.env.get_robot_state().ravel().tolist()[:3]]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--actions", type=int, default=10_000, help="actions per SimBox round")
    parser.add_argument("--irsim-actions", type=int, default=300, help="actions per ir-sim round")
    parser.add_argument("--walks", type=int, default=4, help="SimBox walks per round")
    parser.add_argument("--rounds", type=int, default=5, help="rounds; the best of each is kept")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    walks = [random_actions(args.actions, args.seed + i) for i in range(max(1, args.walks))]
    seq = walks[0]
    irsim_seq = seq[: args.irsim_actions]
    simbox_actions = sum(len(w) for w in walks)
    runners: dict = {}
    irsim_error = None
    try:
        for name, world in worlds().items():
            runners[name] = IrSimRunner(world, world.sensors.half_angle_deg)
    except Exception as exc:  # noqa: BLE001 -- any failure to set ir-sim up is reported, not hidden
        irsim_error = f"{type(exc).__name__}: {exc}"
        runners = {}
    # Rounds interleave the two simulators, so that a busy spell of the machine slows both.
    times: dict = {name: {"simbox": [], "irsim": []} for name in worlds()}
    collisions: dict = {}
    for _ in range(args.rounds):
        for name, world in worlds().items():
            runs = [simbox_round(world, w, args.seed + i) for i, w in enumerate(walks)]
            collisions[name] = sum(c for _, c in runs)
            times[name]["simbox"].append(sum(t for t, _ in runs))
            if name in runners:
                seconds, _flags = runners[name].round(irsim_seq)
                times[name]["irsim"].append(seconds)
    result: dict = {
        "benchmark": "simulator",
        "actions_kind": "random a5..a8, act + read (8 sensors)",
        "clock": "process CPU time, best of the rounds",
        "rounds": args.rounds,
        "worlds": {},
    }
    for name, world in worlds().items():
        t = times[name]
        entry = {
            "segments": len(world.segments()),
            "simbox": {
                "actions": simbox_actions,
                "walks": len(walks),
                "actions_per_s": simbox_actions / min(t["simbox"]),
                "median_actions_per_s": simbox_actions / sorted(t["simbox"])[len(t["simbox"]) // 2],
                "collisions": collisions[name],
            },
        }
        if name in runners:
            entry["irsim"] = {
                "actions": len(irsim_seq),
                "actions_per_s": len(irsim_seq) / min(t["irsim"]),
                "median_actions_per_s": len(irsim_seq) / sorted(t["irsim"])[len(t["irsim"]) // 2],
                "final_pose_m": runners[name].pose(),
            }
            entry["ratio_vs_irsim"] = (
                entry["simbox"]["actions_per_s"] / entry["irsim"]["actions_per_s"]
            )
        result["worlds"][name] = entry
        line = f"{name}: SimBox {entry['simbox']['actions_per_s']:,.0f} actions/s"
        if "irsim" in entry:
            line += f", ir-sim {entry['irsim']['actions_per_s']:,.0f} actions/s"
        print(line, file=sys.stderr)
    ws = result["worlds"].values()
    result["actions_per_s"] = round(min(w["simbox"]["actions_per_s"] for w in ws))
    if irsim_error is None:
        result["ratio_vs_irsim"] = round(min(w["ratio_vs_irsim"] for w in ws), 2)
    else:
        result["ratio_vs_irsim"] = None
        result["irsim_error"] = irsim_error
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
