"""Start-up: what a command imports before it runs (issue 32, item 1).

``samm --help``, ``--version``, ``preset list/show`` and a usage error of the top-level parser
import no kernel, no Numba and no NumPy (each command's module is imported when it is parsed);
``import samm`` imports none either, and every public name then works (PEP 562); a command
that needs one mechanism imports that mechanism's class only.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

SRC = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src")
HEAVY = ("numba", "numpy", "scipy", "pyarrow", "matplotlib", "ezdxf", "samm._jit",
         "samm.mechanisms.base", "samm.study.load")

CHILD = '''
import json, sys
from samm.cli import main
try:
    code = main(sys.argv[1:])
except SystemExit as exc:  # argparse's --help and --version
    code = exc.code
print(json.dumps({"code": code, "modules": sorted(m for m in sys.modules
                                                  if m.split(".")[0] in HEAVY_ROOTS)}),
      file=sys.stderr)
'''.replace("HEAVY_ROOTS", repr(sorted({m.split(".")[0] for m in HEAVY})))


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": SRC}


def _imported_by(*argv: str) -> tuple[int, set[str], str]:
    """The exit status, the modules among HEAVY's roots and samm's ones that ``samm *argv``
    imported, and its stdout."""
    out = subprocess.run([sys.executable, "-c", CHILD, *argv], capture_output=True, text=True,
                         env=_env(), timeout=120, check=False)
    report = json.loads(out.stderr.strip().splitlines()[-1])
    return report["code"], set(report["modules"]), out.stdout


@pytest.mark.parametrize("argv", [["--version"], ["--help"], [], ["preset", "list"],
                                  ["preset", "show", "rrr3-demo"], ["preset"],
                                  ["no-such-command"], ["preset", "show", "no-such-preset"]])
def test_start_up_commands_import_no_kernel_and_no_numba(argv):
    code, modules, stdout = _imported_by(*argv)
    assert code in (0, 2), (argv, code)
    heavy = sorted(m for m in modules if m in HEAVY)
    assert not heavy, (argv, heavy)
    assert not any(m.endswith("._kernels") for m in modules), (argv, modules)
    if argv == ["preset", "list"]:
        assert "harris2010" in stdout.split()
    if argv == ["preset", "show", "rrr3-demo"]:
        assert "[mechanism]" in stdout


def test_the_registry_imports_a_mechanism_on_first_use():
    """The registry names every mechanism without importing one; looking one up imports its
    subpackage and no other mechanism's; ``samm ik`` of a five-bar study works."""
    code = ("import sys, json, samm.mechanisms as m; "
            "names = m.MECHANISM_TYPES; "
            "before = sorted(k for k in sys.modules if k.startswith('samm.mechanisms.')); "
            "cls = m.mechanism_class('fivebar'); "
            "after = sorted(k for k in sys.modules if k.startswith('samm.mechanisms.')); "
            "print(json.dumps([names, before, after, cls.__name__]))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=_env(), timeout=120, check=True)
    names, before, after, name = json.loads(out.stdout)
    assert names == ["rpr3", "serial2r", "fivebar", "rrr3", "prr3", "delta"]
    assert name == "FiveBar"
    assert not [m for m in before if m.split(".")[2] in names], before
    packages = {m.split(".")[2] for m in after}
    assert "fivebar" in packages
    assert not {"rpr3", "serial2r", "rrr3", "prr3", "delta"} & packages, after
    code, _, stdout = _imported_by("ik", "--preset", "haply-2diy", "--pose", "0.01", "0.08",
                                   "--json")
    assert code == 0
    assert "angles" in json.loads(stdout)


def test_import_samm_imports_no_numba_and_every_public_name_works():
    import samm

    code = ("import sys, samm; "
            "heavy = [m for m in ('numba', 'numpy', 'samm._jit', 'samm.mechanisms.base')"
            " if m in sys.modules]; assert not heavy, heavy; "
            "names = sorted(samm.__all__); assert set(names) <= set(dir(samm)); "
            "from samm import Rpr3, load_study, Study; "
            "assert Rpr3 is samm.Rpr3 and load_study is samm.study.load_study")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120, env=_env())
    # every public name resolves, to the object its defining module has
    from samm.mechanisms import delta, fivebar, prr3, rpr3, rrr3, serial2r
    from samm.study import Study, WorkspaceSettings, load_study

    for name in samm.__all__:
        assert getattr(samm, name) is not None, name
    assert samm.Rpr3 is rpr3.Rpr3
    assert samm.FiveBar is fivebar.FiveBar
    assert samm.Rrr3 is rrr3.Rrr3
    assert samm.Prr3 is prr3.Prr3
    assert samm.Serial2R is serial2r.Serial2R
    assert samm.Delta is delta.Delta
    assert samm.track is rpr3.track
    assert samm.Tracker is rpr3.Tracker
    assert samm.Study is Study
    assert samm.WorkspaceSettings is WorkspaceSettings
    assert samm.load_study is load_study
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        samm.no_such_name  # noqa: B018
    # and they work: a study's mechanism through the package root's kinematics
    study = samm.load_study(preset="serial2r-demo")
    pose = [1.5, 1.0]
    q = samm.inverse_kinematics(study.mechanism, pose)
    sols = samm.forward_kinematics(study.mechanism, q)
    assert min(abs(p[0] - pose[0]) + abs(p[1] - pose[1]) for p in sols.poses) < 1e-9
    mech = samm.Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    assert samm.mechanism_from_table({"type": "rpr3", "base_q": [10.0, 0.0],
                                      "base_r": [5.0, 8.0]}) == mech
    assert set(samm.registered_mechanisms()) == {"rpr3", "serial2r", "fivebar", "rrr3", "prr3",
                                                 "delta"}
    assert samm.manipulability(mech, [5.0, 3.0, 0.2]) == pytest.approx(
        samm.manipulability_at(mech, [5.0, 3.0, 0.2]))
    assert isinstance(samm.ConfigError("k", 1, "bad"), samm.SammError)


def test_from_samm_study_import_star_and_dir():
    import samm.study

    namespace: dict = {}
    exec("from samm.study import *", namespace)
    assert set(samm.study.__all__) <= set(namespace)
    assert set(samm.study.__all__) <= set(dir(samm.study))
    assert namespace["preset_names"]() == samm.study.load.preset_names()


@pytest.mark.parametrize("module", ["samm", "samm.study", "samm.maps", "samm.workspaces",
                                    "samm.selection", "samm.explorer"])
def test_the_type_checking_imports_name_the_lazy_exports(module):
    """Each lazy package's ``if TYPE_CHECKING:`` imports (read by type checkers and by the API
    reference, which cannot see PEP 562 names) are its ``_WHERE`` table, name for name and
    module for module, so the two cannot drift apart."""
    import ast
    import importlib
    import importlib.util
    from pathlib import Path

    mod = importlib.import_module(module)
    tree = ast.parse(Path(mod.__file__).read_text(encoding="utf-8"))
    block = next(node for node in tree.body if isinstance(node, ast.If)
                 and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING")
    base = module  # both are packages: relative imports resolve against themselves
    imported = {}
    for node in block.body:
        assert isinstance(node, ast.ImportFrom)
        source = importlib.util.resolve_name("." * node.level + (node.module or ""), base)
        for alias in node.names:
            imported[alias.asname or alias.name] = source
    where = {name: importlib.util.resolve_name(path, base) for name, path in mod._WHERE.items()}
    assert imported == where


@pytest.mark.parametrize("command", ["export", "datasheet", "certify", "optimize", "report",
                                     "explore"])
def test_a_commands_own_help_imports_no_kernel_and_no_numba(command):
    """``samm COMMAND --help`` builds that command's parser only (issue 32, item 1)."""
    code, modules, stdout = _imported_by(command, "--help")
    assert code == 0
    assert f"usage: samm {command}" in stdout
    assert not {"numba", "samm._jit", "ezdxf", "matplotlib"} & modules, sorted(modules)
    assert not any(m.endswith("._kernels") for m in modules), sorted(modules)


def test_loading_and_validating_a_study_imports_no_kernel_and_no_numba():
    """Every preset loads (``load_study``, ``study_from_tables`` of its tables, as a finished
    run's study is read back) without any kernel and without Numba: a mechanism's class reads
    its kernels' parameter layout from its kernel-free ``_params`` module and imports its
    kernels on their first call (:func:`samm._lazy.lazy_module`), so ``samm export`` and
    ``samm datasheet`` of a stored design never load Numba."""
    code = '''
import json, sys
from samm.study import load_study, preset_names, study_from_tables
out = {}
for name in preset_names():
    study = load_study(preset=name)
    out[name] = [study.mechanism.type, sorted(m for m in sys.modules
                 if m.endswith("._kernels") or m in ("numba", "samm._jit"))]
print(json.dumps(out))
'''
    for name in ("harris2010", "haply-2diy", "rrr3-demo", "prr3-demo", "serial2r-demo"):
        # one preset per process: what that study alone imports
        probe = code.replace("for name in preset_names():", f"for name in [{name!r}]:")
        done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                              env=_env(), timeout=120, check=True)
        _, modules = json.loads(done.stdout)[name]
        assert modules == [], (name, modules)
    # and every preset, in one process: still none
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=_env(), timeout=120, check=True)
    for name, (_, modules) in json.loads(done.stdout).items():
        assert modules == [], (name, modules)


def test_a_mechanisms_kernels_load_on_their_first_call():
    """The lazy kernel module of a mechanism class (its ``_k``) imports the kernels on the
    first attribute access, and then is the kernels' module's object, the same everywhere;
    its constants are the ``_params`` module's."""
    code = '''
import sys
from samm.mechanisms.rrr3 import Rrr3
import samm.mechanisms.rrr3 as pkg
from samm.mechanisms.rrr3 import _params
assert "numba" not in sys.modules and "samm.mechanisms.rrr3._kernels" not in sys.modules
assert "not imported yet" in repr(pkg._k)
mech = Rrr3(base_radius=1.0, plate_radius=0.3, l1=0.6, l2=0.6)
half = mech.grid_half_width()
assert "samm.mechanisms.rrr3._kernels" in sys.modules and "numba" in sys.modules
from samm.mechanisms.rrr3 import _kernels
assert pkg._k.map_grid is _kernels.map_grid and half == float(_kernels.map_grid(mech.params)[2])
assert _kernels.A1X == _params.A1X and _kernels.MOTOR_LIMITED == _params.MOTOR_LIMITED
print("ok")
'''
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=_env(), timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "ok"


def test_the_lazy_packages_keep_their_names():
    """``samm.maps``, ``samm.workspaces`` and ``samm.selection`` import their kernels on first
    use; their names (public and the tests' private ones) still resolve, to the defining
    module's objects."""
    code = '''
import sys
import samm.maps, samm.workspaces, samm.selection
assert "numba" not in sys.modules
from samm.maps import phi_range_map, fixed_phi_map, EARLY_CHECKS, check_layers
from samm.workspaces import label, characterize, _label_kernel, _characterize_kernel
from samm.selection import pareto_front, reduce_front, select_sets, _pareto_brute, METHODS
from samm.maps._compute import phi_range_map as p
from samm.workspaces._compute import label as lab
from samm.selection.reduce import METHODS as m2, reduce_front as r
assert phi_range_map is p and label is lab and reduce_front is r and METHODS == m2
assert "phi_range_map" in dir(samm.maps) and "label" in dir(samm.workspaces)
'''
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120, env=_env())
