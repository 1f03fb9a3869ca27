"""A robot pathrev does not define: ir-sim's differential-drive robot, mapping a house.

`ir-sim <https://github.com/hanruihua/ir-sim>`_ (``pip install ir-sim``, module ``irsim``) is a
2D robot simulator of its own. Here one of its differential-drive robots, with its own range
sensor (a ``lidar2d``), explores one of the floor plans ir-sim ships: the HM3D binary maps
(``irsim/world/map/binary_map_generator_hm3d/hm3d_*.png``, navigable floor of Habitat-Matterport
3D houses), read by ir-sim itself as its world's obstacle map, unchanged but for its scale.
pathrev sees only what :class:`IrSimRobot` declares to its environment interface:

- its observation: a scan of the lidar (``BEAMS`` beams all around, ``RANGE_MM`` long, with
  ir-sim's range noise), taken afresh at each read, as the nearest return in each of
  ``SECTORS`` equal sectors around the robot (mm; ``near+000`` straight ahead, ``near+090``
  to the left). Decided here: the sectors' minima, not the beams themselves, so that a
  degree of heading error does not swing a beam from one wall to another far behind it;
- its actions: relative wheel moves ``(left, right)`` in pulses of 0.1 mm
  (:class:`~pathrev.theory.actions.WheelMoves`, the counter-action negates both wheels),
  with its motion model (:class:`~pathrev.theory.actions.Kinematics`: wheel base, radius) for
  the directed strategy to steer with;
- its odometry (the achieved wheel moves integrated from HOME, as encoders would), and its
  true pose from ir-sim (``true_pose``, what the coverage is measured on);
- its time (:class:`Timing`): ir-sim's simulated seconds, one ``step_time`` a step.

How an action runs (decided here; ir-sim moves by velocities for a step's time): a wheel move
is the arc it nominally drives, commanded as a constant ``(v, omega)`` over as many ir-sim
steps as keep each step within the robot's top speed and turn rate (``STEP_MM`` of travel,
``STEP_RAD`` of turn). ir-sim integrates each step with its own kinematics and its own motion
noise (``alpha``), and tests the robot against the map with its own collision check (its
``stop`` mode). At the first step that collides, the robot is put back where that step
began and the step is halved, a few times over, so that it stops where it touches the wall
to within ``STEP_MM / 2**BISECTIONS`` mm, and the rest of the move is not made: the wheels
stall at the wall, as a Khepera's do, and the move reports a collision and the wheel travel
it achieved. The next action starts from there.

ir-sim's collision test against a map compares the robot's disc with the map's whole wall
geometry (one shapely ``MultiLineString`` of ~13 000 segments) at every step; the example
*prepares* that geometry once (``shapely.prepare``), which makes the same test ~15× faster and
changes no result.

The map's scale (:data:`MM_PER_PIXEL`): at 8 mm a pixel, ``hm3d_2.png`` (775 × 770 pixels) is a
house of 6.2 × 6.2 m for a robot 70 mm across, and its narrowest doorways (about 19 pixels
of navigable floor) are ~150 mm wide: twice the robot's width. Coverage (:func:`coverage`)
follows :mod:`pathrev.explorer.coverage`: the free area is where the robot's centre fits and
that is connected to HOME, the wall band is where the centre of a robot touching a wall stands;
*visited* is the share of the free area within 25 mm of a true end point, *walls found* the
share of the wall band within 25 mm of a locally irreversible one. The grid is computed from
ir-sim's own occupancy (a distance transform of its wall cells, 5 mm cells) rather than from
the plan's polygons, which is the same definition, and a thousand times faster on a house.

Run it (the last line printed is the JSON of the figures; ``--report 1000`` adds those of the
session's first 1000 runs, which are a 1000-run session's: run ``r`` depends only on the seed
and the runs before it)::

    python examples/irsim_floorplan.py --runs 3000 --report 1000 --out recordings/irsim \\
        --screenshot docs/irsim-floorplan.png
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import json
import math
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pathrev.environments.base import Environment, Observation, Outcome, Pose
from pathrev.environments.reseeded import run_seed
from pathrev.theory.actions import Action, Kinematics, WheelMoves, move

#: The floor plan ir-sim ships that the robot explores.
PLAN = "hm3d_2.png"
#: The plan's scale: mm a pixel (see the module's docstring).
MM_PER_PIXEL = 8.0
#: HOME, in the plan's pixels (column, row from the top) and degrees: the house's central hall.
HOME_PIXEL = (300, 440, 0.0)
#: The robot's body radius, wheel base (mm) and wheel travel a pulse (mm).
RADIUS_MM = 35.0
WHEEL_BASE_MM = 60.0
MM_PER_PULSE = 0.1
#: The largest relative wheel move, pulses (10 m).
LIMIT = 100_000
#: ir-sim's step, s; the robot's top speed and turn rate as travel and turn within one step.
STEP_TIME = 0.1
STEP_MM = 40.0
STEP_RAD = 0.5
#: Halvings of a step that collided (the stop is within STEP_MM / 2**BISECTIONS of the wall).
BISECTIONS = 4
#: The lidar: beams all around, range (mm), ir-sim's range noise (standard deviation, mm).
BEAMS = 48
RANGE_MM = 300.0
RANGE_STD_MM = 1.0
#: The state: the nearest return in each of this many equal sectors around the robot.
SECTORS = 8
#: ir-sim's motion noise of a differential drive (``alpha``: linear from v, from omega;
#: angular from v, from omega; per step, on velocities in m/s and rad/s).
ALPHA = (0.0006, 0.0, 0.05, 0.001)
#: HOME placement noise: radius (mm) and heading (degrees) of the uniform noise.
HOME_NOISE_MM = 1.5
HOME_HEADING_NOISE_DEG = 1.0
#: The explorer's thresholds, mm of Euclidean distance between two states. Measured over
#: 150 runs: a local test whose action touched no wall stays below 31 mm in 95% of cases
#: (72 at most: range noise and the drift of a move and its counter), while most whose action
#: stalled at a wall read 60-380; a back path with no contact drifts more (below 97 in 95%).
EPS_LOCAL = 60.0
EPS_BACK_PATH = 100.0


def _irsim():
    """ir-sim, imported with its start-up notices (its search for a display's plotting
    backend, printed to stdout) sent to stderr, so that stdout stays the example's."""
    import matplotlib

    matplotlib.use("Agg")  # no display: ir-sim draws nothing here (headless)
    with contextlib.redirect_stdout(sys.stderr):
        import irsim
    return irsim


def plan_path(name: str = PLAN) -> Path:
    """The path of one of the HM3D floor plans ir-sim ships (``hm3d_1.png`` .. ``hm3d_9.png``).

    >>> plan_path().name, plan_path().is_file()
    ('hm3d_2.png', True)
    """
    root = Path(_irsim().__file__).parent / "world" / "map" / "binary_map_generator_hm3d"
    path = root / name
    if not path.is_file():
        known = ", ".join(sorted(p.name for p in root.glob("*.png")))
        raise FileNotFoundError(f"plan={name!r}: ir-sim ships no such map (it has {known})")
    return path


def plan_size(plan: Path) -> tuple[int, int]:
    """``(width, height)`` of the plan in pixels."""
    from PIL import Image

    with Image.open(plan) as image:
        return image.size


def home_mm(plan: Path, mm_per_pixel: float = MM_PER_PIXEL, pixel=HOME_PIXEL):
    """HOME ``(x, y, heading_deg)`` in mm of the world (y up) from its pixel on the plan."""
    _, height = plan_size(plan)
    col, row, heading = pixel
    return ((col + 0.5) * mm_per_pixel, (height - row - 0.5) * mm_per_pixel, float(heading))


def kinematics() -> Kinematics:
    """The robot's motion model, as the environment declares it.

    >>> k = kinematics()
    >>> k.describe(move(1000, 1000)), k.describe(move(-300, 300))
    ('100 mm', 'turn 57°')
    """
    return Kinematics(MM_PER_PULSE, WHEEL_BASE_MM, LIMIT, RADIUS_MM)


def steps_of(left: int, right: int) -> int:
    """How many ir-sim steps a wheel move takes (at least one).

    >>> steps_of(2000, 2000), steps_of(-300, 300), steps_of(0, 0)
    (5, 2, 1)
    """
    dist, turn = kinematics().motion(move(int(left), int(right)))
    return max(1, math.ceil(abs(dist) / STEP_MM - 1e-9), math.ceil(abs(turn) / STEP_RAD - 1e-9))


@dataclass(frozen=True)
class Timing:
    """The robot's time: ir-sim's simulated seconds (``STEP_TIME`` a step; a read is one
    lidar scan of ``STEP_TIME``).

    >>> Timing().move_seconds(2000, 2000)
    0.5
    """

    read_seconds: float = STEP_TIME

    def move_seconds(self, left: int, right: int) -> float:
        return steps_of(left, right) * STEP_TIME


def world_document(
    plan: Path,
    mm_per_pixel: float,
    home: tuple[float, float, float],
    *,
    beams: int = BEAMS,
    range_mm: float = RANGE_MM,
    range_std_mm: float = RANGE_STD_MM,
    alpha: tuple[float, ...] = ALPHA,
) -> dict:
    """ir-sim's world (its YAML schema, in metres) of the robot on ``plan`` at ``mm_per_pixel``."""
    m = 0.001
    width, height = plan_size(plan)
    fast, turn = STEP_MM * m / STEP_TIME, STEP_RAD / STEP_TIME
    return {
        "world": {
            "width": width * mm_per_pixel * m,
            "height": height * mm_per_pixel * m,
            "step_time": STEP_TIME,
            "collision_mode": "stop",
            "obstacle_map": str(plan),
        },
        "robot": [
            {
                "kinematics": {"name": "diff", "noise": True, "alpha": list(alpha)},
                "shape": {"name": "circle", "radius": RADIUS_MM * m},
                "state": [home[0] * m, home[1] * m, math.radians(home[2])],
                # The command of a step never exceeds these (steps_of), with margin.
                "vel_max": [2 * fast, 2 * turn],
                "vel_min": [-2 * fast, -2 * turn],
                "acce": [1e9, 1e9],
                "sensors": [
                    {
                        "name": "lidar2d",
                        "range_min": 0.0,
                        "range_max": range_mm * m,
                        # beams evenly all around (ir-sim spaces them from -range/2 to +range/2)
                        "angle_range": 2 * math.pi * (beams - 1) / beams,
                        "number": beams,
                        "noise": range_std_mm > 0,
                        "std": range_std_mm * m,
                    }
                ],
            }
        ],
    }


class IrSimRobot(Environment):
    """ir-sim's differential-drive robot with its lidar on a floor plan, as a pathrev
    environment (see the module's docstring for what it declares and how it moves).

    ``seed`` seeds ir-sim's noise and HOME's placement; the explorer's ``reseed(run)`` makes
    run ``r`` depend only on ``(seed, r)``, so a resumed session equals an uninterrupted one.

    >>> robot = IrSimRobot(seed=1)
    >>> robot.home()
    >>> len(robot.read().state), robot.read().names[:3]
    (8, ('near+000', 'near+045', 'near+090'))
    >>> out = robot.act(move(1000, 1000))          # 100 mm straight ahead, in the hall
    >>> out.collided, round(out.pose.x), round(robot.true_pose.distance(robot.start) - 100) == 0
    (False, 100, True)
    >>> robot.close()
    """

    name = "irsim"
    actions = WheelMoves(limit=LIMIT, eps=20)
    motion = kinematics()
    timing = Timing()

    def __init__(
        self,
        seed: int = 0,
        *,
        plan: str = PLAN,
        mm_per_pixel: float = MM_PER_PIXEL,
        home_pixel=HOME_PIXEL,
        beams: int = BEAMS,
        range_mm: float = RANGE_MM,
        range_std_mm: float = RANGE_STD_MM,
        alpha: tuple[float, ...] = ALPHA,
    ) -> None:
        import shapely

        irsim = _irsim()
        self.plan = plan_path(plan)
        self.mm_per_pixel = float(mm_per_pixel)
        self.home_pose = home_mm(self.plan, self.mm_per_pixel, home_pixel)
        self.beams = int(beams)
        doc = world_document(
            self.plan, self.mm_per_pixel, self.home_pose, beams=beams, range_mm=range_mm,
            range_std_mm=range_std_mm, alpha=alpha,
        )
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "irsim-floorplan.yaml"
            path.write_text(json.dumps(doc), encoding="utf-8")  # JSON is YAML
            self.sim = irsim.make(str(path), headless=True, log_level="ERROR", seed=int(seed))
        self.robot = self.sim.robot
        self.lidar = next(s for s in self.robot.sensors if s.sensor_type == "lidar2d")
        for obj in self.sim.objects:
            if obj.shape == "map":
                shapely.prepare(obj.geometry)  # the same collision test, ~15x faster
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        # The sectors: SECTORS equal ones, the first centred straight ahead, counter-clockwise.
        width = 2 * math.pi / SECTORS
        bearing = np.mod(np.asarray(self.lidar.angle_list) + width / 2, 2 * math.pi)
        self.sector = np.minimum((bearing // width).astype(int), SECTORS - 1)
        self.names = tuple(f"near{round(math.degrees(k * width)):+04d}" if k <= SECTORS // 2
                           else f"near{round(math.degrees(k * width - 2 * math.pi)):+04d}"
                           for k in range(SECTORS))
        self.start = Pose(*self.home_pose[:2], math.radians(self.home_pose[2]))
        self._odometry = Pose(0.0, 0.0, 0.0)

    # -- what the explorer calls -------------------------------------------------------------
    def reseed(self, run: int) -> None:
        """Seed ir-sim's noise and HOME's placement for run ``run`` of the session."""
        s = run_seed(self.seed, run)
        self.sim.set_random_seed(s)
        self.rng = np.random.default_rng(s)

    def home(self) -> None:
        """Put the robot at HOME, within the placement noise, and zero its odometry."""
        hx, hy, hdeg = self.home_pose
        rho = HOME_NOISE_MM * math.sqrt(self.rng.random())
        ang = self.rng.uniform(-math.pi, math.pi)
        heading = math.radians(hdeg + self.rng.uniform(-1, 1) * HOME_HEADING_NOISE_DEG)
        self._place((hx + rho * math.cos(ang)) / 1000, (hy + rho * math.sin(ang)) / 1000, heading)
        self.start = self.true_pose
        self._odometry = Pose(0.0, 0.0, 0.0)

    def read(self) -> Observation:
        """One lidar scan, as the nearest return (mm) in each sector around the robot."""
        # ir-sim draws its noise from the generator of the environment bound last; its own
        # methods bind theirs (``sim.step``), a sensor step called directly does not, so bind
        # this one first: with several robots in one process each keeps its own noise.
        self.sim._bind_config()
        self.robot.sensor_step()
        ranges = np.asarray(self.lidar.range_data, dtype=float) * 1000.0
        near = np.full(SECTORS, RANGE_MM)
        np.minimum.at(near, self.sector, ranges)
        return Observation(tuple(float(r) for r in near), self.names)

    def act(self, action: Action) -> Outcome:
        """Drive the wheel move in ir-sim's steps; stall at the first contact."""
        left, right = int(action.left), int(action.right)
        n = steps_of(left, right)
        dist, turn = self.motion.motion(action)
        # Each step is one n-th of the arc: ir-sim's kinematics moves the robot straight along
        # its heading, then turns it, so the heading is set half a step's turn ahead before
        # the first step and back after the last (a disc turning in place touches nothing),
        # and each step moves along the chord of its part of the arc: the end is the arc's,
        # and a move followed by its counter-move comes back where it started (but for
        # ir-sim's noise), whatever the step.
        half = turn / (2 * n)
        chord = dist / n if abs(half) < 1e-12 else dist / n * math.sin(half) / half
        command = np.array([[chord / 1000 / STEP_TIME], [2 * half / STEP_TIME]])
        done = 0.0  # the share of the move made
        collided = False
        self._turn(half)
        for _ in range(n):
            before = self._state()
            self.sim.step(command)
            if not self.robot.collision:
                done += 1.0 / n
                continue
            collided = True
            done += self._approach(before, command) / n
            break
        self._turn(-half)
        achieved = (round(left * done), round(right * done))
        self._odometry = Pose(*self.motion.end(self._odometry.as_list(), move(*achieved)))
        return Outcome(
            action,
            commanded=(left, right),
            achieved=achieved,
            collided=collided,
            pose=self._odometry,
            true_pose=self.true_pose,
        )

    def odometry(self) -> Pose:
        return self._odometry

    @property
    def true_pose(self) -> Pose:
        """ir-sim's pose of the robot: mm in the world (y up), heading in radians."""
        x, y, h = (float(v) for v in np.asarray(self.robot.state).ravel()[:3])
        return Pose(x * 1000, y * 1000, h)

    def close(self) -> None:
        self.sim.end(0)

    # -- inside --------------------------------------------------------------------------------
    def _state(self) -> tuple[float, float, float]:
        x, y, h = (float(v) for v in np.asarray(self.robot.state).ravel()[:3])
        return x, y, h

    def _turn(self, angle: float) -> None:
        """Turn the robot in place by ``angle`` (rad), without a step."""
        x, y, h = self._state()
        self.robot.set_state([x, y, h + angle])

    def _place(self, x: float, y: float, heading: float) -> None:
        """Set the robot's pose (m, rad), its collision flags cleared, its sensors updated."""
        self.robot.reset()  # clears ir-sim's stop and collision flags
        self.robot.set_state([x, y, heading])
        # The robot's geometry and lidar only: the environment's refresh() would rebuild the
        # map's geometry too, undoing its preparation.
        self.robot.refresh()

    def _approach(self, before, command: np.ndarray) -> float:
        """After a step from ``before`` collided: the robot back at ``before``, then as far
        along the step as it gets without contact by halving it (:data:`BISECTIONS` times);
        returns the share of the step made."""
        lo, hi = 0.0, 1.0
        free = before
        for _ in range(BISECTIONS):
            mid = (lo + hi) / 2
            self._place(*before)
            self.sim.step(command * mid)
            if self.robot.collision:
                hi = mid
            else:
                lo, free = mid, self._state()
        self._place(*free)
        return lo


# -- the session ----------------------------------------------------------------------------------
def scenario(
    *, runs: int = 1000, plan: str = PLAN, mm_per_pixel: float = MM_PER_PIXEL, **explore
):
    """The pathrev scenario of the exploration: its ``[world]`` is the same plan at the same
    scale (for the maps' walls; the robot itself is ir-sim's), its ``[explore]`` the
    thresholds on lidar scans.

    >>> s = scenario(runs=5)
    >>> s.explore.runs, s.explore.eps_local, s.world.home == home_mm(plan_path())
    (5, 60.0, True)
    """
    from pathrev.scenarios import from_dict, load

    path = plan_path(plan)
    data = copy.deepcopy(load(None).raw)
    data["name"] = "irsim-" + path.stem
    data["description"] = (
        f"ir-sim's differential-drive robot and lidar on ir-sim's floor plan {path.name} "
        f"at {mm_per_pixel:g} mm a pixel"
    )
    world = {k: v for k, v in data["world"].items() if k != "arena"}
    world.update(map=str(path), mm_per_pixel=float(mm_per_pixel),
                 home=list(home_mm(path, mm_per_pixel)))
    data["world"] = world
    table = {k: v for k, v in data["explore"].items() if k not in ("weights", "actions")}
    table.update(runs=int(runs), eps_local=EPS_LOCAL, eps_back_path=EPS_BACK_PATH)
    table.update(explore)
    data["explore"] = table
    return from_dict(data, f"irsim-{path.stem}.toml")


def grid(robot: IrSimRobot, resolution: float = 5.0):
    """The coverage grid (:class:`pathrev.explorer.coverage.Grid`) of the robot's world, from
    ir-sim's occupancy: a cell's clearance is its distance to the nearest wall cell's edge."""
    from scipy import ndimage

    from pathrev.explorer.coverage import Grid

    cell = robot.mm_per_pixel
    # ir-sim's wall cells (occupancy above 50 of 100, as its collision test reads them), [x, y]
    occupied = np.asarray(robot.sim.get_map(cell / 1000).grid) > 50
    nx, ny = occupied.shape
    xs = np.arange(resolution / 2, nx * cell, resolution)
    ys = np.arange(resolution / 2, ny * cell, resolution)
    # Distance (mm) from each fine point to the nearest wall cell: a distance transform on a
    # grid fine enough (the plan's cells split into k x k) that its error stays below 1 mm.
    k = max(1, math.ceil(cell / 1.0))
    fine = np.repeat(np.repeat(occupied, k, axis=0), k, axis=1)
    dist = ndimage.distance_transform_edt(~fine) * (cell / k)
    i = np.clip((xs / (cell / k)).astype(int), 0, fine.shape[0] - 1)
    j = np.clip((ys / (cell / k)).astype(int), 0, fine.shape[1] - 1)
    clearance = dist[np.ix_(i, j)].T  # rows y, columns x, as Grid keeps them
    inside = np.ones_like(clearance, dtype=bool)
    free = inside & (clearance >= RADIUS_MM)
    labels, _ = ndimage.label(free)
    hx, hy = robot.home_pose[:2]
    home = labels[int(hy // resolution), int(hx // resolution)]
    reachable = labels == home if home else free
    band = reachable & (clearance < RADIUS_MM + resolution)
    return Grid(xs, ys, reachable, band, float(resolution))


def coverage(robot: IrSimRobot, nodes, grid_=None) -> dict:
    """Visited, safe and walls found (shares of the free area and the wall band) of a
    ``tree.json``'s nodes, on ir-sim's true poses; plus the areas, m²."""
    from pathrev.explorer import coverage as cov

    g = grid_ if grid_ is not None else grid(robot)
    c = cov.measure(None, nodes, grid=g)
    cell = g.resolution**2 / 1e6
    return {
        **c.as_dict(),
        "free_area_m2": float(g.free.sum() * cell),
        "visited_m2": float(c.visited * g.free.sum() * cell),
    }


def rooms(robot: IrSimRobot, nodes, grid_=None) -> dict:
    """The rooms the exploration reached. Decided here: the rooms are the parts of at least
    0.1 m² left of the free area once it is cut at its doorways (eroded by a disc of twice the
    robot's radius, which closes every passage narrower than twice the robot's width); a room
    is reached when a true end point lies within twice the robot's radius of it."""
    from scipy import ndimage

    g = grid_ if grid_ is not None else grid(robot)
    # Open the free area by a disc of twice the robot's radius: the doorways close.
    r = int(round(2 * RADIUS_MM / g.resolution))
    yy, xx = np.mgrid[-r : r + 1, -r : r + 1]
    disc = xx**2 + yy**2 <= r * r
    core = ndimage.binary_erosion(g.free, structure=disc)
    labels, n = ndimage.label(core)
    sizes = np.bincount(labels.ravel(), minlength=n + 1) * g.resolution**2 / 1e6
    big = [k for k in range(1, n + 1) if sizes[k] >= 0.1]
    reached = set()
    for node in nodes:
        for o in node.get("observations") or ():
            p = o.get("true_pose")
            if p is None:
                continue
            i, j = int(p[1] // g.resolution), int(p[0] // g.resolution)
            if 0 <= i < labels.shape[0] and 0 <= j < labels.shape[1]:
                near = labels[max(i - r, 0) : i + r + 1, max(j - r, 0) : j + r + 1]
                reached.update(int(v) for v in np.unique(near) if v)
    return {"rooms": len(big), "rooms_reached": sum(1 for k in big if k in reached)}


def explore(runs: int, out: Path, seed: int = 0, progress=None):
    """Explore the house for ``runs`` runs into ``out`` (pathrev's API, the directed
    strategy); returns ``(result, robot)`` (the robot still open)."""
    from pathrev import api

    robot = IrSimRobot(seed=seed)
    result = api.explore(scenario(runs=runs), environment=robot, runs=runs, seed=seed,
                         out=out, progress=progress)
    return result, robot


def figures(robot: IrSimRobot, events, runs: int, grid_=None) -> dict:
    """The figures of the session's first ``runs`` runs, from its recorded events: the tree
    they built (as a session of ``runs`` runs would have, since run ``r`` depends only on the
    seed and runs ``0 .. r-1``), its coverage and the rooms reached."""
    from pathrev.explorer.session import counts, replay

    done = [e for e in events if e.get("type") != "run_end" or int(e["run"]) < runs]
    tree = replay(done)
    nodes = tree.to_json()["nodes"]
    g = grid_ if grid_ is not None else grid(robot)
    ends = [e for e in done if e.get("type") == "run_end"]
    return {
        "runs": runs,
        "nodes": counts(tree)["nodes"],
        "safe_nodes": counts(tree)["safe"],
        **coverage(robot, nodes, g),
        **rooms(robot, nodes, g),
        "sequence_collision_runs": sum(1 for e in ends if e.get("forward_collisions")),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--report", default="",
                    help="also report the figures after these many runs (comma-separated)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None, help="the recording's folder")
    ap.add_argument("--screenshot", type=Path, default=None,
                    help="also save the maps (the Rerun viewer, headless) to this PNG")
    args = ap.parse_args(argv)
    if args.runs < 1:
        ap.error(f"--runs must be >= 1, got {args.runs}")
    try:
        points = sorted({int(v) for v in args.report.split(",") if v.strip()} | {args.runs})
    except ValueError:
        ap.error(f"--report: expected whole numbers, got {args.report!r}")
    if points[0] < 1 or points[-1] > args.runs:
        ap.error(f"--report: each must be within 1..{args.runs}, got {args.report!r}")
    from pathrev.recording import read_events

    with contextlib.ExitStack() as stack:
        out = args.out
        if out is None:
            out = Path(stack.enter_context(tempfile.TemporaryDirectory())) / "irsim"
        t0 = time.process_time()
        result, robot = explore(args.runs, out, seed=args.seed)
        cpu = time.process_time() - t0
        stack.callback(robot.close)
        _, events = read_events(result.out)
        g = grid(robot)
        report = {
            "plan": robot.plan.name,
            "mm_per_pixel": robot.mm_per_pixel,
            "seed": args.seed,
            "free_area_m2": float(g.free.sum() * g.resolution**2 / 1e6),
            "by_runs": {str(n): figures(robot, events, n, g) for n in points},
            "robot_time_s": result.summary["robot_time_s"],
            "cpu_s": round(cpu, 1),
            "out": str(result.out) if args.out is not None else None,
        }
        if args.screenshot is not None:
            from pathrev.viz.maps import screenshot

            screenshot(result.out / "session.rrd", args.screenshot)
            report["screenshot"] = str(args.screenshot)
        print(json.dumps(report))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
