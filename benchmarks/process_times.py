"""What a benchmark reads of a server's processes (Linux ``/proc``).

CPU seconds used and time spent waiting for a CPU.
"""

from __future__ import annotations

import os
from pathlib import Path


def cpu_seconds(pids: list[int]) -> float:
    """CPU seconds (user and system) processes ``pids`` have used."""
    ticks = 0
    for pid in pids:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        ticks += int(fields[11]) + int(fields[12])
    return ticks / os.sysconf("SC_CLK_TCK")


def run_queue_seconds(pids: list[int]) -> float:
    """Time the processes' threads spent runnable but waiting for a CPU (Linux schedstat)."""
    total = 0
    for pid in pids:
        for task in Path(f"/proc/{pid}/task").iterdir():
            try:
                total += int((task / "schedstat").read_text().split()[1])
            except (FileNotFoundError, IndexError, ValueError):
                continue  # a thread that ended, or no schedstat on this kernel
    return total / 1e9
