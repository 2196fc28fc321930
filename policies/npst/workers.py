"""The bench's independent jobs (policy trainings, Algorithm 8 runs) spread over worker processes.

Every job seeds its own generators (:func:`~policies.npst.dqn.train_policy` from its policy seed,
:func:`~policies.npst.algorithm8.npst_run` from its run seed) and depends on nothing another job
does, so the results are the same, bit for bit, for any number of workers; only the wall time
changes. Workers are spawned (not forked), each with ``threads`` torch threads: the presets and
networks travel as arguments, never through module state.
"""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import torch
from torch import nn

from policies.npst.algorithm8 import Episode, npst_run
from policies.npst.dqn import load_or_train
from policies.npst.presets import Preset

MapFunction = Callable[..., Iterator[Any]]


def _set_threads(threads: int) -> None:
    torch.set_num_threads(threads)


@contextmanager
def job_pool(jobs: int, threads: int = 1) -> Iterator[ProcessPoolExecutor | None]:
    """A pool of ``jobs`` spawned workers, or None for ``jobs`` <= 1 (everything in this process)."""
    if jobs <= 1:
        yield None
        return
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(jobs, mp_context=context, initializer=_set_threads, initargs=(threads,)) as pool:
        yield pool


def pool_map(pool: ProcessPoolExecutor | None) -> MapFunction:
    """``map`` over the pool's workers (in order), or the builtin ``map`` without one."""
    return pool.map if pool is not None else map


def _train(preset: Preset, policy: str, seed: int, directory: Path) -> float:
    began = time.perf_counter()
    load_or_train(preset, policy, seed, directory, progress=False)
    return time.perf_counter() - began


def train_missing(pool: ProcessPoolExecutor, jobs: Iterable[tuple[Preset, str]], seed: int, directory: Path,
                  report: Callable[[str], None] = print) -> None:
    """Train (or find) each (preset, policy) in the pool, the longest first; reports each as it ends.

    The grid styles never reach the target, so their episodes run all ``max_steps`` steps and take
    about twice the updates of the others: started first, they share the workers evenly.
    """
    ordered = sorted(jobs, key=lambda job: not _runs_to_the_cap(*job))  # stable: otherwise in the given order
    futures = {pool.submit(_train, preset, policy, seed, directory): (preset, policy) for preset, policy in ordered}
    for future in as_completed(futures):
        preset, policy = futures[future]
        report(f"  {preset.task}/{policy} ({preset.name}, seed {seed}): ready after {future.result():.0f} s")


def _runs_to_the_cap(preset: Preset, policy: str) -> bool:
    """Whether every training episode lasts ``max_steps`` (the grid styles: they never reach the target)."""
    return preset.task == "grid" and policy != "content"


def _npst_episode(preset: Preset, content: nn.Module, style: nn.Module, seed: int, label: str,
                  keep_frames: bool) -> Episode:
    return npst_run(preset, content, style, seed, label, keep_frames)[0]


def npst_episodes(map_function: MapFunction, preset: Preset, content: nn.Module, style: nn.Module,
                  seeds: list[int], label: str, keep_frames: int) -> list[Episode]:
    """One Algorithm 8 run per seed (the first ``keep_frames`` keep their frames), through ``map_function``."""
    n = len(seeds)
    return list(map_function(_npst_episode, [preset] * n, [content] * n, [style] * n, seeds, [label] * n,
                             [i < keep_frames for i in range(n)]))
