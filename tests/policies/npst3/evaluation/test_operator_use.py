import numpy as np
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.evaluation.operator_use import operator_use
from policies.npst3.evaluation.rollout import Rollout, roll_out
from policies.npst3.evaluation.shapes import evaluation_shapes
from policies.npst3.networks import Actor
from policies.npst3.online import OnlineStyleTransfer
from policies.npst3.presets import CPU


def _run(operator: np.ndarray, offset: np.ndarray) -> Rollout:
    steps = len(operator)
    return Rollout(operator, operator + offset, operator + offset, np.zeros(steps, dtype=bool),
                   np.zeros(steps, dtype=int), np.zeros(steps - 1), "ideal")


def test_an_offset_drawn_the_same_on_every_shape_reads_one_and_one_that_follows_the_operator_does_not():
    shapes = list(evaluation_shapes(120).values())[:3]
    time = np.arange(120)[:, None] * 0.1
    oscillator = 15.0 * np.sin(2 * np.pi * 0.9 * time + np.array([0.0, 1.0, 2.0]))
    same = operator_use([_run(shape, oscillator) for shape in shapes], skip_steps=50)
    assert same is not None and same.correlation > 0.999 and same.lowest > 0.999
    # an offset made of the operator's own velocity: different on every shape
    follows = operator_use([_run(shape, 3.0 * np.gradient(shape, axis=0)) for shape in shapes], skip_steps=50)
    assert follows is not None and follows.correlation < 0.5


def test_a_real_actor_on_real_shapes_gives_a_figure_and_too_few_runs_give_none():
    torch.manual_seed(3)
    actor = Actor(CPU).eval()
    actor.info = {"style": "happy", "preset": CPU, "loss_network": None}
    runs = [roll_out(OnlineStyleTransfer(actor), shape, "ideal") for shape in list(evaluation_shapes(80).values())[:2]]
    use = operator_use(runs, skip_steps=50)
    assert use is not None and -1.0 <= use.lowest <= use.correlation <= 1.0
    assert operator_use(runs[:1], skip_steps=50) is None
    assert operator_use(runs, skip_steps=80) is None  # nothing left after the first window
