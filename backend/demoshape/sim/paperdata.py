"""Reader of the paper's published ball-throwing recordings (see ../shared/README.md).

Per participant K and condition: ``robot_trajs_sub_K.csv`` (12 blocks, each a line of ``inf``
then 30 rows of the six right-arm joints), ``robot_hand_trajs_sub_K.csv`` (same layout, the
hand pose x y z wx wy wz in FRAME_ROBOT) and ``landing_dists_sub_K.csv`` (12 distances, m).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

_SUBJECT = re.compile(r"landing_dists_sub_(\d+)\.csv$")


@dataclass(frozen=True)
class RecordedThrow:
    """One recorded demonstration: who, in which condition, joints, hand and landing."""

    participant: int
    condition: str
    order: int
    joints: NDArray[np.float64]
    hand: NDArray[np.float64]
    landing_distance_m: float


def read_blocks(path: Path) -> list[NDArray[np.float64]]:
    """The blocks of a trajectory file: rows between the ``inf`` separator lines."""
    blocks: list[NDArray[np.float64]] = []
    rows: list[list[float]] | None = None
    for line in path.read_text().splitlines():
        values = [float(v) for v in line.split()]
        if not values:
            continue
        if all(math.isinf(v) for v in values):
            if rows:
                blocks.append(np.array(rows))
            rows = []
        elif rows is None:
            raise ValueError(f"{path}: data before the first separator line")
        else:
            rows.append(values)
    if rows:
        blocks.append(np.array(rows))
    return blocks


def read_condition(directory: Path) -> list[RecordedThrow]:
    """All throws of one condition directory (e.g. ``forward/natural``), by participant."""
    condition = directory.name
    subjects = sorted(int(m.group(1)) for p in directory.iterdir() if (m := _SUBJECT.match(p.name)))
    throws: list[RecordedThrow] = []
    for k in subjects:
        joints = read_blocks(directory / f"robot_trajs_sub_{k}.csv")
        hands = read_blocks(directory / f"robot_hand_trajs_sub_{k}.csv")
        landings = np.loadtxt(directory / f"landing_dists_sub_{k}.csv", ndmin=1)
        if not len(joints) == len(hands) == len(landings):
            raise ValueError(f"{directory}: participant {k} has mismatched files")
        throws.extend(
            RecordedThrow(k, condition, i, q, h, float(d))
            for i, (q, h, d) in enumerate(zip(joints, hands, landings, strict=True))
        )
    return throws
