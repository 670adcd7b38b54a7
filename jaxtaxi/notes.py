"""Notes on stderr: what a long command is doing (never on stdout, which holds results and
``--json``)."""

from __future__ import annotations

import sys


def note(message: str) -> None:
    """Print ``message`` on stderr at once (flushed, so it shows before a long step)."""
    print(message, file=sys.stderr, flush=True)
