"""The simulated Khepera II in a box: :class:`SimBox`.

The robot is a disc on two wheels (the numbers of :mod:`pathrev.environments.robot`). A move
turns the wheels in proportion, so the centre follows an arc; the body collides with the
walls (arena and obstacles) and with movable objects. Ground truth and odometry are kept
apart: odometry integrates the *encoders*, which report the commanded travel unless the
wheels stalled, while the true travel of each wheel is the command plus an error that grows
with the distance travelled (slip on the floor, a random walk along each wheel's path; plus
a little at each start and stop, and optionally a systematic error of the wheels' diameters
or the wheelbase: :class:`~pathrev.environments.simbox.world.MotionModel`), so long
sequences drift (docs/design.md F6).

A move is followed as chords of its arc, each swept in closed form against the walls and
objects near the robot (a grid of the walls tells which are near, so a move in open space
costs one look-up). On contact the world's collision model decides: ``stop`` (the wheels
stall, the encoders report the travel made and ``contact_slip`` of the rest, a slide of at
most ``slide_mm`` along the surface), ``slip`` (the encoders report the whole command, the
body stays at the contact) or ``push`` (a movable object slides along, searched in
sub-steps). A move whose *commanded* travel does not press into the surface it touches — a
turn in place, whose floor slip drifts the centre toward a wall — is not blocked: the body
stays at the contact and goes on rotating, rubbing, and loses ``wall_friction`` × (the
travel held back) of rim travel; it completes (``collided`` false, ``info["rubbed"]`` true).
A round robot turning in place against a wall rotates; only the sign of the noise decided
otherwise, which no predictor could learn. The sensors cast the
rays of their cones at the walls near the robot, culled by a second grid and by the
directions each sensor can see; in open space a reading costs nothing but its noise.

>>> from pathrev.theory.actions import action
>>> box = SimBox(WorldSpec(arena=((0, 0), (500, 0), (500, 350), (0, 350)), home=(250, 175, 0)), seed=1)
>>> out = box.act(action("a5"))
>>> out.collided, out.achieved, round(out.pose.x, 2)
(False, (200, 200), 16.0)
>>> len(box.read().proximity), box.steps
(8, 1)

Decisions where the thesis and docs/khepera.md are silent:

- Odometry is in the HOME frame: :meth:`SimBox.home` zeroes it to ``Pose(0, 0, 0)``, x
  forward along HOME's heading, as a driver counting encoder pulses from HOME would. The
  true pose is in the world's frame (mm, the scenario's coordinates).
- ``collided`` is the "real result" of thesis §4: true when the body touched a wall or an
  object during the move, *and* during a jam (the wheels stall; on a Khepera that is the
  same motion-controller position error a collision causes, which is why REW and REW2 saw
  jams as failures, §5.1.2). ``info["jammed"]`` tells the two apart.
- A reboot happens as the action starts: the move is lost (the robot stays, the encoders
  report 0), odometry and counters restart at zero, ``info["rebooted"]`` is true.
- Each action's random numbers and those of the readings that follow it come from
  ``(seed, step)`` (and the count of readings since the action): a hash of ``(seed, step)``
  places them in one fixed table of standard normals. A run re-driven with the same calls
  is identical, and no generator is built per call.
"""

from __future__ import annotations

import math
import random
from functools import lru_cache

import numpy as np

from pathrev.environments.base import Environment, Outcome, Pose
from pathrev.environments.khepera.timing import KHEPERA_TIMING
from pathrev.environments.robot import Reading, kinematics
from pathrev.environments.robot import MM_PER_PULSE, PROXIMITY_MAX, WHEEL_BASE_MM
from pathrev.environments.simbox import geometry
from pathrev.environments.simbox.sensors import Response, SensorArray, cone
from pathrev.environments.simbox.world import Movable, WorldSpec
from pathrev.theory.actions import Action

_MASK64 = (1 << 64) - 1
_TABLE_BITS = 16
_TABLE_MASK = (1 << _TABLE_BITS) - 1
#: Bisection steps that locate a contact within a sub-step (1 mm / 2**12 ≈ 0.25 µm).
_BISECT = 12
#: Penetration tolerance, mm: a body closer than ``radius - _EPS`` to a surface touches it.
_EPS = 1e-6
#: Moves up to this long (mm) consult the motion grid's short lists of walls.
_MOVE_REACH = 30.0
#: How far short of a contact a swept move stops, mm.
_BACKOFF = 1e-6
#: The largest turn of one chord of an arc, radians (a sagitta of 0.15 mm on a 24 mm step).
_CHORD_TURN = 0.05
INF = math.inf
_PI = math.pi
_TWO_PI = 2 * math.pi


@lru_cache(maxsize=1)
def _normals() -> tuple[float, ...]:
    """A fixed table of standard normal numbers, shared by every simulator."""
    return tuple(
        np.random.default_rng(20_090_601).standard_normal((1 << _TABLE_BITS) + 16).tolist()
    )


@lru_cache(maxsize=16)
def _indices(segments, radius: float, sensor_range: float, arena) -> tuple:
    """The sensing and motion grids of a world's walls, built once per world (they are
    immutable and cost tens of milliseconds)."""
    cell = max(10.0, math.sqrt(geometry.polygon_area(arena) / 4000.0))
    sense = geometry.StaticIndex(segments, reach=radius + sensor_range, cell=cell, behind=radius)
    move = geometry.StaticIndex(segments, reach=radius + _MOVE_REACH, cell=cell)
    return sense, move


@lru_cache(maxsize=16)
def _sensor_array(half_angle_deg: float, rays: int, radius: float, reach: float) -> SensorArray:
    """The sensors' cones and culling tables, built once per sensor model (immutable)."""
    return SensorArray(cone(half_angle_deg, rays), radius, reach, half_angle_deg)


def _mix(seed: int, step: int, salt: int) -> int:
    """A 64-bit hash of ``(seed, step, salt)`` (splitmix64 finaliser)."""
    z = (
        seed * 0x9E3779B97F4A7C15
        + step * 0xD1B54A32D192ED03
        + salt * 0x8CB92BA72F3D8DD7
        + 0x632BE59BD9B4E019
    ) & _MASK64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK64
    return z ^ (z >> 31)


class SimBox(Environment):
    """A simulated Khepera II in the box of ``world``; see the module's notes.

    ``steps`` counts :meth:`act` calls over the simulator's life (HOME does not reset it):
    the jams and reboots of the world are scheduled on it.
    """

    name = "simbox"
    #: A simulated Khepera II: the Khepera's motion model and robot time.
    motion = kinematics()
    timing = KHEPERA_TIMING

    def __init__(self, world: WorldSpec, seed: int = 0) -> None:
        if not isinstance(world, WorldSpec):
            raise TypeError(f"world must be a WorldSpec, got {type(world).__name__}")
        self.world = world
        self.seed = int(seed)
        self._radius = float(world.radius)
        self._segments = tuple(world.segments())
        s = world.sensors
        self._range = s.range_mm
        # Two grids over the walls: what the sensors can see from a cell, and what a move of
        # up to _MOVE_REACH mm can touch (longer moves look at every wall).
        self._sense_index, self._index = _indices(
            self._segments, self._radius, self._range, world.arena
        )
        self._sensors = _sensor_array(s.half_angle_deg, s.rays, self._radius, self._range)
        self._response = Response(s.calibration)
        self._baselines = tuple(float(b) for b in s.baselines)
        self._noise = float(s.noise)
        m = world.motion
        self._motion = m
        self._legacy = m.wheel_noise is not None
        self._slip2 = m.slip * m.slip
        self._start_stop2 = 2.0 * m.start_stop_mm * m.start_stop_mm
        self._turn_slip = float(m.turn_slip)
        r = float(m.wheel_ratio)
        self._diameter = (2.0 / (1.0 + r), 2.0 * r / (1.0 + r))
        self._base_ratio = float(m.wheelbase_ratio)
        self._sigma: dict[int, float] = {}  # pulses -> the wheel error's signed σ, mm
        self._slide = float(m.slide_mm)
        self._substep = float(m.substep_mm)
        self._jam_travel = float(m.jam_travel)
        self._friction = float(m.wall_friction)
        self._contact_slip = float(m.contact_slip) if world.collision != "slip" else 1.0
        self._rubbed = False
        self._collision = world.collision
        self._jams = world.jams
        self._reboots = frozenset(world.reboots)
        self._table = _normals()
        self._objects: tuple[Movable, ...] = world.movables
        self._steps = 0
        self._reads = 0
        self._base = _mix(self.seed, 0, 0) & _TABLE_MASK
        self._homes = 0
        self.home()

    # ----------------------------------------------------------------- construction helpers
    @classmethod
    def from_scenario(cls, scenario, seed: int = 0) -> SimBox:
        """The simulator of a loaded :class:`~pathrev.scenarios.Scenario`'s ``[world]``."""
        return cls(scenario.world, seed=seed)

    # ----------------------------------------------------------------------------- state
    @property
    def steps(self) -> int:
        """How many :meth:`act` calls so far."""
        return self._steps

    @property
    def true_pose(self) -> Pose:
        """The ground-truth pose in the world's frame (heading in radians)."""
        return Pose(self._x, self._y, self._h)

    @property
    def objects(self) -> tuple[tuple[float, float], ...]:
        """The movable objects' current centres, in the order of ``world.movables``."""
        return tuple((p[0], p[1]) for p in self._obj_pos)

    def odometry(self) -> Pose:
        """The encoders' pose since HOME (or the last reboot), in the HOME frame."""
        return Pose(self._ox, self._oy, self._oh)

    # ------------------------------------------------------------------------------ home
    def home(self) -> None:
        """Reset to HOME with the world's placement noise; objects back; odometry zeroed."""
        hx, hy, hdeg = self.world.home
        rng = random.Random(_mix(self.seed, self._homes, -1))
        self._homes += 1
        self._obj_pos = [[o.x, o.y] for o in self._objects]
        self._refresh_objects()
        r_noise, h_noise = self.world.home_noise_mm, math.radians(self.world.home_heading_noise_deg)
        x, y = hx, hy
        for _ in range(20):
            rho = r_noise * math.sqrt(rng.random())
            ang = rng.uniform(-math.pi, math.pi)
            x, y = hx + rho * math.cos(ang), hy + rho * math.sin(ang)
            if self._touching(x, y, self._segments) is None:
                break
        else:
            x, y = hx, hy
        self._x, self._y = x, y
        self._h = geometry.wrap(math.radians(hdeg) + rng.uniform(-h_noise, h_noise))
        self._ox = self._oy = self._oh = 0.0
        # Readings keep counting since the last action, so a reading after HOME never
        # repeats the noise of one before it.

    # ------------------------------------------------------------------------------ read
    def read(self) -> Reading:
        """The 8 proximity readings at the true pose (ints 0..1023, higher = nearer)."""
        x, y = self._x, self._y
        clear, segs = self._sense_index.lookup(x, y)
        base = (self._base + 2 + 8 * self._reads) & _TABLE_MASK
        self._reads += 1
        noise = self._noise
        z = self._table[base : base + 8]
        if self._obj_segs:
            segs = segs + self._obj_segs
        if clear - self._radius > self._range and not self._obj_circles and not self._obj_segs:
            # Nothing within reach of any sensor: the baselines, rounded half up (> -1.5).
            out = [int(b + noise * zi + 0.5) for b, zi in zip(self._baselines, z)]
        else:
            dist = self._sensors.distances(x, y, self._h, segs, self._obj_circles, True)
            rng_ = self._range + 1e-9
            resp = self._response
            lut_a, lut_b, linear = resp.lut_a, resp.lut_b, resp.linear
            out = []
            for d, b, zi in zip(dist, self._baselines, z):
                if d <= rng_:
                    if linear:  # the response inlined: one bin of a per-millimetre table
                        i = int(d)
                        r = lut_a[i] + lut_b[i] * (d - i)
                    else:
                        r = resp(d)
                    b = r if r > b else b  # noqa: FURB136 -- no call on the hot path
                out.append(int(b + noise * zi + 0.5))
        if min(out) < 0 or max(out) > PROXIMITY_MAX:
            out = [0 if v < 0 else PROXIMITY_MAX if v > PROXIMITY_MAX else v for v in out]  # noqa: FURB136
        return Reading(tuple(out))

    # ------------------------------------------------------------------------------- act
    def act(self, action: Action) -> Outcome:
        """Execute ``action`` (any relative wheel move, in pulses) and report what happened."""
        cl, cr = int(action.left), int(action.right)
        step = self._steps
        self._steps = step + 1
        self._reads = 0
        jammed = bool(self._jams) and any(a <= step < b for a, b in self._jams)
        rebooted = step in self._reboots
        contact = None
        collided = False
        self._rubbed = False
        idx = self._base
        self._base = _mix(self.seed, step + 1, 0) & _TABLE_MASK
        table = self._table
        if rebooted:
            al = ar = 0
            self._ox = self._oy = self._oh = 0.0
        elif jammed:
            f = min(abs(table[idx]) / 3.0, 1.0) * self._jam_travel
            al, ar = round(cl * f), round(cr * f)
            collided = True
        else:
            dl, dr = self._true_travel(cl, cr, table[idx], table[idx + 1], table[idx + 2])
            frac, contact, full = self._move(dl, dr, (cl + cr) * (MM_PER_PULSE / 2))
            if contact is None or full:
                al, ar = cl, cr
            else:  # the wheels stall, spinning on the floor for contact_slip of the rest
                frac += self._contact_slip * (1.0 - frac)
                al, ar = round(cl * frac), round(cr * frac)
            collided = contact is not None
        if al or ar:
            ox, oy, oh = geometry.arc(
                self._ox, self._oy, self._oh, al * MM_PER_PULSE, ar * MM_PER_PULSE, WHEEL_BASE_MM
            )
            self._ox, self._oy, self._oh = ox, oy, (oh + _PI) % _TWO_PI - _PI
        self._h = (self._h + _PI) % _TWO_PI - _PI
        return Outcome(  # action, commanded, achieved, collided, pose, true_pose, info
            action,
            (cl, cr),
            (al, ar),
            collided,
            Pose(self._ox, self._oy, self._oh),
            Pose(self._x, self._y, self._h),
            {
                "jammed": jammed and not rebooted,
                "rebooted": rebooted,
                "contact": contact,
                "rubbed": self._rubbed,
            },
        )

    def _true_travel(
        self, cl: int, cr: int, zl: float, zr: float, zt: float
    ) -> tuple[float, float]:
        """The wheels' true travel (mm) for a command of ``cl``, ``cr`` pulses, given standard
        normals ``zl``, ``zr`` (each wheel) and ``zt`` (the turn), each clipped at ±3σ.

        The travel model (see :class:`~pathrev.environments.simbox.world.MotionModel`): each
        wheel's error is a random walk along its path, ``N(0, slip² |d| + 2 start_stop²)``;
        the turn gains ``N(0, turn_slip² |θ|)``; the wheels' diameters and the wheelbase may be
        off (systematic). The legacy model scales each wheel by ``1 + wheel_noise z``.
        """
        if not -3.0 <= zl <= 3.0:  # clipped at ±3σ
            zl = 3.0 if zl > 0.0 else -3.0
        if not -3.0 <= zr <= 3.0:
            zr = 3.0 if zr > 0.0 else -3.0
        left, right = cl * MM_PER_PULSE, cr * MM_PER_PULSE
        if self._legacy:
            sigma = self._motion.wheel_noise
            return left * (1 + sigma * zl), right * (1 + sigma * zr)
        kl, kr = self._diameter
        sigma = self._sigma
        sl = sigma.get(cl)
        if sl is None:
            sl = sigma[cl] = self._wheel_sigma(left)
        sr = sigma.get(cr)
        if sr is None:
            sr = sigma[cr] = self._wheel_sigma(right)
        dl = left * kl + zl * sl
        dr = right * kr + zr * sr
        turn = (dr - dl) / self._base_ratio
        if self._turn_slip and left != right:
            if not -3.0 <= zt <= 3.0:
                zt = 3.0 if zt > 0.0 else -3.0
            theta = abs(right - left) / WHEEL_BASE_MM
            turn += zt * self._turn_slip * math.sqrt(theta) * WHEEL_BASE_MM
        if turn == dr - dl:
            return dl, dr
        ds = (dl + dr) / 2
        return ds - turn / 2, ds + turn / 2

    def _wheel_sigma(self, travel: float) -> float:
        """The σ of a wheel's error for ``travel`` mm, signed as the travel (0 for none): a
        draw ``z`` then lengthens a move either way, as the per-action model did, so that a
        200-pulse move sees the same numbers as under it."""
        if not travel:
            return 0.0
        return math.copysign(math.sqrt(self._slip2 * abs(travel) + self._start_stop2), travel)

    def close(self) -> None:
        """Nothing to release."""

    def roll(self, left: float, right: float) -> tuple[tuple[float, float], bool]:
        """Turn the wheels by ``left``, ``right`` pulses now, outside any action.

        For a speed-mode Khepera (the virtual one advances the wheels as time passes): the
        body moves and collides as in :meth:`act`, but no action is counted, so the world's
        jams, reboots and wheel noise (drawn per action) do not apply. Returns the travel
        the encoders saw and whether the wheels stalled on a contact (under the ``slip``
        collision model, and while pushing an object along, they turn on).
        """
        frac, contact, full = self._move(left * MM_PER_PULSE, right * MM_PER_PULSE)
        al, ar = (left, right) if contact is None or full else (left * frac, right * frac)
        if al or ar:
            ox, oy, oh = geometry.arc(
                self._ox, self._oy, self._oh, al * MM_PER_PULSE, ar * MM_PER_PULSE, WHEEL_BASE_MM
            )
            self._ox, self._oy, self._oh = ox, oy, (oh + _PI) % _TWO_PI - _PI
        self._h = (self._h + _PI) % _TWO_PI - _PI
        return (al, ar), contact is not None and not full

    # --------------------------------------------------------------------------- physics
    def _refresh_objects(self) -> None:
        circles, segs = [], []
        for obj, (x, y) in zip(self._objects, self._obj_pos, strict=True):
            if obj.shape == "circle":
                circles.append((x, y, obj.radius))
            else:
                segs.extend(
                    geometry.polygon_segments(
                        geometry.oriented(obj.polygon(x, y), counter_clockwise=False)
                    )
                )
        self._obj_circles = tuple(circles)
        self._obj_segs = tuple(segs)

    def _touching(self, x: float, y: float, segs, objects=None):
        """What the body at ``(x, y)`` penetrates: ``("wall", seg)``, ``("object", i)`` or ``None``."""
        lim = self._radius - _EPS
        lim2 = lim * lim
        for seg in segs:
            ax, ay, ex, ey, inv, _, _, _, _ = seg
            wx, wy = x - ax, y - ay
            s = (wx * ex + wy * ey) * inv
            s = 0.0 if s < 0.0 else min(s, 1.0)
            dx, dy = wx - s * ex, wy - s * ey
            if dx * dx + dy * dy < lim2:
                return ("wall", seg)
        for i in range(len(self._objects)) if objects is None else objects:
            if self._overlap(i, x, y) > 0.0:
                return ("object", i)
        return None

    def _overlap(self, i: int, x: float, y: float) -> float:
        """How deep the body at ``(x, y)`` is in object ``i`` (mm, > 0 when touching)."""
        obj = self._objects[i]
        ox, oy = self._obj_pos[i]
        if obj.shape == "circle":
            return self._radius + obj.radius - math.hypot(ox - x, oy - y) - _EPS
        hw, hh = obj.width / 2, obj.height / 2
        qx = min(max(x, ox - hw), ox + hw)
        qy = min(max(y, oy - hh), oy + hh)
        return self._radius - math.hypot(x - qx, y - qy) - _EPS

    def _push(self, i: int, x: float, y: float) -> bool:
        """Slide object ``i`` out of the body at ``(x, y)``; ``False`` (and no move) when a wall
        or another object is in its way."""
        obj = self._objects[i]
        ox, oy = self._obj_pos[i]
        if obj.shape == "circle":
            dx, dy = ox - x, oy - y
        else:
            hw, hh = obj.width / 2, obj.height / 2
            dx = min(max(x, ox - hw), ox + hw) - x
            dy = min(max(y, oy - hh), oy + hh) - y
            dx, dy = (ox - x, oy - y) if dx == dy == 0.0 else (dx, dy)
        n = math.hypot(dx, dy)
        if n == 0.0:
            return False
        depth = self._overlap(i, x, y) + 2 * _EPS
        nx, ny = ox + dx / n * depth, oy + dy / n * depth
        if obj.shape == "circle":
            if any(geometry.segment_distance(s, nx, ny) < obj.radius for s in self._segments):
                return False
        else:
            box = (nx - obj.width / 2, ny - obj.height / 2, nx + obj.width / 2, ny + obj.height / 2)
            if any(geometry.segment_hits_box(s, *box) for s in self._segments):
                return False
        for j, other in enumerate(self._objects):
            if j != i and _objects_overlap(obj, nx, ny, other, *self._obj_pos[j]):
                return False
        self._obj_pos[i] = [nx, ny]
        return True

    def _move(
        self, dl: float, dr: float, command: float | None = None
    ) -> tuple[float, str | None, bool]:
        """Move the true pose by wheel travel ``dl``, ``dr`` (mm) with collisions.

        ``command`` is the commanded centre travel (mm, the move without its floor slip;
        ``(dl + dr) / 2`` when not given): whether a contact blocks the move (see
        :meth:`_contact`). Returns ``(fraction travelled, contact, encoders full)``. The arc is followed as
        chords turning at most :data:`_CHORD_TURN` each (the arc's own end pose is exact, the
        path within a fraction of a millimetre of the arc's), and each chord is swept exactly
        against the nearby walls and objects: the first contact is found in closed form, not
        searched. Pushing objects goes through :meth:`_move_substeps`.
        """
        x, y, h = self._x, self._y, self._h
        ds = (dl + dr) / 2
        dth = (dr - dl) / WHEEL_BASE_MM
        reach = abs(ds)
        if reach == 0.0:  # a disc turning in place touches nothing new
            self._h = h + dth
            return 1.0, None, True
        radius = self._radius
        clear, segs = self._index.lookup(x, y)
        objs = (
            [
                i
                for i, o in enumerate(self._objects)
                if math.hypot(self._obj_pos[i][0] - x, self._obj_pos[i][1] - y) - o.bound - radius
                <= reach + 1.0
            ]
            if self._objects
            else []
        )
        if clear - radius > reach + 1e-6 and not objs:
            self._x, self._y, self._h = geometry.arc(x, y, h, dl, dr, WHEEL_BASE_MM)
            return 1.0, None, True
        if objs and self._collision == "push":
            return self._move_substeps(dl, dr, command)
        if reach > _MOVE_REACH:
            lim = radius + reach + 1e-3
            segs = self._segments
            walls = [sg for sg in segs if geometry.segment_distance(sg, x, y) <= lim]
        else:
            walls = segs
        things = []  # movable objects: (index, segment or (x, y, radius + body))
        for i in objs:
            obj = self._objects[i]
            ox, oy = self._obj_pos[i]
            if obj.shape == "circle":
                things.append((i, (ox, oy, radius + obj.radius)))
            else:
                things.extend((i, sg) for sg in geometry.polygon_segments(obj.polygon(ox, oy)))
        end = geometry.arc(x, y, h, dl, dr, WHEEL_BASE_MM)
        k = 1 if -_CHORD_TURN <= dth <= _CHORD_TURN else math.ceil(abs(dth) / _CHORD_TURN)
        px, py = x, y
        sweep_segment, sweep_circle = geometry.sweep_segment, geometry.sweep_circle
        for j in range(k):
            qx, qy, _ = (
                end
                if j == k - 1
                else geometry.arc(x, y, h, dl * (j + 1) / k, dr * (j + 1) / k, WHEEL_BASE_MM)
            )
            vx, vy = qx - px, qy - py
            tmin, hit = INF, None
            for sg in walls:
                t = sweep_segment(px, py, vx, vy, sg, radius)
                if t < tmin:
                    tmin, hit = t, ("wall", sg)
            for i, shape in things:
                if len(shape) == 3:
                    t = sweep_circle(px, py, vx, vy, *shape)
                else:
                    t = sweep_segment(px, py, vx, vy, shape, radius)
                if t < tmin:
                    tmin, hit = t, ("object", i)
            if tmin <= 1.0:
                length = math.hypot(vx, vy)
                tc = max(0.0, tmin - _BACKOFF / length) if length > 0.0 else 0.0
                frac = (j + tc) / k
                cx, cy, ch = px + tc * vx, py + tc * vy, h + frac * dth
                return self._contact(cx, cy, ch, frac, dl, dr, command, hit, segs, objs)
            px, py = qx, qy
        self._x, self._y, self._h = end
        return 1.0, None, True

    def _move_substeps(
        self, dl: float, dr: float, command: float | None = None
    ) -> tuple[float, str | None, bool]:
        """:meth:`_move` by sub-steps of ``substep_mm`` along the exact arc, a contact located by
        bisection; objects in the way are pushed out of the body at each sub-step (``push``).

        The reference the swept :meth:`_move` is tested against, and the way pushes are done.
        """
        x, y, h = self._x, self._y, self._h
        ds = (dl + dr) / 2
        dth = (dr - dl) / WHEEL_BASE_MM
        reach = abs(ds)
        if reach == 0.0:  # a disc turning in place touches nothing new
            self._h = h + dth
            return 1.0, None, True
        radius = self._radius
        clear, segs = self._index.lookup(x, y)
        objs = [
            i
            for i, o in enumerate(self._objects)
            if math.hypot(self._obj_pos[i][0] - x, self._obj_pos[i][1] - y) - o.bound - radius
            <= reach + 1.0
        ]
        if clear - radius > reach + 1e-6 and not objs:
            self._x, self._y, self._h = geometry.arc(x, y, h, dl, dr, WHEEL_BASE_MM)
            return 1.0, None, True
        if reach + radius > self._index.reach:
            segs = self._segments
        cos_h, sin_h = math.cos(h), math.sin(h)
        straight = -1e-12 < dth < 1e-12
        rad = 0.0 if straight else ds / dth

        def pose(t: float) -> tuple[float, float, float]:
            if straight:
                return x + t * ds * cos_h, y + t * ds * sin_h, h
            h1 = h + t * dth
            return x + rad * (math.sin(h1) - sin_h), y - rad * (math.cos(h1) - cos_h), h1

        n = max(1, math.ceil(reach / self._substep))
        push = self._collision == "push"
        pushed = False
        prev = 0.0
        for k in range(1, n + 1):
            t = k / n
            px, py, _ = pose(t)
            hit = self._touching(px, py, segs, objs)
            if hit is not None and hit[0] == "object" and push:
                ok = True
                for i in objs:
                    if self._overlap(i, px, py) > 0.0:
                        ok = self._push(i, px, py) and ok
                if ok:
                    self._refresh_objects()
                    pushed = True
                    hit = self._touching(px, py, segs, objs)
                    if hit is None:
                        prev = t
                        continue
                if hit is not None and hit[0] == "object":
                    self._refresh_objects()
                    return self._contact(*pose(prev), prev, dl, dr, command, hit, segs, objs)
            if hit is None:
                prev = t
                continue
            lo, hi = prev, t
            for _ in range(_BISECT):
                mid = (lo + hi) / 2
                if self._touching(*pose(mid)[:2], segs, objs) is None:
                    lo = mid
                else:
                    hi = mid
            px, py, ph = pose(lo)
            hit = self._touching(*pose(hi)[:2], segs, objs) or hit
            return self._contact(px, py, ph, lo, dl, dr, command, hit, segs, objs)
        self._x, self._y, self._h = pose(1.0)
        return 1.0, ("object" if pushed else None), True

    def _normal(self, hit, x: float, y: float) -> tuple[float, float]:
        """The unit normal of the touched surface, toward the body's centre ``(x, y)``."""
        if hit[0] == "wall":
            _, nx, ny = geometry.segment_normal(hit[1], x, y)
            return nx, ny
        ox, oy = self._obj_pos[hit[1]]
        d = math.hypot(x - ox, y - oy) or 1.0
        return (x - ox) / d, (y - oy) / d

    def _contact(self, x, y, heading, frac, dl, dr, command, hit, segs, objs):
        """End a move that touched ``hit`` at fraction ``frac``, the body at ``(x, y, heading)``.

        Blocked when the commanded centre travel presses into the surface: the wheels stall
        and the body slides a little (:meth:`_slide_along`); the result of :meth:`_move`.
        Otherwise (a turn in place, its floor slip drifting toward the wall) the body stays
        at the contact and turns the rest of the move's rotation but for the rim travel that
        friction with the surface takes: ``wall_friction`` × the travel the surface held back.
        A disc turning about its centre touches nothing new, so the move completes.
        """
        ds = (dl + dr) / 2
        rest = 1.0 - frac
        nx, ny = self._normal(hit, x, y)
        into = math.cos(heading) * nx + math.sin(heading) * ny  # < 0: moving forward presses
        cmd = ds if command is None else command
        if cmd * into < -1e-9:
            x, y = self._slide_along(x, y, heading, ds, rest * abs(ds), hit, segs, objs)
            self._x, self._y, self._h = x, y, heading
            return frac, hit[0], self._collision == "slip"
        turn = rest * (dr - dl) / WHEEL_BASE_MM
        rim = abs(turn) * self._radius
        held = max(0.0, -rest * ds * into)
        kept = max(0.0, 1.0 - self._friction * held / rim) if rim > 0.0 else 0.0
        self._x, self._y, self._h = x, y, heading + turn * kept
        self._rubbed = True
        return 1.0, None, True

    def _slide_along(self, x, y, heading, ds, remaining, hit, segs, objs) -> tuple[float, float]:
        """The small slide along the touched surface after a stall (docs/khepera.md)."""
        if self._slide <= 0.0 or remaining <= 0.0:
            return x, y
        nx, ny = self._normal(hit, x, y)
        sign = 1.0 if ds > 0 else -1.0
        ux, uy = sign * math.cos(heading), sign * math.sin(heading)
        tx, ty = -ny, nx
        along = (ux * tx + uy * ty) * remaining
        along = max(-self._slide, min(self._slide, along))
        sx, sy = x + along * tx, y + along * ty
        if self._touching(sx, sy, segs, objs) is None:
            return sx, sy
        return x, y


def _objects_overlap(a: Movable, ax: float, ay: float, b: Movable, bx: float, by: float) -> bool:
    """Whether two movable objects overlap (boxes and circles; a box as its bounding box)."""
    if a.shape == "circle" and b.shape == "circle":
        return math.hypot(ax - bx, ay - by) < a.radius + b.radius
    if a.shape == "box" and b.shape == "box":
        return abs(ax - bx) < (a.width + b.width) / 2 and abs(ay - by) < (a.height + b.height) / 2
    c, cx, cy, box, bx_, by_ = (
        (a, ax, ay, b, bx, by) if a.shape == "circle" else (b, bx, by, a, ax, ay)
    )
    qx = min(max(cx, bx_ - box.width / 2), bx_ + box.width / 2)
    qy = min(max(cy, by_ - box.height / 2), by_ + box.height / 2)
    return math.hypot(cx - qx, cy - qy) < c.radius
