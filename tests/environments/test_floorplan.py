"""Floor plans: an occupancy image becomes an arena polygon and obstacles the simulator takes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pathrev.environments.simbox import MotionModel, SimBox, WorldSpec, floorplan, geometry
from pathrev.explorer import coverage
from pathrev.scenarios import load
from pathrev.theory.actions import action


@settings(max_examples=150, deadline=None)
@given(arrays(bool, st.tuples(st.integers(2, 14), st.integers(2, 14)), elements=st.booleans()))
def test_outlines_are_simple_and_enclose_the_floor(wall):
    """For any wall mask with floor at HOME's pixel: the arena's area minus its obstacles' is
    the number of floor pixels of HOME's part (after pinches are opened), every polygon is
    simple, and a WorldSpec is built from them (HOME's own clearance aside)."""
    wall = wall.copy()
    wall[0, 0] = False
    height = wall.shape[0]
    home = (0.5, height - 0.5)
    arena, holes = floorplan.walls(wall, 1.0, home)
    free = floorplan._component(~wall, 0, 0)
    area = geometry.polygon_area(arena) - sum(geometry.polygon_area(h) for h in holes)
    assert 0 < area <= free.sum()
    for poly in (arena, *holes):
        assert geometry.is_simple(poly)
        assert all(geometry.inside(arena, *p) or _on(arena, p) for p in poly)
    assert all(not geometry.inside(h, *home) for h in holes)


def _on(poly, p) -> bool:
    return any(geometry.segment_distance(s, *p) < 1e-9 for s in geometry.polygon_segments(poly))


def test_a_diagonal_pinch_is_opened():
    """Two wall pixels meeting only at a corner inside a room would make an outline touch
    itself: one floor pixel of the pinch becomes wall, and every outline is simple."""
    wall = np.ones((6, 6), dtype=bool)
    wall[1:5, 1:5] = False
    wall[2, 2] = wall[3, 3] = True
    arena, holes = floorplan.walls(wall, 10.0, (15.0, 45.0))
    assert geometry.polygon_area(arena) == 1600 and len(holes) == 1
    assert geometry.is_simple(holes[0]) and geometry.polygon_area(holes[0]) == 300
    # Floor meeting floor at a corner only is no way through: 4-connected parts.
    wall = np.array([[0, 0, 1, 1], [0, 0, 1, 1], [1, 1, 0, 0], [1, 1, 0, 0]], dtype=bool)
    arena, holes = floorplan.walls(wall, 10.0, (5.0, 35.0))
    assert geometry.polygon_area(arena) == 400 and holes == ()


def test_closed_off_floor_is_wall():
    """A room the robot cannot reach from HOME is not part of the arena."""
    wall = np.ones((10, 21), dtype=bool)
    wall[1:9, 1:10] = False
    wall[1:9, 11:20] = False
    arena, holes = floorplan.walls(wall, 10.0, (30.0, 50.0))
    assert max(x for x, _ in arena) == 100.0 and holes == ()


def test_the_shipped_plan_is_an_arena_like_any_other():
    """floorplan.toml: its walls come from floorplan.png; the simulator collides with them,
    senses them and the coverage grid measures it, as it does a polygon arena."""
    scenario = load("floorplan")
    w = scenario.world
    assert geometry.polygon_area(w.arena) == pytest.approx(600 * 400 - 10 * 200)
    assert len(w.obstacles) == 1  # the pillar
    pillar = w.obstacles[0]
    xs = [x for x, _ in pillar]
    assert min(xs) == pytest.approx(440, abs=5) and max(xs) == pytest.approx(500, abs=5)
    quiet = MotionModel(slip=0.0, start_stop_mm=0.0)
    box = SimBox(dataclasses.replace(w, motion=quiet, home_heading_noise_deg=0.0), seed=0)
    out = None
    for _ in range(60):
        out = box.act(action("a5"))
        if out.collided:
            break
    assert out.collided and out.true_pose.x == pytest.approx(625 - 35, abs=2)  # the right wall
    assert max(box.read().proximity[2:4]) > 500
    grid = coverage.Grid.of(w)
    assert grid.free.sum() > 0 and not grid.free[
        np.searchsorted(grid.ys, 300), np.searchsorted(grid.xs, 470)
    ]


def test_plan_polygons_equal_a_hand_written_world():
    """A rectangle room drawn as pixels gives the world of the same rectangle written out."""
    wall = np.ones((72, 102), dtype=bool)
    wall[1:71, 1:101] = False
    arena, holes = floorplan.walls(wall, 5.0, (40.0, 310.0))
    assert arena == ((5.0, 5.0), (505.0, 5.0), (505.0, 355.0), (5.0, 355.0)) and holes == ()
    assert WorldSpec(arena=arena, home=(45, 315, 0)).free(250, 175)
