"""One value typed on the command line, read as a scenario file would read it.

``pathrev sweep --grid KEY=V1,V2`` and ``pathrev replay --set KEY=VALUE`` both take values for
scenario keys; they read them with :func:`parse_value`, so a value means the same in both places.
A value is TOML when it parses as TOML (``100``, ``2.5``, ``inf``, ``true``, ``"median"``,
``[0, 1]``); otherwise a list in brackets is read item by item, and anything else is a bare
string (``median``, ``[front, rear]`` → ``['front', 'rear']``). Decided here: bare words are
strings, because a scenario's string values (names of sensors, joins, metrics) are what one
types most often, and TOML would make each of them be quoted.
"""

from __future__ import annotations

import tomllib
from typing import Any

__all__ = ["parse_value", "split_items"]


def split_items(text: str) -> list[str]:
    """Split at commas that are not inside brackets or quotes.

    >>> split_items('1,[0, 1],"a,b"')
    ['1', '[0, 1]', '"a,b"']
    """
    items, depth, quote, start = [], 0, "", 0
    for i, ch in enumerate(text):
        if quote:
            if ch == quote:
                quote = ""
        elif ch in "\"'":
            quote = ch
        elif ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
        elif ch == "," and depth == 0:
            items.append(text[start:i])
            start = i + 1
    items.append(text[start:])
    return [item.strip() for item in items]


def parse_value(text: str) -> Any:
    """One value: TOML if it parses as TOML, a list of values in brackets, else a bare string.

    >>> parse_value("100"), parse_value("inf"), parse_value("true"), parse_value("median")
    (100, inf, True, 'median')
    >>> parse_value("[front, rear]"), parse_value('"2d"'), parse_value("[0, 1]")
    (['front', 'rear'], '2d', [0, 1])
    """
    text = text.strip()
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        pass
    if text.startswith("[") and text.endswith("]"):
        inner = text[1:-1].strip()
        return [parse_value(item) for item in split_items(inner)] if inner else []
    return text
