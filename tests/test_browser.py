"""The app the README way, in headless Chromium: ``rrt-gpmp2 serve``, open the page, wait for
the scene, press Plan, wait for the path, paint a wall with a click, keep a screenshot.

Uses Debian's ``/usr/bin/chromium`` through Playwright (never a downloaded browser). The
screenshot is kept as ``artifacts/browser.png``.
"""

from __future__ import annotations

import io
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = "/usr/bin/chromium"
ARTIFACTS = Path(__file__).resolve().parent.parent / "artifacts"
CHROMIUM_ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic",
    "--use-gl=swiftshader", "--enable-unsafe-swiftshader",
]  # fmt: skip
BUDGET_S = 240.0  # the whole test, server start included: a bound for a hung page, not a speed target
FREE_RGB = np.array((246, 246, 240))

pytestmark = [
    pytest.mark.browser,
    pytest.mark.server,
    pytest.mark.skipif(not os.path.exists(CHROMIUM), reason=f"no Chromium at {CHROMIUM}"),
]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Budget:
    """One deadline for the whole test: each wait gets what is left of it (ms)."""

    def __init__(self, seconds: float) -> None:
        self.end = time.monotonic() + seconds

    def ms(self, cap_s: float) -> float:
        left = self.end - time.monotonic()
        if left <= 0:
            pytest.fail(f"the browser test ran over its {BUDGET_S:.0f} s budget")
        return 1000.0 * min(cap_s, left)


@pytest.fixture
def budget() -> Budget:
    return Budget(BUDGET_S)


@pytest.fixture
def app_server(tmp_path, budget: Budget) -> Iterator[tuple[str, subprocess.Popen]]:
    """``rrt-gpmp2 serve`` on free ports; yields the page URL once both servers answer."""
    port, viser_port = _free_port(), _free_port()
    exe = shutil.which("rrt-gpmp2") or sys.executable
    cmd = [exe] if exe != sys.executable else [exe, "-m", "app.cli"]
    # this checkout's code, whichever checkout the installed entry point was made from
    root = str(Path(__file__).resolve().parent.parent)
    env = dict(os.environ, RRT_GPMP2_WORKERS="1", RRT_GPMP2_DATA_DIR=str(tmp_path / "mazes"),
               PYTHONPATH=os.pathsep.join(filter(None, (root, os.environ.get("PYTHONPATH")))))
    proc = subprocess.Popen(
        [*cmd, "serve", "--port", str(port), "--viser-port", str(viser_port)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
    )
    lines: list[str] = []
    threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True).start()  # type: ignore[arg-type]
    url = f"http://127.0.0.1:{port}/"
    deadline = time.monotonic() + budget.ms(60) / 1000
    while True:
        try:
            with urllib.request.urlopen(url + "scene-info", timeout=2) as r:
                assert json.load(r)["viser_port"] == viser_port
            with urllib.request.urlopen(f"http://127.0.0.1:{viser_port}/", timeout=2):
                break
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                proc.kill()
                pytest.fail("rrt-gpmp2 serve did not start:\n" + "".join(lines))
            time.sleep(0.3)
    proc.lines = lines  # type: ignore[attr-defined]  (the server's log, for the live test)
    try:
        yield url, proc
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            code = proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            pytest.fail("rrt-gpmp2 serve did not stop on SIGTERM:\n" + "".join(lines))
        assert code == 0, "".join(lines)
        assert any(f"127.0.0.1:{viser_port}" in ln for ln in lines), "viser URL not printed"


def _walls(frame) -> int:
    text = frame.get_by_text(re.compile(r"walls: \d+ cells")).inner_text()
    return int(re.search(r"walls: (\d+) cells", text).group(1))  # type: ignore[union-attr]


def _free_spot(png: bytes, box: dict) -> tuple[float, float]:
    """A page point inside ``box`` over open floor: no wall, path or marker within 10 px."""
    from PIL import Image
    from scipy import ndimage

    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    free = np.abs(img - FREE_RGB).sum(axis=2) < 40
    clear = ndimage.binary_erosion(free | (np.abs(img - (205, 210, 220)).sum(axis=2) < 60),
                                   np.ones((21, 21), bool))  # fmt: skip
    clear &= free
    inside = np.zeros_like(clear)
    x0, y0 = int(box["x"]), int(box["y"])
    x1, y1 = int(box["x"] + 0.62 * box["width"]), int(box["y"] + box["height"])  # not the panel
    inside[y0:y1, x0:x1] = True
    ys, xs = np.nonzero(clear & inside)
    assert len(ys), "no open floor visible"
    cx, cy = box["x"] + 0.3 * box["width"], box["y"] + 0.5 * box["height"]
    k = int(np.argmin((ys - cy) ** 2 + (xs - cx) ** 2))
    return float(xs[k]), float(ys[k])


def _open(browser, url: str):
    """A page on ``url`` in Debian's Chromium, and the list its page errors go to."""
    page = browser.new_page(viewport={"width": 1400, "height": 860})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url)
    return page, errors


def test_browser_plan_and_paint(app_server, budget: Budget) -> None:
    from playwright.sync_api import sync_playwright

    url, _ = app_server
    ARTIFACTS.mkdir(exist_ok=True)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            page, errors = _open(browser, url)
            assert page.get_by_role("link", name="API docs").get_attribute("href") == "/docs"
            assert page.get_by_role("link", name="Benchmarks").count() == 1
            frame = page.frame_locator("#scene")
            frame.locator("canvas").first.wait_for(timeout=budget.ms(45))
            status = frame.locator("#plan-status")
            # the scene opens on paper-1, planned
            status.filter(has_text="success:").wait_for(timeout=budget.ms(60))
            close = frame.locator("#webgl-software-rendering .mantine-Notification-closeButton")
            if close.count():
                close.first.click()

            seq = int(status.get_attribute("data-seq") or 0)
            frame.get_by_role("button", name="Plan", exact=True).click()
            # a newer status than the opening plan's, and a successful one
            scene = next(f for f in page.frames if f is not page.main_frame)
            scene.wait_for_function(
                "seq => { const s = document.querySelector('#plan-status');"
                " return s && +s.dataset.seq > seq && s.dataset.kind === 'ok'; }",
                arg=seq + 1, timeout=budget.ms(60),
            )
            assert re.match(r"success: \d+ m", status.inner_text())
            frame.get_by_text(re.compile(r"step \d+ / \d+: final path")).wait_for(
                timeout=budget.ms(30)
            )

            walls = _walls(frame)
            canvas = frame.locator("canvas").first
            box = canvas.bounding_box()
            assert box is not None
            x, y = _free_spot(page.screenshot(), box)
            page.mouse.click(x, y)  # paints a square of the default brush (4 cells on paper-1)
            frame.get_by_text(re.compile(r"\(edited\)")).wait_for(timeout=budget.ms(15))
            assert _walls(frame) == walls + 16
            time.sleep(1.0)
            page.screenshot(path=str(ARTIFACTS / "browser.png"))
            assert not errors, errors
        finally:
            browser.close()


LATENCY_JS = """() => {
  // pointer up -> the status of the re-plan's result, one animation frame later (drawn)
  window.__lat = []; window.__upAt = null; window.__wall = [];
  window.addEventListener('pointerup', () => { window.__upAt = performance.now();
                                               window.__upWall = Date.now(); }, true);
  new MutationObserver(() => {
    const s = document.querySelector('#plan-status');
    if (!s || window.__upAt === null) return;
    if (s.dataset.kind === 'ok' && s.textContent.includes('re-planned')) {
      const up = window.__upAt; window.__upAt = null;
      const upWall = window.__upWall, seen = Date.now();
      requestAnimationFrame(() => { window.__lat.push(performance.now() - up);
                                    window.__wall.push([upWall, seen, Date.now()]); });
    }
  }).observe(document.body, {subtree: true, childList: true, characterData: true,
                             attributes: true});
}"""


def _path_spot(png: bytes, box: dict) -> tuple[float, float]:
    """A page point on the drawn (orange) final path inside ``box``, as far as can be from
    the start and goal markers (and their gizmos)."""
    from PIL import Image
    from scipy import ndimage

    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    path = np.abs(img - (255, 140, 0)).sum(axis=2) < 90  # drawn about (238, 163, 38)
    markers = (np.abs(img - (0, 170, 60)).sum(axis=2) < 150) | \
        (np.abs(img - (220, 30, 30)).sum(axis=2) < 150)
    inside = np.zeros_like(path)
    x0, y0 = int(box["x"]), int(box["y"])
    # not the panel (right), the axes widget (bottom left) or a notification (top left)
    inside[y0 + 60:int(y0 + box["height"]) - 90, x0 + 90:int(x0 + 0.62 * box["width"])] = True
    path &= inside
    assert path.any(), "no path drawn"
    far = ndimage.distance_transform_edt(~markers) if markers.any() else np.ones(path.shape)
    ys, xs = np.nonzero(path)
    k = int(np.argmax(far[ys, xs]))
    return float(xs[k]), float(ys[k])


def test_browser_live_replan_after_a_stroke(app_server, budget: Budget) -> None:
    """Paint a wall across the drawn path: a new path appears without pressing Plan. Prints
    the latency from the pointer going up to the new path drawn (no assertion on it)."""
    from playwright.sync_api import sync_playwright

    url, proc = app_server
    ARTIFACTS.mkdir(exist_ok=True)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            page, errors = _open(browser, url)
            frame = page.frame_locator("#scene")
            frame.locator("canvas").first.wait_for(timeout=budget.ms(45))
            status = frame.locator("#plan-status")
            status.filter(has_text="success:").wait_for(timeout=budget.ms(60))
            frame.get_by_text(re.compile(r"step \d+ / \d+: final path")).wait_for(
                timeout=budget.ms(60)
            )
            close = frame.locator("#webgl-software-rendering .mantine-Notification-closeButton")
            if close.count():
                close.first.click()
            scene = next(f for f in page.frames if f is not page.main_frame)
            scene.evaluate(LATENCY_JS)
            canvas = frame.locator("canvas").first
            box = canvas.bounding_box()
            assert box is not None
            latencies = []
            for attempt in range(2):
                time.sleep(0.5)
                x, y = _path_spot(page.screenshot(), box)
                walls = _walls(frame)
                seq = int(status.get_attribute("data-seq") or 0)
                # a short stroke (about 25 m on paper-1's 50 m corridors): the path must move,
                # the maze stays connected
                page.mouse.move(x - 16, y - 2)
                page.mouse.down()
                for k in range(1, 9):
                    page.mouse.move(x - 16 + 4 * k, y - 2 + 0.5 * k, steps=2)
                # mid-stroke: the old path is stale (faded, a banner), never shown as current
                try:
                    scene.wait_for_function(
                        "() => document.querySelector('#plan-status')?.dataset.kind === 'stale'",
                        timeout=budget.ms(20),
                    )
                except Exception:
                    page.screenshot(path=str(ARTIFACTS / "browser-live-failed.png"))
                    raise AssertionError(f"stroke {attempt} at ({x:.0f}, {y:.0f}): no stale "
                                         f"banner; status {status.inner_text()!r}") from None
                if attempt == 0:
                    page.screenshot(path=str(ARTIFACTS / "browser-live-stale.png"))
                page.mouse.up()
                scene.wait_for_function(
                    "seq => { const s = document.querySelector('#plan-status');"
                    " return s && +s.dataset.seq > seq && s.dataset.kind === 'ok'"
                    " && s.textContent.includes('re-planned'); }",
                    arg=seq, timeout=budget.ms(60),
                )
                assert _walls(frame) > walls  # the stroke painted, and nobody pressed Plan
                scene.wait_for_function("n => window.__lat.length >= n", arg=attempt + 1,
                                        timeout=budget.ms(5))  # fmt: skip
                latencies = scene.evaluate("window.__lat")
                if attempt == 0:
                    time.sleep(0.5)
                    page.screenshot(path=str(ARTIFACTS / "browser-live-replanned.png"))
            print(f"\nlive re-plan latency, pointer up -> new path drawn (ms): "
                  f"{', '.join(f'{v:.0f}' for v in latencies)}")
            walls = scene.evaluate("window.__wall")
            logs = [ln for ln in proc.lines if "live re-plan:" in ln][-len(walls):]
            for (up, seen, drawn), line in zip(walls, logs, strict=False):
                text = line.split("live re-plan: ", 1)[1].strip()
                print("  server:", text)
                m = re.search(r"\[wall ([\d.]+) -> ([\d.]+)\]", text)
                if m:  # the same machine's clock: where the browser's time went
                    changed, shown = (1000 * float(v) for v in m.groups())
                    print(f"  pointer up -> the server has the stroke's end {changed - up:.0f}"
                          f" ms; server {shown - changed:.0f} ms; its result -> the page has"
                          f" it {seen - shown:.0f} ms; -> drawn (next frame) "
                          f"{drawn - seen:.0f} ms")
            # Ctrl+Z takes the last stroke back (and plans again)
            walls = _walls(frame)
            frame.locator("body").press("Control+z")  # viser's command hotkey
            frame.get_by_text(re.compile(r"walls: \d+ cells")).filter(
                has_not_text=f"walls: {walls} cells").wait_for(timeout=budget.ms(15))
            assert _walls(frame) < walls
            assert not errors, errors
        finally:
            browser.close()
