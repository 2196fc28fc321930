import dataclasses
import json
import os

import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.presets import CPU
from policies.npst3.style_data import procedural_style_data
from policies.npst3.train import TrainConfig, train_style

os.environ["RERUN_ANALYTICS"] = "0"
TINY = dataclasses.replace(CPU, conv_channels=(4, 4, 4), actor_hidden=(16, 16), critic_extra_hidden=16,
                           batch_size=8, learning_starts=30, checkpoint_every_episodes=1, buffer_size=500)


def _config(tmp_path, name, **overrides):
    values = dict(style="calm", preset=TINY, seed=3, total_steps=49 * 3, checkpoint_dir=tmp_path / name / "ck",
                  weights_dir=tmp_path / name / "w", run_dir=tmp_path / name / "runs", progress=False)
    return TrainConfig(**(values | overrides))


def test_train_resume_is_reproducible_and_writes_weights_and_rerun(tmp_path):
    torch.set_num_threads(1)
    torch.manual_seed(0)
    loss_network = Autoencoder(channels=8).eval()
    data = procedural_style_data("calm", TINY)
    straight = train_style(_config(tmp_path, "a", snapshot_dir=tmp_path / "snap", snapshot_every=1), data, loss_network)
    assert straight.episodes == 3 and straight.steps == 147 and len(straight.episode_rewards) == 3
    snapshots = sorted((tmp_path / "snap").rglob("*.pt"))
    assert [p.name for p in snapshots] == ["calm-episode00001.pt", "calm-episode00002.pt", "calm-episode00003.pt"]
    assert snapshots[0].parent.name == "calm-cpu-seed3"
    assert json.loads(snapshots[1].with_suffix(".json").read_text())["steps"] == 98

    train_style(_config(tmp_path, "b", total_steps=49 * 2), data, loss_network)  # "stopped" after 2 episodes
    resumed = train_style(_config(tmp_path, "b", resume=True), data, loss_network)
    assert resumed.episode_rewards == straight.episode_rewards  # and writing snapshots changed nothing
    for a, b in zip(straight.agent.actor.state_dict().values(), resumed.agent.actor.state_dict().values()):
        torch.testing.assert_close(a, b)

    meta = json.loads(straight.weights_path.with_suffix(".json").read_text())
    assert meta["preset"] == "cpu" and meta["seed"] == 3 and meta["steps"] == 147 and "procedural" in meta["data"]
    assert straight.weights_path.stat().st_size < 15 * 1024 * 1024

    from rerun.chunk import RrdReader
    recordings = list((tmp_path / "a" / "runs").glob("*.rrd"))
    assert recordings
    paths = {str(chunk.entity_path) for chunk in RrdReader(recordings[0]).stream()}
    assert "/train/reward" in paths and "/train/loss/content" in paths and "/train/td3/qf_loss" in paths


def test_thesis_preset_trains_a_few_updates(tmp_path):
    from policies.npst3.presets import THESIS

    preset = dataclasses.replace(THESIS, learning_starts=46, batch_size=8, buffer_size=100)
    result = train_style(_config(tmp_path, "t", preset=preset, total_steps=49), procedural_style_data("sad", preset),
                         Autoencoder(channels=8).eval())
    assert result.agent.updates == 4 and result.weights_path.stat().st_size <= 15 * 1024 * 1024


def test_no_snapshot_before_the_updates_begin(tmp_path):
    preset = dataclasses.replace(TINY, learning_starts=60)  # inside the second episode
    train_style(_config(tmp_path, "s", preset=preset, total_steps=98, snapshot_dir=tmp_path / "snap", snapshot_every=1),
                procedural_style_data("calm", preset), Autoencoder(channels=8).eval())
    assert [p.name for p in (tmp_path / "snap").rglob("*.pt")] == ["calm-episode00002.pt"]


def test_exploration_noise_decays_after_the_random_episodes():
    from policies.npst3.presets import THESIS
    from policies.npst3.train import exploration_std_mm

    full = THESIS.action_noise * THESIS.robot_threshold_mm
    assert exploration_std_mm(THESIS, 0, 2500) == exploration_std_mm(THESIS, 50, 2500) == full
    assert exploration_std_mm(THESIS, 1275, 2500) == pytest.approx(full / 2)
    assert exploration_std_mm(THESIS, 2500, 2500) == 0.0
    assert exploration_std_mm(CPU, 0, 400) == exploration_std_mm(CPU, 399, 400) == CPU.action_noise * 300.0
