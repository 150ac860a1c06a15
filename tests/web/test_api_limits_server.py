"""Refusals on a real uvicorn server: problem+json with a request id, the connection kept."""

from __future__ import annotations

import http.client
import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from demoshape.client import paths
from demoshape.study.protocol import paper_ballthrow
from demoshape.web.app import create_app
from demoshape.web.body_limit import MAX_BODY_BYTES
from demoshape.web.problems import MEDIA_TYPE
from support.api import AUTH, settings_for
from support.server import Server
from support.shared_servers import SharedServers


@pytest.fixture
def server(shared_servers: SharedServers) -> Iterator[Server]:
    """The test process's plain shared server, which logs no traceback during the test."""
    running = shared_servers.plain()
    logged = running.log_size()
    yield running
    assert "Traceback" not in running.log_since(logged)


def _connection(server: Server) -> http.client.HTTPConnection:
    return http.client.HTTPConnection("127.0.0.1", server.port, timeout=30)


def _assert_problem(response: http.client.HTTPResponse, status: int) -> dict[str, object]:
    body = json.loads(response.read())
    assert response.status == status, body
    assert response.getheader("content-type") == MEDIA_TYPE
    assert len(response.getheader("x-request-id") or "") == 16
    return dict(body)


def test_a_protocol_with_a_tiny_interval_is_422_on_a_kept_connection(server: Server) -> None:
    protocol = paper_ballthrow().model_dump(mode="json")
    protocol["feature"]["interval"] = 5e-324
    body = json.dumps({"protocol": protocol})
    headers = AUTH | {"Content-Type": "application/json"}
    connection = _connection(server)
    for _ in range(2):
        connection.request("POST", paths.STUDIES, body, headers)
        problem = _assert_problem(connection.getresponse(), 422)
        assert problem["errors"] == [
            {
                "field": "protocol.feature.interval",
                "message": "Value error, the valid range holds more than 100 such intervals",
                "type": "value_error",
            }
        ]
    connection.request("GET", paths.STUDIES, headers=AUTH)
    assert connection.getresponse().status == 200
    connection.close()


def _chunks(size: int) -> Iterator[bytes]:
    block = b"x" * 65_536
    for _ in range(size // len(block)):
        yield block


def test_a_chunked_body_is_counted_while_it_streams(server: Server) -> None:
    connection = _connection(server)
    connection.putrequest("POST", paths.questionnaire("unknown-token-0000"))
    connection.putheader("Content-Type", "application/json")
    connection.putheader("Transfer-Encoding", "chunked")
    connection.endheaders()
    try:
        for block in _chunks(2 * MAX_BODY_BYTES):
            connection.send(b"%x\r\n%s\r\n" % (len(block), block))
        connection.send(b"0\r\n\r\n")
    except (BrokenPipeError, ConnectionResetError):
        pass  # the server may stop reading once it has refused the request
    problem = _assert_problem(connection.getresponse(), 413)
    assert problem["instance"] == paths.questionnaire("unknown-token-0000")
    connection.close()


def test_a_declared_length_over_the_cap_is_refused_before_the_body(server: Server) -> None:
    connection = _connection(server)
    connection.putrequest("POST", paths.STUDIES)
    connection.putheader("Content-Length", str(50 * MAX_BODY_BYTES))
    connection.putheader("Content-Type", "application/json")
    connection.endheaders()
    _assert_problem(connection.getresponse(), 413)
    connection.close()


def test_an_unexpected_error_is_a_500_problem_with_a_request_id(tmp_path: Path) -> None:
    app = create_app(settings_for(tmp_path))

    async def broken() -> None:
        raise RuntimeError("a defect")

    app.add_api_route("/api/broken", broken)
    with TestClient(app, raise_server_exceptions=False) as client:
        response = client.get("/api/broken")
    assert response.status_code == 500
    assert response.headers["content-type"] == MEDIA_TYPE
    assert len(response.headers["x-request-id"]) == 16
    assert response.json()["detail"] == "an unexpected error; nothing was stored"
