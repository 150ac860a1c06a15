"""The 3D page in a real browser (Chromium via Playwright): it loads offline and draws Pepper.

The page is served from this process, so the test can hide the robot and see the pixels
change; tests/e2e/test_viz.py opens it through the study server's ``/viz/``.
"""

from __future__ import annotations

import io
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from playwright.sync_api import Page, Playwright

from demoshape.services.context import ServiceContext
from demoshape.sim.teacher import SimulatedTeacher
from demoshape.viz.gate import SECRET_HEADER
from demoshape.viz.live import VizHandle
from support.browser import ARGS, CHROMIUM, screenshot_directory
from viz.steps import SECRET, enrol_active_first, practise, record_aimed, wait_for

pytestmark = pytest.mark.slow


def _pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def _robot_toggle(page: Page, viz: VizHandle, deadline_s: float) -> tuple[bytes, int]:
    """A screenshot with the robot and how many pixels hiding it changes, polled until the
    meshes have arrived and rendered (the change exceeds 2 000 pixels) or the deadline."""
    started, changed, with_robot = time.monotonic(), 0, page.screenshot()
    while time.monotonic() - started < deadline_s:
        with_robot = page.screenshot()
        viz.scene.robot_frame.visible = False
        hidden_at = time.monotonic()
        while changed <= 2_000 and time.monotonic() - hidden_at < 2.0:
            difference = np.abs(_pixels(with_robot) - _pixels(page.screenshot())).sum(axis=2)
            changed = int((difference > 30).sum())
        viz.scene.robot_frame.visible = True
        if changed > 2_000:
            break
        page.wait_for_timeout(200)
    return with_robot, changed


def test_page_loads_offline_and_draws_the_robot(
    viz: VizHandle, context: ServiceContext, playwright: Playwright, tmp_path: Path
) -> None:
    pid = enrol_active_first(context)
    wait_for(lambda: viz.state is not None and viz.state.participant_id == pid, 3.0)
    practise(context, pid)
    with SimulatedTeacher(4) as teacher:
        for _ in range(5):
            last = record_aimed(context, pid, teacher).demonstration.id
    wait_for(lambda: viz.state is not None and getattr(viz.state.latest, "id", 0) == last, 1.0)
    wait_for(lambda: not viz.scene.animating, 10.0)
    requests: list[str] = []
    browser = playwright.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
    try:
        # The study server's proxy adds the secret; here the browser sends it itself.
        headers = {SECRET_HEADER: SECRET}
        page = browser.new_page(viewport={"width": 1280, "height": 800}, extra_http_headers=headers)
        page.on("request", lambda request: requests.append(request.url))
        page.goto(viz.url)
        page.wait_for_selector("canvas", timeout=20_000)
        wait_for(lambda: len(viz.server.get_clients()) == 1, 10.0)
        assert viz.state is not None
        page.get_by_text(viz.state.code).first.wait_for(timeout=30_000)
        # The notice that WebGL renders in software (no GPU here) would cover the scene. A
        # dispatched click, not a pointer click: a busy software renderer can keep the page from
        # answering the pointer's actionability checks for longer than any timeout.
        notice = page.locator(".mantine-Notification-root button")
        if notice.count():
            notice.first.dispatch_event("click", timeout=60_000)
        with_robot, changed = _robot_toggle(page, viz, deadline_s=60.0)
    finally:
        browser.close()
    (screenshot_directory(tmp_path) / "viz.png").write_bytes(with_robot)
    # The robot is drawn: hiding it changes a sizeable patch of the canvas.
    assert changed > 2_000
    # Offline: everything comes from the viser server itself (or blobs it made).
    local = (viz.url, viz.url.replace("http", "ws"), "blob:", "data:")
    assert requests and all(url.startswith(local) for url in requests), requests
