"""helpers.tabular.methods: the four TD targets on hand-computed cases, the agents' updates and checks."""

import math

import numpy as np
import pytest

from helpers.tabular.methods import (
    DoubleQLearning,
    ExpectedSarsa,
    QLearning,
    Sarsa,
    TabularAgent,
    double_q_target,
    epsilon_greedy_action,
    epsilon_greedy_probabilities,
    expected_sarsa_target,
    q_learning_target,
    sarsa_target,
)

ROW = [-3.0, -2.0, -5.0, -4.0]  # Q(S', .): action 1 is greedy
METHODS = (QLearning, Sarsa, ExpectedSarsa, DoubleQLearning)


def make(method, n_states=4, n_actions=2, seed=0, **kwargs):
    settings = {"alpha": 0.5, "gamma": 1.0, "epsilon": 0.1} | kwargs
    return method(n_states, n_actions, rng=np.random.default_rng(seed), **settings)


# --------------------------------------------------------------------------------- targets
def test_q_learning_target_takes_the_best_next_value():
    assert q_learning_target(-1.0, ROW, 0.9, False) == pytest.approx(-1.0 + 0.9 * -2.0)
    assert q_learning_target(-1.0, ROW, 0.9, True) == -1.0


def test_sarsa_target_takes_the_next_action_even_when_it_is_not_greedy():
    # A' = 2 is an exploratory action: SARSA's target uses its value -5, not the best -2.
    assert sarsa_target(-1.0, ROW, 2, 0.9, False) == pytest.approx(-1.0 + 0.9 * -5.0)
    assert sarsa_target(-1.0, ROW, 1, 0.9, False) == pytest.approx(q_learning_target(-1.0, ROW, 0.9, False))
    assert sarsa_target(-1.0, ROW, 2, 0.9, True) == -1.0
    assert sarsa_target(-1.0, ROW, None, 0.9, True) == -1.0  # no A' needed at the end


def test_expected_sarsa_target_weights_the_greedy_action_with_its_extra_share():
    # epsilon 0.2 over 4 actions: 0.05 each, and the greedy action (value -2) 0.05 + 0.8 = 0.85.
    expected = 0.05 * (-3 - 5 - 4) + 0.85 * -2
    assert expected_sarsa_target(-1.0, ROW, 0.2, 1.0, False) == pytest.approx(-1.0 + expected)
    assert expected_sarsa_target(-1.0, ROW, 0.2, 1.0, True) == -1.0


def test_expected_sarsa_target_with_tied_greedy_actions():
    row = [1.0, 3.0, 3.0, 0.0]  # actions 1 and 2 tie: they share the 0.8 (0.45 each)
    pi = epsilon_greedy_probabilities(row, 0.2)
    np.testing.assert_allclose(pi, [0.05, 0.45, 0.45, 0.05])
    assert expected_sarsa_target(0.0, row, 0.2, 1.0, False) == pytest.approx(0.05 * 1 + 0.45 * 3 + 0.45 * 3)
    # The book's average equals (epsilon / n) * sum + (1 - epsilon) * max, ties or not.
    assert expected_sarsa_target(0.0, row, 0.2, 1.0, False) == pytest.approx(0.2 / 4 * sum(row) + 0.8 * 3)


def test_expected_sarsa_target_between_q_learning_and_the_mean():
    assert expected_sarsa_target(-1.0, ROW, 0.0, 1.0, False) == q_learning_target(-1.0, ROW, 1.0, False)
    assert expected_sarsa_target(-1.0, ROW, 1.0, 1.0, False) == pytest.approx(-1.0 + np.mean(ROW))


def test_double_q_target_lets_the_other_table_judge_the_choice():
    q_a = [1.0, 3.0, 2.0]  # A picks action 1
    q_b = [5.0, 0.5, 4.0]  # B says action 1 is worth 0.5; B's own best (5.0) is not the target
    assert double_q_target(1.0, q_a, q_b, 0.9, False) == pytest.approx(1.0 + 0.9 * 0.5)
    assert double_q_target(1.0, q_a, q_b, 0.9, False) != pytest.approx(1.0 + 0.9 * max(q_b))
    assert double_q_target(1.0, q_a, q_b, 0.9, True) == 1.0


def test_double_q_target_averages_b_over_a_tie():
    assert double_q_target(0.0, [2.0, 2.0, 0.0], [1.0, 3.0, 10.0], 1.0, False) == pytest.approx(2.0)


def test_epsilon_greedy_probabilities_sum_to_one():
    rows = np.random.default_rng(1).integers(0, 3, size=(50, 5)).astype(float)  # many ties
    pi = epsilon_greedy_probabilities(rows, 0.3)
    np.testing.assert_allclose(pi.sum(axis=1), 1.0)
    assert np.all(pi >= 0.3 / 5 - 1e-12)


def test_many_rows_give_the_same_bits_as_one_row_at_a_time():
    # The examples compute a target per run on a stack of rows; one agent on its own row.
    rng = np.random.default_rng(2)
    q_a = rng.normal(size=(64, 5)).round(1)  # rounded: ties happen
    q_b = rng.normal(size=(64, 5))
    reward = rng.normal(size=64)
    action = rng.integers(0, 5, size=64)
    terminated = rng.random(64) < 0.2
    u, v = rng.random(64), rng.random(64)
    batched = [
        q_learning_target(reward, q_a, 0.9, terminated),
        sarsa_target(reward, q_a, action, 0.9, terminated),
        expected_sarsa_target(reward, q_a, 0.1, 0.9, terminated),
        double_q_target(reward, q_a, q_b, 0.9, terminated),
        epsilon_greedy_action(q_a, 0.3, u, v),
    ]
    for i in range(64):
        one = [
            q_learning_target(reward[i], q_a[i], 0.9, terminated[i]),
            sarsa_target(reward[i], q_a[i], action[i], 0.9, terminated[i]),
            expected_sarsa_target(reward[i], q_a[i], 0.1, 0.9, terminated[i]),
            double_q_target(reward[i], q_a[i], q_b[i], 0.9, terminated[i]),
            epsilon_greedy_action(q_a[i], 0.3, u[i], v[i]),
        ]
        assert [b[i] for b in batched] == one  # equal floats, not approximately equal


# --------------------------------------------------------------------------------- choosing
def test_epsilon_greedy_action_from_its_two_numbers():
    row = [0.0, 1.0, 1.0, 0.5]
    assert epsilon_greedy_action(row, 0.1, u=0.05, v=0.6) == 2  # explore: floor(0.6 * 4)
    assert epsilon_greedy_action(row, 0.1, u=0.5, v=0.3) == 1  # greedy, first of the tie
    assert epsilon_greedy_action(row, 0.1, u=0.5, v=0.7) == 2  # greedy, second of the tie
    assert epsilon_greedy_action([0.0, 3.0, 1.0], 0.1, u=0.5, v=0.99) == 1  # no tie: v does not matter


def test_choose_action_breaks_ties_at_random_and_explores_uniformly():
    greedy = make(QLearning, n_actions=3, epsilon=0.0)
    greedy.q[0] = [1.0, 1.0, 0.0]
    picks = np.bincount([greedy.choose_action(0) for _ in range(2000)], minlength=3)
    assert picks[2] == 0
    assert 900 < picks[0] < 1100 and 900 < picks[1] < 1100
    explorer = make(QLearning, n_actions=3, epsilon=1.0)
    explorer.q[0] = [9.0, 0.0, 0.0]
    picks = np.bincount([explorer.choose_action(0) for _ in range(3000)], minlength=3)
    assert np.all((picks > 850) & (picks < 1150))


def test_choose_action_draws_two_numbers_per_decision():
    agent = make(Sarsa, n_actions=4, seed=7)
    agent.q[1] = [0.0, 2.0, 2.0, 1.0]
    twin = np.random.default_rng(7)
    for _ in range(50):
        u, v = twin.random(), twin.random()
        assert agent.choose_action(1) == epsilon_greedy_action(agent.q[1], agent.epsilon, u, v)


def test_double_q_acts_on_the_sum_of_its_tables():
    agent = make(DoubleQLearning, n_actions=2, epsilon=0.0)
    agent.q1[0] = [3.0, 0.0]
    agent.q2[0] = [-5.0, 0.0]  # Q1 alone prefers 0, the sum prefers 1
    assert {agent.choose_action(0) for _ in range(20)} == {1}
    np.testing.assert_array_equal(agent.q, agent.q1 + agent.q2)


def test_states_with_fewer_actions_never_get_the_others():
    agent = QLearning(3, [2, 10, 1], rng=np.random.default_rng(0), epsilon=1.0)
    assert agent.q.shape == (3, 10)
    assert max(agent.choose_action(0) for _ in range(500)) == 1
    assert max(agent.choose_action(1) for _ in range(500)) == 9
    assert {agent.choose_action(2) for _ in range(20)} == {0}
    with pytest.raises(ValueError, match="action 5 is not an action of state 0: expected 0 to 1"):
        agent.update(0, 5, 0.0, 1, None, False)


# --------------------------------------------------------------------------------- updating
@pytest.mark.parametrize("method", METHODS)
def test_terminated_does_not_bootstrap_and_truncated_does(method):
    for terminated, target in ((True, -1.0), (False, -1.0 + 6.0)):
        agent = make(method, n_actions=2, epsilon=0.0)
        tables = (agent.q1, agent.q2) if method is DoubleQLearning else (agent.q,)
        for table in tables:
            table[1] = [6.0, 6.0]  # every target's view of S' = 1 is worth 6
        td_error = agent.update(0, 0, -1.0, 1, 0, terminated)
        assert td_error == pytest.approx(target)
        changed = [t[0, 0] for t in tables if t[0, 0] != 0.0]
        assert changed == [pytest.approx(0.5 * target)]  # alpha 0.5 of the way from 0


def test_each_update_moves_only_the_state_action_it_learns_about():
    agent = make(QLearning, n_states=3, n_actions=2)
    agent.q[2] = [4.0, -1.0]
    before = agent.q.copy()
    agent.update(1, 1, 0.0, 2, None, False)
    changed = np.argwhere(agent.q != before)
    assert changed.tolist() == [[1, 1]]
    assert agent.q[1, 1] == 2.0  # 0 + 0.5 * (0 + 4 - 0)


def test_sarsa_updates_towards_the_action_it_will_take():
    agent = make(Sarsa, n_actions=2)
    agent.q[1] = [0.0, 5.0]
    agent.update(0, 1, -1.0, 1, 0, False)  # A' = 0, worth 0, although action 1 is worth 5
    assert agent.q[0, 1] == pytest.approx(0.5 * (-1.0 + 0.0))
    q_learner = make(QLearning, n_actions=2)
    q_learner.q[1] = [0.0, 5.0]
    q_learner.update(0, 1, -1.0, 1, 0, False)
    assert q_learner.q[0, 1] == pytest.approx(0.5 * (-1.0 + 5.0))


def test_expected_sarsa_update_uses_its_own_epsilon():
    agent = make(ExpectedSarsa, n_actions=4, epsilon=0.2)
    agent.q[1] = ROW
    agent.update(0, 0, -1.0, 1, None, False)
    assert agent.q[0, 0] == pytest.approx(0.5 * expected_sarsa_target(-1.0, ROW, 0.2, 1.0, False))


def test_sarsa_needs_the_next_action_unless_the_episode_ended():
    agent = make(Sarsa)
    with pytest.raises(ValueError, match=r"Sarsa needs next_action.*next_state 1"):
        agent.update(0, 0, -1.0, 1, None, False)
    assert agent.update(0, 0, -1.0, 1, None, True) == -1.0


def test_double_q_updates_exactly_one_table_per_step_with_the_other_as_judge():
    agent = make(DoubleQLearning, n_states=2, n_actions=3, seed=3)
    agent.q1[1] = [1.0, 3.0, 2.0]
    agent.q2[1] = [5.0, 0.5, 4.0]
    assert agent.target(0.0, 1, None, False, table=1) == 0.5  # Q2 judges Q1's choice (action 1)
    assert agent.target(0.0, 1, None, False, table=2) == 1.0  # Q1 judges Q2's choice (action 0)
    coins = np.random.default_rng(3).random(400)  # the agent's own numbers: one per update
    rewards = np.random.default_rng(4).normal(size=400)  # so that every target differs
    first = 0
    for coin, reward in zip(coins, rewards, strict=True):
        q1, q2 = agent.q1.copy(), agent.q2.copy()
        expected = agent.target(reward, 1, None, False, table=1 if coin < 0.5 else 2)
        agent.update(0, 2, reward, 1, None, False)
        changed_1, changed_2 = not np.array_equal(q1, agent.q1), not np.array_equal(q2, agent.q2)
        assert changed_1 != changed_2  # one table, never both, never neither
        assert changed_1 == (coin < 0.5)
        old, table = (q1, agent.q1) if changed_1 else (q2, agent.q2)
        assert table[0, 2] == old[0, 2] + 0.5 * (expected - old[0, 2])
        first += changed_1
    assert 160 < first < 240


@pytest.mark.parametrize("method", METHODS)
def test_the_same_seed_gives_the_same_tables(method):
    def train(seed: int) -> np.ndarray:
        agent = make(method, n_states=6, n_actions=3, seed=seed)
        steps = np.random.default_rng(99)
        state, action = 0, agent.choose_action(0)
        for _ in range(300):
            next_state = int(steps.integers(6))
            next_action = agent.choose_action(next_state)
            agent.update(state, action, float(steps.normal()), next_state, next_action, bool(steps.random() < 0.1))
            state, action = next_state, next_action
        return agent.q

    np.testing.assert_array_equal(train(5), train(5))
    assert not np.array_equal(train(5), train(6))


# --------------------------------------------------------------------------------- checks
@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"alpha": 0.0}, ValueError, r"alpha must be in \(0, 1\], got 0"),
        ({"alpha": 1.5}, ValueError, r"alpha must be in \(0, 1\], got 1.5"),
        ({"gamma": -0.1}, ValueError, r"gamma must be in \[0, 1\], got -0.1"),
        ({"epsilon": 2}, ValueError, r"epsilon must be in \[0, 1\], got 2"),
        ({"epsilon": math.nan}, ValueError, "epsilon must be a number in"),
        ({"n_states": -3}, ValueError, "n_states must be at least 1, got -3"),
        ({"n_actions": 0}, ValueError, "n_actions must be at least 1, got 0"),
        ({"n_actions": [2, -1, 3, 2]}, ValueError, r"n_actions\[1\] must be at least 1, got -1"),
        ({"n_actions": [2, 2]}, ValueError, "one number per state: 4 states, got 2"),
        ({"n_actions": 2.5}, TypeError, "n_actions must be a whole number"),
        ({"rng": None}, TypeError, "rng must be a NumPy random Generator"),
        ({"rng": np.random}, TypeError, "the np.random module"),
    ],
)
def test_bad_settings_are_named(kwargs, error, message):
    settings = {"n_states": 4, "n_actions": 2, "rng": np.random.default_rng(0)} | kwargs
    with pytest.raises(error, match=message):
        Sarsa(settings.pop("n_states"), settings.pop("n_actions"), **settings)


@pytest.mark.parametrize(
    ("step", "error", "message"),
    [
        ((9, 0, -1.0, 1, 0, False), ValueError, "state 9 is outside the table: expected 0 to 3"),
        ((0, 0, -1.0, -1, 0, False), ValueError, "next_state -1 is outside the table: expected 0 to 3"),
        ((0, 2, -1.0, 1, 0, False), ValueError, "action 2 is not an action of state 0: expected 0 to 1"),
        ((0, 0, -1.0, 1, 5, False), ValueError, "next_action 5 is not an action of state 1"),
        ((0.5, 0, -1.0, 1, 0, False), TypeError, "state must be a whole-number state index, got 0.5"),
        ((0, 0, math.nan, 1, 0, False), ValueError, "reward must be a finite number, got nan"),
        ((0, 0, "-1", 1, 0, False), TypeError, "reward must be a number, got '-1'"),
        ((0, 0, -1.0, 1, 0, "no"), TypeError, "terminated must be True or False, got 'no'"),
    ],
)
def test_bad_steps_are_named(step, error, message):
    agent = make(Sarsa)
    with pytest.raises(error, match=message):
        agent.update(*step)
    assert not agent.q.any()  # nothing learned from a bad step


def test_bad_states_in_choose_action():
    with pytest.raises(ValueError, match="state 4 is outside the table: expected 0 to 3"):
        make(QLearning).choose_action(4)


def test_the_target_functions_check_their_settings():
    with pytest.raises(ValueError, match=r"gamma must be in \[0, 1\], got 1.5"):
        q_learning_target(0.0, ROW, 1.5, False)
    with pytest.raises(ValueError, match=r"epsilon must be in \[0, 1\], got -0.1"):
        expected_sarsa_target(0.0, ROW, -0.1, 1.0, False)
    with pytest.raises(ValueError, match="next_action must be an action from 0 to 3, got 4"):
        sarsa_target(0.0, ROW, 4, 1.0, False)
    with pytest.raises(ValueError, match="sarsa_target needs next_action"):
        sarsa_target(0.0, ROW, None, 1.0, False)
    with pytest.raises(ValueError, match="same shape"):
        double_q_target(0.0, [1.0, 2.0], [1.0, 2.0, 3.0], 1.0, False)
    with pytest.raises(ValueError, match="next_q must be a row of action values"):
        q_learning_target(0.0, [], 1.0, False)
    with pytest.raises(ValueError, match=r"table must be 1 .* or 2"):
        make(DoubleQLearning).target(0.0, 1, None, False, table=3)


def test_repr_names_the_settings():
    assert repr(make(ExpectedSarsa)) == "ExpectedSarsa(n_states=4, n_actions=2, alpha=0.5, gamma=1, epsilon=0.1)"
    assert "n_actions=[2, 10, 1]" in repr(QLearning(3, [2, 10, 1], rng=np.random.default_rng(0)))


def test_the_base_class_has_no_target_of_its_own():
    agent = TabularAgent(2, 2, rng=np.random.default_rng(0))
    with pytest.raises(NotImplementedError, match="TabularAgent must define its target"):
        agent.update(0, 0, 0.0, 1, None, False)
    assert agent.choose_action(0) in (0, 1)  # the shared part works
