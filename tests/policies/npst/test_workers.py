"""The bench's worker processes: the same results as in this process, and trainings land as files."""

import torch

from policies.npst.dqn import policy_path
from policies.npst.networks import QNetwork
from policies.npst.presets import get_preset
from policies.npst.workers import job_pool, npst_episodes, pool_map, train_missing
from tests.npst_helpers import one_torch_thread  # noqa: F401 - autouse fixture


def test_npst_runs_in_two_workers_equal_those_in_this_process():
    preset = get_preset("quick", "grid").replace(npst_bank_episodes=2, max_steps=6, lbfgs_iterations=2)
    torch.manual_seed(1)
    content, style = QNetwork(preset, 4).eval(), QNetwork(preset, 4).eval()
    here = npst_episodes(map, preset, content, style, [0, 1, 2], "NPST", keep_frames=1)
    with job_pool(2) as pool:
        assert pool is not None
        there = npst_episodes(pool_map(pool), preset, content, style, [0, 1, 2], "NPST", keep_frames=1)
    assert [e.seed for e in there] == [0, 1, 2]
    for a, b in zip(here, there):
        assert a.actions == b.actions and a.l_content == b.l_content and a.l_style == b.l_style
    assert len(there[0].frames) == preset.max_steps + 1 and not there[1].frames
    with job_pool(1) as none:
        assert none is None and pool_map(none) is map


def test_train_missing_writes_every_policy_file(tmp_path):
    preset = get_preset("quick", "catch").replace(name="tiny", exploration_epochs=1, training_epochs=1, replay=100,
                                                  batch_size=4, height=6)
    lines: list[str] = []
    with job_pool(2) as pool:
        assert pool is not None
        train_missing(pool, [(preset, "content"), (preset, "fall")], 0, tmp_path, report=lines.append)
    assert all(policy_path(tmp_path, preset, p, 0).is_file() for p in ("content", "fall"))
    assert len(lines) == 2 and all("ready after" in line for line in lines)
