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


class LineEvents:
    """The driver's ``on_event``: line faults as ``"line"`` events, held until :meth:`attach`.

    ``counts`` tallies the faults recorded, by kind (``timeout``, ``garbled``, ``reboot``...):
    those held until :meth:`attach` count once appended; those after :meth:`detach` (the
    robot's closing words, not recorded) do not, so that what a run prints of its line is
    what its ``events.jsonl`` holds.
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
        if self.append is None:
            self.pending.append(event)
        else:
            self._record(event)

    def _record(self, event: dict) -> None:
        self.counts[event["fault"]] = self.counts.get(event["fault"], 0) + 1
        self.append(event)

    def attach(self, append: Callable[[dict], object]) -> None:
        """Append the held events with ``append`` (e.g. ``EventLog.append``), and later ones."""
        self.append = append
        held, self.pending = self.pending, []
        for event in held:
            self._record(event)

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
    source = str(getattr(scenario, "source", "") or "")
    embedded = not source or source.startswith("<")
    hint = "pathrev khepera-sim" + ("" if embedded else f" --scenario {source}")
    raise UsageError(
        f"the virtual Khepera on {port} serves another world than scenario "
        f"{scenario.name!r} names; start it with: {hint}"
    )


def report_faults(args: argparse.Namespace, line: LineEvents, stream=None) -> None:
    """On a port run, print the reboots, line faults and resent commands the run survived.

    >>> import argparse
    >>> line = LineEvents()
    >>> line.counts = {"reboot": 2, "timeout": 5, "garbled": 1, "stall": 3}
    >>> report_faults(argparse.Namespace(port="/dev/pts/9"), line, sys.stdout)
    serial line /dev/pts/9: survived 2 reboots, 6 line faults (5 timeout, 1 garbled), 6 retries
    >>> report_faults(argparse.Namespace(port=None), line, sys.stdout)  # not a port run
    """
    if not getattr(args, "port", None):
        return
    counts = line.counts
    kinds = [k for k in ("timeout", "garbled", "refused") if counts.get(k)]
    faults = sum(counts.get(k, 0) for k in kinds)
    driver = getattr(line.robot, "driver", None)
    retries = driver.resent if driver is not None else faults
    detail = f" ({', '.join(f'{counts[k]} {k}' for k in kinds)})" if kinds else ""
    print(
        f"serial line {args.port}: survived {counts.get('reboot', 0)} reboots, "
        f"{faults} line faults{detail}, {retries} retries",
        file=stream or sys.stdout,
    )
