"""The same small sweep on the process pool and on a local Ray gives the same table, byte for byte."""

from __future__ import annotations

import contextlib
from pathlib import Path

import pytest

from pathrev.scenarios import load
from pathrev.sweep.engines import LocalEngine, RayEngine
from pathrev.sweep.plan import plan, run_sweep

pytest.importorskip("ray")

ROOT = Path(__file__).resolve().parents[2]


def test_local_and_ray_tables_are_identical(tmp_path):
    """Real runs (local 1D, 2 thresholds x 2 seeds) on the pool and on a Ray that the engine starts."""
    import ray

    p = plan(load(ROOT / "scenarios" / "local-1d.toml"), ["eps_rev=50,inf"], "0-1", steps=120)
    run_sweep(p, LocalEngine(2), tmp_path / "pool", progress=False)
    run_sweep(p, RayEngine(workers=2), tmp_path / "ray", progress=False)
    assert not ray.is_initialized()  # the Ray it started is stopped again
    pool = (tmp_path / "pool" / "results.csv").read_bytes()
    assert pool == (tmp_path / "ray" / "results.csv").read_bytes()
    assert len(pool.decode().splitlines()) == 1 + 4


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_a_running_cluster_at_an_address_gives_the_same_table(tmp_path):
    """A Ray head started apart (on loopback) and named by --address runs the sweep; same table."""
    import os
    import shutil
    import signal
    import socket
    import subprocess
    import sys
    import time

    ray_cli = shutil.which("ray", path=os.path.dirname(sys.executable))
    if ray_cli is None:
        pytest.skip("no ray command beside this Python")
    port = _free_port()
    env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0", "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0"}
    head = subprocess.Popen(
        [
            ray_cli,
            "start",
            "--head",
            "--node-ip-address=127.0.0.1",
            f"--port={port}",
            "--num-cpus=2",
            "--include-dashboard=false",
            "--block",
        ],
        env=env,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    sweep = [
        sys.executable,
        "-m",
        "pathrev",
        "sweep",
        "--scenario",
        str(ROOT / "scenarios" / "local-1d.toml"),
        "--grid",
        "eps_rev=50,inf",
        "--seeds",
        "0-1",
        "--steps",
        "120",
        "--no-progress",
    ]
    try:
        deadline = time.monotonic() + 300
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                if time.monotonic() > deadline or head.poll() is not None:
                    pytest.fail("the Ray head did not start")
                time.sleep(0.2)
        subprocess.run(
            [
                *sweep,
                "--engine",
                "ray",
                "--address",
                f"127.0.0.1:{port}",
                "--out",
                str(tmp_path / "cluster"),
            ],
            check=True,
            capture_output=True,
            timeout=600,
        )
        subprocess.run(
            [*sweep, "--out", str(tmp_path / "pool")], check=True, capture_output=True, timeout=600
        )
        assert (tmp_path / "cluster" / "results.csv").read_bytes() == (
            tmp_path / "pool" / "results.csv"
        ).read_bytes()
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(head.pid, signal.SIGTERM)
        with contextlib.suppress(subprocess.TimeoutExpired):
            head.wait(10)
        with contextlib.suppress(ProcessLookupError):
            os.killpg(head.pid, signal.SIGKILL)  # the head's children, if any are left
        head.wait()
