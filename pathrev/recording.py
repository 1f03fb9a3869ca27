"""Recordings: ``events.jsonl`` is the source of truth; everything else derives from it.

The first line is a *session header* ``{"type": "session", "version": 1, "kind": ..., ...}``;
every later line is one event, a JSON object with a ``type`` and a sequence number ``i``
(0, 1, 2, ... in order), appended and flushed as it happens. A kill loses at most the event in
flight: a cut last line is dropped on resume, with a warning; a corrupt line anywhere else is
an error that names the line.

Non-finite floats (``inf`` thresholds) are written as the strings ``"inf"``, ``"-inf"`` and
``"nan"`` so that every line is strict JSON; :func:`finite_json` does the conversion.

Derived files are written atomically (:func:`atomic_write_json`, :func:`atomic_write_bytes`):
to a temporary file beside the target, then renamed over it.

>>> import tempfile, pathlib
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> with EventLog.create(d / "events.jsonl", {"kind": "local", "seed": 1}) as log:
...     _ = log.append({"type": "step", "x": float("inf")})
>>> header, events = read_events(d / "events.jsonl")
>>> header["kind"], events[0]
('local', {'type': 'step', 'x': 'inf', 'i': 0})
"""

from __future__ import annotations

import glob
import itertools
import json
import math
import os
import tempfile
import time
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from pathrev.errors import OutputError, RecordingError

#: Version of the ``events.jsonl`` format this pathrev reads and writes.
FORMAT_VERSION = 1
EVENTS = "events.jsonl"
SUMMARY = "summary.json"
TREE = "tree.json"
RRD = "session.rrd"


def new_folder(root: Path | str = "recordings") -> Path:
    """Create and return a new, empty recording folder ``root/<YYYYmmdd-HHMMSS>``.

    The folder is made with one ``mkdir`` that fails if the name is taken, so two sessions
    started in the same second get two folders (the later one ``<stamp>-2``, ``-3``...)
    and never share one.
    """
    root = check_output(root)
    root.mkdir(parents=True, exist_ok=True)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    for n in itertools.count(1):
        out = root / (stamp if n == 1 else f"{stamp}-{n}")
        try:
            out.mkdir()
        except FileExistsError:
            continue
        return out
    raise AssertionError("unreachable")


def check_output(path: Path | str, *, file: bool = False, name: str | None = None) -> Path:
    """Check, before anything is written, that ``path`` can be an output folder (or, with
    ``file=True``, an output file); return it as a :class:`~pathlib.Path`.

    A folder may exist already or be made later (its missing parents too), so the check walks
    up to the nearest existing path: that must be a folder this process can write into. An
    output file may not be a folder, and its folder is checked the same way. Nothing is created
    here; a bad path raises :class:`~pathrev.errors.OutputError` with one line naming it, as
    parameter ``name`` when given (``out='notes.txt': a file, not a folder``: a command turns
    that into its flag, ``--out 'notes.txt'``).

    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp()); (d / "notes.txt").touch()
    >>> check_output(d / "new" / "run") == d / "new" / "run"
    True
    >>> check_output(d / "notes.txt")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    pathrev.errors.OutputError: ...notes.txt: a file, not a folder: nothing is written
    >>> check_output(d / "notes.txt" / "x.png", file=True)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    pathrev.errors.OutputError: ...notes.txt/x.png: ...notes.txt is a file, not a folder: nothing is written
    >>> check_output(d, file=True)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    pathrev.errors.OutputError: ...: a folder, not a file: nothing is written
    >>> check_output(d / "notes.txt", name="out")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    pathrev.errors.OutputError: out='...notes.txt': a file, not a folder: nothing is written
    """

    path = Path(path)
    said = str(path) if name is None else f"{name}={str(path)!r}"
    if file:
        if path.is_dir():
            raise OutputError(f"{said}: a folder, not a file: nothing is written")
        folder = path.parent
    else:
        if path.exists() and not path.is_dir():
            raise OutputError(f"{said}: a file, not a folder: nothing is written")
        folder = path
    existing = folder
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if existing.exists() and not existing.is_dir():
        raise OutputError(f"{said}: {existing} is a file, not a folder: nothing is written")
    if existing.exists() and not os.access(existing, os.W_OK | os.X_OK):
        raise OutputError(
            f"{said}: cannot write into {existing} (permission denied): nothing is written"
        )
    return path


def finite_json(value: Any) -> Any:
    """``value`` with non-finite floats replaced by ``"inf"``, ``"-inf"`` or ``"nan"``.

    >>> finite_json({"eps": [1.0, float("inf")], "n": float("nan")})
    {'eps': [1.0, 'inf'], 'n': 'nan'}
    """
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, dict):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite_json(v) for v in value]
    return value


def dumps(value: Any) -> str:
    """One line of strict JSON for ``value`` (non-finite floats as strings).

    Most events hold finite numbers only: they are encoded in one pass, and only a value that
    the strict encoder refuses (a non-finite float somewhere) is walked by
    :func:`finite_json` and encoded again. Both ways give the same text for every value.

    >>> dumps({"eps": (1.5, float("-inf")), "n": 3})
    '{"eps":[1.5,"-inf"],"n":3}'
    """
    return _strict(value, separators=(",", ":"))


def _strict(value: Any, **options: Any) -> str:
    """``json.dumps`` of ``value`` with non-finite floats as strings: one pass when it can."""
    try:
        return json.dumps(value, allow_nan=False, **options)
    except ValueError:  # a non-finite float somewhere: walk the value, then encode it
        return json.dumps(finite_json(value), allow_nan=False, **options)


class EventLog:
    """An append-only writer of ``events.jsonl``: each event is one flushed line.

    Use :meth:`create` for a new recording and :meth:`resume` to continue one; the numbering
    ``i`` carries on from the last whole event.
    """

    def __init__(self, path: Path, next_index: int, fsync: bool = False) -> None:
        self.path = Path(path)
        self.next_index = next_index
        self.fsync = fsync
        self._file = open(self.path, "a", encoding="utf-8")  # noqa: SIM115

    @classmethod
    def create(cls, path: Path | str, header: dict, fsync: bool = False) -> EventLog:
        """Start a new recording at ``path`` with a session header; refuses to overwrite one."""
        path = Path(path)
        taken = RecordingError(f"{path}: a recording is already there (use resume=True or another out=DIR)")
        if path.exists() and path.stat().st_size > 0:
            raise taken
        path.parent.mkdir(parents=True, exist_ok=True)
        path.unlink(missing_ok=True)  # an empty file recorded nothing
        try:  # exclusive: of two sessions started on one folder at once, one gets it
            open(path, "x", encoding="utf-8").close()
        except FileExistsError:
            raise taken from None
        log = cls(path, 0, fsync)
        log._write({"type": "session", "version": FORMAT_VERSION, **header})
        return log

    @classmethod
    def resume(cls, path: Path | str, fsync: bool = False) -> tuple[EventLog, dict, list[dict]]:
        """Reopen a recording to continue it: ``(log, header, events)``.

        A cut last line is removed from the file (with a warning) before appending.
        """
        path = Path(path)
        header, events = read_events(path)
        drop_torn_tail(path)
        return cls(path, len(events), fsync), header, events

    def append(self, event: dict) -> dict:
        """Append one event (``i`` is set here) and flush it; returns the event as written."""
        event = {**event, "i": self.next_index}
        self._write(event)
        self.next_index += 1
        return event

    def _write(self, obj: dict) -> None:
        self._file.write(dumps(obj) + "\n")
        self._file.flush()
        if self.fsync:
            os.fsync(self._file.fileno())

    def close(self) -> None:
        if not self._file.closed:
            self._file.close()

    def __enter__(self) -> EventLog:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _lines(path: Path) -> Iterator[tuple[int, bytes, bool]]:
    data = path.read_bytes()
    lines = data.split(b"\n")
    last = len(lines) - 1
    for n, line in enumerate(lines, start=1):
        if n - 1 == last:
            if line:  # no newline at the end: the last line may be cut
                yield n, line, True
            return
        yield n, line, False


def read_events(path: Path | str) -> tuple[dict, list[dict]]:
    """Read a recording: ``(header, events)``.

    Raises :class:`RecordingError` for a missing, empty or foreign file, a wrong version, a
    corrupt line (named by number) or events out of order. A cut last line (no newline, not
    whole JSON) is dropped with a :class:`RuntimeWarning`.
    """
    path = Path(path)
    if path.is_dir():
        path = path / EVENTS
    if not path.exists():
        raise RecordingError(f"{path}: no recording here (no {EVENTS})")
    header: dict | None = None
    events: list[dict] = []
    for n, raw, maybe_cut in _lines(path):
        if not raw.strip():
            continue
        try:
            obj = json.loads(raw)
            if not isinstance(obj, dict):
                raise ValueError("not a JSON object")
        except (ValueError, UnicodeDecodeError) as exc:
            if maybe_cut:
                warnings.warn(f"{path}: line {n} is cut (an interrupted write); dropped", RuntimeWarning, stacklevel=2)
                break
            raise RecordingError(f"{path}: line {n} is corrupt ({exc})") from None
        if header is None:
            if obj.get("type") != "session":
                raise RecordingError(f"{path}: line {n} is not a pathrev session header")
            if obj.get("version") != FORMAT_VERSION:
                raise RecordingError(
                    f"{path}: recording format version {obj.get('version')!r}, this pathrev reads {FORMAT_VERSION}"
                )
            header = obj
            continue
        if obj.get("i") != len(events):
            raise RecordingError(f"{path}: line {n}: event number {obj.get('i')!r}, expected {len(events)}")
        events.append(obj)
    if header is None:
        raise RecordingError(f"{path}: the recording is empty")
    return header, events


def started(path: Path | str) -> bool:
    """Whether ``path`` holds at least one whole line: a recording was begun there.

    A file with no newline at all is a session header cut by a kill: nothing was recorded.
    """
    path = Path(path)
    if path.is_dir():
        path = path / EVENTS
    try:
        with open(path, "rb") as f:
            while chunk := f.read(65536):
                if b"\n" in chunk:
                    return True
    except FileNotFoundError:
        return False
    return False


def drop_torn_tail(path: Path | str) -> bool:
    """Cut a last line that has no newline from the file; ``True`` if one was cut."""
    path = Path(path)
    data = path.read_bytes()
    if not data or data.endswith(b"\n"):
        return False
    keep = data.rfind(b"\n") + 1
    with open(path, "r+b") as f:
        f.truncate(keep)
    return True


def atomic_write_bytes(path: Path | str, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically: a temporary file beside it, then a rename.

    A temporary file of ``path`` that a kill left behind (``.NAME.XXXX``) is dropped first: a
    folder has one writer, so the next write of the same file finishes what the kill cut.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for stale in path.parent.glob(f".{glob.escape(path.name)}.*"):
        stale.unlink(missing_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)  # mkstemp makes 0600; give the file ordinary permissions
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_json(path: Path | str, obj: Any) -> None:
    """Write ``obj`` as indented strict JSON to ``path`` atomically."""
    text = _strict(obj, indent=2, sort_keys=False) + "\n"
    atomic_write_bytes(path, text.encode())
