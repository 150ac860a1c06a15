"""The robot: one adapter interface, NAOqi over qi, and a simulated Pepper that speaks it.

:mod:`.adapter` is the interface the study drives and its vocabulary (state, trajectory,
errors, travel limits); :mod:`.naoqi` implements it over qi messaging with NAOqi's services;
:mod:`.sim_server` serves the pybullet Pepper as those services (``demoshape robot
simulate``), so the adapter is tested over the same protocol it speaks to a robot. Importing
this package loads neither qi nor pybullet.
"""
