"""``--study`` takes an id or a name; every command's ``--help`` is free of reST markup."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest
import typer
from sqlalchemy import create_engine, text
from typer.testing import CliRunner

from demoshape.cli import app
from support.cli_runner import run
from support.synthetic_study import synthetic


@pytest.fixture(autouse=True)
def environment(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("DATABASE_URL", f"sqlite:///{tmp_path / 'study.db'}")
    monkeypatch.setenv("DEMOSHAPE_DATA_DIR", str(tmp_path / "data"))
    return tmp_path


def _import(tmp_path: Path, name: str) -> int:
    code, out, err = run(
        "import-paper-data", str(synthetic(tmp_path / name)), "--study", name, "--json"
    )
    assert code == 0, err
    return int(json.loads(out)["study_id"])


def test_an_all_digit_study_is_an_id_and_a_name_is_a_name(tmp_path: Path) -> None:
    first = _import(tmp_path, "first")
    second = _import(tmp_path, "second")
    by_id = run("analyze", "--study", str(second), "--json")
    by_name = run("analyze", "--study", "second", "--json")
    assert by_id[0] == by_name[0] == 0, by_id[2] + by_name[2]
    assert json.loads(by_id[1]) == json.loads(by_name[1])
    assert json.loads(by_id[1]) != json.loads(run("analyze", "--study", str(first), "--json")[1])
    code, _, err = run("analyze", "--study", "99")
    assert code == 2
    assert "99" in err


def test_an_unknown_or_ambiguous_name_exits_2_naming_the_ids(tmp_path: Path) -> None:
    first = _import(tmp_path, "first")
    second = _import(tmp_path, "second")
    code, _, err = run("train-bc", "--study", "third", "--epochs", "1")
    assert code == 2
    assert len(err.strip().splitlines()) == 1
    assert f"{first} ('first')" in err and f"{second} ('second')" in err
    # A database made before names were unique may hold two studies of one name.
    engine = create_engine(f"sqlite:///{tmp_path / 'study.db'}")
    with engine.begin() as connection:
        connection.execute(text("UPDATE studies SET name = 'twin'"))
    engine.dispose()
    for command in (("analyze",), ("train-bc", "--epochs", "1")):
        code, _, err = run(*command, "--study", "twin")
        assert code == 2
        assert len(err.strip().splitlines()) == 1
        assert f"ids {first}, {second}" in err


def test_a_new_study_may_not_be_named_with_digits_only(tmp_path: Path) -> None:
    code, _, err = run("import-paper-data", str(synthetic(tmp_path / "p")), "--study", "2024")
    assert code == 2
    assert "all digits" in err


def _commands(command: Any, path: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    found = [path]
    for name, sub in getattr(command, "commands", {}).items():
        found += _commands(sub, (*path, name))
    return found


def test_no_help_text_shows_rest_markup() -> None:
    commands = _commands(typer.main.get_command(app))
    assert ("analyze",) in commands and ("token", "create") in commands
    runner = CliRunner()
    markup = re.compile(r"``|:(func|mod|class|meth|data|attr|ref):`")
    for path in commands:
        result = runner.invoke(app, [*path, "--help"], terminal_width=200)
        assert result.exit_code == 0, (path, result.output)
        assert not markup.search(result.output), (path, result.output)
    serve = runner.invoke(app, ["serve", "--help"], terminal_width=200).output
    assert "DATABASE_URL" in serve
