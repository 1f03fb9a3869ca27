"""pathrev.api: typed functions under the commands; every option a parameter; strict values."""

from __future__ import annotations

import argparse
import importlib.util
import inspect
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import pathrev
from pathrev import api
from pathrev.errors import ParameterTypeError, UsageError
from pathrev.explorer.tree import SequenceTree
from pathrev.recording import read_events

#: Options of a command whose parameter has another name (``--no-progress``: pass no
#: ``progress`` callback).
RENAMED = {"no_progress": "progress"}
#: The command, its library function, and the function that continues a session.
COMMANDS = {"explore": (api.explore, api.resume_explore), "local": (api.local, api.resume_local)}


def _subparser(command: str) -> argparse.ArgumentParser:
    from pathrev.cli import _subparser, build_parser

    sub = _subparser(build_parser(), command)
    assert sub is not None
    return sub


def test_import_pathrev_is_light():
    """``import pathrev`` imports neither numpy nor Rerun; the API is loaded on first use."""
    code = "import sys, pathrev; print('numpy' in sys.modules, 'rerun' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


@pytest.mark.parametrize("command", ["explore", "local", "sweep"])
def test_every_option_of_the_command_is_a_parameter(command):
    """Walking the command's parser: each option's destination is a keyword parameter of
    its library function, with a type annotation; the resumable ones have their resume."""
    function = getattr(api, command)
    params = inspect.signature(function).parameters
    dests = [
        a.dest for a in _subparser(command)._actions if a.option_strings and a.dest != "help"
    ]
    assert {"out", "scenario"} <= {*dests, *params}
    for dest in dests:
        name = RENAMED.get(dest, dest)
        assert name in params, f"{command}: --{dest} has no parameter {name!r}"
        assert params[name].annotation is not inspect.Parameter.empty, name


def test_resume_functions_take_what_a_resume_may_change():
    """resume_explore and resume_local take the folder and what a resume may change, each
    passed on to explore/local (a parameter name they do not have is refused by Python)."""
    for function, resume in COMMANDS.values():
        whole = inspect.signature(function).parameters
        for name in inspect.signature(resume).parameters:
            assert name in whole, name


def test_help_shows_a_typed_signature():
    text = str(inspect.signature(pathrev.explore))
    assert "runs: 'int | None' = None" in text and "territorial: 'bool | None' = None" in text
    assert "-> 'ExploreResult'" in text


@pytest.fixture(scope="module")
def explored(tmp_path_factory) -> api.ExploreResult:
    out = tmp_path_factory.mktemp("api") / "wall"
    return pathrev.explore("wall-run", runs=3, seed=2, out=out)


def test_explore_returns_summary_tree_and_folder_as_the_command_records(explored, tmp_path, capsys):
    """explore(...) prints nothing and records what ``pathrev explore`` records."""
    assert capsys.readouterr().out == ""
    assert explored.summary == json.loads((explored.out / "summary.json").read_text())
    assert isinstance(explored.tree, SequenceTree) and not explored.finished
    assert len(explored.tree) == explored.summary["nodes"] + 1  # HOME is the root, not counted
    from pathrev import cli

    argv = ["explore", "--scenario", "wall-run", "--runs", "3", "--seed", "2", "--no-progress"]
    assert cli.main([*argv, "--out", str(tmp_path / "b")]) == 0
    assert (tmp_path / "b" / "summary.json").read_text() == (
        explored.out / "summary.json"
    ).read_text()


def test_scenario_as_an_object_and_progress_as_a_callback(explored, tmp_path):
    """A Scenario object records the same session as its name; progress(done, total) counts
    the runs; observers see every event of the runs (all but the closing "end")."""
    from pathrev import scenarios

    seen: list[tuple[int, int]] = []
    events: list[dict] = []
    result = pathrev.explore(
        scenarios.load("wall-run"),
        runs=3,
        seed=2,
        out=tmp_path / "obj",
        progress=lambda done, total: seen.append((done, total)),
        observers=[events.append],
    )
    assert result.summary == explored.summary
    total = seen[-1][1]
    assert seen[0] == (0, total) and seen[-1] == (total, total) and len(seen) == total + 1
    _, recorded = read_events(result.out)
    assert [e["i"] for e in events] == [e["i"] for e in recorded if e["type"] != "end"]


def test_territorial_false_explores_non_territorially(tmp_path):
    """territorial=False overrides a scenario that asks for a territorial session; True and
    False are recorded as given (a bool option no longer takes any value as true)."""
    from pathrev import scenarios

    territorial = scenarios.load(None).with_overrides({"explore.territorial": True})
    off = pathrev.explore(territorial, runs=3, out=tmp_path / "off", territorial=False)
    on = pathrev.explore(territorial, runs=3, out=tmp_path / "on")
    assert off.summary["territorial"] is False and on.summary["territorial"] is True
    assert read_events(off.out)[0]["options"]["territorial"] is False


def test_resume_explore_goes_on_and_keeps_its_scenario(explored, tmp_path):
    """resume_explore continues the recorded session; a resume that names another scenario
    (or seed) is one UsageError naming the parameters, and changes nothing."""
    copy = tmp_path / "copy"
    shutil.copytree(explored.out, copy)
    before = (copy / "events.jsonl").read_bytes()
    with pytest.raises(UsageError, match=r"scenario='box'.*not the recorded scenario") as info:
        pathrev.explore("box", out=copy, resume=True)
    assert "--" not in str(info.value)
    with pytest.raises(UsageError, match=r"seed=7 \(recorded 2\)"):
        pathrev.explore(out=copy, resume=True, seed=7)
    assert (copy / "events.jsonl").read_bytes() == before
    again = pathrev.resume_explore(copy)
    assert again.finished and again.summary == explored.summary
    more = pathrev.resume_explore(copy, runs=explored.summary["runs"] + 2)
    assert more.summary["runs"] > explored.summary["runs"]


def test_local_and_resume_local(tmp_path, monkeypatch):
    """local(...) without out records to a new recordings/<time-stamp>/ folder, given back as
    out; resume_local goes on to more steps."""
    monkeypatch.chdir(tmp_path)
    result = pathrev.local("local-1d", steps=30, predictors=["IRR", "REW"], seed=4)
    (folder,) = (tmp_path / "recordings").iterdir()
    assert result.out.resolve() == folder.resolve()
    assert result.summary == json.loads((folder / "summary.json").read_text())
    assert list(result.summary["predictors"]) == ["IRR", "REW"] and result.summary["seed"] == 4
    longer = pathrev.resume_local(result.out, steps=45)
    assert longer.summary["steps"] == 45
    with pytest.raises(UsageError, match="steps=40: the recording already has 45 actions"):
        pathrev.resume_local(result.out, steps=40)


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (lambda: pathrev.explore(territorial="yes"), TypeError, "territorial='yes'"),
        (lambda: pathrev.explore(resume=1), TypeError, "resume=1"),
        (lambda: pathrev.explore(runs=2.5), TypeError, "runs=2.5"),
        (lambda: pathrev.explore(runs=True), TypeError, "runs=True"),
        (lambda: pathrev.explore(runs=0), ValueError, "runs=0: expected a whole number >= 1"),
        (lambda: pathrev.explore(seed=-1), ValueError, "seed=-1"),
        (lambda: pathrev.explore(predictor="irr"), ValueError, "predictor='irr': unknown"),
        (lambda: pathrev.explore(strategy="spiral"), ValueError, "strategy='spiral'"),
        (lambda: pathrev.explore(port="/dev/x", baud=1234), ValueError, "baud=1234"),
        (lambda: pathrev.explore(home="teleport"), ValueError, "home='teleport'"),
        (lambda: pathrev.explore(home="virtual"), ValueError, "home='virtual' drives a robot on a port: add port=DEVICE"),
        (lambda: pathrev.local("local-1d", timeout=0.2), ValueError, "timeout=0.2 drives a robot on a port"),
        (lambda: pathrev.explore(stall_time=0.1), ValueError, "stall_time=0.1 drives a robot on a port"),
        (lambda: pathrev.explore(connect="localhost"), ValueError, "connect='localhost'"),
        (lambda: pathrev.explore(resume=True), ValueError, "resume=True needs out=DIR"),
        (lambda: pathrev.explore(scenario="wal-run"), pathrev.PathrevError, "did you mean 'wall-run'"),
        (lambda: pathrev.local(), ValueError, "scenario=PATH is required"),
        (lambda: pathrev.local("local-1d", predictors="IRR"), TypeError, "predictors='IRR'"),
        (lambda: pathrev.local("local-1d", censor="NOPE"), ValueError, "censor='NOPE'"),
        (lambda: api.sweep("local-1d", seeds="3-1", out="x"), ValueError, "seeds='3-1'"),
    ],
)
def test_bad_values_are_standard_errors_naming_the_parameter(tmp_path, monkeypatch, call, error, message):
    """A wrong type is a TypeError, a bad value a ValueError; both are PathrevErrors whose
    message names the parameter, never a flag; nothing is recorded."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(error, match=message.replace("(", r"\(").replace("?", r"\?")) as info:
        call()
    text = str(info.value)
    assert "--" not in text, text
    assert isinstance(info.value, pathrev.PathrevError)
    if error is TypeError:
        assert isinstance(info.value, ParameterTypeError)
    assert not any(tmp_path.rglob("events.jsonl"))


@pytest.mark.parametrize(
    "call",
    [
        lambda out: pathrev.explore(runs=2, out=out),
        lambda out: pathrev.local("local-1d", steps=10, out=out),
        lambda out: api.sweep("local-1d", seeds=[0], steps=10, out=out),
    ],
    ids=["explore", "local", "sweep"],
)
@pytest.mark.parametrize("where", ["notes.txt", "notes.txt/deeper"], ids=["file", "below-a-file"])
def test_an_output_folder_that_cannot_be_one_is_refused_naming_out(tmp_path, monkeypatch, call, where):
    """``out=`` is checked before anything is written: a file there (or above it) is an
    OutputError, a ValueError naming ``out=``; the folder is left as it was."""
    from pathrev.errors import OutputError

    monkeypatch.chdir(tmp_path)
    (tmp_path / "notes.txt").write_text("mine\n")
    with pytest.raises(OutputError, match=f"^out='{where}': .*not a folder") as info:
        call(where)
    assert isinstance(info.value, ValueError)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]
    assert (tmp_path / "notes.txt").read_text() == "mine\n"


def test_the_command_names_its_flags(tmp_path, capsys):
    """The command translates the library's parameter names into its flags, in one line."""
    from pathrev import cli

    assert cli.main(["explore", "--predictor", "irr", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("pathrev explore: error: --predictor 'irr': unknown predictor")
    assert err.count("\n") == 1


def test_the_api_module_passes_mypy_strict():
    """``mypy --strict pathrev/api.py`` (with the project's [tool.mypy]) finds nothing."""
    if importlib.util.find_spec("mypy") is None:
        pytest.skip("mypy is not installed (pip install -e '.[test]')")
    root = Path(__file__).resolve().parents[1]
    run = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "pathrev/api.py"],
        cwd=root,
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 0, run.stdout + run.stderr
