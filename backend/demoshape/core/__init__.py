"""The method of the paper (§III), in plain numpy/scipy: binning, targets, teacher, reward."""

from demoshape.core.binning import Binning, OutOfRangeError, OutsideRule
from demoshape.core.reward import deviation, final_reward, intermediate_reward, reward
from demoshape.core.targets import largest_remainder
from demoshape.core.teacher import response_probabilities, transition_matrix

__all__ = [
    "Binning",
    "OutOfRangeError",
    "OutsideRule",
    "deviation",
    "final_reward",
    "intermediate_reward",
    "largest_remainder",
    "response_probabilities",
    "reward",
    "transition_matrix",
]
