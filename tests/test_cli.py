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


def _tree_of(root) -> dict:
    """Every path under ``root`` with its size and modification time ("nothing written")."""
    return {p: (p.stat().st_size, p.stat().st_mtime_ns) for p in sorted(root.rglob("*"))}


BAD_OUTPUTS = [
    ["explore", "--no-progress", "--runs", "3", "--out", "notes.txt"],
    ["explore", "--no-progress", "--runs", "3", "--out", "/dev/null/x"],
    ["explore", "--no-progress", "--runs", "3", "--out", "notes.txt/deeper/x"],
    ["local", "--no-progress", "--scenario", "local-1d", "--steps", "30", "--out", "notes.txt"],
    ["local", "--no-progress", "--scenario", "local-1d", "--steps", "30", "--out", "/dev/null/x"],
    ["sweep", "--scenario", "local-1d", "--seeds", "0", "--steps", "30", "--out", "notes.txt"],
    ["sweep", "--scenario", "local-1d", "--seeds", "0", "--steps", "30", "--out", "/dev/null/x"],
]


@pytest.mark.parametrize("argv", BAD_OUTPUTS, ids=[" ".join(a) for a in BAD_OUTPUTS])
def test_a_bad_output_folder_is_one_line_exit_2_and_nothing_written(
    argv, tmp_path, monkeypatch, capsys
):
    """A file where the output folder goes (or above it) is refused with one line naming it."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "notes.txt").write_text("mine\n")
    before = _tree_of(tmp_path)
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    out = argv[argv.index("--out") + 1]
    assert err.count("\n") == 1 and "Traceback" not in err
    assert out in err and "not a folder" in err
    assert _tree_of(tmp_path) == before
    assert (tmp_path / "notes.txt").read_text() == "mine\n"


def test_the_default_recordings_folder_being_a_file_is_one_line(tmp_path, monkeypatch, capsys):
    """With no --out, a file named ``recordings`` is refused the same way."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "recordings").write_text("")
    assert cli.main(["explore", "--no-progress", "--runs", "2"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "recordings: a file, not a folder" in err


@pytest.mark.parametrize(
    "where", ["/dev/null/x.png", "notes.txt/x.png", "shots"], ids=["dev-null", "file", "folder"]
)
def test_render_with_a_bad_screenshot_path_writes_nothing(where, tmp_path, monkeypatch, capsys):
    """``render --screenshot`` to a path that cannot be a PNG file fails in one line before it
    rebuilds session.rrd: the recording folder is left exactly as it was."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "notes.txt").write_text("")
    (tmp_path / "shots").mkdir()
    assert cli.main(["explore", "--no-progress", "--runs", "2", "--out", "s"]) == 0
    capsys.readouterr()
    before = _tree_of(tmp_path)
    assert cli.main(["render", "s", "--screenshot", where]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and where in err and "nothing is written" in err
    assert _tree_of(tmp_path) == before


def test_render_without_vulkan_says_how_to_install_it(tmp_path, monkeypatch, capsys):
    """Without a Vulkan driver, ``render --screenshot`` names the packages to install, and
    writes nothing."""
    from pathrev.viz import maps

    monkeypatch.chdir(tmp_path)
    assert cli.main(["explore", "--no-progress", "--runs", "2", "--out", "s"]) == 0
    capsys.readouterr()
    before = _tree_of(tmp_path)
    monkeypatch.setattr("ctypes.util.find_library", lambda name: None)
    assert maps.screenshot_missing() is not None
    assert cli.main(["render", "s", "--screenshot", "shot.png"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "apt-get install libvulkan1 mesa-vulkan-drivers" in err
    assert _tree_of(tmp_path) == before


@pytest.mark.parametrize("command", [c.replace("_", "-") for c in cli.ORDER])
def test_every_help_fits_an_80_column_terminal(command):
    """Each command's --help, description and examples too, fits 80 columns (``sweep --help``
    once printed its description as one line of 205 characters)."""
    import os

    env = {**os.environ, "COLUMNS": "80"}
    proc = subprocess.run([sys.executable, "-m", "pathrev", command, "--help"], env=env,
                          capture_output=True, text=True, timeout=60, check=True)  # fmt: skip
    lines = proc.stdout.splitlines()
    assert len(lines) > 5
    assert max(map(len, lines)) <= 80, max(lines, key=len)
