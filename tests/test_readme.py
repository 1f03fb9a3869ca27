"""The README says what the repository holds: its scenario names, pictures and scripts exist."""

from __future__ import annotations

import re
from pathlib import Path

from pathrev.scenarios import shipped

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def test_the_list_of_shipped_scenarios_is_complete():
    """The sentence that names the shipped scenarios names every one of them, and no other."""
    found = re.search(r"also takes their\s+names: (.*?) \(a file of that name", README, re.S)
    assert found, "the README no longer lists the shipped scenarios"
    names = re.findall(r"`([a-z0-9-]+)`", found.group(1))
    assert names == shipped()


def test_every_picture_and_script_the_readme_names_is_there():
    """Each image, ``benchmarks/NAME.py``, ``examples/...py`` and ``tests/...py`` the README
    names exists."""
    pictures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", README)
    named = re.findall(r"\b((?:benchmarks|examples|tests)/[\w/]+\.py)\b", README)
    scripts = [s for s in named if s != "benchmarks/NAME.py"]
    assert pictures and scripts
    for path in [*pictures, *scripts]:
        assert (ROOT / path).is_file(), path


def test_every_benchmark_script_is_in_the_readme_table():
    """Each benchmark script (arenas.py aside, a shared module) has its line in the table."""
    for script in sorted((ROOT / "benchmarks").glob("*.py")):
        if script.name != "arenas.py":
            assert f"| `{script.name}` |" in README, script.name


def _commands() -> list[str]:
    """Every ``pathrev ...`` command of the README: the lines of its shell blocks (continued
    lines joined, comments and ``&&`` chains split) and its inline code spans."""
    found: list[str] = []
    for block in re.findall(r"```sh\n(.*?)```", README, re.S):
        for line in block.replace("\\\n", " ").splitlines():
            for part in line.split("#")[0].split("&&"):
                found.append(part.strip())
    found += re.findall(r"`([^`\n]+)`", re.sub(r"```.*?```", "", README, flags=re.S))
    commands = []
    for text in found:
        text = re.sub(r"^(\.venv/bin/)?pathrev\b", "pathrev", text.strip())
        for part in text.split("&&"):
            part = part.strip()
            if part.startswith("pathrev ") and "..." not in part and "…" not in part:
                commands.append(part)
    return commands


#: What the README's placeholders stand for when its commands are parsed.
PLACEHOLDERS = {"DIR": "recordings/box", "ID": "17", "NAME": "IRR", "N": "2", "S": "3", "RATE": "0.01",
                "MIN:MAX": "1:5", "KEY=VALUE": "eps_rev=50", "HEAD:6379": "10.0.0.1:6379"}  # fmt: skip


def test_every_pathrev_command_in_the_readme_parses():
    """Each ``pathrev ...`` command the README shows is accepted by the real argument parser:
    its subcommand exists and every flag it gives is one of that subcommand's."""
    import shlex

    from pathrev.cli import build_parser

    commands = _commands()
    assert len(commands) > 20 and any(c.startswith("pathrev explore") for c in commands)
    for command in commands:
        argv = [PLACEHOLDERS.get(w, w) for w in shlex.split(command)[1:]]
        parser = build_parser()
        if len(argv) == 1:  # a command named, not run (`pathrev tree`): it exists
            assert argv[0] in parser._subparsers._group_actions[0].choices, command
            continue
        try:
            args, extras = parser.parse_known_args(argv)
        except SystemExit as exc:  # argparse's verdict on a bad command
            raise AssertionError(f"README command does not parse: {command}") from exc
        assert not extras, f"README command has unknown options {extras}: {command}"
        assert getattr(args, "func", None) is not None, command


def test_the_python_api_example_calls_the_real_signatures():
    """Each ``pathrev.NAME(...)`` / ``pathrev.api.NAME(...)`` call of the README's Python
    example binds to the signature of that function in ``pathrev.api``."""
    import ast
    import inspect

    from pathrev import api

    block = next(b for b in re.findall(r"```python\n(.*?)```", README, re.S) if "pathrev.explore" in b)
    calls = []
    for node in ast.walk(ast.parse(block)):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            owner = ast.unparse(node.func.value)
            if owner in ("pathrev", "pathrev.api"):
                calls.append(node)
    assert len(calls) >= 4
    for call in calls:
        func = getattr(api, call.func.attr)
        args = [ast.unparse(a) for a in call.args]
        kwargs = {k.arg: ast.unparse(k.value) for k in call.keywords}
        inspect.signature(func).bind(*args, **kwargs)  # a TypeError names what does not fit


#: Flags the README gives to other programs: the Rerun viewer, Ray and pytest (``--runslow`` is
#: this suite's own, in ``tests/conftest.py``).
OTHER_FLAGS = {"--bind", "--serve-web", "--web-viewer", "--web-viewer-port", "--head", "--runslow"}


def test_every_flag_the_readme_names_exists():
    """Each ``--flag`` of the README is an option of some ``pathrev`` subcommand, of a
    benchmark script or an example, or one of the few it gives to other programs."""
    from pathrev.cli import build_parser

    parser = build_parser()
    known = set(OTHER_FLAGS)
    for sub in parser._subparsers._group_actions[0].choices.values():
        for action in sub._actions:
            known.update(action.option_strings)
    for script in [*(ROOT / "benchmarks").glob("*.py"), *(ROOT / "examples").glob("*.py")]:
        known.update(re.findall(r"add_argument\(\s*\"(--[a-z0-9-]+)\"", script.read_text()))
    assert "--runslow" in (ROOT / "tests" / "conftest.py").read_text()
    flags = set(re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", README))
    assert flags and flags <= known, sorted(flags - known)
