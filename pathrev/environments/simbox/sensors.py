"""The 8 proximity sensors: cones of rays, and the distance-to-reading response.

Each sensor sits on the body's rim at its angle of :data:`~pathrev.environments.robot.SENSOR_ANGLES_DEG`
and looks outward along it; its beam is a cone of a few rays. The sensor sees the nearest
surface along any of its rays (so a wall met head-on reads exactly the response table's value
at that distance). Where docs/khepera.md leave a choice, this module decides: a reading is
``max(baseline, response(d))`` plus gaussian noise, so that beyond the table's last distance
it falls to the sensor's own baseline.

>>> r = Response(((8, 1023), (10, 1000), (20, 450), (100, 80)))
>>> r(10), r(15), r(5), r(100), r(100.5)
(1000.0, 725.0, 1023.0, 80.0, 0.0)
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

from pathrev.environments.robot import RADIUS_MM, SENSOR_ANGLES_DEG
from pathrev.environments.simbox.geometry import INF, Segment, ray_circle, ray_segment

#: One sensor's rays: ``(sensor_cos, sensor_sin, ((ray_cos, ray_sin), ...))`` relative to the heading.
SensorRays = tuple[float, float, tuple[tuple[float, float], ...]]


class Response:
    """A calibration table ``(mm, reading)`` as a function of distance: linear between the
    points, the first reading nearer than the first distance, 0 beyond the last.

    Precomputed per millimetre so that a reading costs one index and one multiply.
    """

    def __init__(self, table: Sequence[tuple[float, float]]) -> None:
        self.table = tuple((float(d), float(v)) for d, v in table)
        self.range = self.table[-1][0]
        n = math.floor(self.range) + 1
        self.lut_a: list[float] = []
        self.lut_b: list[float] = []
        for i in range(n):
            v0, v1 = self._exact(float(i)), self._exact(float(i + 1))
            self.lut_a.append(v0)
            self.lut_b.append(v1 - v0)
        # Bins crossing a table point are not linear: keep the exact value for those.
        self._kinks = {math.floor(d) for d, _ in self.table if d != math.floor(d)}
        #: Whether every bin is linear (table distances in whole millimetres), so that
        #: ``lut_a[i] + lut_b[i] * (d - i)`` with ``i = int(d)`` is the response.
        self.linear = not self._kinks

    def _exact(self, d: float) -> float:
        t = self.table
        if d <= t[0][0]:
            return t[0][1]
        if d > self.range + 1e-9:
            return 0.0
        for (d0, v0), (d1, v1) in itertools.pairwise(t):
            if d <= d1:
                return v0 + (v1 - v0) * (d - d0) / (d1 - d0)
        return t[-1][1]

    def __call__(self, d: float) -> float:
        if d > self.range + 1e-9:
            return 0.0
        i = int(d)
        if i in self._kinks:
            return self._exact(d)
        return self.lut_a[i] + self.lut_b[i] * (d - i)


def cone(
    half_angle_deg: float, rays: int, angles_deg: Sequence[float] = SENSOR_ANGLES_DEG
) -> tuple[SensorRays, ...]:
    """The sensors' directions and their rays' directions, as cosines and sines relative to the
    heading; ``rays`` evenly spread over ``±half_angle_deg`` (one ray: the axis alone).

    >>> [(round(c, 3), round(s, 3)) for c, s in cone(30, 3, (0,))[0][2]]
    [(0.866, -0.5), (1.0, 0.0), (0.866, 0.5)]
    """
    out = []
    for a in angles_deg:
        phi = math.radians(a)
        if rays == 1:
            offs = [0.0]
        else:
            h = math.radians(half_angle_deg)
            offs = [-h + 2 * h * k / (rays - 1) for k in range(rays)]
        out.append(
            (
                math.cos(phi),
                math.sin(phi),
                tuple((math.cos(phi + o), math.sin(phi + o)) for o in offs),
            )
        )
    return tuple(out)


def distances(
    x: float,
    y: float,
    heading: float,
    rays: Sequence[SensorRays],
    segments: Sequence[Segment],
    circles: Sequence[tuple[float, float, float]] = (),
    body: float = RADIUS_MM,
) -> list[float]:
    """For each sensor, the distance (mm, from the sensor on the rim) to the nearest surface
    along its rays; ``inf`` when no ray meets any.

    The straightforward loop: every ray against every given segment and circle. The simulator
    hands it only the segments near the robot.

    >>> from pathrev.environments.simbox.geometry import make_segment
    >>> wall = make_segment(100, -50, 100, 50)  # 100 mm ahead of the centre
    >>> d = distances(0, 0, 0, cone(20, 3), [wall])
    >>> round(d[2], 2), round(d[3], 2), d[0]  # the two front sensors; the left one sees nothing
    (66.54, 66.54, inf)
    """
    ch, sh = math.cos(heading), math.sin(heading)
    out = []
    for sc, ss, ray_dirs in rays:
        ox = x + body * (sc * ch - ss * sh)
        oy = y + body * (ss * ch + sc * sh)
        best = INF
        for rc, rs in ray_dirs:
            ux = rc * ch - rs * sh
            uy = rs * ch + rc * sh
            for seg in segments:
                t = ray_segment(ox, oy, ux, uy, seg)
                best = min(best, t)
            for cx, cy, r in circles:
                t = ray_circle(ox, oy, ux, uy, cx, cy, r)
                best = min(best, t)
        out.append(best)
    return out


#: Buckets of directions around the robot, for the table of the sensors that can see them.
_BUCKETS = 72


class SensorArray:
    """The 8 sensors' cones as constants of the robot's frame, and the culled ray cast.

    :meth:`distances` gives :func:`distances`'s result wherever the nearest surface is
    within ``reach`` of the sensor (farther ones may be reported as ``inf``). It works in the
    robot's frame, where the sensors' origins and rays are constants: only the few segments
    near the robot are rotated. It culls, cheapest test first: a segment farther than
    ``body + reach`` from the centre (or, ``one_sided``, a back face); a sensor whose cone
    misses the directions of the segment seen from the centre (looked up in a table by the
    directions of its ends); a line farther than ``reach`` from the sensor. Then the ray most
    square to the line (found by arithmetic) is tried: if it meets the segment no other ray
    meets it nearer. Only if it misses, and the segment is not wholly beyond one of the
    cone's outermost rays, are all the rays cast. The loops are written out by hand: this is
    the simulator's hot path.

    >>> from pathrev.environments.simbox.geometry import make_segment
    >>> s = SensorArray(cone(20, 3))
    >>> [round(d, 2) for d in s.distances(0, 0, 0, [make_segment(100, -50, 100, 50)])][:4]
    [inf, inf, 66.54, 66.54]
    """

    def __init__(
        self,
        rays: Sequence[SensorRays],
        body: float = RADIUS_MM,
        reach: float = 100.0,
        half_angle_deg: float = 25.0,
    ) -> None:
        self.rays = tuple(rays)
        self.body = float(body)
        self.reach = float(reach)
        self._lim2 = (self.body + self.reach) ** 2
        self._n = len(self.rays)
        # Per sensor: origin, rays and the axis' direction; apart, the outermost rays (right,
        # left), needed less often.
        self._sensors = tuple(
            (body * sc, body * ss, tuple(dirs), math.atan2(ss, sc)) for sc, ss, dirs in self.rays
        )
        self._edges = tuple(
            (dirs[0][0], dirs[0][1], dirs[-1][0], dirs[-1][1]) for _, _, dirs in self.rays
        )
        # The rays are spread evenly over ± the half angle: the one nearest a direction is
        # found by arithmetic.
        self._alpha = math.radians(half_angle_deg)
        last = len(self.rays[0][2]) - 1 if self.rays else 0
        self._last = last
        self._inv_step = last / (2 * self._alpha) if last and self._alpha > 1e-9 else 0.0
        # Which sensors' cones (axis ± half angle) meet the arc of directions from bucket a
        # counter-clockwise to bucket b, both included.
        width = 2 * math.pi / _BUCKETS
        half = math.radians(half_angle_deg) + 1e-9
        axes = [math.atan2(ss, sc) for sc, ss, _ in self.rays]
        cover = []
        for ba in range(_BUCKETS):
            for bb in range(_BUCKETS):
                span = ((bb - ba) % _BUCKETS + 1) * width
                mid = ba * width + span / 2
                cover.append(
                    tuple(
                        i
                        for i, phi in enumerate(axes)
                        if abs((phi - mid + math.pi) % (2 * math.pi) - math.pi) <= half + span / 2
                    )
                )
        self._cover = tuple(cover)
        self._scale = _BUCKETS / (2 * math.pi)

    def distances(
        self,
        x: float,
        y: float,
        heading: float,
        segments: Sequence[Segment],
        circles: Sequence[tuple[float, float, float]] = (),
        one_sided: bool = False,
    ) -> list[float]:
        """Per sensor, the distance from the sensor to the nearest surface along its rays.

        ``one_sided``: the segments are edges of closed polygons oriented with the free side
        on their left (as :meth:`WorldSpec.segments` gives them); an edge a sensor is right
        of faces away from it and is hidden behind another edge of its polygon, so it is
        skipped.
        """
        lim = self.body + self.reach
        lim2 = self._lim2
        reach = self.reach
        reach_tol = reach + 1e-9
        ch, sh = math.cos(heading), math.sin(heading)
        best = [INF] * self._n
        sensors = self._sensors
        edges = self._edges
        cover = self._cover
        scale = self._scale
        atan2 = math.atan2
        two_pi = 2 * math.pi
        body = self.body
        alpha, inv_step, last = self._alpha, self._inv_step, self._last
        pi = math.pi
        for ax, ay, ex, ey, inv, k, nx, ny, theta in segments:
            wx, wy = x - ax, y - ay
            c = (
                ex * wy - ey * wx
            ) * k  # distance to the line, positive when the robot is left of a→b
            c_sign = c > 0.0
            if c <= -body:
                if one_sided:
                    continue  # a back face for every sensor
                c, nx, ny, theta = -c, -nx, -ny, theta + math.pi
            if c > lim:
                continue
            s = (wx * ex + wy * ey) * inv
            if s < 0.0:
                if wx * wx + wy * wy > lim2:
                    continue
            elif s > 1.0:
                dx, dy = wx - ex, wy - ey
                if dx * dx + dy * dy > lim2:
                    continue
            # In the robot's frame: a' = R(-h)(a - c), e' = R(-h) e, n' = R(-h) n.
            px, py = -wx * ch - wy * sh, wx * sh - wy * ch
            qx, qy = ex * ch + ey * sh, ey * ch - ex * sh
            nx, ny = nx * ch + ny * sh, ny * ch - nx * sh
            # The sensors whose cones can reach the segment's directions from the centre (a
            # point a sensor sees lies within its half angle of it, seen from the centre too),
            # looked up by the buckets of the two ends' directions, counter-clockwise.
            if c_sign:
                ba = int((atan2(py, px) % two_pi) * scale)
                bb = int((atan2(py + qy, px + qx) % two_pi) * scale)
            else:
                bb = int((atan2(py, px) % two_pi) * scale)
                ba = int((atan2(py + qy, px + qx) % two_pi) * scale)
            # (x % 2π can round up to 2π itself: wrap the bucket too)
            which = cover[(ba % _BUCKETS) * _BUCKETS + bb % _BUCKETS]
            thn = theta - heading  # the normal's direction in the robot's frame
            for i in which:
                ox, oy, dirs, phi = sensors[i]
                p = c - nx * ox - ny * oy
                nx_, ny_, th = nx, ny, thn
                if p < 0.0:  # this sensor is beyond the line (only when it crosses the body)
                    if one_sided:
                        continue
                    p, nx_, ny_, th = -p, -nx, -ny, thn + pi
                b = best[i]
                if p > reach or p >= b:
                    continue
                # The ray most square to the line meets it first; if it meets the segment
                # too, no other ray can meet the segment nearer.
                j = int(((th - phi + pi) % two_pi - pi + alpha) * inv_step + 0.5)
                bx, by = dirs[0 if j < 0 else last if j > last else j]  # noqa: FURB136
                bu = bx * nx_ + by * ny_
                if bu <= 1e-12:
                    continue
                t = p / bu
                if t > reach_tol or t >= b:
                    continue
                ax_, ay_ = px - ox, py - oy
                s = (t * bx - ax_) * qx + (t * by - ay_) * qy
                if -1e-9 <= s * inv <= 1.0 + 1e-9:  # a hair of tolerance for exact corners
                    best[i] = t
                    continue
                # Both ends beyond the same outermost ray: the segment is outside the cone.
                bx_, by_ = ax_ + qx, ay_ + qy
                rx, ry, lx, ly = edges[i]
                if (lx * ay_ - ly * ax_ > 1e-9 and lx * by_ - ly * bx_ > 1e-9) or (
                    rx * ay_ - ry * ax_ < -1e-9 and rx * by_ - ry * bx_ < -1e-9
                ):
                    continue
                for ux, uy in dirs:
                    un = ux * nx_ + uy * ny_
                    if un <= 1e-12:
                        continue
                    t = p / un
                    if t >= b:
                        continue
                    s = ((t * ux - ax_) * qx + (t * uy - ay_) * qy) * inv
                    if -1e-9 <= s <= 1.0 + 1e-9:
                        b = t
                best[i] = b
        for cx, cy, r in circles:
            wx, wy = cx - x, cy - y
            if math.sqrt(wx * wx + wy * wy) - r > self.body + reach:
                continue
            cx, cy = wx * ch + wy * sh, wy * ch - wx * sh
            for i, (ox, oy, dirs, *_) in enumerate(sensors):
                for ux, uy in dirs:
                    t = ray_circle(ox, oy, ux, uy, cx, cy, r)
                    best[i] = min(best[i], t)
        return best
