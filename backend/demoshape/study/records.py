"""What an experimenter submits for one throw, and the checks the protocol puts on it."""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
from enum import StrEnum
from typing import Any

from demoshape.core.trajectory import TRAJECTORY_SHAPE
from demoshape.study.errors import InvalidInputError
from demoshape.study.protocol import Protocol


class MovedBy(StrEnum):
    """How the robot got to where it stood for a throw."""

    ROBOT = "robot"
    """The robot reported arriving at the throw's position before the throw was submitted."""
    MANUAL = "manual"
    """The experimenter moved it by hand and confirmed so with the throw."""
    UNCONFIRMED = "unconfirmed"
    """Neither: no robot attached, or it had not reported arriving there."""


class RecordingLost(StrEnum):
    """Why a throw stored without a trajectory has none although a kinesthetic recording for
    it was under way: what broke that recording (a throw with nothing lost says null)."""

    CONNECTION = "connection"
    """The robot's connection was lost while it recorded."""
    DETACHED = "detached"
    """The experimenter detached or replaced the station's robot while it recorded."""
    TAKEN_OVER = "taken_over"
    """Another participant's session took the station's robot over while it recorded, or
    recorded for itself before this one's recording was thrown."""
    RESTARTED = "restarted"
    """The server was restarted while the recording was under way or kept for its throw."""


@dataclass(frozen=True)
class Measurement:
    """What is typed or reported for one throw and stored as given, with the throw and with a
    refused entry: the one declaration of these fields.

    The store's rows, the API's bodies and the answers take these fields by name from here
    (:func:`measured`), and ``tests/study/test_throw_fields.py`` checks that every layer
    declares each of them with its type. ``landing_distance_m`` is ``None`` for a ball that
    missed the landing area unmeasured. ``robot_base_position_m`` is where the robot actually
    stood, when not where instructed. Over two features, ``lateral_offset_m`` is the landing's
    offset from the throw line (+ to the robot's left) and ``robot_base_position_y_m`` the
    robot's y, when not as instructed.
    """

    landing_distance_m: float | None
    robot_base_position_m: float | None = None
    lateral_offset_m: float | None = None
    robot_base_position_y_m: float | None = None


MEASURED = tuple(f.name for f in fields(Measurement))
"""The names of :class:`Measurement`'s fields, in their order."""


def measured(source: object) -> dict[str, Any]:
    """The :class:`Measurement` fields of ``source`` (a throw, a request body, a stored row),
    by name: what each layer passes on to the next."""
    return {name: getattr(source, name) for name in MEASURED}


@dataclass(frozen=True)
class Throw(Measurement):
    """One measured throw: its :class:`Measurement`, and its trajectory when one was sent."""

    joints: tuple[tuple[float, ...], ...] | None = None
    hand_poses: tuple[tuple[float, ...], ...] | None = None

    def fingerprint(self) -> str:
        """sha256 of the throw's content, to tell a retry from a different submission.

        Fields other than the landing distance, the robot's x and the trajectory count only when
        given, so that a throw without one has the fingerprint it had before that field
        existed (a stored key's retry still matches)."""
        content = {
            name: value
            for name, value in asdict(self).items()
            if value is not None or name in _ALWAYS_FINGERPRINTED
        }
        text = json.dumps(content, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


_ALWAYS_FINGERPRINTED = frozenset(
    {"landing_distance_m", "robot_base_position_m", "joints", "hand_poses"}
)
_SECOND_FEATURE_FIELDS = ("lateral_offset_m", "robot_base_position_y_m")


def _check_trajectory(field: str, rows: Sequence[Sequence[float]] | None) -> None:
    if rows is None:
        return
    if len(rows) != TRAJECTORY_SHAPE[0] or any(len(r) != TRAJECTORY_SHAPE[1] for r in rows):
        raise InvalidInputError(field, "a trajectory has 30 rows of 6 numbers")
    if not all(math.isfinite(v) for row in rows for v in row):
        raise InvalidInputError(field, "trajectory values must be finite numbers")


def check_throw(protocol: Protocol, throw: Throw) -> None:
    """Raise :class:`InvalidInputError` unless the throw is plausible under ``protocol``."""
    distance = throw.landing_distance_m
    if distance is not None and not (
        math.isfinite(distance) and 0.0 <= distance <= protocol.feature.plausible_max
    ):
        raise InvalidInputError(
            "landing_distance_m",
            f"a landing distance lies in [0, {protocol.feature.plausible_max:g}] m",
        )
    base = throw.robot_base_position_m
    geometry = protocol.geometry
    if base is not None and not (
        math.isfinite(base) and geometry.travel_min <= base <= geometry.travel_max
    ):
        raise InvalidInputError(
            "robot_base_position_m",
            f"the robot travels within [{geometry.travel_min:g}, {geometry.travel_max:g}] m",
        )
    _check_trajectory("joints", throw.joints)
    _check_trajectory("hand_poses", throw.hand_poses)
    _check_lateral(protocol, throw)


def _check_lateral(protocol: Protocol, throw: Throw) -> None:
    """The two-feature fields: given exactly when the protocol bins the lateral offset."""
    lateral, base_y = throw.lateral_offset_m, throw.robot_base_position_y_m
    limits = protocol.geometry.y_limits()
    if protocol.lateral is None or limits is None:
        for name, value in zip(_SECOND_FEATURE_FIELDS, (lateral, base_y), strict=True):
            if value is not None:
                raise InvalidInputError(name, "this protocol bins the landing distance only")
        return
    plausible = protocol.lateral.plausible_max
    if throw.landing_distance_m is not None and lateral is None:
        raise InvalidInputError(
            "lateral_offset_m", "this protocol bins the lateral offset too: give both"
        )
    if throw.landing_distance_m is None and lateral is not None:
        raise InvalidInputError("lateral_offset_m", "a ball not measured has no lateral offset")
    if lateral is not None and not (math.isfinite(lateral) and abs(lateral) <= plausible):
        raise InvalidInputError(
            "lateral_offset_m", f"a lateral offset lies in [-{plausible:g}, {plausible:g}] m"
        )
    if base_y is not None and not (math.isfinite(base_y) and limits[0] <= base_y <= limits[1]):
        raise InvalidInputError(
            "robot_base_position_y_m",
            f"the robot travels sideways within [{limits[0]:g}, {limits[1]:g}] m",
        )


def classify(
    protocol: Protocol, distance: float | None, lateral: float | None = None
) -> tuple[bool, int | None]:
    """Whether a throw lands inside the valid area, and its interval if so (over two
    features: inside both valid ranges, and its cell)."""
    if distance is None:
        return False, None
    cells = protocol.grid_binning()
    if cells is None:
        interval = protocol.binning().interval_of(distance)
    else:
        interval = None if lateral is None else cells.interval_of(distance, lateral)
    return interval is not None, interval
