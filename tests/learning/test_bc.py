import numpy as np
import pytest
import torch
from torch import nn

from demoshape.learning.bc import BCConfig, BCPolicy, network, train_bc
from demoshape.learning.dataset import transitions
from learning.throwing_world import demos


def test_defaults_are_the_papers_settings() -> None:
    config = BCConfig()
    assert (config.epochs, config.learning_rate, config.batch_size) == (300, 1e-3, 64)
    layers = list(network(config.hidden))
    assert [type(m) for m in layers] == [nn.Linear, nn.ReLU, nn.Linear, nn.ReLU, nn.Linear]
    shapes = [(m.in_features, m.out_features) for m in layers if isinstance(m, nn.Linear)]
    assert shapes == [(4, 64), (64, 64), (64, 5)]
    with pytest.raises(ValueError):
        BCConfig(epochs=0)
    with pytest.raises(ValueError):
        BCConfig(learning_rate=0.0)


def test_training_shrinks_the_loss(balanced_policy: BCPolicy) -> None:
    meta = balanced_policy.metadata
    assert len(meta.losses) == 40
    assert meta.final_loss == meta.losses[-1]
    assert meta.final_loss < 0.1 * meta.losses[0]
    assert meta.transitions == 1200
    assert meta.participants == (1, 2)
    assert set(meta.versions) == {"python", "torch", "numpy"}
    assert meta.training_seconds > 0


def test_policy_imitates_the_demonstrations(balanced_policy: BCPolicy) -> None:
    data = transitions(demos(np.array([0.25, 0.75])))
    predicted = balanced_policy.act(data.states)
    assert predicted.shape == (60, 5)
    assert np.abs(predicted - data.actions).mean() < 0.05
    assert balanced_policy.act(data.states[0]).shape == (5,)


def test_training_is_seeded_and_leaves_global_state_alone() -> None:
    data = transitions(demos(np.linspace(0.0, 1.0, 6)))
    config = BCConfig(epochs=3, seed=7)
    torch.manual_seed(123)
    expected_next = torch.rand(1)
    torch.manual_seed(123)
    threads = torch.get_num_threads()
    first = train_bc(data, condition="active", participants=[1], config=config)
    assert torch.equal(torch.rand(1), expected_next)
    assert not torch.are_deterministic_algorithms_enabled()
    assert torch.get_num_threads() == threads
    second = train_bc(data, condition="active", participants=[1], config=config)
    other = train_bc(data, condition="active", participants=[1], config=BCConfig(epochs=3, seed=8))
    assert first.metadata.losses == second.metadata.losses
    for a, b in zip(first.model.parameters(), second.model.parameters(), strict=True):
        assert torch.equal(a, b)
    assert first.metadata.losses != other.metadata.losses


def test_progress_bar_is_optional(capsys: pytest.CaptureFixture[str]) -> None:
    data = transitions(demos(np.linspace(0.0, 1.0, 3)))
    train_bc(data, condition="natural", participants=[1], config=BCConfig(epochs=2))
    assert "BC natural" not in capsys.readouterr().err
    train_bc(data, condition="natural", participants=[1], config=BCConfig(epochs=2), progress=True)
    assert "BC natural" in capsys.readouterr().err
