"""Many agents at once: throughput, memory and the time of the course's multi-seed experiments.

    python benchmarks/vector_speed.py            # all of it, about three minutes
    python benchmarks/vector_speed.py --quick    # throughput only

Prints:

* **Throughput** at N = 100 and N = 1000 agents: ``helpers.train_agents`` in agent-steps per
  second (training only, evaluations left out), and the bare vector environment
  ``gym.make_vec("CartPole-v1", num_envs=N, vectorization_mode="vector_entry_point")`` stepping
  random actions at the same N, in the same run, the actions drawn two ways (the space's
  ``sample()`` and ``rng.integers``); the ratios of the trainer to each are the figures to watch.
  Each figure is the median of several interleaved repeats.
* **Memory**: the peak resident memory of a 1000-agent run with the full evaluation protocol,
  measured in a fresh process.
* **Experiments**: the tuned preset on 100 seeds (100,000 steps each, evaluated every 2,000) and
  notebook 08a's two sweeps, 27 settings x 20 seeds and 7 values of gamma x 20 seeds, trained in
  one batch with ``sweep_grids``, with their wall times and verdicts.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time

import numpy as np

from helpers import get_preset, make_vector_env, train_agents
from helpers.sweeps import sweep_grids


def bare_vector_env(n: int, steps: int, seed: int, actions: str) -> float:
    """Random actions on the vector env (it resets finished copies itself); agent-steps per second.

    ``actions="sample"`` draws them with ``env.action_space.sample()``, Gymnasium's random agent
    (as benchmarks/training_speed.py does for one env); ``"integers"`` with ``rng.integers``.
    """
    env = make_vector_env("CartPole-v1", n)
    rng = np.random.default_rng(seed)
    env.action_space.seed(seed)
    env.reset(seed=seed)
    start = time.perf_counter()
    if actions == "sample":
        for _ in range(steps):
            env.step(env.action_space.sample())
    else:
        for _ in range(steps):
            env.step(rng.integers(0, 2, n))
    elapsed = time.perf_counter() - start
    env.close()
    return n * steps / elapsed


def trainer(n: int, steps: int, seed: int) -> float:
    """The tuned preset's agents, training only; agent-steps per second."""
    seeds = range(seed, seed + n)
    result = train_agents(get_preset("tuned"), seeds, training_steps=steps, eval_every=None, eval_episodes=1)
    return result.steps_per_second


def peak_memory_mb(n: int, steps: int) -> float:
    """Peak resident memory of an n-agent run in a fresh interpreter, in MB."""
    code = (
        "import resource, json\n"
        "from helpers import get_preset, train_agents\n"
        f"r = train_agents(get_preset('tuned'), range({n}), training_steps={steps}, eval_every=2000)\n"
        "print(json.dumps(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    return float(json.loads(out.strip().splitlines()[-1]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="throughput only")
    args = parser.parse_args()

    from helpers.vectorized import _libm_matches_numpy

    path = (
        "the whole loop compiled"
        if _libm_matches_numpy()
        else "one vector step at a time (math.cos is not np.cos here)"
    )
    print(f"train_agents on this machine: {path}")
    print("Throughput in agent-steps per second (median of interleaved repeats)")
    print(f"{'agents':>7} {'bare, sample()':>15} {'bare, integers':>15} {'train_agents':>13} {'ratios':>12}")
    for n, steps in ((100, 20_000), (1000, 4_000)):
        sampled, drawn, ours = [], [], []
        for r in range(args.repeats):
            sampled.append(bare_vector_env(n, steps, seed=r, actions="sample"))
            drawn.append(bare_vector_env(n, steps, seed=r, actions="integers"))
            ours.append(trainer(n, steps, seed=r))
        a, b, o = statistics.median(sampled), statistics.median(drawn), statistics.median(ours)
        print(f"{n:>7} {a:>15,.0f} {b:>15,.0f} {o:>13,.0f} {o / a:>5.2f} {o / b:>6.2f}")
    if args.quick:
        return

    print("\nMemory")
    peak = peak_memory_mb(1000, 100_000)
    print(f"1000 agents, 100,000 steps each, evaluated every 2,000: peak {peak:,.0f} MB resident")

    print("\nThe tuned preset on 100 seeds (100,000 steps each, evaluated every 2,000)")
    result = train_agents(get_preset("tuned"), range(100), training_steps=100_000, eval_every=2000)
    print(result)
    print(
        f"training {result.wall_time_s - result.evaluation_time_s:.1f} s, evaluation {result.evaluation_time_s:.1f} s "
        f"({result.evaluation_steps:,} evaluation steps)"
    )

    print("\nNotebook 08a's sweeps in one batch: 27 settings x 20 seeds and 7 gammas x 20 seeds (100,000 steps each)")
    grid = {
        "bins": [(1, 1, 4, 6), (1, 1, 6, 8), (1, 1, 8, 12)],
        "learning_rate": [0.1, 0.5, 1.0],
        "schedule": [
            {"epsilon_schedule": "exponential", "epsilon_decay": 0.9},
            {"epsilon_schedule": "exponential", "epsilon_decay": 0.97},
            {"epsilon_schedule": "linear", "epsilon_decay_episodes": 100},
        ],
    }
    gammas = {"gamma": [0.8, 0.9, 0.95, 0.99, 0.995, 0.999, 1.0]}
    start = time.perf_counter()
    swept, gamma_swept = sweep_grids(get_preset("tuned"), [grid, gammas], seeds=range(20))
    print(f"{time.perf_counter() - start:.1f} s; best cell: {swept.best()}")
    print(gamma_swept.table())


if __name__ == "__main__":
    main()
