"""The questionnaire: a per-participant random item order and the checks on a submission."""

from __future__ import annotations

import random
from collections.abc import Mapping

from demoshape.study.errors import InvalidInputError
from demoshape.study.protocol_parts import Questionnaire


def random_order(questionnaire: Questionnaire, rng: random.Random) -> list[str]:
    """The item ids in a random order (stored with the participant)."""
    order = [item.id for item in questionnaire.items]
    rng.shuffle(order)
    return order


def checked_answers(questionnaire: Questionnaire, answers: Mapping[str, int]) -> dict[str, int]:
    """The answers, if every item has exactly one score on the scale and nothing else is there."""
    expected = {item.id for item in questionnaire.items}
    unknown = sorted(set(answers) - expected)
    if unknown:
        raise InvalidInputError(f"answers.{unknown[0]}", "not an item of this questionnaire")
    missing = sorted(expected - set(answers))
    if missing:
        raise InvalidInputError(f"answers.{missing[0]}", "every item needs an answer")
    for item, score in answers.items():
        if isinstance(score, bool) or not isinstance(score, int):
            raise InvalidInputError(f"answers.{item}", "a score must be a whole number")
        if not questionnaire.scale_min <= score <= questionnaire.scale_max:
            raise InvalidInputError(
                f"answers.{item}",
                f"a score must lie in [{questionnaire.scale_min}, {questionnaire.scale_max}]",
            )
    return dict(answers)
