"""The house's size rules, which ``make lint`` runs: short modules, short functions, short memos.

A backend file has at most :data:`MAX_FILE_LINES` lines and a function (or method) at most
:data:`MAX_FUNCTION_LINES`, counted from its ``def`` line to its last line, docstring,
comments and nested functions included: what a reader has to hold at once. A module's
docstring opens with a one-line summary and has at most :data:`MAX_MODULE_DOCSTRING_LINES`
lines: a longer design memo belongs in ``docs/design/``, named by the module. Ruff's statement
counts are not line counts, hence this script. The migrations (top-level ``migrations/``) are
the one exception and are not read: a migration replays a schema's history once and is never
edited after it has run somewhere.

Usage: ``python -m house.sizes [ROOT ...]`` (default ``backend``); exit code 1 and one line
per breach when a rule is broken.
"""

from __future__ import annotations

import ast
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

MAX_FILE_LINES = 400
MAX_FUNCTION_LINES = 60
MAX_MODULE_DOCSTRING_LINES = 16


@dataclass(frozen=True)
class Breach:
    """One broken rule: where, and by how much."""

    path: Path
    line: int
    what: str
    lines: int
    limit: int
    bound: str = "at most"

    def __str__(self) -> str:
        return (
            f"{self.path}:{self.line}: {self.what} has {self.lines} lines "
            f"({self.bound} {self.limit})"
        )


def function_lengths(source: str) -> Iterator[tuple[str, int, int]]:
    """(qualified name, ``def`` line, lines from ``def`` to the last line) of every function."""
    tree = ast.parse(source)

    def visit(node: ast.AST, prefix: str) -> Iterator[tuple[str, int, int]]:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                name = f"{prefix}{child.name}"
                end = child.end_lineno or child.lineno
                yield name, child.lineno, end - child.lineno + 1
                yield from visit(child, f"{name}.")
            elif isinstance(child, ast.ClassDef):
                yield from visit(child, f"{prefix}{child.name}.")
            else:
                yield from visit(child, prefix)

    yield from visit(tree, "")


def docstring_breaches(path: Path, tree: ast.Module) -> list[Breach]:
    """The module docstring's breaches: none, a summary over several lines, or too long."""
    docstring = ast.get_docstring(tree, clean=False)
    if docstring is None:
        return [Breach(path, 1, "the module docstring's summary", 0, 1, "at least")]
    found: list[Breach] = []
    summary = len(docstring.split("\n\n")[0].splitlines())
    if summary != 1:
        found.append(Breach(path, 1, "the module docstring's summary", summary, 1))
    total = len(docstring.splitlines())
    if total > MAX_MODULE_DOCSTRING_LINES:
        found.append(Breach(path, 1, "the module docstring", total, MAX_MODULE_DOCSTRING_LINES))
    return found


def breaches(path: Path) -> list[Breach]:
    """The rules ``path`` (a Python file) breaks."""
    source = path.read_text(encoding="utf-8")
    found: list[Breach] = []
    total = len(source.splitlines())
    if total > MAX_FILE_LINES:
        found.append(Breach(path, 1, "the file", total, MAX_FILE_LINES))
    for name, line, length in function_lengths(source):
        if length > MAX_FUNCTION_LINES:
            found.append(Breach(path, line, f"function {name}", length, MAX_FUNCTION_LINES))
    return found + docstring_breaches(path, ast.parse(source))


def main(roots: Sequence[str]) -> int:
    """Check every ``.py`` file under ``roots``; print the breaches, 1 if there are any."""
    found = [
        breach
        for root in roots or ["backend"]
        for path in sorted(Path(root).rglob("*.py"))
        for breach in breaches(path)
    ]
    for breach in found:
        print(breach)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
