"""``samm haptics``: the figures at a pose, as the library computes them, in strict JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

from samm.cli import main
from samm.mechanisms import haptics as hp
from samm.mechanisms import statics
from samm.study import load_study


def test_haptics_json_matches_the_library(capsys):
    assert main(["haptics", "--preset", "haply-2diy", "--pose", "0.019", "0.1", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    study = load_study(preset="haply-2diy")
    fig = hp.haptic_figures(study, [0.019, 0.1])
    assert data["position_resolution"] == pytest.approx(fig["position_resolution"], rel=1e-12)
    assert data["force_resolution"] == pytest.approx(fig["force_resolution"], rel=1e-12)
    assert data["apparent_mass"]["max"] == pytest.approx(fig["apparent_mass"]["max"])
    assert data["isotropic_force"] == pytest.approx(
        statics.isotropic_force(study.mechanism, [0.019, 0.1], 0.1), rel=1e-12)


def test_haptics_text_and_missing_inputs(capsys):
    assert main(["haptics", "--preset", "harris2010", "--pose", "3.3", "-2.2", "17"]) == 0
    out = capsys.readouterr().out
    assert "position resolution - (no [actuators] encoder_cpr)" in out
    assert "isotropic torque" in out
    assert main(["haptics", "--preset", "harris2010", "--pose", "3.3", "-2.2", "17", "--set",
                 "actuators.encoder_cpr=500", "--set", "links.mass_per_length=0.01",
                 "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["apparent_mass"]["rotational"] > 0
    assert np.isfinite(data["position_resolution"])
