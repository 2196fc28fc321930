"""The paced loop every mode runs in: real sleeps on the monotonic clock, a small mode that counts its steps."""

import threading
import time

import pytest

from service.pacing import PacedLoop

PERIOD = 0.002


class CountingMode:
    """A mode whose tick raises from tick ``fail_at`` on, and whose hold step may raise too."""

    def __init__(self, fail_at: int | None = None, hold_fails: bool = False) -> None:
        self.fail_at = fail_at
        self.hold_fails = hold_fails
        self.ticks = 0
        self.holds = 0
        self.faults: list[tuple[str, str]] = []

    @property
    def faulted(self) -> bool:
        return bool(self.faults)

    def tick(self) -> None:
        self.ticks += 1
        if self.fail_at is not None and self.ticks >= self.fail_at:
            raise ValueError("simulated tick bug")

    def hold_on_fault(self) -> None:
        self.holds += 1
        if self.hold_fails:
            raise RuntimeError("simulated brake bug")

    def fault(self, reason: str, detail: str = "") -> None:
        self.faults.append((reason, detail))


def run_for(loop: PacedLoop, mode: CountingMode, seconds: float) -> threading.Event:
    stop = threading.Event()
    runner = threading.Thread(target=loop.run, args=(stop, mode))
    runner.start()
    time.sleep(seconds)
    stop.set()
    runner.join(5.0)
    assert not runner.is_alive()
    return stop


def test_ticks_at_the_period_and_starts_its_clock_when_it_runs():
    loop = PacedLoop(PERIOD)
    mode = CountingMode()
    time.sleep(0.3)  # a mode getting ready after building its loop: neither late ticks nor a slow start
    run_for(loop, mode, 0.3)
    assert 0.3 / PERIOD * 0.8 <= mode.ticks <= 0.3 / PERIOD * 1.1
    assert loop.real_time_factor > 0.8
    assert mode.holds == 0 and not mode.faulted


@pytest.mark.parametrize("spin", [False, True])
def test_a_spinning_clock_keeps_the_same_period_and_holds_its_cpu_while_a_sleeping_one_frees_it(spin):
    loop = PacedLoop(PERIOD, spin=spin)
    mode = CountingMode()
    stop = threading.Event()
    cpu: list[float] = []

    def run() -> None:
        started = time.thread_time()
        loop.run(stop, mode)
        cpu.append(time.thread_time() - started)

    runner = threading.Thread(target=run)
    runner.start()
    time.sleep(0.4)
    stop.set()
    runner.join(5.0)
    assert 0.4 / PERIOD * 0.8 <= mode.ticks <= 0.4 / PERIOD * 1.1
    if spin:
        assert cpu[0] > 0.2  # busy about the whole time (less only if the machine gives it less)
    else:
        assert cpu[0] < 0.1  # 200 ticks of nothing


def test_a_tick_that_raises_faults_the_mode_once_and_the_hold_step_runs_from_then_on():
    loop = PacedLoop(PERIOD)
    mode = CountingMode(fail_at=10)
    run_for(loop, mode, 0.2)
    assert mode.ticks == 10  # no tick after the one that raised
    assert mode.holds > 30
    ((reason, detail),) = mode.faults
    assert reason == "control tick failed: ValueError('simulated tick bug')"
    assert "Traceback" in detail and "simulated tick bug" in detail


def test_a_fault_from_another_thread_switches_to_the_hold_step():
    loop = PacedLoop(PERIOD)
    mode = CountingMode()
    stop = threading.Event()
    runner = threading.Thread(target=loop.run, args=(stop, mode))
    runner.start()
    time.sleep(0.05)
    mode.fault("another thread failed")
    time.sleep(0.01)  # the tick that may have begun before the fault ends
    ticks = mode.ticks
    time.sleep(0.1)
    stop.set()
    runner.join(5.0)
    assert mode.ticks == ticks and mode.holds > 20


def test_a_hold_step_that_raises_ends_the_loop_with_its_error():
    loop = PacedLoop(PERIOD)
    mode = CountingMode(fail_at=1, hold_fails=True)
    with pytest.raises(RuntimeError, match="simulated brake bug"):
        loop.run(threading.Event(), mode)
    assert mode.holds == 1 and len(mode.faults) == 1


def test_nothing_runs_once_stop_is_set():
    loop = PacedLoop(PERIOD)
    mode = CountingMode()
    stop = threading.Event()
    stop.set()
    loop.run(stop, mode)
    assert mode.ticks == 0 and loop.overruns == 0
