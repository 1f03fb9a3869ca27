"""The arenas the explorer's benchmarks compare, and their shared command-line parsing.

Not a benchmark itself: ``coverage.py`` and ``censor.py`` import it (they run from this folder,
so it is found beside them).
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: The default box and two other arenas of ``scenarios/``, by name.
ARENAS = {
    "box": None,
    "box-partition": "scenarios/box-partition.toml",
    "box-pillar": "scenarios/box-pillar.toml",
}


def scenario(arena: str):
    """The scenario of ``arena`` (a name of :data:`ARENAS`)."""
    from pathrev.scenarios import load

    path = ARENAS[arena]
    return load(None if path is None else str(ROOT / path))


def seeds(text: str) -> list[int]:
    """A seed range as given on the command line: ``"0-4"`` or ``"3"``.

    >>> seeds("0-4"), seeds("3")
    ([0, 1, 2, 3, 4], [3])
    """
    a, _, b = text.partition("-")
    return list(range(int(a), int(b or a) + 1))
