"""Study files, presets and overrides: validation names the key and value."""

from __future__ import annotations

import math
import tomllib

import pytest

from samm.errors import ConfigError
from samm.study import (
    load_study,
    preset_names,
    preset_text,
    study_from_tables,
    study_to_toml,
)


def test_default_preset_is_the_thesis_geometry():
    study = load_study()
    assert study.name == "harris2010"
    m = study.mechanism
    assert m.base_p == (0.0, 0.0)
    assert (m.h1, m.h2, m.d_min, m.d_max) == (2.0, 2.0, 3.0, 10.0)
    assert math.isclose(m.beta, math.radians(60))
    assert math.isclose(m.alpha, math.radians(30))
    assert math.isclose(m.e, 2 / math.sqrt(3), rel_tol=1e-15)
    w = study.workspace
    assert w.h_step == 1.76  # the thesis's "1.76" is a step in inches (method.md §2.2)
    assert w.final_h_step == 0.3
    assert math.isclose(w.phi_min, math.radians(0.1))
    assert math.isclose(w.phi_max, math.radians(90.1))
    assert math.isclose(w.phi_step, math.radians(1.0))
    assert w.threshold == 0.1
    assert "harris2010" in preset_names()


def test_overrides_in_toml_syntax():
    study = load_study(preset="harris2010", overrides=[
        "mechanism.base_q=[10, 0]", "mechanism.base_r=[5,8]", "mechanism.beta=90",
        "workspace.h_step=0.3", "name='mine'", "mechanism.type=rpr3",
    ])
    assert study.mechanism.base_q == (10.0, 0.0)
    assert study.mechanism.base_r == (5.0, 8.0)
    assert math.isclose(study.mechanism.beta, math.pi / 2)
    assert study.workspace.h_step == 0.3
    assert study.name == "mine"


@pytest.mark.parametrize(
    ("override", "fragment"),
    [
        ("mechanism.h1=-2", "mechanism.h1 = -2.0: must be positive"),
        ("mechanism.d_min=11", "mechanism.d_min = 11.0: must be smaller than d_max"),
        ("mechanism.colour=1", "mechanism.colour = 1: unknown key"),
        ("mechanism.type='rrr'", "mechanism.type = 'rrr': unknown mechanism"),
        ("mechanism.base_q=[1,", "mechanism.base_q = '[1,': is not a valid TOML value"),
        ("workspace.h_step=0", "workspace.h_step = 0: must be positive"),
        ("workspace.phi_step=-1", "workspace.phi_step = -1: must be positive"),
        ("workspace.threshold=-0.1", "workspace.threshold = -0.1: must not be negative"),
        ("workspace.phi_min=100", "workspace.phi_min = 100.0: must not exceed workspace.phi_max"),
        ("workspace.grid=1", "workspace.grid = 1: unknown key"),
        ("plate.h1=1", "unknown table 'plate'"),
        ("nonsense", "must look like section.key=VALUE"),
        ("a.b.c=1", "must look like section.key=VALUE"),
        ("colour=1", "colour = 1: unknown key"),
    ],
)
def test_bad_overrides_name_key_and_value(override, fragment):
    with pytest.raises(ConfigError) as info:
        load_study(overrides=[override])
    assert fragment in str(info.value)


def test_study_file_round_trip(tmp_path):
    study = load_study(overrides=["mechanism.base_r=[-4.4, 6.6]", "mechanism.e=0"])
    path = tmp_path / "s.toml"
    path.write_text(study_to_toml(study))
    again = load_study(path)
    assert again == study
    assert tomllib.loads(preset_text("harris2010"))["name"] == "harris2010"


def test_file_errors(tmp_path):
    with pytest.raises(ConfigError, match="cannot read study file"):
        load_study(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[mechanism\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_study(bad)
    with pytest.raises(ConfigError, match="not both"):
        load_study(bad, preset="harris2010")
    with pytest.raises(ConfigError, match="no such preset"):
        load_study(preset="nope")
    with pytest.raises(ConfigError, match=r"no \[mechanism\] table"):
        study_from_tables({"name": "x"})
    with pytest.raises(ConfigError, match="must be a table"):
        study_from_tables({"mechanism": 3})


@pytest.mark.parametrize(
    ("override", "fragment"),
    [
        ("selection.method='best'", "selection.method = 'best': must be one of smart"),
        ("selection.candidates='some'", 'must be "all" or "best_per_design"'),
        ("selection.objectives=['area:up']", 'must be "NAME:max" or "NAME:min"'),
        ("selection.objectives=['area:max', 'area:min']", "names an objective twice"),
        ("selection.objectives=[]", "non-empty list"),
        ("selection.delta_t=-0.1", "selection.delta_t = -0.1: must not be negative"),
        ("selection.delta_t=[0.1, 0.2]", "needs one value per objective (4)"),
        ("selection.thresholds={volume={min=1}}", "selection.thresholds.volume"),
        ("selection.thresholds={area={min=5, max=1}}", "exceeds max"),
        ("selection.thresholds={area={least=5}}", "must be {min = ...}"),
        ("selection.weights={median=1}", "is not one of the objectives"),
        ("selection.weights={compactness=-1}", "must not be negative"),
        ("selection.k=0", "must be a positive integer"),
        ("selection.normalize=1", "must be true or false"),
        ("selection.colour=1", "selection.colour = 1: unknown key"),
    ],
)
def test_bad_selection_tables(override, fragment):
    with pytest.raises(ConfigError) as info:
        load_study(overrides=[override])
    assert fragment in str(info.value)


def test_nested_tables_round_trip(tmp_path):
    study = load_study(overrides=["design.vary={h1={start=1.5, stop=2.5, step=0.5}}",
                                  "selection.weights={compactness=2.0}"])
    path = tmp_path / "s.toml"
    path.write_text(study_to_toml(study))
    assert load_study(path) == study


def test_the_readme_study_file_is_valid(tmp_path):
    from pathlib import Path

    readme = (Path(__file__).parents[1] / "README.md").read_text()
    block = readme.split("```toml\n", 1)[1].split("```", 1)[0]
    path = tmp_path / "readme.toml"
    path.write_text(block)
    study = load_study(path)
    assert study.name == "my-device"
    assert study.selection.weights_by_name == {"compactness": 2.0}


# ------------------------------------------------------------------ writing TOML (tomli-w)
from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_TEXT = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=40)
_FIDDLY = st.sampled_from(['a\nb', 'say "hi"', 'back\\slash', "tab\tand\x00\x1f\x7f",
                           "α β γ ☃ 𝔘", "'''", '"""', "\r\n", "[section]", "key = 1"])


@given(name=st.one_of(_TEXT, _FIDDLY).filter(str.strip), description=st.one_of(_TEXT, _FIDDLY),
       h1=st.floats(0.5, 5.0), alpha=st.floats(-179.0, 179.0), threshold=st.floats(1e-9, 1.0))
def test_study_to_toml_round_trips_any_text_and_number(name, description, h1, alpha,
                                                        threshold):
    tables = tomllib.loads(preset_text("harris2010"))
    tables["name"], tables["description"] = name, description
    tables["mechanism"]["h1"], tables["mechanism"]["alpha"] = h1, alpha
    tables["workspace"]["threshold"] = threshold
    study = study_from_tables(tables)
    text = study_to_toml(study)
    back = study_from_tables(tomllib.loads(text))
    assert back.name == name
    assert back.description == description
    assert back.to_dict() == study.to_dict()
    assert study_to_toml(back) == text  # a fixed point: the text round-trips exactly
    assert back.mechanism.h1 == study.mechanism.h1  # a length: every float exactly (repr)
    # an angle is stored in degrees and held in radians: degrees -> radians -> degrees is
    # exact in the file (above), radians may differ in the last bit
    assert back.mechanism.alpha == pytest.approx(study.mechanism.alpha, rel=4e-16, abs=0)


def test_study_to_toml_keeps_the_table_order():
    text = study_to_toml(load_study(preset="harris2010"))
    heads = [line for line in text.splitlines() if line.startswith("[")]
    assert heads[:3] == ["[mechanism]", "[workspace]", "[design]"]
    assert text.splitlines()[0].startswith("name = ")
    assert tomllib.loads(text) == tomllib.loads(study_to_toml(tomllib.loads(text)))
