"""The compiled dispatch checked against the registry, from its source (nothing is compiled).

Every registered mechanism's ``kernel_id`` has its own explicit ``kind == ID`` branch in each of
the seven map switches and in both layer switches of :mod:`samm.mechanisms._dispatch`, and no
switch names an id that no registered mechanism has; inside its layer branches a mechanism
names every layer every mechanism has, and the moment layers exactly when its wrench has a
moment. A mechanism added to the registry without its branches fails here, before any kernel
runs.
"""

from __future__ import annotations

import ast
import inspect

import pytest

from samm import mechanisms
from samm.maps.layers import MOMENT_LAYERS
from samm.mechanisms import _dispatch, _ids, _layer_ids

TREE = ast.parse(inspect.getsource(_dispatch))
FUNCTIONS = {node.name: node for node in TREE.body if isinstance(node, ast.FunctionDef)}
ID_NAMES = {value: name for name, value in vars(_ids).items()
            if name.isupper() and isinstance(value, int)}
LAYER_NAMES = {value: name for name, value in vars(_layer_ids).items()
               if name.isupper() and isinstance(value, int)
               and not name.startswith(("N_", "MAX_", "REDUCE_"))}  # sizes, reduction codes


def _kind_branches(function: ast.FunctionDef) -> dict[str, ast.If]:
    """``kind == NAME`` tests of a switch (top-level ``if``/``elif`` chain), by id name."""
    branches = {}
    for node in ast.walk(function):
        if (isinstance(node, ast.If) and isinstance(node.test, ast.Compare)
                and isinstance(node.test.left, ast.Name) and node.test.left.id == "kind"
                and isinstance(node.test.ops[0], ast.Eq)
                and isinstance(node.test.comparators[0], ast.Name)):
            branches[node.test.comparators[0].id] = node
        if (isinstance(node, ast.If) and isinstance(node.test, ast.BoolOp)):
            for value in node.test.values:  # `kind == FIVEBAR and layer == FORCE`
                if (isinstance(value, ast.Compare) and isinstance(value.left, ast.Name)
                        and value.left.id == "kind"
                        and isinstance(value.comparators[0], ast.Name)):
                    branches.setdefault(value.comparators[0].id, node)
    return branches


def _example_mechanisms():
    from test_mechanisms import EXAMPLES

    return {kind: mechanisms.mechanism_from_table(EXAMPLES[kind][0]) for kind in EXAMPLES}


EVERY = _example_mechanisms()
MECHS = {kind: m for kind, m in EVERY.items() if not m.spatial}
"""The mechanisms with the planar map stage (the spatial Delta has no map kernels yet)."""


def test_every_registered_mechanism_has_an_example_and_a_named_kernel_id():
    assert set(EVERY) == set(mechanisms.registered_mechanisms())
    assert set(EVERY) - set(MECHS) == {"delta"}
    ids = [m.kernel_id for m in MECHS.values()]
    assert len(set(ids)) == len(ids)
    assert set(ids) <= set(ID_NAMES)
    assert sorted(ids) == sorted(_dispatch.KERNEL_IDS)


@pytest.mark.parametrize("switch", [*_dispatch.KERNELS, "layer_prepare", "layer_point"])
def test_each_switch_has_a_branch_for_every_registered_mechanism_and_no_other(switch):
    names = set(_kind_branches(FUNCTIONS[switch]))
    wanted = {ID_NAMES[m.kernel_id] for m in MECHS.values()}
    assert names == wanted, (switch, sorted(names ^ wanted))


@pytest.mark.parametrize("kind", sorted(MECHS))
@pytest.mark.parametrize("switch", ["layer_prepare", "layer_point"])
def test_each_mechanism_layer_branch_names_its_layers(kind, switch):
    mech = MECHS[kind]
    branch = _kind_branches(FUNCTIONS[switch])[ID_NAMES[mech.kernel_id]]
    named = set()
    for node in ast.walk(branch):
        if isinstance(node, ast.Name) and node.id in LAYER_NAMES.values():
            named.add(node.id)
        if isinstance(node, ast.Tuple):  # `layer in (FORCE, TORQUE)`
            named |= {e.id for e in node.elts if isinstance(e, ast.Name)
                      and e.id in LAYER_NAMES.values()}
    # the layers every mechanism has, by their kernel ids (the primary layer and the aliases,
    # such as dexterity, are handled above the mechanisms' branches)
    wanted = {"CONDITIONING", "FORCE", "WRENCH"}
    has_moment = len(mech.wrench) >= 3  # (fx, fy, m), as samm.mechanisms.statics reads it
    if has_moment:
        wanted |= {LAYER_NAMES[getattr(_layer_ids, n.upper())] for n in MOMENT_LAYERS}
    assert wanted <= named, (kind, switch, sorted(wanted - named))
    if not has_moment:
        assert not named & {n.upper() for n in MOMENT_LAYERS}, (kind, switch)
