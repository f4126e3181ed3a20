"""Design spaces: the thesis's enumeration and general grids."""

from __future__ import annotations

import math

import numpy as np
import pytest

from samm.designs import design_space
from samm.errors import ConfigError
from samm.study import load_study


def test_thesis_enumeration_has_6657_designs():
    space = design_space(load_study())
    assert len(space) == 6657
    assert space.names == ("base_q_x", "base_r_x", "base_r_y")
    q = np.unique(space.values[:, 0])
    assert q.size == 21
    np.testing.assert_allclose(q, 1.1 * np.arange(21))
    r = np.unique(space.values[:, 1:], axis=0)
    assert len(r) == 317
    assert np.all(np.hypot(r[:, 0], r[:, 1]) <= 22 + 1e-9)
    # grid values are clean multiples of the step, not 2.199999999999992
    assert 2.2 in set(space.values[:, 1].tolist())
    # brute force over the square grid gives the same R set
    g = -22 + 2.2 * np.arange(21)
    brute = {(round(x, 9), round(y, 9)) for x in g for y in g if math.hypot(x, y) <= 22 + 1e-9}
    assert brute == {(round(x, 9), round(y, 9)) for x, y in r}


def test_design_tables_and_params():
    space = design_space(load_study())
    t = space.table(400)
    m = space.mechanism(400)
    assert list(m.base_q) == t["base_q"]
    np.testing.assert_array_equal(space.params(400, 401)[0], m.params)


def test_grid_space_and_extra_variables():
    study = load_study(overrides=[
        'design.space="grid"',
        "design.vary={base_q_x={start=5, stop=6, step=0.5}, beta=[50, 70]}",
    ])
    space = design_space(study)
    assert len(space) == 6
    assert space.names == ("base_q_x", "beta")
    np.testing.assert_allclose(space.params()[:, 8], np.radians([50, 70] * 3))
    extra = design_space(load_study(overrides=["design.vary={h1=[1.5, 2.5]}"]))
    assert len(extra) == 2 * 6657


@pytest.mark.parametrize(
    ("override", "fragment"),
    [
        ("design.space='random'", 'must be "thesis" or "grid"'),
        ("design.vary={h1={start=1, stop=2}}", "must be {start"),
        ("design.vary={h1=[]}", "empty list"),
        ("design.vary={base_q_x=[1]}", 'set by space = "thesis"'),
        ("design.vary={d_max=[2.0]}", "must be smaller than d_max"),
        ("design.vary={h1={start=1, stop=2, step=0}}", "design.vary.h1.step = 0"),
    ],
)
def test_bad_design_spaces(override, fragment):
    with pytest.raises(ConfigError) as info:
        design_space(load_study(overrides=[override]))
    assert fragment in str(info.value)


def _arm_study(design=None):
    from samm.study import study_from_tables

    tables = {"mechanism": {"type": "serial2r", "a1": 2.0, "a2": 1.0}}
    if design is not None:
        tables["design"] = design
    return study_from_tables(tables)


def test_a_grid_over_another_mechanism_variables():
    study = _arm_study(design={"space": "grid", "vary": {"a1": [1.0, 1.5],
                                                          "a2": {"start": 0.5, "stop": 1.5,
                                                                 "step": 0.5}}})
    space = design_space(study)
    assert space.names == ("a1", "a2")
    assert len(space) == 6
    np.testing.assert_array_equal(space.values, [[1.0, 0.5], [1.0, 1.0], [1.0, 1.5],
                                                 [1.5, 0.5], [1.5, 1.0], [1.5, 1.5]])
    assert space.table(4) == {"type": "serial2r", "a1": 1.5, "a2": 1.0, "elbow": "up"}
    np.testing.assert_array_equal(space.params()[4], space.mechanism(4).params)
    assert space.variables(4) == {"a1": 1.5, "a2": 1.0}
    # the arm's default space is the grid: "grid" need not be named
    assert design_space(_arm_study(design={"vary": {"a2": [0.5, 1.0]}})).names == ("a2",)
    # no [design] table: the study's one design
    one = design_space(_arm_study())
    assert len(one) == 1
    assert one.names == ()
    assert one.table(0) == {"type": "serial2r", "a1": 2.0, "a2": 1.0, "elbow": "up"}


@pytest.mark.parametrize(
    ("design", "fragment"),
    [
        ({"space": "thesis"}, "design.space = 'thesis': must be \"grid\""),
        ({"q_step": 1.0, "vary": {"a1": [1.0]}}, "design.q_step = 1.0: unknown key (known keys:"
                                                  " space, vary)"),
        ({"vary": {"base_q_x": [1.0]}}, "design.vary.base_q_x = [1.0]: unknown design variable"
                                        " of serial2r (known: a1, a2)"),
        ({"vary": {"a1": [1.0, -1.0]}}, "design 1 (a1) = -1.0: must be positive"),
        ({"space": "grid"}, 'space = "grid" needs at least one variable'),
    ],
)
def test_bad_design_spaces_of_another_mechanism(design, fragment):
    from samm.study import study_from_tables

    with pytest.raises(ConfigError) as info:
        design_space(study_from_tables({"mechanism": {"type": "serial2r", "a1": 2.0, "a2": 1.0},
                                        "design": design}))
    assert fragment in str(info.value)


def test_the_thesis_space_belongs_to_the_3rpr():
    from samm.mechanisms.rpr3 import Rpr3

    assert Rpr3.default_space == "thesis"
    assert Rpr3.space_names() == ("thesis", "grid")
    thesis = Rpr3.named_space("thesis")
    assert [(o.name, o.default) for o in thesis.options] == [("q_step", 1.1), ("r_step", 2.2)]
    with pytest.raises(ConfigError, match=r"design.vary.a1 = \[1\]: unknown design variable of"
                                          r" rpr3 \(known: base_p_x, "):
        design_space(load_study(overrides=["design.vary={a1=[1]}"]))
