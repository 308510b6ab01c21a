"""The explainer page in a real browser: Chromium driven by playwright, real mouse events.

The server runs as ``python -m hermite demo --no-browser`` in a subprocess; the page is read
back through ``window.explainer`` and checked against ground truth built here (the basis
functions, quad, NumPy chord tables). Every request the page makes is intercepted: one to any
host but the server fails the test. The measured drag latency, race frame rate and idle CPU
are printed (run with ``-s`` to see them; ``benchmarks/RESULTS.md`` has the figures).

Chromium comes from Debian's packages (``apt-get install -y chromium``); ``HERMITE_CHROMIUM``
names another binary. Without a browser or playwright these tests skip, except where
``HERMITE_REQUIRE_BROWSER=1`` (``.ci/run`` sets it), where that is a failure. With
``NUMBA_DISABLE_JIT=1`` they skip: the page needs the compiled kernels to answer at
interactive speed, and the JIT pass runs them.
With ``HERMITE_SCREENSHOT=path.png`` the page's screenshot is written there (the README's and
the docs' picture is made so).
"""

from __future__ import annotations

import http.client
import json
import os
import re
import subprocess
import sys
from pathlib import Path
from urllib.parse import urlsplit

import numpy as np
import pytest

from explainer_truth import TruthCurve, chord_errors
from processes import CHROMIUM_FLAGS, cpu_shares, descendants, find_chromium

pytestmark = pytest.mark.filterwarnings("ignore::ResourceWarning")

READY_TIMEOUT = 180_000  # ms: a first run compiles the kernels the API needs


def missing(reason):
    if os.environ.get("HERMITE_REQUIRE_BROWSER") == "1":
        pytest.fail(f"{reason}: CI must run the browser tests (.ci/run installs Chromium)")
    pytest.skip(f"{reason}: install it to run the browser tests (apt-get install -y chromium)")


if os.environ.get("NUMBA_DISABLE_JIT") == "1":
    pytest.skip(
        "browser tests need the compiled kernels; they run in the JIT pass",
        allow_module_level=True,
    )


@pytest.fixture(scope="module")
def server():
    process = subprocess.Popen(
        [sys.executable, "-m", "hermite", "demo", "--no-browser"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    url = None
    for line in process.stdout:
        if re.fullmatch(r"http://127\.0\.0\.1:\d+/\n", line):
            url = line.strip()
            break
    assert url is not None, process.stderr.read()
    yield process, url
    process.terminate()
    process.communicate(timeout=30)


@pytest.fixture(scope="module")
def browser():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        missing("playwright is not installed")
    executable = find_chromium()
    if executable is None:
        missing("no Chromium found")
    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=executable, args=CHROMIUM_FLAGS)
        yield launched
        launched.close()


class Watch:
    """What a page did that it must not: outside requests, console errors, page errors."""

    def __init__(self):
        self.outside = []
        self.errors = []


def open_page(browser, url, watch, start=None):
    # bypass_csp: playwright evaluates its wait predicates as strings, which the page's policy
    # (script-src 'self', no eval) forbids
    page = browser.new_page(viewport={"width": 1280, "height": 900}, bypass_csp=True)
    allowed = urlsplit(url).netloc

    def route(request_route):
        request = request_route.request
        if urlsplit(request.url).netloc != allowed:
            watch.outside.append(request.url)
            request_route.abort()
        elif start is not None and urlsplit(request.url).path == "/api/start":
            request_route.fulfill(
                status=200, content_type="application/json", body=json.dumps(start)
            )
        else:
            request_route.continue_()

    page.route("**/*", route)
    page.on(
        "websocket",
        lambda ws: urlsplit(ws.url).netloc != allowed and watch.outside.append(ws.url),
    )
    page.on("console", lambda m: m.type == "error" and watch.errors.append(m.text))
    page.on("pageerror", lambda e: watch.errors.append(str(e)))
    page.goto(url)
    ready(page)
    return page


def ready(page):
    """Wait until the hero curve is drawn and every section's request has come back."""
    page.wait_for_function(
        "window.explainer && window.explainer.state.revision > 0", timeout=READY_TIMEOUT
    )
    settle(page)


def settle(page):
    page.wait_for_timeout(50)  # let debounced section refreshes start
    page.evaluate("window.explainer.idle()")
    page.wait_for_timeout(50)
    page.evaluate("window.explainer.idle()")


@pytest.fixture(scope="module")
def watch():
    return Watch()


@pytest.fixture(scope="module")
def page(browser, server, watch):
    page = open_page(browser, server[1], watch)
    yield page
    page.close()


def state(page):
    return page.evaluate("JSON.parse(JSON.stringify(window.explainer.state))")


def handles(page, kind=None):
    found = page.evaluate("window.explainer.handles()")
    return [h for h in found if kind is None or h["kind"] == kind]


def handle(page, kind, index):
    return next(h for h in handles(page, kind) if h["index"] == index)


def drag(page, start, end, steps=12, modifier=None):
    page.mouse.move(start["x"], start["y"])
    if modifier:
        page.keyboard.down(modifier)
    page.mouse.down()
    page.mouse.move(end[0], end[1], steps=steps)
    page.mouse.up()
    if modifier:
        page.keyboard.up(modifier)
    settle(page)


def truth_of(current):
    return TruthCurve(
        current["points"], current["tangentsIn"], current["tangentsOut"], current["closed"]
    )


def assert_drawn_curve_is_hermite(current):
    """The curve the page drew equals the cubic of its control points, to 1e-12."""
    truth = truth_of(current)
    u = np.array(current["curve"]["u"])
    assert u[-1] == truth.n_segments
    np.testing.assert_allclose(current["curve"]["points"], truth(u), rtol=0, atol=1e-12)


def test_screenshot(page):
    target = os.environ.get("HERMITE_SCREENSHOT")
    path = Path(target) if target else None
    image = page.screenshot(path=path, full_page=False)
    assert image[:8] == b"\x89PNG\r\n\x1a\n"


def test_dragging_a_point_redraws_the_curve_of_the_new_points(page):
    before = state(page)
    grab = handle(page, "point", 2)
    drag(page, grab, (grab["x"] + 40, grab["y"] + 60))
    after = state(page)
    assert after["revision"] > before["revision"]
    moved = np.subtract(after["points"][2], before["points"][2])
    assert np.hypot(*moved) > 0.1
    np.testing.assert_array_equal(after["points"][1], before["points"][1])
    assert_drawn_curve_is_hermite(after)
    new_place = handle(page, "point", 2)
    assert abs(new_place["x"] - (grab["x"] + 40)) < 2
    assert abs(new_place["y"] - (grab["y"] + 60)) < 2


def test_dragging_a_linked_handle_moves_both_and_shift_breaks_them(page):
    grab = handle(page, "out", 1)
    drag(page, grab, (grab["x"] + 30, grab["y"] - 25))
    linked = state(page)
    assert linked["tangentsIn"][1] == linked["tangentsOut"][1]
    assert not linked["broken"][1]
    assert_drawn_curve_is_hermite(linked)
    grab = handle(page, "in", 1)
    drag(page, grab, (grab["x"] - 20, grab["y"] - 40), modifier="Shift")
    broken = state(page)
    assert broken["broken"][1]
    assert broken["tangentsIn"][1] != broken["tangentsOut"][1]
    np.testing.assert_array_equal(broken["tangentsOut"][1], linked["tangentsOut"][1])
    assert_drawn_curve_is_hermite(broken)


def test_double_click_on_a_handle_links_the_pair_again(page):
    grab = handle(page, "in", 2)
    drag(page, grab, (grab["x"] + 15, grab["y"] + 30), modifier="Alt")
    assert state(page)["broken"][2]
    grab = handle(page, "in", 2)
    page.mouse.dblclick(grab["x"], grab["y"])
    settle(page)
    linked = state(page)
    assert not linked["broken"][2]
    assert linked["tangentsIn"][2] == linked["tangentsOut"][2]
    assert_drawn_curve_is_hermite(linked)


def test_double_click_adds_a_point_where_it_belongs(page):
    before = state(page)
    points = handles(page, "point")
    first, second = points[0], points[1]
    middle = ((first["x"] + second["x"]) / 2, (first["y"] + second["y"]) / 2 + 8)
    page.mouse.dblclick(*middle)
    settle(page)
    inserted = state(page)
    assert len(inserted["points"]) == len(before["points"]) + 1
    np.testing.assert_array_equal(inserted["points"][0], before["points"][0])
    np.testing.assert_array_equal(inserted["points"][2], before["points"][1])
    assert_drawn_curve_is_hermite(inserted)
    # past the end of the open curve: it grows there instead of folding back
    last, previous = handles(page, "point")[-1], handles(page, "point")[-2]
    box = page.locator("#hero-canvas").bounding_box()
    beyond = (
        min(2 * last["x"] - previous["x"], box["x"] + box["width"] - 10),
        min(max(2 * last["y"] - previous["y"], box["y"] + 10), box["y"] + box["height"] - 10),
    )
    assert beyond[0] > last["x"] + 5
    page.mouse.dblclick(*beyond)
    settle(page)
    extended = state(page)
    assert len(extended["points"]) == len(inserted["points"]) + 1
    np.testing.assert_array_equal(extended["points"][-2], inserted["points"][-1])
    # on an existing point: nothing added, no zero-length segment
    on_point = handles(page, "point")[3]
    page.mouse.dblclick(on_point["x"], on_point["y"])
    settle(page)
    assert len(state(page)["points"]) == len(extended["points"])


def test_right_click_deletes_a_point(page):
    before = state(page)
    target = handles(page, "point")[-1]
    page.mouse.click(target["x"], target["y"], button="right")
    settle(page)
    after = state(page)
    assert len(after["points"]) == len(before["points"]) - 1
    assert after["points"] == before["points"][:-1]
    assert_drawn_curve_is_hermite(after)


def test_delete_key_removes_the_point_under_the_mouse(page):
    before = state(page)
    target = handles(page, "point")[1]
    page.mouse.move(target["x"], target["y"])
    page.keyboard.press("Delete")
    settle(page)
    after = state(page)
    assert after["points"] == before["points"][:1] + before["points"][2:]
    assert_drawn_curve_is_hermite(after)


@pytest.mark.parametrize("layer", ["points", "handles", "velocity"])
def test_toggles_hide_their_layers(page, layer):
    assert state(page)["drawn"][layer] > 0
    page.evaluate(f"window.explainer.setToggle('{layer}', false)")
    settle(page)
    hidden = state(page)
    assert hidden["toggles"][layer] is False
    assert hidden["drawn"][layer] == 0
    page.evaluate(f"window.explainer.setToggle('{layer}', true)")
    settle(page)
    assert state(page)["drawn"][layer] > 0


def test_the_toggles_are_check_boxes_a_user_can_click(page):
    boxes = page.locator("input[type=checkbox]")
    assert boxes.count() >= 3
    boxes.first.click()
    settle(page)
    flipped = state(page)["toggles"]
    boxes.first.click()
    settle(page)
    assert flipped != state(page)["toggles"]


@pytest.mark.parametrize("samples", [2, 5, 16])
def test_the_samples_slider_readouts_equal_a_numpy_chord_table_with_quad(page, samples):
    page.locator("#samples").fill(str(samples))  # the slider itself: an input event
    settle(page)
    current = state(page)
    assert current["samples"] == samples
    truth = truth_of(current)
    length_error, distance_error = chord_errors(truth, samples)
    readouts = current["readouts"]
    assert readouts["length"] == pytest.approx(truth.length, rel=1e-12)
    assert readouts["lengthError"] == pytest.approx(length_error, rel=1e-9, abs=1e-13)
    assert readouts["distanceError"] == pytest.approx(distance_error, rel=1e-9, abs=1e-13)


def test_the_scrubber_names_the_segment_and_local_t(page):
    current = state(page)
    n_segments = len(current["points"]) - 1
    u = n_segments - 0.75
    page.evaluate(f"window.explainer.setScrub({u})")
    settle(page)
    scrub = state(page)["scrub"]
    assert scrub["segment"] == n_segments - 1
    assert scrub["localT"] == pytest.approx(0.25)
    truth = truth_of(current)
    np.testing.assert_allclose(scrub["velocity"], truth(u, nu=1), atol=1e-12)
    text = page.inner_text("body")
    assert f"segment {n_segments}" in text or f"segment {n_segments - 1}" in text


def test_the_race_steps_equal_distances_while_uniform_t_does_not(page):
    page.evaluate("window.explainer.pauseRace()")
    page.evaluate("window.explainer.raceLog.length = 0")
    # the race runs only while it is on screen
    page.locator("text=See the difference").first.scroll_into_view_if_needed()
    page.evaluate("window.explainer.playRace()")
    page.wait_for_function("window.explainer.raceLog.length >= 180", timeout=60_000)
    log = page.evaluate("window.explainer.raceLog.slice()")
    page.evaluate("window.explainer.pauseRace()")
    current = state(page)
    truth = truth_of(current)
    steps = current["race"]["steps"]
    frames = np.array([entry["frame"] for entry in log])
    runs = np.flatnonzero(np.diff(frames) == 1)  # consecutive frames, not across a lap's end
    assert len(runs) > 100
    arc_s = truth.distance([entry["arclength"]["u"] for entry in log])
    naive_s = truth.distance([entry["naive"]["u"] for entry in log])
    np.testing.assert_allclose(
        np.diff(arc_s)[runs], truth.length / steps, rtol=0, atol=1e-9 * truth.length
    )
    naive_steps = np.diff(naive_s)[runs]
    assert naive_steps.max() > 2 * naive_steps.min()
    for entry in log[::17]:
        np.testing.assert_allclose(
            entry["arclength"]["point"], truth(entry["arclength"]["u"]), atol=1e-12
        )
    # one race entry per animation frame: the markers advance with requestAnimationFrame
    times = np.array([entry["time"] for entry in log])
    fps = 1000.0 * (len(times) - 1) / (times[-1] - times[0])
    gaps = np.diff(times)
    print(
        f"\nrace: {fps:.1f} frames/s over {len(times)} frames in headless Chromium "
        f"(frame gap p50 {np.median(gaps):.1f} ms, p95 {np.percentile(gaps, 95):.1f} ms)"
    )


def fifty_point_start(server):
    """The server's opening state with a 50-point curve in place of the opening one."""
    url = urlsplit(server[1])
    connection = http.client.HTTPConnection(url.hostname, url.port, timeout=60)
    connection.request("GET", "/api/start")
    start = json.loads(connection.getresponse().read())
    connection.close()
    x = np.linspace(0.0, 24.0, 50)
    points = np.stack([x, 1.5 * np.sin(x / 1.7)], axis=1)
    tangents = np.gradient(points, axis=0)
    start["curve"] = {
        "points": points.tolist(),
        "tangents_in": tangents.tolist(),
        "tangents_out": tangents.tolist(),
        "closed": False,
    }
    return start


def test_drag_latency_on_a_50_point_curve(browser, server, watch):
    page = open_page(browser, server[1], watch, start=fifty_point_start(server))
    try:
        assert len(state(page)["points"]) == 50
        page.evaluate("window.explainer.latencies.length = 0")
        for index in (10, 25, 40):
            grab = handle(page, "point", index)
            page.mouse.move(grab["x"], grab["y"])
            page.mouse.down()
            for step in range(1, 41):
                page.mouse.move(grab["x"] + step, grab["y"] + 1.5 * step)
                page.wait_for_timeout(16)  # a mouse reports about every 16 ms
            page.mouse.up()
            settle(page)
        latencies = np.array(page.evaluate("window.explainer.latencies.slice()"))
        assert len(latencies) >= 60
        assert_drawn_curve_is_hermite(state(page))
        print(
            f"\ndrag update, 50 points: p50 {np.median(latencies):.2f} ms, "
            f"p95 {np.percentile(latencies, 95):.2f} ms, max {latencies.max():.2f} ms "
            f"over {len(latencies)} moves"
        )
    finally:
        page.close()


def test_idle_page_and_server_use_next_to_no_cpu(page, server):
    page.evaluate("window.explainer.pauseRace(); window.explainer.pauseCar()")
    settle(page)
    page.wait_for_timeout(1000)
    server_pid = server[0].pid
    browser_pids = [pid for pid in descendants(os.getpid()) if pid != server_pid]
    assert len(browser_pids) >= 3  # playwright's driver, Chromium's browser and renderer
    window = 5.0
    shares = cpu_shares({"server": [server_pid], "browser": browser_pids}, window)
    print(
        f"\nidle for {window:.0f} s: server {100 * shares['server']:.1f}% of a core, "
        f"browser and driver {100 * shares['browser']:.1f}% of a core"
    )
    assert not page.evaluate("window.explainer.state.race.playing")


def test_the_car_turns_with_the_mouse_and_switches_mode(page):
    page.locator("text=The original project").first.scroll_into_view_if_needed()
    page.evaluate("window.explainer.pauseCar()")
    view = page.locator("#car-canvas")
    box = view.bounding_box()
    before = view.screenshot()
    middle = (box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.move(*middle)
    page.mouse.down()
    page.mouse.move(middle[0] + 120, middle[1] + 30, steps=8)
    page.mouse.up()
    page.wait_for_timeout(100)
    assert view.screenshot() != before  # the same paused frame, seen from elsewhere
    page.evaluate("window.explainer.setCarMode('up_vector')")
    settle(page)
    assert state(page)["car"]["mode"] == "up_vector"
    page.evaluate("window.explainer.setCarMode('rotation_minimizing')")
    settle(page)
    assert state(page)["car"]["mode"] == "rotation_minimizing"


def test_a_server_error_is_shown_and_the_page_recovers(page, watch):
    """A point that is not a number (JSON null) gets the server's 400, shown on the page."""
    logged = len(watch.errors)
    good = page.evaluate("window.explainer.state.points[0].slice()")
    page.evaluate("window.explainer.state.points[0][0] = NaN")
    grab = handle(page, "point", 2)
    drag(page, grab, (grab["x"] + 10, grab["y"] + 10))
    refused = state(page)["error"]
    assert "curve.points[0]" in refused
    assert "number" in refused
    assert page.locator("#error").is_visible()
    assert "curve.points[0]" in page.inner_text("#error")
    page.evaluate(f"window.explainer.state.points[0] = {json.dumps(good)}")
    grab = handle(page, "point", 2)
    drag(page, grab, (grab["x"] - 10, grab["y"] - 10))
    after = state(page)
    assert after["error"] is None
    assert not page.locator("#error").is_visible()
    assert_drawn_curve_is_hermite(after)
    # Chromium logs each refused fetch as a console error; nothing else may be logged
    assert all("status of 400" in text for text in watch.errors[logged:]), watch.errors[logged:]
    del watch.errors[logged:]


def test_hostile_requests_while_the_page_is_open_get_4xx_and_it_goes_on(page, server):
    url = urlsplit(server[1])

    def ask(method, path, body=None, headers=None):
        connection = http.client.HTTPConnection(url.hostname, url.port, timeout=60)
        connection.request(method, path, body, headers or {})
        response = connection.getresponse()
        answer = response.status, json.loads(response.read())
        connection.close()
        return answer

    curve = {"curve": {**json.loads(json.dumps(state(page)["curve"]))}}
    assert ask("GET", "/../../etc/passwd")[0] == 404
    assert ask("GET", "/api/start", headers={"Host": "attacker.example"})[0] == 403
    assert ask("POST", "/api/curve", '{"curve": NaN}')[0] == 400
    assert ask("POST", "/api/curve", "{")[0] == 400
    assert ask("POST", "/api/curve", json.dumps(curve))[0] == 400  # not a curve object
    assert ask("GET", "/api/nowhere")[0] == 404
    too_many = {
        "curve": {
            "points": [[k, 0.0] for k in range(500)],
            "tangents_in": [[1.0, 0.0]] * 500,
            "tangents_out": [[1.0, 0.0]] * 500,
            "closed": False,
        }
    }
    status, answer = ask("POST", "/api/curve", json.dumps(too_many))
    assert status == 400
    assert "points" in answer["error"]
    assert server[0].poll() is None  # still running
    grab = handle(page, "point", 0)
    drag(page, grab, (grab["x"] + 5, grab["y"] - 5))
    assert_drawn_curve_is_hermite(state(page))


def test_no_outside_request_and_no_console_error(page, watch):
    page.reload()
    ready(page)
    assert watch.outside == []
    assert watch.errors == []
