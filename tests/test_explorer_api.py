"""The design explorer's JSON API (samm.explorer): every endpoint, the sets against
samm.selection, the export against ``samm evaluate``, malformed requests and path traversal."""

from __future__ import annotations

import asyncio
import json
import shutil
import warnings
from dataclasses import replace

import numpy as np
import pytest

from samm import selection as sel
from samm.cli import main
from samm.designs import design_space
from samm.explorer import create_app
from samm.explorer.server import ExplorerRun, _bind, _is_loopback, serve, serve_background
from samm.io.run import table_digests
from samm.io.store import RunDirectoryError
from samm.runs import run_study
from samm.study import load_study

pytest.importorskip("fastapi", reason="the explorer needs fastapi (pip install samm[explore])")
pytest.importorskip("httpx", reason="the API tests need httpx")
pq = pytest.importorskip("pyarrow.parquet")


def _test_client(app, **kwargs):
    with warnings.catch_warnings():  # starlette 1.x asks for httpx2 over httpx; either works
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient
    return TestClient(app, **kwargs)


# The objectives and normalization these tests check are pinned here, not taken from the preset.
SMALL = ["workspace.h_step=0.8", "design.q_step=2.2", "design.r_step=4.4",
         'selection.objectives=["area:max", "compactness:min", "mean:max", "std:min"]',
         "selection.normalize=true"]
OBJECTIVES = [sel.Objective("area", "max"), sel.Objective("compactness", "min"),
              sel.Objective("mean", "max"), sel.Objective("std", "min")]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("explorer") / "run"
    run_study(load_study(overrides=SMALL), out, progress=False)
    return out


@pytest.fixture(scope="module")
def app(run_dir):
    return create_app(run_dir)


@pytest.fixture(scope="module")
def client(app):
    return _test_client(app)


@pytest.fixture(scope="module")
def lenient(app):
    """A client that returns a 500 instead of raising, to check that none happens."""
    return _test_client(app, raise_server_exceptions=False)


@pytest.fixture(scope="module")
def columns(run_dir):
    table = pq.read_table(run_dir / "candidates.parquet")
    return {name: table.column(name).to_numpy() for name in table.column_names}


def _pairs(cols, rows=None):
    ids, ws = cols["design_id"], cols["workspace"]
    if rows is not None:
        ids, ws = np.asarray(ids)[rows], np.asarray(ws)[rows]
    return {(int(d), int(w)) for d, w in zip(ids, ws, strict=True)}


def _library(columns, thresholds, objectives=OBJECTIVES, method="smart", **options):
    """The sets as samm.selection computes them (rows of the candidate table)."""
    mask = sel.apply_thresholds(columns, thresholds)
    post = np.flatnonzero(mask)
    F = sel.objective_matrix({k: v[post] for k, v in columns.items()}, objectives)
    front = post[sel.pareto_front(F)]
    F_front = sel.objective_matrix({k: v[front] for k, v in columns.items()}, objectives)
    options = options or {"delta_t": 0.0245, "delta_r": 10.0}
    kept = front[sel.reduce_front(F_front, method, normalize=True, **options)]
    return post, front, kept


def _select(client, body):
    r = client.post("/api/select", json=body)
    assert r.status_code == 200, r.text
    return r.json()


# ------------------------------------------------------------------------------------ the app
def test_index_and_assets_are_local(client):
    r = client.get("/")
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("text/html")
    assert "/static/app.js" in r.text
    assert "/static/app.css" in r.text
    assert "default-src 'self'" in r.headers["content-security-policy"]
    for name, kind in (("app.js", "text/javascript"), ("app.css", "text/css"),
                       ("index.html", "text/html")):
        asset = client.get(f"/static/{name}")
        assert asset.status_code == 200
        assert asset.headers["content-type"].startswith(kind)
        text = asset.text.replace("http://www.w3.org/2000/svg", "")  # a namespace, not a fetch
        assert "http://" not in text, name
        assert "https://" not in text, name
    assert client.get("/docs").status_code == 404  # no Swagger UI from a CDN
    assert client.get("/openapi.json").status_code == 404


def test_run(client, run_dir):
    r = client.get("/api/run")
    assert r.status_code == 200
    info = r.json()
    summary = json.loads((run_dir / "summary.json").read_text())
    assert info["summary"]["counts"] == summary["counts"]
    assert info["name"] == "harris2010"
    assert {"area", "compactness", "mean", "std", "median"} <= set(info["characteristics"])
    assert info["design_variables"] == ["base_q_x", "base_r_x", "base_r_y"]
    assert [o["name"] for o in info["defaults"]["objectives"]] == [
        "area", "compactness", "mean", "std"]
    assert info["defaults"]["thresholds"] == {"area": {"min": 17.28, "max": None}}
    assert info["final_step"] == 0.3
    assert len(info["run_result"]) == summary["counts"]["smart"]
    assert [r["rank"] for r in info["run_result"]] == sorted(r["rank"] for r in info["run_result"])
    assert "final_area" in info["run_result"][0]


def test_candidates(client, columns):
    r = client.get("/api/candidates")
    assert r.status_code == 200
    data = r.json()
    n = len(columns["design_id"])
    assert data["n"] == n
    for name in ("design_id", "workspace", "area", "compactness", "mean", "std", "base_q_x"):
        assert len(data["columns"][name]) == n
    assert data["columns"]["design_id"] == columns["design_id"].tolist()
    np.testing.assert_allclose(data["columns"]["mean"], columns["mean"])


def test_the_run_sends_the_labels_and_units_of_the_characteristics(client):
    """The page has no table of labels of its own: /api/run carries them, from the registry."""
    info = client.get("/api/run").json()
    assert info["unit"] == "in"
    assert info["det_j_unit"] == "in"
    described = info["characteristic_info"]
    assert list(described) == info["characteristics"]
    assert described["area"]["axis_label"] == "area λ·s² (in²)"
    assert described["area"]["header"] == "area (in²)"
    assert described["area_points"]["unit"] == "pts"
    assert described["compactness"]["label"] == "compactness ζ = ρ²/λ"
    assert described["compactness"]["unit"] == ""
    assert described["mean"]["axis_label"] == "mean |ω| (in)"
    assert described["std"]["symbol"] == "σ"
    for name, c in described.items():
        assert c["name"] == name
        assert {"label", "short", "symbol", "unit", "axis_label", "header", "doc",
                "dimension", "dtype"} <= set(c)
    views = info["views"]
    assert set(views) == {"main", "card", "add_order"}
    for names in views.values():
        assert names
        assert set(names) <= set(info["characteristics"])


def test_a_run_in_mm_is_labelled_in_mm(tmp_path):
    out = tmp_path / "run"
    run_study(load_study(overrides=[*SMALL, "unit=mm"]), out, progress=False)
    client = _test_client(create_app(out))
    info = client.get("/api/run").json()
    assert info["unit"] == "mm"
    design = info["run_result"][0]["design_id"]
    exported = client.get(f"/api/design/{design}/study.toml").text
    assert 'unit = "mm"' in exported  # an exported design keeps the run's unit
    assert info["characteristic_info"]["area"]["axis_label"] == "area λ·s² (mm²)"
    assert info["characteristic_info"]["inscribed_radius"]["unit"] == "mm"
    assert info["characteristic_info"]["mean"]["unit"] == "mm"


# ------------------------------------------------------------------------------- selection
def test_default_selection_reproduces_the_run(client, run_dir, columns):
    res = _select(client, {})
    pareto = pq.read_table(run_dir / "pareto.parquet").to_pydict()
    smart = pq.read_table(run_dir / "smart.parquet").to_pydict()
    assert _pairs(columns, res["pareto"]) == _pairs(pareto)
    assert _pairs(columns, res["smart"]) == _pairs(smart)
    summary = json.loads((run_dir / "summary.json").read_text())["counts"]
    assert res["counts"]["post_threshold"] == summary["post_threshold"]
    assert res["counts"]["pareto"] == summary["pareto"] == len(res["pareto"])
    assert {(r["design_id"], r["workspace"]) for r in res["ranking"]} == _pairs(smart)
    assert [r["rank"] for r in res["ranking"]] == list(range(1, len(res["ranking"]) + 1))
    assert res["elapsed_ms"] >= 0
    # the defaults spelled out give the same answer
    info = client.get("/api/run").json()
    assert _select(client, info["defaults"])["pareto"] == res["pareto"]


def test_a_threshold_changes_the_sets_as_the_library_does(client, columns):
    default = _select(client, {})
    thresholds = {"area": {"min": 25.0}, "mean": {"max": 1.5}}
    res = _select(client, {"thresholds": thresholds})
    post, front, kept = _library(columns, {"area": (25.0, None), "mean": (None, 1.5)})
    assert res["post"] == post.tolist()
    assert res["pareto"] == front.tolist()
    assert sorted(res["smart"]) == sorted(kept.tolist())
    assert res["counts"]["post_threshold"] < default["counts"]["post_threshold"]
    assert res["pareto"] != default["pareto"]
    areas = columns["area"][res["post"]]
    assert areas.min() >= 25.0
    assert columns["mean"][res["post"]].max() <= 1.5
    # no thresholds at all: every candidate
    assert _select(client, {"thresholds": {}})["counts"]["post_threshold"] == len(columns["area"])


def test_objectives_methods_and_deltas_follow_the_library(client, columns):
    thr = {"area": (17.28, None)}
    objectives = [sel.Objective("area", "max"), sel.Objective("std", "min")]
    body = {"objectives": ["area:max", "std:min"], "method": "epsilon_box", "eps": 0.1}
    res = _select(client, body)
    _, front, kept = _library(columns, thr, objectives, "epsilon_box", eps=0.1)
    assert res["pareto"] == front.tolist()
    assert res["smart"] == kept.tolist()
    res = _select(client, {"method": "farthest_point", "k": 3})
    _, _, kept = _library(columns, thr, method="farthest_point", k=3)
    assert res["smart"] == kept.tolist()
    assert len(res["smart"]) == 3
    per = {"objectives": [{"name": "area", "direction": "max", "delta_t": 0.1, "delta_r": 1.0},
                          {"name": "compactness", "direction": "min", "delta_t": 0.0},
                          {"name": "mean", "direction": "max"}]}
    res = _select(client, per)
    objectives = OBJECTIVES[:3]
    _, _, kept = _library(columns, thr, objectives, delta_t=[0.1, 0.0, 0.0245],
                          delta_r=[1.0, 10.0, 10.0])
    assert res["smart"] == kept.tolist()
    assert res["settings"]["delta_t"] == [0.1, 0.0, 0.0245]
    best = _select(client, {"candidates": "best_per_design", "thresholds": {}})
    assert set(columns["workspace"][best["post"]].tolist()) == {0}


def test_weights_change_the_ranking(client, columns):
    plain = _select(client, {})
    heavy = _select(client, {"weights": {"std": 20.0}})
    assert sorted(r["row"] for r in plain["ranking"]) == sorted(r["row"] for r in heavy["ranking"])
    assert [r["row"] for r in plain["ranking"]] != [r["row"] for r in heavy["ranking"]]
    rows = np.array(heavy["smart"])
    values = {o.name: columns[o.name][rows] for o in OBJECTIVES}
    ratios, _, rank = sel.tradeoff_scores(values, OBJECTIVES, weights={"std": 20.0})
    expected = rows[np.argsort(rank, kind="stable")].tolist()
    assert [r["row"] for r in heavy["ranking"]] == expected
    assert heavy["ranking"][0]["score"] == pytest.approx(1.0)
    top = heavy["ranking"][0]
    j = int(np.flatnonzero(rows == top["row"])[0])
    assert top["ratios"]["std"] == pytest.approx(ratios["std"][j])
    # weights in the objective objects do the same
    inline = _select(client, {"objectives": [
        {"name": "area", "direction": "max"}, {"name": "compactness", "direction": "min"},
        {"name": "mean", "direction": "max"}, {"name": "std", "direction": "min",
                                                "weight": 20.0}]})
    assert [r["row"] for r in inline["ranking"]] == expected


def test_objectives_the_score_cannot_rank_still_give_the_sets(client):
    res = _select(client, {"objectives": ["y_min:min", "area:max"]})  # y_min < 0: no ratio
    assert res["counts"]["smart"] > 0
    assert res["ranking"] == []
    assert "trade-off" in res["ranking_note"]


def test_no_candidate_left(client):
    res = _select(client, {"thresholds": {"area": {"min": 1e6}}})
    assert res["counts"] == {"candidates": res["n"], "post_threshold": 0, "pareto": 0,
                             "smart": 0}
    assert res["ranking"] == []


# ---------------------------------------------------------------------------------- designs
def test_design(client, run_dir, columns):
    top = _select(client, {})["ranking"][0]
    d = top["design_id"]
    r = client.get(f"/api/design/{d}")
    assert r.status_code == 200
    info = r.json()
    space = design_space(load_study(overrides=SMALL))
    assert info["mechanism"] == space.table(d)
    rows = np.flatnonzero(columns["design_id"] == d)
    assert [w["row"] for w in info["workspaces"]] == rows.tolist()
    assert info["workspaces"][0]["area"] == pytest.approx(columns["area"][rows[0]])
    assert info["final_step"] == 0.3
    assert len(info["final_workspaces"]) >= 1
    assert info["final_workspaces"][0]["area_points"] > 0


def test_figure_png(client):
    r = client.get("/api/design/3/figure.png")
    assert r.status_code == 200
    assert r.headers["content-type"] == "image/png"
    assert r.content.startswith(b"\x89PNG\r\n\x1a\n")
    assert len(r.content) > 10_000
    assert client.get("/api/design/3/figure.png").content == r.content  # cached


def test_export_is_a_study_that_evaluate_and_fk_accept(client, tmp_path, capsys):
    d = _select(client, {})["ranking"][0]["design_id"]
    r = client.get(f"/api/design/{d}/study.toml")
    assert r.status_code == 200
    assert r.headers["content-disposition"] == f'attachment; filename="harris2010-design-{d}.toml"'
    path = tmp_path / "design.toml"
    path.write_bytes(r.content)
    study = load_study(path)
    space = design_space(load_study(overrides=SMALL))
    assert study.mechanism.to_table() == space.table(d)
    assert study.design.to_table() == {}
    assert "[design]" not in r.text
    capsys.readouterr()
    assert main(["evaluate", str(path), "--json", "--step", "0.8"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["design"] == space.table(d)
    assert len(out["workspaces"]) >= 1
    assert main(["fk", str(path), "--lengths", "6", "7", "8", "--json"]) == 0
    assert "solutions" in json.loads(capsys.readouterr().out)


def test_the_export_zip_holds_the_parts(client, run_dir):
    """The zip carries the parts list, the hole table and the parts JSON: the parts of the
    design's sheet (samm.exports.parts), in the run's unit."""
    import csv
    import io
    import zipfile

    from samm.exports import design_parts, design_sheet

    d = _select(client, {})["ranking"][0]["design_id"]
    r = client.get(f"/api/design/{d}/export.zip")
    assert r.status_code == 200, r.text
    z = zipfile.ZipFile(io.BytesIO(r.content))
    stem = f"design-{d}"
    assert {f"{stem}-parts.csv", f"{stem}-holes.csv", f"{stem}-parts.json"} <= set(z.namelist())
    sheet, mech, _ = design_sheet(run_dir, d)
    doc = json.loads(z.read(f"{stem}-parts.json"))
    assert doc["parts"] == [p.to_dict() for p in design_parts(sheet, mech)]
    assert doc["joint_diameter"] is None  # the run's study has no [build] table
    rows = list(csv.DictReader(io.StringIO(z.read(f"{stem}-parts.csv").decode("utf-8"))))
    assert [(row["part"], int(row["quantity"])) for row in rows] == [
        ("base plate", 1), ("moving plate", 1), ("leg", 3)]
    assert {row["unit"] for row in rows} == {"in"}
    # and the design's kinematics as C code (issue 29, item 4), the same as samm export's
    from samm.exports.ccode import c_sources

    code = c_sources(mech, study=sheet["study"], design_id=sheet["design_id"],
                     unit=sheet["unit"], description=sheet["description"])
    for name, text in code.items():
        assert z.read(name) == text


# ------------------------------------------------------------------------------- bad input
BAD_BODIES = [
    ("{", 400), ("{'a': 1}", 400), ("[1, 2]", 422), ('"text"', 422), ("42", 422),
    ("null", 422), ("[" * 100_000 + "]" * 100_000, 400), (b"\xff\xfe{", 400),
    ('{"nope": 1}', 422),
    ('{"thresholds": []}', 422),
    ('{"thresholds": {"volume": {"min": 1}}}', 422),
    ('{"thresholds": {"area": 5}}', 422),
    ('{"thresholds": {"area": {"low": 5}}}', 422),
    ('{"thresholds": {"area": {"min": "5"}}}', 422),
    ('{"thresholds": {"area": {"min": true}}}', 422),
    ('{"thresholds": {"area": {"min": NaN}}}', 422),
    ('{"thresholds": {"area": {"max": Infinity}}}', 422),
    ('{"thresholds": {"area": {"min": 1e999}}}', 422),
    ('{"thresholds": {"area": {"min": 10, "max": 5}}}', 422),
    ('{"objectives": []}', 422), ('{"objectives": "area:max"}', 422),
    ('{"objectives": ["area"]}', 422), ('{"objectives": ["area:up"]}', 422),
    ('{"objectives": ["volume:max"]}', 422), ('{"objectives": [3]}', 422),
    ('{"objectives": ["area:max", "area:min"]}', 422),
    ('{"objectives": [{"direction": "max"}]}', 422),
    ('{"objectives": [{"name": "area", "direction": "max", "colour": 1}]}', 422),
    ('{"objectives": [{"name": "area", "delta_t": -0.1}]}', 422),
    ('{"objectives": [{"name": "area", "weight": -1}]}', 422),
    ('{"delta_t": -1}', 422), ('{"delta_r": -0.5}', 422), ('{"delta_t": "small"}', 422),
    ('{"delta_t": [0.1, 0.1]}', 422), ('{"delta_t": [0.1, 0.1, 0.1, -0.1]}', 422),
    ('{"method": "kmeans"}', 422), ('{"method": 3}', 422),
    ('{"normalize": "yes"}', 422), ('{"normalize": 1}', 422),
    ('{"eps": 0}', 422), ('{"eps": -1}', 422), ('{"eps": [0.1]}', 422),
    ('{"k": 0}', 422), ('{"k": 2.5}', 422), ('{"k": "8"}', 422), ('{"k": true}', 422),
    ('{"k": 1000000000}', 422),
    ('{"weights": [1, 2]}', 422), ('{"weights": {"volume": 1}}', 422),
    ('{"weights": {"median": 1}}', 422), ('{"weights": {"area": "heavy"}}', 422),
    ('{"weights": {"area": -2}}', 422),
    ('{"weights": {"area": 0, "compactness": 0, "mean": 0, "std": 0}}', 422),
    ('{"candidates": "some"}', 422),
]


@pytest.mark.parametrize(("body", "status"), BAD_BODIES,
                         ids=[f"body{i}" for i in range(len(BAD_BODIES))])
def test_malformed_selections_are_4xx_with_a_message(lenient, body, status):
    r = lenient.post("/api/select", content=body, headers={"Content-Type": "application/json"})
    assert r.status_code == status, r.text
    message = r.json()["error"]
    assert isinstance(message, str)
    assert len(message) > 10


def test_oversized_body(lenient):
    r = lenient.post("/api/select", content=b"{" + b" " * (2 << 20) + b"}")
    assert r.status_code == 413
    assert "larger" in r.json()["error"]


def test_messages_name_the_problem(lenient):
    def error(body):
        return lenient.post("/api/select", json=body).json()["error"]

    assert "volume" in error({"thresholds": {"volume": {"min": 1}}})
    assert "area" in error({"thresholds": {"area": {"min": 10, "max": 5}}})
    assert "delta_t" in error({"delta_t": -1})
    assert "kmeans" in error({"method": "kmeans"})
    assert "must be >= 0" in error({"objectives": [{"name": "std", "delta_r": -2}]})


@pytest.mark.parametrize(("design", "status"), [
    ("abc", 422), ("-1", 422), ("1.5", 422), ("1e3", 422), ("0x10", 422), ("%201", 422),
    ("1%20", 422), ("%00", 422), ("9" * 40, 422), ("999999", 404), ("100000000000", 404),
    ("%2e%2e", 422),
])
@pytest.mark.parametrize("suffix", ["", "/figure.png", "/study.toml"])
def test_bad_design_ids(lenient, design, status, suffix):
    r = lenient.get(f"/api/design/{design}{suffix}")
    assert r.status_code == status, r.text
    assert r.headers["content-type"] == "application/json"
    assert "design" in r.json()["error"]


def test_wrong_methods_and_unknown_paths(lenient):
    for method, path in (("GET", "/api/select"), ("POST", "/api/run"),
                         ("DELETE", "/api/design/1"), ("PUT", "/static/app.js")):
        r = lenient.request(method, path)
        assert r.status_code == 405, (method, path)
        assert r.json()["error"]
    for path in ("/api", "/api/nothing", "/api/design", "/api/design/1/other.png", "/index.php"):
        r = lenient.get(path)
        assert r.status_code == 404
        assert "not found" in r.json()["error"]


TRAVERSAL = [
    "/static/../../etc/passwd", "/static/..%2F..%2Fetc%2Fpasswd",
    "/static/%2e%2e/%2e%2e/etc/passwd", "/static/%2e%2e%2f%2e%2e%2fetc%2fpasswd",
    "/static/%252e%252e%252fetc%252fpasswd", "/static/..%5c..%5cetc%5cpasswd",
    "/static/.%2e/.%2e/etc/passwd", "/static//etc/passwd", "/static/%2Fetc%2Fpasswd",
    "/static/app.js/../../../etc/passwd", "/static/app.js%00",
    "/static/%2e", "/static/", "/..%2f..%2fetc%2fpasswd", "/%2e%2e/%2e%2e/etc/passwd",
    "/static/manifest.json", "/static/summary.json", "/static/candidates.parquet",
    "/static/../manifest.json", "/static/..%2fserver.py", "/static/..%2f__init__.py",
    "/static/%c0%ae%c0%ae/etc/passwd", "/api/design/1/../../../../etc/passwd",
]


@pytest.mark.parametrize("path", TRAVERSAL)
def test_traversal_is_404(lenient, path):
    r = lenient.get(path)
    assert r.status_code == 404, r.text
    assert "root:" not in r.text
    assert "import" not in r.text


def _raw_get(app, path: str) -> tuple[int, bytes]:
    """GET a literal path through the ASGI app, without a client normalizing it."""
    messages = []

    async def receive():
        return {"type": "http.request", "body": b"", "more_body": False}

    async def send(message):
        messages.append(message)

    scope = {"type": "http", "asgi": {"version": "3.0"}, "http_version": "1.1", "method": "GET",
             "scheme": "http", "path": path, "raw_path": path.encode("latin-1"),
             "root_path": "", "query_string": b"", "headers": [(b"host", b"testserver")],
             "client": ("127.0.0.1", 1), "server": ("testserver", 80)}
    asyncio.run(app(scope, receive, send))
    status = next(m["status"] for m in messages if m["type"] == "http.response.start")
    body = b"".join(m.get("body", b"") for m in messages if m["type"] == "http.response.body")
    return status, body


@pytest.mark.parametrize("path", ["/static/../../etc/passwd", "/static/../server.py",
                                  "/static/..\\..\\etc\\passwd", "/static/../../../../../etc",
                                  "/static/./app.js/..", "/../etc/passwd", "/static/..",
                                  "/static/."])
def test_literal_dot_segments_are_404(app, path):
    status, body = _raw_get(app, path)
    assert status == 404
    assert b"root:" not in body
    assert _raw_get(app, "/static/app.css")[0] == 200


# ---------------------------------------------------------------------------- the run itself
def test_refuses_what_is_not_a_finished_run(tmp_path, run_dir):
    with pytest.raises(RunDirectoryError, match="does not exist"):
        ExplorerRun(tmp_path / "missing")
    with pytest.raises(RunDirectoryError, match="not a finished samm run"):
        create_app(tmp_path)
    (tmp_path / "file").write_text("x")
    with pytest.raises(RunDirectoryError, match="not a directory"):
        create_app(tmp_path / "file")
    broken = tmp_path / "broken"
    shutil.copytree(run_dir, broken)
    manifest = json.loads((broken / "manifest.json").read_text())
    (broken / "manifest.json").write_text(json.dumps({**manifest, "finished": []}))
    with pytest.raises(RunDirectoryError, match="not finished"):
        create_app(broken)
    (broken / "manifest.json").write_text("{not json")
    with pytest.raises(RunDirectoryError, match=r"manifest\.json"):
        create_app(broken)
    (broken / "manifest.json").write_text(json.dumps(manifest))
    (broken / "smart.parquet").unlink()
    with pytest.raises(RunDirectoryError, match=r"smart\.parquet"):
        create_app(broken)
    with pytest.raises(RunDirectoryError):
        serve(tmp_path, port=0)  # refuses before listening


def test_a_large_synthetic_table(tmp_path, run_dir, columns):
    """About 10^4 candidates (the sweep's rows repeated, jittered): the API still agrees with the
    library. Its latency is measured by benchmarks/bench_explorer.py, not asserted here."""
    import pyarrow as pa

    big = tmp_path / "big"
    shutil.copytree(run_dir, big)
    reps = -(-10_000 // len(columns["area"]))
    rng = np.random.default_rng(7)
    tiled = {k: np.tile(v, reps) for k, v in columns.items()}
    for name in ("area", "compactness", "mean", "std"):
        tiled[name] = tiled[name] * rng.uniform(0.9, 1.1, tiled[name].size)
    pq.write_table(pa.table(tiled), big / "candidates.parquet")
    summary = json.loads((big / "summary.json").read_text())  # a table this test made
    summary["tables"] = table_digests(big)
    (big / "summary.json").write_text(json.dumps(summary))
    client = _test_client(create_app(big))
    res = _select(client, {"thresholds": {"area": {"min": 20}}})
    assert res["n"] >= 10_000
    _, front, kept = _library(tiled, {"area": (20.0, None)})
    assert res["pareto"] == front.tolist()
    assert sorted(res["smart"]) == sorted(kept.tolist())


# ------------------------------------------------------------------------------- serving
def test_loopback_and_binding():
    for host in ("127.0.0.1", "localhost", "::1"):
        assert _is_loopback(host)
    assert not _is_loopback("0.0.0.0")
    assert not _is_loopback("192.168.1.2")
    sock = _bind("127.0.0.1", 0)
    try:
        sock.listen()
        port = sock.getsockname()[1]
        assert port > 0
        with pytest.raises(OSError, match="in use"):
            _bind("127.0.0.1", port).close()
    finally:
        sock.close()
    with pytest.raises(ValueError, match="port"):
        _bind("127.0.0.1", 70000)


def test_real_server_answers_loopback_names_only(run_dir):
    import httpx

    with serve_background(run_dir) as server:
        assert server.url.startswith("http://127.0.0.1:")
        r = httpx.get(server.url + "api/run", timeout=10)
        assert r.status_code == 200
        assert r.json()["name"] == "harris2010"
        port = server.url.rsplit(":", 1)[1].strip("/")
        r = httpx.get(server.url + "api/run", headers={"Host": f"localhost:{port}"}, timeout=10)
        assert r.status_code == 200
        r = httpx.get(server.url + "api/run", headers={"Host": "attacker.example"}, timeout=10)
        assert r.status_code == 400  # DNS rebinding guard


def test_cli_refuses_a_directory_that_is_not_a_run(tmp_path, capsys):
    # as 'samm report' refuses it (issue 30: one damage policy): exit status 1, one line
    assert main(["explore", str(tmp_path), "--port", "0"]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"samm: error: {tmp_path}: is not a finished samm run")


# ------------------------------------------------------------- one source of the settings
SAME_AS_CONFIG = [
    {"colour": 1}, {"candidates": "some"}, {"candidates": 3}, {"thresholds": []},
    {"thresholds": {"volume": {"min": 1}}}, {"thresholds": {"area": 5}},
    {"thresholds": {"area": {"least": 5}}}, {"thresholds": {"area": {"min": "5"}}},
    {"thresholds": {"area": {"min": 5, "max": 1}}}, {"objectives": []},
    {"objectives": "area:max"}, {"objectives": ["area:up"]}, {"objectives": [3]},
    {"objectives": ["area:max", "area:min"]}, {"method": "kmeans"}, {"delta_t": -0.1},
    {"delta_t": [0.1, 0.2]}, {"delta_r": [0.1, 0.2, 0.3, -1]}, {"eps": 0}, {"eps": [0.1]},
    {"normalize": 1}, {"k": 0}, {"k": 2.5}, {"weights": [1, 2]}, {"weights": {"median": 1}},
    {"weights": {"area": "heavy"}}, {"weights": {"area": -1}},
    {"weights": {"area": 0, "compactness": 0, "mean": 0, "std": 0}},
]


@pytest.mark.parametrize("table", SAME_AS_CONFIG,
                         ids=[f"same{i}" for i in range(len(SAME_AS_CONFIG))])
def test_the_explorer_and_config_give_identical_errors(lenient, run_dir, table):
    from samm.errors import ConfigError
    from samm.study import study_from_tables

    tables = json.loads((run_dir / "manifest.json").read_text())["study"]
    with pytest.raises(ConfigError) as info:
        study_from_tables({**tables, "selection": table})
    r = lenient.post("/api/select", json=table)
    assert r.status_code == 422, r.text
    assert r.json()["error"] == str(info.value)


def test_requests_become_selection_settings(app):
    run = app.state.run
    assert run.defaults == load_study(overrides=SMALL).selection_settings
    parsed = run.parse_selection({})
    assert isinstance(parsed, sel.SelectionSettings)
    assert parsed.per_objective("delta_t") == run.defaults.per_objective("delta_t")
    assert parsed.delta_t == (0.0245,) * 4  # the explorer answers one value per objective
    assert replace(parsed, delta_t=0.0245, delta_r=10.0) == run.defaults
    spelled = run.parse_selection(run.default_request())  # every weight spelled out: 1
    assert spelled.weights_by_name == {"area": 1.0, "compactness": 1.0, "mean": 1.0, "std": 1.0}
    assert replace(spelled, weights=()) == parsed
    # a null bound is an open side; both null: no threshold
    assert run.parse_selection({"thresholds": {"area": {"min": None, "max": 5.0},
                                               "std": {"min": None}}}).bounds() == {
        "area": (None, 5.0)}
    # objects: their values win, a new objective gets the [selection] defaults
    s = run.parse_selection({"objectives": [
        {"name": "mean", "direction": "max", "weight": 2.0},
        {"name": "y_min", "direction": "min", "delta_t": 0.3}]})
    assert s.objective_names == ("mean", "y_min")
    assert s.delta_t == (0.0245, 0.3)
    assert s.delta_r == (10.0, 10.0)
    assert s.weights_by_name == {"mean": 2.0}
    # the explorer's own forms keep their own messages
    with pytest.raises(sel_client_error(), match=r"objectives\[0\]\.delta_r = -2: must be >= 0"):
        run.parse_selection({"objectives": [{"name": "std", "delta_r": -2}]})
    with pytest.raises(sel_client_error(), match="at most 100000"):
        run.parse_selection({"k": 100_001})


def sel_client_error():
    from samm.explorer import ClientError

    return ClientError


def test_run_info_takes_methods_and_objective_defaults_from_the_settings(client):
    info = client.get("/api/run").json()
    assert info["methods"] == list(sel.METHODS)
    default = sel.SelectionSettings()
    assert info["objective_defaults"] == {"delta_t": default.delta_t,
                                          "delta_r": default.delta_r, "weight": 1.0}
