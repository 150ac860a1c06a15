"""Application settings from the environment: ``DATABASE_URL`` and ``DEMOSHAPE_*``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, SecretStr, field_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

MIN_PASSWORD_LENGTH = 12
"""The fewest characters a new password may have (an account's, or the first admin's)."""


class Settings(BaseSettings):
    """``DATABASE_URL`` and the ``DEMOSHAPE_*`` variables.

    ``DEMOSHAPE_VIZ_PORT`` only switches the 3D page (``0``: off, anything else: on, at
    ``/viz/`` of the server); nothing listens on it.
    """

    model_config = SettingsConfigDict(env_prefix="DEMOSHAPE_", extra="ignore")

    database_url: str = Field(
        default="sqlite:///./var/demoshape.db", validation_alias="DATABASE_URL"
    )
    data_dir: Path = Path("./var")
    api_token: str | None = None
    admin_username: str = "admin"
    admin_password: str | None = None
    login_token_ttl_s: Annotated[int, Field(gt=0)] = 12 * 3600
    # The longest an admin's token minted through the API may live (see services.tokens).
    max_token_ttl_s: Annotated[int, Field(gt=0)] = 90 * 24 * 3600
    # "minimal": the cheapest Argon2id parameters, for test suites only (see store.passwords).
    password_hash_cost: Literal["owasp", "minimal"] = "owasp"
    public_url: str = ""
    sqlite_synchronous: Literal["NORMAL", "FULL"] = "NORMAL"
    viz_port: Annotated[int, Field(ge=0, le=65535)] = 8081
    # The built pages; None: the ones the installed package carries, or the checkout's
    # frontend/dist (demoshape.web.pages decides, as this layer knows no package layout).
    frontend_dir: Path | None = None
    # The robot (demoshape.robot.naoqi): tcp://HOST:9559 (NAOqi 2.5) or tcps://HOST:9503 (2.9,
    # which also needs the robot's user and password; SecretStr keeps it out of logs and reprs).
    # The account goes only to ROBOT_URL and the ROBOT_ALLOWED addresses (comma-separated),
    # and only over tcps (demoshape.robot.access); with ROBOT_ALLOWED set, no other address is
    # attached. ROBOT_CERT_SHA256: the robots' certificates' fingerprints, checked before the
    # password is sent (demoshape.robot.certificate_pin).
    robot_url: str = ""
    robot_user: str = ""
    robot_password: SecretStr = SecretStr("")
    robot_allowed: str = ""
    robot_cert_sha256: str = ""
    # The server's own backups into DATA_DIR/backups (demoshape.store.backup_schedule): every
    # this many seconds (0: off; unset: 3600 on SQLite, off on PostgreSQL), keeping the newest.
    backup_interval_s: Annotated[int | None, Field(ge=0)] = None
    backup_keep: Annotated[int, Field(ge=1)] = 24

    @field_validator("robot_cert_sha256")
    @classmethod
    def _fingerprints(cls, value: str) -> str:
        for entry in _entries(value):
            digits = entry.replace(":", "")
            if len(digits) != 64 or any(c not in "0123456789abcdefABCDEF" for c in digits):
                raise ValueError(
                    "DEMOSHAPE_ROBOT_CERT_SHA256 is a comma-separated list of SHA-256 "
                    "fingerprints, 64 hexadecimal digits each (colons allowed): "
                    "openssl x509 -noout -fingerprint -sha256"
                )
        return value

    @field_validator("frontend_dir", "backup_interval_s", mode="before")
    @classmethod
    def _empty_is_unset(cls, value: object) -> object:
        # DEMOSHAPE_FRONTEND_DIR= (empty) means the default, not the current directory.
        return None if value == "" else value

    @property
    def backup_every_s(self) -> int:
        """Seconds between scheduled backups (0: none): 3600 on SQLite unless set, else off."""
        if self.backup_interval_s is not None:
            return self.backup_interval_s
        return 3600 if self.database_url.startswith("sqlite") else 0

    @property
    def robot_allowed_urls(self) -> tuple[str, ...]:
        """The addresses of ``DEMOSHAPE_ROBOT_ALLOWED``, as written (empty: the list is unset)."""
        return _entries(self.robot_allowed)

    @property
    def robot_cert_pins(self) -> frozenset[bytes]:
        """The SHA-256 digests of ``DEMOSHAPE_ROBOT_CERT_SHA256`` (empty: no pinning)."""
        entries = _entries(self.robot_cert_sha256)
        return frozenset(bytes.fromhex(entry.replace(":", "")) for entry in entries)

    @property
    def cache_dir(self) -> Path:
        """Solved policies and other files that can be rebuilt from the protocol."""
        return self.data_dir / "cache"


def _entries(value: str) -> tuple[str, ...]:
    """The non-empty items of a comma-separated setting, stripped."""
    return tuple(item.strip() for item in value.split(",") if item.strip())
