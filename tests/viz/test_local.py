"""The Rerun view of a local run: the series it holds are the summary's figures."""

from __future__ import annotations

from pathlib import Path

import pytest

from pathrev import scenarios
from pathrev.environments.simbox import SimBox
from pathrev.experiments.local import LocalConfig, run
from pathrev.recording import read_events
from pathrev.viz.local import LocalSink, render, walls

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "local-1d.toml"


def series(path: Path) -> dict[str, list[tuple[int, float]]]:
    """Every scalar entity of an .rrd as ``(step, value)`` rows, sorted by step."""
    from rerun.chunk import RrdReader

    out: dict[str, list] = {}
    for chunk in RrdReader(str(path)).stream():
        data = chunk.to_record_batch().to_pydict()
        if "step" not in data or "Scalars:scalars" not in data:
            continue
        rows = out.setdefault(chunk.entity_path, [])
        rows.extend(
            (s, v[0]) for s, v in zip(data["step"], data["Scalars:scalars"], strict=True) if v
        )
    return {k: sorted(v) for k, v in out.items()}


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    scenario = scenarios.load(SCENARIO).with_overrides({"world.jams": [[100, 130]]})
    out = tmp_path_factory.mktemp("run")
    with SimBox.from_scenario(scenario, 1) as env:
        summary = run(LocalConfig(scenario, seed=1, steps=330, predictors=("IRR", "RND")), env, out)
    return out, summary


def test_render_holds_the_success_rates_of_the_summary(recorded, tmp_path):
    """/metrics/<NAME>/success_rate are the summary's windows, one per window of 100 steps."""
    out, summary = recorded
    header, events = read_events(out)
    render(header, events, tmp_path / "session.rrd")
    got = series(tmp_path / "session.rrd")
    for name in ("IRR", "RND"):
        assert [v for _, v in got[f"/metrics/{name}/success_rate"]] == pytest.approx(
            summary["predictors"][name]["windows"]
        )
    steps = [s for s, _ in got["/metrics/IRR/success_rate"]]
    assert steps == sorted(steps) and len(steps) == summary["steps"] // 100 == 3
    assert [s for s, _ in got["/balanced_accuracy/IRR"]] == steps


def test_render_holds_sensors_and_collisions(recorded, tmp_path):
    """One sensor row per action on the step timeline; one collision point per collided action."""
    out, summary = recorded
    header, events = read_events(out)
    render(header, events, tmp_path / "s.rrd")
    got = series(tmp_path / "s.rrd")
    for sensor in ("front", "rear", "left", "right"):
        assert [s for s, _ in got[f"/sensors/{sensor}"]] == list(range(summary["steps"]))
    assert len(got["/collisions/events"]) == summary["collisions"]
    first = next(e for e in events if e["type"] == "action")
    assert got["/sensors/front"][0][1] == first["after"][0]


def test_live_view_equals_rendered_view(recorded, tmp_path):
    """The sink fed live (small batches) gives the same series as a render from the events."""
    from pathrev.viz.stream import open_stream

    out, _ = recorded
    header, events = read_events(out)
    stream = open_stream(tmp_path / "live.rrd")
    sink = LocalSink(stream.rec, ["IRR", "RND"], batch=7)
    for e in events:
        sink.on_event(e)
    sink.close()
    stream.close()
    render(header, events, tmp_path / "batch.rrd")
    assert series(tmp_path / "live.rrd") == series(tmp_path / "batch.rrd")


def test_walls_come_from_the_recorded_scenario(recorded):
    header, _ = read_events(recorded[0] / "events.jsonl")
    strips = walls(header)
    assert strips and all(strip[0] == strip[-1] and len(strip) >= 4 for strip in strips)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda h: h.pop("scenario"), "holds no scenario"),
        (lambda h: h["scenario"].setdefault("world", {}).update(arena="round"), "world.arena"),
    ],
)
def test_unreadable_walls_warn_and_draw_none(recorded, change, message):
    """A header whose walls cannot be read back: a warning naming why, and no walls."""
    header, _ = read_events(recorded[0] / "events.jsonl")
    change(header)
    with pytest.warns(RuntimeWarning, match=message):
        assert walls(header) == []


def test_other_errors_are_not_swallowed():
    with pytest.raises(AttributeError):
        walls(None)  # type: ignore[arg-type]
