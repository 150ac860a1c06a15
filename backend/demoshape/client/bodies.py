"""The request bodies the client sends, typed as the API takes them.

Typed dictionaries rather than the web layer's pydantic models, so that the client depends on
``httpx`` alone; the price is that a field renamed on the server fails at the request, not at
type checking.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Required, TypedDict


class Trajectory(TypedDict):
    """A throw's 30 x 6 joint angles and hand poses."""

    joints: Sequence[Sequence[float]]
    hand_poses: Sequence[Sequence[float]]


class Demonstration(TypedDict, total=False):
    """A throw as the API takes it; ``landing_distance_m`` ``None`` is a missed throw.

    ``resolves_refused_entry_id`` names the refused entry this throw re-enters; a protocol
    over two features takes ``lateral_offset_m`` (and ``robot_base_position_y_m``) too.
    """

    landing_distance_m: Required[float | None]
    robot_base_position_m: float
    trajectory: Trajectory
    resolves_refused_entry_id: int
    lateral_offset_m: float | None
    robot_base_position_y_m: float
