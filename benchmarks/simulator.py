"""How fast the simulated box runs: actions per second, each an act followed by a read.

Two worlds: the thesis' box (the embedded default) and the same box with a dozen extra wall
segments (three square posts). Random 2D actions (a5..a8) drive the robot; each action is
``act`` then ``read`` of the 8 sensors. The same actions then drive a differential-drive
robot in an equivalent box in ir-sim (``pip install ir-sim``; a benchmark-only dependency),
set up as closely as it allows: a disc of the Khepera's radius, headless, speed and
acceleration limits raised so that one action is one step, its collision mode ``contact``
(an immovable wall stops the robot, the nearest to SimBox's ``stop``). Its sensors are set
up two ways, and both are timed, since the ratio depends on it:

- ``8 lidars``: 8 ``lidar2d`` sensors of 5 beams over the same cone, mounted by offsets at
  the Khepera's sensor angles (the closest to the Khepera's 8 sensors);
- ``1 lidar 360``: one ``lidar2d`` of the same 40 beams all around, at the centre (the
  cheapest set-up that casts as many beams).

SimBox runs its world's sensor model (3 rays a cone by default).

SimBox's figure is over ``--walks`` random walks (seeds ``seed``, ``seed + 1``, ...), all
their actions over all their time: a walk that happens to linger among the posts reads more
walls, so one walk alone moves by ±10% with its seed or any change to the physics.

Both run in this process on one core, in interleaved rounds (a busy spell of a shared
machine then slows both), timed in process CPU time; each figure is the best of the rounds
(the medians are reported too).

A speed figure means little if the two simulators do different things, so the benchmark also
checks that they agree (``agreement``), on the noise-free world (SimBox's wheel noise and
HOME placement noise off; ir-sim has neither):

- ``free_space``: 300 random a5..a8 actions from the middle of the empty box: the two
  true poses after each action (until the first contact, if any), largest differences in mm
  and radians;
- ``into_wall``: 22 long steps forward (a1) from HOME, into the wall ahead: which actions
  collided. ir-sim's own collision flag is read in its ``stop`` mode; in ``contact`` mode
  (the timed one) the contact solver separates the bodies within the step and the flag
  stays down (the timed rounds count it: ``collision_flags``), so there a collision is an
  action that moved the robot less than commanded, as a Khepera's motion controller sees
  it. ``stop_x_mm`` compares where the robot stops (``contact`` mode; ``stop`` mode freezes
  the robot where it first overlapped the wall, 7 mm into it here).

Turns at a wall are not compared: what a robot touching a wall does when turning is a
modelling choice of each simulator.

Prints one JSON line last: ``actions_per_s`` (the lower of the two worlds) and
``ratio_vs_irsim`` (the lowest over the worlds and both ir-sim set-ups, i.e. against
ir-sim's fastest set-up), ``ratio_vs_irsim_by_setup``, ``simulators_agree``, plus the
details. If ir-sim cannot be set up (e.g. not installed), the benchmark still times SimBox
and says so: ``ratio_vs_irsim`` and ``simulators_agree`` are ``null`` and ``irsim_error``
says why.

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


#: ir-sim's two sensor set-ups: ``(name, sensors, beams each)``.
SETUPS = (("8 lidars", 8, 5), ("1 lidar 360", 1, 40))


def irsim_yaml(
    world: WorldSpec,
    half_angle_deg: float,
    beams: int,
    *,
    lidars: int = 8,
    collision_mode: str = "contact",
) -> str:
    """An ir-sim world file (YAML, metres) equivalent to ``world``.

    ``lidars=8``: one ``lidar2d`` of ``beams`` beams over each Khepera sensor's cone, at its
    place on the body; ``lidars=1``: one ``lidar2d`` of ``beams`` beams all around, at the
    centre.
    """
    m = 0.001

    def pts(poly, close):
        vs = [[round(x * m, 6), round(y * m, 6)] for x, y in poly]
        return vs + [vs[0]] if close else vs

    xs = [p[0] for p in world.arena]
    ys = [p[1] for p in world.arena]
    hx, hy, hdeg = world.home
    if lidars == 8:
        sensors = [
            {
                "name": "lidar2d",
                "range_min": 0.0,
                "range_max": world.sensors.range_mm * m,
                "angle_range": 2 * math.radians(half_angle_deg),
                "number": beams,
                "offset": [
                    RADIUS_MM * m * math.cos(math.radians(a)),
                    RADIUS_MM * m * math.sin(math.radians(a)),
                    math.radians(a),
                ],
            }
            for a in SENSOR_ANGLES_DEG
        ]
    elif lidars == 1:
        sensors = [
            {
                "name": "lidar2d",
                "range_min": 0.0,
                "range_max": (RADIUS_MM + world.sensors.range_mm) * m,
                "angle_range": 2 * math.pi,
                "number": beams,
                "offset": [0.0, 0.0, 0.0],
            }
        ]
    else:
        raise ValueError(f"lidars must be 8 or 1, got {lidars}")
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
            "collision_mode": collision_mode,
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

    def __init__(
        self,
        world: WorldSpec,
        half_angle_deg: float,
        beams: int = 5,
        *,
        lidars: int = 8,
        collision_mode: str = "contact",
    ) -> None:
        import irsim
        import numpy as np

        text = irsim_yaml(
            world, half_angle_deg, beams, lidars=lidars, collision_mode=collision_mode
        )
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "box.yaml")
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            self.env = irsim.make(path, headless=True, log_level="ERROR")
        self.robot = self.env.robot
        self.lidars = [s for s in self.robot.sensors if s.sensor_type == "lidar2d"]
        if len(self.lidars) != lidars:
            raise RuntimeError(
                f"ir-sim built {len(self.lidars)} lidar2d sensors, expected {lidars}"
            )
        self._np = np

    def command(self, a: Action):
        """The (v, w) that makes one ir-sim step of STEP_TIME the action's move."""
        ds = (a.left + a.right) / 2 * MM_PER_PULSE / 1000
        dth = (a.right - a.left) * MM_PER_PULSE / WHEEL_BASE_MM
        return self._np.array([[ds / STEP_TIME], [dth / STEP_TIME]])

    def round(self, seq: list[Action]) -> tuple[float, int]:
        """One timed run of ``seq`` (a step, then a read of the lidars, each):
        ``(CPU seconds, actions after which ir-sim's collision flag was up)``."""
        commands = {a: self.command(a) for a in set(seq)}
        env, lidars, robot = self.env, self.lidars, self.robot
        flags = 0
        start = _clock()
        for a in seq:
            env.step(commands[a])
            [s.range_data.copy() for s in lidars]
            flags += bool(robot.collision)
        return _clock() - start, flags

    def step(self, a: Action) -> tuple[list[float], bool]:
        """One action: the pose after it (``[x mm, y mm, heading rad]``) and the collision flag."""
        self.env.step(self.command(a))
        x, y, h = self.env.get_robot_state().ravel().tolist()[:3]
        return [x * 1000, y * 1000, h], bool(self.robot.collision)

    def pose(self) -> list[float]:
        return [round(v, 4) for v in self.env.get_robot_state().ravel().tolist()[:3]]


def noise_free(world: WorldSpec) -> WorldSpec:
    """``world`` without wheel noise and HOME placement noise (ir-sim has neither)."""
    return replace(
        world,
        home_noise_mm=0.0,
        home_heading_noise_deg=0.0,
        motion=replace(world.motion, wheel_noise=0.0),
    )


def agreement(world: WorldSpec, seed: int) -> dict:
    """Do SimBox and ir-sim (8 lidars) move and collide alike? See the module's docstring."""
    world = noise_free(world)
    # Free space: the empty box, from its middle.
    xs, ys = [p[0] for p in world.arena], [p[1] for p in world.arena]
    middle = replace(
        world, obstacles=(), home=((min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2, 0.0)
    )
    box, irs = SimBox(middle, seed=seed), IrSimRunner(middle, middle.sensors.half_angle_deg)
    d_mm = d_rad = 0.0
    compared = 0
    for a in random_actions(300, seed + 1):
        out = box.act(a)
        pose, flag = irs.step(a)
        if out.collided or flag:
            break
        t = box.true_pose
        d_mm = max(d_mm, math.hypot(t.x - pose[0], t.y - pose[1]))
        d_rad = max(d_rad, abs(math.remainder(t.heading - pose[2], math.tau)))
        compared += 1
    free = {
        "actions": compared,
        "max_position_difference_mm": d_mm,
        "max_heading_difference_rad": d_rad,
        "agree": compared >= 100 and d_mm < 0.01 and d_rad < 1e-6,
    }
    # Straight into the wall ahead of HOME.
    a1 = ACTIONS["a1"]
    commanded = (a1.left + a1.right) / 2 * MM_PER_PULSE
    box = SimBox(world, seed=seed)
    stop_mode = IrSimRunner(world, world.sensors.half_angle_deg, collision_mode="stop")
    contact = IrSimRunner(world, world.sensors.half_angle_deg)
    simbox_hits, flag_hits, short_hits = [], [], []
    before = [world.home[0], world.home[1]]
    for k in range(22):
        if box.act(a1).collided:
            simbox_hits.append(k)
        if stop_mode.step(a1)[1]:
            flag_hits.append(k)
        pose, _ = contact.step(a1)
        if math.hypot(pose[0] - before[0], pose[1] - before[1]) < commanded - 0.01:
            short_hits.append(k)
        before = pose[:2]
    wall = {
        "actions": 22,
        "simbox_collided": simbox_hits,
        "irsim_stop_mode_flag": flag_hits,
        "irsim_contact_mode_short_moves": short_hits,
        "stop_x_mm": {"simbox": round(box.true_pose.x, 3), "irsim_contact": round(before[0], 3)},
    }
    wall["agree"] = (
        bool(simbox_hits)
        and simbox_hits == flag_hits == short_hits
        and (abs(wall["stop_x_mm"]["simbox"] - wall["stop_x_mm"]["irsim_contact"]) < 0.5)
    )
    return {"free_space": free, "into_wall": wall}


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
            for setup, lidars, beams in SETUPS:
                runners[name, setup] = IrSimRunner(
                    world, world.sensors.half_angle_deg, beams, lidars=lidars
                )
    except Exception as exc:  # noqa: BLE001 -- any failure to set ir-sim up is reported, not hidden
        irsim_error = f"{type(exc).__name__}: {exc}"
        runners = {}
    # Rounds interleave the simulators, so that a busy spell of the machine slows them all.
    times: dict = {name: {"simbox": []} for name in worlds()}
    collisions: dict = {}
    flags: dict = {}
    for _ in range(args.rounds):
        for name, world in worlds().items():
            runs = [simbox_round(world, w, args.seed + i) for i, w in enumerate(walks)]
            collisions[name] = sum(c for _, c in runs)
            times[name]["simbox"].append(sum(t for t, _ in runs))
            for setup, _lidars, _beams in SETUPS:
                if (name, setup) in runners:
                    seconds, flags[name, setup] = runners[name, setup].round(irsim_seq)
                    times[name].setdefault(setup, []).append(seconds)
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
        line = f"{name}: SimBox {entry['simbox']['actions_per_s']:,.0f} actions/s"
        for setup, _lidars, _beams in SETUPS:
            if setup not in t:
                continue
            runner = runners[name, setup]
            entry.setdefault("irsim", {})[setup] = {
                "actions": len(irsim_seq),
                "actions_per_s": len(irsim_seq) / min(t[setup]),
                "median_actions_per_s": len(irsim_seq) / sorted(t[setup])[len(t[setup]) // 2],
                "collision_flags": flags[name, setup],
                "final_pose_m": runner.pose(),
            }
            entry.setdefault("ratio_vs_irsim", {})[setup] = (
                entry["simbox"]["actions_per_s"] / entry["irsim"][setup]["actions_per_s"]
            )
            line += f", ir-sim ({setup}) {entry['irsim'][setup]['actions_per_s']:,.0f} actions/s"
        result["worlds"][name] = entry
        print(line, file=sys.stderr)
    ws = result["worlds"].values()
    result["actions_per_s"] = round(min(w["simbox"]["actions_per_s"] for w in ws))
    if irsim_error is None:
        by_setup = {
            setup: round(min(w["ratio_vs_irsim"][setup] for w in ws), 2) for setup, _, _ in SETUPS
        }
        result["ratio_vs_irsim"] = min(by_setup.values())
        result["ratio_vs_irsim_by_setup"] = by_setup
        result["agreement"] = agreement(worlds()["box+12"], args.seed)
        result["simulators_agree"] = all(c["agree"] for c in result["agreement"].values())
        print(f"agreement: {json.dumps(result['agreement'])}", file=sys.stderr)
    else:
        result["ratio_vs_irsim"] = None
        result["ratio_vs_irsim_by_setup"] = None
        result["simulators_agree"] = None
        result["irsim_error"] = irsim_error
        print(f"ir-sim not run ({irsim_error}): SimBox timed alone", file=sys.stderr)
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
