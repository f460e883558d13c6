"""helpers.tabular.examples: the book's Examples 6.6 and 6.7, their tables, and runs that match one agent."""

import gymnasium as gym
import numpy as np
import pytest

from helpers.tabular.examples import (
    CLIFF_ENV_ID,
    GreedyPath,
    TabularEnv,
    _train_runs,
    cliff_grid,
    cliff_walking,
    cliff_walking_mdp,
    greedy_path,
    make_cliff_env,
    maximization_bias,
    maximization_bias_mdp,
    run_episodes,
)
from helpers.tabular.methods import DoubleQLearning, ExpectedSarsa, QLearning, Sarsa

METHODS = (QLearning, Sarsa, ExpectedSarsa, DoubleQLearning)


def tables_of(agent):
    return (agent.q1, agent.q2) if isinstance(agent, DoubleQLearning) else (agent.q,)


# --------------------------------------------------------------------------------- the tables
def test_the_cliff_table_reproduces_gymnasium_for_every_state_and_action():
    env = gym.make(CLIFF_ENV_ID)
    mdp = cliff_walking_mdp(env)
    env.reset(seed=0)
    for s in range(mdp.n_states):
        for a in range(mdp.n_actions):
            env.unwrapped.s = s
            next_state, reward, terminated, truncated, _ = env.step(a)
            assert mdp.step(s, a) == (next_state, reward, terminated), (s, a)
            assert not truncated
    env.close()
    assert mdp.start == 36
    assert mdp.reward_mean[24:36, 2].tolist() == [-1.0] + [-100.0] * 10 + [-1.0]  # down from row 2
    assert mdp.next_state[25, 2] == 36  # the cliff sends the agent back to the start...
    assert not mdp.terminated[25, 2]  # ...without ending the episode
    assert mdp.terminated[35, 2]  # down from above the goal ends it


def test_a_slippery_cliff_is_refused():
    env = gym.make(CLIFF_ENV_ID, is_slippery=True)
    with pytest.raises(ValueError, match="3 possible outcomes; this table is for a deterministic environment"):
        cliff_walking_mdp(env)
    env.close()


def test_the_maximization_bias_mdp():
    mdp = maximization_bias_mdp(10)
    assert mdp.action_counts == (2, 10, 1)
    assert mdp.step(0, 1) == (2, 0.0, True)  # A, right: the end, reward 0
    assert mdp.step(0, 0) == (1, 0.0, False)  # A, left: on to B, reward 0
    rng = np.random.default_rng(0)
    rewards = [mdp.step(1, a % 10, rng)[1] for a in range(20_000)]
    assert np.mean(rewards) == pytest.approx(-0.1, abs=0.03)
    assert np.std(rewards) == pytest.approx(1.0, abs=0.03)
    assert all(mdp.step(1, a, np.random.default_rng(0))[2] for a in range(10))
    with pytest.raises(ValueError, match="action 2 is not an action of state 0: expected 0 to 1"):
        mdp.step(0, 2)
    with pytest.raises(ValueError, match="is random: pass an rng"):
        mdp.step(1, 0)


def test_tabular_env_draws_its_rewards_from_the_rng_it_is_given():
    mdp = maximization_bias_mdp()

    def rewards(seed: int) -> list[float]:
        env = TabularEnv(mdp, rng=np.random.default_rng(seed))
        out = []
        for _ in range(5):
            assert env.reset() == (0, {})
            out.append(env.step(0)[1])  # A -> B: 0
            out.append(env.step(3)[1])  # B -> the end: noise
        return out

    assert rewards(1) == rewards(1)
    assert rewards(1) != rewards(2)
    assert rewards(1)[0::2] == [0.0] * 5


def test_the_cliff_env_has_a_time_limit_and_truncates():
    env = make_cliff_env(max_steps=7)
    env.reset(seed=0)
    for step in range(1, 8):
        _, _, terminated, truncated, _ = env.step(3)  # left, into the wall, for ever
        assert not terminated
        assert truncated == (step == 7)
    env.close()


# --------------------------------------------------------------------------------- one agent = one run
@pytest.mark.parametrize(
    ("seeds", "episodes", "gamma", "max_steps"),
    [
        ([3], 2, 1.0, 5_000),  # the book's settings: the first, long episodes
        ([3, 8], 8, 0.9, 30),  # most episodes cut by the time limit
    ],
)
def test_each_cliff_run_is_what_one_agent_does_on_gymnasium(seeds, episodes, gamma, max_steps):
    result = cliff_walking(METHODS, seeds=seeds, episodes=episodes, gamma=gamma, max_steps=max_steps)
    for method in METHODS:
        for i, seed in enumerate(seeds):
            agent = method(48, 4, alpha=0.5, gamma=gamma, epsilon=0.1, rng=np.random.default_rng(seed))
            env = make_cliff_env(max_steps)
            log = run_episodes(env, agent, episodes, seed=seed)
            env.close()
            np.testing.assert_array_equal(result.returns[method.name][i], log.returns)
            np.testing.assert_array_equal(result.lengths[method.name][i], log.lengths)
            for table, own in zip(result.tables[method.name], tables_of(agent), strict=True):
                np.testing.assert_array_equal(table[i], own)  # equal, to the last bit
            if max_steps == 30:
                assert (log.lengths == 30).sum() > episodes // 2  # the cut episodes bootstrapped alike


def test_each_maximization_bias_run_is_what_one_agent_does():
    seeds = [0, 11, 12]
    result_runs = {}
    mdp = maximization_bias_mdp()
    for method in METHODS:
        result_runs[method] = _train_runs(
            mdp, method, seeds, episodes=40, alpha=0.1, gamma=1.0, epsilon=0.1, max_steps=3
        )
    for method in METHODS:
        runs = result_runs[method]
        for i, seed in enumerate(seeds):
            agent = method(3, mdp.action_counts, alpha=0.1, gamma=1.0, epsilon=0.1, rng=np.random.default_rng(seed))
            log = run_episodes(TabularEnv(mdp, rng=np.random.default_rng([seed, 1])), agent, 40)
            np.testing.assert_array_equal(runs.first_actions[i], log.first_actions)
            np.testing.assert_array_equal(runs.returns[i], log.returns)
            for table, own in zip(runs.tables, tables_of(agent), strict=True):
                np.testing.assert_array_equal(table[i], own)
    # The public function gives the same shares as these runs.
    shares = maximization_bias(METHODS, seeds=seeds, episodes=40).left_share
    for method in METHODS:
        np.testing.assert_array_equal(shares[method.name], (result_runs[method].first_actions == 0).mean(axis=0))


def test_a_run_depends_on_its_seed_only():
    a = cliff_walking((QLearning,), seeds=[5, 6, 7], episodes=5)
    b = cliff_walking((QLearning,), seeds=[7, 5], episodes=5)
    np.testing.assert_array_equal(a.returns["Q-learning"][[2, 0]], b.returns["Q-learning"])
    np.testing.assert_array_equal(a.tables["Q-learning"][0][[2, 0]], b.tables["Q-learning"][0])
    assert not np.array_equal(a.returns["Q-learning"][0], a.returns["Q-learning"][1])


# --------------------------------------------------------------------------------- Example 6.6
@pytest.fixture(scope="module")
def cliff():
    # Smaller than the book (30 runs, 100 episodes) to keep the test short; its readings are
    # already those of the book's 500 episodes (documented in cliff_walking).
    return cliff_walking(seeds=range(30), episodes=100)


def test_sarsa_earns_more_than_q_learning_while_learning(cliff):
    q, (_, q_high) = cliff.late_return("Q-learning", 50)
    sarsa, (sarsa_low, _) = cliff.late_return("SARSA", 50)
    expected, _ = cliff.late_return("Expected SARSA", 50)
    assert -56 < q < -44  # the book: about -50
    assert sarsa > q + 10
    assert sarsa_low > q_high  # the intervals over runs do not overlap
    assert expected >= sarsa  # Expected SARSA does at least as well as SARSA online
    assert cliff.mean_returns("SARSA").shape == (100,)
    assert cliff.returns["SARSA"].shape == (30, 100)


def test_q_learning_learns_the_edge_and_sarsa_keeps_away_from_it(cliff):
    path, share = cliff.typical_path("Q-learning")
    assert path.states == (36, *range(24, 36), 47)
    assert (len(path.actions), path.reward, path.reaches_end) == (13, -13.0, True)
    assert share >= 0.9
    assert cliff.share_on_edge("Q-learning") >= 0.9
    assert cliff.share_on_edge("SARSA") == 0.0
    assert cliff.share_off_edge("SARSA") >= 0.25
    assert cliff.edge_cells("SARSA").mean() < 2 < cliff.edge_cells("Q-learning").mean()
    assert cliff.share_off_edge("Expected SARSA") >= 0.8
    safe, _ = cliff.typical_path("Expected SARSA")
    assert safe.reaches_end and safe.reward < -13  # a longer way round


def test_the_cliff_summary_names_each_method(cliff):
    text = str(cliff)
    for name in ("Q-learning", "SARSA", "Expected SARSA", "30 runs x 100 episodes"):
        assert name in text
    assert cliff_grid(cliff.typical_path("Q-learning")[0]).splitlines()[2] == " ".join(">" * 11 + "v")


def test_greedy_path_on_hand_made_tables():
    mdp = cliff_walking_mdp()
    q = np.zeros((48, 4))
    q[:, 0] = 1.0  # up everywhere: from the top row, up again is a wall
    path = greedy_path(mdp, q)
    assert path == GreedyPath((36, 24, 12, 0, 0), (0, 0, 0, 0), -4.0, False)
    q[:] = 0.0
    q[36, 1] = 1.0  # right from the start: into the cliff, back to the start
    assert greedy_path(mdp, q) == GreedyPath((36, 36), (1,), -100.0, False)
    with pytest.raises(ValueError, match=r"q must be a table of shape \(48, 4\)"):
        greedy_path(mdp, np.zeros((4, 12)))


# --------------------------------------------------------------------------------- Example 6.7
@pytest.fixture(scope="module")
def bias():
    # 1,000 runs and 120 episodes instead of the book's 10,000 and 300 (to keep the test short):
    # the shares' standard error is then about 0.015.
    return maximization_bias(seeds=range(1_000), episodes=120)


def test_q_learning_goes_left_far_too_often(bias):
    share = bias.left_share["Q-learning"]
    peak, at = bias.peak("Q-learning")
    assert 0.45 < share[0] < 0.55  # episode 1: the estimates tie, a coin decides
    assert peak > 0.85 and at <= 40
    assert bias.share_at("Q-learning", 100) > 0.3
    assert np.all(share[5:] > 2 * bias.optimal_share)


def test_double_q_learning_stays_near_the_optimum(bias):
    share = bias.left_share["Double Q-learning"]
    assert bias.optimal_share == 0.05
    assert 0.45 < share[0] < 0.55
    assert bias.mean_share("Double Q-learning", 51, 120) < 0.14
    assert bias.mean_share("Double Q-learning", 101, 120) < 0.12
    assert np.all(share[5:] < bias.left_share["Q-learning"][5:])
    assert bias.standard_error("Double Q-learning").shape == (120,)
    assert "Double Q-learning" in str(bias) and "optimal" in str(bias)


# --------------------------------------------------------------------------------- checks
@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"seeds": []}, ValueError, "seeds is empty"),
        ({"seeds": [1, 1]}, ValueError, "seeds must all differ"),
        ({"seeds": 5}, TypeError, r"one seed per run, e.g. range\(5\)"),
        ({"seeds": [-1]}, ValueError, r"seeds\[0\] must be at least 0, got -1"),
        ({"episodes": 0}, ValueError, "episodes must be at least 1, got 0"),
        ({"alpha": 0.0}, ValueError, r"alpha must be in \(0, 1\], got 0"),
        ({"max_steps": 0}, ValueError, "max_steps must be at least 1, got 0"),
        ({"methods": (QLearning, QLearning)}, ValueError, "each method once"),
        ({"methods": (type("MyQ", (QLearning,), {}),)}, ValueError, "methods must be some of QLearning, Sarsa"),
    ],
)
def test_bad_settings_are_named(kwargs, error, message):
    with pytest.raises(error, match=message):
        cliff_walking(**({"seeds": [0], "episodes": 1} | kwargs))
