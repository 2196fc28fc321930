"""The shared Q-network: every pixel of the board reaches the Q-values, in every preset."""

import numpy as np
import pytest
import torch

from policies.npst.games import make_game
from policies.npst.networks import QNetwork, blind_rows, weight_distance
from policies.npst.presets import get_preset
from tests.npst_helpers import one_torch_thread  # noqa: F401 - autouse fixture


@pytest.mark.parametrize("name", ["thesis", "fast", "quick"])
@pytest.mark.parametrize("task", ["catch", "grid"])
def test_no_blind_rows_and_one_q_value_per_action(name, task):
    preset = get_preset(name, task)
    game = make_game(preset)
    net = QNetwork(preset, game.n_actions)
    assert blind_rows(net, preset) == []
    obs = torch.from_numpy(game.reset(game.evaluation_start(0)))[None]
    assert net(obs).shape == (1, game.n_actions)


def test_an_unpadded_stride_two_layer_would_miss_the_paddle_row():
    preset = get_preset("fast", "catch").replace(conv_padding=0)
    assert blind_rows(QNetwork(preset, 3), preset) == [preset.height - 1]


def test_weight_distance():
    preset = get_preset("quick", "catch")
    torch.manual_seed(0)
    a = QNetwork(preset, 3)
    b = QNetwork(preset, 3)
    b.load_state_dict(a.state_dict())
    assert weight_distance(a, b) == 0.0
    with torch.no_grad():
        next(b.parameters()).view(-1)[0] += 3.0
    assert weight_distance(a, b) == pytest.approx(3.0)


def test_a_network_with_every_unit_pushed_off_still_reads_the_state_only_with_leaky_units():
    """On the grid's one-hot board a ReLU network whose units are all off answers the same everywhere, and
    no gradient can bring it back; leaky units keep a slope, so the state still reaches the Q-values."""
    spreads = {}
    for activation in ("relu", "leaky_relu"):
        preset = get_preset("fast", "grid").replace(activation=activation)
        torch.manual_seed(0)
        net = QNetwork(preset, 4)
        with torch.no_grad():
            for module in net.modules():
                if isinstance(module, (torch.nn.Conv2d, torch.nn.Linear)) and module is not net.head[-1]:
                    module.bias.fill_(-10.0)  # every unit off for any input in [0, 1]
        game = make_game(preset)
        boards = torch.stack([torch.as_tensor(game.reset(game.random_start(rng)))
                              for rng in (np.random.default_rng(i) for i in range(8))])
        with torch.no_grad():
            spreads[activation] = float(net(boards).std(dim=0).mean())
    assert spreads["relu"] == 0.0 and spreads["leaky_relu"] > 0.0
    with pytest.raises(ValueError, match="activation"):
        QNetwork(get_preset("fast", "grid").replace(activation="tanh"), 4)
