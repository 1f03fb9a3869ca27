"""The Khepera II over a serial port: protocol, line driver, and the robot as an Environment.

- :mod:`.protocol` — pure encoding and parsing of commands and replies.
- :mod:`.driver` — opening a port (:func:`~.driver.open_port`) and one command at a time
  with bounded retries (:class:`~.driver.Driver`).
- :mod:`.robot` — :class:`~.robot.Khepera`, the :class:`~pathrev.environments.base.Environment`.

- :mod:`.timing` — how long the robot takes: moves along the speed profile, sensor reads.

Commands that take ``--port DEVICE --baud B`` call :func:`open_khepera`. The driver and the
robot (and pyserial with them) are imported when first used, so that the pure modules
(:mod:`.protocol`, :mod:`.timing`) cost nothing more to import.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pathrev.environments.khepera.driver import Driver, FaultEvent, open_port
    from pathrev.environments.khepera.robot import Khepera

__all__ = ["Driver", "FaultEvent", "Khepera", "open_khepera", "open_port"]

_LAZY = {
    "Driver": "driver",
    "FaultEvent": "driver",
    "open_port": "driver",
    "DEFAULT_RETRIES": "driver",
    "DEFAULT_TIMEOUT": "driver",
    "Khepera": "robot",
    "HOME_MODES": "robot",
    "TOLERANCE": "robot",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module = importlib.import_module(f"{__name__}.{_LAZY[name]}")
        return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def open_khepera(
    port: str,
    baud: int = 9600,
    home: str = "prompt",
    *,
    timeout: float | None = None,
    retries: int | None = None,
    tolerance: int | None = None,
    on_event: Callable[[FaultEvent], None] | None = None,
    **options,
) -> Khepera:
    """Open ``port`` at ``baud`` and return the initialised :class:`Khepera`.

    ``home`` is the HOME mode (``"prompt"``, ``"auto"`` or ``"virtual"``); ``options``
    go to :class:`Khepera` (``stall_time``, ``poll_interval``, ``profile``, ``ambient``...).
    Errors are :class:`~pathrev.errors.PortError` (the port) or
    :class:`~pathrev.errors.ProtocolError` (the robot does not answer properly); the port
    is closed again when initialisation fails.
    """
    from pathrev.environments.khepera.driver import (
        DEFAULT_RETRIES,
        DEFAULT_TIMEOUT,
        Driver,
        open_port,
    )
    from pathrev.environments.khepera.robot import HOME_MODES, TOLERANCE, Khepera
    from pathrev.errors import ProtocolError

    timeout = DEFAULT_TIMEOUT if timeout is None else timeout
    retries = DEFAULT_RETRIES if retries is None else retries
    tolerance = TOLERANCE if tolerance is None else tolerance
    if home not in HOME_MODES:
        raise ValueError(f"unknown home mode {home!r} (known: {', '.join(HOME_MODES)})")
    driver = Driver(open_port(port, baud), timeout=timeout, retries=retries, on_event=on_event)
    try:
        return Khepera(driver, home_mode=home, tolerance=tolerance, **options)
    except ProtocolError as exc:
        driver.close()
        hint = "no answer" if exc.raw is None else "garbled answers (wrong baud?)"
        raise ProtocolError(
            f"the robot on {port} at {baud} baud does not start: {hint}; "
            f"'pathrev probe --port {port} --baud auto' checks the connection ({exc})"
        ) from None
    except BaseException:
        driver.close()
        raise
