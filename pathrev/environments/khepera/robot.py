"""The Khepera II as an :class:`~pathrev.environments.base.Environment`, over a :class:`Driver`.

An action is a relative wheel move: read the counters (``H``), send the absolute target
``C,h_l+left,h_r+right``, poll the motion controller (``K``) and the counters until both
targets are reached, the counters stop changing (a stall: the robot is pushing against
something) or a timeout passes. The shortfall is the position error; the action
``collided`` when either wheel's error exceeds ``tolerance`` pulses (default
:data:`TOLERANCE` = 20 pulses, ~1.6 mm of wheel travel). The odometry pose integrates the
encoder travel of each action as a differential drive (wheel base and pulse length of
:mod:`pathrev.environments.robot`).

Reboots (thesis §4.5: about one per 100–2000 steps) are noticed two ways: the reset banner,
or the position counters reading zero. The second is unambiguous because after each
(re)initialisation the driver parks the counters at :data:`COUNTER_ORIGIN` (2**20 pulses,
~84 m of travel) rather than at zero, so zeroed counters cannot be a legitimate position.
After a reboot the robot is re-initialised: the settings sent through the driver are sent
again and the counters are set back to the last values read. A reboot noticed before the
robot acknowledged the move's ``C`` is retried (the robot did not move); one noticed
after it is reported as a failed move with ``outcome.info["rebooted"] = True`` and
``outcome.info["travel_known"] = False`` (the robot moved by an amount its zeroed
counters lost), never silently dropped. An absolute move is never resent blindly: before
``C`` is sent again the counters are read, and a zeroed robot is recovered first; and a
controller position error far beyond the move (a reboot whose banner was lost, just before
the ``C``) stops the robot at once as a runaway. Every fault is a
:class:`~pathrev.environments.khepera.driver.FaultEvent` in :attr:`Khepera.events`.

HOME (:meth:`Khepera.home`) has three modes: ``"prompt"`` asks the operator to place the
robot at HOME and press Enter (the thesis' way, and the default on a real port);
``"auto"`` trusts the reverse path to have brought it back, zeroes the odometry and
records the odometry it discarded as the drift; ``"virtual"`` sends the pathrev-specific
command ``Y`` (:data:`~pathrev.environments.khepera.protocol.VIRTUAL_HOME`), which only a
virtual Khepera understands, to have it placed at HOME — for unattended tests.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable

from pathrev.environments.base import Environment, Outcome, Pose
from pathrev.environments.khepera.timing import KHEPERA_TIMING
from pathrev.environments.robot import Reading, kinematics
from pathrev.environments.khepera import protocol
from pathrev.environments.khepera.driver import Driver, FaultEvent
from pathrev.environments.khepera.protocol import VIRTUAL_HOME, VIRTUAL_WORLD
from pathrev.environments.robot import MM_PER_PULSE, WHEEL_BASE_MM
from pathrev.errors import PathrevError, ProtocolError, RobotRebooted, UsageError
from pathrev.theory.actions import Action

#: Position error (pulses, either wheel) above which a move counts as a collision.
TOLERANCE = 20
#: Where the driver parks the counters after each (re)initialisation (see the module doc).
COUNTER_ORIGIN = 2**20
#: Pulses beyond the move (plus the tolerance) by which the controller's position error may
#: exceed the move before the driver stops the robot as a runaway (see :meth:`Khepera.act`).
RUNAWAY_MARGIN = 200
#: The modes of :meth:`Khepera.home`.
HOME_MODES = ("prompt", "auto", "virtual")
#: The K-Team default position-mode speed profile (vmaxL, accL, vmaxR, accR).
DEFAULT_PROFILE = protocol.DEFAULT_PROFILE


def integrate(pose: Pose, left: float, right: float) -> Pose:
    """The pose after the wheels travelled ``left`` and ``right`` pulses (differential drive).

    The arc is integrated exactly: straight when both wheels travel alike, otherwise a
    circle about the instantaneous centre of rotation.

    >>> integrate(Pose(0, 0, 0), 300, 300)
    Pose(x=24.0, y=0.0, heading=0.0)
    >>> p = integrate(Pose(0, 0, 0), -510, 510)
    >>> round(math.degrees(p.heading)), round(p.x, 9), round(p.y, 9)
    (88, 0.0, 0.0)
    """
    dl, dr = left * MM_PER_PULSE, right * MM_PER_PULSE
    d = (dl + dr) / 2
    dtheta = (dr - dl) / WHEEL_BASE_MM
    if abs(dtheta) < 1e-12:
        h = float(pose.heading)
        return Pose(pose.x + d * math.cos(h), pose.y + d * math.sin(h), h)
    r = d / dtheta
    h1 = pose.heading + dtheta
    x = pose.x + r * (math.sin(h1) - math.sin(pose.heading))
    y = pose.y - r * (math.cos(h1) - math.cos(pose.heading))
    return Pose(x, y, math.atan2(math.sin(h1), math.cos(h1)))


class Khepera(Environment):
    """A Khepera II (real, or virtual on a pseudo-terminal) driven through ``driver``.

    ``tolerance``: position error that counts as a collision (pulses). ``poll_interval``:
    seconds between ``K``/``H`` polls during a move; ``stall_time``: seconds of unchanged
    counters after which a move that has not reached its target is over;
    ``move_timeout``: a cap per move in seconds (default: 2 s plus twice the time the move
    takes along the speed profile, :func:`~.protocol.profile_seconds`). Both times assume a
    robot at least as fast as a Khepera II: for a virtual one slowed down (a time scale
    below 1) raise ``stall_time``.
    ``profile``: the position-mode speed profile sent with ``J`` (and again after reboots).
    ``ambient``: whether :meth:`read` also reads the ambient light (``O``).
    ``prompt``: called with the message for ``home("prompt")`` and returns when the
    operator confirmed (default: print to stderr and wait for Enter on stdin).

    >>> from pathrev.environments.khepera import open_khepera
    >>> from pathrev.environments.virtual import VirtualKhepera
    >>> from pathrev.theory.actions import action
    >>> with VirtualKhepera(seed=0) as vk, open_khepera(vk.path, home="virtual") as k:
    ...     out = k.act(action("a6"))
    ...     out.achieved, out.collided, round(out.pose.heading, 3), out.info["status"]
    ((-200, 200), False, 0.604, 'reached')
    """

    name = "khepera"
    motion = kinematics()
    timing = KHEPERA_TIMING

    def __init__(
        self,
        driver: Driver,
        *,
        home_mode: str = "prompt",
        tolerance: int = TOLERANCE,
        poll_interval: float = 0.01,
        stall_time: float = 0.2,
        move_timeout: float | None = None,
        profile: tuple[int, int, int, int] | None = DEFAULT_PROFILE,
        ambient: bool = False,
        prompt: Callable[[str], object] | None = None,
        reboot_retries: int = 3,
    ) -> None:
        if home_mode not in HOME_MODES:
            raise ValueError(f"unknown home mode {home_mode!r} (known: {', '.join(HOME_MODES)})")
        if tolerance < 0:
            raise ValueError(f"tolerance must be >= 0 pulses, got {tolerance}")
        self.driver = driver
        self.home_mode = home_mode
        self.tolerance = tolerance
        self.poll_interval = poll_interval
        self.stall_time = stall_time
        self.move_timeout = move_timeout
        self.profile = profile
        self.ambient = ambient
        self.prompt = prompt or _ask_operator
        self.reboot_retries = reboot_retries
        self.versions: tuple[str, str] | None = None
        self.drift: list[Pose] = []
        self.reboots = 0
        self._pose = Pose(0.0, 0.0, 0.0)
        self._counters = (COUNTER_ORIGIN, COUNTER_ORIGIN)
        self._move_start = self._counters
        self._closed = False
        self.initialise()

    @property
    def events(self) -> list[FaultEvent]:
        """Every fault seen on the line so far, oldest first."""
        return self.driver.events

    # -- set-up -------------------------------------------------------------------------
    def initialise(self) -> None:
        """Clear the line, read the versions, send the profile, park the counters."""
        for attempt in range(self.reboot_retries + 1):
            try:
                self.driver.wake()
                self.versions = self.driver.versions()
                if self.profile is not None:
                    self.driver.configure("J", *self.profile)
                self._set_counters((COUNTER_ORIGIN, COUNTER_ORIGIN))
                return
            except RobotRebooted:
                self.reboots += 1
                if attempt == self.reboot_retries:
                    raise

    def _set_counters(self, counters: tuple[int, int]) -> None:
        self.driver.command("G", *counters)
        got = self._read_counters(expect_nonzero=False)
        if got != counters:
            raise ProtocolError(f"counters read {got} right after setting them to {counters}")
        self._counters = counters

    def _read_counters(self, expect_nonzero: bool = True) -> tuple[int, int]:
        values = self.driver.command("H")
        counters = (values[0], values[1])
        if expect_nonzero and counters == (0, 0):
            self.driver.report("reboot", "H", "position counters back at zero")
            raise RobotRebooted("the robot rebooted (position counters back at zero)")
        return counters

    def _recover(self) -> None:
        """Re-initialise after a reboot: settings again, counters back to the last known.

        ``reboots`` counts every reboot noticed, one more for each that cuts the recovery.
        """
        self.reboots += 1
        for attempt in range(self.reboot_retries + 1):
            if attempt:
                self.reboots += 1
            try:
                self.driver.flush(quiet=min(self.driver.timeout, 0.05))
                self.driver.restore()
                self._set_counters(self._counters)
                self.driver.report("restored", "G", f"counters set back to {self._counters}")
                return
            except RobotRebooted:
                if attempt == self.reboot_retries:
                    raise

    # -- the Environment ----------------------------------------------------------------
    def read(self) -> Reading:
        """The 8 proximity values (``N``), and the ambient light (``O``) if asked for."""
        for attempt in range(self.reboot_retries + 1):
            try:
                proximity = self.driver.command("N")
                ambient = self.driver.command("O") if self.ambient else None
                return Reading(proximity, ambient)
            except RobotRebooted:
                self._recover()
                if attempt == self.reboot_retries:
                    raise
        raise AssertionError("unreachable")

    def act(self, action: Action) -> Outcome:
        """Move the wheels by ``action`` (pulses) and report the travel the encoders saw."""
        commanded = (int(action.left), int(action.right))
        info: dict = {"rebooted": False, "travel_known": True}
        first_event = len(self.events)
        for attempt in range(self.reboot_retries + 1):
            acknowledged = False
            try:
                start = self._at_rest()
                target = (start[0] + commanded[0], start[1] + commanded[1])
                self.driver.command("C", *target, before_retry=self._read_counters)
                acknowledged = True
                end, status = self._follow(target, start)
                break
            except RobotRebooted:
                info["rebooted"] = True
                before = self._counters
                self._recover()
                if acknowledged:
                    info["travel_known"] = False
                    end, status = before, "rebooted"
                    start = self._move_start
                    break
                if attempt == self.reboot_retries:
                    raise
        achieved = (end[0] - start[0], end[1] - start[1])
        self._pose = integrate(self._pose, *achieved)
        self._counters = end
        error = max(abs(commanded[0] - achieved[0]), abs(commanded[1] - achieved[1]))
        collided = info["travel_known"] and error > self.tolerance
        faults = self.events[first_event:]
        info.update(
            status=status,
            retries=sum(e.kind in ("timeout", "garbled", "refused") for e in faults),
            faults=[e.kind for e in faults],
        )
        return Outcome(action, commanded, achieved, collided, self._pose, None, info)

    def _at_rest(self) -> tuple[int, int]:
        """The counters before a move; a change since the last move is reported."""
        counters = self._read_counters()
        if counters != self._counters:
            moved = (counters[0] - self._counters[0], counters[1] - self._counters[1])
            self.driver.report("moved-at-rest", "H", f"counters changed by {moved} between moves")
            self._pose = integrate(self._pose, *moved)
            self._counters = counters
        self._move_start = counters
        return counters

    def _follow(
        self, target: tuple[int, int], start: tuple[int, int]
    ) -> tuple[tuple[int, int], str]:
        """Poll until the target is reached, a stall, or the timeout; the final counters."""
        longest = max(abs(target[0] - start[0]), abs(target[1] - start[1]))
        cap = self.move_timeout
        if cap is None:
            vmax_l, acc_l, vmax_r, acc_r = self.profile or DEFAULT_PROFILE
            cap = 2.0 + 2 * protocol.profile_seconds(
                longest, min(vmax_l, vmax_r), min(acc_l, acc_r)
            )
        began = time.monotonic()
        last, changed = start, began
        status = "reached"
        runaway = longest + self.tolerance + RUNAWAY_MARGIN
        while True:
            k = self.driver.command("K")
            if k[0] and k[3]:
                break
            if max(abs(k[2]), abs(k[5])) > runaway:
                # The robot's target is much farther than the move: its counters were
                # zeroed under the target (a reboot whose banner was lost). Stop it.
                here = self.driver.command("H")
                self.driver.command("C", *here)
                self.driver.report("reboot", "K", f"position error {k[2]}, {k[5]}: runaway stopped")
                raise RobotRebooted("the robot rebooted (its target ran away from the move)")
            # A stall is counted from when the counters were last seen changed (that reply's
            # arrival: they changed no later) to when this poll was sent (they are at least
            # that recent), so that a poller slowed down (a loaded machine) between a reply
            # and the next poll never mistakes a robot still starting or ending a move for
            # one that stands still.
            asked = time.monotonic()
            now_counters = self._read_counters()
            self._counters = now_counters
            now = time.monotonic()
            if now_counters != last:
                last, changed = now_counters, now
            elif asked - changed >= self.stall_time:
                status = "stall"
                break
            if now - began >= cap:
                status = "move-timeout"
                break
            time.sleep(self.poll_interval)
        end = self._read_counters()
        self._counters = end
        if status != "reached":
            self.driver.report(status, "C", f"target {target} not reached; counters {end}")
            self.driver.command("C", *end, before_retry=self._read_counters)  # stop pushing
        return end, status

    def home(self, mode: str | None = None) -> None:
        """Bring the robot to HOME (``mode`` defaults to the one given at construction)."""
        mode = mode or self.home_mode
        if mode not in HOME_MODES:
            raise ValueError(f"unknown home mode {mode!r} (known: {', '.join(HOME_MODES)})")
        if mode == "prompt":
            self.prompt("Place the Khepera at HOME, facing the HOME heading, then press Enter: ")
        elif mode == "auto":
            self.drift.append(self._pose)
            self.driver.report("drift", "home", f"odometry at HOME was {self._pose.as_list()}")
        rebooted = False
        for attempt in range(self.reboot_retries + 1):
            try:
                if rebooted:
                    self.driver.flush(quiet=min(self.driver.timeout, 0.05))
                    self.driver.restore()
                    self.driver.report("restored", "home", "settings sent again at HOME")
                    rebooted = False
                elif attempt == 0:
                    # A reboot since the last command shows here (zeroed counters): were the
                    # counters set anew unread, a reboot that lost its banner would go unseen
                    # and its defaults (the speed profile) stay.
                    self._read_counters()
                if mode == "virtual":
                    self._virtual_home()
                self._set_counters((COUNTER_ORIGIN, COUNTER_ORIGIN))
                break
            except RobotRebooted:
                self.reboots += 1
                rebooted = True
                if attempt == self.reboot_retries:
                    raise
        self._pose = Pose(0.0, 0.0, 0.0)

    def _virtual_home(self) -> None:
        try:
            self.driver.command(VIRTUAL_HOME)
        except RobotRebooted:
            raise
        except ProtocolError as exc:
            raise ProtocolError(
                f"home mode 'virtual' needs a virtual Khepera (pathrev khepera-sim); the robot "
                f"on {self.driver.port} does not take the {VIRTUAL_HOME} command",
                raw=exc.raw,
            ) from None

    def world(self) -> int | None:
        """The fingerprint of the world a virtual Khepera serves (``X``), or ``None``.

        ``None`` means the robot refuses ``X`` (a ``z`` line: a real Khepera II), or no clear
        answer came in the driver's tries. A lost or garbled reply is asked again, a banner
        recovered from; no fault is recorded for the query (a real robot refusing it is no
        fault of the line).
        """
        for _ in range(self.driver.retries + 1):
            self.driver.send(protocol.encode(VIRTUAL_WORLD))
            line = self.driver.readline(time.monotonic() + self.driver.timeout)
            if line is None:
                continue
            if protocol.is_banner(line):
                self.driver.report("reboot", VIRTUAL_WORLD, "banner", line)
                self._recover()
                continue
            if line.startswith(b"z"):
                return None
            try:
                return protocol.parse_reply(line, VIRTUAL_WORLD)[0]
            except ProtocolError:
                self.driver.flush(quiet=min(self.driver.timeout, 0.05))
        return None

    def odometry(self) -> Pose:
        """The pose integrated from the encoders since the last :meth:`home`."""
        return self._pose

    def close(self) -> None:
        """Stop the motors (best effort: ``D,0,0``, one try) and close the port; idempotent."""
        if self._closed:
            return
        self._closed = True
        retries, self.driver.retries = self.driver.retries, 0
        try:
            self.driver.command("D", 0, 0)
        except (PathrevError, OSError):
            pass
        finally:
            self.driver.retries = retries
            self.driver.close()


def _ask_operator(message: str) -> None:
    """Print ``message`` on stderr and wait for Enter on stdin (no terminal: a UsageError)."""
    print(message, end="", file=sys.stderr, flush=True)
    if not sys.stdin.readline():
        raise UsageError(
            "home mode 'prompt' needs an operator at the terminal, but stdin is closed "
            "(use home mode 'auto', or 'virtual' with a virtual Khepera)"
        )
