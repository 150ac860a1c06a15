"""The viser scene: floor and landing areas, Pepper from its URDF, the ball, the histogram.

World frame: the robot's natural position at the origin, x forward, z up; over two features
the robot stands where the instruction puts it in y too. The valid landing area moves with the
robot (landing distances are measured from where it stands), striped by
interval and labelled with each interval's range in metres, the interval asked for
highlighted and labelled; the target landing area is fixed on the floor and labelled. A
legend in the panel says what each colour means. An animator thread plays each new throw
(:mod:`demoshape.viz.motion`) at about 30 fps and sleeps when nothing moves.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import viser
import viser.uplot
from numpy.typing import NDArray
from viser.extras import ViserUrdf

from demoshape.core.trajectory import TRAJECTORY_JOINTS
from demoshape.sim.ballistics import BALL_RADIUS_M
from demoshape.sim.kinematics import RECORDED_POSTURE
from demoshape.sim.throw_simulator import BallisticSimulator
from demoshape.sim.urdf import urdf_path
from demoshape.viz.cells import CellsOverlay
from demoshape.viz.motion import REST_ARM, Motion, Pose, facing, move_motion, throw_motion
from demoshape.viz.state import VizState, metres

FRAME_PERIOD_S = 1 / 30
ROBOT_NODE = "/robot"
_AREA_HEIGHT = 0.004
_AREA_WIDTH = 0.6
_STRIPES = ((226, 232, 240), (203, 213, 225))
_ASKED = (250, 204, 21)
_TARGET = (220, 38, 38)
_BALL = (249, 115, 22)
_NO_POINTS = viser.uplot.Series_Points(show=False)
_NEAR_EDGE_M = _AREA_WIDTH / 2 + 0.03
_ROW_M = 0.12
_OUTLINE_M = 0.02
"""The width of the target area's red outline, which leaves the stripe inside it visible."""
"""The interval labels alternate between two rows in front of the strip, so they never touch."""
LEGEND = (
    "**Floor**: grey stripes = the valid landing intervals, measured from the robot;"
    " yellow = the interval asked for; red outline = the target area (fixed);"
    " blue disc = the last landing (grey: invalid). Over two features, tiles = the cells"
    " (count/target; green as they fill, red over target, yellow asked)."
)
"""The panel's key to the scene's colours."""


def outline_bars(
    length: float, width: float
) -> tuple[tuple[tuple[float, float, float], tuple[float, float, float]], ...]:
    """Centres and sizes of the four bars outlining a ``length`` x ``width`` area on the floor."""
    z, h = _AREA_HEIGHT, 2 * _AREA_HEIGHT
    return (
        ((-length / 2, 0.0, z), (_OUTLINE_M, width, h)),
        ((length / 2, 0.0, z), (_OUTLINE_M, width, h)),
        ((0.0, -width / 2, z), (length + _OUTLINE_M, _OUTLINE_M, h)),
        ((0.0, width / 2, z), (length + _OUTLINE_M, _OUTLINE_M, h)),
    )


def interval_label_positions(
    low: float, width: float, n: int
) -> tuple[tuple[float, float, float], ...]:
    """Where (valid area's frame) the label of each interval goes: in front, in two rows."""
    return tuple(
        (low + (i + 0.5) * width, -(_NEAR_EDGE_M + (i % 2) * _ROW_M), 0.0) for i in range(n)
    )


def _wxyz(yaw: float) -> tuple[float, float, float, float]:
    """The quaternion (wxyz) of a turn by ``yaw`` about z."""
    return (float(np.cos(yaw / 2)), 0.0, 0.0, float(np.sin(yaw / 2)))


def histogram_series(
    counts: tuple[int, ...], target: tuple[int, ...], low: float, width: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Step outlines (x, counts, target) of a histogram over intervals from ``low``."""
    edges = low + width * np.arange(len(counts) + 1)
    x = np.repeat(edges, 2)
    return (
        x,
        np.concatenate([[0.0], np.repeat(np.asarray(counts, dtype=np.float64), 2), [0.0]]),
        np.concatenate([[0.0], np.repeat(np.asarray(target, dtype=np.float64), 2), [0.0]]),
    )


class VizScene:
    """The scene and its GUI on a viser server; :meth:`show` draws a session's state."""

    def __init__(self, server: viser.ViserServer) -> None:
        self.server = server
        self.simulator = BallisticSimulator()
        scene = server.scene
        scene.set_up_direction("+z")
        server.initial_camera.position = (0.45, -1.75, 1.05)
        server.initial_camera.look_at = (0.95, 0.0, 0.2)
        scene.add_grid("/floor", width=5.0, height=3.0, cell_size=0.1, section_size=0.5)
        self.robot_frame = scene.add_frame(ROBOT_NODE, show_axes=False)
        self.robot = ViserUrdf(server, urdf_path(), root_node_name=ROBOT_NODE)
        self._joint_names = self.robot.get_actuated_joint_names()
        self.valid_area = scene.add_frame("/valid_area", show_axes=False)
        self.stripes: list[viser.BoxHandle] = []
        self.interval_labels: list[viser.LabelHandle] = []
        self.target_area = scene.add_frame("/target_area", show_axes=False)
        self.target_outline = [
            scene.add_box(f"/target_area/edge_{i}", color=_TARGET, position=p, dimensions=d)
            for i, (p, d) in enumerate(outline_bars(0.2, _AREA_WIDTH))
        ]
        self.target_label = scene.add_label(
            "/target_area/label",
            "target area",
            position=(0.0, _AREA_WIDTH / 2 + 0.02, 0.0),
            anchor="bottom-center",
        )
        self.ball = scene.add_icosphere("/ball", radius=BALL_RADIUS_M, color=_BALL, visible=False)
        self.flight = scene.add_spline_catmull_rom(
            "/flight",
            np.zeros((2, 3)),
            color=_BALL,
            thickness=3.0,
            thickness_units="screen",
            visible=False,
        )
        self.landing = scene.add_cylinder(
            "/landing", radius=0.04, height=0.006, color=(30, 64, 175), visible=False
        )
        gui = server.gui
        self.study_dropdown = gui.add_dropdown("Study", ("(none)",))
        self.participant_dropdown = gui.add_dropdown("Participant", ("(none)",))
        self.status = gui.add_markdown("Waiting for a session.")
        self.legend = gui.add_markdown(LEGEND)
        self.histogram = _add_histogram(gui)
        self.cells = CellsOverlay(server)
        self.displayed_base_m = 0.0
        self.displayed_base_y_m = 0.0
        self.displayed_yaw = 0.0
        self._motion: Motion | None = None
        self._started = 0.0
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._stopped = threading.Event()
        self._posed_arm: NDArray[np.float64] | None = None
        self._apply(Pose(0.0, 0.0, REST_ARM, None))
        self._animator = threading.Thread(target=self._animate, name="viz-animator", daemon=True)
        self._animator.start()

    # -- drawing ---------------------------------------------------------------------------

    def show(self, state: VizState, previous: VizState | None) -> None:
        """Draw ``state``; a new throw (or a new commanded position) starts an animation."""
        self._draw_areas(state)
        self.cells.draw(state)
        x, counts, target = histogram_series(
            state.counts, state.target_counts, state.valid_range_m[0], state.interval_m
        )
        self.histogram.data = (x, counts, target)
        self._draw_status(state)
        latest = state.latest
        new_throw = latest is not None and (
            previous is None
            or previous.participant_id != state.participant_id
            or previous.latest is None
            or previous.latest.id != latest.id
        )
        self._draw_landing(state)
        if latest is not None and new_throw:
            self.ball.visible = False
            self._play(
                throw_motion(
                    latest,
                    state.commanded_base_m,
                    state.direction,
                    self.simulator,
                    state.commanded_base_y_m,
                )
            )
        elif latest is None and previous is not None and previous.latest is not None:
            self.flight.visible = self.ball.visible = False
        moved = (
            abs(state.commanded_base_m - self.displayed_base_m) > 1e-6
            or abs(state.commanded_base_y_m - self.displayed_base_y_m) > 1e-6
        )
        if not new_throw and (moved or facing(state.direction) != self.displayed_yaw):
            self._play(
                move_motion(
                    self.displayed_direction,
                    self.displayed_base_m,
                    state.direction,
                    state.commanded_base_m,
                    (self.displayed_base_y_m, state.commanded_base_y_m),
                )
            )

    def _draw_areas(self, state: VizState) -> None:
        low, high = state.valid_range_m
        n = round((high - low) / state.interval_m)
        while len(self.stripes) < n:
            i = len(self.stripes)
            self.stripes.append(
                self.server.scene.add_box(
                    f"/valid_area/interval_{i}",
                    color=_STRIPES[i % 2],
                    dimensions=(state.interval_m, _AREA_WIDTH, _AREA_HEIGHT),
                    position=(low + (i + 0.5) * state.interval_m, 0.0, _AREA_HEIGHT / 2),
                )
            )
        for i, stripe in enumerate(self.stripes):
            stripe.visible = i < n
            stripe.color = _ASKED if i == state.target_interval else _STRIPES[i % 2]
        self._label_intervals(state, n)
        self.target_area.position = (state.target_area_x_m, 0.0, 0.0)
        for bar, (position, size) in zip(
            self.target_outline, outline_bars(state.interval_m, _AREA_WIDTH), strict=True
        ):
            bar.position, bar.dimensions = position, size

    def _label_intervals(self, state: VizState, n: int) -> None:
        """Each interval's range in front of its stripe, the asked one's marked "asked"."""
        low = state.valid_range_m[0]
        positions = interval_label_positions(low, state.interval_m, n)
        for i, position in enumerate(positions):
            text = ("asked: " if i == state.target_interval else "") + metres(
                state.interval_range_m(i)
            )
            if i == len(self.interval_labels):
                self.interval_labels.append(
                    self.server.scene.add_label(
                        f"/valid_area/range_{i}",
                        text,
                        position=position,
                        anchor="top-center",
                        font_screen_scale=0.85,
                    )
                )
            label = self.interval_labels[i]
            label.text, label.position = text, position
        for i, label in enumerate(self.interval_labels):
            label.visible = i < n

    def _draw_landing(self, state: VizState) -> None:
        landing = state.landing
        if landing is None:
            self.landing.visible = False
            return
        self.landing.position = (landing.x_m, landing.y_m, 0.003)
        self.landing.wxyz = (1.0, 0.0, 0.0, 0.0)
        self.landing.color = (30, 64, 175) if landing.valid else (120, 120, 120)
        self.landing.visible = True

    def _draw_status(self, state: VizState) -> None:
        landing = state.landing
        landed = (
            "-"
            if landing is None
            else f"{landing.distance_m:.3f} m" + ("" if landing.valid else " (invalid)")
        )
        asked = (
            "-"
            if state.target_interval is None
            else metres(state.interval_range_m(state.target_interval))
        )
        self.status.content = (
            f"**{state.code}** · {state.state} · task **{state.task}**"
            f" · {state.condition or '-'}\n\n"
            f"Robot to **{_where(state)}** · asked: {asked}"
            f" · last landing: {landed}\n\n"
            f"Block: {sum(state.counts)} / {sum(state.target_counts)} valid"
        )

    # -- animation -------------------------------------------------------------------------

    @property
    def displayed_direction(self) -> int:
        """The direction the drawn robot faces (+1 or -1 along x)."""
        return 1 if np.cos(self.displayed_yaw) > 0 else -1

    def _play(self, motion: Motion) -> None:
        if len(motion.flight_positions) >= 2:
            self.flight.points = motion.flight_positions.astype(np.float32)
            self.flight.visible = True
        with self._lock:
            self._motion = motion
            self._started = time.monotonic()
        self._wake.set()

    def _apply(self, pose: Pose) -> None:
        # The robot's forward kinematics cost ~3 ms a frame (holding the GIL the server's
        # requests need); the arm is still for most of an animation, so pose it only when it moved.
        if self._posed_arm is None or not np.array_equal(pose.arm, self._posed_arm):
            values = {
                "KneePitch": RECORDED_POSTURE.knee_pitch,
                "HipPitch": RECORDED_POSTURE.hip_pitch,
                **dict(zip(TRAJECTORY_JOINTS, pose.arm, strict=True)),
            }
            self.robot.update_cfg(np.array([values.get(name, 0.0) for name in self._joint_names]))
            self._posed_arm = pose.arm.copy()
        # The valid landing area is measured from the robot: it travels and turns with it.
        for frame in (self.robot_frame, self.valid_area):
            frame.position = (pose.base_x, pose.base_y, 0.0)
            frame.wxyz = _wxyz(pose.yaw)
        self.displayed_base_m = pose.base_x
        self.displayed_base_y_m = pose.base_y
        self.displayed_yaw = pose.yaw
        if pose.ball is not None:
            self.ball.position = pose.ball
            self.ball.visible = True

    def _animate(self) -> None:
        while not self._stopped.is_set():
            with self._lock:
                motion, started = self._motion, self._started
            if motion is None:
                self._wake.wait()
                self._wake.clear()
                continue
            t = time.monotonic() - started
            self._apply(motion.pose_at(t))
            if t >= motion.duration_s:
                with self._lock:
                    if self._motion is motion:
                        self._motion = None
                continue
            self._stopped.wait(FRAME_PERIOD_S)

    @property
    def animating(self) -> bool:
        """Whether an animation is playing."""
        with self._lock:
            return self._motion is not None

    def close(self) -> None:
        """Stop the animator and release the ball simulator."""
        self._stopped.set()
        self._wake.set()
        self._animator.join(timeout=2.0)
        self.simulator.close()


def _where(state: VizState) -> str:
    """The commanded position as the status says it: x, and y over two features."""
    if state.cells is None:
        return f"{state.commanded_base_m:+.3f} m"
    return f"x {state.commanded_base_m:+.3f} m, y {state.commanded_base_y_m:+.3f} m"


def _add_histogram(gui: viser.GuiApi) -> viser.GuiUplotHandle:
    """The GUI's plot of the block's counts against the target's, empty until a session."""
    x, counts, target = histogram_series((0,), (0,), 0.0, 1.0)
    return gui.add_uplot(
        (x, counts, target),
        (
            viser.uplot.Series(label="landing distance (m)"),
            viser.uplot.Series(
                label="this block",
                stroke="#2563eb",
                fill="rgba(37,99,235,0.3)",
                width=2,
                points=_NO_POINTS,
            ),
            viser.uplot.Series(
                label="target", stroke="#dc2626", dash=(6.0, 4.0), width=2, points=_NO_POINTS
            ),
        ),
        title="Current block vs target",
        legend=viser.uplot.Legend(live=False),
        scales={"x": viser.uplot.Scale(time=False)},
        aspect=1.4,
    )
