"""Shipped scenarios: the package's copies are the ``scenarios/`` folder's files, found by name."""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

import pytest

from pathrev import scenarios
from pathrev.errors import ScenarioError

ROOT = Path(__file__).resolve().parents[2]
FOLDER = ROOT / "scenarios"


@pytest.mark.parametrize("suffix", [".toml", ".png"])
def test_the_package_copies_are_the_folders_files(suffix):
    """Every scenarios/*.toml (and floor plan, *.png) is shipped byte for byte, and nothing
    else is: they cannot drift. (Other pictures of the folder are the README's, not plans.)"""
    data = resources.files("pathrev.data")
    shipped = {f.name: f.read_bytes() for f in data.iterdir() if f.name.endswith(suffix)}
    folder = {p.name: p.read_bytes() for p in FOLDER.glob(f"*{suffix}")}
    if suffix == ".png":
        worlds = [tomllib.loads(p.read_text()).get("world", {}) for p in FOLDER.glob("*.toml")]
        plans = {w.get("map") for w in worlds}
        folder = {k: v for k, v in folder.items() if k in plans}
        assert folder
    assert shipped == folder


def test_package_data_ships_every_toml():
    """A non-editable install carries them: the package data of pathrev.data is every *.toml
    and every floor plan."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert {"*.toml", "*.png"} <= set(config["tool"]["setuptools"]["package-data"]["pathrev.data"])


@pytest.mark.parametrize("name", sorted(p.stem for p in FOLDER.glob("*.toml")))
def test_a_name_loads_the_shipped_scenario(name, tmp_path, monkeypatch):
    """``load(name)`` (and ``name.toml``) reads the shipped file, from any folder."""
    monkeypatch.chdir(tmp_path)
    by_name = scenarios.load(name)
    assert by_name.raw == scenarios.load(FOLDER / f"{name}.toml").raw
    assert scenarios.load(f"{name}.toml").raw == by_name.raw
    assert name in scenarios.shipped()


def test_a_file_wins_over_a_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "wall-run").write_text(
        'name = "mine"\n[world]\narena = [[0, 0], [500, 0], [500, 350], [0, 350]]\nhome = [40, 310, 0]\n'
    )
    assert scenarios.load("wall-run").name == "mine"


def test_unknown_name_suggests_the_nearest(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ScenarioError, match=r"did you mean 'local-1d'\?"):
        scenarios.load("local1d")


def test_misspelt_key_suggests_the_nearest():
    text = "[world]\narena = [[0, 0], [500, 0], [500, 350], [0, 350]]\nhome = [40, 310, 0]\n[explore]\nrunz = 3\n"
    with pytest.raises(
        ScenarioError, match=r"unknown key 'explore.runz'; did you mean 'explore.runs'\?"
    ):
        scenarios.loads(text, "x.toml")
