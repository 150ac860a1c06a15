"""Which robot addresses the server may attach, and which of them get the robot's account.

The robot's user and password (``DEMOSHAPE_ROBOT_USER``, ``DEMOSHAPE_ROBOT_PASSWORD``) are bound
to the addresses the lab configured: ``DEMOSHAPE_ROBOT_URL`` and the comma-separated
``DEMOSHAPE_ROBOT_ALLOWED``; an address is given the account only when it is one of those and
its scheme is ``tcps`` (over ``tcp`` qi sends the password in clear). With
``DEMOSHAPE_ROBOT_ALLOWED`` set no other address may be attached at all; without it another
address is attached without the account (a NAOqi 2.5 robot needs none, a 2.9 robot refuses
the session). Addresses compare by scheme, host (case-folded) and port, so ``TCPS://Pepper:9503``
is ``tcps://pepper:9503``; the price of comparing names, not machines: a host listed by name is
whatever the lab's DNS says it is, which is what ``DEMOSHAPE_ROBOT_CERT_SHA256`` narrows
(:mod:`demoshape.robot.certificate_pin`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any
from urllib.parse import urlsplit

from demoshape.robot.naoqi import NaoqiRobot
from demoshape.robot.qi_runtime import Credentials
from demoshape.settings import Settings


def address_key(url: str) -> str | None:
    """``url`` as ``scheme://host:port`` with the scheme and host case-folded (None: it is
    no ``tcp`` or ``tcps`` address with a host and a port)."""
    try:
        parts = urlsplit(url.strip())
        port = parts.port
    except ValueError:
        return None
    scheme, host = parts.scheme.lower(), parts.hostname
    if scheme not in ("tcp", "tcps") or not host or port is None or parts.username is not None:
        return None
    host = f"[{host}]" if ":" in host else host.lower()
    return f"{scheme}://{host}:{port}"


@dataclass(frozen=True)
class RobotAccess:
    """The robot account, the addresses it is bound to, whether only those may be attached,
    and the robot certificates' pinned SHA-256 digests."""

    credentials: Credentials | None
    listed: frozenset[str]
    restricted: bool
    pins: frozenset[bytes] = field(default=frozenset(), repr=False)

    def allows(self, url: str) -> bool:
        """Whether ``url`` may be attached: any address, unless the list is set."""
        return not self.restricted or address_key(url) in self.listed

    def credentials_for(self, url: str) -> Credentials | None:
        """The account for ``url``: only for a listed ``tcps`` address (None otherwise)."""
        key = address_key(url)
        if key is None or not key.startswith("tcps://") or key not in self.listed:
            return None
        return self.credentials


def access_from_settings(settings: Settings) -> RobotAccess:
    """``DEMOSHAPE_ROBOT_USER``/``PASSWORD`` bound to ``DEMOSHAPE_ROBOT_URL`` and the
    addresses of ``DEMOSHAPE_ROBOT_ALLOWED`` (restricted when that list is set), with the
    pins of ``DEMOSHAPE_ROBOT_CERT_SHA256``."""
    credentials = None
    if settings.robot_user:
        credentials = Credentials(settings.robot_user, settings.robot_password.get_secret_value())
    keys = {address_key(url) for url in (settings.robot_url, *settings.robot_allowed_urls)}
    return RobotAccess(
        credentials,
        frozenset(key for key in keys if key is not None),
        bool(settings.robot_allowed_urls),
        settings.robot_cert_pins,
    )


def robot_from_settings(
    settings: Settings, url: str | None = None, **options: Any
) -> NaoqiRobot | None:
    """The robot at ``url`` (default: ``DEMOSHAPE_ROBOT_URL``; None when neither is set), with
    ``DEMOSHAPE_ROBOT_USER`` and ``DEMOSHAPE_ROBOT_PASSWORD`` (the only source of a robot's
    credentials) when a user is set and ``url`` is a ``tcps`` address the settings bind them
    to (above), checked against ``DEMOSHAPE_ROBOT_CERT_SHA256``."""
    url = url or settings.robot_url
    if not url:
        return None
    access = access_from_settings(settings)
    return NaoqiRobot(url, access.credentials_for(url), pins=access.pins, **options)
