"""Which addresses the settings let the server attach, and which get the robot's account."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from demoshape.robot.access import access_from_settings, address_key, robot_from_settings
from demoshape.robot.naoqi import NaoqiRobot
from demoshape.robot.qi_runtime import Credentials
from demoshape.settings import Settings

ACCOUNT = Credentials("nao", "s3cret-pw")


def _settings(**robot: str) -> Settings:
    return Settings(robot_user="nao", robot_password="s3cret-pw", **robot)


def test_addresses_compare_by_scheme_host_and_port_whatever_their_spelling() -> None:
    assert address_key(" TCPS://Pepper.LAB:09503/ ") == "tcps://pepper.lab:9503"
    assert address_key("tcps://[::1]:9503") == "tcps://[::1]:9503"
    for url in ("", "http://pepper:9503", "tcps://pepper", "tcps://nao:pw@pepper:9503"):
        assert address_key(url) is None


def test_the_account_goes_only_to_the_configured_tcps_addresses() -> None:
    access = access_from_settings(
        _settings(
            robot_url="tcps://pepper-1:9503", robot_allowed="tcps://pepper-2:9503,tcp://nao:9559"
        )
    )
    assert access.credentials_for("tcps://pepper-1:9503") == ACCOUNT
    assert access.credentials_for("TCPS://PEPPER-2:9503") == ACCOUNT
    assert access.credentials_for("tcps://pepper-3:9503") is None
    assert access.credentials_for("tcp://nao:9559") is None  # listed, but never in clear
    assert access.credentials_for("tcp://pepper-1:9503") is None
    assert access.allows("tcp://nao:9559") and not access.allows("tcps://pepper-3:9503")


def test_without_the_list_any_address_may_be_attached_but_only_the_url_gets_the_account() -> None:
    access = access_from_settings(_settings(robot_url="tcps://pepper-1:9503"))
    assert access.allows("tcps://elsewhere:9503") and access.allows("tcp://elsewhere:9559")
    assert access.credentials_for("tcps://elsewhere:9503") is None
    chosen = robot_from_settings(_settings(robot_url="tcps://pepper-1:9503"), "tcp://x:9559")
    assert chosen is not None and chosen._credentials is None


def test_the_adapter_refuses_an_account_over_tcp() -> None:
    with pytest.raises(ValueError, match="only over tcps"):
        NaoqiRobot("tcp://pepper:9559", ACCOUNT)


def test_pins_are_fingerprints_with_or_without_colons() -> None:
    digest = bytes(range(32))
    settings = Settings(robot_cert_sha256=f" {digest.hex(':').upper()} , {'ab' * 32}")
    assert settings.robot_cert_pins == {digest, bytes.fromhex("ab" * 32)}
    for wrong in ("abc", "zz" * 32, "ab" * 33):
        with pytest.raises(ValidationError, match="DEMOSHAPE_ROBOT_CERT_SHA256"):
            Settings(robot_cert_sha256=wrong)
