"""Keeping the best recent policy: the last updates' policies judged on the same episodes.

PPO's policy keeps moving once it has learnt the task: at the previous default budget the final
policies of seeds 0-4 ranged over 1.02-1.06x the exact optimum (docs/benchmarks.md, "PPO
training"), the spread of the last update rather than of what was learnt. So training keeps
the best deterministic policy among the last updates' (a fraction of them), each judged by its
mean final e_dev (eq. 6) over the same simulated episodes: the teacher's draws of eq. 3-4
(:func:`transition.teacher_draw`) from one generator seeded by the training seed, common to
every candidate so the comparison is paired. It is model selection on the training simulator,
as SB3's ``EvalCallback`` keeps a best model, and it uses nothing of the exact solver. The
price: each candidate costs a batched greedy run of ``episodes`` episodes (about 0.1 s for
10,000 episodes of N = 10, T = 20), and the kept policy's own estimate is optimistic, being
chosen on that sample: judge it on other episodes (the benchmark does).
"""

from __future__ import annotations

import math
from typing import cast

import numpy as np
from numpy.typing import NDArray
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import ActorCriticPolicy

from demoshape.core.reward import deviation
from demoshape.planning.ppo import PPOModel
from demoshape.planning.ppo_update import Layers, actor_layers
from demoshape.planning.problem import CollectionProblem
from demoshape.planning.transition import add_demonstrations, teacher_draw


def mean_deviation(
    layers: Layers, problem: CollectionProblem, uniforms: NDArray[np.float64]
) -> float:
    """Mean final e_dev of the argmax policy of ``layers``, one episode per row of ``uniforms``.

    Row m, column t of ``uniforms`` (episodes x T) is the uniform number of the teacher's t-th
    draw in episode m, as :func:`transition.step` would take it from its generator.
    """
    model = PPOModel(problem, tuple(layers), {})
    counts = np.zeros((len(uniforms), problem.n_bins), dtype=np.int64)
    for t in range(problem.horizon):
        actions = model.logits(counts).argmax(axis=1)
        realised = teacher_draw(problem.cumulative_transitions, actions, uniforms[:, t])
        counts = add_demonstrations(counts, realised)
    return float(deviation(counts, problem.target).mean())


class BestRecentPolicy(BaseCallback):
    """An SB3 callback judging the policy after each of the last updates, keeping the best.

    SB3 calls ``_on_rollout_start`` before every rollout (after the previous update) and
    ``_on_training_end`` after the last update; the policies after updates ``first`` to
    ``updates`` (the last ``fraction`` of them; none with 0: then ``best`` stays None)
    are the candidates.
    ``best`` is (mean e_dev, updates done, actor layers) of the best so far.
    """

    def __init__(
        self,
        problem: CollectionProblem,
        updates: int,
        fraction: float,
        episodes: int,
        seed: int,
    ) -> None:
        super().__init__()
        self.problem = problem
        self.updates = updates
        self.first = max(1, updates - math.ceil(fraction * updates) + 1)
        self.uniforms = np.random.default_rng([seed, 1]).random((episodes, problem.horizon))
        self.done = 0
        self.best: tuple[float, int, Layers] | None = None

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        self._judge()
        self.done += 1

    def _on_training_end(self) -> None:
        self._judge()

    def _judge(self) -> None:
        if self.done < self.first:
            return
        layers = actor_layers(cast(ActorCriticPolicy, self.model.policy))
        score = mean_deviation(layers, self.problem, self.uniforms)
        if self.best is None or score < self.best[0]:
            self.best = (score, self.done, layers)
