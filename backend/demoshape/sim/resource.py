"""Objects that own a pybullet client: ``with`` releases it."""

from __future__ import annotations

from abc import ABC, abstractmethod
from types import TracebackType
from typing import Self


class PybulletResource(ABC):
    """Context-manager support for a simulator that must ``close()`` its pybullet client."""

    @abstractmethod
    def close(self) -> None:
        """Release the pybullet client."""

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
