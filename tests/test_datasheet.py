"""The device datasheet (``samm datasheet``, the export's datasheet files, the report's section).

Every figure is checked against an independent computation over the chosen workspace: the area
and the disc against the workspace's own characteristics (evaluate), the largest rectangle
against a brute force over every block of cells, the isotropic force against
``statics.isotropic_force`` at every pose (and against the compiled force layer's summary), the
position and force resolution and the apparent mass against ``samm.mechanisms.haptics`` at every
pose and at the extreme poses the datasheet names.
"""

from __future__ import annotations

import dataclasses
import json
import math
from html.parser import HTMLParser

import numpy as np
import pytest

from samm.analysis.evaluation import evaluate
from samm.cli import main
from samm.exports import design_context, design_datasheet, export_design
from samm.exports.datasheet import datasheet_text, largest_rectangle
from samm.io.jsonio import dumps
from samm.io.run import FinishedRun
from samm.mechanisms import haptics as hp
from samm.mechanisms import statics
from samm.report import write_report
from samm.runs import run_study
from samm.study import actuator_bounds, load_study, study_from_tables

HAPLY = ["workspace.h_step=0.01", "workspace.final_h_step=0.01"]
HARRIS = ["workspace.h_step=0.8", "workspace.final_h_step=0.4", "design.q_step=4.4",
          "design.r_step=4.4", "selection.thresholds={area={min=4.0}}", "actuators.limit=20",
          "actuators.encoder_cpr=500", "actuators.rotor_inertia=0.01",
          "links.mass_per_length=0.002", "links.handle_mass=0.05"]


@pytest.fixture(scope="module")
def haply(tmp_path_factory):
    """A coarse run of the haply-2diy preset (the Haply 2DIY Gen 3) and its base design's id."""
    out = tmp_path_factory.mktemp("haply") / "run"
    study = load_study(preset="haply-2diy", overrides=HAPLY)
    run_study(study, out, progress=False)
    from samm.designs import design_space

    space = design_space(study)
    base = study.mechanism.to_table()
    ids = [i for i in range(len(space))
           if all(math.isclose(space.mechanism(i).to_table()[k], base[k]) for k in
                  ("d", "l1", "l2", "L1", "L2"))]
    assert len(ids) == 1
    return out, ids[0]


@pytest.fixture(scope="module")
def harris(tmp_path_factory):
    """A small harris2010 run (3-RPR: an orientation range) with encoders and masses but no
    torque constant: its force resolution is not available."""
    out = tmp_path_factory.mktemp("harris") / "run"
    run_study(load_study(overrides=HARRIS), out, progress=False)
    smart = FinishedRun(out).table("smart")
    ok = np.flatnonzero(np.isfinite(np.asarray(smart["final_area"], dtype=float)))
    return out, int(smart["design_id"][ok[0]])


def _poses(ctx):
    """Every pose of the chosen workspace, (n_locations, n_phi, pose size): picked here by the
    ranked final area (a kept design) or as the largest (another), its cells by its label."""
    ev, mech = ctx.ev, ctx.mech
    ws = ev.workspaces
    if ctx.smart_row is None:
        j = int(np.argmax(ws.area_points))
    else:
        j = int(np.flatnonzero(ws.area_points == ctx.smart_row["final_area_points"])[0])
    iy, ix = np.nonzero(ev.labels == ws.label[j])
    xy = np.stack([ev.map.xs[ix], ev.map.ys[iy]], axis=-1)
    if not mech.has_orientation:
        return xy[:, None, :]
    phis = ev.map.phis
    out = np.empty((len(xy), len(phis), 3))
    out[:, :, :2] = xy[:, None, :]
    out[:, :, 2] = phis[None, :]
    return out


def _pose_array(mech, at):
    return np.array([math.radians(at[c.name]) if c.dimension == "angle" else at[c.name]
                     for c in mech.pose])


def _inputs(study):
    act, links = study.actuators, study.links
    r = act.ratios()
    return act, links, r


def _check_figures(ds, ctx):
    """Every figure of ``ds`` against per-pose brute force with the library's functions."""
    study, mech = ctx.study, ctx.mech
    poses = _poses(ctx)
    flat = poses.reshape(-1, poses.shape[-1])
    assert ds["evaluated"]["poses"] == len(flat)
    limit = actuator_bounds(study)
    iso = np.array([[statics.isotropic_force(mech, p, limit) for p in loc] for loc in poses])
    f = ds["force"]
    assert f["isotropic_min"]["value"] == pytest.approx(iso.min(), rel=1e-12)
    assert f["isotropic_mean"]["value"] == pytest.approx(iso.min(axis=1).mean(), rel=1e-12)
    at = _pose_array(mech, f["isotropic_min"]["at"])
    assert statics.isotropic_force(mech, at, limit) == pytest.approx(iso.min(), rel=1e-12)
    if len(mech.wrench) >= 3:
        tor = np.array([[statics.isotropic_torque(mech, p, limit) for p in loc]
                        for loc in poses])
        assert f["isotropic_torque_min"]["value"] == pytest.approx(tor.min(), rel=1e-12)
        assert f["isotropic_torque_mean"]["value"] == pytest.approx(tor.min(axis=1).mean(),
                                                                    rel=1e-12)
    else:
        assert "isotropic_torque_min" not in f
    act, links, r = _inputs(study)
    if ds["position_resolution"]["available"]:
        steps = hp.count_steps(mech, act.per_actuator("encoder_cpr"), r)
        res = np.array([[hp.position_resolution(mech, p, steps) for p in loc] for loc in poses])
        p = ds["position_resolution"]
        assert p["worst"]["value"] == pytest.approx(res.max(), rel=1e-12)
        assert p["mean"]["value"] == pytest.approx(res.max(axis=1).mean(), rel=1e-12)
        assert hp.position_resolution(mech, _pose_array(mech, p["worst"]["at"]), steps) == \
            pytest.approx(res.max(), rel=1e-12)
    if ds["force_resolution"]["available"]:
        steps = hp.force_steps(mech, act.per_actuator("torque_constant"),
                               act.per_actuator("current_step"), r)
        res = np.array([[hp.force_resolution(mech, p, steps) for p in loc] for loc in poses])
        fr = ds["force_resolution"]
        assert fr["worst"]["value"] == pytest.approx(res.max(), rel=1e-9)
        assert fr["mean"]["value"] == pytest.approx(res.max(axis=1).mean(), rel=1e-9)
        assert hp.force_resolution(mech, _pose_array(mech, fr["worst"]["at"]), steps) == \
            pytest.approx(res.max(), rel=1e-9)
    m = ds["apparent_mass"]
    if m["available"]:
        rotor = act.per_actuator("rotor_inertia")

        def figures(p):
            return hp.apparent_mass(hp.apparent_mass_matrix(
                mech, p, mass_per_length=links.mass_per_length, handle_mass=links.handle_mass,
                rotor_inertia=rotor, transmission=r))

        every = [figures(p) for p in flat]
        lo, hi = min(e["min"] for e in every), max(e["max"] for e in every)
        ratio = max(e["ratio"] for e in every)
        assert m["min"]["value"] == pytest.approx(lo, rel=1e-9)
        assert m["max"]["value"] == pytest.approx(hi, rel=1e-9)
        assert m["ratio_worst"]["value"] == pytest.approx(ratio, rel=1e-9)
        assert figures(_pose_array(mech, m["min"]["at"]))["min"] == pytest.approx(lo, rel=1e-9)
        assert figures(_pose_array(mech, m["max"]["at"]))["max"] == pytest.approx(hi, rel=1e-9)
        if mech.has_orientation:
            rot = [e["rotational"] for e in every]
            assert m["rotational_max"]["value"] == pytest.approx(max(rot), rel=1e-9)
            assert m["rotational_min"]["value"] == pytest.approx(min(rot), rel=1e-9)


# ----------------------------------------------------------------------------------------------
def test_largest_rectangle_is_the_brute_force_largest_block(rng):
    for _ in range(40):
        mask = rng.random((int(rng.integers(1, 7)), int(rng.integers(1, 8)))) < 0.7
        best = 0
        ny, nx = mask.shape
        for y0 in range(ny):
            for y1 in range(y0 + 1, ny + 1):
                for x0 in range(nx):
                    for x1 in range(x0 + 1, nx + 1):
                        if mask[y0:y1, x0:x1].all():
                            best = max(best, (y1 - y0) * (x1 - x0))
        iy, ix, rows, cols = largest_rectangle(mask)
        assert rows * cols == best
        assert mask[iy:iy + rows, ix:ix + cols].all()
    assert largest_rectangle(np.zeros((3, 3), dtype=bool)) == (0, 0, 0, 0)


def test_workspace_figures_are_the_workspaces_own(haply):
    run, design = haply
    ds = design_datasheet(run, design)
    study = study_from_tables(FinishedRun(run).study_tables)
    from samm.designs import design_space

    mech = design_space(study).mechanism(design)
    ev = evaluate(mech, study.workspace, step=study.workspace.final_h_step)
    w = ds["workspace"]
    j = w["index"]
    ws = ev.workspaces
    step = study.workspace.final_h_step
    assert w["area"] == {"value": pytest.approx(float(ws.area[j]), rel=1e-12), "unit": "m²"}
    assert w["area"]["value"] == pytest.approx(ws.area_points[j] * step * step, rel=1e-12)
    assert w["locations"] == ws.area_points[j]
    assert w["inscribed_disc"]["radius"] == pytest.approx(float(ws.inscribed_radius[j]))
    assert w["inscribed_disc"]["diameter"] == pytest.approx(2 * float(ws.inscribed_radius[j]))
    assert w["orientation_range"] is None  # a pantograph: no orientation
    # the rectangle: the largest all-member block of cells, by brute force over the blocks
    mask = ev.labels == ws.label[j]
    c = np.pad(np.cumsum(np.cumsum(mask, 0), 1), ((1, 0), (1, 0)))
    ny, nx = mask.shape
    best = 0
    for y0 in range(ny):
        for y1 in range(y0 + 1, ny + 1):
            x0, x1 = np.meshgrid(np.arange(nx), np.arange(nx + 1), indexing="ij")
            full = c[y1, x1] - c[y0, x1] - c[y1, x0] + c[y0, x0] == (y1 - y0) * (x1 - x0)
            widths = np.where(full & (x1 > x0), x1 - x0, 0)
            best = max(best, int(widths.max()) * (y1 - y0))
    rect = w["inscribed_rectangle"]
    assert rect["width"] * rect["height"] == pytest.approx(best * step * step, rel=1e-9)
    # it lies in the workspace: its cells' centres are member points
    xs = np.arange(rect["x_min"] + step / 2, rect["x_min"] + rect["width"], step)
    ys = np.arange(rect["y_min"] + step / 2, rect["y_min"] + rect["height"], step)
    ix = np.rint((xs - ev.map.xs[0]) / step).astype(int)
    iy = np.rint((ys - ev.map.ys[0]) / step).astype(int)
    assert mask[np.ix_(iy, ix)].all()


def test_haply_figures_match_the_per_pose_functions(haply):
    run, design = haply
    ctx = design_context(run, design)
    ds = design_datasheet(run, design, context=ctx)
    assert all(ds[k]["available"] for k in
               ("force", "position_resolution", "apparent_mass", "force_resolution"))
    _check_figures(ds, ctx)
    # the compiled force layer's summary of the same workspace
    ch = ctx.ev.layer_characteristics
    assert ds["force"]["isotropic_min"]["value"] == pytest.approx(
        float(ch["force_min"][ctx.j]), rel=1e-9)
    assert ds["force"]["isotropic_mean"]["value"] == pytest.approx(
        float(ch["force_mean"][ctx.j]), rel=1e-9)


def test_harris_figures_over_the_orientation_range(harris):
    run, design = harris
    ctx = design_context(run, design)
    ds = design_datasheet(run, design, context=ctx, max_poses=10**6)
    smart = FinishedRun(run).table("smart")
    row = int(np.flatnonzero(smart["design_id"] == design)[0])
    assert ds["workspace"]["locations"] == smart["final_area_points"][row]
    assert ds["workspace"]["area"]["value"] == pytest.approx(smart["final_area"][row])
    # this design's ranked workspace is not the one labelled 1: the label is looked up
    assert ctx.ev.workspaces.label[ctx.j] != ctx.j + 1
    o = ds["workspace"]["orientation_range"]
    phis = ctx.ev.map.phis
    assert (o["min"], o["max"], o["samples"]) == pytest.approx(
        (math.degrees(phis[0]), math.degrees(phis[-1]), len(phis)))
    assert ds["force_resolution"] == {"available": False, "missing": [
        "actuators.torque_constant", "actuators.current_step"]}
    _check_figures(ds, ctx)
    text = datasheet_text(ds)
    for needle in ("in²", " in (at", "N·in", "kg·in²", "counts/in", "kg/in", " N (at",
                   "force resolution: not available (the study gives no"
                   " actuators.torque_constant, actuators.current_step)"):
        assert needle in text, needle


def test_a_capped_datasheet_takes_whole_locations_boundary_first(harris):
    run, design = harris
    ctx = design_context(run, design)
    n_phi = len(ctx.ev.map.phis)
    ds = design_datasheet(run, design, context=ctx, max_poses=3 * n_phi + 5)
    e = ds["evaluated"]
    assert (e["locations"], e["poses"]) == (3, 3 * n_phi)
    assert "boundary location first" in e["note"]
    full = design_datasheet(run, design, context=ctx, max_poses=10**6)
    # the capped set is a subset: its least force is at least the whole workspace's
    assert ds["force"]["isotropic_min"]["value"] >= full["force"]["isotropic_min"]["value"]
    with pytest.raises(ValueError, match="max_poses"):
        design_datasheet(run, design, context=ctx, max_poses=0)


def test_missing_inputs_are_named_not_zero(harris):
    run, design = harris
    ctx = design_context(run, design)
    tables = dict(FinishedRun(run).study_tables)
    tables.pop("actuators")
    tables.pop("links")
    tables["workspace"] = {k: v for k, v in tables["workspace"].items()
                           if k != "actuator_limit"}
    bare = dataclasses.replace(ctx, study=study_from_tables(tables))
    ds = design_datasheet(run, design, context=bare)
    assert ds["force"] == {"available": False, "missing": ["actuators.limit"]}
    assert ds["position_resolution"] == {"available": False,
                                         "missing": ["actuators.encoder_cpr"]}
    assert ds["apparent_mass"] == {"available": False,
                                   "missing": ["actuators.rotor_inertia", "links"]}
    assert ds["force_resolution"]["missing"] == ["actuators.torque_constant",
                                                 "actuators.current_step"]
    assert ds["assumptions"]["links"] is None
    assert ds["assumptions"]["actuators"][0]["encoder_cpr"] is None
    text = datasheet_text(ds)
    assert "position resolution: not available (the study gives no actuators.encoder_cpr)" \
        in text
    assert "isotropic peak force: not available (the study gives no actuators.limit)" in text
    assert "links: not given" in text


def test_cli_json_matches_the_api_and_errors_are_one_line(haply, capsys, tmp_path):
    run, design = haply
    assert main(["datasheet", str(run), "--design", str(design), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)  # strict JSON: no NaN, no Infinity
    assert payload == json.loads(dumps(design_datasheet(run, design)))
    assert main(["datasheet", str(run), "--design", "999"]) == 2
    assert "not a design of this run" in capsys.readouterr().err
    assert main(["datasheet", str(tmp_path / "nope"), "--design", "0"]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["datasheet", str(run), "--design", "0", "--max-poses", "0"]) == 2
    assert "--max-poses 0" in capsys.readouterr().err


def test_done_when_the_haply_gen3_datasheet_prints_its_figures(haply, capsys):
    """Issue 28: ``samm datasheet`` on the Haply Gen 3 design prints its workspace, force,
    resolution and apparent-mass figures with the assumptions."""
    run, design = haply
    assert main(["datasheet", str(run), "--design", str(design)]) == 0
    out = capsys.readouterr().out
    ds = design_datasheet(run, design)
    assert "d = 0.038, l = (0.07, 0.07), L = (0.09, 0.09) m" in out
    w, f = ds["workspace"], ds["force"]
    expected = [
        f"usable area: {w['area']['value']:.4g} m²",
        f"largest inscribed rectangle: {w['inscribed_rectangle']['width']:.4g} ×"
        f" {w['inscribed_rectangle']['height']:.4g} m",
        f"largest inscribed disc: diameter {w['inscribed_disc']['diameter']:.4g} m",
        f"isotropic peak force, least over the workspace: {f['isotropic_min']['value']:.4g} N",
        f"isotropic peak force, mean: {f['isotropic_mean']['value']:.4g} N",
        f"position resolution: worst {ds['position_resolution']['worst']['value']:.4g} m",
        f"apparent mass: {ds['apparent_mass']['min']['value']:.4g} kg to"
        f" {ds['apparent_mass']['max']['value']:.4g} kg",
        f"force resolution: worst {ds['force_resolution']['worst']['value']:.4g} N",
        "q1: ", "q2: ",
        "actuator limits: from actuators.limit",
        "limit -0.1 to 0.1 N·m, encoder_cpr 4880 counts/rev, rotor_inertia 1e-05 kg·m²,"
        " torque_constant 0.03 N·m/A, current_step 0.001 A",
        "links: mass_per_length 0.1 kg/m, handle_mass 0.02 kg",
        "lengths in m, angles in degrees, masses in kg, forces in N",
    ]
    for needle in expected:
        assert needle in out, needle
    # the figures are a haptic device's, not placeholders
    assert 0 < ds["position_resolution"]["worst"]["value"] < 1e-3   # below a millimetre
    assert 0 < ds["apparent_mass"]["min"]["value"] <= ds["apparent_mass"]["max"]["value"]


def test_the_export_writes_the_datasheet(haply, tmp_path):
    run, design = haply
    result = export_design(run, design, tmp_path / "out", dxf=False)
    stem = f"design-{design}"
    assert result.files["datasheet_json"].name == f"{stem}-datasheet.json"
    assert result.files["datasheet_md"].name == f"{stem}-datasheet.md"
    written = json.loads(result.files["datasheet_json"].read_text("utf-8"))
    assert written == json.loads(dumps(design_datasheet(run, design)))
    assert result.files["datasheet_md"].read_text("utf-8") == datasheet_text(written)
    # one workspace for the sheet and the datasheet
    assert written["motor_travel"] == result.sheet["actuators"]
    assert written["workspace"]["index"] == result.sheet["workspace"]["index"]


class _Sections(HTMLParser):
    """The datasheet section's ``<th>``/``<td>`` pairs, by ``<h3>`` caption."""

    def __init__(self):
        super().__init__()
        self.depth = 0
        self.tag = None
        self.caption = None
        self.key = None
        self.tables: dict[str, dict[str, str]] = {}

    def handle_starttag(self, tag, attrs):
        if tag == "section":
            self.depth = 1 if dict(attrs).get("id") == "datasheet" else 0
        self.tag = tag

    def handle_endtag(self, tag):
        if tag == "section":
            self.depth = 0
        self.tag = None

    def handle_data(self, data):
        if not self.depth:
            return
        if self.tag == "h3":
            self.caption = data
            self.tables[data] = {}
        elif self.tag == "th" and self.caption:
            self.key = data
        elif self.tag == "td" and self.key:
            self.tables[self.caption][self.key] = data
            self.key = None


def test_the_report_shows_the_top_designs_datasheet(haply):
    run, _ = haply
    page = write_report(run, figures=False).read_text("utf-8")
    assert '<section id="datasheet">' in page
    assert 'href="#datasheet"' in page
    parser = _Sections()
    parser.feed(page)
    smart = FinishedRun(run).table("smart")
    top = int(smart["design_id"][int(np.argmin(smart["rank"]))])
    ds = design_datasheet(run, top)
    t = parser.tables
    assert set(t) == {"Workspace", "Force", "Haptic figures", "Motor travel used", "Assumptions"}
    assert t["Workspace"]["usable area"].startswith(f"{ds['workspace']['area']['value']:.4g} m²")
    assert t["Force"]["isotropic peak force, mean"] == \
        f"{ds['force']['isotropic_mean']['value']:.4g} N"
    assert t["Haptic figures"]["position resolution"].startswith(
        f"worst {ds['position_resolution']['worst']['value']:.4g} m")
    assert "encoder_cpr 4880 counts/rev" in t["Assumptions"]["q1 (revolute)"]
