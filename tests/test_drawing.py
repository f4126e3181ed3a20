"""The drawing measures true, and every kept design of every preset exports.

Every DIMENSION of every exported DXF is read back with ezdxf and its rendered text (the MTEXT
of its anonymous block, what a CAD program shows) compared with the design's own numbers: a
distance between two joints of the design sheet, or a length of the design's table, formatted
to the unit's decimals (this catches a dimension style whose length factor scales the text).
Coincident joints and zero-length distances (two pivots at one point) are one labelled point
and no dimension. In Chromium, no two texts of the SVG overlap (their getBBox).
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET

import numpy as np
import pyarrow.parquet as pq
import pytest

import samm
from _tools import chromium, require_or_skip
from samm.exports import (
    DrawingView,
    drawing_views,
    dxf_bytes,
    export_files,
    layout_drawing,
    svg_drawing,
)
from samm.exports._geometry import DECIMALS, format_number
from samm.runs import run_study
from samm.study import load_study

ezdxf = pytest.importorskip("ezdxf")
SVG = "{http://www.w3.org/2000/svg}"

# Each preset made small enough to run in a few seconds (coarser maps and design steps); the
# designs it keeps are exported.
PRESETS = {
    "harris2010": ["workspace.h_step=1.76", "workspace.final_h_step=0.6", "design.q_step=2.2",
                   "design.r_step=4.4"],
    "harris2010-refined": ["workspace.h_step=0.6", "workspace.final_h_step=0.6",
                           "design.q_step=2.2", "design.r_step=4.4"],
    "harris2010-nsga2": ["workspace.h_step=1.76", "workspace.final_h_step=0.6",
                         "design.evaluations=60", "design.population=20"],
    "desktop-pantograph": ["workspace.h_step=0.008", "workspace.final_h_step=0.004"],
    "haply-2diy": ["workspace.h_step=0.008", "workspace.final_h_step=0.004"],
    "icube-pantograph": ["workspace.h_step=0.02", "workspace.final_h_step=0.01"],
    "kotlarski2012-3rrr": ["workspace.h_step=0.1", "workspace.final_h_step=0.05"],
    "prr3-demo": ["workspace.h_step=1.2", "workspace.final_h_step=0.6"],
    "rrr3-demo": ["workspace.h_step=1.2", "workspace.final_h_step=0.6"],
    "serial2r-demo": ["workspace.h_step=0.25", "workspace.final_h_step=0.25"],
}
TOP = 3


def _joints(sheet) -> dict:
    return {r["name"]: np.array([r["x"], r["y"]]) for r in sheet["base_joints"]} | \
        {r["name"]: np.array([r["x"], r["y"]]) for r in sheet["plate_joints"]} | \
        ({"H": np.zeros(2)} if sheet["plate_joints"] else {})


def _expected(sheet, name: str) -> float:
    """The design's own value for a dimension named ``name``: a distance between two joints of
    the sheet (``PQ``, ``A1A2``, ``AH``), or a length of the design's table (``l1``, ``a2``)."""
    joints = _joints(sheet)
    table = sheet["mechanism"]
    if name in table:
        return float(table[name])
    for i in range(1, len(name)):
        a, b = name[:i], name[i:]
        if a in joints and b in joints:
            return float(np.hypot(*(joints[b] - joints[a])))
    raise AssertionError(f"dimension {name!r} is not a distance between joints nor a length")


def _shown(value: float, decimals: int) -> set[str]:
    """The text of ``value`` at ``decimals``; near a rounding boundary either neighbour."""
    return {format_number(value + e, decimals) for e in (-1e-9, 0.0, 1e-9)}


def _dxf_dimensions(data: bytes):
    import io

    doc = ezdxf.read(io.StringIO(data.decode("utf-8")))
    out = []
    for dim in doc.modelspace().query("DIMENSION"):
        block = doc.blocks.get(dim.dxf.geometry)
        texts = [e.plain_text() for e in block if e.dxftype() == "MTEXT"]
        assert len(texts) == 1, texts
        out.append((dim, texts[0]))
    return doc, out


def check_drawing(sheet: dict, files: dict) -> None:
    """Every DXF dimension shows its measurement, which is the design's number, in the unit."""
    decimals = DECIMALS[sheet["unit"]]
    doc, dims = _dxf_dimensions(files["dxf"][1])
    assert doc.header["$INSUNITS"] == {"in": 1, "mm": 4, "cm": 5, "m": 6}[sheet["unit"]]
    assert dims, "no dimension"
    for dim, text in dims:
        assert dim.dxf.dimstyle == "SAMM"
        assert doc.dimstyles.get("SAMM").dxf.dimlfac == 1.0
        name, _, shown = text.partition(" = ")
        expected = _expected(sheet, name)
        assert expected > 0
        assert dim.get_measurement() == pytest.approx(expected, rel=1e-9, abs=1e-12), text
        assert shown in _shown(expected, decimals), (text, expected)
    root = ET.fromstring(files["svg"][1])
    svg_dims = [g for g in root.iter(f"{SVG}g") if g.get("class") == "dimension"]
    assert len(svg_dims) == len(dims)
    for g in svg_dims:
        text = "".join(g.find(f"{SVG}text").itertext())
        expected = _expected(sheet, g.get("data-label"))
        assert float(g.get("data-value")) == pytest.approx(expected, rel=1e-9, abs=1e-12)
        assert text.split(" = ")[1] in _shown(expected, decimals)
    for t in root.iter(f"{SVG}text"):  # no float noise (3.674e-16), never -0
        text = "".join(t.itertext())
        assert not re.search(r"\d[eE][-+]?\d", text), text
        assert not re.search(r"(^|[^\w.])-0(\.0*)?($|[^\d.])", text), text


@pytest.fixture(scope="module")
def preset_runs(tmp_path_factory):
    return {}


def _run(name, cache, tmp_path_factory):
    if name not in cache:
        out = tmp_path_factory.mktemp(name) / "run"
        run_study(load_study(preset=name, overrides=PRESETS[name]), out, progress=False)
        cache[name] = out
    return cache[name]


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(PRESETS))
def test_every_kept_design_of_every_preset_exports(name, preset_runs, tmp_path_factory):
    """The top designs of every preset (harris2010's ranks with Q = P or Q = R, haply-2diy's
    with d = 0 among them) export, and every dimension measures true."""
    run = _run(name, preset_runs, tmp_path_factory)
    smart = pq.read_table(run / "smart.parquet").to_pydict()
    order = np.argsort(smart["rank"])
    ids = list(dict.fromkeys(int(smart["design_id"][i]) for i in order))[:TOP]
    assert ids, f"{name}: nothing kept"
    for design_id in ids:
        sheet, files = export_files(run, design_id, max_static_poses=50)
        check_drawing(sheet, files)


def _sheet(unit="in", bases=(("P", 0, 0), ("Q", 0, 0), ("R", 0, 8.8)), plate=()):
    return {"study": "t", "design_id": 1, "mechanism_type": "rpr3", "description": "",
            "unit": unit, "mechanism": {}, "dimensions": [], "build": None,
            "base_joints": [{"name": n, "x": float(x), "y": float(y)} for n, x, y in bases],
            "plate_joints": [{"name": n, "x": float(x), "y": float(y)} for n, x, y in plate]}


def test_coincident_joints_are_one_labelled_point_and_no_dimension():
    sheet = _sheet(plate=(("A", 0, 0), ("B", 2, 0), ("C", 1, 1.7)))  # Q = P, A = H
    views = drawing_views(sheet, None, None)
    assert [p[0] for p in views[0].points] == ["P = Q", "R"]
    assert [d[3] for d in views[0].dimensions] == ["QR"]  # PQ is zero, RP the same segment
    assert "A = H" in [p[0] for p in views[1].points]
    assert "AH" not in [d[3] for d in views[1].dimensions]
    drw = layout_drawing(sheet, views)
    texts = [t["text"] for t in drw.texts]
    assert "P = Q (0, 0)" in texts
    assert "QR = 8.8" in texts
    _, dims = _dxf_dimensions(dxf_bytes(sheet, drw))
    assert sorted(t for _, t in dims) == ["AB = 2", "BC = 1.972", "CA = 1.972", "QR = 8.8"]
    assert b"P = Q (0, 0)" in svg_drawing(sheet, drw)


def test_every_base_joint_at_one_point_draws():
    sheet = _sheet(bases=(("O1", 0, 0), ("O2", 0, 0)))
    drw = layout_drawing(sheet, drawing_views(sheet, None, None))
    assert [c[0] for c in drw.circles] == ["O1 = O2"]
    assert drw.dimensions == []
    dxf_bytes(sheet, drw)
    svg_drawing(sheet, drw)


@pytest.mark.parametrize(("unit", "length", "text"), [
    ("in", 13.2, "13.2"), ("mm", 21.599999999999998, "21.6"), ("m", 0.0702, "0.0702"),
    ("cm", 1.23456, "1.235")])
def test_the_dimension_text_is_the_length_in_the_unit(unit, length, text):
    """Not 100 times it (the factor of ezdxf's own EZDXF style), to the unit's decimals."""
    sheet = _sheet(unit=unit, bases=(("P", 0, 0), ("Q", length, 0)))
    _, dims = _dxf_dimensions(dxf_bytes(sheet, drawing_views(sheet, None, None)))
    assert [t for _, t in dims] == [f"PQ = {text}"]
    assert dims[0][0].get_measurement() == pytest.approx(length)


def test_the_scale_is_standard_and_every_view_shares_it():
    sheet = _sheet(bases=(("P", 0, 0), ("Q", 40, 0), ("R", 0, 30)),
                   plate=(("A", 0, 0), ("B", 2, 0), ("C", 1, 1.7)))
    drw = layout_drawing(sheet, drawing_views(sheet, None, None))
    # 40 x 30 in is 1016 x 762 mm: 1:5 is the largest standard scale that fits A3
    assert drw.scale == (1, 5)
    assert drw.k == pytest.approx(25.4 / 5)
    root = ET.fromstring(svg_drawing(sheet, drw))
    assert root.get("width") == "420mm"
    assert root.get("data-scale") == "1:5"
    block = [t["text"] for t in drw.texts if t["kind"] == "block"]
    assert "1:5 on A3" in block
    assert samm.__version__ in block
    # the plate (2 in wide) is drawn at the base's scale: its side is 2 * k mm on paper
    dim = next(d for d in drw.dimensions if d["name"] == "AB")
    assert np.hypot(*(dim["p2"] - dim["p1"])) * drw.k == pytest.approx(2 * 25.4 / 5)


def test_the_joint_circles_take_the_build_joint_diameter():
    sheet = {**_sheet(bases=(("P", 0, 0), ("Q", 10, 0))), "build": {"joint_diameter": 0.5}}
    drw = layout_drawing(sheet, drawing_views(sheet, None, None))
    assert drw.joint_radius == 0.25
    import io

    doc = ezdxf.read(io.StringIO(dxf_bytes(sheet, drw).decode()))
    assert {c.dxf.radius for c in doc.modelspace().query("CIRCLE")} == {0.25}


@pytest.fixture(scope="module")
def browser():
    try:
        from playwright import sync_api
    except ImportError:
        require_or_skip("Playwright is not installed (pip install playwright)")
    path = chromium()
    if path is None:
        require_or_skip("no Chromium binary (apt-get install chromium, or set SAMM_CHROMIUM)")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=path, args=["--no-sandbox", "--disable-gpu"])
        yield b
        b.close()


_BOXES = """() => Array.from(document.querySelectorAll('text')).map(t => {
  const b = t.getBBox(); return [t.textContent, b.x, b.y, b.width, b.height]; })"""


def _overlaps(boxes):
    bad = []
    for i, (ta, xa, ya, wa, ha) in enumerate(boxes):
        for tb, xb, yb, wb, hb in boxes[i + 1:]:
            if xa < xb + wb and xb < xa + wa and ya < yb + hb and yb < ya + ha:
                bad.append((ta, tb))
    return bad


@pytest.mark.slow
@pytest.mark.parametrize("name", ["harris2010", "haply-2diy", "rrr3-demo", "prr3-demo",
                                  "serial2r-demo"])
def test_no_two_labels_overlap_in_chromium(name, browser, preset_runs, tmp_path_factory):
    run = _run(name, preset_runs, tmp_path_factory)
    smart = pq.read_table(run / "smart.parquet").to_pydict()
    order = np.argsort(smart["rank"])
    page = browser.new_page()
    for design_id in list(dict.fromkeys(int(smart["design_id"][i]) for i in order))[:TOP]:
        _, files = export_files(run, design_id, dxf=False, max_static_poses=10)
        page.set_content(files["svg"][1].decode("utf-8"))
        boxes = page.evaluate(_BOXES)
        assert len(boxes) > 5
        assert _overlaps(boxes) == [], (name, design_id)
    page.close()


def test_the_layout_keeps_labels_apart_by_its_own_estimate():
    """The placement's invariant, without a browser: no two text boxes (as estimated) meet."""
    from samm.exports.drawing import _box

    rng = np.random.default_rng(3)
    for _ in range(5):
        pts = rng.uniform(-5, 5, size=(3, 2))
        sheet = _sheet(bases=[(n, *p) for n, p in zip("PQR", pts, strict=True)],
                       plate=(("A", -1, -0.5), ("B", 1, -0.5), ("C", 0, 1.1)))
        drw = layout_drawing(sheet, drawing_views(sheet, None, None))
        boxes = [(t["text"], b[0], b[1], b[2] - b[0], b[3] - b[1])
                 for t in drw.texts for b in [_box(t, drw.k)]]
        assert _overlaps(boxes) == []
    assert math.isfinite(drw.k)


def test_an_empty_view_still_lays_out():
    """A view with no geometry (a sheet without joints) lays out, with nothing to dimension."""
    drw = layout_drawing(_sheet(bases=()), [DrawingView("empty")])
    assert len(drw.views) == 1
    assert drw.dimensions == []


def _pdf_streams(data: bytes) -> list[bytes]:
    """The PDF's content streams, inflated (matplotlib compresses them)."""
    import zlib

    out = []
    for m in re.finditer(rb"stream\r?\n(.*?)\r?\nendstream", data, re.S):
        try:
            out.append(zlib.decompress(m.group(1)))
        except zlib.error:
            out.append(m.group(1))
    return out


def test_the_pdf_is_the_same_sheet_as_the_svg():
    """Issue 29, item 1: the PDF is drawn from the one drawing model: A3 at its scale, one text
    object per label of the model, one circle per joint, its title naming the scale."""
    pytest.importorskip("matplotlib")
    from samm.exports import pdf_drawing

    sheet = _sheet(bases=(("P", 0, 0), ("Q", 40, 0), ("R", 0, 30)),
                   plate=(("A", 0, 0), ("B", 2, 0), ("C", 1, 1.7)))
    drw = layout_drawing(sheet, drawing_views(sheet, None, None))
    data = pdf_drawing(sheet, drw)
    assert data.startswith(b"%PDF-")
    assert data.rstrip().endswith(b"%%EOF")
    box = re.search(rb"/MediaBox \[\s*0 0 ([0-9.]+) ([0-9.]+)\s*\]", data)
    assert float(box.group(1)) == pytest.approx(420 / 25.4 * 72, abs=0.01)  # A3, in points
    assert float(box.group(2)) == pytest.approx(297 / 25.4 * 72, abs=0.01)
    assert b"scale 1:5" in data  # the title in the metadata (uncompressed)
    content = b"".join(_pdf_streams(data))
    assert len(re.findall(rb"\bBT\b", content)) == len(drw.texts)


def test_export_files_writes_the_pdf_only_when_asked(preset_runs, tmp_path_factory):
    pytest.importorskip("matplotlib")
    run = _run("harris2010", preset_runs, tmp_path_factory)
    d = int(pq.read_table(run / "smart.parquet")["design_id"][0].as_py())
    _, files = export_files(run, d, pdf=True)
    assert files["pdf"][0] == f"design-{d}.pdf"
    assert files["pdf"][1].startswith(b"%PDF-")
    assert "pdf" not in export_files(run, d)[1]
