"""The README's code blocks run as written.

Shell blocks (```sh / ```bash): every line that is a ``samm`` command runs, in order, in one
temporary directory (a ``samm`` on the PATH that is this tree's ``python -m samm``), and must exit
0; the quick start's ``make`` lines and the explorer (a server that runs until stopped) are the
only lines left out, and the test names them. Python blocks run with this venv's Python. The
study-file block (```toml) loads as a study.
"""

from __future__ import annotations

import os
import re
import stat
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
SRC = str(ROOT / "src")
# Lines not run, and why: the quick start's own targets (make test runs this test) and a server.
NOT_RUN = {r"^make (demo|test)\b": "the quick start's make targets",
           r"^samm explore\b": "a web server that runs until stopped"}


def blocks(text: str) -> list[tuple[str, str]]:
    """The fenced code blocks of ``text``: (language, body)."""
    return [(m.group(1), m.group(2))
            for m in re.finditer(r"^```(\w*)\n(.*?)^```$", text, re.MULTILINE | re.DOTALL)]


def commands(body: str) -> list[str]:
    """The shell block's commands: continuation lines joined."""
    return [c.strip() for c in re.sub(r"\\\n\s*", " ", body).splitlines() if c.strip()]


def _shell_commands() -> list[str]:
    return [c for lang, body in blocks(README.read_text(encoding="utf-8"))
            if lang in {"sh", "bash"} for c in commands(body)]


def test_the_readme_has_the_blocks_this_test_runs():
    langs = [lang for lang, _ in blocks(README.read_text(encoding="utf-8"))]
    assert {"sh", "python", "toml"} <= set(langs)
    cmds = _shell_commands()
    left_out = [c for c in cmds if any(re.match(p, c) for p in NOT_RUN)]
    assert [c.split()[0] for c in cmds if c not in left_out] == ["samm"] * (len(cmds)
                                                                      - len(left_out))
    # the quick start is exactly two commands
    assert [c.split("#")[0].strip() for c in cmds[:2]] == ["make demo", "make test"]
    assert sorted({c.split()[0] + " " + c.split()[1] for c in left_out}) == [
        "make demo", "make test", "samm explore"]


def test_blocks_parser_on_a_sample():
    sample = "x\n```sh\nsamm a \\\n   --b 1   # c\nmake x\n```\n```python\nprint(1)\n```\n"
    found = blocks(sample)
    assert [lang for lang, _ in found] == ["sh", "python"]
    assert commands(found[0][1]) == ["samm a  --b 1   # c", "make x"]


@pytest.fixture
def shim(tmp_path):
    """A directory with a ``samm`` that runs this tree's samm, for the PATH."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    exe = bin_dir / "samm"
    exe.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m samm "$@"\n')
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR)
    return bin_dir


@pytest.mark.slow
def test_the_readmes_shell_commands_run(tmp_path, shim):
    work = tmp_path / "work"
    work.mkdir()
    env = {**os.environ, "PYTHONPATH": SRC, "PATH": f"{shim}{os.pathsep}{os.environ['PATH']}",
           "MPLBACKEND": "Agg"}
    ran = []
    for cmd in _shell_commands():
        if any(re.match(p, cmd) for p in NOT_RUN):
            continue
        done = subprocess.run(["bash", "-c", f"set -o pipefail; {cmd}"], cwd=work, env=env,
                              capture_output=True, text=True, timeout=900, check=False)
        assert done.returncode == 0, f"{cmd}\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
        assert "outside limits" not in done.stdout, cmd  # the examples' poses are reachable
        ran.append(cmd)
    assert len(ran) >= 15
    assert (work / "runs/a/report.html").is_file()
    assert (work / "my-study.toml").read_text().startswith("# The study of W. K. Harris")


@pytest.mark.slow
def test_the_readmes_python_blocks_run(tmp_path):
    env = {**os.environ, "PYTHONPATH": SRC}
    code = [body for lang, body in blocks(README.read_text(encoding="utf-8"))
            if lang == "python"]
    assert code
    for body in code:
        done = subprocess.run([sys.executable, "-c", body], cwd=tmp_path, env=env,
                              capture_output=True, text=True, timeout=600, check=False)
        assert done.returncode == 0, f"{body}\n{done.stderr[-3000:]}"


def test_the_readmes_study_file_loads(tmp_path):
    from samm.study import load_study

    tomls = [body for lang, body in blocks(README.read_text(encoding="utf-8"))
             if lang == "toml"]
    assert len(tomls) == 1
    path = tmp_path / "my-device.toml"
    path.write_text(tomls[0], encoding="utf-8")
    study = load_study(path)
    assert study.name == "my-device"
    assert study.unit == "in"
