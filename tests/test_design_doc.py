"""``docs/design.md`` is what the code cites for its design decisions: every citation resolves."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DESIGN = ROOT / "docs" / "design.md"
#: A citation: ``docs/design.md`` followed (within a few words) by labels such as R1, D4, F6.
CITATION = re.compile(r"docs/design\.md[^\n]{0,12}?\b((?:[RDF]\d+)(?:\s*(?:,|and)\s*[RDF]\d+)*)")


def labels() -> set[str]:
    return set(re.findall(r"^- \*\*([RDF]\d+)(?: —|\*\* —)", DESIGN.read_text(), re.MULTILINE))


def citations() -> list[tuple[str, str]]:
    out = []
    files = [
        *ROOT.glob("pathrev/**/*.py"),
        *ROOT.glob("tests/**/*.py"),
        *ROOT.glob("benchmarks/*.py"),
    ]
    files += [*ROOT.glob("scenarios/*.toml"), ROOT / "README.md"]
    for path in files:
        for match in CITATION.finditer(path.read_text(encoding="utf-8")):
            for label in re.findall(r"[RDF]\d+", match.group(1)):
                out.append((str(path.relative_to(ROOT)), label))
    return out


def test_labels_are_numbered_in_order():
    found = labels()
    for kind in "RDF":
        numbers = sorted(int(x[1:]) for x in found if x[0] == kind)
        assert numbers == list(range(1, len(numbers) + 1)), kind


def test_every_citation_names_a_label_of_the_page():
    cited = citations()
    assert len(cited) >= 8  # the check sees the code's citations
    assert [c for c in cited if c[1] not in labels()] == []


def test_no_citation_of_a_file_outside_the_repository():
    files = [*ROOT.glob("pathrev/**/*.py"), *ROOT.glob("tests/**/*.py"), ROOT / "README.md"]
    outside = "DESIGN" + ".md"  # spelled apart, so that this file does not cite it
    assert [str(p) for p in files if outside in p.read_text(encoding="utf-8")] == []
