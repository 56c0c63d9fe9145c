"""Local HTTP server of the human baseline (stdlib ``ThreadingHTTPServer``).

Routes: ``GET /`` the page; ``POST /api/participant``, ``/api/episode`` and
``/api/step`` with a JSON object body (see :mod:`torchnav.human.app`). Answers are
JSON; refused requests get a 4xx status and ``{"error": message}``, malformed request
lines too: 400 malformed JSON, fields or request line, 403 a foreign ``Host`` or
``Origin`` (another web page, DNS rebinding) or an evaluation not open yet, 404 unknown
route or episode, 405 other methods, 408 a body that does not arrive, 409 replays and
stale steps, 411 no Content-Length, 413 bodies over :data:`MAX_BODY` bytes, 414 long
request lines, 415 a POST that is not ``application/json``, 505 unknown HTTP versions.
An unexpected exception in a handler is logged and answered with 500; a client that
leaves mid-answer is logged in one line; the server keeps serving. Connections idle for
``idle_timeout`` seconds are closed, and idle participants' envs released
(:meth:`HumanBaselineApp.release_idle`). It binds to 127.0.0.1 by default: the study
runs on the participant's machine.

Example (not run here: it would open a socket)::

    server = make_server(HumanBaselineApp("results/human", protocol), port=8000)
    server.serve_forever()
"""

from __future__ import annotations

import json
import logging
import socket
import sys
import traceback
from collections.abc import Iterable
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

from torchnav.human.app import HttpError, HumanBaselineApp
from torchnav.human.page import PAGE

__all__ = ["MAX_BODY", "StudyServer", "make_server"]

MAX_BODY = 4096
log = logging.getLogger("torchnav.human")

_SECURITY = {
    "Cache-Control": "no-store",
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "Content-Security-Policy": "default-src 'none'; img-src data:; style-src 'unsafe-inline'; "
                               "script-src 'unsafe-inline'; connect-src 'self'",
}
_LOOPBACK = ("127.0.0.1", "localhost", "[::1]")
_GONE = (ConnectionError, TimeoutError)  # the client left or went silent


class _Handler(BaseHTTPRequestHandler):
    server_version = "torchnav-human/1"
    protocol_version = "HTTP/1.1"
    server: StudyServer

    def setup(self) -> None:
        self.timeout = self.server.idle_timeout  # socket timeout of this connection
        super().setup()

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

    def send_error(self, code: int, message: str | None = None,
                   explain: str | None = None) -> None:
        """http.server's own refusals (request line, version, headers) as JSON too."""
        self.close_connection = True
        if self.request_version == "HTTP/0.9":  # a garbled line: answer with a status line
            self.request_version = "HTTP/1.0"
        self._error(code, message or self.responses.get(code, ("error",))[0])

    def parse_request(self) -> bool:
        if not super().parse_request():
            return False
        problem = self.server.foreign(self.headers.get("Host"), self.headers.get("Origin"))
        if problem:
            self.close_connection = True
            self._error(403, problem)
            return False
        return True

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
        ctype = self.headers.get("Content-Type", "").split(";")[0].strip().lower()
        try:
            raw = self.rfile.read(n)
        except TimeoutError:
            self.close_connection = True
            raise HttpError(408, "the body did not arrive in time") from None
        if ctype != "application/json":
            raise HttpError(415, "the body must be sent as Content-Type: application/json")
        try:
            body = json.loads(raw.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
            raise HttpError(400, "the body is not valid JSON") from None
        if not isinstance(body, dict):
            raise HttpError(400, "the body must be a JSON object")
        return body

    def do_POST(self) -> None:  # noqa: N802
        app = self.server.app
        routes = {"/api/participant": app.participant, "/api/episode": app.episode,
                  "/api/step": app.step}
        try:
            route = routes.get(self.path)
            body = self._body()
            if route is None:
                raise HttpError(404, "not found")
            self._json(200, route(body))
        except HttpError as e:
            self._error(e.status, e.message)
        except _GONE:
            raise  # the client left: StudyServer.handle_error logs one line
        except Exception:  # a bug, not the client's fault: log it and keep serving
            log.error("error serving %s:\n%s", self.path, traceback.format_exc())
            self.close_connection = True
            self._error(500, "internal error (logged by the server)")


class StudyServer(ThreadingHTTPServer):
    """The study's HTTP server: ``app``, the allowed ``Host`` names, idle timeouts.

    Args:
        address: ``(host, port)`` to bind (``port=0`` picks a free port).
        app: the protocol state answering the API.
        idle_timeout: seconds a connection may stay silent before it is closed.
        hosts: extra host names the page may be reached by (besides the bound address,
            the loopback names for a loopback bind, and this machine's names for a
            wildcard bind).
    """

    daemon_threads = True

    def __init__(self, address: tuple[str, int], app: HumanBaselineApp,
                 idle_timeout: float = 30.0, hosts: Iterable[str] = ()):
        super().__init__(address, _Handler)
        self.app, self.idle_timeout = app, idle_timeout
        host, port = self.server_address[:2]
        names = {host.lower(), *(h.lower() for h in hosts)}
        if host in ("0.0.0.0", "::", ""):  # every interface: this machine's names
            names |= {socket.gethostname().lower(), socket.getfqdn().lower()}
            names |= set(socket.gethostbyname_ex(socket.gethostname())[2])
        if names & {"0.0.0.0", "::", "", *_LOOPBACK}:
            names |= set(_LOOPBACK)
        names -= {"0.0.0.0", "::", ""}
        self.allowed = frozenset(f"{n}:{port}" for n in names) | (
            frozenset(names) if port == 80 else frozenset())
        wildcard = host in ("0.0.0.0", "::", "")
        self.address = f"{socket.gethostname() if wildcard else host}:{port}"

    def foreign(self, host: str | None, origin: str | None) -> str | None:
        """Why a request's ``Host`` / ``Origin`` is not this server (``None``: it is)."""
        if host is None or host.strip().lower() not in self.allowed:
            return (f"Host {str(host)[:80]!r} is not this server's address "
                    f"(http://{self.address}/); open the page by that address")
        if origin is not None and origin.strip().lower().removeprefix("http://") \
                not in self.allowed:
            return f"Origin {origin[:80]!r}: only the study's own page may use this server"
        return None

    def service_actions(self) -> None:
        self.app.release_idle()  # serve_forever calls this between polls

    def handle_error(self, request, client_address) -> None:
        exc = sys.exc_info()[1]
        if isinstance(exc, _GONE):  # a closed tab or a dropped connection: not a bug
            log.info("%s left (%s)", client_address[0], type(exc).__name__)
            return
        log.error("error on the connection of %s:\n%s", client_address[0],
                  traceback.format_exc())


def make_server(app: HumanBaselineApp, host: str = "127.0.0.1", port: int = 8000,
                idle_timeout: float = 30.0, hosts: Iterable[str] = ()) -> StudyServer:
    """Return a bound (not yet serving) :class:`StudyServer` for ``app``."""
    return StudyServer((host, port), app, idle_timeout, hosts)
