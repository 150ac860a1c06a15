"""The adapter's vocabulary and its recorder, without qi or a process (the simulated Pepper's
parts: tests/sim/naoqi/)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from demoshape.robot.adapter import Backoff, MoveRefusedError, TravelLimits, resample
from demoshape.robot.recording import Recorder
from support.simulated_robot import StepPacer


def test_resampling_keeps_the_ends_and_interpolates_between() -> None:
    samples = np.column_stack([np.arange(5.0), 10 * np.arange(5.0)])
    out = resample(samples, [0.0, 1.0, 2.0, 3.0, 4.0], n=9)
    assert out.shape == (9, 2)
    np.testing.assert_allclose(out[:, 0], np.linspace(0, 4, 9))
    np.testing.assert_allclose(resample(samples[:1], [0.0], n=30), np.repeat(samples[:1], 30, 0))
    with pytest.raises(ValueError):
        resample(np.zeros((0, 6)), [])


def test_travel_limits() -> None:
    limits = TravelLimits(-0.5, 0.5)  # no sideways travel
    limits.check(0.5, 0.0)
    limits.check(-0.5, 0.0)
    for x, y in ((0.5001, 0.0), (0.0, 0.01), (0.0, -0.01), (math.nan, 0.0), (0.0, math.inf)):
        with pytest.raises(MoveRefusedError):
            limits.check(x, y)
    sideways = TravelLimits(-0.5, 0.5, y_min=-0.2, y_max=0.4)
    sideways.check(0.0, -0.2)
    sideways.check(0.0, 0.4)
    for y in (-0.2001, 0.4001):
        with pytest.raises(MoveRefusedError, match="sideways"):
            sideways.check(0.0, y)


def test_backoff_doubles_up_to_its_ceiling() -> None:
    delays = list(itertools.islice(Backoff(0.5, 2.0, 3.0).delays(), 5))
    assert delays == [0.5, 1.0, 2.0, 3.0, 3.0]


def test_a_recorder_stamps_its_samples_and_reports_a_failed_one() -> None:
    pacer = StepPacer(0.1)
    values = iter(range(100))

    def sample() -> tuple[list[float], list[float]]:
        value = float(next(values))
        if value == 2:
            raise ConnectionError("robot lost")
        return [value] * 6, [value] * 6

    recorder = Recorder(sample, 0.1, pacer)
    recorder.start()
    pacer.step()
    pacer.step()
    assert recorder.samples == 2
    times, rows = recorder.stop()
    assert times.tolist() == [0.0, 0.1] and rows[:, 0].tolist() == [0.0, 1.0]
    failing = Recorder(sample, 0.1, pacer)
    failing.start()
    with pytest.raises(ConnectionError):
        failing.stop()  # no sample yet: it takes one at stop, which fails
