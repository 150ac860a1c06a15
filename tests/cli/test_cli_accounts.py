"""``demoshape user ...`` and ``demoshape token ...`` on DATABASE_URL, and ``serve``'s refusal
of a short DEMOSHAPE_API_TOKEN (a real subprocess: nothing may run before the check)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from demoshape.services import accounts
from demoshape.services.context import open_context
from demoshape.settings import Settings
from support.cli_runner import run
from support.event_loops import run_apart

PASSWORD = "a long enough password"


@pytest.fixture
def settings(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Settings:
    monkeypatch.setenv("DATABASE_URL", f"sqlite:///{tmp_path / 'lab.db'}")
    monkeypatch.setenv("DEMOSHAPE_DATA_DIR", str(tmp_path / "data"))
    monkeypatch.setenv("DEMOSHAPE_PASSWORD_HASH_COST", "minimal")
    return Settings()


def _grant(settings: Settings, token: str) -> accounts.Principal | None:
    with open_context(settings) as context:
        return accounts.principal_of(context, token)


def test_users_are_added_listed_given_a_password_and_removed(settings: Settings) -> None:
    assert run("user", "add", "ada", "--admin", stdin=PASSWORD + "\n")[0] == 0
    status, out, err = run("user", "add", "ella", stdin=PASSWORD + "\n")
    assert (status, out.strip()) == (0, "added the experimenter 'ella'"), err
    listed = json.loads(run("user", "list", "--json")[1])["users"]
    assert [(u["username"], u["role"]) for u in listed] == [
        ("ada", "admin"),
        ("ella", "experimenter"),
    ]
    assert "hash" not in json.dumps(listed)
    status, out, _ = run("user", "passwd", "ella", stdin="a new long password\n")
    assert (status, out.strip()) == (0, "changed the password of 'ella' and revoked its 0 token(s)")
    with open_context(settings) as context:
        assert accounts.password_is(context, "ella", "a new long password")
        assert not accounts.password_is(context, "ella", PASSWORD)
    token = run("token", "create", "ella's script", "--user", "ella")[1].strip()
    assert _grant(settings, token) is not None
    status, out, _ = run("user", "remove", "ella")
    assert (status, out.strip()) == (0, "removed 'ella' and revoked its 1 token(s)")
    assert _grant(settings, token) is None
    assert [u["username"] for u in json.loads(run("user", "list", "--json")[1])["users"]] == ["ada"]


def test_a_new_password_revokes_every_token_of_that_user_only(settings: Settings) -> None:
    assert run("user", "add", "ada", "--admin", stdin=PASSWORD + "\n")[0] == 0
    assert run("user", "add", "ella", stdin=PASSWORD + "\n")[0] == 0
    ellas = [run("token", "create", name, "--user", "ella")[1].strip() for name in "ab"]
    with open_context(settings) as context:
        signed_in = run_apart(accounts.login(context, "127.0.0.1", "ella", PASSWORD, 3600))
    assert isinstance(signed_in, accounts.IssuedToken)
    adas = run("token", "create", "ada's script", "--user", "ada")[1].strip()
    status, out, _ = run("user", "passwd", "ella", stdin="a new long password\n")
    assert (status, out.strip()) == (0, "changed the password of 'ella' and revoked its 3 token(s)")
    assert [_grant(settings, token) for token in [*ellas, signed_in.token]] == [None] * 3
    assert _grant(settings, adas) is not None


@pytest.mark.parametrize(
    ("arguments", "stdin", "message"),
    [
        (("user", "add", "ella"), "too short\n", "at least 12 characters"),
        (("user", "add", "ada"), PASSWORD + "\n", "already a user 'ada'"),
        (("user", "add", " "), PASSWORD + "\n", "1 to 80 characters"),
        (("user", "passwd", "nobody"), PASSWORD + "\n", "no user 'nobody'"),
        (("user", "passwd", "ada"), "short\n", "at least 12 characters"),
        (("user", "remove", "ada"), None, "'ada' is the last admin"),
        (("user", "remove", "nobody"), None, "no user 'nobody'"),
        (("token", "create", "x", "--user", "nobody"), None, "no user 'nobody'"),
        (("token", "create", "x", "--expires-in", "0"), None, "--expires-in must be"),
        (("token", "revoke", "99"), None, "no token 99"),
        (("token", "revoke", "0"), None, "no token 0"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(
    settings: Settings, arguments: tuple[str, ...], stdin: str | None, message: str
) -> None:
    assert run("user", "add", "ada", "--admin", stdin=PASSWORD + "\n")[0] == 0
    status, out, err = run(*arguments, stdin=stdin)
    assert status == 2, (out, err)
    assert len(err.strip().splitlines()) == 1 and err.startswith("error: "), err
    assert message in err
    assert [u["username"] for u in json.loads(run("user", "list", "--json")[1])["users"]] == ["ada"]


def test_tokens_are_created_for_the_admin_listed_and_revoked(settings: Settings) -> None:
    assert run("user", "add", "ada", "--admin", stdin=PASSWORD + "\n")[0] == 0
    assert run("user", "add", "ella", stdin=PASSWORD + "\n")[0] == 0
    admins = run("token", "create", "backup script", "--expires-in", "3600")[1].strip()
    ellas = run("token", "create", "ella's", "--user", "ella")[1].strip()
    principal = _grant(settings, admins)
    assert principal is not None and (principal.username, principal.role) == ("ada", "admin")
    listed = json.loads(run("token", "list", "--json")[1])["tokens"]
    assert [(t["name"], t["user"], t["expires_at"] is None) for t in listed] == [
        ("backup script", "ada", False),
        ("ella's", "ella", True),
    ]
    assert admins not in json.dumps(listed) and ellas not in json.dumps(listed)
    assert run("token", "revoke", str(listed[0]["id"]))[0] == 0
    assert _grant(settings, admins) is None
    assert _grant(settings, ellas) is not None


def test_the_first_account_is_an_admin(settings: Settings) -> None:
    status, _, err = run("user", "add", "ella", stdin=PASSWORD + "\n")
    assert status == 2 and err.strip() == (
        "error: there is no admin yet: add one first (--admin), or start the server once"
    )
    assert json.loads(run("user", "list", "--json")[1])["users"] == []


@pytest.mark.parametrize(
    ("variable", "value", "needed"),
    [
        ("DEMOSHAPE_API_TOKEN", "short", "at least 32"),
        ("DEMOSHAPE_API_TOKEN", "x" * 31, "at least 32"),
        ("DEMOSHAPE_ADMIN_PASSWORD", "x" * 11, "at least 12"),
    ],
)
def test_serve_refuses_a_short_secret_before_anything_runs(
    tmp_path: Path, variable: str, value: str, needed: str
) -> None:
    database = tmp_path / "never.db"
    env = os.environ | {
        variable: value,
        "DATABASE_URL": f"sqlite:///{database}",
        "DEMOSHAPE_DATA_DIR": str(tmp_path / "data"),
    }
    # --port 0 is refused too, later: without the token check no server would start either.
    done = subprocess.run(
        [str(Path(sys.executable).with_name("demoshape")), "serve", "--port", "0"],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2
    assert len(done.stderr.splitlines()) == 1, done.stderr
    assert variable in done.stderr and needed in done.stderr
    assert done.stdout == ""
    assert not database.exists() and not (tmp_path / "data").exists()
