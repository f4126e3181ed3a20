"""The study's length unit: in the study file, stored in the run, in every label; a study in mm
gives the inch study's designs; a threshold that removes nothing is warned about."""

from __future__ import annotations

import contextlib
import copy
import html
import io
import json
import re
import tomllib

import numpy as np
import pyarrow.parquet as pq
import pytest

from samm.cli import main
from samm.errors import ConfigError
from samm.report import load_run, write_report
from samm.runs import idle_thresholds, run_study
from samm.study import load_study, preset_text, study_from_tables, study_to_toml
from samm.workspaces.characteristics import TABLE_CHARACTERISTICS, Units, by_name

SMALL = ["workspace.h_step=0.8", "workspace.final_h_step=0.4", "design.q_step=2.2",
         "design.r_step=4.4", "selection.thresholds={area={min=4.0}}"]
INCH = 25.4

# An inch as a unit in text: "in²", "(in)", "(in; …", "0.3 in", "(2.2, 0) in", "lengths in in".
_INCH_UNIT = re.compile(r"(?<![A-Za-z])in[²³]|\(in[;)]"
                        r"|(?<=[\d)]) in(?![A-Za-z])(?! (?:the|steps)\b)|lengths in in\b")


def _text(page: str) -> str:
    """The visible text of an HTML page."""
    page = re.sub(r"<style>.*?</style>", " ", page, flags=re.S)
    return html.unescape(re.sub(r"<[^>]+>", " ", page))


def _inch_units(text: str) -> list[str]:
    return [text[max(0, m.start() - 30):m.end() + 10] for m in _INCH_UNIT.finditer(text)]


# ----------------------------------------------------------------------------------------------
# The study file
# ----------------------------------------------------------------------------------------------
def test_the_unit_is_a_top_level_key_of_the_study():
    assert load_study().unit == "in"  # the thesis's inches, stated by the preset
    assert 'unit = "in"' in preset_text("harris2010")
    assert load_study(overrides=["unit=mm"]).unit == "mm"
    assert load_study(overrides=['unit="m"']).unit == "m"
    tables = tomllib.loads(preset_text("harris2010"))
    del tables["unit"]
    assert study_from_tables(tables).unit == "in"  # a study that states none: inches
    study = load_study(overrides=["unit=cm"])
    assert study.to_dict()["unit"] == "cm"
    text = study_to_toml(study)
    assert 'unit = "cm"' in text
    assert study_from_tables(tomllib.loads(text)).to_dict() == study.to_dict()


@pytest.mark.parametrize("value", ["inch", "MM", "", 25.4, ["mm"]])
def test_a_bad_unit_names_the_key_and_the_choices(value):
    tables = tomllib.loads(preset_text("harris2010"))
    tables["unit"] = value
    with pytest.raises(ConfigError) as info:
        study_from_tables(tables)
    assert info.value.key == "unit"
    assert "must be one of in, mm, cm, m" in str(info.value)


def test_an_unknown_top_level_key_lists_unit():
    with pytest.raises(ConfigError, match="top-level keys: name, description, unit"):
        load_study(overrides=["units=mm"])


# ----------------------------------------------------------------------------------------------
# The run
# ----------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def small_mm_run(tmp_path_factory):
    """The small study with its unit set to mm (its numbers unchanged: a label test)."""
    out = tmp_path_factory.mktemp("units") / "run"
    # reference="": the thesis's own tables, which a reference study's report quotes, are in
    # inches; this is a test of samm's labels
    run_study(load_study(overrides=[*SMALL, "unit=mm", 'reference=""']), out, progress=False)
    return out


def test_the_run_stores_its_unit(small_mm_run):
    manifest = json.loads((small_mm_run / "manifest.json").read_text())
    assert manifest["study"]["unit"] == "mm"
    summary = json.loads((small_mm_run / "summary.json").read_text())
    assert summary["unit"] == "mm"
    for name in ("candidates.parquet", "pareto.parquet", "smart.parquet"):
        meta = pq.read_schema(small_mm_run / name).metadata
        assert meta[b"samm.unit"] == b"mm", name
        units = json.loads(meta[b"samm.units"])
        assert (units["area"], units["mean"]) == ("mm²", "mm"), name
        assert (units["area_points"], units["compactness"]) == ("pts", ""), name
        assert "design_id" not in units
    smart = json.loads(pq.read_schema(small_mm_run / "smart.parquet").metadata[b"samm.units"])
    assert smart["final_area"] == "mm²"
    run = load_run(small_mm_run)
    assert run.unit == "mm"
    assert run.units == Units("mm", 1)


def test_the_report_takes_the_unit_from_the_run(small_mm_run, capsys):
    page = write_report(small_mm_run, figures=False).read_text("utf-8")
    text = _text(page)
    assert "lengths in mm" in text
    assert "area λ·s² (mm²)" in text
    assert _inch_units(text) == []
    # `samm report --unit` is gone: the unit is the run's
    assert main(["report", str(small_mm_run), "--unit", "in"]) == 2
    assert "unrecognized arguments: --unit" in capsys.readouterr().err


# ----------------------------------------------------------------------------------------------
# A threshold that keeps every candidate
# ----------------------------------------------------------------------------------------------
def test_idle_thresholds():
    cols = {"design_id": np.arange(4), "workspace": np.array([0, 1, 0, 1]),
            "area": np.array([1.0, 2.0, 3.0, np.nan]), "mean": np.array([0.1, 0.2, 0.3, 0.4])}
    settings = {"candidates": "all", "thresholds": {"area": {"min": 0.0},
                                                    "mean": {"min": 0.15, "max": 9.0}}}
    assert idle_thresholds(cols, settings) == []  # NaN area fails its bound
    cols["area"][3] = 4.0
    assert idle_thresholds(cols, settings) == ["area"]
    settings["candidates"] = "best_per_design"  # rows 0 and 2 only: mean >= 0.15 drops row 0
    assert idle_thresholds(cols, settings) == ["area"]
    settings["thresholds"]["mean"] = {"max": 0.3}
    assert idle_thresholds(cols, settings) == ["area", "mean"]
    empty = {k: v[:0] for k, v in cols.items()}
    assert idle_thresholds(empty, settings) == []


def test_a_threshold_that_keeps_every_candidate_is_warned_about(tmp_path, capsys):
    args = [a for o in SMALL[:-1] for a in ("--set", o)]
    out = tmp_path / "run"
    assert main(["optimize", *args, "--set", "selection.thresholds={area={min=0}}",
                 "--out", str(out), "--no-progress", "--no-report"]) == 0
    err = capsys.readouterr().err
    assert "samm optimize: warning: the threshold selection.thresholds.area (min = 0 in²)" \
        " keeps every one of the" in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["idle_thresholds"] == ["area"]
    assert len(summary["warnings"]) == 1
    assert summary["counts"]["post_threshold"] == summary["counts"]["workspaces"]
    page = write_report(out, figures=False).read_text("utf-8")
    assert 'id="warnings"' in page
    assert "keeps every one of the" in page
    assert "area: removes no candidate" in page
    # a threshold that removes some: no warning
    out2 = tmp_path / "run2"
    assert main(["optimize", *args, "--set", "selection.thresholds={area={min=4.0}}",
                 "--out", str(out2), "--no-progress", "--no-report"]) == 0
    assert "warning" not in capsys.readouterr().err
    summary = json.loads((out2 / "summary.json").read_text())
    assert (summary["warnings"], summary["idle_thresholds"]) == ([], [])
    assert 'id="warnings"' not in write_report(out2, figures=False).read_text("utf-8")


# ----------------------------------------------------------------------------------------------
# The thesis's study in mm gives the same designs
# ----------------------------------------------------------------------------------------------
_LENGTHS = ("h1", "h2", "e", "d_min", "d_max")
_POINTS = ("base_p", "base_q", "base_r")


def _in_mm(tables: dict) -> dict:
    """The study scaled from inches to mm: every length, step, T and length threshold."""
    mm = copy.deepcopy(tables)
    mm["unit"] = "mm"
    mm["reference"] = ""  # the thesis's tables, quoted by a reference study's report, are in in
    m = mm["mechanism"]
    for key in _POINTS:
        m[key] = [v * INCH for v in m[key]]
    for key in _LENGTHS:
        m[key] *= INCH
    for key in ("h_step", "final_h_step"):
        mm["workspace"][key] *= INCH
    mm["workspace"]["threshold"] *= INCH  # det J of the 3-RPR is a length
    for key in ("q_step", "r_step"):
        mm["design"][key] *= INCH
    sel = mm["selection"]
    if not sel.get("normalize", True):  # raw objectives: delta_t, delta_r in their units
        names = [o.split(":")[0] for o in sel["objectives"]]
        for key in ("delta_t", "delta_r"):
            values = sel[key] if isinstance(sel[key], list) else [sel[key]] * len(names)
            sel[key] = [v * INCH ** _power(n) for v, n in zip(values, names, strict=True)]
    for name, bounds in mm["selection"]["thresholds"].items():
        power = by_name(name).dimension.length_power(1)
        for side in bounds:
            bounds[side] *= INCH ** power
    return mm


def _power(name: str) -> int:
    c = by_name(name)
    return 0 if c.dimension.count else c.dimension.length_power(1)


def _table(run_dir, name):
    t = pq.read_table(run_dir / name)
    return {c: t.column(c).to_numpy() for c in t.column_names}


@pytest.fixture(scope="module")
def inch_and_mm(tmp_path_factory):
    """The thesis's study in inches (run_study) and scaled to mm (samm optimize, its output)."""
    folder = tmp_path_factory.mktemp("mm")
    tables = tomllib.loads(preset_text("harris2010"))
    tables["reference"] = ""  # both reports alike: no quotes of the thesis's (inch) tables
    study_file = folder / "harris2010-mm.toml"
    study_file.write_text(study_to_toml(_in_mm(tables)), "utf-8")
    inch, mm = folder / "in", folder / "mm"
    run_study(study_from_tables(tables), inch, progress=False)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["optimize", str(study_file), "--out", str(mm), "--no-progress",
                     "--no-report"]) == 0
    return inch, mm, study_file, buf.getvalue()


def test_the_study_in_mm_gives_the_same_designs(inch_and_mm):
    inch, mm, _, out = inch_and_mm
    a_sum = json.loads((inch / "summary.json").read_text())
    b_sum = json.loads((mm / "summary.json").read_text())
    assert (a_sum["unit"], b_sum["unit"]) == ("in", "mm")
    assert b_sum["counts"] == a_sum["counts"]
    assert a_sum["counts"]["smart"] > 5
    for name in ("candidates.parquet", "pareto.parquet", "smart.parquet"):
        a, b = _table(inch, name), _table(mm, name)
        # the same design ids (and workspaces) kept at every stage, in the same order
        np.testing.assert_array_equal(b["design_id"], a["design_id"], err_msg=name)
        np.testing.assert_array_equal(b["workspace"], a["workspace"], err_msg=name)
        for c in TABLE_CHARACTERISTICS:
            for col in (c.name, f"final_{c.name}"):
                if col not in a:
                    continue
                if c.is_integer:
                    np.testing.assert_array_equal(b[col], a[col], err_msg=f"{name}: {col}")
                    continue
                f = INCH ** _power(c.name)
                scale = float(np.nanmax(np.abs(a[col]))) if len(a[col]) else 1.0
                np.testing.assert_allclose(b[col], a[col] * f, rtol=1e-12,
                                           atol=1e-12 * scale * f, err_msg=f"{name}: {col}")
        if name == "smart.parquet":
            np.testing.assert_array_equal(b["rank"], a["rank"])
            np.testing.assert_allclose(b["score"], a["score"], rtol=1e-12)
    # every label in mm: the command line's output ...
    assert "final step 7.62 mm" in out
    assert "area (mm²)" in out
    assert _inch_units(out) == []


def test_every_label_of_the_mm_study_is_in_mm(inch_and_mm, capsys):
    inch, mm, study_file, _ = inch_and_mm
    # the report (its oracle: the inch study's report, where the same places say in)
    a_text = _text(write_report(inch, figures=False).read_text("utf-8"))
    b_text = _text(write_report(mm, figures=False).read_text("utf-8"))
    assert len(_inch_units(a_text)) > 30
    assert _inch_units(b_text) == []
    assert b_text.count("mm") >= len(_inch_units(a_text))
    for words in ("lengths in mm", "|ω| ≥ 2.54 mm", "area ≥ 11,148 mm²",
                  "mean |ω| (mm)", "inscribed radius (mm)"):
        assert words in b_text, words
    # the command line's headers
    assert main(["evaluate", str(study_file)]) == 0
    text = capsys.readouterr().out
    for words in ("area (mm²)", "mean (mm)", "T = 2.54 mm", "legs 76.2..254 mm"):
        assert words in text, words
    assert _inch_units(text) == []
    assert main(["evaluate", str(study_file), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert (payload["unit"], payload["units"]["area"]) == ("mm", "mm²")


def test_the_figures_of_the_mm_study_are_labelled_in_mm(inch_and_mm):
    pytest.importorskip("matplotlib")
    from matplotlib.text import Text

    from samm.analysis.evaluation import evaluate
    from samm.designs import design_space
    from samm.maps import fixed_phi_map
    from samm.plotting import design_figure, fixed_phi_figure, plot_evaluation, plot_fixed_phi_map
    from samm.report import figures as fg

    _, mm, _, _ = inch_and_mm
    run = load_run(mm)
    study = run.study
    d = int(run.smart["design_id"][0])
    mech = design_space(study).mechanism(d)
    ev = evaluate(mech, study.workspace, step=study.workspace.final_h_step)
    fmap = fixed_phi_map(mech, 0.5, step=study.workspace.final_h_step)

    def figures(units):
        return [
            fg.pareto_figure(run.candidates, run.pareto, run.smart, run.objectives, units=units),
            design_figure(ev, 0, units=units),
            fixed_phi_figure(mech, 0.5, study.workspace.final_h_step, unit=units.length),
            plot_evaluation(ev, unit=units.length),
            plot_fixed_phi_map(fmap, mech, unit=units.length),
        ]

    def texts(fig):
        return " | ".join(t.get_text() for t in fig.findobj(Text) if t.get_text())

    assert run.units == Units("mm", 1)
    for fig in figures(run.units):
        assert "mm" in texts(fig)
        assert _inch_units(texts(fig)) == [], texts(fig)
    for fig in figures(Units("in", 1)):  # the oracle: the same figures in inches say so
        assert _inch_units(texts(fig)), texts(fig)
