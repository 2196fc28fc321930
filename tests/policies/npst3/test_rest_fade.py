import dataclasses

import numpy as np
import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.networks import Actor
from policies.npst3.online import OnlineStyleTransfer
from policies.npst3.presets import SLIDING
from policies.npst3.rest_fade import RestFade, RestFadeConfig
from service.config import DaemonConfig, load_config
from service.config_schema import ConfigError

ON = RestFadeConfig(enabled=True)


def test_the_factor_falls_to_zero_no_faster_than_the_fade_and_comes_back_when_the_operator_moves():
    fade = RestFade(ON, rate_hz=10.0)
    fade.reset(np.zeros(3))
    position = np.zeros(3)
    factors = [fade.step(position) for _ in range(30)]  # still for 3 s
    steps = np.diff([1.0, *factors])
    assert np.all(steps <= 1e-12) and np.all(steps >= -0.1 - 1e-12)  # 0.1 s of a 1 s fade per step at most
    assert factors[0] < 1.0 and factors[-1] == 0.0
    assert factors[9] == pytest.approx(0.0, abs=1e-9)  # whole to none in 1 s: the speed was 0 from the start
    moved = []
    for _ in range(30):  # 20 mm/s, above moving_mm_s
        position = position + np.array([2.0, 0.0, 0.0])
        moved.append(fade.step(position))
    assert moved[-1] == 1.0 and np.all(np.diff(moved) <= 0.1 + 1e-12)
    halfway = RestFade(ON, rate_hz=10.0)
    halfway.reset(np.zeros(3))
    for t in range(1, 40):  # 6 mm/s, half way between still (2) and moving (10)
        halfway.step(np.array([0.6 * t, 0.0, 0.0]))
    assert halfway.factor == pytest.approx(0.5)
    np.testing.assert_allclose(halfway.apply(np.zeros(3), np.array([10.0, -4.0, 2.0])), [5.0, -2.0, 1.0])


def test_the_fade_is_off_by_default_and_a_bad_one_is_refused():
    fade = RestFade(RestFadeConfig(), rate_hz=10.0)
    fade.reset(np.zeros(3))
    assert [fade.step(np.zeros(3)) for _ in range(20)] == [1.0] * 20
    with pytest.raises(ValueError, match="moving_mm_s"):
        RestFade(RestFadeConfig(still_mm_s=5.0, moving_mm_s=5.0), rate_hz=10.0)
    with pytest.raises(ValueError, match="positive rate"):
        RestFade(RestFadeConfig(), rate_hz=0.0)


def test_the_daemon_config_carries_the_fade_and_refuses_a_bad_one(tmp_path):
    assert DaemonConfig().policy.rest == RestFadeConfig() and not RestFadeConfig().enabled
    path = tmp_path / "bad.yaml"
    path.write_text("policy:\n  rest:\n    still_mm_s: 12.0\n")
    with pytest.raises(ConfigError, match="policy.rest.*moving_mm_s"):
        load_config(path)
    path.write_text("policy:\n  rest:\n    fade_s: -1\n")
    with pytest.raises(ConfigError, match="fade_s"):
        load_config(path)


def _sliding_actor():
    preset = dataclasses.replace(SLIDING, initial_offset_mm=0.0)
    torch.manual_seed(5)
    actor = Actor(preset).eval()
    with torch.no_grad():
        actor.output.bias.fill_(0.5)  # a real actor that keeps moving away from the operator, then along its bound
    actor.info = {"style": "happy", "preset": preset, "loss_network": Autoencoder(channels=8).eval()}
    return actor


def _targets(online, operator_mm):
    online.reset(operator_mm[0] / 1000.0, operator_mm[0] / 1000.0)
    return np.asarray([online.step(p / 1000.0, np.zeros(3)) * 1000.0 for p in operator_mm[1:]])


def test_a_policy_comes_to_rest_on_a_still_operator_and_is_untouched_on_a_moving_one():
    actor = _sliding_actor()
    still = np.tile([450.0, 0.0, 380.0], (60, 1))
    unfaded = _targets(OnlineStyleTransfer(actor), still)
    faded = _targets(OnlineStyleTransfer(actor, rest=ON), still)
    assert np.linalg.norm(unfaded[-1] - still[-1]) > 5.0  # without the fade the policy keeps off the operator
    np.testing.assert_allclose(faded[20:], still[21:], atol=1e-9)  # 0.5 s to see the stop, then at most 1 s of fade
    moving = still + np.outer(np.arange(60), [1.5, 0.5, 0.0])  # 15.8 mm/s: whole
    np.testing.assert_allclose(_targets(OnlineStyleTransfer(actor, rest=ON), moving),
                               _targets(OnlineStyleTransfer(actor), moving))
