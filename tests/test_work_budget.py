"""Work bounded before allocating (issue 13, item 6) and settings refused before the sweep
(item 3): estimates from the study alone, refusals that name the key, the override."""

from __future__ import annotations

import itertools
import math
import time
import tracemalloc

import numpy as np
import pytest

from samm._checks import DEFAULT_MEMORY_LIMIT, allowing_large, memory_limit
from samm.analysis.evaluation import evaluate
from samm.cli import main
from samm.designs import design_count, design_space
from samm.errors import ConfigError
from samm.maps import fixed_phi_map, phi_range_map
from samm.runs import run_study
from samm.study import load_study, preset_names
from samm.sweep import run_sweep
from samm.sweep.budget import check_work, estimate_work, max_grid_half_width

MB = 1024**2


@pytest.fixture(autouse=True)
def _default_limit(monkeypatch):
    monkeypatch.delenv("SAMM_MEMORY_LIMIT", raising=False)
    monkeypatch.delenv("SAMM_ALLOW_LARGE", raising=False)


def _refused_without_allocating(fn, match, *, peak_mb=16):
    """fn() raises ConfigError matching ``match``, quickly, having allocated little."""
    check_work(load_study(), threads=1)  # compile (or load) the estimate's kernel first
    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        with pytest.raises(ConfigError, match=match) as info:
            fn()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert time.perf_counter() - t0 < 20
    assert peak < peak_mb * MB, peak
    return info.value


def test_the_limit_and_its_overrides(monkeypatch):
    assert memory_limit() == DEFAULT_MEMORY_LIMIT == 2 * 1024**3
    with allowing_large():
        assert memory_limit() is None
    assert memory_limit() == DEFAULT_MEMORY_LIMIT
    monkeypatch.setenv("SAMM_MEMORY_LIMIT", "8GiB")
    assert memory_limit() == 8 * 1024**3
    monkeypatch.setenv("SAMM_MEMORY_LIMIT", "500 MB")
    assert memory_limit() == 500_000_000
    monkeypatch.setenv("SAMM_MEMORY_LIMIT", "12345")
    assert memory_limit() == 12345
    monkeypatch.setenv("SAMM_MEMORY_LIMIT", "lots")
    with pytest.raises(ConfigError, match="SAMM_MEMORY_LIMIT = 'lots'"):
        memory_limit()
    monkeypatch.setenv("SAMM_ALLOW_LARGE", "1")
    assert memory_limit() is None


def test_a_fine_sweep_step_is_refused_with_the_estimate():
    study = load_study(overrides=["workspace.h_step=0.001"])
    err = _refused_without_allocating(lambda: check_work(study, threads=1),
                                      r"^workspace\.h_step = 0\.001: ")
    # harris2010: L = 2 d_max + max(h1, h2) = 22, so 44 / 0.001 + 1 points per axis.
    assert "44,001 x 44,001 grid points x 20 bytes" in str(err)
    assert f"{44001**2 * 20 / 1024**3:.3g} GiB" in str(err)
    assert "(limit 2 GiB)" in str(err)
    assert "--allow-large" in str(err)


def test_the_threads_of_the_sweep_multiply_its_maps():
    # 0.02: one map is 2201^2 x 20 B = 92 MiB; 32 threads at once need 2.9 GiB.
    study = load_study(overrides=["workspace.h_step=0.02"])
    check_work(study, threads=1)
    with pytest.raises(ConfigError, match=r"workspace\.h_step = 0\.02: .*32 threads map at"
                                          r" once: they need 2\.8\d GiB"):
        check_work(study, threads=32)


def test_a_fine_final_step_is_refused_before_the_run_is_created(tmp_path):
    study = load_study(preset="serial2r-demo", overrides=["workspace.final_h_step=0.0001"])
    out = tmp_path / "run"
    _refused_without_allocating(lambda: run_study(study, out, progress=False),
                                r"^workspace\.final_h_step = 0\.0001: one design's map is"
                                r" 70,001 x 70,001")
    assert not out.exists()  # nothing swept, nothing written


def test_a_fine_orientation_step_is_refused():
    study = load_study(overrides=["workspace.phi_step=1e-7"])
    _refused_without_allocating(lambda: check_work(study, threads=1),
                                r"^workspace\.phi_step = 1e-07: 900,000,001 orientation samples")
    with pytest.raises(ConfigError, match=r"^phi_step = 1e-09: "):
        phi_range_map(study.mechanism, step=1.0, phi_step=1e-9)


def test_a_huge_thesis_space_is_refused_before_its_meshgrid():
    study = load_study(overrides=["design.q_step=0.001", "design.r_step=0.001"])
    about, at_most = design_count(study)  # computed, not enumerated
    # Q: 0 to 2 d_max + h2 = 22 (22,001 positions); R: a 44,001-point square grid, kept in a
    # disc: about pi/4 of it.
    assert at_most == 22_001 * 44_001**2
    assert about == round(22_001 * math.pi / 4 * 44_001**2)
    _refused_without_allocating(lambda: design_space(study),
                                r"^design = .*the design space has about 33,4\d\d,\d{3},\d{3},"
                                r"\d{3} designs \(limit 50,000,000\)")


def test_a_huge_grid_range_is_refused_before_its_values():
    # Refused at load: the range is counted, never built.
    _refused_without_allocating(lambda: load_study(preset="serial2r-demo", overrides=[
                                    "design.vary={a1={start=1.0, stop=2.0, step=1e-12}}"]),
                                r"^design\.vary\.a1\.step = 1e-12: gives 1,000,000,000,001 values")
    study = load_study(preset="serial2r-demo",
                       overrides=["design.vary={a1={start=1.0, stop=2.0, step=1e-4},"
                                  " a2={start=0.5, stop=1.5, step=1e-4}}"])
    _refused_without_allocating(lambda: design_space(study),
                                r"^design = .*the design space has 100,020,001 designs")


def test_a_design_table_beyond_the_limit_is_refused(monkeypatch):
    study = load_study(preset="serial2r-demo",
                       overrides=["design.vary={a1={start=1.0, stop=2.0, step=0.001},"
                                  " a2={start=0.5, stop=1.5, step=0.01}}"])
    monkeypatch.setenv("SAMM_MEMORY_LIMIT", "1MB")  # 1001 x 101 designs x 2 x 16 B = 3.2 MB
    with pytest.raises(ConfigError, match=r"^design = .*101,101 designs of 2 variables: its"
                                          r" table needs 3\.09 MiB \(limit 977 kiB\)"):
        design_space(study)
    monkeypatch.setenv("SAMM_MEMORY_LIMIT", "4MB")
    assert len(design_space(study)) == 101_101


def test_the_override_lets_an_estimate_through_and_it_is_right():
    study = load_study(overrides=["workspace.h_step=0.001", "workspace.final_h_step=0.002"])
    with allowing_large():
        est = check_work(study, threads=3, chunk_size=64)
    assert est.designs == 6657
    assert est.orientations == 91
    assert est.half_width == 22.0
    assert est.sweep_axis == 44_001
    assert est.final_axis == 22_001
    assert est.sweep_map_bytes == 44_001**2 * 20 + 91 * 128
    assert est.final_map_bytes == 22_001**2 * 20 + 91 * 128
    assert est.threads == 3
    assert est.sweep_bytes >= 3 * est.sweep_map_bytes
    assert est.location_checks == 6657 * 44_001**2 * 91
    assert "6,657 designs" in est.describe()


def _planar_presets():
    """Every preset, the spatial ones (the Delta's) marked: their sweep's work is not the planar
    budget's (issue 35: samm.runs.spatial bounds it; tests/test_spatial_run.py)."""
    from samm.mechanisms import mechanism_class

    return [pytest.param(p, marks=pytest.mark.skip(reason="a spatial study: its own budget"))
            if mechanism_class(load_study(preset=p).mechanism.type).spatial else p
            for p in preset_names()]


@pytest.mark.parametrize("preset", _planar_presets())
def test_every_preset_passes(preset):
    study = load_study(preset=preset)
    est = check_work(study)
    assert est.sweep_bytes < DEFAULT_MEMORY_LIMIT
    space = design_space(study)
    # The largest grid half-width, against each design's own (the mechanism's method).
    widths = [space.mechanism(i).grid_half_width() for i in range(0, len(space), 7)]
    assert max_grid_half_width(space) >= max(widths)
    assert max_grid_half_width(space) == max(space.mechanism(i).grid_half_width()
                                             for i in range(len(space)))
    about, at_most = design_count(study)
    assert at_most >= len(space)
    assert abs(about - len(space)) <= 0.15 * len(space)


def test_grid_spaces_keep_itertools_products_order():
    study = load_study(preset="serial2r-demo",
                       overrides=["design.vary={a1=[1.0, 1.5, 2.0],"
                                  " a2={start=0.5, stop=1.5, step=0.25}}"])
    space = design_space(study)
    expected = np.array(list(itertools.product([1.0, 1.5, 2.0], [0.5, 0.75, 1.0, 1.25, 1.5])))
    np.testing.assert_array_equal(space.values, expected)
    assert design_count(study) == (15, 15)


def test_evaluate_and_the_maps_refuse_a_huge_map_naming_the_key():
    study = load_study()
    with pytest.raises(ConfigError, match=r"^step = 0\.001: one design's map is 44,001"):
        evaluate(study.mechanism, study.workspace, step=0.001)
    fine = load_study(overrides=["workspace.h_step=0.001"])
    with pytest.raises(ConfigError, match=r"^workspace\.h_step = 0\.001: "):
        evaluate(fine.mechanism, fine.workspace)
    with pytest.raises(ConfigError, match=r"^step = 0\.001: "):
        fixed_phi_map(study.mechanism, 0.0, step=0.001)
    with pytest.raises(ConfigError, match=r"^workspace\.h_step = 0\.001: "):
        run_sweep(fine, "unused-directory-never-created", progress=False)


def test_the_command_line_refuses_and_allow_large_lifts_it(tmp_path, monkeypatch, capsys):
    args = ["evaluate", "--preset", "serial2r-demo", "--json"]
    assert main(args) == 0
    capsys.readouterr()
    monkeypatch.setenv("SAMM_MEMORY_LIMIT", "1kB")  # the demo's map (25^2 x 20 B) is larger
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("samm: error: workspace.h_step = 0.25: one design's map is 25 x 25")
    assert err.count("\n") == 1
    assert main(["evaluate", "--preset", "serial2r-demo", "--step", "0.2"]) == 2
    assert "--step = 0.2: " in capsys.readouterr().err
    assert main([*args, "--allow-large"]) == 0
    capsys.readouterr()
    assert memory_limit() == 1000  # --allow-large lasts for its command only
    out = tmp_path / "run"
    assert main(["optimize", "--preset", "serial2r-demo", "--out", str(out), "--no-progress",
                 "--no-report"]) == 2
    assert "workspace.h_step = 0.25" in capsys.readouterr().err
    assert not out.exists()
    monkeypatch.setenv("SAMM_ALLOW_LARGE", "1")
    assert main(["optimize", "--preset", "serial2r-demo", "--out", str(out), "--no-progress",
                 "--no-report"]) == 0
    capsys.readouterr()
    assert (out / "summary.json").is_file()


def test_selection_settings_that_fail_after_a_sweep_are_refused_at_load():
    # Item 3: these are refused by load_study, naming the key, before anything runs.
    with pytest.raises(ConfigError, match=r"^selection\.weights = .*at least one weight must be"
                                          " positive"):
        load_study(preset="serial2r-demo",
                   overrides=["selection.weights={area=0.0, compactness=0.0, mean=0.0,"
                              " std=0.0}"])
    with pytest.raises(ConfigError, match=r"^selection\.eps = 0\.0: must be positive"):
        load_study(overrides=['selection.method="epsilon_box"', "selection.eps=0.0"])
    with pytest.raises(ConfigError, match=r"^workspace\.final_h_step = 0\.0: must be positive"):
        load_study(overrides=["workspace.final_h_step=0.0"])


def test_estimate_work_needs_no_sweep():
    study = load_study(preset="serial2r-demo")
    est = estimate_work(study, threads=2)
    assert est.designs == 9
    assert est.half_width == 3.5  # the longest arm: a1 + a2 = 2 + 1.5
    assert est.sweep_axis == math.floor(7.0 / 0.25 + 1e-9) + 1


@pytest.mark.parametrize(("options", "says"), [
    (["design.d_max=1000.0", "design.d_step=0.000001"],
     r"the design space has 16,000,000,016 designs \(limit 50,000,000\)"),
    (["design.d_max=1e15", "design.d_step=1e-300"],
     r"the design space has more than 10\^30 designs"),
])
def test_a_named_space_is_counted_not_built(options, says):
    """Issue 30, item 2: the five-bar's symmetric space is counted from its axes' lengths
    (it used to build every axis first: 15.8 GB for d_step = 1e-6 over a metre)."""
    overrides = ['design.space="symmetric"', "design.vary={}", *options]
    _refused_without_allocating(lambda: design_space(load_study(preset="haply-2diy",
                                                                overrides=overrides)),
                                says)


def test_an_inverted_named_space_range_is_refused():
    """Issue 30, item 6: l_min above l_max was one value, silently."""
    with pytest.raises(ConfigError, match=r"^design\.l_min = 0\.07: is above design\.l_max"
                                          r" \(0\.04\): an empty range"):
        load_study(preset="haply-2diy", overrides=['design.space="symmetric"', "design.vary={}",
                                                   "design.l_min=0.07", "design.l_max=0.04"])


def test_a_search_beyond_the_design_limit_is_refused_at_load():
    """Issue 30, item 4: 1e11 evaluations was a 2.18 TiB traceback after the run directory
    was made."""
    with pytest.raises(ConfigError, match=r"^design\.evaluations = 100000000000: a search"
                                          r" evaluates at most 50,000,000 designs"):
        load_study(overrides=['design.strategy="nsga2"', "design.evaluations=100000000000",
                              "design.population=10"])


def test_a_search_over_the_budget_leaves_no_run_directory(tmp_path, capsys):
    from samm.cli import main

    out = tmp_path / "run"
    args = ["optimize", "--out", str(out), "--no-report", "--set", 'design.strategy="nsga2"',
            "--set", "design.evaluations=40000000", "--set", "design.population=10"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("samm: error: design.evaluations = 40000000: the search's tables of"
                          " 40,000,000 designs need"), err
    assert "--allow-large" in err
    assert not out.exists()
