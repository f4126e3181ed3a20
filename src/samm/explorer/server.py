"""The explorer's server: a finished run directory served as a JSON API and a local web app.

:func:`create_app` wraps an :class:`~samm.explorer.state.ExplorerRun` (the run and the answers
computed on it, :mod:`samm.explorer.state`) in a FastAPI application:

=====================================  ===========================================================
``GET /``                              the app (``static/index.html``)
``GET /static/{name}``                 ``app.js``, ``pose.js``, ``app.css`` (a fixed set,
                                       held in memory)
``GET /api/run``                       summary, study, settings, names, the characteristics'
                                       labels and units (the page has none of its own), the
                                       run's ranked result
``GET /api/candidates``                the candidate columns the plots need (column-wise)
``POST /api/select``                   body: thresholds, objectives, deltas, method, weights;
                                       answer: rows of the post/Pareto/reduced sets, ranking
``GET /api/design/{id}``               the design's title, ``[mechanism]`` table, workspaces (sweep
                                       step from the run, final step re-mapped)
``GET /api/design/{id}/figure.png``    :func:`samm.plotting.plot_evaluation` at the final step
``GET /api/design/{id}/study.toml``    a study file of this design (download)
``GET /api/design/{id}/scene``         the design to scale over its final map's workspaces
                                       (:mod:`samm.explorer.pose`)
``GET /api/design/{id}/pose``          ``?x=&y=&phi=`` (degrees): linkage, actuators against
                                       their limits, ω and T, force polygon, haptic figures
                                       and a status (ok, outside, limit, singular) at the pose
=====================================  ===========================================================

Every error is JSON ``{"error": message}`` with a 4xx status for anything the client sent
(:class:`~samm.explorer.guard.ClientError`; the body limit, Host check and security headers are
:mod:`samm.explorer.guard`'s), 503 with ``samm report``'s message once the run's files changed
under the server (damaged, replaced, or selected again by a resume). The ranking of
``/api/select`` uses the candidates' characteristics at the sweep step (fast); the run's own
ranking (``smart.parquet``, re-mapped at the final step) is in ``/api/run``. :func:`serve`
serves the app until interrupted (what ``samm explore`` runs), :func:`serve_background` in a
thread (tests, benchmarks).

:class:`ExplorerRun`, :class:`ClientError`, :func:`allowed_hosts_for`, :func:`dumps` and
:func:`parse_body` are re-exported here from the modules that hold them.
"""

import logging
import socket
import sys
import threading
import time
from collections.abc import Sequence
from importlib import resources

from .guard import DEFAULT_HOST, DEFAULT_PORT, ClientError, allowed_hosts_for, dumps, parse_body
from .guard import SECURITY_HEADERS as _SECURITY_HEADERS
from .guard import is_loopback as _is_loopback
from .state import ExplorerRun

__all__ = ["BackgroundServer", "ClientError", "ExplorerRun", "allowed_hosts_for", "create_app",
           "serve", "serve_background"]

_log = logging.getLogger("samm.explorer")
_ASSETS = {"index.html": "text/html; charset=utf-8",
           "app.js": "text/javascript; charset=utf-8",
           "pose.js": "text/javascript; charset=utf-8",
           "app.css": "text/css; charset=utf-8"}


# ----------------------------------------------------------------------------------------------
# The web application
# ----------------------------------------------------------------------------------------------
def _assets() -> dict[str, bytes]:
    folder = resources.files("samm.explorer").joinpath("static")
    return {name: folder.joinpath(name).read_bytes() for name in _ASSETS}


def create_app(run_dir, *, allowed_hosts: list[str] | None = None):
    """The explorer's FastAPI application for one finished run directory.

    Parameters
    ----------
    run_dir : path-like
        A finished run (see :class:`ExplorerRun`).
    allowed_hosts : list of str, optional
        Host names the server answers to (a guard against DNS rebinding; a request with
        another Host header gets 400); any by default. :func:`serve` gives them from the
        address it binds to (:func:`allowed_hosts_for`).

    Returns
    -------
    fastapi.FastAPI

    Raises
    ------
    RunDirectoryError
        If ``run_dir`` is not a finished run.
    """
    from fastapi import FastAPI, Request
    from fastapi.exceptions import RequestValidationError
    from starlette.concurrency import run_in_threadpool
    from starlette.exceptions import HTTPException as StarletteHTTPException
    from starlette.middleware.gzip import GZipMiddleware
    from starlette.requests import ClientDisconnect
    from starlette.responses import Response

    from ..io.errors import RunDirectoryError

    run = ExplorerRun(run_dir)
    assets = _assets()
    app = FastAPI(title="samm explorer", docs_url=None, redoc_url=None, openapi_url=None)
    app.state.run = run
    app.add_middleware(GZipMiddleware, minimum_size=2048)
    if allowed_hosts is not None:
        from starlette.middleware.trustedhost import TrustedHostMiddleware

        app.add_middleware(TrustedHostMiddleware, allowed_hosts=list(allowed_hosts))

    def json_response(obj, status: int = 200, *, raw: bytes | None = None) -> Response:
        return Response(content=raw if raw is not None else dumps(obj), status_code=status,
                        media_type="application/json", headers=_SECURITY_HEADERS)

    def error(status: int, message: str) -> Response:
        return json_response({"error": message, "status": status}, status)

    @app.middleware("http")
    async def _run_unchanged(request: Request, call_next):
        # The run read at the start must still be the run on disk (one damage policy with
        # 'samm report'): a few stat calls per request; a changed file is checked again.
        if request.url.path.startswith("/api/"):
            try:
                run.check_unchanged()
            except RunDirectoryError as exc:
                return error(503, str(exc))
        return await call_next(request)

    @app.exception_handler(ClientError)
    async def _client_error(request, exc: ClientError):
        return error(exc.status, exc.message)

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(request, exc):
        if exc.status_code == 404:
            return error(404, f"not found: {request.url.path[:200]}")
        return error(exc.status_code, str(exc.detail))

    @app.exception_handler(RequestValidationError)
    async def _validation_error(request, exc):
        parts = []
        for e in exc.errors()[:5]:
            where = ".".join(str(x) for x in e.get("loc", ()))
            parts.append(f"{where}: {e.get('msg', 'invalid')}")
        return error(422, "invalid request: " + "; ".join(parts))

    @app.exception_handler(ValueError)
    async def _value_error(request, exc):  # the library's checks (ConfigError included)
        return error(422, str(exc))

    @app.exception_handler(Exception)
    async def _unexpected(request, exc):  # a bug, not the client's input: say so
        return error(500, f"internal error ({type(exc).__name__}): {exc}")

    def asset(name: str) -> Response:
        data = assets.get(name)
        if data is None:
            raise ClientError(404, f"not found: /static/{name[:100]}")
        return Response(content=data, media_type=_ASSETS[name], headers=_SECURITY_HEADERS)

    @app.get("/", include_in_schema=False)
    def index():
        return asset("index.html")

    @app.get("/static/{name}", include_in_schema=False)
    def static(name: str):
        return asset(name)

    @app.get("/api/run")
    def api_run():
        return json_response(run.run_info())

    @app.get("/api/candidates")
    def api_candidates():
        return json_response(None, raw=run.candidates_json())

    @app.exception_handler(ClientDisconnect)
    async def _disconnected(request, exc):  # the client went away mid-request: one line
        _log.warning("samm explore: client disconnected during %s %s", request.method,
                  request.url.path[:200])
        return Response(status_code=499)

    @app.post("/api/select")
    async def api_select(request: Request):
        body = parse_body(await request.body(), request.headers.get("content-type", ""))
        settings = run.parse_selection(body)
        result = await run_in_threadpool(run.select, settings)
        return json_response(result)

    @app.get("/api/design/{design_id}")
    def api_design(design_id: str):
        return json_response(run.design(run.design_id(design_id)))

    @app.get("/api/design/{design_id}/figure.png")
    def api_figure(design_id: str):
        png = run.figure_png(run.design_id(design_id))
        return Response(content=png, media_type="image/png",
                        headers={**_SECURITY_HEADERS, "Cache-Control": "max-age=3600"})

    @app.get("/api/design/{design_id}/study.toml")
    def api_study(design_id: str, selection: str | None = None):
        i = run.design_id(design_id)
        settings = None
        if selection is not None:  # the explorer's tuned settings, as /api/select takes them
            settings = run.parse_selection(parse_body(selection.encode("utf-8"),
                                                      "application/json"))
        text = run.study_toml(i, settings)
        return Response(content=text.encode("utf-8"), media_type="application/toml",
                        headers={**_SECURITY_HEADERS, "Content-Disposition":
                                 f'attachment; filename="{run.study_filename(i)}"'})

    @app.get("/api/design/{design_id}/scene")
    def api_scene(design_id: str):
        return json_response(run.pose_scene(run.design_id(design_id)))

    @app.get("/api/design/{design_id}/pose")
    def api_pose(design_id: str, request: Request):
        i = run.design_id(design_id)
        return json_response(run.pose_at(i, request.query_params.multi_items()))

    @app.get("/api/design/{design_id}/export.zip")
    async def api_export(design_id: str):
        i = run.design_id(design_id)
        data = await run_in_threadpool(run.export_zip, i)
        return Response(content=data, media_type="application/zip",
                        headers={**_SECURITY_HEADERS, "Content-Disposition":
                                 f'attachment; filename="{run.export_filename(i)}"'})

    return app


# ----------------------------------------------------------------------------------------------
# Serving
# ----------------------------------------------------------------------------------------------
def _bind(host: str, port: int) -> socket.socket:
    """A socket bound to ``host:port`` (port 0: any free one)."""
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ValueError(f"port must be an integer from 0 to 65535, got {port!r}")
    infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    infos.sort(key=lambda info: info[0] != socket.AF_INET)  # IPv4 first for "localhost"
    last: OSError | None = None
    for family, kind, proto, _, address in infos:
        sock = socket.socket(family, kind, proto)
        try:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            sock.bind(address)
        except OSError as exc:
            sock.close()
            last = exc
            continue
        sock.set_inheritable(True)
        return sock
    raise last or OSError(f"cannot bind to {host}:{port}")


def _url(sock: socket.socket) -> str:
    host, port = sock.getsockname()[:2]
    if host in ("0.0.0.0", "::"):
        host = "127.0.0.1" if sock.family == socket.AF_INET else "::1"
    if ":" in host:
        host = f"[{host}]"
    return f"http://{host}:{port}/"


def _server(run_dir, host: str, port: int, allowed_hosts: Sequence[str] = ()):
    import uvicorn

    loopback = _is_loopback(host)
    app = create_app(run_dir, allowed_hosts=allowed_hosts_for(host, allowed_hosts))
    sock = _bind(host, port)
    config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="off",
                            server_header=False)
    return uvicorn.Server(config), sock, loopback


def serve(run_dir, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT,
          open_browser: bool = False, allowed_hosts: Sequence[str] = ()) -> None:
    """Serve the explorer of ``run_dir`` until interrupted (what ``samm explore`` runs).

    Parameters
    ----------
    run_dir : path-like
        A finished run directory.
    host : str
        Address to listen on; loopback by default. Any other address is served with a warning
        on stderr (anyone who can reach it can use the explorer).
    port : int
        Port; 0 picks a free one. The URL is printed either way.
    open_browser : bool
        Open the URL in the default browser (:mod:`webbrowser`) once the server listens.
    allowed_hosts : sequence of str
        More Host names to answer to than :func:`allowed_hosts_for` gives (``"*"``: any).

    Raises
    ------
    RunDirectoryError
        If ``run_dir`` is not a finished run (before anything listens).
    OSError
        If the address cannot be bound (port in use, unknown host).
    """
    server, sock, loopback = _server(run_dir, host, port, allowed_hosts)
    url = _url(sock)
    if not loopback:
        print(f"samm explore: warning: listening on {host}, not on loopback: anyone who can"
              f" reach this machine on port {sock.getsockname()[1]} can use the explorer",
              file=sys.stderr, flush=True)
    print(f"samm explore: serving {run_dir} at {url} (Ctrl-C to stop)", flush=True)
    if open_browser:
        def opener():
            for _ in range(200):
                if server.started:
                    break
                time.sleep(0.05)
            import webbrowser

            webbrowser.open(url)

        threading.Thread(target=opener, daemon=True).start()
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()


class BackgroundServer:
    """A uvicorn server of the explorer in a daemon thread (for tests and benchmarks).

    Attributes
    ----------
    url : str
        The base URL, ending in ``/``.
    """

    def __init__(self, run_dir, host: str = "127.0.0.1", port: int = 0,
                 allowed_hosts: Sequence[str] = ()):
        self._server, self._sock, _ = _server(run_dir, host, port, allowed_hosts)
        self.url = _url(self._sock)
        self._thread = threading.Thread(target=self._server.run,
                                        kwargs={"sockets": [self._sock]}, daemon=True)
        self._thread.start()
        deadline = time.monotonic() + 30
        while not self._server.started:
            if not self._thread.is_alive() or time.monotonic() > deadline:
                self.close()
                raise RuntimeError("the explorer's server did not start")
            time.sleep(0.02)

    def close(self) -> None:
        """Stop the server and wait for its thread."""
        self._server.should_exit = True
        self._thread.join(timeout=10)
        self._sock.close()

    def __enter__(self) -> "BackgroundServer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def serve_background(run_dir, host: str = "127.0.0.1", port: int = 0,
                     allowed_hosts: Sequence[str] = ()) -> BackgroundServer:
    """Start :class:`BackgroundServer` (port 0: a free one); ``.url`` says where."""
    return BackgroundServer(run_dir, host, port, allowed_hosts)
