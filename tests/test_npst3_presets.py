import dataclasses

import pytest

from policies.npst3.presets import CPU, PRESETS, THESIS, get_preset, preset_from_dict, preset_to_dict


def test_thesis_preset_is_table_15():
    assert (THESIS.critic_lr, THESIS.actor_lr, THESIS.gamma, THESIS.tau) == (1e-5, 1e-6, 0.99, 1e-3)
    assert (THESIS.buffer_size, THESIS.batch_size, THESIS.episodes, THESIS.episode_steps) == (10_000, 64, 2500, 49)
    assert (THESIS.policy_noise, THESIS.action_noise, THESIS.output_init) == (0.002, 0.02, 3e-3)
    assert THESIS.conv_channels == (256, 128, 128) and THESIS.actor_hidden == (512, 512, 400, 300)
    assert THESIS.critic_extra_hidden == 512 and THESIS.action_scale == 0.1 and THESIS.action_mode == "velocity"
    r = THESIS.reward
    assert (r.content, r.style, r.position, r.endpoint, r.velocity) == (100, 1, 0.1, 1, 20)


def test_both_presets_by_name_and_round_trip():
    assert set(PRESETS) == {"thesis", "cpu"}
    for preset in (THESIS, CPU):
        assert get_preset(preset.name) is preset
        assert preset_from_dict(preset_to_dict(preset)) == preset
    with pytest.raises(ValueError, match="unknown preset"):
        get_preset("gpu")


def test_cpu_preset_is_smaller():
    assert sum(CPU.conv_channels) < sum(THESIS.conv_channels)
    assert CPU.episodes * CPU.episode_steps < THESIS.episodes * THESIS.episode_steps
    assert dataclasses.is_dataclass(CPU)
