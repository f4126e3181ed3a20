"""Units read right from Python (issue 33, item 4): one significant-digits rule for numbers
(:func:`samm._units.format_quantity`), and the figures labelled in the study's unit, never in
inches by default."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from samm._units import format_quantity

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize(("value", "unit", "text"), [
    (31983.4, "mm²", "31,980 mm²"),       # not 3.198e+04
    (0.048, "m²", "0.04800 m²"),           # four significant digits, trailing zeros kept
    (0.0007123456, "", "7.123e-04"),       # below 0.001: scientific
    (2.5, "in", "2.500 in"),
    (999.96, "", "1,000"),                 # rounding carries into the next digit
    (-12.345678, "N·m", "-12.35 N·m"),
    (1234, "", "1,234"),                   # an integer stays whole
    (np.int64(98765), "pts", "98,765 pts"),
    (0.0, "mm", "0 mm"),
    (float("nan"), "mm", "–"),
    (None, "mm", "–"),
    (3.2e12, "", "3.200e+12"),
])
def test_format_quantity_examples(value, unit, text):
    assert format_quantity(value, unit) == text


def test_format_quantity_keeps_exactly_the_significant_digits():
    """Oracle: Python's own rounding to 4 significant digits (``.3e``), for values over
    eighteen orders of magnitude; the text parses back to that number."""
    rng = np.random.default_rng(7)
    values = np.concatenate([10.0 ** rng.uniform(-6, 11, 400) * rng.choice([-1, 1], 400),
                             [0.001, 0.00099999, 9.9995, 99999.0, 1e11]])
    for v in values:
        text = format_quantity(float(v))
        assert float(text.replace(",", "")) == float(f"{v:.3e}"), (v, text)
        mantissa = re.sub(r"e[+-]\d+$", "", text).replace(",", "").replace("-", "")
        digits = mantissa.replace(".", "").lstrip("0")
        if "e" in text or "." in mantissa:  # fixed with decimals, or scientific: exactly 4
            assert len(digits) == 4, (v, text)
        else:  # a whole number: 4 significant digits, then zeros
            assert len(digits.rstrip("0")) <= 4, (v, text)
            assert abs(float(mantissa)) >= 1000, (v, text)
        if 1e-3 <= abs(v) < 1e12:
            assert "e" not in text, (v, text)


def _texts(fig) -> str:
    from matplotlib.text import Text

    return " | ".join(t.get_text() for t in fig.findobj(Text) if t.get_text())


@pytest.fixture(scope="module")
def mm_evaluation():
    pytest.importorskip("matplotlib")
    from samm import evaluate, load_study

    study = load_study(EXAMPLES / "desktop-mm.toml", overrides=["workspace.h_step=15.24"])
    return study, evaluate(study)


def test_a_mm_study_plotted_from_python_says_mm(mm_evaluation):
    from samm.plotting import design_figure, plot_evaluation

    study, ev = mm_evaluation
    assert ev.unit == "mm"
    assert ev.settings == study.workspace
    fig = plot_evaluation(ev)  # no unit given: the evaluation's, from the study
    text = _texts(fig)
    assert "x (mm)" in text
    assert "y (mm)" in text
    assert "mean ω over the φ range (mm)" in text
    assert "(in" not in text, text
    assert "in²" not in text, text
    area = format_quantity(float(ev.workspaces.area[0]), "mm²")
    assert f"({area})" in text, (area, text)
    assert "e+0" not in text
    other = _texts(design_figure(ev, 0))  # the report's figure, no units given either
    assert "x (mm)" in other
    assert "(in)" not in other
    assert f"workspace in the plane: {area}" in other, other  # one number rule there too
    assert "e+0" not in other
    # the explicit unit still wins (the command line passes the study's)
    assert "x (cm)" in _texts(plot_evaluation(ev, unit="cm"))


def test_an_evaluation_without_a_unit_claims_none(mm_evaluation):
    import dataclasses

    from samm.plotting import plot_evaluation

    _, ev = mm_evaluation
    bare = dataclasses.replace(ev, unit=None)
    fig = plot_evaluation(bare)
    assert (fig.axes[0].get_xlabel(), fig.axes[0].get_ylabel()) == ("x", "y")
    text = _texts(fig)
    assert "(in" not in text, text
    assert "(mm" not in text, text
    from samm.plotting import design_figure

    other = _texts(design_figure(bare, 0))  # the report's figure names no guessed unit
    assert "x (length)" in other, other
    assert "(in" not in other, other
    assert "in²" not in other, other


def test_evaluate_takes_a_study_or_a_mechanism_and_checks_the_unit(mm_evaluation):
    from samm import ConfigError, evaluate

    study, ev = mm_evaluation
    same = evaluate(study.mechanism, study.workspace, unit=study.unit)
    np.testing.assert_array_equal(same.map.values, ev.map.values)
    assert same.unit == "mm"
    assert evaluate(study.mechanism, study.workspace).unit is None
    with pytest.raises(ConfigError, match="unit = 'inch'"):
        evaluate(study.mechanism, study.workspace, unit="inch")
    assert math.isclose(float(ev.workspaces.area[0]),
                        int(ev.workspaces.area_points[0]) * ev.map.step ** 2)
