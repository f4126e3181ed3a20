"""Studies side by side (issue 18 item 4): :func:`samm.analysis.compare.compare` and
``samm compare``.

The table's values are checked against a direct :func:`samm.analysis.evaluation.evaluate` of
each study
with settings built here (not by the comparison), and the dexterity figures against the
mechanisms' NumPy 1/kappa references over the largest workspace's poses; the characteristic
length against the thesis plate's rms joint distance, 2/sqrt(3) in, by hand."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import re

import numpy as np
import pytest

from samm.analysis.compare import compare, resolve_study
from samm.analysis.dexterity import workspace_poses
from samm.analysis.evaluation import evaluate
from samm.cli import main
from samm.errors import ConfigError
from samm.io.jsonio import loads
from samm.mechanisms import prr3, rrr3
from samm.mechanisms.rpr3 import Rpr3
from samm.study import WorkspaceSettings, load_study, preset_text

STEP = 0.6
PHI = ["workspace.phi_min=-14.9", "workspace.phi_max=15.1"]
PRESETS = {"harris2010": (0.1, "in"), "rrr3-demo": (0.1, "in"), "prr3-demo": (0.1, "in")}
PLATE = 2.0 / math.sqrt(3.0)  # the rms distance from the centroid to an equilateral plate's
# corners of side 2 in: each corner is at the circumradius 2/sqrt(3)


def _inverse_condition(mech, pts, length):
    """1/kappa at each pose by the mechanisms' NumPy references (a full SVD each)."""
    if isinstance(mech, Rpr3):
        from samm.mechanisms.rpr3 import inverse_condition_number

        return inverse_condition_number(mech, pts, length=length)
    mod = rrr3 if mech.type == "rrr3" else prr3
    return mod.inverse_condition_number(mech, pts, mod.inverse_kinematics(mech, pts),
                                        length=length)


@pytest.fixture(scope="module")
def three():
    return compare([resolve_study(p, PHI) for p in PRESETS], step=STEP)


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_rows_equal_a_direct_evaluate_and_the_numpy_reference(three):
    rows = three.rows()
    assert [r["study"] for r in rows] == list(PRESETS)
    assert three.unit == "in"
    for name, row in zip(PRESETS, rows, strict=True):
        study = load_study(preset=name)
        threshold, t_unit = PRESETS[name]
        settings = WorkspaceSettings(h_step=STEP, phi_min=math.radians(-14.9),
                                     phi_max=math.radians(15.1), phi_step=math.radians(1.0),
                                     threshold=threshold,
                                     layers=("conditioning", "dexterity", "force"))
        ev = evaluate(study.mechanism, settings, step=STEP)
        assert len(ev.workspaces) >= 1
        assert row["area"] == ev.workspaces.area[0]
        assert row["compactness"] == ev.workspaces.compactness[0]
        assert row["mean"] == ev.workspaces.mean[0]
        assert row["conditioning_min"] == ev.layer_characteristics["conditioning_min"][0]
        assert row["dexterity_mean"] == ev.layer_characteristics["dexterity_mean"][0]
        assert row["force_min"] == ev.layer_characteristics["force_min"][0]
        assert (row["threshold"], row["threshold_unit"], row["area_unit"]) == \
            (threshold, t_unit, "in²")
        assert row["characteristic_length"] == pytest.approx(PLATE, rel=1e-12)
        assert (row["step"], row["phi_min"], row["phi_max"]) == (STEP, -14.9, 15.1)
        mask = ev.labels == ev.workspaces.label[0]
        assert row["area"] == pytest.approx(mask.sum() * STEP**2, rel=1e-12)
        inv = _inverse_condition(study.mechanism, workspace_poses(ev.map, mask), PLATE)
        assert row["dexterity_mean"] == pytest.approx(float(np.mean(inv)), rel=1e-9)
        assert row["conditioning_min"] == pytest.approx(float(np.min(inv)), rel=1e-9)
        poses = workspace_poses(ev.map, mask)
        # the worst isotropic force by the mechanism's NumPy layer reference (no [actuators]
        # in these presets: limit 1), and the mean |omega| over the workspace's locations
        force = study.mechanism.pose_layer("force", poses)
        assert row["force_min"] == pytest.approx(float(np.min(force)), rel=1e-9)
        assert row["mean"] == pytest.approx(float(np.mean(np.abs(ev.map.values[mask]))), rel=1e-9)
    assert three.notes() == []


def test_one_length_for_all_and_the_studys_own_otherwise():
    pair = [resolve_study(p, PHI) for p in ("rrr3-demo", "prr3-demo")]
    cmp = compare(pair, length=0.9, step=STEP)
    for s, row in zip(cmp.studies, cmp.rows(), strict=True):
        assert row["characteristic_length"] == 0.9
        ev = s.evaluation
        mask = ev.labels == ev.workspaces.label[0]
        inv = _inverse_condition(s.study.mechanism, workspace_poses(ev.map, mask), 0.9)
        assert row["dexterity_mean"] == pytest.approx(float(np.mean(inv)), rel=1e-9)
    own = [resolve_study("rrr3-demo", [*PHI, "workspace.characteristic_length=0.8"]),
           resolve_study("prr3-demo", PHI)]
    rows = compare(own, step=STEP).rows()
    assert rows[0]["characteristic_length"] == 0.8
    assert rows[1]["characteristic_length"] == pytest.approx(PLATE, rel=1e-12)
    notes = compare(own, step=STEP).notes()
    assert len(notes) == 1
    assert "characteristic lengths L differ" in notes[0]


def test_resolve_study_file_or_preset(tmp_path):
    plain = tmp_path / "mine"  # an existing file without the .toml suffix is a study file
    plain.write_text(preset_text("rrr3-demo").replace('name = "rrr3-demo"', 'name = "mine"'),
                     encoding="utf-8")
    assert resolve_study(str(plain)).name == "mine"
    assert resolve_study("prr3-demo").name == "prr3-demo"
    with pytest.raises(ConfigError, match=r"no such file|cannot read study file"):
        resolve_study(str(tmp_path / "missing.toml"))
    with pytest.raises(ConfigError, match="'nosuch': neither a study file nor a preset"):
        resolve_study("nosuch")


def test_refused_inputs_name_the_problem():
    with pytest.raises(ConfigError, match="two or more studies") as e:
        compare([load_study(preset="rrr3-demo")])
    assert e.value.key == "studies"
    with pytest.raises(ConfigError, match=r"kotlarski2012-3rrr: m.*rrr3-demo: in") as e:
        compare([load_study(preset="kotlarski2012-3rrr"), load_study(preset="rrr3-demo")])
    assert e.value.key == "unit"
    assert e.value.value == ["m", "in"]
    with pytest.raises(ConfigError, match="length = -1"):
        compare([load_study(preset="rrr3-demo")] * 2, length=-1.0)


def test_cli_table_and_strict_json(capsys):
    # rrr3-demo with an unreachable threshold: no workspace, its figures null in JSON
    base = ["compare", "serial2r-demo", "rrr3-demo", "--step", "0.6"]
    code, out, err = run(capsys, *base, "--set", "workspace.threshold=1e6", "--json")
    assert code == 0, err
    payload = loads(out)  # strict: NaN or infinity would be refused
    json.loads(out, parse_constant=lambda c: pytest.fail(f"non-strict JSON constant {c}"))
    a, b = payload["studies"]
    assert (a["mechanism"], a["characteristic_length"]) == ("serial2r", None)
    assert a["workspaces"] == 0
    assert b["area"] is None
    assert b["dexterity_mean"] is None
    assert payload["written"] is None
    assert payload["unit"] == "in"
    assert any("orientation ranges differ" in n for n in payload["notes"])
    code, out, _ = run(capsys, *base)
    assert code == 0
    lines = out.splitlines()
    assert lines[1].split()[:4] == ["study", "mechanism", "area", "(in²)"]
    ev = evaluate(load_study(preset="serial2r-demo").mechanism,
                  WorkspaceSettings(threshold=0.1, phi_min=0.0, phi_max=0.0,
                                    layers=("conditioning", "dexterity")), step=0.6)
    row = next(line for line in lines if line.startswith("serial2r-demo"))
    assert f"{ev.workspaces.area[0]:.4g}" in row.split()
    assert f"{ev.layer_characteristics['dexterity_mean'][0]:.4g}" in row.split()


def test_cli_out_writes_a_local_page_and_the_csv_only(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "cmp"
    code, text, err = run(capsys, "compare", "rrr3-demo", "--preset", "prr3-demo",
                          "--step", "0.6", "--out", str(out), "--json")
    assert code == 0, err
    payload = loads(text)
    assert sorted(p.name for p in out.iterdir()) == ["compare.csv", "compare.html"]
    assert payload["written"] == [str(out / "compare.html"), str(out / "compare.csv")]
    html = (out / "compare.html").read_text(encoding="utf-8")
    refs = re.findall(r"""(?:src|href)\s*=\s*["']([^"']*)""", html)
    assert len(refs) == 2
    assert all(r.startswith("data:image/png;base64,") for r in refs)
    assert not re.search(r"<script|<link|@import|url\(|https?:", html, re.IGNORECASE)
    for r in payload["studies"]:
        assert r["study"] in html
        assert f"{r['area']:.4g}" in html
    rows = list(csv.DictReader(io.StringIO((out / "compare.csv").read_text("utf-8"))))
    assert [r["study"] for r in rows] == ["rrr3-demo", "prr3-demo"]
    for got, want in zip(rows, payload["studies"], strict=True):
        assert float(got["area (in²)"]) == want["area"]
        assert float(got["dexterity_mean"]) == want["dexterity_mean"]
        assert float(got["characteristic_length (in)"]) == want["characteristic_length"]


@pytest.mark.parametrize(("argv", "fragment"), [
    (["nosuch", "rrr3-demo"], "nosuch: study = 'nosuch': neither a study file nor a preset"),
    (["rrr3-demo"], "give two or more studies (study files or preset names), got 1"),
    ([], "got 0"),
    (["kotlarski2012-3rrr", "rrr3-demo"], "unit = ['m', 'in']: the studies' units differ"),
    (["rrr3-demo", "prr3-demo", "--length", "-1"], "--length must be positive, got -1"),
    (["rrr3-demo", "prr3-demo", "--step", "0"], "--step must be positive, got 0"),
    (["rrr3-demo", "prr3-demo", "--set", "mechanism.l1=-1"], "rrr3-demo: mechanism.l1"),
])
def test_cli_bad_input_exits_2_and_writes_nothing(capsys, tmp_path, argv, fragment):
    out = tmp_path / "cmp"
    code, text, err = run(capsys, "compare", *argv, "--out", str(out))
    assert code == 2
    assert text == ""
    assert fragment in err
    assert len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_cli_bad_out_is_refused_before_anything_is_computed(capsys, tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("x", encoding="utf-8")
    for out, fragment in ((afile, "exists and is not a folder"),
                          (afile / "sub", f"{str(afile)!r} exists and is not a folder")):
        code, _, err = run(capsys, "compare", "rrr3-demo", "prr3-demo", "--out", str(out))
        assert code == 2
        assert fragment in err
        assert f"--out {out}" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]
    assert afile.read_text(encoding="utf-8") == "x"


def test_cli_out_refuses_to_replace_an_earlier_comparison_without_force(capsys, tmp_path):
    """Issue 30, item 8: --out replaced compare.csv silently while samm export refuses a
    folder that holds files; now both ask for --force."""
    out = tmp_path / "cmp"
    out.mkdir()
    (out / "compare.csv").write_text("mine", encoding="utf-8")
    (out / "notes.txt").write_text("other", encoding="utf-8")
    code, _, err = run(capsys, "compare", "rrr3-demo", "prr3-demo", "--step", "0.6",
                       "--out", str(out), "--no-figures")
    assert code == 2
    assert f"--out {out}: already holds compare.csv (--force to replace)" in err
    assert (out / "compare.csv").read_text(encoding="utf-8") == "mine"
    code, _, err = run(capsys, "compare", "rrr3-demo", "prr3-demo", "--step", "0.6",
                       "--out", str(out), "--no-figures", "--force")
    assert code == 0, err
    assert (out / "compare.csv").read_text(encoding="utf-8").startswith("study")
    assert (out / "notes.txt").read_text(encoding="utf-8") == "other"


def test_cli_out_makes_missing_parents_as_optimize_does(capsys, tmp_path):
    """Issue 33, item 5: ``compare --out runs/x`` refused a missing parent that
    ``optimize --out`` makes; both make it now."""
    out = tmp_path / "runs" / "deeper" / "cmp"
    code, _, err = run(capsys, "compare", "rrr3-demo", "prr3-demo", "--step", "0.6",
                       "--out", str(out), "--no-figures")
    assert code == 0, err
    assert sorted(p.name for p in out.iterdir()) == ["compare.csv", "compare.html"]


# --------------------------------------------------------------- finished runs: each optimum
RUNS = {"harris2010": ["workspace.h_step=0.8", "workspace.final_h_step=0.4", "design.q_step=4.4",
                       "design.r_step=4.4", "selection.thresholds={area={min=4.0}}"],
        "rrr3-demo": ["workspace.h_step=0.6", "workspace.final_h_step=0.4",
                      "design.vary={base_radius=[4.0, 6.0], l1=[4.0], l2=[3.0, 4.0]}"]}


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """Two small finished runs (the thesis's 3-RPR study and the 3-RRR's, coarse)."""
    from samm.runs import run_study

    out = {}
    for name, overrides in RUNS.items():
        out[name] = tmp_path_factory.mktemp("compare-run") / name
        run_study(load_study(preset=name, overrides=overrides), out[name], progress=False)
    return out


def _rank_one(run_dir):
    """Rank 1's design of a finished run, read here from its tables and its study's space."""
    import pyarrow.parquet as pq

    from samm.designs import design_space
    from samm.io.run import FinishedRun
    from samm.study import study_from_tables

    smart = pq.read_table(run_dir / "smart.parquet").to_pydict()
    design_id = smart["design_id"][int(np.argmin(smart["rank"]))]
    study = FinishedRun(run_dir).study(study_from_tables)
    return study, design_space(study).mechanism(design_id), design_id


def test_a_run_stands_for_its_best_ranked_design(finished):
    pytest.importorskip("pyarrow")
    studies = [resolve_study(str(finished[n])) for n in RUNS]
    cmp = compare(studies)
    for name, row, s in zip(RUNS, cmp.rows(), cmp.studies, strict=True):
        study, mech, design_id = _rank_one(finished[name])
        assert s.study.mechanism == mech
        assert row["study"] == f"{study.name} (run {name}, rank 1: design {design_id})"
        assert row["design"] == mech.describe(study.unit)
        # the run's own workspace settings, at its final step
        assert row["step"] == study.workspace.final_h_step
        assert row["threshold"] == study.workspace.threshold
        settings = dataclasses.replace(study.workspace,
                                       layers=("conditioning", "dexterity", "force"))
        ev = evaluate(mech, settings, step=study.workspace.final_h_step)
        assert row["area"] == ev.workspaces.area[0]
        assert row["compactness"] == ev.workspaces.compactness[0]
        assert row["dexterity_mean"] == ev.layer_characteristics["dexterity_mean"][0]
        assert row["force_min"] == ev.layer_characteristics["force_min"][0]
    assert cmp.to_dict()["studies"][1]["design_table"]["type"] == "rrr3"


def test_cli_compares_runs_and_refuses_a_folder_that_is_no_run(finished, capsys, tmp_path):
    pytest.importorskip("pyarrow")
    code, out, _ = run(capsys, "compare", str(finished["harris2010"]), str(finished["rrr3-demo"]),
                       "--json")
    assert code == 0
    payload = loads(out)
    assert [r["mechanism"] for r in payload["studies"]] == ["rpr3", "rrr3"]
    assert all("rank 1: design" in r["study"] for r in payload["studies"])
    empty = tmp_path / "empty"
    empty.mkdir()
    code, out, err = run(capsys, "compare", str(empty), "rrr3-demo")
    assert code != 0
    assert out == ""
    assert "is not a finished samm run" in err
    assert str(empty) in err
    assert list(empty.iterdir()) == []


def test_a_run_whose_kept_designs_are_all_unbuildable_says_so(tmp_path):
    """Swept at the thesis's 1.76 in, the planar3-rrr3 study keeps designs whose links come
    closer than the build's link width on the 0.3 in final map; when none is left buildable,
    the compared row is rank 1 still, and its name says it is not buildable."""
    pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    from samm.runs import run_study

    run_study(load_study(preset="planar3-rrr3", overrides=["workspace.h_step=1.76"]),
              tmp_path / "run", progress=False)
    smart = pq.read_table(tmp_path / "run" / "smart.parquet").to_pydict()
    if any(smart["buildable_at_final"]):  # what this test needs: none buildable
        pytest.fail(f"a kept design is buildable here now: {smart['buildable_at_final']}")
    study = resolve_study(str(tmp_path / "run"))
    assert study.name.endswith("unbuildable at the final step: no kept design is buildable)")
