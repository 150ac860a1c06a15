"""The live 3D page of a study (viser): the robot, the ball and the block's histogram.

:func:`~demoshape.viz.process.start_viz_process` starts it in its own process next to the
study server; :func:`~demoshape.viz.live.start_viz` serves it from the calling process.
"""

from demoshape.viz.live import VizHandle, start_viz
from demoshape.viz.process import VizAddress, VizProcess, start_viz_process

__all__ = ["VizAddress", "VizHandle", "VizProcess", "start_viz", "start_viz_process"]
