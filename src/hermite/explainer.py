"""The interactive explainer: a web page served on this machine, every number from hermite.

``python -m hermite demo`` starts :func:`serve`: a small HTTP server on ``127.0.0.1`` that
serves one page (the files of ``hermite/explainer_static``) and a JSON API under ``/api/``
(:mod:`hermite._explainer_api`). The page draws; the server computes every curve, sample,
error and pose with the library. It needs no network and nothing beyond hermite's own
dependencies.

A local server is still reachable by every page the browser opens, so it defends itself:

- it binds to ``127.0.0.1`` only and answers only requests whose ``Host`` header names that
  address (or ``localhost``) and its port, so a rebound DNS name cannot reach it, and refuses a
  ``POST`` whose ``Origin`` is another site;
- it serves the packaged files by exact name (no path is ever joined from the request);
- it caps request bodies at :data:`MAX_BODY` bytes and curves at
  :data:`~hermite._explainer_api.MAX_POINTS` points;
- every bad request (malformed JSON, NaN or infinity, wrong shapes, unknown routes or methods)
  gets a 4xx status and ``{"error": "..."}`` naming the problem; an unexpected failure gets a
  500 of the same form, and the server goes on serving.

Examples
--------
>>> server = ExplainerServer(port=0)
>>> server.url.startswith("http://127.0.0.1:")
True
>>> server.server_close()
"""

from __future__ import annotations

import json
import os
import sys
import threading
import time
import webbrowser
from collections.abc import Callable
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from typing import Any
from urllib.parse import parse_qs, urlsplit

from hermite import _explainer_api as api
from hermite import _websocket as websocket

__all__ = ["MAX_BODY", "ExplainerServer", "serve", "warm_up"]

#: Largest request body taken, in bytes (a 64-point curve is about 5 KB of JSON).
MAX_BODY = 64 * 1024
IDLE_TIMEOUT = 30.0  # seconds a kept-alive connection may sit silent before it is closed
_CONTENT_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".png": "image/png",
    ".svg": "image/svg+xml",
    ".ico": "image/x-icon",
}
# The page loads only its own files; formulas are MathML, drawn by the browser itself.
_POLICY = (
    "default-src 'none'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
    "img-src 'self' data:; connect-src 'self'; base-uri 'none'; form-action 'none'; "
    "frame-ancestors 'none'"
)

_GET_ROUTES: dict[str, Callable[[], dict[str, Any]]] = {
    "/api/start": api.start,
    "/api/basis": api.basis,
}
_POST_ROUTES: dict[str, Callable[[Any], dict[str, Any]]] = {
    "/api/curve": api.curve,
    "/api/scrub": api.scrub,
    "/api/arclength": api.arclength,
    "/api/approximation": api.approximation,
    "/api/insert": api.insert,
}


def _static_files() -> dict[str, tuple[bytes, str]]:
    """The packaged page, by the path it is served at: ``{"/name": (content, type)}``."""
    folder = resources.files("hermite") / "explainer_static"
    files: dict[str, tuple[bytes, str]] = {}
    for entry in folder.iterdir():
        suffix = "." + entry.name.rpartition(".")[2]
        if entry.is_file() and suffix in _CONTENT_TYPES:
            files["/" + entry.name] = (entry.read_bytes(), _CONTENT_TYPES[suffix])
    if "/index.html" in files:
        files["/"] = files["/index.html"]
    return files


def _reject_constant(name: str) -> Any:
    raise api.ApiError(f"the request holds {name}: numbers must be finite")


def _parse_json(raw: bytes) -> Any:
    """A request body or message as JSON; NaN and infinities refused."""
    try:
        return json.loads(raw, parse_constant=_reject_constant)
    except api.ApiError:
        raise
    except (ValueError, RecursionError) as error:
        raise api.ApiError(f"the request body is not valid JSON: {error}") from None


class _Handler(BaseHTTPRequestHandler):
    """One connection: routes, checks, and answers in JSON."""

    server: ExplainerServer
    protocol_version = "HTTP/1.1"  # keep-alive: a drag is many small requests
    default_request_version = "HTTP/1.0"  # so a garbled request line still gets status and headers
    server_version = "hermite-explainer"
    sys_version = ""
    timeout = IDLE_TIMEOUT
    # headers and body leave in two writes; without this the second waits for the client's
    # delayed acknowledgement (40 ms on Linux)
    disable_nagle_algorithm = True

    def log_message(self, format: str, *args: Any) -> None:
        if self.server.verbose:
            super().log_message(format, *args)

    # every error, the base class's own (a bad request line, an unknown method) included,
    # goes out as JSON
    def send_error(self, code: int, message: str | None = None, explain: str | None = None) -> None:
        text = message or HTTPStatus(code).phrase
        self._send_json({"error": text}, code)

    def _send(self, body: bytes, content_type: str, status: int = 200) -> None:
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.send_header("Content-Security-Policy", _POLICY)
        if status >= 400:
            self.close_connection = True  # the rest of a bad request may still be unread
            self.send_header("Connection", "close")
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _send_json(self, payload: dict[str, Any], status: int = 200) -> None:
        body = json.dumps(payload, allow_nan=False, separators=(",", ":")).encode()
        self._send(body, "application/json", status)

    def _host_problem(self) -> str | None:
        host = self.headers.get("Host")
        if host not in self.server.hosts:
            return f"the Host header must be {self.server.hosts[0]}, got {host!r:.60}"
        origin = self.headers.get("Origin")
        if self.command == "POST" and origin is not None and origin not in self.server.origins:
            return f"requests from {origin!r:.60} are refused: the explainer serves its own page"
        return None

    def _compute(self, route: Callable[[], dict[str, Any]]) -> tuple[dict[str, Any], int]:
        """The answer and its status: 200, the 4xx of a bad request, or 500."""
        try:
            return route(), 200
        except api.ApiError as error:
            return {"error": str(error)}, error.status
        except Exception as error:  # the server outlives any request
            self.log_error("failed: %r", error)
            return {"error": f"the server failed: {type(error).__name__}"}, 500

    def _answer(self, route: Callable[[], dict[str, Any]]) -> None:
        self._send_json(*self._compute(route))

    def _serve_websocket(self) -> None:
        """``/api/ws``: the POST routes as JSON messages, for the page's drag updates.

        A message is ``{"id": ..., "route": "/api/curve", "body": {...}}``; the answer is
        ``{"id": ..., "status": 200, "answer": {...}}`` or ``{"id": ..., "status": 4xx,
        "error": "..."}``. Only the explainer's own page may connect (``Origin`` checked).
        """
        key = self.headers.get("Sec-WebSocket-Key")
        upgrade = self.headers.get("Upgrade", "").lower() == "websocket"
        if not upgrade or key is None or self.headers.get("Sec-WebSocket-Version") != "13":
            self._send_json({"error": "/api/ws takes a WebSocket (version 13) upgrade"}, 400)
            return
        if self.headers.get("Origin") not in self.server.origins:
            self._send_json({"error": "/api/ws is only for the explainer's own page"}, 403)
            return
        self.send_response(101)
        self.send_header("Upgrade", "websocket")
        self.send_header("Connection", "Upgrade")
        self.send_header("Sec-WebSocket-Accept", websocket.accept_key(key))
        self.end_headers()
        self.connection.settimeout(None)  # an open page may sit idle for hours
        self.close_connection = True
        while True:
            try:
                opcode, payload = websocket.read_message(self.rfile, self.wfile, MAX_BODY)
            except websocket.FrameError as error:
                reason = str(error).encode()[:120]
                websocket.write_frame(
                    self.wfile, websocket.CLOSE, error.code.to_bytes(2, "big") + reason
                )
                return
            except (EOFError, OSError):
                return
            if opcode == websocket.CLOSE:
                websocket.write_frame(self.wfile, websocket.CLOSE, payload[:2])
                return
            answer = self._message_answer(opcode, payload)
            body = json.dumps(answer, allow_nan=False, separators=(",", ":")).encode()
            websocket.write_frame(self.wfile, websocket.TEXT, body)

    def _message_answer(self, opcode: int, payload: bytes) -> dict[str, Any]:
        ident: Any = None

        def run() -> dict[str, Any]:
            nonlocal ident
            if opcode != websocket.TEXT:
                raise api.ApiError("messages must be text (JSON)")
            message = _parse_json(payload)
            if not isinstance(message, dict):
                raise api.ApiError("a message must be a JSON object")
            ident = message.get("id")
            path = message.get("route")
            route = _POST_ROUTES.get(path) if isinstance(path, str) else None
            if route is None:
                raise api.ApiError(f"no such route: {path!r:.80}", 404)
            return route(message.get("body"))

        answer, status = self._compute(run)
        if status == 200:
            return {"id": ident, "status": 200, "answer": answer}
        return {"id": ident, "status": status, **answer}

    def do_GET(self) -> None:
        problem = self._host_problem()
        if problem is not None:
            self._send_json({"error": problem}, 403)
            return
        parts = urlsplit(self.path)
        if parts.path == "/api/ws":
            self._serve_websocket()
        elif parts.path in _GET_ROUTES:
            self._answer(_GET_ROUTES[parts.path])
        elif parts.path == "/api/car":
            modes = parse_qs(parts.query).get("mode", [api.CAR_MODES[0]])
            self._answer(lambda: api.car(modes[-1]))
        elif parts.path in _POST_ROUTES:
            self._send_json({"error": f"{parts.path} takes POST, not GET"}, 405)
        elif parts.path in self.server.files:
            self._send(*self.server.files[parts.path])
        else:
            self._send_json({"error": f"no such page or route: {parts.path!r:.80}"}, 404)

    def do_HEAD(self) -> None:
        self.do_GET()

    def do_POST(self) -> None:
        problem = self._host_problem()
        if problem is not None:
            self._send_json({"error": problem}, 403)
            return
        path = urlsplit(self.path).path
        route = _POST_ROUTES.get(path)
        if route is None:
            known = path in _GET_ROUTES or path == "/api/car" or path in self.server.files
            status, text = (405, f"{path} takes GET") if known else (404, "no such route")
            self._send_json({"error": f"{text}: {path!r:.80}"}, status)
            return
        length = self.headers.get("Content-Length")
        if length is None or not length.isdigit():
            self._send_json({"error": "a POST needs a Content-Length header"}, 411)
            return
        if int(length) > MAX_BODY:
            self._send_json(
                {"error": f"the request body is too large: {length} bytes, at most {MAX_BODY}"}, 413
            )
            return
        raw = self.rfile.read(int(length))

        self._answer(lambda: route(_parse_json(raw)))

    def _refuse_method(self) -> None:
        self._send_json({"error": f"the method {self.command} is not allowed here"}, 405)

    def do_PUT(self) -> None:
        self._refuse_method()

    def do_DELETE(self) -> None:
        self._refuse_method()

    def do_PATCH(self) -> None:
        self._refuse_method()

    def do_OPTIONS(self) -> None:
        self._refuse_method()


class ExplainerServer(ThreadingHTTPServer):
    """The explainer's HTTP server, bound to ``127.0.0.1``.

    Parameters
    ----------
    port : int
        The port; 0 picks a free one.
    verbose : bool
        Log every request on standard error.

    Attributes
    ----------
    url : str
        ``http://127.0.0.1:PORT/``.
    hosts : tuple of str
        The ``Host`` headers it answers.
    """

    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, port: int = 0, *, verbose: bool = False) -> None:
        super().__init__(("127.0.0.1", port), _Handler)
        self.verbose = verbose
        self.port = int(self.server_address[1])
        self.hosts = (f"127.0.0.1:{self.port}", f"localhost:{self.port}")
        self.origins = tuple(f"http://{host}" for host in self.hosts)
        self.url = f"http://127.0.0.1:{self.port}/"
        self.files = _static_files()


def warm_up() -> float:
    """Answer every route once on the opening curve, so the page's first requests are quick.

    The first call compiles the kernels it needs (or loads them from numba's cache), in the
    order the page asks: the hero curve first, the car last. Returns the seconds it took.
    """
    began = time.perf_counter()
    opening = api.start()
    body = {"curve": opening["curve"], "samples": opening["samples"], "u": 0.5}
    api.curve(body)
    api.basis()
    api.scrub(body)
    api.arclength(body)
    api.approximation(body)
    api.insert({**body, "at": [0.5, 0.5], "radius": 0.0})
    for mode in api.CAR_MODES:
        api.car(mode)
    return time.perf_counter() - began


def _can_show_a_page() -> bool:
    """Whether ``webbrowser`` would open a graphical browser rather than a text one.

    On Linux with no display, ``webbrowser`` falls back to console browsers (lynx, w3m) that
    would take over the terminal the server prints to; ``$BROWSER`` is the user's own choice.
    """
    if os.environ.get("BROWSER") or not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def serve(
    port: int = 0,
    *,
    open_browser: bool = True,
    verbose: bool = False,
    on_ready: Callable[[ExplainerServer], None] | None = None,
) -> None:
    """Serve the explainer until Ctrl-C.

    Prints the URL on its own line, opens it in the default browser unless ``open_browser`` is
    false (or, on Linux, no display and no ``$BROWSER`` is set: then it says so), and compiles
    the API's kernels in the background (the page shows that it waits).

    Parameters
    ----------
    port : int
        The port; 0 (default) picks a free one.
    open_browser : bool
        Open the page in the default browser.
    verbose : bool
        Log every request.
    on_ready : callable, optional
        Called with the server once it listens (tests use it).
    """
    server = ExplainerServer(port, verbose=verbose)
    print("the hermite explainer is at", flush=True)
    print(server.url, flush=True)
    print("(Ctrl-C stops it)", flush=True)

    def compile_kernels() -> None:
        seconds = warm_up()
        if verbose:
            print(f"kernels ready in {seconds:.1f} s", flush=True)

    threading.Thread(target=compile_kernels, name="hermite-warm-up", daemon=True).start()
    if open_browser and _can_show_a_page():
        threading.Thread(target=webbrowser.open, args=(server.url,), daemon=True).start()
    elif open_browser:
        print("no display here: open the address above in a browser", flush=True)
    try:
        if on_ready is not None:
            on_ready(server)
        server.serve_forever()
    except KeyboardInterrupt:
        print("\nexplainer stopped", flush=True)
    finally:
        server.server_close()
