"""Balanced Latin squares and balanced assignment among participants still taking part."""

from __future__ import annotations

from collections import Counter

import pytest
from hypothesis import given
from hypothesis import strategies as st

from demoshape.study.counterbalance import Assignment, assign, balanced_latin_square


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 6])
def test_every_item_once_per_position_and_every_pair_equally_often(n: int) -> None:
    items = [f"c{i}" for i in range(n)]
    rows = balanced_latin_square(items)
    assert len(rows) == (2 * n if n % 2 and n > 1 else n)
    for row in rows:
        assert sorted(row) == items
    for position in range(n):
        column = Counter(row[position] for row in rows)
        assert len(set(column.values())) == 1
    pairs = Counter((row[i], row[i + 1]) for row in rows for i in range(n - 1))
    if n > 1:
        assert len(pairs) == n * (n - 1)
        assert len(set(pairs.values())) == 1


def test_two_conditions_give_ab_and_ba() -> None:
    assert balanced_latin_square(["natural", "active"]) == [
        ("natural", "active"),
        ("active", "natural"),
    ]


@given(st.lists(st.booleans(), min_size=1, max_size=40))
def test_assignment_stays_balanced(withdrawals: list[bool]) -> None:
    taking_part: list[Assignment] = []
    for withdraws in withdrawals:
        chosen = assign(["natural", "active"], ["forward", "backward"], taking_part)
        taking_part.append(chosen)
        by_condition = Counter(a.condition_order for a in taking_part)
        by_cell = Counter((a.condition_order, a.task_order) for a in taking_part)
        assert max(by_condition.values()) - min(by_condition.values(), default=0) <= 1
        assert len(by_condition) == 2 or len(taking_part) == 1
        assert max(by_cell.values()) - (min(by_cell.values()) if len(by_cell) == 4 else 0) <= 1
        if withdraws:
            taking_part.remove(chosen)
