"""The daemon's signal handler: one clean stop, then an exit at once, even when handlers nest."""
import logging
import signal
import threading

from service.daemon import StopOnSignal


def test_first_signal_stops_cleanly_and_a_second_exits_with_128_plus_its_number():
    stop, exits = threading.Event(), []
    handler = StopOnSignal(stop, exit_now=exits.append)
    handler(signal.SIGINT)
    assert stop.is_set() and exits == []
    handler(signal.SIGTERM)
    assert exits == [128 + signal.SIGTERM]


def test_a_handler_nested_inside_the_first_before_it_sets_stop_still_exits():
    # CPython can run the next pending handler inside the first one's logging call (seen on CI): the nested
    # one finds `stop` not yet set, so a check on `stop` alone would take it for a first signal.
    stop, exits = threading.Event(), []
    handler = StopOnSignal(stop, exit_now=exits.append)

    class NestSecondSignal(logging.Handler):
        def emit(self, record):
            if "SIGINT: stopping cleanly" in record.getMessage():
                handler(signal.SIGTERM)

    nest = NestSecondSignal()
    logger = logging.getLogger("service.daemon")
    logger.addHandler(nest)
    level = logger.level
    logger.setLevel(logging.INFO)
    try:
        handler(signal.SIGINT)
    finally:
        logger.removeHandler(nest)
        logger.setLevel(level)
    assert exits == [128 + signal.SIGTERM]
