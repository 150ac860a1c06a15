"""Simulated Pepper, ball flight and simulated teachers for the ball-throwing task (§IV-B).

Pure numpy kinematics (:mod:`.kinematics`) from the packaged primitive URDF, pybullet ball
flight in DIRECT mode (:mod:`.ballistics`, :mod:`.throw_simulator`), a parametric throw
(:mod:`.parametric`), seeded teachers (:mod:`.teacher`), and the simulated Pepper served
over qi messaging (:mod:`.naoqi`).
"""
