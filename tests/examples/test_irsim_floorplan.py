"""The ir-sim example (examples/irsim_floorplan.py): ir-sim's differential-drive robot and
lidar on one of ir-sim's HM3D floor plans, explored through pathrev's environment interface.

ir-sim is in the ``[test]`` extra; without it these tests skip, saying so.
"""

from __future__ import annotations

import doctest
import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("irsim", reason="ir-sim is not installed (pip install -e '.[test]')")

from pathrev import api  # noqa: E402
from pathrev.recording import read_events  # noqa: E402
from pathrev.theory.actions import move  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "irsim_floorplan.py"


def _load():
    spec = importlib.util.spec_from_file_location("irsim_floorplan", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


ex = _load()


@pytest.fixture(scope="module")
def robot():
    r = ex.IrSimRobot(seed=5)
    yield r
    r.close()


@pytest.fixture(scope="module")
def grid(robot):
    return ex.grid(robot)


def test_the_example_docstrings_run():
    failures, tried = doctest.testmod(ex, optionflags=doctest.ELLIPSIS)[:2]
    assert tried > 5 and failures == 0


def test_the_robot_declares_what_the_explorer_needs(robot):
    """A state of 8 named sector ranges, wheel moves with a motion model, a name, a time."""
    robot.reseed(0)
    robot.home()
    obs = robot.read()
    assert len(obs.state) == ex.SECTORS == len(obs.names) and len(set(obs.names)) == ex.SECTORS
    assert all(0 < v <= ex.RANGE_MM for v in obs.state)
    assert robot.actions.continuous and robot.motion.wheel_base_mm == ex.WHEEL_BASE_MM
    assert robot.name == "irsim" and robot.timing.move_seconds(2000, 2000) > 0
    assert robot.odometry().as_list() == [0.0, 0.0, 0.0]


def test_a_move_and_its_counter_move_come_back_in_free_space(robot):
    """An arc in the hall and its counter-move: no contact; the odometry follows ir-sim's true
    motion to within its noise, and the robot comes back to within a few mm."""
    robot.reseed(1)
    robot.home()
    start = robot.true_pose
    out = robot.act(move(1200, 1600))  # an arc of 140 mm turning left
    assert not out.collided and out.achieved == out.commanded
    moved = robot.true_pose
    dx, dy = moved.x - start.x, moved.y - start.y
    odo = out.pose
    c, s = math.cos(start.heading), math.sin(start.heading)
    assert math.hypot(c * dx + s * dy - odo.x, -s * dx + c * dy - odo.y) < 5.0
    back = robot.act(move(-1200, -1600))
    assert not back.collided
    assert robot.true_pose.distance(start) < 5.0
    assert abs(robot.true_pose.heading - start.heading) < math.radians(3)


def test_driving_into_a_wall_stalls_at_the_wall(robot, grid):
    """Straight ahead until ir-sim reports a contact: the move stops short of its command, the
    robot stands where it touches the wall (on the wall band's edge of the free area, not in
    the wall), and backing off again is a free move."""
    robot.reseed(2)
    robot.home()
    for _ in range(60):
        out = robot.act(move(2000, 2000))
        if out.collided:
            break
    assert out.collided, "60 moves of 200 mm never met a wall"
    assert out.achieved[0] < out.commanded[0]
    p = robot.true_pose
    i, j = int(p.y // grid.resolution), int(p.x // grid.resolution)
    # The nearest free cell is within 1 cell of the centre, and the robot is near the band.
    near = grid.free[max(i - 1, 0) : i + 2, max(j - 1, 0) : j + 2]
    assert near.any(), "the robot stopped inside a wall"
    band = grid.band[max(i - 2, 0) : i + 3, max(j - 2, 0) : j + 3]
    assert band.any(), "the robot stopped away from the wall it touched"
    assert not robot.act(move(-500, -500)).collided


def test_the_coverage_grid_is_pathrevs_definition_on_irsims_walls(robot, grid):
    """The grid's free cells are where the robot's centre is at least its radius from the
    plan's walls (pathrev's own world of the same plan at the same scale says so), and the
    wall band is the free area's edge."""
    world = ex.scenario(runs=1).world
    rng = np.random.default_rng(0)
    cells = grid.points(grid.free)
    for x, y in cells[rng.choice(len(cells), 25, replace=False)]:
        assert world.clearance(float(x), float(y)) >= ex.RADIUS_MM - 1.5
    band = grid.points(grid.band)
    for x, y in band[rng.choice(len(band), 25, replace=False)]:
        assert world.clearance(float(x), float(y)) < ex.RADIUS_MM + grid.resolution + 1.5
    assert 0 < grid.band.sum() < grid.free.sum()


def test_the_explorer_maps_the_house_and_resumes_exactly(tmp_path, grid):
    """pathrev's explorer runs on the ir-sim robot through the API: the recording names it,
    every end point is ir-sim's true pose in the free area, the coverage grows, and a session
    cut at 8 runs and resumed to 16 equals one of 16 runs."""
    full_robot, cut_robot = ex.IrSimRobot(seed=3), ex.IrSimRobot(seed=3)
    try:
        full = api.explore(ex.scenario(runs=16), environment=full_robot, runs=16, seed=3,
                           out=tmp_path / "full")
        api.explore(ex.scenario(runs=16), environment=cut_robot, runs=8, seed=3,
                    out=tmp_path / "cut")
        again = api.resume_explore(tmp_path / "cut", runs=16, environment=cut_robot)
    finally:
        full_robot.close()
        cut_robot.close()
    header, events = read_events(full.out)
    assert header["options"]["environment"] == "irsim"
    assert json.dumps(full.tree.to_json(), sort_keys=True) == json.dumps(
        again.tree.to_json(), sort_keys=True
    )
    nodes = json.loads((full.out / "tree.json").read_text())["nodes"]
    ends = [o["true_pose"] for n in nodes for o in n.get("observations") or ()]
    assert len(ends) == 16
    for x, y, _ in ends:
        i, j = int(y // grid.resolution), int(x // grid.resolution)
        assert grid.free[max(i - 1, 0) : i + 2, max(j - 1, 0) : j + 2].any()
    early = ex.figures(full_robot, events, 4, grid)
    late = ex.figures(full_robot, events, 16, grid)
    assert 0 < early["visited"] < late["visited"] and late["rooms_reached"] >= 1
    states = [e["before"] for e in events if e.get("type") == "test"]
    assert states and all(len(s) == ex.SECTORS for s in states)
    assert (full.out / "session.rrd").is_file()
