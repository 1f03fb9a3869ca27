"""The robot options of the commands: a Khepera on a port instead of the simulator.

``--port DEVICE --baud B`` drive a Khepera II (a real one, or a virtual one served by
``pathrev khepera-sim``) instead of the simulated box of the scenario; ``--timeout``,
``--retries`` and ``--stall-time`` tune the driver to the line; ``--home`` (the explorer)
says how the robot gets back to HOME. The library opens the robot and records the faults
of its line (:mod:`pathrev.environments.port`); a port run ends by printing what the line
did (:func:`report_faults`).
"""

from __future__ import annotations

import argparse
import sys

from pathrev.environments.port import BAUDS, HOME_MODES, LineReport


def _seconds(text: str) -> float:
    """A duration in seconds > 0."""
    try:
        value = float(text)
    except ValueError:
        value = 0.0
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a number of seconds > 0, got {text!r}")
    return value


def _retries(text: str) -> int:
    """A whole number >= 0."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}")
    return value


def add_environment_args(parser: argparse.ArgumentParser, *, home_modes: bool = False) -> None:
    """Add ``--port``, ``--baud``, the driver's tuning (and ``--home`` for the explorer)."""
    group = parser.add_argument_group("robot", "drive a Khepera II instead of the simulator")
    group.add_argument(
        "--port", metavar="DEVICE", help="serial port of a Khepera II (real or virtual)"
    )
    group.add_argument(
        "--baud",
        type=int,
        choices=BAUDS,
        default=9600,
        metavar="B",
        help="baud rate of the port: 9600 (default), 19200, 38400, 57600 or 115200",
    )
    group.add_argument(
        "--timeout",
        type=_seconds,
        default=None,
        metavar="S",
        help="seconds to wait for each reply before resending (default 0.5)",
    )
    group.add_argument(
        "--retries",
        type=_retries,
        default=None,
        metavar="N",
        help="resends of a command after silence or a garbled reply (default 6)",
    )
    group.add_argument(
        "--stall-time",
        type=_seconds,
        default=None,
        metavar="S",
        help="seconds of still wheels after which a move short of its target is "
        "over (a collision; default 0.2)",
    )
    if home_modes:
        group.add_argument(
            "--home", choices=HOME_MODES, default=None,
            help="how the robot gets back to HOME on a port: 'prompt' (default) asks the operator "
                 "to place it; 'auto' trusts the reverse path and records the drift; 'virtual' "
                 "places a virtual Khepera at HOME (unattended tests)",
        )  # fmt: skip


#: The robot options, as the library's parameters name them (``--stall-time``: ``stall_time``).
ROBOT_OPTIONS = ("port", "baud", "timeout", "retries", "stall_time", "home")


def robot_options(args: argparse.Namespace) -> dict:
    """The robot options the command was given, as keyword arguments of the library's
    session functions (``--home`` only where the command has it).

    >>> robot_options(argparse.Namespace(port="/dev/ttyS0", baud=9600, timeout=None,
    ...                                  retries=None, stall_time=0.3))
    {'port': '/dev/ttyS0', 'baud': 9600, 'timeout': None, 'retries': None, 'stall_time': 0.3}
    """
    return {key: getattr(args, key) for key in ROBOT_OPTIONS if hasattr(args, key)}


def report_faults(line: LineReport | None, stream=None) -> None:
    """On a port run, print the reboots, line faults and resent commands the run survived.

    Every kind but ``reboot`` counts as a line fault (stalls too), so the line adds up to what
    ``summary.json`` and ``events.jsonl`` hold.

    >>> report_faults(LineReport("/dev/pts/9", {"reboot": 2, "timeout": 5, "stall": 3},
    ...                          retries=6), sys.stdout)
    serial line /dev/pts/9: survived 2 reboots, 8 line faults (5 timeout, 3 stall), 6 retries
    >>> report_faults(None, sys.stdout)  # not a port run
    """
    if line is None:
        return
    counts = line.counts
    kinds = [k for k, n in counts.items() if k != "reboot" and n]
    detail = f" ({', '.join(f'{counts[k]} {k}' for k in kinds)})" if kinds else ""
    print(
        f"serial line {line.port}: survived {line.reboots} reboots, "
        f"{line.faults} line faults{detail}, {line.retries} retries",
        file=stream or sys.stdout,
    )
