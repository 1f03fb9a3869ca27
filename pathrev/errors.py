"""The one exception root of pathrev.

Every error that bad input can cause is a :class:`PathrevError`; the CLI prints its
message as one line on stderr and exits with status 2. Any other exception is a bug.

>>> issubclass(ScenarioError, PathrevError) and issubclass(ProtocolError, PathrevError)
True
>>> str(ProtocolError("unexpected reply", raw=b"x,1\\r\\n"))
"unexpected reply (raw line: b'x,1\\\\r\\\\n')"
"""

from __future__ import annotations


class PathrevError(Exception):
    """Root of all of pathrev's errors caused by input, files, robots or the line."""


class ScenarioError(PathrevError):
    """A scenario file is missing, malformed or inconsistent; the message names file and key."""


class ProtocolError(PathrevError):
    """The robot (or the line) said something the protocol does not allow.

    ``raw`` holds the raw line (bytes) that caused it, or ``None`` for silence.
    """

    def __init__(self, message: str, raw: bytes | None = None) -> None:
        self.raw = raw
        super().__init__(message if raw is None else f"{message} (raw line: {raw!r})")


class RobotRebooted(ProtocolError):
    """The robot rebooted: its banner appeared or its counters went back to zero."""


class PortError(PathrevError):
    """A serial port cannot be opened: missing, busy, no permission, unsupported baud."""


class RecordingError(PathrevError):
    """A recording (``events.jsonl`` and what derives from it) is missing, foreign or corrupt."""


class UsageError(PathrevError, ValueError):
    """A parameter's value is out of range, names something unknown, or contradicts another.

    The message names the parameter as a Python caller gives it, ``name=value`` (``seed=9``,
    ``resume=True``, ``out=DIR``); a command translates those names into its flags
    (``--seed 9``, ``--resume``, ``--out DIR``). It is a :class:`ValueError` too.

    >>> isinstance(UsageError("runs=0: expected a whole number >= 1"), ValueError)
    True
    """


class ParameterTypeError(PathrevError, TypeError):
    """A parameter's value is of the wrong type (``territorial="yes"``); a :class:`TypeError`.

    >>> isinstance(ParameterTypeError("territorial='yes': expected True or False"), TypeError)
    True
    """


class OutputError(RecordingError, ValueError):
    """An output path cannot be written: a file where a folder goes, a folder not writable.

    The library names the parameter (``out='notes.txt': a file, not a folder``); it is a
    :class:`ValueError` too, as a bad parameter's value is.
    """


class ObservationError(PathrevError, ValueError):
    """An environment's observations cannot be compared: a read that is not a state vector,
    or a state vector whose length changed between steps; the message names the step."""
