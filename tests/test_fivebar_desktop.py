"""The five-bar's design spaces (symmetric, bounded asymmetric), its handle region above the
motors, and the desktop study (preset ``desktop-pantograph``) through optimize, the report, the
explorer and the Dask path."""

from __future__ import annotations

import itertools
import json
import math
import warnings

import numpy as np
import pytest

from samm import maps
from samm.analysis.evaluation import evaluate
from samm.cli import main
from samm.designs import design_count, design_space
from samm.errors import ConfigError
from samm.mechanisms import _dispatch
from samm.mechanisms.fivebar import FiveBar, _kernels
from samm.study import load_study

pq = pytest.importorskip("pyarrow.parquet")

SMALL = ["design.d_max=0.02", "design.d_step=0.02", "design.l_min=0.05", "design.l_max=0.06",
         "design.L_min=0.07", "design.L_max=0.08", "design.total_max=0.25"]


def _grid_values(lo, hi, step):
    return [round(lo + k * step, 12) for k in range(round((hi - lo) / step) + 1)]


def test_the_bounded_space_is_the_filtered_product():
    study = load_study(preset="desktop-pantograph")
    space = design_space(study)
    assert space.names == ("d", "l1", "l2", "L1", "L2")
    rows = {tuple(r) for r in space.values.tolist()}
    assert len(rows) == len(space)
    # brute force: every combination within the total, each mirror pair once
    ds = _grid_values(0.0, 0.04, 0.01)
    ls = _grid_values(0.04, 0.07, 0.01)
    Ls = _grid_values(0.06, 0.1, 0.01)
    expected = set()
    for d, l1, l2, L1, L2 in itertools.product(ds, ls, ls, Ls, Ls):
        if l1 + l2 + L1 + L2 <= 0.26 + 1e-12 and (l1, L1) <= (l2, L2):
            expected.add((d, l1, l2, L1, L2))
    assert rows == expected
    about, at_most = design_count(study)
    assert at_most == 5 * 4 * 4 * 5 * 5 > len(space)
    assert about == len(space)  # counted without enumerating
    assert any(r[1] != r[2] for r in rows)  # asymmetric designs
    assert any(r[3] != r[4] for r in rows)


def test_mirror_images_have_mirrored_maps():
    a = FiveBar(d=0.01, l1=0.05, l2=0.06, L1=0.08, L2=0.07, handle_y_min=0.0)
    b = FiveBar(d=0.01, l1=0.06, l2=0.05, L1=0.07, L2=0.08, handle_y_min=0.0)
    pts = np.array([[x, y] for x in np.linspace(-0.1, 0.11, 43) for y in np.linspace(0, 0.14, 29)])
    mirrored = np.column_stack([a.d - pts[:, 0], pts[:, 1]])
    ok_a, w_a = a.reachable_manipulability(pts)
    ok_b, w_b = b.reachable_manipulability(mirrored)
    assert ok_a.sum() > 100
    np.testing.assert_array_equal(ok_a, ok_b)
    np.testing.assert_allclose(w_a, w_b, rtol=1e-9, atol=1e-12)


def test_no_mirror_pruning_where_the_reflection_changes_the_design():
    base = ["design.d_max=0.01", "design.l_min=0.05", "design.l_max=0.06", "design.L_min=0.07",
            "design.L_max=0.08", "design.total_max=1.0"]
    full = len(design_space(load_study(preset="desktop-pantograph", overrides=base)))
    assert full == 2 * 10  # d 2 values x (l1, l2, L1, L2): 16 minus 6 mirror pairs
    for extra in (["mechanism.working_mode='++'"], ["mechanism.q1_limits=[0, 150]"]):
        study = load_study(preset="desktop-pantograph", overrides=base + extra)
        assert len(design_space(study)) == design_count(study)[0] == 2 * 16
    for total in (0.24, 0.25, 0.26, 0.27):  # the count follows the bound
        study = load_study(preset="desktop-pantograph",
                           overrides=[*base, f"design.total_max={total}"])
        assert design_count(study)[0] == len(design_space(study))
    mirrored = ["mechanism.q1_limits=[0, 150]", "mechanism.q2_limits=[30, 180]"]
    assert len(design_space(load_study(preset="desktop-pantograph",
                                       overrides=base + mirrored))) == 2 * 10


def test_bad_space_options_are_named():
    with pytest.raises(ConfigError, match=r"design\.total_max"):
        load_study(preset="desktop-pantograph", overrides=["design.total_max=-1"])
    with pytest.raises(ConfigError, match="empty"):
        design_space(load_study(preset="desktop-pantograph", overrides=["design.total_max=0.1"]))
    with pytest.raises(ConfigError, match=r"design\.vary\.l1"):
        load_study(preset="desktop-pantograph", overrides=["design.vary={l1=[0.05]}"])
    with pytest.raises(ConfigError, match="handle_y_min"):
        load_study(preset="desktop-pantograph", overrides=["mechanism.handle_y_min='up'"])


@pytest.mark.parametrize("y_min", [0.0, 0.03, -0.02])
def test_the_handle_region_in_kernels_and_reference(y_min):
    bar = FiveBar(d=0.02, l1=0.05, l2=0.05, L1=0.07, L2=0.07, handle_y_min=y_min)
    free = FiveBar(d=0.02, l1=0.05, l2=0.05, L1=0.07, L2=0.07)
    p = np.ascontiguousarray(bar.params)
    table = _kernels.map_prepare(p, np.zeros(1))
    pts = np.array([[x, y] for y in np.linspace(-0.12, 0.12, 49)
                    for x in np.linspace(-0.1, 0.12, 45)])
    ok, w = bar.reachable_manipulability(pts)
    ok_free, w_free = free.reachable_manipulability(pts)
    np.testing.assert_array_equal(ok, ok_free & (pts[:, 1] >= y_min))
    np.testing.assert_array_equal(w[ok], w_free[ok])
    x0, x1, y0, y1 = _kernels.map_box(p)
    assert y0 == pytest.approx(y_min)
    for (x, y), o, wi in zip(pts, ok, w, strict=True):
        got = _dispatch.point(bar.kernel_id, p, table, 0, x, y, 0.0)
        assert bool(got[0]) == bool(o)
        assert got[1] == pytest.approx(wi, rel=1e-9, abs=1e-7 * bar.l1 * bar.l2)
        if o:
            assert not _kernels.map_reject(p, table, x, y)
            lo, hi = _kernels.map_span(p, table, y)
            assert lo <= x <= hi
            assert y0 <= y <= y1
            assert x0 <= x <= x1
    # the grid covers the region: the Python and the kernel squares agree
    cx, cy, hw = _kernels.map_grid(p)
    assert (cx, cy) == pytest.approx(bar.grid_center())
    assert hw == pytest.approx(bar.grid_half_width())
    assert cy - hw <= y_min + 1e-12
    assert cy + hw >= y1 - 1e-12
    # and the map over it matches the NumPy reference
    kw = {"step": 0.004, "phi_min": 0.0, "phi_max": 0.0, "phi_step": 1.0, "threshold": 5e-4}
    fast = maps.phi_range_map(bar, **kw)
    ref = maps._phi_range_map_reference(bar, **kw)
    np.testing.assert_array_equal(fast.values != 0, ref.values != 0)
    np.testing.assert_allclose(fast.values, ref.values, rtol=1e-9, atol=1e-7 * 0.05 * 0.05)
    assert np.all(np.repeat(fast.ys, len(fast.xs)).reshape(fast.values.shape)[fast.values != 0]
                  >= y_min)


def test_the_desktop_preset():
    study = load_study(preset="desktop-pantograph")
    bar = study.mechanism
    assert (bar.d, bar.l1, bar.L1) == (0.02, 0.05, 0.07)  # the Haply geometry as the base
    assert bar.handle_y_min == 0.0
    assert bar.elbow_limits == (math.radians(15.0), math.radians(165.0))
    # and the clearance layer, which its [build] link_width asks for (issue 28)
    assert study.workspace.layers == ("conditioning", "clearance")
    assert study.to_dict()["workspace"]["layers"] == ["conditioning"]  # as the file gives it
    assert study.unit == "m"
    # a design's workspaces all lie above the motors and respect the elbow stops
    ev = evaluate(design_space(study).mechanism(7), study.workspace)
    assert len(ev.workspaces) >= 1
    assert np.all(ev.workspaces.y_min >= 0.0)


@pytest.fixture(scope="module")
def desktop_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("desktop") / "run"
    sets = [a for s in SMALL for a in ("--set", s)]
    code = main(["optimize", "--preset", "desktop-pantograph", *sets, "--out", str(out),
                 "--json", "--no-progress", "--no-report"])
    assert code == 0
    return out


def test_optimize_the_desktop_study(desktop_run, capsys):
    summary = json.loads((desktop_run / "summary.json").read_text())
    study = load_study(preset="desktop-pantograph", overrides=SMALL)
    space = design_space(study)
    assert summary["counts"]["designs"] == len(space) > 4
    table = pq.read_table(desktop_run / "candidates.parquet")
    cand = {n: table.column(n).to_numpy() for n in table.column_names}
    assert "conditioning_mean" in cand
    for d in (0, len(space) - 1):  # a design's rows are those of evaluating it alone
        rows = np.flatnonzero(cand["design_id"] == d)
        ws = evaluate(space.mechanism(d), study.workspace).workspaces
        assert len(rows) == len(ws)
        np.testing.assert_array_equal(cand["area_points"][rows], ws.area_points)
    assert summary["smart"], "no design kept"


def test_explore_the_desktop_run(desktop_run):
    pytest.importorskip("fastapi", reason="the explorer needs fastapi (pip install samm[explore])")
    pytest.importorskip("httpx", reason="the API tests need httpx")
    from samm.explorer import create_app

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient
    client = TestClient(create_app(desktop_run))
    info = client.get("/api/run").json()
    assert info["design_variables"] == ["d", "l1", "l2", "L1", "L2"]
    res = client.post("/api/select", json={}).json()
    d = res["ranking"][0]["design_id"]
    design = client.get(f"/api/design/{d}").json()
    assert design["mechanism"]["type"] == "fivebar"
    assert design["mechanism"]["handle_y_min"] == 0.0
    png = client.get(f"/api/design/{d}/figure.png")
    assert png.status_code == 200
    assert png.content.startswith(b"\x89PNG")


@pytest.mark.slow
def test_the_desktop_report(desktop_run):
    from samm.report import write_report

    page = write_report(desktop_run, workers=0).read_text("utf-8")
    assert "handle region: y &gt;= handle_y_min" in page or "handle region" in page
    assert "elbow angle range" in page
    assert any((desktop_run / "figures").glob("design*.png"))


@pytest.mark.slow
def test_the_dask_path_gives_the_serial_rows(tmp_path):
    pytest.importorskip("distributed")
    from samm.sweep import run_sweep

    study = load_study(preset="desktop-pantograph", overrides=SMALL)
    serial = run_sweep(study, tmp_path / "serial", chunk_size=3, progress=False)
    dask = run_sweep(study, tmp_path / "dask", chunk_size=3, progress=False, workers=2)
    table = pq.read_table(dask.candidates)
    assert table.num_rows == pq.read_table(serial.candidates).num_rows > 0
    assert table.equals(pq.read_table(serial.candidates))


# -- the second published pantograph ---------------------------------------------------------
def test_the_icube_preset_is_its_published_geometry():
    study = load_study(preset="icube-pantograph")
    bar = study.mechanism
    # ICube-Robotics/needle_pantograph_ros2, pantograph_library/_model.py: a1 = a4 = 0.100,
    # a2 = a3 = 0.165, a5 = 0.085 (m)
    assert (bar.d, bar.l1, bar.l2, bar.L1, bar.L2) == (0.085, 0.1, 0.1, 0.165, 0.165)
    assert (bar.working_mode, bar.assembly_mode) == ("-+", "+")
    assert len(design_space(study)) == 27
    # the device's own construction, written out: elbows P2 = a1 (cos q1, sin q1) and
    # P4 = (a5, 0) + a4 (cos q5, sin q5); the handle P3 = P2 + a2 (cos t, sin t) with t the
    # direction P2 -> P4 turned counterclockwise by the law-of-cosines angle at P2
    rng = np.random.default_rng(11)
    a1, a2, a5 = 0.1, 0.165, 0.085
    n = 0
    for q1, q5 in rng.uniform(0.0, math.pi, (400, 2)):
        p2 = np.array([a1 * math.cos(q1), a1 * math.sin(q1)])
        p4 = np.array([a5 + a1 * math.cos(q5), a1 * math.sin(q5)])
        l24 = float(np.linalg.norm(p4 - p2))
        c = l24 / (2 * a2)  # a2 = a3: (a2² + l24² - a3²) / (2 a2 l24)
        if not 0 < l24 <= 2 * a2:
            continue
        t = math.acos(c) + math.atan2(p4[1] - p2[1], p4[0] - p2[0])
        p3 = p2 + a2 * np.array([math.cos(t), math.sin(t)])
        sol = bar.fk([q1, q5])
        np.testing.assert_allclose(sol.poses[0], p3, rtol=0, atol=1e-15)  # its mode: first
        n += 1
        modes = bar.solution_modes([q1, q5], p3)
        if modes["working_mode"] == "-+":  # the IK in the device's working mode returns q
            np.testing.assert_allclose(bar.ik(p3), [q1, q5], atol=1e-9)
    assert n > 300
