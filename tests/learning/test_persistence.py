from pathlib import Path

import numpy as np
import pytest
import torch

from demoshape.learning.bc import BCPolicy
from demoshape.learning.persistence import ModelFileError, load_policy, save_policy


def test_round_trip(balanced_policy: BCPolicy, tmp_path: Path) -> None:
    path = tmp_path / "models" / "active.pt"
    checksum = save_policy(balanced_policy, path)
    loaded = load_policy(path)
    assert loaded.metadata == balanced_policy.metadata
    states = np.array([[0.3, -0.2, 0.8, 0.5], [0.1, -0.15, 1.1, 1.4]])
    np.testing.assert_array_equal(loaded.act(states), balanced_policy.act(states))
    np.testing.assert_array_equal(loaded.initial_joints, balanced_policy.initial_joints)
    assert save_policy(loaded, tmp_path / "again.pt") == checksum


def test_altered_file_fails_the_checksum(balanced_policy: BCPolicy, tmp_path: Path) -> None:
    path = tmp_path / "m.pt"
    save_policy(balanced_policy, path)
    payload = torch.load(path, weights_only=True)
    payload["weights"]["0.weight"][0, 0] += 1e-3
    torch.save(payload, path)
    with pytest.raises(ModelFileError, match="checksum mismatch"):
        load_policy(path)
    payload = torch.load(path, weights_only=True)
    payload["metadata"] = payload["metadata"].replace('"active"', '"natural"')
    torch.save(payload, path)
    with pytest.raises(ModelFileError, match="checksum mismatch"):
        load_policy(path)


def test_not_a_model_file(tmp_path: Path) -> None:
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"not a torch file")
    with pytest.raises(ModelFileError, match="not a readable model file"):
        load_policy(garbage)
    other = tmp_path / "other.pt"
    torch.save({"format": "something-else"}, other)
    with pytest.raises(ModelFileError, match="not a demoshape-bc/1 model file"):
        load_policy(other)
    torch.save({"format": "demoshape-bc/1", "metadata": "{}"}, other)
    with pytest.raises(ModelFileError, match="'weights'"):
        load_policy(other)
