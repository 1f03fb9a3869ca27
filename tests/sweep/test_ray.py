"""The same small sweep on the process pool and on a local Ray gives the same table, byte for byte."""

from __future__ import annotations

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
