"""The wheel carries the migrations and the built pages inside the package.

Their sources stay at the top of the repository, where alembic.ini and Vite expect them;
building the wheel copies ``migrations/`` to ``demoshape/store/migrations`` and
``frontend/dist`` to ``demoshape/web/frontend``, where the code looks first. An editable install
copies nothing: the code falls back to the top-level folders. The price: the frontend must be
built (``make frontend``) before the wheel, which fails without it rather than ship no pages.
Everything else about the package is in pyproject.toml.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
# Source folder -> its place inside the built package, and a file it must hold.
BUNDLED = (
    (ROOT / "migrations", Path("demoshape", "store", "migrations"), "env.py"),
    (ROOT / "frontend" / "dist", Path("demoshape", "web", "frontend"), "index.html"),
)
LEFT_OUT = shutil.ignore_patterns("__pycache__", "*.py[cod]")


class BuildPyWithData(build_py):
    """``build_py`` that also copies the migrations and the built frontend into the package."""

    def run(self) -> None:
        """Build the package, then copy the bundled folders in (not for an editable install)."""
        super().run()
        if self.editable_mode:
            return
        for source, target, required in BUNDLED:
            if not (source / required).is_file():
                raise RuntimeError(
                    f"{source / required} is missing: build the frontend first (`make frontend`, "
                    "or `npm ci && npm run build` in frontend/); the wheel would have no pages"
                )
            destination = Path(self.build_lib) / target
            # A build folder left from an earlier build may hold files since deleted.
            shutil.rmtree(destination, ignore_errors=True)
            shutil.copytree(source, destination, ignore=LEFT_OUT)


setup(cmdclass={"build_py": BuildPyWithData})
