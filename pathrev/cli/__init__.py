"""The ``pathrev`` command line.

Each subcommand lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` (a callable taking the
parsed arguments and returning an exit status). Modules are found by name, so adding a
command is adding a file. Heavy imports (Rerun, scipy) happen inside ``func``, never at
start-up.

Errors: a :class:`~pathrev.errors.PathrevError` becomes one line on stderr and exit status 2,
the library's parameter names in it translated into the command's flags (:func:`flags`);
argparse's own usage errors also exit 2. Anything else is a bug and shows its traceback.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import pkgutil
import re
import sys
import warnings
from collections.abc import Sequence

from pathrev import __version__
from pathrev.errors import PathrevError

#: The order in which subcommands appear in ``--help``; modules not named here come after.
ORDER = ["explore", "tree", "render", "local", "replay", "sweep", "khepera_sim", "probe"]


def _command_modules() -> list[str]:
    found = [m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_")]
    return sorted(found, key=lambda n: (ORDER.index(n) if n in ORDER else len(ORDER), n))


class Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line: what is wrong, and where to look.

    >>> Parser(prog="pathrev x").error("argument --steps: expected a whole number >= 1, got '-5'")
    Traceback (most recent call last):
    SystemExit: 2
    """

    def error(self, message: str):
        print(f"{self.prog}: error: {message}{_did_you_mean(message)} (see '{self.prog} --help')",
              file=sys.stderr)  # fmt: skip
        raise SystemExit(2)


class Paragraphs(argparse.RawDescriptionHelpFormatter):
    """A help formatter that fits the description and epilog to the terminal: a paragraph of
    flush-left lines is refilled to the width, one with an indented line (an example command)
    is kept as written. Every subcommand's help uses it (:func:`build_parser`).

    >>> text = "Run every combination of the grid values and the seeds.\\n\\nexamples:\\n  pathrev x"
    >>> print(Paragraphs("pathrev")._fill_text(text, 30, ""))
    Run every combination of the
    grid values and the seeds.
    <BLANKLINE>
    examples:
      pathrev x
    """

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        import textwrap

        out = []
        for paragraph in text.strip("\n").split("\n\n"):
            lines = paragraph.splitlines()
            if any(line[:1].isspace() for line in lines):
                out.append("\n".join(indent + line for line in lines))
            else:
                refilled = textwrap.fill(
                    " ".join(lines),
                    width,
                    initial_indent=indent,
                    subsequent_indent=indent,
                    break_on_hyphens=False,
                )
                out.append(refilled)
        return "\n\n".join(out)


def _did_you_mean(message: str) -> str:
    """``"; did you mean 'explore'?"`` for argparse's "invalid choice" of a subcommand.

    >>> _did_you_mean("argument COMMAND: invalid choice: 'explor' (choose from 'explore', 'tree')")
    "; did you mean 'explore'?"
    """
    found = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
    if not found:
        return ""
    choices = re.findall(r"'([^']*)'", found.group(2))
    close = difflib.get_close_matches(found.group(1), choices, n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


def _unknown_options(parser: argparse.ArgumentParser, extras: list[str]) -> str:
    """argparse's "unrecognized arguments" line, with the nearest option of the command."""
    options = [o for a in parser._actions for o in a.option_strings if o.startswith("--")]
    message = f"unrecognized arguments: {' '.join(extras)}"
    for word in extras:
        if word.startswith("--"):
            close = difflib.get_close_matches(word.split("=")[0], options, n=1)
            if close:
                return f"{message}; did you mean '{close[0]}'?"
    return message


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser, with every subcommand registered."""
    parser = Parser(
        prog="pathrev",
        description=(
            "Learn which actions a robot can undo, and use it to behave safely. "
            "Runs on a simulated Khepera II in a box (the default) or a real one on a serial port."
        ),
        epilog="Run 'pathrev COMMAND --help' for the options of one command.",
    )
    parser.add_argument("--version", action="version", version=f"pathrev {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _command_modules():
        importlib.import_module(f"{__name__}.{name}").register(sub)
    for command in sub.choices.values():  # descriptions and examples fit the terminal
        command.formatter_class = Paragraphs
    return parser


def flags(message: str, parser: argparse.ArgumentParser | None) -> str:
    """``message`` of the library, its parameters named as the command's flags.

    The library names a parameter as a Python caller gives it (``seed=9``, ``resume=True``,
    ``out=DIR``); for each option of the command, ``dest=True`` becomes the flag
    (``--resume``) and ``dest=`` the flag and a space (``--seed 9``).

    >>> p = Parser(prog="x")
    >>> _ = p.add_argument("--resume", action="store_true")
    >>> _ = p.add_argument("--out")
    >>> _ = p.add_argument("--stall-time")
    >>> flags("resume=True needs out=DIR; stall_time=0: too short; layout=x; out: y", p)
    '--resume needs --out DIR; --stall-time 0: too short; layout=x; out: y'
    """
    if parser is None:
        return message
    for action in parser._actions:
        names = [o for o in action.option_strings if o.startswith("--")]
        if not names or action.dest in ("help", "version"):
            continue
        flag, dest = max(names, key=len), re.escape(action.dest)
        edge = r"(?<![\w.\-'\"])"
        if isinstance(action, argparse._StoreTrueAction):
            message = re.sub(rf"{edge}{dest}=True\b", flag, message)
        message = re.sub(rf"{edge}{dest}=", f"{flag} ", message)
    return message


def _subparser(parser: argparse.ArgumentParser, command: str) -> argparse.ArgumentParser | None:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices.get(command)
    return None


def _one_line_warnings(command: str):
    """A ``warnings.showwarning`` that prints each pathrev warning once, as one stderr line
    (``pathrev explore: warning: ... line 7 is cut (an interrupted write); dropped``)."""
    shown: set[str] = set()

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        text = str(message)
        if text not in shown:
            shown.add(text)
            print(f"pathrev {command}: warning: {text}", file=sys.stderr)

    return show


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``pathrev`` console script; returns the exit status."""
    from pathrev.viz.stream import quiet_rust_logs

    quiet_rust_logs()  # before anything imports rerun
    parser = build_parser()
    args, extras = parser.parse_known_args(argv)
    if extras:
        command = getattr(args, "command", None)
        sub = _subparser(parser, command) if command else None
        (sub or parser).error(_unknown_options(sub or parser, extras))
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 0
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _one_line_warnings(args.command)
            return int(args.func(args) or 0)
    except PathrevError as exc:
        message = flags(str(exc), _subparser(parser, args.command))
        print(f"pathrev {args.command}: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"pathrev {args.command}: interrupted", file=sys.stderr)
        return 130
