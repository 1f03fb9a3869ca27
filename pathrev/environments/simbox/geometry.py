"""Plane geometry for the simulated box: polygons, segments, rays, circles, arcs.

Plain Python floats on purpose: the simulator calls these on two or three segments at a
time, where numpy's per-call overhead would dominate. A segment is stored as the tuple
``(ax, ay, ex, ey, inv, k, nx, ny, theta)``: its start ``a``, its edge vector ``e = b - a``,
``inv = 1 / |e|²``, ``k = 1 / |e|``, the unit normal ``n`` to its right (seen from ``a``
looking at ``b``) and that normal's direction ``theta`` in ``[0, 2π)``: what the hot loops
would otherwise recompute at every call.

>>> square = ((0, 0), (10, 0), (10, 10), (0, 10))
>>> polygon_area(square), is_simple(square), inside(square, 5, 5), inside(square, 11, 5)
(100.0, True, True, False)
>>> round(segment_distance(make_segment(0, 0, 10, 0), 5, 3), 6)
3.0
>>> ray_segment(0, -5, 0, 1, make_segment(-1, 0, 1, 0))
5.0
>>> [round(v, 6) for v in arc(0, 0, 0, 10, 10, 53)]
[10.0, 0.0, 0.0]
"""

from __future__ import annotations

import math
from collections.abc import Sequence

Point = tuple[float, float]
Polygon = tuple[Point, ...]
Segment = tuple[float, float, float, float, float, float, float, float, float]

INF = math.inf


def polygon_area(polygon: Sequence[Point]) -> float:
    """The area of a polygon (shoelace formula), positive whatever the winding."""
    return abs(signed_area(polygon))


def signed_area(polygon: Sequence[Point]) -> float:
    """The shoelace area, positive for a counter-clockwise polygon.

    >>> signed_area(((0, 0), (1, 0), (0, 1))), signed_area(((0, 0), (0, 1), (1, 0)))
    (0.5, -0.5)
    """
    n = len(polygon)
    twice = 0.0
    for i in range(n):
        x0, y0 = polygon[i]
        x1, y1 = polygon[(i + 1) % n]
        twice += x0 * y1 - x1 * y0
    return twice / 2


def oriented(polygon: Sequence[Point], counter_clockwise: bool = True) -> Polygon:
    """The polygon's points in counter-clockwise (or clockwise) order."""
    pts = tuple(tuple(p) for p in polygon)
    return pts if (signed_area(pts) > 0) == counter_clockwise else pts[::-1]


def edges(polygon: Sequence[Point]) -> list[tuple[Point, Point]]:
    """The closed polygon's edges ``(p_i, p_(i+1))``, the last one back to the first point."""
    n = len(polygon)
    return [(tuple(polygon[i]), tuple(polygon[(i + 1) % n])) for i in range(n)]


def _orient(p: Point, q: Point, r: Point) -> float:
    return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])


def _on_segment(p: Point, q: Point, r: Point) -> bool:
    return min(p[0], q[0]) <= r[0] <= max(p[0], q[0]) and min(p[1], q[1]) <= r[1] <= max(p[1], q[1])


def segments_intersect(p1: Point, p2: Point, q1: Point, q2: Point) -> bool:
    """Whether the closed segments ``p1p2`` and ``q1q2`` share a point.

    >>> segments_intersect((0, 0), (2, 2), (0, 2), (2, 0)), segments_intersect((0, 0), (1, 0), (0, 1), (1, 1))
    (True, False)
    """
    d1, d2 = _orient(q1, q2, p1), _orient(q1, q2, p2)
    d3, d4 = _orient(p1, p2, q1), _orient(p1, p2, q2)
    if (
        ((d1 > 0) != (d2 > 0))
        and d1 != 0
        and d2 != 0
        and ((d3 > 0) != (d4 > 0))
        and d3 != 0
        and d4 != 0
    ):
        return True
    return (
        (d1 == 0 and _on_segment(q1, q2, p1))
        or (d2 == 0 and _on_segment(q1, q2, p2))
        or (d3 == 0 and _on_segment(p1, p2, q1))
        or (d4 == 0 and _on_segment(p1, p2, q2))
    )


def is_simple(polygon: Sequence[Point]) -> bool:
    """Whether the closed polygon has no self-intersection (non-adjacent edges never meet).

    >>> is_simple(((0, 0), (2, 2), (2, 0), (0, 2)))  # a bow tie
    False
    """
    es = edges(polygon)
    n = len(es)
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue
            if segments_intersect(*es[i], *es[j]):
                return False
    return True


def inside(polygon: Sequence[Point], x: float, y: float) -> bool:
    """Whether ``(x, y)`` lies inside the polygon (even-odd rule; the boundary is undefined)."""
    result = False
    n = len(polygon)
    for i in range(n):
        x0, y0 = polygon[i]
        x1, y1 = polygon[(i + 1) % n]
        if (y0 > y) != (y1 > y):
            xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
            if x < xc:
                result = not result
    return result


def make_segment(ax: float, ay: float, bx: float, by: float) -> Segment:
    """The stored form of the segment from ``a`` to ``b`` (see the module's notes).

    >>> [round(v, 4) for v in make_segment(0, 0, 0, 2)]
    [0.0, 0.0, 0.0, 2.0, 0.25, 0.5, 1.0, -0.0, 0.0]
    """
    ex, ey = float(bx - ax), float(by - ay)
    n2 = ex * ex + ey * ey
    if n2 == 0:
        raise ValueError(f"degenerate segment at ({ax:g}, {ay:g})")
    k = 1.0 / math.sqrt(n2)
    nx, ny = ey * k, -ex * k
    return (float(ax), float(ay), ex, ey, 1.0 / n2, k, nx, ny, math.atan2(ny, nx) % (2 * math.pi))


def polygon_segments(polygon: Sequence[Point]) -> list[Segment]:
    """The stored segments of a closed polygon's edges."""
    return [make_segment(*p, *q) for p, q in edges(polygon)]


def segment_distance(seg: Segment, x: float, y: float) -> float:
    """Distance from ``(x, y)`` to the segment."""
    ax, ay, ex, ey, inv = seg[:5]
    wx, wy = x - ax, y - ay
    s = (wx * ex + wy * ey) * inv
    if s < 0.0:
        s = 0.0
    elif s > 1.0:
        s = 1.0
    dx, dy = wx - s * ex, wy - s * ey
    return math.sqrt(dx * dx + dy * dy)


def segment_normal(seg: Segment, x: float, y: float) -> tuple[float, float, float]:
    """``(d, nx, ny)``: distance from ``(x, y)`` to the segment, and the unit vector from the
    segment's nearest point toward ``(x, y)``."""
    ax, ay, ex, ey, inv = seg[:5]
    wx, wy = x - ax, y - ay
    s = (wx * ex + wy * ey) * inv
    s = 0.0 if s < 0.0 else min(s, 1.0)
    dx, dy = wx - s * ex, wy - s * ey
    d = math.sqrt(dx * dx + dy * dy)
    if d == 0.0:
        return 0.0, 0.0, 0.0
    return d, dx / d, dy / d


def ray_segment(ox: float, oy: float, ux: float, uy: float, seg: Segment) -> float:
    """Distance along the ray from ``o`` in unit direction ``u`` to the segment, or ``inf``."""
    ax, ay, ex, ey = seg[:4]
    den = ux * ey - uy * ex
    if den == 0.0:
        return INF
    wx, wy = ax - ox, ay - oy
    t = (wx * ey - wy * ex) / den
    if t < 0.0:
        return INF
    s = (wx * uy - wy * ux) / den
    if s < -1e-9 or s > 1.0 + 1e-9:  # a hair of tolerance: a ray through a corner hits it
        return INF
    return t


def ray_circle(ox: float, oy: float, ux: float, uy: float, cx: float, cy: float, r: float) -> float:
    """Distance along the ray from ``o`` in unit direction ``u`` to the circle, or ``inf``.

    >>> ray_circle(0, 0, 1, 0, 10, 0, 2)
    8.0
    """
    wx, wy = cx - ox, cy - oy
    b = wx * ux + wy * uy
    c = wx * wx + wy * wy - r * r
    disc = b * b - c
    if disc < 0.0:
        return INF
    root = math.sqrt(disc)
    t = b - root
    if t >= 0.0:
        return t
    return 0.0 if b + root >= 0.0 else INF


def arc(
    x: float, y: float, heading: float, left: float, right: float, base: float
) -> tuple[float, float, float]:
    """The pose after a differential-drive move of ``left``/``right`` wheel travel (mm).

    The wheels turn in proportion (constant curvature), so the centre follows a circular arc
    (a straight line when ``left == right``; a turn in place when ``left == -right``).
    """
    ds = (left + right) / 2
    dth = (right - left) / base
    if -1e-12 < dth < 1e-12:
        return x + ds * math.cos(heading), y + ds * math.sin(heading), heading + dth
    rad = ds / dth
    h1 = heading + dth
    return (
        x + rad * (math.sin(h1) - math.sin(heading)),
        y - rad * (math.cos(h1) - math.cos(heading)),
        h1,
    )


def wrap(angle: float) -> float:
    """The angle in ``[-pi, pi)``.

    >>> round(wrap(3 * math.pi), 6)
    -3.141593
    """
    return (angle + math.pi) % (2 * math.pi) - math.pi


def segment_hits_box(seg: Segment, xmin: float, ymin: float, xmax: float, ymax: float) -> bool:
    """Whether the segment crosses or touches the axis-aligned box (slab clipping).

    >>> segment_hits_box(make_segment(-5, 1, 5, 1), 0, 0, 2, 2), segment_hits_box(make_segment(-5, 3, 5, 3), 0, 0, 2, 2)
    (True, False)
    """
    ax, ay, ex, ey = seg[:4]
    t0, t1 = 0.0, 1.0
    for p, q in ((-ex, ax - xmin), (ex, xmax - ax), (-ey, ay - ymin), (ey, ymax - ay)):
        if p == 0.0:
            if q < 0.0:
                return False
            continue
        r = q / p
        if p < 0.0:
            if r > t1:
                return False
            t0 = max(t0, r)
        else:
            if r < t0:
                return False
            t1 = min(t1, r)
    return True


def _left_distance(seg: Segment, x: float, y: float) -> float:
    """Signed distance from the segment's line to ``(x, y)``, positive on its left."""
    ax, ay, ex, ey, _, k = seg[:6]
    return (ex * (y - ay) - ey * (x - ax)) * k


class StaticIndex:
    """A uniform grid over the static segments: per cell, a lower bound of the clearance and the
    segments that can matter within ``reach`` of any point of the cell.

    Culling far segments this way is what makes the simulator fast: in the middle of the box a
    cell holds no segment at all, and a move or a reading there costs almost nothing. With
    ``behind``, the segments are one-sided edges (free side on the left) and a cell drops those
    it lies wholly more than ``behind`` to the right of: back faces for anything within
    ``behind`` of its points.

    >>> idx = StaticIndex(polygon_segments(((0, 0), (500, 0), (500, 350), (0, 350))), reach=150)
    >>> clear, near = idx.lookup(250, 175)
    >>> clear > 150, near
    (True, ())
    >>> len(idx.lookup(20, 20)[1])
    2
    """

    def __init__(
        self,
        segments: Sequence[Segment],
        reach: float,
        cell: float = 20.0,
        behind: float | None = None,
    ) -> None:
        self.segments = tuple(segments)
        self.reach = float(reach)
        self.cell = float(cell)
        xs = [s[0] for s in self.segments] + [s[0] + s[2] for s in self.segments]
        ys = [s[1] for s in self.segments] + [s[1] + s[3] for s in self.segments]
        self.x0 = min(xs) - cell
        self.y0 = min(ys) - cell
        self.nx = int((max(xs) - self.x0) / cell) + 2
        self.ny = int((max(ys) - self.y0) / cell) + 2
        half = cell * math.sqrt(2) / 2
        cells: list[tuple[float, tuple[Segment, ...]]] = []
        for j in range(self.ny):
            cy = self.y0 + (j + 0.5) * cell
            for i in range(self.nx):
                cx = self.x0 + (i + 0.5) * cell
                ds = [segment_distance(s, cx, cy) for s in self.segments]
                clear = min(ds) - half if ds else INF
                near = tuple(
                    s
                    for s, d in zip(self.segments, ds, strict=True)
                    if d <= reach + half
                    and (behind is None or _left_distance(s, cx, cy) >= -(behind + half))
                )
                cells.append((clear, near))
        self._cells = cells
        self._outside = (-INF, self.segments)

    def lookup(self, x: float, y: float) -> tuple[float, tuple[Segment, ...]]:
        """``(clearance lower bound, segments within reach)`` for the point ``(x, y)``."""
        i = int((x - self.x0) / self.cell)
        j = int((y - self.y0) / self.cell)
        if 0 <= i < self.nx and 0 <= j < self.ny:
            return self._cells[j * self.nx + i]
        return self._outside


def sweep_circle(
    px: float, py: float, vx: float, vy: float, cx: float, cy: float, r: float
) -> float:
    """First ``t`` in [0, 1] at which the point ``p + t v`` is within ``r`` of ``c``; ``inf`` if none.

    A point already within ``r`` gives 0 when it moves closer, ``inf`` when it moves away.

    >>> sweep_circle(0, 0, 10, 0, 8, 0, 3)
    0.5
    """
    wx, wy = px - cx, py - cy
    a = vx * vx + vy * vy
    b = wx * vx + wy * vy
    c = wx * wx + wy * wy - r * r
    if c <= 0.0:
        return 0.0 if b < 0.0 else INF
    if b >= 0.0 or a == 0.0:
        return INF
    disc = b * b - a * c
    if disc < 0.0:
        return INF
    t = (-b - math.sqrt(disc)) / a
    return t if t <= 1.0 else INF


def sweep_segment(px: float, py: float, vx: float, vy: float, seg: Segment, r: float) -> float:
    """First ``t`` in [0, 1] at which a disc of radius ``r`` centred at ``p + t v`` touches the
    segment; ``inf`` if it never does. A disc already touching gives 0 when it moves closer.

    The disc touches the segment when its centre enters the capsule around it: the two flat
    sides at distance ``r``, or the round caps at the ends.

    >>> sweep_segment(0, 0, 10, 0, make_segment(8, -5, 8, 5), 3)
    0.5
    >>> round(sweep_segment(0, 0, 10, 0, make_segment(8, 2, 8, 9), 3), 4)  # the cap at (8, 2)
    0.5764
    """
    ax, ay, ex, ey, inv, _, nx, ny, _ = seg
    wx, wy = px - ax, py - ay
    # Signed distance of p to the line, positive on p's side.
    sd = wx * nx + wy * ny
    if sd < 0.0:
        nx, ny, sd = -nx, -ny, -sd
    vn = vx * nx + vy * ny
    if sd > r and sd - r > -vn:  # never gets within r of the line, so of the segment
        return INF
    s0 = (wx * ex + wy * ey) * inv
    if sd <= r and 0.0 <= s0 <= 1.0:  # already touching the flat side
        return 0.0 if vn < 0.0 else INF
    best = INF
    if vn < 0.0:
        t = (sd - r) / -vn
        if 0.0 <= t <= 1.0:
            s = ((wx + t * vx) * ex + (wy + t * vy) * ey) * inv
            if 0.0 <= s <= 1.0:
                return t
    t = sweep_circle(px, py, vx, vy, ax, ay, r)
    best = min(best, t)
    t = sweep_circle(px, py, vx, vy, ax + ex, ay + ey, r)
    best = min(best, t)
    return best
