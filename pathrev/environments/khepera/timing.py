"""How long a Khepera II takes: position moves along the ``J`` speed profile, and sensor reads.

Pure functions of the commands, with no robot: the virtual Khepera moves its counters along
:func:`profile_travel` in robot time, and an exploration's ``summary.json`` adds up
:func:`move_seconds` and :data:`READ_SECONDS` over its recorded moves and reads
(``robot_time_s``, :func:`robot_seconds`).

A wheel's position move of ``d`` pulses follows a trapezoid: it accelerates at ``acc``
(1/256 pulse per 10 ms per 10 ms) up to ``vmax`` (pulses per 10 ms), cruises, and
decelerates onto its target; a move too short to reach ``vmax`` is a triangle. With the
K-Team defaults (20, 64) a wheel gains 2500 pulses/s² up to 2000 pulses/s: the thesis'
200-pulse step takes 0.57 s, a quarter turn in place (510 pulses a wheel) 0.9 s.

>>> round(move_seconds(200, 200), 2), round(move_seconds(-510, 510), 2)
(0.57, 0.9)
>>> round(READ_SECONDS, 3)
0.042

Decided where the Khepera's documentation is silent: each wheel follows its own profile and
a move is over when the slower wheel is (with equal profiles, the wheel with the longer way);
a sensor read is the ``N`` exchange on the serial line at 9600 baud (11 bits a byte, the
readings three digits each), the robot's own time to answer taken as nothing. The other
exchanges of a move (reading the counters, sending the target, polling the controller) are
not counted: they overlap the motion but for about 0.07 s a move at 9600 baud, which a
session on a port shows beside it as its ``wall_time_s``.
"""

from __future__ import annotations

from collections.abc import Iterable

#: The motion controller's period, seconds: speeds are pulses per this period.
TICK = 0.01
#: The K-Team default position-mode speed profile: (vmax, acc) per wheel, vmax in pulses per
#: 10 ms, acc in 1/256 pulse per 10 ms per 10 ms (64: 0.25 pulse/10 ms gained each 10 ms).
DEFAULT_PROFILE: tuple[int, int, int, int] = (20, 64, 20, 64)
#: Bits a byte takes on the line: a start bit, 8 data bits and 2 stop bits.
BITS_PER_BYTE = 11
#: The bytes of one proximity read: ``N`` and its line end, then ``n,`` with eight
#: three-digit readings, seven commas and ``\r\n``.
READ_BYTES = 2 + 2 + 8 * 3 + 7 + 2
#: Seconds one proximity read takes at 9600 baud (the line's time for :data:`READ_BYTES`).
READ_SECONDS = READ_BYTES * BITS_PER_BYTE / 9600


def profile_travel(t: float, distance: float, vmax: float, acc: float) -> float:
    """Pulses travelled ``t`` seconds into a position move of ``distance`` pulses (>= 0).

    >>> profile_travel(0.0, 3000, 20, 64), profile_travel(10.0, 3000, 20, 64)
    (0.0, 3000.0)
    >>> round(profile_travel(0.8, 3000, 20, 64), 6)  # end of the acceleration: 800 pulses
    800.0
    """
    if distance <= 0 or t <= 0:
        return 0.0
    v = vmax / TICK  # pulses per second
    a = acc / 256 / TICK / TICK  # pulses per second per second
    ramp = v / a  # seconds to reach vmax
    if a * ramp * ramp >= distance:  # a triangle: vmax is never reached
        ramp = (distance / a) ** 0.5
        v = a * ramp
        cruise = 0.0
    else:
        cruise = (distance - a * ramp * ramp) / v
    if t < ramp:
        return min(distance, 0.5 * a * t * t)
    if t < ramp + cruise:
        return min(distance, 0.5 * a * ramp * ramp + v * (t - ramp))
    left = 2 * ramp + cruise - t
    if left <= 0:
        return float(distance)
    return max(0.0, distance - 0.5 * a * left * left)


def profile_seconds(distance: float, vmax: float, acc: float) -> float:
    """How long a position move of ``distance`` pulses takes with the profile ``(vmax, acc)``.

    >>> round(profile_seconds(3000, 20, 64), 3), round(profile_seconds(300, 20, 64), 3)
    (2.3, 0.693)
    """
    if distance <= 0:
        return 0.0
    v = vmax / TICK
    a = acc / 256 / TICK / TICK
    ramp = v / a
    if a * ramp * ramp >= distance:
        return 2 * (distance / a) ** 0.5
    return 2 * ramp + (distance - a * ramp * ramp) / v


def move_seconds(
    left: float, right: float, profile: tuple[int, int, int, int] = DEFAULT_PROFILE
) -> float:
    """Seconds a relative move of ``left``, ``right`` pulses takes: the slower wheel's profile.

    >>> move_seconds(0, 0), round(move_seconds(2400, 2400), 3)
    (0.0, 2.0)
    """
    vmax_l, acc_l, vmax_r, acc_r = profile
    return max(
        profile_seconds(abs(left), vmax_l, acc_l), profile_seconds(abs(right), vmax_r, acc_r)
    )


def robot_seconds(
    moves: Iterable[tuple[float, float]],
    reads: int,
    profile: tuple[int, int, int, int] = DEFAULT_PROFILE,
) -> float:
    """A Khepera II's time for the commanded ``moves`` (``(left, right)`` pulses, one after
    the other) and ``reads`` proximity reads.

    >>> round(robot_seconds([(200, 200), (-200, -200)], reads=3), 3)
    1.259
    """
    return sum(move_seconds(left, right, profile) for left, right in moves) + reads * READ_SECONDS


class JProfile:
    """A Khepera II's time (:class:`~pathrev.environments.base.Timing`) at a ``J`` speed
    profile (default :data:`DEFAULT_PROFILE`): moves by :func:`move_seconds`, reads
    :data:`READ_SECONDS` each. The simulator and the Khepera supply it to a session, which
    adds it up as ``robot_time_s``.

    >>> t = JProfile()
    >>> round(t.move_seconds(200, 200), 2), t.read_seconds == READ_SECONDS
    (0.57, True)
    """

    def __init__(self, profile: tuple[int, int, int, int] = DEFAULT_PROFILE) -> None:
        self.profile = tuple(profile)
        self.read_seconds = READ_SECONDS

    def move_seconds(self, left: int, right: int) -> float:
        return move_seconds(left, right, self.profile)

    def __repr__(self) -> str:
        return f"JProfile({self.profile!r})"


#: The K-Team default profile's timing, the one sessions' robot time is counted in.
KHEPERA_TIMING = JProfile()
