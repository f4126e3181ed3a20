"""The first run's notice: which kernels a cold start compiles, and the line that says so."""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from _tools import FIRST_RUN_NOTICE, without_first_run_notice
from samm import _jit
from samm.cli._common import first_run_notice

SRC = str(Path(__file__).resolve().parents[1] / "src")
NOTICE = "compiling kernels, first run only"


def _kernel_module(tmp_path: Path):
    """A module file of one cached kernel, imported from ``tmp_path`` (its cache lands there)."""
    path = tmp_path / "samm_cold_probe.py"
    path.write_text("from samm._jit import jit\n\n\n@jit\ndef twice(x):\n    return 2.0 * x\n")
    spec = importlib.util.spec_from_file_location("samm_cold_probe", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_uncached_names_a_kernel_until_its_first_call_caches_it(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    module = _kernel_module(tmp_path)
    assert _jit.uncached([module.twice]) == [module.twice]
    assert not list(tmp_path.glob("__pycache__/*.nbi"))  # asking compiled nothing
    assert module.twice(1.5) == 3.0
    assert _jit.uncached([module.twice]) == []
    # a fresh process' view: a new dispatcher of the same source finds the cached entry
    again = _kernel_module(tmp_path)
    assert again.twice is not module.twice
    assert _jit.uncached([again.twice]) == []


def test_uncached_says_nothing_with_the_cache_off(tmp_path, monkeypatch):
    module = _kernel_module(tmp_path)
    monkeypatch.setattr(_jit, "_CACHE", False)
    assert _jit.cache_enabled() is False
    assert _jit.uncached([module.twice]) == []


@pytest.mark.parametrize("command", sorted(_jit.FIRST_CALLS))
def test_notice_when_an_operations_kernels_are_cold(command, monkeypatch, capsys):
    monkeypatch.setattr(_jit, "uncached", lambda kernels: list(kernels))
    first_run_notice(argparse.Namespace(json=False), command)
    out, err = capsys.readouterr()
    assert out == ""
    seconds = sum(_jit.entry_seconds(s) for _, _, s in _jit.FIRST_CALLS[command])
    assert err == (f"samm: {NOTICE} — about {seconds} s (later runs load them from the on-disk"
                   " cache)\n")


@pytest.mark.parametrize("command", sorted(_jit.FIRST_CALLS))
def test_the_tests_drop_exactly_the_notice_line(command, monkeypatch, capsys):
    """tests/_tools.without_first_run_notice, which the refusal tests read stderr through,
    matches the line the command line prints, and drops it only as the first line."""
    monkeypatch.setattr(_jit, "uncached", lambda kernels: list(kernels))
    first_run_notice(argparse.Namespace(json=False), command)
    notice = capsys.readouterr().err
    assert FIRST_RUN_NOTICE.fullmatch(notice.removesuffix("\n"))
    error = "samm: error: --out run: in use by pid 12\n"
    assert without_first_run_notice(notice + error) == error
    assert without_first_run_notice(error) == error
    assert without_first_run_notice(error + notice) == error + notice
    assert without_first_run_notice(notice + notice + error) == notice + error
    assert without_first_run_notice(notice) == ""
    assert without_first_run_notice("x" + notice + error) == "x" + notice + error


def test_notice_counts_only_the_cold_kernels(monkeypatch, capsys):
    entries = _jit.FIRST_CALLS["run_study"]
    second = getattr(importlib.import_module(entries[1][0]), entries[1][1])
    monkeypatch.setattr(_jit, "uncached", lambda kernels: [k for k in kernels if k is second])
    first_run_notice(argparse.Namespace(json=False), "run_study")
    assert f"about {_jit.entry_seconds(entries[1][2])} s" in capsys.readouterr().err


def test_alternative_kernels_are_cold_only_when_none_is_cached(monkeypatch, capsys):
    """The sweep calls sweep_groups or sweep_chunk depending on the study: one of them cached
    means the command has run before, and only both cold is a first run."""
    module, names, seconds = _jit.FIRST_CALLS["run_study"][0]
    alternatives = [getattr(importlib.import_module(module), n) for n in names.split("|")]
    assert len(alternatives) == 2
    for cold in (alternatives[:1], alternatives[1:]):
        monkeypatch.setattr(_jit, "uncached",
                            lambda kernels, cold=cold: [k for k in kernels if k in cold])
        first_run_notice(argparse.Namespace(json=False), "run_study")
        assert capsys.readouterr().err == ""
    monkeypatch.setattr(_jit, "uncached",
                        lambda kernels: [k for k in kernels if k in alternatives])
    first_run_notice(argparse.Namespace(json=False), "run_study")
    assert f"about {_jit.entry_seconds(seconds)} s" in capsys.readouterr().err


def test_the_estimate_is_the_mechanisms(monkeypatch):
    """With the study's mechanism, each entry's figure is its type's (the others' when it has
    none), and the notice names the sum of the cold entries' figures."""
    monkeypatch.setattr(_jit, "uncached", lambda kernels, kind=None: list(kernels))

    class Mech:
        kernel_id, type = 0, "rpr3"

    class Workspace:
        layers = ()

    class Study:
        mechanism, workspace = Mech(), Workspace()

    def expected(name, table=_jit.FIRST_CALLS):
        return sum(_jit.entry_seconds(s, name) for _, _, s in table["run_study"])

    assert _jit.cold_start_seconds("run_study", Study()) == expected("rpr3")
    Mech.type = "no-such-type"
    assert _jit.cold_start_seconds("run_study", Study()) == expected("no-such-type")
    Workspace.layers = ("clearance",)
    assert _jit.cold_start_seconds("run_study", Study()) == expected("no-such-type",
                                                                    _jit.LAYERED_CALLS)
    # a haptic layer adds its own pass; alone, the sweep is the plain one (not the layered)
    Workspace.layers = ("clearance", "inertia")
    haptic = sum(_jit.entry_seconds(s, "no-such-type") for _, _, s in
                 _jit.HAPTIC_CALLS["run_study"])
    assert haptic > 0
    assert _jit.cold_start_seconds("run_study", Study()) == expected(
        "no-such-type", _jit.LAYERED_CALLS) + haptic
    Workspace.layers = ("resolution",)
    assert _jit.cold_start_seconds("run_study", Study()) == expected("no-such-type") + haptic
    assert _jit.entry_seconds({"rpr3": 5, "*": 2}, "rrr3") == 2
    assert _jit.entry_seconds({"rpr3": 5, "*": 2}, "rpr3") == 5
    assert _jit.entry_seconds({"rpr3": 5, "*": 2}) == 5
    assert _jit.entry_seconds(3, "rrr3") == 3


def _per_kind_module(tmp_path: Path):
    path = tmp_path / "samm_kind_probe.py"
    path.write_text("from samm._jit import jit, per_kind\n\n\n@per_kind\ndef scaled(kind):\n"
                    "    @jit\n    def scaled(x):\n        return kind * x\n    return scaled\n")
    spec = importlib.util.spec_from_file_location("samm_kind_probe", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_per_kind_kernel_is_cold_for_a_kind_not_compiled_yet(tmp_path, monkeypatch):
    """One kind's compilation in the cache does not make another kind's first call warm."""
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    module = _per_kind_module(tmp_path)
    assert _jit.uncached([module.scaled], 2) == [module.scaled]
    assert module.scaled(2, 1.5) == 3.0
    again = _per_kind_module(tmp_path).scaled  # a fresh process' view
    assert _jit.uncached([again], 2) == []
    assert _jit.uncached([again], 3) == [again]
    assert _jit.uncached([again]) == []  # any kind's


def test_compile_seconds_counts_a_first_call_only(tmp_path, monkeypatch):
    """The compile clock grows on a kernel's first call (its compilation) and not on later
    calls, which run the compiled code."""
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    module = _kernel_module(tmp_path)
    before = _jit.compile_seconds()
    assert module.twice(2.0) == 4.0
    compiled = _jit.compile_seconds()
    assert compiled > before
    for _ in range(100):
        module.twice(3.0)
    assert _jit.compile_seconds() == compiled


def test_no_notice_when_warm_or_with_json(monkeypatch, capsys):
    monkeypatch.setattr(_jit, "uncached", lambda kernels: [])
    first_run_notice(argparse.Namespace(json=False), "run_study")
    monkeypatch.setattr(_jit, "uncached", lambda kernels: list(kernels))
    first_run_notice(argparse.Namespace(json=True), "run_study")
    assert capsys.readouterr() == ("", "")


@pytest.mark.own_kernel_cache
@pytest.mark.slow
def test_a_cold_evaluate_says_it_compiles_and_a_warm_one_does_not(tmp_path):
    env = {**os.environ, "PYTHONPATH": SRC, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    env.pop("SAMM_JIT_CACHE", None)
    cmd = [sys.executable, "-m", "samm", "evaluate", "--step", "1.0"]
    runs = [subprocess.run(cmd + extra, capture_output=True, text=True, env=env, cwd=tmp_path,
                           timeout=600, check=False) for extra in ([], [], ["--json"])]
    assert [r.returncode for r in runs] == [0, 0, 0]
    assert NOTICE in runs[0].stderr
    assert NOTICE not in runs[1].stderr
    assert NOTICE not in runs[2].stderr
    assert json.loads(runs[2].stdout)["workspaces"]  # stdout stays strict JSON


def test_the_command_line_names_only_known_operations():
    """Every operation the commands ask about is one the library lists (a typo would raise
    KeyError at the command's start), and an unknown one is refused with the known ones."""
    import re

    cli_dir = Path(SRC) / "samm" / "cli"
    asked = {m for path in cli_dir.glob("*.py")
             for m in re.findall(r'first_run_notice\(args, "(\w+)"', path.read_text("utf-8"))}
    assert asked == set(_jit.FIRST_CALLS)
    with pytest.raises(KeyError, match=r"unknown operation 'optimize' .*run_study"):
        _jit.cold_start_seconds("optimize")


def test_a_spatial_study_counts_its_own_kernels(monkeypatch):
    """The first-run estimate of a Delta's study sums the 3-D stage's kernels
    (:data:`samm._jit.SPATIAL_CALLS`), not the planar ones (its mechanism has no planar
    kernel id)."""
    from samm.study import load_study

    study = load_study(preset="novint-falcon")
    monkeypatch.setattr(_jit, "uncached", lambda kernels, kind=None: list(kernels))
    for operation in ("run_study", "evaluate"):
        want = sum(_jit.entry_seconds(s) for _, _, s in _jit.SPATIAL_CALLS[operation])
        assert _jit.cold_start_seconds(operation, study) == want
    monkeypatch.setattr(_jit, "uncached", lambda kernels, kind=None: [])
    assert _jit.cold_start_seconds("run_study", study) == 0
