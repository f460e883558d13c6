"""Execution time and peak kernel memory of every notebook, each in a fresh kernel.

    python benchmarks/notebooks.py                 # all notebooks
    python benchmarks/notebooks.py 05 07           # only those whose names start with 05 or 07

Goals on a 2-core machine: every notebook under 60 s, the whole set under 5 minutes, and no
kernel above 1 GB of resident memory (Binder gives 1-2 GB). The figures are printed, not
asserted: timings move with the machine's load, so they are measured, not tested.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]
GOAL_SECONDS, GOAL_TOTAL_SECONDS, GOAL_MB = 60, 300, 1024


def peak_rss_mb(pid: int) -> float:
    """The process's high-water mark of resident memory (VmHWM), in MB (Linux)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def run(path: Path) -> tuple[float, float]:
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}})
    with client.setup_kernel():
        pid = client.km.provisioner.pid
        start = time.perf_counter()
        for index, cell in enumerate(nb.cells):
            client.execute_cell(cell, index)
        seconds = time.perf_counter() - start
        memory = peak_rss_mb(pid)
    return seconds, memory


def main() -> None:
    prefixes = sys.argv[1:]
    every = sorted((ROOT / "notebooks").glob("*.ipynb"))
    paths = [p for p in every if not prefixes or p.name.startswith(tuple(prefixes))]
    print(f"{'notebook':<32} {'seconds':>8} {'peak MB':>8}")
    total = 0.0
    worst_mb = 0.0
    for path in paths:
        seconds, mb = run(path)
        total += seconds
        worst_mb = max(worst_mb, mb)
        flag = "  (over goal)" if seconds > GOAL_SECONDS or mb > GOAL_MB else ""
        print(f"{path.name:<32} {seconds:>8.1f} {mb:>8.0f}{flag}", flush=True)
    print(f"{'total':<32} {total:>8.1f} {worst_mb:>8.0f}")
    print(f"goals: each < {GOAL_SECONDS} s, total < {GOAL_TOTAL_SECONDS} s, every kernel < {GOAL_MB} MB")


if __name__ == "__main__":
    main()
