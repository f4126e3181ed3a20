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
    assert names == ["rpr3", "serial2r", "fivebar", "rrr3", "prr3"]
    assert name == "FiveBar"
    assert not [m for m in before if m.split(".")[2] in names], before
    packages = {m.split(".")[2] for m in after}
    assert "fivebar" in packages
    assert not {"rpr3", "serial2r", "rrr3", "prr3"} & packages, after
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
    from samm.mechanisms import fivebar, prr3, rpr3, rrr3, serial2r
    from samm.study import Study, WorkspaceSettings, load_study

    for name in samm.__all__:
        assert getattr(samm, name) is not None, name
    assert samm.Rpr3 is rpr3.Rpr3
    assert samm.FiveBar is fivebar.FiveBar
    assert samm.Rrr3 is rrr3.Rrr3
    assert samm.Prr3 is prr3.Prr3
    assert samm.Serial2R is serial2r.Serial2R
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
    assert set(samm.registered_mechanisms()) == {"rpr3", "serial2r", "fivebar", "rrr3", "prr3"}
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


@pytest.mark.parametrize("module", ["samm", "samm.study"])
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
