"""Path maps of an exploration in Rerun (thesis Fig. 14–18), built from its events.

A :class:`MapSink` is an observer of the explorer: it is handed every event of a session
(live, as the explorer runs, or read back from ``events.jsonl`` by :func:`render`) and draws:

- ``/map/reversible/...`` and ``/map/irreversible/...`` — two 2D views side by side: the
  sequences whose back-path test holds (globally reversible, Fig. 15) and those whose test
  fails (Fig. 14). Each tested sequence is drawn as the path of its latest run, its last
  segment and end point coloured by the local verdict of its last action: blue reversible,
  red irreversible (the thesis' colours). ``walls`` are the arena's walls and obstacles from
  the scenario, ``home`` the HOME pose, ``territory`` the safe territory: a disc of the
  robot's size around the end of every safe sequence (recursively and back-path reversible).
  ``frontier`` (reversible view): the end points of the safe sequences from which an action
  of the session's set is still untried (a light green ring under the end point).
  ``walls_found`` (irreversible view): the end point of every visit whose local test failed,
  accumulating (an orange ring); ``refusals``: where the predictor refused a novel action (``refusal`` events: ``{"type": "refusal", "run": r, "node": n,
  "action": "a5", "pose": [x, y, heading] | null, "true_pose": [...] | null}``; one with
  neither pose is counted, not drawn).
- ``/tree`` — the sequence tree as a graph, folded so that it stays readable at 10^4 nodes
  (:mod:`pathrev.viz.treeview`), coloured like the maps.
- ``/metrics/...`` — per run: nodes, safe nodes, irreversible frontier, runs with a collision,
  refusals; ``/distances/d_local`` and ``/distances/d_back_path``, the distances of the tests.
- ``/log`` — one line per run.

Positions: the ground truth where the recording has it (the simulator), otherwise the
odometry carried into the arena's frame from the HOME pose. The maps show the arena with
``y`` pointing up (Rerun's 2D views point it down, so ``y`` is negated when logged).
Timeline: ``run``.

What is sent, and when: every ``every`` runs (:func:`snapshot_every`: at most 200 flushes a
session) and at the end. The per-run series are buffered and sent as columns
(``send_columns``). The geometry of the maps lives in *blocks* of runs, one entity each
(``/map/reversible/ends/3``: the sequences last drawn in runs 3B..4B-1); a flush sends only
the blocks that changed since the previous one, as numpy arrays, so each path is sent a
bounded number of times however long the session (a revisited sequence moves to the block of
its new run; a verdict changed by a revisit re-sends its block). The frontier is sent whole
at each flush (numpy, cheap); the tree view every :data:`TREE_SNAPSHOT_FACTOR` flushes and at
the end. The sink keeps the counts (safe nodes, irreversible frontier) and the frontier
current by looking only at the nodes an observation can change, so a run costs the same
early and late in a session. The final picture is the one of a sink that would redraw
everything at the end.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pathrev.environments.robot import RADIUS_MM, kinematics
from pathrev.errors import RecordingError
from pathrev.explorer.tree import SequenceTree
from pathrev.theory.actions import ACTIONS_2D, describe
from pathrev.viz.palette import (
    BLUE,
    FRONTIER,
    GREEN,
    GREY,
    HOME,
    PATH_IRR,
    PATH_REV,
    RED,
    REFUSAL,
    TERRITORY,
    WALL,
    WALL_FOUND,
)
from pathrev.viz.stream import viewer_binary
from pathrev.viz.treeview import layout, log_tree, node_colour  # noqa: F401  (node_colour too)

#: The two map views.
VIEWS = ("reversible", "irreversible")
#: Runs per block of map geometry at least (a block is ``max(BLOCK_RUNS, 4 * every)`` runs).
BLOCK_RUNS = 16
#: The tree view is logged every this many flushes (and at the end): it is drawn whole.
TREE_SNAPSHOT_FACTOR = 10
#: The per-run counts and their colours.
SERIES = (
    ("nodes", GREY),
    ("safe", GREEN),
    ("irreversible_frontier", RED),
    ("collision_runs", (230, 140, 30)),
    ("refusals", REFUSAL),
)


@dataclass(frozen=True)
class Arena:
    """What the maps draw of the world: wall polylines (closed) and the HOME pose."""

    walls: tuple[tuple[tuple[float, float], ...], ...]
    home: tuple[float, float, float]

    @classmethod
    def from_world(cls, world: Any) -> Arena:
        """The arena of a scenario's ``[world]`` spec (a ``WorldSpec``): its boundary, its
        obstacles and its movable objects where they start; HOME's heading in radians."""
        polygons = [world.arena, *world.obstacles, *(m.polygon() for m in world.movables)]
        x, y, heading_deg = world.home
        closed = tuple(
            tuple((float(a), float(b)) for a, b in p) + ((float(p[0][0]), float(p[0][1])),)
            for p in polygons
        )
        return cls(closed, (float(x), float(y), math.radians(heading_deg)))

    def to_world(self, odometry: Sequence[float]) -> tuple[float, float]:
        """An odometry pose (relative to HOME) in the arena's frame."""
        hx, hy, hh = self.home
        x, y = odometry[0], odometry[1]
        c, s = math.cos(hh), math.sin(hh)
        return (hx + c * x - s * y, hy + s * x + c * y)


def _xy(p: Sequence[float]) -> list[float]:
    return [float(p[0]), -float(p[1])]


def blueprint(arena: Arena | None = None):
    """The layout: the two maps side by side over the metrics; the runs and the tree on the right.

    With an ``arena`` both maps frame its walls (20 mm of margin), so they share one scale.
    """
    import rerun.blueprint as rrb
    import rerun.blueprint.archetypes as rrba

    from pathrev.viz.treeview import visual_bounds as tree_bounds

    bounds = None
    if arena is not None and arena.walls:
        xs = [x for poly in arena.walls for x, _ in poly]
        ys = [-y for poly in arena.walls for _, y in poly]
        bounds = rrb.VisualBounds2D(
            x_range=[min(xs) - 20, max(xs) + 20], y_range=[min(ys) - 20, max(ys) + 20]
        )
    every_run = rrb.TimeRangeBoundary.infinite()
    whole_run = {  # every run, however many; the legend where the counts are still low
        "time_ranges": rrb.VisibleTimeRange("run", start=every_run, end=every_run),
        "axis_x": rrba.TimeAxis(view_range=rrb.TimeRange(start=every_run, end=every_run)),
        "plot_legend": rrba.PlotLegend(corner=rrb.Corner2D.LeftTop),
    }
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Horizontal(
                    rrb.Spatial2DView(
                        origin="/map/reversible",
                        name="globally reversible (back path holds)",
                        visual_bounds=bounds,
                    ),
                    rrb.Spatial2DView(
                        origin="/map/irreversible",
                        name="globally irreversible (back path fails)",
                        visual_bounds=bounds,
                    ),
                ),
                rrb.Tabs(
                    rrb.TimeSeriesView(origin="/metrics", name="counts per run", **whole_run),
                    rrb.TimeSeriesView(
                        origin="/distances", name="test distances per run", **whole_run
                    ),
                ),
                row_shares=[2, 1],  # room for the five entries of the counts' legend
            ),
            rrb.Vertical(
                rrb.TextLogView(origin="/log", name="runs"),
                rrb.GraphView(
                    origin="/tree",
                    name="sequence tree",
                    visual_bounds=tree_bounds(),  # the whole tree, whatever its size
                    force_link=rrba.ForceLink(enabled=False),  # the layout is the picture
                    force_many_body=rrba.ForceManyBody(enabled=False),
                    force_position=rrba.ForcePosition(enabled=False),
                    force_collision_radius=rrba.ForceCollisionRadius(enabled=False),
                    force_center=rrba.ForceCenter(enabled=False),
                ),
                row_shares=[1, 3],
            ),
            column_shares=[3, 1],
        ),
        rrb.TimePanel(timeline="run", play_state="following", state="collapsed"),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
    )


class _Blocks:
    """Geometry kept in blocks of ``size`` runs: an item lives in the block of the run that drew
    it last, and a flush re-logs only the blocks that changed since the previous one."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.items: dict[int, dict[int, Any]] = {}
        self.where: dict[int, int] = {}
        self.dirty: set[int] = set()

    def put(self, key: int, run: int, item: Any) -> None:
        """Place (or move) ``key``'s item in the block of ``run``."""
        block = run // self.size
        old = self.where.get(key)
        if old is not None and old != block:
            del self.items[old][key]
            self.dirty.add(old)
        self.items.setdefault(block, {})[key] = item
        self.where[key] = block
        self.dirty.add(block)

    def touch(self, key: int) -> None:
        """``key``'s item looks different now (its verdicts changed): re-log its block."""
        block = self.where.get(key)
        if block is not None:
            self.dirty.add(block)

    def take_dirty(self) -> list[tuple[int, dict[int, Any]]]:
        out = [(b, self.items.get(b, {})) for b in sorted(self.dirty)]
        self.dirty.clear()
        return out


def _points(rows: list) -> np.ndarray:
    return np.asarray(rows, dtype=np.float32).reshape(-1, 2)


def _colours(rows: list) -> np.ndarray:
    return np.asarray(rows, dtype=np.uint8).reshape(-1, 3)


class MapSink:
    """Draws an exploration on a Rerun stream, one event at a time (an explorer observer).

    ``every``: how many runs apart the maps are flushed (:func:`snapshot_every`); ``actions``:
    the session's action set, which decides the frontier (default ``a5``–``a8``).
    """

    def __init__(
        self, rec: Any, arena: Arena, *, every: int = 1, actions: Sequence[str] = ACTIONS_2D
    ) -> None:
        self.rec = rec
        self.arena = arena
        self.every = max(1, int(every))
        self.actions = frozenset(actions)
        self.tree = SequenceTree()
        self.paths: dict[int, np.ndarray] = {}
        self._current: list[tuple[float, float]] = []
        self.runs = 0
        self.collision_runs = 0
        block = max(BLOCK_RUNS, 4 * self.every)
        self._maps = _Blocks(block)
        self._walls = _Blocks(block)
        self._refusals = _Blocks(block)
        self._found = 0  # walls found and refusals drawn so far (their keys)
        self.safe: set[int] = set()
        self.irreversible: set[int] = set()
        self.frontier: set[int] = set()
        self.refusals: dict[int, int] = {}
        self._pending_refusals: set[int] = set()
        self._metrics: list[tuple[int, int, int, int, int]] = []
        self._distances: list[tuple[int, float, float]] = []
        self._lines: list[tuple[int, str, str]] = []
        self._tree_every = TREE_SNAPSHOT_FACTOR * self.every
        self._tree_run = -1  # the run the tree view was last logged at
        self._tree_dirty = False
        self._dirty = False
        self._static()

    # -- the static part ------------------------------------------------------------------------
    def _static(self) -> None:
        import rerun as rr

        walls = [_points([_xy(p) for p in poly]) for poly in self.arena.walls]
        home = _xy(self.arena.home)
        for view in VIEWS:
            if walls:
                self.rec.log(
                    f"/map/{view}/walls",
                    rr.LineStrips2D(walls, colors=[WALL], radii=[3.0], draw_order=5.0),
                    static=True,
                )
            self.rec.log(
                f"/map/{view}/home",
                rr.Points2D([home], colors=[HOME], radii=[10.0], labels=["HOME"], draw_order=40.0),
                static=True,
            )
        for name, colour in SERIES:
            self.rec.log(
                f"/metrics/{name}",
                rr.SeriesLines(colors=[colour], names=[name.replace("_", " ")]),
                static=True,
            )

    # -- events ---------------------------------------------------------------------------------
    def __call__(self, event: dict) -> None:
        kind = event.get("type")
        if kind == "action":
            if event.get("phase") == "forward" and (
                event.get("true_pose") is not None or event.get("pose") is not None
            ):  # a robot without odometry draws no path
                self._current.append(self._point(event))
        elif kind == "run":
            self._current = [self._home_point(event)]
        elif kind == "run_end":
            self._run_end(event)
        elif kind == "refusal":
            self._refusal(event)
        elif kind == "end":
            self.flush(final=True)

    def _home_point(self, event: dict) -> tuple[float, float]:
        truth = event.get("home_true_pose")
        if truth is not None:
            return (float(truth[0]), float(truth[1]))
        return (self.arena.home[0], self.arena.home[1])

    def _point(self, event: dict) -> tuple[float, float]:
        truth = event.get("true_pose")
        if truth is not None:
            return (float(truth[0]), float(truth[1]))
        return self.arena.to_world(event["pose"])

    def _refusal(self, event: dict) -> None:
        """A novel action refused from a node's end point: drawn where the robot was, counted
        for its run (a refusal with neither pose is counted, not drawn)."""
        r = int(event["run"])
        self.refusals[r] = self.refusals.get(r, 0) + 1
        self._pending_refusals.add(r)
        if event.get("true_pose") is not None or event.get("pose") is not None:
            self._refusals.put(self._found, r, _xy(self._point(event)))
            self._found += 1
        self._dirty = True

    def _observe(self, event: dict) -> int | None:
        """Replay a ``run_end`` into the tree and keep the counts, safe set and frontier current
        by looking only at the nodes whose verdicts could have changed."""
        obs = event.get("observation")
        if obs is None:
            return None
        tree = self.tree
        before = len(tree)
        node = tree.extend(event["sequence"])
        if node != event["node"]:
            raise RecordingError(
                f"event {event.get('i')}: run {event['run']} names node {event['node']}, "
                f"the replayed tree gives {node}"
            )
        changed = tree.observe(node, obs)
        touch = {node, *changed, *range(before, len(tree))}
        for n in range(before, len(tree)):
            touch.add(tree.parent(n))  # one action more tried from there
        for n in changed:
            touch.update(tree.children(n).values())  # the frontier of failure may have moved
            self._maps.touch(n)
        for n in touch:
            self._classify(n)
        return node

    def _classify(self, n: int) -> None:
        tree = self.tree
        a = tree[n]
        safe = a["recursive"] is True and a["back_path"] is True
        for members, inside in (
            (self.safe, safe and n != tree.root),
            (
                self.irreversible,
                n != tree.root
                and a["recursive"] is False
                and tree[tree.parent(n)]["recursive"] is not False,
            ),
            (
                self.frontier,
                safe and len(self.actions.intersection(tree.children(n))) < len(self.actions),
            ),
        ):
            if inside:
                members.add(n)
            else:
                members.discard(n)

    def _run_end(self, event: dict) -> None:
        r = int(event["run"])
        node = self._observe(event)
        self.runs = r + 1
        self.collision_runs += int(event.get("collisions", 0) > 0)
        obs = event.get("observation")
        if node is not None and obs is not None:
            path = _points([_xy(p) for p in self._current])
            self.paths[node] = path
            self._maps.put(node, r, node)
            if obs.get("local") is False:
                where = obs.get("true_pose")
                if where is not None:
                    point = _xy(where)
                elif obs.get("pose") is not None:
                    point = _xy(self.arena.to_world(obs["pose"]))
                else:
                    point = [float(v) for v in path[-1]]
                self._walls.put(self._found, r, point)
                self._found += 1
            self._distances.append((r, float(obs["d_local"]), float(obs["d_back_path"])))
            seq = _sequence(event["sequence"])
            yes = {True: "holds", False: "fails"}
            self._lines.append(
                (
                    r,
                    (
                        f"run {r}: node {node} [{seq}] local {yes[obs['local']]} "
                        f"(d={obs['d_local']:.0f}), back path {yes[obs['back_path']]} "
                        f"(d={obs['d_back_path']:.0f}), collisions {event.get('collisions', 0)}"
                    ),
                    "INFO" if obs["back_path"] else "WARN",
                )
            )
        self._metrics.append(
            (r, len(self.tree) - 1, len(self.safe), len(self.irreversible), self.collision_runs)
        )
        self._pending_refusals.add(r)
        self._dirty = self._tree_dirty = True
        if self.runs % self.every == 0:
            self.flush()

    # -- sending --------------------------------------------------------------------------------
    def flush(self, final: bool = False) -> None:
        """Send what changed since the last flush: the buffered series, the blocks of the maps
        that changed, the frontier; the tree view every ``TREE_SNAPSHOT_FACTOR`` flushes and
        at the end (``final``)."""
        if self._dirty:
            self._dirty = False
            self.rec.set_time("run", sequence=max(self.runs - 1, 0))
            self._send_series()
            self._send_maps()
            self._send_found()
        if self._tree_dirty and (final or self.runs - self._tree_run >= self._tree_every):
            self._tree_dirty = False
            self._tree_run = self.runs
            self.rec.set_time("run", sequence=max(self.runs - 1, 0))
            log_tree(self.rec, self.tree, self.frontier)

    def _send_series(self) -> None:
        import rerun as rr

        rec = self.rec
        if self._metrics:
            cols = np.asarray(self._metrics, dtype=np.int64)
            index = [rr.TimeColumn("run", sequence=cols[:, 0])]
            for k, name in enumerate(("nodes", "safe", "irreversible_frontier", "collision_runs")):
                rec.send_columns(
                    f"/metrics/{name}",
                    indexes=index,
                    columns=rr.Scalars.columns(scalars=cols[:, k + 1]),
                )
            self._metrics.clear()
        if self._pending_refusals:
            runs = sorted(self._pending_refusals)
            rec.send_columns(
                "/metrics/refusals",
                indexes=[rr.TimeColumn("run", sequence=runs)],
                columns=rr.Scalars.columns(scalars=[self.refusals.get(r, 0) for r in runs]),
            )
            self._pending_refusals.clear()
        if self._distances:
            cols = np.asarray(self._distances, dtype=np.float64)
            index = [rr.TimeColumn("run", sequence=cols[:, 0].astype(np.int64))]
            for k, name in enumerate(("d_local", "d_back_path")):
                rec.send_columns(
                    f"/distances/{name}",
                    indexes=index,
                    columns=rr.Scalars.columns(scalars=cols[:, k + 1]),
                )
            self._distances.clear()
        if self._lines:
            rec.send_columns(
                "/log",
                indexes=[rr.TimeColumn("run", sequence=[r for r, _, _ in self._lines])],
                columns=rr.TextLog.columns(
                    text=[t for _, t, _ in self._lines], level=[lv for _, _, lv in self._lines]
                ),
            )
            self._lines.clear()

    def _send_maps(self) -> None:
        import rerun as rr

        rec, tree = self.rec, self.tree
        for block, members in self._maps.take_dirty():
            bodies: dict[str, list] = {v: [] for v in VIEWS}
            lasts: dict[str, list] = {v: [] for v in VIEWS}
            colours: dict[str, list] = {v: [] for v in VIEWS}
            territory = []
            for node in sorted(members):
                a = tree[node]
                path = self.paths[node]
                if a["back_path"] is None or len(path) < 2:
                    continue
                view = "reversible" if a["back_path"] else "irreversible"
                if len(path) >= 3:
                    bodies[view].append(path[:-1])
                lasts[view].append(path[-2:])
                colours[view].append(BLUE if a["local"] else RED)
                if a["recursive"] is True and a["back_path"] is True:
                    territory.append(path[-1])
            for view in VIEWS:
                base = f"/map/{view}"
                body = PATH_REV if view == "reversible" else PATH_IRR
                last = np.asarray(lasts[view], dtype=np.float32).reshape(-1, 2, 2)
                cols = _colours(colours[view])
                rec.log(
                    f"{base}/paths/{block}",
                    rr.LineStrips2D(bodies[view], colors=[body], radii=[0.8], draw_order=10.0),
                )
                rec.log(
                    f"{base}/last/{block}",
                    rr.LineStrips2D(last, colors=cols, radii=[1.4], draw_order=20.0),
                )
                rec.log(
                    f"{base}/ends/{block}",
                    rr.Points2D(last[:, 1], colors=cols, radii=[2.5], draw_order=30.0),
                )
            rec.log(
                f"/map/reversible/territory/{block}",
                rr.Points2D(
                    _points(territory), colors=[TERRITORY], radii=[RADIUS_MM], draw_order=0.0
                ),
            )
        frontier = [self.paths[n][-1] for n in sorted(self.frontier) if n in self.paths]
        rec.log(
            "/map/reversible/frontier",
            rr.Points2D(_points(frontier), colors=[FRONTIER], radii=[4.0], draw_order=15.0),
        )

    def _send_found(self) -> None:
        import rerun as rr

        for blocks, entity, colour, radius in (
            (self._walls, "/map/irreversible/walls_found", WALL_FOUND, 3.0),
            (self._refusals, "/map/irreversible/refusals", REFUSAL, 5.0),
        ):
            for block, members in blocks.take_dirty():
                points = _points([members[k] for k in sorted(members)])
                self.rec.log(
                    f"{entity}/{block}",
                    rr.Points2D(points, colors=[colour], radii=[radius], draw_order=25.0),
                )

    def close(self) -> None:
        self.flush(final=True)


def tree_layout(tree) -> dict[int, tuple[float, float]]:
    """A layered layout: ``y`` the depth, ``x`` the leaves in depth-first order (no recursion).

    >>> from pathrev.explorer.tree import SequenceTree
    >>> t = SequenceTree(); a = t.child(t.root, "a5"); b = t.child(t.root, "a6"); c = t.child(a, "a7")
    >>> sorted(tree_layout(t).items())
    [(0, (0.5, 0)), (1, (0.0, 1)), (2, (1.0, 1)), (3, (0.0, 2))]
    """
    return layout(tree.root, lambda n: [c for _, c in sorted(tree.children(n).items())])


def arena_of(header: dict) -> Arena:
    """The arena of a recording, from the scenario its header carries."""
    return Arena.from_world(_scenario(header).world)


def actions_of(header: dict) -> tuple[str, ...]:
    """The action set of a recorded exploration: the one its environment declared (the
    header's ``options.actions``), else its scenario's ``[explore]`` actions."""
    declared = (header.get("options") or {}).get("actions")
    if declared:
        return tuple(str(a) for a in declared)
    spec = _scenario(header).explore
    return tuple(spec.actions) if spec is not None else ACTIONS_2D


def _scenario(header: dict):
    from pathrev.scenarios import from_dict

    return from_dict(header["scenario"], header.get("scenario_source", "<recorded scenario>"))


def render(
    header: dict,
    events: Iterable[dict],
    path: str | Path,
    *,
    connect: str | None = None,
) -> Path:
    """Write the maps of a recorded exploration to ``path`` (a ``session.rrd``); ``connect``
    also streams them to a running viewer. The same :class:`MapSink` draws a live session.

    An event the sink cannot draw (a key missing, a value of the wrong kind) is a
    :class:`~pathrev.errors.RecordingError` naming it, and ``path`` is left as it was.
    """
    from pathrev.viz.stream import open_stream

    events = list(events)
    runs = sum(1 for e in events if e.get("type") == "run_end")
    try:
        arena, actions = arena_of(header), actions_of(header)
    except (KeyError, TypeError, ValueError) as exc:
        raise RecordingError(f"the recording's header holds no usable scenario ({exc})") from None
    with open_stream(
        path, recording_id=header.get("recording_id"), blueprint=blueprint(arena), connect=connect
    ) as stream:
        sink = MapSink(stream.rec, arena, every=snapshot_every(runs), actions=actions)
        for e in events:
            try:
                sink(e)
            except RecordingError:
                raise
            except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
                raise RecordingError(
                    f"event {e.get('i')} ({e.get('type')!r}) cannot be drawn: "
                    f"{type(exc).__name__} {exc}"
                ) from None
        sink.close()
    return Path(path)


def snapshot_every(runs: int, snapshots: int = 200) -> int:
    """How many runs apart the sink flushes so that a session has at most ``snapshots`` flushes.

    >>> snapshot_every(150), snapshot_every(1000)
    (1, 5)
    """
    return max(1, math.ceil(runs / snapshots))


#: How to install what a headless screenshot needs, on Debian or Ubuntu.
VULKAN_FIX = "apt-get install libvulkan1 mesa-vulkan-drivers"


def screenshot_missing() -> str | None:
    """What a headless screenshot lacks on this machine, said in a few words; ``None`` when
    the viewer and a Vulkan driver (a loader and at least one ICD) are all there."""
    import ctypes.util
    import glob

    if viewer_binary() is None:
        return "the Rerun viewer is not installed (it ships with rerun-sdk)"
    if ctypes.util.find_library("vulkan") is None:
        return f"no Vulkan loader (Debian/Ubuntu: {VULKAN_FIX})"
    icds = ("/usr/share/vulkan/icd.d/*.json", "/etc/vulkan/icd.d/*.json")
    if not any(glob.glob(pattern) for pattern in icds):
        return f"no Vulkan driver (Debian/Ubuntu: {VULKAN_FIX})"
    return None


def check_screenshot() -> None:
    """Raise :class:`~pathrev.errors.PathrevError` (one line, with the fix) when a screenshot
    cannot be taken here; callers check before they write anything."""
    from pathrev.errors import PathrevError

    missing = screenshot_missing()
    if missing is not None:
        raise PathrevError(f"cannot take a screenshot: {missing}")


def screenshot(
    rrd: str | Path,
    png: str | Path,
    *,
    size: str = "1280x800",
    settle: float = 12.0,
    timeout: float = 60.0,
    until: Callable[[Path], bool] | None = None,
) -> Path:
    """Open ``rrd`` in a headless native viewer and save what it shows to ``png``.

    Needs a Vulkan driver; without a GPU, Mesa's software one (Debian: ``mesa-vulkan-drivers
    libvulkan1``). The viewer listens on a free loopback port only and is stopped afterwards.
    ``settle`` seconds pass between the end of loading and the picture, so that the viewer's
    start-up notices have faded. With ``until``, the picture is taken again (every half
    second, within ``timeout`` seconds more) until ``until(png)`` holds: a test waits for what
    it looks for to be drawn, as a slow renderer on a loaded machine may take longer than
    ``settle``; the last picture stays when the time runs out. Raises
    :class:`~pathrev.errors.PathrevError` when the viewer cannot start or does not answer.
    """
    import socket
    import subprocess
    import time

    from rerun.experimental import ViewerClient

    from pathrev.errors import PathrevError

    check_screenshot()
    exe = viewer_binary()
    rrd, png = Path(rrd).resolve(), Path(png).resolve()
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    cmd = [
        str(exe),
        "--headless",
        "--renderer",
        "vulkan",
        "--window-size",
        size,
        "--bind",
        "127.0.0.1",
        "--port",
        str(port),
        str(rrd),
    ]
    proc = subprocess.Popen(
        cmd,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    deadline = time.monotonic() + timeout
    try:
        client = None
        while True:
            if proc.poll() is not None:
                err = proc.stderr.read().decode(errors="replace").strip().splitlines()
                why = err[-1] if err else proc.returncode
                raise PathrevError(
                    f"cannot take a screenshot: the viewer stopped ({why}); it needs a working "
                    f"Vulkan driver (Debian/Ubuntu: {VULKAN_FIX})"
                )
            if time.monotonic() > deadline:
                raise PathrevError(
                    "cannot take a screenshot: the viewer did not load the recording in time"
                )
            try:
                client = client or ViewerClient.connect(f"rerun+http://127.0.0.1:{port}/proxy")
                state = client.get_state()
                if not state.loading and any(r.timelines for r in state.recordings):
                    break
            except Exception:  # noqa: BLE001 — not listening yet (the client raises several kinds)
                client = None
            time.sleep(0.2)
        time.sleep(settle)
        png.parent.mkdir(parents=True, exist_ok=True)
        client.save_screenshot(str(png))
        drawn_by = time.monotonic() + timeout
        while until is not None and not until(png) and time.monotonic() < drawn_by:
            time.sleep(0.5)
            client.save_screenshot(str(png))
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(10)
        proc.stderr.close()
    if not png.exists():
        raise PathrevError(f"cannot take a screenshot: the viewer wrote no {png.name}")
    return png


def _sequence(names: Sequence[str]) -> str:
    """A run's sequence as the log line shows it: wheel moves as turns and distances.

    >>> _sequence(["a5", "a6"]), _sequence(["(1200,1200)", "(-200,200)"])
    ('a5 a6', '96 mm | turn 35°')
    """
    k = kinematics()
    shown = [describe(a, k) for a in names]
    return (" | " if shown != list(names) else " ").join(shown)
