"""The live 3D page of a study (viser): the robot, the ball and the block's histogram.

:func:`~demoshape.viz.live.start_viz` starts it next to the study server.
"""

from demoshape.viz.live import VizHandle, start_viz

__all__ = ["VizHandle", "start_viz"]
