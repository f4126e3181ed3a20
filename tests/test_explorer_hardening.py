"""Hardening of the explorer (issue 13, item 9): every loopback address works at its printed URL,
a non-loopback bind keeps a Host check (configurable), only application/json bodies are taken,
and a client that disconnects mid-request is logged in one line."""

from __future__ import annotations

import logging
import os
import signal
import socket
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

from samm.explorer import create_app
from samm.explorer.server import allowed_hosts_for, serve_background
from samm.runs import run_study
from samm.study import load_study

pytest.importorskip("fastapi", reason="the explorer needs fastapi (pip install samm[explore])")
httpx = pytest.importorskip("httpx", reason="the API tests need httpx")


def _test_client(app, **kwargs):
    with warnings.catch_warnings():  # starlette asks for httpx2 over httpx; either works
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient
    return TestClient(app, **kwargs)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("explorer-hardening") / "run"
    run_study(load_study(overrides=["workspace.h_step=0.8", "design.q_step=2.2",
                                    "design.r_step=4.4", f"name='{HOSTILE_NAME}'"]),
              out, progress=False)
    return out


HOSTILE_NAME = "../../evil/" + "n" * 300


def test_the_exported_study_file_name_is_safe(run_dir):
    client = _test_client(create_app(run_dir))
    design = client.get("/api/run").json()
    assert design["name"] == HOSTILE_NAME
    ranking = client.post("/api/select", json={}).json()["ranking"]
    r = client.get(f"/api/design/{ranking[0]['design_id']}/study.toml")
    assert r.status_code == 200
    disposition = r.headers["content-disposition"]
    filename = disposition.split('filename="', 1)[1].rstrip('"')
    assert filename == f"evil_{'n' * 59}-design-{ranking[0]['design_id']}.toml"


def _can_bind(host: str) -> bool:
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            s.bind((host, 0))
    except OSError:
        return False
    return True


def test_allowed_hosts_include_the_bound_address():
    assert "127.0.0.2" in allowed_hosts_for("127.0.0.2")
    assert "localhost" in allowed_hosts_for("127.0.0.2")
    lan = allowed_hosts_for("192.0.2.10", ["myhost.example"])
    assert {"192.0.2.10", "localhost", "127.0.0.1", socket.gethostname(),
            "myhost.example"} <= set(lan)
    assert "attacker.example" not in lan
    assert "0.0.0.0" not in allowed_hosts_for("0.0.0.0")


@pytest.mark.parametrize("host", ["127.0.0.2", "127.1.2.3"])
def test_any_loopback_address_works_at_its_printed_url(run_dir, host):
    if not _can_bind(host):
        pytest.skip(f"cannot bind to {host} here")
    with serve_background(run_dir, host=host) as server:
        assert server.url.startswith(f"http://{host}:")
        r = httpx.get(server.url + "api/run", timeout=10)
        assert r.status_code == 200, r.text
        r = httpx.get(server.url, timeout=10)
        assert r.status_code == 200
        r = httpx.get(server.url + "api/run", headers={"Host": "attacker.example"}, timeout=10)
        assert r.status_code == 400


def test_a_non_loopback_bind_checks_the_host_header(run_dir):
    with serve_background(run_dir, host="0.0.0.0", allowed_hosts=["samm.example"]) as server:
        url = server.url  # printed as the loopback address
        assert url.startswith("http://127.0.0.1:")
        port = url.rsplit(":", 1)[1].strip("/")
        assert httpx.get(url + "api/run", timeout=10).status_code == 200
        for host, status in ((f"samm.example:{port}", 200), (socket.gethostname(), 200),
                             ("attacker.example", 400), (f"evil.example:{port}", 400)):
            r = httpx.get(url + "api/run", headers={"Host": host}, timeout=10)
            assert r.status_code == status, host


def test_allow_any_host_with_a_star(run_dir):
    client = _test_client(create_app(run_dir, allowed_hosts=allowed_hosts_for("0.0.0.0",
                                                                              ["*"])))
    assert client.get("/api/run", headers={"Host": "anything.example"}).status_code == 200


@pytest.mark.parametrize(("content_type", "status"), [
    ("application/json", 200),
    ("application/json; charset=utf-8", 200),
    ("Application/JSON", 200),
    ("text/plain", 415),
    ("application/x-www-form-urlencoded", 415),
    ("multipart/form-data; boundary=x", 415),
    ("", 415),
])
def test_only_json_bodies_are_accepted(run_dir, content_type, status):
    client = _test_client(create_app(run_dir), raise_server_exceptions=False)
    r = client.post("/api/select", content=b'{"method": "smart"}',
                    headers={"Content-Type": content_type})
    assert r.status_code == status, r.text
    if status == 415:
        assert "application/json" in r.json()["error"]
    # an empty body (the defaults) needs no type
    assert client.post("/api/select", content=b"").status_code == 200


def test_a_client_disconnect_is_one_log_line(run_dir, caplog):
    with serve_background(run_dir) as server, caplog.at_level(logging.INFO):
        host, port = server.url[len("http://"):].strip("/").rsplit(":", 1)
        with socket.create_connection((host, int(port)), timeout=10) as s:
            s.sendall(b"POST /api/select HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                      b"Content-Type: application/json\r\nContent-Length: 1000\r\n\r\n{\"me")
            time.sleep(0.2)
        deadline = time.monotonic() + 10
        while not any("disconnected" in r.getMessage() for r in caplog.records):
            assert time.monotonic() < deadline, [r.getMessage() for r in caplog.records]
            time.sleep(0.05)
        # the server still answers
        assert httpx.get(server.url + "api/run", timeout=10).status_code == 200
    lines = [r for r in caplog.records if r.levelno >= logging.WARNING]
    assert [r.getMessage() for r in lines] == [
        "samm explore: client disconnected during POST /api/select"]
    assert all(r.exc_info is None for r in caplog.records)


@pytest.mark.slow
def test_ctrl_c_stops_samm_explore_quietly_with_130(run_dir):
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")}
    p = subprocess.Popen([sys.executable, "-m", "samm", "explore", str(run_dir), "--port", "0"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = p.stdout.readline()
        assert "serving" in line
        url = line.split(" at ", 1)[1].split()[0]
        deadline = time.monotonic() + 30
        while True:  # until the server answers at its URL
            try:
                if httpx.get(url + "api/run", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            assert time.monotonic() < deadline, "the explorer did not answer"
            time.sleep(0.05)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 130, err
    assert "Traceback" not in err
    assert err.strip().splitlines() == ["samm: interrupted"]
