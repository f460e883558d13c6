"""Watching an episode inline, with no window and no display (notebooks 01, 05 and 07).

``render_mode="human"`` opens a pygame window, which a notebook on a server or on Binder cannot
show. Instead the environment renders each step into an array (``render_mode="rgb_array"``:
400 x 600 pixels, 3 colour channels), and :func:`animate_episode` turns those frames into an
animated GIF that the notebook shows like any image::

    from helpers import animate_episode
    animate_episode(agent, seed=7)            # a trained agent, greedy
    animate_episode("random", seed=7)         # random actions

A GIF works in JupyterLab, on Binder, and in a notebook viewed on a website, with nothing to
install. The frames are halved to 200 x 300 pixels and share one 16-colour palette, so a full
500-step episode is ready in about 1.5 s and adds about 60 kB to a saved notebook
(``benchmarks/rendering.py`` measures both).
"""

from __future__ import annotations

import io
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from helpers._validation import check_int, check_seed
from helpers.agent import QLearningAgent
from helpers.training import _as_policy, make_env

__all__ = ["Episode", "animate_episode", "episode_gif", "record_episode"]


@dataclass(frozen=True)
class Episode:
    """One recorded episode: what was seen, what was done (notebook 01).

    Attributes:
        frames: Rendered frames, shape ``(steps + 1, height, width, 3)``, uint8; frame ``t``
            shows the state before action ``t`` (the last one, the final state).
        observations: The observation at each frame, shape ``(steps + 1, 4)``.
        actions: The action taken after each frame but the last, shape ``(steps,)``.
        rewards: The reward of each step, shape ``(steps,)``.
        terminated: True if the pole fell or the cart left the track.
        truncated: True if the time limit ended the episode.
        seed: The ``env.reset(seed=...)`` the episode started from.
        fps: The environment's own frame rate (CartPole: 50 frames per second, one per 0.02 s).
    """

    frames: np.ndarray
    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    terminated: bool
    truncated: bool
    seed: int
    fps: int

    @property
    def steps(self) -> int:
        """Number of steps taken."""
        return len(self.actions)

    @property
    def total_reward(self) -> float:
        """The episode's return."""
        return float(self.rewards.sum())


def _policy_for(policy: QLearningAgent | Callable[[np.ndarray], int] | str, seed: int, env) -> Callable:
    if isinstance(policy, str):
        if policy != "random":
            raise ValueError(f"policy must be an agent, a function of the observation, or 'random'; got {policy!r}.")
        rng = np.random.default_rng(seed)
        n = int(env.action_space.n)
        return lambda obs: int(rng.integers(n))
    # Ties broken as evaluate breaks them in its episode with this seed, so the recording replays
    # that evaluation episode exactly, and the agent's own generator is left alone.
    return _as_policy(policy, env, np.random.default_rng(seed))


def _shrink(frame: np.ndarray, factor: int) -> np.ndarray:
    """Average ``factor x factor`` blocks of pixels (keeps the thin track line that slicing drops)."""
    if factor == 1:
        return frame
    from PIL import Image

    return np.asarray(Image.fromarray(frame).reduce(factor))


def record_episode(
    policy: QLearningAgent | Callable[[np.ndarray], int] | str,
    *,
    seed: int,
    env_id: str = "CartPole-v1",
    max_steps: int | None = None,
    shrink: int = 2,
) -> Episode:
    """Play one episode with ``render_mode="rgb_array"`` and keep every frame (notebook 01).

    Args:
        policy: A trained agent (it plays greedily), any function from observation to action,
            or ``"random"`` (uniform random actions drawn from ``np.random.default_rng(seed)``).
        seed: Seed of ``env.reset``; the same seed replays the same episode.
        env_id: The environment (default CartPole-v1, which stops at 500 steps).
        max_steps: Optional cap on the steps recorded.
        shrink: Keep one pixel per ``shrink x shrink`` block (2: 200 x 300 frames).
    """
    seed = check_seed("seed", seed)
    shrink = check_int("shrink", shrink, minimum=1)
    cap = math.inf if max_steps is None else check_int("max_steps", max_steps, minimum=1)
    env = make_env(env_id, render_mode="rgb_array")
    try:
        act = _policy_for(policy, seed, env)
        obs, _ = env.reset(seed=seed)
        frames, observations, actions, rewards = [_shrink(env.render(), shrink)], [obs], [], []
        terminated = truncated = False
        while len(actions) < cap:
            action = act(obs)
            obs, reward, terminated, truncated, _ = env.step(action)
            actions.append(action)
            rewards.append(reward)
            observations.append(obs)
            frames.append(_shrink(env.render(), shrink))
            if terminated or truncated:
                break
        fps = int(env.metadata.get("render_fps", 50))
    finally:
        env.close()
    return Episode(
        frames=np.stack(frames),
        observations=np.stack(observations),
        actions=np.asarray(actions, dtype=np.int64),
        rewards=np.asarray(rewards, dtype=np.float64),
        terminated=bool(terminated),
        truncated=bool(truncated),
        seed=seed,
        fps=fps,
    )


def episode_gif(frames: ArrayLike | Episode, *, fps: int | None = None, colors: int = 16) -> bytes:
    """Encode frames as an animated GIF that loops (notebook 01).

    All frames share one palette, taken from the first frame (CartPole draws a handful of flat
    colours), so that the encoder only stores the pixels that change from frame to frame.

    Args:
        frames: An :class:`Episode` or an array ``(n, height, width, 3)`` of uint8.
        fps: Frames per second; default the episode's own rate (CartPole: 50, real time).
        colors: Palette size, 2 to 256.
    """
    from PIL import Image

    if isinstance(frames, Episode):
        fps = frames.fps if fps is None else fps
        frames = frames.frames
    arr = np.asarray(frames)
    if arr.ndim != 4 or arr.shape[-1] != 3 or arr.dtype != np.uint8 or len(arr) == 0:
        raise ValueError(f"frames must be an array (n, height, width, 3) of uint8, got {arr.dtype} {arr.shape}.")
    fps = check_int("fps", 50 if fps is None else fps, minimum=1)
    colors = check_int("colors", colors, minimum=2)
    palette = Image.fromarray(arr[0]).quantize(colors=min(colors, 256), method=Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in arr]
    buffer = io.BytesIO()
    # GIF delays are whole hundredths of a second and browsers slow anything under 0.02 s.
    duration = max(20, round(1000 / fps / 10) * 10)
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:], duration=duration, loop=0)
    return buffer.getvalue()


def animate_episode(
    policy: QLearningAgent | Callable[[np.ndarray], int] | str | Episode,
    *,
    seed: int = 0,
    env_id: str = "CartPole-v1",
    max_steps: int | None = None,
    fps: int | None = None,
):
    """Play an episode and show it as an animation in the notebook (notebooks 01, 05, 07).

    Args:
        policy: A trained agent, a function from observation to action, ``"random"``, or an
            :class:`Episode` already recorded with :func:`record_episode`.
        seed: Seed of ``env.reset`` (ignored for a recorded episode).
        env_id: The environment.
        max_steps: Optional cap on the steps shown.
        fps: Playback speed in frames per second (default: real time, 50 for CartPole).

    Returns:
        An ``IPython.display.Image``: end a cell with it, or pass it to ``display``.
    """
    from IPython.display import Image

    episode = (
        policy if isinstance(policy, Episode) else record_episode(policy, seed=seed, env_id=env_id, max_steps=max_steps)
    )
    return Image(data=episode_gif(episode, fps=fps), format="gif")
