"""Application settings from the environment (``DEMOSHAPE_*``) via pydantic-settings."""

from __future__ import annotations

from pathlib import Path

from pydantic_settings import BaseSettings, SettingsConfigDict


class PathSettings(BaseSettings):
    """Where the app keeps its files: ``DEMOSHAPE_DATA_DIR`` (default ``./var``)."""

    model_config = SettingsConfigDict(env_prefix="DEMOSHAPE_", extra="ignore")

    data_dir: Path = Path("var")

    @property
    def cache_dir(self) -> Path:
        """Solved policies and other derived files that can be rebuilt."""
        return self.data_dir / "cache"
