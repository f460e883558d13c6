"""Known answers for the Q-learning agent: the update by hand, exploration, ties, bad input."""

import numpy as np
import pytest

from helpers import Discretizer, QLearningAgent


def make_agent(**kwargs):
    defaults = {"state_bins": (2, 3), "action_size": 2, "rng": np.random.default_rng(0)}
    defaults.update(kwargs)
    return QLearningAgent(**defaults)


def test_q_table_shape_follows_the_source():
    agent = make_agent(state_bins=(10, 10, 10, 10))
    assert agent.q_table.shape == (10, 10, 10, 10, 2)
    assert agent.n_states == 10_000
    assert not agent.q_table.any()


def test_update_by_hand():
    agent = make_agent(learning_rate=0.1, gamma=0.9)
    agent.q_table[0, 1, 1] = 0.5  # Q(s, a)
    agent.q_table[1, 2] = [2.0, -1.0]  # Q(s', .): max is 2
    td_error = agent.update_q_value((0, 1), 1, 1.0, (1, 2), terminated=False)
    # target = 1 + 0.9 * 2 = 2.8; TD error = 2.8 - 0.5 = 2.3; Q <- 0.5 + 0.1 * 2.3 = 0.73
    assert td_error == pytest.approx(2.3)
    assert agent.q_table[0, 1, 1] == pytest.approx(0.73)
    # Nothing else moved.
    assert agent.q_table.sum() == pytest.approx(0.73 + 2.0 - 1.0)


def test_terminated_drops_the_bootstrap_but_truncated_keeps_it():
    terminal = make_agent(learning_rate=1.0, gamma=0.9)
    truncated = make_agent(learning_rate=1.0, gamma=0.9)
    for agent in (terminal, truncated):
        agent.q_table[1, 2] = [10.0, 4.0]
    terminal.update_q_value((0, 0), 0, 1.0, (1, 2), terminated=True)
    # A time limit is not a failure: the trainer passes terminated=False when only truncated.
    truncated.update_q_value((0, 0), 0, 1.0, (1, 2), terminated=False)
    assert terminal.q_table[0, 0, 0] == pytest.approx(1.0)
    assert truncated.q_table[0, 0, 0] == pytest.approx(1.0 + 0.9 * 10.0)


def test_tuple_and_flat_states_address_the_same_cell():
    agent = make_agent()
    agent.update_q_value(5, 1, 1.0, 0, terminated=True)  # flat 5 = (1, 2) in a 2 x 3 table
    assert agent.q_table[1, 2, 1] == pytest.approx(0.1)
    assert agent.flat_state((1, 2)) == 5 == agent.flat_state(np.int64(5))


def test_epsilon_greedy_frequencies():
    agent = make_agent(epsilon=0.3, rng=np.random.default_rng(1))
    agent.q_table[0, 0] = [0.0, 1.0]  # greedy action is 1
    n = 40_000
    picks = np.array([agent.choose_action((0, 0)) for _ in range(n)])
    # Action 0 only when exploring (0.3) and then drawing 0 (0.5): p = 0.15.
    p = 0.15
    sigma = np.sqrt(p * (1 - p) / n)
    assert abs((picks == 0).mean() - p) < 4 * sigma


def test_never_explores_at_zero_and_always_at_one():
    greedy = make_agent(epsilon=0.0)
    greedy.q_table[0, 0] = [0.0, 1.0]
    assert {greedy.choose_action((0, 0)) for _ in range(500)} == {1}
    explorer = make_agent(epsilon=1.0, rng=np.random.default_rng(2))
    explorer.q_table[0, 0] = [0.0, 1.0]
    share = np.mean([explorer.choose_action((0, 0)) == 0 for _ in range(4000)])
    assert 0.45 < share < 0.55


def test_ties_are_broken_at_random_not_always_action_zero():
    agent = make_agent(epsilon=0.0, rng=np.random.default_rng(3))
    picks = np.array([agent.choose_action((0, 0)) for _ in range(4000)])
    assert 0.45 < picks.mean() < 0.55
    # The source's np.argmax rule, kept for the source preset, always picks action 0.
    source_like = make_agent(epsilon=0.0, tie_break="first")
    assert {source_like.choose_action((0, 0)) for _ in range(200)} == {0}


def test_ties_among_three_of_four_actions():
    agent = make_agent(action_size=4, epsilon=0.0, rng=np.random.default_rng(4))
    agent.q_table[0, 0] = [1.0, 1.0, 0.0, 1.0]
    counts = np.bincount([agent.choose_action((0, 0)) for _ in range(6000)], minlength=4)
    assert counts[2] == 0
    assert all(1800 < c < 2200 for c in counts[[0, 1, 3]])


def test_greedy_action_on_raw_observations():
    d = Discretizer.uniform(low=[-1, -1], high=[1, 1], bins=[2, 3])
    agent = make_agent(discretizer=d, epsilon=1.0)
    agent.q_table[1, 2] = [0.0, 5.0]
    # Greedy ignores epsilon: (0.5, 0.9) falls in bin (1, 2), whose best action is 1.
    assert all(agent.greedy_action(np.array([0.5, 0.9], dtype=np.float32)) == 1 for _ in range(50))


def test_greedy_action_needs_a_discretizer():
    with pytest.raises(ValueError, match="needs a discretizer"):
        make_agent().greedy_action([0.0, 0.0])


def test_decay_epsilon_uses_the_source_rule_by_default():
    agent = make_agent(epsilon=1.0, epsilon_decay=0.5, epsilon_min=0.3)
    for expected in (0.5, 0.25, 0.25):
        agent.decay_epsilon()
        assert agent.epsilon == pytest.approx(expected)


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        ({"learning_rate": 0.0}, ValueError, "learning_rate must be in (0, 1], got 0"),
        ({"learning_rate": 1.5}, ValueError, "learning_rate must be in (0, 1], got 1.5"),
        ({"gamma": -0.1}, ValueError, "gamma must be in [0, 1], got -0.1"),
        ({"gamma": 1.01}, ValueError, "gamma must be in [0, 1], got 1.01"),
        ({"gamma": float("nan")}, ValueError, "gamma must be a number in [0, 1], got NaN"),
        ({"epsilon": 2}, ValueError, "epsilon must be in [0, 1], got 2"),
        ({"state_bins": (10, 0)}, ValueError, "state_bins[1] must be at least 1, got 0"),
        ({"state_bins": 10}, TypeError, "tuple of bin counts"),
        ({"action_size": 0}, ValueError, "action_size must be at least 1"),
        ({"rng": 42}, TypeError, "np.random.default_rng(seed)"),
        ({"rng": np.random}, TypeError, "NumPy random Generator"),
        ({"tie_break": "last"}, ValueError, "tie_break must be 'random' or 'first'"),
        ({"learning_rate": "0.1"}, TypeError, "learning_rate must be a number"),
    ],
)
def test_bad_settings_get_clear_errors(kwargs, error, words):
    with pytest.raises(error) as info:
        make_agent(**kwargs)
    assert words in str(info.value)


def test_discretizer_must_match_the_table():
    d = Discretizer.uniform(low=[-1], high=[1], bins=[4])
    with pytest.raises(ValueError, match=r"shape \(4,\) but state_bins is \(2, 3\)"):
        make_agent(discretizer=d)


@pytest.mark.parametrize(
    ("state", "error", "words"),
    [
        ((2, 0), ValueError, "state[0] = 2 is outside its bins: expected 0 to 1"),
        ((0, -1), ValueError, "state[1] = -1"),
        ((0,), TypeError, "tuple of 2 bin indices"),
        ((0.0, 1.0), TypeError, "whole-number bin index"),
        (6, ValueError, "state index 6 is outside the table: expected 0 to 5"),
        ("0", TypeError, "tuple of 2 bin indices"),
    ],
)
def test_bad_states_get_clear_errors(state, error, words):
    agent = make_agent()
    with pytest.raises(error) as info:
        agent.choose_action(state)
    assert words in str(info.value)


def test_bad_actions_get_clear_errors():
    agent = make_agent()
    with pytest.raises(ValueError, match="action 2 is outside 0 to 1"):
        agent.update_q_value(0, 2, 1.0, 1, False)
    with pytest.raises(TypeError, match="action must be a whole number"):
        agent.update_q_value(0, 0.5, 1.0, 1, False)
    agent.update_q_value(0, np.int64(1), 1.0, 1, False)  # NumPy integers are fine


def test_source_attributes_still_steer_the_decay():
    agent = make_agent(epsilon=1.0)
    agent.epsilon_decay, agent.epsilon_min = 0.5, 0.3  # as the source's code would set them
    for expected in (0.5, 0.25, 0.25):
        agent.decay_epsilon()
        assert agent.epsilon == pytest.approx(expected)


@pytest.mark.parametrize(
    ("reward", "terminated", "error", "words"),
    [
        (float("nan"), False, ValueError, "reward must be a finite number, got nan"),
        ("1", False, TypeError, "reward must be a number, got '1'"),
        (1.0, "False", TypeError, "terminated must be True or False"),
        (1.0, 0, TypeError, "terminated must be True or False"),
    ],
)
def test_bad_rewards_and_flags(reward, terminated, error, words):
    agent = make_agent()
    with pytest.raises(error) as info:
        agent.update_q_value(0, 0, reward, 1, terminated)
    assert words in str(info.value)
    assert not agent.q_table.any()
    agent.update_q_value(0, 0, np.float32(1.0), 1, np.bool_(True))  # NumPy scalars are fine


def test_a_raw_observation_as_state_gets_a_hint():
    agent = make_agent(state_bins=(10, 10, 10, 10))
    with pytest.raises(TypeError, match="raw observation"):
        agent.choose_action(np.array([0.01, 0.02, 0.03, 0.04], dtype=np.float32))
