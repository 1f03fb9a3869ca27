"""The ``[world]`` table of a scenario: the box, HOME, the robot's models, faults.

``parse(table)`` reads it into a :class:`~pathrev.environments.simbox.world.WorldSpec`;
every error names the file and the key. The format is documented in ``scenarios/README.md``.

>>> from pathrev.scenarios import loads
>>> w = loads('''
... [world]
... arena = [[0, 0], [500, 0], [500, 350], [0, 350]]
... home = [40, 310, 0]
... jams = [[1300, 1600]]
... [world.sensors]
... noise = 0
... ''').world
>>> w.jams, w.sensors.noise, w.collision
(((1300, 1600),), 0.0, 'stop')
>>> loads('[world]\\narena = [[0, 0], [500, 0], [500, 350], [0, 350]]\\nhome = [10, 10, 0]', "box.toml")
Traceback (most recent call last):
pathrev.errors.ScenarioError: box.toml: key 'world.home': the robot's body (radius 35 mm) at (10, 10) overlaps a wall (nearest 10.0 mm away)
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

from pathrev.environments.simbox.world import (
    COLLISIONS,
    SHAPES,
    TRAVEL_KEYS,
    MotionModel,
    Movable,
    SensorModel,
    WorldError,
    WorldSpec,
)
from pathrev.errors import ScenarioError
from pathrev.scenarios._table import Table, _as_number

_MOTION = MotionModel()
_SENSORS = SensorModel()
_WORLD_DEFAULTS = WorldSpec(arena=((0, 0), (500, 0), (500, 350), (0, 350)), home=(250, 175, 0))


def _points(table: Table, name: str, value: Any) -> list[tuple[float, float]]:
    """A polygon: a list of ``[x, y]`` points (closed implicitly or by repeating the first)."""
    if not isinstance(value, list):
        raise table.error(name, f"expected a list of [x, y] points, got {value!r}")
    out = []
    for item in value:
        if not isinstance(item, list) or len(item) != 2:
            raise table.error(name, f"expected [x, y] points, got {item!r}")
        x, y = _as_number(item[0]), _as_number(item[1])
        if x is None or y is None:
            raise table.error(name, f"expected numbers in [x, y], got {item!r}")
        out.append((x, y))
    return out


def _pairs(table: Table, name: str, integer: bool) -> list[tuple[float, float]]:
    value = table.raw(name, [])
    if not isinstance(value, list):
        raise table.error(name, f"expected a list of [a, b] pairs, got {value!r}")
    out = []
    for item in value:
        ok = isinstance(item, list) and len(item) == 2
        nums = [_as_number(v) for v in item] if ok else []
        if (
            not ok
            or None in nums
            or (integer and any(not isinstance(v, int) or isinstance(v, bool) for v in item))
        ):
            kind = "whole numbers" if integer else "numbers"
            raise table.error(name, f"expected [a, b] pairs of {kind}, got {item!r}")
        out.append((int(item[0]), int(item[1])) if integer else (nums[0], nums[1]))
    return out


def _motion(table: Table | None) -> MotionModel:
    if table is None:
        return _MOTION
    given = [k for k in TRAVEL_KEYS if table.has(k)]
    if table.has("wheel_noise") and given:
        raise table.error(
            "wheel_noise",
            f"the per-action model of older scenarios cannot be combined with "
            f"'{table.key(given[0])}'; remove wheel_noise to use the travel model",
        )
    m = MotionModel(
        wheel_noise=table.number("wheel_noise", None, minimum=0),
        slip=table.number("slip", _MOTION.slip, minimum=0),
        start_stop_mm=table.number("start_stop_mm", _MOTION.start_stop_mm, minimum=0),
        turn_slip=table.number("turn_slip", _MOTION.turn_slip, minimum=0),
        wheel_ratio=table.number(
            "wheel_ratio", _MOTION.wheel_ratio, minimum=0, strict_minimum=True
        ),
        wheelbase_ratio=table.number(
            "wheelbase_ratio", _MOTION.wheelbase_ratio, minimum=0, strict_minimum=True
        ),
        slide_mm=table.number("slide_mm", _MOTION.slide_mm, minimum=0),
        substep_mm=table.number("substep_mm", _MOTION.substep_mm, minimum=0, strict_minimum=True),
        jam_travel=table.number("jam_travel", _MOTION.jam_travel, minimum=0, maximum=1),
        wall_friction=table.number("wall_friction", _MOTION.wall_friction, minimum=0),
        contact_slip=table.number("contact_slip", _MOTION.contact_slip, minimum=0, maximum=1),
    )
    table.done()
    return m


def _sensors(table: Table | None) -> SensorModel:
    if table is None:
        return _SENSORS
    baselines: Any = _SENSORS.baselines
    if table.has("baselines"):
        raw = table.raw("baselines")
        if _as_number(raw) is not None:
            baselines = (table.number("baselines", minimum=0, maximum=1023),) * 8
        else:
            baselines = tuple(table.numbers("baselines", length=8, minimum=0))
    calibration = _SENSORS.calibration
    if table.has("calibration"):
        calibration = tuple(_pairs(table, "calibration", integer=False))
        if len(calibration) < 2:
            raise table.error("calibration", "expected at least 2 [mm, reading] pairs")
    s = SensorModel(
        noise=table.number("noise", _SENSORS.noise, minimum=0),
        baselines=baselines,
        half_angle_deg=table.number(
            "half_angle_deg", _SENSORS.half_angle_deg, minimum=0, maximum=89
        ),
        rays=table.integer("rays", _SENSORS.rays, minimum=1, maximum=64),
        calibration=calibration,
    )
    table.done()
    return s


def _movable(table: Table) -> Movable:
    shape = table.string("shape", choices=SHAPES)
    x, y = table.numbers("center", length=2)
    if shape == "circle":
        obj = Movable("circle", x, y, radius=table.number("radius", minimum=0, strict_minimum=True))
    else:
        w, h = table.numbers("size", length=2)
        table.check("size", w > 0 and h > 0, f"sizes must be > 0, got [{w:g}, {h:g}]")
        obj = Movable("box", x, y, width=w, height=h)
    table.done()
    return obj


def _base(source: str) -> Path:
    """The folder a scenario's relative paths start from: its file's, or the package data's
    for a shipped or the embedded scenario."""
    if source.startswith(("<shipped ", "<default ")):
        return Path(str(resources.files("pathrev.data")))
    return Path(source).parent


def _plan(table: Table, home: list[float]):
    """The arena and obstacles of ``map`` (a PNG floor plan) at ``mm_per_pixel``."""
    from pathrev.environments.simbox import floorplan

    if table.has("arena"):
        raise table.error("map", "give the walls as 'world.map' or as 'world.arena', not both")
    name = table.string("map")
    scale = table.number("mm_per_pixel", minimum=0, strict_minimum=True)
    try:
        wall = floorplan.read(_base(table.source) / name)
        return floorplan.walls(wall, scale, (home[0], home[1]))
    except floorplan.PlanError as exc:
        raise table.error(exc.key, exc.message) from None


def parse(table: Table) -> WorldSpec:
    """Read the ``[world]`` table (the caller checks unknown keys with ``table.done()``)."""
    home = table.numbers("home", length=3)
    if table.has("map"):
        arena, plan_obstacles = _plan(table, home)
    else:
        if table.has("mm_per_pixel"):
            raise table.error("mm_per_pixel", "is the scale of 'world.map', which is not given")
        arena, plan_obstacles = _points(table, "arena", table.raw("arena")), ()
    obstacles_raw = table.raw("obstacles", [])
    if not isinstance(obstacles_raw, list):
        raise table.error("obstacles", f"expected a list of polygons, got {obstacles_raw!r}")
    obstacles = [*plan_obstacles]
    obstacles += [_points(table, f"obstacles[{i}]", p) for i, p in enumerate(obstacles_raw)]
    movables = [_movable(t) for t in table.tables("movables")]
    d = _WORLD_DEFAULTS
    kwargs: dict[str, Any] = {
        "arena": arena,
        "home": home,
        "obstacles": obstacles,
        "movables": movables,
        "home_noise_mm": table.number("home_noise_mm", d.home_noise_mm, minimum=0),
        "home_heading_noise_deg": table.number(
            "home_heading_noise_deg", d.home_heading_noise_deg, minimum=0
        ),
        "collision": table.string("collision", d.collision, choices=COLLISIONS),
        "motion": _motion(table.table("motion")),
        "sensors": _sensors(table.table("sensors")),
        "jams": _pairs(table, "jams", integer=True),
        "reboots": [],
    }
    reboots = table.raw("reboots", [])
    if not isinstance(reboots, list) or any(
        not isinstance(v, int) or isinstance(v, bool) for v in reboots
    ):
        raise table.error("reboots", f"expected a list of whole numbers (steps), got {reboots!r}")
    kwargs["reboots"] = reboots
    try:
        return WorldSpec(**kwargs)
    except WorldError as exc:
        raise ScenarioError(f"{table.source}: key '{table.key(exc.key)}': {exc.message}") from None
