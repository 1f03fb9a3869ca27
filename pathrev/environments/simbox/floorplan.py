"""Walls from a floor plan: an occupancy image turned into the arena polygon and obstacles.

A plan is a PNG (dark = wall: luminance below half, transparent = floor) at ``mm_per_pixel``,
its top-left corner at ``(0, height)`` in the world so that y points up as in every scenario.
:func:`walls` turns it into exactly what a hand-written ``[world]`` gives, so the simulator's
sensors, collisions and grids, the coverage figures and the maps treat it like any arena:

- the free area is the floor connected to HOME (4-connected pixels); floor it cannot reach
  (a closed-off room) counts as wall;
- its outline, traced along the pixels' edges with collinear edges merged (a wall of a
  hundred pixels is one segment), is the arena; each island of wall inside it is an
  obstacle polygon;
- where two floor pixels meet only at a corner (a diagonal pinch, a width of zero), one of
  them becomes wall first, so that every outline is a simple polygon and no two touch.

>>> import numpy as np
>>> wall = np.ones((12, 16), dtype=bool)
>>> wall[1:11, 1:15] = False     # a 14 x 10 pixel room with a 2 x 2 pillar
>>> wall[5:7, 7:9] = True
>>> arena, obstacles = walls(wall, 10.0, (30.0, 30.0))
>>> arena
((10.0, 10.0), (150.0, 10.0), (150.0, 110.0), (10.0, 110.0))
>>> obstacles
(((70.0, 50.0), (70.0, 70.0), (90.0, 70.0), (90.0, 50.0)),)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy import ndimage

from pathrev.environments.simbox import geometry

#: Luminance (0-255) below which a pixel is wall.
DARK = 128


class PlanError(ValueError):
    """A plan that cannot be used; ``key`` names the scenario key at fault (``map``, ``home``)."""

    def __init__(self, key: str, message: str) -> None:
        self.key = key
        self.message = message
        super().__init__(f"{key}: {message}")


def read(path: Path | str) -> np.ndarray:
    """The wall mask of the PNG at ``path``: ``True`` where a pixel is dark (row 0 on top).

    A missing file, or one that is not a PNG image, is a :class:`PlanError` about ``map``.
    """
    from PIL import Image, UnidentifiedImageError

    path = Path(path)
    if not path.is_file():
        raise PlanError("map", f"no such image file {str(path)!r}")
    try:
        with Image.open(path) as image:
            if image.format != "PNG":
                raise PlanError("map", f"{str(path)!r} is not a PNG image (it is {image.format})")
            image.load()
            if image.mode in ("RGBA", "LA", "PA") or "transparency" in image.info:
                rgba = image.convert("RGBA")
                floor = Image.new("RGBA", rgba.size, (255, 255, 255, 255))
                image = Image.alpha_composite(floor, rgba)
            grey = np.asarray(image.convert("L"))
    except (UnidentifiedImageError, OSError, SyntaxError) as exc:
        raise PlanError("map", f"{str(path)!r} is not a readable PNG image ({exc})") from None
    return grey < DARK


def walls(
    wall: np.ndarray, mm_per_pixel: float, home: tuple[float, float]
) -> tuple[geometry.Polygon, tuple[geometry.Polygon, ...]]:
    """``(arena, obstacles)`` of the wall mask ``wall`` (rows top down) at ``mm_per_pixel``,
    for the free area around ``home`` (mm, world frame); see the module's notes.

    HOME on a wall pixel, or off the image, is a :class:`PlanError` about ``home``.
    """
    wall = np.asarray(wall, dtype=bool)
    if wall.ndim != 2 or wall.size == 0:
        raise PlanError("map", "the image has no pixels")
    if not mm_per_pixel > 0:
        raise PlanError("mm_per_pixel", f"must be > 0, got {mm_per_pixel!r}")
    height, width = wall.shape
    hx, hy = home
    col, row = int(np.floor(hx / mm_per_pixel)), int(np.floor(height - hy / mm_per_pixel))
    if not (0 <= col < width and 0 <= row < height):
        raise PlanError(
            "home",
            f"({hx:g}, {hy:g}) is outside the plan "
            f"({width * mm_per_pixel:g} x {height * mm_per_pixel:g} mm)",
        )
    if wall[row, col]:
        raise PlanError("home", f"({hx:g}, {hy:g}) is inside a wall of the plan")
    free = _component(~wall, row, col)
    while True:  # open every diagonal pinch, then keep HOME's part
        a, b = free[:-1, :-1], free[:-1, 1:]
        c, d = free[1:, :-1], free[1:, 1:]
        down = a & d & ~b & ~c  # floor top-left and bottom-right only
        up = b & c & ~a & ~d  # floor top-right and bottom-left only
        if not (down.any() or up.any()):
            break
        free = free.copy()
        free[:-1, :-1][down] = False
        free[:-1, 1:][up] = False
        if not free[row, col]:
            raise PlanError("home", f"({hx:g}, {hy:g}) is on a pinch of the plan's floor")
        free = _component(free, row, col)
    loops = _outlines(free)
    scale = float(mm_per_pixel)
    polys = [tuple((x * scale, y * scale) for x, y in loop) for loop in loops]
    outer = [p for p in polys if geometry.signed_area(p) > 0]
    holes = tuple(p for p in polys if geometry.signed_area(p) < 0)
    assert len(outer) == 1, "one connected floor has one outline"
    return outer[0], holes


def _component(free: np.ndarray, row: int, col: int) -> np.ndarray:
    labels, _ = ndimage.label(free)  # 4-connected
    return labels == labels[row, col]


def _outlines(free: np.ndarray) -> list[tuple[tuple[int, int], ...]]:
    """The closed outlines of the floor mask, as pixel-corner points (x right, y up), each with
    the floor on its left: the outer one counter-clockwise, those of holes clockwise."""
    height, width = free.shape
    pad = np.zeros((height + 2, width + 2), dtype=bool)
    pad[1:-1, 1:-1] = free
    core = pad[1:-1, 1:-1]
    edges: dict[tuple[int, int], tuple[int, int]] = {}
    rows, cols = np.nonzero(core & ~pad[2:, 1:-1])  # wall below: +x along the pixel's bottom
    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
        edges[(c, height - r - 1)] = (c + 1, height - r - 1)
    rows, cols = np.nonzero(core & ~pad[:-2, 1:-1])  # wall above: -x along its top
    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
        edges[(c + 1, height - r)] = (c, height - r)
    rows, cols = np.nonzero(core & ~pad[1:-1, 2:])  # wall right: +y up its right side
    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
        edges[(c + 1, height - r - 1)] = (c + 1, height - r)
    rows, cols = np.nonzero(core & ~pad[1:-1, :-2])  # wall left: -y down its left side
    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
        edges[(c, height - r)] = (c, height - r - 1)
    loops = []
    while edges:
        start, nxt = edges.popitem()
        points = [start]
        while nxt != start:
            points.append(nxt)
            nxt = edges.pop(nxt)
        loops.append(_corners(points))
    return loops


def _corners(points: list[tuple[int, int]]) -> tuple[tuple[int, int], ...]:
    """The closed path's points where it turns (collinear points dropped), from its lowest."""
    n = len(points)
    out = []
    for i, (x, y) in enumerate(points):
        px, py = points[i - 1]
        qx, qy = points[(i + 1) % n]
        if (x - px) * (qy - y) - (y - py) * (qx - x) != 0:
            out.append((x, y))
    first = min(range(len(out)), key=lambda i: (out[i][1], out[i][0]))  # lowest, then leftmost
    return tuple(out[first:] + out[:first])
