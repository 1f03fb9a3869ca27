"""How much of the arena an exploration saw, against the simulator's ground truth.

The robot itself only knows its odometry; the simulator also records each end point's true
pose (``true_pose`` in every observation of ``tree.json``). From those and the world's
geometry, on a grid of ``resolution`` mm:

- the **free area** is where the centre of the robot can stand (inside the arena, at least
  its radius from every wall) and that is connected to HOME — a part of the box closed off
  by a partition is not the explorer's to see;
- the **wall band** is the part of the free area where the centre of a robot *touching* a
  wall stands: within one grid step of the radius from the nearest wall;
- **visited**: the share of the free area within ``reach`` mm (25 by default) of a true end
  point of any node; **safe**: the same for the end points of safe nodes (back-path and
  recursively reversible); **walls found**: the share of the wall band within ``reach`` of
  the true end point of an observation whose local test failed.

>>> from pathrev.scenarios import load
>>> world = load(None).world
>>> g = Grid.of(world)
>>> round(g.free.sum() * g.resolution**2 / 1000), int(g.band.sum()) > 0   # ~430 x 280 mm
(120, True)
>>> nodes = [{"id": 1, "local": False, "back_path": False, "recursive": False,
...           "observations": [{"local": False, "true_pose": [40.0, 310.0, 0.0]}]}]
>>> c = measure(world, nodes)
>>> 0 < c.visited < 0.05 and 0 < c.walls_found < 0.1 and c.safe == 0
True
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

#: Within how many mm of an end point the arena counts as seen.
REACH_MM = 25.0
#: The grid step, mm.
RESOLUTION_MM = 5.0


@dataclass(frozen=True)
class Grid:
    """The free area and the wall band of a world, as boolean masks over grid cell centres."""

    xs: np.ndarray
    ys: np.ndarray
    free: np.ndarray
    band: np.ndarray
    resolution: float

    @classmethod
    def of(cls, world, resolution: float = RESOLUTION_MM) -> Grid:
        xs_, ys_ = zip(*world.arena, strict=True)
        xs = np.arange(min(xs_) + resolution / 2, max(xs_), resolution)
        ys = np.arange(min(ys_) + resolution / 2, max(ys_), resolution)
        free = np.zeros((len(ys), len(xs)), dtype=bool)
        band = np.zeros_like(free)
        for i, y in enumerate(ys):
            for j, x in enumerate(xs):
                if world.free(float(x), float(y)):
                    free[i, j] = True
                    band[i, j] = world.clearance(float(x), float(y)) < world.radius + resolution
        labels, _ = ndimage.label(free)
        hx, hy = world.home[0], world.home[1]
        i = int(np.clip(np.searchsorted(ys, hy) - 1, 0, len(ys) - 1))
        j = int(np.clip(np.searchsorted(xs, hx) - 1, 0, len(xs) - 1))
        near = labels[max(i - 2, 0) : i + 3, max(j - 2, 0) : j + 3]
        home_label = int(near[near > 0].min()) if (near > 0).any() else 0
        reachable = labels == home_label if home_label else free
        return cls(xs, ys, reachable, band & reachable, float(resolution))

    def points(self, mask: np.ndarray) -> np.ndarray:
        """The centres of the cells of ``mask``, ``(n, 2)``."""
        i, j = np.nonzero(mask)
        return np.column_stack([self.xs[j], self.ys[i]])

    def share(self, mask: np.ndarray, points: np.ndarray, reach: float = REACH_MM) -> float:
        """The share of the cells of ``mask`` within ``reach`` of any of ``points``."""
        cells = self.points(mask)
        if len(cells) == 0:
            return 0.0
        if len(points) == 0:
            return 0.0
        d, _ = cKDTree(points).query(cells, distance_upper_bound=reach)
        return float(np.mean(d <= reach))


    def first_reached(
        self, mask: np.ndarray, points: np.ndarray, reach: float = REACH_MM
    ) -> np.ndarray:
        """For each cell of ``mask``, the index of the first of ``points`` (in their order)
        within ``reach`` of it; ``len(points)`` for a cell none reaches.

        >>> g = Grid(np.array([0.0, 10.0, 20.0]), np.array([0.0]), np.ones((1, 3), bool),
        ...          np.ones((1, 3), bool), 10.0)
        >>> g.first_reached(g.free, np.array([[20.0, 0.0], [0.0, 0.0]]), reach=5).tolist()
        [1, 2, 0]
        """
        cells = self.points(mask)
        first = np.full(len(cells), len(points), dtype=int)
        if len(cells) == 0 or len(points) == 0:
            return first
        tree = cKDTree(cells)
        for k, hits in enumerate(tree.query_ball_point(points, r=reach)):
            if hits:
                idx = np.asarray(hits, dtype=int)
                first[idx] = np.minimum(first[idx], k)
        return first


def walls_found_by_run(world, run_ends: Iterable[Mapping], *, grid: Grid | None = None,
                       reach: float = REACH_MM) -> tuple[list[int], np.ndarray]:
    """How ``walls found`` grew over a session: ``(runs, share)``, where ``share[k]`` is the
    share of the wall band found once run ``runs[k]`` ended (the ``run_end`` events' failed
    local tests with a true pose, in the order the runs happened).
    """
    grid = grid or Grid.of(world)
    ends = sorted(run_ends, key=lambda e: int(e["run"]))
    runs = [int(e["run"]) for e in ends]
    pts, owner = [], []
    for k, e in enumerate(ends):
        obs = e.get("observation") or {}
        if obs.get("local") is False and obs.get("true_pose") is not None:
            pts.append(obs["true_pose"][:2])
            owner.append(k)
    first = grid.first_reached(grid.band, np.array(pts, dtype=float).reshape(-1, 2), reach)
    owner_of = np.array([*owner, len(ends)], dtype=int)[first]  # the run index, or none
    cells = max(len(first), 1)
    counts = np.bincount(owner_of, minlength=len(ends) + 1)[: len(ends)]
    return runs, np.cumsum(counts) / cells


@dataclass(frozen=True)
class Coverage:
    """What an exploration saw of its arena (see the module docstring); shares in [0, 1]."""

    visited: float
    safe: float
    walls_found: float
    end_points: int

    def as_dict(self) -> dict:
        return asdict(self)


def _true_points(observations: Iterable[Mapping]) -> np.ndarray:
    pts = [o["true_pose"][:2] for o in observations if o.get("true_pose") is not None]
    return np.array(pts, dtype=float).reshape(-1, 2)


def measure(
    world, nodes: Iterable[Mapping], *, grid: Grid | None = None, reach: float = REACH_MM
) -> Coverage:
    """The coverage of the nodes of a ``tree.json`` (their attribute dicts) in ``world``."""
    grid = grid or Grid.of(world)
    every, safe, walls = [], [], []
    for n in nodes:
        obs = n.get("observations") or ()
        every.extend(obs)
        if n.get("back_path") is True and n.get("recursive") is True:
            safe.extend(obs)
        walls.extend(o for o in obs if o.get("local") is False)
    everywhere = _true_points(every)
    return Coverage(
        visited=grid.share(grid.free, everywhere, reach),
        safe=grid.share(grid.free, _true_points(safe), reach),
        walls_found=grid.share(grid.band, _true_points(walls), reach),
        end_points=len(everywhere),
    )
