"""HTTPS: a real server on a self-signed certificate made here, and ``serve``'s TLS options."""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Iterator
from http.cookies import SimpleCookie
from pathlib import Path

import httpx
import pytest
from typer.testing import CliRunner

from demoshape.cli import app
from demoshape.client import paths
from support.server import Server


def self_signed(directory: Path) -> tuple[Path, Path]:
    """A certificate for 127.0.0.1 valid for a day, and its unencrypted key (PEM files)."""
    openssl = shutil.which("openssl")
    if openssl is None:
        pytest.fail("openssl is missing (apt-get install openssl)")
    cert, key = directory / "cert.pem", directory / "key.pem"
    command = [openssl, "req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1"]
    command += ["-nodes", "-days", "1", "-subj", "/CN=127.0.0.1"]
    command += ["-addext", "subjectAltName=IP:127.0.0.1", "-keyout", str(key), "-out", str(cert)]
    subprocess.run(command, check=True, capture_output=True)
    return cert, key


@pytest.fixture(scope="module")
def tls_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """A server on HTTPS only, with a certificate of its own."""
    root = tmp_path_factory.mktemp("tls-server")
    running = Server(root, tls=self_signed(root))
    running.start()
    yield running
    running.stop()


def test_https_with_hsts_for_a_client_trusting_the_certificate(tls_server: Server) -> None:
    assert tls_server.url.startswith("https://")
    with httpx.Client(base_url=tls_server.url, verify=tls_server.verify) as client:
        for path in (paths.HEALTH, "/docs", "/no/such/page"):
            response = client.get(path)
            assert response.headers["strict-transport-security"] == "max-age=31536000", path
            assert response.headers["x-content-type-options"] == "nosniff", path
        assert client.get(paths.HEALTH).json()["status"] == "ok"


def test_the_sign_in_sets_a_secure_cookie_for_the_3d_page(tls_server: Server) -> None:
    body = {"username": "admin", "password": "correct horse battery"}
    with httpx.Client(base_url=tls_server.url, verify=tls_server.verify) as client:
        login = client.post(paths.LOGIN, json=body)
    assert login.status_code == 201, login.text
    cookie: SimpleCookie = SimpleCookie()
    cookie.load(login.headers["set-cookie"])
    assert cookie["demoshape_viz"]["secure"] is True
    assert cookie["demoshape_viz"]["path"] == "/viz"


def test_a_client_not_trusting_the_certificate_is_refused(tls_server: Server) -> None:
    with pytest.raises(httpx.ConnectError, match="CERTIFICATE_VERIFY_FAILED"):
        httpx.get(tls_server.url + paths.HEALTH)


def test_plain_http_gets_no_answer(tls_server: Server) -> None:
    plain = tls_server.url.replace("https://", "http://")
    with pytest.raises(httpx.RemoteProtocolError):
        httpx.get(plain + paths.HEALTH, timeout=5.0)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--ssl-certfile", "cert.pem"], "give both or neither"),
        (["--ssl-keyfile", "key.pem"], "give both or neither"),
        (["--ssl-certfile", "missing.pem", "--ssl-keyfile", "key.pem"], "is not a file"),
    ],
)
def test_tls_options_go_together(
    args: list[str], message: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "cert.pem").write_text("x")
    (tmp_path / "key.pem").write_text("x")
    result = CliRunner().invoke(app, ["serve", *args])
    assert result.exit_code == 2
    assert result.stderr.count("\n") == 1
    assert message in result.stderr
