"""The layering rule of docs/architecture.md, enforced from the imports.

Lower layers never import higher ones::

    L0 errors, _checks, _units, _jit, _lazy  ->  L1 io, mechanisms  ->  L2 maps  ->
    L3 workspaces  ->  L4 designs  ->  L5 sweep, optimizers  ->  L6 selection  ->
    L7 study, config  ->  L8 analysis, runs, pipeline  ->  L9 plotting, _display, report,
    exports, certify, explorer, cli, the package root, __main__

Every module under ``src/samm`` is parsed with :mod:`ast` (nothing is imported). A module's layer
is the layer of its top-level part (``samm.sweep.engine`` -> ``sweep``); imports between modules of
the same top-level part are always allowed. Module-level imports (including those under ``if``,
``try``, ``with`` and class bodies, and ``if TYPE_CHECKING:`` blocks) must not reach a higher
layer. Function-level imports are the sanctioned way to pull in optional third-party libraries,
and sparingly to break a load-time cycle (or, for a notebook's display hooks, by design); the
few of them that reach a higher samm layer today are listed in ``KNOWN_UPWARD_FUNCTION_IMPORTS``
with a reason each, and the list is kept exact: a listed import that disappears must leave the
list too.
"""

from __future__ import annotations

import ast
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "samm"
ROOT = "__init__"  # the package root's own part: samm/__init__.py

LAYER_ORDER: tuple[tuple[str, ...], ...] = (
    ("errors", "_checks", "_units", "_jit", "_numba_start", "_atomic", "_lazy", "references"),  # L0
    ("io", "mechanisms"),                                   # L1
    ("maps",),                                              # L2
    ("workspaces",),                                        # L3
    ("designs",),                                           # L4
    ("sweep", "optimizers"),                                # L5
    ("selection",),                                         # L6
    ("study", "config"),                                    # L7
    ("analysis", "runs", "pipeline"),                       # L8: pipeline, a shim of runs
    ("plotting", "_display", "report", "exports", "certify", "explorer", "cli", ROOT,
     "__main__"),                                           # L9: _display, the notebook's
)
LAYERS: dict[str, int] = {part: i for i, parts in enumerate(LAYER_ORDER) for part in parts}

# (importing module, imported module) -> why it is there. Function-level imports only; each is
# to be removed by the work named in its reason, and then removed from this table. The config
# <-> sweep cycle is gone (the sweep takes a Study object and never imports config).
_NOTEBOOK = ("by design, not a cycle to break: a notebook's display hooks (_repr_html_, .plot(),"
             " animate) are methods of the objects, and they hand over to the presentation layer"
             " (samm._display, beside plotting) when called; nothing is imported at load time")
KNOWN_UPWARD_FUNCTION_IMPORTS: dict[tuple[str, str], str] = {
    ("samm.mechanisms.base", "samm._display"): _NOTEBOOK,
    ("samm.io.run", "samm._display"): _NOTEBOOK,
    ("samm.study.model", "samm._display"): _NOTEBOOK,
    ("samm.analysis.evaluation", "samm._display"): _NOTEBOOK,
}


@dataclass(frozen=True)
class Import:
    """One import statement's samm target, where it stands, and whether it runs at load time."""

    source: str        # the importing module, dotted
    target: str        # the imported samm module, dotted (``from . import x`` -> the submodule)
    path: Path
    line: int
    module_level: bool

    def where(self, root: Path) -> str:
        return f"{self.path.relative_to(root).as_posix()}:{self.line}"


def module_names(root: Path, package: str = PACKAGE) -> dict[str, Path]:
    """Every module of ``package`` under ``root``, dotted name -> file (packages by __init__)."""
    names = {}
    for path in sorted((root / package).rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        names[".".join(parts)] = path
    return names


def part_of(module: str, package: str = PACKAGE) -> str:
    """The top-level part that places a module in a layer (``ROOT`` for the package itself)."""
    parts = module.split(".")
    if parts[0] != package:
        raise ValueError(f"{module} is not in {package}")
    return parts[1] if len(parts) > 1 else ROOT


class _Collector(ast.NodeVisitor):
    """The samm imports of one module, each marked module-level or inside a function."""

    def __init__(self, source: str, path: Path, is_package: bool, known: set[str],
                 package: str) -> None:
        self.source, self.path, self.known, self.package = source, path, known, package
        self.here = source if is_package else source.rpartition(".")[0]
        self.depth = 0  # how many function bodies (def, async def, lambda) enclose the node
        self.found: list[Import] = []

    def _add(self, target: str, node: ast.stmt) -> None:
        self.found.append(Import(self.source, target, self.path, node.lineno, self.depth == 0))

    def _ours(self, name: str) -> bool:
        return name == self.package or name.startswith(self.package + ".")

    def _function(self, node: ast.AST) -> None:
        for default in getattr(node.args, "defaults", []) + getattr(node.args, "kw_defaults", []):
            if default is not None:
                self.visit(default)  # defaults and decorators run at load time
        for decorator in getattr(node, "decorator_list", []):
            self.visit(decorator)
        self.depth += 1
        body = node.body if isinstance(node.body, list) else [node.body]
        for child in body:
            self.visit(child)
        self.depth -= 1

    def visit_FunctionDef(self, node: ast.FunctionDef) -> None:
        self._function(node)

    def visit_AsyncFunctionDef(self, node: ast.AsyncFunctionDef) -> None:
        self._function(node)

    def visit_Lambda(self, node: ast.Lambda) -> None:
        self._function(node)

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            if self._ours(alias.name):
                self._add(alias.name, node)

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        if node.level:
            base = self.here.split(".")
            if node.level - 1 >= len(base):
                raise ValueError(f"{self.path}:{node.lineno}: relative import beyond {PACKAGE}")
            base = base[:len(base) - (node.level - 1)]
            module = ".".join(base + ([node.module] if node.module else []))
        else:
            module = node.module or ""
        if not self._ours(module):
            return
        for alias in node.names:
            sub = f"{module}.{alias.name}"
            self._add(sub if sub in self.known else module, node)  # `from . import x`: x itself


def collect_imports(root: Path, package: str = PACKAGE) -> list[Import]:
    """Every import of a ``package`` module by a ``package`` module under ``root``."""
    modules = module_names(root, package)
    known = set(modules)
    found: list[Import] = []
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        collector = _Collector(name, path, path.name == "__init__.py", known, package)
        collector.visit(tree)
        found.extend(collector.found)
    return found


def upward(imports: list[Import], layers: dict[str, int] = LAYERS,
           package: str = PACKAGE) -> list[Import]:
    """The imports that reach from a lower layer into a higher one."""
    bad = []
    for imp in imports:
        src, dst = part_of(imp.source, package), part_of(imp.target, package)
        if src != dst and layers[src] < layers[dst]:
            bad.append(imp)
    return bad


def describe(imp: Import, root: Path, layers: dict[str, int] = LAYERS,
             package: str = PACKAGE) -> str:
    src, dst = part_of(imp.source, package), part_of(imp.target, package)
    return (f"{imp.where(root)}: {imp.source} (L{layers[src]} {src}) imports {imp.target} "
            f"(L{layers[dst]} {dst})")


def part_cycle(imports: list[Import], package: str = PACKAGE) -> list[str]:
    """One cycle of top-level parts (``[a, b, a]``) in the graph of ``imports``, or ``[]``.

    The layer rule already rules out a cycle through two layers; this finds the ones between
    parts of one layer (``io`` <-> ``mechanisms``, ``report`` <-> ``plotting``, ...).
    """
    graph: dict[str, set[str]] = {}
    for imp in imports:
        src, dst = part_of(imp.source, package), part_of(imp.target, package)
        if src != dst:
            graph.setdefault(src, set()).add(dst)
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str]:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return [*path[path.index(nxt):], nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        path.pop()
        state[node] = 2
        return []

    for start in sorted(graph):
        if start not in state and (found := visit(start)):
            return found
    return []


def unplaced(root: Path, layers: dict[str, int] = LAYERS, package: str = PACKAGE) -> list[str]:
    """Modules whose top-level part has no layer."""
    return [name for name in module_names(root, package) if part_of(name, package) not in layers]


# ----------------------------------------------------------------------------------------------
# the rule on samm itself

def test_every_module_has_a_layer():
    missing = unplaced(SRC)
    assert missing == [], (f"modules with no layer: {missing}; place their top-level part in "
                           "LAYER_ORDER (tests/test_layering.py) and in docs/architecture.md")


def test_the_layers_name_only_parts_that_exist():
    parts = {part_of(name) for name in module_names(SRC)}
    assert set(LAYERS) - parts == set(), "LAYER_ORDER names parts that samm no longer has"


def test_no_module_level_import_reaches_a_higher_layer():
    bad = [describe(imp, SRC) for imp in upward(collect_imports(SRC)) if imp.module_level]
    assert bad == [], "lower layers must not import higher ones:\n" + "\n".join(bad)


def test_no_cycle_between_parts_at_load_time():
    cycle = part_cycle([imp for imp in collect_imports(SRC) if imp.module_level])
    assert cycle == [], "module-level imports go round: " + " -> ".join(cycle)


def test_no_function_level_import_reaches_a_higher_layer_but_the_known_ones():
    found = [imp for imp in upward(collect_imports(SRC)) if not imp.module_level]
    new = [describe(imp, SRC) for imp in found
           if (imp.source, imp.target) not in KNOWN_UPWARD_FUNCTION_IMPORTS]
    assert new == [], ("function-level imports of a higher layer (only for optional third-party "
                       "libraries or, listed with a reason, to break a load-time cycle):\n"
                       + "\n".join(new))
    gone = set(KNOWN_UPWARD_FUNCTION_IMPORTS) - {(imp.source, imp.target) for imp in found}
    assert gone == set(), f"no longer imported, remove from KNOWN_UPWARD_FUNCTION_IMPORTS: {gone}"


def test_the_checker_sees_samms_own_imports():
    """A guard against a checker that finds nothing: known edges of today's code are seen."""
    edges = {(imp.source, imp.target, imp.module_level) for imp in collect_imports(SRC)}
    assert ("samm.sweep._kernels", "samm._jit", True) in edges
    assert ("samm.mechanisms.rpr3.geometry", "samm.errors", True) in edges
    assert any(src == "samm.cli" and not level for src, _, level in edges)


# ----------------------------------------------------------------------------------------------
# the checker itself, on a synthetic package

TOY_LAYERS = {"low": 0, "mid": 1, "high": 2, ROOT: 2}


def _package(root: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        path = root / "samm" / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text), encoding="utf-8")
    return root


@pytest.fixture
def toy(tmp_path) -> Path:
    return _package(tmp_path, {
        "__init__.py": "from .high import run\n",
        "low/__init__.py": "from . import util\nfrom .util import helper\n",
        "low/util.py": "import os\n\ndef helper():\n    return os.sep\n",
        "mid.py": "from .low import util\nimport samm.low.util as u\n",
        "high/__init__.py": "from ..mid import u\nfrom samm import low\n\ndef run():\n    pass\n",
    })


def test_checker_passes_a_package_that_keeps_the_rule(toy):
    imports = collect_imports(toy)
    assert upward(imports, TOY_LAYERS) == []
    assert unplaced(toy, TOY_LAYERS) == []
    targets = {(imp.source, imp.target) for imp in imports}
    assert ("samm.low", "samm.low.util") in targets  # `from . import util`: the submodule
    assert ("samm.mid", "samm.low.util") in targets  # `from .low import util` too
    assert ("samm.high", "samm.mid") in targets      # `from ..mid import u`: a name in mid
    assert ("samm.high", "samm.low") in targets      # absolute `from samm import low`
    assert ("samm", "samm.high") in targets          # the package root


@pytest.mark.parametrize(("name", "text", "target", "line"), [
    ("low/bad.py", "import os\nfrom ..high import run\n", "samm.high", 2),
    ("low/bad.py", "from samm.mid import u\n", "samm.mid", 1),
    ("low/bad.py", "import samm.high\n", "samm.high", 1),
    ("low/bad.py", "from .. import mid\n", "samm.mid", 1),
    ("low/bad.py", "from .. import run\n", "samm", 1),  # a name of the root: the root
    ("low/bad.py", "try:\n    from ..mid import u\nexcept ImportError:\n    u = None\n",
     "samm.mid", 2),
    ("low/bad.py", "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .. import mid\n",
     "samm.mid", 3),
    ("low/bad.py", "class A:\n    from ..mid import u\n", "samm.mid", 2),
    ("low/bad.py", "def f(x=__import__('os')):\n    pass\n\n\nfrom ..mid import u\n",
     "samm.mid", 5),
    ("mid.py", "from .high import run\n", "samm.high", 1),
])
def test_checker_names_a_module_level_violation(toy, name, text, target, line):
    _package(toy, {name: text})
    bad = [imp for imp in upward(collect_imports(toy), TOY_LAYERS) if imp.module_level]
    assert len(bad) == 1
    source = "samm." + name.removesuffix(".py").replace("/", ".")
    assert (bad[0].source, bad[0].target, bad[0].line) == (source, target, line)
    src, dst = source.split(".")[1], [*target.split("."), ROOT][1]
    assert describe(bad[0], toy, TOY_LAYERS) == (
        f"samm/{name}:{line}: {source} (L{TOY_LAYERS[src]} {src}) imports {target} "
        f"(L{TOY_LAYERS[dst]} {dst})")


def test_checker_tells_function_level_imports_apart(toy):
    _package(toy, {"low/lazy.py": """\
        def f():
            from ..high import run
            return run


        async def g():
            import samm.mid
            return samm.mid


        h = lambda: __import__("samm.high")


        class C:
            def method(self):
                from .. import mid
                return mid
        """})
    bad = upward(collect_imports(toy), TOY_LAYERS)
    assert sorted((imp.target, imp.line, imp.module_level) for imp in bad) == [
        ("samm.high", 2, False), ("samm.mid", 7, False), ("samm.mid", 16, False)]


def test_checker_finds_a_cycle_within_a_layer(toy):
    assert part_cycle(collect_imports(toy)) == []
    _package(toy, {"other.py": "from . import high\n"})
    _package(toy, {"high/back.py": "from ..other import x\n"})
    layers = {**TOY_LAYERS, "other": 2}
    imports = collect_imports(toy)
    assert upward(imports, layers) == []  # one layer: the layer rule cannot see it
    assert part_cycle(imports) == ["high", "other", "high"]


def test_checker_finds_a_module_with_no_layer(toy):
    _package(toy, {"newpart/__init__.py": "", "newpart/kernels.py": "", "stray.py": ""})
    assert sorted(unplaced(toy, TOY_LAYERS)) == ["samm.newpart", "samm.newpart.kernels",
                                                 "samm.stray"]


def test_checker_refuses_a_relative_import_beyond_the_package(toy):
    _package(toy, {"mid.py": "from ... import x\n"})
    with pytest.raises(ValueError, match="beyond samm"):
        collect_imports(toy)
