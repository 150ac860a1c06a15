"""The size rules count a function from ``def`` to its last line, nested functions included."""

from __future__ import annotations

from pathlib import Path

import pytest

from house.sizes import (
    MAX_FILE_LINES,
    MAX_FUNCTION_LINES,
    MAX_MODULE_DOCSTRING_LINES,
    breaches,
    main,
)

SUMMARY = '"""A module."""\n'


def _function(name: str, lines: int, indent: str = "") -> str:
    body = [f'{indent}    """{name}."""'] + [f"{indent}    x = {i}" for i in range(lines - 2)]
    return "\n".join([f"{indent}def {name}() -> None:", *body]) + "\n"


def test_a_function_of_the_limit_passes_and_one_line_more_does_not(tmp_path: Path) -> None:
    path = tmp_path / "module.py"
    path.write_text(SUMMARY + _function("short", MAX_FUNCTION_LINES) + _function("long", 61))
    found = breaches(path)
    assert [(b.what, b.lines) for b in found] == [("function long", MAX_FUNCTION_LINES + 1)]
    assert found[0].line == MAX_FUNCTION_LINES + 2


def test_a_method_holding_a_nested_function_counts_both(tmp_path: Path) -> None:
    inner = _function("inner", 40, indent="        ")
    method = (
        "    def outer(self) -> None:\n" + inner + "".join(f"        y = {i}\n" for i in range(25))
    )
    path = tmp_path / "module.py"
    path.write_text(SUMMARY + "class Thing:\n" + method)
    assert [(b.what, b.lines) for b in breaches(path)] == [("function Thing.outer", 66)]


def test_a_long_file_breaks_the_rule_and_main_says_so(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "long.py").write_text(SUMMARY + "x = 1\n" * MAX_FILE_LINES)
    (tmp_path / "fine.py").write_text(SUMMARY + "x = 1\n" * (MAX_FILE_LINES - 1))
    assert main([str(tmp_path)]) == 1
    assert capsys.readouterr().out.strip() == (
        f"{tmp_path / 'long.py'}:1: the file has {MAX_FILE_LINES + 1} lines (at most 400)"
    )
    (tmp_path / "long.py").unlink()
    assert main([str(tmp_path)]) == 0


def test_a_module_docstring_opens_with_one_summary_line_and_stays_short(tmp_path: Path) -> None:
    path = tmp_path / "module.py"
    path.write_text("x = 1\n")
    assert [(b.what, b.lines, b.bound) for b in breaches(path)] == [
        ("the module docstring's summary", 0, "at least")
    ]
    path.write_text('"""A summary that runs\nover two lines.\n\nThe rest."""\n')
    assert [(b.what, b.lines) for b in breaches(path)] == [("the module docstring's summary", 2)]
    memo = "\n".join(["A summary.", ""] + ["A memo line."] * (MAX_MODULE_DOCSTRING_LINES - 2))
    path.write_text(f'"""{memo}"""\n')
    assert breaches(path) == []
    path.write_text(f'"""{memo}\nOne line more."""\n')
    assert [(b.what, b.lines) for b in breaches(path)] == [
        ("the module docstring", MAX_MODULE_DOCSTRING_LINES + 1)
    ]
