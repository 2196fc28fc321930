from pathlib import Path

import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.evaluation.evaluate import policy_runs
from policies.npst3.evaluation.judges import fit_judges
from policies.npst3.evaluation.seeds import evaluate_seeds, format_seeds, group_by_style, policy_files, seed_names
from policies.npst3.evaluation.shapes import evaluation_shapes
from policies.npst3.policy_file import load_policy
from policies.npst3.style_data import style_set
from tests.helpers import REPO

WEIGHTS = REPO / "policies" / "weights"
STYLES = ("happy", "calm", "sad", "angry")


def test_seeds_of_a_style_are_reported_with_their_median(tmp_path):
    (tmp_path / "run-a").mkdir()
    for name, source in (("calm-seed1.pt", "calm"), ("calm-seed2.pt", "calm"), ("run-a/sad-episode1.pt", "sad")):
        (tmp_path / name).write_bytes((WEIGHTS / f"{source}.pt").read_bytes())
    files = policy_files(tmp_path)
    assert [f.name for f in files] == ["calm-seed1.pt", "calm-seed2.pt", "sad-episode1.pt"]
    names = seed_names(tmp_path, files)
    assert list(names) == ["calm-seed1.pt", "calm-seed2.pt", "run-a/sad-episode1.pt"]  # a run's folder kept
    grouped = group_by_style({n: load_policy(f) for n, f in names.items()}, ("calm", "sad"))
    assert {s: len(v) for s, v in grouped.items()} == {"calm": 2, "sad": 1}
    main = {s: load_policy(WEIGHTS / f"{s}.pt") for s in STYLES}
    data = style_set(None, main["calm"].info["preset"], STYLES)
    judges = fit_judges({s: d.windows for s, d in data.items()})
    shapes = dict(list(evaluation_shapes(50).items())[:2])
    reference = {s: policy_runs(p, shapes, "ideal").windows for s, p in main.items()}
    seeds = evaluate_seeds(grouped, data, judges, reference, shapes, "ideal")
    calm = seeds["calm"]
    assert len(calm.seeds) == 2 and calm.spread("dtw")[1] == pytest.approx(0.0)  # the same file twice
    assert calm.median.name == "calm-seed1.pt"  # the same scores: file-name order decides, and says so
    assert calm.tied_with_median == ["calm-seed2.pt"] and seeds["sad"].tied_with_median == []
    assert all(0.0 <= v <= 1.0 for v in calm.seeds[0].diagonals.values())
    text = format_seeds(seeds, "ideal")
    assert "median seed" in text and "calm-seed1.pt (tied with calm-seed2.pt, chosen by file name)" in text
    assert "± 0%" in text and "run-a/sad-episode1.pt:" in text
    alone = evaluate_seeds({"sad": grouped["sad"]}, data, judges, {"sad": reference["sad"]}, shapes, "ideal")["sad"]
    assert set(alone.seeds[0].diagonals) == {"dtw", "laban", "geometry"}  # no forced choice with one style
    assert "nan" not in format_seeds({"sad": alone}, "ideal")
    with pytest.raises(ValueError, match="no policy files"):
        policy_files(_empty(tmp_path))
    with pytest.raises(FileNotFoundError):
        policy_files(tmp_path / "missing")


def _empty(root: Path) -> Path:
    folder = root / "empty"
    folder.mkdir()
    return folder
