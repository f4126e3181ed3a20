"""A study's declared reference (``reference = "harris2010"``): validated, round-tripped, stored."""

from __future__ import annotations

import pytest

from samm.errors import ConfigError
from samm.references import REFERENCES, reference, reference_names
from samm.study import load_study, study_from_tables, study_to_toml


def test_the_thesis_is_a_reference_with_its_published_counts():
    assert "harris2010" in reference_names()
    ref = reference("harris2010")
    assert dict(ref.counts) == {"designs": 6657, "workspaces": 21520, "post_threshold": 601,
                                "pareto": 72, "smart": 8}
    assert (ref.sweep_step, ref.final_step, ref.unit) == (1.76, 0.30, "in")
    assert ref.tables["final"] == "Table 4-5"
    assert ref.tables["scores"] == "Table 4-6"
    assert ref.tables["areas"] == "Table 4-7"
    assert any("Table 4-7" in n and "inconsistent" in n for n in ref.notes)
    assert ref.to_dict()["counts"] == dict(ref.counts)
    with pytest.raises(KeyError, match="known: harris2010"):
        reference("nobody2020")
    with pytest.raises(TypeError):
        REFERENCES["x"] = ref  # read-only


def test_a_study_declares_a_reference_or_none(tmp_path):
    thesis = load_study()
    assert thesis.reference == "harris2010"
    assert thesis.to_dict()["reference"] == "harris2010"
    none = load_study(overrides=['reference=""'])
    assert none.reference is None
    assert "reference" not in none.to_dict()  # studies without one hash as before
    for study in (thesis, none):
        path = tmp_path / "s.toml"
        path.write_text(study_to_toml(study))
        assert load_study(path) == study
    again = study_from_tables({**none.to_dict(), "reference": "harris2010"})
    assert again.reference == "harris2010"


@pytest.mark.parametrize("value", ["'harris2011'", "1", "true", "['harris2010']"])
def test_an_unknown_reference_names_the_key_and_the_known_ones(value):
    with pytest.raises(ConfigError) as info:
        load_study(overrides=[f"reference={value}"])
    assert info.value.key == "reference"
    assert "unknown reference (known: harris2010" in str(info.value)


def test_the_top_level_keys_of_an_override():
    with pytest.raises(ConfigError, match="top-level keys: name, description, unit, reference"):
        load_study(overrides=["colour=1"])


def test_differing_keys_names_what_a_study_changed():
    from samm.study import differing_keys

    base = load_study()
    assert differing_keys(base, load_study()) == []
    changed = load_study(overrides=["selection.normalize=true", "workspace.h_step=0.3",
                                    "name='other'", 'description="x"', "design.q_step=2.2"])
    assert differing_keys(changed, base) == ["workspace.h_step", "design.q_step",
                                             "selection.normalize"]
    assert differing_keys(load_study(overrides=['reference=""']), base) == ["reference"]
    refined = load_study(preset="harris2010-refined")
    assert set(differing_keys(refined, base)) == {
        "reference", "workspace.h_step", "selection.objectives", "selection.delta_t",
        "selection.delta_r", "selection.normalize"}


@pytest.mark.parametrize("preset", ["haply-2diy", "rrr3-demo", "prr3-demo", "serial2r-demo"])
def test_the_thesis_is_a_reference_for_the_3rpr_only(preset):
    # its counts mean nothing beside another mechanism's (they were printed beside them)
    assert REFERENCES["harris2010"].mechanism == "rpr3"
    with pytest.raises(ConfigError, match=r'^reference = .harris2010.: is a study of the rpr3'
                                          r' \(thesis \(Harris 2010\)\); this study.s mechanism'):
        load_study(preset=preset, overrides=['reference="harris2010"'])
    assert load_study(preset=preset, overrides=['reference=""']).reference is None
    assert load_study(preset="harris2010").reference == "harris2010"
