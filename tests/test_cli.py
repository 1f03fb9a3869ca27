"""The CLI skeleton: help, version, and bad input as one line with exit status 2."""

from __future__ import annotations

import subprocess
import sys

import pytest

from pathrev import cli
from pathrev.errors import PathrevError


def test_help_lists_commands(capsys):
    """``pathrev`` with no command prints the help and succeeds."""
    assert cli.main([]) == 0
    assert "usage: pathrev" in capsys.readouterr().out


def test_pathrev_error_is_one_line_and_exit_2(monkeypatch, capsys):
    """A PathrevError raised by a command becomes one stderr line and exit status 2."""

    def boom(args):
        raise PathrevError("scenario.toml: unknown key 'world.sise'")

    parser = cli.build_parser()
    monkeypatch.setattr(cli, "build_parser", lambda: parser)
    sub = next(a for a in parser._actions if a.dest == "command")
    p = sub.add_parser("boom")
    p.set_defaults(func=boom)
    assert cli.main(["boom"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown key 'world.sise'" in err and "Traceback" not in err


def test_unknown_command_exits_2():
    """An unknown subcommand is a usage error: exit 2."""
    proc = subprocess.run(
        [sys.executable, "-m", "pathrev", "no-such-command"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert "invalid choice" in proc.stderr


@pytest.mark.parametrize("text", ["0", "-3", "x"])
def test_count_rejects_non_positive(text):
    """Counts (steps, runs) must be whole numbers >= 1."""
    import argparse

    from pathrev.cli._args import count

    with pytest.raises(argparse.ArgumentTypeError, match=repr(text)):
        count(text)


@pytest.mark.parametrize(
    ("argv", "suggestion"),
    [
        (["explor"], "did you mean 'explore'?"),
        (["explore", "--runz", "3"], "did you mean '--runs'?"),
    ],
    ids=["command", "option"],
)
def test_misspelt_command_or_option_suggests_the_nearest(capsys, argv, suggestion):
    """A misspelt subcommand or option: one line, exit 2, with the nearest known one."""
    with pytest.raises(SystemExit) as info:
        cli.main(argv)
    err = capsys.readouterr().err
    assert info.value.code == 2 and err.count("\n") == 1 and suggestion in err


def test_rust_logging_is_quiet_unless_the_user_set_it(monkeypatch):
    """Rerun's Rust log level defaults to errors; a RUST_LOG the user set is kept."""
    import os

    from pathrev.viz.stream import quiet_rust_logs

    monkeypatch.delenv("RUST_LOG", raising=False)
    quiet_rust_logs()
    assert os.environ["RUST_LOG"] == "error"
    monkeypatch.setenv("RUST_LOG", "debug")
    quiet_rust_logs()
    assert os.environ["RUST_LOG"] == "debug"
