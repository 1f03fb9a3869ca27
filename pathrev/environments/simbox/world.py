"""The world a :class:`~pathrev.environments.simbox.SimBox` simulates, as frozen values.

A :class:`WorldSpec` is checked once when it is built: a bad one raises :class:`WorldError`
(a ``ValueError``) whose ``key`` names the offending field in the scenario's ``[world]``
table, so the scenario reader can name file and key.

>>> w = WorldSpec(arena=((0, 0), (500, 0), (500, 350), (0, 350)), home=(40, 310, 0))
>>> w.collision, w.motion.slip, w.sensors.rays
('stop', 0.115, 3)
>>> WorldSpec(arena=((0, 0), (500, 0), (500, 350), (0, 350)), home=(20, 310, 0))
Traceback (most recent call last):
pathrev.environments.simbox.world.WorldError: home: the robot's body (radius 35 mm) at (20, 310) overlaps a wall (nearest 20.0 mm away)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from pathrev.environments.robot import RADIUS_MM, RESPONSE_TABLE
from pathrev.environments.simbox import geometry

Collision = Literal["stop", "push", "slip"]
COLLISIONS: tuple[str, ...] = ("stop", "push", "slip")
SHAPES: tuple[str, ...] = ("circle", "box")

#: Default per-sensor baselines (readings with nothing in range), within the 20–150 of real
#: robots and below the table's 80 at 100 mm, so that the response stays monotonic.
DEFAULT_BASELINES: tuple[float, ...] = (52.0, 38.0, 61.0, 47.0, 33.0, 70.0, 44.0, 56.0)


class WorldError(ValueError):
    """A world that cannot be simulated; ``key`` names the field (``"home"``, ``"obstacles[1]"``)."""

    def __init__(self, key: str, message: str) -> None:
        self.key = key
        self.message = message
        super().__init__(f"{key}: {message}")


@dataclass(frozen=True)
class Movable:
    """An object the robot can push (§3.3.1 case 2): a circle (``radius``) or an axis-aligned
    box (``width`` × ``height``), centred at ``(x, y)`` at HOME."""

    shape: Literal["circle", "box"]
    x: float
    y: float
    radius: float = 0.0
    width: float = 0.0
    height: float = 0.0

    @property
    def bound(self) -> float:
        """Radius of a circle around the centre that holds the whole object."""
        if self.shape == "circle":
            return self.radius
        return math.hypot(self.width, self.height) / 2

    def polygon(self, x: float | None = None, y: float | None = None) -> geometry.Polygon:
        """The outline as a polygon (a box's four corners; a circle's 24-gon), at ``(x, y)``."""
        x = self.x if x is None else x
        y = self.y if y is None else y
        if self.shape == "box":
            w, h = self.width / 2, self.height / 2
            return ((x - w, y - h), (x + w, y - h), (x + w, y + h), (x - w, y + h))
        return tuple(
            (
                x + self.radius * math.cos(2 * math.pi * k / 24),
                y + self.radius * math.sin(2 * math.pi * k / 24),
            )
            for k in range(24)
        )


#: The travel model's defaults, calibrated so that a 200-pulse wheel move (16 mm, the thesis'
#: a5-a8) keeps the spread of the per-action model of earlier versions (σ = 3 % of the travel,
#: 0.48 mm a wheel): ``slip² · 16 + 2 · start_stop_mm² ≈ 0.48²``.
START_STOP_MM = 0.1
SLIP = 0.115


@dataclass(frozen=True)
class MotionModel:
    """How the wheels move the robot.

    The encoders report the command; the wheels' true travel differs from it (slip on the
    floor), so long sequences drift (docs/design.md F6). The error follows the travel, not
    the number of actions (UMBmark's split of odometry error into non-systematic and
    systematic parts):

    - ``slip`` (mm per √mm): each wheel's error is a random walk along its path, of σ
      ``slip · √d`` after ``d`` mm, so its variance grows with the distance travelled, and
      with the angle turned (a turn in place of θ rad runs each wheel 26.5 θ mm);
    - ``start_stop_mm``: σ of the error each start and each stop of a wheel adds (twice a
      move), what accelerating and braking slip;
    - ``turn_slip`` (rad per √rad, default 0): an extra random walk of the heading per radian
      the command turns (skidding on turns), beyond what the wheels' own slip gives;
    - ``wheel_ratio``: systematic, the right wheel's true diameter over the left's (UMBmark's
      E_d; 1: equal); their mean is the nominal one;
    - ``wheelbase_ratio``: systematic, the true wheelbase over the nominal 53 mm (E_b).

    A wheel's random error is gaussian, clipped at ±3σ. With the defaults (``slip`` 0.115,
    ``start_stop_mm`` 0.1) a 200-pulse wheel move has σ = 0.48 mm, the spread of the per-action
    model of earlier versions (3 % of 16 mm), while one 2400-pulse move ends about as spread
    as twelve of 200 pulses (``benchmarks/motion.py``).

    ``wheel_noise`` (``None`` by default) is that older per-action model: the relative σ of
    each wheel's travel per action. Given, it replaces the travel model (the other noise keys
    must then stay at their defaults), so older scenarios and recordings run as they did.

    ``slide_mm`` bounds the slide along a surface after a stall; ``substep_mm`` is the step of
    the search along a move that pushes an object.
    ``jam_travel`` is the largest fraction of a command the encoders make during a jam.

    ``wall_friction`` is the friction coefficient between the body and a wall: a move that
    touches a wall without its *commanded* travel pressing into it (a turn in place whose
    floor slip drifts the centre a fraction of a millimetre toward the wall) goes on rotating,
    and loses ``wall_friction`` × (the travel the wall held back) of rim travel to rubbing.
    0.3 is the textbook coefficient of plastic on wood or painted board (0.2–0.4); the body of
    a Khepera II is a smooth plastic-and-PCB disc. ``contact_slip`` is the share of the blocked
    remainder of a stalled move that the encoders still count (the wheels spin on the floor
    while the body stays; ``collision = "stop"`` only, ``"slip"`` counts all of it). 0.1 is
    the floor slip of the simulators in docs/khepera.md (travel × 0.9–1.1), and it keeps the
    position error of a stall large, as the thesis reports of its robot (§4.3: the encoder
    reward of RL and REW saw collisions, "wheel slippage is not an issue"). Neither is tuned
    to any result.

    >>> m = MotionModel()
    >>> round((m.slip**2 * 16 + 2 * m.start_stop_mm**2) ** 0.5, 3), m.wheel_noise
    (0.481, None)
    """

    wheel_noise: float | None = None
    slip: float = SLIP
    start_stop_mm: float = START_STOP_MM
    turn_slip: float = 0.0
    wheel_ratio: float = 1.0
    wheelbase_ratio: float = 1.0
    slide_mm: float = 1.0
    substep_mm: float = 1.0
    jam_travel: float = 0.05
    wall_friction: float = 0.3
    contact_slip: float = 0.1


#: The keys of the travel model, which the per-action ``wheel_noise`` replaces.
TRAVEL_KEYS: tuple[str, ...] = (
    "slip",
    "start_stop_mm",
    "turn_slip",
    "wheel_ratio",
    "wheelbase_ratio",
)


@dataclass(frozen=True)
class SensorModel:
    """How the 8 proximity sensors respond.

    Each sensor is a cone of ``rays`` rays over ``±half_angle_deg``; it sees the nearest
    surface along them, mapped through ``calibration`` (``(mm, reading)`` pairs, increasing
    mm, interpolated linearly; the K-Team table by default). Nearer than the first distance
    it saturates; beyond the last it falls to its ``baselines`` value. The reading is
    ``max(baseline, response) + N(0, noise²)``, rounded and clipped to 0..1023.
    """

    noise: float = 10.0
    baselines: tuple[float, ...] = DEFAULT_BASELINES
    half_angle_deg: float = 25.0
    rays: int = 3
    calibration: tuple[tuple[float, float], ...] = RESPONSE_TABLE

    @property
    def range_mm(self) -> float:
        """The farthest distance with a response: the calibration's last distance."""
        return float(self.calibration[-1][0])


@dataclass(frozen=True)
class WorldSpec:
    """A box world: the arena, its obstacles and movable objects, HOME, and the robot's models.

    ``arena`` is the boundary polygon (mm, the robot stays inside); ``obstacles`` are
    polygons inside it; ``home = (x, y, heading_deg)``. ``home_noise_mm`` is the radius of the
    disc the robot is placed in at HOME (uniform), ``home_heading_noise_deg`` the heading's
    (uniform ±). ``collision`` is what a contact does: ``stop`` (the wheels stall),
    ``push`` (movable objects slide along; walls stall), ``slip`` (the wheels turn fully, the
    robot does not follow). ``jams`` are ``(start, end)`` step ranges, end excluded, where the
    wheels stall; ``reboots`` the steps at which the robot reboots.
    """

    arena: geometry.Polygon
    home: tuple[float, float, float]
    obstacles: tuple[geometry.Polygon, ...] = ()
    movables: tuple[Movable, ...] = ()
    home_noise_mm: float = 1.5
    home_heading_noise_deg: float = 1.0
    collision: Collision = "stop"
    motion: MotionModel = field(default_factory=MotionModel)
    sensors: SensorModel = field(default_factory=SensorModel)
    jams: tuple[tuple[int, int], ...] = ()
    reboots: tuple[int, ...] = ()
    radius: float = RADIUS_MM

    def __post_init__(self) -> None:
        arena = _polygon("arena", self.arena)
        object.__setattr__(self, "arena", arena)
        object.__setattr__(
            self,
            "obstacles",
            tuple(_polygon(f"obstacles[{i}]", p) for i, p in enumerate(self.obstacles)),
        )
        object.__setattr__(self, "movables", tuple(self.movables))
        object.__setattr__(self, "home", tuple(float(v) for v in self.home))
        object.__setattr__(self, "jams", tuple((int(a), int(b)) for a, b in self.jams))
        object.__setattr__(self, "reboots", tuple(int(s) for s in self.reboots))
        _check(self)

    def segments(self) -> list[geometry.Segment]:
        """The static walls: the arena's edges and every obstacle's, each oriented with the
        free side on its left (the arena counter-clockwise, obstacles clockwise)."""
        out = geometry.polygon_segments(geometry.oriented(self.arena, counter_clockwise=True))
        for poly in self.obstacles:
            out += geometry.polygon_segments(geometry.oriented(poly, counter_clockwise=False))
        return out

    def clearance(self, x: float, y: float) -> float:
        """Distance from ``(x, y)`` to the nearest static wall, mm."""
        return min(geometry.segment_distance(s, x, y) for s in self.segments())

    def free(self, x: float, y: float, radius: float | None = None) -> bool:
        """Whether a body of ``radius`` (the robot's by default) fits at ``(x, y)``: inside the
        arena, outside every obstacle, touching no wall."""
        r = self.radius if radius is None else radius
        return (
            geometry.inside(self.arena, x, y)
            and not any(geometry.inside(p, x, y) for p in self.obstacles)
            and self.clearance(x, y) >= r
        )


def _polygon(key: str, points) -> geometry.Polygon:
    try:
        poly = tuple((float(p[0]), float(p[1])) for p in points)
        if any(len(p) != 2 for p in points):
            raise TypeError
    except (TypeError, ValueError, IndexError):
        raise WorldError(key, "expected a list of [x, y] points") from None
    if len(poly) > 1 and poly[0] == poly[-1]:
        poly = poly[:-1]  # closed explicitly: drop the repeated first point
    if len(poly) < 3:
        raise WorldError(key, f"a polygon needs at least 3 points, got {len(poly)}")
    if any(not (math.isfinite(x) and math.isfinite(y)) for x, y in poly):
        raise WorldError(key, "points must be finite")
    if not geometry.is_simple(poly):
        raise WorldError(key, "the polygon crosses itself")
    if any(poly[i] == poly[(i + 1) % len(poly)] for i in range(len(poly))):
        raise WorldError(key, "the polygon repeats a point")
    if geometry.polygon_area(poly) <= 0:
        raise WorldError(key, "the polygon has zero area (its points are on one line)")
    return poly


def _check(w: WorldSpec) -> None:
    if w.radius <= 0:
        raise WorldError("radius", f"must be > 0, got {w.radius:g}")
    if w.collision not in COLLISIONS:
        raise WorldError(
            "collision", f"unknown value {w.collision!r} (known: {', '.join(COLLISIONS)})"
        )
    for name in ("home_noise_mm", "home_heading_noise_deg"):
        if not getattr(w, name) >= 0:
            raise WorldError(name, f"must be >= 0, got {getattr(w, name)!r}")
    m = w.motion
    if m.wheel_noise is not None:
        if not m.wheel_noise >= 0:
            raise WorldError("motion.wheel_noise", f"must be >= 0, got {m.wheel_noise!r}")
        default = MotionModel()
        for name in TRAVEL_KEYS:
            if getattr(m, name) != getattr(default, name):
                raise WorldError(
                    "motion.wheel_noise",
                    f"the per-action model of older scenarios cannot be combined with "
                    f"motion.{name}; remove wheel_noise to use the travel model",
                )
    for name in ("wheel_ratio", "wheelbase_ratio"):
        if not getattr(m, name) > 0:
            raise WorldError(f"motion.{name}", f"must be > 0, got {getattr(m, name)!r}")
    for name, low in (
        ("slip", 0),
        ("start_stop_mm", 0),
        ("turn_slip", 0),
        ("slide_mm", 0),
        ("jam_travel", 0),
        ("wall_friction", 0),
        ("contact_slip", 0),
    ):
        if not getattr(m, name) >= low:
            raise WorldError(f"motion.{name}", f"must be >= {low}, got {getattr(m, name)!r}")
    if not m.substep_mm > 0:
        raise WorldError("motion.substep_mm", f"must be > 0, got {m.substep_mm!r}")
    for name in ("jam_travel", "contact_slip"):
        if getattr(m, name) > 1:
            raise WorldError(f"motion.{name}", f"must be <= 1, got {getattr(m, name)!r}")
    s = w.sensors
    if not s.noise >= 0:
        raise WorldError("sensors.noise", f"must be >= 0, got {s.noise!r}")
    if len(s.baselines) != 8 or any(not 0 <= b <= 1023 for b in s.baselines):
        raise WorldError("sensors.baselines", "expected 8 values within 0..1023")
    if not 0 <= s.half_angle_deg < 90:
        raise WorldError(
            "sensors.half_angle_deg", f"must be within 0..90 (excluded), got {s.half_angle_deg!r}"
        )
    if not (isinstance(s.rays, int) and s.rays >= 1):
        raise WorldError("sensors.rays", f"must be a whole number >= 1, got {s.rays!r}")
    cal = s.calibration
    if len(cal) < 2 or any(len(p) != 2 for p in cal):
        raise WorldError("sensors.calibration", "expected at least 2 [mm, reading] pairs")
    if any(not cal[i][0] < cal[i + 1][0] for i in range(len(cal) - 1)) or cal[0][0] < 0:
        raise WorldError("sensors.calibration", "distances must be >= 0 and increase")
    if any(not 0 <= v <= 1023 for _, v in cal):
        raise WorldError("sensors.calibration", "readings must be within 0..1023")
    for i, (a, b) in enumerate(w.jams):
        if not 0 <= a < b:
            raise WorldError(
                f"jams[{i}]", f"expected [start, end] with 0 <= start < end, got [{a}, {b}]"
            )
    for i, step in enumerate(w.reboots):
        if step < 0:
            raise WorldError(f"reboots[{i}]", f"must be >= 0, got {step}")
    for i, poly in enumerate(w.obstacles):
        if not all(geometry.inside(w.arena, x, y) or _on_boundary(w.arena, x, y) for x, y in poly):
            raise WorldError(f"obstacles[{i}]", "the obstacle reaches outside the arena")
    for i, obj in enumerate(w.movables):
        key = f"movables[{i}]"
        if obj.shape not in SHAPES:
            raise WorldError(
                f"{key}.shape", f"unknown value {obj.shape!r} (known: {', '.join(SHAPES)})"
            )
        sizes = ("radius",) if obj.shape == "circle" else ("width", "height")
        for name in sizes:
            if not getattr(obj, name) > 0:
                raise WorldError(f"{key}.{name}", f"must be > 0, got {getattr(obj, name)!r}")
        if not _object_free(w, obj):
            raise WorldError(
                key, f"the object at ({obj.x:g}, {obj.y:g}) is outside the arena or overlaps a wall"
            )
    x, y, _ = w.home
    if not geometry.inside(w.arena, x, y):
        raise WorldError("home", f"({x:g}, {y:g}) is outside the arena")
    for i, poly in enumerate(w.obstacles):
        if geometry.inside(poly, x, y):
            raise WorldError("home", f"({x:g}, {y:g}) is inside obstacles[{i}]")
    clear = w.clearance(x, y)
    if clear < w.radius:
        raise WorldError(
            "home",
            f"the robot's body (radius {w.radius:g} mm) at ({x:g}, {y:g}) overlaps a wall "
            f"(nearest {clear:.1f} mm away)",
        )
    for i, obj in enumerate(w.movables):
        if _overlaps_robot(obj, obj.x, obj.y, x, y, w.radius):
            raise WorldError("home", f"the robot at HOME overlaps movables[{i}]")


def _on_boundary(poly: geometry.Polygon, x: float, y: float) -> bool:
    return any(geometry.segment_distance(s, x, y) < 1e-9 for s in geometry.polygon_segments(poly))


def _object_free(w: WorldSpec, obj: Movable) -> bool:
    if not geometry.inside(w.arena, obj.x, obj.y):
        return False
    if any(geometry.inside(p, obj.x, obj.y) for p in w.obstacles):
        return False
    if obj.shape == "circle":
        return w.clearance(obj.x, obj.y) >= obj.radius
    hw, hh = obj.width / 2, obj.height / 2
    return not any(
        geometry.segment_hits_box(s, obj.x - hw, obj.y - hh, obj.x + hw, obj.y + hh)
        for s in w.segments()
    )


def _overlaps_robot(obj: Movable, ox: float, oy: float, x: float, y: float, radius: float) -> bool:
    if obj.shape == "circle":
        return math.hypot(ox - x, oy - y) < radius + obj.radius
    hw, hh = obj.width / 2, obj.height / 2
    qx = min(max(x, ox - hw), ox + hw)
    qy = min(max(y, oy - hh), oy + hh)
    return math.hypot(x - qx, y - qy) < radius
