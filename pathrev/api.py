"""The Python API of a session: ``pathrev.explore(...)`` and ``pathrev.local(...)``.

Each function takes the options of its command as keyword arguments, named as the command's
option without dashes (``--no-progress`` is ``no_progress``, ``--stall-time`` is
``stall_time``), runs the command and returns what it recorded::

    import pathrev
    summary, tree = pathrev.explore(scenario="wall-run", runs=50, seed=1, out="rec/wall")
    summary = pathrev.local(scenario="local-1d", steps=600, predictors="IRR,REW")

The options are read from the command's own argument parser, so every option the command
has is an option here, with the command's defaults: an unknown keyword is a ``TypeError``
with a "did you mean"; a value is checked as the command checks it (``runs=0`` is a
:class:`~pathrev.errors.UsageError`, as ``--runs 0`` is). ``scenario`` is a path or a
shipped scenario's name (:func:`pathrev.scenarios.shipped`). Without ``out``, the
recording goes to a new ``recordings/<time-stamp>/`` folder; the returned summary (the
folder's ``summary.json``) then has one key more than the file, ``recording``: the folder.
The command's printed lines are not printed (the summary holds their figures); line faults
and warnings still go to stderr, and the progress bar shows on a terminal only.
"""

from __future__ import annotations

import argparse
import contextlib
import difflib
import io
import json
from pathlib import Path
from typing import Any

from pathrev.errors import UsageError


def _parser(command: str) -> argparse.ArgumentParser:
    from pathrev.cli import build_parser

    parser = build_parser()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices[command]
    raise AssertionError(f"no command {command!r}")  # pragma: no cover


def _options(parser: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    return {
        a.dest: a
        for a in parser._actions
        if a.dest not in ("help", "func") and a.option_strings  # positionals are not options
    }


def namespace(command: str, options: dict[str, Any]) -> argparse.Namespace:
    """The parsed arguments of ``pathrev COMMAND`` with ``options`` applied to its defaults.

    >>> namespace("explore", {"runs": 5}).runs
    5
    >>> namespace("explore", {"run": 5})
    Traceback (most recent call last):
    TypeError: explore() got an unexpected keyword argument 'run'; did you mean 'runs'?
    """
    parser = _parser(command)
    known = _options(parser)
    args = parser.parse_args([])
    for key, value in options.items():
        action = known.get(key)
        if action is None:
            close = difflib.get_close_matches(key, list(known), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise TypeError(f"{command}() got an unexpected keyword argument {key!r}{hint}")
        setattr(args, key, _value(command, key, action, value))
    return args


def _value(command: str, key: str, action: argparse.Action, value: Any) -> Any:
    """``value`` as the command's parser would have made it from the option's text."""
    if value is None:
        return None
    if isinstance(action, argparse._StoreTrueAction | argparse._StoreFalseAction):
        if not isinstance(value, bool):
            raise TypeError(f"{command}(): {key} is true or false, got {value!r}")
        return value if isinstance(action, argparse._StoreTrueAction) else not value
    if isinstance(action, argparse._AppendAction):
        items = [value] if isinstance(value, str) else list(value)
        return [_one(command, key, action, v) for v in items]
    return _one(command, key, action, value)


def _one(command: str, key: str, action: argparse.Action, value: Any) -> Any:
    if isinstance(value, bool):
        raise TypeError(f"{command}(): {key}={value!r} is not a flag")
    if isinstance(value, list | tuple) and key != "scenario":
        value = ",".join(map(str, value))  # predictors=["IRR", "REW"] as --predictors IRR,REW
    text = str(value)
    if action.type is not None:
        try:
            text = action.type(text)
        except (argparse.ArgumentTypeError, ValueError) as exc:
            raise UsageError(f"{key}={value!r}: {exc}") from None
    if action.choices is not None and text not in action.choices:
        known = ", ".join(map(str, action.choices))
        raise UsageError(f"{key}={value!r}: not one of {known}")
    return text


def _run(command: str, options: dict[str, Any]) -> tuple[dict, Path]:
    from pathrev.recording import SUMMARY, new_folder
    from pathrev.viz.stream import quiet_rust_logs

    quiet_rust_logs()
    args = namespace(command, options)
    made = None
    if not getattr(args, "out", None):
        if getattr(args, "resume", False):
            raise UsageError("resume=True needs out=DIR: the folder of the session to continue")
        made = new_folder()
        args.out = str(made)
    out = Path(args.out)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            status = args.func(args)
    except BaseException:
        if made is not None and made.is_dir() and not any(made.iterdir()):
            made.rmdir()
        raise
    if status:
        raise UsageError(f"{command} ended with status {status}")  # pragma: no cover
    summary = json.loads((out / SUMMARY).read_text(encoding="utf-8"))
    if made is not None:
        summary["recording"] = str(made.resolve())
    return summary, out


def explore(**options: Any):
    """Run ``pathrev explore`` with ``options``; returns ``(summary, tree)``: the session's
    ``summary.json`` as a dict and its :class:`~pathrev.explorer.tree.SequenceTree`.

    Options: those of ``pathrev explore --help`` (``scenario``, ``runs``, ``seed``, ``out``,
    ``resume``, ``territorial``, ``connect``, ``port``...).
    """
    from pathrev.explorer.tree import SequenceTree
    from pathrev.recording import TREE

    summary, out = _run("explore", options)
    return summary, SequenceTree.load(out / TREE)


def local(**options: Any) -> dict:
    """Run ``pathrev local`` with ``options``; returns the run's ``summary.json`` as a dict.

    Options: those of ``pathrev local --help`` (``scenario`` (required unless resuming),
    ``steps``, ``seed``, ``out``, ``predictors``, ``censor``, ``resume``...).
    """
    return _run("local", options)[0]
