"""``pathrev render DIR``: rebuild ``session.rrd`` from a recording's ``events.jsonl``.

The renderer is chosen by the header's ``kind``: ``explore`` → the path maps
(:func:`pathrev.viz.maps.render`), ``local`` → :func:`pathrev.viz.local.render`.
``--screenshot PNG`` also saves what the viewer shows, without a screen
(:func:`pathrev.viz.maps.screenshot`).
"""

from __future__ import annotations

import argparse
import importlib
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
    from pathrev.errors import RecordingError
    from pathrev.recording import RRD, read_events

    directory = Path(args.dir)
    header, events = read_events(directory)
    render = renderer(header.get("kind"))
    target = Path(args.out) if args.out else directory / RRD
    if target.is_dir():
        raise RecordingError(f"{target} is a folder, not a recording file: nothing is written")
    render(header, events, target)
    print(f"wrote {target} ({len(events)} events); open it with: rerun {target}")
    if args.screenshot:
        from pathrev.viz.maps import screenshot

        screenshot(target, args.screenshot)
        print(f"wrote {args.screenshot}")
    return 0
