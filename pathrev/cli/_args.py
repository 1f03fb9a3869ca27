"""Argument types shared by the subcommands: each rejects bad values with a one-line message."""

from __future__ import annotations

import argparse
import math


def count(text: str) -> int:
    """A whole number >= 1 (steps, runs).

    >>> count("5")
    5
    >>> count("-1")
    Traceback (most recent call last):
    argparse.ArgumentTypeError: expected a whole number >= 1, got '-1'
    """
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return value


def seed(text: str) -> int:
    """A seed: a whole number >= 0."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a seed (a whole number >= 0), got {text!r}")
    return value


def threshold(text: str) -> float:
    """A threshold: a number >= 0, or ``inf``."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if math.isnan(value) or value < 0:
        raise argparse.ArgumentTypeError(f"expected a threshold >= 0 or 'inf', got {text!r}")
    return value


def address(text: str) -> str:
    """A running Rerun viewer's address (``--connect``): ``HOST:PORT`` or a ``rerun+http://`` URL,
    normalised by :func:`pathrev.viz.stream.viewer_address`.

    >>> address("127.0.0.1:9876")
    'rerun+http://127.0.0.1:9876/proxy'
    """
    from pathrev.errors import PathrevError
    from pathrev.viz.stream import viewer_address

    try:
        return viewer_address(text)
    except PathrevError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix(f"connect={text!r}: ")) from None


#: ``--connect``'s help, shared by the commands that stream live.
CONNECT_HELP = (
    "stream live to a running Rerun viewer at ADDR: HOST:PORT (read as "
    "rerun+http://HOST:PORT/proxy) or a rerun+http:// address"
)


class Bar:
    """A tqdm progress bar on stderr as the library's ``progress(done, total)`` callback,
    shown only on a terminal (and not when ``enabled`` is false: ``--no-progress``)."""

    def __init__(self, desc: str, unit: str, enabled: bool = True, leave: bool = False) -> None:
        import sys

        from tqdm import tqdm

        self.bar = tqdm(
            desc=desc,
            unit=unit,
            file=sys.stderr,
            disable=not enabled or not sys.stderr.isatty(),
            dynamic_ncols=True,
            leave=leave,
        )
        self.done, self.total = 0, None

    def __call__(self, done: int, total: int) -> None:
        self.done, self.total = done, total
        if self.bar.total != total:
            self.bar.total = total
        self.bar.update(done - self.bar.n)

    def close(self) -> None:
        self.bar.close()
