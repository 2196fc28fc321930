"""`npst review`: summarise a recording (its ``.partN`` segments too), or open it in the Rerun viewer."""

from __future__ import annotations

import argparse
import json
import logging
import os
import shutil
import subprocess
import sys
from pathlib import Path

log = logging.getLogger(__name__)


def handle(args: argparse.Namespace) -> int:
    from clients.review import format_summary, summarise

    path = Path(args.file)
    try:
        summary = summarise(path)
    except (OSError, ValueError) as error:
        log.error("cannot read %s: %s", path, error)
        return 1
    print(json.dumps(summary, indent=2) if args.json else format_summary(summary))
    if args.open:
        viewer = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            log.warning("no display here; open it elsewhere with: rerun %s", path)
            return 0
        subprocess.Popen([viewer, str(path)])
    return 0


def register(subparsers) -> None:
    parser = subparsers.add_parser("review", help="summarise a recording", description=__doc__.splitlines()[0])
    parser.add_argument("file", help="the .rrd file (its .partN segments are read too)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument("--open", action="store_true", help="also open it in the Rerun viewer")
    parser.set_defaults(handler=handle)
