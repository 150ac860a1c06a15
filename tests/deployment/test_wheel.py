"""The wheel installs whole: built from the sources, installed outside the checkout, it serves.

The wheel is built from a copy of the sources the Dockerfile's wheel stage copies, so the
checkout gets no build/ or egg-info folder. It goes into a fresh venv without its dependencies:
a ``.pth`` file there makes the project venv's site-packages importable (no second download of
torch), while the checkout's editable demoshape stays out, since the ``.pth`` files of a folder
that a ``.pth`` adds are not read. The price: the two venvs must share Python 3.11.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import sysconfig
import time
import venv
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx
import pytest

from support.server import free_port

ROOT = Path(__file__).resolve().parents[2]
DIST = ROOT / "frontend" / "dist"
START_TIMEOUT = 180.0
LEFT_OUT = shutil.ignore_patterns("__pycache__", "*.py[cod]", "*.egg-info")

pytestmark = pytest.mark.slow


def sources(into: Path, *, with_pages: bool) -> Path:
    """A copy of what the wheel is built from (the built frontend only if ``with_pages``)."""
    into.mkdir()
    for name in ("pyproject.toml", "setup.py", "MANIFEST.in", "README.md"):
        shutil.copy2(ROOT / name, into / name)
    for folder in ("backend", "migrations"):
        shutil.copytree(ROOT / folder, into / folder, ignore=LEFT_OUT)
    if with_pages:
        if not (DIST / "index.html").is_file():
            pytest.fail("frontend/dist is not built: run `make frontend`", pytrace=False)
        shutil.copytree(DIST, into / "frontend" / "dist")
    return into


def build_wheel(source: Path, out: Path) -> subprocess.CompletedProcess[str]:
    """``pip wheel`` of ``source`` into ``out``, with this venv's setuptools (no download)."""
    command = [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation"]
    return subprocess.run(
        [*command, "--quiet", "-w", str(out), str(source)],
        capture_output=True,
        text=True,
        check=False,
        cwd=source,
        env=clean_env(),
    )


def clean_env() -> dict[str, str]:
    """This process's environment without PYTHONPATH (the checkout) or demoshape's settings."""
    return {
        name: value
        for name, value in os.environ.items()
        if name not in ("PYTHONPATH", "DATABASE_URL") and not name.startswith("DEMOSHAPE_")
    }


def fresh_venv(where: Path, wheel: Path) -> Path:
    """A venv with ``wheel`` installed alone, then this venv's packages made importable."""
    venv.create(where, with_pip=False)
    python = where / "bin" / "python"
    install = [sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps"]
    subprocess.run([*install, "--quiet", str(wheel)], check=True, env=clean_env())
    # After the install: pip would otherwise see the project venv's demoshape as installed.
    site = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    ours = dict.fromkeys((sysconfig.get_path("purelib"), sysconfig.get_path("platlib")))
    (Path(site) / "demoshape-dependencies.pth").write_text("".join(f"{p}\n" for p in ours))
    return python


def wait_healthy(url: str, server: subprocess.Popen[bytes], log: Path) -> httpx.Response:
    """``/api/health``'s answer once the server answers at all (bounded by START_TIMEOUT)."""
    deadline = time.monotonic() + START_TIMEOUT
    while time.monotonic() < deadline:
        if server.poll() is not None:
            pytest.fail(f"the server exited ({server.returncode}):\n{log.read_text()}")
        try:
            return httpx.get(f"{url}/api/health", timeout=5.0)
        except httpx.TransportError:
            time.sleep(0.2)
    pytest.fail(f"no answer from {url} in {START_TIMEOUT} s:\n{log.read_text()}")


@contextmanager
def serving(python: Path, folder: Path, log: Path) -> Iterator[tuple[str, httpx.Response]]:
    """``demoshape serve`` of ``python``'s venv in ``folder`` on SQLite there, without the 3D
    page: its URL and first health answer; stopped afterwards."""
    port = free_port()
    env = clean_env() | {
        "DATABASE_URL": f"sqlite:///{folder / 'demoshape.db'}",
        "DEMOSHAPE_VIZ_PORT": "0",
    }
    command = [str(python.parent / "demoshape"), "serve", "--port", str(port)]
    with log.open("wb") as out:
        server = subprocess.Popen(command, cwd=folder, env=env, stdout=out, stderr=out)
    try:
        url = f"http://127.0.0.1:{port}"
        yield url, wait_healthy(url, server, log)
    finally:
        server.terminate()
        try:
            server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait(timeout=10)


def test_a_wheel_without_the_built_frontend_fails_to_build(tmp_path: Path) -> None:
    result = build_wheel(sources(tmp_path / "src", with_pages=False), tmp_path / "wheels")
    assert result.returncode != 0
    assert "build the frontend first (`make frontend`" in result.stdout + result.stderr
    assert not list((tmp_path / "wheels").glob("*.whl"))


def test_the_installed_wheel_serves_the_pages_and_migrates(tmp_path: Path) -> None:
    result = build_wheel(sources(tmp_path / "src", with_pages=True), tmp_path / "wheels")
    assert result.returncode == 0, result.stdout + result.stderr
    (wheel,) = (tmp_path / "wheels").glob("demoshape-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "demoshape/store/migrations/env.py" in names
    assert "demoshape/web/frontend/index.html" in names
    assert not any("__pycache__" in name for name in names)

    python = fresh_venv(tmp_path / "venv", wheel)
    run = tmp_path / "run"
    run.mkdir()
    where = subprocess.run(
        [str(python), "-c", "import demoshape; print(demoshape.__file__)"],
        capture_output=True,
        text=True,
        check=True,
        cwd=run,
        env=clean_env(),
    ).stdout.strip()
    assert Path(where).is_relative_to(tmp_path / "venv"), where

    with serving(python, run, tmp_path / "server.log") as (url, health):
        assert health.status_code == 200, health.text
        assert health.json()["status"] == "ok"
        page = httpx.get(f"{url}/", timeout=5.0)
        assert page.status_code == 200
        assert page.headers["content-type"].startswith("text/html")
        assert page.text == (DIST / "index.html").read_text()
        assets = re.findall(r'"/assets/([^"]+)"', page.text)
        assert assets
        for asset in assets:
            assert httpx.get(f"{url}/assets/{asset}", timeout=5.0).status_code == 200, asset
    assert (run / "demoshape.db").is_file()
