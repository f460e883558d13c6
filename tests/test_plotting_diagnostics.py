"""The diagnostic plots: content of the figures, not only that they draw."""

import numpy as np
import pytest

from helpers import (
    Discretizer,
    QLearningAgent,
    get_preset,
    moving_average,
    plot_epsilon,
    plot_learning_curves,
    plot_policy_value,
    plot_state_occupancy,
    seed_band,
)


def test_seed_band_known_answer():
    runs = [np.full(20, 10.0), np.full(20, 20.0), np.full(20, 30.0)]
    episodes, curves, mean, (low, high) = seed_band(runs, window=5)
    np.testing.assert_array_equal(episodes, np.arange(5, 21))  # episode numbers from 1
    np.testing.assert_allclose(mean, 20.0)
    assert curves.shape == (3, 16)
    assert (low >= 10).all() and (high <= 30).all() and (low < 20).all() and (high > 20).all()
    again = seed_band(runs, window=5)
    np.testing.assert_array_equal(again[3][0], low)  # the bootstrap is seeded: same band every time


def test_seed_band_cuts_to_the_shortest_run_and_needs_two():
    _, curves, _, _ = seed_band([np.arange(30.0), np.arange(25.0)], window=5)
    assert curves.shape == (2, 21)
    np.testing.assert_allclose(curves[0], moving_average(np.arange(25.0), 5))
    with pytest.raises(ValueError, match="at least 2 runs"):
        seed_band([np.arange(5.0)])


def test_learning_curves_one_band_per_setting():
    rng = np.random.default_rng(0)
    settings = {"a": [rng.normal(100, 5, 200) for _ in range(4)], "b": [rng.normal(400, 5, 200) for _ in range(4)]}
    fig = plot_learning_curves(settings, window=20, threshold=475)
    (ax,) = fig.axes
    lines = ax.get_lines()
    assert len(ax.collections) == 2  # two bands
    assert [t.get_text() for t in ax.get_legend().get_texts()][:2] == [
        "a: mean of 4 seeds, 95% band",
        "b: mean of 4 seeds, 95% band",
    ]
    assert 90 < lines[0].get_ydata().mean() < 110 and 390 < lines[1].get_ydata().mean() < 410
    assert lines[0].get_xdata()[0] == 20 and ax.get_xlabel() == "episode"
    with pytest.raises(TypeError, match="settings must be a dict"):
        plot_learning_curves([np.zeros(5)])


def test_epsilon_plot():
    fig = plot_epsilon([1.0, 0.5, 0.25])
    (line,) = fig.axes[0].get_lines()
    np.testing.assert_array_equal(line.get_xdata(), [1, 2, 3])
    np.testing.assert_array_equal(line.get_ydata(), [1.0, 0.5, 0.25])
    assert "epsilon" in fig.axes[0].get_ylabel()


def test_state_occupancy_marks_cuts_and_limits():
    d = get_preset("tuned").make_discretizer()
    obs = np.random.default_rng(0).normal(0, 0.1, size=(500, 4))
    fig = plot_state_occupancy(obs, list(d.cuts), limits={0: 2.4, 2: 0.2095})
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 4
    angle = axes[2]
    xs = sorted(line.get_xdata()[0] for line in angle.get_lines())
    assert np.isclose(xs[0], -0.2095) and np.isclose(xs[-1], 0.2095)  # the termination limits
    assert len(angle.get_lines()) == len(d.cuts[2]) + 2
    assert angle.get_xlabel() == "pole angle theta (rad)"
    assert sum(p.get_height() for p in angle.patches) == 500  # every observation counted
    with pytest.raises(ValueError, match=r"shape \(n, 4\)"):
        plot_state_occupancy(np.zeros((5, 3)), list(d.cuts))


def test_policy_value_heatmaps_show_the_table():
    d = Discretizer.uniform(low=[-1, -1, -1, -1], high=[1, 1, 1, 1], bins=[1, 1, 3, 4])
    agent = QLearningAgent(d.shape, 2, rng=np.random.default_rng(0), discretizer=d)
    agent.q_table[0, 0, 1, 2] = [0.0, 5.0]  # angle bin 1, angular-velocity bin 2: push right, value 5
    agent.q_table[0, 0, 0, 0] = [3.0, 1.0]  # push left, value 3
    fig = plot_policy_value(agent)
    policy, value = (ax.get_images()[0].get_array() for ax in fig.axes[:2])
    assert policy.shape == (3, 4)  # rows: pole angle (y), columns: angular velocity (x)
    assert policy[1, 2] == 1 and policy[0, 0] == 0 and value[1, 2] == 5 and value[0, 0] == 3
    assert np.ma.is_masked(value[2, 3]) or np.isnan(value[2, 3])  # never updated
    assert len(fig.axes[0].patches) == 3 * 4 - 2  # hatched cells
    with pytest.raises(ValueError, match="two different state variables"):
        plot_policy_value(agent, x=2, y=2)
    with pytest.raises(TypeError, match="QLearningAgent with a discretizer"):
        plot_policy_value("agent")


# ----------------------------------------------------------------------------- notebook 08a
@pytest.fixture(scope="module")
def two_settings():
    from helpers import train_agents

    tuned = get_preset("tuned")
    slow = tuned.replace(learning_rate=0.1, learning_rate_decay=1.0, learning_rate_min=0.1)
    kwargs = {"training_steps": 6000, "eval_every": 2000, "eval_episodes": 20}
    return {"tuned": train_agents(tuned, range(6), **kwargs), "slow": train_agents(slow, range(6), **kwargs)}


def test_seed_curves_plot_the_mean_over_seeds_with_a_band(two_settings):
    from helpers import plot_seed_curves

    fig = plot_seed_curves(two_settings)
    ax = fig.axes[0]
    lines = [line for line in ax.get_lines() if line.get_linestyle() == "-"]
    assert len(lines) == 2 and len(ax.collections) == 2  # one mean and one band per setting
    steps, curves = two_settings["tuned"].curves()
    np.testing.assert_allclose(lines[0].get_ydata(), curves.mean(axis=0))
    np.testing.assert_array_equal(lines[0].get_xdata(), steps)
    assert "steps" in ax.get_xlabel() and "return" in ax.get_ylabel()
    assert any(line.get_ydata()[0] == 475 for line in ax.get_lines())  # the threshold


def test_solve_fraction_climbs_to_the_share_of_seeds_solved(two_settings):
    from helpers import plot_solve_fraction

    fig = plot_solve_fraction(two_settings)
    ax = fig.axes[0]
    lines = ax.get_lines()
    for line, result in zip(lines, two_settings.values(), strict=True):
        y = line.get_ydata()
        assert (np.diff(y) >= 0).all()
        assert y[-1] == pytest.approx(result.solved.mean())
    assert ax.get_ylabel() == "fraction of seeds solved"
