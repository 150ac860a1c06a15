"""Where the pages are read from: ``DEMOSHAPE_FRONTEND_DIR``, else the package's or checkout's."""

from __future__ import annotations

from pathlib import Path

import pytest

from demoshape.settings import Settings
from demoshape.web.pages import frontend_dir

CHECKOUT_DIST = Path(__file__).resolve().parents[2] / "frontend" / "dist"


def test_the_variable_names_the_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DEMOSHAPE_FRONTEND_DIR", str(tmp_path))
    assert frontend_dir(Settings()) == tmp_path


def test_unset_or_empty_is_the_checkouts_build(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DEMOSHAPE_FRONTEND_DIR", raising=False)
    assert frontend_dir(Settings()) == CHECKOUT_DIST
    monkeypatch.setenv("DEMOSHAPE_FRONTEND_DIR", "")
    assert Settings().frontend_dir is None
    assert frontend_dir(Settings()) == CHECKOUT_DIST
