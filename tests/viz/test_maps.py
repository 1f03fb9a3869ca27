"""The Rerun path maps of an exploration: what is drawn where, read back from the .rrd file."""

from __future__ import annotations

import dataclasses
import math
from collections import defaultdict

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pathrev.explorer import queries
from pathrev.explorer import session as ses
from pathrev.explorer.explorer import Explorer, Reseeded, plan
from pathrev.environments.simbox import simulator
from pathrev.explorer.tree import SequenceTree
from pathrev.scenarios import load
from pathrev.viz import maps, treeview


def rgba(packed: int) -> tuple[int, int, int]:
    return ((packed >> 24) & 255, (packed >> 16) & 255, (packed >> 8) & 255)


def last_rows(path) -> dict[str, dict]:
    """For each entity, its components at the latest row of the file (static rows included)."""
    from rerun.chunk import RrdReader

    out: dict[str, dict] = defaultdict(dict)
    best: dict[str, int] = {}
    for chunk in RrdReader(str(path)).stream():
        batch = chunk.to_record_batch()
        names = batch.schema.names
        times = batch.column("run").to_pylist() if "run" in names else [-1] * batch.num_rows
        for row, t in enumerate(times):
            if t is None or t < best.get(chunk.entity_path, -2):
                continue
            best[chunk.entity_path] = t
            for name in names:
                if ":" in name:
                    value = batch.column(name)[row].as_py()
                    if value is not None:
                        out[chunk.entity_path][name.split(":", 1)[1]] = value
    return out


def picture(path) -> dict[str, dict]:
    """What the viewer shows at the last run, layer by layer: the latest rows of a layer's
    blocks (``/map/reversible/ends/0``, ``/1``, ...) joined, one colour per item."""
    rows = last_rows(path)
    out: dict[str, dict] = defaultdict(lambda: defaultdict(list))
    for entity in sorted(rows):
        head, _, tail = entity.rpartition("/")
        layer = head if tail.isdigit() else entity
        comps = rows[entity]
        items = comps.get("positions", comps.get("strips"))
        for name, value in comps.items():
            if name == "colors" and items is not None and len(value) == 1:
                value = value * len(items)
            if isinstance(value, list):
                out[layer][name].extend(value)
            else:
                out[layer][name].append(value)
    return out


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    """A 40-run session of the default box, its events, its tree, and its rendered maps."""
    box = load(None)
    spec = dataclasses.replace(box.explore, runs=40)
    header = ses.make_header(seed=1, runs=40, scenario=box, options={"territorial": False})
    events: list[dict] = []
    env = Reseeded(simulator(box.world), 1)
    ex = Explorer(env, spec, seed=1, record=lambda e: (events.append(e), e)[1])
    ex.explore(plan(spec))
    path = tmp_path_factory.mktemp("maps") / "session.rrd"
    maps.render({**header, "type": "session", "version": 1}, events, path)
    return box, ex.tree, events, picture(path)


def test_every_tested_sequence_ends_in_the_view_of_its_back_path_verdict(drawn):
    """Reversible view: the sequences whose back path holds; irreversible view: the others."""
    _, tree, _, rows = drawn
    tested = [
        tree.attrs(n) for n in tree if n != tree.root and tree.attrs(n)["back_path"] is not None
    ]
    holds = sum(1 for a in tested if a["back_path"])
    assert len(rows["/map/reversible/ends"].get("positions", [])) == holds
    assert len(rows["/map/irreversible/ends"].get("positions", [])) == len(tested) - holds
    assert 0 < holds < len(tested)


def test_end_points_are_coloured_by_the_local_verdict(drawn):
    """Blue where the last action was locally reversible, red where it was not."""
    _, tree, _, rows = drawn
    tested = [
        tree.attrs(n)
        for n in sorted(tree)
        if n != tree.root and tree.attrs(n)["back_path"] is not None
    ]
    for view, holds in (("reversible", True), ("irreversible", False)):
        want = [maps.BLUE if a["local"] else maps.RED for a in tested if a["back_path"] is holds]
        got = [rgba(c) for c in rows[f"/map/{view}/ends"].get("colors", [])]
        assert sorted(got) == sorted(want)


def test_end_points_are_where_the_robot_truly_was(drawn):
    """An end point is the true pose at the end of the sequence, y pointing up (negated)."""
    _, tree, _, rows = drawn
    tested = [tree.attrs(n) for n in sorted(tree) if n != tree.root and tree.attrs(n)["back_path"]]
    want = [
        [a["observations"][-1]["true_pose"][0], -a["observations"][-1]["true_pose"][1]]
        for a in tested
    ]
    got = sorted(rows["/map/reversible/ends"]["positions"], key=lambda p: [round(v, 2) for v in p])
    want = sorted(want, key=lambda p: [round(v, 2) for v in p])
    assert [v for p in got for v in p] == pytest.approx([v for p in want for v in p], abs=1e-3)


def test_walls_and_home_come_from_the_scenario(drawn):
    """Both views draw the arena's boundary (closed) and HOME."""
    box, _, _, rows = drawn
    closed = [[x, -y] for x, y in (*box.world.arena, box.world.arena[0])]
    for view in maps.VIEWS:
        assert rows[f"/map/{view}/walls"]["strips"] == [closed]
        assert rows[f"/map/{view}/home"]["positions"] == [[40.0, -310.0]]


def test_safe_territory_holds_the_safe_sequences(drawn):
    """The territory has one disc per safe sequence (recursively and back-path reversible)."""
    _, tree, _, rows = drawn
    safe = [
        n
        for n in tree
        if n != tree.root and tree.attrs(n)["recursive"] and tree.attrs(n)["back_path"]
    ]
    assert len(rows["/map/reversible/territory"]["positions"]) == len(safe) > 0


def test_tree_graph_stands_for_every_node(drawn):
    """The graph view draws the tree folded: each drawn node stands for itself or a uniform
    subtree, the sizes add up to the whole tree, and every drawn node keeps its own id."""
    _, tree, _, rows = drawn
    graph = rows["/tree"]
    ids = [int(n) for n in graph["node_ids"]]
    assert 0 in ids and set(ids) <= set(tree)
    assert len(graph["edges"]) == len(ids) - 1
    folded = treeview.fold(tree)
    assert sorted(ids) == sorted(folded.shown)
    assert sum(folded.size.values()) == len(tree)


def test_metrics_end_at_the_session_counts(drawn):
    """The last values of the counts are the tree's and the events'."""
    _, tree, events, rows = drawn
    counts = ses.counts(tree)
    assert rows["/metrics/nodes"]["scalars"] == [counts["nodes"]]
    assert rows["/metrics/safe"]["scalars"] == [counts["safe"]]
    collided = sum(1 for e in events if e["type"] == "run_end" and e["collisions"] > 0)
    assert rows["/metrics/collision_runs"]["scalars"] == [collided]


def test_tree_layout_handles_deep_trees_without_recursion():
    """A chain of 5000 nodes lays out in depth order (no recursion limit is hit)."""
    tree = SequenceTree()
    tree.extend(["a5"] * 5000)
    pos = maps.tree_layout(tree)
    assert len(pos) == 5001 and pos[5000] == (0.0, 5000)


def test_tree_layout_centres_parents_over_their_children():
    """Leaves are spread out in depth-first order; a parent sits midway over its children."""
    tree = SequenceTree()
    for seq in (["a5", "a5"], ["a5", "a6"], ["a6"], ["a7", "a8"]):
        tree.extend(seq)
    pos = maps.tree_layout(tree)
    leaves = sorted(x for n, (x, _) in pos.items() if not tree.children(n))
    assert leaves == [0.0, 1.0, 2.0, 3.0]
    for n in tree:
        kids = list(tree.children(n).values())
        if kids:
            xs = [pos[c][0] for c in kids]
            assert pos[n][0] == (min(xs) + max(xs)) / 2
            assert all(pos[c][1] == pos[n][1] + 1 for c in kids)


@pytest.mark.parametrize(
    "heading_deg, odometry, expected",
    [(0, (10, 0), (50, 300)), (90, (10, 0), (40, 310)), (180, (10, 5), (30, 295))],
    ids=["facing-east", "facing-north", "facing-west"],
)
def test_odometry_is_carried_into_the_arena_from_home(heading_deg, odometry, expected):
    """Without ground truth, the maps place odometry (HOME frame) by HOME's pose."""
    arena = maps.Arena(walls=(), home=(40.0, 300.0, math.radians(heading_deg)))
    x, y = arena.to_world(odometry)
    assert (x, y) == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize(
    "attrs, colour",
    [
        ({"recursive": True, "back_path": True, "local": True}, maps.GREEN),
        ({"recursive": False, "back_path": True, "local": False}, maps.RED),
        ({"recursive": True, "back_path": False, "local": True}, maps.BLUE),
        ({"recursive": None, "back_path": None, "local": None}, maps.GREY),
    ],
    ids=["safe", "locally-irreversible", "back-path-fails", "untested"],
)
def test_node_colours(attrs, colour):
    """Tree nodes: green safe, red irreversible, blue back-path failure only, grey untested."""
    assert maps.node_colour(attrs) == colour


# -- the sink against a full redraw, on synthetic sessions ----------------------------------------

HOME_XY = (40.0, 310.0)


def synthetic_events(seed: int, runs: int, *, actions=("a5", "a6"), depth: int = 4) -> list[dict]:
    """A session of random sequences over a small tree (so sequences are revisited and their
    verdicts change), with random end points, failures, refusals and collisions."""
    rng = np.random.default_rng(seed)
    tree = SequenceTree()
    events: list[dict] = []

    def add(e: dict) -> None:
        events.append({**e, "i": len(events)})

    for r in range(runs):
        seq = [str(a) for a in rng.choice(actions, size=int(rng.integers(1, depth + 1)))]
        node = tree.extend(seq)
        add({"type": "run", "run": r, "node": node, "sequence": seq,
             "home_true_pose": [*HOME_XY, 0.0]})  # fmt: skip
        for k, a in enumerate(seq):
            p = [float(v) for v in rng.uniform(0, 400, 2)] + [0.0]
            add({"type": "action", "run": r, "phase": "forward", "k": k, "action": a,
                 "pose": [0.0, 0.0, 0.0], "true_pose": p})  # fmt: skip
            add({"type": "action", "run": r, "phase": "reverse", "k": k, "action": a,
                 "pose": [0.0, 0.0, 0.0], "true_pose": [0.0, 0.0, 0.0]})  # fmt: skip
        if rng.random() < 0.2:
            pose = None if rng.random() < 0.3 else [1.0, 2.0, 0.0]
            add({"type": "refusal", "run": r, "node": node, "action": "a7", "pose": pose,
                 "true_pose": None if pose is None else [*rng.uniform(0, 400, 2), 0.0]})  # fmt: skip
        local, back = bool(rng.random() < 0.8), bool(rng.random() < 0.7)
        obs = {"run": r, "local": local, "back_path": back, "d_local": float(rng.uniform(0, 300)),
               "d_back_path": float(rng.uniform(0, 300)), "pose": [0.0, 0.0, 0.0],
               "true_pose": p}  # fmt: skip
        tree.observe(node, obs)
        add({"type": "run_end", "run": r, "node": node, "sequence": seq, "observation": obs,
             "collisions": int(rng.random() < 0.1)})  # fmt: skip
    add({"type": "end", "runs": runs})
    return events


def full_redraw(events: list[dict], actions=("a5", "a6")) -> dict[str, list]:
    """What a sink that redraws everything at the end shows, as sorted lists per layer (the
    reference: the latest path of each tested sequence, in the view of its back-path verdict)."""
    tree = ses.replay(events)
    paths: dict[int, list] = {}
    current: list = []
    walls, refusals = [], []
    for e in events:
        if e["type"] == "run":
            current = [[e["home_true_pose"][0], -e["home_true_pose"][1]]]
        elif e["type"] == "action" and e["phase"] == "forward":
            current.append([e["true_pose"][0], -e["true_pose"][1]])
        elif e["type"] == "run_end":
            paths[e["node"]] = current
            o = e["observation"]
            if o["local"] is False:
                walls.append([o["true_pose"][0], -o["true_pose"][1]])
        elif e["type"] == "refusal" and e["true_pose"] is not None:
            refusals.append([e["true_pose"][0], -e["true_pose"][1]])
    out: dict[str, list] = defaultdict(list)
    for node, path in paths.items():
        a = tree[node]
        view = "reversible" if a["back_path"] else "irreversible"
        colour = maps.BLUE if a["local"] else maps.RED
        if len(path) >= 3:
            out[f"/map/{view}/paths"].append(path[:-1])
        out[f"/map/{view}/last"].append((path[-2:], colour))
        out[f"/map/{view}/ends"].append((path[-1], colour))
        if a["recursive"] is True and a["back_path"] is True:
            out["/map/reversible/territory"].append(path[-1])
            if len(set(actions) & set(tree.children(node))) < len(actions):
                out["/map/reversible/frontier"].append(path[-1])
    out["/map/irreversible/walls_found"] = walls
    out["/map/irreversible/refusals"] = refusals
    return {k: sorted(_rounded(v)) for k, v in out.items()}


def _rounded(value):
    if isinstance(value, float):
        return round(value, 2)
    if isinstance(value, list | tuple):
        return [_rounded(v) for v in value]
    return value


def drawn_layers(rows: dict) -> dict[str, list]:
    """The same layers read back from a recording (colours unpacked)."""
    out = {}
    for view in maps.VIEWS:
        base = f"/map/{view}"
        r = rows.get(f"{base}/last", {})
        out[f"{base}/last"] = list(zip(r.get("strips", []), map(rgba, r.get("colors", []))))
        r = rows.get(f"{base}/ends", {})
        out[f"{base}/ends"] = list(zip(r.get("positions", []), map(rgba, r.get("colors", []))))
        out[f"{base}/paths"] = rows.get(f"{base}/paths", {}).get("strips", [])
    for layer in ("territory", "frontier"):
        out[f"/map/reversible/{layer}"] = rows.get(f"/map/reversible/{layer}", {}).get(
            "positions", []
        )
    for layer in ("walls_found", "refusals"):
        out[f"/map/irreversible/{layer}"] = rows.get(f"/map/irreversible/{layer}", {}).get(
            "positions", []
        )
    return {k: sorted(_rounded([list(x) if isinstance(x, tuple) else x for x in v]))
            for k, v in out.items()}  # fmt: skip


def sink_session(events: list[dict], path, every: int, actions=("a5", "a6")):
    """Draw ``events`` into ``path`` with a sink flushing every ``every`` runs."""
    from pathrev.viz.stream import open_stream

    arena = maps.Arena(walls=(), home=(*HOME_XY, 0.0))
    with open_stream(path) as stream:
        sink = maps.MapSink(stream.rec, arena, every=every, actions=actions)
        for e in events:
            sink(e)
        sink.close()
    return sink


@pytest.mark.parametrize("every", [1, 7, 1000], ids=["live-every-run", "every-7", "once"])
def test_final_picture_equals_a_full_redraw(tmp_path, every):
    """Whatever the flushing, the last run shows what a full redraw shows: revisited sequences
    by their latest path, in the view of their current verdict, and every added layer."""
    events = synthetic_events(3, 160)
    assert sum(e["type"] == "run_end" for e in events) > len(ses.replay(events))  # revisits
    sink_session(events, tmp_path / "s.rrd", every)
    got = drawn_layers(picture(tmp_path / "s.rrd"))
    want = full_redraw(events)
    for layer in sorted(set(want) | set(got)):
        assert got.get(layer, []) == want.get(layer, []), layer
    assert want["/map/irreversible/walls_found"] and want["/map/reversible/frontier"]


def sent_per_run(path, prefix: str) -> dict[int, int]:
    """How many items (points or strips) each run's rows sent under ``prefix``, whole file."""
    from rerun.chunk import RrdReader

    out: dict[int, int] = defaultdict(int)
    for chunk in RrdReader(str(path)).stream():
        batch = chunk.to_record_batch()
        names = batch.schema.names
        if not chunk.entity_path.startswith(prefix) or "run" not in names:
            continue
        col = next(n for n in names if n.endswith((":positions", ":strips")))
        for t, items in zip(batch.column("run").to_pylist(), batch.column(col).to_pylist()):
            out[t] += len(items or [])
    return out


def test_each_run_sends_as_much_early_as_late(tmp_path):
    """Flushing every run over 600 runs of new sequences, the geometry sent per run stays
    flat: no more in the last 200 runs than in the 200 after the start (a sink redrawing
    everything sends three times as much); each end point is sent a bounded number of times."""
    events = synthetic_events(5, 600, actions=("a5", "a6", "a7", "a8"), depth=12)
    tree = ses.replay(events)
    sink_session(events, tmp_path / "s.rrd", every=1, actions=("a5", "a6", "a7", "a8"))
    sent = sent_per_run(tmp_path / "s.rrd", "/map/reversible/ends")
    sent_irr = sent_per_run(tmp_path / "s.rrd", "/map/irreversible/ends")
    early = sum(sent[r] + sent_irr[r] for r in range(200, 400))
    late = sum(sent[r] + sent_irr[r] for r in range(400, 600))
    assert 0 < late <= 1.3 * early
    tested = sum(1 for n in tree if n != tree.root and tree[n]["back_path"] is not None)
    total = sum(sent.values()) + sum(sent_irr.values())
    assert total <= (maps.BLOCK_RUNS + 1) * tested


def test_refusals_and_collisions_are_counted_per_run(tmp_path):
    """/metrics/refusals holds, at each run, the refusals recorded with that run's number
    (those without a pose too); the map draws only those with one."""
    events = synthetic_events(7, 80)
    sink = sink_session(events, tmp_path / "s.rrd", every=5)
    want = defaultdict(int)
    for e in events:
        if e["type"] == "refusal":
            want[e["run"]] += 1
    from rerun.chunk import RrdReader

    got = {}
    for chunk in RrdReader(str(tmp_path / "s.rrd")).stream():
        b = chunk.to_record_batch()
        if chunk.entity_path == "/metrics/refusals" and "run" in b.schema.names:
            for t, v in zip(b.column("run").to_pylist(), b.column("Scalars:scalars").to_pylist()):
                got[t] = v[0]
    assert got == {r: float(want.get(r, 0)) for r in range(80)}
    assert sink.refusals == dict(want)
    assert any(e["type"] == "refusal" and e["pose"] is None for e in events)


ACTION_SETS = st.sampled_from([("a5", "a6"), ("a5", "a6", "a7")])


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), runs=st.integers(1, 120), actions=ACTION_SETS)
def test_kept_counts_equal_the_queries(seed, runs, actions):
    """The counts and the frontier the sink keeps incrementally equal a recomputation over the
    whole tree after every run (queries.safe, queries.irreversible, untried actions)."""
    events = synthetic_events(seed, runs, actions=actions, depth=5)
    sink = maps.MapSink(_Null(), maps.Arena(walls=(), home=(*HOME_XY, 0.0)), actions=actions)
    for e in events:
        sink(e)
        if e["type"] != "run_end":
            continue
        tree = sink.tree
        safe = set(queries.safe(tree)) - {tree.root}
        assert sink.safe == safe
        assert sink.irreversible == set(queries.irreversible(tree))
        assert sink.frontier == {
            n
            for n in safe | {tree.root}
            if len(set(actions) & set(tree.children(n))) < len(actions)
        }


class _Null:
    """A recording stream that drops what it is sent."""

    def log(self, *args, **kwargs) -> None:
        pass

    def send_columns(self, *args, **kwargs) -> None:
        pass

    def set_time(self, *args, **kwargs) -> None:
        pass
