"""Numba's target started without ``scipy.linalg`` (:mod:`samm._numba_start`, issue 32 item 5).

The first kernel of a process that imported samm's JIT runs without importing SciPy's linear
algebra; afterwards SciPy's BLAS imports as usual, and a user's own kernel with ``np.dot`` or
``np.linalg`` still compiles and agrees with NumPy. Each case runs in a fresh interpreter (the
finder acts once per process)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

SRC = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src")

CHILD = r'''
import json, sys
import numpy as np
PRE
import samm._jit  # installs the finder
out = {"finder_before": any(type(f).__name__ == "_Finder" for f in sys.meta_path)}
import numba
@numba.njit(cache=False)
def first(x):
    return x.sum()
first(np.arange(3.0))  # Numba's target starts here
out["scipy_linalg_after_kernel"] = "scipy.linalg" in sys.modules
out["finder_after"] = any(type(f).__name__ == "_Finder" for f in sys.meta_path)
out["blocked_left"] = "scipy.linalg.cython_blas" in sys.modules and \
    sys.modules["scipy.linalg.cython_blas"] is None
import numba.np.arraymath as am
out["have_blas"] = am._HAVE_BLAS
import scipy.linalg.cython_blas  # noqa: F401  importable as before
@numba.njit(cache=False)
def dot(a, b):
    return np.dot(a, b)
@numba.njit(cache=False)
def inv(m):
    return np.linalg.inv(m)
rng = np.random.default_rng(1)
a, b = rng.normal(size=50), rng.normal(size=50)
m = rng.normal(size=(4, 4)) + 4 * np.eye(4)
out["dot_ok"] = bool(np.isclose(dot(a, b), np.dot(a, b), rtol=1e-12, atol=1e-12))
out["inv_ok"] = bool(np.allclose(inv(m), np.linalg.inv(m), rtol=1e-12, atol=1e-12))
print(json.dumps(out))
'''


def _run(pre: str = "") -> dict:
    code = CHILD.replace("PRE", pre)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": SRC}, check=False, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_kernels_start_without_scipy_linalg_and_blas_works_after():
    out = _run()
    assert out["finder_before"] is True
    assert out["scipy_linalg_after_kernel"] is False
    assert out["finder_after"] is False  # used once, then removed
    assert out["blocked_left"] is False  # the block lasted only arraymath's import
    assert out["have_blas"] is False
    assert out["dot_ok"] is True
    assert out["inv_ok"] is True  # np.linalg in a kernel imports SciPy's LAPACK when compiled


def test_nothing_changes_where_scipy_linalg_is_imported_first():
    out = _run("import scipy.linalg")
    assert out["finder_before"] is False
    assert out["have_blas"] is True
    assert out["dot_ok"] is True
    assert out["inv_ok"] is True
