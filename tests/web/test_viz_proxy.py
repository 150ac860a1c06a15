"""The 3D page under ``/viz/`` of a real server: admitted only with an experimenter's token.

The page's own process listens on a loopback port that refuses anyone without the server's
per-start secret; the server's log names that port (:meth:`Server.viz_process_port`).
"""

from __future__ import annotations

import time
from http.cookies import SimpleCookie
from typing import Any

import httpx
import pytest
import websockets
from websockets.sync.client import connect

from demoshape import client as rest
from demoshape.client import paths
from demoshape.web.viz_proxy import RECHECK_S, VIZ_POLICY
from support.api import AUTH, TOKEN
from support.cli_runner import run
from support.server import Server
from support.shared_servers import SharedServers

PASSWORD = "correct horse battery"
SUBPROTOCOL = "viser-v" + __import__("viser").__version__


@pytest.fixture
def server(shared_servers: SharedServers) -> Server:
    """The test process's shared server with the 3D page on."""
    return shared_servers.viz()


def login_cookie(server: Server) -> SimpleCookie:
    """The cookie the dashboard's sign-in sets."""
    body = {"username": "admin", "password": PASSWORD}
    response = httpx.post(server.url + paths.LOGIN, json=body)
    assert response.status_code == 201, response.text
    cookie: SimpleCookie = SimpleCookie()
    cookie.load(response.headers["set-cookie"])
    return cookie


def socket_url(server: Server, path: str = "/viz") -> str:
    return server.url.replace("http://", "ws://") + path


# The synchronous client: an asyncio loop of its own would clash with one that another
# test of the same worker (Playwright's) leaves running in this thread.
def opened(url: str, **options: Any) -> bool | int:
    """True when a WebSocket to ``url`` opens and gets a frame, else the refusal's status."""
    try:
        with connect(
            url, subprotocols=[SUBPROTOCOL], max_size=None, open_timeout=30, **options
        ) as connection:
            return isinstance(connection.recv(timeout=30.0), bytes)
    except websockets.InvalidStatus as refused:
        return refused.response.status_code


def test_the_files_need_a_token(server: Server) -> None:
    plain = httpx.get(server.url + "/viz/", headers={"Accept": "application/json"})
    assert plain.status_code == 401
    assert plain.headers["content-type"] == "application/problem+json"
    assert plain.headers["www-authenticate"] == "Bearer"
    html = httpx.get(server.url + "/viz/", headers={"Accept": "text/html"})
    assert (html.status_code, html.headers["location"]) == (303, "/")
    wrong = {"Authorization": "Bearer not-the-token"}
    assert httpx.get(server.url + "/viz/", headers=wrong).status_code == 401
    cookies = {"demoshape_viz": "not-the-token"}
    assert httpx.get(server.url + "/viz/", cookies=cookies).status_code == 401


def test_a_bearer_token_gets_the_page_under_its_own_policy(server: Server) -> None:
    page = httpx.get(server.url + "/viz/", headers=AUTH)
    assert page.status_code == 200
    assert "<title>Viser</title>" in page.text
    assert page.headers["content-security-policy"] == VIZ_POLICY
    assert page.headers["cache-control"] == "no-store"
    assert httpx.get(server.url + "/viz/no-such-file.js", headers=AUTH).status_code == 404
    redirect = httpx.get(server.url + "/viz")
    assert (redirect.status_code, redirect.headers["location"]) == (308, "/viz/")


def test_the_sign_in_sets_the_page_cookie_and_it_admits(server: Server) -> None:
    cookie = login_cookie(server)["demoshape_viz"]
    assert cookie["path"] == "/viz"
    assert cookie["httponly"] is True
    assert cookie["samesite"].lower() == "strict"
    assert not cookie["secure"]  # plain http here; test_tls checks Secure over https
    cookies = {"demoshape_viz": cookie.value}
    assert httpx.get(server.url + "/viz/", cookies=cookies).status_code == 200
    # Sent only to the 3D page: the API does not take it for a token.
    assert httpx.get(server.url + paths.STUDIES, cookies=cookies).status_code == 401


def test_sign_out_clears_the_cookie_and_its_token_no_longer_admits(server: Server) -> None:
    token = login_cookie(server)["demoshape_viz"].value
    cookies = {"demoshape_viz": token}
    assert httpx.get(server.url + "/viz/", cookies=cookies).status_code == 200
    out = httpx.post(server.url + paths.LOGOUT, headers={"Authorization": f"Bearer {token}"})
    assert out.status_code == 204, out.text
    cleared: SimpleCookie = SimpleCookie()
    cleared.load(out.headers["set-cookie"])
    assert cleared["demoshape_viz"].value == "" and cleared["demoshape_viz"]["path"] == "/viz"
    assert httpx.get(server.url + "/viz/", cookies=cookies).status_code == 401


def test_the_socket_needs_a_token_and_this_origin(server: Server) -> None:
    token = login_cookie(server)["demoshape_viz"].value
    ours = {"origin": server.url, "additional_headers": {"Cookie": f"demoshape_viz={token}"}}
    assert opened(socket_url(server), **ours) is True
    assert opened(socket_url(server, "/viz/"), **ours) is True
    assert opened(socket_url(server), origin=server.url) == 403
    wrong = {"Cookie": "demoshape_viz=not-the-token"}
    assert opened(socket_url(server), origin=server.url, additional_headers=wrong) == 403
    elsewhere = ours | {"origin": "http://evil.example"}
    assert opened(socket_url(server), **elsewhere) == 403
    # A script with the bearer header and no Origin (not a browser) is admitted.
    assert opened(socket_url(server), additional_headers=AUTH) is True


def test_the_page_process_refuses_anyone_without_the_secret(server: Server) -> None:
    direct = f"http://127.0.0.1:{server.viz_process_port()}"
    assert httpx.get(direct + "/").status_code == 403
    assert httpx.get(direct + "/", headers=AUTH).status_code == 403
    assert opened(direct.replace("http://", "ws://") + "/") == 403
    assert opened(direct.replace("http://", "ws://") + "/", additional_headers=AUTH) == 403


def test_the_socket_passes_frames_both_ways_and_closes_cleanly(server: Server) -> None:
    with connect(
        socket_url(server), subprotocols=[SUBPROTOCOL], max_size=None, additional_headers=AUTH
    ) as connection:
        assert connection.subprotocol == SUBPROTOCOL
        assert isinstance(connection.recv(timeout=30.0), bytes)
        # A frame viser cannot parse: it closes its side, and the proxy closes ours.
        connection.send(b"\xc1 not msgpack")
        with pytest.raises(websockets.ConnectionClosed):
            while True:
                connection.recv(timeout=30.0)
    # The server took no harm: the page and the API answer.
    assert opened(socket_url(server), additional_headers=AUTH) is True
    assert (
        httpx.get(
            server.url + paths.STUDIES, headers={"Authorization": f"Bearer {TOKEN}"}
        ).status_code
        == 200
    )


def enrolled(server: Server) -> int:
    """A participant of a new paper study on ``server``: its id."""
    with rest.connect(server.url, TOKEN, timeout_s=30.0) as api:
        study = api.raw.create_study("paper-ballthrow")
        assert study.status_code == 201, study.text
        participant = api.raw.enrol(int(study.json()["id"]))
        assert participant.status_code == 201, participant.text
    return int(participant.json()["id"])


def test_the_dashboard_tells_the_page_whom_to_follow(server: Server) -> None:
    follow = server.url + "/viz/follow"
    participant = {"participant": enrolled(server)}
    refused = httpx.post(follow, params=participant)
    assert (refused.status_code, refused.headers["content-type"]) == (
        401,
        "application/problem+json",
    )
    assert httpx.post(follow, params=participant, headers=AUTH).status_code == 204
    unknown = httpx.post(follow, params={"participant": 999_999}, headers=AUTH)
    assert (unknown.status_code, unknown.headers["content-type"]) == (
        404,
        "application/problem+json",
    )
    assert httpx.post(follow, params={"participant": "one"}, headers=AUTH).status_code == 422
    # Only this route reaches the page's follow path: not the files' route, nor a GET.
    files = httpx.get(server.url + "/viz/demoshape-follow", params=participant, headers=AUTH)
    assert files.status_code == 404
    assert httpx.get(follow, params=participant, headers=AUTH).status_code == 404


def test_the_follow_needs_this_origin_or_a_bearer_header(server: Server) -> None:
    follow = server.url + "/viz/follow"
    participant = {"participant": enrolled(server)}
    cookies = {"demoshape_viz": login_cookie(server)["demoshape_viz"].value}
    # A page on another port of this host is same-site: the browser sends it the cookie.
    other_port = server.url.rsplit(":", 1)[0] + ":8999"
    for headers in ({"Origin": other_port}, {}, {"Origin": "null"}):
        refused = httpx.post(follow, params=participant, cookies=cookies, headers=headers)
        assert (refused.status_code, refused.headers["content-type"]) == (
            403,
            "application/problem+json",
        ), headers
    foreign_bearer = AUTH | {"Origin": other_port}
    assert httpx.post(follow, params=participant, headers=foreign_bearer).status_code == 403
    ours = {"Origin": server.url}
    assert httpx.post(follow, params=participant, cookies=cookies, headers=ours).status_code == 204


def closed_within(connection: Any, seconds: float) -> int | None:
    """The close code once ``connection`` closes (frames meanwhile are read and dropped);
    ``TimeoutError`` when it is still open after ``seconds``."""
    deadline = time.monotonic() + seconds
    with pytest.raises(websockets.ConnectionClosed):
        while True:
            connection.recv(timeout=max(deadline - time.monotonic(), 0.0))
    code: int | None = connection.close_code
    return code


def signed_in_socket(server: Server) -> tuple[dict[str, Any], Any]:
    """A sign-in's token and id, and a 3D page's socket opened with its cookie."""
    response = httpx.post(
        server.url + paths.LOGIN, json={"username": "admin", "password": PASSWORD}
    )
    assert response.status_code == 201, response.text
    login = response.json()
    connection = connect(
        socket_url(server),
        subprotocols=[SUBPROTOCOL],
        max_size=None,
        open_timeout=30,
        origin=server.url,
        additional_headers={"Cookie": f"demoshape_viz={login['token']}"},
    )
    assert isinstance(connection.recv(timeout=30.0), bytes)
    return login, connection


def test_an_open_socket_closes_when_its_sign_in_signs_out(server: Server) -> None:
    login, connection = signed_in_socket(server)
    with connection:
        bearer = {"Authorization": f"Bearer {login['token']}"}
        assert httpx.post(server.url + paths.LOGOUT, headers=bearer).status_code == 204
        assert closed_within(connection, 2 * RECHECK_S) == 1008
    ours = {
        "origin": server.url,
        "additional_headers": {"Cookie": f"demoshape_viz={login['token']}"},
    }
    assert opened(socket_url(server), **ours) == 403


def test_an_open_socket_closes_when_another_process_revokes_its_token(
    server: Server, monkeypatch: pytest.MonkeyPatch
) -> None:
    login, connection = signed_in_socket(server)
    monkeypatch.setenv("DATABASE_URL", server.database_url)
    monkeypatch.setenv("DEMOSHAPE_DATA_DIR", str(server.root / "data"))
    with connection:
        assert run("token", "revoke", str(login["id"]))[0] == 0
        assert closed_within(connection, 2 * RECHECK_S) == 1008
