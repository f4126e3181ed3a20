"""The corpus of malformed inputs (tests/corpus/): every study file and explorer request body
in it gets the error its index names, and nothing else (no traceback, no other key)."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import pytest

from samm.errors import ConfigError
from samm.study import load_study

CORPUS = Path(__file__).parent / "corpus"
INDEX = json.loads((CORPUS / "index.json").read_text("utf-8"))
CASES = [("studies", name, spec) for name, spec in INDEX["studies"].items()] + \
        [("requests", name, spec) for name, spec in INDEX["requests"].items()]


def test_the_index_lists_every_file_of_the_corpus():
    for kind in ("studies", "requests"):
        on_disk = {p.name for p in (CORPUS / kind).iterdir()}
        assert on_disk == set(INDEX[kind]), kind


@pytest.fixture(scope="module")
def explorer(tmp_path_factory):
    pytest.importorskip("fastapi")
    pytest.importorskip("httpx")
    from samm.explorer import create_app
    from samm.runs import run_study

    out = tmp_path_factory.mktemp("corpus") / "run"
    run_study(load_study(overrides=["workspace.h_step=0.8", "design.q_step=2.2",
                                    "design.r_step=4.4"]), out, progress=False)
    with warnings.catch_warnings():  # starlette asks for httpx2 over httpx; either works
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient
    return TestClient(create_app(out), raise_server_exceptions=False)


@pytest.mark.parametrize(("kind", "name", "spec"), CASES, ids=[f"{k}/{n}" for k, n, _ in CASES])
def test_corpus(kind, name, spec, request):
    path = CORPUS / kind / name
    if kind == "studies":
        if spec["key"] is None:  # must load
            assert spec["says"] in load_study(path).name
            return
        with pytest.raises(ConfigError) as info:
            load_study(path)
        assert info.value.key == spec["key"], str(info.value)
        assert spec["says"] in str(info.value)
        assert "\n" not in str(info.value)
        if spec["key"] == "":  # about the file: names it
            assert str(path) in str(info.value)
        return
    client = request.getfixturevalue("explorer")
    r = client.post("/api/select", content=path.read_bytes(),
                    headers={"Content-Type": spec["content_type"]})
    assert r.status_code == spec["status"], r.text
    assert r.headers["content-type"] == "application/json"
    body = r.json()
    if spec["status"] == 200:
        assert "NaN" not in r.text
        assert "Infinity" not in r.text
        scores = [item["score"] for item in body["ranking"]]
        assert scores
        assert all(s is not None and math.isfinite(s) for s in scores)
        assert sorted(item["rank"] for item in body["ranking"]) == list(range(1, len(scores) + 1))
    else:
        assert spec["says"] in body["error"]
        assert body["status"] == spec["status"]
