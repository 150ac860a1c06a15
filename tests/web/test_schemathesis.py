"""Schemathesis fuzzes a real server from its OpenAPI document: the document tells the truth.

Every phase runs (examples, coverage, fuzzing, and the stateful phase, which follows the
document's links: create a study, enrol a participant, submit their throws), with the checks
that the server never fails, and sends only the statuses, media types and bodies documented.
A 503 with Retry-After is the server's documented answer while a policy over two features is
solved off the request path (the status check still holds it to the operations that document
it), so the server-error check counts every other 5xx (``schemathesis.toml`` below). The seed
is fixed and the run bounded: ``DEMOSHAPE_FUZZ_SECONDS`` (default 90) is its budget, each
request may take at most 2 s, and ``DEMOSHAPE_FUZZ_SEED`` picks another seed.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from web.conftest import TOKEN
from web.server import Server

CHECKS = (
    "not_a_server_error,status_code_conformance,content_type_conformance,"
    "response_schema_conformance"
)


@pytest.fixture
def server(tmp_path: Path) -> Iterator[Server]:
    """A real server on a fresh SQLite database."""
    running = Server(tmp_path)
    running.start(timeout=60)
    try:
        yield running
    finally:
        running.stop()


def test_fuzzing_the_document_finds_nothing(server: Server, tmp_path: Path) -> None:
    seconds = int(os.environ.get("DEMOSHAPE_FUZZ_SECONDS", "90"))
    config = tmp_path / "schemathesis.toml"
    config.write_text(
        '[checks.not_a_server_error]\nexpected-statuses = ["2xx", "3xx", "4xx", "503"]\n'
    )
    command = [
        *(sys.executable, "-m", "schemathesis.cli", "--config-file", str(config)),
        *("run", f"{server.url}/openapi.json"),
        *("--checks", CHECKS, "--max-response-time", "2"),
        *("--phases", "examples,coverage,fuzzing,stateful"),
        *("--seed", os.environ.get("DEMOSHAPE_FUZZ_SEED", "0"), "--max-time", str(seconds)),
        *("--workers", "1", "--generation-database", "none", "--request-timeout", "10"),
        *("--header", f"Authorization: Bearer {TOKEN}", "--no-color"),
    ]
    run = subprocess.run(
        command, cwd=tmp_path, capture_output=True, text=True, timeout=seconds + 300
    )
    report = run.stdout[-20_000:] + run.stderr[-5_000:]
    assert run.returncode == 0, report
    for phase in ("Coverage", "Fuzzing", "Stateful"):
        assert f"✅ {phase}" in run.stdout, report
    log = (server.root / "server.log").read_text()
    assert "Traceback" not in log, log[-5_000:]
