"""Four one-step TD control methods on a table, one short class each (notebook 08b).

Sutton and Barto, *Reinforcement Learning: An Introduction* (2nd edition), chapter 6. After a step
``S, A -> R, S'`` each method moves its estimate ``Q(S, A)`` a fraction alpha of the way towards a
**target**; the four differ only in that target:

==================  ===========  ==============================================================
method              book         target (``R`` alone when the episode *terminated* at ``S'``)
==================  ===========  ==============================================================
SARSA               section 6.4  ``R + gamma * Q(S', A')``, ``A'`` the action really taken next
Q-learning          section 6.5  ``R + gamma * max_a Q(S', a)``
Expected SARSA      section 6.6  ``R + gamma * sum_a pi(a|S') Q(S', a)``, pi the epsilon-greedy policy
Double Q-learning   section 6.7  ``R + gamma * Q2(S', argmax_a Q1(S', a))`` to update Q1, or the
                                 same with 1 and 2 swapped, a coin flip deciding which
==================  ===========  ==============================================================

The targets are pure functions (:func:`sarsa_target`, :func:`q_learning_target`,
:func:`expected_sarsa_target`, :func:`double_q_target`) of the next state's row of the table,
``Q(S', .)``. They accept one row, as the classes pass it, or a stack of rows, one per run, as
:mod:`helpers.tabular.examples` passes them to train thousands of runs at once: the same code, so
one agent and the vectorized runs follow exactly the same rules, to the last bit.

The classes act epsilon-greedily with :func:`epsilon_greedy_action`. Every decision takes exactly
two uniform numbers on [0, 1) from the agent's own ``rng`` (never the global ``np.random`` state),
and Double Q-learning takes one more per update for its coin, so that a run is fixed by its seed.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from helpers._validation import check_flag, check_int, check_number, check_rng

__all__ = [
    "DoubleQLearning",
    "ExpectedSarsa",
    "QLearning",
    "Sarsa",
    "TabularAgent",
    "double_q_target",
    "epsilon_greedy_action",
    "epsilon_greedy_probabilities",
    "expected_sarsa_target",
    "q_learning_target",
    "sarsa_target",
]


# --------------------------------------------------------------------------------- the policy
def epsilon_greedy_probabilities(values: ArrayLike, epsilon: float) -> np.ndarray:
    """The epsilon-greedy policy pi(a|s) for one row of action values, or for each of many rows.

    Taught in notebook 08b (Expected SARSA's target). Every action gets ``epsilon / n_actions``
    (exploring picks an action uniformly at random), and the greedy action gets the remaining
    ``1 - epsilon`` on top; when several actions tie for the best value, they share it evenly,
    as random tie-breaking does.

    Args:
        values: ``Q(s, .)``, shape ``(n_actions,)``, or one row per state or run, ``(..., n_actions)``.
        epsilon: The exploration rate, in [0, 1].

    Returns:
        The probabilities, the same shape as ``values``; each row sums to 1.

    Example:
        >>> epsilon_greedy_probabilities([0.0, 2.0, 1.0, 2.0], 0.2).round(3).tolist()
        [0.05, 0.45, 0.05, 0.45]
    """
    epsilon = _check_unit("epsilon", epsilon)
    values = _rows("values", values)
    n_actions = values.shape[-1]
    greedy = values == _max_last(values)[..., np.newaxis]
    n_greedy = _count_last(greedy)[..., np.newaxis]
    return epsilon / n_actions + (1.0 - epsilon) * greedy / n_greedy


def epsilon_greedy_action(values: ArrayLike, epsilon: float, u: ArrayLike, v: ArrayLike) -> int | np.ndarray:
    """Epsilon-greedy choice from the two uniform numbers ``u`` and ``v`` (notebook 08b).

    Explore when ``u < epsilon``: action ``floor(v * n_actions)``, uniform over all actions. Else
    act greedily, and if several actions tie for the best value, take tied action number
    ``floor(v * n_tied)`` among them: ties broken at random. (``np.argmax`` alone would always
    take the first of them, and on a fresh all-zero table always the same action.)

    The random numbers are arguments rather than drawn here so that one agent
    (:meth:`TabularAgent.choose_action` draws them from its ``rng``) and many runs at once (one
    ``u`` and ``v`` per run) make the same choice from the same numbers.

    Args:
        values: ``Q(s, .)``, shape ``(n_actions,)``, or one row per run, ``(n_runs, n_actions)``.
        epsilon: The exploration rate, in [0, 1].
        u: Uniform on [0, 1): explore or not. One number per row.
        v: Uniform on [0, 1): which action. One number per row.

    Returns:
        The action: an ``int`` for one row, an integer array for many.

    Example:
        >>> epsilon_greedy_action([0.0, 1.0, 1.0], 0.1, u=0.5, v=0.7)  # greedy: tied 1 and 2, v picks 2
        2
    """
    epsilon = _check_unit("epsilon", epsilon)
    values = _rows("values", values)
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    n_actions = values.shape[-1]
    greedy = values == _max_last(values)[..., np.newaxis]
    # seen[j]: how many greedy actions there are among actions 0 .. j; seen[-1] counts them all.
    seen = [greedy[..., 0].astype(np.int64)]
    for j in range(1, n_actions):
        seen.append(seen[-1] + greedy[..., j])
    # Take greedy action number k (from 0) among the tied ones, k = floor(v * n_tied) (k = 0 if
    # there is no tie). It sits at position "how many j have seen[j] <= k".
    k = (v * seen[-1]).astype(np.int64)
    greedy_action = np.zeros_like(k)
    for count in seen[:-1]:
        greedy_action = greedy_action + (count <= k)
    random_action = (v * n_actions).astype(np.int64)
    action = np.where(u < epsilon, random_action, greedy_action)
    return int(action) if action.ndim == 0 else action


# --------------------------------------------------------------------------------- the targets
def q_learning_target(reward: ArrayLike, next_q: ArrayLike, gamma: float, terminated: ArrayLike) -> float | np.ndarray:
    """Q-learning's target ``R + gamma * max_a Q(S', a)`` (book section 6.5; notebook 08b).

    The best value in the next state, whatever the agent will really do there: Q-learning learns
    the greedy policy's values while it explores (off-policy).

    Args:
        reward: ``R``, the reward of the step.
        next_q: ``Q(S', .)``, the next state's row of the table (or one row per run).
        gamma: The discount, in [0, 1].
        terminated: True if the episode really ended at ``S'`` (then the target is ``R``: no
            future). Pass the environment's ``terminated``, never ``terminated or truncated``: a
            time limit is no end of the world, and a truncated step still bootstraps.

    Example:
        >>> q_learning_target(-1.0, [-3.0, -2.0, -5.0, -4.0], gamma=0.9, terminated=False)
        -2.8
    """
    next_q = _rows("next_q", next_q)
    return _target(reward, gamma, terminated, _max_last(next_q))


def sarsa_target(
    reward: ArrayLike, next_q: ArrayLike, next_action: ArrayLike, gamma: float, terminated: ArrayLike
) -> float | np.ndarray:
    """SARSA's target ``R + gamma * Q(S', A')`` (book section 6.4; notebook 08b).

    ``A'`` is the action the agent will really take in ``S'``, exploratory or not: SARSA learns the
    values of the epsilon-greedy policy it follows (on-policy), the risk of a random step included.

    Args:
        reward: ``R``, the reward of the step.
        next_q: ``Q(S', .)``, the next state's row of the table (or one row per run).
        next_action: ``A'``, the next action (one per run for many rows). Ignored where the
            episode terminated.
        gamma: The discount, in [0, 1].
        terminated: True if the episode really ended at ``S'`` (target ``R``); a truncated step
            bootstraps.

    Example:
        >>> sarsa_target(-1.0, [-3.0, -2.0, -5.0, -4.0], next_action=2, gamma=0.9, terminated=False)
        -5.5
    """
    next_q = _rows("next_q", next_q)
    if next_action is None:
        if not np.all(terminated):
            raise ValueError("sarsa_target needs next_action, A' (the action taken in S'), unless terminated.")
        next_action = np.zeros(next_q.shape[:-1], dtype=np.int64)
    next_action = np.asarray(next_action)
    if next_action.shape != next_q.shape[:-1]:
        raise ValueError(
            f"next_action must be one action per row of next_q: next_q has {next_q.shape[:-1] or 'one'} "
            f"row(s) but next_action has shape {next_action.shape}."
        )
    n_actions = next_q.shape[-1]
    if next_action.dtype.kind not in "iu" or np.any((next_action < 0) | (next_action >= n_actions)):
        got = next_action.item() if next_action.ndim == 0 else next_action.tolist()
        raise ValueError(f"next_action must be an action from 0 to {n_actions - 1}, got {got!r}.")
    # Q(S', A'): one value per row (where the episode terminated it is looked up but not used).
    if next_q.ndim == 1:
        value = next_q[next_action]
    else:
        rows = next_q.reshape(-1, n_actions)
        value = rows[np.arange(len(rows)), next_action.reshape(-1)].reshape(next_action.shape)
    return _target(reward, gamma, terminated, value)


def expected_sarsa_target(
    reward: ArrayLike, next_q: ArrayLike, epsilon: float, gamma: float, terminated: ArrayLike
) -> float | np.ndarray:
    """Expected SARSA's target ``R + gamma * sum_a pi(a|S') Q(S', a)`` (book section 6.6; notebook 08b).

    SARSA's target averaged over the next action the epsilon-greedy policy pi could take
    (:func:`epsilon_greedy_probabilities`), instead of sampled: the same expected update as SARSA,
    without the noise of the random ``A'``. The average works out to

        ``(epsilon / n_actions) * sum_a Q(S', a) + (1 - epsilon) * max_a Q(S', a)``

    so ties between greedy actions do not change it. With ``epsilon = 0`` it is Q-learning's target.

    Args:
        reward: ``R``, the reward of the step.
        next_q: ``Q(S', .)``, the next state's row of the table (or one row per run).
        epsilon: The exploration rate of the policy being evaluated, in [0, 1].
        gamma: The discount, in [0, 1].
        terminated: True if the episode really ended at ``S'`` (target ``R``); a truncated step
            bootstraps.

    Example:
        >>> round(expected_sarsa_target(-1.0, [-3.0, -2.0, -5.0, -4.0], epsilon=0.2, gamma=1.0, terminated=False), 9)
        -3.3
    """
    next_q = _rows("next_q", next_q)
    pi = epsilon_greedy_probabilities(next_q, epsilon)
    return _target(reward, gamma, terminated, _sum_last(pi * next_q))


def double_q_target(
    reward: ArrayLike, next_q_a: ArrayLike, next_q_b: ArrayLike, gamma: float, terminated: ArrayLike
) -> float | np.ndarray:
    """Double Q-learning's target for table A: ``R + gamma * Q_B(S', argmax_a Q_A(S', a))`` (section 6.7).

    Taught in notebook 08b. Table A picks the action it believes best, table B says what that
    action is worth. ``max_a Q(S', a)`` over noisy estimates is biased upwards (the largest of
    several noisy numbers tends to be one whose noise is positive); B's noise is independent of
    the choice A made, so ``Q_B(S', argmax_a Q_A)`` is not. Note that it is not ``max_a Q_B(S', a)``,
    which is Q-learning's biased target again.

    When several actions tie for A's best value, the target takes the mean of B's values over
    them: what breaking the tie at random gives on average, without using up a random number.

    Args:
        reward: ``R``, the reward of the step.
        next_q_a: ``Q_A(S', .)``, the next state's row of the table being updated (chooses).
        next_q_b: ``Q_B(S', .)``, the same row of the other table (evaluates).
        gamma: The discount, in [0, 1].
        terminated: True if the episode really ended at ``S'`` (target ``R``); a truncated step
            bootstraps.

    Example:
        >>> double_q_target(0.0, [1.0, 3.0, 2.0], [5.0, 0.5, 4.0], gamma=1.0, terminated=False)  # not 5.0
        0.5
    """
    next_q_a = _rows("next_q_a", next_q_a)
    next_q_b = _rows("next_q_b", next_q_b)
    if next_q_a.shape != next_q_b.shape:
        raise ValueError(
            f"next_q_a and next_q_b must be the same state's rows of two tables of the same shape, got shapes "
            f"{next_q_a.shape} and {next_q_b.shape}."
        )
    chosen = next_q_a == _max_last(next_q_a)[..., np.newaxis]
    value = _sum_last(np.where(chosen, next_q_b, 0.0)) / _count_last(chosen)
    return _target(reward, gamma, terminated, value)


def _target(reward: ArrayLike, gamma: float, terminated: ArrayLike, next_value: np.ndarray) -> float | np.ndarray:
    """``R`` where the episode terminated, else ``R + gamma * next_value``."""
    gamma = _check_unit("gamma", gamma)
    target = np.where(terminated, reward, reward + gamma * next_value)
    return float(target) if target.ndim == 0 else target


# Reductions over the actions (the last axis), one column at a time. A table has a handful of
# actions and the vectorized examples hundreds of rows: NumPy's own reductions over such a short
# axis are several times slower than a few column operations. And np.sum may add a row's numbers
# in another order for many rows than for one (floating-point sums depend on the order in the last
# bit); adding column by column gives the same bits for one row as for a stack of rows, so one
# agent and many runs at once compute identical targets.
def _sum_last(x: np.ndarray) -> np.ndarray:
    """Sum over the last axis, the columns added left to right."""
    total = x[..., 0]
    for j in range(1, x.shape[-1]):
        total = total + x[..., j]
    return total


def _max_last(x: np.ndarray) -> np.ndarray:
    """Maximum over the last axis."""
    best = x[..., 0]
    for j in range(1, x.shape[-1]):
        best = np.maximum(best, x[..., j])
    return best


def _count_last(mask: np.ndarray) -> np.ndarray:
    """Number of True values along the last axis."""
    return _sum_last(mask.astype(np.int64))


def _check_unit(name: str, value: object) -> float:
    """``value`` as a float in [0, 1] (the fast path first: the examples call this every step)."""
    if type(value) is float and 0.0 <= value <= 1.0:
        return value
    return check_number(name, value, low=0.0, high=1.0)


def _rows(name: str, values: ArrayLike) -> np.ndarray:
    array = np.asarray(values, dtype=np.float64)
    if array.ndim == 0 or array.shape[-1] == 0:
        raise ValueError(f"{name} must be a row of action values, one per action, got {values!r}.")
    return array


# --------------------------------------------------------------------------------- the agents
class TabularAgent:
    """What the four methods share: the table, epsilon-greedy choice and the checks (notebook 08b).

    A subclass says only what its target is (:meth:`target`), or, for Double Q-learning, how it
    updates. Everything else is here.

    States and actions are whole numbers: states ``0 .. n_states - 1``; in each state the actions
    ``0 .. n - 1``, with ``n = n_actions``, or ``n_actions[state]`` when states have different numbers
    of actions (the two states of the book's Example 6.7 have 2 and 10). The table ``q`` has shape
    ``(n_states, max actions)``; in a state with fewer actions the extra entries stay 0 and are never
    read.

    Args:
        n_states: Number of states.
        n_actions: Number of actions in every state, or a list with each state's number.
        alpha: Step size alpha in (0, 1]: how far each update moves ``Q(S, A)`` towards its target.
        gamma: Discount gamma in [0, 1]; the book's chapter 6 examples use 1.
        epsilon: Exploration rate epsilon in [0, 1].
        rng: The agent's random generator, ``np.random.default_rng(seed)``: every random choice
            comes from it, so the same seed gives the same agent.

    Attributes:
        q: The table, shape ``(n_states, n_actions)``, zeros at the start as in the book.
        action_counts: Each state's number of actions.
    """

    #: The name the examples and printouts use.
    name: ClassVar[str] = "tabular agent"
    #: True if the target needs the next action A', which must then be chosen before the update.
    uses_next_action: ClassVar[bool] = False

    def __init__(
        self,
        n_states: int,
        n_actions: int | Sequence[int],
        *,
        alpha: float = 0.1,
        gamma: float = 1.0,
        epsilon: float = 0.1,
        rng: np.random.Generator,
    ) -> None:
        self.n_states: int = check_int("n_states", n_states, minimum=1)
        if isinstance(n_actions, numbers.Integral):
            counts = (check_int("n_actions", n_actions, minimum=1),) * self.n_states
        elif isinstance(n_actions, Sequence | np.ndarray) and not isinstance(n_actions, str):
            counts = tuple(check_int(f"n_actions[{i}]", n, minimum=1) for i, n in enumerate(n_actions))
            if len(counts) != self.n_states:
                raise ValueError(
                    f"n_actions as a list needs one number per state: {self.n_states} states, got {len(counts)}."
                )
        else:
            raise TypeError(f"n_actions must be a whole number or a list of them, one per state; got {n_actions!r}.")
        self.action_counts: tuple[int, ...] = counts
        self.n_actions: int = max(counts)
        self.alpha: float = check_number("alpha", alpha, low=0.0, high=1.0, low_open=True)
        self.gamma: float = check_number("gamma", gamma, low=0.0, high=1.0)
        self.epsilon: float = check_number("epsilon", epsilon, low=0.0, high=1.0)
        self.rng: np.random.Generator = check_rng(rng)
        self._make_tables()

    def _make_tables(self) -> None:
        self.q: np.ndarray = np.zeros((self.n_states, self.n_actions))

    def __repr__(self) -> str:
        actions = self.n_actions if len(set(self.action_counts)) == 1 else list(self.action_counts)
        return (
            f"{type(self).__name__}(n_states={self.n_states}, n_actions={actions}, alpha={self.alpha:g}, "
            f"gamma={self.gamma:g}, epsilon={self.epsilon:g})"
        )

    # ------------------------------------------------------------------ acting
    def action_values(self, state: int) -> np.ndarray:
        """``Q(state, .)`` over the state's actions (a copy): the values the agent acts on (notebook 08b)."""
        s = self._check_state("state", state)
        return self.q[s, : self.action_counts[s]].copy()

    def choose_action(self, state: int) -> int:
        """Epsilon-greedy on the table, ties broken at random (notebook 08b).

        Draws exactly two uniform numbers from ``rng`` for every decision, explored or not (see
        :func:`epsilon_greedy_action`), so that the agent's random stream stays in step with its
        decisions.
        """
        values = self.action_values(state)
        u = self.rng.random()
        v = self.rng.random()
        return epsilon_greedy_action(values, self.epsilon, u, v)

    # ------------------------------------------------------------------ learning
    def target(self, reward: float, next_state: int, next_action: int | None, terminated: bool) -> float:
        """The method's TD target for a step that ended in ``next_state`` (notebook 08b); each subclass defines it."""
        raise NotImplementedError(f"{type(self).__name__} must define its target.")

    def update(
        self,
        state: int,
        action: int,
        reward: float,
        next_state: int,
        next_action: int | None,
        terminated: bool,
    ) -> float:
        """Learn from one step ``S, A -> R, S'``; returns the TD error ``target - Q(S, A)`` (notebook 08b).

        Args:
            state: ``S``.
            action: ``A``, the action taken in ``S``.
            reward: ``R``.
            next_state: ``S'``.
            next_action: ``A'``, the action the agent will really take in ``S'``: SARSA's target
                needs it (choose it before the update); the other methods ignore it (None is fine).
            terminated: The environment's ``terminated`` flag, never ``terminated or truncated``:
                only a real end has no future; a step cut by a time limit still bootstraps.
        """
        s, a, r, s_next, a_next, terminated = self._check_step(
            state, action, reward, next_state, next_action, terminated
        )
        return self._move(self.q, s, a, self.target(r, s_next, a_next, terminated))

    def _move(self, table: np.ndarray, s: int, a: int, target: float) -> float:
        # Move a fraction alpha of the way from the old estimate to the target:
        # Q(S, A) <- Q(S, A) + alpha * (target - Q(S, A)). The TD error is how wrong it was.
        old = table[s, a]
        td_error = target - old
        table[s, a] = old + self.alpha * td_error
        return float(td_error)

    def _next_row(self, table: np.ndarray, next_state: int) -> np.ndarray:
        return table[next_state, : self.action_counts[next_state]]

    # ------------------------------------------------------------------ checks
    def _check_state(self, name: str, state: object) -> int:
        if isinstance(state, bool) or not isinstance(state, numbers.Integral):
            raise TypeError(f"{name} must be a whole-number state index, got {state!r}.")
        if not 0 <= state < self.n_states:
            raise ValueError(f"{name} {state} is outside the table: expected 0 to {self.n_states - 1}.")
        return int(state)

    def _check_action(self, name: str, action: object, state: int) -> int:
        if isinstance(action, bool) or not isinstance(action, numbers.Integral):
            raise TypeError(f"{name} must be a whole-number action, got {action!r}.")
        n = self.action_counts[state]
        if not 0 <= action < n:
            raise ValueError(f"{name} {action} is not an action of state {state}: expected 0 to {n - 1}.")
        return int(action)

    def _check_step(
        self, state: object, action: object, reward: object, next_state: object, next_action: object, terminated: object
    ) -> tuple[int, int, float, int, int | None, bool]:
        s = self._check_state("state", state)
        a = self._check_action("action", action, s)
        if isinstance(reward, bool) or not isinstance(reward, numbers.Real):
            raise TypeError(f"reward must be a number, got {reward!r} ({type(reward).__name__}).")
        if not math.isfinite(reward):
            raise ValueError(f"reward must be a finite number, got {reward!r}: a NaN or inf would spread through q.")
        s_next = self._check_state("next_state", next_state)
        terminated = check_flag("terminated", terminated)
        a_next = None if next_action is None else self._check_action("next_action", next_action, s_next)
        if a_next is None and self.uses_next_action and not terminated:
            raise ValueError(
                f"{type(self).__name__} needs next_action, the action the agent will take in next_state "
                f"{s_next}: choose it (choose_action(next_state)) before the update, got None."
            )
        return s, a, float(reward), s_next, a_next, terminated


class Sarsa(TabularAgent):
    """SARSA (book section 6.4), on-policy TD control (notebook 08b).

    Target ``R + gamma * Q(S', A')`` with ``A'`` the action really taken next, so the agent must
    choose ``A'`` *before* it updates: the loop is the book's box,

    .. code-block:: python

        action = agent.choose_action(state)
        while True:
            next_state, reward, terminated, truncated, _ = env.step(action)
            next_action = agent.choose_action(next_state)
            agent.update(state, action, reward, next_state, next_action, terminated)
            if terminated or truncated:
                break
            state, action = next_state, next_action
    """

    name: ClassVar[str] = "SARSA"
    uses_next_action: ClassVar[bool] = True

    def target(self, reward: float, next_state: int, next_action: int | None, terminated: bool) -> float:
        """``R + gamma * Q(S', A')`` (:func:`sarsa_target`)."""
        # next_action is None only where the episode terminated, and then the target is R alone.
        return sarsa_target(reward, self._next_row(self.q, next_state), next_action, self.gamma, terminated)


class QLearning(TabularAgent):
    """Q-learning (book section 6.5), off-policy TD control (notebook 08b).

    Target ``R + gamma * max_a Q(S', a)``. The next action is not needed, so the book's loop
    updates first and then chooses the next action from the updated table:

    .. code-block:: python

        while True:
            action = agent.choose_action(state)
            next_state, reward, terminated, truncated, _ = env.step(action)
            agent.update(state, action, reward, next_state, None, terminated)
            if terminated or truncated:
                break
            state = next_state
    """

    name: ClassVar[str] = "Q-learning"

    def target(self, reward: float, next_state: int, next_action: int | None, terminated: bool) -> float:
        """``R + gamma * max_a Q(S', a)`` (:func:`q_learning_target`); ``next_action`` is ignored."""
        return q_learning_target(reward, self._next_row(self.q, next_state), self.gamma, terminated)


class ExpectedSarsa(TabularAgent):
    """Expected SARSA (book section 6.6) under the agent's own epsilon-greedy policy (notebook 08b).

    Target ``R + gamma * sum_a pi(a|S') Q(S', a)``: SARSA's target averaged over ``A'`` instead of
    sampled. Like Q-learning it needs no next action, and uses the same loop.
    """

    name: ClassVar[str] = "Expected SARSA"

    def target(self, reward: float, next_state: int, next_action: int | None, terminated: bool) -> float:
        """``R + gamma * sum_a pi(a|S') Q(S', a)`` (:func:`expected_sarsa_target`); ``next_action`` is ignored."""
        row = self._next_row(self.q, next_state)
        return expected_sarsa_target(reward, row, self.epsilon, self.gamma, terminated)


class DoubleQLearning(TabularAgent):
    """Double Q-learning (book section 6.7): two tables, no maximization bias (notebook 08b).

    Each update flips a coin (one uniform number from ``rng``: below 0.5 means Q1). The chosen
    table A moves towards ``R + gamma * Q_B(S', argmax_a Q_A(S', a))`` (:func:`double_q_target`);
    the other table is left as it is. The agent acts epsilon-greedily on ``Q1 + Q2``. Same loop as
    Q-learning.

    Attributes:
        q1: The first table, shape ``(n_states, n_actions)``.
        q2: The second table.
    """

    name: ClassVar[str] = "Double Q-learning"

    def _make_tables(self) -> None:
        self.q1: np.ndarray = np.zeros((self.n_states, self.n_actions))
        self.q2: np.ndarray = np.zeros((self.n_states, self.n_actions))

    @property
    def q(self) -> np.ndarray:
        """``q1 + q2``, the table the agent acts on (a new array: to change the agent, change q1 or q2)."""
        return self.q1 + self.q2

    def action_values(self, state: int) -> np.ndarray:
        """``Q1(state, .) + Q2(state, .)``, the values the agent acts on."""
        s = self._check_state("state", state)
        n = self.action_counts[s]
        return self.q1[s, :n] + self.q2[s, :n]

    def target(
        self, reward: float, next_state: int, next_action: int | None, terminated: bool, *, table: int = 1
    ) -> float:
        """The target for Q1 (``table=1``: Q2 judges Q1's choice) or Q2 (``table=2``): :func:`double_q_target`."""
        if table not in (1, 2):
            raise ValueError(f"table must be 1 (the target for Q1) or 2 (for Q2), got {table!r}.")
        chooser, judge = (self.q1, self.q2) if table == 1 else (self.q2, self.q1)
        return double_q_target(
            reward, self._next_row(chooser, next_state), self._next_row(judge, next_state), self.gamma, terminated
        )

    def update(
        self,
        state: int,
        action: int,
        reward: float,
        next_state: int,
        next_action: int | None,
        terminated: bool,
    ) -> float:
        """One Double Q-learning update of Q1 or Q2 (a coin flip); returns that table's TD error.

        Same arguments as :meth:`TabularAgent.update`; ``next_action`` is ignored.
        """
        s, a, r, s_next, _, terminated = self._check_step(state, action, reward, next_state, next_action, terminated)
        # With probability 1/2 update Q1, judging Q1's choice with Q2; else the other way round.
        table = 1 if self.rng.random() < 0.5 else 2
        target = self.target(r, s_next, None, terminated, table=table)
        return self._move(self.q1 if table == 1 else self.q2, s, a, target)
