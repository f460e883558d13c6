"""Sweeps: the grid's cells, their settings, the table and the heatmap, and bad grids."""

import numpy as np
import pytest

from helpers import METRICS, SweepResult, get_preset, sweep


@pytest.fixture(scope="module")
def small_sweep() -> SweepResult:
    grid = {
        "learning_rate": [0.2, 1.0],
        "schedule": [
            {"epsilon_schedule": "exponential", "epsilon_decay": 0.97},
            {"epsilon_schedule": "linear", "epsilon_decay_episodes": 30},
        ],
    }
    return sweep(get_preset("tuned"), grid, seeds=range(5), training_steps=6000, eval_every=2000, eval_episodes=20)


def test_every_combination_is_a_cell_with_its_settings(small_sweep):
    assert len(small_sweep.cells) == 4 and small_sweep.seeds_per_cell == 5
    assert [c.learning_rate for c in small_sweep.configs] == [0.2, 0.2, 1.0, 1.0]
    assert [c.epsilon_schedule for c in small_sweep.configs] == ["exponential", "linear"] * 2
    assert small_sweep.configs[1].epsilon_decay_episodes == 30
    # Agents i*5 .. i*5+4 belong to cell i and carry its config.
    assert all(small_sweep.run.configs[i * 5 + j] is small_sweep.configs[i] for i in range(4) for j in range(5))
    assert small_sweep.run.seeds == tuple(list(range(5)) * 4)


def test_statistics_are_per_cell(small_sweep):
    for i, s in enumerate(small_sweep.statistics):
        steps = small_sweep.run.steps_to_solve[i * 5 : (i + 1) * 5]
        assert s.runs == 5 and s.solved == np.isfinite(steps).sum()
    np.testing.assert_array_equal(small_sweep.metric("solve_rate"), [s.solve_rate for s in small_sweep.statistics])
    assert small_sweep.best() in small_sweep.cells


def test_table_has_one_row_per_cell(small_sweep):
    lines = small_sweep.table().splitlines()
    assert len(lines) == 5
    assert "learning_rate" in lines[0] and "solved" in lines[0] and "final IQM" in lines[0]
    assert "epsilon_schedule=linear" in lines[2] and "/5" in lines[2]
    assert str(small_sweep).startswith("4 settings x 5 seeds")


@pytest.mark.parametrize("metric", list(METRICS))
def test_heatmap_shows_the_metric_of_each_cell(small_sweep, metric):
    fig = small_sweep.plot_heatmap("learning_rate", "schedule", metric)
    ax = fig.axes[0]
    image = ax.get_images()[0].get_array()
    values = small_sweep.metric(metric).reshape(2, 2)  # rows: learning rate; columns: schedule
    shown = np.where(np.isfinite(values), values, np.nan)  # "never solved" (inf) is left blank
    np.testing.assert_array_equal(np.ma.filled(image.astype(float), np.nan), shown.T)
    assert ax.get_xlabel() == "learning_rate" and ax.get_ylabel() == "schedule"
    assert [t.get_text() for t in ax.get_xticklabels()] == ["0.2", "1"]
    assert len(ax.texts) == 4
    assert fig.axes[-1].get_ylabel() == METRICS[metric]  # the colour bar names the metric


def test_heatmap_refuses_unknown_settings(small_sweep):
    with pytest.raises(ValueError, match="'gamma' is not a setting of this sweep"):
        small_sweep.plot_heatmap("gamma", "schedule")
    with pytest.raises(ValueError, match="unknown metric"):
        small_sweep.metric("speed")


@pytest.mark.parametrize(
    ("grid", "words"),
    [
        ({}, "the grid is empty"),
        ({"learning_rate": []}, "empty list"),
        ({"learning_rat": [0.1]}, "not a QLearningConfig setting"),
        ({"learning_rate": 0.1}, "must be a list"),
        ({"learning_rate": [0.1, 2.0]}, "learning_rate=2 is not a valid setting"),
    ],
)
def test_bad_grids_get_plain_messages(grid, words):
    with pytest.raises((TypeError, ValueError)) as info:
        sweep(get_preset("tuned"), grid, seeds=range(3))
    assert words in str(info.value)


def test_a_sweep_needs_seeds():
    with pytest.raises(ValueError, match="seeds is empty"):
        sweep(get_preset("tuned"), {"gamma": [0.9]}, seeds=[])
