"""Counterbalancing: balanced Latin squares, assigned so the counts stay balanced.

For n items the square has n rows when n is even and 2n (the square and its mirror) when n is
odd, so that every item follows every other equally often; two items give AB and BA. A new
participant gets the (condition row, task row) cell used least among the participants who
have not withdrawn, ties broken by the least-used condition row, then task row, then order.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass


def balanced_latin_square(items: Sequence[str]) -> list[tuple[str, ...]]:
    """The rows of a balanced Latin square over ``items`` (Williams design)."""
    n = len(items)
    if n == 0:
        raise ValueError("a Latin square needs at least one item")
    # Williams' first row: 0, 1, n-1, 2, n-2, ...; row r adds r to every entry (mod n).
    first = [0] + [(k + 1) // 2 if k % 2 else n - k // 2 for k in range(1, n)]
    rows = [tuple(items[(start + offset) % n] for offset in first) for start in range(n)]
    if n % 2 and n > 1:
        rows += [tuple(reversed(row)) for row in rows]
    return rows


@dataclass(frozen=True)
class Assignment:
    """A participant's condition order and task order."""

    condition_order: tuple[str, ...]
    task_order: tuple[str, ...]


def assign(
    conditions: Sequence[str], tasks: Sequence[str], existing: Sequence[Assignment]
) -> Assignment:
    """The next balanced assignment given those of the participants still taking part."""
    condition_rows = balanced_latin_square(conditions)
    task_rows = balanced_latin_square(tasks)
    cells = Counter((a.condition_order, a.task_order) for a in existing)
    by_condition = Counter(a.condition_order for a in existing)
    by_task = Counter(a.task_order for a in existing)
    candidates = [
        (cells[(c, t)], by_condition[c], by_task[t], ci, ti, c, t)
        for ci, c in enumerate(condition_rows)
        for ti, t in enumerate(task_rows)
    ]
    *_, condition_order, task_order = min(candidates)
    return Assignment(condition_order, task_order)
