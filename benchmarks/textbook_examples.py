"""How long the book's Examples 6.6 and 6.7 take, and what they read (helpers.tabular, notebook 08b).

    python benchmarks/textbook_examples.py            # the book's sizes: 200 and 10,000 runs
    python benchmarks/textbook_examples.py --quick    # 50 and 2,000 runs

Prints, for each example:

* the wall time of the whole call and of each method's runs (all runs at once, vectorized), and,
  for comparison, the time of one run with one agent of the classes in ``helpers.tabular.methods``
  on the Gymnasium environment (``run_episodes``), which is what each vectorized run reproduces;
* the result's summary;
* the readings that ``helpers.tabular.examples`` documents, each with the bound it is held to
  and whether the run met it (at the book's sizes; ``--quick`` prints them for information).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from helpers.tabular import (
    DoubleQLearning,
    ExpectedSarsa,
    QLearning,
    Sarsa,
    TabularEnv,
    cliff_walking,
    make_cliff_env,
    maximization_bias,
    maximization_bias_mdp,
    run_episodes,
)


def one_run_seconds(make_env, make_agent, episodes: int, seed: int) -> float:
    """Wall time of one agent of the classes, trained on one environment."""
    env = make_env()
    agent = make_agent(np.random.default_rng(seed))
    start = time.perf_counter()
    run_episodes(env, agent, episodes, seed=seed)
    env.close()
    return time.perf_counter() - start


def report(checks: list[tuple[str, float, str, bool]], binding: bool) -> None:
    """Print the readings, their documented bounds and, at the book's sizes, whether each holds."""
    width = max(len(c[0]) for c in checks)
    print(f"\n{'reading':{width}}  {'measured':>9}  {'documented':<16} {'ok' if binding else '(quick: not held)'}")
    for name, value, bound, ok in checks:
        print(f"{name:{width}}  {value:9.3f}  {bound:<16} {('yes' if ok else 'NO') if binding else ''}")


def cliff(n_runs: int, binding: bool) -> None:
    print(f"=== Example 6.6, cliff walking: {n_runs} runs x 500 episodes per method ===")
    start = time.perf_counter()
    result = cliff_walking(seeds=range(n_runs))
    total = time.perf_counter() - start
    times = ", ".join(f"{m} {s:.2f} s" for m, s in result.seconds.items())
    print(f"whole call {total:.2f} s ({times})")
    for method in (QLearning, Sarsa, ExpectedSarsa):
        one = one_run_seconds(
            make_cliff_env, lambda rng, m=method: m(48, 4, alpha=0.5, gamma=1.0, epsilon=0.1, rng=rng), 500, 0
        )
        print(f"one {method.name} agent on CliffWalking-v1, 500 episodes: {one:.2f} s")
    print()
    print(result)
    q, sarsa, expected = (result.late_return(m)[0] for m in ("Q-learning", "SARSA", "Expected SARSA"))
    longest = max(int(result.lengths[m].max()) for m in result.methods)
    report(
        _held(
            [
                ("Q-learning, mean sum of rewards, last 100 episodes", q, "-55 to -45", -55 <= q <= -45),
                ("SARSA, the same", sarsa, "-31 to -23", -31 <= sarsa <= -23),
                ("Expected SARSA, the same", expected, "-23 to -18", -23 <= expected <= -18),
                ("SARSA minus Q-learning", sarsa - q, "> 15", sarsa - q > 15),
                ("Q-learning runs on the optimal edge path", result.share_on_edge("Q-learning"), "> 0.95", None),
                ("SARSA runs on the optimal edge path", result.share_on_edge("SARSA"), "0", None),
                ("SARSA runs off the edge", result.share_off_edge("SARSA"), "> 0.5", None),
                ("Expected SARSA runs off the edge", result.share_off_edge("Expected SARSA"), "> 0.9", None),
                ("longest episode, steps", longest, "< 5,000 (limit)", longest < 5000),
            ]
        ),
        binding,
    )


def _held(checks: list[tuple[str, float, str, bool | None]]) -> list[tuple[str, float, str, bool]]:
    """Decide the checks given as None from their bound's text: "> x", "< x" or "x"."""
    out = []
    for name, value, bound, ok in checks:
        if ok is None:
            text = bound.replace(",", "")
            if text.startswith(">"):
                ok = value > float(text[1:])
            elif text.startswith("<"):
                ok = value < float(text[1:])
            else:
                ok = value == float(text)
        out.append((name, value, bound, bool(ok)))
    return out


def bias(n_runs: int, binding: bool) -> None:
    print(f"\n=== Example 6.7, maximization bias: {n_runs:,} runs x 300 episodes per method ===")
    start = time.perf_counter()
    result = maximization_bias(seeds=range(n_runs))
    total = time.perf_counter() - start
    times = ", ".join(f"{m} {s:.2f} s" for m, s in result.seconds.items())
    print(f"whole call {total:.2f} s ({times}; the rest is making {2 * n_runs:,} random generators)")
    mdp = maximization_bias_mdp()
    for method in (QLearning, DoubleQLearning):
        one = one_run_seconds(
            lambda: TabularEnv(mdp, rng=np.random.default_rng([0, 1])),
            lambda rng, m=method: m(3, mdp.action_counts, alpha=0.1, gamma=1.0, epsilon=0.1, rng=rng),
            300,
            0,
        )
        print(f"one {method.name} agent, 300 episodes: {one:.3f} s")
    print()
    print(result)
    q, dq = "Q-learning", "Double Q-learning"
    peak, at = result.peak(q)
    report(
        _held(
            [
                ("Q-learning, highest share of left", peak, "> 0.85", None),
                ("Q-learning, episode of the highest share", at, "< 40", None),
                ("Q-learning, share at episode 50", result.share_at(q, 50), "> 0.6", None),
                ("Q-learning, share at episode 100", result.share_at(q, 100), "> 0.3", None),
                ("Q-learning, share over episodes 251-300", result.mean_share(q, 251, 300), "> 0.09", None),
                ("Double Q-learning, share at episode 50", result.share_at(dq, 50), "< 0.16", None),
                ("Double Q-learning, share over episodes 101-300", result.mean_share(dq, 101, 300), "< 0.1", None),
                ("Double Q-learning, share over episodes 251-300", result.mean_share(dq, 251, 300), "> 0.05", None),
            ]
        ),
        binding,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer runs (the readings are then not held)")
    args = parser.parse_args()
    cliff(50 if args.quick else 200, binding=not args.quick)
    bias(2_000 if args.quick else 10_000, binding=not args.quick)


if __name__ == "__main__":
    main()
