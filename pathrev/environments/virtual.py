"""A virtual Khepera II: the serial protocol served on a pseudo-terminal, backed by an Environment.

:class:`VirtualKhepera` opens a pseudo-terminal (``os.openpty``, raw mode) and answers the
Khepera II protocol on it from a thread, so the real driver
(:mod:`pathrev.environments.khepera`) runs end to end without a robot: open
:attr:`VirtualKhepera.path` as a serial port.

What it does, strictly (be strict in what you send):

- Commands end with CR or LF; empty lines are ignored; input is buffered, so pipelined
  commands are answered in order. Replies end with ``\\r\\n``.
- An unknown command letter gets ``z,Command not found``; a known one with wrong
  arguments ``z,Wrong arguments``; either way the robot keeps serving.
- Position mode: ``C,l,r`` sets absolute targets and the backend executes the relative
  move ``target - counter`` as ``Action("C", dl, dr)``; the travel it achieved is added to
  the counters (``H``). ``K`` answers, per motor, the target-reached flag (counter equals
  target), the mode (0 position, 1 speed — this robot's choice, which the driver does not
  rely on) and the position error ``target - counter``. A move is over when ``C`` is
  answered; a blocked wheel stays short of its target, as a stalled motor would.
- Speed mode (``D``) is recorded and reported by ``E`` but does not drive the backend,
  which moves in relative steps only.
- ``N`` reads the backend's proximity; ``O`` its ambient light (500, dark, if it has none),
  from the same reading when an ``N`` came since the last move.
- ``Y`` (pathrev-specific, see :data:`~pathrev.environments.khepera.protocol.VIRTUAL_HOME`)
  places the backend at HOME and zeroes the counters.
- A reboot zeroes counters, targets and settings, discards buffered input, loses the
  command being received and prints the reset banner (unless ``banner=False``, which
  tests the driver's other way of noticing). A backend whose outcome reports
  ``info["rebooted"]`` reboots the robot after acknowledging that move.

An exception from the backend is a bug, not a protocol matter: it stops the serving thread
and is kept in :attr:`VirtualKhepera.error` (``pathrev khepera-sim`` re-raises it).

Options: ``baud`` is the rate the robot's switch is set to (a client at another rate gets
junk; ``None`` accepts any); ``line_rate`` delays each exchange by the time its bytes take
on the line, 11 bits a byte at the robot's baud (or the client's, when ``baud`` is None);
the emulator's own lateness in waking up is credited to the next exchange, so that on a
loaded machine the long-run rate is still the line's (and never more).
Faults, each from its own stream of a generator seeded by ``seed``: ``reboot_every``
(``n`` or ``(min, max)``: reboot after a number of commands drawn uniformly from that
range), ``corrupt`` (chance per reply byte of being replaced by a byte the protocol never
sends, so a driver can notice it; a real line could also flip digits, undetectably),
``drop`` (chance per reply of not sending it).

With no backend it serves a :class:`~pathrev.environments.simbox.SimBox` of the thesis'
box (:data:`DEFAULT_WORLD`, the world of the embedded default scenario):

>>> from pathrev.environments.khepera import open_khepera
>>> from pathrev.theory.actions import action
>>> with VirtualKhepera(seed=1) as vk, open_khepera(vk.path, home="virtual") as robot:
...     robot.act(action("a1")).achieved, len(robot.read().proximity)
((300, 300), 8)
"""

from __future__ import annotations

import os
import select
import termios
import threading
import time
import tty
from typing import Self

import numpy as np

from pathrev.environments.base import Environment
from pathrev.environments.khepera import protocol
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
DEFAULT_PROFILE = (20, 64, 20, 64)
#: Longest command line kept; a longer one is junk and discarded.
MAX_COMMAND = 128
_JUNK = bytes(range(0x80, 0x100))
_SPEEDS = {getattr(termios, f"B{b}"): b for b in protocol.BAUDS}


class _BadArguments(ValueError):
    """A command's arguments are out of range (the reply is ``z,Wrong arguments``)."""


class VirtualKhepera:
    """Serve the Khepera II protocol for ``backend`` on a pseudo-terminal (see the module doc).

    ``backend`` defaults to ``SimBox(DEFAULT_WORLD, seed)``.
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
    ) -> None:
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
        streams = np.random.SeedSequence(seed).spawn(3)
        self._rng_reboot, self._rng_corrupt, self._rng_drop = map(np.random.default_rng, streams)
        #: Counts of what happened: commands served, reboots, corrupted bytes, dropped replies.
        self.stats = {"commands": 0, "reboots": 0, "corrupted": 0, "dropped": 0}
        self._reset_state()
        self._next_reboot = self._draw_reboot()
        self._clock = 0.0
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

    # -- the robot's state --------------------------------------------------------------
    def _reset_state(self) -> None:
        self.counters = [0, 0]
        self.targets = [0, 0]
        self.modes = [1, 1]
        self.speeds = [0, 0]
        self.settings = {"A": DEFAULT_SPEED_PID, "F": DEFAULT_POSITION_PID, "J": DEFAULT_PROFILE}
        self.led = [0, 0]
        self._reading = None

    def _draw_reboot(self) -> int | None:
        if self.reboot_every is None:
            return None
        lo, hi = self.reboot_every
        return self.stats["commands"] + int(self._rng_reboot.integers(lo, hi + 1))

    def _reboot(self) -> bytes:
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
        except Exception as exc:  # a backend's bug: keep it for the tests to see
            self._error = exc

    def _client_baud(self) -> int | None:
        try:
            return _SPEEDS.get(termios.tcgetattr(self._slave)[4])
        except termios.error:
            return None

    def _handle(self, line: bytes) -> tuple[bytes, bool]:
        """The reply to one command line, and whether the robot rebooted."""
        self.stats["commands"] += 1
        if self.baud is not None and self._client_baud() not in (None, self.baud):
            junk = self._rng_corrupt.integers(0x80, 0x100, size=len(line) + 3).astype(np.uint8)
            return junk.tobytes() + b"\r\n", False
        if self._next_reboot is not None and self.stats["commands"] >= self._next_reboot:
            return self._reboot(), True
        try:
            letter, args = protocol.parse_command(line)
        except ProtocolError as exc:
            return (
                protocol.UNKNOWN if str(exc).startswith("unknown") else protocol.BAD_ARGUMENTS
            ), False
        handler = getattr(self, f"_cmd_{letter}", None)
        if handler is None:
            return protocol.UNKNOWN, False
        try:
            reply = handler(*args)
        except _BadArguments:
            return protocol.BAD_ARGUMENTS, False
        if isinstance(reply, tuple):  # (reply, reboot after it)
            return reply[0] + self._reboot(), True
        return reply, False

    def _send(self, reply: bytes, received: int, arrived: float) -> None:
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
            start = max(self._clock, arrived - self._late)
            self._clock = start + protocol.line_seconds(received + len(reply), baud)
            delay = self._clock - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            self._late = max(0.0, time.monotonic() - self._clock)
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

    def _cmd_J(self, *args: int) -> bytes:
        if not all(v > 0 for v in args):
            raise _BadArguments("profile values must be > 0")
        return self._setting("J", args)

    def _cmd_B(self) -> bytes:
        return protocol.encode_reply("b", VERSIONS)

    def _cmd_C(self, left: int, right: int) -> bytes | tuple[bytes, bool]:
        self.targets = [left, right]
        self.modes = [0, 0]
        dl, dr = left - self.counters[0], right - self.counters[1]
        if (dl, dr) == (0, 0):
            return protocol.encode_reply("c")
        self._reading = None
        outcome = self.backend.act(Action("C", dl, dr))
        self.counters[0] += int(outcome.achieved[0])
        self.counters[1] += int(outcome.achieved[1])
        if outcome.info.get("rebooted"):
            return (protocol.encode_reply("c"), True)
        return protocol.encode_reply("c")

    def _cmd_D(self, left: int, right: int) -> bytes:
        if not (-127 <= left <= 127 and -127 <= right <= 127):
            raise _BadArguments("speed out of range")
        self.speeds = [left, right]
        self.modes = [1, 1]
        return protocol.encode_reply("d")

    def _cmd_E(self) -> bytes:
        return protocol.encode_reply("e", self.speeds)

    def _cmd_G(self, left: int, right: int) -> bytes:
        self.counters = [left, right]
        self.targets = [left, right]
        return protocol.encode_reply("g")

    def _cmd_H(self) -> bytes:
        return protocol.encode_reply("h", self.counters)

    def _cmd_K(self) -> bytes:
        status = []
        for i in (0, 1):
            error = self.targets[i] - self.counters[i]
            status += [int(error == 0), self.modes[i], error]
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

    def _cmd_Y(self) -> bytes:
        self._reading = None
        self.backend.home()
        self._reset_counters()
        return protocol.encode_reply("y")

    def _reset_counters(self) -> None:
        self.counters = [0, 0]
        self.targets = [0, 0]
