"""Security: no file is ever unpickled or evaluated, nothing listens beyond loopback, and one
robot's port is driven by one session at a time."""

from __future__ import annotations

import ast
import itertools
import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import pathrev
from pathrev import cli
from pathrev.environments.khepera import open_khepera, open_port
from pathrev.environments.virtual import VirtualKhepera
from pathrev.errors import PortError

PACKAGE = Path(pathrev.__file__).resolve().parent
SOURCES = sorted(PACKAGE.rglob("*.py"))

#: Modules that turn bytes into code or objects.
UNSAFE_MODULES = {
    "pickle",
    "cPickle",
    "_pickle",
    "dill",
    "cloudpickle",
    "marshal",
    "shelve",
    "jsonpickle",
}
#: Calls that run text as code, or text through a shell.
UNSAFE_CALLS = {"eval", "exec", "execfile", "__import__"}
UNSAFE_ATTRIBUTES = {("yaml", "load"), ("yaml", "unsafe_load"), ("yaml", "full_load"),
                     ("os", "system"), ("os", "popen"), ("torch", "load")}  # fmt: skip
#: Rerun's own servers bind every interface (see the viz docs): never called.
OPEN_SERVERS = {"serve_grpc", "serve_web_viewer", "serve_web", "spawn"}
LOOPBACK = "127.0.0.1"


def unsafe(source: str) -> list[str]:
    """What in ``source`` could run a file's content as code, or serve beyond loopback."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import | ast.ImportFrom):
            names = [a.name for a in node.names] + (
                [node.module] if isinstance(node, ast.ImportFrom) and node.module else []
            )
            found += [f"import {n}" for n in names if n.split(".")[0] in UNSAFE_MODULES]
        elif isinstance(node, ast.Call):
            f = node.func
            if isinstance(f, ast.Name) and f.id in UNSAFE_CALLS:
                found.append(f"{f.id}()")
            if isinstance(f, ast.Attribute):
                base = f.value.id if isinstance(f.value, ast.Name) else None
                if (base, f.attr) in UNSAFE_ATTRIBUTES:
                    found.append(f"{base}.{f.attr}()")
                if base in ("rr", "rerun") and f.attr in OPEN_SERVERS:
                    found.append(f"{base}.{f.attr}()")
                if f.attr == "bind" and node.args and isinstance(node.args[0], ast.Tuple):
                    host = node.args[0].elts[0]
                    if not (isinstance(host, ast.Constant) and host.value == LOOPBACK):
                        found.append(f"bind to {ast.unparse(host)}")
                if f.attr == "load" and base in ("np", "numpy"):
                    for kw in node.keywords:
                        if kw.arg == "allow_pickle":
                            found.append("numpy.load(allow_pickle=...)")
            for kw in node.keywords:
                if kw.arg == "shell" and not (
                    isinstance(kw.value, ast.Constant) and kw.value.value is False
                ):
                    found.append("shell=True")
        elif isinstance(node, ast.List):
            items = [e.value if isinstance(e, ast.Constant) else None for e in node.elts]
            for flag, value in itertools.pairwise(items):
                if flag in ("--bind", "--host") and value != LOOPBACK:
                    found.append(f"{flag} {value}")
        elif isinstance(node, ast.Constant) and node.value in ("0.0.0.0", "::"):
            found.append(f"address {node.value!r}")
    return found


def test_package_source_unpickles_evaluates_and_serves_nothing_unsafe():
    """No pickle, marshal, eval, exec, yaml.load or shell=True anywhere in the package, and
    no bind, --bind or Rerun server beyond loopback."""
    assert len(SOURCES) > 50
    found = {str(p.relative_to(PACKAGE)): unsafe(p.read_text()) for p in SOURCES}
    assert {k: v for k, v in found.items() if v} == {}


@pytest.mark.parametrize(
    "snippet",
    [
        "import pickle\npickle.load(open('x', 'rb'))",
        "from pickle import loads",
        "import marshal",
        "eval(open('f').read())",
        "exec(code)",
        "import yaml\nyaml.load(text)",
        "subprocess.run(cmd, shell=True)",
        "os.system('ls')",
        "s.bind(('0.0.0.0', 80))",
        "s.bind(('', 80))",
        "cmd = ['rerun', '--bind', '0.0.0.0']",
        "rr.serve_grpc()",
        "np.load('a.npy', allow_pickle=True)",
    ],
    ids=[
        "pickle-load",
        "from-pickle",
        "marshal",
        "eval",
        "exec",
        "yaml-load",
        "shell",
        "os-system",
        "bind-any",
        "bind-empty",
        "bind-flag",
        "rerun-serve",
        "numpy-pickle",
    ],
)
def test_the_checker_sees_each_unsafe_form(snippet):
    """The source check is not blind: each unsafe form is found."""
    assert unsafe(textwrap.dedent(snippet))


def test_a_spawned_viewer_listens_on_loopback_only(tmp_path):
    """The live viewer pathrev starts is told to bind 127.0.0.1, and the address it streams
    to is on loopback."""
    from pathrev.viz.stream import spawn_viewer

    seen = tmp_path / "argv.json"
    viewer = tmp_path / "viewer.py"
    fake = tmp_path / "rerun"
    fake.write_text(f'#!/bin/sh\nexec "{sys.executable}" "{viewer}" "$@"\n')
    viewer.write_text(textwrap.dedent(f"""\
        import json, os, socket, sys, time
        argv = sys.argv[1:]
        json.dump({{"argv": argv, "pid": os.getpid()}}, open({str(seen)!r}, "w"))
        s = socket.socket()
        s.bind((argv[argv.index("--bind") + 1], int(argv[argv.index("--port") + 1])))
        s.listen()
        time.sleep(20)
        """))  # fmt: skip
    fake.chmod(0o755)
    address = spawn_viewer(fake)
    started = json.loads(seen.read_text())
    try:
        argv = started["argv"]
        assert argv[argv.index("--bind") + 1] == LOOPBACK
        assert address.startswith(f"rerun+http://{LOOPBACK}:")
    finally:
        os.kill(started["pid"], signal.SIGTERM)  # the fake viewer, by its own id


@pytest.fixture
def virtual_khepera():
    with VirtualKhepera(seed=0) as vk:
        yield vk


def test_a_second_driver_on_a_held_port_is_refused(virtual_khepera):
    """While one Khepera session holds the port, opening it again through the driver fails
    with a PortError saying it is in use, and the first session goes on undisturbed."""
    first = open_khepera(virtual_khepera.path, home="virtual", timeout=5.0)
    try:
        with pytest.raises(PortError, match=f"port {virtual_khepera.path} is in use"):
            open_khepera(virtual_khepera.path, home="virtual", timeout=5.0)
        assert len(first.read().proximity) == 8
    finally:
        first.close()
    open_khepera(virtual_khepera.path, home="virtual", timeout=5.0).close()  # free again


def test_a_second_session_in_another_process_is_refused(virtual_khepera, tmp_path, capsys):
    """Another process holds the robot's port: 'pathrev local --port' is one line naming the
    port as in use, exit 2, and no recording folder."""
    hold = (
        "import sys\nfrom pathrev.environments.khepera import open_port\n"
        "p = open_port(sys.argv[1])\nprint('held', flush=True)\nsys.stdin.read()"
    )
    holder = subprocess.Popen(
        [sys.executable, "-c", hold, virtual_khepera.path],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        out = tmp_path / "run"
        scenario = str(Path(__file__).resolve().parents[2] / "scenarios" / "local-1d.toml")
        status = cli.main(["local", "--scenario", scenario, "--steps", "6",
                           "--port", virtual_khepera.path, "--out", str(out)])  # fmt: skip
        err = capsys.readouterr().err
        assert status == 2 and err.count("\n") == 1 and "is in use" in err
        assert virtual_khepera.path in err and not out.exists()
    finally:
        holder.communicate("", timeout=10)
    open_port(virtual_khepera.path).close()  # released with the process
