"""The parts of a design (samm.exports.parts): plates, links, legs, rails, and the parts list.

Each preset's top design is checked against independent numbers: the link and leg lengths
against the distances between the mechanism's own joints at the reference pose (its drawing,
from its inverse kinematics), the base plate's hole pattern against the base joints' pairwise
distances, the moving plate's against the plate's joints at that pose (a rigid body: the same
pairwise distances, and the same distances to the handle), the quantities against the
mechanism's structure, the hole diameter against ``--set build.joint_diameter``; the CSV files
are parsed and every number read back against the JSON.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from samm.cli import main
from samm.designs import design_space
from samm.designs.build import BuildSettings
from samm.exports import design_sheet, export_files
from samm.exports.parts import HOLES_COLUMNS, PARTS_COLUMNS, design_parts
from samm.io.run import FinishedRun
from samm.mechanisms.rpr3 import Rpr3
from samm.runs import run_study
from samm.study import load_study, study_from_tables

FAST = ["workspace.h_step=1.2", "workspace.final_h_step=0.6", "workspace.phi_step=5"]
PRESETS = {
    "rpr3": (None, ["workspace.h_step=0.8", "workspace.final_h_step=0.4", "design.q_step=4.4",
                    "design.r_step=8.8", "selection.thresholds={area={min=4.0}}",
                    "build.joint_diameter=0.375"], 0.375),
    "fivebar": ("haply-2diy", ["design.vary={d={start=0.0,stop=0.02,step=0.02}}"],
                0.01),  # the preset's own [build] joint_diameter
    "rrr3": ("rrr3-demo", ["design.vary={base_radius={start=6.0,stop=7.0,step=1.0}}", *FAST,
                           "build.joint_diameter=0.25"], 0.25),
    "prr3": ("prr3-demo", ["design.vary={l={start=5.0,stop=6.0,step=1.0}}", *FAST,
                           "build.joint_diameter=0.3"], 0.3),
    "serial2r": ("serial2r-demo", ["design.vary={a1={start=1.0,stop=2.0,step=1.0}}",
                                   "build.joint_diameter=0.125"], 0.125),
}
QUANTITIES = {  # part -> quantity, for each mechanism's structure
    "rpr3": {"base plate": 1, "moving plate": 1, "leg": 3},
    "fivebar": {"base plate": 1, "proximal link": 2, "distal link": 2},  # l1 = l2, L1 = L2
    "rrr3": {"base plate": 1, "moving plate": 1, "proximal link": 3, "distal link": 3},
    "prr3": {"base plate": 1, "moving plate": 1, "rail": 3, "slider": 3, "distal link": 3},
    "serial2r": {"base plate": 1, "link 1": 1, "link 2": 1},
}


@pytest.fixture(scope="module")
def make_case(tmp_path_factory):
    """kind -> its case (kind, run dir ``out``, study, the top design's sheet, mechanism,
    reference pose ``ref``, parts), each preset run once."""
    made = {}

    def make(kind):
        if kind not in made:
            preset, overrides, _ = PRESETS[kind]
            out = tmp_path_factory.mktemp(f"parts-{kind}") / "run"
            run_study(load_study(preset=preset, overrides=overrides), out, progress=False)
            run = FinishedRun(out)
            study = run.study(study_from_tables)
            smart = run.table("smart")
            design = int(smart["design_id"][int(np.argmin(smart["rank"]))])
            sheet, mech, ref = design_sheet(out, design, max_static_poses=10)
            made[kind] = SimpleNamespace(kind=kind, out=out, study=study, sheet=sheet,
                                         mech=mech, ref=ref,
                                         parts=design_parts(sheet, mech, study.build))
        return made[kind]

    return make


@pytest.fixture(scope="module", params=sorted(PRESETS))
def case(request, make_case):
    return make_case(request.param)


def _by_name(parts):
    return {p.name: p for p in parts}


def _pairwise(points):
    return [math.dist(a, b) for a, b in itertools.combinations(points, 2)]


def test_the_quantities_follow_the_structure(case):
    assert {p.name: p.quantity for p in case.parts} == QUANTITIES[case.kind]
    for p in case.parts:  # each copy of a link, leg, rail or slider names what it serves
        assert len(p.instances) == (0 if p.name.endswith("plate") else p.quantity)


def test_the_base_plate_reproduces_the_base_joints(case):
    """The hole coordinates are the base joints from the base frame's origin: their pairwise
    distances are the mechanism's (its drawing's bases), and each hole names its joint."""
    plate = _by_name(case.parts)["base plate"]
    bases = np.asarray(case.mech.drawing(case.ref).bases)
    assert "base frame's origin" in plate.datum
    names = [b["name"] for b in case.sheet["base_joints"]]
    at = {j: (h.x, h.y) for h in plate.holes for j in h.joints}  # a shared hole: each joint
    xy = [at[n] for n in names]
    np.testing.assert_allclose(sorted(_pairwise(xy)), sorted(_pairwise(bases)), atol=1e-9)
    np.testing.assert_allclose(xy, bases, atol=1e-9)


def test_the_links_measure_the_mechanism_at_its_reference_pose(case):
    """Each link's length between hole centres is the distance between its joints in the
    mechanism's own drawing at the reference pose (elbows from its inverse kinematics)."""
    d = case.mech.drawing(case.ref)
    seg = [math.dist(*np.asarray(s)) for s in d.links]
    p = _by_name(case.parts)
    if case.kind == "rpr3":
        leg = p["leg"]
        assert (leg.stroke_min, leg.stroke_max) == (case.mech.d_min, case.mech.d_max)
        assert leg.length is None
        assert all(case.mech.d_min - 1e-9 <= s <= case.mech.d_max + 1e-9 for s in seg)
    elif case.kind == "fivebar":
        assert p["proximal link"].length == pytest.approx(seg[0], abs=1e-12)
        assert p["proximal link"].length == pytest.approx(seg[2], abs=1e-12)
        assert p["distal link"].length == pytest.approx(seg[1], abs=1e-12)
        assert p["distal link"].length == pytest.approx(seg[3], abs=1e-12)
    elif case.kind == "rrr3":
        np.testing.assert_allclose(seg[:3], p["proximal link"].length, atol=1e-9)
        np.testing.assert_allclose(seg[3:], p["distal link"].length, atol=1e-9)
    elif case.kind == "prr3":
        rail = p["rail"]
        np.testing.assert_allclose(seg[:3], rail.length, atol=1e-9)  # the stroke's segment
        assert (rail.stroke_min, rail.stroke_max) == (case.mech.rho_min, case.mech.rho_max)
        np.testing.assert_allclose(seg[3:], p["distal link"].length, atol=1e-9)
        # the base plate's rail points: from A_i along the rail, at rho_min and rho_max
        pts = {h.name: np.array([h.x, h.y]) for h in p["base plate"].holes}
        for i, s in enumerate(d.links[:3]):
            np.testing.assert_allclose(pts[f"rail {i + 1} start"], s[0], atol=1e-9)
            np.testing.assert_allclose(pts[f"rail {i + 1} end"], s[1], atol=1e-9)
    elif case.kind == "serial2r":
        assert p["link 1"].length == pytest.approx(seg[0], abs=1e-12)
        assert p["link 2"].length == pytest.approx(seg[1], abs=1e-12)
        assert [h.kind for h in p["link 2"].holes] == ["hole", "handle"]
    for part in case.parts:  # a link's holes: its length apart along x from the first
        if part.length is not None and len(part.holes) == 2:
            (a, b) = part.holes
            assert (a.x, a.y, b.y) == (0.0, 0.0, 0.0)
            assert b.x == part.length


def test_the_moving_plate_is_the_plate_at_the_reference_pose(case):
    """A rigid body: the plate's holes have the pairwise distances, and the distances to the
    handle, of the plate joints where the mechanism puts them at the reference pose."""
    d = case.mech.drawing(case.ref)
    if not len(d.body):
        assert "moving plate" not in _by_name(case.parts)
        return
    plate = _by_name(case.parts)["moving plate"]
    holes = [h for h in plate.holes if h.kind == "hole"]
    (handle,) = [h for h in plate.holes if h.kind == "handle"]
    assert (handle.x, handle.y) == (0.0, 0.0)
    body = np.asarray(d.body)
    np.testing.assert_allclose(_pairwise([(h.x, h.y) for h in holes]), _pairwise(body),
                               atol=1e-9)
    np.testing.assert_allclose([math.hypot(h.x, h.y) for h in holes],
                               np.hypot(*(body - d.handle).T), atol=1e-9)


def test_the_hole_diameter_is_the_joint_diameter(case):
    given = PRESETS[case.kind][2]
    assert (case.study.build.joint_diameter if case.study.build else None) == given
    for p in case.parts:
        drilled = any(h.kind == "hole" for h in p.holes) or p.name in ("leg", "slider")
        if drilled:
            assert p.hole_diameter == given
            assert ("not given" in p.note) == (given is None)
        else:  # a rail, the 3-PRR's base plate of rails: no holes
            assert p.hole_diameter is None


def test_without_a_joint_diameter_the_holes_say_not_given(case):
    """A study without [build] (the thesis's): every drilled part says its hole diameter is not
    given, and none is invented."""
    from samm.exports import design_parts

    for p in design_parts(case.sheet, case.mech, None):
        assert p.hole_diameter is None
        drilled = any(h.kind == "hole" for h in p.holes) or p.name in ("leg", "slider")
        assert ("not given" in p.note) == drilled


def _csv(data: bytes):
    rows = list(csv.reader(io.StringIO(data.decode("utf-8"))))
    return rows[0], [dict(zip(rows[0], r, strict=True)) for r in rows[1:]]


def _number(cell: str):
    return None if cell == "" else float(cell)


def test_the_files_parse_and_round_trip(case):
    """The parts CSV and the holes CSV against the JSON: every numeric cell reads back as the
    JSON's number, every unit is the study's; no float noise, no -0."""
    _, files = export_files(case.out, case.sheet["design_id"], dxf=False, max_static_poses=10)
    stem = f"design-{case.sheet['design_id']}"
    assert {k: n for k, (n, _) in files.items() if k.startswith(("parts", "holes"))} == {
        "parts_csv": f"{stem}-parts.csv", "holes_csv": f"{stem}-holes.csv",
        "parts_json": f"{stem}-parts.json"}
    doc = json.loads(files["parts_json"][1], parse_constant=pytest.fail)
    assert doc["unit"] == case.study.unit
    assert doc["joint_diameter"] == PRESETS[case.kind][2]
    assert [p["name"] for p in doc["parts"]] == [p.name for p in case.parts]
    header, rows = _csv(files["parts_csv"][1])
    assert tuple(header) == PARTS_COLUMNS
    assert len(rows) == len(doc["parts"])
    for row, p in zip(rows, doc["parts"], strict=True):
        assert row["part"] == p["name"]
        assert int(row["quantity"]) == p["quantity"]
        assert row["unit"] == case.study.unit
        for col in ("length", "hole_diameter", "stroke_min", "stroke_max"):
            assert _number(row[col]) == p[col], col
    header, rows = _csv(files["holes_csv"][1])
    assert tuple(header) == HOLES_COLUMNS
    holes = [(p, h) for p in doc["parts"] for h in p["holes"]]
    assert len(rows) == len(holes)
    for row, (p, h) in zip(rows, holes, strict=True):
        assert (row["part"], row["hole"], row["kind"]) == (p["name"], h["name"], h["kind"])
        assert (float(row["x"]), float(row["y"])) == (h["x"], h["y"])
        assert row["unit"] == case.study.unit
        assert row["datum"] == p["datum"]
    text = files["parts_csv"][1].decode() + files["holes_csv"][1].decode()
    for cell in itertools.chain.from_iterable(csv.reader(io.StringIO(text))):
        try:
            float(cell)
        except ValueError:
            continue
        assert cell != "-0", cell
        assert "e-1" not in cell, cell  # no 1e-16 beside a 7
        assert len(cell.lstrip("-").replace(".", "").lstrip("0")) <= 12, cell


@pytest.mark.parametrize("kind", ["rpr3", "fivebar"])
def test_coincident_base_joints_share_one_hole(make_case, kind):
    """A 3-RPR with Q = P, a five-bar with its motors coaxial (d = 0): one hole carrying both
    joints, stated, never a crash."""
    c = make_case(kind)
    out, study = c.out, c.study
    space = design_space(study)
    key = "base_q" if kind == "rpr3" else "d"
    coincident = [0.0, 0.0] if kind == "rpr3" else 0.0
    ids = [i for i in range(len(space)) if space.table(i)[key] == coincident]
    for design in ids:
        try:
            sheet, mech, _ = design_sheet(out, design, max_static_poses=10)
        except Exception as exc:  # a design without a workspace has no sheet: try the next
            if "no usable workspace" in str(exc):
                continue
            raise
        break
    else:
        pytest.fail("no coincident design with a workspace")
    plate = _by_name(design_parts(sheet, mech, study.build))["base plate"]
    shared = [h for h in plate.holes if len(h.joints) == 2]
    assert len(shared) == 1
    assert shared[0].joints == (("P", "Q") if kind == "rpr3" else ("O1", "O2"))
    assert shared[0].name == " = ".join(shared[0].joints)
    assert "one hole shared" in shared[0].note
    assert "one hole shared" in plate.note
    assert len(plate.holes) == len(sheet["base_joints"]) - 1


def _sheet(mech: Rpr3, plate):
    return {"unit": "mm", "mechanism": mech.to_table(), "actuators": [],
            "base_joints": [{"name": n, "x": float(x), "y": float(y)}
                            for n, (x, y) in zip("PQR", mech.bases, strict=True)],
            "plate_joints": [{"name": n, "x": x, "y": y} for n, (x, y) in zip("ABC", plate,
                                                                              strict=True)]}


def test_a_handle_on_a_joint_and_overlapping_holes_are_stated():
    """e = 0 puts the handle on joint A: one hole, the handle stated on it. Holes closer than
    the joint diameter are named in the part's note."""
    mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0), e=0.0)
    beta = mech.beta  # the plate frame: A at the handle, AB along x
    plate = [(0.0, 0.0), (mech.h2, 0.0), (mech.h1 * math.cos(beta), mech.h1 * math.sin(beta))]
    parts = _by_name(design_parts(_sheet(mech, plate), mech, BuildSettings(joint_diameter=2.5)))
    holes = parts["moving plate"].holes
    assert [h.name for h in holes] == ["A = H", "B", "C"]
    assert holes[0].kind == "hole"
    assert holes[0].joints == ("A", "H")
    assert "the handle H is at joint A" in holes[0].note
    note = parts["moving plate"].note
    assert "holes A = H and B overlap" in note
    assert "holes B and C overlap" in note
    assert "overlap" not in parts["base plate"].note  # 10, 8 and 9.43 apart
    assert parts["leg"].hole_diameter == 2.5


def test_numbers_lose_their_float_noise():
    mech = Rpr3(base_q=(21.599999999999998, 0.0), base_r=(3.674e-16, 6.0))
    plate = [(-1.0, -0.57735026919), (1.0, -0.57735026919), (0.0, 1.154700538379)]
    base = _by_name(design_parts(_sheet(mech, plate), mech))["base plate"]
    assert [(h.x, h.y) for h in base.holes] == [(0.0, 0.0), (21.6, 0.0), (0.0, 6.0)]
    assert all(math.copysign(1.0, h.x) == 1.0 for h in base.holes)  # no -0


def test_a_mechanism_without_parts_rules_is_measured_from_its_drawing():
    """A plug-in mechanism samm has no parts rules for: its base plate from the sheet, each
    segment of its drawing at the reference pose a link, stated so."""
    from samm.mechanisms.serial2r import Serial2R

    arm = Serial2R(a1=2.0, a2=1.5)

    class Plugin:
        type = "plugin-arm"
        pose = arm.pose

        def drawing(self, pose):
            return arm.drawing(pose)

    sheet = {"unit": "in", "mechanism": {"type": "plugin-arm", "a1": 2.0, "a2": 1.5},
             "actuators": [], "base_joints": [{"name": "O", "x": 0.0, "y": 0.0}],
             "plate_joints": [], "reference_pose": {"x": 1.0, "y": 2.0}}
    parts = design_parts(sheet, Plugin())
    links = [p for p in parts if p.name != "base plate"]
    assert sorted(p.length for p in links) == [1.5, 2.0]
    assert all("reference pose" in p.note for p in links)


def test_samm_export_writes_the_parts(make_case, tmp_path, capsys):
    c = make_case("serial2r")
    out, sheet = c.out, c.sheet
    dest = tmp_path / "export"
    design = sheet["design_id"]
    assert main(["export", str(out), "--design", str(design), "--out", str(dest), "--no-dxf",
                 "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    stem = f"design-{design}"
    names = {f"{stem}-parts.csv", f"{stem}-holes.csv", f"{stem}-parts.json"}
    assert names <= {p.name for p in dest.iterdir()}
    assert {payload["files"][k] for k in ("parts_csv", "holes_csv", "parts_json")} == {
        str(dest / n) for n in names}
    doc = json.loads((dest / f"{stem}-parts.json").read_text("utf-8"))
    assert doc["joint_diameter"] == 0.125
    assert {p["name"]: p["length"] for p in doc["parts"]} == {
        "base plate": None, "link 1": sheet["mechanism"]["a1"],
        "link 2": sheet["mechanism"]["a2"]}
