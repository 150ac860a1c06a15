"""A BC evaluation belongs to its study by id, so a rename keeps it usable; files written before
the id was recorded are matched by name."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from demoshape.services import bc_files


def _evaluation(folder: Path, study: dict[str, object]) -> Path:
    folder.mkdir()
    content = {"schema_version": bc_files.EVALUATION_SCHEMA, "study": study, "tasks": {}}
    (folder / bc_files.EVALUATION).write_text(json.dumps(content))
    return folder


def test_an_evaluation_follows_its_study_through_a_rename(tmp_path: Path) -> None:
    folder = _evaluation(tmp_path / "bc", {"id": 3, "name": "old name"})
    assert bc_files.read_evaluation(folder, 3, "new name") == {}
    with pytest.raises(bc_files.BCRunError, match="made for another study"):
        bc_files.read_evaluation(folder, 4, "old name")


def test_an_evaluation_without_an_id_is_matched_by_name(tmp_path: Path) -> None:
    folder = _evaluation(tmp_path / "bc", {"name": "paper-forward"})
    assert bc_files.read_evaluation(folder, 1, "paper-forward") == {}
    with pytest.raises(bc_files.BCRunError, match="made for another study"):
        bc_files.read_evaluation(folder, 1, "renamed")
