"""The client side's defaults, in one place: the API's keyword defaults and the CLI's option defaults
both read them (kept free of imports so that ``npst --help`` stays fast)."""

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
"""Where a client connects, and a router listens, when given no endpoint (the daemon's default listen)."""
DEFAULT_ROBOT = "panda"
"""Robot name of the key prefix ``npst/<robot>/``; the paint and iron clients default to ``teo``."""
TEO_ROBOT = "teo"
QUERY_TIMEOUT_S = 2.0
"""Longest wait for the daemon's answer to a query (style)."""
DAEMON_WAIT_S = 10.0
"""Longest wait for the daemon's ``alive`` token before a client gives up."""
