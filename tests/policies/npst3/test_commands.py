"""The `npst train`, `npst train-ae` and `npst eval styles` handlers, called directly."""

import argparse
import json

import numpy as np
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from clients.commands import eval_styles, train, train_ae
from policies.npst3.autoencoder import Autoencoder, save_autoencoder
from policies.npst3.networks import Actor
from policies.npst3.policy_file import load_policy, save_policy
from policies.npst3.presets import CPU


def _parser():
    parser = argparse.ArgumentParser(prog="npst")
    sub = parser.add_subparsers(dest="command")
    for module in (train, train_ae, eval_styles):
        module.register(sub)
    return parser


def logged(caplog) -> str:
    """The messages logged since the last call (the commands report errors through logging)."""
    text = caplog.text
    caplog.clear()
    return text


def _run(*argv):
    args = _parser().parse_args(list(argv))
    return args.handler(args)


def test_train_from_a_style_file(tmp_path, capsys, caplog):
    save_autoencoder(Autoencoder(channels=8), tmp_path / "ae.pt")
    t = np.arange(0, 12, 0.05)
    demo = tmp_path / "demo.csv"
    demo.write_text("t,x,y,z\n" + "\n".join(f"{v},{0.2 * np.sin(3 * v)},{0.1 * v},0" for v in t))
    code = _run("train", "--style-file", str(demo), "--name", "proud", "--steps", "98", "--seed", "4",
                "--set", "offset_limit_mm=25", "--weights", str(tmp_path / "w"), "--checkpoints", str(tmp_path / "ck"), "--runs", str(tmp_path / "r"),
                "--autoencoder", str(tmp_path / "ae.pt"), "--no-progress", "--device", "cpu")
    assert code == 0
    meta = json.loads((tmp_path / "w" / "proud.json").read_text())
    assert meta["style"] == "proud" and meta["steps"] == 98 and meta["seed"] == 4 and "demo.csv" in meta["data"]
    assert "content_mean_mm" in meta["evaluation"] and meta["preset"] == "cpu+offset_limit_mm=25"
    assert load_policy(tmp_path / "w" / "proud.pt").offset_limits_mm[0] == 25.0
    assert "wrote" in capsys.readouterr().out


def test_train_argument_errors(tmp_path, capsys, caplog):
    assert _run("train", "--style-file", str(tmp_path / "x.csv")) == 2
    assert "--name" in logged(caplog)
    assert _run("train", "--style", "proud", "--autoencoder", str(tmp_path / "ae.pt")) == 2
    assert _run("train", "--style", "calm", "--preset", "gpu") == 2
    assert "unknown preset" in logged(caplog)
    assert _run("train", "--style", "calm", "--set", "offset_limit=25") == 2
    assert "unknown preset field 'offset_limit'" in logged(caplog)


def test_train_ae_with_motion_file(tmp_path, capsys, caplog):
    t = np.arange(0, 20, 0.01)
    np.save(tmp_path / "m.npy", np.stack([t, np.sin(t), np.cos(t), 0 * t], axis=1))
    assert _run("train-ae", "--epochs", "1", "--motion", str(tmp_path / "m.npy"), "--out", str(tmp_path / "ae.pt"),
                "--no-progress") == 0
    assert (tmp_path / "ae.pt").is_file() and "m.npy" not in logged(caplog)


def test_eval_styles_prints_confusion_and_updates_metadata(tmp_path, capsys, caplog):
    net = Autoencoder(channels=8)
    for style in ("happy", "calm", "sad", "angry"):
        save_policy(tmp_path / f"{style}.pt", Actor(CPU), CPU, style, net, {"seed": 0})
    code = _run("eval", "styles", "--weights", str(tmp_path), "--steps", "60", "--json", str(tmp_path / "r.json"),
                "--update-metadata")
    assert code == 0
    out = capsys.readouterr().out
    assert "Figure 28" in out and "procedural demonstrations" in out
    assert "recognised" in json.loads((tmp_path / "calm.json").read_text())["evaluation"]
    assert json.loads((tmp_path / "r.json").read_text())["styles"] == ["happy", "calm", "sad", "angry"]
    assert _run("eval", "styles", "--weights", str(tmp_path), "--steps", "60", "--validation", "--styles", "calm") == 0
    out = capsys.readouterr().out
    assert "validation shapes" in out and "may answer no style" in out
    assert _run("eval", "styles", "--weights", str(tmp_path), "--steps", "60", "--closed-set", "--strengths",
                "--json", str(tmp_path / "closed.json")) == 0
    assert "closed set: every window given its nearest style" in capsys.readouterr().out
    closed = json.loads((tmp_path / "closed.json").read_text())
    assert closed["judge_columns"][-1] == "none"
    assert all(row[-1] == 0 for kind in ("held_out", "policies") for m in closed["judges"][kind].values() for row in m)
    before = (tmp_path / "calm.json").read_text()
    assert _run("eval", "styles", "--weights", str(tmp_path), "--validation", "--update-metadata") == 2
    assert "drop --validation" in logged(caplog)
    assert _run("eval", "styles", "--weights", str(tmp_path), "--steps", "10") == 2
    assert "at least 50" in logged(caplog)
    assert (tmp_path / "calm.json").read_text() == before
    (tmp_path / "sad.pt").unlink()
    assert _run("eval", "styles", "--weights", str(tmp_path)) == 2
    assert "sad.pt" in logged(caplog)


def test_eval_reuses_an_existing_eval_command():
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers()
    other = sub.add_parser("eval")
    other.add_subparsers(dest="eval_target").add_parser("cgda")
    eval_styles.register(sub)
    assert parser.parse_args(["eval", "styles"]).handler is eval_styles.run_eval_styles


def test_eval_select_installs_the_best_candidate(tmp_path, capsys, caplog):
    net = Autoencoder(channels=8)
    for seed in (1, 2):
        torch.manual_seed(seed)
        save_policy(tmp_path / "runs" / f"calm-{seed}.pt", Actor(CPU), CPU, "calm", net, {"seed": seed})
    save_policy(tmp_path / "other" / "sad.pt", Actor(CPU), CPU, "sad", net, {"seed": 3})
    installed = tmp_path / "weights"
    assert _run("eval", "select", "--style", "calm", str(tmp_path / "runs"), "--steps", "60",
                "--install", str(installed)) == 0
    out = capsys.readouterr().out
    assert "best:" in out and "calm-1.pt" in out and "calm-2.pt" in out
    meta = json.loads((installed / "calm.json").read_text())
    assert meta["selection"]["candidates"] == 2 and meta["selection"]["chosen"] in ("calm-1.pt", "calm-2.pt")
    assert meta["seed"] == int(meta["selection"]["chosen"][5]) and load_policy(installed / "calm.pt").info["style"] == "calm"

    assert _run("eval", "select", "--style", "calm", str(tmp_path / "other"), "--install", str(installed)) == 2
    assert "not calm policies" in logged(caplog)
    (tmp_path / "empty").mkdir()
    assert _run("eval", "select", "--style", "calm", str(tmp_path / "empty")) == 2
    assert "no candidate" in logged(caplog)
    assert _run("eval", "select", "--style", "calm", str(tmp_path / "missing.pt")) == 2
    assert "missing.pt" in logged(caplog)
    assert _run("eval", "select", "--style", "calm", str(tmp_path / "runs"), "--max-content-mm", "-1") == 1
    assert "nothing installed" in logged(caplog)
    assert json.loads((installed / "calm.json").read_text()) == meta


def test_eval_gate_keeps_the_shipped_set_on_a_tie_and_refuses_bad_candidates(tmp_path, capsys, caplog):
    net = Autoencoder(channels=8)
    shipped, same, other = tmp_path / "shipped", tmp_path / "same", tmp_path / "other"
    for index, style in enumerate(("happy", "calm", "sad", "angry")):
        torch.manual_seed(index)
        save_policy(shipped / f"{style}.pt", Actor(CPU), CPU, style, net, {"seed": index})
    same.mkdir()
    (same / "sad.pt").write_bytes((shipped / "sad.pt").read_bytes())
    # the same file again: the evaluation is deterministic, so the figures tie and the shipped set stays
    assert _run("eval", "gate", str(same), "--weights", str(shipped), "--steps", "60",
                "--json", str(tmp_path / "gate.json")) == 1
    out = capsys.readouterr().out
    assert "NOT met: judges' mean" in out and "(sad replaced) does not replace" in out
    assert "open-set judges (reject_quantile 0.95)" in out
    report = json.loads((tmp_path / "gate.json").read_text())
    assert report["verdict"]["replaces"] is False and report["shipped"] == report["candidate"]

    torch.manual_seed(7)
    save_policy(other / "sad.pt", Actor(CPU), CPU, "sad", net, {"seed": 7})
    code = _run("eval", "gate", str(other), "--weights", str(shipped), "--steps", "60", "--closed-set")
    out = capsys.readouterr().out
    verdict = out.splitlines()[-1]
    assert "closed-set judges" in out
    assert (code, verdict.endswith("REPLACES the shipped set")) in ((0, True), (1, False))

    (tmp_path / "empty").mkdir()
    assert _run("eval", "gate", str(tmp_path / "empty"), "--weights", str(shipped)) == 2
    assert "no policy of any style" in logged(caplog)
    assert _run("eval", "gate", str(tmp_path / "missing"), "--weights", str(shipped)) == 2
    assert "not a folder" in logged(caplog)
    (tmp_path / "mislabelled").mkdir()
    (tmp_path / "mislabelled" / "sad.pt").write_bytes((shipped / "calm.pt").read_bytes())
    assert _run("eval", "gate", str(tmp_path / "mislabelled"), "--weights", str(shipped)) == 2
    assert "is a calm policy" in logged(caplog)
    assert _run("eval", "gate", str(same), "--weights", str(shipped), "--steps", "10") == 2
    assert "at least 50" in logged(caplog)
