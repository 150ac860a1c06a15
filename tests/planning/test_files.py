"""Planner files written by several writers at once: every write succeeds, none is torn."""

from __future__ import annotations

import threading
from pathlib import Path

import pytest

from demoshape.planning.files import write_atomically

WRITERS = 4
ROUNDS = 50


def test_writers_of_one_file_at_once_all_succeed_and_leave_one_whole_file(tmp_path: Path) -> None:
    target = tmp_path / "policies" / "policy.npz"
    contents = [bytes([i]) * 100_000 for i in range(WRITERS)]
    barrier = threading.Barrier(WRITERS)
    errors: list[BaseException] = []

    def write(i: int) -> None:
        barrier.wait()
        try:
            for _ in range(ROUNDS):
                write_atomically(target, contents[i])
        except BaseException as exc:
            errors.append(exc)

    threads = [threading.Thread(target=write, args=(i,)) for i in range(WRITERS)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert errors == []
    assert target.read_bytes() in contents
    assert [p.name for p in target.parent.iterdir()] == ["policy.npz"]


def test_a_write_that_fails_leaves_what_was_there_and_no_temporary(tmp_path: Path) -> None:
    occupied = tmp_path / "policy.npz"
    (occupied / "inside").mkdir(parents=True)  # a folder cannot be replaced by a file
    with pytest.raises(OSError):
        write_atomically(occupied, b"new")
    assert [p.name for p in tmp_path.iterdir()] == ["policy.npz"]
    assert [p.name for p in occupied.iterdir()] == ["inside"]
