"""The browser the explainer tests start, and the CPU time of processes from ``/proc`` (Linux)."""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

# Debian's Chromium, headless, on a machine with no network: without the background-networking
# flags its connection attempts are refused, many at a time.
CHROMIUM_FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]


def find_chromium():
    """``$HERMITE_CHROMIUM``, else Chromium on the PATH, else None."""
    named = os.environ.get("HERMITE_CHROMIUM")
    if named:
        return named
    for name in ("chromium", "chromium-browser"):
        found = shutil.which(name)
        if found:
            return found
    return None


def cpu_seconds(pids):
    """User and system CPU seconds of each live process in ``pids``: ``{pid: seconds}``."""
    seconds = {}
    for pid in pids:
        try:
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        seconds[pid] = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    return seconds


def cpu_shares(groups, window):
    """Share of one core each group of processes uses over the same ``window`` seconds.

    ``groups`` maps a name to process ids; processes that start or end inside the window are
    left out (their CPU time cannot be split).
    """
    pids = [pid for group in groups.values() for pid in group]
    before = cpu_seconds(pids)
    time.sleep(window)
    after = cpu_seconds(pids)
    alive = before.keys() & after.keys()
    return {
        name: sum(after[pid] - before[pid] for pid in group if pid in alive) / window
        for name, group in groups.items()
    }


def descendants(root):
    children = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                parent = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except OSError:
                continue
            children.setdefault(parent, []).append(int(entry.name))
    found, stack = [], [root]
    while stack:
        for child in children.get(stack.pop(), []):
            found.append(child)
            stack.append(child)
    return found
