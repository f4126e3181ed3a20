"""The engineering export: design sheet (JSON, CSV), dimensioned drawing (SVG, DXF).

The files are opened and checked against the design: base joints against the design's table,
plate joints against the plate's published construction (sides h1, h2, angle beta, handle offset
e), the actuator ranges against a plain NumPy inverse kinematics over every usable pose of the
chosen workspace, the statics against J^-T computed with numpy.linalg.inv at every pose.
"""

from __future__ import annotations

import csv
import importlib.util
import json
import math
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pyarrow.parquet as pq
import pytest

from samm.analysis.evaluation import evaluate
from samm.cli import main
from samm.designs import design_space
from samm.exports import ExportError, design_sheet, drawing_views, export_design, write_dxf
from samm.exports._geometry import format_number
from samm.io.run import FinishedRun
from samm.runs import run_study
from samm.study import load_study, study_from_tables

ezdxf = pytest.importorskip("ezdxf")

SMALL = ["workspace.h_step=0.8", "workspace.final_h_step=0.4", "design.q_step=2.2",
         "design.r_step=4.4", "selection.thresholds={area={min=4.0}}",
         "workspace.actuator_limit=20"]
SVG = "{http://www.w3.org/2000/svg}"
PARTS = {"parts_csv": "-parts.csv", "holes_csv": "-holes.csv", "parts_json": "-parts.json"}
# the files beside the sheet and the drawing: the parts and the datasheet (test_datasheet.py)
EXTRA = {**PARTS, "datasheet_json": "-datasheet.json", "datasheet_md": "-datasheet.md"}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("export") / "run"
    run_study(load_study(overrides=SMALL), out, progress=False)
    return out


@pytest.fixture(scope="module")
def smart(run_dir):
    t = pq.read_table(run_dir / "smart.parquet")
    return {n: t.column(n).to_numpy() for n in t.column_names}


@pytest.fixture(scope="module")
def chosen(smart):
    """The kept design with the smallest final workspace (the statics oracle visits every
    pose)."""
    ok = np.flatnonzero(np.isfinite(smart["final_area"]))
    r = ok[np.argmin(smart["final_area_points"][ok])]
    return int(smart["design_id"][r]), r


@pytest.fixture(scope="module")
def exported(run_dir, chosen, tmp_path_factory):
    out = tmp_path_factory.mktemp("exported") / "design"
    return export_design(run_dir, chosen[0], out, max_static_poses=10**6)


def _study(run_dir):
    return study_from_tables(FinishedRun(run_dir).study_tables)


def _u(t):
    return np.stack([np.cos(t), np.sin(t)], axis=-1)


def test_every_file_is_written_and_reads_back(exported):
    assert set(exported.files) == {"json", "csv", "svg", "dxf", *EXTRA}
    for path in exported.files.values():
        assert path.is_file()
        assert path.stat().st_size > 0
    sheet = json.loads(exported.files["json"].read_text("utf-8"))
    assert sheet == exported.sheet
    assert not list(exported.files["json"].parent.glob(".*.tmp"))  # atomic writes left nothing


def test_the_sheet_states_the_design_in_the_study_unit(run_dir, chosen, exported):
    sheet = exported.sheet
    study = _study(run_dir)
    table = design_space(study).table(chosen[0])
    assert sheet["unit"] == "in"
    assert sheet["design_id"] == chosen[0]
    assert sheet["mechanism"] == table
    dims = {d["key"]: d for d in sheet["dimensions"]}
    assert dims["h1"]["value"] == table["h1"]
    assert dims["h1"]["unit"] == "in"
    assert dims["beta"]["unit"] == "deg"
    assert dims["beta"]["value"] == pytest.approx(60.0)
    bases = {b["name"]: (b["x"], b["y"]) for b in sheet["base_joints"]}
    for name in "PQR":
        assert bases[name] == pytest.approx(tuple(table[f"base_{name.lower()}"]))


def test_the_plate_joints_follow_the_plate_construction(exported):
    """A, B, C in the plate frame (H at 0, phi 0): |AB| = h2, |AC| = h1, angle BAC = beta,
    |AH| = e and angle(AB, AH) = alpha (method.md §1, Harris 2010 Fig. 3-1)."""
    s = exported.sheet
    m = s["mechanism"]
    j = {r["name"]: np.array([r["x"], r["y"]]) for r in s["plate_joints"]}
    ab, ac, ah = j["B"] - j["A"], j["C"] - j["A"], -j["A"]
    assert np.hypot(*ab) == pytest.approx(m["h2"], abs=1e-9)
    assert np.hypot(*ac) == pytest.approx(m["h1"], abs=1e-9)
    assert np.hypot(*ah) == pytest.approx(m["e"], abs=1e-9)
    ang = math.degrees(math.atan2(ab[0] * ac[1] - ab[1] * ac[0], ab @ ac))
    assert ang == pytest.approx(m["beta"], abs=1e-7)
    ang = math.degrees(math.atan2(ab[0] * ah[1] - ab[1] * ah[0], ab @ ah))
    assert ang == pytest.approx(m["alpha"], abs=1e-7)
    assert math.degrees(math.atan2(ab[1], ab[0])) == pytest.approx(0.0, abs=1e-9)  # phi = 0


def _workspace_poses(run_dir, design_id, smart, r):
    """An independent pick of the ranked workspace: the final map's workspace whose area is the
    ranked final area; its cells at every orientation."""
    study = _study(run_dir)
    ev = evaluate(design_space(study).mechanism(design_id), study.workspace,
                  step=study.workspace.final_h_step)
    j = int(np.flatnonzero(ev.workspaces.area == smart["final_area"][r])[0])
    iy, ix = np.nonzero(ev.labels == ev.workspaces.label[j])
    x, y = ev.map.xs[ix], ev.map.ys[iy]
    phi = ev.map.phis
    return (np.repeat(x, len(phi)), np.repeat(y, len(phi)), np.tile(phi, len(x))), ev, j


def test_the_leg_ranges_are_those_used_over_the_chosen_workspace(run_dir, chosen, smart,
                                                                  exported):
    design_id, r = chosen
    s = exported.sheet
    (x, y, phi), _ev, _j = _workspace_poses(run_dir, design_id, smart, r)
    assert s["workspace"]["characteristics"]["area"]["value"] == smart["final_area"][r]
    assert s["workspace"]["characteristics"]["area"]["unit"] == "in²"
    assert s["workspace"]["poses"] == len(x)
    m = s["mechanism"]
    beta, alpha = math.radians(m["beta"]), math.radians(m["alpha"])
    h = np.stack([x, y], axis=-1)
    a = h - m["e"] * _u(phi + alpha)
    joints = [a, a + m["h2"] * _u(phi), a + m["h1"] * _u(phi + beta)]
    for leg, base, joint in zip(s["actuators"], ("base_p", "base_q", "base_r"), joints,
                                strict=True):
        d = np.hypot(*(joint - np.array(m[base])).T)
        assert leg["used_min"] == pytest.approx(d.min(), abs=1e-12)
        assert leg["used_max"] == pytest.approx(d.max(), abs=1e-12)
        assert leg["limit_min"] == m["d_min"]
        assert leg["limit_max"] == m["d_max"]
        assert m["d_min"] <= leg["used_min"] <= leg["used_max"] <= m["d_max"]
        assert leg["unit"] == "in"


def test_the_peak_efforts_are_the_largest_over_the_workspace(run_dir, chosen, smart, exported):
    from samm.mechanisms.rpr3 import jacobian

    design_id, r = chosen
    (x, y, phi), _ev, _ = _workspace_poses(run_dir, design_id, smart, r)
    mech = design_space(_study(run_dir)).mechanism(design_id)
    m = np.linalg.inv(jacobian(mech, np.stack([x, y, phi], axis=-1))).transpose(0, 2, 1)
    force = np.linalg.norm(m[:, :, :2], axis=2).max(axis=0)
    moment = np.abs(m[:, :, 2]).max(axis=0)
    st = exported.sheet["statics"]
    assert st["poses"] == st["workspace_poses"] == len(x)
    got = [e["value"] for e in st["effort_per_unit_force"]]
    assert got == pytest.approx(force, rel=1e-9)
    assert [e["value"] for e in st["effort_per_unit_moment"]] == pytest.approx(moment, rel=1e-9)
    assert st["effort_per_unit_force"][0]["unit"] == "N/N"
    assert st["guaranteed_force"]["value"] == pytest.approx(20.0 / force.max(), rel=1e-9)
    peak = [e["value"] for e in st["peak_effort_for_guaranteed_force"]]
    assert max(peak) == pytest.approx(20.0)  # the limiting actuator is at its limit


def test_a_capped_statics_visits_the_boundary_first(run_dir, chosen, exported):
    sheet, _, _ = design_sheet(run_dir, chosen[0], max_static_poses=50)
    st = sheet["statics"]
    assert st["poses"] == 50
    assert st["workspace_poses"] > 50
    assert "50 of the workspace's" in st["poses_note"]
    full = exported.sheet["statics"]["effort_per_unit_force"]
    for capped, every in zip(st["effort_per_unit_force"], full, strict=True):
        assert capped["value"] <= every["value"] * (1 + 1e-12)


def test_the_csv_holds_the_sheet(exported):
    rows = list(csv.DictReader(exported.files["csv"].read_text("utf-8").splitlines()))
    got = {(r["section"], r["name"]): r for r in rows}
    s = exported.sheet
    # the CSV is for reading: 12 significant digits (the JSON holds the exact floats)
    close = {"rel": 1e-11, "abs": 1e-12}
    assert float(got[("dimension", "h1")]["value"]) == pytest.approx(s["mechanism"]["h1"],
                                                                     **close)
    assert got[("dimension", "h1")]["unit"] == "in"
    assert float(got[("dimension", "base_q.x")]["value"]) == pytest.approx(
        s["mechanism"]["base_q"][0], **close)
    assert float(got[("plate_joint", "C.y")]["value"]) == pytest.approx(
        s["plate_joints"][2]["y"], **close)
    d1 = s["actuators"][0]
    assert float(got[("actuator", "d1.used_max")]["value"]) == pytest.approx(d1["used_max"],
                                                                             **close)
    for r in rows:  # no float noise: at most 12 significant digits, never -0
        v = r["value"]
        if v.replace(".", "", 1).replace("-", "", 1).isdigit():
            assert len(v.replace(".", "").replace("-", "").lstrip("0")) <= 12, v
            assert v != "-0"
    assert got[("statics", "guaranteed_force")]["unit"] == "N"


def _expected_distances(sheet):
    b = {r["name"]: np.array([r["x"], r["y"]]) for r in sheet["base_joints"]}
    p = {r["name"]: np.array([r["x"], r["y"]]) for r in sheet["plate_joints"]}
    m = sheet["mechanism"]
    return {"PQ": np.hypot(*(b["Q"] - b["P"])), "QR": np.hypot(*(b["R"] - b["Q"])),
            "RP": np.hypot(*(b["P"] - b["R"])), "AB": m["h2"], "CA": m["h1"],
            "BC": np.hypot(*(p["C"] - p["B"])), "AH": m["e"]}


def test_the_svg_dimensions_the_base_and_the_plate(exported):
    root = ET.fromstring(exported.files["svg"].read_bytes())
    assert root.tag == f"{SVG}svg"
    assert root.get("data-unit") == "in"
    dims = {g.get("data-label"): g for g in root.iter(f"{SVG}g")
            if g.get("class") == "dimension"}
    expected = _expected_distances(exported.sheet)
    assert set(dims) == set(expected)
    for label, value in expected.items():
        g = dims[label]
        assert float(g.get("data-value")) == pytest.approx(value, abs=1e-9), label
        text = "".join(g.find(f"{SVG}text").itertext())  # the unit is the title block's
        assert text == f"{label} = {format_number(value, 3)}"
    joints = {(g.get("data-view"), g.get("data-name")): (float(g.get("data-x")),
                                                          float(g.get("data-y")))
              for g in root.iter(f"{SVG}g") if g.get("class") == "joint"}
    assert joints["0", "Q"] == tuple(exported.sheet["mechanism"]["base_q"])  # the base view
    assert joints["1", "H"] == (0.0, 0.0)  # the plate view, in the plate frame
    ref = exported.sheet["reference_pose"]  # the device view, H at the reference pose
    assert joints["2", "H"] == pytest.approx((ref["x"], ref["y"]), abs=1e-12)


def test_the_dxf_reads_back_with_its_dimensions(exported):
    doc = ezdxf.readfile(exported.files["dxf"])
    assert doc.header["$INSUNITS"] == 1  # inches
    dims = sorted(d.get_measurement() for d in doc.modelspace().query("DIMENSION"))
    assert dims == pytest.approx(sorted(_expected_distances(exported.sheet).values()),
                                 abs=1e-9)
    for d in doc.modelspace().query("DIMENSION"):  # the text shown is the length in inches
        text = next(e.plain_text() for e in doc.blocks.get(d.dxf.geometry)
                    if e.dxftype() == "MTEXT")
        assert text.split(" = ")[1] == format_number(d.get_measurement(), 3)
    layers = {e.dxf.layer for e in doc.modelspace()}
    assert {"OUTLINE", "JOINTS", "LINKS", "DIMENSIONS", "TEXT", "FRAME"} <= layers
    # base triangle and plate, and the plate again in the device view
    assert len(doc.modelspace().query("LWPOLYLINE[layer=='OUTLINE']")) == 3
    assert len(doc.modelspace().query("LINE[layer=='LINKS']")) == 3  # the legs
    # P, Q, R, A, B, C and H; P, Q, R and H in the device view
    assert len(doc.modelspace().query("CIRCLE")) == 11


def test_the_dxf_takes_the_study_unit(exported, tmp_path):
    sheet = {**exported.sheet, "unit": "mm"}
    views = drawing_views(sheet, None, None)
    path = write_dxf(tmp_path / "mm.dxf", sheet, views)
    assert ezdxf.readfile(path).header["$INSUNITS"] == 4


def test_an_existing_directory_is_not_overwritten_without_force(run_dir, chosen, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "mine.txt").write_text("keep")
    with pytest.raises(FileExistsError, match="--force"):
        export_design(run_dir, chosen[0], out, dxf=False)
    assert sorted(p.name for p in out.iterdir()) == ["mine.txt"]
    result = export_design(run_dir, chosen[0], out, dxf=False, force=True, max_static_poses=10)
    assert set(result.files) == {"json", "csv", "svg", *EXTRA}
    assert (out / "mine.txt").read_text() == "keep"


def test_an_unknown_design_is_refused(run_dir, tmp_path):
    n = len(design_space(_study(run_dir)))
    for bad in (-1, n, True):
        with pytest.raises(ExportError, match="not a design of this run"):
            export_design(run_dir, bad, tmp_path / "x", dxf=False)
    assert not (tmp_path / "x").exists()


def test_a_missing_ezdxf_names_the_extra(run_dir, chosen, tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ezdxf", None)  # import ezdxf now raises ImportError
    with pytest.raises(ExportError, match=r"samm\[cad\]"):
        export_design(run_dir, chosen[0], tmp_path / "x")
    assert main(["export", str(run_dir), "--design", str(chosen[0]), "--out",
                 str(tmp_path / "x")]) == 2
    assert "pip install 'samm[cad]'" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_cli_export(run_dir, chosen, tmp_path, capsys):
    out = tmp_path / "cli"
    args = ["export", str(run_dir), "--design", str(chosen[0]), "--out", str(out)]
    assert main([*args, "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["design_id"] == chosen[0]
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [*(f"design-{chosen[0]}.{k}" for k in ("json", "csv", "svg", "dxf")),
         *(f"design-{chosen[0]}{end}" for end in EXTRA.values())])
    assert main(args) == 2
    assert "already holds files" in capsys.readouterr().err
    assert main([*args, "--force", "--no-dxf"]) == 0
    assert "d1 used" in capsys.readouterr().out
    assert main(["export", str(tmp_path / "nope"), "--design", "0"]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["export", str(run_dir), "--design", "999999", "--out", str(tmp_path / "y")]) == 2
    assert "not a design of this run" in capsys.readouterr().err
    assert main(["export", str(run_dir)]) == 2  # --design is required


def test_serial2r_sheet_and_drawing(tmp_path):
    """A mechanism without a plate: revolute ranges (degrees) checked against the arm's
    closed-form inverse kinematics, the links dimensioned at the reference pose."""
    run = tmp_path / "run"
    run_study(load_study(preset="serial2r-demo", overrides=["workspace.h_step=0.1",
                                                            "workspace.final_h_step=0.1"]),
              run, progress=False)
    result = export_design(run, 4, tmp_path / "out")
    s = result.sheet
    assert [a["unit"] for a in s["actuators"]] == ["deg", "deg"]
    assert s["plate_joints"] == []
    assert s["statics"]["effort_per_unit_force"][0]["unit"] == "N·in/N"
    study = _study(run)
    mech = design_space(study).mechanism(4)
    ev = evaluate(mech, study.workspace, step=study.workspace.final_h_step)
    j = s["workspace"]["index"]
    iy, ix = np.nonzero(ev.labels == j + 1)
    x, y = ev.map.xs[ix], ev.map.ys[iy]
    a1, a2 = s["mechanism"]["a1"], s["mechanism"]["a2"]
    c2 = (x**2 + y**2 - a1**2 - a2**2) / (2 * a1 * a2)
    t2 = np.arccos(np.clip(c2, -1, 1)) * (1 if s["mechanism"]["elbow"] == "up" else -1)
    span2 = math.degrees(t2.max() - t2.min())
    got = s["actuators"][1]
    assert got["used_span"] == pytest.approx(span2, abs=1e-9)
    root = ET.fromstring(result.files["svg"].read_bytes())
    values = sorted(float(g.get("data-value")) for g in root.iter(f"{SVG}g")
                    if g.get("class") == "dimension")
    assert values == pytest.approx(sorted([a1, a2]), abs=1e-9)
    dims = sorted(d.get_measurement() for d in ezdxf.readfile(result.files["dxf"]).modelspace()
                  .query("DIMENSION"))
    assert dims == pytest.approx(sorted([a1, a2]), abs=1e-9)


def test_the_explorer_sends_the_export_as_a_zip(run_dir, chosen, exported):
    import io
    import warnings
    import zipfile

    pytest.importorskip("fastapi")
    with warnings.catch_warnings():  # starlette 1.x asks for httpx2 over httpx; either works
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient

    from samm.explorer.server import create_app

    client = TestClient(create_app(run_dir))
    r = client.get(f"/api/design/{chosen[0]}/export.zip")
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "application/zip"
    assert r.headers["content-disposition"] == (
        f'attachment; filename="harris2010-design-{chosen[0]}-export.zip"')
    z = zipfile.ZipFile(io.BytesIO(r.content))
    stem = f"design-{chosen[0]}"
    assert sorted(z.namelist()) == sorted([*(f"{stem}.{k}" for k in ("csv", "dxf", "json", "svg")),
                                           *(f"{stem}{end}" for end in EXTRA.values()),
                                           *([f"{stem}.pdf"] if importlib.util.find_spec(
                                               "matplotlib") else []),
                                           "samm_design.c", "samm_design.h"])
    sheet = json.loads(z.read(f"{stem}.json"))
    assert sheet["actuators"] == exported.sheet["actuators"]
    assert sheet["base_joints"] == exported.sheet["base_joints"]
    assert z.read(f"{stem}.svg") == exported.files["svg"].read_bytes()
    assert client.get("/api/design/999999/export.zip").status_code == 404
    assert client.get("/api/design/x/export.zip").status_code == 422


def test_the_explorer_study_file_carries_a_tuned_selection(run_dir, chosen):
    import tomllib
    import urllib.parse
    import warnings

    pytest.importorskip("fastapi")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient

    from samm.explorer.server import create_app

    client = TestClient(create_app(run_dir))
    plain = tomllib.loads(client.get(f"/api/design/{chosen[0]}/study.toml").text)
    assert plain["selection"]["thresholds"]["area"]["min"] == 4.0  # the run's own
    tuned = urllib.parse.quote(json.dumps({"thresholds": {"area": {"min": 9.5}},
                                           "method": "farthest_point", "k": 3}))
    r = client.get(f"/api/design/{chosen[0]}/study.toml?selection={tuned}")
    assert r.status_code == 200, r.text
    study = tomllib.loads(r.text)
    assert study["selection"]["thresholds"]["area"]["min"] == 9.5
    assert study["selection"]["method"] == "farthest_point"
    assert study["selection"]["k"] == 3
    study_from_tables(study)  # it reads back as a study
    bad = urllib.parse.quote(json.dumps({"thresholds": {"nonsense": {"min": 1}}}))
    r = client.get(f"/api/design/{chosen[0]}/study.toml?selection={bad}")
    assert r.status_code == 422
    assert "nonsense" in r.json()["error"]
    assert client.get(f"/api/design/{chosen[0]}/study.toml?selection=%7B").status_code == 400
