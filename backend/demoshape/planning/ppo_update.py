"""PPO's update without SB3's per-minibatch bookkeeping: the same loss in fewer Python steps.

SB3's ``PPO.train`` spends much of a minibatch outside the gradient: it copies each minibatch
from numpy into new tensors, builds a torch ``Categorical`` and calls ``.item()`` four times
for its logs. For the small MLP of the collection planner that bookkeeping costs about as much
as the forward and backward passes. :class:`LeanPPO` overrides ``train`` only: the rollout
buffer becomes tensors once per update, a minibatch is an index into them, the
log-probabilities are the logits less their log-sum-exp (as ``Categorical`` normalises them),
and only the update count is logged. The loss is SB3's (clipped surrogate, value MSE, entropy
term, advantages normalised per minibatch, gradient norm clipped), the minibatches are drawn
from numpy's global generator in SB3's order, so an update equals SB3's (a test checks the
weights). The price: SB3's training logs (losses, clip fraction, approximate KL, explained
variance) are not recorded, and value clipping (``clip_range_vf``) and the target-KL early
stop (``target_kl``) are refused rather than reimplemented.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from numpy.typing import NDArray
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.policies import ActorCriticPolicy
from torch.nn import functional

Layers = list[tuple[NDArray[np.float32], NDArray[np.float32]]]


@dataclass(frozen=True)
class RolloutTensors:
    """One rollout's samples, env-major as SB3's ``RolloutBuffer.get`` orders them."""

    observations: torch.Tensor
    actions: torch.Tensor
    old_log_probs: torch.Tensor
    advantages: torch.Tensor
    returns: torch.Tensor


def rollout_tensors(buffer: RolloutBuffer) -> RolloutTensors:
    """The buffer's samples as tensors (sharing no memory with the buffer)."""
    total = buffer.buffer_size * buffer.n_envs

    def flat(array: NDArray[Any]) -> torch.Tensor:
        return torch.tensor(array.swapaxes(0, 1).reshape(total, -1))

    return RolloutTensors(
        observations=flat(buffer.observations),
        actions=flat(buffer.actions).long().flatten(),
        old_log_probs=flat(buffer.log_probs).flatten(),
        advantages=flat(buffer.advantages).flatten(),
        returns=flat(buffer.returns).flatten(),
    )


def actor_layers(policy: ActorCriticPolicy) -> Layers:
    """(weight, bias) of the policy MLP's linear layers and of the action head, copied, in order."""
    linears = [m for m in policy.mlp_extractor.policy_net if isinstance(m, torch.nn.Linear)]
    head = policy.action_net
    if not isinstance(head, torch.nn.Linear):
        raise TypeError(f"expected a linear action head, got {type(head).__name__}")
    linears.append(head)
    return [(m.weight.detach().numpy().copy(), m.bias.detach().numpy().copy()) for m in linears]


class LeanPPO(PPO):
    """SB3's PPO whose update (``train``) skips the per-minibatch logging and copies."""

    def _setup_model(self) -> None:
        if self.clip_range_vf is not None or self.target_kl is not None:
            raise ValueError("LeanPPO supports neither clip_range_vf nor target_kl")
        super()._setup_model()

    def train(self) -> None:
        """One update: ``n_epochs`` passes over the rollout in shuffled minibatches."""
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        clip = float(self.clip_range(self._current_progress_remaining))  # type: ignore[operator]
        rollout = rollout_tensors(self.rollout_buffer)
        total = len(rollout.actions)
        for _ in range(self.n_epochs):
            order = torch.from_numpy(np.random.permutation(total))
            for start in range(0, total, self.batch_size):
                self._gradient_step(rollout, order[start : start + self.batch_size], clip)
            self._n_updates += 1
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")

    def _gradient_step(self, rollout: RolloutTensors, index: torch.Tensor, clip: float) -> None:
        """One optimiser step of SB3's PPO loss on the samples ``index`` of ``rollout``."""
        policy = self.policy
        latent_pi, latent_vf = policy.mlp_extractor(
            policy.extract_features(rollout.observations[index])
        )
        logits = policy.action_net(latent_pi)
        log_probs = logits - logits.logsumexp(dim=-1, keepdim=True)
        log_prob = log_probs.gather(-1, rollout.actions[index].unsqueeze(-1)).squeeze(-1)
        values = policy.value_net(latent_vf).flatten()
        advantages = rollout.advantages[index]
        if self.normalize_advantage and len(advantages) > 1:
            advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
        ratio = torch.exp(log_prob - rollout.old_log_probs[index])
        surrogate = torch.min(
            advantages * ratio, advantages * torch.clamp(ratio, 1 - clip, 1 + clip)
        )
        loss = -surrogate.mean()
        if self.ent_coef:
            entropy = -(log_probs * torch.softmax(log_probs, dim=-1)).sum(-1)
            loss = loss + self.ent_coef * -torch.mean(entropy)
        loss = loss + self.vf_coef * functional.mse_loss(rollout.returns[index], values)
        policy.optimizer.zero_grad()
        loss.backward()  # type: ignore[no-untyped-call]
        torch.nn.utils.clip_grad_norm_(policy.parameters(), self.max_grad_norm)
        policy.optimizer.step()
