"""``pathrev.explore`` and ``pathrev.local``: the commands' options as keyword arguments."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import pathrev
from pathrev import api
from pathrev.errors import UsageError
from pathrev.explorer.tree import SequenceTree


def test_import_pathrev_is_light():
    """``import pathrev`` imports neither numpy nor Rerun; the API is loaded on first use."""
    code = "import sys, pathrev; print('numpy' in sys.modules, 'rerun' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_explore_returns_the_summary_and_the_tree(tmp_path, capsys):
    """explore(...) records what ``pathrev explore`` records and returns its summary and tree."""
    summary, tree = pathrev.explore(scenario="wall-run", runs=3, seed=2, out=tmp_path / "a")
    assert capsys.readouterr().out == ""  # the command's lines are not printed
    assert summary == json.loads((tmp_path / "a" / "summary.json").read_text())
    assert isinstance(tree, SequenceTree)
    assert len(tree) == summary["nodes"] + 1  # HOME is the tree's root, not counted
    from pathrev import cli

    argv = ["explore", "--scenario", "wall-run", "--runs", "3", "--seed", "2", "--no-progress"]
    assert cli.main([*argv, "--out", str(tmp_path / "b")]) == 0
    assert json.loads((tmp_path / "b" / "summary.json").read_text()) == summary


def test_local_without_out_records_to_a_new_folder(tmp_path, monkeypatch):
    """local(...) without out: a new recordings/<time-stamp>/ folder, named in the summary."""
    monkeypatch.chdir(tmp_path)
    summary = pathrev.local(scenario="local-1d", steps=30, predictors=["IRR", "REW"], seed=4)
    (folder,) = (tmp_path / "recordings").iterdir()
    assert summary["recording"] == str(folder.resolve())
    del summary["recording"]
    assert summary == json.loads((folder / "summary.json").read_text())
    assert list(summary["predictors"]) == ["IRR", "REW"] and summary["seed"] == 4


@pytest.mark.parametrize("command", ["explore", "local"])
def test_every_option_of_the_command_is_a_keyword(command):
    """Every option of the command's parser is accepted with its default value, so options
    added to the parser are keywords at once."""
    parser = api._parser(command)
    defaults = parser.parse_args([])
    options = api._options(parser)
    assert {"scenario", "seed", "out", "resume"} <= set(options)
    for dest in options:
        args = api.namespace(command, {dest: getattr(defaults, dest)})
        assert vars(args) == vars(defaults), dest


def test_unknown_keyword_is_a_type_error_with_a_suggestion():
    with pytest.raises(TypeError, match=r"'seeed'; did you mean 'seed'\?"):
        pathrev.explore(seeed=1)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"runs": 0}, "runs=0: expected a whole number >= 1"),
        ({"baud": 1234}, "baud=1234: not one of"),
        ({"connect": "localhost"}, "expected HOST:PORT"),
        ({"scenario": "wal-run"}, "did you mean 'wall-run'"),
    ],
    ids=["runs", "baud", "connect", "scenario"],
)
def test_bad_values_are_usage_errors_and_record_nothing(tmp_path, monkeypatch, options, message):
    """A value the command would reject is a UsageError (a PathrevError); no folder is left."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(pathrev.PathrevError, match=message):
        pathrev.explore(**options)
    assert not (tmp_path / "recordings").exists() or not any((tmp_path / "recordings").iterdir())


def test_a_flag_takes_a_bool():
    with pytest.raises(TypeError, match="true or false"):
        api.namespace("explore", {"territorial": "yes"})
    assert api.namespace("explore", {"territorial": True}).territorial is True
    assert isinstance(UsageError("x"), pathrev.PathrevError)
