import os
import signal

import pytest

os.environ.setdefault("RERUN_ANALYTICS", "0")


@pytest.fixture()
def restore_signals():
    """Put back the SIGINT/SIGTERM handlers a daemon's wait() installed in this process."""
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    yield
    for signum, handler in saved.items():
        signal.signal(signum, handler)
