"""The Khepera II serial protocol, as pure functions: encode commands, parse replies.

A command is one upper-case ASCII letter, then comma-separated decimal integers, ended by
CR or LF. A reply is the command's letter in lower case, then comma-separated integers,
ended by ``\\r\\n``. On reset the robot prints a banner with ``ROM of minirobot`` in it.
Every command, its reply and its sources: ``docs/khepera.md``.

Nothing here touches a port. Every anomaly of a reply raises
:class:`~pathrev.errors.ProtocolError` carrying the raw line (a banner raises its subclass
:class:`~pathrev.errors.RobotRebooted`); bad arguments to the encoders are ``ValueError``.

>>> encode("C", 100, -100)
b'C,100,-100\\n'
>>> parse_reply(b"n,12,8,3,0,0,17,240,233\\r\\n", "N")
(12, 8, 3, 0, 0, 17, 240, 233)
>>> parse_reply(b"h,1,2\\r\\n", "N")
Traceback (most recent call last):
pathrev.errors.ProtocolError: expected a reply to N, got one to H (raw line: b'h,1,2\\r\\n')

The server side (what a virtual robot uses) is here too:

>>> parse_command(b"D,5,-5\\r")
('D', (5, -5))
>>> encode_reply("k", (1, 0, 0, 1, 0, 0))
b'k,1,0,0,1,0,0\\r\\n'
"""

from __future__ import annotations

import re

from pathrev.environments.khepera.timing import (  # noqa: F401 -- the profile lives there
    BITS_PER_BYTE,
    DEFAULT_PROFILE,
    TICK,
    profile_seconds,
    profile_travel,
)
from pathrev.errors import ProtocolError, RobotRebooted

#: The baud rates the Khepera II's mode switch offers; 9600 is the usual default.
BAUDS: tuple[int, ...] = (9600, 19200, 38400, 57600, 115200)
#: Line settings: 8 data bits, no parity, 2 stop bits, no flow control.
BYTESIZE, PARITY, STOPBITS = 8, "N", 2

#: The pathrev-specific command that places a *virtual* Khepera at HOME and zeroes its
#: counters (reply ``y``). A real Khepera II has no ``Y`` command (it answers
#: ``z,Command not found``); the driver sends it only in ``home="virtual"`` mode.
VIRTUAL_HOME = "Y"
#: The pathrev-specific query a *virtual* Khepera answers with the fingerprint of the world
#: it simulates (reply ``x,<fingerprint>``, see
#: :func:`pathrev.environments.virtual.world_fingerprint`). A real Khepera II has no ``X``
#: command: its ``z,Command not found`` tells a real robot from a virtual one.
VIRTUAL_WORLD = "X"

#: Number of integer arguments each command takes.
ARGUMENTS: dict[str, int] = {
    "A": 3,  # speed PID Kp, Ki, Kd
    "B": 0,  # versions
    "C": 2,  # absolute position target, pulses
    "D": 2,  # speed, pulses per 10 ms
    "E": 0,  # read speed
    "F": 3,  # position PID Kp, Ki, Kd
    "G": 2,  # set the position counters
    "H": 0,  # read the position counters
    "I": 1,  # read an A/D channel (0-5)
    "J": 4,  # position-mode profile vmaxL, accL, vmaxR, accR
    "K": 0,  # motion controller status
    "L": 2,  # LED number, action (0 off, 1 on, 2 toggle)
    "N": 0,  # 8 proximity values
    "O": 0,  # 8 ambient light values
    "R": 1,  # read a byte of the extension bus at a relative address (0-63)
    "W": 2,  # write a byte (0-255) to the extension bus at a relative address (0-63)
    VIRTUAL_HOME: 0,
    VIRTUAL_WORLD: 0,
}
#: Number of values in the reply to each command (after the letter).
REPLY_FIELDS: dict[str, int] = {
    "A": 0, "B": 2, "C": 0, "D": 0, "E": 2, "F": 0, "G": 0, "H": 2, "I": 1,
    "J": 0, "K": 6, "L": 0, "N": 8, "O": 8, "R": 1, "W": 0, VIRTUAL_HOME: 0, VIRTUAL_WORLD: 1,
}  # fmt: skip

#: The firmware's ranges: wheel speed in pulses per 10 ms (``D``), and position targets in
#: pulses (``C``; the motion controller's 24-bit target, RoadNarrows' Fusion driver caps
#: targets at +-(2**23 - 2)). The position counters themselves are 32 bits (``G``, ``H``).
MAX_SPEED = 127
MAX_TARGET = 2**23 - 2

#: What identifies the reset banner.
BANNER_MARK = b"ROM of minirobot"
#: What identifies either line of it: a banner whose first line the line garbled is still
#: known by its second (see :func:`is_banner`).
BANNER_MARKS = (BANNER_MARK, b"Serial Communication Protocol")
#: The banner the virtual robot prints on reset (two lines).
BANNER = (
    b"ROM of minirobot KHEPERA II (pathrev virtual) Rev. 5.01\r\nSerial Communication Protocol\r\n"
)
#: The reply to a command letter the robot does not know.
UNKNOWN = b"z,Command not found\r\n"
#: The reply to a known command with wrong arguments: what the K-Team protocol modules of
#: uKOS (by one of the Khepera's designers) and the KiKS Khepera simulator answer.
BAD_ARGUMENTS = b"z,Protocol error\r\n"
#: The reply to a turret command (``T``) when no turret is fitted: KiKS's answer.
NO_TURRET = b"z,Turret order not supported\r\n"

_INT = re.compile(rb"-?[0-9]{1,11}\Z")
_VERSION = re.compile(rb"[0-9A-Za-z._+-]{1,32}\Z")
_INT32 = (-(2**31), 2**31 - 1)


def encode(command: str, *args: int) -> bytes:
    """The bytes of a command: the letter, the integer arguments, and LF.

    >>> encode("N")
    b'N\\n'
    >>> encode("c", 1)
    Traceback (most recent call last):
    ValueError: a command is one upper-case letter, got 'c'
    >>> encode("C", 1.5, 2)
    Traceback (most recent call last):
    ValueError: command C: arguments must be integers, got 1.5
    """
    if not (isinstance(command, str) and len(command) == 1 and "A" <= command <= "Z"):
        raise ValueError(f"a command is one upper-case letter, got {command!r}")
    for a in args:
        if isinstance(a, bool) or not isinstance(a, int):
            raise ValueError(f"command {command}: arguments must be integers, got {a!r}")  # noqa: TRY004
        if not _INT32[0] <= a <= _INT32[1]:
            raise ValueError(f"command {command}: argument {a} does not fit 32 bits")
    expected = ARGUMENTS.get(command)
    if expected is not None and len(args) != expected:
        raise ValueError(f"command {command} takes {expected} arguments, got {len(args)}")
    return ",".join([command, *map(str, args)]).encode("ascii") + b"\n"


def first_break(buf: bytes | bytearray) -> int:
    """Index of the first line end (CR or LF) in ``buf``, or ``-1`` if there is none.

    Both ends are accepted: clients end commands with either, and the robot ends replies
    with ``\\r\\n``.

    >>> first_break(b"n,1,2\\r\\n"), first_break(b"H\\n"), first_break(b"partial")
    (5, 1, -1)
    """
    lf, cr = buf.find(b"\n"), buf.find(b"\r")
    if lf < 0:
        return cr
    if cr < 0:
        return lf
    return min(lf, cr)


def is_banner(line: bytes) -> bool:
    """Whether ``line`` is (part of) the robot's reset banner: either of its two lines.

    >>> is_banner(b"ROM of minirobot KHEPERA, Rev. 5.01\\r\\n"), is_banner(b"n,1\\r\\n")
    (True, False)
    >>> is_banner(b"Serial Communication Protocol\\r\\n")
    True
    """
    return any(mark in line for mark in BANNER_MARKS)


def _fields(line: bytes, command: str) -> list[bytes]:
    if is_banner(line):
        raise RobotRebooted(
            f"the robot rebooted (banner instead of the reply to {command})", raw=line
        )
    body = line.rstrip(b"\r\n")
    if not body:
        raise ProtocolError(f"empty line instead of the reply to {command}", raw=line)
    if body.startswith(b"z"):
        raise ProtocolError(f"the robot refused command {command}", raw=line)
    head, *values = body.split(b",")
    if len(head) != 1 or not (97 <= head[0] <= 122):
        raise ProtocolError(f"not a reply line (expected a reply to {command})", raw=line)
    letter = chr(head[0]).upper()
    if letter != command:
        raise ProtocolError(f"expected a reply to {command}, got one to {letter}", raw=line)
    expected = REPLY_FIELDS.get(command)
    if expected is not None and len(values) != expected:
        raise ProtocolError(
            f"reply to {command} has {len(values)} values, expected {expected}", raw=line
        )
    return values


def parse_reply(line: bytes, command: str) -> tuple[int, ...]:
    """The integers of the reply ``line`` to ``command`` (its trailing CR/LF optional).

    Raises :class:`~pathrev.errors.ProtocolError` (with ``raw=line``) for anything else:
    another command's reply, a wrong number of values, a value that is not a decimal
    integer, an error line (``z,...``), bytes that are not ASCII; a banner raises
    :class:`~pathrev.errors.RobotRebooted`.

    >>> parse_reply(b"c\\r\\n", "C")
    ()
    >>> parse_reply(b"h,-5,+6\\r\\n", "H")
    Traceback (most recent call last):
    pathrev.errors.ProtocolError: reply to H: value b'+6' is not an integer (raw line: b'h,-5,+6\\r\\n')
    >>> parse_reply(b"z,Command not found\\r\\n", "Q")
    Traceback (most recent call last):
    pathrev.errors.ProtocolError: the robot refused command Q (raw line: b'z,Command not found\\r\\n')
    """
    values = _fields(line, command)
    out = []
    for v in values:
        if not _INT.match(v):
            raise ProtocolError(f"reply to {command}: value {v!r} is not an integer", raw=line)
        out.append(int(v))
    return tuple(out)


def parse_versions(line: bytes) -> tuple[str, str]:
    """The ``(bios, protocol)`` versions of a ``B`` reply.

    Liberal, since robots differ: each version is a short token of letters, digits and dots.

    >>> parse_versions(b"b,5.01,1\\r\\n")
    ('5.01', '1')
    """
    values = _fields(line, "B")
    for v in values:
        if not _VERSION.match(v):
            raise ProtocolError(f"reply to B: {v!r} is not a version", raw=line)
    return (values[0].decode("ascii"), values[1].decode("ascii"))


def parse_command(line: bytes) -> tuple[str, tuple[int, ...]]:
    """The ``(letter, arguments)`` of a command line (server side), CR/LF optional.

    A letter that is not a known command, or arguments that are not the right number of
    decimal integers, raise :class:`~pathrev.errors.ProtocolError` with the raw line; the
    message starts with ``unknown command`` for the former.

    >>> parse_command(b"N\\n")
    ('N', ())
    >>> parse_command(b"Q")
    Traceback (most recent call last):
    pathrev.errors.ProtocolError: unknown command Q (raw line: b'Q')
    >>> parse_command(b"C,1")
    Traceback (most recent call last):
    pathrev.errors.ProtocolError: command C takes 2 arguments, got 1 (raw line: b'C,1')
    """
    body = line.rstrip(b"\r\n")
    if not body:
        raise ProtocolError("empty command line", raw=line)
    head, *args = body.split(b",")
    letter = chr(head[0]) if len(head) == 1 else None
    if letter is None or letter not in ARGUMENTS:
        shown = head[:8].decode("ascii", "replace")
        raise ProtocolError(f"unknown command {shown}", raw=line)
    if len(args) != ARGUMENTS[letter]:
        raise ProtocolError(
            f"command {letter} takes {ARGUMENTS[letter]} arguments, got {len(args)}", raw=line
        )
    values = []
    for a in args:
        if not _INT.match(a) or not _INT32[0] <= int(a) <= _INT32[1]:
            raise ProtocolError(
                f"command {letter}: argument {a!r} is not a 32-bit integer", raw=line
            )
        values.append(int(a))
    return letter, tuple(values)


def encode_reply(letter: str, values: tuple[int, ...] | list[int] = ()) -> bytes:
    """A reply line: the lower-case ``letter``, the integer values, CR LF.

    >>> encode_reply("c")
    b'c\\r\\n'
    """
    return ",".join([letter.lower(), *map(str, values)]).encode("ascii") + b"\r\n"


def line_seconds(nbytes: int, baud: int) -> float:
    """The time ``nbytes`` take on the line at ``baud`` (11 bits a byte).

    >>> round(line_seconds(96, 9600), 3)
    0.11
    """
    return nbytes * BITS_PER_BYTE / baud
