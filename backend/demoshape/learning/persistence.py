"""Saving and loading BC policies with their metadata and a checksum verified on load.

A model file is a ``torch.save`` dictionary of plain data (loaded with ``weights_only=True``):
the format tag, the metadata as canonical JSON, the network weights, the normalisations, the
start pose and ``checksum``, the sha256 of all of the rest (:func:`content_checksum`).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np
import torch

from demoshape.learning.bc import BCMetadata, BCPolicy, Normalisation, network

FORMAT = "demoshape-bc/1"
_ARRAYS = ("state_mean", "state_sd", "action_mean", "action_sd", "initial_joints")


class ModelFileError(ValueError):
    """A model file cannot be read, is not a BC model, or fails its checksum."""


def content_checksum(
    metadata_json: str, weights: dict[str, torch.Tensor], arrays: dict[str, torch.Tensor]
) -> str:
    """sha256 over the format, the metadata JSON and every tensor (names sorted, float64 LE)."""
    digest = hashlib.sha256(FORMAT.encode())
    digest.update(metadata_json.encode())
    for group in (weights, arrays):
        for name in sorted(group):
            digest.update(name.encode())
            values = group[name].detach().cpu().numpy().astype("<f8")
            digest.update(str(values.shape).encode())
            digest.update(values.tobytes())
    return digest.hexdigest()


def _arrays(policy: BCPolicy) -> dict[str, torch.Tensor]:
    values = (
        policy.states.mean,
        policy.states.sd,
        policy.actions.mean,
        policy.actions.sd,
        policy.initial_joints,
    )
    return {
        name: torch.from_numpy(np.array(v, dtype=np.float64))
        for name, v in zip(_ARRAYS, values, strict=True)
    }


def save_policy(policy: BCPolicy, path: Path) -> str:
    """Write the policy to ``path``; returns its checksum."""
    metadata_json = json.dumps(policy.metadata.as_dict(), sort_keys=True)
    weights = {k: v.detach().clone() for k, v in policy.model.state_dict().items()}
    arrays = _arrays(policy)
    checksum = content_checksum(metadata_json, weights, arrays)
    payload = {
        "format": FORMAT,
        "metadata": metadata_json,
        "weights": weights,
        "arrays": arrays,
        "checksum": checksum,
    }
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save(payload, path)
    return checksum


def _field(payload: dict[str, Any], name: str, kind: type) -> Any:
    value = payload.get(name)
    if not isinstance(value, kind):
        raise ModelFileError(f"missing or malformed field {name!r}")
    return value


def load_policy(path: Path) -> BCPolicy:
    """Read a policy written by :func:`save_policy`, verifying its checksum."""
    path = Path(path)
    try:
        payload = torch.load(path, weights_only=True)
    except Exception as exc:
        raise ModelFileError(f"{path}: not a readable model file ({exc})") from exc
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ModelFileError(f"{path}: not a {FORMAT} model file")
    try:
        metadata_json = _field(payload, "metadata", str)
        weights = _field(payload, "weights", dict)
        arrays = _field(payload, "arrays", dict)
        stored = _field(payload, "checksum", str)
    except ModelFileError as exc:
        raise ModelFileError(f"{path}: {exc}") from exc
    if content_checksum(metadata_json, weights, arrays) != stored:
        raise ModelFileError(f"{path}: checksum mismatch, the file was altered or damaged")
    try:
        return _policy(metadata_json, weights, arrays)
    except (KeyError, TypeError, ValueError, RuntimeError) as exc:
        raise ModelFileError(f"{path}: inconsistent model file ({exc})") from exc


def _policy(
    metadata_json: str, weights: dict[str, torch.Tensor], arrays: dict[str, torch.Tensor]
) -> BCPolicy:
    metadata = BCMetadata.from_dict(json.loads(metadata_json))
    model = network(metadata.config.hidden)
    model.load_state_dict(weights)
    model.eval()
    values = {name: arrays[name].numpy().astype(np.float64) for name in _ARRAYS}
    return BCPolicy(
        model,
        Normalisation(values["state_mean"], values["state_sd"]),
        Normalisation(values["action_mean"], values["action_sd"]),
        values["initial_joints"],
        metadata,
    )
