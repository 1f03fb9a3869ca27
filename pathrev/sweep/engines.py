"""Engines run a function over tasks and yield ``(index, result)`` as each run finishes.

Two engines, one protocol (:class:`Engine`):

- :class:`LocalEngine` — a pool of worker processes on this machine (``multiprocessing``
  with the ``forkserver`` context: workers are forked from a clean single-threaded server,
  safe with threads in the parent, which has imported the runners once, so a worker starts
  in milliseconds rather than re-importing numpy and scipy). The default.
- :class:`RayEngine` — Ray: a running cluster at ``address``, or a local Ray started for
  the sweep (on loopback, no dashboard, usage reporting off) and stopped after it. Ray is
  the optional extra ``pathrev[cluster]``.

``fn`` and the tasks must pickle: ``fn`` a module-level function of an importable module
(not one defined in a script run as ``__main__``), ``functools.partial`` of one included.
Results come back in completion order; the caller puts them in order, so the table does
not depend on the engine. A run that raises stops the sweep: the error is re-raised in the
caller (a :class:`~pathrev.errors.PathrevError` as itself, not wrapped), runs not started
are dropped, and runs already finished have been yielded.

>>> eng = LocalEngine(workers=2)
>>> sorted(eng.map(abs, [-3, 1, -2]))
[(0, 3), (1, 1), (2, 2)]
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import socket
from collections.abc import Callable, Iterator, Sequence
from typing import Any, Protocol

from pathrev.errors import PathrevError

#: Engine names of ``--engine``.
ENGINES: tuple[str, ...] = ("local", "ray")
#: Modules the pool's fork server imports once, so that its workers start with them loaded.
PRELOAD: tuple[str, ...] = (
    "pathrev.sweep.task",
    "pathrev.experiments.local",
    "pathrev.environments.simbox",
    "pathrev.explorer.session",
)
#: The message when Ray is not installed.
RAY_MISSING = (
    "the Ray engine needs Ray: pip install 'pathrev[cluster]' (or: pip install 'ray>=2.40')"
)


class EngineError(PathrevError):
    """An engine cannot start: Ray missing, a cluster unreachable, bad worker count."""


class Engine(Protocol):
    """Runs ``fn`` on each task; yields ``(index of the task, fn(task))`` as runs finish."""

    name: str

    def check(self) -> None:
        """Fail now, before anything is written, if the engine cannot run (Ray missing, no cluster)."""
        ...

    def map(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> Iterator[tuple[int, Any]]: ...


def _check_workers(workers: int | None) -> int | None:
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
    ):
        raise EngineError(f"workers must be a whole number >= 1, got {workers!r}")
    return workers


def _quiet_worker() -> None:
    # Ctrl-C is the parent's to handle: it stops the pool; workers must not print tracebacks.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _apply(fn: Callable[[Any], Any], task: Any) -> Any:
    return fn(task)


def _call(job: tuple[Callable[[Any], Any], int, Any]) -> tuple[int, Any]:
    fn, index, task = job
    return index, fn(task)


class LocalEngine:
    """A pool of ``workers`` processes (default: the number of CPUs).

    ``preload``: modules the fork server imports before forking workers (see :data:`PRELOAD`);
    it takes effect when the process's fork server starts, i.e. for its first pool.
    """

    name = "local"

    def __init__(self, workers: int | None = None, preload: tuple[str, ...] = PRELOAD) -> None:
        self.workers = _check_workers(workers) or os.cpu_count() or 1
        self.preload = tuple(preload)

    def check(self) -> None:
        """Nothing to check: a process pool always starts."""

    def map(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        """Run ``fn`` over ``tasks`` in worker processes, yielding results as they finish."""
        if not tasks:
            return
        ctx = multiprocessing.get_context("forkserver")
        if self.preload:
            ctx.set_forkserver_preload(list(self.preload))
        pool = ctx.Pool(min(self.workers, len(tasks)), initializer=_quiet_worker)
        done = False
        try:
            jobs = [(fn, i, t) for i, t in enumerate(tasks)]
            yield from pool.imap_unordered(_call, jobs, chunksize=1)
            done = True
        finally:
            if done:
                pool.close()
            else:  # an error, an interrupt, or the caller stopped early: stop the runs
                pool.terminate()
            pool.join()


def parse_address(address: str) -> tuple[str, int] | None:
    """The ``(host, port)`` of a Ray address to check before connecting; ``None`` for ``auto``.

    >>> parse_address("10.0.0.5:6379"), parse_address("ray://head:10001"), parse_address("auto")
    (('10.0.0.5', 6379), ('head', 10001), None)
    >>> parse_address("head")
    Traceback (most recent call last):
    pathrev.sweep.engines.EngineError: address='head': expected HOST:PORT, ray://HOST:PORT or auto
    """
    if address == "auto":
        return None
    rest = address.split("://", 1)[1] if "://" in address else address
    host, sep, port = rest.rpartition(":")
    if not sep or not host or not port.isdigit():
        raise EngineError(f"address={address!r}: expected HOST:PORT, ray://HOST:PORT or auto")
    return host.strip("[]"), int(port)


def is_loopback(address: str | None) -> bool:
    """Whether a Ray address is on this machine's loopback (``None``: the local Ray we start).

    >>> is_loopback(None), is_loopback("127.0.0.1:6379"), is_loopback("localhost:6379"), is_loopback("10.0.0.5:6379")
    (True, True, True, False)
    """
    if address is None:
        return True
    target = parse_address(address)
    if target is None:
        return False
    host = target[0]
    return host == "localhost" or host == "::1" or host.startswith("127.")


def check_reachable(address: str, timeout: float = 5.0) -> None:
    """Fail fast, with one line, when nothing listens at a Ray address (Ray itself retries for minutes)."""
    target = parse_address(address)
    if target is None:
        return
    try:
        with socket.create_connection(target, timeout=timeout):
            pass
    except OSError as exc:
        reason = exc.strerror or exc.__class__.__name__
        raise EngineError(
            f"address={address!r}: cannot reach a Ray cluster there ({reason})"
        ) from None


def import_ray(loopback: bool = False):
    """Import Ray with usage reporting off; a clear error when it is not installed.

    ``loopback``: Ray is on 127.0.0.1 (the local one started here, or a cluster at a
    loopback address). Ray turns a loopback node
    address into the machine's outward one unless ``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER`` is
    off (a switch it reads on every platform, at import); its services then all listen on
    loopback.
    """
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    if loopback:
        os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
    try:
        import ray
    except ImportError:
        raise EngineError(RAY_MISSING) from None
    return ray


class RayEngine:
    """Ray tasks on a cluster at ``address``, or on a local Ray started for the sweep.

    ``workers`` caps the runs in flight (default: as many as the cluster schedules; a local
    Ray gets ``workers`` CPUs, default all of this machine's). Each run asks for one CPU.
    """

    name = "ray"

    def __init__(self, address: str | None = None, workers: int | None = None) -> None:
        self.address = address
        self.workers = _check_workers(workers)
        if address is not None:
            parse_address(address)

    def check(self) -> None:
        """Ray must be importable, and a cluster at ``address`` must answer."""
        import_ray(loopback=is_loopback(self.address))
        if self.address is not None:
            check_reachable(self.address)

    def _start(self, ray) -> bool:
        """Connect or start; ``True`` when this engine started Ray (and must stop it)."""
        if self.address is not None:
            check_reachable(self.address)
        if ray.is_initialized():  # already connected in this process (a caller's own ray.init)
            return False
        if self.address is not None:
            try:
                # Ray Client (ray://) hands non-default options to the server; give it none.
                options = {} if "://" in self.address else {"log_to_driver": False}
                ray.init(address=self.address, **options)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                raise EngineError(
                    f"address={self.address!r}: cannot connect to Ray ({str(exc).splitlines()[0]})"
                ) from None
            return True
        common = {"include_dashboard": False, "log_to_driver": False, "configure_logging": False}
        # address="local": a new Ray of our own, never a leftover cluster that Ray's temp folder names
        cpus = self.workers or os.cpu_count() or 1
        ray.init(address="local", _node_ip_address="127.0.0.1", num_cpus=cpus, **common)
        return True

    def map(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        """Submit the tasks to Ray and yield results as they finish."""
        if not tasks:
            return
        ray = import_ray(loopback=is_loopback(self.address))
        started = self._start(ray)
        pending: dict[Any, int] = {}
        try:
            remote = ray.remote(num_cpus=1, max_retries=0)(_apply)
            cap = self.workers or len(tasks)
            queue = list(enumerate(tasks))
            queue.reverse()
            while queue or pending:
                while queue and len(pending) < cap:
                    i, task = queue.pop()
                    pending[remote.remote(fn, task)] = i
                ready, _ = ray.wait(list(pending), num_returns=1)
                for ref in ready:
                    i = pending.pop(ref)
                    try:
                        result = ray.get(ref)
                    except ray.exceptions.RayTaskError as exc:
                        cause = getattr(exc, "cause", None)
                        if isinstance(cause, BaseException):
                            raise cause from None
                        raise
                    yield i, result
        finally:
            for ref in pending:
                with contextlib.suppress(Exception):  # already finished or gone: nothing to stop
                    ray.cancel(ref, force=True)
            if started:
                ray.shutdown()


def make_engine(name: str, *, address: str | None = None, workers: int | None = None) -> Engine:
    """The engine called ``name`` (``"local"`` or ``"ray"``)."""
    if name == "local":
        if address is not None:
            raise EngineError("address=ADDR is for the Ray engine (engine='ray')")
        return LocalEngine(workers)
    if name == "ray":
        return RayEngine(address, workers)
    raise EngineError(f"unknown engine {name!r} (known: {', '.join(ENGINES)})")
