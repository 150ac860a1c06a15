"""A whole participant of the paper's protocol over the API, then what the exports hold."""

from __future__ import annotations

import csv
import hashlib
import io
import json
import zipfile

from demoshape.client import ApiClient
from support.walk import submit, walk

CENTRES = [0.4, 0.6, 0.8, 1.0, 1.2, 1.4]


def test_a_whole_participant_and_the_exports(api: ApiClient, study_id: int) -> None:
    enrolled = api.raw.enrol(study_id)
    assert enrolled.status_code == 201, enrolled.text
    participant = enrolled.json()
    pid = participant["id"]
    assert sorted(participant["condition_order"]) == ["active", "natural"]
    assert sorted(participant["task_order"]) == ["backward", "forward"]
    assert "/questionnaire/" in participant["questionnaire_url"]
    assert sorted(participant["questionnaire_order"]) == [
        "arm_average_velocity",
        "hand_final_position",
        "landing_distance_diversity",
    ]

    first = api.session(pid)
    assert first["state"] == "familiarisation"
    assert first["next"]["base_position_m"] == 0.0
    assert [s["kind"] for s in first["steps"]] == [
        "familiarisation",
        "block",
        "familiarisation",
        "block",
        "questionnaire",
        "block",
        "block",
    ]

    throws = walk(api, pid, seed=7)
    final = api.session(pid)
    assert final["state"] == "done"
    assert all(step["complete"] for step in final["steps"])

    study = api.study(study_id)
    assert study["frozen"] is True
    planner_checksum = study["protocol"]["planner"]["checksum"]

    data = api.export(study_id, "json")
    (record,) = data["participants"]
    assert record["state"] == "done"
    assert len(record["demonstrations"]) == throws
    assert set(record["e_dev"]) == {"natural", "active"}
    assert set(record["questionnaire"]["answers"]) == set(participant["questionnaire_order"])
    for demo in record["demonstrations"]:
        if demo["phase"] != "block":
            continue
        decision = demo["decision"]
        if demo["condition"] == "active":
            assert decision["planner_name"] == "exact"
            assert decision["planner_checksum"] == planner_checksum
            direction = 1 if demo["task"] == "forward" else -1
            centre = CENTRES[decision["target_interval"]]
            assert abs(demo["robot_base_position_m"] - direction * (0.9 - centre)) < 1e-9
            assert abs(decision["robot_to_target_m"] - centre) < 1e-9
        else:
            assert decision["planner_name"] == "natural"
            assert decision["target_interval"] is None
            assert demo["robot_base_position_m"] == 0.0

    rows = list(csv.DictReader(io.StringIO(api.export(study_id, "csv"))))
    assert len(rows) == throws
    assert {r["participant_code"] for r in rows} == {participant["code"]}

    response = api.raw.export(study_id, "paper")
    assert response.headers["content-type"] == "application/zip"
    archive = zipfile.ZipFile(io.BytesIO(response.content))
    manifest = json.loads(archive.read("manifest.json"))
    assert manifest["protocol_checksum"] == study["protocol_checksum"]
    for path, digest in manifest["files"].items():
        assert hashlib.sha256(archive.read(path)).hexdigest() == digest
    for task in ("forward", "backward"):
        for condition in ("natural", "active"):
            lines = archive.read(f"{task}/{condition}/landing_dists_sub_1.csv").decode().split()
            expected = [
                d["landing_distance_m"]
                for d in record["demonstrations"]
                if d["phase"] == "block"
                and d["task"] == task
                and d["condition"] == condition
                and d["valid"]
            ]
            assert [float(x) for x in lines] == expected
            assert len(lines) == 12


def test_an_invalid_throw_is_stored_but_does_not_count(api: ApiClient, study_id: int) -> None:
    pid = api.enrol(study_id)["id"]
    api.end_familiarisation(pid, "practised")
    outside = submit(api, pid, 1.7, "a")
    assert outside["demonstration"]["valid"] is False
    assert outside["next"]["demonstration_number"] == 1
    missed = submit(api, pid, None, "b")
    assert missed["demonstration"]["valid"] is False
    inside = submit(api, pid, 0.95, "c")
    assert inside["demonstration"]["valid"] is True
    assert inside["demonstration"]["interval"] == 3
    assert inside["next"]["demonstration_number"] == 2


def test_trajectories_reach_the_paper_layout(api: ApiClient, study_id: int) -> None:
    participant = api.enrol(
        study_id,
        condition_order=["natural", "active"],
        task_order=["forward", "backward"],
        override_reason="trajectory export test",
    )
    pid = participant["id"]
    api.end_familiarisation(pid)
    joints = [[0.1 * j + 0.01 * t for j in range(6)] for t in range(30)]
    hands = [[0.2, -0.1, 0.5 + 0.001 * t, 0.0, 0.1, 0.2] for t in range(30)]
    for k in range(12):
        response = api.raw.submit_demonstration(
            pid,
            {
                "landing_distance_m": 0.4 + 0.1 * k,
                "trajectory": {"joints": joints, "hand_poses": hands},
            },
        )
        assert response.status_code == 201, response.text
        assert response.json()["demonstration"]["has_trajectory"] is True
    short = api.raw.submit_demonstration(
        pid,
        {
            "landing_distance_m": 0.5,
            "trajectory": {"joints": joints[:29], "hand_poses": hands},
        },
    )
    assert short.status_code == 422
    archive = zipfile.ZipFile(io.BytesIO(api.export(study_id, "paper")))
    ordinal = participant["ordinal"]
    lines = archive.read(f"forward/natural/robot_trajs_sub_{ordinal}.csv").decode().splitlines()
    assert len(lines) == 12 * 31
    assert lines[0] == "inf inf inf inf inf inf"
    assert [float(v) for v in lines[1].split()] == joints[0]
    hand_lines = archive.read(f"forward/natural/robot_hand_trajs_sub_{ordinal}.csv").decode()
    assert [float(v) for v in hand_lines.splitlines()[30].split()] == hands[29]
    assert "forward/active/landing_dists_sub_1.csv" not in archive.namelist()
