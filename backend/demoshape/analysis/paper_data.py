"""The layout of the paper's published demonstrations (§IV-B; ``shared/README.md``).

``<root>/<condition>/`` holds, per participant K, three files with the same demonstrations in
the same order: ``landing_dists_sub_K.csv`` (one landing distance in metres per line),
``robot_trajs_sub_K.csv`` (per demonstration a separator line of six ``inf`` followed by 30
lines of the six right-arm joint values) and ``robot_hand_trajs_sub_K.csv`` (same layout, the
right hand's pose x, y, z, and three angles in the robot base frame). ``<condition>/pilot/``
holds pilot participants in the same layout; their numbers may repeat the main ones.

The design and its trade-offs: ``docs/design/analysis-paper_data.md``.
"""

from __future__ import annotations

import re
import shutil
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from demoshape.core.trajectory import TRAJECTORY_JOINTS, TRAJECTORY_SHAPE

STEPS, COLUMNS = TRAJECTORY_SHAPE
JOINT_NAMES = TRAJECTORY_JOINTS
HAND_NAMES = ("x", "y", "z", "roll", "pitch", "yaw")
PILOT_DIR = "pilot"

_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")
_SEPARATOR = ("inf",) * COLUMNS
_FILES = {
    "landing": "landing_dists_sub_{}.csv",
    "joints": "robot_trajs_sub_{}.csv",
    "hand": "robot_hand_trajs_sub_{}.csv",
}
GRID_FILES = {
    "lateral": "lateral_offsets_sub_{}.csv",
    "robot_y": "robot_base_y_sub_{}.csv",
    "cells": "target_cells_sub_{}.csv",
}
"""The files of a block's second feature (see the module text), by kind."""
_NAME = re.compile(r"(landing_dists|robot_trajs|robot_hand_trajs)_sub_(\d+)\.csv")


class Condition(StrEnum):
    """The two ways of collecting demonstrations (§IV-B.2)."""

    NATURAL = "natural"
    ACTIVE = "active"


class PaperDataError(ValueError):
    """A file in the paper's layout is missing or malformed; the message names file and line."""

    def __init__(self, path: Path, message: str, line: int | None = None) -> None:
        where = f"{path}:{line}" if line is not None else str(path)
        super().__init__(f"{where}: {message}")
        self.path = path
        self.line = line


@dataclass(frozen=True, eq=False)
class Demonstration:
    """One throw: landing distance (m), joint trajectory (30 x 6), hand trajectory (30 x 6)."""

    landing_distance: float
    joints: NDArray[np.float64]
    hand: NDArray[np.float64]

    def __post_init__(self) -> None:
        if not np.isfinite(self.landing_distance):
            raise ValueError("the landing distance must be a finite number")
        for name in ("joints", "hand"):
            array = np.array(getattr(self, name), dtype=np.float64)
            if array.shape != (STEPS, COLUMNS):
                raise ValueError(f"{name} must be {STEPS} x {COLUMNS}, got {array.shape}")
            if not np.all(np.isfinite(array)):
                raise ValueError(f"{name} must hold finite numbers")
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        object.__setattr__(self, "landing_distance", float(self.landing_distance))


@dataclass(frozen=True)
class ParticipantData:
    """A participant's demonstrations under one condition, in the order they were given."""

    participant: int
    condition: Condition
    demonstrations: tuple[Demonstration, ...]
    pilot: bool = False

    def __post_init__(self) -> None:
        if self.participant < 0:
            raise ValueError("participant numbers are not negative")
        if not self.demonstrations:
            raise ValueError("a participant needs at least one demonstration")
        object.__setattr__(self, "condition", Condition(self.condition))

    @property
    def landing_distances(self) -> NDArray[np.float64]:
        """The landing distances in the order of the demonstrations."""
        return np.array([d.landing_distance for d in self.demonstrations], dtype=np.float64)


@dataclass(frozen=True)
class PaperDataset:
    """Every participant of every condition read from (or to be written to) one task folder."""

    participants: tuple[ParticipantData, ...]

    def __post_init__(self) -> None:
        keys = [(p.pilot, p.condition, p.participant) for p in self.participants]
        if len(set(keys)) != len(keys):
            raise ValueError("a participant appears twice under the same condition")

    def condition(
        self, condition: Condition | str, *, pilot: bool = False
    ) -> list[ParticipantData]:
        """The participants of one condition (main study or pilots), by participant number."""
        wanted = Condition(condition)
        chosen = [p for p in self.participants if p.condition is wanted and p.pilot == pilot]
        return sorted(chosen, key=lambda p: p.participant)


def _lines(path: Path) -> list[str]:
    if not path.is_file():
        raise PaperDataError(path, "missing file")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise PaperDataError(path, f"cannot read: {exc}") from exc
    lines = text.splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise PaperDataError(path, "empty file")
    return lines


def _numbers(path: Path, number: int, line: str, expected: int) -> list[float]:
    tokens = line.split()
    if len(tokens) != expected:
        raise PaperDataError(path, f"expected {expected} columns, got {len(tokens)}", number)
    for token in tokens:
        if not _NUMBER.fullmatch(token):
            raise PaperDataError(path, f"not a finite number: {token!r}", number)
    return [float(t) for t in tokens]


def read_landing_distances(path: Path) -> list[float]:
    """One finite landing distance (m) per line."""
    lines = _lines(path)
    return [_numbers(path, i, line, 1)[0] for i, line in enumerate(lines, start=1)]


def read_trajectories(path: Path) -> list[NDArray[np.float64]]:
    """Per demonstration a separator line of six ``inf`` and 30 lines of six finite numbers."""
    lines = _lines(path)
    block = STEPS + 1
    trajectories: list[NDArray[np.float64]] = []
    for start in range(0, len(lines), block):
        if tuple(t.lower() for t in lines[start].split()) != _SEPARATOR:
            raise PaperDataError(
                path, "expected the separator line 'inf inf inf inf inf inf'", start + 1
            )
        rows = lines[start + 1 : start + block]
        for offset, line in enumerate(rows, start=start + 2):
            if tuple(t.lower() for t in line.split()) == _SEPARATOR:
                raise PaperDataError(
                    path, f"demonstration has {offset - start - 2} rows, expected {STEPS}", offset
                )
        if len(rows) != STEPS:
            raise PaperDataError(
                path, f"demonstration has {len(rows)} rows, expected {STEPS}", start + 1
            )
        values = [
            _numbers(path, number, line, COLUMNS)
            for number, line in enumerate(rows, start=start + 2)
        ]
        trajectories.append(np.array(values, dtype=np.float64))
    return trajectories


def _participant_numbers(folder: Path) -> list[int]:
    numbers = {
        int(match.group(2))
        for entry in folder.iterdir()
        if entry.is_file() and (match := _NAME.fullmatch(entry.name))
    }
    return sorted(numbers)


def read_participant(
    folder: Path, participant: int, condition: Condition, *, pilot: bool = False
) -> ParticipantData:
    """The three files of participant K in ``folder``, checked against each other."""
    paths = {kind: folder / pattern.format(participant) for kind, pattern in _FILES.items()}
    landing = read_landing_distances(paths["landing"])
    joints = read_trajectories(paths["joints"])
    hand = read_trajectories(paths["hand"])
    for kind, trajectories in (("joints", joints), ("hand", hand)):
        if len(trajectories) != len(landing):
            raise PaperDataError(
                paths[kind],
                f"{len(trajectories)} demonstrations, but {paths['landing'].name} "
                f"has {len(landing)} landing distances",
            )
    demonstrations = tuple(
        Demonstration(d, j, h) for d, j, h in zip(landing, joints, hand, strict=True)
    )
    return ParticipantData(participant, condition, demonstrations, pilot)


def _read_folder(folder: Path, condition: Condition, pilot: bool) -> list[ParticipantData]:
    numbers = _participant_numbers(folder)
    if not numbers and not pilot:
        raise PaperDataError(folder, "no participant files (landing_dists_sub_K.csv ...)")
    return [read_participant(folder, k, condition, pilot=pilot) for k in numbers]


def read_paper_data(root: Path, *, include_pilot: bool = False) -> PaperDataset:
    """Read ``<root>/natural`` and ``<root>/active`` (whichever exist, at least one).

    Pilot participants (``<condition>/pilot/``) are read only with ``include_pilot``.
    """
    root = Path(root)
    if not root.is_dir():
        raise PaperDataError(root, "not a directory")
    participants: list[ParticipantData] = []
    folders = [(c, root / c.value) for c in Condition if (root / c.value).is_dir()]
    if not folders:
        raise PaperDataError(root, "neither a 'natural' nor an 'active' folder")
    for condition, folder in folders:
        participants += _read_folder(folder, condition, pilot=False)
        if include_pilot and (folder / PILOT_DIR).is_dir():
            participants += _read_folder(folder / PILOT_DIR, condition, pilot=True)
    return PaperDataset(tuple(participants))


def _number(value: float) -> str:
    # 19 significant digits: read back, the same float64.
    return f"{value:.18e}"


def _trajectory_file(trajectories: Sequence[Sequence[Sequence[float]]]) -> str:
    separator = " ".join(_SEPARATOR) + "\n"
    return "".join(
        separator + "".join(" ".join(_number(v) for v in row) + "\n" for row in rows)
        for rows in trajectories
    )


def block_files(
    participant: int,
    landing_distances: Sequence[float],
    joints: Sequence[Sequence[Sequence[float]]] | None = None,
    hand: Sequence[Sequence[Sequence[float]]] | None = None,
) -> dict[str, str]:
    """One participant's block in the paper's layout: file name (in its condition's folder)
    to text. The trajectory files are written only when both trajectories are given."""
    names = {kind: pattern.format(participant) for kind, pattern in _FILES.items()}
    files = {names["landing"]: "".join(_number(d) + "\n" for d in landing_distances)}
    if joints is not None and hand is not None:
        files[names["joints"]] = _trajectory_file(joints)
        files[names["hand"]] = _trajectory_file(hand)
    return files


def grid_block_files(
    participant: int,
    lateral_offsets: Sequence[float],
    robot_y: Sequence[float],
    target_cells: Sequence[tuple[int, int]] | None = None,
) -> dict[str, str]:
    """A block's second feature beside :func:`block_files`: file name to text, one line per
    demonstration in the same order; the cells' file only when ``target_cells`` is given."""
    names = {kind: pattern.format(participant) for kind, pattern in GRID_FILES.items()}
    files = {
        names["lateral"]: "".join(_number(v) + "\n" for v in lateral_offsets),
        names["robot_y"]: "".join(_number(v) + "\n" for v in robot_y),
    }
    if target_cells is not None:
        files[names["cells"]] = "".join(f"{i} {j}\n" for i, j in target_cells)
    return files


def _write_participant(folder: Path, data: ParticipantData) -> None:
    demonstrations = data.demonstrations
    files = block_files(
        data.participant,
        [d.landing_distance for d in demonstrations],
        [d.joints.tolist() for d in demonstrations],
        [d.hand.tolist() for d in demonstrations],
    )
    for name, text in files.items():
        (folder / name).write_text(text, encoding="utf-8")


def write_paper_data(dataset: PaperDataset | Iterable[ParticipantData], root: Path) -> None:
    """Write participants in the paper's layout to ``root``, which must not exist or be empty.

    The files are written to a temporary sibling folder that is renamed to ``root`` at the end,
    so ``root`` either holds the whole dataset or is left as it was. Numbers keep 19 significant
    digits, so reading the files back gives the same float64 values.
    """
    root = Path(root)
    if not isinstance(dataset, PaperDataset):
        dataset = PaperDataset(tuple(dataset))
    if root.exists() and (not root.is_dir() or any(root.iterdir())):
        raise FileExistsError(f"{root} exists and is not an empty directory")
    root.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{root.name}-", dir=root.parent))
    try:
        for data in dataset.participants:
            folder = staging / data.condition.value
            if data.pilot:
                folder = folder / PILOT_DIR
            folder.mkdir(parents=True, exist_ok=True)
            _write_participant(folder, data)
        if root.exists():
            root.rmdir()
        staging.rename(root)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
