"""Engines: the process pool and Ray give what a plain loop gives; errors come back as themselves."""

from __future__ import annotations

import builtins
import socket

import pytest
import sweep_fakes

from pathrev.errors import PathrevError, UsageError
from pathrev.sweep import engines
from pathrev.sweep.engines import (
    EngineError,
    LocalEngine,
    RayEngine,
    check_reachable,
    make_engine,
    parse_address,
)


@pytest.fixture(scope="module")
def ray_session():
    """One local Ray for this module's tests (on loopback), stopped at the end."""
    pytest.importorskip("ray")
    ray = engines.import_ray(loopback=True)
    ray.cloudpickle.register_pickle_by_value(sweep_fakes)
    ray.init(
        _node_ip_address="127.0.0.1",
        include_dashboard=False,
        num_cpus=2,
        log_to_driver=False,
        configure_logging=False,
    )
    yield ray
    ray.shutdown()


def _engines(ray_session=None):
    return [LocalEngine(2)] + ([RayEngine(workers=2)] if ray_session else [])


@pytest.mark.parametrize("workers", [1, 2, 3], ids=["one", "two", "more-than-tasks"])
def test_pool_equals_a_loop(workers):
    """The pool yields each task's result exactly once, under the task's index."""
    tasks = list(range(5))
    assert sorted(LocalEngine(workers).map(sweep_fakes.square, tasks)) == [
        (i, i * i) for i in tasks
    ]


def test_ray_equals_the_pool(ray_session):
    """Ray and the pool return the same results for the same tasks."""
    tasks = list(range(6))
    assert sorted(RayEngine(workers=2).map(sweep_fakes.square, tasks)) == sorted(
        LocalEngine(2).map(sweep_fakes.square, tasks)
    )


def test_ray_caps_tasks_in_flight(ray_session):
    """With workers=1 the Ray engine still finishes every task (one at a time)."""
    assert sorted(RayEngine(workers=1).map(sweep_fakes.square, [3, 4])) == [(0, 9), (1, 16)]


@pytest.mark.parametrize("kind", ["local", "ray"])
def test_a_pathrev_error_in_a_run_comes_back_as_itself(kind, request):
    """A PathrevError raised in a worker is re-raised in the caller, not wrapped."""
    engine = (
        LocalEngine(2)
        if kind == "local"
        else (request.getfixturevalue("ray_session"), RayEngine(workers=2))[1]
    )
    with pytest.raises(UsageError, match="negative: -1") as info:
        list(engine.map(sweep_fakes.square, [1, -1, 2]))
    assert type(info.value) is UsageError


def test_empty_task_list_yields_nothing():
    """No tasks: nothing is started, nothing is yielded."""
    assert list(LocalEngine(2).map(sweep_fakes.square, [])) == []
    assert list(RayEngine().map(sweep_fakes.square, [])) == []


def test_missing_ray_says_how_to_install(monkeypatch):
    """Without Ray the error names the extra to install."""
    real_import = builtins.__import__

    def no_ray(name, *args, **kwargs):
        if name == "ray" or name.startswith("ray."):
            raise ImportError("No module named 'ray'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ray)
    with pytest.raises(EngineError, match=r"pip install 'pathrev\[cluster\]'"):
        engines.import_ray()


def test_unreachable_address_fails_fast(monkeypatch):
    """Nothing listening at --address: a one-line error before Ray is asked to connect (Ray's
    own connection attempts retry for minutes)."""
    pytest.importorskip("ray")
    ray = engines.import_ray(loopback=True)
    asked = []
    monkeypatch.setattr(ray, "init", lambda *a, **k: asked.append(k))
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # a port nothing listens on once closed
    with pytest.raises(EngineError, match="cannot reach a Ray cluster") as info:
        list(RayEngine(address=f"127.0.0.1:{port}").map(sweep_fakes.square, [1]))
    assert asked == [] and "\n" not in str(info.value)
    assert isinstance(info.value, PathrevError)


def test_reachable_address_passes_the_check():
    """A listening port passes the reachability check."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        check_reachable(f"127.0.0.1:{s.getsockname()[1]}")


@pytest.mark.parametrize(
    "address",
    ["head", "head:port", "ray://", ":6379"],
    ids=["no-port", "word-port", "no-host", "empty-host"],
)
def test_malformed_address(address):
    """An address that is not HOST:PORT, ray://HOST:PORT or auto is refused at once."""
    with pytest.raises(EngineError, match="address="):
        parse_address(address)


def test_make_engine_checks_its_options():
    """--address belongs to Ray; workers must be >= 1; unknown engines are named."""
    with pytest.raises(EngineError, match="address=ADDR is for the Ray engine"):
        make_engine("local", address="h:1")
    with pytest.raises(EngineError, match="workers"):
        make_engine("local", workers=0)
    with pytest.raises(EngineError, match="unknown engine 'spark'"):
        make_engine("spark")
    assert make_engine("ray", address="auto").name == "ray"
