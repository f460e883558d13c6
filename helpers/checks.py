"""Self-checks for the exercises (notebooks 00 to 06 and 08a).

Each exercise cell defines a function; the cell after it calls the matching check, for example
``check_discretize_state(discretize_state)``. A check:

* tries the function on many cases, compared with an independent reference, so that any correct
  implementation passes (``np.searchsorted`` instead of ``np.digitize``, a loop instead of
  vectorized code, another valid tie-break);
* recognises the common mistakes and names them in plain words;
* prints one short line when all is well;
* otherwise raises :class:`ExerciseIncomplete`, which Jupyter shows as its message alone, with no
  traceback from inside ``helpers``, so that "Run All" stops at the first unfinished exercise.
"""

from __future__ import annotations

import math
import numbers
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from helpers.discretization import create_bins, discretize_state
from helpers.plotting import moving_average
from helpers.schedules import ExponentialDecay
from helpers.statistics import wilson_interval

__all__ = [
    "ExerciseIncomplete",
    "check_choose_action",
    "check_decay_epsilon",
    "check_discretize_state",
    "check_evaluate_agent",
    "check_expected_value",
    "check_moving_average",
    "check_next_state_probabilities",
    "check_train_agent",
    "check_update_q_value",
    "check_wilson_interval",
]

_HELPERS_DIR = str(Path(__file__).resolve().parent)


class ExerciseIncomplete(Exception):
    """An exercise is not finished yet. Jupyter shows the message only, without a traceback."""

    def _render_traceback_(self) -> list[str]:
        # IPython calls this instead of printing a traceback (the same hook ipyparallel uses).
        return [f"✗ {self}"]


def _ok(message: str) -> None:
    print(f"✓ {message}")


def _where(exc: BaseException) -> str:
    """' (your code, line 7: index = ...)' for the innermost frame outside helpers, if any."""
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if not f.filename.startswith(_HELPERS_DIR)]
    if not frames:
        return ""
    frame = frames[-1]
    line = (frame.line or "").strip()
    return f" (in your code, line {frame.lineno}: {line})" if line else ""


def _call(name: str, fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """Call the student's function, turning its exceptions into a plain message."""
    try:
        return fn(*args, **kwargs)
    except NotImplementedError:
        raise ExerciseIncomplete(
            f"{name} is not written yet: replace `raise NotImplementedError()` with your code, "
            "run that cell, then run this check again."
        ) from None
    except ExerciseIncomplete:
        raise
    except Exception as exc:
        hint = ""
        if isinstance(exc, ValueError) and "too many values to unpack" in str(exc):
            hint = (
                " In Gymnasium 1.x, env.step returns five values (obs, reward, terminated, truncated, info) "
                "and env.reset returns two (obs, info)."
            )
        raise ExerciseIncomplete(
            f"{name} raised {type(exc).__name__}: {exc}{_where(exc)}.{hint} Fix it and run both cells again."
        ) from None


def _check_callable(name: str, fn: object) -> None:
    if not callable(fn):
        raise ExerciseIncomplete(f"pass the function itself to the check, e.g. check(...)({name}), not {fn!r}.")


def _is_int(x: object) -> bool:
    return isinstance(x, numbers.Integral) and not isinstance(x, bool)


def _is_number(x: object) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


# ----------------------------------------------------------------------------- notebook 00
def check_expected_value(expected_value: Callable[[Any, Any], float]) -> None:
    """Check ``expected_value(values, probabilities) -> float`` (notebook 00).

    :math:`E[X] = \\sum_x x \\, P(X = x)`.
    """
    name = "expected_value"
    _check_callable(name, expected_value)
    cases = [
        ([1, 2, 3, 4, 5, 6], [1 / 6] * 6, 3.5),  # a fair die
        ([0, 10], [0.9, 0.1], 1.0),
        ([-1.0, 2.0, 5.0], [0.5, 0.25, 0.25], 1.25),
        ([7.0], [1.0], 7.0),
    ]
    for values, probs, answer in cases:
        got = _call(name, expected_value, list(values), list(probs))
        if isinstance(got, np.ndarray) and got.shape == ():
            got = got.item()
        if not _is_number(got):
            raise ExerciseIncomplete(f"{name} must return one number, but it returned {got!r} ({type(got).__name__}).")
        if math.isclose(got, float(np.mean(values)), rel_tol=1e-9) and not math.isclose(got, answer, rel_tol=1e-9):
            raise ExerciseIncomplete(
                f"{name}({values}, {probs}) returned {got:g}, the plain average of the values. Weight each "
                "value by its probability: sum of x * P(X = x)."
            )
        if not math.isclose(got, answer, rel_tol=1e-9, abs_tol=1e-12):
            raise ExerciseIncomplete(f"{name}({values}, {probs}) returned {got:g}; expected {answer:g}.")
    # NumPy arrays must work too.
    got = _call(name, expected_value, np.array([0.0, 10.0]), np.array([0.9, 0.1]))
    if not _is_number(got if not isinstance(got, np.ndarray) else got.item()) or not math.isclose(float(got), 1.0):
        raise ExerciseIncomplete(f"{name} must also work on NumPy arrays; it returned {got!r} for [0, 10], [0.9, 0.1].")
    _ok(f"{name} is correct ({len(cases) + 1} cases).")


def check_next_state_probabilities(next_state_probabilities: Callable[[Any, Any], Any]) -> None:
    """Check ``next_state_probabilities(current, transition_matrix) -> array`` (notebook 00).

    With a row vector of probabilities :math:`p_t` and a transition matrix :math:`P` whose row
    ``i`` holds :math:`P(s_{t+1} = j \\mid s_t = i)`: :math:`p_{t+1} = p_t P`.
    """
    name = "next_state_probabilities"
    _check_callable(name, next_state_probabilities)
    matrix = np.array([[0.7, 0.3], [0.4, 0.6]])
    cases = [
        (np.array([1.0, 0.0]), matrix),
        (np.array([0.0, 1.0]), matrix),
        (np.array([0.5, 0.5]), matrix),
        (np.array([0.2, 0.3, 0.5]), np.array([[0.9, 0.1, 0.0], [0.0, 0.5, 0.5], [0.3, 0.0, 0.7]])),
    ]
    for current, P in cases:
        got = _call(name, next_state_probabilities, current.copy(), P.copy())
        try:
            arr = np.asarray(got, dtype=float)
        except (TypeError, ValueError):
            raise ExerciseIncomplete(f"{name} must return an array of probabilities, got {got!r}.") from None
        expected = current @ P
        if arr.shape != expected.shape:
            raise ExerciseIncomplete(
                f"{name} returned shape {arr.shape}; expected {expected.shape}, one probability per state."
            )
        if np.allclose(arr, P @ current) and not np.allclose(arr, expected):
            raise ExerciseIncomplete(
                f"{name}({current.tolist()}, ...) returned {np.round(arr, 4).tolist()}, which is P @ p. Rows of P are "
                "'from' states, so the next distribution is p @ P (np.dot(current, P))."
            )
        if not np.allclose(arr, expected):
            raise ExerciseIncomplete(
                f"{name}({current.tolist()}, ...) returned {np.round(arr, 4).tolist()}; expected "
                f"{np.round(expected, 4).tolist()}."
            )
    _ok(f"{name} is correct ({len(cases)} cases, including a 3-state chain).")


# ----------------------------------------------------------------------------- notebook 02
def _discretize_probes(bins: list[np.ndarray], rng: np.random.Generator) -> np.ndarray:
    """Edges, their floating-point neighbours, far-outside values and random states."""
    cols = []
    for edges in bins:
        cols.append(np.concatenate([edges, np.nextafter(edges, -np.inf), np.nextafter(edges, np.inf), [-50.0, 50.0]]))
    n = max(len(c) for c in cols)
    probes = np.stack([np.resize(c, n) for c in cols], axis=1)
    random = rng.uniform(-6.0, 6.0, size=(300, len(bins)))
    return np.concatenate([probes, random])


def check_discretize_state(discretize_state_fn: Callable[[Any, Any], Any]) -> None:
    """Check a student's ``discretize_state(state, bins) -> tuple`` (notebook 02).

    Compared with the source document's rule on every bin edge, just below and above each edge,
    far outside the bins, and on random states, for 10 and 6 bins.
    """
    name = "discretize_state"
    _check_callable(name, discretize_state_fn)
    rng = np.random.default_rng(2)
    checked = 0
    for num_bins in (10, 6):
        bins = create_bins(num_bins)
        n = num_bins
        for state in _discretize_probes(bins, rng):
            state = state.astype(np.float32) if checked % 2 else state
            got = _call(name, discretize_state_fn, state.copy(), bins)
            expected = discretize_state(state, bins)
            if not isinstance(got, tuple):
                raise ExerciseIncomplete(
                    f"{name} must return a tuple (so that q_table[state] picks one cell), but it returned "
                    f"{type(got).__name__} {got!r}. Wrap your list in tuple(...)."
                )
            if len(got) != len(expected) or not all(_is_int(i) for i in got):
                raise ExerciseIncomplete(
                    f"{name} must return {len(expected)} whole-number indices, one per state variable; "
                    f"it returned {got!r}."
                )
            got = tuple(int(i) for i in got)
            if got == expected:
                checked += 1
                continue
            where = next(i for i in range(len(got)) if got[i] != expected[i])
            g, e, x = got[where], expected[where], float(state[where])
            if g == -1 or g == n:
                raise ExerciseIncomplete(
                    f"for a value of {x:g} (state variable {where}) {name} gave index {g}, outside the table's "
                    f"0..{n - 1}. Clip each index into range: min(max(index, 0), len(bins[i]) - 1)."
                )
            if g == e + 1:
                raise ExerciseIncomplete(
                    f"off by one: for {x:g} (state variable {where}) {name} gave {g}, expected {e}. "
                    "np.digitize counts the edges at or below x, so subtract 1 for a zero-based index."
                )
            if g == e - 1:
                raise ExerciseIncomplete(
                    f"off by one: for {x:g} (state variable {where}) {name} gave {g}, expected {e}. "
                    "A value exactly on an edge belongs to the bin that starts there (np.digitize, right=False)."
                )
            raise ExerciseIncomplete(
                f"for state {np.round(state, 4).tolist()} {name} returned {got}; expected {expected}."
            )
    _ok(f"{name} matches the reference on {checked} states, edges included.")


# ----------------------------------------------------------------------------- notebook 03
def check_choose_action(choose_action: Callable[..., Any]) -> None:
    """Check ``choose_action(q_values, epsilon, rng) -> int`` (notebook 03).

    ``q_values`` is one row of the Q-table (one value per action). Epsilon-greedy: with
    probability epsilon a uniformly random action, otherwise an action with the highest value
    (any way of breaking ties is accepted).
    """
    name = "choose_action"
    _check_callable(name, choose_action)
    n = 4000

    def draws(q: np.ndarray, epsilon: float, seed: int) -> np.ndarray:
        rng = np.random.default_rng(seed)
        out = []
        for _ in range(n):
            a = _call(name, choose_action, q.copy(), epsilon, rng)
            if isinstance(a, np.ndarray) and a.shape == ():
                a = a.item()
            if not _is_int(a):
                raise ExerciseIncomplete(
                    f"{name} must return one action as an int, but it returned {a!r} ({type(a).__name__})."
                )
            if not 0 <= a < len(q):
                raise ExerciseIncomplete(f"{name} returned action {a}, but actions go from 0 to {len(q) - 1}.")
            out.append(int(a))
        return np.array(out)

    q = np.array([0.0, 1.0])  # action 1 is greedy
    greedy = draws(q, 0.0, 0)
    if not (greedy == 1).all():
        raise ExerciseIncomplete(
            f"with epsilon = 0 {name} picked the worse action {int((greedy == 0).sum())} times in {n}: it never "
            "fully exploits. With probability 1 - epsilon, return np.argmax(q_values)."
        )
    explore = draws(q, 1.0, 1)
    share = (explore == 0).mean()
    if share == 0:
        raise ExerciseIncomplete(
            f"with epsilon = 1 {name} never picked action 0: it never explores. With probability epsilon, "
            "return a random action, e.g. rng.integers(len(q_values))."
        )
    if not 0.45 < share < 0.55:
        raise ExerciseIncomplete(
            f"with epsilon = 1 {name} picked action 0 in {share:.0%} of draws; exploring means a uniformly "
            "random action, 50/50 between the two (rng.integers(len(q_values)))."
        )
    mixed = draws(np.array([2.0, 0.5, -1.0]), 0.3, 2)
    shares = [(mixed == a).mean() for a in (1, 2)]
    # Exploring picks each of the 3 actions with probability 1/3: each worse action 0.3 / 3 = 10%.
    if not all(0.07 < s < 0.13 for s in shares):
        raise ExerciseIncomplete(
            f"with epsilon = 0.3 and 3 actions, {name} chose the two worse actions {shares[0]:.0%} and "
            f"{shares[1]:.0%} of the time; expected about 10% each (explore with probability 0.3, then pick "
            "any of the 3 actions uniformly at random)."
        )
    # The same seed must give the same choices: the function must use the rng it is given.
    if not np.array_equal(draws(q, 0.5, 3), draws(q, 0.5, 3)):
        raise ExerciseIncomplete(
            f"{name} gave different actions for the same seed: draw random numbers from the rng argument "
            "(rng.random(), rng.integers(...)), not from np.random or random."
        )
    ties = draws(np.zeros(2), 0.0, 4)
    _ok(
        f"{name} explores with probability epsilon and exploits otherwise "
        f"(on a tie it picked action 0 {int((ties == 0).mean() * 100)}% of the time)."
    )


def check_update_q_value(update_q_value: Callable[..., Any]) -> None:
    """Check ``update_q_value(q_table, state, action, reward, next_state, terminated, alpha, gamma)``.

    Notebook 03. The function changes ``q_table`` in place:
    :math:`Q(s,a) \\leftarrow Q(s,a) + \\alpha [r + \\gamma (1 - \\text{terminated}) \\max_{a'} Q(s',a') - Q(s,a)]`.
    """
    name = "update_q_value"
    _check_callable(name, update_q_value)

    def run(terminated: bool, alpha: float = 0.1, gamma: float = 0.9) -> tuple[np.ndarray, np.ndarray]:
        q = np.zeros((3, 4, 2))
        q[0, 1] = [0.5, -0.2]  # Q(s, .)
        q[2, 3] = [2.0, -1.0]  # Q(s', .): its max is 2.0, at action 0
        before = q.copy()
        _call(name, update_q_value, q, (0, 1), 0, 1.0, (2, 3), terminated, alpha, gamma)
        return before, q

    before, q = run(terminated=False)
    changed = np.argwhere(~np.isclose(before, q))
    if len(changed) == 0:
        raise ExerciseIncomplete(
            f"{name} did not change q_table. Update it in place: q_table[state + (action,)] += ..."
        )
    if len(changed) > 1 or tuple(changed[0]) != (0, 1, 0):
        cells = ", ".join(str(tuple(int(i) for i in c)) for c in changed[:4])
        raise ExerciseIncomplete(
            f"{name} changed the cell(s) {cells}; only Q(state, action) = q_table[(0, 1, 0)] should change."
        )
    got = q[0, 1, 0]
    expected = 0.5 + 0.1 * (1.0 + 0.9 * 2.0 - 0.5)  # 0.73
    # What the usual mistakes give for Q(s,a) = 0.5, r = 1, max Q(s',.) = 2 (min -1), alpha 0.1, gamma 0.9.
    wrong = [
        (0.5 + 0.1 * (1.0 + 0.9 * -1.0 - 0.5), "used the min over the next actions; the target takes the max."),
        (1.0 + 0.9 * 2.0, "forgot alpha: Q(s, a) jumped all the way to the target. Use Q += alpha * (target - Q)."),
        (0.5 + 0.1 * (1.0 + 0.9 * 2.0), "left Q(s, a) out of the TD error: it is target - Q(s, a)."),
        (0.5 + 0.1 * (1.0 - 0.5), "left out the future: the target is r + gamma * max Q(s', a') unless terminated."),
        (0.5 + 0.1 * (1.0 + 2.0 - 0.5), "forgot to multiply the next state's value by gamma."),
        (0.5 + 0.1 * (1.0 + 0.9 * 0.5 - 0.5), "bootstrapped from Q(s, .) instead of the next state's Q(s', .)."),
        (0.5 - 0.1 * (1.0 + 0.9 * 2.0 - 0.5), "reversed the sign of the TD error: it is target - Q(s, a)."),
    ]
    if not math.isclose(got, expected, rel_tol=1e-9):
        for value, message in wrong:
            if math.isclose(got, value, rel_tol=1e-9):
                raise ExerciseIncomplete(f"{name} gave Q(s, a) = {got:.4g} instead of {expected:.4g}: it {message}")
        raise ExerciseIncomplete(
            f"{name} gave Q(s, a) = {got:.4g}; expected 0.5 + 0.1 * (1 + 0.9 * 2.0 - 0.5) = {expected:.4g}."
        )
    _, q_end = run(terminated=True)
    got_end = q_end[0, 1, 0]
    end_expected = 0.5 + 0.1 * (1.0 - 0.5)  # 0.55
    if math.isclose(got_end, expected, rel_tol=1e-9):
        raise ExerciseIncomplete(
            f"{name} bootstraps on a terminal state: when terminated is True the episode is over, so the "
            "target is just the reward (multiply the future term by (1 - terminated))."
        )
    if not math.isclose(got_end, end_expected, rel_tol=1e-9):
        raise ExerciseIncomplete(
            f"with terminated=True {name} gave Q(s, a) = {got_end:.4g}; expected 0.5 + 0.1 * (1 - 0.5) = 0.55."
        )
    _, q_g = run(terminated=False, alpha=0.5, gamma=0.0)
    if not math.isclose(q_g[0, 1, 0], 0.5 + 0.5 * (1.0 - 0.5), rel_tol=1e-9):
        raise ExerciseIncomplete(
            f"{name} ignores its alpha or gamma arguments: with alpha=0.5, gamma=0 Q(s, a) should be 0.75, "
            f"got {q_g[0, 1, 0]:.4g}."
        )
    _ok(f"{name} is correct: 0.5 -> {expected:.4g} when the episode goes on, 0.55 when it terminated.")


# ----------------------------------------------------------------------------- notebook 04
def check_decay_epsilon(decay_epsilon: Callable[[float, float, float], float]) -> None:
    """Check ``decay_epsilon(epsilon, decay, floor) -> float`` with a hard floor (notebook 04)."""
    name = "decay_epsilon"
    _check_callable(name, decay_epsilon)
    cases = [(1.0, 0.9, 0.1, 0.9), (0.5, 0.5, 0.3, 0.3), (0.3, 0.5, 0.3, 0.3), (0.01004, 0.995, 0.01, 0.01)]
    for eps, decay, floor, expected in cases:
        got = _call(name, decay_epsilon, eps, decay, floor)
        if not _is_number(got):
            raise ExerciseIncomplete(f"{name} must return the new epsilon as a number, got {got!r}.")
        if got < floor - 1e-12:
            raise ExerciseIncomplete(
                f"{name}({eps}, {decay}, {floor}) returned {got:.6g}, below the floor {floor}. Multiply first, "
                "then clip: max(floor, epsilon * decay)."
            )
        if not math.isclose(got, expected, rel_tol=1e-9):
            raise ExerciseIncomplete(f"{name}({eps}, {decay}, {floor}) returned {got:.6g}; expected {expected:.6g}.")
    _ok(f"{name} decays and never goes below its floor ({len(cases)} cases).")


class _Corridor(gym.Env):
    """A test environment: the observation is the step count; ends after ``length`` steps."""

    observation_space = spaces.Box(-1.0, 1000.0, (4,), np.float64)
    action_space = spaces.Discrete(2)

    def __init__(self, length: int, truncate: bool) -> None:
        self.length, self.truncate, self.t = length, truncate, 0
        self.reset_seeds: list[int | None] = []
        self.steps_after_end = 0

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self.reset_seeds.append(seed)
        self.t = 0
        return np.zeros(4), {}

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self.t >= self.length:
            self.steps_after_end += 1
        self.t += 1
        ended = self.t >= self.length
        obs = np.array([float(self.t), 0.0, 0.0, 0.0])
        return obs, 1.0, ended and not self.truncate, ended and self.truncate, {}


def check_train_agent(train_agent: Callable[..., Any]) -> None:
    """Check ``train_agent(env, agent, num_episodes, seed) -> list of returns`` (notebook 04).

    Runs it on small test environments whose episodes end by termination or by truncation, and
    watches what it passes to ``agent.update_q_value``.
    """
    from helpers.agent import QLearningAgent
    from helpers.discretization import Discretizer

    name = "train_agent"
    _check_callable(name, train_agent)

    class Watched(QLearningAgent):
        def __init__(self) -> None:
            d = Discretizer([np.arange(0.5, 20.0), [], [], []])
            super().__init__(
                d.shape,
                2,
                epsilon=1.0,
                rng=np.random.default_rng(0),
                discretizer=d,
                learning_rate_schedule=ExponentialDecay(0.99, 0.01),
            )
            self.updates: list[tuple] = []
            self.decays = 0
            self.alpha_decays = 0

        def update_q_value(self, state, action, reward, next_state, terminated):
            self.updates.append((state, action, reward, next_state, terminated))
            return super().update_q_value(state, action, reward, next_state, terminated)

        def decay_epsilon(self) -> None:
            self.decays += 1
            super().decay_epsilon()

        def decay_learning_rate(self) -> None:
            self.alpha_decays += 1
            super().decay_learning_rate()

    for truncate in (False, True):
        env, agent = _Corridor(length=5, truncate=truncate), Watched()
        returns = _call(name, train_agent, env, agent, 3, 42)
        try:
            returns = [float(r) for r in returns]
        except (TypeError, ValueError):
            raise ExerciseIncomplete(f"{name} must return the list of episode returns, got {returns!r}.") from None
        if len(returns) != 3:
            raise ExerciseIncomplete(f"{name} ran 3 episodes but returned {len(returns)} returns; one per episode.")
        if env.steps_after_end:
            raise ExerciseIncomplete(
                f"{name} kept stepping after the episode ended. Stop when terminated or truncated is True."
            )
        if returns != [5.0, 5.0, 5.0]:
            raise ExerciseIncomplete(
                f"each test episode lasts 5 steps with reward 1, so every return is 5; {name} returned {returns}."
            )
        if env.reset_seeds[:1] != [42]:
            raise ExerciseIncomplete(
                f"{name} must seed the first reset with the seed it is given: env.reset(seed=seed); "
                f"the first reset got seed={env.reset_seeds[0] if env.reset_seeds else 'no reset at all'}."
            )
        if len(agent.updates) != 15:
            raise ExerciseIncomplete(
                f"{name} called agent.update_q_value {len(agent.updates)} times in 3 episodes of 5 steps; once per "
                "step is expected (15)."
            )
        flags = [bool(u[4]) for u in agent.updates]
        expected = [False] * 4 + [not truncate]
        if truncate and any(flags):
            raise ExerciseIncomplete(
                f"{name} treats a truncated episode as terminal: pass `terminated` to update_q_value, not "
                "`terminated or truncated`. A time limit is not a failure, so the update should still bootstrap."
            )
        if flags != expected * 3:
            raise ExerciseIncomplete(
                f"{name} passed terminated={flags[:5]} for a 5-step episode that terminated at its last step; "
                f"expected {expected}."
            )
        states = [u[0] for u in agent.updates[:5]]
        nexts = [u[3] for u in agent.updates[:5]]
        if states[1:] != nexts[:-1]:
            raise ExerciseIncomplete(
                f"{name} does not carry the state forward: after each step the next state becomes the current one."
            )
        if agent.decays != 3:
            raise ExerciseIncomplete(
                f"{name} called agent.decay_epsilon {agent.decays} times in 3 episodes; once per episode is expected."
            )
        if agent.alpha_decays != 3:
            raise ExerciseIncomplete(
                f"{name} called agent.decay_learning_rate {agent.alpha_decays} times in 3 episodes; call it once per "
                "episode, next to agent.decay_epsilon(), so that the learning rate follows its schedule too."
            )
    _ok(f"{name} runs episodes on the Gymnasium 1.x API and bootstraps through time limits.")


# ----------------------------------------------------------------------------- notebook 05
def check_evaluate_agent(evaluate_agent: Callable[..., Any]) -> None:
    """Check ``evaluate_agent(env, agent, num_episodes, seed) -> list of returns`` (notebook 05).

    The evaluation must be greedy (no exploration, whatever ``agent.epsilon`` is), must not
    learn, and must seed its episodes so that it is reproducible.
    """
    from helpers.config import get_preset
    from helpers.training import make_env

    name = "evaluate_agent"
    _check_callable(name, evaluate_agent)
    config = get_preset("tuned")
    agent = config.make_agent(np.random.default_rng(0))
    # A hand-made policy in the table: push the way the pole is rotating. Greedy, it keeps the
    # pole up for about 200 steps; with random actions the episode ends after about 20.
    spin_bins = agent.q_table.shape[3]
    agent.q_table[..., : spin_bins // 2, 0] = 1.0
    agent.q_table[..., spin_bins // 2 :, 1] = 1.0
    agent.epsilon = 1.0  # if the evaluation explores, its returns collapse
    q_before = agent.q_table.copy()
    env = make_env("CartPole-v1")
    try:
        returns = _call(name, evaluate_agent, env, agent, 5, 7)
        again = _call(name, evaluate_agent, env, agent, 5, 7)
    finally:
        env.close()
    try:
        returns = [float(r) for r in returns]
        again = [float(r) for r in again]
    except (TypeError, ValueError):
        raise ExerciseIncomplete(f"{name} must return the list of episode returns, got {returns!r}.") from None
    if len(returns) != 5:
        raise ExerciseIncomplete(f"{name} ran 5 episodes but returned {len(returns)} returns.")
    if not np.array_equal(agent.q_table, q_before):
        raise ExerciseIncomplete(f"{name} changed the Q-table: evaluation only plays, it must not call update_q_value.")
    greedy_env = make_env("CartPole-v1")
    try:
        reference = []
        for i in range(5):
            obs, _ = greedy_env.reset(seed=7 + i)
            total, done = 0.0, False
            while not done:
                obs, r, terminated, truncated, _ = greedy_env.step(agent.greedy_action(obs))
                total += r
                done = terminated or truncated
            reference.append(total)
    finally:
        greedy_env.close()
    if np.mean(returns) < 0.5 * np.mean(reference):
        raise ExerciseIncomplete(
            f"{name} scored {np.mean(returns):.0f} on average where the greedy policy scores {np.mean(reference):.0f}: "
            "it still explores. Act greedily (np.argmax of the Q-values, or agent.greedy_action) and ignore epsilon."
        )
    if returns != again:
        raise ExerciseIncomplete(
            f"{name} gave different returns for the same seed ({returns} then {again}). Seed each episode, "
            "e.g. env.reset(seed=seed + episode)."
        )
    if max(returns) > 500:
        raise ExerciseIncomplete(f"{name} returned {max(returns):g} for one episode; CartPole-v1 stops at 500 steps.")
    _ok(f"{name} plays greedily, learns nothing and is reproducible (mean {np.mean(returns):.0f} here).")


# ----------------------------------------------------------------------------- notebook 06
def check_moving_average(moving_average_fn: Callable[[Any, int], Any]) -> None:
    """Check ``moving_average(values, window) -> array`` (notebook 06): the mean of each run of
    ``window`` consecutive values, ``len(values) - window + 1`` of them."""
    name = "moving_average"
    _check_callable(name, moving_average_fn)
    rng = np.random.default_rng(6)
    cases = [(np.array([1.0, 2.0, 3.0, 4.0]), 2), (np.arange(10.0), 3), (rng.normal(size=200), 50), (np.ones(5), 5)]
    for values, window in cases:
        got = _call(name, moving_average_fn, values.copy(), window)
        try:
            arr = np.asarray(got, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ExerciseIncomplete(f"{name} must return an array of numbers, got {got!r}.") from None
        expected = moving_average(values, window)
        if len(arr) != len(expected):
            hint = ""
            if len(arr) == len(values):
                hint = " It has one value per input, as mode='same' gives; use mode='valid'."
            elif len(arr) == len(values) + window - 1:
                hint = " That is mode='full'; use mode='valid'."
            raise ExerciseIncomplete(
                f"for {len(values)} values and window {window}, {name} returned {len(arr)} values; expected "
                f"{len(expected)} (= {len(values)} - {window} + 1).{hint}"
            )
        if np.allclose(arr, expected * window) and window > 1:
            raise ExerciseIncomplete(f"{name} returned window sums, not means: divide by the window ({window}).")
        if not np.allclose(arr, expected):
            raise ExerciseIncomplete(
                f"{name}({np.round(values[:6], 3).tolist()}..., {window}) starts {np.round(arr[:3], 4).tolist()}; "
                f"expected {np.round(expected[:3], 4).tolist()}."
            )
    _ok(f"{name} is correct ({len(cases)} cases).")


# ----------------------------------------------------------------------------- notebook 08a
def check_wilson_interval(wilson_fn: Callable[[int, int], Any]) -> None:
    """Check ``wilson(successes, trials) -> (low, high)``, the Wilson 95% interval (notebook 08a).

    A z of 1.96 or of the exact 1.959964 both pass (they differ in the fifth decimal).
    """
    name = "wilson"
    _check_callable(name, wilson_fn)
    cases = [(98, 100), (3, 7), (50, 100), (0, 10), (10, 10), (1, 1), (17, 20)]
    for k, n in cases:
        got = _call(name, wilson_fn, k, n)
        try:
            low, high = (float(v) for v in got)
        except (TypeError, ValueError):
            raise ExerciseIncomplete(f"{name}({k}, {n}) must return two numbers (low, high), got {got!r}.") from None
        want_low, want_high = wilson_interval(k, n)
        if abs(low - want_low) <= 1e-3 and abs(high - want_high) <= 1e-3:
            continue
        p = k / n
        half = 1.96 * math.sqrt(p * (1 - p) / n)
        hint = ""
        if abs(low - (p - half)) <= 1e-3 and abs(high - (p + half)) <= 1e-3:
            hint = (
                " That is the normal-approximation interval p +- 1.96 sqrt(p(1-p)/n), which has zero width at"
                " 0/n and n/n; the Wilson interval adds z^2/(2n) to the centre and z^2/(4n^2) under the root."
            )
        elif abs(low - want_high) <= 1e-3 and abs(high - want_low) <= 1e-3:
            hint = " The two ends are swapped: return (low, high)."
        raise ExerciseIncomplete(
            f"for {k} successes in {n} trials, {name} returned ({low:.4f}, {high:.4f}); expected "
            f"({want_low:.4f}, {want_high:.4f}).{hint}"
        )
    _ok(f"{name} is correct ({len(cases)} cases, 0/n and n/n included).")
