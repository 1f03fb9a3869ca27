"""The README says what the repository holds: its scenario names, pictures and scripts exist."""

from __future__ import annotations

import re
from pathlib import Path

from pathrev.scenarios import shipped

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def test_the_list_of_shipped_scenarios_is_complete():
    """The sentence that names the shipped scenarios names every one of them, and no other."""
    found = re.search(r"also takes their\s+names: (.*?) \(a file of that name", README, re.S)
    assert found, "the README no longer lists the shipped scenarios"
    names = re.findall(r"`([a-z0-9-]+)`", found.group(1))
    assert names == shipped()


def test_every_picture_and_script_the_readme_names_is_there():
    """Each image, ``benchmarks/NAME.py`` and ``tests/...py`` the README names exists."""
    pictures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", README)
    named = re.findall(r"\b((?:benchmarks|tests)/[\w/]+\.py)\b", README)
    scripts = [s for s in named if s != "benchmarks/NAME.py"]
    assert pictures and scripts
    for path in [*pictures, *scripts]:
        assert (ROOT / path).is_file(), path


def test_every_benchmark_script_is_in_the_readme_table():
    """Each benchmark script (arenas.py aside, a shared module) has its line in the table."""
    for script in sorted((ROOT / "benchmarks").glob("*.py")):
        if script.name != "arenas.py":
            assert f"| `{script.name}` |" in README, script.name
