"""How much an actor with an intent input (intent.py) lets its intent change its motion: a diagnostic.

Each of the evaluation's runs (intent seed 0, the runner's default) is run again under intent seed 1
on the same shape and path; the sd of the difference between the two runs' targets is set beside the
sd of the first run's offset from the operator. An actor that ignores its intent gives 0; one whose
offset is all intent, about √2 times the offset's sd. The first ``skip_steps`` samples (the first
window, while the offset builds up) are left out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from policies.npst3.evaluation.rollout import Rollout, roll_out
from policies.npst3.networks import Actor
from policies.npst3.online import OnlineStyleTransfer
from policies.npst3.rest_fade import RestFadeConfig

OTHER_INTENT_SEED = 1


@dataclass(frozen=True)
class IntentUse:
    difference_sd_mm: float  # of the targets under the two intent seeds, mean over shapes
    offset_sd_mm: float  # of the first run's offset from the operator, mean over shapes


def intent_use(policy: Actor, runs: list[Rollout], skip_steps: int,
               rest: RestFadeConfig | None = None) -> IntentUse | None:
    """``runs``: the policy's rollouts at strength 1 under the default intent (and ``rest``, the runs' rest
    fade); None for a policy without an intent input."""
    if not getattr(policy, "intent_channels", 0):
        return None
    differences, offsets = [], []
    for run in runs:
        again = roll_out(OnlineStyleTransfer(policy, intent_seed=OTHER_INTENT_SEED, rest=rest), run.operator_mm,
                         run.mode)
        differences.append(float(np.std(run.targets_mm[skip_steps:] - again.targets_mm[skip_steps:])))
        offsets.append(float(np.std(run.targets_mm[skip_steps:] - run.operator_mm[skip_steps:])))
    return IntentUse(float(np.mean(differences)), float(np.mean(offsets)))
