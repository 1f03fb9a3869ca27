"""The Rerun path maps of an exploration: what is drawn where, read back from the .rrd file."""

from __future__ import annotations

import dataclasses
import math
from collections import defaultdict

import pytest

from pathrev.explorer import session as ses
from pathrev.explorer.explorer import Explorer, Reseeded, plan, simulator
from pathrev.explorer.tree import SequenceTree
from pathrev.scenarios import load
from pathrev.viz import maps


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
    return box, ex.tree, events, last_rows(path)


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
        assert got == want


def test_end_points_are_where_the_robot_truly_was(drawn):
    """An end point is the true pose at the end of the sequence, y pointing up (negated)."""
    _, tree, _, rows = drawn
    tested = [tree.attrs(n) for n in sorted(tree) if n != tree.root and tree.attrs(n)["back_path"]]
    want = [
        [a["observations"][-1]["true_pose"][0], -a["observations"][-1]["true_pose"][1]]
        for a in tested
    ]
    got = rows["/map/reversible/ends"]["positions"]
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


def test_tree_graph_has_every_node_and_edge(drawn):
    """The graph view shows the whole tree: one node per sequence, one edge per parent link."""
    _, tree, _, rows = drawn
    graph = rows["/tree"]
    assert sorted(graph["node_ids"], key=int) == [str(n) for n in sorted(tree)]
    assert len(graph["edges"]) == len(tree) - 1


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
