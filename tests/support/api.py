"""The API token the tests' servers accept and the settings of an app under test."""

from __future__ import annotations

from pathlib import Path

from demoshape.settings import Settings

TOKEN = "test-token-0123456789"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
START_POSE = (1.0, 0.5, 0.3)
"""The simulated robot's odometry pose at start (the station's frame starts there)."""


def settings_for(tmp_path: Path, database_url: str | None = None) -> Settings:
    """Settings on ``database_url`` (default: a SQLite file), with files under ``tmp_path``;
    passwords are hashed at the cheapest cost (the real servers of tests/support/server.py use
    the full cost)."""
    return Settings(
        database_url=database_url or f"sqlite:///{tmp_path / 'demoshape.db'}",
        data_dir=tmp_path / "data",
        api_token=TOKEN,
        admin_password="correct horse battery",
        viz_port=0,
        password_hash_cost="minimal",
    )
