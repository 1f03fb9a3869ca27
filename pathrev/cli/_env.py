"""Choosing the environment from the command line: the simulator, or a Khepera on a port.

``--port DEVICE --baud B`` drive a Khepera II (a real one, or a virtual one served by
``pathrev khepera-sim``) instead of the simulated box of the scenario; ``--timeout``,
``--retries`` and ``--stall-time`` tune the driver to the line.

What goes wrong on the line (silence, garbled replies, reboots, stalls) is recorded in
``events.jsonl``: :class:`LineEvents` is the driver's ``on_event`` callback. It turns each
:class:`~pathrev.environments.khepera.FaultEvent` into a ``"line"`` event::

    {"type": "line", "fault": "reboot", "command": "N", "detail": "banner",
     "raw": "ROM of minirobot ...", "time": 1765612345.6}

and holds them until the recording is open (the robot is initialised before the log exists),
then appends them as they happen, in order with the run's own events. A port run ends by
printing what the line did (:func:`report_faults`).

A robot on a port that answers the pathrev-only query ``X`` is a virtual Khepera: the world
it serves must be the scenario's, else the run is refused (:func:`check_world`). A real
Khepera II answers ``z,Command not found`` and is driven as it is.

>>> from pathrev.environments.khepera import FaultEvent
>>> seen = []
>>> line = LineEvents()
>>> line(FaultEvent("timeout", "B", "no reply within 0.5 s", time=0.0))
>>> line.attach(seen.append)
>>> line(FaultEvent("reboot", "H", "banner", b"ROM of minirobot\\r\\n", time=1.0))
>>> [(e["fault"], e["command"]) for e in seen], line.counts
([('timeout', 'B'), ('reboot', 'H')], {'timeout': 1, 'reboot': 1})
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

from pathrev.errors import UsageError

BAUDS = (9600, 19200, 38400, 57600, 115200)
#: The ``type`` of a recorded line fault.
LINE = "line"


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
            "--home", choices=("prompt", "auto", "virtual"), default=None,
            help="how the robot gets back to HOME on a port: 'prompt' (default) asks the operator "
                 "to place it; 'auto' trusts the reverse path and records the drift; 'virtual' "
                 "places a virtual Khepera at HOME (unattended tests)",
        )  # fmt: skip


#: The options that tune the drive of a robot on a port, by their attribute names.
PORT_OPTIONS = {"home": "--home", "timeout": "--timeout", "retries": "--retries",
                "stall_time": "--stall-time"}  # fmt: skip


def check_port_options(args: argparse.Namespace) -> None:
    """Refuse (:class:`UsageError`) an option of the robot's drive given without ``--port``:
    the simulator would silently ignore it.

    >>> check_port_options(argparse.Namespace(port=None, home="virtual"))
    Traceback (most recent call last):
    pathrev.errors.UsageError: --home virtual drives a robot on a port: add --port DEVICE (or leave --home out to use the simulator)
    >>> check_port_options(argparse.Namespace(port="/dev/pts/3", home="virtual"))
    """
    if getattr(args, "port", None):
        return
    for key, flag in PORT_OPTIONS.items():
        value = getattr(args, key, None)
        if value is not None:
            raise UsageError(
                f"{flag} {value} drives a robot on a port: add --port DEVICE "
                f"(or leave {flag} out to use the simulator)"
            )


class LineEvents:
    """The driver's ``on_event``: line faults as ``"line"`` events, held until :meth:`attach`.

    ``counts`` tallies the faults by kind (``timeout``, ``garbled``, ``reboot``...).
    """

    def __init__(self) -> None:
        self.pending: list[dict] = []
        self.append: Callable[[dict], object] | None = None
        self.counts: dict[str, int] = {}
        #: The robot whose faults these are (set by :func:`open_environment`).
        self.robot = None

    def __call__(self, fault) -> None:
        event = {"type": LINE, "fault": fault.kind, **fault.as_dict()}
        del event["kind"]
        self.counts[fault.kind] = self.counts.get(fault.kind, 0) + 1
        if self.append is None:
            self.pending.append(event)
        else:
            self.append(event)

    def attach(self, append: Callable[[dict], object]) -> None:
        """Append the held events with ``append`` (e.g. ``EventLog.append``), and later ones."""
        self.append = append
        held, self.pending = self.pending, []
        for event in held:
            append(event)

    def detach(self) -> None:
        """Hold events again (the log is closing)."""
        self.append = None


def open_environment(args: argparse.Namespace, scenario, seed: int, on_event=None):
    """The environment the arguments ask for: a Khepera on ``--port``, else the scenario's SimBox.

    ``on_event`` receives the driver's fault events (see :class:`LineEvents`).
    """
    if getattr(args, "port", None):
        from pathrev.environments.khepera import open_khepera

        home = getattr(args, "home", None) or "prompt"
        options = {
            key: value
            for key in ("timeout", "retries", "stall_time")
            if (value := getattr(args, key, None)) is not None
        }
        if "stall_time" in options:  # poll a few times within the stall time
            options["poll_interval"] = min(0.01, options["stall_time"] / 4)
        robot = open_khepera(args.port, args.baud, home=home, on_event=on_event, **options)
        if isinstance(on_event, LineEvents):
            on_event.robot = robot
        try:
            check_world(robot, scenario, args.port)
        except BaseException:
            robot.close()
            raise
        return robot
    from pathrev.environments.simbox import SimBox

    return SimBox.from_scenario(scenario, seed)


def check_world(robot, scenario, port: str) -> None:
    """Refuse (:class:`UsageError`) a virtual Khepera that serves another world than ``scenario``'s.

    A robot that does not answer ``X`` (a real Khepera II) passes: nothing can be checked.
    """
    from pathrev.environments.virtual import world_fingerprint

    served = robot.world()
    if served is None or served == world_fingerprint(scenario.world):
        return
    flag = scenario_flag(scenario)
    hint = "pathrev khepera-sim" + ("" if flag is None else f" --scenario {flag}")
    raise UsageError(
        f"the virtual Khepera on {port} serves another world than scenario "
        f"{scenario.name!r} names; start it with: {hint}"
    )


def scenario_flag(scenario) -> str | None:
    """What ``--scenario`` names ``scenario`` by on a command line: a shipped scenario by its
    name, a file by its path; ``None`` for the embedded default (no flag needed).

    >>> from pathrev.scenarios import load
    >>> scenario_flag(load("box-pillar")), scenario_flag(load(None))
    ('box-pillar', None)
    """
    source = str(getattr(scenario, "source", "") or "")
    if source.startswith("<shipped ") and source.endswith(".toml>"):
        return source.removeprefix("<shipped ").removesuffix(".toml>")
    if not source or source.startswith("<"):
        return None
    return source


def report_faults(
    args: argparse.Namespace, line: LineEvents, stream=None, counts: dict | None = None
) -> None:
    """On a port run, print the reboots, line faults and resent commands the run survived.

    ``counts`` are the faults by kind as ``summary.json`` has them (``line_faults``, every
    ``"line"`` event of the recording, a resumed session's earlier ones too); without them,
    ``line``'s own tallies. Every kind but ``reboot`` counts as a line fault, so the line adds up
    to what ``summary.json`` and ``events.jsonl`` hold.

    >>> import argparse
    >>> line = LineEvents()
    >>> line.counts = {"reboot": 2, "timeout": 5, "garbled": 1, "stall": 3}
    >>> report_faults(argparse.Namespace(port="/dev/pts/9"), line, sys.stdout)
    serial line /dev/pts/9: survived 2 reboots, 9 line faults (5 timeout, 1 garbled, 3 stall), 6 retries
    >>> report_faults(argparse.Namespace(port="/dev/pts/9"), line, sys.stdout, {"stall": 2})
    serial line /dev/pts/9: survived 0 reboots, 2 line faults (2 stall), 0 retries
    >>> report_faults(argparse.Namespace(port=None), line, sys.stdout)  # not a port run
    """
    if not getattr(args, "port", None):
        return
    counts = dict(line.counts if counts is None else counts)
    reboots = counts.pop("reboot", 0)
    kinds = [k for k, n in counts.items() if n]
    faults = sum(counts[k] for k in kinds)
    driver = getattr(line.robot, "driver", None)
    resent = sum(counts.get(k, 0) for k in ("timeout", "garbled", "refused"))
    retries = driver.resent if driver is not None else resent
    detail = f" ({', '.join(f'{counts[k]} {k}' for k in kinds)})" if kinds else ""
    print(
        f"serial line {args.port}: survived {reboots} reboots, "
        f"{faults} line faults{detail}, {retries} retries",
        file=stream or sys.stdout,
    )
