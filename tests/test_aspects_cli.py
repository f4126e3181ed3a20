"""`samm aspects`: the aspects and the cusp check of one design, as text, JSON and a figure."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from samm.analysis.aspects import aspects
from samm.cli import main
from samm.mechanisms.rpr3 import Rpr3


def test_json_counts_and_characterizes_the_aspects(capsys):
    assert main(["aspects", "--json", "--phi-step", "10"]) == 0
    data = json.loads(capsys.readouterr().out)
    ref = aspects(Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2)), phi_step=math.radians(10.0))
    assert data["count"] == len(ref) == len(data["aspects"])
    assert [a["cells"] for a in data["aspects"]] == [r["cells"] for r in ref.rows()]
    assert data["grid"]["periodic"] is True
    assert data["grid"]["phi_step"] == pytest.approx(10.0)
    assert data["unit"] == "in"
    assert data["cusp"]["cuspidal"] is True
    assert len(data["cusp"]["lengths"]) == 3


def test_text_and_plot(tmp_path, capsys):
    fig = tmp_path / "aspects.png"
    assert main(["aspects", "--phi-range", "0", "90", "--plot", str(fig)]) == 0
    out = capsys.readouterr().out
    assert "aspect(s), largest first" in out
    assert "figure written to" in out
    assert fig.stat().st_size > 1000
    # a part of the circle is not periodic: 19 orientations 0..90 deg
    assert main(["aspects", "--json", "--phi-range", "0", "90"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["grid"]["n_phi"] == 19
    assert data["grid"]["periodic"] is False
    assert np.isclose(data["grid"]["phi_min"], 0.0)


@pytest.mark.parametrize(("argv", "fragment"), [
    (["aspects", "--phi-step", "0"], "--phi-step"),
    (["aspects", "--phi-range", "90", "0"], "--phi-range"),
    (["aspects", "--phi-step", "7"], "divide 360"),
    (["aspects", "--lengths-per-leg", "1"], "--lengths-per-leg"),
    (["aspects", "--plot", "x.txt"], "--plot"),
])
def test_usage_errors(capsys, argv, fragment):
    assert main(argv) == 2
    assert fragment in capsys.readouterr().err


def test_serial_arm_has_aspects_but_no_cusp_check(capsys):
    assert main(["aspects", "--preset", "serial2r-demo", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["count"] >= 1
    assert data["grid"]["n_phi"] == 1
    assert data["cusp"]["cuspidal"] is None
    assert "actuator limits" in data["cusp"]["reason"]
