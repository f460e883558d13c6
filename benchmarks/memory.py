"""Peak resident memory of a training run, each measured in a fresh process.

    python benchmarks/memory.py            # or: make bench

Each run happens in its own Python process (so imports count, as they do for a student), and
the figure is that process's peak resident set size (``ru_maxrss``). ``run_experiment`` trains the
course's agent on the compiled loop, so its figure includes numba (about 120 MB).
"""

from __future__ import annotations

import subprocess
import sys

RUNS = {
    "import helpers only": "import helpers",
    "run_experiment, tuned preset": (
        "import helpers; r = helpers.run_experiment(helpers.get_preset('tuned'), 0); assert r.evaluation.solved"
    ),
    "run_experiment, source preset": "import helpers; helpers.run_experiment(helpers.get_preset('source'), 0)",
}


def peak_mb(code: str) -> float:
    """Run ``code`` in a fresh interpreter and return its peak RSS in MB."""
    wrapper = f"{code}\nimport resource, sys\nsys.stdout.write(str(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss))"
    out = subprocess.run([sys.executable, "-c", wrapper], check=True, capture_output=True, text=True).stdout
    kib = int(out.strip().splitlines()[-1])  # Linux reports kilobytes
    return kib / 1024


def main() -> None:
    print(f"{'run':<36} {'peak RSS (MB)':>14}")
    for label, code in RUNS.items():
        print(f"{label:<36} {peak_mb(code):>14.1f}")


if __name__ == "__main__":
    main()
