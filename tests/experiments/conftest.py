"""Fixtures of the local-experiment tests: the repository's scenarios, and short runs of them."""

from __future__ import annotations

from pathlib import Path

import pytest

from pathrev import scenarios
from pathrev.environments.simbox import SimBox
from pathrev.experiments.local import LocalConfig, run

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def load(name: str, **local_overrides):
    """A repository scenario, with keys of its ``[local]`` table replaced."""
    scenario = scenarios.load(SCENARIOS / name)
    if local_overrides:
        scenario = scenario.with_overrides({f"local.{k}": v for k, v in local_overrides.items()})
    return scenario


def local_run(
    out: Path, scenario, seed: int = 0, steps: int = 300, predictors=None, censor=None
) -> dict:
    """Run a local experiment on the scenario's simulator into ``out``; returns the summary."""
    config = LocalConfig(scenario, seed=seed, steps=steps, predictors=predictors, censor=censor)
    with SimBox.from_scenario(scenario, seed) as env:
        return run(config, env, out)


@pytest.fixture(scope="module")
def scenario_1d():
    return load("local-1d.toml")


@pytest.fixture(scope="module")
def scenario_2d():
    return load("local-2d-tuned.toml")


@pytest.fixture(scope="session")
def run_local():
    """:func:`local_run`, for the tests (the import mode keeps conftest out of imports)."""
    return local_run


@pytest.fixture(scope="session")
def scenario_named():
    """:func:`load`, for the tests."""
    return load
