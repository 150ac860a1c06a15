"""A 3D page left open in one tab stops when the experimenter signs out in another."""

from __future__ import annotations

from playwright.sync_api import Browser, WebSocket, expect
from websockets.sync.client import connect as socket_connect

from e2e.viz_pages import VIEWER_MS, signed_in_beside_a_participant, status
from support.server import Server

STOPPED_MS = 10_000
"""The proxy re-checks an open page's credential every 5 s and at each revocation."""


def test_signing_out_in_one_tab_stops_the_3d_page_of_another(
    browser: Browser, viz_server: Server
) -> None:
    with signed_in_beside_a_participant(browser, viz_server) as signed_in:
        participant, dashboard = signed_in.participant, signed_in.dashboard
        viewer = signed_in.context.new_page()
        sockets: list[WebSocket] = []
        viewer.on("websocket", sockets.append)
        viewer.goto(viz_server.url + f"/viz/?participant={participant['id']}")
        expect(status(viewer, participant)).to_be_visible(timeout=VIEWER_MS)
        thrown = signed_in.api.raw.submit_demonstration(
            participant["id"], {"landing_distance_m": 1.5}
        )
        assert thrown.status_code == 201, thrown.text
        expect(viewer.get_by_text("last landing: 1.500 m")).to_be_visible(timeout=VIEWER_MS)
        cookie = next(c for c in signed_in.context.cookies() if c["name"] == "demoshape_viz")
        live = [socket for socket in sockets if not socket.is_closed()]
        assert len(live) == 1
        with live[0].expect_event("close", timeout=STOPPED_MS):
            dashboard.get_by_role("button", name="Sign out").click()
        expect(dashboard.locator("#login-title")).to_be_visible()
        # The page cannot come back by reconnecting: its cookie (cleared in this browser,
        # but a copy could have been kept) no longer opens a socket.
        assert refused_status(viz_server, cookie["value"]) == 403


def refused_status(server: Server, token: str) -> int | None:
    """The status a WebSocket handshake with the 3D page's cookie ``token`` is refused with
    (``None``: it opened)."""
    import websockets

    try:
        with socket_connect(
            server.url.replace("http://", "ws://") + "/viz",
            origin=server.url,  # type: ignore[arg-type]
            additional_headers={"Cookie": f"demoshape_viz={token}"},
            open_timeout=30,
        ):
            return None
    except websockets.InvalidStatus as refused:
        return int(refused.response.status_code)
