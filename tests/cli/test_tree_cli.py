"""``pathrev tree``: tables and JSON of a saved tree, and exit status 2 on bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from pathrev import cli
from pathrev.explorer import queries, synthetic
from pathrev.explorer.tree import CONTRACT, SequenceTree


@pytest.fixture
def run_dir(tmp_path):
    """A run folder whose tree.json holds a small observed tree (6 nodes)."""
    tree = SequenceTree()
    tree.observe(
        tree.extend(["a5"]),
        {
            "run": 0,
            "local": True,
            "d_local": 4.0,
            "back_path": True,
            "d_back_path": 9.0,
            "pose": [40.0, 0.0, 0.0],
            "collisions": 0,
        },
    )
    tree.observe(
        tree.extend(["a5", "a6"]),
        {"run": 1, "local": True, "back_path": False, "d_back_path": 3000.0},
    )
    tree.observe(
        tree.extend(["a5", "a6", "a7"]),
        {"run": 2, "local": False, "d_local": 800.0, "collisions": 2},
    )
    tree.observe(tree.extend(["a7"]), {"run": 3, "local": False, "back_path": False})
    tree.extend(["a7", "a5"])
    tree.save(tmp_path / "tree.json")
    return tmp_path  # fmt: skip


def table_ids(out: str) -> list[int]:
    """The ids in the first column of the node table (the lines after the 'id depth ...' header)."""
    lines = out.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("id ")) + 1
    ids = []
    for line in lines[start:]:
        if not line.strip():
            break
        ids.append(int(line.split()[0]))
    return ids


def tree_cli(capsys, *args: str) -> tuple[int, str, str]:
    status = cli.main(["tree", *map(str, args)])
    out, err = capsys.readouterr()
    return status, out, err


def test_no_filter_shows_summary_and_every_node(run_dir, capsys):
    """Without a filter: a summary line with the counts (HOME not counted, as explore counts),
    then a table of every node, HOME included."""
    status, out, _ = tree_cli(capsys, run_dir)
    assert status == 0
    assert out.startswith("5 nodes besides HOME, deepest 3, 4 visited; 1 safe, 2 irreversible")
    assert table_ids(out) == [0, 1, 2, 3, 4, 5]
    header = next(line for line in out.splitlines() if line.startswith("id "))
    assert header.split() == ["id", "depth", "sequence", "local", "back_path", "recursive",
                              "d_local", "d_back_path", "visits", "pose"]  # fmt: skip
    row = next(line for line in out.splitlines() if line.startswith("1 "))
    assert row.split() == [
        "1",
        "1",
        "a5",
        "true",
        "true",
        "true",
        "4.0",
        "9.0",
        "1",
        "40.0,0.0,0.00",
    ]


@pytest.mark.parametrize(
    ("flag", "expected"),
    [
        (["--safe"], [1]),
        (["--irreversible"], [3, 4]),
        (["--depth", "1"], [1, 4]),
        (["--depth", "3"], [3]),
    ],
    ids=["safe", "irreversible", "depth-1", "depth-3"],
)
def test_filters_list_what_the_queries_answer(run_dir, capsys, flag, expected):
    """Each filter's table lists exactly the nodes of the matching query."""
    status, out, _ = tree_cli(capsys, run_dir, *flag)
    assert status == 0 and table_ids(out) == expected
    assert out.splitlines()[0].startswith(f"{len(expected)} node")


@pytest.mark.parametrize(
    "flag",
    [[], ["--safe"], ["--irreversible"], ["--depth", "2"]],
    ids=["all", "safe", "irr", "depth"],
)
def test_json_is_a_list_of_node_records(run_dir, capsys, flag):
    """--json prints a JSON list of records with id, depth, sequence and the node attributes."""
    status, out, _ = tree_cli(capsys, run_dir, *flag, "--json")
    assert status == 0
    recs = json.loads(out)
    tree = SequenceTree.load(run_dir / "tree.json")
    assert recs == json.loads(
        json.dumps(queries.records(tree, None if not flag else [r["id"] for r in recs]))
    )
    keys = {"id", "depth", *CONTRACT}
    assert all(keys <= set(r) for r in recs)
    if flag == ["--safe"]:
        assert [r["id"] for r in recs] == queries.safe(tree)


def test_the_command_the_api_and_summary_json_count_safe_nodes_alike(tmp_path, capsys):
    """``pathrev tree --safe``, ``queries.safe``, ``queries.summary`` and ``summary.json`` give
    one number of safe nodes (HOME, reversible by definition, is counted by none of them)."""
    run_dir = tmp_path / "s"
    assert cli.main(["explore", "--no-progress", "--runs", "40", "--out", str(run_dir)]) == 0
    capsys.readouterr()
    summary = json.loads((run_dir / "summary.json").read_text())
    tree = SequenceTree.load(run_dir / "tree.json")
    status, out, _ = tree_cli(capsys, run_dir, "--safe")
    assert status == 0
    listed = int(out.split(" ", 1)[0])
    assert listed == len(queries.safe(tree)) == queries.summary(tree)["safe"] == summary["safe"]
    assert tree.root not in queries.safe(tree) and listed > 0
    assert queries.summary(tree)["nodes"] == summary["nodes"] == len(tree) - 1


def test_node_shows_path_and_history(run_dir, capsys):
    """--node ID shows the node's attributes, its path from HOME and each visit."""
    status, out, _ = tree_cli(capsys, run_dir, "--node", 3)
    assert status == 0
    assert out.splitlines()[0] == "node 3: a5 a6 a7"
    assert "path from HOME:" in out and "history: 1 visit" in out
    path_part = out.split("path from HOME:")[1]
    assert table_ids(path_part) == [0, 1, 2, 3]
    history = out.split("history: 1 visit")[1].splitlines()
    assert history[1].split()[:3] == ["run", "local", "d_local"]
    assert history[2].split()[:3] == ["2", "false", "800.0"]
    columns = history[1].split()
    assert columns[5] == "collisions" and history[2].split()[5] == "2"  # the recorded count


def test_node_json_has_path_and_observations(run_dir, capsys):
    """--node ID --json is a one-element list: the node's record with its path and observations."""
    status, out, _ = tree_cli(capsys, run_dir, "--node", 2, "--json")
    (rec,) = json.loads(out)
    assert status == 0 and rec["id"] == 2 and rec["sequence"] == ["a5", "a6"]
    assert [p["id"] for p in rec["path"]] == [0, 1, 2] and rec["observations"][0]["run"] == 1


def test_dir_may_name_the_file(run_dir, capsys):
    """DIR may also be the tree.json file itself."""
    assert (
        tree_cli(capsys, run_dir / "tree.json", "--safe")[1]
        == tree_cli(capsys, run_dir, "--safe")[1]
    )


def test_long_sequences_show_their_tail(tmp_path, capsys):
    """A sequence longer than the table shows is cut to its last actions, after '...'."""
    tree = synthetic.chain(30, seed=2)
    tree.save(tmp_path / "tree.json")
    status, out, _ = tree_cli(capsys, tmp_path, "--depth", 29)
    row = next(line for line in out.splitlines() if line.startswith("29 "))
    assert status == 0 and row.split()[2] == "..." and row.split()[3:13] == tree.sequence(29)[-10:]


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["--node", "6"], "no node 6 in this tree"),
        (["--node", "-1"], "no node -1 in this tree"),
        (["--depth", "-1"], "no depth -1 in this tree"),
        (["--depth", "4"], "no depth 4 in this tree (depths are 0..3)"),
    ],
    ids=["unknown-node", "negative-node", "negative-depth", "too-deep"],
)
def test_bad_queries_exit_2_with_one_line(run_dir, capsys, args, match):
    """An unknown node or an impossible depth: one line on stderr, nothing on stdout, exit 2."""
    status, out, err = tree_cli(capsys, run_dir, *args)
    assert status == 2 and out == "" and err.count("\n") == 1 and match in err


def test_folder_without_tree_says_so(tmp_path, capsys):
    """A folder with no tree.json is named, and the message says it holds no tree."""
    status, out, err = tree_cli(capsys, tmp_path)
    assert status == 2 and out == "" and f"{tmp_path}: this folder holds no tree" in err


def test_missing_folder_and_corrupt_tree(tmp_path, capsys):
    """A missing folder, or a tree.json that is not a tree, exits 2 naming it."""
    status, _, err = tree_cli(capsys, tmp_path / "nowhere")
    assert status == 2 and "nowhere: no such folder" in err
    (tmp_path / "tree.json").write_text('{"nodes": [')
    status, _, err = tree_cli(capsys, tmp_path)
    assert status == 2 and "tree.json: not a readable JSON tree" in err and err.count("\n") == 1


def test_filters_are_exclusive(run_dir, capsys):
    """Two filters at once are a usage error (exit 2)."""
    with pytest.raises(SystemExit) as info:
        cli.main(["tree", str(run_dir), "--safe", "--irreversible"])
    assert info.value.code == 2 and "not allowed with" in capsys.readouterr().err


def test_as_a_process(run_dir):
    """The installed command runs: exit 0 with a table, exit 2 with one line for an unknown node."""
    ok = subprocess.run(
        [sys.executable, "-m", "pathrev", "tree", str(run_dir), "--safe"],
        capture_output=True,
        text=True,
        check=False,
    )
    bad = subprocess.run(
        [sys.executable, "-m", "pathrev", "tree", str(run_dir), "--node", "9"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert ok.returncode == 0 and table_ids(ok.stdout) == [1]
    assert (
        bad.returncode == 2
        and bad.stdout == ""
        and "Traceback" not in bad.stderr
        and "no node 9" in bad.stderr
    )


def test_counts_agree_with_the_explore_summary(tmp_path, capsys):
    """A real exploration: the tree's summary line says the nodes and safe nodes that
    summary.json says (HOME counted by neither), and --safe lists as many."""
    from pathrev.explorer import session
    from pathrev.scenarios import load

    summary = session.run(load(None), out=tmp_path, seed=1, runs=12)
    _, out, _ = tree_cli(capsys, tmp_path)
    assert out.startswith(f"{summary['nodes']} nodes besides HOME,")
    assert f"; {summary['safe']} safe," in out.splitlines()[0]
    _, out, _ = tree_cli(capsys, tmp_path, "--safe", "--json")
    assert len(json.loads(out)) == summary["safe"]


def test_a_killed_session_has_no_tree_yet_and_the_message_says_resume(tmp_path, capsys):
    """A session killed before its end has events.jsonl but no tree.json: ``pathrev tree``
    says so and names the command that finishes it; that command works, and then the tree."""
    out = tmp_path / "s"
    assert cli.main(["explore", "--no-progress", "--runs", "12", "--out", str(out)]) == 0
    lines = (out / "events.jsonl").read_bytes().splitlines(keepends=True)
    (out / "events.jsonl").write_bytes(b"".join(lines[: len(lines) // 2]))  # what a kill leaves
    for name in ("tree.json", "summary.json", "session.rrd"):
        (out / name).unlink()
    capsys.readouterr()
    status, _, err = tree_cli(capsys, out)
    hint = f"pathrev explore --resume --out {out}"
    assert status == 2 and err.count("\n") == 1 and err.rstrip().endswith(hint)
    assert cli.main(hint.split()[1:] + ["--no-progress"]) == 0
    capsys.readouterr()
    status, out_text, _ = tree_cli(capsys, out)
    assert status == 0 and "besides HOME" in out_text
