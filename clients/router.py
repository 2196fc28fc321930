"""``npst router``: a Zenoh router for a network of daemons and clients on several hosts.

Zenoh does the routing; this only opens a session in router mode (the same ``--zenoh-config`` as
the daemon's, so TLS and access control apply here too) and holds it until SIGINT or SIGTERM.
"""

from __future__ import annotations

import logging
import signal
import threading

import zenoh

from service.bus import zenoh_config
from service.config import ZenohConfig

log = logging.getLogger(__name__)


def router_config(listen: list[str], connect: list[str], config_file: str | None) -> zenoh.Config:
    # "router" is left out of ZenohConfig.mode on purpose (a daemon or client never routes); only here.
    return zenoh_config(ZenohConfig(mode="router", listen=listen,  # type: ignore[arg-type]
                                    connect=connect, config_file=config_file))


def run_router(listen: list[str], connect: list[str], config_file: str | None, duration: float | None) -> int:
    session = zenoh.open(router_config(listen, connect, config_file))
    stop = threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.set())
    print(f"npst router: routing on {', '.join(listen) or 'the config file endpoints'}", flush=True)
    try:
        stop.wait(duration)
    finally:
        session.close()
    log.info("stopped")
    return 0
