"""The line-level Khepera II driver: one command, one reply, over a serial port (pyserial).

:func:`open_port` opens a port with the Khepera's line settings (8 data bits, no parity,
2 stop bits, no flow control), exclusively, so that two sessions cannot drive one robot;
each way it can fail is a :class:`~pathrev.errors.PortError` with a one-line message.

:class:`Driver` sends a command and reads its reply. Silence (no line before the timeout)
and garbled lines are retried a bounded number of times; every such fault is recorded as
a :class:`FaultEvent` (in :attr:`Driver.events`, and passed to ``on_event`` if given) so a
recorder can log it. A reset banner raises :class:`~pathrev.errors.RobotRebooted`; what
to do about it (restore settings, counters, retry a move) is the robot layer's business
(:class:`~pathrev.environments.khepera.robot.Khepera`), helped by :meth:`Driver.restore`.

>>> import serial
>>> link = serial.serial_for_url("loop://", timeout=0.01)
>>> d = Driver(link, timeout=0.05, retries=1)
>>> _ = link.write(b"h,7,-7\\r\\n")   # as if a robot had answered
>>> d.command("H")
(7, -7)
>>> d.command("N")  # a loopback only echoes the commands: never the reply
Traceback (most recent call last):
pathrev.errors.ProtocolError: not a reply line (expected a reply to N) (raw line: b'N\\n')
>>> [e.kind for e in d.events]
['garbled', 'garbled']
>>> d.close()
"""

from __future__ import annotations

import errno
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import serial

from pathrev.environments.khepera import protocol
from pathrev.errors import PortError, ProtocolError, RobotRebooted

#: Seconds to wait for a reply line before resending the command.
DEFAULT_TIMEOUT = 0.5
#: How many times a command is resent after silence or a garbled reply. On a poor line (1%
#: of replies lost, 1 byte in 1000 garbled: about 4% of tries fail) 3 resends still lose
#: one command in 300,000, about one per long run; 6 lose one in 2.5e9.
DEFAULT_RETRIES = 6
#: Granularity of the blocking reads, seconds (the deadline is checked between reads).
READ_SLICE = 0.02
#: Longest line the driver accepts; longer is junk.
MAX_LINE = 256


@dataclass(frozen=True)
class FaultEvent:
    """Something that went wrong on the line and was dealt with (or not).

    ``kind`` is one of ``timeout`` (no reply in time), ``garbled`` (a line that is not the
    expected reply), ``refused`` (a ``z`` line), ``reboot`` (a banner or zeroed counters),
    ``restored`` (settings and counters re-sent after a reboot), ``stall`` / ``move-timeout``
    (a move that stopped short), ``moved-at-rest`` (counters changed between moves),
    ``drift`` (odometry discarded at an automatic HOME).
    """

    kind: str
    command: str
    detail: str = ""
    raw: bytes | None = None
    time: float = field(default_factory=time.time, compare=False)

    def as_dict(self) -> dict:
        """A JSON-ready form, for event logs."""
        raw = None if self.raw is None else self.raw.decode("ascii", "backslashreplace")
        return {"kind": self.kind, "command": self.command, "detail": self.detail,
                "raw": raw, "time": self.time}  # fmt: skip


def check_baud(baud: int) -> int:
    """``baud`` if the Khepera II offers it, else a :class:`PortError` naming it.

    >>> check_baud(38400)
    38400
    >>> check_baud(4800)
    Traceback (most recent call last):
    pathrev.errors.PortError: unsupported baud rate 4800 (the Khepera II offers 9600, 19200, 38400, 57600, 115200)
    """
    if isinstance(baud, bool) or baud not in protocol.BAUDS:
        offered = ", ".join(map(str, protocol.BAUDS))
        raise PortError(f"unsupported baud rate {baud} (the Khepera II offers {offered})")
    return int(baud)


def open_port(port: str, baud: int = 9600, *, read_slice: float = READ_SLICE) -> serial.Serial:
    """Open ``port`` with the Khepera's line settings, exclusively.

    pyserial's ``exclusive=True`` takes an advisory ``flock`` on the device, so a second
    pathrev session on the same port fails here instead of interleaving commands.
    """
    baud = check_baud(baud)
    try:
        return serial.Serial(
            port=port, baudrate=baud, bytesize=protocol.BYTESIZE, parity=protocol.PARITY,
            stopbits=protocol.STOPBITS, xonxoff=False, rtscts=False, dsrdtr=False,
            timeout=read_slice, write_timeout=2.0, exclusive=True,
        )  # fmt: skip
    except serial.SerialException as exc:
        raise PortError(_port_message(port, exc)) from None
    except (OSError, ValueError) as exc:
        raise PortError(f"cannot open port {port}: {exc}") from None


def _port_message(port: str, exc: Exception) -> str:
    code = getattr(exc, "errno", None)
    text = str(exc)
    if code == errno.ENOENT or "No such file" in text:
        return f"no such port {port}"
    if code in (errno.EACCES, errno.EPERM) or "Permission denied" in text:
        return f"permission denied on port {port} (is your user in the port's group, e.g. dialout?)"
    if code in (errno.EAGAIN, errno.EBUSY) or "exclusively lock" in text:
        return f"port {port} is in use (another session holds it)"
    if code == errno.ENOTTY or "Inappropriate ioctl" in text:
        return f"{port} is not a serial port"
    return f"cannot open port {port}: {text}"


class Driver:
    """Commands and replies over an open serial link (a ``serial.Serial`` or alike).

    ``timeout`` seconds are allowed for each reply; after silence or a garbled line the
    pending input is flushed and the command resent, at most ``retries`` times. Resending
    is safe for every command the robot layer uses (``C`` and ``G`` take absolute values).
    Settings sent with :meth:`configure` (``A``, ``F``, ``J``) are remembered so that
    :meth:`restore` can send them again after a reboot.
    """

    def __init__(
        self,
        link,
        *,
        timeout: float = DEFAULT_TIMEOUT,
        retries: int = DEFAULT_RETRIES,
        on_event: Callable[[FaultEvent], None] | None = None,
    ) -> None:
        if timeout <= 0:
            raise ValueError(f"timeout must be > 0 seconds, got {timeout}")
        if retries < 0:
            raise ValueError(f"retries must be >= 0, got {retries}")
        self.link = link
        self.timeout = timeout
        self.retries = retries
        self.on_event = on_event
        self.events: list[FaultEvent] = []
        #: How many times a command was sent again (after silence or a bad reply).
        self.resent = 0
        self.settings: dict[str, tuple[int, ...]] = {}
        self._buf = bytearray()

    @property
    def port(self) -> str:
        """The name of the port (for messages)."""
        return str(getattr(self.link, "port", None) or getattr(self.link, "name", "?"))

    # -- events -------------------------------------------------------------------------
    def report(self, kind: str, command: str, detail: str = "", raw: bytes | None = None) -> None:
        """Record a fault event and hand it to ``on_event``."""
        event = FaultEvent(kind, command, detail, raw)
        self.events.append(event)
        if self.on_event is not None:
            self.on_event(event)

    # -- the line -----------------------------------------------------------------------
    def readline(self, deadline: float) -> bytes | None:
        """The next non-empty line (with its terminator), or ``None`` at the deadline.

        Lines end with LF or CR (``\\r\\n`` counts once); empty lines are skipped.
        """
        while True:
            while True:
                cut = protocol.first_break(self._buf)
                if cut < 0:
                    break
                end = cut + 1
                if self._buf[cut] == 13 and len(self._buf) > end and self._buf[end] == 10:
                    end += 1
                line = bytes(self._buf[:end])
                del self._buf[:end]
                if line.strip(b"\r\n"):
                    return line
            if len(self._buf) > MAX_LINE:
                junk = bytes(self._buf)
                self._buf.clear()
                return junk
            if time.monotonic() >= deadline:
                return None
            waiting = self.link.in_waiting
            chunk = self.link.read(waiting or 1)
            if chunk:
                self._buf += chunk

    def flush(self, quiet: float = 0.0) -> list[bytes]:
        """Discard pending input; with ``quiet`` > 0 read until the line is silent that long.

        Returns the lines discarded (banners among them matter to the caller).
        """
        lines = []
        if quiet > 0:
            while (line := self.readline(time.monotonic() + quiet)) is not None:
                lines.append(line)
        waiting = self.link.in_waiting  # what arrived is looked at, not thrown away unseen
        if waiting:
            self._buf += self.link.read(waiting)
        if self._buf:
            lines.append(bytes(self._buf))
        self._buf.clear()
        self.link.reset_input_buffer()
        return lines

    def send(self, data: bytes) -> None:
        """Write raw bytes to the line."""
        try:
            self.link.write(data)
            self.link.flush()
        except serial.SerialException as exc:
            raise PortError(f"cannot write to port {self.port}: {exc}") from None

    # -- commands -----------------------------------------------------------------------
    def exchange(self, command: str, *args: int) -> bytes:
        """Send a command and return its reply line, retrying silence and garbled lines.

        A banner raises :class:`RobotRebooted` at once (after reading the rest of the
        banner). When the retries run out the last error is raised: a
        :class:`ProtocolError` "no answer" for silence, else the last garbled line's.
        """
        return self._request(command, args)[0]

    def command(
        self, command: str, *args: int, before_retry: Callable[[], object] | None = None
    ) -> tuple[int, ...]:
        """Send a command; return the integers of its reply (see :meth:`exchange`).

        ``before_retry`` is called before the command is sent again: the robot layer
        passes a check that the robot did not reboot meanwhile (a blind resend of an
        absolute move to a robot whose counters were zeroed would drive it far away).
        """
        return self._request(command, args, before_retry)[1]

    def _request(
        self, command: str, args: tuple[int, ...], before_retry: Callable[[], object] | None = None
    ) -> tuple[bytes, tuple]:
        data = protocol.encode(command, *args)
        parse = protocol.parse_versions if command == "B" else protocol.parse_reply
        last: ProtocolError | None = None
        for attempt in range(self.retries + 1):
            if attempt:
                discarded = self.flush()
                banner = [line for line in discarded if protocol.is_banner(line)]
                if banner:  # the robot rebooted while the last try's reply was being read
                    rest = self.flush(quiet=min(self.timeout, 0.05))
                    self.report("reboot", command, "banner", b"".join(banner + rest))
                    raise RobotRebooted(
                        f"the robot rebooted (banner instead of the reply to {command})",
                        raw=banner[0],
                    )
                if before_retry is not None:
                    before_retry()
                self.resent += 1
            self.send(data)
            line = self.readline(time.monotonic() + self.timeout)
            if line is None:
                self.report("timeout", command, f"no reply within {self.timeout:g} s")
                last = None
                continue
            try:
                values = parse(line) if command == "B" else parse(line, command)
            except RobotRebooted:
                rest = self.flush(quiet=min(self.timeout, 0.05))
                self.report("reboot", command, "banner", line + b"".join(rest))
                raise
            except ProtocolError as exc:
                kind = "refused" if line.startswith(b"z") else "garbled"
                self.report(kind, command, str(exc).split(" (raw line")[0], line)
                last = exc
                continue
            return line, values
        if last is None:
            raise ProtocolError(f"no answer to {command} after {self.retries + 1} tries")
        raise last

    def versions(self) -> tuple[str, str]:
        """The robot's ``(bios, protocol)`` versions (``B``)."""
        return self._request("B", ())[1]

    def configure(self, command: str, *args: int) -> None:
        """Send a setting (``A`` speed PID, ``F`` position PID, ``J`` profile) and remember it."""
        if command not in ("A", "F", "J"):
            raise ValueError(f"configure takes A, F or J, got {command!r}")
        self.command(command, *args)
        self.settings[command] = tuple(args)

    def restore(self) -> None:
        """Send the remembered settings again (after a reboot reset them to defaults)."""
        for command, args in self.settings.items():
            self.command(command, *args)

    def wake(self) -> list[bytes]:
        """Clear junk from the line (send CR LF, discard what comes back); return it."""
        self.send(b"\r\n")
        return self.flush(quiet=min(self.timeout, 0.05))

    def close(self) -> None:
        """Close the port."""
        try:
            self.link.close()
        except (OSError, serial.SerialException):
            pass
