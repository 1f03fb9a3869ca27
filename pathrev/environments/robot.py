"""The Khepera II's numbers (see docs/khepera.md, "The robot's numbers"): geometry, sensors, motors.

>>> round(MM_PER_PULSE * 300, 1)  # a1, the long step forward, in mm
24.0
>>> len(SENSOR_ANGLES_DEG)
8
"""

from __future__ import annotations

from dataclasses import dataclass

from pathrev.environments.base import Observation

#: Body diameter and radius, mm.
DIAMETER_MM = 70.0
RADIUS_MM = DIAMETER_MM / 2
#: Distance between the wheels, mm.
WHEEL_BASE_MM = 53.0
#: Wheel travel per encoder pulse, mm.
MM_PER_PULSE = 0.08
#: Direction of each IR sensor 0..7, degrees from the heading, left positive. Sensors 6 and 7
#: look backward, 6 slightly right of the tail and 7 slightly left.
SENSOR_ANGLES_DEG: tuple[float, ...] = (90.0, 45.0, 10.0, -10.0, -45.0, -90.0, -170.0, 170.0)
#: Proximity range of the raw readings.
PROXIMITY_MAX = 1023
#: K-Team's response table: (distance mm, reading) for a white surface.
RESPONSE_TABLE: tuple[tuple[float, float], ...] = (
    (8, 1023), (10, 1000), (20, 450), (30, 275), (40, 190), (50, 150),
    (60, 125), (70, 110), (80, 100), (90, 90), (100, 80),
)  # fmt: skip
#: The largest relative move of one wheel in one action, pulses (2**20, ~84 m). The driver
#: parks the position counters at 2**20 after each (re)initialisation and takes zeroed
#: counters for a reboot (docs/design.md, D4), so a move beyond this from the parked position
#: could pass through zero; nothing a robot in a room does comes near it.
MAX_MOVE_PULSES = 2**20
#: Names of the logical sensors of thesis §4.6, in state order.
LOGICAL_SENSORS: tuple[str, ...] = ("front", "rear", "left", "right")


def logical(proximity: tuple[int, ...] | list[int]) -> tuple[float, float, float, float]:
    """The 4 logical sensors of §4.6 from the 8 raw proximity values.

    front = mean of the two front sensors (2, 3), rear = mean of the two rear ones (6, 7),
    left = sensor 0, right = sensor 5; the diagonal sensors 1 and 4 are unused.

    >>> logical((10, 99, 200, 300, 99, 40, 60, 80))
    (250.0, 70.0, 10.0, 40.0)
    """
    if len(proximity) != 8:
        raise ValueError(f"expected 8 proximity values, got {len(proximity)}")
    p = proximity
    return ((p[2] + p[3]) / 2, (p[6] + p[7]) / 2, float(p[0]), float(p[5]))


def kinematics():
    """The Khepera II's motion model as the value the explorer is given.

    >>> kinematics().wheel_base_mm
    53.0
    """
    from pathrev.theory.actions import Kinematics

    return Kinematics(MM_PER_PULSE, WHEEL_BASE_MM, MAX_MOVE_PULSES, RADIUS_MM)


@dataclass(frozen=True, init=False)
class Reading(Observation):
    """One reading of a Khepera's sensors: the 8 raw proximity values (0–1023, higher =
    nearer), and the ambient ones where read. As an :class:`Observation` its ``state`` is the
    4 logical sensors ``(front, rear, left, right)`` of thesis §4.6 (:func:`logical`).

    >>> r = Reading((10, 99, 200, 300, 99, 40, 60, 80))
    >>> r.state, r.names
    ((250.0, 70.0, 10.0, 40.0), ('front', 'rear', 'left', 'right'))
    """

    proximity: tuple[int, ...] = ()
    ambient: tuple[int, ...] | None = None

    def __init__(self, proximity, ambient=None) -> None:
        object.__setattr__(self, "proximity", tuple(proximity))
        object.__setattr__(self, "ambient", None if ambient is None else tuple(ambient))
        Observation.__init__(self, logical(self.proximity), LOGICAL_SENSORS)
