"""The API's OpenAPI document on stdout, from which the frontend's TypeScript types are generated.

``python -m demoshape.web.openapi_document`` (``make api-types`` runs it) prints the document of
``create_app`` as JSON with sorted keys and a fixed indent, so that the same code always gives
the same bytes and the generated ``frontend/src/api-schema.ts`` diffs cleanly. The app is built
on a SQLite URL in a temporary directory and never started: building the app and its schema
opens no database, so neither a server, a real database nor a built frontend is needed.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import Any

from demoshape.settings import Settings
from demoshape.web.app import create_app


def document() -> dict[str, Any]:
    """The OpenAPI document of the app, built on throwaway settings in a temporary directory."""
    with tempfile.TemporaryDirectory(prefix="demoshape-openapi-") as scratch:
        root = Path(scratch)
        settings = Settings(
            database_url=f"sqlite:///{root / 'unused.db'}",
            data_dir=root / "data",
            viz_port=0,
        )
        return create_app(settings).openapi()


def render(openapi: dict[str, Any]) -> str:
    """``openapi`` as stable JSON: sorted keys, two-space indent, a final newline."""
    return json.dumps(openapi, indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def main() -> None:
    """Print the app's OpenAPI document."""
    print(render(document()), end="")


if __name__ == "__main__":
    main()
