"""``pathrev tree DIR [--safe | --irreversible | --node ID | --depth N] [--json]``: query a tree.

Reads ``DIR/tree.json`` (``DIR`` may also name the file itself). Without a filter it prints a
summary and then every node; ``--safe`` lists the recursively and back-path reversible nodes,
``--irreversible`` the first failure along each path, ``--node ID`` one node with its path
from HOME and the history of its visits, ``--depth N`` the nodes whose sequences have N
actions. ``--json`` prints a JSON list of node records instead (each with ``id``, ``depth``,
``sequence`` and the node's attributes; with ``--node``, also ``path``).
A folder without a tree, an unknown node or an impossible depth exits with status 2.

What is counted: HOME, the empty sequence, is the tree's root and reversible by definition;
it is listed in the table of every node but never counted, so the summary's nodes and safe
nodes are the ``nodes`` and ``safe`` of ``pathrev explore``, ``summary.json`` and
:func:`pathrev.explorer.queries.summary`, and ``--safe`` lists the safe sequences of at least
one action, as :func:`pathrev.explorer.queries.safe` does.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path
from typing import Any

#: Sequences longer than this are shown by their last actions in the table.
SHOW_ACTIONS = 10


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "tree",
        help="query the sequence tree of an explore run (tree.json)",
        description=(
            "Query the tree of action sequences that 'pathrev explore' wrote to DIR/tree.json. "
            "Without a filter: a summary and every node."
        ),
    )
    p.add_argument("dir", metavar="DIR", help="an explore run's folder (or its tree.json)")
    which = p.add_mutually_exclusive_group()
    which.add_argument(
        "--safe", action="store_true", help="nodes both recursively and back-path reversible"
    )
    which.add_argument(
        "--irreversible",
        action="store_true",
        help="the first recursively irreversible node along each path",
    )
    which.add_argument(
        "--node", type=int, metavar="ID", help="one node: its attributes, path and visits"
    )
    which.add_argument(
        "--depth", type=int, metavar="N", help="the nodes whose sequences have N actions"
    )
    p.add_argument("--json", action="store_true", help="print a JSON list of node records")
    p.set_defaults(func=run)


def tree_path(where: str | Path) -> Path:
    """The ``tree.json`` that ``DIR`` names; a clear RecordingError when there is none."""
    from pathrev.errors import RecordingError
    from pathrev.recording import TREE

    where = Path(where)
    if where.is_dir():
        if not (where / TREE).is_file():
            if _kind(where) == "explore":  # a session cut before its end: tree.json comes last
                raise RecordingError(
                    f"{where}: no {TREE} yet: the session stopped before its end (its "
                    "events.jsonl is there); finish it with: "
                    f"pathrev explore --resume --out {where}"
                )
            raise RecordingError(
                f"{where}: this folder holds no tree (no {TREE}; 'pathrev explore' writes one)"
            )
        return where / TREE
    if where.is_file():
        return where
    raise RecordingError(f"{where}: no such folder")


def _kind(folder: Path) -> str | None:
    """The ``kind`` in the session header of ``folder``'s events.jsonl, if it has a readable one."""
    import json

    from pathrev.recording import EVENTS

    try:
        with open(folder / EVENTS, encoding="utf-8") as f:
            header = json.loads(f.readline())
    except (OSError, ValueError):
        return None
    return header.get("kind") if isinstance(header, dict) else None


def run(args: argparse.Namespace) -> int:
    from pathrev.explorer import queries
    from pathrev.explorer.tree import SequenceTree

    tree = SequenceTree.load(tree_path(args.dir))
    if args.node is not None:
        info = queries.node_info(tree, args.node)
        return _emit(format_json([info]) if args.json else format_node(info))
    if args.safe:
        title = "safe (recursively and back-path reversible; HOME not counted)"
        nodes = queries.safe(tree)
    elif args.irreversible:
        title, nodes = "irreversible (first failure along each path)", queries.irreversible(tree)
    elif args.depth is not None:
        title, nodes = f"at depth {args.depth}", queries.at_depth(tree, args.depth)
    else:
        title, nodes = None, None
    recs = queries.records(tree, nodes)
    if args.json:
        return _emit(format_json(recs))
    if title is None:
        head = format_summary(queries.summary(tree)) + "\n"
    else:
        head = f"{len(recs)} node{'s' if len(recs) != 1 else ''} {title}"
    return _emit(head + ("\n" + format_table(recs) if recs else ""))


def _emit(text: str) -> int:
    """Print ``text``; a reader that stops early (``| head``) is not an error."""
    try:
        print(text)
        sys.stdout.flush()
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0


# -- formatting ---------------------------------------------------------------------------------


def _verdict(v: Any) -> str:
    return "-" if v is None else "true" if v else "false"


def _number(v: Any, digits: int = 1) -> str:
    if v is None:
        return "-"
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    return f"{v:.{digits}f}"


def _collisions(obs: dict) -> str:
    """The collisions of one visit (the explorer records their number as ``collisions``)."""
    n = obs.get("collisions")
    return "-" if n is None else str(int(n))


def _pose(p: Any) -> str:
    return "-" if p is None else f"{p[0]:.1f},{p[1]:.1f},{p[2]:.2f}"


def _sequence(seq: list[str]) -> str:
    """The sequence as the table shows it: wheel moves read as turns and distances.

    >>> _sequence(["a5", "a6"]), _sequence(["(1200,1200)", "(-200,200)"])
    ('a5 a6', '96 mm | turn 35°')
    """
    from pathrev.environments.robot import kinematics
    from pathrev.theory.actions import describe

    if not seq:
        return "HOME"
    k = kinematics()
    names = [describe(a, k) for a in seq[-SHOW_ACTIONS:]]
    sep = " | " if any(n != a for n, a in zip(names, seq[-SHOW_ACTIONS:], strict=True)) else " "
    return ("... " if len(seq) > SHOW_ACTIONS else "") + sep.join(names)


COLUMNS = (
    "id",
    "depth",
    "sequence",
    "local",
    "back_path",
    "recursive",
    "d_local",
    "d_back_path",
    "visits",
    "pose",
)


def _row(rec: dict) -> list[str]:
    return [
        str(rec["id"]), str(rec["depth"]), _sequence(rec["sequence"]), _verdict(rec["local"]),
        _verdict(rec["back_path"]), _verdict(rec["recursive"]), _number(rec["d_local"]),
        _number(rec["d_back_path"]), str(rec["visits"]), _pose(rec["pose"]),
    ]  # fmt: skip


def _table(header: tuple[str, ...], rows: list[list[str]]) -> str:
    widths = [
        max(len(h), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(header)
    ]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)).rstrip()]
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    return "\n".join(lines)


def format_json(recs: list[dict]) -> str:
    """A JSON list of records, one record a line (strict JSON: infinite distances as "inf")."""
    from pathrev.recording import dumps

    return "[\n" + ",\n".join(dumps(r) for r in recs) + "\n]"


def format_table(recs: list[dict]) -> str:
    """Node records as an aligned table (untested verdicts and missing numbers as ``-``)."""
    return _table(COLUMNS, [_row(r) for r in recs])


def format_summary(s: dict) -> str:
    """The tree's counts, a few lines (``s`` as :func:`~pathrev.explorer.queries.summary`
    gives it: HOME not counted)."""
    nodes = f"{s['nodes']} node{'s' if s['nodes'] != 1 else ''} besides HOME"
    lines = [
        (
            f"{nodes}, deepest {s['deepest']}, {s['visited']} visited; "
            f"{s['safe']} safe, {s['irreversible']} irreversible (first failures)"
        )
    ]
    for key in ("local", "back_path", "recursive"):
        t = s[key]
        lines.append(f"{key:>10}: {t['true']} true, {t['false']} false, {t['untested']} untested")
    return "\n".join(lines)


def format_node(info: dict) -> str:
    """One node: its attributes, the path from HOME, and the history of its visits."""
    row = dict(zip(COLUMNS, _row(info), strict=True))
    lines = [f"node {info['id']}: {' '.join(info['sequence']) or 'HOME'}"]
    lines += [f"  {k:<12}{row[k]}" for k in COLUMNS if k not in ("id", "sequence")]
    lines += ["", "path from HOME:", _table(COLUMNS, [_row(r) for r in info["path"]])]
    obs = info["observations"]
    lines += ["", f"history: {len(obs)} visit{'s' if len(obs) != 1 else ''}"]
    if obs:
        header = ("run", "local", "d_local", "back_path", "d_back_path", "collisions", "pose")
        rows = [
            [
                str(o.get("run", "-")),
                _verdict(o.get("local")),
                _number(o.get("d_local")),
                _verdict(o.get("back_path")),
                _number(o.get("d_back_path")),
                _collisions(o),
                _pose(o.get("pose")),
            ]
            for o in obs
        ]
        lines.append(_table(header, rows))
    return "\n".join(lines)
