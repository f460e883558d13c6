"""The book's Examples 6.6 and 6.7, hundreds or thousands of runs at once (notebook 08b).

* **Cliff walking** (Example 6.6, :func:`cliff_walking`), on Gymnasium's ``CliffWalking-v1``: SARSA
  learns to keep away from the cliff and earns more while it learns; Q-learning learns the optimal
  path along the edge, and falls off now and then because it explores on the way.
* **Maximization bias** (Example 6.7 and Figure 6.5, :func:`maximization_bias`): Q-learning goes
  "left" into a losing state far more often than it should, Double Q-learning hardly at all.

The book averages over many runs (hundreds in 6.6, 10,000 in 6.7), and one agent on its own takes
seconds for one run of the cliff walk. The runs here are vectorized: every run's state, action and
table sit in NumPy arrays, and each step moves all of them at once, with exactly the rules of the
classes in :mod:`helpers.tabular.methods` (the same target and choice functions, the same random
numbers). So run ``i`` gives, number for number, what one agent gives on its own with
``rng=np.random.default_rng(seeds[i])`` in the loop of :func:`run_episodes`:

* the agent's random numbers come from ``np.random.default_rng(seeds[i])``, two per decision and,
  for Double Q-learning, one per update;
* the rewards' noise in Example 6.7 from ``np.random.default_rng([seeds[i], 1])``, a stream of its
  own (the agent's and the environment's numbers must not be the same ones).

Both environments are small tables, :class:`TabularMDP`: cliff walking's is read from
Gymnasium's own environment (``env.unwrapped.P``), and a test checks that it reproduces
``env.step`` for every state and action.
"""

from __future__ import annotations

import itertools
import math
import numbers
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from helpers._validation import check_int, check_number, check_rng, check_seed
from helpers.tabular.methods import (
    DoubleQLearning,
    ExpectedSarsa,
    QLearning,
    Sarsa,
    TabularAgent,
    double_q_target,
    epsilon_greedy_action,
    expected_sarsa_target,
    q_learning_target,
    sarsa_target,
)

__all__ = [
    "CLIFF_ENV_ID",
    "CLIFF_MAX_STEPS",
    "CLIFF_SHAPE",
    "METHODS",
    "CliffWalkingResult",
    "EpisodeLog",
    "GreedyPath",
    "MaximizationBiasResult",
    "TabularEnv",
    "TabularMDP",
    "cliff_grid",
    "cliff_walking",
    "cliff_walking_mdp",
    "greedy_path",
    "make_cliff_env",
    "maximization_bias",
    "maximization_bias_mdp",
    "run_episodes",
]

#: Gymnasium's cliff-walking environment (v1 has no time limit of its own).
CLIFF_ENV_ID = "CliffWalking-v1"
#: The grid: 4 rows, 12 columns; state = row * 12 + column, the start 36 bottom left, the goal 47
#: bottom right, the cliff the 10 cells between them.
CLIFF_SHAPE = (4, 12)
#: The time limit of a cliff-walking episode. The book has none, and learning at its settings stays
#: well under it (the longest of the 3 x 200 x 500 episodes of :func:`cliff_walking`'s defaults:
#: 2,488 steps, an early SARSA one). But a bad setting must not walk for ever: Double Q-learning
#: with gamma = 0.9, for one, can settle on a plateau where every estimate is -1 / (1 - gamma) = -10,
#: the value of walking for ever, and then wanders for thousands of steps.
CLIFF_MAX_STEPS = 5_000
#: The methods :func:`cliff_walking` and :func:`maximization_bias` can run (the vectorized rules
#: are written for these four classes, not for subclasses of them).
METHODS: tuple[type[TabularAgent], ...] = (QLearning, Sarsa, ExpectedSarsa, DoubleQLearning)

# The arrows of the four CliffWalking actions, for cliff_grid.
_ARROWS = "^>v<"  # 0 up, 1 right, 2 down, 3 left


# =============================================================================================
# The environments as tables
# =============================================================================================
@dataclass(frozen=True, eq=False)
class TabularMDP:
    """A small MDP as arrays: deterministic moves, rewards with a mean and a spread (notebook 08b).

    Taking action ``a`` in state ``s`` leads to ``next_state[s, a]`` with reward
    ``reward_mean[s, a] + reward_std[s, a] * z``, ``z`` standard normal (no noise where the std is
    0), and ends the episode where ``terminated[s, a]``. State ``s`` has the actions
    ``0 .. action_counts[s] - 1``; the arrays have a column for the most actions any state has.

    Attributes:
        next_state: Shape ``(n_states, n_actions)``, whole numbers.
        reward_mean: Shape ``(n_states, n_actions)``.
        reward_std: Shape ``(n_states, n_actions)``, 0 for a fixed reward.
        terminated: Shape ``(n_states, n_actions)``, True where the step ends the episode.
        action_counts: Each state's number of actions.
        start: The state every episode starts in.
        name: For printouts.
    """

    next_state: np.ndarray
    reward_mean: np.ndarray
    reward_std: np.ndarray
    terminated: np.ndarray
    action_counts: tuple[int, ...]
    start: int
    name: str = "MDP"

    def __post_init__(self) -> None:
        shape = self.next_state.shape
        if len(shape) != 2 or any(a.shape != shape for a in (self.reward_mean, self.reward_std, self.terminated)):
            raise ValueError("next_state, reward_mean, reward_std and terminated must be arrays of one (S, A) shape.")
        if len(self.action_counts) != shape[0] or max(self.action_counts) != shape[1]:
            raise ValueError(f"action_counts must give each of the {shape[0]} states' numbers of actions.")
        # Read-only copies: the runs read these arrays at every step, and nothing may change them.
        for name in ("next_state", "reward_mean", "reward_std", "terminated"):
            array = np.array(getattr(self, name))
            array.flags.writeable = False
            object.__setattr__(self, name, array)

    @property
    def n_states(self) -> int:
        """Number of states."""
        return self.next_state.shape[0]

    @property
    def n_actions(self) -> int:
        """The most actions any state has (the tables' width)."""
        return self.next_state.shape[1]

    @property
    def noisy(self) -> bool:
        """True if some reward is random."""
        return bool(np.any(self.reward_std > 0))

    def step(self, state: int, action: int, rng: np.random.Generator | None = None) -> tuple[int, float, bool]:
        """One step: ``(next_state, reward, terminated)``; ``rng`` draws the reward's noise, if any."""
        if not 0 <= action < self.action_counts[state]:
            raise ValueError(
                f"action {action} is not an action of state {state}: expected 0 to {self.action_counts[state] - 1}."
            )
        reward = float(self.reward_mean[state, action])
        std = float(self.reward_std[state, action])
        if std > 0:
            if rng is None:
                raise ValueError(f"the reward of action {action} in state {state} is random: pass an rng.")
            reward = reward + std * float(rng.standard_normal())
        return int(self.next_state[state, action]), reward, bool(self.terminated[state, action])


def cliff_walking_mdp(env: gym.Env | None = None) -> TabularMDP:
    """Cliff walking (Example 6.6) as a table, read from Gymnasium's ``CliffWalking-v1`` (notebook 08b).

    ``env.unwrapped.P[s][a]`` lists the outcomes ``(probability, next_state, reward, terminated)``
    of action ``a`` in state ``s``; in the (default, not slippery) cliff walk there is one, with
    probability 1. Every step costs -1; a step into the cliff costs -100 and sends the agent back
    to the start, without ending the episode; reaching the goal (state 47) ends it.

    Args:
        env: A ``CliffWalking-v1`` environment; by default one is made (and closed) here.
    """
    own = env is None
    if env is None:
        env = gym.make(CLIFF_ENV_ID)
    try:
        base = env.unwrapped
        table = getattr(base, "P", None)
        if table is None:
            raise TypeError(f"{base!r} has no transition table P (a toy-text environment such as CliffWalking has).")
        n_states, n_actions = base.observation_space.n, base.action_space.n
        next_state = np.zeros((n_states, n_actions), dtype=np.int64)
        reward = np.zeros((n_states, n_actions))
        terminated = np.zeros((n_states, n_actions), dtype=bool)
        for s in range(n_states):
            for a in range(n_actions):
                outcomes = table[s][a]
                if len(outcomes) != 1 or outcomes[0][0] != 1.0:
                    raise ValueError(
                        f"state {s}, action {a} has {len(outcomes)} possible outcomes; this table is for a "
                        "deterministic environment (CliffWalking-v1 without is_slippery)."
                    )
                _, next_state[s, a], reward[s, a], terminated[s, a] = outcomes[0]
        start = np.flatnonzero(base.initial_state_distrib)
        if len(start) != 1:
            raise ValueError("the environment must start every episode in the same state.")
        return TabularMDP(
            next_state=next_state,
            reward_mean=reward,
            reward_std=np.zeros_like(reward),
            terminated=terminated,
            action_counts=(n_actions,) * n_states,
            start=int(start[0]),
            name=base.spec.id if base.spec is not None else CLIFF_ENV_ID,
        )
    finally:
        if own:
            env.close()


def maximization_bias_mdp(n_b_actions: int = 10, *, mean: float = -0.1, std: float = 1.0) -> TabularMDP:
    """The two-state MDP of Example 6.7 (notebook 08b).

    Every episode starts in A (state 0) with two actions: ``0`` (left) leads to B (state 1) with
    reward 0; ``1`` (right) ends the episode with reward 0. From B each of ``n_b_actions`` actions
    ends the episode with a reward drawn from N(mean, std**2), N(-0.1, 1) in the book. State 2
    stands for the end (one dummy action, never taken).

    Going left is a mistake: it earns -0.1 on average, right 0. But after a few visits some of B's
    estimates are above 0 by chance, and so is their maximum: Q-learning's target
    ``max_a Q(B, a)`` makes left look better than right.
    """
    n = check_int("n_b_actions", n_b_actions, minimum=1)
    mean = check_number("mean", mean, low=-math.inf, high=math.inf)
    std = check_number("std", std, low=0.0, high=math.inf)
    width = max(n, 2)
    next_state = np.full((3, width), 2, dtype=np.int64)
    next_state[0, 0] = 1  # A, left -> B
    reward_mean = np.zeros((3, width))
    reward_std = np.zeros((3, width))
    reward_mean[1, :n] = mean
    reward_std[1, :n] = std
    terminated = np.ones((3, width), dtype=bool)
    terminated[0, 0] = False  # A, left goes on to B; everything else ends the episode
    return TabularMDP(
        next_state=next_state,
        reward_mean=reward_mean,
        reward_std=reward_std,
        terminated=terminated,
        action_counts=(2, n, 1),
        start=0,
        name="maximization bias (Example 6.7)",
    )


class TabularEnv(gym.Env):
    """A :class:`TabularMDP` as a Gymnasium environment, for one agent in the usual loop (notebook 08b).

    Args:
        mdp: The MDP.
        rng: The generator for the rewards' noise; by default the one ``reset(seed=...)`` makes.
            :func:`maximization_bias` gives run ``i`` ``np.random.default_rng([seeds[i], 1])``.
    """

    def __init__(self, mdp: TabularMDP, rng: np.random.Generator | None = None) -> None:
        self.mdp = mdp
        self.observation_space = spaces.Discrete(mdp.n_states)
        self.action_space = spaces.Discrete(mdp.n_actions)
        if rng is not None:
            self.np_random = check_rng(rng)
        self._state: int | None = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[int, dict]:
        """Back to the start state; ``seed`` reseeds the rewards' generator (Gymnasium's ``np_random``)."""
        super().reset(seed=seed)
        self._state = self.mdp.start
        return self._state, {}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict]:
        """One step of the MDP: ``(next_state, reward, terminated, False, {})`` (no time limit here)."""
        if self._state is None:
            raise RuntimeError("call reset() before step().")
        self._state, reward, terminated = self.mdp.step(self._state, int(action), self.np_random)
        return self._state, reward, terminated, False, {}


def make_cliff_env(max_steps: int = CLIFF_MAX_STEPS) -> gym.Env:
    """``CliffWalking-v1`` with a time limit of ``max_steps`` steps per episode (notebook 08b).

    Version 1 has no limit of its own, so an agent that never finds the goal would walk for ever.
    A step cut by the limit comes back ``truncated``: the agent still bootstraps from it.
    """
    return gym.make(CLIFF_ENV_ID, max_episode_steps=check_int("max_steps", max_steps, minimum=1))


# =============================================================================================
# One agent, the book's loop
# =============================================================================================
class EpisodeLog(NamedTuple):
    """What :func:`run_episodes` records, one entry per episode (notebook 08b)."""

    #: The sum of the rewards of each episode.
    returns: np.ndarray
    #: The number of steps of each episode.
    lengths: np.ndarray
    #: The first action of each episode (in Example 6.7, 0 = left from A).
    first_actions: np.ndarray


def run_episodes(env: gym.Env, agent: TabularAgent, episodes: int, *, seed: int | None = None) -> EpisodeLog:
    """Train ``agent`` for ``episodes`` episodes on ``env``, as in the book's boxes (notebook 08b).

    SARSA (``agent.uses_next_action``) chooses the next action before its update, because its
    target needs it; the other methods update first and then choose the next action from the
    updated table. Each update gets ``terminated``, never ``terminated or truncated``.

    Args:
        env: A Gymnasium environment with whole-number states (``make_cliff_env()``,
            ``TabularEnv(maximization_bias_mdp())``); a time limit of its own ends long episodes.
        agent: One of the classes of :mod:`helpers.tabular.methods`.
        episodes: Number of episodes.
        seed: Passed to the first ``env.reset``.
    """
    episodes = check_int("episodes", episodes, minimum=1)
    log = EpisodeLog(np.zeros(episodes), np.zeros(episodes, dtype=np.int64), np.zeros(episodes, dtype=np.int64))
    for episode in range(episodes):
        state, _ = env.reset(seed=seed if episode == 0 else None)
        action = agent.choose_action(state)
        log.first_actions[episode] = action
        total, steps = 0.0, 0
        while True:
            next_state, reward, terminated, truncated, _ = env.step(action)
            total += reward
            steps += 1
            if agent.uses_next_action:
                next_action = agent.choose_action(next_state)
                agent.update(state, action, reward, next_state, next_action, terminated)
            else:
                agent.update(state, action, reward, next_state, None, terminated)
                next_action = None if terminated or truncated else agent.choose_action(next_state)
            if terminated or truncated:
                break
            state, action = next_state, next_action
        log.returns[episode] = total
        log.lengths[episode] = steps
    return log


# =============================================================================================
# Many agents at once
# =============================================================================================
class _Streams:
    """Each run's own random numbers, in the order its generator makes them, read in blocks.

    Drawing one number at a time from each of thousands of generators would cost a Python call
    per run and step. Instead each run has a row of ``block`` numbers drawn ahead and a position
    in it; when a row runs low, the unread numbers move to its front and the rest is refilled.
    ``rng.random(n)`` gives the same numbers as ``n`` calls of ``rng.random()``, so run ``i`` reads
    exactly the numbers an agent of its own would draw.
    """

    def __init__(self, generators: list[np.random.Generator], *, normal: bool, budget: int = 1 << 22) -> None:
        self._generators = generators
        self._normal = normal
        self._block = int(np.clip(budget // len(generators), 64, 4096))
        self._numbers = np.stack([self._draw(g, self._block) for g in generators])
        self._flat = self._numbers.reshape(-1)  # the same memory, one row after another
        self._position = np.zeros(len(generators), dtype=np.int64)
        self._highest = 0

    def _draw(self, generator: np.random.Generator, n: int) -> np.ndarray:
        return generator.standard_normal(n) if self._normal else generator.random(n)

    def take(self, runs: np.ndarray, k: int) -> list[np.ndarray]:
        """The next ``k`` numbers of each of ``runs``: ``k`` arrays, number ``j`` of every run in array ``j``."""
        if self._highest + k > self._block:  # some row may run out: refill those that would
            position = self._position[runs]
            self._refill(runs[position > self._block - k])
            self._highest = int(self._position.max())
        position = self._position[runs]
        self._position[runs] = position + k
        self._highest += k  # an upper bound of every run's position, cheaper than the maximum
        at = runs * self._block + position  # where each run's next number sits in the flat buffer
        return [self._flat[at + j] for j in range(k)]

    def _refill(self, runs: np.ndarray) -> None:
        for i in runs.tolist():
            used = int(self._position[i])
            row = self._numbers[i]
            row[: self._block - used] = row[used:].copy()
            row[self._block - used :] = self._draw(self._generators[i], used)
            self._position[i] = 0


class _Generators:
    """Each run's generators (the agent's, and the rewards' noise's if any), made once per example.

    Making 10,000 generators takes a good fraction of a second; setting them back to their first
    state for the next method takes a few milliseconds.
    """

    def __init__(self, seeds: Sequence[int], *, noise: bool) -> None:
        self.agent = [np.random.default_rng(s) for s in seeds]
        self.noise = [np.random.default_rng([s, 1]) for s in seeds] if noise else []
        self._states = [g.bit_generator.state for g in self.agent + self.noise]

    def rewind(self) -> _Generators:
        """Set every generator back to its first state; returns self."""
        for g, state in zip(self.agent + self.noise, self._states, strict=True):
            g.bit_generator.state = state
        return self


class _Runs(NamedTuple):
    returns: np.ndarray  # (n_runs, episodes)
    lengths: np.ndarray  # (n_runs, episodes)
    first_actions: np.ndarray  # (n_runs, episodes)
    tables: tuple[np.ndarray, ...]  # (n_runs, n_states, n_actions) each: q, or q1 and q2
    seconds: float


def _train_runs(
    mdp: TabularMDP,
    method: type[TabularAgent],
    seeds: Sequence[int],
    *,
    episodes: int,
    alpha: float,
    gamma: float,
    epsilon: float,
    max_steps: int,
    generators: _Generators | None = None,
) -> _Runs:
    """Run ``len(seeds)`` independent agents of ``method`` on ``mdp``, all at once.

    The runs step together but their episodes do not: a run whose episode ends starts the next
    one at the next step, while the others carry on, and a run that has done all its episodes
    leaves the arrays. Each step does for every run what :func:`run_episodes` does for one.
    """
    start = time.perf_counter()
    n_runs = len(seeds)
    double = method is DoubleQLearning
    sarsa = method.uses_next_action
    # tables[0] is q (Q1 for Double Q-learning), tables[1] Q2: run i's tables are tables[:, i].
    tables = np.zeros((2 if double else 1, n_runs, mdp.n_states, mdp.n_actions))
    generators = (generators or _Generators(seeds, noise=mdp.noisy)).rewind()
    agent_numbers = _Streams(generators.agent, normal=False)
    noise = _Streams(generators.noise, normal=True) if mdp.noisy else None
    # The environment as flat arrays, read at state * n_actions + action.
    width = mdp.n_actions
    env_next, env_reward = mdp.next_state.reshape(-1), mdp.reward_mean.reshape(-1)
    env_std, env_end = mdp.reward_std.reshape(-1), mdp.terminated.reshape(-1)
    # A state with c actions has its rows cut to c columns. In the cliff walk every state has 4;
    # Example 6.7 has groups of states with 2 (A), 10 (B) and 1 (the end) actions.
    counts = np.asarray(mdp.action_counts)
    groups = sorted(set(mdp.action_counts))
    narrow = bool(np.any(counts < width))  # some state has fewer actions than the table has columns

    def by_count(states: np.ndarray, among: np.ndarray | None = None) -> list[tuple[int, np.ndarray]]:
        # The positions (among ``among``, default all) of the runs in states with c actions, per c.
        if among is None:
            among = np.arange(len(states))
        if len(groups) == 1:
            return [(width, among)]
        c_of = counts[states[among]]
        return [(c, among[c_of == c]) for c in groups if np.any(c_of == c)]

    def acted_on(runs: np.ndarray, states: np.ndarray, c: int = width) -> np.ndarray:
        # The rows the agent acts on: q, or q1 + q2 for Double Q-learning.
        values = tables[0, runs, states, :c]
        return values + tables[1, runs, states, :c] if double else values

    def choose(runs: np.ndarray, states: np.ndarray) -> np.ndarray:
        # TabularAgent.choose_action for every run: two uniform numbers each, u then v.
        u, v = agent_numbers.take(runs, 2)
        if len(groups) == 1:  # every state has all the actions
            return epsilon_greedy_action(acted_on(runs, states), epsilon, u, v)
        actions = np.empty(len(runs), dtype=np.int64)
        for c, sel in by_count(states):
            actions[sel] = epsilon_greedy_action(acted_on(runs[sel], states[sel], c), epsilon, u[sel], v[sel])
        return actions

    def targets(runs, r, s_next, a_next, terminated, which) -> np.ndarray:
        # The target of the agent's class, for every run (``which``: the table Double Q-learning updates).
        def target(sel: np.ndarray | slice, c: int) -> np.ndarray:
            rr, ss = runs[sel], s_next[sel]
            if double:
                chooses, judges = tables[which[sel], rr, ss, :c], tables[1 - which[sel], rr, ss, :c]
                return double_q_target(r[sel], chooses, judges, gamma, terminated[sel])
            rows = tables[0, rr, ss, :c]
            if method is QLearning:
                return q_learning_target(r[sel], rows, gamma, terminated[sel])
            if method is Sarsa:
                return sarsa_target(r[sel], rows, a_next[sel], gamma, terminated[sel])
            return expected_sarsa_target(r[sel], rows, epsilon, gamma, terminated[sel])

        # Where the episode terminated the target is R, whatever the next row holds. When few runs
        # terminated (the cliff walk) the functions handle them on full rows; when many did (most
        # steps of Example 6.7 end the episode), only the others' targets are worth computing.
        going = np.flatnonzero(~terminated)
        if not narrow and 4 * len(going) >= 3 * len(runs):
            return target(slice(None), width)
        result = r.copy()
        for c, sel in by_count(s_next, going):
            result[sel] = target(sel, c)
        return result

    def update(runs, s, a, r, s_next, a_next, terminated) -> None:
        # TabularAgent.update (DoubleQLearning.update) for every run.
        # Double Q-learning's coin: below 0.5 update Q1 (tables[0]), else Q2 (tables[1]).
        which = (agent_numbers.take(runs, 1)[0] >= 0.5).astype(np.int64) if double else 0
        target = targets(runs, r, s_next, a_next, terminated, which)
        old = tables[which, runs, s, a]
        tables[which, runs, s, a] = old + alpha * (target - old)

    returns = np.zeros((n_runs, episodes))
    lengths = np.zeros((n_runs, episodes), dtype=np.int64)
    first_actions = np.zeros((n_runs, episodes), dtype=np.int64)
    # The same memory, indexed by run * episodes + episode.
    returns_flat, lengths_flat, first_flat = returns.reshape(-1), lengths.reshape(-1), first_actions.reshape(-1)
    runs = np.arange(n_runs)  # the runs still going; the arrays below follow it
    state = np.full(n_runs, mdp.start, dtype=np.int64)
    steps = np.zeros(n_runs, dtype=np.int64)
    total = np.zeros(n_runs)
    episode = np.zeros(n_runs, dtype=np.int64)
    action = choose(runs, state)
    first_actions[:, 0] = action

    while runs.size:
        # The environment's step, for every run.
        at = state * width + action
        next_state, reward, terminated = env_next[at], env_reward[at], env_end[at]
        if noise is not None:
            std = env_std[at]
            random = np.flatnonzero(std > 0)
            if random.size:
                reward[random] = reward[random] + std[random] * noise.take(runs[random], 1)[0]
        total += reward
        steps += 1
        done = terminated | (steps >= max_steps)
        # Learn from it: SARSA chooses A' first, the others update first (as run_episodes does).
        if sarsa:
            next_action = choose(runs, next_state)
            update(runs, state, action, reward, next_state, next_action, terminated)
            action = next_action
        else:
            update(runs, state, action, reward, next_state, None, terminated)
        state = next_state
        ended = np.flatnonzero(done)
        if ended.size:
            # Record the finished episodes, start the next ones, drop the runs that are through.
            slot = runs[ended] * episodes + episode[ended]
            returns_flat[slot] = total[ended]
            lengths_flat[slot] = steps[ended]
            episode[ended] += 1
            total[ended] = 0.0
            steps[ended] = 0
            state[ended] = mdp.start
            keep = episode < episodes
            if not keep.all():
                runs, state, action, steps, total, episode, done = (
                    x[keep] for x in (runs, state, action, steps, total, episode, done)
                )
                ended = np.flatnonzero(done)
        if not sarsa:
            # One choice per run: in the next state, or at the start where an episode just ended.
            action = choose(runs, state)
        elif ended.size:
            action[ended] = choose(runs[ended], state[ended])
        if ended.size:
            first_flat[runs[ended] * episodes + episode[ended]] = action[ended]
    return _Runs(returns, lengths, first_actions, tuple(tables), time.perf_counter() - start)


def _check_methods(methods: Sequence[type[TabularAgent]]) -> tuple[type[TabularAgent], ...]:
    if isinstance(methods, type):
        methods = (methods,)
    methods = tuple(methods)
    for m in methods:
        if m not in METHODS:
            names = ", ".join(k.__name__ for k in METHODS)
            raise ValueError(
                f"methods must be some of {names} (the vectorized rules are written for these four), got {m!r}."
            )
    if not methods or len(set(methods)) != len(methods):
        raise ValueError(f"methods must name each method once, at least one, got {methods!r}.")
    return methods


def _check_seeds(seeds: Sequence[int]) -> tuple[int, ...]:
    if isinstance(seeds, numbers.Integral):
        raise TypeError(f"seeds must be a list with one seed per run, e.g. range({seeds}); got the single number.")
    values = tuple(check_seed(f"seeds[{i}]", s) for i, s in enumerate(seeds))
    if not values:
        raise ValueError("seeds is empty: give one seed per run, e.g. seeds=range(200).")
    if len(set(values)) != len(values):
        raise ValueError("seeds must all differ: two runs with one seed are the same run twice.")
    return values


# =============================================================================================
# Greedy paths (Example 6.6)
# =============================================================================================
class GreedyPath(NamedTuple):
    """The path a greedy agent walks from the start, and what it earns (notebook 08b)."""

    #: The states visited, the start first, the last one where the path ended.
    states: tuple[int, ...]
    #: The greedy action taken in each state but the last.
    actions: tuple[int, ...]
    #: The sum of the (mean) rewards along the path.
    reward: float
    #: True if the path ends the episode; False if it goes round in a loop.
    reaches_end: bool


def greedy_path(mdp: TabularMDP, q: np.ndarray) -> GreedyPath:
    """Follow the greedy action of table ``q`` from the start (notebook 08b).

    The action is ``argmax_a q[s, a]``; the rare exact ties go to the first of the tied actions.
    The walk stops at the end of the episode, or when it comes back to a state it has visited (a
    greedy policy then goes round for ever: ``reaches_end`` is False).
    """
    q = np.asarray(q, dtype=np.float64)
    if q.shape != (mdp.n_states, mdp.n_actions):
        raise ValueError(f"q must be a table of shape {(mdp.n_states, mdp.n_actions)}, got shape {q.shape}.")
    state, states, actions, reward = mdp.start, [mdp.start], [], 0.0
    while True:
        action = int(np.argmax(q[state, : mdp.action_counts[state]]))
        reward += float(mdp.reward_mean[state, action])
        terminated = bool(mdp.terminated[state, action])
        state = int(mdp.next_state[state, action])
        looped = state in states
        actions.append(action)
        states.append(state)
        if terminated or looped:
            return GreedyPath(tuple(states), tuple(actions), reward, terminated)


def cliff_grid(path: GreedyPath | Sequence[int] | None = None) -> str:
    """The cliff-walking grid as text, with a path drawn in arrows (notebook 08b).

    ``S`` start, ``G`` goal, ``C`` cliff, ``.`` other cells; each cell of the path shows the
    direction the path leaves it in (``^ > v <``).
    """
    rows, cols = CLIFF_SHAPE
    grid = [["." for _ in range(cols)] for _ in range(rows)]
    for c in range(1, cols - 1):
        grid[rows - 1][c] = "C"
    grid[rows - 1][0], grid[rows - 1][cols - 1] = "S", "G"
    if path is not None:
        states = path.states if isinstance(path, GreedyPath) else tuple(path)
        for here, there in itertools.pairwise(states):
            (r0, c0), (r1, c1) = divmod(here, cols), divmod(there, cols)
            if (r1, c1) == (r0 - 1, c0):
                arrow = _ARROWS[0]
            elif (r1, c1) == (r0, c0 + 1):
                arrow = _ARROWS[1]
            elif (r1, c1) == (r0 + 1, c0):
                arrow = _ARROWS[2]
            elif (r1, c1) == (r0, c0 - 1):
                arrow = _ARROWS[3]
            else:
                arrow = "*"  # a fall: back to the start
            grid[r0][c0] = arrow
    return "\n".join(" ".join(row) for row in grid)


# =============================================================================================
# Example 6.6: cliff walking
# =============================================================================================
@dataclass(frozen=True, eq=False, repr=False)
class CliffWalkingResult:
    """Example 6.6 for several methods over many runs (notebook 08b); :func:`cliff_walking` makes it.

    Element ``i`` of every per-run array belongs to the run with ``seeds[i]``.

    Attributes:
        methods: The methods' names, e.g. ``("Q-learning", "SARSA", "Expected SARSA")``.
        seeds: Each run's seed.
        episodes, alpha, gamma, epsilon, max_steps: The settings.
        returns: Per method, the sum of rewards of every episode, shape ``(n_runs, episodes)``:
            the online performance the book's figure plots, exploration included.
        lengths: Per method, the steps of every episode, shape ``(n_runs, episodes)``.
        tables: Per method, each run's final table(s) (q; for Double Q-learning q1 and q2), each of
            shape ``(n_runs, 48, 4)``.
        paths: Per method, each run's greedy path after the last episode.
        seconds: Per method, the wall time of its runs.
        mdp: The environment's table.
    """

    methods: tuple[str, ...]
    seeds: tuple[int, ...]
    episodes: int
    alpha: float
    gamma: float
    epsilon: float
    max_steps: int
    returns: dict[str, np.ndarray]
    lengths: dict[str, np.ndarray]
    tables: dict[str, tuple[np.ndarray, ...]]
    paths: dict[str, tuple[GreedyPath, ...]]
    seconds: dict[str, float]
    mdp: TabularMDP = field(repr=False)

    @property
    def n_runs(self) -> int:
        """Number of runs."""
        return len(self.seeds)

    def __repr__(self) -> str:
        return f"<CliffWalkingResult: {', '.join(self.methods)}; {self.n_runs} runs x {self.episodes} episodes>"

    def mean_returns(self, method: str) -> np.ndarray:
        """The sum of rewards per episode, averaged over runs, shape ``(episodes,)``: the book's curve."""
        return self.returns[self._name(method)].mean(axis=0)

    def late_return(self, method: str, last: int = 100) -> tuple[float, tuple[float, float]]:
        """Mean sum of rewards over the last ``last`` episodes, and its 95% interval over runs.

        Each run's mean over those episodes is one value. The runs are independent, so with a few
        dozen of them or more their mean is close to normally distributed, and the interval is
        the mean plus or minus 1.96 standard errors, ``1.96 * std / sqrt(n_runs)`` (NaN for one run).
        """
        last = check_int("last", last, minimum=1)
        per_run = self.returns[self._name(method)][:, -last:].mean(axis=1)
        mean = float(per_run.mean())
        if len(per_run) < 2:
            return mean, (math.nan, math.nan)
        half = 1.96 * float(per_run.std(ddof=1)) / math.sqrt(len(per_run))
        return mean, (mean - half, mean + half)

    def typical_path(self, method: str) -> tuple[GreedyPath, float]:
        """The greedy path most runs of ``method`` learned, and the share of runs that learned it."""
        paths = self.paths[self._name(method)]
        states, count = Counter(p.states for p in paths).most_common(1)[0]
        return next(p for p in paths if p.states == states), count / len(paths)

    def edge_cells(self, method: str) -> np.ndarray:
        """Per run, how many of the 10 cells along the cliff edge (row 2, columns 1 to 10) its greedy path visits.

        The optimal path visits all 10; a path that keeps away from the cliff, none.
        """
        return np.array([len(_EDGE.intersection(p.states)) for p in self.paths[self._name(method)]])

    def share_on_edge(self, method: str) -> float:
        """The share of runs whose greedy path is the optimal one along the cliff edge (13 steps, -13)."""
        return float(np.mean([p.states == _OPTIMAL_PATH for p in self.paths[self._name(method)]]))

    def share_off_edge(self, method: str) -> float:
        """The share of runs whose greedy path reaches the goal without visiting a cell of the edge."""
        paths = self.paths[self._name(method)]
        return float(np.mean([p.reaches_end and not _EDGE.intersection(p.states) for p in paths]))

    def share_looping(self, method: str) -> float:
        """The share of runs whose greedy path goes round in a loop instead of reaching the goal.

        SARSA's values with a constant alpha of 0.5 follow its last few falls, and at the end of
        some runs their greedy policy (which SARSA never follows: it explores) loops.
        """
        return float(np.mean([not p.reaches_end for p in self.paths[self._name(method)]]))

    def _name(self, method: str | type[TabularAgent]) -> str:
        name = method.name if isinstance(method, type) else method
        if name not in self.returns:
            raise KeyError(f"no runs of {name!r} here; the methods are {', '.join(self.methods)}.")
        return name

    def __str__(self) -> str:
        last = min(100, self.episodes)
        width = max(len(m) for m in self.methods)
        lines = [
            f"Cliff walking (Example 6.6): {self.n_runs} runs x {self.episodes} episodes, "
            f"alpha {self.alpha:g}, epsilon {self.epsilon:g}, gamma {self.gamma:g}",
            f"{'':{width}}  sum of rewards per episode,      greedy path after the last episode (share of runs)",
            f"{'':{width}}  last {last} episodes (95% interval)   on the edge  off the edge  loops  most common",
        ]
        for m in self.methods:
            mean, (low, high) = self.late_return(m, last)
            path, share = self.typical_path(m)
            common = f"{len(path.actions)} steps, {path.reward:g} ({share:.0%})" if path.reaches_end else "a loop"
            lines.append(
                f"{m:{width}}  {mean:6.1f} ({low:.1f} to {high:.1f}){'':7}  {self.share_on_edge(m):11.0%}"
                f"  {self.share_off_edge(m):12.0%}  {self.share_looping(m):5.0%}  {common}"
            )
        for m in self.methods:
            lines += ["", f"{m}, the most common greedy path:", cliff_grid(self.typical_path(m)[0])]
        return "\n".join(lines)


# The optimal path: up, 11 steps right along the edge, down into the goal. The edge: the cells
# just above the cliff, row 2, columns 1 to 10.
_OPTIMAL_PATH = (36, *range(24, 36), 47)
_EDGE = frozenset(range(25, 35))


def cliff_walking(
    methods: Sequence[type[TabularAgent]] = (QLearning, Sarsa, ExpectedSarsa),
    *,
    seeds: Sequence[int] = range(200),
    episodes: int = 500,
    alpha: float = 0.5,
    gamma: float = 1.0,
    epsilon: float = 0.1,
    max_steps: int = CLIFF_MAX_STEPS,
) -> CliffWalkingResult:
    """Example 6.6: Q-learning, SARSA and Expected SARSA on ``CliffWalking-v1`` (notebook 08b).

    The book's settings are the defaults: epsilon 0.1, alpha 0.5, gamma 1, 500 episodes. Each
    run's agent uses ``np.random.default_rng(seeds[i])``; each method sees the same seeds.

    Measured with the defaults (seeds 0 to 199; ``benchmarks/textbook_examples.py`` times it):

    * the sum of rewards per episode over the last 100 episodes, mean over runs (95% interval):
      Q-learning -49.9 (-50.9 to -48.9), SARSA -27.2 (-28.4 to -26.2), Expected SARSA -20.7
      (-21.0 to -20.4); the book reads about -50 and -25. Q-learning walks the edge, and an
      exploratory step now and then throws it off the cliff (-100). SARSA's target counts those
      steps, so it learns to keep away from the edge; Expected SARSA counts them without the
      noise of sampling ``A'``, and does best.
    * the greedy paths after the last episode: all 200 Q-learning runs, the optimal path along the
      edge (13 steps, -13). No SARSA run: 66% reach the goal without touching the edge, most by the
      17-step path along the top row, and 18% loop (:meth:`CliffWalkingResult.share_looping`).
      All 200 Expected SARSA runs: the 15-step path along row 1 (-15).

    Args:
        methods: Some of :class:`~helpers.tabular.methods.QLearning`,
            :class:`~helpers.tabular.methods.Sarsa`, :class:`~helpers.tabular.methods.ExpectedSarsa`,
            :class:`~helpers.tabular.methods.DoubleQLearning`.
        seeds: One seed per run.
        episodes: Episodes per run.
        alpha, gamma, epsilon: The methods' settings.
        max_steps: Time limit per episode (a cut episode still bootstraps).
    """
    methods = _check_methods(methods)
    seeds = _check_seeds(seeds)
    episodes = check_int("episodes", episodes, minimum=1)
    max_steps = check_int("max_steps", max_steps, minimum=1)
    alpha = check_number("alpha", alpha, low=0.0, high=1.0, low_open=True)
    gamma = check_number("gamma", gamma, low=0.0, high=1.0)
    epsilon = check_number("epsilon", epsilon, low=0.0, high=1.0)
    mdp = cliff_walking_mdp()
    generators = _Generators(seeds, noise=False)
    returns, lengths, tables, paths, seconds = {}, {}, {}, {}, {}
    for method in methods:
        runs = _train_runs(
            mdp,
            method,
            seeds,
            episodes=episodes,
            alpha=alpha,
            gamma=gamma,
            epsilon=epsilon,
            max_steps=max_steps,
            generators=generators,
        )
        name = method.name
        returns[name], lengths[name], tables[name] = runs.returns, runs.lengths, runs.tables
        seconds[name] = runs.seconds
        acted_on = sum(runs.tables)  # the table the agent acts on: q, or q1 + q2
        paths[name] = tuple(greedy_path(mdp, acted_on[i]) for i in range(len(seeds)))
    return CliffWalkingResult(
        methods=tuple(m.name for m in methods),
        seeds=seeds,
        episodes=episodes,
        alpha=alpha,
        gamma=gamma,
        epsilon=epsilon,
        max_steps=max_steps,
        returns=returns,
        lengths=lengths,
        tables=tables,
        paths=paths,
        seconds=seconds,
        mdp=mdp,
    )


# =============================================================================================
# Example 6.7: maximization bias
# =============================================================================================
LEFT = 0  #: Example 6.7: action 0 in A goes left, to B.
RIGHT = 1  #: Example 6.7: action 1 in A goes right, to the end.


@dataclass(frozen=True, eq=False, repr=False)
class MaximizationBiasResult:
    """Example 6.7 (Figure 6.5) over many runs (notebook 08b); :func:`maximization_bias` makes it.

    Attributes:
        methods: The methods' names, e.g. ``("Q-learning", "Double Q-learning")``.
        seeds: Each run's seed.
        episodes, alpha, gamma, epsilon, n_b_actions: The settings.
        left_share: Per method, the share of runs whose episode went left from A, per episode,
            shape ``(episodes,)``: Figure 6.5's curves (element 0 is episode 1).
        seconds: Per method, the wall time of its runs.
    """

    methods: tuple[str, ...]
    seeds: tuple[int, ...]
    episodes: int
    alpha: float
    gamma: float
    epsilon: float
    n_b_actions: int
    left_share: dict[str, np.ndarray]
    seconds: dict[str, float]

    @property
    def n_runs(self) -> int:
        """Number of runs."""
        return len(self.seeds)

    def __repr__(self) -> str:
        return f"<MaximizationBiasResult: {', '.join(self.methods)}; {self.n_runs:,} runs x {self.episodes} episodes>"

    @property
    def optimal_share(self) -> float:
        """The share of left of the optimal epsilon-greedy agent: epsilon / 2 (5% in the book).

        It always prefers right, and explores half of its epsilon share of steps to the left.
        """
        return self.epsilon / 2

    def standard_error(self, method: str) -> np.ndarray:
        """The standard error of each episode's share, ``sqrt(p (1 - p) / n_runs)`` (for a band)."""
        p = self.left_share[self._name(method)]
        return np.sqrt(p * (1 - p) / self.n_runs)

    def peak(self, method: str) -> tuple[float, int]:
        """The highest share of left and the episode (counted from 1) where it is reached."""
        share = self.left_share[self._name(method)]
        i = int(np.argmax(share))
        return float(share[i]), i + 1

    def share_at(self, method: str, episode: int) -> float:
        """The share of left in ``episode`` (counted from 1)."""
        episode = check_int("episode", episode, minimum=1)
        if episode > self.episodes:
            raise ValueError(f"episode must be at most {self.episodes}, got {episode}.")
        return float(self.left_share[self._name(method)][episode - 1])

    def mean_share(self, method: str, first: int, last: int) -> float:
        """The share of left averaged over episodes ``first`` to ``last`` (counted from 1, both included)."""
        if not 1 <= first <= last <= self.episodes:
            raise ValueError(f"need 1 <= first <= last <= {self.episodes}, got first={first}, last={last}.")
        return float(self.left_share[self._name(method)][first - 1 : last].mean())

    def _name(self, method: str | type[TabularAgent]) -> str:
        name = method.name if isinstance(method, type) else method
        if name not in self.left_share:
            raise KeyError(f"no runs of {name!r} here; the methods are {', '.join(self.methods)}.")
        return name

    def __str__(self) -> str:
        width = max(len(m) for m in self.methods)
        marks = [e for e in (1, 10, 50, 100, 200, self.episodes) if e <= self.episodes]
        marks = sorted(set(marks))
        header = "".join(f"{f'ep {e}':>8}" for e in marks)
        lines = [
            f"Maximization bias (Example 6.7): share of episodes going left from A, {self.n_runs:,} runs, "
            f"{self.n_b_actions} actions in B, alpha {self.alpha:g}, epsilon {self.epsilon:g}",
            f"{'':{width}}  {'peak (episode)':>15}{header}",
        ]
        for m in self.methods:
            top, at = self.peak(m)
            shares = "".join(f"{self.share_at(m, e):8.3f}" for e in marks)
            lines.append(f"{m:{width}}  {f'{top:.3f} ({at})':>15}{shares}")
        lines.append(
            f"{'optimal':{width}}  {self.optimal_share:15.3f}  (epsilon / 2: right is better, left only explored)"
        )
        return "\n".join(lines)


def maximization_bias(
    methods: Sequence[type[TabularAgent]] = (QLearning, DoubleQLearning),
    *,
    seeds: Sequence[int] = range(10_000),
    episodes: int = 300,
    alpha: float = 0.1,
    gamma: float = 1.0,
    epsilon: float = 0.1,
    n_b_actions: int = 10,
) -> MaximizationBiasResult:
    """Example 6.7 (Figure 6.5): Q-learning against Double Q-learning (notebook 08b).

    The book's settings are the defaults: epsilon 0.1, alpha 0.1, gamma 1, 300 episodes, 10,000
    runs, all estimates 0 at the start, ties broken at random. The book leaves the number of
    actions in B open; the default is 10. Run ``i``'s agent uses ``np.random.default_rng(seeds[i])``,
    the rewards in B ``np.random.default_rng([seeds[i], 1])``.

    Measured with the defaults (seeds 0 to 9,999; ``benchmarks/textbook_examples.py`` times it),
    the share of episodes going left from A:

    * Q-learning: 0.49 in episode 1 (all estimates tie), 0.87 at episode 10, a peak of 0.94 at
      episode 18, still 0.83 at episode 50 and 0.45 at episode 100, then 0.16 at 200 and 0.12 at
      300: far above the optimal 0.05 throughout;
    * Double Q-learning: 0.49 in episode 1, 0.31 at episode 10, 0.13 at episode 50, 0.10 at
      episode 100, 0.08 averaged over episodes 101 to 300, 0.07 at 300.

    The number of actions in B sets how high and how late Q-learning's peak is (more actions,
    a larger maximum of noisy estimates): with 2 actions 0.63 at episode 6, with 5 actions 0.86
    at episode 10, with 20 actions 0.96 at episode 49 (2,000 runs each). Double Q-learning's
    curve hardly changes.

    Args:
        methods: Some of the four classes of :mod:`helpers.tabular.methods`.
        seeds: One seed per run.
        episodes: Episodes per run.
        alpha, gamma, epsilon: The methods' settings.
        n_b_actions: Number of actions in B.
    """
    methods = _check_methods(methods)
    seeds = _check_seeds(seeds)
    episodes = check_int("episodes", episodes, minimum=1)
    alpha = check_number("alpha", alpha, low=0.0, high=1.0, low_open=True)
    gamma = check_number("gamma", gamma, low=0.0, high=1.0)
    epsilon = check_number("epsilon", epsilon, low=0.0, high=1.0)
    mdp = maximization_bias_mdp(n_b_actions)
    generators = _Generators(seeds, noise=True)
    left_share, seconds = {}, {}
    for method in methods:
        # Every episode has at most two steps: the time limit only has to be out of the way.
        runs = _train_runs(
            mdp,
            method,
            seeds,
            episodes=episodes,
            alpha=alpha,
            gamma=gamma,
            epsilon=epsilon,
            max_steps=3,
            generators=generators,
        )
        name = method.name
        left_share[name] = (runs.first_actions == LEFT).mean(axis=0)
        seconds[name] = runs.seconds
    return MaximizationBiasResult(
        methods=tuple(m.name for m in methods),
        seeds=seeds,
        episodes=episodes,
        alpha=alpha,
        gamma=gamma,
        epsilon=epsilon,
        n_b_actions=mdp.action_counts[1],
        left_share=left_share,
        seconds=seconds,
    )
