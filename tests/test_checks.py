"""The exercise checks pass any correct answer and name the common mistakes."""

import math

import numpy as np
import pytest

from helpers import checks
from helpers.checks import ExerciseIncomplete, check_wilson_interval


def fails(check, fn, *words):
    with pytest.raises(ExerciseIncomplete) as info:
        check(fn)
    message = str(info.value)
    for w in words:
        assert w in message, message
    assert "Traceback" not in message
    return message


def passes(check, fn, capsys):
    check(fn)
    out = capsys.readouterr().out
    assert out.startswith("✓") and out.count("\n") == 1


def test_the_message_is_all_jupyter_shows():
    error = ExerciseIncomplete("discretize_state is not written yet")
    assert error._render_traceback_() == ["✗ discretize_state is not written yet"]


def test_not_implemented_gets_a_plain_instruction():
    def stub(*args):
        raise NotImplementedError()

    for check in (checks.check_expected_value, checks.check_discretize_state, checks.check_train_agent):
        fails(check, stub, "is not written yet", "raise NotImplementedError()")


def test_an_error_in_student_code_points_at_their_line():
    def broken(values, probabilities):
        return values[10]

    message = fails(checks.check_expected_value, broken, "IndexError", "in your code, line", "values[10]")
    assert "helpers" not in message


# -------------------------------------------------------------- 00
def test_expected_value(capsys):
    passes(checks.check_expected_value, lambda v, p: float(np.dot(v, p)), capsys)
    passes(checks.check_expected_value, lambda v, p: sum(x * q for x, q in zip(v, p, strict=True)), capsys)
    fails(checks.check_expected_value, lambda v, p: float(np.mean(v)), "plain average", "probability")
    fails(checks.check_expected_value, lambda v, p: np.multiply(v, p), "must return one number")


def test_next_state_probabilities(capsys):
    passes(checks.check_next_state_probabilities, lambda p, m: np.dot(p, m), capsys)
    passes(
        checks.check_next_state_probabilities,
        lambda p, m: [sum(p[i] * m[i][j] for i in range(len(p))) for j in range(len(p))],
        capsys,
    )
    fails(checks.check_next_state_probabilities, lambda p, m: m @ p, "P @ p", "p @ P")
    fails(checks.check_next_state_probabilities, lambda p, m: (p @ m)[:1], "shape")


# -------------------------------------------------------------- 02
def digitize_reference(state, bins):
    out = []
    for i in range(len(state)):
        index = np.digitize(state[i], bins[i]) - 1
        out.append(min(max(index, 0), len(bins[i]) - 1))
    return tuple(out)


def searchsorted_variant(state, bins):
    idx = [np.searchsorted(b, x, side="right") - 1 for x, b in zip(state, bins, strict=True)]
    return tuple(int(np.clip(i, 0, len(b) - 1)) for i, b in zip(idx, bins, strict=True))


def test_discretize_state_accepts_any_correct_answer(capsys):
    passes(checks.check_discretize_state, digitize_reference, capsys)
    passes(checks.check_discretize_state, searchsorted_variant, capsys)


def test_discretize_state_mistakes():
    def no_minus_one(state, bins):
        return tuple(min(max(int(np.digitize(x, b)), 0), len(b) - 1) for x, b in zip(state, bins, strict=True))

    def no_clip(state, bins):
        return tuple(int(np.digitize(x, b)) - 1 for x, b in zip(state, bins, strict=True))

    def as_list(state, bins):
        return list(digitize_reference(state, bins))

    def right_closed(state, bins):
        return tuple(
            min(max(int(np.digitize(x, b, right=True)) - 1, 0), len(b) - 1) for x, b in zip(state, bins, strict=True)
        )

    fails(checks.check_discretize_state, no_minus_one, "off by one", "subtract 1")
    fails(checks.check_discretize_state, no_clip, "outside the table", "Clip")
    fails(checks.check_discretize_state, as_list, "must return a tuple", "list")
    fails(checks.check_discretize_state, right_closed, "off by one", "on an edge")
    fails(checks.check_discretize_state, lambda s, b: (0, 0), "4 whole-number indices")


# -------------------------------------------------------------- 03
def epsilon_greedy(q, epsilon, rng):
    if rng.random() < epsilon:
        return int(rng.integers(len(q)))
    return int(np.argmax(q))


def epsilon_greedy_random_ties(q, epsilon, rng):
    if rng.random() < epsilon:
        return int(rng.integers(len(q)))
    best = np.flatnonzero(q == q.max())
    return int(rng.choice(best))


def test_choose_action_accepts_any_valid_tie_break(capsys):
    passes(checks.check_choose_action, epsilon_greedy, capsys)
    passes(checks.check_choose_action, epsilon_greedy_random_ties, capsys)


def test_choose_action_mistakes():
    fails(checks.check_choose_action, lambda q, e, rng: int(np.argmax(q)), "never explores")
    # "Exploring" by always taking the worst action is not random exploration.
    fails(
        checks.check_choose_action,
        lambda q, e, rng: int(np.argmin(q)) if rng.random() < e else int(np.argmax(q)),
        "uniformly",
    )
    # Over 3 actions, exploring only among the worse two is not uniform either.
    fails(
        checks.check_choose_action,
        lambda q, e, rng: int(rng.choice(np.flatnonzero(q != q.max()))) if rng.random() < e else int(np.argmax(q)),
        "50/50",
    )
    fails(checks.check_choose_action, lambda q, e, rng: int(rng.integers(len(q))), "never", "exploits")
    fails(checks.check_choose_action, lambda q, e, rng: np.argmax(q) if rng.random() > e else 0.0, "as an int")
    fails(
        checks.check_choose_action,
        lambda q, e, rng: int(np.random.randint(len(q))) if np.random.random() < e else int(np.argmax(q)),  # noqa: NPY002
        "same seed",
        "rng argument",
    )
    fails(
        checks.check_choose_action,
        lambda q, e, rng: int(rng.integers(len(q))) if rng.random() < e / 3 else int(np.argmax(q)),
        "50/50",
    )


def q_update(q, s, a, r, s2, terminated, alpha, gamma):
    target = r + gamma * np.max(q[s2]) * (1 - int(terminated))
    q[s + (a,)] += alpha * (target - q[s + (a,)])


def test_update_q_value(capsys):
    passes(checks.check_update_q_value, q_update, capsys)

    def loop_version(q, s, a, r, s2, terminated, alpha, gamma):
        best = max(q[s2][i] for i in range(q.shape[-1]))
        future = 0.0 if terminated else gamma * best
        q[s][a] = q[s][a] + alpha * (r + future - q[s][a])

    passes(checks.check_update_q_value, loop_version, capsys)


def test_update_q_value_mistakes():
    def bootstrap_always(q, s, a, r, s2, terminated, alpha, gamma):
        q_update(q, s, a, r, s2, False, alpha, gamma)

    def no_alpha(q, s, a, r, s2, terminated, alpha, gamma):
        q[s + (a,)] = r + gamma * np.max(q[s2]) * (1 - terminated)

    def uses_min(q, s, a, r, s2, terminated, alpha, gamma):
        target = r + gamma * np.min(q[s2]) * (1 - terminated)
        q[s + (a,)] += alpha * (target - q[s + (a,)])

    def returns_copy(q, s, a, r, s2, terminated, alpha, gamma):
        q = q.copy()
        q_update(q, s, a, r, s2, terminated, alpha, gamma)
        return q

    fails(checks.check_update_q_value, bootstrap_always, "bootstraps on a terminal state")
    fails(checks.check_update_q_value, no_alpha, "forgot alpha")
    fails(checks.check_update_q_value, uses_min, "min")
    fails(checks.check_update_q_value, returns_copy, "did not change q_table", "in place")


# -------------------------------------------------------------- 04
def test_decay_epsilon(capsys):
    passes(checks.check_decay_epsilon, lambda e, d, f: max(f, e * d), capsys)
    fails(checks.check_decay_epsilon, lambda e, d, f: e * d if e > f else e, "below the floor")


def train_reference(env, agent, num_episodes, seed, *, done_flag=lambda te, tr: te, old_api=False, decay_alpha=True):
    returns = []
    for episode in range(num_episodes):
        obs, _ = env.reset(seed=seed if episode == 0 else None)
        state = agent.discretizer.indices(obs)
        total, done = 0.0, False
        while not done:
            action = agent.choose_action(state)
            if old_api:
                obs, reward, done, _info = env.step(action)
            else:
                obs, reward, terminated, truncated, _ = env.step(action)
            next_state = agent.discretizer.indices(obs)
            agent.update_q_value(state, action, reward, next_state, done_flag(terminated, truncated))
            state, total = next_state, total + reward
            done = terminated or truncated
        agent.decay_epsilon()
        if decay_alpha:
            agent.decay_learning_rate()
        returns.append(total)
    return returns


def test_train_agent(capsys):
    passes(checks.check_train_agent, train_reference, capsys)


def test_train_agent_mistakes():
    fails(
        checks.check_train_agent,
        lambda *a: train_reference(*a, done_flag=lambda te, tr: te or tr),
        "treats a truncated episode as terminal",
    )
    fails(checks.check_train_agent, lambda *a: train_reference(*a, old_api=True), "five values")

    def no_seed(env, agent, num_episodes, seed):
        real_reset = env.reset
        env.reset = lambda seed=None, options=None: real_reset()  # the seed never reaches the env
        return train_reference(env, agent, num_episodes, seed)

    fails(checks.check_train_agent, no_seed, "seed the first reset")
    fails(checks.check_train_agent, lambda *a: train_reference(*a, decay_alpha=False), "decay_learning_rate")


# -------------------------------------------------------------- 05
def evaluate_reference(env, agent, num_episodes, seed):
    returns = []
    for i in range(num_episodes):
        obs, _ = env.reset(seed=seed + i)
        total, done = 0.0, False
        while not done:
            obs, r, terminated, truncated, _ = env.step(agent.greedy_action(obs))
            total, done = total + r, terminated or truncated
        returns.append(total)
    return returns


def test_evaluate_agent(capsys):
    passes(checks.check_evaluate_agent, evaluate_reference, capsys)


def test_evaluate_agent_mistakes():
    def explores(env, agent, num_episodes, seed):
        returns = []
        for i in range(num_episodes):
            obs, _ = env.reset(seed=seed + i)
            total, done = 0.0, False
            while not done:
                action = agent.choose_action(agent.discretizer.indices(obs))
                obs, r, terminated, truncated, _ = env.step(action)
                total, done = total + r, terminated or truncated
            returns.append(total)
        return returns

    def unseeded(env, agent, num_episodes, seed):
        return evaluate_reference(env, agent, num_episodes, int(np.random.default_rng().integers(10**6)))

    fails(checks.check_evaluate_agent, explores, "still explores")
    fails(checks.check_evaluate_agent, unseeded, "same seed", "Seed each episode")


# -------------------------------------------------------------- 06
def test_moving_average(capsys):
    passes(checks.check_moving_average, lambda x, w: np.convolve(x, np.ones(w) / w, mode="valid"), capsys)
    passes(checks.check_moving_average, lambda x, w: [sum(x[i : i + w]) / w for i in range(len(x) - w + 1)], capsys)
    fails(checks.check_moving_average, lambda x, w: np.convolve(x, np.ones(w) / w, mode="same"), "mode='same'")
    fails(checks.check_moving_average, lambda x, w: np.convolve(x, np.ones(w), mode="valid"), "window sums")


# ----------------------------------------------------------------------------- notebook 08a
def _wilson_by_hand(k, n, z=1.96):
    p = k / n
    d = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z / d * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


def test_wilson_check_passes_a_correct_answer(capsys):
    check_wilson_interval(_wilson_by_hand)
    assert capsys.readouterr().out.startswith("✓")


def test_wilson_check_names_the_normal_approximation():
    def wald(k, n):
        p = k / n
        half = 1.96 * math.sqrt(p * (1 - p) / n)
        return p - half, p + half

    with pytest.raises(ExerciseIncomplete, match="normal-approximation interval"):
        check_wilson_interval(wald)


def test_wilson_check_names_swapped_ends_and_wrong_types():
    with pytest.raises(ExerciseIncomplete, match="swapped"):
        check_wilson_interval(lambda k, n: _wilson_by_hand(k, n)[::-1])
    with pytest.raises(ExerciseIncomplete, match="must return two numbers"):
        check_wilson_interval(lambda k, n: k / n)


def test_wilson_check_on_an_unfinished_stub():
    def stub(k, n):
        raise NotImplementedError()

    with pytest.raises(ExerciseIncomplete, match="not written yet"):
        check_wilson_interval(stub)
