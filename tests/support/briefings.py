"""The paper's preset as a study stored before protocols carried briefings, and its checksum."""

from __future__ import annotations

from typing import Any

from demoshape.study.protocol import paper_ballthrow

# The checksum the paper's preset had before protocols could carry briefings.
STORED_CHECKSUM = "e4fa7b3e344cb6b535c0804f477cf0b322e00fe21d0d7d1676a43224fbb1df41"


def stored_body() -> dict[str, Any]:
    """The preset's body as a study created before briefings stored it."""
    body = paper_ballthrow().model_dump(mode="json")
    del body["briefings"]
    return body
