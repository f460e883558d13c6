"""Training-loop throughput against the bare environment, measured in the same run.

    python benchmarks/training_speed.py            # or: make bench

Prints steps per second for:

* the bare environment: ``gym.make("CartPole-v1")`` stepping random actions (the ceiling any
  agent loop can reach, since every loop must step the same environment);
* the course's ``helpers.train`` at the original tutorial's settings and at the tuned preset;
* the training inside ``helpers.run_experiment``, which for the course's own agent runs the
  compiled loop of ``train_agents`` with one agent (``train``'s numbers, several times faster);
* the original tutorial's own loop, ported to the Gymnasium 1.x API and nothing else changed
  (``np.digitize`` per element, tuple indexing, ``np.argmax``), at the original tutorial's settings;

and each as a ratio to the bare environment. Each figure is the median of several repeats, so
a noisy machine moves all of them together and the ratios stay comparable.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

from helpers import create_bins, get_preset, make_env, run_experiment, train


def bare_env(steps: int, seed: int) -> float:
    """Random actions, resets included; returns steps per second."""
    env = gym.make("CartPole-v1")
    env.action_space.seed(seed)
    env.reset(seed=seed)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def course_loop(preset: str, episodes: int, seed: int) -> float:
    config = get_preset(preset)
    agent = config.make_agent(np.random.default_rng(seed))
    result = train(make_env(config.env_id), agent, episodes=episodes, seed=seed, max_steps=config.max_steps)
    return result.steps_per_second


def compiled_loop(preset: str, seed: int) -> float:
    """run_experiment's training (the compiled loop), its throughput as TrainingResult reports it."""
    return run_experiment(get_preset(preset), seed).training.steps_per_second


# ---------------------------------------------------------------------------------------------
# The original tutorial's code, sections 2-4, with only the Gymnasium 1.x API and an explicit rng.
def _source_discretize_state(state, bins):
    discrete_state = []
    for i in range(len(state)):
        index = np.digitize(state[i], bins[i]) - 1
        index = min(max(index, 0), len(bins[i]) - 1)
        discrete_state.append(index)
    return tuple(discrete_state)


class _SourceAgent:
    def __init__(
        self,
        state_bins,
        action_size,
        rng,
        learning_rate=0.1,
        gamma=0.99,
        epsilon=1.0,
        epsilon_decay=0.995,
        epsilon_min=0.01,
    ):
        self.q_table = np.zeros(state_bins + (action_size,))
        self.action_size, self.rng = action_size, rng
        self.alpha, self.gamma, self.epsilon = learning_rate, gamma, epsilon
        self.epsilon_decay, self.epsilon_min = epsilon_decay, epsilon_min

    def choose_action(self, state):
        if self.rng.random() < self.epsilon:
            return int(self.rng.integers(self.action_size))
        return int(np.argmax(self.q_table[state]))

    def update_q_value(self, state, action, reward, next_state, done):
        best_next_action = np.argmax(self.q_table[next_state])
        td_target = reward + self.gamma * self.q_table[next_state + (best_next_action,)] * (1 - int(done))
        td_error = td_target - self.q_table[state + (action,)]
        self.q_table[state + (action,)] += self.alpha * td_error

    def decay_epsilon(self):
        if self.epsilon > self.epsilon_min:
            self.epsilon *= self.epsilon_decay


def source_loop(episodes: int, seed: int, max_steps_per_episode: int = 200) -> float:
    env = gym.make("CartPole-v1")
    bins = create_bins(10)
    agent = _SourceAgent(tuple(len(b) for b in bins), 2, np.random.default_rng(seed))
    steps = 0
    start = time.perf_counter()
    for episode in range(episodes):
        state, _ = env.reset(seed=seed if episode == 0 else None)
        discrete_state = _source_discretize_state(state, bins)
        for _ in range(max_steps_per_episode):
            action = agent.choose_action(discrete_state)
            next_state, reward, terminated, truncated, _ = env.step(action)
            next_discrete_state = _source_discretize_state(next_state, bins)
            agent.update_q_value(discrete_state, action, reward, next_discrete_state, terminated)
            discrete_state = next_discrete_state
            steps += 1
            if terminated or truncated:
                break
        agent.decay_epsilon()
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=3, help="repeats per figure (median is shown)")
    parser.add_argument("--episodes", type=int, default=2000, help="training episodes at the source settings")
    args = parser.parse_args()

    runs: dict[str, list[float]] = {
        "bare": [],
        "course-source": [],
        "course-tuned": [],
        "compiled-tuned": [],
        "source-loop": [],
    }
    compiled_loop("tuned", seed=99)  # compiles the loop (or loads it from numba's cache) outside the timing
    for r in range(args.repeats):
        # Interleaved, so that a slow moment on the machine hits every loop alike.
        runs["bare"].append(bare_env(200_000, seed=r))
        runs["course-source"].append(course_loop("source", args.episodes, seed=r))
        runs["course-tuned"].append(course_loop("tuned", get_preset("tuned").episodes, seed=r))
        runs["compiled-tuned"].append(compiled_loop("tuned", seed=r))
        runs["source-loop"].append(source_loop(args.episodes, seed=r))
    bare = statistics.median(runs["bare"])
    labels = {
        "bare": 'bare gym.make("CartPole-v1"), random actions',
        "course-source": "helpers.train, source settings",
        "course-tuned": "helpers.train, tuned preset",
        "compiled-tuned": "run_experiment's compiled loop, tuned preset",
        "source-loop": "original tutorial's loop, ported",
    }
    print(f"{'loop':<48} {'steps/s':>10} {'ratio to bare':>14}")
    for key, label in labels.items():
        value = statistics.median(runs[key])
        print(f"{label:<48} {value:>10,.0f} {value / bare:>14.2f}")
    print(f"(median of {args.repeats} repeats; numpy {np.__version__}, gymnasium {gym.__version__})")


if __name__ == "__main__":
    main()
