"""Scenario files: TOML, read with the standard library, validated once at load.

A scenario is a typed tree of frozen dataclasses; the rest of the code never re-checks it.
Its top-level tables, each parsed by a module of this package:

- ``[world]`` (:mod:`.world`) — the arena, HOME, the robot's motion and sensor models,
  scheduled jams and reboots. Required.
- ``[local]`` (:mod:`.local`) — a local 1D/2D experiment: actions, thresholds, metrics,
  predictors.
- ``[explore]`` (:mod:`.explore`) — the global explorer: branch probabilities, depth bounds,
  thresholds, predefined runs.

The format is documented in ``scenarios/README.md``. Errors name the file and the key (with a
"did you mean" for a misspelt one). The parsed TOML is kept as ``raw`` so that sweeps can
override dotted keys and parse again.

Shipped scenarios: the files of the repository's ``scenarios/`` folder are also package data
(``pathrev/data/``), so an installed pathrev finds them by name: ``load("wall-run")`` (or
``--scenario wall-run``). A path that names a file always wins over a name; :func:`shipped`
lists the names. The tests check that the two copies are the same files.
"""

from __future__ import annotations

import copy
import difflib
import importlib
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from pathrev.errors import ScenarioError
from pathrev.scenarios._table import Table

#: Top-level tables and the module that parses each.
SECTIONS = ("world", "local", "explore")
#: The embedded default: the thesis' box with HOME in a corner.
DEFAULT = "box.toml"


@dataclass(frozen=True)
class Scenario:
    """A whole scenario file, parsed and validated."""

    name: str
    description: str
    world: Any
    local: Any | None
    explore: Any | None
    source: str
    raw: dict

    def simulator(self, seed: int) -> Any:
        """The simulated robot of an exploration session seeded ``seed``: a box of the
        scenario's ``[world]`` made afresh for each run from ``(seed, run)``
        (:func:`pathrev.environments.simbox.session_box`), so that resuming is exact. The
        explorer takes its simulator from here, knowing no simulator itself.

        >>> load(None).simulator(0).name
        'simbox'
        """
        from pathrev.environments.simbox import session_box

        return session_box(self.world, seed)

    def with_overrides(self, overrides: dict[str, Any]) -> Scenario:
        """The scenario with dotted keys replaced (``{"local.eps_rev": 50}``), validated again."""
        data = copy.deepcopy(self.raw)
        for dotted, value in overrides.items():
            set_dotted(data, dotted, value, self.source)
        return from_dict(data, self.source)


def set_dotted(data: dict, dotted: str, value: Any, source: str = "<scenario>") -> None:
    """Set ``data[a][b][c] = value`` for ``dotted = "a.b.c"``; the parent tables must exist.

    >>> d = {"local": {"eps_rev": 100}}
    >>> set_dotted(d, "local.eps_rev", 50); d
    {'local': {'eps_rev': 50}}
    >>> set_dotted(d, "nowhere.x", 1)
    Traceback (most recent call last):
    pathrev.errors.ScenarioError: <scenario>: no table 'nowhere' for key 'nowhere.x'
    """
    *parents, last = dotted.split(".")
    node = data
    for i, part in enumerate(parents):
        if not isinstance(node, dict) or part not in node or not isinstance(node[part], dict):
            where = ".".join(parents[: i + 1])
            raise ScenarioError(f"{source}: no table '{where}' for key '{dotted}'")
        node = node[part]
    node[last] = value


def from_dict(data: dict, source: str = "<scenario>") -> Scenario:
    """Validate parsed TOML and build the :class:`Scenario`."""
    top = Table(data, source)
    name = top.string("name", Path(source).stem)
    description = top.string("description", "")
    sections: dict[str, Any] = {}
    for section in SECTIONS:
        table = top.table(section, required=(section == "world"))
        if table is None:
            sections[section] = None
            continue
        module = importlib.import_module(f"{__name__}.{section}")
        sections[section] = module.parse(table)
        table.done()
    top.done()
    return Scenario(name=name, description=description, source=source, raw=data, **sections)


def loads(text: str, source: str = "<string>") -> Scenario:
    """Parse a scenario from TOML text; ``source`` names it in errors."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{source}: not valid TOML: {exc}") from None
    return from_dict(data, source)


def exploring(name: str = "explore", **explore: Any) -> Scenario:
    """A scenario of an ``[explore]`` table alone, for an environment of your own (a robot of
    yours, a :class:`pathrev.gym.GymEnvironment`): ``explore`` holds the table's keys. Its
    ``[world]`` is the embedded box's, which such an environment does not use.

    >>> s = exploring("grid", eps_local=0, eps_back_path=0, strategy="thesis", runs=50)
    >>> s.name, s.explore.eps_local, s.explore.strategy, s.explore.runs
    ('grid', 0.0, 'thesis', 50)
    >>> exploring(runs=0)
    Traceback (most recent call last):
    pathrev.errors.ScenarioError: explore.toml: key 'explore.runs': must be >= 1 when there are no predefined runs
    """
    data = copy.deepcopy(load(None).raw)
    data["name"] = name
    data["description"] = f"{name}: an exploration of an environment of its own"
    data["explore"] = dict(explore)
    return from_dict(data, f"{name}.toml")


def shipped() -> list[str]:
    """The names of the scenarios that ship with pathrev (``box``, ``wall-run``, ...).

    >>> {"box", "local-1d", "wall-run"} <= set(shipped())
    True
    """
    data = resources.files("pathrev.data")
    return sorted(f.name.removesuffix(".toml") for f in data.iterdir() if f.name.endswith(".toml"))


def _shipped_name(path: str | Path) -> str | None:
    """The shipped scenario that ``path`` names (``wall-run`` or ``wall-run.toml``), if any."""
    text = str(path)
    if "/" in text or "\\" in text:
        return None
    name = text.removesuffix(".toml")
    return name if name in shipped() else None


def load(path: str | Path | None = None) -> Scenario:
    """Load a scenario file, or a shipped scenario by name (``"wall-run"``); ``None`` loads
    the embedded default (the thesis' box). A file at ``path`` wins over a shipped name."""
    if path is None:
        text = resources.files("pathrev.data").joinpath(DEFAULT).read_text(encoding="utf-8")
        return loads(text, f"<default {DEFAULT}>")
    name = None if Path(path).exists() else _shipped_name(path)
    if name is not None:
        text = resources.files("pathrev.data").joinpath(f"{name}.toml").read_text(encoding="utf-8")
        return loads(text, f"<shipped {name}.toml>")
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        names = shipped()
        close = difflib.get_close_matches(str(path).removesuffix(".toml"), names, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise ScenarioError(
            f"{path}: no such scenario file, nor a shipped scenario ({', '.join(names)}){hint}"
        ) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: cannot read the scenario file ({exc})") from None
    return loads(text, str(path))
