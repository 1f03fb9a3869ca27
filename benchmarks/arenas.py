"""The arenas the explorer's benchmarks compare, and their shared command-line parsing.

Not a benchmark itself: ``coverage.py`` and ``censor.py`` import it (they run from this folder,
so it is found beside them).
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: The default box and the other arenas of ``scenarios/``, by name.
ARENAS = {
    "box": None,
    "box-partition": "scenarios/box-partition.toml",
    "box-pillar": "scenarios/box-pillar.toml",
    "two-rooms": "scenarios/two-rooms.toml",
    "large-room": "scenarios/large-room.toml",
    "l-room": "scenarios/l-room.toml",
}
#: The arenas a plain run of a benchmark compares (the first three: the others are larger,
#: and ask for ``--arenas``).
DEFAULT_ARENAS = ("box", "box-partition", "box-pillar")


def scenario(arena: str, overrides: dict | None = None):
    """The scenario of ``arena`` (a name of :data:`ARENAS`), with ``overrides`` (dotted keys:
    ``{"explore.actions": ["a5", "a6"]}``) set in it; a table they name that the file lacks
    is made."""
    import copy

    from pathrev.scenarios import from_dict, load

    path = ARENAS[arena]
    base = load(None if path is None else str(ROOT / path))
    if not overrides:
        return base
    data = copy.deepcopy(base.raw)
    for dotted, value in overrides.items():
        *parents, last = dotted.split(".")
        node = data
        for part in parents:
            node = node.setdefault(part, {})
        node[last] = value
    return from_dict(data, base.source)


def overrides(items: list[str] | None) -> dict:
    """``KEY=VALUE`` items of the command line as a dict, values read as a scenario's
    (:func:`pathrev.scenarios.values.parse_value`).

    >>> overrides(['explore.actions=["a5", "a6"]', "world.motion.slip=0.2"])
    {'explore.actions': ['a5', 'a6'], 'world.motion.slip': 0.2}
    """
    from pathrev.scenarios.values import parse_value

    out = {}
    for item in items or ():
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise SystemExit(f"expected KEY=VALUE, got {item!r}")
        out[key.strip()] = parse_value(value)
    return out


def seeds(text: str) -> list[int]:
    """A seed range as given on the command line: ``"0-4"`` or ``"3"``.

    >>> seeds("0-4"), seeds("3")
    ([0, 1, 2, 3, 4], [3])
    """
    a, _, b = text.partition("-")
    return list(range(int(a), int(b or a) + 1))
