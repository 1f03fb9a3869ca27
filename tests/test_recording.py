"""events.jsonl: append and read back, cut last lines, corrupt lines, foreign files."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pathrev.errors import RecordingError
from pathrev.recording import EventLog, atomic_write_json, dumps, finite_json, read_events


def _log(path, n):
    with EventLog.create(path, {"kind": "local", "seed": 3}) as log:
        for k in range(n):
            log.append({"type": "step", "k": k})


def test_roundtrip(tmp_path):
    """Events come back in order, numbered from 0, after the header."""
    _log(tmp_path / "events.jsonl", 5)
    header, events = read_events(tmp_path)
    assert header["kind"] == "local" and header["version"] == 1
    assert [e["k"] for e in events] == list(range(5)) == [e["i"] for e in events]


def test_cut_last_line_dropped_with_warning_and_resume_continues(tmp_path):
    """A cut last line is dropped on resume; numbering carries on from the last whole event."""
    p = tmp_path / "events.jsonl"
    _log(p, 3)
    with open(p, "ab") as f:
        f.write(b'{"type":"step","k":3,"i"')
    with pytest.warns(RuntimeWarning, match="cut"):
        log, _header, events = EventLog.resume(p)
    assert len(events) == 3
    log.append({"type": "step", "k": 3})
    log.close()
    _, events = read_events(p)
    assert [e["i"] for e in events] == [0, 1, 2, 3]


def test_corrupt_line_in_the_middle_names_the_line(tmp_path):
    """A corrupt line that is not the last is an error naming its line number."""
    p = tmp_path / "events.jsonl"
    _log(p, 3)
    lines = p.read_text().splitlines()
    lines[2] = "{not json"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(RecordingError, match="line 3 is corrupt"):
        read_events(p)


@pytest.mark.parametrize(
    "content, match",
    [("", "empty"), ('{"foo": 1}\n', "not a pathrev session header"),
     ('{"type": "session", "version": 99}\n', "version 99")],
    ids=["empty", "foreign", "wrong-version"],
)
def test_bad_recordings(tmp_path, content, match):
    """Empty, foreign and wrong-version recordings are RecordingErrors."""
    p = tmp_path / "events.jsonl"
    p.write_text(content)
    with pytest.raises(RecordingError, match=match):
        read_events(p)


def test_create_refuses_to_overwrite(tmp_path):
    """A new recording never overwrites an existing one."""
    _log(tmp_path / "events.jsonl", 1)
    with pytest.raises(RecordingError, match="already"):
        EventLog.create(tmp_path / "events.jsonl", {"kind": "local"})


def test_atomic_write_json_is_strict_json(tmp_path):
    """Derived JSON files are strict JSON even with infinite values."""
    atomic_write_json(tmp_path / "s.json", {"eps": float("inf")})
    assert json.loads((tmp_path / "s.json").read_text()) == {"eps": "inf"}
    assert [p.name for p in tmp_path.iterdir()] == ["s.json"]


def test_atomic_write_gives_ordinary_permissions(tmp_path):
    """A derived file gets the permissions the umask allows, not mkstemp's 0600."""
    import os

    umask = os.umask(0o022)
    try:
        atomic_write_json(tmp_path / "s.json", {})
    finally:
        os.umask(umask)
    assert (tmp_path / "s.json").stat().st_mode & 0o777 == 0o644


def test_new_folders_are_distinct_and_made_at_once(tmp_path, monkeypatch):
    """Folders asked for in the same second are all distinct, and exist when returned."""
    import time

    from pathrev.recording import new_folder

    monkeypatch.setattr(time, "strftime", lambda fmt, *a: "20260101-120000")
    made = [new_folder(tmp_path / "recordings") for _ in range(4)]
    assert [p.name for p in made] == [
        "20260101-120000", "20260101-120000-2", "20260101-120000-3", "20260101-120000-4"
    ]  # fmt: skip
    assert all(p.is_dir() and not any(p.iterdir()) for p in made)


def test_two_logs_on_one_file_the_second_is_refused(tmp_path):
    """Two sessions creating one events.jsonl: the second is a RecordingError, the first's
    recording goes on untouched."""
    path = tmp_path / "events.jsonl"
    first = EventLog.create(path, {"kind": "local", "seed": 1})
    with pytest.raises(RecordingError, match="already there"):
        EventLog.create(path, {"kind": "local", "seed": 2})
    first.append({"type": "step"})
    first.close()
    header, events = read_events(path)
    assert header["seed"] == 1 and len(events) == 1


# JSON-like values as events hold them: numbers of every kind (NaN and infinities among
# them), strings, None, and lists, tuples and dicts nested in each other.
_scalars = (
    st.none()
    | st.booleans()
    | st.integers()
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.sampled_from([math.inf, -math.inf, math.nan, 0.0, -0.0, 1e308])
    | st.text(max_size=8)
)
_values = st.recursive(
    _scalars,
    lambda inner: st.lists(inner, max_size=4)
    | st.lists(inner, max_size=4).map(tuple)
    | st.dictionaries(st.text(max_size=6), inner, max_size=4),
    max_leaves=30,
)


def _walked(value) -> str:
    """The line as every value was written before the fast path: walked, then encoded."""
    return json.dumps(finite_json(value), allow_nan=False, separators=(",", ":"))


@settings(max_examples=400, deadline=None)
@given(_values)
def test_dumps_writes_what_the_walk_writes(value):
    """The one-pass encoding gives the walked encoding's text, finite or not, for any nesting."""
    assert dumps(value) == _walked(value)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.dictionaries(st.text(max_size=6), _values, max_size=4), max_size=5))
def test_logged_bytes_are_those_of_the_walk(tmp_path_factory, events):
    """The bytes of ``events.jsonl`` are, line by line, the walked encoding of each event."""
    path = tmp_path_factory.mktemp("log") / "events.jsonl"
    header = {"kind": "local", "eps": math.inf}
    with EventLog.create(path, header) as log:
        for e in events:
            log.append({"type": "step", **e})
    want = [_walked({"type": "session", "version": 1, **header})]
    want += [_walked({"type": "step", **e, "i": i}) for i, e in enumerate(events)]
    assert path.read_bytes() == "".join(w + "\n" for w in want).encode()


def test_non_finite_values_are_written_as_strings():
    """NaN and the infinities, at any depth, become the strings the reader expects."""
    line = dumps({"a": [1.0, (math.nan, {"b": -math.inf})], "c": math.inf})
    assert line == '{"a":[1.0,["nan",{"b":"-inf"}]],"c":"inf"}'
    with pytest.raises(ValueError):  # a non-finite key is refused, as before
        dumps({math.inf: 1})


@settings(max_examples=60, deadline=None)
@given(_values)
def test_atomic_json_writes_what_the_walk_writes(tmp_path_factory, value):
    """Derived JSON files, too, hold the walked encoding's text."""
    path = tmp_path_factory.mktemp("json") / "x.json"
    atomic_write_json(path, value)
    want = json.dumps(finite_json(value), indent=2, sort_keys=False, allow_nan=False) + "\n"
    assert path.read_text() == want


def test_a_temporary_file_a_kill_left_is_dropped_by_the_next_write(tmp_path):
    from pathrev.recording import atomic_write_json

    (tmp_path / ".summary.json.k1ll3d").write_text('{"half": ')
    (tmp_path / ".tree.json.other").write_text("kept: another file's")
    atomic_write_json(tmp_path / "summary.json", {"steps": 3})
    assert sorted(p.name for p in tmp_path.iterdir()) == [".tree.json.other", "summary.json"]
    assert (tmp_path / "summary.json").read_text() == '{\n  "steps": 3\n}\n'
