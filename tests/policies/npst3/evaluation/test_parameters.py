import dataclasses

import pytest

from policies.npst3.evaluation.parameters import (
    JUDGE_PARAMETERS,
    ForcedChoiceParameters,
    JudgeParameters,
    LabanJudgeParameters,
)


def test_judge_parameters_cannot_be_changed_in_place_and_are_validated():
    with pytest.raises(dataclasses.FrozenInstanceError):
        JUDGE_PARAMETERS.folds = 3  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        JUDGE_PARAMETERS.dtw.band = 1  # type: ignore[misc]
    with pytest.raises(ValueError, match="rate_hz"):
        JudgeParameters(rate_hz=0.0)
    with pytest.raises(ValueError, match="bands"):
        ForcedChoiceParameters(bands_hz=((1.0, 0.5),))
    with pytest.raises(ValueError, match="positive"):
        LabanJudgeParameters(floor=0.0)
    assert JudgeParameters() == JUDGE_PARAMETERS  # the defaults are the frozen values
