"""The explainer's server and JSON API, over real HTTP, without a browser.

Numbers are checked against ground truth built here (basis functions, quad, NumPy chord
tables); the hostile requests against the server's promises: a 4xx with a JSON error naming
the problem, and a server that keeps serving.
"""

from __future__ import annotations

import _thread
import errno
import http.client
import json
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from explainer_truth import TruthCurve, chord_errors
from hermite import _explainer_api as api
from hermite import explainer
from hermite.car import CarRide, car_vertices


@pytest.fixture(scope="module")
def server():
    server = explainer.ExplainerServer(port=0)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield server
    server.shutdown()
    server.server_close()


def request(server, method, path, body=None, headers=None, raw=None):
    connection = http.client.HTTPConnection("127.0.0.1", server.port, timeout=60)
    data = raw if raw is not None else (None if body is None else json.dumps(body))
    connection.request(method, path, data, headers or {})
    response = connection.getresponse()
    payload = response.read()
    connection.close()
    kind = response.getheader("Content-Type")
    return response.status, json.loads(payload) if kind == "application/json" else payload


def post(server, route, body):
    return request(server, "POST", f"/api/{route}", body)


@pytest.fixture(scope="module")
def opening(server):
    status, start = request(server, "GET", "/api/start")
    assert status == 200
    return start


def broken_curve():
    """Four points, the second with its handles broken apart."""
    points = [[0.0, 0.0], [2.0, 1.5], [4.0, -0.5], [6.0, 1.0]]
    tangents_in = [[1.0, 1.0], [2.0, 0.0], [1.0, -1.0], [2.0, 1.0]]
    tangents_out = [[1.0, 1.0], [0.5, -2.0], [1.0, -1.0], [2.0, 1.0]]
    return {"points": points, "tangents_in": tangents_in, "tangents_out": tangents_out,
            "closed": False}  # fmt: skip


# --- the numbers ------------------------------------------------------------------------------


def test_start_gives_a_valid_opening_curve_and_limits(opening):
    assert opening["limits"]["max_points"] == api.MAX_POINTS
    assert opening["race_steps"] == api.RACE_STEPS
    curve = opening["curve"]
    assert len(curve["points"]) == len(curve["tangents_in"]) == len(curve["tangents_out"]) >= 2


@pytest.mark.parametrize("closed", [False, True])
def test_curve_is_the_cubic_of_the_points_and_both_handles(server, closed):
    curve = {**broken_curve(), "closed": closed}
    status, answer = post(server, "curve", {"curve": curve})
    assert status == 200
    truth = TruthCurve.from_json(curve)
    assert answer["n_segments"] == truth.n_segments
    u = np.array(answer["u"])
    assert u[0] == 0.0
    assert u[-1] == truth.n_segments
    np.testing.assert_allclose(answer["points"], truth(u), rtol=0, atol=1e-12)
    arrows = answer["velocity"]
    np.testing.assert_allclose(arrows["at"], truth(np.array(arrows["u"])), rtol=0, atol=1e-12)
    np.testing.assert_allclose(arrows["vector"], truth(arrows["u"], nu=1), rtol=0, atol=1e-12)
    low, high = np.array(answer["bounds"][:2]), np.array(answer["bounds"][2:])
    handles = np.concatenate([truth.points - truth.tangents_in / 3,
                              truth.points + truth.tangents_out / 3])  # fmt: skip
    assert (low <= handles).all()
    assert (handles <= high).all()


def test_scrub_names_the_segment_and_its_local_t(server):
    curve = broken_curve()
    truth = TruthCurve.from_json(curve)
    for u, segment, local_t in [(0.0, 0, 0.0), (1.25, 1, 0.25), (3.0, 2, 1.0)]:
        status, answer = post(server, "scrub", {"curve": curve, "u": u})
        assert status == 200
        assert answer["segment"] == segment
        assert answer["local_t"] == pytest.approx(local_t)
        np.testing.assert_allclose(answer["point"], truth(u), atol=1e-12)
        np.testing.assert_allclose(answer["velocity"], truth(u, nu=1), atol=1e-12)
        assert answer["speed"] == pytest.approx(np.hypot(*truth(u, nu=1)), abs=1e-12)
        t = local_t
        closed_form = [2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2,
                       t**3 - t**2]  # fmt: skip
        np.testing.assert_allclose(answer["basis"], closed_form, atol=1e-12)
        derivative = [6 * t**2 - 6 * t, 3 * t**2 - 4 * t + 1, -6 * t**2 + 6 * t, 3 * t**2 - 2 * t]
        np.testing.assert_allclose(answer["basis_derivative"], derivative, atol=1e-12)


def test_basis_is_the_closed_form(server):
    status, answer = request(server, "GET", "/api/basis")
    assert status == 200
    t = np.array(answer["t"])
    assert t[0] == 0.0
    assert t[-1] == 1.0
    h = np.array(answer["h"])
    np.testing.assert_allclose(h[0], 2 * t**3 - 3 * t**2 + 1, atol=1e-14)
    np.testing.assert_allclose(h[3], t**3 - t**2, atol=1e-14)
    np.testing.assert_allclose(np.array(answer["dh"])[1], 3 * t**2 - 4 * t + 1, atol=1e-14)


def test_arclength_speed_distance_and_the_race_against_quad(server, opening):
    curve = opening["curve"]
    truth = TruthCurve.from_json(curve)
    status, answer = post(server, "arclength", {"curve": curve})
    assert status == 200
    assert answer["length"] == pytest.approx(truth.length, rel=1e-12)
    u = np.array(answer["u"])
    np.testing.assert_allclose(answer["speed"], np.hypot(*truth(u, nu=1).T), atol=1e-12)
    every = slice(None, None, 7)
    np.testing.assert_allclose(
        np.array(answer["distance"])[every], truth.distance(u[every]), rtol=0, atol=1e-11
    )
    race = answer["race"]
    steps = race["steps"]
    arc_s = truth.distance(race["arclength"]["u"])
    np.testing.assert_allclose(np.diff(arc_s), truth.length / steps, rtol=0,
                               atol=1e-9 * truth.length)  # fmt: skip
    np.testing.assert_allclose(race["arclength"]["points"], truth(race["arclength"]["u"]),
                               atol=1e-12)  # fmt: skip
    naive_steps = np.diff(truth.distance(race["naive"]["u"]))
    assert naive_steps.max() > 2 * naive_steps.min()
    np.testing.assert_allclose(race["naive"]["u"], np.linspace(0, truth.n_segments, steps + 1))


@pytest.mark.parametrize("samples", [1, 3, 8])
def test_approximation_readouts_equal_a_numpy_chord_table_measured_with_quad(server, samples):
    curve = broken_curve()
    truth = TruthCurve.from_json(curve)
    status, answer = post(server, "approximation", {"curve": curve, "samples": samples})
    assert status == 200
    length_error, distance_error = chord_errors(truth, samples)
    assert answer["length"] == pytest.approx(truth.length, rel=1e-12)
    assert answer["length_error"] == pytest.approx(length_error, rel=1e-9, abs=1e-12)
    assert answer["distance_error"] == pytest.approx(distance_error, rel=1e-9, abs=1e-12)
    u = np.linspace(0, truth.n_segments, truth.n_segments * samples + 1)
    np.testing.assert_allclose(answer["chord_points"], truth(u), atol=1e-12)
    sweep = answer["sweep"]
    assert sweep["samples"] == list(api.SWEEP)
    k = sweep["samples"].index(samples)
    assert sweep["distance_error"][k] == pytest.approx(answer["distance_error"], rel=1e-12)
    # more samples, smaller errors: the chord sum converges like k^-2
    assert sweep["length_error"][-1] < 1e-3 * sweep["length_error"][0]


def test_insert_puts_the_point_where_it_belongs(server, opening):
    curve = opening["curve"]
    points = np.array(curve["points"])
    body = {"curve": curve, "radius": 0.05}
    middle = (points[1] + points[2]) / 2 + [0.0, 0.3]
    status, answer = post(server, "insert", {**body, "at": middle.tolist()})
    assert status == 200
    assert answer["index"] == 2
    np.testing.assert_array_equal(answer["curve"]["points"][2], middle)
    past_end = points[-1] + [1.0, 0.1]
    _, answer = post(server, "insert", {**body, "at": past_end.tolist()})
    assert answer["index"] == len(points)  # appended: the curve grows, it does not fold back
    before_start = points[0] - [0.5, 0.8]
    _, answer = post(server, "insert", {**body, "at": before_start.tolist()})
    assert answer["index"] == 0
    _, answer = post(server, "insert", {**body, "at": (points[3] + 0.01).tolist()})
    assert answer["index"] is None
    assert answer["curve"] == curve


def test_car_is_the_ride_of_the_frame_table(server):
    for mode in api.CAR_MODES:
        status, answer = request(server, "GET", f"/api/car?mode={mode}")
        assert status == 200
        assert answer["mode"] == mode
        ride = CarRide(mode=mode)
        frames = np.array(answer["frames"])
        assert frames.shape == (answer["steps"], 12, 3)
        d = 17 * ride.table.length / answer["steps"]
        position, orientation = ride.frames.transform_by_distance(d)
        np.testing.assert_allclose(frames[17], car_vertices(position, orientation, 2.0),
                                   atol=1e-9)  # fmt: skip
    status, answer = request(server, "GET", "/api/car?mode=sideways")
    assert status == 400
    assert "mode" in answer["error"]


def test_the_page_is_served(server):
    status, page = request(server, "GET", "/")
    assert status == 200
    assert b"explainer.js" in page


# --- hostile requests --------------------------------------------------------------------------


def curve_with(**changes):
    return {"curve": {**broken_curve(), **changes}}


HOSTILE_BODIES = [
    ("not an object", [1, 2], "JSON object"),
    ("no curve", {"samples": 3}, "`curve` is missing"),
    ("points not a list", curve_with(points="abc"), "curve.points"),
    ("a triple", curve_with(points=[[0, 0], [1, 1, 1], [2, 0], [3, 1]]), "curve.points[1]"),
    ("a string number", curve_with(points=[[0, 0], ["1", 1], [2, 0], [3, 1]]), "number"),
    ("a boolean number", curve_with(points=[[0, 0], [True, 1], [2, 0], [3, 1]]), "number"),
    ("tangents short", curve_with(tangents_in=[[0, 0]]), "curve.tangents_in"),
    ("closed not a flag", curve_with(closed="yes"), "curve.closed"),
    ("one point", curve_with(points=[[0, 0]]), "2 to 64"),
    ("huge", curve_with(points=[[0, 0], [1e300, 1], [2, 0], [3, 1]]), "beyond"),
    (
        "too many points",
        {
            "curve": {
                "points": [[k, 0] for k in range(65)],
                "tangents_in": [[1, 0]] * 65,
                "tangents_out": [[1, 0]] * 65,
                "closed": False,
            }
        },
        "2 to 64",
    ),
]


@pytest.mark.parametrize(("route", "body", "named"),
                         [("curve", body, named) for _, body, named in HOSTILE_BODIES],
                         ids=[name for name, _, _ in HOSTILE_BODIES])  # fmt: skip
def test_bad_bodies_get_a_400_naming_the_problem(server, route, body, named):
    status, answer = post(server, route, body)
    assert status == 400
    assert named in answer["error"]


@pytest.mark.parametrize(
    ("raw", "named"),
    [
        ('{"curve": ', "not valid JSON"),
        ('{"curve": NaN}', "finite"),
        ('{"curve": {"points": [[Infinity, 0], [1, 1]]}}', "finite"),
        ('{"curve": {"points": [[-Infinity, 0], [1, 1]]}}', "finite"),
        ("[" * 20_000 + "]" * 20_000, "not valid JSON"),  # nesting too deep for the parser
        ("\xff\xfe", "not valid JSON"),
    ],
    ids=["truncated", "nan", "infinity", "minus-infinity", "deep", "not-utf8"],
)
def test_malformed_json_gets_a_4xx(server, raw, named):
    status, answer = request(server, "POST", "/api/curve", raw=raw.encode("latin-1"))
    assert 400 <= status < 500
    assert named in answer["error"]


def test_overflowing_numbers_are_not_finite(server):
    raw = json.dumps(curve_with()).replace("6.0", "1e400", 1)
    status, answer = request(server, "POST", "/api/curve", raw=raw)
    assert status == 400
    assert "finite" in answer["error"]


@pytest.mark.parametrize(
    ("route", "body", "named"),
    [
        ("scrub", {**curve_with(), "u": 9.0}, "`u` must lie in [0, 3]"),
        ("scrub", {**curve_with(), "u": "half"}, "`u` must be a number"),
        ("approximation", {**curve_with(), "samples": 0}, "`samples` must lie in [1, 128]"),
        ("approximation", {**curve_with(), "samples": 2.5}, "`samples` must be an integer"),
        ("insert", {**curve_with(), "at": [1, 2], "radius": -1}, "`radius`"),
        ("insert", {**curve_with(), "at": [1], "radius": 1}, "`at[0]`"),
    ],
)
def test_bad_arguments_get_a_400(server, route, body, named):
    status, answer = post(server, route, body)
    assert status == 400
    assert named in answer["error"]


@pytest.mark.parametrize(
    ("method", "path", "expected"),
    [
        ("GET", "/api/nothing", 404),
        ("POST", "/api/nothing", 404),
        ("GET", "/api/curve", 405),
        ("POST", "/api/start", 405),
        ("PUT", "/api/curve", 405),
        ("DELETE", "/", 405),
        ("GET", "/../pyproject.toml", 404),
        ("GET", "/..%2f..%2fpyproject.toml", 404),
        ("GET", "/%2e%2e/explainer.py", 404),
        ("GET", "/explainer.py", 404),
        ("GET", "/__init__.py", 404),
        ("GET", "//etc/passwd", 404),
    ],
)
def test_unknown_routes_methods_and_traversal_get_a_4xx(server, method, path, expected):
    status, answer = request(server, method, path, raw=b"{}" if method != "GET" else None)
    assert status == expected
    assert isinstance(answer, dict)
    assert answer["error"]


@pytest.mark.parametrize("host", ["evil.example", "evil.example:80", "127.0.0.1:1", "", None])
def test_other_hosts_are_refused(server, host):
    """A page on a rebound DNS name reaches 127.0.0.1 with its own name in ``Host``."""
    lines = [b"GET /api/start HTTP/1.1"]
    if host is not None:
        lines.append(b"Host: " + host.encode())
    answer = raw_exchange(server, b"\r\n".join([*lines, b"Connection: close", b"", b""]))
    assert answer.startswith(b"HTTP/1.1 403")
    assert b'"error"' in answer


def test_localhost_is_answered(server):
    status, _ = request(server, "GET", "/api/start", headers={"Host": f"localhost:{server.port}"})
    assert status == 200


def test_posts_from_other_sites_are_refused(server):
    status, answer = request(server, "POST", "/api/curve", curve_with(),
                             headers={"Origin": "http://evil.example"})  # fmt: skip
    assert status == 403
    assert "evil.example" in answer["error"]
    status, _ = request(server, "POST", "/api/curve", curve_with(),
                        headers={"Origin": f"http://127.0.0.1:{server.port}"})  # fmt: skip
    assert status == 200


def raw_exchange(server, data):
    with socket.create_connection(("127.0.0.1", server.port), timeout=30) as connection:
        connection.sendall(data)
        chunks = []
        while chunk := connection.recv(65536):
            chunks.append(chunk)
    return b"".join(chunks)


def test_size_limits_and_broken_requests(server):
    port = server.port
    oversized = raw_exchange(server, (
        f"POST /api/curve HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
        f"Content-Length: {10**9}\r\n\r\n"
    ).encode())  # fmt: skip
    assert oversized.startswith(b"HTTP/1.1 413")
    assert b"too large" in oversized
    unsized = raw_exchange(server, f"POST /api/curve HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
                                   "Connection: close\r\n\r\n".encode())  # fmt: skip
    assert unsized.startswith(b"HTTP/1.1 411")
    garbage = raw_exchange(server, b"GARBAGE\r\n\r\n")
    assert garbage.startswith(b"HTTP/1.1 400") or garbage.startswith(b"HTTP/1.0 400")
    assert b'"error"' in garbage


def test_an_unexpected_failure_is_a_500_and_the_server_goes_on(server, monkeypatch):
    def fail(body):
        raise RuntimeError("boom")

    monkeypatch.setitem(explainer._POST_ROUTES, "/api/curve", fail)
    status, answer = post(server, "curve", curve_with())
    assert status == 500
    assert "RuntimeError" in answer["error"]
    monkeypatch.undo()
    status, _ = post(server, "curve", curve_with())
    assert status == 200


def test_the_server_still_serves_after_every_hostile_request(server):
    for _ in range(3):
        status, _ = request(server, "GET", "/api/start")
        assert status == 200


# --- the command ---------------------------------------------------------------------------------


def start_command(*options, env=None):
    """``python -m hermite demo --no-browser ...`` in a subprocess, and the URL it printed."""
    process = subprocess.Popen(
        [sys.executable, "-m", "hermite", "demo", *options],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, **(env or {})},
    )
    lines = []
    for line in process.stdout:
        lines.append(line)
        if re.fullmatch(r"http://127\.0\.0\.1:\d+/\n", line):
            return process, line.strip()
    process.wait(timeout=60)
    pytest.fail(f"no URL printed: {lines} {process.stderr.read()}")


def test_the_command_prints_the_url_serves_and_stops_on_ctrl_c(tmp_path):
    opened = tmp_path / "opened"
    # webbrowser runs $BROWSER with the URL for %s
    browser = f"/bin/sh -c 'echo $0 > {opened}' %s"
    process, url = start_command(env={"BROWSER": browser})
    try:
        port = int(url.rsplit(":", 1)[1].strip("/"))
        connection = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
        connection.request("GET", "/api/start")
        response = connection.getresponse()
        assert response.status == 200
        # read the body before closing: a close with its bytes unread resets the connection,
        # and the server's keep-alive read then prints a ConnectionResetError (seen once in CI)
        response.read()
        connection.close()
        for _ in range(100):
            if opened.exists() and opened.read_text():
                break
            time.sleep(0.1)
        assert opened.read_text().strip() == url
    finally:
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=30)
    assert process.returncode == 0, err
    assert "explainer stopped" in out
    assert "Traceback" not in err


def test_no_browser_opens_nothing_and_a_taken_port_is_a_usage_error(tmp_path):
    opened = tmp_path / "opened"
    process, url = start_command("--no-browser", env={"BROWSER": f"/bin/sh -c 'touch {opened}'"})
    try:
        port = url.rsplit(":", 1)[1].strip("/")
        taken = subprocess.run(
            [sys.executable, "-m", "hermite", "demo", "--no-browser", "--port", port],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert taken.returncode == 2
        assert f"--port: cannot listen on 127.0.0.1:{port}" in taken.stderr
        assert "Traceback" not in taken.stderr
    finally:
        process.send_signal(signal.SIGINT)
        process.communicate(timeout=30)
    assert not opened.exists()


def test_a_port_out_of_range_is_a_usage_error():
    result = subprocess.run(
        [sys.executable, "-m", "hermite", "demo", "--no-browser", "--port", "70000"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2
    assert "--port: must lie in [0, 65535]" in result.stderr


# --- the WebSocket the page drags over --------------------------------------------------------


class Socket:
    """A minimal WebSocket client over a raw socket (masked frames, as a browser sends)."""

    def __init__(self, server, origin="default", key="dGhlIHNhbXBsZSBub25jZQ=="):
        self.connection = socket.create_connection(("127.0.0.1", server.port), timeout=60)
        origin = f"http://127.0.0.1:{server.port}" if origin == "default" else origin
        lines = [
            "GET /api/ws HTTP/1.1",
            f"Host: 127.0.0.1:{server.port}",
            "Upgrade: websocket",
            "Connection: Upgrade",
            f"Sec-WebSocket-Key: {key}",
            "Sec-WebSocket-Version: 13",
        ]
        if origin is not None:
            lines.append(f"Origin: {origin}")
        self.connection.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
        self.stream = self.connection.makefile("rb")
        self.status_line = self.stream.readline()
        self.headers = {}
        while (line := self.stream.readline()) not in (b"\r\n", b""):
            name, _, value = line.decode().partition(":")
            self.headers[name.strip().lower()] = value.strip()

    def send(self, payload, opcode=1, final=True, masked=True):
        mask = b"\x01\x02\x03\x04"
        size = len(payload)
        header = bytes([(0x80 if final else 0) | opcode])
        bit = 0x80 if masked else 0
        if size < 126:
            header += bytes([bit | size])
        else:
            header += bytes([bit | 126]) + size.to_bytes(2, "big")
        body = bytes(b ^ mask[k % 4] for k, b in enumerate(payload)) if masked else payload
        self.connection.sendall(header + (mask if masked else b"") + body)

    def receive(self):
        first, second = self.stream.read(2)
        size = second & 0x7F
        if size == 126:
            size = int.from_bytes(self.stream.read(2), "big")
        elif size == 127:
            size = int.from_bytes(self.stream.read(8), "big")
        return first & 0x0F, self.stream.read(size)

    def ask(self, message):
        self.send(json.dumps(message).encode())
        opcode, payload = self.receive()
        assert opcode == 1
        return json.loads(payload)

    def close(self):
        self.stream.close()
        self.connection.close()


def test_websocket_answers_the_post_routes(server):
    ws = Socket(server)
    try:
        assert ws.status_line.startswith(b"HTTP/1.1 101")
        assert ws.headers["sec-websocket-accept"] == "s3pPLMBiTxaQ9kYGzzhZRbK+xOo="
        body = curve_with()
        answer = ws.ask({"id": 7, "route": "/api/curve", "body": body})
        assert answer["id"] == 7
        assert answer["status"] == 200
        assert answer["answer"] == post(server, "curve", body)[1]
        # fragmented text, a ping between the fragments
        text = json.dumps({"id": 8, "route": "/api/scrub", "body": {**body, "u": 0.5}}).encode()
        ws.send(text[:10], final=False)
        ws.send(b"hello", opcode=9)
        assert ws.receive() == (10, b"hello")
        ws.send(text[10:], opcode=0)
        _, payload = ws.receive()
        assert json.loads(payload)["answer"]["segment"] == 0
        # bad messages get an error answer, and the socket stays open
        for message, status, named in [
            (b"{", 400, "not valid JSON"),
            (b"[1]", 400, "JSON object"),
            (b'{"id": 1, "route": "/api/start"}', 404, "no such route"),
            (b'{"id": 2, "route": "/api/curve", "body": {"curve": NaN}}', 400, "finite"),
            (b'{"id": 3, "route": "/api/curve", "body": {}}', 400, "`curve` is missing"),
        ]:
            ws.send(message)
            _, payload = ws.receive()
            answer = json.loads(payload)
            assert answer["status"] == status
            assert named in answer["error"]
        ws.send(b"\x00\x01", opcode=2)
        assert json.loads(ws.receive()[1])["error"] == "messages must be text (JSON)"
        ws.send(b"\x03\xe8", opcode=8)
        assert ws.receive() == (8, b"\x03\xe8")
    finally:
        ws.close()


@pytest.mark.parametrize(
    ("origin", "expected"),
    [(None, b"403"), ("http://evil.example", b"403"), ("default", b"101")],
)
def test_websocket_takes_only_the_page_s_own_origin(server, origin, expected):
    ws = Socket(server, origin=origin)
    try:
        assert ws.status_line.split()[1] == expected
    finally:
        ws.close()


def test_websocket_needs_an_upgrade(server):
    status, answer = request(server, "GET", "/api/ws")
    assert status == 400
    assert "WebSocket" in answer["error"]


@pytest.mark.parametrize(
    ("send", "code"),
    [
        ({"payload": b"x" * 70_000}, 1009),  # over MAX_BODY
        ({"payload": b"{}", "masked": False}, 1002),  # a browser always masks
        ({"payload": b"{}", "opcode": 0}, 1002),  # a continuation of nothing
    ],
    ids=["oversized", "unmasked", "stray-continuation"],
)
def test_websocket_closes_on_protocol_errors(server, send, code):
    ws = Socket(server)
    try:
        payload = send.pop("payload")
        if len(payload) >= 1 << 16:
            # a 64-bit length header: only the header is needed to refuse it
            header = bytes([0x81, 0x80 | 127]) + len(payload).to_bytes(8, "big")
            ws.connection.sendall(header)
        else:
            ws.send(payload, **send)
        opcode, reason = ws.receive()
        assert opcode == 8
        assert int.from_bytes(reason[:2], "big") == code
    finally:
        ws.close()


def test_serve_in_process_prints_the_url_opens_it_and_stops_on_ctrl_c(capsys, monkeypatch):
    opened = []
    monkeypatch.setattr(explainer.webbrowser, "open", opened.append)
    monkeypatch.setenv("DISPLAY", ":0")  # a desktop, so a browser is opened
    served = []

    def ready(server):
        def visit():
            served.append(request(server, "GET", "/api/start")[0])
            _thread.interrupt_main()  # Ctrl-C: KeyboardInterrupt in the serving thread

        served.append(server)
        threading.Thread(target=visit, daemon=True).start()

    explainer.serve(0, on_ready=ready, verbose=True)
    out = capsys.readouterr().out.splitlines()
    assert served[1] == 200
    assert served[0].url in out
    assert out[-1] == "explainer stopped"
    for _ in range(100):
        if opened:
            break
        time.sleep(0.05)
    assert opened == [served[0].url]


def test_warm_up_answers_every_route_of_the_opening_curve():
    assert explainer.warm_up() >= 0.0


def test_the_demo_command_in_process(monkeypatch, capsys):
    from hermite.__main__ import main

    calls = []
    monkeypatch.setattr(
        explainer, "serve", lambda port, open_browser: calls.append((port, open_browser))
    )
    main(["demo", "--no-browser", "--port", "0"])
    main(["demo"])
    assert calls == [(0, False), (0, True)]
    with pytest.raises(SystemExit) as stop:
        main(["demo", "--port", "-1"])
    assert stop.value.code == 2
    assert "--port: must lie in [0, 65535]" in capsys.readouterr().err

    def taken(port, open_browser):
        raise OSError(errno.EADDRINUSE, "Address already in use")

    monkeypatch.setattr(explainer, "serve", taken)
    with pytest.raises(SystemExit) as stop:
        main(["demo", "--port", "8000"])
    assert stop.value.code == 2
    assert (
        "--port: cannot listen on 127.0.0.1:8000: Address already in use" in capsys.readouterr().err
    )


def test_with_no_display_it_asks_the_user_to_open_the_page(capsys, monkeypatch):
    opened = []
    monkeypatch.setattr(explainer.webbrowser, "open", opened.append)
    monkeypatch.setattr(explainer.sys, "platform", "linux")
    for name in ("BROWSER", "DISPLAY", "WAYLAND_DISPLAY"):
        monkeypatch.delenv(name, raising=False)

    def ready(server):
        raise KeyboardInterrupt

    explainer.serve(0, on_ready=ready)
    assert "no display here: open the address above in a browser" in capsys.readouterr().out
    assert opened == []
