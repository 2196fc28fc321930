import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.evaluation.judges import fit_judges
from policies.npst3.evaluation.selection import (
    CandidateScore,
    SelectionLimits,
    format_scores,
    score_candidates,
    smooth_over_runs,
)
from policies.npst3.networks import Actor
from policies.npst3.presets import CPU
from policies.npst3.style_data import style_set


def _actor(push_mm: float) -> Actor:
    """An actor whose output is a constant push along x (0: it follows the operator)."""
    torch.manual_seed(0)
    actor = Actor(CPU).eval()
    with torch.no_grad():
        actor.output.weight.zero_()
        actor.output.bias.copy_(torch.tensor([torch.atanh(torch.tensor(push_mm / actor.max_action_mm)), 0.0, 0.0]))
    return actor


def test_candidates_outside_the_limits_rank_last():
    data = style_set(None, CPU, ("happy", "calm", "sad", "angry"))
    judges = fit_judges({s: d.windows for s, d in data.items()})
    candidates = {"follows": _actor(0.0), "drifts": _actor(10.0)}
    scores = score_candidates(candidates, "calm", data, judges, Autoencoder(channels=8).eval(),
                              SelectionLimits(content_mean_mm=5.0, endpoint_mm=30.0), steps=60, path="ideal")
    assert [s.name for s in scores] == ["follows", "drifts"]
    follows, drifts = scores
    assert follows.qualifies and follows.content_mean_mm < 1.0
    assert not drifts.qualifies and drifts.content_mean_mm > 10.0  # pinned at the 17 mm offset limit
    assert all(0.0 <= s.recognised <= 1.0 and 0 <= s.targets_met <= 8 for s in scores)
    assert "follows" in format_scores(scores, "calm")


def test_a_lucky_snapshot_loses_to_one_with_good_neighbours():
    def score(name, recognised):
        return CandidateScore(name, 20.0, 20.0, 1.0, recognised, True)

    run_a = [score(f"a/ep{i}.pt", r) for i, r in enumerate((0.2, 0.95, 0.3))]  # one spike
    run_b = [score(f"b/ep{i}.pt", r) for i, r in enumerate((0.7, 0.9, 0.9, 0.6))]  # steady
    ranked = sorted(smooth_over_runs(run_a + run_b + [score("alone.pt", 0.7)]), key=CandidateScore.rank_key,
                    reverse=True)
    assert ranked[0].name == "b/ep1.pt" and abs(ranked[0].smoothed - 2.5 / 3) < 1e-9
    assert {s.name: s.smoothed for s in ranked}["alone.pt"] == 0.7
    assert smooth_over_runs(run_a, neighbours=0)[1].smoothed == 0.95
