"""The vectorized trainer's inner loops, compiled with numba (notebook 08a, behind ``train_agents``).

Each function is a plain loop over the agents, written as the single agent's code is
(``QLearningAgent.choose_action``, ``update_q_value``, the schedules), so that the floats come out
the same. numba compiles them to machine code on first use (cached on disk afterwards): a NumPy
version of the same step needs some forty array operations, each with a fixed cost of about a
microsecond, which at 100 agents costs more than the environment's own step.

Schedule codes (one per agent): 0 the original tutorial's decay, 1 exponential decay with a floor, 2 linear
decay, -1 none (a fixed learning rate).
"""

from __future__ import annotations

import numpy as np
from numba import njit

SOURCE, EXPONENTIAL, LINEAR, NONE = 0, 1, 2, -1


@njit(cache=True)
def rows_of(obs, base, group, start, stop, columns, cuts, strides, out):  # pragma: no cover - compiled
    """``out[i]``: the table row of env ``i``'s state, ``base[i] + sum_k index_k * stride_k``.

    A variable's index is the number of its cut points at or below its value, so the row adds
    the stride of every cut point the value has reached. Group ``g``'s cut points are
    ``start[g]:stop[g]`` of ``columns`` (which variable), ``cuts`` and ``strides``.
    """
    for i in range(obs.shape[0]):
        row = base[i]
        g = group[i]
        for j in range(start[g], stop[g]):
            if obs[i, columns[j]] >= cuts[j]:
                row += strides[j]
        out[i] = row


@njit(cache=True)
def choose(q, rows, uniforms, read, acting, eps, tie_random, action):  # pragma: no cover - compiled
    """Epsilon-greedy actions, two uniform numbers per acting agent, as ``choose_action`` draws them.

    ``q`` is the flat table (Q(s, a) at ``2 * row + a``); agent ``i`` reads its numbers at
    ``uniforms[read[i]]`` and ``uniforms[read[i] + 1]``. An agent that is not acting (its env
    is in the autoreset step, which ignores the action) draws nothing.
    """
    for i in range(rows.shape[0]):
        if not acting[i]:
            action[i] = 0
            continue
        u = uniforms[read[i]]
        v = uniforms[read[i] + 1]
        read[i] += 2
        q0 = q[2 * rows[i]]
        q1 = q[2 * rows[i] + 1]
        if u < eps[i] or (q0 == q1 and tie_random[i]):
            action[i] = 1 if v >= 0.5 else 0  # int(v * 2)
        else:
            action[i] = 1 if q1 > q0 else 0


@njit(cache=True)
def _schedule(value, kind, a, b):  # pragma: no cover - compiled
    if kind == SOURCE:  # a = decay, b = minimum
        return value * a if value > b else value
    if kind == EXPONENTIAL:  # a = decay, b = floor
        scaled = value * a
        return scaled if scaled > b else b
    if kind == LINEAR:  # a = step, b = end
        following = value - a
        return b if following <= b + 1e-6 * a else following
    return value


@njit(cache=True)
def learn(
    q,
    rows,
    next_rows,
    action,
    reward,
    terminated,
    truncated,
    acting,
    budget,
    steps,
    total_return,
    alpha,
    gamma,
    eps,
    eps_kind,
    eps_a,
    eps_b,
    alpha_kind,
    alpha_a,
    alpha_b,
    ended,
):  # pragma: no cover - compiled
    """The Q-learning update for every acting agent within its budget, then the episode ends.

    Bootstraps unless ``terminated``. An agent whose episode ended is written into ``ended``
    (its epsilon and alpha decay), and is marked as not acting for the next step, the vector
    env's autoreset step. Returns ``(agents whose episode ended, agents still within budget)``.
    """
    count = 0
    within = 0
    for i in range(rows.shape[0]):
        active = steps[i] < budget
        if acting[i] and active:
            cell = 2 * rows[i] + action[i]
            old = q[cell]
            if terminated[i]:
                target = reward[i] * 1.0
            else:
                a = q[2 * next_rows[i]]
                b = q[2 * next_rows[i] + 1]
                target = reward[i] + gamma[i] * (a if a >= b else b)
            q[cell] = old + alpha[i] * (target - old)
            steps[i] += 1
        total_return[i] += reward[i]
        done = terminated[i] or truncated[i]
        acting[i] = not done
        if done and active:
            ended[count] = i
            count += 1
            eps[i] = _schedule(eps[i], eps_kind[i], eps_a[i], eps_b[i])
            alpha[i] = _schedule(alpha[i], alpha_kind[i], alpha_a[i], alpha_b[i])
        if steps[i] < budget:
            within += 1
    return count, within


def schedule_codes(schedules: list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-agent (kind, a, b) arrays for ``learn`` from a list of schedule objects (or None)."""
    from helpers.schedules import ExponentialDecay, LinearDecay, SourceDecay

    kind = np.full(len(schedules), NONE, dtype=np.int64)
    a = np.zeros(len(schedules))
    b = np.zeros(len(schedules))
    for i, s in enumerate(schedules):
        if isinstance(s, SourceDecay):
            kind[i], a[i], b[i] = SOURCE, s.decay, s.minimum
        elif isinstance(s, ExponentialDecay):
            kind[i], a[i], b[i] = EXPONENTIAL, s.decay, s.floor
        elif isinstance(s, LinearDecay):
            kind[i], a[i], b[i] = LINEAR, (s.start - s.end) / s.steps, s.end
        elif s is not None:
            raise TypeError(f"unknown schedule {s!r}")
    return kind, a, b
