"""Local HTTP server of the human baseline (stdlib ``ThreadingHTTPServer``).

Routes: ``GET /`` the page; ``POST /api/episode`` and ``POST /api/step`` with a JSON
object body (see :mod:`torchnav.human.app`). Answers are JSON; refused requests get a
4xx status and ``{"error": message}``: 400 malformed JSON or fields, 404 unknown route
or episode, 405 other methods, 409 replays and stale steps, 411 no Content-Length,
413 bodies over :data:`MAX_BODY` bytes, 415 a non-JSON content type. An unexpected
exception in a handler is logged and answered with 500; the server keeps serving.
It binds to 127.0.0.1 by default: the study runs on the participant's machine.

Example (not run here: it would open a socket)::

    server = make_server(HumanBaselineApp("results/human", protocol), port=8000)
    server.serve_forever()
"""

from __future__ import annotations

import json
import logging
import traceback
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

from torchnav.human.app import HttpError, HumanBaselineApp
from torchnav.human.page import PAGE

__all__ = ["MAX_BODY", "make_server"]

MAX_BODY = 4096
log = logging.getLogger("torchnav.human")

_SECURITY = {
    "Cache-Control": "no-store",
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "Content-Security-Policy": "default-src 'none'; img-src data:; style-src 'unsafe-inline'; "
                               "script-src 'unsafe-inline'; connect-src 'self'",
}


class _Handler(BaseHTTPRequestHandler):
    server_version = "torchnav-human/1"
    protocol_version = "HTTP/1.1"

    def log_message(self, fmt: str, *args) -> None:
        log.info("%s %s", self.address_string(), fmt % args)

    def _send(self, status: int, body: bytes, ctype: str) -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        for k, v in _SECURITY.items():
            self.send_header(k, v)
        if self.close_connection:
            self.send_header("Connection", "close")
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, status: int, data: dict) -> None:
        self._send(status, json.dumps(data).encode(), "application/json")

    def _error(self, status: int, message: str) -> None:
        self._json(status, {"error": message})

    def do_GET(self) -> None:  # noqa: N802 (http.server's naming)
        if self.path.split("?", 1)[0] in ("/", "/index.html"):
            self._send(200, PAGE.encode(), "text/html; charset=utf-8")
        else:
            self._error(404, "not found")

    def do_HEAD(self) -> None:  # noqa: N802
        self.do_GET()

    def _refuse_method(self) -> None:
        self.close_connection = True
        self._error(405, f"method {self.command} not allowed")

    def __getattr__(self, name: str):
        # any other method (PUT, DELETE, made-up ones) gets 405, not http.server's 501
        if name.startswith("do_"):
            return self._refuse_method
        raise AttributeError(name)

    def _body(self) -> dict:
        length = self.headers.get("Content-Length")
        if self.headers.get("Transfer-Encoding") or length is None:
            self.close_connection = True
            raise HttpError(411, "a Content-Length header is required")
        try:
            n = int(length)
        except ValueError:
            self.close_connection = True
            raise HttpError(400, "Content-Length is not an integer") from None
        if n < 0 or n > MAX_BODY:
            self.close_connection = True  # the body is not read: drop the connection
            raise HttpError(413, f"the body must be at most {MAX_BODY} bytes")
        ctype = self.headers.get("Content-Type", "application/json").split(";")[0].strip()
        raw = self.rfile.read(n)
        if ctype != "application/json":
            raise HttpError(415, "the body must be application/json")
        try:
            body = json.loads(raw.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
            raise HttpError(400, "the body is not valid JSON") from None
        if not isinstance(body, dict):
            raise HttpError(400, "the body must be a JSON object")
        return body

    def do_POST(self) -> None:  # noqa: N802
        app: HumanBaselineApp = self.server.app  # type: ignore[attr-defined]
        routes = {"/api/episode": app.episode, "/api/step": app.step}
        try:
            route = routes.get(self.path)
            body = self._body()
            if route is None:
                raise HttpError(404, "not found")
            self._json(200, route(body))
        except HttpError as e:
            self._error(e.status, e.message)
        except Exception:  # a bug, not the client's fault: log it and keep serving
            log.error("error serving %s:\n%s", self.path, traceback.format_exc())
            self.close_connection = True
            self._error(500, "internal error (logged by the server)")


def make_server(app: HumanBaselineApp, host: str = "127.0.0.1",
                port: int = 8000) -> ThreadingHTTPServer:
    """Return a bound (not yet serving) server for ``app``; ``port=0`` picks a free port."""
    server = ThreadingHTTPServer((host, port), _Handler)
    server.daemon_threads = True
    server.app = app  # type: ignore[attr-defined]
    return server
