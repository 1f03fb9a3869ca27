"""Rerun is the viz layer's business: no module outside ``pathrev/viz`` imports it.

The command line may import it too, but only to start or connect a viewer; the algorithms
(theory, environments, predictors, experiments, explorer, sweep) know a Rerun sink only as an
observer.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "pathrev"
ALLOWED = ("viz", "cli")


def rerun_imports(path: Path) -> list[int]:
    """The lines of ``path`` that import ``rerun`` or one of its submodules (at any depth)."""
    lines = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        if any(n == "rerun" or n.startswith("rerun.") for n in names):
            lines.append(node.lineno)
    return sorted(lines)


def test_the_check_finds_an_import(tmp_path):
    sample = tmp_path / "m.py"
    sample.write_text("def f():\n    import rerun.blueprint as rrb\n\nfrom rerun import Scalars\n")
    assert rerun_imports(sample) == [2, 4]


def test_only_viz_imports_rerun():
    offenders = [
        f"{path.relative_to(PACKAGE.parent)}:{line}"
        for path in sorted(PACKAGE.rglob("*.py"))
        if path.relative_to(PACKAGE).parts[0] not in ALLOWED
        for line in rerun_imports(path)
    ]
    assert offenders == []
    assert rerun_imports(PACKAGE / "viz" / "sweep.py")  # the check sees the viz layer's imports
