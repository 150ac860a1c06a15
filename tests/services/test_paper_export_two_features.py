"""The paper-format zip: over one feature its files are byte for byte what they were before the
second feature existed; over two each block adds its lateral offsets, the robot's y and the
cells asked for, one line per demonstration in the landing distances' order."""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
from datetime import UTC, datetime

from demoshape.services.exports import StudyRecords, to_paper_zip
from demoshape.store.models import Demonstration, Participant
from demoshape.study.protocol import Protocol, paper_ballthrow
from demoshape.study.session import State
from support.two_features import small_grid_protocol

# The sha256 of the one-feature zip's members (name, then bytes, in name order), as the
# export wrote them before the second feature existed (commit 7ee1c08).
ONE_FEATURE_MEMBERS_SHA256 = "bed36b5468a2190b2cfb95a82c45e7ef431ceda55bdf44324f73daaa5ac863e4"

WHEN = datetime(2026, 12, 1, 10, 0, tzinfo=UTC)


def _demonstration(k: int, task: str, condition: str, trajectory: bool) -> Demonstration:
    joints = [[0.1 * j + 0.01 * t + 0.001 * k for j in range(6)] for t in range(30)]
    hands = [[0.2, -0.1, 0.5 + 0.001 * t, 0.0, 0.1, 0.2 + 0.01 * k] for t in range(30)]
    return Demonstration(
        participant_id=1,
        phase="block",
        task=task,
        condition=condition,
        valid=True,
        voided_at=None,
        landing_distance_m=0.31 + 0.097 * k,
        interval=None,
        joints=joints if trajectory else None,
        hand_poses=hands if trajectory else None,
        lateral_offset_m=None,
        robot_base_position_y_m=None,
        target_cell=None,
    )


def _records(protocol: Protocol, demonstrations: list[Demonstration]) -> StudyRecords:
    participant = Participant(
        id=1,
        ordinal=1,
        code="P-0001",
        condition_order=["natural", "active"],
        task_order=["forward", "backward"],
    )
    return StudyRecords(
        study_id=7,
        name="paper export",
        created_at=WHEN.isoformat(),
        protocol_version=1,
        protocol_checksum=protocol.checksum(),
        protocol=protocol,
        participants=(participant,),
        states={1: State.BLOCK},
        demonstrations={1: demonstrations},
        events={1: []},
        answers={},
        refused={1: []},
        briefings={1: []},
        exclusions={1: []},
        demographics={},
    )


def _members(archive: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(archive)) as opened:
        return {name: opened.read(name) for name in opened.namelist()}


def one_feature_members() -> dict[str, bytes]:
    """The zip's members of a one-feature participant: a block with trajectories, one without."""
    protocol = paper_ballthrow()
    n = protocol.demonstrations_per_block
    demos = [_demonstration(k, "forward", "natural", True) for k in range(n)]
    demos += [_demonstration(k, "forward", "active", False) for k in range(n)]
    return _members(to_paper_zip(_records(protocol, demos)))


def members_sha256(members: dict[str, bytes]) -> str:
    """One digest of the members' names and bytes, in name order."""
    digest = hashlib.sha256()
    for name in sorted(members):
        digest.update(name.encode() + b"\0" + members[name] + b"\0")
    return digest.hexdigest()


def test_a_one_feature_zip_is_byte_for_byte_as_before() -> None:
    members = one_feature_members()
    assert sorted(members) == [
        "forward/active/landing_dists_sub_1.csv",
        "forward/natural/landing_dists_sub_1.csv",
        "forward/natural/robot_hand_trajs_sub_1.csv",
        "forward/natural/robot_trajs_sub_1.csv",
        "manifest.json",
    ]
    assert "second_feature" not in json.loads(members["manifest.json"])
    assert members_sha256(members) == ONE_FEATURE_MEMBERS_SHA256


def test_a_two_feature_block_carries_its_lateral_offsets_robot_y_and_cells() -> None:
    protocol = small_grid_protocol()
    cells = [(0, 1), (1, 0), (1, 1), (0, 0)]
    active = []
    for k, (i, j) in enumerate(cells):
        demo = _demonstration(k, "forward", "active", False)
        demo.lateral_offset_m = -0.1 + 0.2 * j + 0.01 * k
        demo.robot_base_position_y_m = 0.1 - 0.2 * j
        demo.target_cell = [i, j]
        active.append(demo)
    natural = []
    for k in range(4):
        demo = _demonstration(k, "forward", "natural", False)
        demo.lateral_offset_m, demo.robot_base_position_y_m = -0.05 * k, 0.0
        natural.append(demo)
    members = _members(to_paper_zip(_records(protocol, natural + active)))
    folder = "forward/active/"
    lateral = members[folder + "lateral_offsets_sub_1.csv"].decode().splitlines()
    assert [float(v) for v in lateral] == [d.lateral_offset_m for d in active]
    robot_y = members[folder + "robot_base_y_sub_1.csv"].decode().splitlines()
    assert [float(v) for v in robot_y] == [d.robot_base_position_y_m for d in active]
    assert members[folder + "target_cells_sub_1.csv"] == b"0 1\n1 0\n1 1\n0 0\n"
    landing = members[folder + "landing_dists_sub_1.csv"].decode().splitlines()
    assert [float(v) for v in landing] == [d.landing_distance_m for d in active]
    # Natural collection asks for no cell: its block has no cells' file.
    assert "forward/natural/lateral_offsets_sub_1.csv" in members
    assert "forward/natural/target_cells_sub_1.csv" not in members
    manifest = json.loads(members["manifest.json"])
    assert manifest["second_feature"]["lateral"] == "lateral_offsets_sub_{}.csv"
    for path, digest in manifest["files"].items():
        assert hashlib.sha256(members[path]).hexdigest() == digest
