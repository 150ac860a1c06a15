"""Schemathesis fuzzes a real server from its OpenAPI document: the document tells the truth.

Every phase runs (examples, coverage, fuzzing, and the stateful phase, which follows the
document's links: create a study, enrol a participant, submit their throws, each write sent
with the version the session's ETag gave), with the checks that the server never fails (no
5xx at all: a policy solved off the request path answers nothing but 201 and 409), and sends
only the statuses, media types and bodies documented. The run also fails when schemathesis
warns of a "schema validation mismatch": an operation whose generated valid requests were all
refused as invalid, so the document left out a constraint the server enforces.

The run is bounded by its number of cases per operation (``DEMOSHAPE_FUZZ_EXAMPLES``, default
40), not by a time budget: under a budget schemathesis slices each operation's time and
repeats the phases until it is spent, leaving scenarios of a case or two, where one refusal
that only the server's state explains (a stale ``If-Match``, a throw implausible for that
study's protocol) reads as a mismatch. The seed is fixed (``DEMOSHAPE_FUZZ_SEED`` picks
another) and each request may take at most 2 s.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from support.api import TOKEN
from support.server import Server

CHECKS = (
    "not_a_server_error,status_code_conformance,content_type_conformance,"
    "response_schema_conformance"
)
CONFIG = '[warnings]\nfail-on = ["validation_mismatch"]\n'
MISMATCH = "Schema validation mismatch"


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
    examples = int(os.environ.get("DEMOSHAPE_FUZZ_EXAMPLES", "40"))
    config = tmp_path / "schemathesis.toml"
    config.write_text(CONFIG)
    command = [
        *(sys.executable, "-m", "schemathesis.cli", "--config-file", str(config)),
        *("run", f"{server.url}/openapi.json"),
        *("--checks", CHECKS, "--max-response-time", "2"),
        *("--phases", "examples,coverage,fuzzing,stateful"),
        *("--seed", os.environ.get("DEMOSHAPE_FUZZ_SEED", "0"), "--max-examples", str(examples)),
        *("--workers", "1", "--generation-database", "none", "--request-timeout", "10"),
        *("--header", f"Authorization: Bearer {TOKEN}", "--no-color"),
    ]
    run = subprocess.run(
        command, cwd=tmp_path, capture_output=True, text=True, timeout=600 + 10 * examples
    )
    report = run.stdout[-20_000:] + run.stderr[-5_000:]
    assert MISMATCH not in run.stdout, report
    assert run.returncode == 0, report
    for phase in ("Coverage", "Fuzzing", "Stateful"):
        assert f"✅ {phase}" in run.stdout, report
    log = (server.root / "server.log").read_text()
    assert "Traceback" not in log, log[-5_000:]
