"""The ``[build]`` table: validated once, named in every error, round-tripped through a run's
study file, absent from a study that does not give it (so that its hash is unchanged)."""

from __future__ import annotations

import tomllib

import pytest

from samm.designs.build import BuildSettings
from samm.errors import ConfigError
from samm.study import load_study, study_to_toml
from samm.study.load import study_from_tables


def test_build_table_loads_and_round_trips():
    study = load_study(preset="haply-2diy", overrides=["build.joint_diameter=0.008",
                                                       "build.link_width=0.006"])
    assert study.build == BuildSettings(joint_diameter=0.008, link_width=0.006)
    text = study_to_toml(study)
    assert "[build]" in text
    again = study_from_tables(tomllib.loads(text))
    assert again.build == study.build
    assert again.to_dict() == study.to_dict()


def test_no_build_table_is_none_and_not_written():
    study = load_study()
    assert study.build is None
    assert "build" not in study.to_dict()
    assert "[build]" not in study_to_toml(study)


@pytest.mark.parametrize(("override", "key"), [
    ("build.joint_diameter=0", "build.joint_diameter"),
    ("build.joint_diameter=-1", "build.joint_diameter"),
    ("build.link_width='wide'", "build.link_width"),
    ("build.link_width=inf", "build.link_width"),
    ("build.hole=1", "build.hole"),
])
def test_bad_build_values_name_the_key(override, key):
    with pytest.raises(ConfigError) as err:
        load_study(overrides=[override])
    assert err.value.key == key


def test_build_table_must_be_a_table():
    mechanism = load_study().to_dict()["mechanism"]
    with pytest.raises(ConfigError) as err:
        study_from_tables({"mechanism": mechanism, "build": 3})
    assert err.value.key == "build"
