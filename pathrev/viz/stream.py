"""Open a Rerun recording stream that always writes ``session.rrd``, and optionally streams live.

The file is written beside its target and renamed over it when the stream is closed, so a
``session.rrd`` is never left half-written. Wall-clock and tick timelines are off, so the same
events give the same recording. Rerun is imported here, not at CLI start-up.

Live viewing: ``viewer=True`` spawns the native viewer (listening on loopback) and streams to
it; ``connect="rerun+http://127.0.0.1:9876/proxy"`` streams to a viewer that is already
running. Nothing here serves on other interfaces.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pathrev.errors import PathrevError

#: The viewer's default gRPC address on loopback.
DEFAULT_VIEWER = "rerun+http://127.0.0.1:9876/proxy"


@dataclass
class Stream:
    """A recording stream bound to a file; :meth:`close` completes and publishes the file."""

    rec: Any
    path: Path
    tmp: Path

    def close(self) -> None:
        """Flush, write the footer, and rename the file into place."""
        self.rec.flush()
        self.rec.disconnect()
        os.replace(self.tmp, self.path)

    def abandon(self) -> None:
        """Drop the stream without publishing its file (an error happened)."""
        try:
            self.rec.disconnect()
        finally:
            self.tmp.unlink(missing_ok=True)

    def __enter__(self) -> Stream:
        return self

    def __exit__(self, exc_type, *exc) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abandon()


def open_stream(
    path: str | Path,
    *,
    application: str = "pathrev",
    recording_id: str | None = None,
    blueprint: Any = None,
    viewer: bool = False,
    connect: str | None = None,
) -> Stream:
    """A stream writing to ``path`` (atomically, on close), plus a live viewer if asked."""
    import rerun as rr

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.partial")
    rec = rr.RecordingStream(application, recording_id=recording_id, send_properties=False)
    rec.set_log_time_enabled(False)
    rec.set_log_tick_enabled(False)
    sinks: list[Any] = [rr.FileSink(str(tmp))]
    if viewer:
        try:
            rec.spawn(connect=False, default_blueprint=blueprint)
        except Exception as exc:  # the viewer binary may be missing or fail without a screen
            raise PathrevError(f"cannot start the Rerun viewer: {exc}") from None
        connect = connect or DEFAULT_VIEWER
    if connect:
        sinks.append(rr.GrpcSink(connect))
    rec.set_sinks(*sinks, default_blueprint=blueprint)
    return Stream(rec=rec, path=path, tmp=tmp)
