"""The 3D page's cookie: the experimenter's token, sent by the browser only to the 3D page.

A link and a browser WebSocket cannot send an ``Authorization`` header, so the dashboard's
sign-in also stores its token in this cookie: HttpOnly (no script reads it), SameSite=Strict
(no other site's page makes the browser send it), ``Path=/viz`` (the API never sees it, so
it cannot be used for the API's writes), Secure over https. The path is ``/viz``, not
``/viz/``: viser's client opens its WebSocket at ``/viz`` (it drops the page's trailing
slash), and a cookie of ``Path=/viz/`` would not go there; ``/viz`` matches ``/viz`` and
``/viz/...`` only, never ``/vizzz``. It holds the token itself, so
the token's revocation or expiry also closes the 3D page (an open page's WebSocket too,
within :data:`demoshape.web.viz_proxy.RECHECK_S`). It lives as long as the browser's
session; sign-out clears it with :func:`clear_viz_cookie`.
"""

from __future__ import annotations

from starlette.responses import Response

VIZ_COOKIE = "demoshape_viz"
"""The cookie's name."""
VIZ_PATH = "/viz"
"""The browser sends it to this path and below it only."""


def set_viz_cookie(response: Response, token: str, secure: bool) -> None:
    """Make ``response`` store ``token`` as the 3D page's cookie (``secure``: https only)."""
    response.set_cookie(
        VIZ_COOKIE, token, path=VIZ_PATH, secure=secure, httponly=True, samesite="strict"
    )


def clear_viz_cookie(response: Response) -> None:
    """Make ``response`` delete the 3D page's cookie."""
    response.delete_cookie(VIZ_COOKIE, path=VIZ_PATH, httponly=True, samesite="strict")
