import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.evaluation.intent_use import intent_use
from policies.npst3.evaluation.rollout import roll_out
from policies.npst3.evaluation.shapes import evaluation_shapes
from policies.npst3.networks import Actor
from policies.npst3.online import OnlineStyleTransfer
from policies.npst3.presets import CPU, with_overrides

INTENT = with_overrides(CPU, ["window_mode=sliding", "trainer=backprop", "intent_channels=3"])


def _actor(preset, seed=4):
    torch.manual_seed(seed)
    actor = Actor(preset).eval()
    actor.info = {"style": "happy", "preset": preset, "loss_network": None}
    return actor


def _runs(actor, steps=90):
    shapes = dict(list(evaluation_shapes(steps).items())[:2])
    return [roll_out(OnlineStyleTransfer(actor), operator, "ideal") for operator in shapes.values()]


def test_an_ignored_intent_reads_zero_and_a_used_one_does_not():
    actor = _actor(INTENT)
    used = intent_use(actor, _runs(actor), skip_steps=50)
    assert used is not None and used.difference_sd_mm > 0.01 and used.offset_sd_mm > 0
    with torch.no_grad():
        actor.hidden[0][0].weight[:, -INTENT.intent_channels:] = 0.0  # the intent's columns come last
    ignored = intent_use(actor, _runs(actor), skip_steps=50)
    assert ignored is not None and ignored.difference_sd_mm == 0.0
    assert ignored.offset_sd_mm > 0  # the motion itself is still there


def test_a_policy_without_an_intent_has_no_figure():
    actor = _actor(CPU)
    assert intent_use(actor, _runs(actor, 60), skip_steps=50) is None
