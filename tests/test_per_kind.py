"""Kernels compiled per mechanism kind (samm._jit.per_kind): only the kind's own dispatch
branches are compiled, each kind's compilation is cached on disk under its own key, and commands
that need no sweep import no sweep kernel."""

from __future__ import annotations

import importlib
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from samm import _jit

SRC = str(Path(__file__).resolve().parents[1] / "src")

PROBE = '''
from samm._jit import jit, per_kind

A = 1
B = 2


@jit
def double(x):
    return 2.0 * x


@jit
def square(x):
    return x * x


@jit(inline="always")
def switch(kind, x):
    if kind == A:
        return double(x)
    if kind == B:
        return square(x)
    return 0.0


@per_kind
def kernel(kind):
    @jit
    def kernel(x):
        return switch(kind, x) + 1.0
    return kernel
'''


def _probe_module(tmp_path: Path, monkeypatch):
    """A module of one per-kind kernel, imported from ``tmp_path`` (its cache lands there);
    ``importlib.reload`` of it gives a second process' view (new dispatchers, same file)."""
    (tmp_path / "samm_per_kind_probe.py").write_text(PROBE)
    monkeypatch.syspath_prepend(str(tmp_path))
    sys.modules.pop("samm_per_kind_probe", None)
    return importlib.import_module("samm_per_kind_probe")


def test_a_kind_compiles_only_its_own_branch(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    m = _probe_module(tmp_path, monkeypatch)
    assert m.kernel(m.A, 3.0) == 7.0
    assert m.double.signatures
    assert not m.square.signatures
    assert m.kernel(m.B, 3.0) == 10.0
    assert m.square.signatures
    assert m.kernel[m.A] is m.kernel[m.A]
    assert m.kernel[m.A] is not m.kernel[m.B]


def test_each_kind_is_cached_on_disk_and_loaded_by_a_fresh_module(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    if not _jit.cache_enabled():
        pytest.skip("SAMM_JIT_CACHE=0: no on-disk cache to test")
    m = _probe_module(tmp_path, monkeypatch)
    kernel = m.kernel
    assert _jit.uncached([kernel]) == [kernel]
    assert kernel(m.A, 1.0) == 3.0
    assert _jit.uncached([kernel]) == []  # one kind's compilation counts as cached
    again = importlib.reload(m)
    assert again.kernel is not kernel
    assert again.kernel(again.A, 1.0) == 3.0
    stats = again.kernel[again.A].stats
    assert sum(stats.cache_hits.values()) == 1
    assert not stats.cache_misses
    assert again.kernel(again.B, 2.0) == 5.0  # another kind: its own entry, compiled anew
    stats = again.kernel[again.B].stats
    assert not stats.cache_hits
    assert sum(stats.cache_misses.values()) == 1
    third = importlib.reload(m)
    assert third.kernel(third.B, 2.0) == 5.0
    assert sum(third.kernel[third.B].stats.cache_hits.values()) == 1


DISPATCH_CHILD = '''
import json
import numpy as np
import pytest
from samm._jit import jit, per_kind
from samm.mechanisms import _dispatch, _ids
from samm.mechanisms.fivebar import _kernels as fivebar
from samm.mechanisms.prr3 import _kernels as prr3
from samm.mechanisms.rpr3 import _kernels as rpr3
from samm.mechanisms.rrr3 import _kernels as rrr3
from samm.mechanisms.serial2r import _kernels as serial2r


@per_kind
def probe(kind):
    @jit
    def probe(params, phis, out):
        table = _dispatch.prepare(kind, params, phis)
        out[0] = _dispatch.grid(kind, params)[2] + _dispatch.box(kind, params)[1]
        out[1] = _dispatch.point(kind, params, table, 0, 0.1, 0.2, phis[0])[1]
        out[2] = _dispatch.span(kind, params, table, 0.2)[0]
        _dispatch.omega_all(kind, params, table, 0, phis.shape[0], 0.1, 0.2, out[3:])
    return probe


probe(_ids.RPR3, np.ones(64), np.zeros(2), np.zeros(5))
mods = {"rpr3": rpr3, "serial2r": serial2r, "fivebar": fivebar, "rrr3": rrr3, "prr3": prr3}
print(json.dumps({name: sum(len(getattr(mod, k).signatures)
                            for k in ("map_prepare", "map_grid", "map_box", "map_point",
                                      "map_span", "map_omega_all"))
                  for name, mod in mods.items()}))
'''


def test_the_dispatch_compiles_only_the_kinds_mechanism():
    """A kernel of kind RPR3 calling the map switches compiles the 3-RPR's map kernels and none
    of another mechanism's (every switch's branches are prunable), with the cache off so that
    every callee is compiled, not loaded."""
    env = {"PYTHONPATH": SRC, "SAMM_JIT_CACHE": "0", "PATH": "/usr/bin:/bin"}
    out = subprocess.run([sys.executable, "-c", DISPATCH_CHILD], capture_output=True,
                         text=True, env=env, timeout=300, check=True)
    compiled = json.loads(out.stdout.strip().splitlines()[-1])
    assert compiled["rpr3"] >= 6
    assert {k: v for k, v in compiled.items() if k != "rpr3"} == {
        "serial2r": 0, "fivebar": 0, "rrr3": 0, "prr3": 0}


NO_SWEEP_CHILD = '''
import sys
from samm.cli import main
code = main(sys.argv[1:])
print("SWEEP-KERNELS" if "samm.sweep._kernels" in sys.modules else "NO-SWEEP-KERNELS")
sys.exit(code)
'''


def test_ik_and_map_import_no_sweep_kernel(tmp_path):
    """Commands that need no sweep never import (so never compile) the sweep's kernels."""
    env = {"PYTHONPATH": SRC, "PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg"}
    for args in (["ik", "--pose", "4", "3", "30"],
                 ["map", "--phi", "0", "--step", "2.0", "--save", str(tmp_path / "m.npy")]):
        out = subprocess.run([sys.executable, "-c", NO_SWEEP_CHILD, *args], capture_output=True,
                             text=True, env=env, cwd=tmp_path, timeout=300, check=False)
        assert out.returncode == 0, out.stderr
        assert out.stdout.strip().splitlines()[-1] == "NO-SWEEP-KERNELS", args


def test_per_kind_calls_the_kinds_kernel_with_the_arguments():
    calls = []

    def make(kind):
        return lambda *args: calls.append((kind, args)) or kind

    kernel = _jit.per_kind(make)
    assert kernel(3, "a", 1) == 3
    assert kernel(4) == 4
    assert calls == [(3, ("a", 1)), (4, ())]
    assert np.array_equal([kernel[3](), kernel[4]()], [3, 4])


HOLDER = '''
from samm._jit import jit, per_kind


@per_kind
def one(kind):
    @jit
    def one(x):
        return x + kind
    return one


@per_kind
def loop(kind):
    inner = one[kind]

    @jit
    def loop(x):
        return inner(x) * 2.0
    return loop
'''


def test_a_kernel_holding_another_kernel_is_loaded_from_the_cache(tmp_path, monkeypatch):
    """A per-kind kernel whose closure holds another kernel (a parallel loop calling the kind's
    one-design kernel) keeps its cache key in a fresh module: Numba pickles a kernel under a
    random identity of its process unless samm names it (samm._jit._named)."""
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    if not _jit.cache_enabled():
        pytest.skip("SAMM_JIT_CACHE=0: no on-disk cache to test")
    (tmp_path / "samm_per_kind_holder.py").write_text(HOLDER)
    monkeypatch.syspath_prepend(str(tmp_path))
    sys.modules.pop("samm_per_kind_holder", None)
    m = importlib.import_module("samm_per_kind_holder")
    assert m.loop(1, 1.0) == 4.0
    again = importlib.reload(m)
    assert again.loop(1, 1.0) == 4.0
    stats = again.loop[1].stats
    assert sum(stats.cache_hits.values()) == 1, stats
    assert not stats.cache_misses


KEYS_CHILD = '''
import json
from samm import _jit
from samm.mechanisms._ids import FIVEBAR, PRR3, RPR3, RRR3, SERIAL2R
from samm.sweep import _kernels as sweep
from samm.workspaces import _haptic_pass as haptic
kernels = {"haptic_sweep": haptic.haptic_sweep, "haptic_design": haptic.haptic_design,
           "sweep_groups": sweep.sweep_groups, "sweep_layer_chunk": sweep.sweep_layer_chunk}
print(json.dumps({f"{name} {kind}": _jit._closure_key(k[kind]) for name, k in kernels.items()
                  for kind in (RPR3, SERIAL2R, FIVEBAR, RRR3, PRR3)}))
'''


def test_the_kernels_cache_keys_are_the_same_in_every_process(tmp_path):
    """samm's per-kind kernels, the haptic pass's parallel loop among them (it holds the kind's
    one-design kernel, which reads the characteristics' column type), have the same cache key
    in every process (nothing compiled: the key is the closure's pickled contents), the first
    after an install too: a fresh copy of the package, whose first process compiles the
    modules from source and writes their bytecode, which the later ones load. On main before
    samm named its kernels every process had a key of its own; before samm._jit._interned, the
    first process had one of its own (the code's file name and the module's ``__file__`` one
    string from source, two from bytecode: pickled apart)."""
    import shutil

    src = tmp_path / "src"
    shutil.copytree(Path(SRC) / "samm", src / "samm",
                    ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    env = {"PYTHONPATH": str(src), "PATH": "/usr/bin:/bin"}  # bytecode written (no -B)
    keys = [json.loads(subprocess.run([sys.executable, "-c", KEYS_CHILD], capture_output=True,
                                      text=True, env=env, timeout=300, check=True
                                      ).stdout.strip().splitlines()[-1]) for _ in range(3)]
    assert list((src / "samm" / "workspaces" / "__pycache__").glob("_haptic_pass.*.pyc"))
    assert keys[0] == keys[1] == keys[2]
