"""Which CPUs the control process runs on, and the daemon's other processes off them (``control.cpus``).

A loop that shares its CPU with Zenoh's threads, the recorder and the policy worker finds its caches
cold after each of them ran there; with CPUs of its own, only the loop touches them. Every thread of a
process is placed, not just the calling one: Zenoh's threads exist before the control process starts,
and threads and processes started later inherit the placement of the thread that starts them.
"""

from __future__ import annotations

import os


class PlacementError(RuntimeError):
    """``control.cpus`` names a CPU this process may not run on, or leaves none for the rest."""


def usable_cpus() -> set[int]:
    """The CPUs this process may run on (its affinity mask; a container's cpuset included)."""
    return set(os.sched_getaffinity(0))


def other_cpus(control_cpus: list[int]) -> set[int]:
    """The CPUs left for the daemon, Zenoh and the policy worker once the control process has its own."""
    usable = usable_cpus()
    wanted = set(control_cpus)
    if not wanted <= usable:
        raise PlacementError(f"config key 'control.cpus' = {sorted(wanted)}: this process may run only on CPUs "
                             f"{sorted(usable)}")
    rest = usable - wanted
    if not rest:
        raise PlacementError(f"config key 'control.cpus' = {sorted(wanted)} leaves no CPU for the daemon and its "
                             f"policy worker (usable: {sorted(usable)})")
    return rest


def place_process(cpus: set[int]) -> None:
    """Run every thread of this process on ``cpus`` from now on."""
    for task in os.listdir("/proc/self/task"):
        try:
            os.sched_setaffinity(int(task), cpus)
        except ProcessLookupError:  # the thread ended meanwhile
            pass
