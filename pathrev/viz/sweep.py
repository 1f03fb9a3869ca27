"""``sweep.rrd``: each predictor's success rate against each swept parameter.

The figures are :mod:`pathrev.sweep.plot`'s (this module only draws them). For every grid key
there is one timeline, named after the key, and two plots: ``/sweep/<key>/rates/<predictor>``
(the mean success rate at each of the key's values, over every other parameter and every seed)
and ``/sweep/<key>/collisions``; ``/sweep/<key>/value`` logs the value beside its position.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pathrev.recording import dumps
from pathrev.sweep.plot import RATE, marginal_means, positions


def _part(key: str) -> str:
    import rerun as rr

    return rr.escape_entity_path_part(key)


def write_rrd(path: Path | str, axes: Sequence[Any], results: Sequence[Mapping[str, Any]]) -> None:
    """Write ``sweep.rrd`` for the grid ``axes`` (each with ``key`` and ``values``)."""
    import rerun as rr
    import rerun.blueprint as rrb

    from pathrev.viz.stream import open_stream

    rate_names = sorted({n for r in results for n in r["figures"] if n.endswith(RATE)})
    views = []
    for axis in axes:
        origin = f"/sweep/{_part(axis.key)}"
        views.append(
            rrb.TimeSeriesView(
                origin=origin, contents=[f"{origin}/rates/**"], name=f"success rate vs {axis.key}"
            )
        )
        views.append(
            rrb.TimeSeriesView(origin=f"{origin}/collisions", name=f"collisions vs {axis.key}")
        )
    blueprint = rrb.Blueprint(
        rrb.Grid(*views) if views else rrb.TextDocumentView(origin="/"),
        rrb.TimePanel(timeline=axes[0].key) if axes else rrb.TimePanel(),
        collapse_panels=False,
    )
    with open_stream(
        path, application="pathrev-sweep", recording_id="pathrev-sweep", blueprint=blueprint
    ) as stream:
        rec = stream.rec
        for axis in axes:
            origin = f"/sweep/{_part(axis.key)}"
            for name in rate_names:
                predictor = name[: -len(RATE)]
                rec.log(
                    f"{origin}/rates/{_part(predictor)}",
                    rr.SeriesLines(names=predictor),
                    static=True,
                )
            rec.log(f"{origin}/collisions", rr.SeriesLines(names="collisions"), static=True)
            for (value, means), pos in zip(
                marginal_means(results, axis.key, axis.values), positions(axis.values)
            ):
                rec.set_time(axis.key, sequence=pos)
                rec.log(f"{origin}/value", rr.AnyValues(value=dumps(value)))
                for name in rate_names:
                    if name in means:
                        rec.log(
                            f"{origin}/rates/{_part(name[: -len(RATE)])}", rr.Scalars(means[name])
                        )
                if "collisions" in means:
                    rec.log(f"{origin}/collisions", rr.Scalars(means["collisions"]))
            rec.reset_time()
