"""``pathrev probe``: check a Khepera II's connection.

Opens the port (at each baud rate with ``--baud auto``), asks the robot for its versions,
one reading of every sensor and its counters, and prints them. When something is wrong it
says what, as one line, with exit status 2: no such port, permission denied, port in use,
no answer, or garbled answers (wrong baud). The probe only reads: it sets nothing.
"""

from __future__ import annotations

import argparse

from pathrev.errors import PortError, ProtocolError, RobotRebooted

BAUDS = (9600, 19200, 38400, 57600, 115200)


def baud_or_auto(text: str) -> int | str:
    """A baud the Khepera II offers, or ``auto``.

    >>> baud_or_auto("38400"), baud_or_auto("auto")
    (38400, 'auto')
    >>> baud_or_auto("4800")
    Traceback (most recent call last):
    argparse.ArgumentTypeError: unsupported baud rate '4800' (choose 9600, 19200, 38400, 57600, 115200 or auto)
    """
    if text == "auto":
        return text
    if text.isdigit() and int(text) in BAUDS:
        return int(text)
    offered = ", ".join(map(str, BAUDS))
    raise argparse.ArgumentTypeError(f"unsupported baud rate {text!r} (choose {offered} or auto)")


def register(subparsers) -> None:
    """Add the ``probe`` command."""
    p = subparsers.add_parser(
        "probe",
        help="check a Khepera II's connection",
        description=(
            "Connect to a Khepera II (real, or virtual from 'pathrev khepera-sim'), print its "
            "versions, one reading of every sensor and its position counters, or say what is wrong."
        ),
    )
    p.add_argument("--port", required=True, metavar="DEVICE", help="serial port, e.g. /dev/ttyUSB0")
    p.add_argument(
        "--baud",
        type=baud_or_auto,
        default=9600,
        metavar="B|auto",
        help="baud rate (default 9600), or 'auto' to try each the Khepera II offers",
    )
    p.add_argument(
        "--timeout",
        type=float,
        default=0.5,
        metavar="S",
        help="seconds to wait for each reply (default 0.5)",
    )
    p.set_defaults(func=run)


def _probe(port: str, baud: int, timeout: float) -> list[str]:
    """The report lines, or a PortError / ProtocolError."""
    from pathrev.environments.khepera.driver import Driver, open_port

    driver = Driver(open_port(port, baud), timeout=timeout, retries=1)
    try:
        for attempt in range(2):
            try:
                driver.wake()
                bios, proto = driver.versions()
                proximity = driver.command("N")
                ambient = driver.command("O")
                counters = driver.command("H")
                speed = driver.command("E")
                status = driver.command("K")
                break
            except RobotRebooted:
                if attempt:
                    raise
        else:  # pragma: no cover - the loop breaks or raises
            raise AssertionError
    finally:
        driver.close()
    faults = len(driver.events)
    return [
        f"port {port} at {baud} baud: a Khepera answers",
        f"versions: BIOS {bios}, protocol {proto}",
        "proximity (N, 0-1023, higher = nearer): " + " ".join(map(str, proximity)),
        "ambient light (O, lower = brighter): " + " ".join(map(str, ambient)),
        f"position counters (H): left {counters[0]}, right {counters[1]}",
        f"speed (E): left {speed[0]}, right {speed[1]}",
        "motion controller (K): left reached {} mode {} error {}, right reached {} mode {} error {}".format(
            *status
        ),
        f"line faults while probing: {faults}" + ("" if not faults else " (a noisy line?)"),
    ]


def run(args: argparse.Namespace) -> int:
    """Probe the port; print the report (exit 0) or raise the one-line reason (exit 2)."""
    if args.timeout <= 0:
        raise PortError(f"--timeout must be > 0 seconds, got {args.timeout}")
    bauds = BAUDS if args.baud == "auto" else (args.baud,)
    silent, garbled = [], []
    last_raw = None
    for baud in bauds:
        try:
            lines = _probe(args.port, baud, args.timeout)
        except RobotRebooted:
            raise ProtocolError(
                f"the robot on {args.port} rebooted twice while probing at {baud} baud (low battery?)"
            ) from None
        except ProtocolError as exc:
            if exc.raw is None:
                silent.append(baud)
            else:
                garbled.append(baud)
                last_raw = exc.raw
            continue
        print("\n".join(lines), flush=True)
        return 0
    port = args.port
    if len(bauds) == 1 and silent:
        raise ProtocolError(
            f"no answer from {port} at {bauds[0]} baud: is the robot on, in serial mode, "
            "and the cable connected? (or try --baud auto)"
        )
    if len(bauds) == 1:
        raise ProtocolError(
            f"garbled answers from {port} at {bauds[0]} baud: wrong baud? try --baud auto "
            f"(last line: {last_raw!r})"
        )
    parts = []
    if garbled:
        parts.append("garbled at " + ", ".join(map(str, garbled)))
    if silent:
        parts.append("silent at " + ", ".join(map(str, silent)))
    raise ProtocolError(f"no baud rate works on {port}: " + "; ".join(parts))
