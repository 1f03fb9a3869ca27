"""The recording stream: its temporary file is its own; viewer addresses as users type them."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pathrev.errors import PathrevError
from pathrev.viz.stream import open_stream, viewer_address


def test_two_streams_on_one_target_do_not_share_a_temporary_file(tmp_path):
    """A second stream on the same session.rrd (another session on the folder) writes its own
    temporary file; abandoning it leaves the first's to publish."""
    target = tmp_path / "session.rrd"
    a = open_stream(target)
    b = open_stream(target)
    assert a.tmp != b.tmp and a.tmp.parent == b.tmp.parent == tmp_path
    b.abandon()
    a.close()
    assert target.stat().st_size > 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["session.rrd"]


@given(
    host=st.sampled_from(["localhost", "127.0.0.1", "viewer.lan", "[::1]"]),
    port=st.integers(1, 65535),
    scheme=st.sampled_from(["", "http://", "rerun+http://", "rerun+https://"]),
    path=st.sampled_from(["", "/", "/proxy"]),
)
def test_addresses_normalise_to_the_viewers_form(host, port, scheme, path):
    """Any accepted spelling gives a rerun+http(s)://HOST:PORT/proxy address, and normalising
    twice changes nothing."""
    text = f"{scheme}{host}:{port}{path if scheme else ''}"
    got = viewer_address(text)
    assert got.endswith(f"{host}:{port}/proxy") and got.startswith("rerun+http")
    assert viewer_address(got) == got


@pytest.mark.parametrize(
    "text",
    ["localhost", ":9876", "localhost:0", "localhost:65536", "ftp://h:1", "h:1?x=2", "a b:1"],
)
def test_malformed_addresses_are_one_clear_error(text):
    with pytest.raises(PathrevError, match="expected HOST:PORT"):
        viewer_address(text)


def test_accepted_addresses_are_accepted_by_rerun():
    """What viewer_address gives, Rerun's own gRPC sink takes (no streaming is started)."""
    import rerun as rr

    for text in ("localhost:9876", "http://127.0.0.1:9877", "rerun+https://viewer.lan:443/proxy"):
        rr.GrpcSink(viewer_address(text))


def test_a_killed_streams_temporary_file_is_removed_by_the_next(tmp_path):
    """A temporary file named by a process that is gone is dropped when a stream opens on the
    same target; one of a live process (another session) is kept."""
    import os
    import subprocess
    import sys

    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)  # fmt: skip
    dead = tmp_path / f".session.rrd.{gone.stdout.strip()}-0000.partial"
    old = tmp_path / ".session.rrd.partial"
    live = tmp_path / f".session.rrd.{os.getppid()}-0000.partial"
    for f in (dead, old, live):
        f.write_bytes(b"x")
    open_stream(tmp_path / "session.rrd").close()
    assert not dead.exists() and not old.exists() and live.exists()


def test_check_viewer_passes_a_listener_and_names_a_closed_port():
    import socket

    from pathrev.viz.stream import check_viewer

    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen()
        port = server.getsockname()[1]
        check_viewer(f"127.0.0.1:{port}")
    named = rf"^connect='127\.0\.0\.1:{port}': no Rerun viewer answers"
    with pytest.raises(PathrevError, match=named):  # the parameter, not a flag
        check_viewer(f"127.0.0.1:{port}")
