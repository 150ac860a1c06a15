"""Replaying recorded throws in the simulator, against the landings measured for them.

:func:`replay` throws every recorded joint trajectory in pybullet with a task's calibrated
throw; :func:`cross_validated_replay` refits the release model once per participant on the
other participants' throws and replays that participant's throws with it, so that the
fidelity it reports is the fidelity on a teacher the calibration has not seen. The price of
the refits: one fit per participant (about a second each).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from demoshape.sim.calibration import fit_release
from demoshape.sim.kinematics import hand_positions
from demoshape.sim.tasks import ReplayFidelity, ThrowConfig
from demoshape.sim.throw_simulator import BallisticSimulator


@dataclass(frozen=True, eq=False)
class RecordedThrow:
    """A recorded throw: whose it is, its joint trajectory (n x 5 or 6), where it landed."""

    participant: int
    joints: NDArray[np.float64]
    landing_distance_m: float


def replay(throws: Sequence[RecordedThrow], config: ThrowConfig) -> NDArray[np.float64]:
    """The simulated landing distance (m, along the task) of each recorded throw."""
    with BallisticSimulator(config) as simulator:
        return np.array([simulator.landing_distance(t.joints) for t in throws])


def fidelity(measured: ArrayLike, simulated: ArrayLike) -> ReplayFidelity:
    """Means, mean absolute error, Pearson r and the negative landings of a replay."""
    m = np.asarray(measured, dtype=np.float64)
    s = np.asarray(simulated, dtype=np.float64)
    if m.shape != s.shape or m.size < 2:
        raise ValueError("one simulated landing per measured landing, at least two")
    return ReplayFidelity(
        throws=int(m.size),
        measured_mean_m=float(m.mean()),
        simulated_mean_m=float(s.mean()),
        mae_m=float(np.mean(np.abs(s - m))),
        correlation=float(np.corrcoef(s, m)[0, 1]),
        negative=int(np.sum(s < 0)),
    )


def cross_validated_replay(
    throws: Sequence[RecordedThrow], config: ThrowConfig
) -> NDArray[np.float64]:
    """Each throw replayed with a release model fitted on the other participants' throws.

    ``config`` gives the task's direction, release rule and leg posture; only the release
    model's three numbers are refitted.
    """
    participants = sorted({t.participant for t in throws})
    if len(participants) < 2:
        raise ValueError("cross-validation needs at least two participants")
    paths = [hand_positions(t.joints, config.posture) for t in throws]
    measured = np.array([t.landing_distance_m for t in throws])
    simulated = np.empty(len(throws))
    for participant in participants:
        held_out = np.array([t.participant == participant for t in throws])
        model = fit_release(
            [p for p, out in zip(paths, held_out, strict=True) if not out],
            measured[~held_out],
            config.direction,
            config.release.rule,
        )
        chosen = [t for t, out in zip(throws, held_out, strict=True) if out]
        simulated[held_out] = replay(chosen, replace(config, release=model))
    return simulated
