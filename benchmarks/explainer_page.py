"""The explainer page's figures in headless Chromium: drag latency, race frame rate, idle CPU.

Run from the project root (Chromium from Debian's packages, playwright from the test extra)::

    python benchmarks/explainer_page.py [--runs 3]

Each run starts ``python -m hermite demo --no-browser`` and a fresh headless Chromium, waits
until the page is ready (kernels compiled or loaded from numba's cache, so no compile is
timed), then:

- drags three points of a curve by 40 real mouse moves each, 16 ms apart, and reads the page's
  own latencies (``window.explainer.latencies``: from the pointermove event to the end of the
  redraw with the server's answer), on the opening 5-point curve and on a 50-point curve;
- times 200 round trips of the 50-point ``/api/curve`` request by ``fetch`` and by the page's
  WebSocket, from inside the page;
- plays the race for 3 s and counts its frames per second (one race step per
  ``requestAnimationFrame`` callback);
- pauses every animation and measures the CPU time the server and the browser use in 5 s.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from processes import CHROMIUM_FLAGS, cpu_shares, descendants, find_chromium


def start_server():
    process = subprocess.Popen(
        [sys.executable, "-m", "hermite", "demo", "--no-browser"],
        stdout=subprocess.PIPE,
        text=True,
    )
    for line in process.stdout:
        if re.fullmatch(r"http://127\.0\.0\.1:\d+/\n", line):
            return process, line.strip()
    raise RuntimeError("the server printed no URL")


def wavy_curve(n):
    x = np.linspace(0.0, 24.0, n)
    points = np.stack([x, 1.5 * np.sin(x / 1.7)], axis=1)
    tangents = np.gradient(points, axis=0)
    return {
        "points": points.tolist(),
        "tangents_in": tangents.tolist(),
        "tangents_out": tangents.tolist(),
        "closed": False,
    }


def open_page(browser, url, curve=None):
    page = browser.new_page(viewport={"width": 1280, "height": 900}, bypass_csp=True)
    if curve is not None:

        def replace_start(route):
            start = json.loads(route.fetch().text())
            start["curve"] = curve
            route.fulfill(status=200, content_type="application/json", body=json.dumps(start))

        page.route("**/api/start", replace_start)
    page.goto(url)
    page.wait_for_function(
        "window.explainer && window.explainer.state.revision > 0", timeout=180_000
    )
    page.wait_for_timeout(1500)
    page.evaluate("window.explainer.idle()")
    return page


def drag_latencies(page, indices):
    page.evaluate("window.explainer.latencies.length = 0")
    for index in indices:
        grab = next(
            h
            for h in page.evaluate("window.explainer.handles()")
            if h["kind"] == "point" and h["index"] == index
        )
        page.mouse.move(grab["x"], grab["y"])
        page.mouse.down()
        for step in range(1, 41):
            page.mouse.move(grab["x"] + step, grab["y"] + 1.5 * step)
            page.wait_for_timeout(16)
        page.mouse.up()
        page.wait_for_timeout(400)
        page.evaluate("window.explainer.idle()")
    return np.array(page.evaluate("window.explainer.latencies.slice()"))


ROUND_TRIPS = """async (curve) => {
  const body = JSON.stringify({curve});
  const times = {fetch: [], socket: []};
  for (let i = 0; i < 200; i++) {
    const t = performance.now();
    const r = await fetch('/api/curve', {method: 'POST', body,
                                         headers: {'Content-Type': 'application/json'}});
    await r.json();
    times.fetch.push(performance.now() - t);
  }
  const ws = new WebSocket(`ws://${location.host}/api/ws`);
  await new Promise((resolve) => { ws.onopen = resolve; });
  for (let i = 0; i < 200; i++) {
    const t = performance.now();
    ws.send(JSON.stringify({id: i, route: '/api/curve', body: {curve}}));
    await new Promise((resolve) => { ws.onmessage = (e) => { JSON.parse(e.data); resolve(); }; });
    times.socket.push(performance.now() - t);
  }
  ws.close();
  return times;
}"""


def one_run(playwright, chromium):
    server, url = start_server()
    browser = playwright.chromium.launch(executable_path=chromium, args=CHROMIUM_FLAGS)
    figures = {}
    try:
        page = open_page(browser, url)
        figures["drag, 5 points"] = drag_latencies(page, (1, 2, 3))
        page.locator("text=See the difference").first.scroll_into_view_if_needed()
        page.evaluate("window.explainer.raceLog.length = 0; window.explainer.playRace()")
        page.wait_for_timeout(3000)
        times = np.array(page.evaluate("window.explainer.raceLog.map((e) => e.time)"))
        figures["race fps"] = 1000.0 * (len(times) - 1) / (times[-1] - times[0])
        page.evaluate("window.explainer.pauseRace(); window.explainer.pauseCar()")
        page.wait_for_timeout(1000)
        others = [pid for pid in descendants(os.getpid()) if pid != server.pid]
        shares = cpu_shares({"server": [server.pid], "browser": others}, 5.0)
        figures["idle server"], figures["idle browser"] = shares["server"], shares["browser"]
        page.close()
        page = open_page(browser, url, wavy_curve(50))
        figures["drag, 50 points"] = drag_latencies(page, (10, 25, 40))
        trips = page.evaluate(ROUND_TRIPS, wavy_curve(50))
        figures["fetch"] = np.array(trips["fetch"][20:])
        figures["socket"] = np.array(trips["socket"][20:])
        page.close()
    finally:
        browser.close()
        server.terminate()
        server.communicate(timeout=30)
    return figures


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    arguments = parser.parse_args()
    from playwright.sync_api import sync_playwright

    chromium = find_chromium()
    with sync_playwright() as playwright:
        runs = [one_run(playwright, chromium) for _ in range(arguments.runs)]
    print("| run | drag 5 pts p50 / p95 | drag 50 pts p50 / p95 | /api/curve 50 pts: fetch / "
          "WebSocket p50 | race fps | idle CPU: server / browser |")  # fmt: skip
    print("|---|---:|---:|---:|---:|---:|")
    for k, f in enumerate(runs, 1):
        small, large = f["drag, 5 points"], f["drag, 50 points"]
        print(
            f"| {k} | {np.median(small):.1f} / {np.percentile(small, 95):.1f} ms "
            f"| {np.median(large):.1f} / {np.percentile(large, 95):.1f} ms "
            f"| {np.median(f['fetch']):.1f} / {np.median(f['socket']):.1f} ms "
            f"| {f['race fps']:.1f} "
            f"| {100 * f['idle server']:.1f}% / {100 * f['idle browser']:.1f}% |"
        )


if __name__ == "__main__":
    main()
