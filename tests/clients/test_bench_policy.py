"""`npst bench policy` with the real style worker and the shipped weights."""

import pytest

from clients.bench_policy import bench_policy
from tests.helpers import REPO

WEIGHTS = REPO / "policies" / "weights"


@pytest.mark.skipif(not (WEIGHTS / "calm.pt").exists(), reason="no shipped style weights in policies/weights")
def test_times_the_target_and_the_losses_of_every_step(tmp_path, capsys):
    config = tmp_path / "policy.yaml"
    config.write_text(f"policy:\n  styles: [calm]\n  weights_dir: {WEIGHTS}\n")
    assert bench_policy(0.5, str(config)) == 0
    out = capsys.readouterr().out
    assert "calm" in out and "(n=5)" in out and "verdict:" in out
    assert "target, baseline worker" in out and "target / baseline: p50" in out
    assert "worker CPU:" in out and "nan" not in out
    assert "unanswered" not in out
