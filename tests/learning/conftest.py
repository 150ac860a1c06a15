"""The learning tests' policies, trained once per session on the synthetic throwing world."""

import numpy as np
import pytest

from demoshape.learning.bc import BCConfig, BCPolicy, train_bc
from demoshape.learning.dataset import transitions
from learning.throwing_world import demos

FAST = BCConfig(epochs=40, seed=1)


@pytest.fixture(scope="session")
def balanced_policy() -> BCPolicy:
    data = transitions(demos(np.linspace(0.0, 1.0, 40)))
    return train_bc(data, condition="active", participants=[1, 2], config=FAST)


@pytest.fixture(scope="session")
def imbalanced_policy() -> BCPolicy:
    data = transitions(demos(np.linspace(0.0, 0.3, 40)))
    return train_bc(data, condition="natural", participants=[1, 2], config=FAST)
