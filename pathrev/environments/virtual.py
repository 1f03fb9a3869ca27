"""A virtual Khepera II: the serial protocol served on a pseudo-terminal, backed by an Environment.

:class:`VirtualKhepera` opens a pseudo-terminal (``os.openpty``, raw mode) and answers the
Khepera II protocol on it from a thread, so the real driver
(:mod:`pathrev.environments.khepera`) runs end to end without a robot: open
:attr:`VirtualKhepera.path` as a serial port.

What it does, strictly (be strict in what you send); ``docs/khepera.md`` lists every command
with its source:

- Commands end with CR or LF; empty lines are ignored; input is buffered, so pipelined
  commands are answered in order. Replies end with ``\\r\\n``.
- An unknown command letter gets ``z,Command not found``; a known one with malformed or
  out-of-range arguments ``z,Protocol error`` (what K-Team-protocol firmwares and the KiKS
  simulator answer), and the robot's state is left as it was; either way it keeps serving.
- Time: the robot has its own clock, ``time_scale`` robot seconds per wall-clock second (1
  real time, 10 ten times faster). At time scale 0 (the default of this class, for tests and
  benchmarks; ``pathrev khepera-sim`` defaults to 1) position moves are over when ``C`` is
  answered and speed mode does not move. The motion is brought up to the clock whenever a
  command arrives, which is all a client can see of it.
- Speed mode: ``D,l,r`` (at most +-127 pulses per 10 ms) turns the wheels at that speed; the
  backend's body follows (``SimBox.roll``; another backend gets ``act(Action("D", ...))``
  per stretch of time), so ``H``, ``N`` and ``O`` change as it moves. When a contact stalls
  the wheels (a wall; under the world's ``slip`` model they turn on) the counters stay and
  ``E`` (the measured speed) reads 0, until the next ``D`` or ``C``.
- Position mode: ``C,l,r`` (targets within +-(2**23 - 2) pulses) is answered at once. The
  backend makes the whole move ``target - where the body is`` as one
  ``Action("C", dl, dr)`` when ``C`` arrives -- so a move's jams, reboots and wheel noise are
  the simulator's, the same at every time scale -- and the counters then follow the speed
  profile set by ``J`` (K-Team defaults 20, 64: accelerate, cruise, decelerate; see
  :func:`~pathrev.environments.khepera.timing.profile_travel`) to where the backend's move
  ended: a blocked wheel stops short of its target, as a stalled motor does. ``E`` reads the
  speed along the profile. Decided where a Khepera II would differ: ``N`` during a position
  move reads the body at the move's end (the backend moved it there at once); a ``C`` during
  a move starts the new move from the counters' present values; a ``D`` during a move brings
  the counters to the move's end first (the body is there); ``G`` during a move shifts what
  ``H`` shows, and the move goes on.
- ``K`` answers, per motor, the target-reached flag (the counter on its target and the wheel
  at rest), the mode (1 position, 0 speed, as the KiKS simulator reports them) and the
  position error ``target - counter``; in speed mode ``0,0,0`` (KiKS). The driver relies on
  the flags only.
- ``N`` reads the backend's proximity; ``O`` its ambient light (500, dark, if it has none),
  from the same reading when an ``N`` came since the robot last moved.
- ``I,c``: A/D channel ``c`` (0-5) of :data:`ADC`; ``R,a`` / ``W,d,a``: the extension bus
  at relative address ``a`` (0-63), empty (:data:`EMPTY_BUS`); ``T,...``: any turret command
  gets ``z,Turret order not supported`` (KiKS's answer with that turret absent: no turret
  is fitted).
- The BIOS text commands: ``restart`` resets the robot as a reboot does and prints the
  banner (counted in ``stats["restarts"]``); ``serial <baud>`` with a rate the robot offers
  answers ``serial <baud>`` and, when the robot checks its rate (``baud``), speaks the new
  rate from the next command on (a choice: the real rate is the mode switch's).
- ``Y`` (pathrev-specific, see :data:`~pathrev.environments.khepera.protocol.VIRTUAL_HOME`)
  places the backend at HOME, zeroes the counters and stops; ``X`` (pathrev-specific,
  :data:`~pathrev.environments.khepera.protocol.VIRTUAL_WORLD`) answers
  :func:`world_fingerprint` of the backend's world (``z,Command not found`` without one).
- A reboot zeroes counters, targets and settings, stops the motors, discards buffered input,
  loses the command being received and prints the reset banner (unless ``banner=False``,
  which tests the driver's other way of noticing). A backend whose outcome reports
  ``info["rebooted"]`` reboots the robot after acknowledging that move.

An exception from the backend is a bug, not a protocol matter: it stops the serving thread
and is kept in :attr:`VirtualKhepera.error` (``pathrev khepera-sim`` re-raises it).

Options: ``baud`` is the rate the robot's switch is set to (a client at another rate gets
junk; ``None`` accepts any); ``line_rate`` delays each exchange by the time its bytes take
on the line, 11 bits a byte at the robot's baud (or the client's, when ``baud`` is None);
the emulator's own lateness in waking up is credited to the next exchange, so that on a
loaded machine the long-run rate is still the line's (and never more).
Random faults, each from its own stream of a generator seeded by ``seed``: ``reboot_every``
(``n`` or ``(min, max)``: reboot after a number of commands drawn uniformly from that
range), ``corrupt`` (chance per reply byte of being replaced by a byte the protocol never
sends, so a driver can notice it; a real line could also flip digits, undetectably),
``drop`` (chance per reply of not sending it).

Scheduled faults: a :class:`Fault` names the command it hits, counted in commands served
from when it was scheduled (``after``) and, optionally, by the command's letter (``on``).
A schedule is given at construction (``faults=``, counted from the first command) or at run
time (:meth:`VirtualKhepera.inject`, counted from the next command). A scheduled fault hits
exactly once, and counts in :attr:`VirtualKhepera.stats` as the random ones do. Here the
third command from now meets a reboot, and the next reply is dropped:

>>> import serial
>>> with VirtualKhepera(seed=0) as vk:
...     link = serial.Serial(vk.path, 9600, timeout=5)
...     vk.inject(Fault("reboot", after=2))
...     _ = link.write(b"G,5,5\\nH\\nH\\n")
...     [link.readline() for _ in range(4)][1:3]
...     vk.inject(Fault("drop"))
...     _ = link.write(b"H\\nB\\n")
...     link.readline(), vk.stats["reboots"], vk.stats["dropped"]
...     link.close()
[b'h,5,5\\r\\n', b'ROM of minirobot KHEPERA II (pathrev virtual) Rev. 5.01\\r\\n']
(b'b,5,1\\r\\n', 1, 1)

Time: the robot's clock runs on ``clock`` (default :func:`time.monotonic`), a source of
seconds; :attr:`VirtualKhepera.robot_time` reads it. A test that gives a clock it advances
itself sees the real-time behaviour exactly, whatever the machine's load:

>>> class Manual:
...     now = 0.0
...     def __call__(self):
...         return self.now
>>> clock = Manual()
>>> with VirtualKhepera(seed=0, time_scale=1, clock=clock) as vk:
...     link = serial.Serial(vk.path, 9600, timeout=5)
...     _ = link.write(b"D,5,5\\n")
...     ack = link.readline()
...     clock.now += 0.5  # half a robot second: 50 ticks of 5 pulses
...     _ = link.write(b"H\\n")
...     link.readline(), vk.robot_time
...     link.close()
(b'h,250,250\\r\\n', 0.5)

With no backend it serves a :class:`~pathrev.environments.simbox.SimBox` of the thesis'
box (:data:`DEFAULT_WORLD`, the world of the embedded default scenario):

>>> from pathrev.environments.khepera import open_khepera
>>> from pathrev.theory.actions import action
>>> with VirtualKhepera(seed=1, time_scale=10) as vk, open_khepera(vk.path, home="virtual") as robot:
...     robot.act(action("a1")).achieved, len(robot.read().proximity)
((300, 300), 8)
"""

from __future__ import annotations

import math
import os
import select
import termios
import threading
import time
import tty
import zlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Self

import numpy as np

from pathrev.environments.base import Environment
from pathrev.environments.khepera import protocol, timing
from pathrev.environments.simbox import SimBox, WorldSpec
from pathrev.errors import ProtocolError
from pathrev.theory.actions import Action

#: The default backend's world: the thesis' box of the embedded default scenario (``box.toml``,
#: 500 x 350 mm, HOME in the upper-left corner), the world's models at their defaults.
DEFAULT_WORLD = WorldSpec(arena=((0, 0), (500, 0), (500, 350), (0, 350)), home=(40, 310, 0))
#: Versions the virtual robot reports for ``B``.
VERSIONS = (5, 1)
#: Defaults a reboot restores.
DEFAULT_SPEED_PID = (3800, 800, 100)
DEFAULT_POSITION_PID = (3000, 20, 4000)
DEFAULT_PROFILE = protocol.DEFAULT_PROFILE
#: What ``I`` reads on the six A/D channels (10 bits, 0-4.096 V): the base's own channels 0-2
#: read a steady mid-range value; the user channels 3-5 (on a General I/O turret, not
#: fitted) read 0.
ADC = (500, 500, 500, 0, 0, 0)
#: What ``R`` reads at any address of the extension bus with nothing on it (all lines high).
EMPTY_BUS = 255
#: Longest command line kept; a longer one is junk and discarded.
MAX_COMMAND = 128
_JUNK = bytes(range(0x80, 0x100))
#: The kinds of :class:`Fault`.
FAULT_KINDS = ("reboot", "corrupt", "drop")
_SPEEDS = {getattr(termios, f"B{b}"): b for b in protocol.BAUDS}


class _BadArguments(ValueError):
    """A command's arguments are out of range (the reply is ``z,Protocol error``)."""


def _whole(value: float) -> int:
    """``value`` rounded to the nearest whole pulse (halves up), as the counters show it."""
    return math.floor(value + 0.5)


def _whole_move(at: float, target: float) -> int:
    """The whole pulses from ``at`` after which the counter shows ``target`` (halves up)."""
    return math.ceil(target - at - 0.5)


def world_fingerprint(world: WorldSpec) -> int:
    """A 32-bit fingerprint of the world's geometry: arena, obstacles, movables, HOME, collision.

    The virtual robot answers it to ``X``, so that a client can tell whether the robot serves
    the world its scenario names (its models -- sensors, motion -- are left out: they do not
    make another arena).

    >>> world_fingerprint(DEFAULT_WORLD) == world_fingerprint(DEFAULT_WORLD)
    True
    >>> import dataclasses
    >>> world_fingerprint(dataclasses.replace(DEFAULT_WORLD, home=(41, 310, 0))) == (
    ...     world_fingerprint(DEFAULT_WORLD))
    False
    """
    shape = (world.arena, world.obstacles, world.movables, world.home, world.collision)
    return zlib.crc32(repr(shape).encode("ascii"))


@dataclass(frozen=True)
class Fault:
    """One scheduled fault (see the module doc): what happens, and to which command.

    ``kind``: ``reboot`` (the command is lost and the robot reboots, as ``reboot_every``
    makes it), ``corrupt`` (the reply's bytes ``replace[0]`` become ``replace[1]``; without
    ``replace``, the reply's first byte becomes ``0xFF``, a byte the protocol never sends)
    or ``drop`` (the reply is not sent). ``after``: commands served, from when the fault is
    scheduled, before the one it hits (0: the next). ``on``: the fault hits the first command
    that starts with these bytes once ``after`` commands are served (``"C"``: the next move).
    ``served``: a reboot that happened while the line was idle, just before the command, which
    is then served by the rebooted robot (after the banner, if it prints one).

    A reboot and a corruption of the same command corrupt its banner:

    >>> garble = Fault("corrupt", on="Y", replace=(b"minirobot", b"min\\xffrobot"))
    >>> schedule = [Fault("reboot", on="Y"), garble]
    >>> Fault("crash")
    Traceback (most recent call last):
    ValueError: unknown fault kind 'crash' (known: reboot, corrupt, drop)
    """

    kind: str
    after: int = 0
    on: str | bytes | None = None
    served: bool = False
    replace: tuple[bytes, bytes] | None = None

    def __post_init__(self) -> None:
        if self.kind not in FAULT_KINDS:
            known = ", ".join(FAULT_KINDS)
            raise ValueError(f"unknown fault kind {self.kind!r} (known: {known})")
        if isinstance(self.after, bool) or not isinstance(self.after, int) or self.after < 0:
            raise ValueError(
                f"fault after must be a whole number of commands >= 0, got {self.after!r}"
            )
        if self.on is not None and not self.on:
            raise ValueError("fault on must name a command (e.g. 'C'), got an empty one")
        if self.served and self.kind != "reboot":
            raise ValueError(f"only a reboot can be served, not a {self.kind}")
        if self.replace is not None and (self.kind != "corrupt" or len(self.replace) != 2):
            raise ValueError("replace is (old bytes, new bytes), for a corrupt fault only")

    def hits(self, line: bytes) -> bool:
        """Whether this fault, once due, hits the command ``line``."""
        if self.on is None:
            return True
        on = self.on.encode("ascii") if isinstance(self.on, str) else self.on
        return line.startswith(on)


@dataclass(frozen=True)
class _Move:
    """One wheel's position move along the speed profile, in the encoders' frame.

    From ``start`` toward the target, ``distance`` pulses away (which times the profile), the
    wheel travels until ``limit`` pulses and stops at ``end`` (``limit < distance``: it was
    blocked on the way, as the backend found when it made the move).
    """

    start: float
    end: float
    sign: int
    distance: float
    limit: float
    began: float
    vmax: int
    acc: int

    @classmethod
    def plan(cls, start: float, target: float, end: float, began: float, vmax: int, acc: int):
        """The move from ``start`` to ``end``, timed as one toward ``target``."""
        sign = 1 if end >= start else -1
        limit = abs(end - start)
        toward = (target - start) * sign
        distance = max(toward, limit)
        return cls(start, end, sign, distance, limit, began, vmax, acc)

    def travel(self, now: float, scale: float) -> float:
        """Pulses travelled at robot time ``now`` (at time scale 0, the move is done at once)."""
        if scale == 0:
            return self.limit
        done = timing.profile_travel(now - self.began, self.distance, self.vmax, self.acc)
        return min(self.limit, done)

    def at(self, now: float, scale: float) -> float:
        """The wheel's counter (encoders' frame) at robot time ``now``."""
        t = self.travel(now, scale)
        return self.end if t >= self.limit else self.start + self.sign * t

    def speed(self, now: float, scale: float) -> int:
        """The measured speed, pulses in the last 10 ms (0 once stopped)."""
        t = self.travel(now, scale)
        if scale == 0 or t >= self.limit:
            return 0
        return self.sign * round(t - self.travel(now - protocol.TICK, scale))


class VirtualKhepera:
    """Serve the Khepera II protocol for ``backend`` on a pseudo-terminal (see the module doc).

    ``backend`` defaults to ``SimBox(DEFAULT_WORLD, seed)``; ``time_scale`` is robot seconds
    per second of ``clock`` (0, the default here: instantaneous position moves); ``faults``
    a schedule of :class:`Fault` (more with :meth:`inject`).
    """

    def __init__(
        self,
        backend: Environment | None = None,
        baud: int | None = None,
        line_rate: bool = False,
        reboot_every: int | tuple[int, int] | None = None,
        corrupt: float = 0.0,
        drop: float = 0.0,
        seed: int = 0,
        banner: bool = True,
        time_scale: float = 0.0,
        faults: Iterable[Fault] = (),
        clock: Callable[[], float] = time.monotonic,
        lacking: Iterable[str] = (),
    ) -> None:
        lacking = frozenset(lacking)
        for letter in sorted(lacking):
            if len(letter) != 1 or not letter.isupper():
                raise ValueError(f"lacking takes command letters (A-Z), got {letter!r}")
        if not (math.isfinite(time_scale) and time_scale >= 0):
            raise ValueError(f"time_scale must be a finite number >= 0, got {time_scale}")
        if baud is not None and baud not in protocol.BAUDS:
            raise ValueError(f"unsupported baud rate {baud} (known: {protocol.BAUDS})")
        for name, rate in (("corrupt", corrupt), ("drop", drop)):
            if not 0.0 <= rate <= 1.0:
                raise ValueError(f"{name} must be a probability in [0, 1], got {rate}")
        if isinstance(reboot_every, int):
            reboot_every = (reboot_every, reboot_every)
        if reboot_every is not None and not 1 <= reboot_every[0] <= reboot_every[1]:
            raise ValueError(f"reboot_every must be 1 <= min <= max, got {reboot_every}")
        self.backend = backend if backend is not None else SimBox(DEFAULT_WORLD, seed)
        self.baud = baud
        self.line_rate = line_rate
        self.reboot_every = reboot_every
        self.corrupt = corrupt
        self.drop = drop
        self.banner = banner
        self.time_scale = float(time_scale)
        #: The command letters this robot answers as unknown, as a real Khepera answers a
        #: command it does not have (``lacking="Y"``: a real robot, which cannot teleport).
        self.lacking = lacking
        self._source = clock
        self._born = clock()
        self._schedule: list[tuple[int, Fault]] = []
        self._hits: list[Fault] = []
        self._lock = threading.Lock()
        streams = np.random.SeedSequence(seed).spawn(3)
        self._rng_reboot, self._rng_corrupt, self._rng_drop = map(np.random.default_rng, streams)
        #: Counts of what happened: commands served, reboots (injected), restarts (asked for
        #: with ``restart``), corrupted bytes, dropped replies.
        self.stats = {"commands": 0, "reboots": 0, "restarts": 0, "corrupted": 0, "dropped": 0}
        self._reset_state()
        self._next_reboot = self._draw_reboot()
        self.inject(*faults)
        #: Seconds the emulated line has been busy with exchanges (``line_rate``): each one's
        #: bytes' time at the baud, which the serving thread waits for on the wall clock.
        self.line_busy = 0.0
        self._line_free = 0.0
        self._late = 0.0
        self._error: BaseException | None = None
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        tty.setraw(self._master)
        self.path = os.ttyname(self._slave)
        self._wake_r, self._wake_w = os.pipe()
        self._closed = False
        self._thread = threading.Thread(
            target=self._serve, name=f"virtual-khepera {self.path}", daemon=True
        )
        self._thread.start()

    # -- life cycle ---------------------------------------------------------------------
    def close(self) -> None:
        """Stop serving, join the thread and close the pseudo-terminal."""
        if self._closed:
            return
        self._closed = True
        os.write(self._wake_w, b"x")
        self._thread.join(timeout=5)
        for fd in (self._master, self._slave, self._wake_r, self._wake_w):
            try:
                os.close(fd)
            except OSError:
                pass

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def error(self) -> BaseException | None:
        """The exception that stopped the serving thread, if one did (a bug in a backend)."""
        return self._error

    @property
    def serving(self) -> bool:
        """Whether the serving thread runs (until :meth:`close`, or a backend's bug)."""
        return self._thread.is_alive()

    @property
    def robot_time(self) -> float:
        """The robot's clock now, in robot seconds: ``clock`` seconds since the robot was made,
        times the time scale (0 at time scale 0)."""
        return self._robot_time()

    # -- faults -------------------------------------------------------------------------
    def inject(self, *faults: Fault) -> None:
        """Schedule ``faults``, each counted from the next command (see :class:`Fault`).

        Safe to call while the robot serves; a fault meant for a command a client is about
        to send is injected before sending it.
        """
        with self._lock:
            start = self.stats["commands"] + 1
            for fault in faults:
                if not isinstance(fault, Fault):
                    raise TypeError(f"not a Fault: {fault!r}")
                self._schedule.append((start + fault.after, fault))

    @property
    def scheduled(self) -> list[Fault]:
        """The scheduled faults that have not hit yet, in the order they were given."""
        with self._lock:
            return [fault for _, fault in self._schedule]

    def _due(self, line: bytes) -> list[Fault]:
        """The scheduled faults that hit the command being served (each hits once)."""
        with self._lock:
            n = self.stats["commands"]
            hit = [(at, f) for at, f in self._schedule if at <= n and f.hits(line)]
            for entry in hit:
                self._schedule.remove(entry)
        return [f for _, f in hit]

    # -- the robot's state --------------------------------------------------------------
    def _reset_state(self) -> None:
        # The motion is kept in the encoders' own frame (``_raw``: travel since the reset);
        # ``G`` only moves the zero of what ``H`` shows. ``_body`` is where the backend's body
        # is, in that frame: a position move is made by the backend when ``C`` arrives, and the
        # counters then follow the speed profile to where it ended.
        self._raw = [0.0, 0.0]
        self._zero = [0.0, 0.0]
        self._body = [0.0, 0.0]
        self._target = [0.0, 0.0]  # raw frame
        self._plan: list[_Move | None] = [None, None]
        self.position_mode = True
        self.speeds = [0, 0]
        self._blocked = False
        self._clock_at = self._robot_time()
        self.settings = {"A": DEFAULT_SPEED_PID, "F": DEFAULT_POSITION_PID, "J": DEFAULT_PROFILE}
        self.led = [0, 0]
        self._reading = None

    @property
    def counters(self) -> list[int]:
        """The position counters as ``H`` shows them now (pulses)."""
        return [_whole(self._raw[i] + self._zero[i]) for i in (0, 1)]

    @property
    def targets(self) -> list[int]:
        """The position-mode targets (pulses, in the counters' frame)."""
        return [_whole(self._target[i] + self._zero[i]) for i in (0, 1)]

    def _robot_time(self) -> float:
        """The robot's clock, seconds: ``clock`` time times the time scale."""
        return (self._source() - self._born) * self.time_scale

    def _moving(self, i: int, now: float) -> bool:
        plan = self._plan[i]
        return plan is not None and plan.travel(now, self.time_scale) < plan.limit

    def _advance(self) -> None:
        """Bring the wheels, the counters and the backend's body up to the robot's clock."""
        now = self._robot_time()
        if self.position_mode:
            for i in (0, 1):
                plan = self._plan[i]
                if plan is not None:
                    self._raw[i] = plan.at(now, self.time_scale)
        elif self.time_scale > 0 and not self._blocked and self.speeds != [0, 0]:
            ticks = (now - self._clock_at) / protocol.TICK
            if ticks > 0:
                (al, ar), stalled = self._roll(self.speeds[0] * ticks, self.speeds[1] * ticks)
                for i, a in enumerate((al, ar)):
                    self._raw[i] += a
                    self._body[i] += a
                self._blocked = stalled
                self._reading = None
        self._clock_at = now

    def _roll(self, left: float, right: float) -> tuple[tuple[float, float], bool]:
        """Turn the backend's wheels by ``left``, ``right`` pulses: the travel, and a stall."""
        roll = getattr(self.backend, "roll", None)
        if roll is not None:
            return roll(left, right)
        commanded = (round(left), round(right))
        outcome = self.backend.act(Action("D", *commanded))
        achieved = (float(outcome.achieved[0]), float(outcome.achieved[1]))
        return achieved, outcome.collided and tuple(outcome.achieved) != commanded

    def _draw_reboot(self) -> int | None:
        if self.reboot_every is None:
            return None
        lo, hi = self.reboot_every
        return self.stats["commands"] + int(self._rng_reboot.integers(lo, hi + 1))

    def _reboot(self) -> bytes:
        # What the reboot's own reply (the banner) meets: the command's drop or corruption.
        self._hits = [f for f in self._hits if f.kind != "reboot"]
        self.stats["reboots"] += 1
        self._reset_state()
        self._next_reboot = self._draw_reboot()
        return protocol.BANNER if self.banner else b""

    # -- serving ------------------------------------------------------------------------
    def _serve(self) -> None:
        buf = bytearray()
        try:
            while True:
                ready, _, _ = select.select([self._master, self._wake_r], [], [])
                if self._wake_r in ready:
                    return
                try:
                    data = os.read(self._master, 4096)
                except OSError:  # no client on the other side right now
                    time.sleep(0.01)
                    continue
                arrived = time.monotonic()
                buf += data
                while True:
                    cut = protocol.first_break(buf)
                    if cut < 0:
                        if len(buf) > MAX_COMMAND:
                            buf.clear()
                        break
                    line = bytes(buf[:cut])
                    del buf[: cut + 1]
                    if not line:
                        continue
                    reply, rebooted = self._handle(line)
                    if rebooted:
                        buf.clear()
                    self._send(reply, len(line) + 1, arrived)
        except Exception as exc:  # noqa: BLE001 -- a backend's bug: kept for the tests to see
            self._error = exc

    def _client_baud(self) -> int | None:
        try:
            return _SPEEDS.get(termios.tcgetattr(self._slave)[4])
        except termios.error:
            return None

    def _handle(self, line: bytes) -> tuple[bytes, bool]:
        """The reply to one command line, and whether the robot rebooted."""
        self.stats["commands"] += 1
        self._hits = self._due(line) if self._schedule else []
        self._advance()
        if self.baud is not None and self._client_baud() not in (None, self.baud):
            junk = self._rng_corrupt.integers(0x80, 0x100, size=len(line) + 3).astype(np.uint8)
            return junk.tobytes() + b"\r\n", False
        if any(f.kind == "reboot" and not f.served for f in self._hits) or (
            self._next_reboot is not None and self.stats["commands"] >= self._next_reboot
        ):
            return self._reboot(), True
        if any(f.kind == "reboot" for f in self._hits):  # while the line was idle: then served
            banner = self._reboot()
            reply, rebooted = self._serve_command(line)
            return banner + reply, rebooted
        return self._serve_command(line)

    def _serve_command(self, line: bytes) -> tuple[bytes, bool]:
        """The reply to a command the robot received whole, and whether it rebooted."""
        words = line.strip().split()
        if words and words[0].lower() in (b"restart", b"serial"):
            return self._bios(words)
        if line[:1] == b"T" and line[1:2] in (b"", b",", b"\r", b"\n"):
            return protocol.NO_TURRET, False  # any turret command: none is fitted
        try:
            letter, args = protocol.parse_command(line)
        except ProtocolError as exc:
            return (
                protocol.UNKNOWN if str(exc).startswith("unknown") else protocol.BAD_ARGUMENTS
            ), False
        handler = None if letter in self.lacking else getattr(self, f"_cmd_{letter}", None)
        if handler is None:
            return protocol.UNKNOWN, False
        try:
            reply = handler(*args)
        except _BadArguments:
            return protocol.BAD_ARGUMENTS, False
        if isinstance(reply, tuple):  # (reply, reboot after it)
            return reply[0] + self._reboot(), True
        return reply, False

    def _bios(self, words: list[bytes]) -> tuple[bytes, bool]:
        """The BIOS text commands ``restart`` and ``serial <baud>`` (see the module doc)."""
        if words[0].lower() == b"restart" and len(words) == 1:
            self.stats["restarts"] += 1
            self._reset_state()
            return protocol.BANNER, True
        if len(words) == 2 and words[1].isdigit() and int(words[1]) in protocol.BAUDS:
            if self.baud is not None:  # the robot speaks the new rate from the next command
                self.baud = int(words[1])
            return b"serial " + words[1] + b"\r\n", False
        return protocol.BAD_ARGUMENTS, False

    def _send(self, reply: bytes, received: int, arrived: float) -> None:
        hits, self._hits = self._hits, []
        for fault in hits:
            if fault.kind == "drop" and reply:
                self.stats["dropped"] += 1
                reply = b""
            elif fault.kind == "corrupt" and reply:
                old, new = fault.replace or (reply[:1], b"\xff")
                if old in reply:
                    self.stats["corrupted"] += sum(a != b for a, b in zip(old, new, strict=False))
                    reply = reply.replace(old, new)
        if (
            reply
            and not reply.startswith(protocol.BANNER_MARK)
            and self.drop
            and self._rng_drop.random() < self.drop
        ):
            self.stats["dropped"] += 1
            reply = b""
        if reply and self.corrupt:
            hits = self._rng_corrupt.random(len(reply)) < self.corrupt
            if hits.any():
                out = bytearray(reply)
                for i in np.flatnonzero(hits):
                    out[i] = _JUNK[int(self._rng_corrupt.integers(len(_JUNK)))]
                self.stats["corrupted"] += int(hits.sum())
                reply = bytes(out)
        if self.line_rate:
            # The line is busy for the bytes' time from when the command arrived. The
            # emulator's own lateness in waking up (a loaded machine) is credited to the
            # next exchange, so the long-run rate is the line's, never more.
            baud = self.baud or self._client_baud() or 9600
            start = max(self._line_free, arrived - self._late)
            busy = protocol.line_seconds(received + len(reply), baud)
            self.line_busy += busy
            self._line_free = start + busy
            delay = self._line_free - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            self._late = max(0.0, time.monotonic() - self._line_free)
        if reply:
            os.write(self._master, reply)

    # -- commands -----------------------------------------------------------------------
    def _setting(self, letter: str, args: tuple[int, ...]) -> bytes:
        self.settings[letter] = tuple(args)
        return protocol.encode_reply(letter)

    def _cmd_A(self, *args: int) -> bytes:
        return self._setting("A", args)

    def _cmd_F(self, *args: int) -> bytes:
        return self._setting("F", args)

    def _cmd_J(self, vmax_l: int, acc_l: int, vmax_r: int, acc_r: int) -> bytes:
        speeds_ok = all(0 < v <= protocol.MAX_SPEED for v in (vmax_l, vmax_r))
        if not (speeds_ok and 0 < acc_l <= 255 and 0 < acc_r <= 255):
            raise _BadArguments("profile out of range")
        return self._setting("J", (vmax_l, acc_l, vmax_r, acc_r))

    def _cmd_B(self) -> bytes:
        return protocol.encode_reply("b", VERSIONS)

    def _cmd_C(self, left: int, right: int) -> bytes | tuple[bytes, bool]:
        if not all(abs(v) <= protocol.MAX_TARGET for v in (left, right)):
            raise _BadArguments("position target out of range")
        if not self.position_mode:  # the body is where the counters are: speed mode kept them so
            self._body = list(self._raw)
        target = [left - self._zero[0], right - self._zero[1]]
        move = [_whole_move(self._body[i], target[i]) for i in (0, 1)]
        rebooted = False
        if move != [0, 0]:
            self._reading = None
            outcome = self.backend.act(Action("C", move[0], move[1]))
            self._body = [self._body[i] + int(outcome.achieved[i]) for i in (0, 1)]
            rebooted = bool(outcome.info.get("rebooted"))
        now = self._robot_time()
        profile = self.settings["J"]
        self._plan = [
            _Move.plan(self._raw[i], target[i], self._body[i], now, *profile[2 * i : 2 * i + 2])
            for i in (0, 1)
        ]
        self._target = target
        self.position_mode = True
        self.speeds = [0, 0]
        self._advance()
        if rebooted:
            return (protocol.encode_reply("c"), True)
        return protocol.encode_reply("c")

    def _cmd_D(self, left: int, right: int) -> bytes:
        if not all(abs(v) <= protocol.MAX_SPEED for v in (left, right)):
            raise _BadArguments("speed out of range")
        if self.position_mode:
            # A position move cut short: the backend has made all of it, so the counters
            # come to where it ended (see the module doc), and speed mode starts there.
            self._raw = list(self._body)
            self._plan = [None, None]
            self.position_mode = False
        self.speeds = [left, right]
        self._blocked = False
        return protocol.encode_reply("d")

    def _cmd_E(self) -> bytes:
        if not self.position_mode:
            return protocol.encode_reply("e", (0, 0) if self._blocked else self.speeds)
        now = self._robot_time()
        speeds = [0 if p is None else p.speed(now, self.time_scale) for p in self._plan]
        return protocol.encode_reply("e", speeds)

    def _cmd_G(self, left: int, right: int) -> bytes:
        self._zero = [left - self._raw[0], right - self._raw[1]]
        if self.position_mode and not any(self._moving(i, self._robot_time()) for i in (0, 1)):
            self._target = list(self._raw)  # at rest: on target where the counters now are
        return protocol.encode_reply("g")

    def _cmd_H(self) -> bytes:
        return protocol.encode_reply("h", self.counters)

    def _cmd_I(self, channel: int) -> bytes:
        if not 0 <= channel < len(ADC):
            raise _BadArguments("no such A/D channel")
        return protocol.encode_reply("i", (ADC[channel],))

    def _cmd_K(self) -> bytes:
        if not self.position_mode:
            return protocol.encode_reply("k", (0, 0, 0, 0, 0, 0))
        now = self._robot_time()
        status = []
        for i, (counter, target) in enumerate(zip(self.counters, self.targets, strict=True)):
            reached = counter == target and not self._moving(i, now)
            status += [int(reached), 1, target - counter]
        return protocol.encode_reply("k", status)

    def _cmd_L(self, led: int, what: int) -> bytes:
        if led not in (0, 1) or what not in (0, 1, 2):
            raise _BadArguments("bad LED command")
        self.led[led] = 1 - self.led[led] if what == 2 else what
        return protocol.encode_reply("l")

    def _cmd_N(self) -> bytes:
        reading = self._reading = self.backend.read()
        return protocol.encode_reply("n", [round(v) for v in reading.proximity])

    def _cmd_O(self) -> bytes:
        # The light of the last reading since the robot last moved, so that ``O`` after
        # ``N`` does not draw another (noisy) reading from the backend.
        reading = self._reading if self._reading is not None else self.backend.read()
        self._reading = reading
        ambient = reading.ambient if reading.ambient is not None else (500,) * 8
        return protocol.encode_reply("o", [round(v) for v in ambient])

    def _cmd_R(self, address: int) -> bytes:
        if not 0 <= address <= 63:
            raise _BadArguments("no such bus address")
        return protocol.encode_reply("r", (EMPTY_BUS,))

    def _cmd_W(self, data: int, address: int) -> bytes:
        if not (0 <= data <= 255 and 0 <= address <= 63):
            raise _BadArguments("bad bus write")
        return protocol.encode_reply("w")

    def _cmd_X(self) -> bytes:
        world = getattr(self.backend, "world", None)
        if not isinstance(world, WorldSpec):
            return protocol.UNKNOWN
        return protocol.encode_reply("x", (world_fingerprint(world),))

    def _cmd_Y(self) -> bytes:
        self._reading = None
        self.backend.home()
        clock = self._robot_time()
        self._raw = [0.0, 0.0]
        self._zero = [0.0, 0.0]
        self._body = [0.0, 0.0]
        self._target = [0.0, 0.0]
        self._plan = [None, None]
        self.position_mode = True
        self.speeds = [0, 0]
        self._clock_at = clock
        return protocol.encode_reply("y")
