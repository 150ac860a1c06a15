"""import-paper-data, analyze, train-bc and evaluate-bc on DATABASE_URL (§IV-B, §V-B)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from support.cli_runner import run
from support.shared_data import PAPER_DATA, needs_shared
from support.synthetic_study import synthetic


@pytest.fixture(autouse=True)
def environment(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("DATABASE_URL", f"sqlite:///{tmp_path / 'study.db'}")
    monkeypatch.setenv("DEMOSHAPE_DATA_DIR", str(tmp_path / "data"))
    return tmp_path


def test_the_bc_pipeline_on_a_small_synthetic_study(tmp_path: Path) -> None:
    code, out, err = run("import-paper-data", str(synthetic(tmp_path / "paper")), "--json")
    assert code == 0, err
    assert json.loads(out)["demonstrations"] == 72
    study = json.loads(out)["study_name"]

    code, out, err = run("train-bc", "--study", study, "--epochs", "3", "--seed", "1", "--json")
    assert code == 0, err
    manifest = json.loads(out)
    folder = Path(manifest["folder"])
    assert folder == tmp_path / "data" / "bc" / "study-1"
    assert {(m["condition"], m["transitions"]) for m in manifest["models"]} == {
        ("natural", 3 * 12 * 30),
        ("active", 3 * 12 * 30),
    }
    assert all(m["final_loss"] < m["first_loss"] for m in manifest["models"])

    code, out, err = run("evaluate-bc", "--study", study, "--models", str(folder), "--json")
    assert code == 0, err
    overall, unseen = json.loads(out)["tasks"]["forward"]
    assert (len(overall["targets"]), len(unseen["targets"])) == (18, 19)
    assert np.all(np.isfinite(overall["errors"]["natural"]))
    assert (folder / "evaluation.json").is_file()
    fidelity = json.loads(out)["replay_fidelity"]["forward"]
    assert fidelity["cross_validated"]["throws"] == 408
    assert 0.38 <= fidelity["cross_validated"]["correlation"] < 1
    code, out, _ = run("evaluate-bc", "--study", study, "--models", str(folder))
    assert "forward simulator replays the paper's 408 recorded throws with r = 0.46" in out

    code, out, err = run("analyze", "--study", study, "--json")
    assert code == 0, err
    bc = json.loads(out)["bc"]["forward"]
    assert bc["unseen"]["summaries"]["active"]["n"] == 19
    assert bc["overall"]["comparison"]["df"] == 17

    other = synthetic(tmp_path / "other")
    assert run("import-paper-data", str(other), "--study", "another")[0] == 0
    code, _, err = run("evaluate-bc", "--study", "another", "--models", str(folder))
    assert code == 2
    assert "made for another study" in err
    (folder / "forward-active.pt").write_bytes(b"damaged")
    code, _, err = run("evaluate-bc", "--study", study, "--models", str(folder))
    assert code == 2
    assert "forward-active.pt" in err
    assert len(err.strip().splitlines()) == 1


def test_argument_errors_are_one_line_with_exit_code_2(tmp_path: Path) -> None:
    root = synthetic(tmp_path / "paper")
    assert run("import-paper-data", str(root))[0] == 0
    cases = [
        (("import-paper-data", str(root)), "already exists"),
        (("import-paper-data", str(root), "--task", "up"), "--task must be"),
        (("analyze", "--study", "nope"), "no study named 'nope'"),
        (("train-bc", "--study", "paper-ballthrow-forward", "--epochs", "0"), "--epochs"),
        (("train-bc", "--study", "paper-ballthrow-forward", "--condition", "x"), "--condition"),
        (("analyze", "--study", "paper-ballthrow-forward", "--bc", str(tmp_path)), "missing"),
    ]
    for args, message in cases:
        code, _, err = run(*args)
        assert code == 2, args
        assert message in err
        assert len(err.strip().splitlines()) == 1
    occupied = tmp_path / "occupied"
    occupied.mkdir()
    (occupied / "keep.txt").write_text("x")
    code, _, err = run("analyze", "--study", "paper-ballthrow-forward", "--report", str(occupied))
    assert code == 2
    assert "not an empty directory" in err
    assert [p.name for p in occupied.iterdir()] == ["keep.txt"]


@needs_shared
def test_the_published_forward_data_reproduce_the_paper(tmp_path: Path) -> None:
    code, out, err = run("import-paper-data", str(PAPER_DATA), "--study", "paper", "--json")
    assert code == 0, err
    assert json.loads(out)["participants"] == 17

    code, out, err = run("analyze", "--study", "paper", "--json", "--report", str(tmp_path / "r"))
    assert code == 0, err
    result = json.loads(out)
    deviation = result["tasks"]["forward"]["deviation"]
    natural, active = deviation["summaries"]["natural"], deviation["summaries"]["active"]
    assert (round(natural["mean"], 3), round(natural["sd"], 3)) == (0.520, 0.116)
    assert (round(active["mean"], 3), round(active["sd"], 3)) == (0.186, 0.120)
    test = deviation["comparison"]
    assert (round(test["t"], 2), test["df"], round(test["cohens_d"], 2)) == (10.43, 16, 2.74)
    assert test["p"] < 0.001
    report = tmp_path / "r" / "forward"
    assert result["report"] == [str(report / "report.md")]
    assert "t(16) = 10.43, p < .001, Cohen's d = 2.74" in (report / "report.md").read_text()
    for figure in ("deviation.png", "landing_natural.png", "landing_active.png"):
        assert (report / figure).read_bytes().startswith(b"\x89PNG")

    code, out, _ = run("analyze", "--study", "paper")
    assert "paired t(16) = 10.43, p < .001, d = 2.74" in out


@needs_shared
def test_a_malformed_copy_is_reported_and_nothing_is_imported(tmp_path: Path) -> None:
    copy = tmp_path / "copy"
    shutil.copytree(PAPER_DATA / "forward", copy / "forward")
    broken = copy / "forward" / "active" / "robot_trajs_sub_9.csv"
    lines = broken.read_text().splitlines()
    lines[99] = "0.1 0.2 nan 0.4 0.5 0.6"
    broken.write_text("\n".join(lines) + "\n")
    code, _, err = run("import-paper-data", str(copy))
    assert code == 2
    assert f"{broken}:100: not a finite number: 'nan'" in err
    code, _, err = run("analyze", "--study", "paper-ballthrow-forward")
    assert code == 2
    assert "no study named" in err


def test_evaluate_bc_refuses_a_task_the_simulator_is_not_calibrated_for(tmp_path: Path) -> None:
    code, out, err = run("import-paper-data", str(synthetic(tmp_path / "paper")), "--json")
    assert code == 0, err
    study = json.loads(out)["study_name"]
    code, out, err = run("train-bc", "--study", study, "--epochs", "1", "--json")
    assert code == 0, err
    folder = Path(json.loads(out)["folder"])
    manifest = json.loads((folder / "models.json").read_text())
    manifest["models"][0]["task"] = "sideways"
    (folder / "models.json").write_text(json.dumps(manifest))
    code, _, err = run("evaluate-bc", "--study", study, "--models", str(folder))
    assert code == 2
    assert err.strip() == (
        "error: the simulator is not calibrated for task 'sideways' (only forward, backward)"
    )
    assert not (folder / "evaluation.json").exists()
