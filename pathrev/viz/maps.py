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
- ``/tree`` — the sequence tree as a graph (``rr.GraphNodes``/``rr.GraphEdges``), laid out by
  depth, coloured like the maps (green safe, blue locally reversible only, red irreversible).
- ``/metrics/...`` — per run: nodes, safe nodes, irreversible frontier, runs with a collision;
  ``/distances/d_local`` and ``/distances/d_back_path``, the distances of the run's tests.
- ``/log`` — one line per run.

Positions: the ground truth where the recording has it (the simulator), otherwise the
odometry carried into the arena's frame from the HOME pose. The maps show the arena with
``y`` pointing up (Rerun's 2D views point it down, so ``y`` is negated when logged).
Timeline: ``run``. The whole map is re-logged every ``every`` runs and at the end, so a
session of any length gives a file of bounded size per snapshot.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pathrev.environments.robot import RADIUS_MM
from pathrev.explorer.session import TreeReplay
from pathrev.viz.stream import viewer_binary  # noqa: F401  (re-exported: the screenshot uses it)

BLUE = (40, 110, 230)
RED = (220, 40, 40)
GREEN = (40, 170, 70)
GREY = (150, 150, 160)
PATH_REV = (120, 150, 200)
PATH_IRR = (200, 140, 140)
WALL = (210, 210, 210)
HOME = (250, 200, 40)
TERRITORY = (40, 170, 70, 70)

#: The two map views.
VIEWS = ("reversible", "irreversible")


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

    bounds = None
    if arena is not None and arena.walls:
        xs = [x for poly in arena.walls for x, _ in poly]
        ys = [-y for poly in arena.walls for _, y in poly]
        bounds = rrb.VisualBounds2D(
            x_range=[min(xs) - 20, max(xs) + 20], y_range=[min(ys) - 20, max(ys) + 20]
        )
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
                    rrb.TimeSeriesView(origin="/metrics", name="counts per run"),
                    rrb.TimeSeriesView(origin="/distances", name="test distances per run"),
                ),
                row_shares=[3, 1],
            ),
            rrb.Vertical(
                rrb.TextLogView(origin="/log", name="runs"),
                rrb.GraphView(origin="/tree", name="sequence tree"),
                row_shares=[1, 3],
            ),
            column_shares=[3, 1],
        ),
        rrb.TimePanel(timeline="run", play_state="following", state="collapsed"),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
    )


class MapSink:
    """Draws an exploration on a Rerun stream, one event at a time (an explorer observer)."""

    def __init__(self, rec: Any, arena: Arena, *, every: int = 1) -> None:
        self.rec = rec
        self.arena = arena
        self.every = max(1, int(every))
        self.replay = TreeReplay()
        self.paths: dict[int, list[tuple[float, float]]] = {}
        self._current: list[tuple[float, float]] = []
        self._truth = False
        self.runs = 0
        self.collision_runs = 0
        self._dirty = False
        self._static()

    # -- the static part ------------------------------------------------------------------------
    def _static(self) -> None:
        import rerun as rr

        walls = [[_xy(p) for p in poly] for poly in self.arena.walls]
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
        for name, colour in (
            ("nodes", GREY),
            ("safe", GREEN),
            ("irreversible_frontier", RED),
            ("collision_runs", (230, 140, 30)),
        ):
            self.rec.log(
                f"/metrics/{name}",
                rr.SeriesLines(colors=[colour], names=[name.replace("_", " ")]),
                static=True,
            )

    # -- events ---------------------------------------------------------------------------------
    def __call__(self, event: dict) -> None:
        kind = event.get("type")
        if kind == "run":
            self._current = [self._home_point(event)]
        elif kind == "action" and event.get("phase") == "forward":
            self._current.append(self._point(event))
        elif kind == "run_end":
            self._run_end(event)
        elif kind == "end":
            self.flush()

    def _home_point(self, event: dict) -> tuple[float, float]:
        truth = event.get("home_true_pose")
        if truth is not None:
            self._truth = True
            return (truth[0], truth[1])
        return tuple(self.arena.home[:2])

    def _point(self, event: dict) -> tuple[float, float]:
        if event.get("true_pose") is not None:
            return (event["true_pose"][0], event["true_pose"][1])
        return self.arena.to_world(event["pose"])

    def _run_end(self, event: dict) -> None:
        import rerun as rr

        r = int(event["run"])
        node = self.replay.apply(event)
        if node is not None:
            self.paths[node] = self._current
        self.runs = r + 1
        self.collision_runs += int(event.get("collisions", 0) > 0)
        rec = self.rec
        rec.set_time("run", sequence=r)
        obs = event.get("observation")
        if obs is not None:
            rec.log("/distances/d_local", rr.Scalars([float(obs["d_local"])]))
            rec.log("/distances/d_back_path", rr.Scalars([float(obs["d_back_path"])]))
            seq = " ".join(event["sequence"])
            yes = {True: "holds", False: "fails"}
            rec.log(
                "/log",
                rr.TextLog(
                    f"run {r}: node {node} [{seq}] local {yes[obs['local']]} (d={obs['d_local']:.0f}), "
                    f"back path {yes[obs['back_path']]} (d={obs['d_back_path']:.0f}), "
                    f"collisions {event.get('collisions', 0)}",
                    level="INFO" if obs["back_path"] else "WARN",
                ),
            )
        counts = self.replay.counts()
        rec.log("/metrics/nodes", rr.Scalars([counts["nodes"]]))
        rec.log("/metrics/safe", rr.Scalars([counts["safe"]]))
        rec.log("/metrics/irreversible_frontier", rr.Scalars([counts["irreversible_frontier"]]))
        rec.log("/metrics/collision_runs", rr.Scalars([self.collision_runs]))
        self._dirty = True
        if self.runs % self.every == 0:
            self.flush()

    # -- the maps -------------------------------------------------------------------------------
    def flush(self) -> None:
        """Log the maps and the tree as they are now (at the current run)."""
        if not self._dirty:
            return
        import rerun as rr

        self._dirty = False
        rec = self.rec
        tree = self.replay.tree
        bodies: dict[str, list] = {v: [] for v in VIEWS}
        lasts: dict[str, list] = {v: [] for v in VIEWS}
        last_colours: dict[str, list] = {v: [] for v in VIEWS}
        ends: dict[str, list] = {v: [] for v in VIEWS}
        territory = []
        for node, path in sorted(self.paths.items()):
            attrs = tree.attrs(node)
            if attrs.get("back_path") is None or len(path) < 2:
                continue
            view = "reversible" if attrs["back_path"] else "irreversible"
            colour = BLUE if attrs.get("local") else RED
            pts = [_xy(p) for p in path]
            bodies[view].append(pts[:-1])
            lasts[view].append(pts[-2:])
            last_colours[view].append(colour)
            ends[view].append((pts[-1], colour))
            if attrs.get("recursive") is True and attrs.get("back_path") is True:
                territory.append(pts[-1])
        for view in VIEWS:
            base = f"/map/{view}"
            body_colour = PATH_REV if view == "reversible" else PATH_IRR
            rec.log(
                f"{base}/paths",
                rr.LineStrips2D(
                    [b for b in bodies[view] if len(b) >= 2] or [],
                    colors=[body_colour],
                    radii=[0.8],
                    draw_order=10.0,
                ),
            )
            rec.log(
                f"{base}/last",
                rr.LineStrips2D(
                    lasts[view], colors=last_colours[view] or None, radii=[1.4], draw_order=20.0
                ),
            )
            rec.log(
                f"{base}/ends",
                rr.Points2D(
                    [p for p, _ in ends[view]],
                    colors=[c for _, c in ends[view]] or None,
                    radii=[2.5],
                    draw_order=30.0,
                ),
            )
        rec.log(
            "/map/reversible/territory",
            rr.Points2D(territory, colors=[TERRITORY], radii=[RADIUS_MM], draw_order=0.0),
        )
        self._log_tree()

    def _log_tree(self) -> None:
        import rerun as rr

        tree = self.replay.tree
        ids, labels, colours, positions = [], [], [], []
        for node, (x, y) in tree_layout(tree).items():
            attrs = tree.attrs(node)
            ids.append(str(node))
            seq = attrs.get("sequence") or []
            labels.append(seq[-1] if seq else "HOME")
            colours.append(node_colour(attrs, node == tree.root))
            positions.append([x * 12.0, y * 30.0])
        edges = [(str(a), str(b)) for a, b in tree.G.edges()]
        self.rec.log(
            "/tree",
            rr.GraphNodes(
                ids,
                labels=labels,
                colors=colours,
                positions=positions,
                radii=[6.0],
                show_labels=False,
            ),
        )
        self.rec.log("/tree", rr.GraphEdges(edges, graph_type="directed"))

    def close(self) -> None:
        self.flush()


def node_colour(attrs: dict, root: bool = False) -> tuple[int, int, int]:
    """Green safe, red irreversible, blue locally reversible only, grey untested; HOME yellow."""
    if root:
        return HOME
    if attrs.get("recursive") is True and attrs.get("back_path") is True:
        return GREEN
    if attrs.get("recursive") is False or attrs.get("local") is False:
        return RED
    if attrs.get("back_path") is False:
        return BLUE
    return GREY


def tree_layout(tree) -> dict[int, tuple[float, float]]:
    """A layered layout: ``y`` the depth, ``x`` the leaves in depth-first order (no recursion).

    >>> from pathrev.explorer.tree import SequenceTree
    >>> t = SequenceTree(); a = t.child(t.root, "a5"); b = t.child(t.root, "a6"); c = t.child(a, "a7")
    >>> sorted(tree_layout(t).items())
    [(0, (0.5, 0)), (1, (0.0, 1)), (2, (1.0, 1)), (3, (0.0, 2))]
    """
    pos: dict[int, tuple[float, float]] = {}
    leaf = 0
    stack: list[tuple[int, int, bool]] = [(tree.root, 0, False)]
    while stack:
        node, depth, done = stack.pop()
        kids = [c for _, c in sorted(tree.children(node).items())]
        if done or not kids:
            if kids:
                xs = [pos[c][0] for c in kids]
                pos[node] = ((min(xs) + max(xs)) / 2, depth)
            else:
                pos[node] = (float(leaf), depth)
                leaf += 1
            continue
        stack.append((node, depth, True))
        for c in reversed(kids):
            stack.append((c, depth + 1, False))
    return pos


def arena_of(header: dict) -> Arena:
    """The arena of a recording, from the scenario its header carries."""
    from pathrev.scenarios import from_dict

    scenario = from_dict(header["scenario"], header.get("scenario_source", "<recorded scenario>"))
    return Arena.from_world(scenario.world)


def render(
    header: dict,
    events: Iterable[dict],
    path: str | Path,
    *,
    connect: str | None = None,
) -> Path:
    """Write the maps of a recorded exploration to ``path`` (a ``session.rrd``); ``connect``
    also streams them to a running viewer."""
    from pathrev.viz.stream import open_stream

    events = list(events)
    runs = sum(1 for e in events if e.get("type") == "run_end")
    arena = arena_of(header)
    with open_stream(
        path, recording_id=header.get("recording_id"), blueprint=blueprint(arena), connect=connect
    ) as stream:
        sink = MapSink(stream.rec, arena, every=snapshot_every(runs))
        for e in events:
            sink(e)
        sink.close()
    return Path(path)


def snapshot_every(runs: int, snapshots: int = 200) -> int:
    """How many runs apart full map snapshots are taken so a session has at most ``snapshots``.

    >>> snapshot_every(150), snapshot_every(1000)
    (1, 5)
    """
    return max(1, math.ceil(runs / snapshots))


def screenshot(
    rrd: str | Path,
    png: str | Path,
    *,
    size: str = "1280x800",
    settle: float = 12.0,
    timeout: float = 60.0,
) -> Path:
    """Open ``rrd`` in a headless native viewer and save what it shows to ``png``.

    Needs a Vulkan driver; without a GPU, Mesa's software one (Debian: ``mesa-vulkan-drivers
    libvulkan1``). The viewer listens on a free loopback port only and is stopped afterwards.
    ``settle`` seconds pass between the end of loading and the picture, so that the viewer's
    start-up notices have faded. Raises :class:`~pathrev.errors.PathrevError` when the viewer
    cannot start or does not answer.
    """
    import socket
    import subprocess
    import time

    from rerun.experimental import ViewerClient

    from pathrev.errors import PathrevError

    exe = viewer_binary()
    if exe is None:
        raise PathrevError("cannot take a screenshot: the Rerun viewer is not installed")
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
                raise PathrevError(
                    f"cannot take a screenshot: the viewer stopped ({err[-1] if err else proc.returncode})"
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
