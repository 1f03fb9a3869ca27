"""Gymnasium stays optional: only pathrev.gym imports it, and the extras declare it."""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            names.add(node.module.split(".")[0])
    return names


def test_only_pathrev_gym_imports_gymnasium():
    """No module outside pathrev/gym imports gymnasium (so `pip install pathrev` suffices)."""
    offenders = [
        str(p.relative_to(ROOT))
        for p in (ROOT / "pathrev").rglob("*.py")
        if "gym" not in p.relative_to(ROOT / "pathrev").parts[:1] and "gymnasium" in _imports(p)
    ]
    assert offenders == []
    assert "gymnasium" in _imports(ROOT / "pathrev" / "gym" / "shield.py")


def test_gymnasium_is_in_the_gym_and_test_extras():
    """`pip install 'pathrev[gym]'` and the test extra both bring gymnasium >= 1.0."""
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"
    ]
    assert "gymnasium>=1.0" in extras["gym"] and "gymnasium>=1.0" in extras["test"]
    assert not any(
        "gymnasium" in d
        for d in tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    )
