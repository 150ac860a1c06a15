"""The 3D page runs in a process of its own next to the real server, and ends with it."""

from __future__ import annotations

import time
from pathlib import Path

import httpx
import pytest

from support.api import TOKEN
from support.server import Server


def _serving(url: str, headers: dict[str, str]) -> bool:
    return httpx.get(url, headers=headers, timeout=10.0).status_code == 200


def _answering(url: str) -> bool:
    """Whether anything answers at ``url`` (the page's process refuses us: 403)."""
    try:
        return httpx.get(url, timeout=2.0).status_code == 403
    except httpx.TransportError:
        return False


def _gone_within(url: str, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if not _answering(url):
            return True
        time.sleep(0.1)
    return False


@pytest.mark.parametrize("ending", ["stop", "kill"])
def test_the_page_lives_and_ends_with_the_server(tmp_path: Path, ending: str) -> None:
    server = Server(tmp_path, viz_port=1)
    server.start(timeout=90)
    headers = {"Authorization": f"Bearer {TOKEN}"}
    page = f"http://127.0.0.1:{server.viz_process_port()}/"
    try:
        assert _serving(f"{server.url}/viz/", headers)
        assert _answering(page)
        # The API keeps answering while the page's process is up.
        study = httpx.post(
            f"{server.url}/api/studies", json={"preset": "paper-ballthrow"}, headers=headers
        )
        assert study.status_code == 201
    finally:
        if ending == "kill":
            server.kill()  # SIGKILL: no shutdown code runs in the server
        else:
            server.stop()
    assert _gone_within(page, 10.0), "the 3D page outlived the server"
