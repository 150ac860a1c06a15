"""The live 3D page of a study (viser): the robot, the ball and the block's histogram.

:func:`~demoshape.viz.process.start_viz_process` starts it in its own process next to the
study server; :func:`~demoshape.viz.live.start_viz` serves it from the calling process. The
package imports neither, so that the server reaches :mod:`.process` without loading viser and
pybullet, which only the page's process needs.
"""
