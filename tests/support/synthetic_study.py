"""A small synthetic study in the paper's file format.

Three participants whose natural throws heap at short distances while their active ones spread
(the BC pipeline's and the robot evaluation's input).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from demoshape.analysis.paper_data import (
    Condition,
    Demonstration,
    ParticipantData,
    write_paper_data,
)
from demoshape.sim.kinematics import hand_positions

START = np.array([1.2, -0.1, 1.5, 1.0, 0.0])
SWING = np.array([-1.6, 0.0, 0.0, -0.8, 0.0])


def throw(strength: float, landing: float) -> Demonstration:
    """A 30-sample throw swung at ``strength`` (0 to 1) that lands at ``landing`` metres."""
    arm = START + np.linspace(0.0, 1.0, 30)[:, None] * strength * SWING
    joints = np.hstack([arm, np.full((30, 1), 0.5)])
    hand = np.hstack([hand_positions(arm), np.zeros((30, 3))])
    return Demonstration(landing, joints, hand)


def synthetic(root: Path) -> Path:
    """Three participants; natural heaps the throws at short distances, active spreads them."""
    people = []
    for k in (1, 2, 3):
        for condition, top in ((Condition.NATURAL, 0.3 + 0.1 * k), (Condition.ACTIVE, 1.0)):
            strengths = np.linspace(0.0, top, 12)
            demos = tuple(throw(s, 0.3 + 1.2 * s) for s in strengths)
            people.append(ParticipantData(k, condition, demos))
    write_paper_data(people, root / "forward")
    return root
