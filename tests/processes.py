"""CPU time of processes and their trees, from ``/proc`` (Linux): for idle-CPU figures."""

from __future__ import annotations

import os
import time
from pathlib import Path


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
