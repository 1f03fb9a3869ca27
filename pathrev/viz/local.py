"""The Rerun view of a local 1D/2D run: success rates, sensors, collisions, the robot's path.

Entities, all on one ``step`` timeline (the index of the executed action):

- ``/metrics/<NAME>/success_rate`` — each predictor's success rate over each window of
  ``window`` steps (thesis Fig. 8–13, whose x axis counts actions), scoring the scored actions
  among them, logged at the window's last step; an abstention counts as a miss. The summary's
  ``windows``.
- ``/balanced_accuracy/<NAME>`` — beside it, the balanced accuracy of the same windows
  (:func:`pathrev.predictors.scores.score`; a constant predictor sits at 0.5), where a
  window holds both outcomes or at least one.
- ``/sensors/front``, ``/sensors/rear``, ``/sensors/left``, ``/sensors/right`` — the logical
  sensors after each action.
- ``/collisions/events`` (a point at 1 for each collided action) and
  ``/collisions/per_100_actions``.
- ``/map/trail`` (the robot's centre after each action: ground truth where known, else
  odometry) and ``/map/collisions`` (where actions collided), in mm, one point per step; the
  map view shows every point up to the time cursor, over ``/map/walls``.
- ``/events`` — faults (one line where a jam or a reboot starts) and censor refusals, as text.

:class:`LocalSink` is an observer of the Switch: it buffers rows and sends them in columns
(``send_columns``) every ``batch`` actions, so the same code serves a live run (the viewer
updates every batch) and :func:`render`, which rebuilds ``session.rrd`` from the events.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from pathrev.environments.robot import LOGICAL_SENSORS
from pathrev.errors import ScenarioError
from pathrev.predictors.scores import score

#: Colours of the predictors' series (RGB), by name; others get a fixed fallback.
COLORS: dict[str, tuple[int, int, int]] = {
    "IRR": (31, 119, 180), "IRR-strong": (23, 190, 207), "REW": (255, 127, 14),
    "REW2": (214, 39, 40), "RL": (44, 160, 44), "RL2": (148, 103, 189),
    "MAJ": (140, 86, 75), "RND": (127, 127, 127),
}  # fmt: skip
SCORED = ("action", "counter")


def blueprint(names: Sequence[str] = ()) -> Any:
    """The layout: success rates large on the left; sensors, collisions and the map on the right.

    The time series show the whole run whatever the time cursor; the map shows the trail up to
    the cursor.
    """
    import rerun.blueprint as rrb

    def whole(origin: str, name: str):
        return rrb.TimeSeriesView(
            origin=origin,
            name=name,
            axis_x=rrb.archetypes.TimeAxis(
                view_range=rrb.TimeRange(
                    start=rrb.TimeRangeBoundary.infinite(), end=rrb.TimeRangeBoundary.infinite()
                )
            ),
        )

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                whole("/metrics", "success rate per window of steps"),
                whole("/balanced_accuracy", "balanced accuracy per window of steps"),
                row_shares=[1, 1],
            ),
            rrb.Vertical(
                whole("/sensors", "logical sensors"),
                whole("/collisions", "collisions"),
                rrb.Spatial2DView(
                    origin="/map",
                    name="path (mm)",
                    time_ranges=rrb.VisibleTimeRange(
                        "step",
                        start=rrb.TimeRangeBoundary.infinite(),
                        end=rrb.TimeRangeBoundary.cursor_relative(seq=0),
                    ),
                ),
                rrb.TextLogView(origin="/events", name="faults and refusals"),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )


class LocalSink:
    """Observer of a local run that logs to a Rerun recording stream ``rec``."""

    def __init__(self, rec: Any, names: Sequence[str], window: int = 100, batch: int = 256) -> None:
        import rerun as rr

        self.rr = rr
        self.rec = rec
        self.names = list(names)
        self.window = int(window)
        self.batch = int(batch)
        self._outcomes: list[bool] = []
        self._predicted: dict[str, list[bool | None]] = {n: [] for n in self.names}
        self._collided_in_100 = 0
        self._rows: dict[str, tuple[list[int], list[float]]] = {}
        self._points: tuple[list[int], list[float]] = ([], [])
        self._trail: tuple[list[int], list[list[float]]] = ([], [])
        self._hits: tuple[list[int], list[list[float]]] = ([], [])
        self._pending = 0
        self._last_step = 0
        self._fault_steps: dict[str, int] = {}
        self._static()

    def _static(self) -> None:
        rr, rec = self.rr, self.rec
        for name in self.names:
            for path in (f"/metrics/{name}/success_rate", f"/balanced_accuracy/{name}"):
                rec.log(
                    path,
                    rr.SeriesLines(names=name, colors=[COLORS.get(name, (60, 60, 60))], widths=2.0),
                    static=True,
                )
        for name in LOGICAL_SENSORS:
            rec.log(f"/sensors/{name}", rr.SeriesLines(names=name), static=True)
        rec.log(
            "/collisions/events",
            rr.SeriesPoints(names="collided", colors=[(220, 30, 30)], marker_sizes=2.0),
            static=True,
        )
        rec.log(
            "/map/trail",
            rr.Points2D.from_fields(colors=[(70, 110, 230)], radii=0.8),
            static=True,
        )
        rec.log(
            "/map/collisions",
            rr.Points2D.from_fields(colors=[(230, 40, 40)], radii=2.0),
            static=True,
        )
        rec.log(
            "/collisions/per_100_actions",
            rr.SeriesLines(names="per 100 actions", colors=[(220, 30, 30)]),
            static=True,
        )

    def _row(self, path: str, step: int, value: float) -> None:
        steps, values = self._rows.setdefault(path, ([], []))
        steps.append(step)
        values.append(float(value))

    def on_event(self, event: dict) -> None:
        kind = event.get("type")
        if kind == "action":
            self._action(event)
        elif kind in ("fault", "refused", "forced"):
            step = int(event.get("step", self._last_step))
            if kind == "fault":
                # One line per run of consecutive faulty steps ("jam from step 1300").
                fault = event["fault"]
                last = self._fault_steps.get(fault)
                self._fault_steps[fault] = step
                if last is not None and step <= last + 1:
                    return
                detail = event.get("detail") or ""
                text, level = f"{fault} from step {step} {detail}".strip(), "WARN"
            elif kind == "refused":
                text, level = (
                    f"censor {event.get('by')} refused {event['action']} ({event['role']})",
                    "INFO",
                )
            else:
                text, level = (
                    f"every action refused: {event['action']} forced ({event['role']})",
                    "WARN",
                )
            self.rec.set_time("step", sequence=step)
            self.rec.log("/events", self.rr.TextLog(text, level=level))

    def _action(self, event: dict) -> None:
        step = int(event["step"])
        self._last_step = step
        for name, value in zip(LOGICAL_SENSORS, event["after"], strict=False):
            self._row(f"/sensors/{name}", step, value)
        pose = event.get("true_pose") or event.get("pose")
        if pose:
            self._trail[0].append(step)
            self._trail[1].append([float(pose[0]), float(pose[1])])
        if event["collided"]:
            self._points[0].append(step)
            self._points[1].append(1.0)
            self._collided_in_100 += 1
            if pose:
                self._hits[0].append(step)
                self._hits[1].append([float(pose[0]), float(pose[1])])
        if (step + 1) % 100 == 0:
            self._row("/collisions/per_100_actions", step, self._collided_in_100)
            self._collided_in_100 = 0
        if event["role"] in SCORED:
            self._outcomes.append(not event["collided"])
            predictions = event.get("predictions") or {}
            for name in self.names:
                p = predictions.get(name)
                self._predicted[name].append(None if p is None else bool(p))
        if (step + 1) % self.window == 0:
            for name in self.names:
                s = score(self._predicted[name], self._outcomes)
                self._row(f"/metrics/{name}/success_rate", step, s.success_rate)
                if s.balanced_accuracy is not None:
                    self._row(f"/balanced_accuracy/{name}", step, s.balanced_accuracy)
                self._predicted[name] = []
            self._outcomes = []
        self._pending += 1
        if self._pending >= self.batch:
            self.flush()

    def flush(self) -> None:
        """Send the buffered rows as columns."""
        rr, rec = self.rr, self.rec
        for path, (steps, values) in self._rows.items():
            if steps:
                rec.send_columns(
                    path,
                    indexes=[rr.TimeColumn("step", sequence=steps)],
                    columns=rr.Scalars.columns(scalars=values),
                )
        self._rows = {}
        steps, values = self._points
        if steps:
            rec.send_columns(
                "/collisions/events",
                indexes=[rr.TimeColumn("step", sequence=steps)],
                columns=rr.Scalars.columns(scalars=values),
            )
        self._points = ([], [])
        for path, (steps, positions) in (
            ("/map/trail", self._trail),
            ("/map/collisions", self._hits),
        ):
            if steps:
                rec.send_columns(
                    path,
                    indexes=[rr.TimeColumn("step", sequence=steps)],
                    columns=rr.Points2D.columns(positions=positions).partition([1] * len(steps)),
                )
        self._trail = ([], [])
        self._hits = ([], [])
        self._pending = 0

    def close(self) -> None:
        """Send what is still buffered."""
        self.flush()


def log_walls(rec: Any, header: dict) -> None:
    """Draw the scenario's walls under ``/map/walls`` if its world describes them."""
    import rerun as rr

    segments = walls(header)
    if segments:
        rec.log(
            "/map/walls",
            rr.LineStrips2D(segments, colors=[(200, 200, 200)], radii=1.0),
            static=True,
        )


def walls(header: dict) -> list[list[list[float]]]:
    """The recorded scenario's walls as closed strips ``[[x, y], ...]`` (arena, obstacles), mm.

    The walls are read back from the scenario the header recorded. Two things can stop that: a
    header without a scenario table, or a scenario this version of pathrev no longer accepts (a
    :class:`~pathrev.errors.ScenarioError`, e.g. a recording made by an older version). Either
    way the map is still drawn, without walls, and a ``RuntimeWarning`` says why; any other
    exception is a bug and propagates.
    """
    from pathrev import scenarios

    raw, source = header.get("scenario"), header.get("source", "<recording>")
    if not isinstance(raw, dict):
        warnings.warn(
            f"{source}: the recording holds no scenario; the map is drawn without walls",
            RuntimeWarning,
            stacklevel=2,
        )
        return []
    try:
        world = scenarios.from_dict(raw, source).world
    except ScenarioError as exc:
        warnings.warn(f"{exc}; the map is drawn without walls", RuntimeWarning, stacklevel=2)
        return []
    polygons = [world.arena, *world.obstacles]
    return [[[float(x), float(y)] for x, y in (*poly, poly[0])] for poly in polygons]


def names_of(header: dict, events: Iterable[dict]) -> list[str]:
    """The predictors to show: the header's list, else those found in the events."""
    names = list(header.get("predictors") or [])
    if names:
        return names
    seen: dict[str, None] = {}
    for e in events:
        for n in e.get("predictions") or {}:
            seen.setdefault(n, None)
    return list(seen)


def render(header: dict, events: Sequence[dict], path: str | Path, **stream_options: Any) -> Path:
    """Rebuild ``session.rrd`` at ``path`` from a local run's header and events."""
    from pathrev.viz.stream import open_stream

    names = names_of(header, events)
    path = Path(path)
    stream = open_stream(
        path, recording_id=header.get("recording_id"), blueprint=blueprint(names), **stream_options
    )
    try:
        log_walls(stream.rec, header)
        sink = LocalSink(stream.rec, names, window=int(header.get("window", 100)), batch=4096)
        for event in events:
            sink.on_event(event)
        sink.close()
    except BaseException:
        stream.abandon()
        raise
    stream.close()
    return path
