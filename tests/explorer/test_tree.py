"""The sequence tree: structure, the verdict rule, recursive reversibility and tree.json."""

from __future__ import annotations

import itertools
import json
import math

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pathrev.errors import RecordingError
from pathrev.explorer import synthetic
from pathrev.explorer.tree import (
    CONTRACT,
    HOME,
    SequenceTree,
    kleene_and,
    majority,
    upper_median,
)

ACTIONS = ["a5", "a6", "a7", "a8"]
VERDICT = st.sampled_from([True, False, None])


# -- a reference implementation: the plain recursive definition of thesis §3.4 ----------------


def reference_recursive(tree: SequenceTree, node: int) -> bool | None:
    """recursive(n) = local(n) AND recursive(parent), HOME True; written as plain recursion."""
    if node == HOME:
        return True
    local = tree[node]["local"]
    parent = reference_recursive(tree, tree.parent(node))
    if local is False or parent is False:
        return False
    if local is None or parent is None:
        return None
    return True


@st.composite
def trees(draw, max_nodes: int = 40, observed: bool = False):
    """A random tree built through child() with random planted (or observed) verdicts."""
    tree = SequenceTree()
    for _ in range(draw(st.integers(0, max_nodes))):
        parent = draw(st.integers(0, len(tree) - 1))
        tree.child(parent, draw(st.sampled_from(ACTIONS)))
    for node in range(1, len(tree)):
        if observed:
            for run in range(draw(st.integers(0, 3))):
                tree.observe(node, {
                    "run": run, "local": draw(VERDICT), "back_path": draw(VERDICT),
                    "d_local": draw(st.none() | st.floats(0, 1e4)), "d_back_path": draw(st.floats(0, 1e4)),
                    "pose": [draw(st.floats(-500, 500)), 0.0, draw(st.floats(-3.2, 3.2))],
                    "collided": draw(st.booleans()),
                })  # fmt: skip
        else:
            tree.plant(node, local=draw(VERDICT), back_path=draw(VERDICT))
    return tree


def snapshot(tree: SequenceTree) -> list:
    return [tree[n]["recursive"] for n in tree]


# -- structure -----------------------------------------------------------------------------------


def test_home_is_reversible_by_definition():
    """HOME is node 0, the empty sequence, recursively and back-path reversible, unobservable."""
    tree = SequenceTree()
    assert tree.root == HOME == 0 and len(tree) == 1
    assert tree.sequence(HOME) == [] and tree.path(HOME) == [HOME] and tree.parent(HOME) is None
    assert tree[HOME]["recursive"] is True and tree[HOME]["back_path"] is True
    assert tree[HOME]["local"] is None and tree[HOME]["visits"] == 0
    with pytest.raises(ValueError, match="HOME"):
        tree.observe(HOME, {"local": True})
    with pytest.raises(ValueError, match="HOME"):
        tree.plant(HOME, local=False)


def test_child_creates_once_and_ids_follow_creation_order():
    """child() returns the existing node for a known action and numbers new ones 1, 2, 3..."""
    tree = SequenceTree()
    a = tree.child(HOME, "a5")
    b = tree.child(HOME, "a6")
    c = tree.child(a, "a6")
    assert (a, b, c) == (1, 2, 3)
    assert tree.child(HOME, "a5") == a and tree.child(a, "a6") == c and len(tree) == 4
    assert tree.children(HOME) == {"a5": 1, "a6": 2} and tree.children(c) == {}
    assert tree.G.has_edge(a, c) and tree[c]["action"] == "a6"


@settings(deadline=None)
@given(st.lists(st.lists(st.sampled_from(ACTIONS), max_size=6), max_size=20))
def test_same_calls_give_same_ids(sequences):
    """Replaying the same calls builds a tree with identical ids (and identical tree.json)."""
    one, two = SequenceTree(), SequenceTree()
    ids_one = [one.extend(s) for s in sequences]
    ids_two = [two.extend(s) for s in sequences]
    assert ids_one == ids_two and one.to_json() == two.to_json()


@settings(deadline=None)
@given(trees())
def test_find_path_and_sequence_agree(tree):
    """find(sequence(n)) is n; path(n) runs HOME..n along edges; depth is the sequence length."""
    depths = tree.depths()
    sequences = tree.sequences()
    for node in tree:
        seq = tree.sequence(node)
        path = tree.path(node)
        assert tree.find(seq) == node and seq == sequences[node]
        assert path[0] == HOME and path[-1] == node and len(path) == len(seq) + 1
        assert all(tree.G.has_edge(u, v) for u, v in itertools.pairwise(path))
        assert [tree[n]["action"] for n in path[1:]] == seq
        assert tree.depth(node) == len(seq) == depths[node]
        assert all(p < c for p, c in itertools.pairwise(path))


def test_find_absent_sequence_is_none():
    """find() of a sequence the tree does not hold is None, and creates nothing."""
    tree = SequenceTree()
    tree.extend(["a5", "a6"])
    assert tree.find(["a5", "a7"]) is None and tree.find(["a6"]) is None and len(tree) == 3


@pytest.mark.parametrize("action", ["", None, 5], ids=["empty", "none", "int"])
def test_child_rejects_bad_action_names(action):
    """An action is a non-empty name."""
    with pytest.raises(ValueError, match="non-empty name"):
        SequenceTree().child(HOME, action)


@pytest.mark.parametrize(
    "node", [-1, 7, True, "1", 1.0], ids=["negative", "absent", "bool", "str", "float"]
)
def test_unknown_node_is_named(node):
    """Asking for a node the tree does not hold is a ValueError that names it."""
    tree = SequenceTree()
    tree.child(HOME, "a5")
    for call in (tree.path, tree.sequence, tree.parent, tree.children, tree.__getitem__):
        with pytest.raises(ValueError, match=f"no node {node!r}"):
            call(node)
    with pytest.raises(ValueError, match="no node"):
        tree.observe(node, {"local": True})


# -- the verdict rule ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("votes", "expected"),
    [
        ([], None),
        ([True], True),
        ([False], False),
        ([True, False], False),
        ([True, True, False], True),
        ([False, True, False, True], False),
        ([True, None, None], True),
        ([None], None),
    ],
    ids=[
        "untested",
        "one-true",
        "one-false",
        "tie",
        "two-of-three",
        "tie-of-four",
        "nones-ignored",
        "only-none",
    ],
)
def test_local_verdict_is_majority_ties_false(votes, expected):
    """A node's local verdict is the majority of its visits' verdicts; ties are False."""
    tree = SequenceTree()
    node = tree.child(HOME, "a5")
    for run, v in enumerate(votes):
        tree.observe(node, {"run": run, "local": v})
    assert tree[node]["local"] is expected and tree[node]["visits"] == len(votes)


@settings(deadline=None)
@given(st.lists(st.floats(0, 1000), min_size=1, max_size=15), st.floats(0, 1000))
def test_upper_median_agrees_with_majority(distances, eps):
    """With one threshold, the upper median distance is within it exactly when the majority holds."""
    tree = SequenceTree()
    node = tree.child(HOME, "a5")
    for d in distances:
        tree.observe(
            node, {"d_local": d, "local": d <= eps, "d_back_path": d, "back_path": d <= eps}
        )
    attrs = tree[node]
    assert attrs["d_local"] in distances and attrs["d_local"] == upper_median(distances)
    assert (attrs["d_local"] <= eps) == attrs["local"] == majority(d <= eps for d in distances)
    assert attrs["back_path"] == attrs["local"] and attrs["d_back_path"] == attrs["d_local"]


def test_pose_is_the_latest_recorded():
    """The node's pose is that of the latest visit that recorded one."""
    tree = SequenceTree()
    node = tree.child(HOME, "a5")
    tree.observe(node, {"pose": [1, 2, 0.5]})
    tree.observe(node, {"pose": [3, 4, 0.25], "local": True})
    tree.observe(node, {"local": True})
    assert tree[node]["pose"] == [3.0, 4.0, 0.25]
    assert [o.get("pose") for o in tree[node]["observations"]] == [
        [1.0, 2.0, 0.5],
        [3.0, 4.0, 0.25],
        None,
    ]


def test_observation_keeps_other_keys_and_is_copied():
    """Unknown keys of an observation are kept; later changes to the caller's dict do not leak in."""
    tree = SequenceTree()
    node = tree.child(HOME, "a5")
    obs = {"run": 3, "local": True, "true_pose": [1.0, 1.0, 0.0], "collisions": 0}
    tree.observe(node, obs)
    obs["local"] = False
    assert tree[node]["observations"] == [
        {"run": 3, "local": True, "true_pose": [1.0, 1.0, 0.0], "collisions": 0}
    ]


def test_nan_distance_means_not_measured():
    """A nan distance is stored as None and does not vote on the distance."""
    tree = SequenceTree()
    node = tree.child(HOME, "a5")
    tree.observe(node, {"d_local": math.nan, "local": True})
    assert tree[node]["d_local"] is None and tree[node]["observations"][0]["d_local"] is None


@pytest.mark.parametrize(
    ("observation", "key"),
    [
        ({"local": "yes"}, "local"),
        ({"back_path": 1}, "back_path"),
        ({"d_local": -1.0}, "d_local"),
        ({"d_back_path": "far"}, "d_back_path"),
        ({"pose": [1.0, 2.0]}, "pose"),
        ({"pose": [1.0, math.inf, 0.0]}, "pose"),
        ({"collided": "no"}, "collided"),
    ],
    ids=[
        "local-str",
        "back-path-int",
        "negative-d",
        "d-str",
        "short-pose",
        "infinite-pose",
        "collided-str",
    ],
)
def test_bad_observation_is_refused_untouched(observation, key):
    """A malformed observation is a ValueError naming the key, and the node is left as it was."""
    tree = SequenceTree()
    node = tree.child(HOME, "a5")
    before = tree.to_json()
    with pytest.raises(ValueError, match=key):
        tree.observe(node, observation)
    assert tree.to_json() == before


def test_planting_refuses_observed_nodes():
    """A node's verdicts derive from its observations: planting over them is refused."""
    tree = SequenceTree()
    node = tree.child(HOME, "a5")
    tree.observe(node, {"local": True})
    with pytest.raises(ValueError, match="observations"):
        tree.plant(node, local=False)


# -- recursive reversibility -----------------------------------------------------------------


@pytest.mark.parametrize(
    ("a", "b", "expected"),
    [
        (True, True, True), (True, None, None), (None, True, None), (None, None, None),
        (False, None, False), (None, False, False), (False, True, False), (True, False, False),
        (False, False, False),
    ],
    ids=lambda v: {True: "T", False: "F", None: "N"}[v],
)  # fmt: skip
def test_kleene_and_truth_table(a, b, expected):
    """Kleene's AND: False dominates, then None, else True."""
    assert kleene_and(a, b) is expected


@pytest.mark.parametrize(
    ("locals_", "expected"),
    [
        ([True, True, True], [True, True, True]),
        ([True, None, True], [True, None, None]),
        ([None, False, True], [None, False, False]),
        ([True, True, False], [True, True, False]),
        ([False, None, True], [False, False, False]),
    ],
    ids=["all-true", "unknown-middle", "unknown-then-false", "false-last", "false-first"],
)
def test_recursive_along_a_chain(locals_, expected):
    """recursive is local AND parent's recursive along a chain, with None for untested steps."""
    tree = SequenceTree()
    nodes = [tree.extend(["a5"] * (k + 1)) for k in range(len(locals_))]
    for node, v in zip(nodes, locals_, strict=True):
        tree.plant(node, local=v)
    assert [tree[n]["recursive"] for n in nodes] == expected


@settings(max_examples=60, deadline=None)
@given(trees())
def test_recursive_equals_reference_definition(tree):
    """The tree's recursive verdicts equal the plain recursive definition of thesis §3.4."""
    assert snapshot(tree) == [reference_recursive(tree, n) for n in tree]


@settings(max_examples=40, deadline=None)
@given(trees(observed=True))
def test_recursive_from_observations_equals_reference(tree):
    """Verdicts built from observations propagate to the same recursive values as the definition."""
    assert snapshot(tree) == [reference_recursive(tree, n) for n in tree]


@settings(max_examples=60, deadline=None)
@given(trees())
def test_recursive_is_monotone_along_paths(tree):
    """Once False, every descendant is False; a True node has only True ancestors."""
    for node in tree:
        on_path = [tree[n]["recursive"] for n in tree.path(node)]
        if False in on_path:
            assert all(v is False for v in on_path[on_path.index(False) :])
        if on_path[-1] is True:
            assert all(v is True for v in on_path)


@settings(max_examples=60, deadline=None)
@given(trees(), st.data())
def test_incremental_update_equals_full_recomputation(tree, data):
    """After each change, the incremental update equals a full recomputation and reports the changes."""
    for _ in range(data.draw(st.integers(1, 10))):
        if len(tree) == 1:
            break
        node = data.draw(st.integers(1, len(tree) - 1))
        before = snapshot(tree)
        if data.draw(st.booleans()) and not tree[node]["observations"]:
            changed = tree.plant(node, local=data.draw(VERDICT))
        else:
            changed = tree.observe(node, {"local": data.draw(VERDICT)})
        after = snapshot(tree)
        assert sorted(changed) == [n for n in tree if before[n] is not after[n]]
        assert tree.propagate() == 0
        assert snapshot(tree) == after == [reference_recursive(tree, n) for n in tree]


def test_propagate_repairs_a_subtree():
    """propagate() recomputes a subtree from scratch and counts the nodes it corrected."""
    tree = SequenceTree()
    leaf = tree.extend(["a5", "a6", "a7"])
    tree.plant(1, local=True)
    tree.plant(2, local=True)
    tree.plant(leaf, local=True)
    for n in (2, 3):
        tree.G.nodes[n]["recursive"] = False  # damage
    assert tree.propagate(2) == 2 and snapshot(tree) == [True, True, True, True]


def test_chain_of_100000_actions_without_recursion():
    """A chain of 100,000 actions builds, propagates, and answers path/sequence queries."""
    tree = SequenceTree()
    leaf = tree.extend(["a5", "a6"] * 50_000)
    assert leaf == 100_000 and tree.depth(leaf) == 100_000
    for n in (1, 50_000, leaf):
        tree.plant(n, local=True)
    assert tree[leaf]["recursive"] is None
    changed = tree.plant(2, local=False)
    assert len(changed) == 100_000 - 1 and tree[leaf]["recursive"] is False
    assert tree.propagate() == 0
    assert tree.find(tree.sequence(leaf)) == leaf and len(tree.path(leaf)) == 100_001


# -- bulk construction ---------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(trees())
def test_from_parents_equals_building_node_by_node(tree):
    """A tree built in bulk from parents, actions and verdicts equals the one built by child()/plant()."""
    n = len(tree)
    parents = [-1] + [tree.parent(i) for i in range(1, n)]
    bulk = SequenceTree.from_parents(
        parents, [tree[i]["action"] for i in range(n)],
        local=[tree[i]["local"] for i in range(n)], back_path=[tree[i]["back_path"] for i in range(n)],
        d_local=[tree[i]["d_local"] for i in range(n)], d_back_path=[tree[i]["d_back_path"] for i in range(n)],
    )  # fmt: skip
    assert bulk.to_json() == tree.to_json()


@pytest.mark.parametrize(
    ("parents", "actions", "match"),
    [
        ([0, 0], [None, "a5"], "parents\\[0\\]"),
        ([-1, 1], [None, "a5"], "node 1: parent 1"),
        ([-1, 0, 0], [None, "a5", "a5"], "two children by action 'a5'"),
        ([-1, 0], [None], "1 actions for 2 nodes"),
        ([-1, 0], [None, ""], "non-empty action"),
    ],
    ids=["root-parent", "parent-not-earlier", "duplicate-sibling", "length", "empty-action"],
)
def test_from_parents_rejects_bad_shapes(parents, actions, match):
    """A bulk tree must be rooted at HOME, in creation order, with distinct sibling actions."""
    with pytest.raises(ValueError, match=match):
        SequenceTree.from_parents(parents, actions)


# -- tree.json -----------------------------------------------------------------------------


@settings(max_examples=30, deadline=None)
@given(trees(observed=True))
def test_save_load_round_trips_exactly(tmp_path_factory, tree):
    """save() then load() gives back the same tree.json, verdicts and observations included."""
    path = tmp_path_factory.mktemp("tree") / "tree.json"
    tree.save(path)
    again = SequenceTree.load(path)
    assert again.to_json() == tree.to_json()
    assert [again[n] for n in again] == [tree[n] for n in tree]
    assert json.loads(path.read_text()) == json.loads(json.dumps(tree.to_json()))


def test_tree_json_holds_the_contract_keys(tmp_path):
    """tree.json is node_link_data with 'edges' and every node's contract attributes."""
    tree = SequenceTree()
    node = tree.extend(["a5", "a6"])
    tree.observe(node, {"run": 0, "local": True, "d_local": 3.0, "back_path": False, "d_back_path": 900.0,
                        "pose": [10.0, -5.0, 1.0], "collided": False})  # fmt: skip
    tree.save(tmp_path / "tree.json")
    data = json.loads((tmp_path / "tree.json").read_text())
    assert data["directed"] is True and "edges" in data and "links" not in data
    keys = {"id", *CONTRACT}
    assert all(keys <= set(rec) for rec in data["nodes"])
    rec = data["nodes"][node]
    assert rec["sequence"] == ["a5", "a6"] and rec["local"] is True and rec["back_path"] is False
    assert (
        rec["recursive"] is None
        and rec["d_back_path"] == 900.0
        and rec["pose"] == [10.0, -5.0, 1.0]
    )
    G = nx.node_link_graph(data, edges="edges")
    assert set(G.edges) == {(0, 1), (1, 2)} and G.nodes[2]["visits"] == 1


def test_infinite_distance_round_trips(tmp_path):
    """An infinite distance is written as "inf" (strict JSON) and read back as inf."""
    tree = SequenceTree()
    node = tree.child(HOME, "a5")
    tree.observe(node, {"local": False, "d_local": math.inf})
    tree.save(tmp_path / "tree.json")
    assert '"inf"' in (tmp_path / "tree.json").read_text()
    again = SequenceTree.load(tmp_path / "tree.json")
    assert again[node]["d_local"] == math.inf and again.to_json() == tree.to_json()


def test_load_accepts_links_for_edges():
    """Node-link data with the older 'links' key loads like 'edges'."""
    tree = SequenceTree()
    tree.extend(["a5", "a6"])
    data = tree.to_json()
    data["links"] = data.pop("edges")
    assert SequenceTree.from_node_link(data).to_json() == tree.to_json()


def _corrupt(data: dict, how: str) -> None:
    if how == "kind":
        data["graph"]["kind"] = "something-else"
    elif how == "sequence":
        data["nodes"][2]["sequence"] = ["a6", "a6"]
    elif how == "recursive":
        data["nodes"][2]["recursive"] = True
    elif how == "two-parents":
        data["edges"].append({"source": 0, "target": 2})
    elif how == "orphan":
        data["edges"] = data["edges"][:1]
    elif how == "visits":
        data["nodes"][1]["visits"] = 5
    elif how == "verdict":
        data["nodes"][1]["local"] = "maybe"
    elif how == "home":
        data["nodes"][0]["recursive"] = False


@pytest.mark.parametrize(
    ("how", "match"),
    [
        ("kind", "not a pathrev tree"),
        ("sequence", "node 2: sequence"),
        ("recursive", "node 2: recursive"),
        ("two-parents", "node 2: two parents"),
        ("orphan", "node 2: no parent"),
        ("visits", "node 1: visits"),
        ("verdict", "node 1: local"),
        ("home", "node 0 must be HOME"),
    ],
    ids=["kind", "sequence", "recursive", "two-parents", "orphan", "visits", "verdict", "home"],
)
def test_load_rejects_inconsistent_files(tmp_path, how, match):
    """A tree.json that contradicts itself is a RecordingError naming the file and the node."""
    tree = SequenceTree()
    tree.observe(tree.child(HOME, "a5"), {"local": False})
    tree.child(1, "a6")
    data = tree.to_json()
    _corrupt(data, how)
    path = tmp_path / "tree.json"
    path.write_text(json.dumps(data))
    with pytest.raises(RecordingError, match=match) as info:
        SequenceTree.load(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize(
    "text", [None, "{not json", "[]", '{"nodes": []}'], ids=["missing", "corrupt", "list", "empty"]
)
def test_load_rejects_missing_or_foreign_files(tmp_path, text):
    """A missing, unparsable or foreign tree file is a RecordingError naming it."""
    path = tmp_path / "tree.json"
    if text is not None:
        path.write_text(text)
    with pytest.raises(RecordingError, match="tree.json"):
        SequenceTree.load(path)


def test_load_needs_only_the_contract_keys():
    """A tree.json with only the contract's keys (no action, no observations) loads, keeping extras."""
    tree = SequenceTree()
    tree.observe(tree.extend(["a5", "a6"]), {"run": 0, "local": True, "pose": [1.0, 2.0, 0.0]})
    data = tree.to_json()
    for rec in data["nodes"]:
        del rec["action"], rec["observations"]
        rec["colour"] = "blue"
    again = SequenceTree.from_node_link(data)
    assert again.sequence(2) == ["a5", "a6"] and again[2]["action"] == "a6"
    assert (
        again[2]["visits"] == 1 and again[2]["observations"] == [] and again[2]["colour"] == "blue"
    )
    assert again[2]["local"] is True and again[2]["pose"] == [1.0, 2.0, 0.0]


def _built_three_ways(seed: int, n: int) -> list[SequenceTree]:
    """The same random tree grown node by node, built in bulk, and read back from JSON."""
    bulk = synthetic.random_tree(n, seed=seed, p_false=0.2)
    grown = SequenceTree()
    for node in range(1, len(bulk)):
        grown.observe(grown.extend(bulk.sequence(node)), {"local": bulk[node]["local"]})
    return [grown, bulk, SequenceTree.from_node_link(bulk.to_json())]


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 1000), n=st.integers(1, 200))
def test_the_tree_walks_what_networkx_holds(seed, n):
    """The tree's own walks (parents, children, attributes by id) agree with its networkx
    graph, read through the public API only, however the tree was built. Pinned networkx
    behaviour: ``G.nodes[n]`` is the live attribute dict, and nodes and successors iterate in
    insertion order (ids ascending)."""
    for tree in _built_three_ways(seed, n):
        G = tree.G
        assert list(G) == list(range(len(tree)))
        assert [a for _, a in G.nodes(data=True)] == list(tree.values())
        for node in G:
            assert G.nodes[node] is tree[node]
            assert list(G.predecessors(node)) == ([] if node == 0 else [tree.parent(node)])
            assert list(G.successors(node)) == list(tree.children(node).values())
        assert tree.parents() == [-1] + [tree.parent(m) for m in range(1, len(tree))]


def test_no_private_networkx_names():
    """The tree and its queries use networkx's public API only."""
    import re
    from pathlib import Path

    import pathrev.explorer.queries as q
    import pathrev.explorer.tree as t

    for module in (t, q):
        text = Path(module.__file__).read_text()
        assert not re.search(r"\._(node|succ|pred|adj)\b", text), module.__name__
