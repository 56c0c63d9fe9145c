"""The study server against other web pages, bad clients and idle connections (issue 31.9)."""

import json
import logging
import socket

import pytest
from _human_util import SHORT_EPISODES, post, serve, stop

from torchnav.human.app import HumanBaselineApp
from torchnav.human.protocol import Protocol


@pytest.fixture(scope="module")
def server(tmp_path_factory, store):
    app = HumanBaselineApp(tmp_path_factory.mktemp("hardening"),
                           Protocol(split="val_mini", episodes=SHORT_EPISODES[:1],
                                    practice_episodes=1, practice_min=0), store=store)
    server = serve(app, idle_timeout=0.5)
    yield server
    stop(server)


def exchange(server, request: bytes) -> tuple[int, dict, bytes]:
    """Send raw bytes, read the answer to the end; return (status, JSON body, head)."""
    with socket.create_connection(server.server_address[:2], timeout=10) as sock:
        sock.sendall(request)
        data = b""
        while chunk := sock.recv(65536):
            data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    return int(head.split()[1]), json.loads(body), head


def request(server, method="POST", path="/api/participant", host=None, extra=b"",
            body=b'{"participant": "ann"}', ctype=b"application/json") -> bytes:
    host = f"127.0.0.1:{server.server_address[1]}".encode() if host is None else host
    lines = [f"{method} {path} HTTP/1.1".encode(), b"Host: " + host, b"Connection: close"]
    if ctype:
        lines.append(b"Content-Type: " + ctype)
    if method == "POST":
        lines.append(f"Content-Length: {len(body)}".encode())
    return b"\r\n".join(lines) + b"\r\n" + extra + b"\r\n" + (body if method == "POST" else b"")


def test_own_address_is_served(server):
    port = server.server_address[1]
    for host in (f"127.0.0.1:{port}", f"localhost:{port}", f"LOCALHOST:{port}"):
        status, body, _ = exchange(server, request(server, host=host.encode()))
        assert status == 200 and body["participant"] == "ann", host
    own = f"Origin: http://127.0.0.1:{port}\r\n".encode()
    assert exchange(server, request(server, extra=own))[0] == 200


@pytest.mark.parametrize("host", [b"evil.example", b"evil.example:{port}", b"127.0.0.1:1",
                                  b"127.0.0.1.evil.example:{port}", b""])
def test_a_foreign_host_is_403_for_every_method(server, host):
    host = host.replace(b"{port}", str(server.server_address[1]).encode())
    for method in ("GET", "POST"):
        status, body, _ = exchange(server, request(server, method, "/", host=host))
        assert status == 403 and "not this server's address" in body["error"], (method, host)


@pytest.mark.parametrize("origin", [b"http://evil.example", b"null", b"https://127.0.0.1:{port}",
                                    b"http://localhost:1"])
def test_a_foreign_origin_is_403(server, origin):
    origin = origin.replace(b"{port}", str(server.server_address[1]).encode())
    status, body, _ = exchange(server, request(server, extra=b"Origin: " + origin + b"\r\n"))
    assert status == 403 and "only the study's own page" in body["error"]


def test_a_post_needs_the_json_content_type(server):
    for ctype in (None, b"text/plain", b"application/x-www-form-urlencoded"):
        status, body, _ = exchange(server, request(server, ctype=ctype))
        assert status == 415 and "application/json" in body["error"], ctype
    assert post(server, "/api/participant", {"participant": "ann"},
                headers={"Content-Type": "Application/JSON; charset=utf-8"})[0] == 200


@pytest.mark.parametrize("line,status", [
    (b"GARBAGE", 400), (b"GET", 400), (b"GET / HTTP/9.9", 505), (b"GET / XTTP/1.1", 400),
    (b"GET /" + b"a" * 70000 + b" HTTP/1.1", 414), (b"\x16\x03\x01\x02\x00", 400)])
def test_malformed_request_lines_get_json_errors(server, line, status):
    got, body, head = exchange(server, line + b"\r\n\r\n")
    assert got == status and isinstance(body["error"], str) and body["error"]
    assert b"application/json" in head


def test_idle_connections_are_closed(server):
    socks = [socket.create_connection(server.server_address[:2], timeout=10) for _ in range(5)]
    try:
        # each is closed by the server after its 0.5 s idle timeout: recv sees the end
        assert [s.recv(1) for s in socks] == [b""] * 5
    finally:
        for s in socks:
            s.close()
    assert post(server, "/api/participant", {"participant": "ann"})[0] == 200


def test_a_half_sent_body_gets_408(server):
    req = request(server, body=b'{"participant": "ann"}')[:-5]  # the last 5 bytes never come
    status, body, _ = exchange(server, req)
    assert status == 408 and "in time" in body["error"]


@pytest.mark.parametrize("exc", [BrokenPipeError, ConnectionResetError, TimeoutError])
def test_a_client_that_leaves_is_one_log_line(server, exc, capsys, caplog):
    caplog.set_level(logging.INFO, "torchnav.human")
    try:
        raise exc("gone")
    except exc:
        server.handle_error(None, ("127.0.0.1", 5555))
    assert capsys.readouterr().err == ""  # no traceback
    assert [r.getMessage() for r in caplog.records] == [f"127.0.0.1 left ({exc.__name__})"]


def test_a_real_bug_on_a_connection_keeps_its_traceback(server, caplog):
    try:
        raise KeyError("bug")
    except KeyError:
        server.handle_error(None, ("127.0.0.1", 5555))
    assert "Traceback" in caplog.text and "KeyError" in caplog.text


def test_a_client_that_hangs_up_mid_answer_leaves_no_traceback(server, capfd):
    port = server.server_address[1]
    for _ in range(20):  # the page is ~15 kB: the server writes into a reset connection
        sock = socket.create_connection(("127.0.0.1", port), timeout=10)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\x00\x00\x00\x00\x00\x00\x00")
        sock.sendall(f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
        sock.close()  # RST
    assert post(server, "/api/participant", {"participant": "ann"})[0] == 200
    assert "Traceback" not in capfd.readouterr().err
