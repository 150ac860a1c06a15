"""The 3D page's scene, headless: robot from the URDF, areas, live updates from the database."""

from __future__ import annotations

from pathlib import Path

import httpx
import numpy as np
import pytest
import yourdfpy
from fastapi.testclient import TestClient
from pydantic import ValidationError

from demoshape.core.trajectory import ARM_JOINTS
from demoshape.services import demonstrations, sessions
from demoshape.services.context import ServiceContext
from demoshape.settings import Settings
from demoshape.sim.teacher import SimulatedTeacher
from demoshape.sim.throw_simulator import BallisticSimulator
from demoshape.sim.urdf import urdf_path
from demoshape.study.records import Throw
from demoshape.viz.gate import SECRET_HEADER
from demoshape.viz.live import VizHandle
from demoshape.viz.motion import REST_ARM, parabola, throw_motion
from demoshape.viz.scene import histogram_series
from demoshape.viz.state import LatestThrow
from demoshape.web.app import create_app
from support.api import settings_for
from viz.steps import enrol_active_first, practise, record_aimed, simulated, wait_for


def test_port_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    assert Settings().viz_port == 8081
    monkeypatch.setenv("DEMOSHAPE_VIZ_PORT", "9001")
    assert Settings().viz_port == 9001
    for bad in ("eighty", "70000"):
        monkeypatch.setenv("DEMOSHAPE_VIZ_PORT", bad)
        with pytest.raises(ValidationError, match="viz_port"):
            Settings()


def test_the_server_starts_the_page_unless_its_port_is_0(tmp_path: Path) -> None:
    off = settings_for(tmp_path / "off")
    with TestClient(create_app(off)) as client:
        assert client.app.state.viz is None  # type: ignore[attr-defined]
    on = settings_for(tmp_path / "on").model_copy(update={"viz_port": 1})
    with TestClient(create_app(on)) as client:
        viz = client.app.state.viz  # type: ignore[attr-defined]
        assert viz is not None
        # Its process answers only with this start's secret, on a loopback port.
        assert viz.url.startswith("http://127.0.0.1:")
        assert httpx.get(viz.url, timeout=10).status_code == 403
        page = httpx.get(viz.url, headers={SECRET_HEADER: viz.secret}, timeout=10)
        assert page.status_code == 200


def test_scene_holds_the_robot_and_the_areas(viz: VizHandle) -> None:
    assert viz.port > 0
    assert set(ARM_JOINTS) <= set(viz.scene.robot.get_actuated_joint_names())
    urdf = yourdfpy.URDF.load(str(urdf_path()), load_meshes=False, build_scene_graph=False)
    drawn = [h.name for h in viz.scene.robot._meshes]
    # Every link of the primitive URDF with a shape is drawn under /robot, in its frame.
    for link in (name for name, link in urdf.link_map.items() if link.visuals):
        assert any(f"/{link}/geometry_" in name for name in drawn), link
    scene = viz.server.scene
    for name in (*drawn, "/robot", "/floor", "/target_area", "/ball", "/flight", "/landing"):
        assert scene.get_handle_by_name(name) is not None, name


def test_a_demonstration_shows_within_a_second(viz: VizHandle, context: ServiceContext) -> None:
    pid = enrol_active_first(context)
    wait_for(lambda: viz.state is not None and viz.state.participant_id == pid, 3.0)
    practise(context, pid)
    with SimulatedTeacher(3) as teacher:
        recorded = record_aimed(context, pid, teacher)
    demo = recorded.demonstration
    elapsed = wait_for(
        lambda: (
            viz.state is not None
            and viz.state.latest is not None
            and viz.state.latest.id == demo.id
        ),
        1.0,
    )
    assert elapsed < 1.0
    state = viz.state
    assert state is not None and state.condition == "active"
    landing = viz.scene.landing
    assert landing.visible
    expected = demo.robot_base_position_m + float(demo.landing_distance_m or 0.0)
    assert landing.position[0] == pytest.approx(expected)
    _, counts, _ = (np.asarray(a) for a in viz.scene.histogram.data)
    assert counts.sum() == 2 * sum(state.counts) == (2 if demo.valid else 0)
    assert viz.scene.flight.visible
    assert state.latest is not None and state.latest.joints is not None


def test_the_robot_drives_to_the_next_position(viz: VizHandle, context: ServiceContext) -> None:
    pid = enrol_active_first(context)
    wait_for(lambda: viz.state is not None and viz.state.participant_id == pid, 3.0)
    practise(context, pid)
    with SimulatedTeacher(5) as teacher:
        # The planner asks for intervals away from the natural position's centre.
        for _ in range(3):
            recorded = record_aimed(context, pid, teacher)
            if abs(recorded.snapshot.instruction.base_position_m or 0.0) > 0.05:
                break
    commanded = recorded.snapshot.instruction.base_position_m
    assert commanded is not None and abs(commanded) > 0.05
    wait_for(lambda: viz.state is not None and viz.state.commanded_base_m == commanded, 10.0)
    seen: set[float] = set()

    def arrived() -> bool:
        seen.add(round(viz.scene.displayed_base_m, 3))
        return abs(viz.scene.displayed_base_m - commanded) < 1e-6 and not viz.scene.animating

    wait_for(arrived, 20.0)
    # It drove there: positions in between were drawn, not a jump.
    between = [x for x in seen if min(0, commanded) < x < max(0, commanded)]
    assert len(between) >= 3
    # viser leaves a node where it is when the new position is np.allclose to the old one, so
    # the last frame of the drive may stand within that tolerance of the end.
    close = {"rel": 1e-5, "abs": 1e-8}
    assert viz.scene.robot_frame.position[0] == pytest.approx(commanded, **close)
    assert viz.scene.valid_area.position[0] == pytest.approx(commanded, **close)


def test_selecting_another_participant(viz: VizHandle, context: ServiceContext) -> None:
    first = enrol_active_first(context)
    practise(context, first)
    second = enrol_active_first(context, ("backward", "forward"))
    wait_for(lambda: viz.state is not None and viz.state.participant_id == second, 10.0)
    # The second participant practises the backward task: the robot turns to face -x.
    wait_for(lambda: viz.scene.displayed_direction == -1 and not viz.scene.animating, 10.0)
    assert viz.scene.robot_frame.wxyz[3] == pytest.approx(1.0)
    viz.select(first)
    wait_for(lambda: viz.state is not None and viz.state.participant_id == first, 10.0)
    assert viz.state is not None and viz.state.latest is not None
    assert viz.scene.participant_dropdown.value.startswith(viz.state.code)
    study_id = sessions.session(context, first).participant.study_id
    assert viz.scene.study_dropdown.value.startswith(f"{study_id} · ")
    # New throws of the followed participant still arrive; the other's do not take over.
    demonstrations.record(context, second, Throw(landing_distance_m=0.8))
    demonstrations.record(context, first, Throw(landing_distance_m=0.7))
    wait_for(
        lambda: (
            viz.state is not None
            and viz.state.latest is not None
            and viz.state.latest.landing_distance_m == 0.7
        ),
        10.0,
    )
    assert viz.state is not None and viz.state.participant_id == first


def test_backward_throws_fly_against_x() -> None:
    with SimulatedTeacher(2) as teacher, BallisticSimulator() as simulator:
        throw = simulated(teacher, None)
        latest = LatestThrow(1, "backward", -1, 0.2, throw.landing_distance_m, True, throw.joints)
        motion = throw_motion(latest, -0.3, 1, simulator)
    end = motion.flight_positions[-1]
    assert end[0] == pytest.approx(0.2 - float(throw.landing_distance_m or 0.0), abs=0.01)
    assert np.all(np.diff(motion.flight_positions[:, 0]) <= 1e-9)
    assert motion.pose_at(0.0).yaw == pytest.approx(np.pi)
    final = motion.pose_at(motion.duration_s + 1.0)
    assert final.base_x == pytest.approx(-0.3)
    assert final.yaw == pytest.approx(0.0)
    np.testing.assert_allclose(final.arm, REST_ARM)
    assert motion.pose_at(0.0).ball is None


def test_parabola_lands_at_the_measured_distance() -> None:
    times, points = parabola(1.1, (0.05, -0.17, 0.59))
    np.testing.assert_allclose(points[0], (0.05, -0.17, 0.59))
    assert points[-1, 0] == pytest.approx(1.1)
    assert points[:, 2].max() > points[0, 2]
    assert np.all(np.diff(times) > 0)


def test_histogram_outline() -> None:
    x, counts, target = histogram_series((1, 0, 3), (2, 2, 2), 0.3, 0.2)
    np.testing.assert_allclose(x, [0.3, 0.3, 0.5, 0.5, 0.7, 0.7, 0.9, 0.9])
    np.testing.assert_allclose(counts, [0, 1, 1, 0, 0, 3, 3, 0])
    np.testing.assert_allclose(target, [0, 2, 2, 2, 2, 2, 2, 0])


def test_the_page_cannot_be_shared(viz: VizHandle) -> None:
    """Neither the share button (hidden) nor a ShareUrlRequest can open viser's tunnel."""
    assert viz.server.request_share_url() is None
    assert viz.server._share_tunnel is None
