"""A recorded session drawn by the real viewer, without a screen: the map is there, not blank.

Needs the native Rerun viewer (rerun-sdk ships it) and a Vulkan driver; on a machine without
a GPU, Mesa's software one (Debian/Ubuntu: ``apt-get install mesa-vulkan-drivers libvulkan1``).
Skipped, saying which is missing, when they are not installed.
"""

from __future__ import annotations

import numpy as np
import pytest

from pathrev import cli
from pathrev.viz import maps


def missing_tools() -> str | None:
    return maps.screenshot_missing()


pytestmark = pytest.mark.skipif(missing_tools() is not None, reason=str(missing_tools()))


def map_pixels(png) -> dict[str, int] | None:
    """Counts of the map area's pixels by what they show, or None if ``png`` is not (yet) a
    whole picture: ``drawn`` (far from the background), ``blue``, ``red``, ``grey`` (walls)
    and ``colours`` (distinct colours, coarsely)."""
    from PIL import Image

    try:
        image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    except (OSError, ValueError):
        return None
    h, w, _ = image.shape
    top = image[int(0.08 * h) : int(0.7 * h), : int(0.74 * w)]  # the two maps
    background = np.median(top.reshape(-1, 3), axis=0)
    r, g, b = top[..., 0], top[..., 1], top[..., 2]
    return {
        "width": w,
        "height": h,
        "drawn_share": float((np.abs(top - background).sum(axis=2) > 60).mean()),
        "blue": int(((b > 150) & (b > r + 60) & (b > g + 30)).sum()),
        "red": int(((r > 150) & (r > g + 80) & (r > b + 80)).sum()),
        "grey": int(((abs(r - g) < 12) & (abs(g - b) < 12) & (r > 180)).sum()),  # the walls
        "colours": len({tuple(c) for c in (top[::4, ::4] // 16).reshape(-1, 3)}),
    }


def fully_drawn(seen: dict[str, int] | None) -> bool:
    return seen is not None and (
        seen["drawn_share"] > 0.01 and seen["blue"] > 50 and seen["red"] > 5
        and seen["grey"] > 500 and seen["colours"] > 20
    )  # fmt: skip


def test_session_renders_to_a_picture_with_the_maps_drawn(tmp_path):
    """The viewer shows both maps with walls, blue and red sequences, and the tree: the picture's
    map area is far from blank. The picture is taken again until all of it is drawn (a software
    renderer on a loaded machine is slow), within the screenshot's timeout."""
    out = tmp_path / "s"
    assert cli.main(["explore", "--no-progress", "--runs", "60", "--out", str(out)]) == 0
    png = maps.screenshot(out / "session.rrd", tmp_path / "shot.png", size="1280x800",
                          settle=2.0, timeout=300.0,
                          until=lambda p: fully_drawn(map_pixels(p)))  # fmt: skip
    seen = map_pixels(png)
    assert seen is not None and seen["width"] >= 1280 and seen["height"] >= 800
    assert seen["drawn_share"] > 0.01, seen  # walls, paths, territory
    assert seen["blue"] > 50, f"no locally reversible end points drawn: {seen}"
    assert seen["red"] > 5, f"no locally irreversible end points drawn: {seen}"
    assert seen["grey"] > 500, f"no walls drawn: {seen}"
    assert seen["colours"] > 20, seen


def test_explore_streams_live_to_a_running_viewer(tmp_path):
    """--connect sends the session to a viewer as it runs (a headless one on loopback here)."""
    import socket
    import subprocess

    from rerun.experimental import ViewerClient
    from waiting import wait_until

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    cmd = [str(maps.viewer_binary()), "--headless", "--renderer", "vulkan", "--bind", "127.0.0.1",
           "--port", str(port)]  # fmt: skip
    viewer = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    url = f"rerun+http://127.0.0.1:{port}/proxy"
    try:
        clients = []

        def connected() -> bool:
            assert viewer.poll() is None, f"the viewer stopped (exit {viewer.returncode})"
            try:
                client = ViewerClient.connect(url)
                client.get_state()
            except Exception:  # noqa: BLE001 — not listening yet
                return False
            clients.append(client)
            return True

        wait_until(connected, 300, "the viewer did not start", every=0.1)
        client = clients[0]
        out = tmp_path / "live"
        assert (
            cli.main(
                ["explore", "--no-progress", "--runs", "20", "--out", str(out), "--connect", url]
            )
            == 0
        )
        views = {"/map/reversible", "/map/irreversible", "/tree"}
        states = []

        def everything_arrived() -> bool:
            # The blueprint (the views) and the data travel apart: wait for both.
            states[:] = [client.get_state()]
            timelines = [t for r in states[-1].recordings for t in r.timelines if t.name == "run"]
            return (
                bool(timelines)
                and timelines[0].end == 19
                and {v.origin for v in states[-1].views} >= views
            )

        wait_until(everything_arrived, 300, "not every run and view arrived at the viewer",
                   every=0.1)  # fmt: skip
        state = states[-1]
        assert {v.origin for v in state.views} >= views
        assert (out / "session.rrd").stat().st_size > 0  # and the file was written as well
    finally:
        viewer.terminate()
        viewer.wait(10)


def test_the_counts_plot_of_a_long_session_shows_every_run(tmp_path):
    """At 2 x 10^4 runs the counts plot spans the whole session: its lines reach the right
    edge of the plot (a window of the last runs at the time cursor left the right half empty)."""
    import rerun as rr
    from PIL import Image

    from pathrev.scenarios import load

    rrd = tmp_path / "long.rrd"
    rec = rr.RecordingStream("pathrev", recording_id="long-session")
    rec.save(rrd, default_blueprint=maps.blueprint(maps.Arena.from_world(load(None).world)))
    runs = np.arange(20_000)
    for k, name in enumerate(("nodes", "safe", "irreversible_frontier", "collision_runs")):
        rec.send_columns(f"/metrics/{name}", indexes=[rr.TimeColumn("run", sequence=runs)],
                         columns=rr.Scalars.columns(scalars=runs * (1.0 - 0.2 * k)))  # fmt: skip
    rec.disconnect()
    png = maps.screenshot(rrd, tmp_path / "long.png", size="1280x800", settle=2.0)
    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    h, w, _ = image.shape
    plot = image[int(0.70 * h) : int(0.93 * h), int(0.05 * w) : int(0.74 * w)]
    coloured = (plot.max(axis=2) - plot.min(axis=2)) > 60  # the series, not the grey grid
    columns = coloured.any(axis=0)
    quarter = len(columns) // 4
    assert columns[:quarter].mean() > 0.8 and columns[-quarter:].mean() > 0.8
