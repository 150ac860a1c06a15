"""The files of a study's behavioural-cloning runs: where they live, how they are read and written.

A models folder holds one policy per task and condition, ``<task>-<condition>.pt`` (weights,
metadata and checksum, :mod:`demoshape.learning.persistence`), the manifest ``models.json``
(the study, each file's checksum) and, once evaluated, ``evaluation.json``: the landing
errors e_dist per task, test set and condition that ``demoshape analyze --bc`` and the API
include. The default folder is ``<data_dir>/bc/study-<id>``. Every file is written to a
temporary name and renamed, so a failed run leaves the folder as it was. Reading needs no
learning library, so the analysis route and ``analyze`` read the results without torch;
training and evaluating are :mod:`demoshape.experiments.bc_training`.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from demoshape.analysis.study_analysis import LandingErrors

MANIFEST = "models.json"
EVALUATION = "evaluation.json"
MANIFEST_SCHEMA = "demoshape-bc-models/1"
EVALUATION_SCHEMA = "demoshape-bc-evaluation/1"


class BCRunError(ValueError):
    """A models folder or its files do not fit the study, or there is nothing to train on."""


def default_models_dir(data_dir: Path, study_id: int) -> Path:
    """Where ``train-bc`` puts a study's models unless told otherwise."""
    return Path(data_dir) / "bc" / f"study-{study_id}"


def model_name(task: str, condition: str) -> str:
    """The file name of one task's and condition's policy."""
    return f"{task}-{condition}.pt"


@contextmanager
def replacing(path: Path) -> Iterator[Path]:
    """A temporary file next to ``path`` that replaces it when the block succeeds."""
    path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
    handle, name = tempfile.mkstemp(prefix=f".{path.name}-", dir=path.parent)
    os.close(handle)
    temporary = Path(name)
    try:
        yield temporary
        temporary.replace(path)
    finally:
        temporary.unlink(missing_ok=True)


def write_json(path: Path, content: Mapping[str, Any]) -> None:
    """Write ``content`` as indented JSON to ``path``, through a temporary file."""
    with replacing(path) as temporary:
        temporary.write_text(json.dumps(content, indent=2) + "\n", encoding="utf-8")


def read_json(path: Path, schema: str) -> dict[str, Any]:
    """The JSON object of ``path``, checked to be a ``schema`` file (:class:`BCRunError` if not)."""
    if not path.is_file():
        raise BCRunError(f"{path}: missing file")
    try:
        content = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise BCRunError(f"{path}: cannot read: {exc}") from exc
    except json.JSONDecodeError as exc:
        raise BCRunError(f"{path}:{exc.lineno}: not JSON: {exc.msg}") from exc
    if not isinstance(content, dict) or content.get("schema_version") != schema:
        raise BCRunError(f"{path}: not a {schema} file")
    return content


def check_study(path: Path, content: Mapping[str, Any], study_id: int, name: str) -> None:
    """By the study's id (a rename keeps it), or by its name in files written before the id."""
    study = content.get("study")
    if isinstance(study, dict) and "id" in study:
        same = study["id"] == study_id
    else:
        same = isinstance(study, dict) and study.get("name") == name
    if not same:
        raise BCRunError(f"{path}: made for another study, not {name!r} (id {study_id})")


def read_evaluation(directory: Path, study_id: int, study_name: str) -> dict[str, LandingErrors]:
    """Per task the landing errors of ``evaluation.json`` (test set -> condition -> e_dist)."""
    path = Path(directory) / EVALUATION
    evaluation = read_json(path, EVALUATION_SCHEMA)
    check_study(path, evaluation, study_id, study_name)
    result: dict[str, LandingErrors] = {}
    try:
        for task, test_sets in evaluation["tasks"].items():
            result[str(task)] = {
                str(s["name"]): {str(c): [float(v) for v in e] for c, e in s["errors"].items()}
                for s in test_sets
            }
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise BCRunError(f"{path}: malformed evaluation ({exc!r})") from exc
    return result
