import dataclasses

import pytest

from policies.npst3.presets import CPU, PRESETS, THESIS, get_preset, preset_from_dict, preset_to_dict, with_overrides


def test_thesis_preset_is_table_15():
    assert (THESIS.critic_lr, THESIS.actor_lr, THESIS.gamma, THESIS.tau) == (1e-5, 1e-6, 0.99, 1e-3)
    assert (THESIS.buffer_size, THESIS.batch_size, THESIS.episodes, THESIS.episode_steps) == (10_000, 64, 2500, 49)
    assert (THESIS.policy_noise, THESIS.action_noise, THESIS.output_init) == (0.002, 0.02, 3e-3)
    assert THESIS.conv_channels == (256, 128, 128) and THESIS.actor_hidden == (512, 512, 400, 300)
    assert THESIS.critic_extra_hidden == 512 and THESIS.action_scale == 0.1 and THESIS.action_mode == "velocity"
    r = THESIS.reward
    assert (r.content, r.style, r.position, r.endpoint, r.velocity) == (100, 1, 0.1, 1, 20)


def test_every_preset_by_name_and_round_trip():
    assert set(PRESETS) == {"thesis", "cpu", "sliding", "backprop"}
    for preset in PRESETS.values():
        assert get_preset(preset.name) is preset
        assert preset_from_dict(preset_to_dict(preset)) == preset
    with pytest.raises(ValueError, match="unknown preset"):
        get_preset("gpu")


def test_cpu_preset_is_smaller():
    assert sum(CPU.conv_channels) < sum(THESIS.conv_channels)
    assert CPU.episodes * CPU.episode_steps < THESIS.episodes * THESIS.episode_steps
    assert dataclasses.is_dataclass(CPU)


def test_overrides_replace_fields_and_reward_weights_and_name_the_result():
    preset = with_overrides(CPU, ["offset_limit_mm=30", "reward.endpoint=300", "actor_hidden=[64, 64]"])
    assert (preset.offset_limit_mm, preset.reward.endpoint, preset.actor_hidden) == (30.0, 300.0, (64, 64))
    assert preset.reward.kinematic == CPU.reward.kinematic and preset.gamma == CPU.gamma
    assert preset.name == "cpu+offset_limit_mm=30+reward.endpoint=300+actor_hidden=[64,64]"
    assert with_overrides(CPU, []) is CPU


@pytest.mark.parametrize(("override", "message"), [
    ("nosuchfield=1", "unknown preset field 'nosuchfield'"), ("reward.nosuch=1", "unknown reward weight 'nosuch'"),
    ("offset_limit_mm=wide", "offset_limit_mm: 'wide' is not a float"), ("kinematic_span=1.5", "is not a int"),
    ("actor_hidden=[1.5]", "is not a tuple"), ("name=mine", "unknown preset field 'name'"),
    ("missing-equals", "is not KEY=VALUE")])
def test_bad_overrides_are_refused_with_the_field_named(override, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[")):
        with_overrides(CPU, [override])


def test_thesis_preset_follows_the_original_code_and_cpu_keeps_its_behaviour():
    assert (THESIS.gram_orientation, THESIS.velocity_loss, THESIS.conv_padding) == ("time", "axis", "same")
    assert (THESIS.critic_action_path, THESIS.inputs_in_mm, THESIS.batch_norm_mode) == ("dense", True, "inference")
    assert THESIS.noise_clip * THESIS.robot_threshold_mm == 15.0 and THESIS.action_noise_clip * 300.0 == 15.0
    assert THESIS.learning_starts == 50 * THESIS.episode_steps and THESIS.target_update_every_step
    assert (THESIS.content_process, THESIS.content_axis_step_mm, THESIS.content_turn_probability) == ("thesis", 6.0, 0.02)
    assert THESIS.style_cut == 0 and THESIS.actor_critics == "mean" and THESIS.loss_network == "thesis"
    assert (THESIS.weight_init, THESIS.adam_eps, THESIS.batch_norm_eps) == ("keras", 1e-7, 1e-3)
    # every field added for the thesis defaults to what the cpu preset and the shipped policies use
    assert (CPU.gram_orientation, CPU.velocity_loss, CPU.conv_padding, CPU.critic_action_path) == (
        "channels", "speed", "valid", "concat")
    assert (CPU.inputs_in_mm, CPU.batch_norm_mode, CPU.style_cut, CPU.actor_critics) == (False, "batch", -1, "q1")
    assert (CPU.weight_init, CPU.adam_eps, CPU.batch_norm_eps, CPU.loss_network) == ("torch", 1e-8, 1e-5, "project")


@pytest.mark.parametrize("override", ["gram_orientation=diagonal", "batch_norm_mode=train", "action_noise_final=2.0"])
def test_bad_thesis_choices_are_refused(override):
    with pytest.raises(ValueError, match=override.partition("=")[0]):
        with_overrides(THESIS, [override])
