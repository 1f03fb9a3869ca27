"""Shared fixtures and markers."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

# Test-only helpers (``waiting``) importable from every test module.
HERE = str(Path(__file__).resolve().parent)
if HERE not in sys.path:
    sys.path.insert(0, HERE)


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False, help="run slow tests")
    parser.addoption(
        "--port", default=None, help="a real Khepera's serial port, for hardware tests"
    )


def pytest_collection_modifyitems(config, items):
    skip_slow = pytest.mark.skip(reason="slow: run with --runslow")
    skip_hw = pytest.mark.skip(reason="hardware: run with --port DEVICE")
    for item in items:
        if "slow" in item.keywords and not config.getoption("--runslow"):
            item.add_marker(skip_slow)
        if "hardware" in item.keywords and not config.getoption("--port"):
            item.add_marker(skip_hw)


@pytest.fixture(autouse=True, scope="session")
def _rerun_offline(tmp_path_factory):
    """Keep Rerun's analytics and config out of the user's home during tests."""
    home = tmp_path_factory.mktemp("xdg")
    os.environ.setdefault("XDG_CONFIG_HOME", str(home / "config"))
    os.environ.setdefault("XDG_DATA_HOME", str(home / "data"))
    os.environ.setdefault("RERUN_ANALYTICS", "0")
