"""Where the control process and the rest of the daemon run (``control.cpus``), on this machine's real CPUs."""

import os

import pytest

from service.teleop.placement import PlacementError, other_cpus, usable_cpus


def test_the_others_are_every_usable_cpu_but_the_loops():
    usable = usable_cpus()
    assert usable == set(os.sched_getaffinity(0))
    if len(usable) < 2:
        pytest.skip("one CPU: none to give the loop alone")
    loop_cpu = min(usable)
    assert other_cpus([loop_cpu]) == usable - {loop_cpu}


def test_a_cpu_this_process_may_not_use_or_none_left_is_refused_naming_the_key():
    usable = sorted(usable_cpus())
    with pytest.raises(PlacementError, match=r"'control.cpus' = \[4095\]: this process may run only on CPUs"):
        other_cpus([4095])
    with pytest.raises(PlacementError, match="leaves no CPU for the daemon and its policy worker"):
        other_cpus(usable)
