"""How fast an episode is ready to watch, and what it adds to a saved notebook.

    python benchmarks/rendering.py

Goals: a full 500-step CartPole-v1 episode ready in 5 s or less, adding at most 2 MB to a saved
notebook. For comparison it also times matplotlib's ``FuncAnimation(...).to_jshtml()`` on the
first 100 frames of the same episode, the usual way of animating frames in a notebook.
"""

from __future__ import annotations

import base64
import time

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
from matplotlib.animation import FuncAnimation

from helpers import episode_gif, record_episode


def lean(obs):
    """A hand-written policy that keeps the pole up for all 500 steps."""
    return int(obs[2] + 0.5 * obs[3] > 0)


def main() -> None:
    start = time.perf_counter()
    episode = record_episode(lean, seed=3)
    recorded = time.perf_counter()
    gif = episode_gif(episode)
    done = time.perf_counter()
    in_notebook = len(base64.b64encode(gif))
    print(f"episode: {episode.steps} steps, {len(episode.frames)} frames of {episode.frames.shape[1:3]} pixels")
    print(f"record (render_mode='rgb_array')   {recorded - start:6.2f} s")
    print(f"encode GIF                          {done - recorded:6.2f} s")
    print(f"ready to watch                      {done - start:6.2f} s   (goal: <= 5 s)")
    print(f"added to the saved notebook         {in_notebook / 1e6:6.3f} MB (goal: <= 2 MB)")

    # The usual alternative, on 100 full-size frames.
    full = record_episode(lean, seed=3, max_steps=99, shrink=1)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.axis("off")
    image = ax.imshow(full.frames[0])
    t = time.perf_counter()
    html = FuncAnimation(
        fig, lambda i: image.set_data(full.frames[i]), frames=len(full.frames), interval=20
    ).to_jshtml()
    seconds = time.perf_counter() - t
    plt.close(fig)
    print(
        f"FuncAnimation.to_jshtml, 100 frames {seconds:6.2f} s, {len(html) / 1e6:.3f} MB "
        f"(x{seconds / (done - start) * episode.steps / 100:.0f} slower per frame than the GIF path)"
    )


if __name__ == "__main__":
    main()
