"""The thesis' loss formulas written out by hand in numpy, independent of the code under test.

From the original code (``src/env/motion_ST_AE.py``), for windows of 50 samples in mm:
- features F: Conv1D 'same' + ReLU, MaxPooling1D(2), as (time 25, channels), divided by RT;
- content loss: mean((F_C - F_G)²); style loss: mean((F_S·F_Sᵀ - F_G·F_Gᵀ)²), a 25 x 25 Gram over time;
- L_p: mean over the axes of ((G_t - C_t) / RT)²; L_ep: the same at the last step;
- L_v: mean over the axes of ((|ΔG_t| - |ΔS_t|) / RT)², per axis;
- at a step where G holds n samples, C, S and G are cut to n samples and zero-padded.
"""

from __future__ import annotations

import numpy as np


def features(window_mm: np.ndarray, kernel: np.ndarray, bias: np.ndarray, rt: float) -> np.ndarray:
    """(time 25, channels): Conv1D 'same' + ReLU, then MaxPooling1D(2), by hand; kernel (width, 3, channels)."""
    width = kernel.shape[0]
    padded = np.vstack([np.zeros((width // 2, 3)), window_mm, np.zeros((width // 2, 3))])
    out = np.zeros((len(window_mm), kernel.shape[2]))
    for t in range(len(window_mm)):
        for k in range(width):
            out[t] += padded[t + k] @ kernel[k]
    out = np.maximum(out + bias, 0.0)
    return out.reshape(-1, 2, out.shape[1]).max(axis=1) / rt


def cut(window: np.ndarray, n: int) -> np.ndarray:
    out = np.zeros_like(window)
    out[:n] = window[:n]
    return out


def thesis_step_losses(content, style, generated, n, final, kernel, bias, rt=300.0) -> dict[str, float]:
    """Every term of the original reward once G holds ``n`` samples."""
    fc, fs, fg = (features(cut(x, n), kernel, bias, rt) for x in (content, style, generated))
    gram = lambda f: f @ f.T
    p = float(np.mean(((generated[n - 1] - content[n - 1]) / rt) ** 2))
    dg, ds = generated[n - 1] - generated[n - 2], style[n - 1] - style[n - 2]
    return {"content": float(np.mean((fc - fg) ** 2)), "style": float(np.mean((gram(fs) - gram(fg)) ** 2)),
            "p": p, "ep": p if final else 0.0, "v": float(np.mean(((np.abs(dg) - np.abs(ds)) / rt) ** 2))}


def thesis_reward(losses: dict[str, float], content=100.0, style=1.0, position=0.1, endpoint=1.0, velocity=20.0) -> float:
    """The thesis' weighted sum (Table 15 weights by default), negated."""
    return -(content * losses["content"] + style * losses["style"] + position * losses["p"]
             + endpoint * losses["ep"] + velocity * losses["v"])
