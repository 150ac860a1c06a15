"""End-to-end fixtures: a real uvicorn server on a fresh SQLite file, real Chromium via Playwright.

Needs Debian's ``chromium`` (``make browser``) and the built frontend (``make frontend``); the
browser's arguments, contexts and screenshots are in ``tests/support/browser.py``.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from playwright.sync_api import (
    Browser,
    BrowserContext,
    Page,
    Playwright,
)

from demoshape.client import ApiClient, connect
from support.api import TOKEN
from support.browser import ARGS, CHROMIUM, DIST, new_context, screenshot_directory
from support.server import Server
from support.shared_servers import SharedServers


def _require() -> None:
    if not CHROMIUM.exists():
        pytest.fail("Chromium is missing: run `make browser` (apt-get install chromium)")
    if not (DIST / "index.html").is_file():
        pytest.fail("the frontend is not built: run `make frontend`")


@pytest.fixture(scope="session")
def server(shared_servers: SharedServers) -> Server:
    """The test process's plain shared server (each test makes its own studies)."""
    _require()
    return shared_servers.plain()


@pytest.fixture(scope="session")
def viz_server(shared_servers: SharedServers) -> Server:
    """The test process's shared server with the 3D page on (at ``/viz/``)."""
    _require()
    return shared_servers.viz()


@pytest.fixture
def api(server: Server) -> Iterator[ApiClient]:
    """An authenticated API client of ``server``."""
    with connect(server.url, TOKEN, timeout_s=30.0) as client:
        yield client


@pytest.fixture(scope="session")
def browser(playwright: Playwright) -> Iterator[Browser]:
    _require()
    launched = playwright.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
    yield launched
    launched.close()


@pytest.fixture
def context(browser: Browser) -> Iterator[BrowserContext]:
    """A signed-in desktop context."""
    created = new_context(browser, signed_in=True)
    yield created
    created.close()


@pytest.fixture
def page(context: BrowserContext) -> Page:
    return context.new_page()


@pytest.fixture
def stations(browser: Browser) -> Iterator[tuple[BrowserContext, BrowserContext]]:
    """Stations A and B: two signed-in contexts (each its own localStorage, its own queue)."""
    a = new_context(browser, signed_in=True)
    b = new_context(browser, signed_in=True)
    yield a, b
    a.close()
    b.close()


@pytest.fixture(scope="session")
def shots(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Where screenshots go."""
    return screenshot_directory(tmp_path_factory.mktemp("screenshots"))
