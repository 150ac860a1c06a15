"""The server's and the command's entry modules load no library that only some commands need.

Each import runs in a fresh interpreter, as ``demoshape serve`` and ``demoshape --help`` start:
in this process other tests have loaded them already. A failure names the libraries; ``python
-X importtime -c 'import <module>'`` shows which import pulls them in.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import demoshape

LEARNING_AND_3D = ("torch", "stable_baselines3", "pybullet", "viser", "gymnasium")
"""Only training, the simulator and the 3D page's own process need these."""
COMMAND_ONLY = ("scipy", "numpy", "sqlalchemy", "fastapi")
"""The planners, the store and the web stack: only the commands that use them load them."""

ENTRY_MODULES = {
    "demoshape.web.app": (*LEARNING_AND_3D, "scipy.stats"),
    "demoshape.web.server": (*LEARNING_AND_3D, "scipy.stats"),
    "demoshape.cli": (*LEARNING_AND_3D, *COMMAND_ONLY),
}


def _loaded_in_a_fresh_interpreter(module: str, candidates: tuple[str, ...]) -> list[str]:
    code = (
        f"import json, sys, {module}; "
        f"print(json.dumps([name for name in {candidates!r} if name in sys.modules]))"
    )
    backend = str(Path(demoshape.__file__).resolve().parents[1])
    path = os.pathsep.join(p for p in (backend, os.environ.get("PYTHONPATH")) if p)
    done = subprocess.run(
        [sys.executable, "-c", code],
        env=os.environ | {"PYTHONPATH": path},
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    loaded: list[str] = json.loads(done.stdout.splitlines()[-1])
    return loaded


@pytest.mark.parametrize("module", sorted(ENTRY_MODULES))
def test_importing_an_entry_module_loads_none_of_the_libraries_it_does_not_need(
    module: str,
) -> None:
    assert _loaded_in_a_fresh_interpreter(module, ENTRY_MODULES[module]) == []
