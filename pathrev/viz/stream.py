"""Open a Rerun recording stream that always writes ``session.rrd``, and optionally streams live.

The file is written beside its target and renamed over it when the stream is closed, so a
``session.rrd`` is never left half-written. The temporary file is each stream's own (named by
the process and a random token): two sessions on one folder never write to one file, and the
one a killed stream left is removed by the next stream on that target. Wall-clock and tick timelines are off, so the same
events give the same recording. Rerun is imported here, not at CLI start-up.

Live viewing: ``viewer=True`` starts the native viewer on a free loopback port (Rerun's own
``spawn`` would listen on every interface) and streams to it; ``connect="rerun+http://127.0.0.1:9876/proxy"`` streams to a viewer that is already
running. Nothing here serves on other interfaces. :func:`viewer_address` reads the address a
user gives: ``HOST:PORT`` (no scheme) means ``rerun+http://HOST:PORT/proxy``.

Rerun's own (Rust) log lines, e.g. ``WARN re_chunk::batcher: ...`` in colour, would go to
stderr between pathrev's lines; :func:`quiet_rust_logs` keeps them to errors unless the user
set ``RUST_LOG`` (Rerun reads it once, when ``rerun`` is first imported: the command line and
the Python API call it before that).
"""

from __future__ import annotations

import os
import secrets
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pathrev.errors import PathrevError

#: The viewer's default gRPC address on loopback.
DEFAULT_VIEWER = "rerun+http://127.0.0.1:9876/proxy"
#: What to do when the native viewer cannot open (no display): the web viewer, on loopback.
WEB_HINT = (
    "without a display, serve the web viewer with 'rerun --serve-web --bind 127.0.0.1', "
    "open http://127.0.0.1:9090 in a browser and use --connect 127.0.0.1:9876 instead of --viewer"
)
#: ``RUST_LOG`` for Rerun when the user has not set one: errors only.
RUST_LOG = "error"


def quiet_rust_logs() -> None:
    """Keep Rerun's Rust logging to errors, unless ``RUST_LOG`` is set (then it is the user's).

    Effective only before ``rerun`` is first imported in the process (and for the processes
    started after it: sweep workers, the viewer).
    """
    os.environ.setdefault("RUST_LOG", RUST_LOG)


quiet_rust_logs()


def viewer_address(text: str) -> str:
    """The gRPC address of a running Rerun viewer, from what a user typed.

    ``rerun+http://``, ``rerun+https://`` and ``rerun://`` addresses are taken as given (with
    ``/proxy`` added when the path is missing); ``http://``/``https://`` get Rerun's
    ``rerun+`` prefix; ``HOST:PORT`` without a scheme is read as ``rerun+http://HOST:PORT/proxy``
    (the viewer's own form of the address). Anything else is a :class:`PathrevError`.

    >>> viewer_address("localhost:9876")
    'rerun+http://localhost:9876/proxy'
    >>> viewer_address("rerun+http://127.0.0.1:9876/proxy")
    'rerun+http://127.0.0.1:9876/proxy'
    >>> viewer_address("http://[::1]:9877")
    'rerun+http://[::1]:9877/proxy'
    >>> viewer_address("localhost")
    Traceback (most recent call last):
    pathrev.errors.PathrevError: connect='localhost': expected HOST:PORT or rerun+http://HOST:PORT/proxy
    """
    from urllib.parse import urlsplit

    given = text
    text = text.strip()
    bad = PathrevError(
        f"connect={given!r}: expected HOST:PORT or rerun+http://HOST:PORT/proxy"
    )
    if "://" not in text:
        text = f"rerun+http://{text}"
    scheme, _, rest = text.partition("://")
    scheme = scheme.lower()
    if scheme in ("http", "https"):
        scheme = f"rerun+{scheme}"
    if scheme not in ("rerun+http", "rerun+https", "rerun") or any(c.isspace() for c in rest):
        raise bad
    try:
        parts = urlsplit(f"http://{rest}")
        port = parts.port
    except ValueError:
        raise bad from None
    if not parts.hostname or port is None or not 0 < port < 65536 or parts.query or parts.fragment:
        raise bad
    path = parts.path.rstrip("/") or "/proxy"
    return f"{scheme}://{parts.netloc}{path}"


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
    _drop_stale_partials(path)
    # One temporary name per stream: another session on the same folder never shares it.
    tmp = path.with_name(f".{path.name}.{os.getpid()}-{secrets.token_hex(4)}.partial")
    rec = rr.RecordingStream(application, recording_id=recording_id, send_properties=False)
    rec.set_log_time_enabled(False)
    rec.set_log_tick_enabled(False)
    sinks: list[Any] = [rr.FileSink(str(tmp))]
    if viewer and not connect:
        connect = spawn_viewer(viewer_binary())
    if connect:
        address = viewer_address(connect)
        try:
            sinks.append(rr.GrpcSink(address))
        except RuntimeError as exc:  # Rerun's own check of the address
            raise PathrevError(f"connect={connect!r}: {exc}") from None
    rec.set_sinks(*sinks, default_blueprint=blueprint)
    return Stream(rec=rec, path=path, tmp=tmp)


def check_viewer(address: str, timeout: float = 3.0) -> None:
    """Fail now, before anything is recorded, if no viewer listens at ``address`` (else Rerun
    would record the session, then wait and drop the stream at the end).

    >>> check_viewer("rerun+http://127.0.0.1:9/proxy")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    pathrev.errors.PathrevError: connect='rerun+http://127.0.0.1:9/proxy': no Rerun viewer ...
    """
    import socket
    from urllib.parse import urlsplit

    parts = urlsplit("http://" + viewer_address(address).partition("://")[2])
    try:
        with socket.create_connection((parts.hostname, parts.port), timeout=timeout):
            return
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
    raise PathrevError(
        f"connect={address!r}: no Rerun viewer answers there ({reason}); start one ('rerun', "
        "or without a display 'rerun --serve-web --bind 127.0.0.1') or use viewer=True"
    )


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def _drop_stale_partials(path: Path) -> None:
    """Remove the temporary files a killed stream left beside ``path``: those named by a
    process that is gone (``.session.rrd.<pid>-<token>.partial``, and the older
    ``.session.rrd.partial``). A live stream's file, another session's, is left alone."""
    stale = [path.with_name(f".{path.name}.partial")]
    for tmp in path.parent.glob(f".{path.name}.*.partial"):
        pid = tmp.name[len(path.name) + 2 :].split("-", 1)[0]
        if pid.isdigit() and not _alive(int(pid)):
            stale.append(tmp)
    for tmp in stale:
        tmp.unlink(missing_ok=True)


def viewer_binary() -> Path | None:
    """The native Rerun viewer that ships with rerun-sdk (``rerun_cli/rerun``), if installed."""
    import shutil

    try:
        import rerun_cli

        exe = Path(rerun_cli.__file__).parent / "rerun"
        if exe.exists():
            return exe
    except ImportError:
        pass
    found = shutil.which("rerun")
    return Path(found) if found else None


def spawn_viewer(binary, wait: float = 10.0) -> str:
    """Start the native Rerun viewer on a free loopback port; returns the address to stream to.

    The viewer is started here rather than by Rerun's ``spawn`` so that it listens on
    127.0.0.1 only. It keeps running after the session (close its window to stop it).
    """
    import socket
    import subprocess

    if binary is None:
        raise PathrevError(
            "cannot open the viewer: the Rerun viewer is not installed (pip install rerun-sdk)"
        )
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen(
        [str(binary), "--bind", "127.0.0.1", "--port", str(port)],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            lines = [
                ln for ln in proc.stderr.read().decode(errors="replace").splitlines() if ln.strip()
            ]
            why = lines[-1].strip() if lines else f"exit status {proc.returncode}"
            if len(why) > 160:  # a long error names its source file first: keep its cause
                why = why.rsplit(": ", 1)[-1][-160:]
            raise PathrevError(f"cannot open the viewer: {why}; {WEB_HINT}")
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                proc.stderr.close()
                return f"rerun+http://127.0.0.1:{port}/proxy"
        time.sleep(0.1)
    proc.terminate()
    raise PathrevError("cannot open the viewer: it did not start listening in time")
