"""The 3D page in a real browser (Chromium via Playwright): it loads offline and draws Pepper."""

from __future__ import annotations

import io
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from playwright.sync_api import Playwright

from demoshape.services.context import ServiceContext
from demoshape.sim.teacher import SimulatedTeacher
from demoshape.viz import VizHandle
from e2e.conftest import ARGS, CHROMIUM, screenshot_directory
from viz.conftest import enrol_active_first, practise, record_aimed, wait_for

pytestmark = pytest.mark.slow


def _pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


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
        page = browser.new_page(viewport={"width": 1280, "height": 800})
        page.on("request", lambda request: requests.append(request.url))
        page.goto(viz.url)
        page.wait_for_selector("canvas", timeout=20_000)
        wait_for(lambda: len(viz.server.get_clients()) == 1, 10.0)
        assert viz.state is not None
        page.get_by_text(viz.state.code).first.wait_for(timeout=10_000)
        # The notice that WebGL renders in software (no GPU here) would cover the scene.
        notice = page.locator(".mantine-Notification-root button")
        if notice.count():
            notice.first.click()
        time.sleep(3.0)  # let the scene's meshes arrive and render
        with_robot = page.screenshot()
        viz.scene.robot_frame.visible = False
        time.sleep(1.5)
        without_robot = page.screenshot()
        viz.scene.robot_frame.visible = True
    finally:
        browser.close()
    (screenshot_directory(tmp_path) / "viz.png").write_bytes(with_robot)
    # The robot is drawn: hiding it changes a sizeable patch of the canvas.
    changed = np.abs(_pixels(with_robot) - _pixels(without_robot)).sum(axis=2) > 30
    assert changed.sum() > 2_000
    # Offline: everything comes from the viser server itself (or blobs it made).
    local = (viz.url, viz.url.replace("http", "ws"), "blob:", "data:")
    assert requests and all(url.startswith(local) for url in requests), requests
