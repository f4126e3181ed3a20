"""Mechanism plugins use each other only through public names (issue 27).

Each package under ``samm/mechanisms/`` whose name has no leading underscore is one mechanism
(a plugin). Code shared by several lives in a private shared package (``_planar``, ``_linalg``,
...); a plugin may import another plugin's public names (e.g. the 3-RPR's hanging-plate solver,
:mod:`samm.mechanisms.rpr3.hanging`) but never a ``_``-name or anything from a ``_``-module.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import samm.mechanisms

MECHANISMS = Path(samm.mechanisms.__file__).resolve().parent
PLUGINS = sorted(p.name for p in MECHANISMS.iterdir()
                 if (p / "__init__.py").is_file() and not p.name.startswith("_"))


def _module_name(path: Path) -> list[str]:
    parts = ["samm", "mechanisms", *path.relative_to(MECHANISMS).with_suffix("").parts]
    return parts[:-1] if parts[-1] == "__init__" else parts


def _imports(path: Path):
    """(target module parts, imported names, line) of every import in ``path``."""
    module = _module_name(path)
    package = module if path.name == "__init__.py" else module[:-1]
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name.split("."), [], node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - (node.level - 1)]
                target = base + (node.module.split(".") if node.module else [])
            else:
                target = node.module.split(".")
            yield target, [a.name for a in node.names], node.lineno


def violations(path: Path, plugin: str) -> list[str]:
    """Imports in ``path`` (of package ``plugin``) of another plugin's private names."""
    out = []
    for target, names, line in _imports(path):
        if target[:2] != ["samm", "mechanisms"] or len(target) < 3:
            continue
        other = target[2]
        if other == plugin or other not in PLUGINS:
            continue
        private = [p for p in target[3:] if p.startswith("_")]
        private += [n for n in names if n.startswith("_")]
        if private:
            out.append(f"{path.relative_to(MECHANISMS)}:{line} imports {private} from "
                       f"{'.'.join(target)}")
    return out


def test_the_plugins_are_found():
    assert {"fivebar", "prr3", "rpr3", "rrr3", "serial2r"} <= set(PLUGINS)


@pytest.mark.parametrize("plugin", PLUGINS)
def test_no_plugin_imports_another_plugins_private_names(plugin):
    found = [v for path in sorted((MECHANISMS / plugin).rglob("*.py"))
             for v in violations(path, plugin)]
    assert not found, "\n".join(found)


def test_the_check_catches_private_imports(monkeypatch):
    """The checker flags each form a private import can take (and not a public one)."""
    fake = MECHANISMS / "rrr3" / "__init__.py"
    cases = {
        "from ..rpr3 import _kernels as _rpr3\n": True,
        "from ..rpr3._kernels import fk_all\n": True,
        "from ..fivebar import _angle_pair, in_angle_range\n": True,
        "import samm.mechanisms.fivebar._kernels\n": True,
        "from samm.mechanisms.rpr3._kernels import track\n": True,
        "from ..rpr3 import hanging\n": False,
        "from ..rpr3.hanging import fk_all, track\n": False,
        "from .._planar._kernels import det3\n": False,
        "from . import _kernels as _k\n": False,
        "from ._kernels import _leg\n": False,
    }
    for source, bad in cases.items():
        monkeypatch.setattr(Path, "read_text", lambda self, source=source: source)
        assert bool(violations(fake, "rrr3")) is bad, source


def test_the_shared_kernel_modules_are_in_the_cache_stamp():
    """samm._jit invalidates the on-disk cache when a kernel module changes: the shared planar
    kernels and the hanging-plate solver's names must be among the stamped modules."""
    from samm import _jit

    package = Path(_jit.__file__).resolve().parent
    stamped = {p.relative_to(package).as_posix() for p in _jit._kernel_sources(package)}
    assert {"mechanisms/_planar/_kernels.py", "mechanisms/rpr3/hanging.py"} <= stamped
