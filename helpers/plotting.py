"""Learning curves and moving averages (notebook 06, source section 6).

Functions return the matplotlib ``Figure`` instead of calling ``plt.show()``, so that a test can
inspect the lines and labels, a script can save it, and a notebook shows it by ending a cell
with it. Colours come from the Okabe-Ito palette, which stays distinct under the common forms of
colour blindness.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from helpers._validation import check_int

if TYPE_CHECKING:
    from helpers.training import TrainingResult

__all__ = ["OKABE_ITO", "moving_average", "plot_learning_curve"]

#: Okabe-Ito colour-blind-safe palette (black first).
OKABE_ITO = ("#000000", "#E69F00", "#56B4E9", "#009E73", "#F0E442", "#0072B2", "#D55E00", "#CC79A7")


def moving_average(values: ArrayLike, window: int) -> np.ndarray:
    """Mean of each run of ``window`` consecutive values (notebook 06).

    The source's ``np.convolve(x, np.ones(w) / w, mode="valid")``: element ``i`` is the mean of
    ``values[i : i + window]``, so the result has ``len(values) - window + 1`` entries and
    belongs at episode numbers ``window, ..., len(values)`` (counting episodes from 1).

    Raises:
        ValueError: if ``window`` is below 1 or longer than the data.
    """
    x = np.asarray(values, dtype=np.float64)
    if x.ndim != 1:
        raise ValueError(
            f"values must be one sequence of numbers, got an array of shape {x.shape}; for several seeds, "
            "average each row separately."
        )
    window = check_int("window", window, minimum=1)
    if window > len(x):
        raise ValueError(f"window ({window}) is longer than the data ({len(x)} values); pick a window <= {len(x)}.")
    # A cumulative sum gives every window's total in one pass: sum(x[i:i+w]) = c[i+w] - c[i].
    c = np.concatenate(([0.0], np.cumsum(x)))
    return (c[window:] - c[:-window]) / window


def plot_learning_curve(
    returns: ArrayLike | TrainingResult,
    *,
    window: int = 50,
    threshold: float | None = None,
    title: str = "Training progress",
) -> Figure:
    """Return per episode and its moving average on one set of axes (notebook 06).

    Args:
        returns: Total reward of each training episode, or the TrainingResult itself (its
            threshold is then drawn unless ``threshold`` is given).
        window: Moving-average window in episodes (shortened if there are fewer episodes).
        threshold: Draw the solved threshold as a dashed line (CartPole-v1: 475).
        title: Axes title.
    """
    from helpers.training import TrainingResult  # here, not at the top: training imports config, not plots

    if isinstance(returns, TrainingResult):
        if threshold is None:
            threshold = returns.threshold
        returns = returns.returns
    y = np.asarray(returns, dtype=np.float64).reshape(-1)
    if len(y) == 0:
        raise ValueError("returns is empty: train for at least one episode before plotting.")
    fig = Figure(figsize=(9, 4.5), layout="constrained")
    ax = fig.add_subplot()
    episodes = np.arange(1, len(y) + 1)
    ax.plot(episodes, y, color=OKABE_ITO[2], alpha=0.45, linewidth=0.8, label="return per episode")
    w = min(window, len(y))
    ax.plot(
        episodes[w - 1 :], moving_average(y, w), color=OKABE_ITO[6], linewidth=2, label=f"{w}-episode moving average"
    )
    if threshold is not None and not math.isnan(threshold):
        ax.axhline(
            threshold, color=OKABE_ITO[0], linestyle="--", linewidth=1, label=f"solved threshold ({threshold:g})"
        )
    ax.set_xlabel("episode")
    ax.set_ylabel("return (steps the pole stayed up)")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right")
    return fig
