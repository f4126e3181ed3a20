"""The force layer in the report and the explorer.

The report's force figure (a study with the force layer): the isotropic force over a kept
design's workspace and its force polygon at the workspace's location of largest |det J|, with
the inscribed isotropic-force circle -- checked against the statics (samm.mechanisms.statics)
and end to end on a harris2010 run with the force layer; a plain run has none. The explorer's
ranked tables show the force summaries with their units."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from samm.analysis.evaluation import evaluate
from samm.mechanisms import statics
from samm.study import actuator_bounds, load_study

pytest.importorskip("matplotlib")

from samm.plotting import force_figure, force_point, force_polygon_at, inscribed_radius
from samm.report.figures import style

# unequal, asymmetric limits: the polygon is not centrally symmetric
LIMIT = [[-3.0, 5.0], [-4.0, 4.0], [-6.0, 2.0]]
STUDY = ["workspace.h_step=0.4", "workspace.phi_step=5", 'workspace.layers=["force"]',
         f"actuators.limit={json.dumps(LIMIT)}"]
RUN = ["workspace.h_step=1.0", "design.q_step=11", "design.r_step=11",
       "workspace.final_h_step=1.0", "workspace.phi_step=5", 'workspace.layers=["force"]',
       "actuators.limit=5"]


@pytest.fixture(scope="module")
def study():
    return load_study(overrides=STUDY)


@pytest.fixture(scope="module")
def ev(study):
    return evaluate(study.mechanism, study.workspace)


def _patches(ax, kind):
    return [p for p in ax.patches if type(p).__name__ == kind]


def test_the_statics_limit_is_the_studys_actuator_pairs(study):
    assert actuator_bounds(study) == LIMIT


@pytest.mark.parametrize(("vertices", "radius"), [
    ([[1, -1], [1, 1], [-1, 1], [-1, -1]], 1.0),  # a square about 0
    ([[3, -2], [3, 2], [-1, 2], [-1, -2]], 1.0),  # off centre: the nearest edge, x = -1
    ([[2 * math.cos(a), 2 * math.sin(a)] for a in np.arange(6) * math.pi / 3], math.sqrt(3)),
])
def test_inscribed_radius_of_known_polygons(vertices, radius):
    assert inscribed_radius(vertices) == pytest.approx(radius, rel=1e-12)
    assert math.isnan(inscribed_radius([[0, 0], [1, 0]]))


def test_the_point_is_the_workspaces_largest_det_j_mid_phi(ev):
    j = 0
    pose = force_point(ev, j)
    m = ev.map
    best, where = -1.0, None
    for iy in range(m.values.shape[0]):  # brute force over the workspace's cells
        for ix in range(m.values.shape[1]):
            if ev.labels[iy, ix] == ev.workspaces.label[j] and abs(m.values[iy, ix]) > best:
                best, where = abs(m.values[iy, ix]), (m.xs[ix], m.ys[iy])
    assert tuple(pose[:2]) == where
    assert pose[2] == pytest.approx(0.5 * (ev.settings.phi_min + ev.settings.phi_max),
                                    abs=1e-12)


def test_the_figures_polygon_and_circle_are_the_statics(ev):
    j = 0
    poly = force_polygon_at(ev, j, LIMIT)
    mech = ev.mechanism
    want = statics.force_polygon(mech, poly.pose, LIMIT)
    assert len(want) >= 4
    np.testing.assert_array_equal(poly.vertices, want)
    iso = statics.isotropic_force(mech, poly.pose, LIMIT)
    assert poly.radius == pytest.approx(iso, rel=1e-9)  # measured on the polygon itself
    assert poly.moment
    with style():
        fig = force_figure(ev, j, LIMIT, title="t")
    ax = fig.axes[1]
    (polygon,) = _patches(ax, "Polygon")
    xy = polygon.get_xy()
    np.testing.assert_array_equal(xy[:-1], want)  # closed: the first vertex again at the end
    np.testing.assert_array_equal(xy[-1], want[0])
    (circle,) = _patches(ax, "Circle")
    assert circle.center == (0.0, 0.0)
    assert circle.radius == pytest.approx(iso, rel=1e-9)
    assert f"isotropic force {iso:.3g} N" in [t.get_text() for t in ax.get_legend().get_texts()]
    assert ax.get_xlabel() == "fx (N)"
    assert ax.get_ylabel() == "fy (N)"
    # the polygon holds every vertex in the axes
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert np.all((want[:, 0] > x0) & (want[:, 0] < x1) & (want[:, 1] > y0) & (want[:, 1] < y1))


def test_the_heat_map_is_the_min_over_phi_of_the_statics(ev):
    j = 0
    with style():
        fig = force_figure(ev, j, LIMIT)
    ax = fig.axes[0]
    (im,) = ax.images
    shown = np.ma.filled(im.get_array().astype(float), np.nan)
    mask = ev.labels == ev.workspaces.label[j]
    force = ev.map.layer("force")
    # the image holds the workspace's force values, NaN elsewhere
    assert np.count_nonzero(np.isfinite(shown)) == np.count_nonzero(mask)
    np.testing.assert_array_equal(np.sort(shown[np.isfinite(shown)]), np.sort(force[mask]))
    assert "isotropic force (N)" in fig.axes[2].get_ylabel()  # the colour bar, its unit
    # independent: at a few cells, the min over the sampled orientations of the statics
    iy, ix = np.nonzero(mask)
    for k in np.linspace(0, len(iy) - 1, 5).astype(int):
        x, y = ev.map.xs[ix[k]], ev.map.ys[iy[k]]
        want = min(statics.isotropic_force(ev.mechanism, [x, y, phi], LIMIT)
                   for phi in ev.map.phis)
        assert force[iy[k], ix[k]] == pytest.approx(want, rel=1e-9)
    assert ax.get_title() == f"(a) isotropic force: at least {force[mask].min():.3g} N"


def test_a_singular_point_draws_no_polygon(ev, monkeypatch):
    from samm.errors import SingularPoseError

    def singular(*a, **k):
        raise SingularPoseError("singular")

    monkeypatch.setattr(statics, "force_polygon", singular)
    poly = force_polygon_at(ev, 0, LIMIT)
    assert poly.vertices.shape == (0, 2)
    assert math.isnan(poly.radius)
    with style():
        fig = force_figure(ev, 0, LIMIT)
    assert not _patches(fig.axes[1], "Polygon")
    assert "no force polygon" in " ".join(t.get_text() for t in fig.axes[1].texts)


def test_a_design_task_draws_the_force_figure_beside_the_design_figure(ev, tmp_path):
    from samm.report._render import DesignTask

    task = DesignTask("design-1", "design-01-0", ev, 0, None, "t", force_name="force-01-0",
                      force_limit=LIMIT)
    task.draw(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "design-01-0.png", "design-01-0.svg", "force-01-0.png", "force-01-0.svg"]
    plain = tmp_path / "plain"
    plain.mkdir()
    DesignTask("design-1", "design-01-0", ev, 0, None, "t").draw(plain)
    assert sorted(p.name for p in plain.iterdir()) == ["design-01-0.png", "design-01-0.svg"]


# --------------------------------------------------------------------------------------------
# End to end: samm optimize --preset harris2010 with the force layer, then the report
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def force_run(tmp_path_factory):
    from samm.cli import main

    out = tmp_path_factory.mktemp("force-report") / "run"
    sets = [a for s in RUN for a in ("--set", s)]
    assert main(["optimize", "--preset", "harris2010", *sets, "--out", str(out),
                 "--no-progress", "--no-report"]) == 0
    return out


@pytest.mark.slow  # a run and a report with figures (about 5 s)
def test_the_report_of_a_force_run_draws_each_kept_designs_force_figure(force_run):
    from html import escape

    import pyarrow.parquet as pq

    from samm.report import write_report
    from samm.report._format import FORCE_POINT

    page = write_report(force_run, workers=0).read_text("utf-8")
    t = pq.read_table(force_run / "smart.parquet")
    smart = {n: t.column(n).to_numpy() for n in t.column_names}
    assert len(smart["design_id"]) > 0
    folder = force_run / "figures"
    manifest = json.loads((folder / ".samm-figures.json").read_text())["figures"]
    for rank, d in zip(smart["rank"], smart["design_id"], strict=True):
        name = f"force-{rank:02d}-{d}"
        for ext in ("png", "svg"):
            assert (folder / f"{name}.{ext}").stat().st_size > 1000
            assert f"{name}.{ext}" in manifest
            assert f'href="figures/{name}.{ext}"' in page
    assert page.count("force polygon (the handle forces") == len(smart["design_id"])
    assert escape(FORCE_POINT) in page
    assert sorted(p.stem for p in folder.glob("force-*.png")) == sorted(
        f"force-{r:02d}-{d}" for r, d in zip(smart["rank"], smart["design_id"], strict=True))


# --------------------------------------------------------------------------------------------
# The explorer: the force summaries, with their units, in the ranked tables
# --------------------------------------------------------------------------------------------
FORCE_COLUMNS = ["force_min", "force_mean", "force_p05"]


def _client(run_dir):
    import warnings

    pytest.importorskip("fastapi")
    pytest.importorskip("httpx")
    from samm.explorer import create_app

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient
    return TestClient(create_app(run_dir), raise_server_exceptions=False)


def _table(path):
    import pyarrow.parquet as pq

    t = pq.read_table(path)
    return {n: t.column(n).to_numpy() for n in t.column_names}


def test_explorer_gives_the_force_columns_with_their_units(force_run):
    from samm.workspaces.characteristics import Units

    info = _client(force_run).get("/api/run").json()
    assert info["layer_columns"] == FORCE_COLUMNS
    units = Units("in")
    for n in FORCE_COLUMNS:
        ci = info["characteristic_info"][n]
        assert ci["unit"] == "N"
        assert ci["header"] == units.header(n)
        assert ci["header"].endswith("(N)")
        assert ci["axis_label"] == units.label(n)
    smart = _table(force_run / "smart.parquet")
    rows = info["run_result"]
    assert len(rows) == len(smart["design_id"]) > 0
    for n in FORCE_COLUMNS:
        np.testing.assert_array_equal([r[f"final_{n}"] for r in rows], smart[f"final_{n}"])
    cand = _table(force_run / "candidates.parquet")
    cols = _client(force_run).get("/api/candidates").json()
    for n in FORCE_COLUMNS:
        assert n in cols["characteristics"]
        np.testing.assert_array_equal(np.array(cols["columns"][n], dtype=float), cand[n])


def test_explorer_of_a_plain_run_has_no_layer_columns(tmp_path):
    from samm.runs import run_study

    out = tmp_path / "plain"
    run_study(load_study(overrides=RUN[:5]), out, progress=False)
    info = _client(out).get("/api/run").json()
    assert info["layer_columns"] == []
    assert not any(n.startswith("force") for n in info["characteristic_info"])


@pytest.mark.slow  # a server and a browser
def test_the_explorer_page_shows_the_force_columns(force_run):
    from _tools import chromium

    sync_api = pytest.importorskip("playwright.sync_api")
    path = chromium()
    if path is None:
        pytest.skip("no Chromium binary")
    from samm.explorer.server import serve_background
    from samm.workspaces.characteristics import Units

    units = Units("in")
    smart = _table(force_run / "smart.parquet")
    with serve_background(force_run) as srv, sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=path, args=["--no-sandbox", "--disable-gpu"])
        try:
            page = browser.new_page()
            page.set_default_timeout(20_000)
            errors: list[str] = []
            page.on("pageerror", lambda exc: errors.append(str(exc)))
            page.goto(srv.url)
            page.locator("#ranking tbody tr[data-row]").first.wait_for()
            ranking = page.locator("#ranking thead th").all_inner_texts()
            assert [h for h in ranking if h in {units.header(n) for n in FORCE_COLUMNS}] == [
                units.header(n) for n in FORCE_COLUMNS]
            result = page.locator("#run-result thead th").all_inner_texts()
            assert result[-3:] == [units.label(n) for n in FORCE_COLUMNS]
            first = page.locator("#run-result tbody tr").first.locator("td").all_inner_texts()
            top = int(np.argmin(smart["rank"]))
            shown = float(first[-3])
            assert shown == pytest.approx(smart["final_force_min"][top], rel=1e-3)
            assert errors == []
        finally:
            browser.close()


@pytest.mark.parametrize(("preset", "overrides"), [
    ("serial2r-demo", ["workspace.h_step=0.3", "actuators.limit=[2.0, 3.0]"]),
    ("haply-2diy", ["workspace.h_step=0.01", "actuators.limit=[[-1.0, 2.0], [-3.0, 1.5]]"]),
])
def test_a_two_dof_mechanisms_polygon_is_its_statics(preset, overrides):
    """The planar arms have no moment at the handle: the polygon is the whole force set."""
    study = load_study(preset=preset, overrides=[*overrides, 'workspace.layers=["force"]'])
    ev = evaluate(study.mechanism, study.workspace)
    assert len(ev.workspaces) > 0
    limit = actuator_bounds(study)
    with style():
        fig = force_figure(ev, 0, limit)
    poly = force_polygon_at(ev, 0, limit)
    assert not poly.moment
    want = statics.force_polygon(study.mechanism, poly.pose, limit)
    (polygon,) = _patches(fig.axes[1], "Polygon")
    np.testing.assert_array_equal(polygon.get_xy()[:-1], want)
    (circle,) = _patches(fig.axes[1], "Circle")
    assert circle.radius == pytest.approx(
        statics.isotropic_force(study.mechanism, poly.pose, limit), rel=1e-9)
    labels = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    assert "force polygon" in labels  # no "(zero moment)" without a moment
