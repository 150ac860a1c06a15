"""Where the paper's published data lies (``../shared`` beside the repository), for the tests.

The tests that read it are skipped only where ``../shared`` is absent.
"""

from __future__ import annotations

from pathlib import Path

import pytest

PAPER_DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "paper-ballthrow"
FORWARD = PAPER_DATA / "forward"
BACKWARD = PAPER_DATA / "backward"
needs_shared = pytest.mark.skipif(
    not (FORWARD.is_dir() and BACKWARD.is_dir()), reason="../shared is absent"
)
