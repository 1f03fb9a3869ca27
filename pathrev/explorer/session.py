"""An exploration session on disk: ``events.jsonl`` recorded, ``tree.json`` derived from it.

The header of an exploration recording::

    {"type": "session", "version": 1, "kind": "explore", "seed": S, "runs": N,
     "scenario": {...parsed TOML...}, "scenario_source": "...", "options": {...},
     "recording_id": "..."}

and its events, per run ``r`` (see :mod:`pathrev.explorer.explorer`): one ``run`` (the node
and its sequence), one ``action`` per executed action (``phase`` ``forward`` or ``reverse``,
wheel travel, collision, odometry ``pose`` and ``true_pose``), two ``test`` events (``local``
and ``back_path``: distance, threshold, verdict, the two states compared) and one ``run_end``
carrying the node's ``observation``. On a robot's port, ``line`` events record the faults of
the serial line (silence, garbled replies, reboots) as they happen. ``resume`` marks where an interrupted session was
continued; ``end`` closes a finished one.

The tree is rebuilt from the ``run_end`` events alone (:func:`replay`): each observation is
replayed, in order, into a fresh :class:`~pathrev.explorer.tree.SequenceTree`. A run that was
cut by a kill has no ``run_end``; it is run again on resume from the same random numbers, so
the rebuilt tree equals the one of an uninterrupted session.
"""

from __future__ import annotations

import uuid
from collections.abc import Iterable, Sequence
from pathlib import Path

from pathrev.errors import RecordingError
from pathrev.explorer import queries
from pathrev.explorer.tree import SequenceTree
from pathrev.recording import EVENTS, TREE, EventLog, read_events

KIND = "explore"


class TreeReplay:
    """Rebuilds a tree from ``run_end`` events, one at a time (the maps use it live too)."""

    def __init__(self) -> None:
        self.tree = SequenceTree()

    def apply(self, event: dict) -> int | None:
        """Replay one event; returns the node a ``run_end`` observed (``None`` otherwise)."""
        if event.get("type") != "run_end" or event.get("observation") is None:
            return None
        node = self.tree.extend(event["sequence"])
        if node != event["node"]:
            raise RecordingError(
                f"event {event.get('i')}: run {event['run']} names node {event['node']}, "
                f"the replayed tree gives {node}"
            )
        self.tree.observe(node, event["observation"])
        return node

    def counts(self) -> dict[str, int]:
        """Nodes (HOME excluded), safe nodes and the irreversible frontier, now."""
        return counts(self.tree)


def counts(tree: SequenceTree) -> dict[str, int]:
    """``{"nodes", "safe", "irreversible_frontier"}`` of a tree (HOME not counted)."""
    return {
        "nodes": tree.G.number_of_nodes() - 1,
        "safe": len([n for n in queries.safe(tree) if n != tree.root]),
        "irreversible_frontier": len(queries.irreversible(tree)),
    }


def replay(events: Iterable[dict]) -> SequenceTree:
    """The tree a session's events describe."""
    r = TreeReplay()
    for e in events:
        r.apply(e)
    return r.tree


def completed_runs(events: Sequence[dict]) -> int:
    """The number of the first run with no ``run_end``: where a resumed session continues."""
    done = -1
    for e in events:
        if e.get("type") == "run_end":
            done = max(done, int(e["run"]))
    return done + 1


def make_header(*, seed: int, runs: int, scenario, options: dict) -> dict:
    """The header of a new exploration recording."""
    return {
        "kind": KIND,
        "seed": int(seed),
        "runs": int(runs),
        "scenario": scenario.raw,
        "scenario_source": scenario.source,
        "options": dict(options),
        "recording_id": str(uuid.uuid4()),
    }


def write_tree(directory: Path | str, events: Iterable[dict] | None = None) -> SequenceTree:
    """Derive ``tree.json`` from the folder's ``events.jsonl`` (atomically); returns the tree."""
    directory = Path(directory)
    if events is None:
        _, events = read_events(directory / EVENTS)
    tree = replay(events)
    tree.save(directory / TREE)
    return tree


def read_session(directory: Path | str) -> tuple[dict, list[dict]]:
    """The header and events of the exploration in ``directory``, read only (nothing changes).

    No recording, or one that is not an exploration, is a :class:`RecordingError`.
    """
    path = Path(directory) / EVENTS
    if not path.exists() or path.stat().st_size == 0:
        raise RecordingError(f"{directory}: nothing to resume ({EVENTS} is missing or empty)")
    header, events = read_events(path)
    if header.get("kind") != KIND:
        raise RecordingError(f"{path}: a {header.get('kind')!r} recording, not an exploration")
    return header, events


def open_session(
    directory: Path | str, header: dict | None, *, resume: bool
) -> tuple[EventLog, dict, list[dict]]:
    """Create (``header`` given) or resume the recording in ``directory``.

    Resuming a folder with no recording, or one that is not an exploration, is a
    :class:`RecordingError`.
    """
    path = Path(directory) / EVENTS
    if resume:
        if not path.exists() or path.stat().st_size == 0:
            raise RecordingError(f"{directory}: nothing to resume ({EVENTS} is missing or empty)")
        log, header, events = EventLog.resume(path)
        if header.get("kind") != KIND:
            log.close()
            raise RecordingError(f"{path}: a {header.get('kind')!r} recording, not an exploration")
        return log, header, events
    assert header is not None
    return EventLog.create(path, header), header, []


def summarize(header: dict, events: Sequence[dict], tree: SequenceTree) -> dict:
    """``summary.json`` of an exploration: runs, tree counts, collisions, the tests' outcomes."""
    ends = {}
    for e in events:
        if e.get("type") == "run_end":
            ends[int(e["run"])] = e  # a run done again after a resume: the last one counts
    done = [ends[r] for r in sorted(ends)]
    tested = [e["observation"] for e in done if e.get("observation")]
    return {
        "kind": KIND,
        "seed": header.get("seed"),
        "runs": len(done),
        "territorial": bool(header.get("options", {}).get("territorial", False)),
        **counts(tree),
        "collision_runs": sum(1 for e in done if e.get("collisions", 0) > 0),
        "collisions": sum(int(e.get("collisions", 0)) for e in done),
        "local_holds": sum(1 for o in tested if o.get("local")),
        "back_path_holds": sum(1 for o in tested if o.get("back_path")),
        "max_depth": max((len(e["sequence"]) for e in done), default=0),
        "line_faults": line_faults(events),
    }


def line_faults(events: Iterable[dict]) -> dict[str, int]:
    """How many faults of each kind a robot's serial line had (``"line"`` events).

    >>> line_faults([{"type": "line", "fault": "reboot"}, {"type": "run"}])
    {'reboot': 1}
    """
    out: dict[str, int] = {}
    for e in events:
        if e.get("type") == "line":
            out[e["fault"]] = out.get(e["fault"], 0) + 1
    return out
