"""A Khepera II on a serial port as a session's environment, and the faults of its line.

:class:`Port` holds what a session needs to drive a Khepera II (a real one, or a virtual one
served by ``pathrev khepera-sim``) instead of the simulated box of its scenario: the device,
the baud rate, the driver's tuning (``timeout``, ``retries``, ``stall_time``) and, for the
explorer, how the robot gets back to HOME.

What goes wrong on the line (silence, garbled replies, reboots, stalls) is recorded in
``events.jsonl``: :class:`LineEvents` is the driver's ``on_event`` callback. It turns each
:class:`~pathrev.environments.khepera.FaultEvent` into a ``"line"`` event::

    {"type": "line", "fault": "reboot", "command": "N", "detail": "banner",
     "raw": "ROM of minirobot ...", "time": 1765612345.6}

and holds them until the recording is open (the robot is initialised before the log exists),
then appends them as they happen, in order with the run's own events. :meth:`LineEvents.report`
says what the line did.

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
>>> line.report("/dev/pts/9").faults
1
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from pathrev.errors import ParameterTypeError, UsageError

#: The baud rates of a Khepera II's serial line.
BAUDS = (9600, 19200, 38400, 57600, 115200)
#: How the explorer's robot gets back to HOME on a port.
HOME_MODES = ("prompt", "auto", "virtual")
#: The ``type`` of a recorded line fault.
LINE = "line"
#: The faults of the line that a resent command answers.
RESENT = ("timeout", "garbled", "refused")


def _seconds(name: str, value: float | None) -> None:
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterTypeError(f"{name}={value!r}: expected a number of seconds")
    if not value > 0 or math.isinf(value):
        raise UsageError(f"{name}={value!r}: expected a number of seconds > 0")


@dataclass(frozen=True)
class Port:
    """A Khepera II on serial port ``device``; ``None`` tunings keep the driver's defaults
    (a 0.5 s timeout, 6 retries, a 0.2 s stall time); ``home`` (explorer only) defaults to
    ``"prompt"``.

    >>> Port("/dev/ttyUSB0", baud=1234)
    Traceback (most recent call last):
    pathrev.errors.UsageError: baud=1234: not one of 9600, 19200, 38400, 57600, 115200
    """

    device: str
    baud: int = 9600
    timeout: float | None = None
    retries: int | None = None
    stall_time: float | None = None
    home: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.device, str) or not self.device:
            raise ParameterTypeError(f"port={self.device!r}: expected a serial device's path")
        if isinstance(self.baud, bool) or not isinstance(self.baud, int):
            raise ParameterTypeError(f"baud={self.baud!r}: expected a whole number")
        if self.baud not in BAUDS:
            raise UsageError(f"baud={self.baud!r}: not one of {', '.join(map(str, BAUDS))}")
        _seconds("timeout", self.timeout)
        _seconds("stall_time", self.stall_time)
        if self.retries is not None:
            if isinstance(self.retries, bool) or not isinstance(self.retries, int):
                raise ParameterTypeError(f"retries={self.retries!r}: expected a whole number")
            if self.retries < 0:
                raise UsageError(f"retries={self.retries!r}: expected a whole number >= 0")
        if self.home is not None and self.home not in HOME_MODES:
            raise UsageError(f"home={self.home!r}: not one of {', '.join(HOME_MODES)}")

    def options(self) -> dict[str, Any]:
        """The driver's keyword arguments for the tunings given."""
        out: dict[str, Any] = {
            key: value
            for key in ("timeout", "retries", "stall_time")
            if (value := getattr(self, key)) is not None
        }
        if "stall_time" in out:  # poll a few times within the stall time
            out["poll_interval"] = min(0.01, out["stall_time"] / 4)
        return out


@dataclass(frozen=True)
class LineReport:
    """What a robot's serial line did during a session: the faults by kind (as
    ``summary.json``'s ``line_faults`` has them), and the commands the driver resent.

    >>> r = LineReport("/dev/pts/9", {"reboot": 2, "timeout": 5, "stall": 3}, retries=5)
    >>> r.reboots, r.faults
    (2, 8)
    """

    port: str
    counts: dict[str, int] = field(default_factory=dict)
    retries: int = 0

    @property
    def reboots(self) -> int:
        return self.counts.get("reboot", 0)

    @property
    def faults(self) -> int:
        """Every recorded fault but the reboots: silences, garbled replies and refusals (what
        a resend answers), stalls too; with the reboots, the ``"line"`` events recorded."""
        return sum(n for k, n in self.counts.items() if k != "reboot")


class LineEvents:
    """The driver's ``on_event``: line faults as ``"line"`` events, held until :meth:`attach`.

    ``counts`` tallies the faults by kind (``timeout``, ``garbled``, ``reboot``...).
    """

    def __init__(self) -> None:
        self.pending: list[dict] = []
        self.append: Callable[[dict], object] | None = None
        self.counts: dict[str, int] = {}
        #: The robot whose faults these are (set by :func:`open_environment`).
        self.robot: Any = None

    def __call__(self, fault: Any) -> None:
        event = {"type": LINE, "fault": fault.kind, **fault.as_dict()}
        del event["kind"]
        if self.append is None:
            self.pending.append(event)
        else:
            self._record(event)

    def _record(self, event: dict) -> None:
        # Only what is recorded counts: the robot's closing words after detach() are not in
        # events.jsonl, so what a run prints of its line is what its recording holds.
        assert self.append is not None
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

    def report(self, port: str, counts: dict[str, int] | None = None) -> LineReport:
        """The faults: ``counts`` as ``summary.json`` has them (every ``"line"`` event of the
        recording, a resumed session's earlier ones too), else those seen here; and the
        driver's resent commands (as many as the faults that call for one when the driver
        does not count them)."""
        counts = dict(self.counts if counts is None else counts)
        driver = getattr(self.robot, "driver", None)
        faults = sum(counts.get(k, 0) for k in RESENT)
        retries = int(driver.resent) if driver is not None else faults
        return LineReport(port, counts, retries)


def open_environment(
    scenario: Any,
    seed: int,
    port: Port | None = None,
    on_event: Callable[[Any], object] | None = None,
    *,
    home: str | None = None,
) -> Any:
    """A Khepera on ``port``, else the scenario's SimBox seeded ``seed``.

    ``on_event`` receives the driver's fault events (see :class:`LineEvents`); ``home`` is
    the HOME mode when the port names none (``"prompt"`` unless given).
    """
    if port is not None:
        from pathrev.environments.khepera import open_khepera

        mode = port.home or home or "prompt"
        robot = open_khepera(port.device, port.baud, home=mode, on_event=on_event, **port.options())
        if isinstance(on_event, LineEvents):
            on_event.robot = robot
        try:
            check_world(robot, scenario, port.device)
        except BaseException:
            robot.close()
            raise
        return robot
    from pathrev.environments.simbox import SimBox

    return SimBox.from_scenario(scenario, seed)


def check_world(robot: Any, scenario: Any, port: str) -> None:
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


def scenario_flag(scenario: Any) -> str | None:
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
