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


def test_a_grid_too_coarse_for_any_aspect_is_no_aspect_not_a_traceback(capsys):
    """Issue 30, item 5: at --step 20 the grid holds no aspect; the cusp check's candidates
    then have no aspect to share, and the command says so."""
    assert main(["aspects", "--json", "--step", "20"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["count"] == 0
    assert data["cusp"]["cuspidal"] is False
    assert data["cusp"]["n_aspects"] == 0


@pytest.mark.parametrize(("args", "flag", "says"), [
    (["--lengths-per-leg", "300"], "--lengths-per-leg = 300", "the cusp check's 2.7e+07"),
    (["--lengths-per-leg", "100000"], "--lengths-per-leg = 100000", "samples need"),
    (["--step", "1e-6"], "--step = 1e-06", "the aspects' pose grid needs"),
    (["--step", "1e-300"], "--step = 1e-300", "more than 1e+308 B"),
    (["--phi-step", "1e-6"], "--phi-step = 1e-06", "3.6e+08 orientations"),
])
def test_the_work_is_bounded_before_it_is_allocated(args, flag, says, capsys, monkeypatch):
    """Issue 30, item 3: the aspects and the cusp check have the work budget (2 GiB unless
    told otherwise) and --allow-large, checked before anything is allocated."""
    monkeypatch.delenv("SAMM_MEMORY_LIMIT", raising=False)
    monkeypatch.delenv("SAMM_ALLOW_LARGE", raising=False)
    import tracemalloc

    tracemalloc.start()
    try:
        assert main(["aspects", *args]) == 2
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    err = capsys.readouterr().err
    assert err.startswith(f"samm aspects: error: {flag}: "), err
    assert says in err
    assert "--allow-large" in err
    assert "Traceback" not in err
    assert peak < 64 * 1024**2


def test_allow_large_lifts_the_aspects_budget(capsys, monkeypatch):
    monkeypatch.setenv("SAMM_MEMORY_LIMIT", "1MiB")
    assert main(["aspects", "--phi-step", "10", "--lengths-per-leg", "6"]) == 2
    assert "limit 1 MiB" in capsys.readouterr().err
    assert main(["aspects", "--phi-step", "10", "--lengths-per-leg", "6", "--allow-large"]) == 0
