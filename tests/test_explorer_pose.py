"""The explorer's movable design (samm.explorer.pose): GET /api/design/ID/scene and /pose.

Each preset's top design (small runs): the answer at poses inside its workspace against the
samm API recomputed here (inverse kinematics, actuator limits, omega, drawing, statics, haptic
figures), omega against the run's own final map (its stored ``final/design-ID.npz``: the
fixed-orientation map's value, the phi-range map's mean over the orientations), the scene's
area against the final workspaces, every status against its definition, bad query parameters
(400 naming the parameter), and in Chromium a drag of the handle (slow).
"""

from __future__ import annotations

import math
import shutil
import warnings

import numpy as np
import pytest

from samm.mechanisms import haptics, mechanism_from_table, statics
from samm.runs import run_study
from samm.study import actuator_bounds, load_study

pytest.importorskip("fastapi", reason="the explorer needs fastapi (pip install samm[explore])")
pytest.importorskip("httpx", reason="the API tests need httpx")
pytest.importorskip("pyarrow")

from samm.explorer import create_app

# Each preset small enough to run in seconds; haply-2diy has actuator limits and haptic layers.
PRESETS = {
    "harris2010": ["workspace.h_step=1.76", "workspace.final_h_step=0.6", "design.q_step=2.2",
                   "design.r_step=4.4"],
    "rrr3-demo": ["workspace.h_step=1.2", "workspace.final_h_step=0.6"],
    "prr3-demo": ["workspace.h_step=1.2", "workspace.final_h_step=0.6"],
    "haply-2diy": ["workspace.h_step=0.008", "workspace.final_h_step=0.004"],
}


def _client(app):
    with warnings.catch_warnings():  # starlette 1.x asks for httpx2 over httpx; either works
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient
    return TestClient(app)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = {}
    for name, overrides in PRESETS.items():
        path = tmp_path_factory.mktemp(f"pose-{name}") / "run"
        run_study(load_study(preset=name, overrides=overrides), path, progress=False)
        out[name] = path
    return out


class Case:
    """One preset's run: its client, top design, the design's own study and the scene."""

    def __init__(self, run_dir):
        self.run_dir = run_dir
        self.client = _client(create_app(run_dir))
        info = self.get("/api/run")
        self.id = int(info["run_result"][0]["design_id"])
        # the design rebuilt from its exported study file, not from the server's objects
        text = self.client.get(f"/api/design/{self.id}/study.toml").text
        path = run_dir.parent / f"design-{self.id}.toml"
        path.write_text(text)
        self.study = load_study(path)
        self.mech = self.study.mechanism
        assert self.mech.to_table() == mechanism_from_table(
            self.get(f"/api/design/{self.id}")["mechanism"]).to_table()
        self.scene = self.get(f"/api/design/{self.id}/scene")

    def get(self, url, **params):
        r = self.client.get(url, params=params)
        assert r.status_code == 200, r.text
        return r.json()

    def pose(self, x, y, phi=None):
        params = {"x": repr(float(x)), "y": repr(float(y))}
        if phi is not None:
            params["phi"] = repr(float(phi))
        return self.get(f"/api/design/{self.id}/pose", **params)

    def radians(self, x, y, phi=None):
        if not self.mech.has_orientation:
            return np.array([x, y])
        return np.array([x, y, math.radians(phi)])

    def final_map(self):
        with np.load(self.run_dir / "final" / f"design-{self.id}.npz") as z:
            return {k: z[k] for k in ("map_values", "map_xs", "map_ys", "map_phis", "labels")}


@pytest.fixture(scope="module")
def cases(runs):
    return {name: Case(path) for name, path in runs.items()}


def _cells(case, count, seed=0):
    """``count`` grid cells (centres) of the largest workspace of the final map."""
    runs = case.scene["workspaces"][0]["runs"]
    step = case.scene["step"]
    cells = [(a + (k + 0.5) * step, y) for a, b, y in runs
             for k in range(round((b - a) / step))]
    rng = np.random.default_rng(seed)
    return [cells[i] for i in rng.choice(len(cells), size=min(count, len(cells)),
                                         replace=False)]


def _expected(case, pose):
    """The answer's kinematic part recomputed with the samm API."""
    mech = case.mech
    q = np.asarray(mech.ik(pose), dtype=np.float64)
    reached = bool(np.all(np.isfinite(q)))
    within = mech.actuators_within_limits(q) if reached else np.zeros(len(q), bool)
    usable, _ = mech.reachable_manipulability(pose[None])
    usable = bool(np.ravel(usable)[0]) and reached
    omega = None
    if reached:
        try:
            omega = mech.manipulability_at(pose)
        except ValueError:
            omega = None
    t = case.study.workspace.threshold
    status = ("outside" if not reached else "limit" if not within.all()
              else "outside" if not usable else "singular" if abs(omega) < t else "ok")
    return q, within, omega, status


def _same_angle_deg(a, b, tol=1e-9):
    d = (a - b + 180.0) % 360.0 - 180.0
    return abs(d) <= tol


def _check(case, answer, pose):
    q, within, omega, status = _expected(case, pose)
    assert answer["status"] == status, answer
    assert (answer["reason"] == "") == (status == "ok")
    for a, row, ok, v in zip(case.mech.actuators, answer["actuators"], within, q, strict=True):
        assert row["name"] == a.name
        assert row["within"] == bool(ok)
        if not math.isfinite(v):
            assert row["value"] is None
        elif a.kind == "revolute":
            assert row["unit"] == "deg"
            assert _same_angle_deg(row["value"], math.degrees(v))
        else:
            assert row["unit"] == case.study.unit
            assert row["value"] == pytest.approx(v, rel=1e-12, abs=1e-12)
    if omega is None:
        assert answer["omega"] is None
    else:
        assert answer["omega"] == pytest.approx(omega, rel=1e-9, abs=1e-12)
    assert answer["threshold"] == case.study.workspace.threshold
    if answer["reachable"]:
        d = case.mech.drawing(pose)
        got = answer["drawing"]
        np.testing.assert_allclose(got["bases"], d.bases, rtol=0, atol=1e-12)
        np.testing.assert_allclose(got["handle"], d.handle, rtol=0, atol=1e-12)
        np.testing.assert_allclose(np.reshape(got["body"], (-1, 2)),
                                   np.reshape(d.body, (-1, 2)), rtol=0, atol=1e-12)
        assert len(got["links"]) == len(d.links)
        for g, s in zip(got["links"], d.links, strict=True):
            np.testing.assert_allclose(g, s, rtol=0, atol=1e-12)
        np.testing.assert_allclose(got["handle"], pose[:2], rtol=0, atol=1e-12)
    else:
        assert answer["drawing"] is None


# ------------------------------------------------------------------------------ the answers
@pytest.mark.parametrize("name", list(PRESETS))
def test_the_start_pose_is_inside_and_matches_the_api(cases, name):
    case = cases[name]
    s = case.scene
    assert s["oriented"] == case.mech.has_orientation
    start = s["start"]
    answer = case.pose(start["x"], start["y"], start.get("phi"))
    _check(case, answer, case.radians(start["x"], start["y"], start.get("phi")))
    assert answer["status"] == "ok"
    assert answer["workspace"] == 0
    assert answer["notes"] == []


@pytest.mark.parametrize("name", list(PRESETS))
def test_poses_in_the_workspace_match_the_api(cases, name):
    case = cases[name]
    rng = np.random.default_rng(1)
    s = case.scene
    for x, y in _cells(case, 6):
        phi = None
        if s["oriented"]:
            lo, hi = s["phi_range"]
            phi = float(rng.uniform(lo, hi))
        dx, dy = rng.uniform(-0.4, 0.4, 2) * s["step"]  # off the grid points too
        answer = case.pose(x + dx, y + dy, phi)
        _check(case, answer, case.radians(x + dx, y + dy, phi))
        assert answer["pose"]["x"] == x + dx
        if phi is not None:
            assert answer["pose"]["phi"] == pytest.approx(phi, abs=1e-12)


@pytest.mark.parametrize("name", list(PRESETS))
def test_omega_is_the_final_maps_value(cases, name):
    """The run's stored final map: omega at a grid point (fixed orientation), or its mean over
    the sampled orientations (phi-range map), where the location is usable."""
    case = cases[name]
    m = case.final_map()
    lab = m["labels"]
    iy, ix = np.argwhere(lab > 0)[len(np.argwhere(lab > 0)) // 2]
    x, y = float(m["map_xs"][ix]), float(m["map_ys"][iy])
    if case.mech.has_orientation:
        omegas = [case.pose(x, y, math.degrees(p))["omega"] for p in m["map_phis"]]
        assert np.mean(omegas) == pytest.approx(m["map_values"][iy, ix], rel=1e-9)
    else:
        assert case.pose(x, y)["omega"] == pytest.approx(m["map_values"][iy, ix], rel=1e-9)


@pytest.mark.parametrize("name", list(PRESETS))
def test_every_status_is_its_definition(cases, name):
    """A grid over the whole view: each answer's status against the API's values."""
    case = cases[name]
    x0, x1, y0, y1 = case.scene["extent"]
    phi = case.scene["start"].get("phi")
    seen = set()
    for x in np.linspace(x0, x1, 9):
        for y in np.linspace(y0, y1, 9):
            answer = case.pose(x, y, phi)
            _check(case, answer, case.radians(x, y, phi))
            seen.add(answer["status"])
    assert "ok" in seen, seen
    assert seen - {"ok"}, seen


def test_the_scene_is_the_final_workspaces(cases):
    for case in cases.values():
        final = case.get(f"/api/design/{case.id}")["final_workspaces"]
        s = case.scene
        assert len(s["workspaces"]) == len(final)
        for w, f in zip(s["workspaces"], final, strict=True):
            cells = sum(b - a for a, b, _ in w["runs"]) / s["step"]
            assert cells == pytest.approx(f["area_points"], abs=1e-6)
            # the outline is closed: every corner is the end of an even number of edges
            ends: dict = {}
            for x1, y1, x2, y2 in w["edges"]:
                for p in ((x1, y1), (x2, y2)):
                    key = (round(p[0] / s["step"] * 2), round(p[1] / s["step"] * 2))
                    ends[key] = ends.get(key, 0) + 1
            assert all(n % 2 == 0 for n in ends.values())


def test_leaving_the_workspace_is_shown(cases):
    far = cases["haply-2diy"]  # a five-bar: no inverse kinematics far away
    answer = far.pose(10.0, 10.0)
    assert answer["status"] == "outside"
    assert "no inverse kinematics" in answer["reason"]
    assert answer["drawing"] is None
    assert all(a["value"] is None and not a["within"] for a in answer["actuators"])
    assert answer["workspace"] is None
    assert answer["notes"]
    for name in ("rrr3-demo", "prr3-demo"):
        case = cases[name]
        answer = case.pose(1e3, 0.0, 0.0)
        assert answer["status"] in ("outside", "limit"), answer
        assert answer["reason"]
    rpr3 = cases["harris2010"]  # its legs reach anywhere: the stroke is what is left
    answer = rpr3.pose(40.0, 40.0, 45.0)
    assert answer["status"] == "limit"
    assert "d1 = " in answer["reason"]
    assert "outside [3, 10] in" in answer["reason"]
    answer = rpr3.pose(rpr3.scene["start"]["x"], rpr3.scene["start"]["y"], 170.0)
    assert any("orientation range" in n for n in answer["notes"])


def test_force_polygon_and_haptic_figures(cases):
    case = cases["haply-2diy"]
    assert case.scene["force"]
    assert case.scene["haptic"] == ["resolution", "force_resolution",
                                                             "inertia"]
    for x, y in _cells(case, 3, seed=2):
        answer = case.pose(x, y)
        pose = case.radians(x, y)
        limit = actuator_bounds(case.study)
        f = answer["force"]
        assert f["available"]
        assert f["unit"] == "N"
        np.testing.assert_allclose(f["polygon"], statics.force_polygon(case.mech, pose, limit),
                                   rtol=1e-12, atol=1e-12)
        assert f["isotropic"] == pytest.approx(statics.isotropic_force(case.mech, pose, limit))
        for v in f["polygon"]:  # each vertex: the largest force along its own direction
            assert math.hypot(*v) == pytest.approx(
                statics.max_force_along(case.mech, pose, v, limit), rel=1e-9)
        h = answer["haptic"]
        ref = haptics.haptic_figures(case.study, pose)
        assert h["position_resolution"] == pytest.approx(ref["position_resolution"], rel=1e-12)
        assert h["force_resolution"] == pytest.approx(ref["force_resolution"], rel=1e-12)
        assert h["apparent_mass"] == pytest.approx(ref["apparent_mass"], rel=1e-12)
    plain = cases["harris2010"]  # no actuator limits, no haptic layers: neither is answered
    answer = plain.pose(plain.scene["start"]["x"], plain.scene["start"]["y"], 45.0)
    assert "force" not in answer
    assert "haptic" not in answer
    assert not plain.scene["force"]
    assert plain.scene["haptic"] == []


# ------------------------------------------------------------------------- bad parameters
@pytest.mark.parametrize(("query", "name"), [
    ("y=1", "x"), ("x=1", "y"), ("x=abc&y=1", "x"), ("x=1&y=nan", "y"), ("x=inf&y=1", "x"),
    ("x=1&y=-Infinity", "y"), ("x=1e400&y=1", "x"), ("x=1e16&y=0", "x"), ("x=1&y=1&z=2", "z"),
    ("x=1&x=2&y=1", "x"), ("x=&y=1", "x"), ("x=1&y=1&phi=oops", "phi"),
])
def test_bad_query_parameters_are_400_naming_them(cases, query, name):
    case = cases["harris2010"]
    r = case.client.get(f"/api/design/{case.id}/pose?{query}")
    assert r.status_code == 400, r.text
    assert r.headers["content-type"].startswith("application/json")
    message = r.json()["error"]
    assert f"parameter {name}" in message or f"parameter {name!r}" in message, message


def test_phi_for_a_design_without_orientation_is_400(cases):
    case = cases["haply-2diy"]
    r = case.client.get(f"/api/design/{case.id}/pose?x=0&y=0.1&phi=3")
    assert r.status_code == 400
    assert "'phi'" in r.json()["error"]
    assert "no orientation" in r.json()["error"]


def test_bad_design_ids_keep_their_answers(cases):
    case = cases["harris2010"]
    assert case.client.get("/api/design/x1/pose?x=0&y=0").status_code == 422
    assert case.client.get("/api/design/99999999/pose?x=0&y=0").status_code == 404
    assert case.client.get("/api/design/99999999/scene").status_code == 404


def test_a_changed_run_answers_503(runs, tmp_path):
    run_dir = tmp_path / "run"
    shutil.copytree(runs["harris2010"], run_dir)
    client = _client(create_app(run_dir))
    i = int(client.get("/api/run").json()["run_result"][0]["design_id"])
    assert client.get(f"/api/design/{i}/pose?x=0&y=1&phi=45").status_code == 200
    (run_dir / "pareto.parquet").write_bytes(b"damaged")  # as samm report would refuse it
    for url in (f"/api/design/{i}/pose?x=0&y=1&phi=45", f"/api/design/{i}/scene"):
        r = client.get(url)
        assert r.status_code == 503, r.text


# ------------------------------------------------------------------------- in a browser
@pytest.mark.slow
def test_drag_the_handle_in_chromium(cases, runs):
    from _tools import chromium, require_or_skip

    try:
        from playwright import sync_api
    except ImportError:
        require_or_skip("Playwright is not installed (pip install playwright)")
    exe = chromium()
    if exe is None:
        require_or_skip("no Chromium binary (apt-get install chromium, or set SAMM_CHROMIUM)")
    pytest.importorskip("uvicorn")
    from samm.explorer.server import serve_background

    case = cases["harris2010"]
    args = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
            "--disable-component-update", "--disable-sync", "--no-first-run"]
    with serve_background(runs["harris2010"]) as srv, sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=args)
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.set_default_timeout(20_000)
        errors: list[str] = []
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.goto(srv.url)
        row = page.locator("#run-result tbody tr[data-row]").first
        row.wait_for()
        row.click()
        view = page.locator(f".pose-view[data-design='{case.id}']")
        view.wait_for()
        idle = f".pose-view[data-design='{case.id}'][data-pending='0'][data-status]"
        page.wait_for_selector(idle)
        svg = view.locator("svg.pose-svg")
        svg.scroll_into_view_if_needed()
        xmin, ymax, k, pad = (float(svg.get_attribute(a)) for a in
                              ("data-x-min", "data-y-max", "data-scale", "data-pad"))
        width = float(svg.get_attribute("viewBox").split()[2])

        def to_page(x, y):
            box = svg.bounding_box()
            s = box["width"] / width
            return box["x"] + (pad + (x - xmin) * k) * s, box["y"] + (pad + (ymax - y) * k) * s

        def to_study(px, py):
            box = svg.bounding_box()
            s = width / box["width"]
            return xmin + ((px - box["x"]) * s - pad) / k, ymax - ((py - box["y"]) * s - pad) / k

        def shown_pose():
            return [float(v) for v in view.get_attribute("data-pose").split()]

        def wait_changed(before):
            page.wait_for_function(
                "([sel, before]) => { const v = document.querySelector(sel);"
                " return v && v.dataset.pose !== before; }", arg=[idle, before])
            page.wait_for_selector(idle)

        def drag_to(x, y):
            before = view.get_attribute("data-pose")
            hb = view.locator("circle.pose-handle").bounding_box()
            page.mouse.move(hb["x"] + hb["width"] / 2, hb["y"] + hb["height"] / 2)
            page.mouse.down()
            tx, ty = to_page(x, y)
            page.mouse.move(tx, ty, steps=12)
            page.mouse.up()
            wait_changed(before)
            return tx, ty

        start = case.scene["start"]
        assert shown_pose()[:2] == pytest.approx([start["x"], start["y"]], abs=1e-9)
        # a cell of the largest workspace away from the start
        cells = [c for c in _cells(case, 40, seed=3)
                 if math.hypot(c[0] - start["x"], c[1] - start["y"]) > 4 * case.scene["step"]]
        x, y = cells[0]
        tx, ty = drag_to(x, y)
        px, py, phi = shown_pose()
        # where the mouse let go, in study coordinates (a pixel is 1/k of a length unit)
        ex, ey = to_study(tx, ty)
        assert (px, py) == pytest.approx((ex, ey), abs=1.5 / k)
        # the handle is drawn where the answer put it
        hb = view.locator("circle.pose-handle").bounding_box()
        hx, hy = to_study(hb["x"] + hb["width"] / 2, hb["y"] + hb["height"] / 2)
        assert (hx, hy) == pytest.approx((px, py), abs=0.75 / k)
        # the numbers shown are the API's at that pose
        pose = np.array([px, py, math.radians(phi)])
        q = case.mech.ik(pose)
        for a, v in zip(case.mech.actuators, q, strict=True):
            cell = view.locator(f"tr[data-actuator='{a.name}'] td.act-value")
            assert float(cell.get_attribute("data-value")) == pytest.approx(v, rel=1e-12)
            shown = float(cell.inner_text().split()[0])
            assert shown == pytest.approx(v, rel=1e-4)
        omega = case.mech.manipulability_at(pose)
        assert float(view.locator(".pose-omega").get_attribute("data-omega")) == \
            pytest.approx(omega, rel=1e-9)
        expected = case.pose(px, py, phi)
        assert view.get_attribute("data-status") == expected["status"] == "ok"
        # the wheel turns the plate by a degree a notch
        before = view.get_attribute("data-pose")
        svg.hover()
        page.mouse.wheel(0, -100)
        wait_changed(before)
        assert shown_pose()[2] == pytest.approx(phi + 1.0, abs=1e-9)
        # leaving the workspace: the far corner of the view
        x0, x1, y0, y1 = case.scene["extent"]
        drag_to(x0 + 0.01 * (x1 - x0), y1 - 0.01 * (y1 - y0))
        px, py, phi = shown_pose()
        expected = case.pose(px, py, phi)
        assert expected["status"] in ("outside", "limit")
        assert view.get_attribute("data-status") == expected["status"]
        status = view.locator(".pose-status")
        assert expected["status"] in status.get_attribute("class")
        assert status.inner_text().startswith(("outside the workspace", "beyond the actuator"))
        assert expected["status"] in view.locator("circle.pose-handle").get_attribute("class")
        assert view.locator("tr.outside").count() >= (1 if expected["status"] == "limit" else 0)
        assert errors == [], errors
        browser.close()
