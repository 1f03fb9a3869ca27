"""``pathrev render DIR``: rebuild ``session.rrd`` from a recording's ``events.jsonl``.

The renderer is chosen by the header's ``kind``: ``explore`` → the path maps
(:func:`pathrev.viz.maps.render`), ``local`` → :func:`pathrev.viz.local.render`.
``--screenshot PNG`` also saves what the viewer shows, without a screen
(:func:`pathrev.viz.maps.screenshot`).

A damaged recording (a corrupt line, events out of order, an event that cannot be drawn) is
refused with one line and exit status 2, and nothing is written. The exception is a
recording whose last line was cut by a kill, or an exploration that stops without its
``end`` event: every complete event is drawn, and a line on stderr says where it stopped.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

#: The module whose ``render(header, events, path)`` draws each kind of recording.
RENDERERS = {"explore": "pathrev.viz.maps", "local": "pathrev.viz.local"}


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "render",
        help="rebuild session.rrd from a recording's events.jsonl",
        description="Rebuild DIR/session.rrd from DIR/events.jsonl (the record); the file is "
        "replaced atomically. Open it with 'rerun DIR/session.rrd'.",
    )
    p.add_argument("dir", metavar="DIR", help="a recording folder (holding events.jsonl)")
    p.add_argument(
        "--out", metavar="FILE", help="write the recording here instead of DIR/session.rrd"
    )
    p.add_argument(
        "--screenshot",
        metavar="PNG",
        help="also save a picture of the recording in the viewer (headless; needs a Vulkan "
        "driver, e.g. Mesa's software one)",
    )
    p.set_defaults(func=run)


def renderer(kind: str):
    """The ``render(header, events, path)`` function of a recording ``kind``."""
    from pathrev.errors import RecordingError

    name = RENDERERS.get(kind)
    if name is None:
        raise RecordingError(
            f"no renderer for recordings of kind {kind!r} (known: {', '.join(RENDERERS)})"
        )
    try:
        module = importlib.import_module(name)
    except ImportError as exc:
        raise RecordingError(
            f"the renderer of {kind!r} recordings is not available ({exc})"
        ) from None
    return module.render


def run(args: argparse.Namespace) -> int:
    from pathrev.recording import RRD, check_output, read_events

    directory = Path(args.dir)
    header, events = read_events(directory)
    render = renderer(header.get("kind"))
    target = check_output(Path(args.out) if args.out else directory / RRD, file=True)
    if args.screenshot:  # a picture that cannot be taken is refused before anything is written
        from pathrev.viz.maps import check_screenshot

        check_output(args.screenshot, file=True)
        check_screenshot()
    render(header, events, target)
    print(f"wrote {target} ({len(events)} events); open it with: rerun {target}")
    stop = stopped_at(directory, header, events)
    if stop:
        print(f"pathrev render: {stop}", file=sys.stderr)
    if args.screenshot:
        from pathrev.viz.maps import screenshot

        screenshot(target, args.screenshot)
        print(f"wrote {args.screenshot}")
    return 0


def stopped_at(directory: Path, header: dict, events: list[dict]) -> str | None:
    """Where an interrupted recording stops, said in one line; ``None`` for a whole one."""
    from pathrev.recording import EVENTS

    path = directory / EVENTS
    with open(path, "rb") as f:
        size = f.seek(0, 2)
        cut = False
        if size:
            f.seek(size - 1)
            cut = f.read(1) != b"\n"
    unfinished = header.get("kind") == "explore" and (not events or events[-1].get("type") != "end")
    if not (cut or unfinished):
        return None
    runs = [
        e["run"] for e in events if e.get("type") == "run_end" and isinstance(e.get("run"), int)
    ]
    where = f"after run {max(runs)}" if runs else "before its first run ended"
    why = "its last line was cut (an interrupted write)" if cut else "it has no end event"
    return (
        f"{path} stops {where}, at event {len(events) - 1}: {why}; "
        f"drew its {len(events)} complete events"
    )
