"""The style worker's wait for its next request, on a real multiprocessing pipe."""

import multiprocessing
import threading
import time

from service.teleop.style_worker import next_request


def _pipe():
    return multiprocessing.get_context("spawn").Pipe()


def test_without_an_expected_request_it_just_reads():
    ours, theirs = _pipe()
    warms = []
    theirs.send("first")
    assert next_request(ours, None, 0.003, lambda: warms.append(1)) == "first"
    theirs.send("second")
    assert next_request(ours, time.monotonic(), 0.0, lambda: warms.append(1)) == "second"  # prewarm off
    assert warms == []


def test_a_request_that_comes_before_the_lead_is_answered_without_warming():
    ours, theirs = _pipe()
    warms = []
    theirs.send("early")
    assert next_request(ours, time.monotonic() + 10.0, 0.001, lambda: warms.append(1)) == "early"
    assert warms == []


def test_it_warms_once_then_waits_for_a_request_on_time_or_long_after():
    for delay_s in (0.002, 0.05):  # within the polling window, and after it (blocking again)
        ours, theirs = _pipe()
        warms, senders = [], []

        def warm():  # the request is sent only once the worker has warmed, whatever the machine's load
            warms.append(1)
            senders.append(threading.Timer(delay_s, theirs.send, args=("request",)))
            senders[-1].start()

        fallback = threading.Timer(5.0, theirs.send, args=("never warmed",))  # fail rather than hang
        fallback.start()
        started = time.monotonic()
        assert next_request(ours, started, 0.005, warm) == "request"
        assert warms == [1] and time.monotonic() - started >= delay_s
        fallback.cancel()
        senders[0].join()


def test_a_failing_warm_pass_does_not_lose_the_request():
    ours, theirs = _pipe()

    def failing_warm():
        theirs.send("request")
        raise ZeroDivisionError("a warm pass that fails")

    fallback = threading.Timer(5.0, theirs.send, args=("never warmed",))  # fail rather than hang
    fallback.start()
    assert next_request(ours, time.monotonic(), 0.005, failing_warm) == "request"
    fallback.cancel()
